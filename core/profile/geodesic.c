/* Geodesic solver objects: method names, input checks, mesh topology
 * (vertex->triangle lists and triangles across edges for fast marching,
 * edge lists for Dijkstra) and the binary heap both march with. */
#include "profile/geodesic_impl.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *msc_geodesic_name(msc_geodesic_method m)
{
    switch (m) {
    case MSC_GEODESIC_FMM: return "fmm";
    case MSC_GEODESIC_DIJKSTRA: return "dijkstra";
    }
    return "unknown";
}

int msc_geodesic_parse(const char *name, msc_geodesic_method *out)
{
    if (!name || !out)
        return -1;
    if (strcmp(name, "fmm") == 0)
        *out = MSC_GEODESIC_FMM;
    else if (strcmp(name, "dijkstra") == 0)
        *out = MSC_GEODESIC_DIJKSTRA;
    else
        return -1;
    return 0;
}

/* ---- heap ---- */

static int heap_init(geo_heap *h, int nv)
{
    size_t n = nv > 0 ? (size_t)nv : 1;
    h->n = 0;
    h->e = malloc(n * sizeof *h->e);
    h->pos = malloc(n * sizeof *h->pos);
    return h->e && h->pos ? 0 : -1;
}

static void heap_free(geo_heap *h)
{
    free(h->e);
    free(h->pos);
}

static void heap_reset(geo_heap *h, int nv)
{
    h->n = 0;
    for (int v = 0; v < nv; v++)
        h->pos[v] = -1;
}

/* Written without short-circuits so that the sift-down's choice between two
 * children compiles to a conditional move, not an unpredictable branch. */
static int entry_less(geo_heap_entry a, geo_heap_entry b)
{
    return (a.key < b.key) | ((a.key == b.key) & (a.vert < b.vert));
}

static void heap_put(geo_heap *h, int i, geo_heap_entry e)
{
    h->e[i] = e;
    h->pos[e.vert] = i;
}

/* Sifts e up from the hole at i (moving parents down instead of swapping). */
static void heap_up(geo_heap *h, int i, geo_heap_entry e)
{
    while (i > 0) {
        int p = (i - 1) / 2;
        if (!entry_less(e, h->e[p]))
            break;
        heap_put(h, i, h->e[p]);
        i = p;
    }
    heap_put(h, i, e);
}

void geo_heap_set(geo_heap *h, int v, double key)
{
    int i = h->pos[v];
    if (i < 0)
        i = h->n++;
    else if (!(key < h->e[i].key))
        return;
    heap_up(h, i, (geo_heap_entry){key, v});
}

int geo_heap_pop(geo_heap *h)
{
    int top = h->e[0].vert;
    h->pos[top] = -1;
    if (--h->n == 0)
        return top;
    geo_heap_entry last = h->e[h->n];
    int i = 0;
    for (;;) {
        int c = 2 * i + 1;
        if (c >= h->n)
            break;
        if (c + 1 < h->n)
            c += entry_less(h->e[c + 1], h->e[c]);
        if (!entry_less(h->e[c], last))
            break;
        heap_put(h, i, h->e[c]);
        i = c;
    }
    heap_put(h, i, last);
    return top;
}

void geo_march_begin(msc_geodesic *g, const int *src, int nsrc, double *dist)
{
    for (int v = 0; v < g->nv; v++)
        dist[v] = INFINITY;
    memset(g->done, 0, (size_t)g->nv);
    heap_reset(&g->heap, g->nv);
    for (int i = 0; i < nsrc; i++) {
        dist[src[i]] = 0.0;
        geo_heap_set(&g->heap, src[i], 0.0);
    }
}

/* ---- topology ---- */

double geo_vdist(const double *xyz, int a, int b)
{
    double dx = xyz[3 * a] - xyz[3 * b];
    double dy = xyz[3 * a + 1] - xyz[3 * b + 1];
    double dz = xyz[3 * a + 2] - xyz[3 * b + 2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

static int check_mesh(const msc_mesh *m, msc_err *err)
{
    if (!m)
        return msc_fail(err, MSC_EINPUT, "geodesic: no mesh given");
    if (m->nv <= 0 || m->nf <= 0 || !m->xyz || !m->tri)
        return msc_fail(err, MSC_EINPUT,
                        "geodesic: mesh has %d vertices and %d triangles; "
                        "both must be present", m->nv, m->nf);
    if (m->nf > INT_MAX / 12 || m->nv > INT_MAX / 3) /* 12 wedges each */
        return msc_fail(err, MSC_ELIMIT,
                        "geodesic: %d vertices and %d triangles is more than "
                        "this build supports (%d, %d)", m->nv, m->nf,
                        INT_MAX / 3, INT_MAX / 12);
    /* below 1e100, squares of path lengths cannot overflow */
    for (int i = 0; i < 3 * m->nv; i++)
        if (!(fabs(m->xyz[i]) < 1e100))
            return msc_fail(err, MSC_EINPUT,
                            "geodesic: vertex %d has coordinate %g; "
                            "coordinates must be finite and below 1e100",
                            i / 3, m->xyz[i]);
    for (int i = 0; i < 3 * m->nf; i++)
        if (m->tri[i] < 0 || m->tri[i] >= m->nv)
            return msc_fail(err, MSC_EINPUT,
                            "geodesic: triangle %d refers to vertex %d; the "
                            "mesh has %d vertices", i / 3, m->tri[i], m->nv);
    return MSC_OK;
}

/* Whether corner k of triangle t is the first with its vertex. */
static int first_in_triangle(const int *t, int k)
{
    return (k < 1 || t[k] != t[0]) && (k < 2 || t[k] != t[1]);
}

static int build_vertex_triangles(msc_geodesic *g)
{
    const int *t = g->m->tri;
    g->vt_off = calloc((size_t)g->nv + 1, sizeof *g->vt_off);
    if (!g->vt_off)
        return -1;
    for (int f = 0; f < g->nf; f++)
        for (int k = 0; k < 3; k++)
            if (first_in_triangle(t + 3 * f, k))
                g->vt_off[t[3 * f + k] + 1]++;
    for (int v = 0; v < g->nv; v++)
        g->vt_off[v + 1] += g->vt_off[v];
    g->vt_tri = malloc(((size_t)g->vt_off[g->nv] + 1) * sizeof *g->vt_tri);
    int *fill = malloc((size_t)g->nv * sizeof *fill);
    if (!g->vt_tri || !fill) {
        free(fill);
        return -1;
    }
    memcpy(fill, g->vt_off, (size_t)g->nv * sizeof *fill);
    for (int f = 0; f < g->nf; f++)
        for (int k = 0; k < 3; k++)
            if (first_in_triangle(t + 3 * f, k))
                g->vt_tri[fill[t[3 * f + k]]++] = f;
    free(fill);
    return 0;
}

/* Each vertex's neighbours: gathered from the triangles (twice for inner
 * edges), then deduplicated per vertex in place, in first-seen order. */
static int build_edges(msc_geodesic *g)
{
    const int *t = g->m->tri;
    int *off = g->ve_off = calloc((size_t)g->nv + 1, sizeof *g->ve_off);
    int *dst = g->ve_dst = malloc((size_t)g->nf * 6 * sizeof *g->ve_dst + 1);
    int *fill = malloc((size_t)g->nv * sizeof *fill);
    if (!off || !dst || !fill) {
        free(fill);
        return -1;
    }
    for (int f = 0; f < g->nf; f++)
        for (int k = 0; k < 3; k++) {
            int u = t[3 * f + k], v = t[3 * f + (k + 1) % 3];
            if (u != v)
                off[u + 1]++, off[v + 1]++;
        }
    for (int v = 0; v < g->nv; v++) {
        off[v + 1] += off[v];
        fill[v] = off[v];
    }
    for (int f = 0; f < g->nf; f++)
        for (int k = 0; k < 3; k++) {
            int u = t[3 * f + k], v = t[3 * f + (k + 1) % 3];
            if (u != v)
                dst[fill[u]++] = v, dst[fill[v]++] = u;
        }
    int *seen = fill; /* seen[u] == v: u already listed for v */
    for (int v = 0; v < g->nv; v++)
        seen[v] = -1;
    int n = 0;
    for (int v = 0; v < g->nv; v++) {
        int begin = off[v], end = off[v + 1];
        off[v] = n;
        for (int i = begin; i < end; i++)
            if (seen[dst[i]] != v) {
                seen[dst[i]] = v;
                dst[n++] = dst[i];
            }
    }
    off[g->nv] = n;
    free(fill);
    g->ve_len = malloc(((size_t)n + 1) * sizeof *g->ve_len);
    if (!g->ve_len)
        return -1;
    for (int v = 0; v < g->nv; v++)
        for (int i = off[v]; i < off[v + 1]; i++)
            g->ve_len[i] = geo_vdist(g->m->xyz, v, dst[i]);
    return 0;
}

static int has_repeat(const int *t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

static int build_across(msc_geodesic *g)
{
    const int *t = g->m->tri;
    g->tri_across = malloc((size_t)g->nf * 3 * sizeof *g->tri_across);
    if (!g->tri_across)
        return -1;
    for (int f = 0; f < g->nf; f++)
        for (int k = 0; k < 3; k++) {
            int u = t[3 * f + (k + 1) % 3], v = t[3 * f + (k + 2) % 3];
            int found = -1, count = 0;
            for (int i = g->vt_off[u]; i < g->vt_off[u + 1]; i++) {
                int h = g->vt_tri[i];
                if (h != f && (t[3 * h] == v || t[3 * h + 1] == v ||
                               t[3 * h + 2] == v))
                    found = h, count++;
            }
            g->tri_across[3 * f + k] =
                count == 1 && !has_repeat(t + 3 * f) &&
                        !has_repeat(t + 3 * found) ? found : -1;
        }
    return 0;
}

msc_geodesic *msc_geodesic_new(const msc_mesh *m, msc_geodesic_method method,
                               msc_err *err)
{
    if (method != MSC_GEODESIC_FMM && method != MSC_GEODESIC_DIJKSTRA) {
        msc_fail(err, MSC_EINPUT, "geodesic: unknown method %d", (int)method);
        return NULL;
    }
    if (check_mesh(m, err) != MSC_OK)
        return NULL;
    msc_geodesic *g = calloc(1, sizeof *g);
    if (!g) {
        msc_fail(err, MSC_ENOMEM, "geodesic: out of memory");
        return NULL;
    }
    g->m = m;
    g->method = method;
    g->nv = m->nv;
    g->nf = m->nf;
    g->done = malloc((size_t)m->nv);
    int fmm = method == MSC_GEODESIC_FMM;
    if (!g->done || heap_init(&g->heap, m->nv) != 0 ||
        (fmm ? build_vertex_triangles(g) != 0 || build_across(g) != 0
             : build_edges(g) != 0)) {
        msc_geodesic_free(g);
        msc_fail(err, MSC_ENOMEM,
                 "geodesic: out of memory for the topology of a mesh of %d "
                 "vertices and %d triangles", m->nv, m->nf);
        return NULL;
    }
    if (fmm && geo_fmm_build(g, err) != MSC_OK) {
        msc_geodesic_free(g);
        return NULL;
    }
    return g;
}

void msc_geodesic_free(msc_geodesic *g)
{
    if (!g)
        return;
    geo_fmm_free(g->fmm);
    heap_free(&g->heap);
    free(g->done);
    free(g->vt_off);
    free(g->vt_tri);
    free(g->ve_off);
    free(g->ve_dst);
    free(g->ve_len);
    free(g->tri_across);
    free(g);
}

int msc_geodesic_distances(msc_geodesic *g, const int *src, int nsrc,
                           double *dist, msc_err *err)
{
    if (!g || !dist)
        return msc_fail(err, MSC_EINPUT, "geodesic: no solver or no output");
    if (nsrc < 1 || !src)
        return msc_fail(err, MSC_EINPUT,
                        "geodesic: %d sources given; at least one is needed",
                        nsrc);
    for (int i = 0; i < nsrc; i++)
        if (src[i] < 0 || src[i] >= g->nv)
            return msc_fail(err, MSC_EINPUT,
                            "geodesic: source %d is vertex %d; the mesh has "
                            "%d vertices", i, src[i], g->nv);
    if (g->method == MSC_GEODESIC_FMM)
        geo_fmm_run(g, src, nsrc, dist);
    else
        geo_dijkstra_run(g, src, nsrc, dist);
    return MSC_OK;
}
