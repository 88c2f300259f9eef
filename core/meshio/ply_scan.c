/* PLY body guard: walks every record OpenMesh will read (up to and including
 * the face element, where OpenMesh stops), checking coordinates' syntax, face
 * sizes and vertex indices, and plans the read with the canonical header.
 *
 * Without it OpenMesh loops up to 2^32 times per face on a huge list count,
 * drops faces with out-of-range indices without a word, and reads ascii
 * "nan" as a failed stream that zeroes everything after it. */
#include "meshio/mesh_read.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* "vertex 5", "face 3", or "entry 2 of the element on line 9". */
static void describe(char *dst, size_t cap, const msc_ply_element *el, long r)
{
    if (el->kind == MSC_PLY_VERTEX)
        snprintf(dst, cap, "vertex %ld", r);
    else if (el->kind == MSC_PLY_FACE)
        snprintf(dst, cap, "face %ld", r);
    else
        snprintf(dst, cap, "entry %ld of the element on header line %ld", r, el->line);
}

static int fail_truncated(msc_err *err, const msc_ply_element *el, long r)
{
    char what[96];
    describe(what, sizeof what, el, r);
    return msc_fail(err, MSC_EINPUT, "PLY: the data ends inside %s of %ld (truncated file?)",
                    what, el->count);
}

static int fail_values(msc_err *err, long line, const msc_ply_element *el, long r,
                       const char *fewer_or_more)
{
    char what[96];
    describe(what, sizeof what, el, r);
    return msc_fail(err, MSC_EINPUT, "line %ld: %s has %s values than the header declares",
                    line, what, fewer_or_more);
}

/* One ascii face list: count, then that many indices. */
static int ascii_indices(const char **s, const char *e, long line, long r,
                         const msc_ply_element *el, long *idx, msc_read_plan *plan,
                         msc_err *err)
{
    const char *tok;
    size_t n;
    long k;
    int rc;
    if (!msc__text_token(s, e, &tok, &n))
        return fail_values(err, line, el, r, "fewer");
    if ((rc = msc__text_face_size(tok, n, line, r, &k, err)))
        return rc;
    for (long j = 0; j < k; j++) {
        if (!msc__text_token(s, e, &tok, &n))
            return fail_values(err, line, el, r, "fewer");
        if ((rc = msc__text_index(tok, n, line, r, plan->nv, &idx[j], err)))
            return rc;
    }
    msc__plan_face(plan, k, idx);
    return MSC_OK;
}

/* Ascii records, one per line (blank lines between them are allowed). */
static int scan_ascii(const msc_ply_header *h, const char *buf, size_t len, long *idx,
                      msc_read_plan *plan, msc_err *err)
{
    msc_text t = {buf + h->body, buf + len, h->lines};
    for (int e = 0; e < h->nelem; e++) {
        const msc_ply_element *el = &h->elem[e];
        for (long r = 0; r < el->count; r++) {
            const char *s, *end, *tok;
            size_t n;
            int rc;
            if (!msc__text_nonblank(&t, &s, &end))
                return fail_truncated(err, el, r);
            for (int i = 0; i < el->nprop; i++) {
                const msc_ply_property *p = &el->prop[i];
                if (p->role == MSC_PLY_INDICES) {
                    if ((rc = ascii_indices(&s, end, t.line, r, el, idx, plan, err)))
                        return rc;
                    continue;
                }
                if (!msc__text_token(&s, end, &tok, &n))
                    return fail_values(err, t.line, el, r, "fewer");
                if (p->role != MSC_PLY_SKIP &&
                    (rc = msc__text_coord(tok, n, t.line, r, err)))
                    return rc;
            }
            if (msc__text_token(&s, end, &tok, &n))
                return fail_values(err, t.line, el, r, "more");
        }
        if (e == h->face)
            break;
    }
    return MSC_OK;
}

/* An integer of the given type stored in the file's byte order. */
static long long get_int(const unsigned char *p, int type, int big)
{
    int n = msc__ply_type_size(type);
    uint32_t u = 0;
    for (int i = 0; i < n; i++)
        u |= (uint32_t)p[big ? n - 1 - i : i] << (8 * i);
    switch (type) {
    case MSC_PLY_CHAR: return (int8_t)u;
    case MSC_PLY_SHORT: return (int16_t)u;
    case MSC_PLY_INT: return (int32_t)u;
    default: return u;
    }
}

/* One binary face list at *pos: count, then that many indices. */
static int binary_indices(const unsigned char *b, size_t len, size_t *pos, int big,
                          const msc_ply_property *p, const msc_ply_element *el, long r,
                          long *idx, msc_read_plan *plan, msc_err *err)
{
    size_t cs = (size_t)msc__ply_type_size(p->count_type);
    size_t is = (size_t)msc__ply_type_size(p->type);
    int rc;
    if (len - *pos < cs)
        return fail_truncated(err, el, r);
    long long k = get_int(b + *pos, p->count_type, big);
    *pos += cs;
    if ((rc = msc__check_face_size(k, r, err)))
        return rc;
    if ((len - *pos) / is < (size_t)k)
        return fail_truncated(err, el, r);
    for (long j = 0; j < k; j++, *pos += is) {
        long long v = get_int(b + *pos, p->type, big);
        if (v < 0 || v >= plan->nv)
            return msc__fail_bad_index(err, r, v, plan->nv);
        idx[j] = (long)v;
    }
    msc__plan_face(plan, (long)k, idx);
    return MSC_OK;
}

static int scan_binary(const msc_ply_header *h, const char *buf, size_t len, long *idx,
                       msc_read_plan *plan, msc_err *err)
{
    const unsigned char *b = (const unsigned char *)buf;
    int big = h->encoding == MSC_PLY_BINARY_BE;
    size_t pos = h->body;
    for (int e = 0; e < h->nelem; e++) {
        const msc_ply_element *el = &h->elem[e];
        size_t fixed = 0;
        int has_list = 0;
        for (int i = 0; i < el->nprop; i++) {
            has_list |= el->prop[i].count_type != 0;
            fixed += (size_t)msc__ply_type_size(el->prop[i].type);
        }
        if (!has_list) {
            /* The header check bounded count * fixed by the length. */
            if ((len - pos) / fixed < (size_t)el->count)
                return fail_truncated(err, el, (long)((len - pos) / fixed));
            pos += (size_t)el->count * fixed;
            continue;
        }
        for (long r = 0; r < el->count; r++) {
            for (int i = 0; i < el->nprop; i++) {
                const msc_ply_property *p = &el->prop[i];
                size_t size = (size_t)msc__ply_type_size(p->type);
                int rc;
                if (p->count_type) {
                    if ((rc = binary_indices(b, len, &pos, big, p, el, r, idx, plan, err)))
                        return rc;
                    continue;
                }
                if (len - pos < size)
                    return fail_truncated(err, el, r);
                pos += size;
            }
        }
        if (e == h->face)
            break;
    }
    return MSC_OK;
}

int msc__plan_ply(const char *buf, size_t len, int max_vertices, msc_read_plan *plan,
                  msc_err *err)
{
    msc_ply_header h;
    size_t n;
    long *idx = NULL;
    int rc;
    msc__plan_init(plan, MSC_FORMAT_PLY);
    if ((rc = msc__ply_header_parse(buf, len, &h, err)))
        return rc;
    plan->nv = h.vertex >= 0 ? h.elem[h.vertex].count : 0;
    if (plan->nv > max_vertices)
        return msc__fail_too_many_vertices(err, plan->nv, max_vertices);
    if (!(idx = malloc(MSC_MAX_POLYGON * sizeof *idx)))
        return msc_fail(err, MSC_ENOMEM, "out of memory checking the PLY data");
    rc = h.encoding == MSC_PLY_ASCII ? scan_ascii(&h, buf, len, idx, plan, err)
                                     : scan_binary(&h, buf, len, idx, plan, err);
    free(idx);
    if (rc || (rc = msc__plan_finish(plan, err)) ||
        (rc = msc__ply_header_write(&h, &plan->text, &n, err)) ||
        (rc = msc__plan_segment(plan, plan->text, n, err)))
        return rc;
    return msc__plan_segment(plan, buf + h.body, len - h.body, err);
}
