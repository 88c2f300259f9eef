/* Registered meshes (`msc-client fetch --format registered`): every shape
 * on the reference's connectivity, with per-vertex stretch and per-triangle
 * folds (msc_client.h; definitions in docs/cli.md). */
#include "msc_client.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

uint32_t msc_registered_reference(const Msc__Result *r)
{
    size_t M = r->n_shapes;
    double *total = calloc(M + 1, sizeof *total);
    if (!total)
        return 0;
    for (size_t p = 0; p < r->n_pairs; p++) { /* indices checked with r */
        total[r->pairs[p]->from] += r->pairs[p]->distortion;
        total[r->pairs[p]->to] += r->pairs[p]->distortion;
    }
    uint32_t ref = 0;
    for (size_t k = 1; k < M; k++)
        if (total[k] < total[ref])
            ref = (uint32_t)k;
    free(total);
    return ref;
}

static void sub(const double *a, const double *b, double *o)
{
    for (int i = 0; i < 3; i++)
        o[i] = a[i] - b[i];
}

static void cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* Triangle t of g in its outward winding (g->reversed), as vertex ids. */
static void outward(const Msc__GeometryResponse *g, size_t t, uint32_t v[3])
{
    int rev = g->has_reversed && g->reversed.data[t];
    v[0] = g->triangles[3 * t];
    v[1] = g->triangles[3 * t + (rev ? 2 : 1)];
    v[2] = g->triangles[3 * t + (rev ? 1 : 2)];
}

/* nv*3 area-weighted outward vertex normals of g. */
static double *vertex_normals(const Msc__GeometryResponse *g)
{
    size_t nv = g->n_xyz / 3, nf = g->n_triangles / 3;
    double *n = calloc(nv * 3 + 1, sizeof *n);
    for (size_t t = 0; n && t < nf; t++) {
        uint32_t v[3];
        double e1[3], e2[3], c[3];
        outward(g, t, v);
        sub(g->xyz + 3 * (size_t)v[1], g->xyz + 3 * (size_t)v[0], e1);
        sub(g->xyz + 3 * (size_t)v[2], g->xyz + 3 * (size_t)v[0], e2);
        cross(e1, e2, c);
        for (int i = 0; i < 3; i++)
            for (int d = 0; d < 3; d++)
                n[3 * (size_t)v[i] + d] += c[d];
    }
    return n;
}

void msc_registered_free(msc_registered *r)
{
    free(r->xyz);
    free(r->stretch);
    free(r->triangles);
    free(r->folded);
    memset(r, 0, sizeof *r);
}

/* Stretch: per reference vertex, the sum of its triangles' edge lengths
 * (each edge once per triangle) on the shape over the same on the
 * reference. */
static void stretch(const Msc__GeometryResponse *gref, const double *x,
                    msc_registered *out, double *on_shape, double *on_ref)
{
    for (size_t t = 0; t < out->nf; t++)
        for (int c = 0; c < 3; c++) {
            uint32_t a = gref->triangles[3 * t + c],
                     b = gref->triangles[3 * t + (c + 1) % 3];
            double d[3];
            sub(x + 3 * (size_t)a, x + 3 * (size_t)b, d);
            double ls = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            sub(gref->xyz + 3 * (size_t)a, gref->xyz + 3 * (size_t)b, d);
            double lr = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            on_shape[a] += ls;
            on_shape[b] += ls;
            on_ref[a] += lr;
            on_ref[b] += lr;
        }
    for (size_t v = 0; v < out->nv; v++)
        out->stretch[v] = on_ref[v] > 0 ? (float)(on_shape[v] / on_ref[v]) : -1.0f;
}

int msc_registered_build(const Msc__GeometryResponse *gref,
                         const Msc__GeometryResponse *gk, const uint32_t *map,
                         msc_registered *out, msc_client_err *err)
{
    memset(out, 0, sizeof *out);
    out->nv = gref->n_xyz / 3;
    out->nf = gref->n_triangles / 3;
    int wound = gref->has_reversed && gk->has_reversed;
    double *x = malloc(out->nv * 3 * sizeof *x + 1);
    double *acc = calloc(out->nv * 2 + 1, sizeof *acc);
    double *nk = wound ? vertex_normals(gk) : NULL;
    out->xyz = malloc(out->nv * 3 * sizeof *out->xyz + 1);
    out->stretch = malloc(out->nv * sizeof *out->stretch + 1);
    out->triangles = malloc(out->nf * 3 * sizeof *out->triangles + 1);
    out->folded = wound ? malloc(out->nf + 1) : NULL;
    if (!x || !acc || (wound && (!nk || !out->folded)) || !out->xyz ||
        !out->stretch || !out->triangles) {
        free(x);
        free(acc);
        free(nk);
        msc_registered_free(out);
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "out of memory for "
                               "%zu vertices", out->nv);
    }
    for (size_t v = 0; v < out->nv; v++) {
        uint32_t u = map ? map[v] : (uint32_t)v;
        for (int d = 0; d < 3; d++) {
            x[3 * v + d] = gk->xyz[3 * (size_t)u + d];
            out->xyz[3 * v + d] = (float)x[3 * v + d];
        }
    }
    stretch(gref, x, out, acc, acc + out->nv);
    for (size_t t = 0; t < out->nf; t++) {
        uint32_t v[3];
        outward(gref, t, v);
        memcpy(out->triangles + 3 * t, v, sizeof v);
        if (!wound)
            continue;
        uint32_t u[3];
        for (int c = 0; c < 3; c++)
            u[c] = map ? map[v[c]] : v[c];
        if (u[0] == u[1] || u[1] == u[2] || u[0] == u[2]) {
            out->folded[t] = 2;
            out->n_collapsed++;
            continue;
        }
        double e1[3], e2[3], n[3], s = 0;
        sub(x + 3 * (size_t)v[1], x + 3 * (size_t)v[0], e1);
        sub(x + 3 * (size_t)v[2], x + 3 * (size_t)v[0], e2);
        cross(e1, e2, n);
        for (int c = 0; c < 3; c++)
            for (int d = 0; d < 3; d++)
                s += n[d] * nk[3 * (size_t)u[c] + d];
        out->folded[t] = s < 0;
        out->n_folded += s < 0;
    }
    free(x);
    free(acc);
    free(nk);
    return MSC_CLIENT_OK;
}

static void put_le32(uint8_t *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (uint8_t)(v >> (8 * i));
}

static void put_float(uint8_t *b, float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    put_le32(b, u);
}

int msc_registered_write_ply(FILE *f, const msc_registered *r,
                             msc_client_err *err)
{
    int bad = fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment "
                         "registered by msc-client\nelement vertex %zu\n"
                         "property float x\nproperty float y\nproperty "
                         "float z\nproperty float stretch\nelement face "
                         "%zu\nproperty list uchar int vertex_indices\n%s"
                         "end_header\n",
                      r->nv, r->nf,
                      r->folded ? "property uchar folded\n" : "") < 0;
    uint8_t rec[16];
    for (size_t v = 0; !bad && v < r->nv; v++) {
        for (int k = 0; k < 3; k++)
            put_float(rec + 4 * k, r->xyz[3 * v + k]);
        put_float(rec + 12, r->stretch[v]);
        bad = fwrite(rec, 1, 16, f) != 16;
    }
    for (size_t t = 0; !bad && t < r->nf; t++) {
        rec[0] = 3;
        for (int k = 0; k < 3; k++)
            put_le32(rec + 1 + 4 * k, r->triangles[3 * t + k]);
        if (r->folded)
            rec[13] = r->folded[t];
        size_t n = r->folded ? 14 : 13;
        bad = fwrite(rec, 1, n, f) != n;
    }
    if (bad)
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "cannot write the PLY output");
    return MSC_CLIENT_OK;
}
