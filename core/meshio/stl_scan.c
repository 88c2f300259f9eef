/* STL guard, ASCII and binary: checks every triangle and plans the read.
 *
 * OpenMesh's binary STL reader trusts the triangle count (a count larger
 * than the data reads past its end for as long as the count says) and its
 * ASCII reader keeps the previous number where one does not parse, so
 * OpenMesh is only ever shown binary STL whose length matches its count: the
 * file itself when it is binary, the file's triangles written as binary when
 * it is ASCII (a strict reading of solid / facet normal / outer loop /
 * vertex / endloop / endfacet / endsolid, keywords in any case).
 *
 * STL lists corners, not vertices. As OpenMesh does, a vertex is a distinct
 * corner position, numbered in order of first appearance, and a triangle two
 * of whose corners are one vertex is dropped. OpenMesh tells positions apart
 * with a tolerance of FLT_MIN; coordinates are refused below STL_TINY in
 * magnitude (other than 0), so that the tolerance and exact comparison (with
 * -0 equal to 0) agree. */
#include "meshio/mesh_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define STL_HEADER 80
#define STL_TRIANGLE 50 /* normal, three corners, attribute count */
#define STL_TINY 1e-30f

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
           (uint32_t)p[3] << 24;
}

static void put_le32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

int msc__stl_is_binary(const char *buf, size_t len)
{
    if (!buf || len < STL_HEADER + 4)
        return 0;
    uint64_t n = le32((const unsigned char *)buf + STL_HEADER);
    return (uint64_t)(len - STL_HEADER - 4) == n * STL_TRIANGLE;
}

/* The corners of ntri triangles: 9 floats each. */
typedef struct corners {
    float *xyz;
    long ntri, cap;
} corners;

static int corner_check(float x, long tri, msc_err *err)
{
    if (!isfinite(x))
        return msc_fail(err, MSC_EINPUT, "STL triangle %ld: a corner coordinate is not "
                        "finite", tri);
    if (x != 0 && fabsf(x) < STL_TINY)
        return msc_fail(err, MSC_EINPUT, "STL triangle %ld: a corner coordinate (%g) is "
                        "too close to 0 to be told apart from it; scale the mesh", tri,
                        (double)x);
    return MSC_OK;
}

/* A vertex's key: the coordinates' bits, -0 as 0. */
static void key_of(const float *p, uint32_t k[3])
{
    for (int a = 0; a < 3; a++) {
        float x = p[a] == 0 ? 0.0f : p[a];
        memcpy(&k[a], &x, sizeof k[a]);
    }
}

static uint64_t key_hash(const uint32_t k[3])
{
    uint64_t h = MSC_HASH_SEED;
    for (int a = 0; a < 3; a++)
        h = msc__hash_step(h, k[a]);
    return h;
}

/* Numbers the corners' distinct positions in order of first appearance and
 * plans the triangles whose corners are three vertices. */
static int plan_corners(const corners *c, int max_vertices, msc_read_plan *plan,
                        msc_err *err)
{
    size_t cap = 16;
    while (cap < 2 * 3 * (size_t)c->ntri)
        cap *= 2;
    long *slot = calloc(cap, sizeof *slot); /* vertex id + 1, 0: empty */
    uint32_t *keys = malloc(3 * 3 * (size_t)(c->ntri ? c->ntri : 1) * sizeof *keys);
    if (!slot || !keys) {
        free(slot);
        free(keys);
        return msc_fail(err, MSC_ENOMEM, "out of memory for the %ld triangles of the STL "
                        "data", c->ntri);
    }
    long nv = 0;
    int rc = MSC_OK;
    for (long t = 0; !rc && t < c->ntri; t++) {
        long idx[3];
        for (int i = 0; i < 3; i++) {
            uint32_t k[3];
            key_of(c->xyz + 9 * (size_t)t + 3 * (size_t)i, k);
            size_t s = (size_t)key_hash(k) & (cap - 1);
            while (slot[s] && memcmp(keys + 3 * (size_t)(slot[s] - 1), k, sizeof k))
                s = (s + 1) & (cap - 1);
            if (!slot[s]) {
                memcpy(keys + 3 * (size_t)nv, k, sizeof k);
                slot[s] = ++nv;
            }
            idx[i] = slot[s] - 1;
        }
        if (nv > max_vertices)
            rc = msc__fail_too_many_vertices(err, nv, max_vertices);
        else if (idx[0] != idx[1] && idx[1] != idx[2] && idx[0] != idx[2])
            msc__plan_face(plan, 3, idx);
    }
    free(slot);
    free(keys);
    plan->nv = nv;
    return rc ? rc : msc__plan_finish(plan, err);
}

static int binary_corners(const char *buf, size_t len, corners *c, msc_err *err)
{
    const unsigned char *p = (const unsigned char *)buf;
    c->ntri = (long)((len - STL_HEADER - 4) / STL_TRIANGLE);
    c->xyz = malloc(9 * (size_t)(c->ntri ? c->ntri : 1) * sizeof *c->xyz);
    if (!c->xyz)
        return msc_fail(err, MSC_ENOMEM, "out of memory for the %ld triangles of the STL "
                        "data", c->ntri);
    for (long t = 0; t < c->ntri; t++) {
        const unsigned char *q = p + STL_HEADER + 4 + (size_t)t * STL_TRIANGLE + 12;
        for (int i = 0; i < 9; i++) {
            uint32_t bits = le32(q + 4 * i);
            float x;
            memcpy(&x, &bits, sizeof x);
            int rc = corner_check(x, t, err);
            if (rc)
                return rc;
            c->xyz[9 * (size_t)t + i] = x;
        }
    }
    return MSC_OK;
}

/* The next nonblank line's first token (*tok, *n; 0 at the end of the
 * data) and the rest of the line [*s, *e). */
static int next_keyword(msc_text *t, const char **s, const char **e, const char **tok,
                        size_t *n)
{
    if (!msc__text_nonblank(t, s, e))
        return 0;
    msc__text_token(s, *e, tok, n);
    return 1;
}

static int is(const char *tok, size_t n, const char *kw)
{
    return n == strlen(kw) && !strncasecmp(tok, kw, n);
}

static int fail_expected(const msc_text *t, const char *what, const char *tok, size_t n,
                         msc_err *err)
{
    char shown[40];
    msc__text_show(shown, sizeof shown, tok, n);
    return msc_fail(err, MSC_EINPUT, "STL line %ld: expected %s, found '%s'", t->line, what,
                    shown);
}

/* The next line is kw and nothing else. */
static int expect_line(msc_text *t, const char *kw, msc_err *err)
{
    const char *s, *e, *tok;
    size_t n;
    if (!next_keyword(t, &s, &e, &tok, &n))
        return msc_fail(err, MSC_EINPUT, "STL: the data ends where '%s' was expected", kw);
    if (!is(tok, n, kw))
        return fail_expected(t, kw, tok, n, err);
    if (msc__text_token(&s, e, &tok, &n))
        return fail_expected(t, "the end of the line", tok, n, err);
    return MSC_OK;
}

/* Exactly three finite numbers left in [s, e), into v. */
static int three_numbers(const msc_text *t, const char *s, const char *e, float *v,
                         msc_err *err)
{
    const char *tok;
    size_t n;
    for (int a = 0; a < 3; a++)
        if (!msc__text_token(&s, e, &tok, &n) ||
            msc__parse_float(tok, n, &v[a]) != MSC_NUM_OK)
            return msc_fail(err, MSC_EINPUT, "STL line %ld: expected three finite numbers",
                            t->line);
    if (msc__text_token(&s, e, &tok, &n))
        return fail_expected(t, "the end of the line after three numbers", tok, n, err);
    return MSC_OK;
}

static int add_triangle(corners *c, msc_err *err)
{
    if (c->ntri == c->cap) {
        long cap = c->cap ? 2 * c->cap : 64;
        float *x = realloc(c->xyz, 9 * (size_t)cap * sizeof *x);
        if (!x)
            return msc_fail(err, MSC_ENOMEM, "out of memory for the triangles of the STL "
                            "data");
        c->xyz = x;
        c->cap = cap;
    }
    c->ntri++;
    return MSC_OK;
}

/* One facet, after its "facet" keyword ([s, e): the rest of that line). */
static int ascii_facet(msc_text *t, const char *s, const char *e, corners *c, msc_err *err)
{
    const char *tok;
    size_t n;
    float normal[3]; /* checked, not used */
    if (!msc__text_token(&s, e, &tok, &n) || !is(tok, n, "normal"))
        return msc_fail(err, MSC_EINPUT, "STL line %ld: expected 'facet normal nx ny nz'",
                        t->line);
    int rc = three_numbers(t, s, e, normal, err);
    if (!rc && !next_keyword(t, &s, &e, &tok, &n))
        return msc_fail(err, MSC_EINPUT, "STL: the data ends inside a facet");
    if (!rc && (!is(tok, n, "outer") || !msc__text_token(&s, e, &tok, &n) ||
                !is(tok, n, "loop") || msc__text_token(&s, e, &tok, &n)))
        return msc_fail(err, MSC_EINPUT, "STL line %ld: expected 'outer loop'", t->line);
    if (!rc)
        rc = add_triangle(c, err);
    for (int i = 0; !rc && i < 4; i++) {
        if (!next_keyword(t, &s, &e, &tok, &n))
            return msc_fail(err, MSC_EINPUT, "STL: the data ends inside a facet");
        if (i == 3 && is(tok, n, "vertex"))
            return msc_fail(err, MSC_EINPUT, "STL line %ld: a facet with more than 3 "
                            "corners; STL facets are triangles", t->line);
        if (i == 3)
            break;
        if (!is(tok, n, "vertex"))
            return fail_expected(t, "'vertex x y z' (a facet has 3)", tok, n, err);
        float *v = c->xyz + 9 * (size_t)(c->ntri - 1) + 3 * (size_t)i;
        rc = three_numbers(t, s, e, v, err);
        for (int a = 0; !rc && a < 3; a++)
            rc = corner_check(v[a], c->ntri - 1, err);
    }
    if (!rc && (!is(tok, n, "endloop") || msc__text_token(&s, e, &tok, &n)))
        return fail_expected(t, "'endloop'", tok, n, err);
    return rc ? rc : expect_line(t, "endfacet", err);
}

/* solid [name], facets, endsolid [name]; more solids may follow. */
static int ascii_corners(const char *buf, size_t len, corners *c, msc_err *err)
{
    msc_text t = {buf, buf + len, 0};
    const char *s, *e, *tok;
    size_t n;
    if (!next_keyword(&t, &s, &e, &tok, &n) || !is(tok, n, "solid"))
        return msc_fail(err, MSC_EINPUT, "STL line %ld: expected 'solid' (ASCII STL) or a "
                        "binary STL of 84 + 50 x (its triangle count) bytes", t.line);
    int rc = MSC_OK;
    while (!rc) {
        if (!next_keyword(&t, &s, &e, &tok, &n))
            return msc_fail(err, MSC_EINPUT, "STL: the data ends without 'endsolid'");
        if (is(tok, n, "facet"))
            rc = ascii_facet(&t, s, e, c, err);
        else if (!is(tok, n, "endsolid"))
            rc = fail_expected(&t, "'facet' or 'endsolid'", tok, n, err);
        else if (!next_keyword(&t, &s, &e, &tok, &n))
            return MSC_OK;
        else if (!is(tok, n, "solid"))
            rc = fail_expected(&t, "'solid' or the end of the data after 'endsolid'", tok,
                               n, err);
    }
    return rc;
}

/* The triangles as binary STL, for OpenMesh: plan->text. */
static int write_binary(const corners *c, msc_read_plan *plan, msc_err *err)
{
    size_t len = STL_HEADER + 4 + (size_t)c->ntri * STL_TRIANGLE;
    unsigned char *b = calloc(len, 1);
    if (!b)
        return msc_fail(err, MSC_ENOMEM, "out of memory for the %ld triangles of the STL "
                        "data", c->ntri);
    put_le32(b + STL_HEADER, (uint32_t)c->ntri);
    for (long t = 0; t < c->ntri; t++)
        for (int i = 0; i < 9; i++) {
            uint32_t bits;
            memcpy(&bits, c->xyz + 9 * (size_t)t + i, sizeof bits);
            put_le32(b + STL_HEADER + 4 + (size_t)t * STL_TRIANGLE + 12 + 4 * i, bits);
        }
    plan->text = (char *)b;
    return msc__plan_segment(plan, plan->text, len, err);
}

int msc__plan_stl(const char *buf, size_t len, int max_vertices, msc_read_plan *plan,
                  msc_err *err)
{
    msc__plan_init(plan, MSC_FORMAT_STL);
    corners c = {0};
    int binary = msc__stl_is_binary(buf, len);
    /* text has no NUL bytes: this is binary STL whose count is wrong */
    if (!binary && len >= STL_HEADER + 4 && memchr(buf, 0, len))
        return msc_fail(err, MSC_EINPUT, "binary STL: its count of %lu triangles needs "
                        "%llu bytes, but the data has %zu (truncated, or not STL)",
                        (unsigned long)le32((const unsigned char *)buf + STL_HEADER),
                        (unsigned long long)le32((const unsigned char *)buf + STL_HEADER) *
                            STL_TRIANGLE + STL_HEADER + 4, len);
    int rc = binary ? binary_corners(buf, len, &c, err) : ascii_corners(buf, len, &c, err);
    if (!rc && c.ntri > 0x7fffffffL / 3)
        rc = msc_fail(err, MSC_ELIMIT, "the STL data has %ld triangles; at most %d are "
                      "supported", c.ntri, 0x7fffffff / 3);
    if (!rc)
        rc = plan_corners(&c, max_vertices, plan, err);
    if (!rc)
        rc = binary ? msc__plan_segment(plan, buf, len, err) : write_binary(&c, plan, err);
    free(c.xyz);
    return rc;
}
