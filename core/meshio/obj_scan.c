/* OBJ guard: checks the vertex and face lines OpenMesh will read, resolves
 * face indices as OpenMesh does (1-based, negative = relative) and plans the
 * read without the mtllib lines.
 *
 * OpenMesh's OBJ reader silently skips a "v" line it cannot parse (shifting
 * every later index), drops faces with bad indices, and opens any file an
 * mtllib line names, relative to the working directory; "mtllib /dev/zero"
 * reads forever. Materials are not needed here, so those lines are cut. */
#include "meshio/mesh_read.h"

#include <stdlib.h>
#include <string.h>

/* Next line OpenMesh looks at, with its first token: OpenMesh trims
 * " \t\r\n" from both ends and skips empty lines, '#' lines and lines that
 * still start with other white space. [*ls, *le) is the whole line with its
 * '\n', for cutting. */
static int obj_line(msc_text *t, const char **s, const char **e, const char **kw,
                    size_t *kn, const char **ls, const char **le)
{
    while (msc__text_line(t, s, e)) {
        *ls = *s;
        *le = t->p;
        while (*s < *e && (**s == ' ' || **s == '\t' || **s == '\r'))
            (*s)++;
        if (*s == *e || **s == '#' || **s == '\v' || **s == '\f')
            continue;
        msc__text_token(s, *e, kw, kn);
        return 1;
    }
    return 0;
}

static int keyword_is(const char *kw, size_t kn, const char *lit)
{
    return kn == strlen(lit) && memcmp(kw, lit, kn) == 0;
}

/* Pass 1, as OpenMesh's: vertices (and texture coordinates, whose failure
 * makes OpenMesh give up); cuts mtllib lines out of what OpenMesh reads. */
static int obj_vertices(const char *buf, size_t len, int max_vertices,
                        msc_read_plan *plan, msc_err *err)
{
    msc_text t = {buf, buf + len, 0};
    const char *s, *e, *kw, *ls, *le, *tok, *keep = buf;
    size_t kn, n;
    int rc;
    while (obj_line(&t, &s, &e, &kw, &kn, &ls, &le)) {
        if (keyword_is(kw, kn, "mtllib")) {
            if ((rc = msc__plan_segment(plan, keep, (size_t)(ls - keep), err)))
                return rc;
            keep = le;
        } else if (keyword_is(kw, kn, "v")) {
            for (int i = 0; i < 3; i++) {
                if (!msc__text_token(&s, e, &tok, &n))
                    return msc_fail(err, MSC_EINPUT, "line %ld: vertex %ld needs three "
                                    "coordinates", t.line, plan->nv);
                if ((rc = msc__text_coord(tok, n, t.line, plan->nv, err)))
                    return rc;
            }
            if (++plan->nv > max_vertices)
                return msc__fail_too_many_vertices(err, plan->nv, max_vertices);
        } else if (keyword_is(kw, kn, "vt")) {
            float u;
            for (int i = 0; i < 2; i++)
                if (!msc__text_token(&s, e, &tok, &n) ||
                    msc__parse_float(tok, n, &u) != MSC_NUM_OK)
                    return msc_fail(err, MSC_EINPUT, "line %ld: a texture coordinate "
                                    "('vt') needs two finite numbers", t.line);
        }
    }
    return msc__plan_segment(plan, keep, (size_t)(buf + len - keep), err);
}

/* One "i", "i/t", "i//n" or "i/t/n" face corner; *idx is 0-based. */
static int obj_corner(const char *tok, size_t n, long line, long face, long seen,
                      long nv, long *idx, msc_err *err)
{
    char shown[40];
    long long v = 0, other;
    size_t start = 0;
    int part = 0, rc;
    for (size_t i = 0; i <= n; i++) {
        if (i < n && tok[i] != '/')
            continue;
        if (part == 0) {
            if ((rc = msc__text_int(tok, i, line, &v, err)))
                return rc;
        } else if (part > 2) {
            msc__text_show(shown, sizeof shown, tok, n);
            return msc_fail(err, MSC_EINPUT, "line %ld: face corner '%s' has more than "
                            "three parts", line, shown);
        } else if (i > start && (rc = msc__text_int(tok + start, i - start, line, &other, err))) {
            return rc;
        }
        part++;
        start = i + 1;
    }
    /* OpenMesh resolves negative indices against the vertices read so far. */
    long long value = v < 0 ? seen + v + 1 : v;
    if (v == 0 || value < 1 || value > nv) {
        msc__text_show(shown, sizeof shown, tok, n);
        return msc_fail(err, MSC_EINPUT, "line %ld: face %ld: index '%s' is out of range: the "
                        "file has %ld vertices (OBJ indices run from 1, or from -1 backwards)",
                        line, face, shown, nv);
    }
    *idx = (long)(value - 1);
    return MSC_OK;
}

/* Pass 2, as OpenMesh's: faces, with repeated corners removed (keeping the
 * first) and only those left with three or more corners handed over. */
static int obj_faces(const char *buf, size_t len, long *idx, msc_read_plan *plan,
                     msc_err *err)
{
    msc_text t = {buf, buf + len, 0};
    const char *s, *e, *kw, *ls, *le, *tok;
    size_t kn, n;
    long seen = 0, face = 0;
    int rc;
    while (obj_line(&t, &s, &e, &kw, &kn, &ls, &le)) {
        if (keyword_is(kw, kn, "v"))
            seen++;
        if (!keyword_is(kw, kn, "f"))
            continue;
        long k = 0, corners = 0, c = 0;
        while (msc__text_token(&s, e, &tok, &n)) {
            /* Bound the corners, not the distinct ones: OpenMesh's
             * duplicate removal is quadratic in them. */
            if (++corners > MSC_MAX_POLYGON) {
                msc__check_face_size(corners, face, err);
                msc_err_prefix(err, "line %ld", t.line);
                return MSC_EINPUT;
            }
            if ((rc = obj_corner(tok, n, t.line, face, seen, plan->nv, &c, err)))
                return rc;
            long j = 0;
            while (j < k && idx[j] != c)
                j++;
            if (j == k)
                idx[k++] = c;
        }
        if (k > 2)
            msc__plan_face(plan, k, idx);
        face++;
    }
    return MSC_OK;
}

int msc__plan_obj(const char *buf, size_t len, int max_vertices, msc_read_plan *plan,
                  msc_err *err)
{
    long *idx;
    int rc;
    msc__plan_init(plan, MSC_FORMAT_OBJ);
    if ((rc = obj_vertices(buf, len, max_vertices, plan, err)))
        return rc;
    if (!(idx = malloc(MSC_MAX_POLYGON * sizeof *idx)))
        return msc_fail(err, MSC_ENOMEM, "out of memory checking the OBJ data");
    rc = obj_faces(buf, len, idx, plan, err);
    free(idx);
    return rc ? rc : msc__plan_finish(plan, err);
}
