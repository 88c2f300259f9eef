/* Marching tetrahedra on a regular grid (Kuhn subdivision of each cube).
 * Chosen over marching cubes because the tetrahedral case table is two
 * lines and has no ambiguous faces, so the output is manifold by
 * construction; its triangles are poor (slivers near grid points), which
 * the remeshing that follows (synth_edit.c) does not mind. */
#include "synth/synth_polygonize.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct poly {
    int n[3];
    double lo[3], h;
    const double *val;
    /* grid edge (as lo*np + hi + 1) -> vertex, open addressing */
    uint64_t *key;
    int *id;
    size_t cap;
    double *xyz;
    int nv, capv;
    int *tri;
    int nf, capf;
} poly;

static void point(const poly *g, uint64_t idx, double p[3])
{
    uint64_t i = idx % (uint64_t)g->n[0], j = idx / (uint64_t)g->n[0] % (uint64_t)g->n[1];
    uint64_t k = idx / ((uint64_t)g->n[0] * (uint64_t)g->n[1]);
    p[0] = g->lo[0] + g->h * (double)i;
    p[1] = g->lo[1] + g->h * (double)j;
    p[2] = g->lo[2] + g->h * (double)k;
}

static uint64_t hash(uint64_t x)
{
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return x;
}

static int rehash(poly *g)
{
    size_t cap = g->cap ? 2 * g->cap : 1 << 16;
    uint64_t *key = calloc(cap, sizeof *key);
    int *id = malloc(cap * sizeof *id);
    if (!key || !id) {
        free(key);
        free(id);
        return -1;
    }
    for (size_t s = 0; s < g->cap; s++) {
        if (!g->key[s])
            continue;
        size_t t = hash(g->key[s]) & (cap - 1);
        while (key[t])
            t = (t + 1) & (cap - 1);
        key[t] = g->key[s];
        id[t] = g->id[s];
    }
    free(g->key);
    free(g->id);
    g->key = key;
    g->id = id;
    g->cap = cap;
    return 0;
}

/* Doubles the capacity *cap of array *p of items of `item` bytes. */
static int grow(void **p, int *cap, size_t item)
{
    int n = *cap ? 2 * *cap : 4096;
    void *q = realloc(*p, (size_t)n * item);
    if (!q)
        return -1;
    *p = q;
    *cap = n;
    return 0;
}

/* The vertex on grid edge (a, b), whose values have opposite signs;
 * -1 if out of memory. */
static int edge_vertex(poly *g, uint64_t a, uint64_t b)
{
    if (a > b) {
        uint64_t t = a;
        a = b;
        b = t;
    }
    uint64_t np = (uint64_t)g->n[0] * (uint64_t)g->n[1] * (uint64_t)g->n[2];
    uint64_t k = a * np + b + 1;
    if (2 * ((size_t)g->nv + 1) > g->cap && rehash(g))
        return -1;
    size_t s = hash(k) & (g->cap - 1);
    while (g->key[s]) {
        if (g->key[s] == k)
            return g->id[s];
        s = (s + 1) & (g->cap - 1);
    }
    if (g->nv == g->capv && grow((void **)&g->xyz, &g->capv, 3 * sizeof *g->xyz))
        return -1;
    double pa[3], pb[3], fa = g->val[a], fb = g->val[b];
    point(g, a, pa);
    point(g, b, pb);
    /* Kept off the grid points so that no triangle is exactly degenerate. */
    double t = fa / (fa - fb);
    t = t < 0.01 ? 0.01 : t > 0.99 ? 0.99 : t;
    for (int i = 0; i < 3; i++)
        g->xyz[3 * (size_t)g->nv + i] = pa[i] + t * (pb[i] - pa[i]);
    g->key[s] = k;
    g->id[s] = g->nv;
    return g->nv++;
}

/* Appends triangle (a, b, c) facing along dir. */
static int emit(poly *g, int a, int b, int c, const double dir[3])
{
    if (a < 0 || b < 0 || c < 0)
        return -1;
    if (g->nf == g->capf && grow((void **)&g->tri, &g->capf, 3 * sizeof *g->tri))
        return -1;
    const double *p = g->xyz + 3 * (size_t)a, *q = g->xyz + 3 * (size_t)b, *r = g->xyz + 3 * (size_t)c;
    double u[3], v[3];
    for (int i = 0; i < 3; i++) {
        u[i] = q[i] - p[i];
        v[i] = r[i] - p[i];
    }
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    int *t = g->tri + 3 * (size_t)g->nf++;
    t[0] = a;
    if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] >= 0) {
        t[1] = b;
        t[2] = c;
    } else {
        t[1] = c;
        t[2] = b;
    }
    return 0;
}

static int tetrahedron(poly *g, const uint64_t v[4])
{
    int in[4], out[4], ni = 0, no = 0;
    for (int i = 0; i < 4; i++) {
        if (g->val[v[i]] < 0)
            in[ni++] = i;
        else
            out[no++] = i;
    }
    if (ni == 0 || no == 0)
        return 0;
    /* Outward: from the inside corners' centroid to the outside ones'. */
    double dir[3] = {0, 0, 0}, p[3];
    for (int i = 0; i < ni; i++) {
        point(g, v[in[i]], p);
        for (int k = 0; k < 3; k++)
            dir[k] -= p[k] / ni;
    }
    for (int i = 0; i < no; i++) {
        point(g, v[out[i]], p);
        for (int k = 0; k < 3; k++)
            dir[k] += p[k] / no;
    }
    if (ni == 2) {
        int e0 = edge_vertex(g, v[in[0]], v[out[0]]), e1 = edge_vertex(g, v[in[0]], v[out[1]]);
        int e2 = edge_vertex(g, v[in[1]], v[out[1]]), e3 = edge_vertex(g, v[in[1]], v[out[0]]);
        return emit(g, e0, e1, e2, dir) || emit(g, e0, e2, e3, dir) ? -1 : 0;
    }
    const int *lone = ni == 1 ? in : out, *rest = ni == 1 ? out : in;
    int e0 = edge_vertex(g, v[lone[0]], v[rest[0]]), e1 = edge_vertex(g, v[lone[0]], v[rest[1]]);
    int e2 = edge_vertex(g, v[lone[0]], v[rest[2]]);
    return emit(g, e0, e1, e2, dir);
}

/* Cells of BLOCK^3 grid cubes are classified first from one sample at a
 * corner: f changes by at most LIPSCHITZ per unit length (capsule distances
 * change by 1, their taper adds less than 0.25), so if that sample is farther
 * from zero than the cell's diagonal allows, the whole cell has its sign and
 * only that sign is stored. Every sign change then lies in a cell sampled
 * exactly, so the surface is as with a full sampling, at the cost of the
 * cells near it (a few times less work than the full grid). */
#define BLOCK 4
#define LIPSCHITZ 1.5

static int sample(double (*f)(void *ctx, const double p[3]), void *ctx, const poly *g,
                  double *val)
{
    size_t np = (size_t)g->n[0] * (size_t)g->n[1] * (size_t)g->n[2];
    unsigned char *exact = calloc(np, 1);
    if (!exact)
        return -1;
    double thr = LIPSCHITZ * BLOCK * g->h * sqrt(3.0);
    int nc[3];
    for (int k = 0; k < 3; k++)
        nc[k] = (g->n[k] - 2) / BLOCK + 1;
    for (int K = 0; K < nc[2]; K++)
        for (int J = 0; J < nc[1]; J++)
            for (int I = 0; I < nc[0]; I++) {
                int c0[3] = {I * BLOCK, J * BLOCK, K * BLOCK}, c1[3];
                for (int k = 0; k < 3; k++)
                    c1[k] = c0[k] + BLOCK < g->n[k] - 1 ? c0[k] + BLOCK : g->n[k] - 1;
                size_t corner = (size_t)c0[0] + (size_t)g->n[0] * ((size_t)c0[1] + (size_t)g->n[1] * (size_t)c0[2]);
                double p[3], fc;
                point(g, corner, p);
                fc = exact[corner] ? val[corner] : f(ctx, p);
                int skip = fabs(fc) > thr;
                for (int k = c0[2]; k <= c1[2]; k++)
                    for (int j = c0[1]; j <= c1[1]; j++)
                        for (int i = c0[0]; i <= c1[0]; i++) {
                            size_t idx = (size_t)i + (size_t)g->n[0] * ((size_t)j + (size_t)g->n[1] * (size_t)k);
                            if (exact[idx])
                                continue;
                            if (skip) {
                                val[idx] = fc > 0 ? thr : -thr;
                            } else if (idx == corner) {
                                val[idx] = fc;
                                exact[idx] = 1;
                            } else {
                                point(g, idx, p);
                                val[idx] = f(ctx, p);
                                exact[idx] = 1;
                            }
                        }
            }
    free(exact);
    return 0;
}

int synth_polygonize(double (*f)(void *ctx, const double p[3]), void *ctx,
                     const double lo[3], const double hi[3], double h,
                     double **xyz, int *nv, int **tri, int *nf)
{
    poly g;
    memset(&g, 0, sizeof g);
    g.h = h;
    size_t np = 1;
    for (int k = 0; k < 3; k++) {
        g.lo[k] = lo[k];
        g.n[k] = (int)ceil((hi[k] - lo[k]) / h) + 1;
        np *= (size_t)g.n[k];
    }
    double *val = malloc(np * sizeof *val);
    if (!val || sample(f, ctx, &g, val)) {
        free(val);
        return -1;
    }
    g.val = val;
    int rc = rehash(&g);
    const uint64_t nx = (uint64_t)g.n[0], nxy = nx * (uint64_t)g.n[1];
    for (int k = 0; k + 1 < g.n[2] && !rc; k++)
        for (int j = 0; j + 1 < g.n[1] && !rc; j++)
            for (int i = 0; i + 1 < g.n[0] && !rc; i++) {
                uint64_t c[8];
                int neg = 0;
                for (int b = 0; b < 8; b++) {
                    c[b] = (uint64_t)(i + (b & 1)) + nx * (uint64_t)(j + ((b >> 1) & 1)) +
                           nxy * (uint64_t)(k + ((b >> 2) & 1));
                    neg += val[c[b]] < 0;
                }
                if (neg == 0 || neg == 8)
                    continue;
                /* The six tetrahedra 0 - e_a - e_a+e_b - 7 over the axis orders. */
                static const int order[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
                for (int t = 0; t < 6 && !rc; t++) {
                    int b1 = 1 << order[t][0], b2 = b1 | 1 << order[t][1];
                    uint64_t v[4] = {c[0], c[b1], c[b2], c[7]};
                    rc = tetrahedron(&g, v);
                }
            }
    free(val);
    free(g.key);
    free(g.id);
    if (rc) {
        free(g.xyz);
        free(g.tri);
        return -1;
    }
    *xyz = g.xyz;
    *nv = g.nv;
    *tri = g.tri;
    *nf = g.nf;
    return 0;
}
