/* The fold judge's coarse triangulation (coarse_mesh.h). */
#include "vertexmap/coarse_mesh.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh_adjacency.h"
#include "msc/geodesic.h"
#include "util/vec3.h"

/* Seeds at least r apart, every vertex within r of one, number about
 * SEED_DENSITY A / r^2 on a surface of area A (hexagonal packing would be
 * 1.15; balls along a mesh's edges pack looser). */
#define SEED_DENSITY 0.56

typedef struct seeding {
    const msc_mesh *m;
    const msc_adjacency *g;
    double r2;            /* the spacing, squared */
    unsigned char *taken; /* nv: a seed is within r */
    int *stamp, *queue;   /* nv each: the current ball's visits */
} seeding;

static double dist2(const double *a, const double *b)
{
    double d[3];
    sub3(a, b, d);
    return dot3(d, d);
}

/* Marks every vertex within r of seed s that is reached from s without
 * leaving the ball (the ball's part of the surface s is on). */
static void take_ball(seeding *sd, int s)
{
    const double *c = sd->m->xyz + 3 * (size_t)s;
    int head = 0, tail = 0;
    sd->queue[tail++] = s;
    sd->stamp[s] = s;
    while (head < tail) {
        int v = sd->queue[head++];
        sd->taken[v] = 1;
        for (int i = sd->g->start[v]; i < sd->g->start[v + 1]; i++) {
            int w = sd->g->nbr[i];
            if (sd->stamp[w] != s &&
                dist2(sd->m->xyz + 3 * (size_t)w, c) < sd->r2) {
                sd->stamp[w] = s;
                sd->queue[tail++] = w;
            }
        }
    }
}

/* The seeds (is_seed[v] = 1), keep's first: *n of them. */
static void place_seeds(seeding *sd, int target, const int *keep, int nkeep,
                        unsigned char *is_seed, int *n)
{
    const msc_mesh *m = sd->m;
    double r = sqrt(SEED_DENSITY * msc_mesh_area(m) / (target > 0 ? target : 1));
    sd->r2 = r * r;
    *n = 0;
    for (int v = 0; v < m->nv; v++)
        sd->stamp[v] = -1;
    for (int i = 0; i < nkeep; i++)
        if (!is_seed[keep[i]]) {
            is_seed[keep[i]] = 1;
            ++*n;
            take_ball(sd, keep[i]);
        }
    for (int v = 0; v < m->nv; v++)
        if (!sd->taken[v] && sd->g->start[v + 1] > sd->g->start[v]) {
            is_seed[v] = 1;
            ++*n;
            take_ball(sd, v);
        }
}

/* label[v]: the seed whose region v is in, -1 for none: the seed its
 * shortest path from dist's sources comes from (the neighbour it is
 * reached through has a smaller distance, so the chain ends at a seed). */
static void label_regions(const msc_mesh *m, const msc_adjacency *g,
                          const unsigned char *is_seed, const double *dist,
                          int *label, int *pred)
{
    for (int v = 0; v < m->nv; v++) {
        label[v] = is_seed[v] ? v : -2; /* -2: not yet known */
        pred[v] = -1;
        double best = INFINITY;
        for (int i = g->start[v]; !is_seed[v] && i < g->start[v + 1]; i++) {
            int u = g->nbr[i];
            double d = dist[u] + sqrt(dist2(m->xyz + 3 * (size_t)u,
                                            m->xyz + 3 * (size_t)v));
            if (dist[u] < dist[v] && d < best) {
                best = d;
                pred[v] = u;
            }
        }
    }
    for (int v = 0; v < m->nv; v++) {
        int u = v;
        while (label[u] == -2 && pred[u] >= 0)
            u = pred[u];
        int l = label[u] == -2 ? -1 : label[u];
        for (u = v; label[u] == -2; u = pred[u] >= 0 ? pred[u] : u)
            label[u] = l;
    }
}

static int cmp_triple(const void *x, const void *y)
{
    const int *a = x, *b = y;
    for (int i = 0; i < 4; i++)
        if (a[i] != b[i])
            return (a[i] > b[i]) - (a[i] < b[i]);
    return 0;
}

/* out->tri from m's triangles with three labels: the triangles of their
 * seeds (renumbered by at), each set of three seeds once (the first
 * triangle of m that gives it decides its winding). */
static int dual_triangles(const msc_mesh *m, const int *label, const int *at,
                          msc_mesh *out, msc_err *err)
{
    /* rows: three sorted seeds, then the triangle's index */
    int *rows = malloc((size_t)(m->nf ? m->nf : 1) * 4 * sizeof *rows);
    out->tri = malloc((size_t)(m->nf ? m->nf : 1) * 3 * sizeof *out->tri);
    if (!rows || !out->tri) {
        free(rows);
        return msc_fail(err, MSC_ENOMEM, "coarse mesh: out of memory for %d "
                        "triangles", m->nf);
    }
    int n = 0;
    for (int f = 0; f < m->nf; f++) {
        const int *t = m->tri + 3 * (size_t)f;
        int a = label[t[0]], b = label[t[1]], c = label[t[2]];
        if (a < 0 || b < 0 || c < 0 || a == b || b == c || a == c)
            continue;
        int lo = a < b ? (a < c ? a : c) : (b < c ? b : c);
        int hi = a > b ? (a > c ? a : c) : (b > c ? b : c);
        int *r = rows + 4 * (size_t)n++;
        r[0] = lo;
        r[1] = a + b + c - lo - hi;
        r[2] = hi;
        r[3] = f;
    }
    qsort(rows, (size_t)n, 4 * sizeof *rows, cmp_triple);
    out->nf = 0;
    for (int i = 0; i < n; i++) {
        const int *r = rows + 4 * (size_t)i;
        if (i > 0 && !memcmp(r, r - 4, 3 * sizeof *r))
            continue;
        const int *t = m->tri + 3 * (size_t)r[3];
        int *o = out->tri + 3 * (size_t)out->nf++;
        for (int c = 0; c < 3; c++)
            o[c] = at[label[t[c]]];
    }
    free(rows);
    return MSC_OK;
}

int msc_coarse_mesh(const msc_mesh *m, int target, const int *keep, int nkeep,
                    msc_mesh *out, int **orig, msc_err *err)
{
    memset(out, 0, sizeof *out);
    *orig = NULL;
    for (int i = 0; i < nkeep; i++)
        if (keep[i] < 0 || keep[i] >= m->nv)
            return msc_fail(err, MSC_EINPUT, "coarse mesh: vertex %d kept, "
                            "outside 0..%d", keep[i], m->nv - 1);
    msc_adjacency g = {0};
    seeding sd = {.m = m, .g = &g};
    unsigned char *is_seed = calloc((size_t)m->nv + 1, 1);
    sd.taken = calloc((size_t)m->nv + 1, 1);
    sd.stamp = malloc(((size_t)m->nv + 1) * sizeof *sd.stamp);
    sd.queue = malloc(((size_t)m->nv + 1) * sizeof *sd.queue);
    double *dist = malloc(((size_t)m->nv + 1) * sizeof *dist);
    int *seeds = NULL, *at = NULL;
    int rc = msc_adjacency_build(m, &g, err);
    if (!rc && (!is_seed || !sd.taken || !sd.stamp || !sd.queue || !dist))
        rc = msc_fail(err, MSC_ENOMEM, "coarse mesh: out of memory for %d "
                      "vertices", m->nv);
    int n = 0;
    if (!rc) {
        place_seeds(&sd, target, keep, nkeep, is_seed, &n);
        seeds = malloc((size_t)(n ? n : 1) * sizeof *seeds);
        at = malloc((size_t)m->nv * sizeof *at);
        *orig = malloc((size_t)(n ? n : 1) * sizeof **orig);
        out->xyz = malloc((size_t)(n ? n : 1) * 3 * sizeof *out->xyz);
        if (!seeds || !at || !*orig || !out->xyz)
            rc = msc_fail(err, MSC_ENOMEM, "coarse mesh: out of memory for "
                          "%d seeds", n);
    }
    msc_geodesic *geo = NULL;
    if (!rc) {
        for (int v = 0, i = 0; v < m->nv; v++) {
            at[v] = is_seed[v] ? i : -1;
            if (is_seed[v]) {
                seeds[i] = v;
                (*orig)[i] = v;
                memcpy(out->xyz + 3 * (size_t)i, m->xyz + 3 * (size_t)v,
                       3 * sizeof *out->xyz);
                i++;
            }
        }
        out->nv = n;
        geo = msc_geodesic_new(m, MSC_GEODESIC_DIJKSTRA, err);
        rc = geo ? msc_geodesic_distances(geo, seeds, n, dist, err)
                 : err ? err->code : MSC_EINTERNAL;
    }
    if (!rc) { /* the ball's scratch, reused */
        label_regions(m, &g, is_seed, dist, sd.stamp, sd.queue);
        rc = dual_triangles(m, sd.stamp, at, out, err);
    }
    msc_geodesic_free(geo);
    msc_adjacency_free(&g);
    free(is_seed);
    free(sd.taken);
    free(sd.stamp);
    free(sd.queue);
    free(dist);
    free(seeds);
    free(at);
    if (rc) {
        free(out->xyz);
        free(out->tri);
        free(*orig);
        memset(out, 0, sizeof *out);
        *orig = NULL;
    }
    return rc;
}
