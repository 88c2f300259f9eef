/* ASCII OFF guard: checks the counts, vertex lines and face lines OpenMesh
 * will read and plans the read.
 *
 * OpenMesh's OFF reader has no end-of-data check in its face loop (a face
 * count of 4000000000 spins for minutes), reads binary OFF from memory as an
 * empty mesh, and from a stream ignores the header's C/N/ST letters: each
 * vertex is three numbers and the rest of its line is skipped, which is what
 * is checked here. Counts on the header line itself ("OFF 8 6 0", or
 * ModelNet's "OFF8 6 0") are accepted by showing OpenMesh "OFF\n" first. */
#include "meshio/mesh_read.h"

#include <stdlib.h>
#include <string.h>

size_t msc__off_keyword(const char *w, size_t n)
{
    size_t i = 0;
    if (n >= 2 && w[0] == 'S' && w[1] == 'T')
        i = 2;
    if (i < n && w[i] == 'C')
        i++;
    if (i < n && w[i] == 'N')
        i++;
    return n - i >= 3 && memcmp(w + i, "OFF", 3) == 0 ? i + 3 : 0;
}

/* The first line: keyword, maybe BINARY, maybe the counts. *after is where
 * the data after the keyword starts. */
static int off_header(msc_text *t, const char **after, msc_err *err)
{
    const char *s, *e, *tok;
    size_t n, k;
    char shown[40];
    if (!msc__text_line(t, &s, &e) || !msc__text_token(&s, e, &tok, &n))
        return msc_fail(err, MSC_EINPUT, "OFF line 1: expected 'OFF', found an empty line");
    if (!(k = msc__off_keyword(tok, n))) {
        msc__text_show(shown, sizeof shown, tok, n);
        return msc_fail(err, MSC_EINPUT, "OFF line 1: expected 'OFF' (4OFF and nOFF are not "
                        "supported), found '%s'", shown);
    }
    *after = tok + k;
    s = *after;
    if (msc__text_token(&s, e, &tok, &n) && n == 6 && memcmp(tok, "BINARY", 6) == 0)
        return msc_fail(err, MSC_EINPUT, "OFF line 1: binary OFF is not supported (OpenMesh "
                        "reads it from memory as an empty mesh); convert the file to binary "
                        "PLY or ASCII OFF");
    /* Re-read from just after the keyword: the counts may follow on line 1. */
    t->p = *after;
    t->line = 0;
    return MSC_OK;
}

static int off_counts(msc_text *t, long long c[3], msc_err *err)
{
    const char *s, *e, *tok;
    size_t n;
    int rc;
    if (!msc__text_nonblank(t, &s, &e))
        return msc_fail(err, MSC_EINPUT, "OFF: no 'vertices faces edges' counts after the "
                        "header");
    long line = t->line;
    for (int i = 0; i < 3; i++) {
        if (!msc__text_token(&s, e, &tok, &n))
            return msc_fail(err, MSC_EINPUT, "line %ld: expected three counts (vertices "
                            "faces edges)", line);
        if ((rc = msc__text_int(tok, n, line, &c[i], err)))
            return rc;
        if (c[i] < 0 || c[i] > 2147483647LL)
            return msc_fail(err, MSC_EINPUT, "line %ld: count %lld is out of range", line, c[i]);
    }
    if (msc__text_token(&s, e, &tok, &n))
        return msc_fail(err, MSC_EINPUT, "line %ld: expected three counts (vertices faces "
                        "edges), found more values", line);
    return MSC_OK;
}

static int off_vertices(msc_text *t, long nv, msc_err *err)
{
    for (long v = 0; v < nv; v++) {
        const char *s, *e, *tok;
        size_t n;
        int rc;
        if (!msc__text_nonblank(t, &s, &e))
            return msc_fail(err, MSC_EINPUT, "OFF: the data ends after %ld of %ld vertices "
                            "(truncated file?)", v, nv);
        for (int i = 0; i < 3; i++) {
            if (!msc__text_token(&s, e, &tok, &n))
                return msc_fail(err, MSC_EINPUT, "line %ld: vertex %ld needs three "
                                "coordinates on its line", t->line, v);
            if ((rc = msc__text_coord(tok, n, t->line, v, err)))
                return rc;
        }
    }
    return MSC_OK;
}

static int off_faces(msc_text *t, long nf, long *idx, msc_read_plan *plan, msc_err *err)
{
    for (long f = 0; f < nf; f++) {
        const char *s, *e, *tok;
        size_t n;
        long k;
        int rc;
        if (!msc__text_nonblank(t, &s, &e))
            return msc_fail(err, MSC_EINPUT, "OFF: the data ends after %ld of %ld faces "
                            "(truncated file?)", f, nf);
        msc__text_token(&s, e, &tok, &n);
        if ((rc = msc__text_face_size(tok, n, t->line, f, &k, err)))
            return rc;
        for (long j = 0; j < k; j++) {
            if (!msc__text_token(&s, e, &tok, &n))
                return msc_fail(err, MSC_EINPUT, "line %ld: face %ld lists fewer than its %ld "
                                "vertex indices", t->line, f, k);
            if ((rc = msc__text_index(tok, n, t->line, f, plan->nv, &idx[j], err)))
                return rc;
        }
        /* OpenMesh would read a color as the next face's vertex count. */
        if (msc__text_token(&s, e, &tok, &n))
            return msc_fail(err, MSC_EINPUT, "line %ld: face %ld has values after its %ld "
                            "vertex indices (face colors are not supported); remove them",
                            t->line, f, k);
        msc__plan_face(plan, k, idx);
    }
    return MSC_OK;
}

int msc__plan_off(const char *buf, size_t len, int max_vertices, msc_read_plan *plan,
                  msc_err *err)
{
    msc_text t = {buf, buf + len, 0};
    const char *after = buf;
    long long c[3];
    long *idx;
    int rc;
    msc__plan_init(plan, MSC_FORMAT_OFF);
    if ((rc = off_header(&t, &after, err)) || (rc = off_counts(&t, c, err)))
        return rc;
    plan->nv = (long)c[0];
    if (plan->nv > max_vertices)
        return msc__fail_too_many_vertices(err, plan->nv, max_vertices);
    if ((rc = off_vertices(&t, plan->nv, err)))
        return rc;
    if (!(idx = malloc(MSC_MAX_POLYGON * sizeof *idx)))
        return msc_fail(err, MSC_ENOMEM, "out of memory checking the OFF data");
    rc = off_faces(&t, (long)c[1], idx, plan, err);
    free(idx);
    if (rc || (rc = msc__plan_finish(plan, err)) ||
        (rc = msc__plan_segment(plan, "OFF\n", 4, err)))
        return rc;
    return msc__plan_segment(plan, after, (size_t)(buf + len - after), err);
}
