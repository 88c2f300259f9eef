/* Geodesic-coordinate extension of a sample map to every vertex
 * (vertex_map.h). */
#include "vertex_map.h"

#include "geodesic.h"
#include "parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Starts of the descent: the images of this many nearest samples. */
#define STARTS 3
/* Keeps a zero distance (v on an anchor) from getting an infinite weight;
 * about a tenth of the sample spacing at N-hat = 50, in normalized units. */
#define WEIGHT_FLOOR 0.01
/* Vertices per unit of parallel work. */
#define PLACE_CHUNK 512

/* Vertex adjacency of a mesh as CSR, neighbours sorted and distinct. */
typedef struct adjacency {
    int *start; /* nv + 1 */
    int *nbr;
} adjacency;

static int cmp_int(const void *x, const void *y)
{
    int a = *(const int *)x, b = *(const int *)y;
    return (a > b) - (a < b);
}

static int adjacency_build(const msc_mesh *m, adjacency *g)
{
    g->start = calloc((size_t)m->nv + 1, sizeof *g->start);
    g->nbr = malloc((size_t)m->nf * 6 * sizeof *g->nbr + 1);
    int *fill = malloc((size_t)m->nv * sizeof *fill);
    if (!g->start || !g->nbr || !fill) {
        free(fill);
        return -1;
    }
    for (size_t c = 0; c < (size_t)m->nf * 3; c++)
        g->start[m->tri[c] + 1] += 2;
    for (int v = 0; v < m->nv; v++)
        g->start[v + 1] += g->start[v];
    memcpy(fill, g->start, (size_t)m->nv * sizeof *fill);
    for (int f = 0; f < m->nf; f++)
        for (int c = 0; c < 3; c++) {
            int v = m->tri[3 * f + c];
            g->nbr[fill[v]++] = m->tri[3 * f + (c + 1) % 3];
            g->nbr[fill[v]++] = m->tri[3 * f + (c + 2) % 3];
        }
    /* sort and compact each list in place */
    int w = 0;
    for (int v = 0; v < m->nv; v++) {
        int b = g->start[v], e = g->start[v + 1];
        qsort(g->nbr + b, (size_t)(e - b), sizeof *g->nbr, cmp_int);
        g->start[v] = w;
        for (int i = b; i < e; i++)
            if (i == b || g->nbr[i] != g->nbr[i - 1])
                g->nbr[w++] = g->nbr[i];
    }
    g->start[m->nv] = w;
    free(fill);
    return 0;
}

/* Points with known images: their distance fields on a (rows_a, nv_a
 * floats each) and at their images on b (rows_b), and the image vertex. */
typedef struct landmarks {
    int n;
    const float **rows_a, **rows_b;
    int *image;
} landmarks;

/* The anchors of one vertex: its nearest landmarks, their distances and
 * weights. */
typedef struct anchors {
    int n;
    int sample[MSC_VMAP_ANCHORS];
    double dist[MSC_VMAP_ANCHORS], weight[MSC_VMAP_ANCHORS];
    const float *bt; /* b's fields by vertex: bt[u * stride + landmark] */
    int stride;
} anchors;

/* The MSC_VMAP_ANCHORS nearest landmarks of vertex v (ties: lower index). */
static void nearest_samples(const landmarks *lm, int v, anchors *an)
{
    an->n = 0;
    for (int s = 0; s < lm->n; s++) {
        double d = lm->rows_a[s][v];
        if (!isfinite(d))
            continue;
        int pos = an->n < MSC_VMAP_ANCHORS ? an->n++ : MSC_VMAP_ANCHORS;
        while (pos > 0 && an->dist[pos - 1] > d) {
            if (pos < MSC_VMAP_ANCHORS) {
                an->dist[pos] = an->dist[pos - 1];
                an->sample[pos] = an->sample[pos - 1];
            }
            pos--;
        }
        if (pos < MSC_VMAP_ANCHORS) {
            an->dist[pos] = d;
            an->sample[pos] = s;
        }
    }
}

static double cost_at(const anchors *an, int u)
{
    double c = 0;
    for (int k = 0; k < an->n; k++)
        c += an->weight[k] *
             fabs(an->dist[k] - an->bt[(size_t)u * an->stride + an->sample[k]]);
    return c;
}

/* Steepest descent over the vertex graph from u: the neighbour of least
 * cost while it improves. Ends at a local minimum (every step lowers a
 * finite cost over finitely many vertices). */
static int descend(const adjacency *g, const anchors *an, int u, double *cu)
{
    *cu = cost_at(an, u);
    for (;;) {
        int best = u;
        double bc = *cu;
        for (int i = g->start[u]; i < g->start[u + 1]; i++) {
            double c = cost_at(an, g->nbr[i]);
            if (c < bc) {
                bc = c;
                best = g->nbr[i];
            }
        }
        if (best == u)
            return u;
        u = best;
        *cu = bc;
    }
}

static int check(const msc_mesh *ma, const msc_profile *pa,
                 const msc_mesh *mb, const msc_profile *pb, const int *dense,
                 const int *out, msc_err *err)
{
    if (!ma || !pa || !mb || !pb || !dense || !out)
        return msc_fail(err, MSC_EINPUT, "vertex map: missing input");
    if (!pa->fields || !pb->fields)
        return msc_fail(err, MSC_EINPUT, "vertex map: the profiles need their "
                        "distance fields (keep_fields)");
    if (pa->nv != ma->nv || pb->nv != mb->nv ||
        pa->n_samples != pb->n_samples || pa->n_samples < 1)
        return msc_fail(err, MSC_EINPUT, "vertex map: profiles of %d and %d "
                        "samples do not belong to meshes of %d and %d "
                        "vertices", pa->n_samples, pb->n_samples, ma->nv,
                        mb->nv);
    for (int i = 0; i < pa->n_samples; i++)
        if (dense[i] < 0 || dense[i] >= pb->n_samples)
            return msc_fail(err, MSC_EINPUT, "vertex map: sample %d maps to "
                            "%d, outside 0..%d", i, dense[i],
                            pb->n_samples - 1);
    return MSC_OK;
}

/* One pass: every vertex of a placed by its nearest landmarks, by descent
 * from the images of its STARTS nearest ones. bt: room for nv_b * lm->n
 * floats, b's landmark fields by vertex, so that the cost at a vertex reads
 * one short row instead of one cache line per anchor. */
typedef struct place_job {
    const msc_mesh *ma;
    const adjacency *g;
    const landmarks *lm;
    const float *bt;
    int fallback;
    int *out;
} place_job;

/* Vertices [i * PLACE_CHUNK, (i + 1) * PLACE_CHUNK) of a; each on its own,
 * so the chunks can run on any thread in any order. */
static int place_chunk(void *ctx, int i, msc_err *err)
{
    (void)err;
    const place_job *pj = ctx;
    const landmarks *lm = pj->lm;
    int end = (i + 1) * PLACE_CHUNK < pj->ma->nv ? (i + 1) * PLACE_CHUNK
                                                  : pj->ma->nv;
    int *out = pj->out;
    for (int v = i * PLACE_CHUNK; v < end; v++) {
        anchors an;
        nearest_samples(lm, v, &an);
        if (an.n == 0) {
            out[v] = pj->fallback;
            continue;
        }
        an.bt = pj->bt;
        an.stride = lm->n;
        for (int k = 0; k < an.n; k++)
            an.weight[k] = 1.0 / (an.dist[k] + WEIGHT_FLOOR);
        int best = -1;
        double bc = INFINITY;
        for (int t = 0; t < STARTS && t < an.n; t++) {
            double c;
            int u = descend(pj->g, &an, lm->image[an.sample[t]], &c);
            if (c < bc) {
                bc = c;
                best = u;
            }
        }
        out[v] = best;
    }
    return MSC_OK;
}

static int place_all(const msc_mesh *ma, const msc_mesh *mb,
                     const adjacency *g, const landmarks *lm, float *bt,
                     int fallback, int nthreads, int *out, msc_err *err)
{
    for (int k = 0; k < lm->n; k++)
        for (int u = 0; u < mb->nv; u++)
            bt[(size_t)u * lm->n + k] = lm->rows_b[k][u];
    place_job pj = {ma, g, lm, bt, fallback, out};
    return msc_parallel_for((ma->nv + PLACE_CHUNK - 1) / PLACE_CHUNK, nthreads,
                            place_chunk, &pj, 0, NULL, err);
}

/* The fields at the landmarks' images on b: half of them on each of two
 * tasks, each with its own solver, so they can run on two threads. */
typedef struct image_fields {
    const msc_mesh *mb;
    const msc_profile *pb;
    const int *image; /* n */
    float *fields;    /* landmark e's field on b at e * stride + offset */
    size_t stride, offset;
    int n;
} image_fields;

static int image_fields_half(void *ctx, int half, msc_err *err)
{
    const image_fields *f = ctx;
    int nb = f->mb->nv, rc = MSC_OK;
    double *d = malloc((size_t)nb * sizeof *d);
    msc_geodesic *g = d ? msc_geodesic_new(f->mb, f->pb->geodesic, err) : NULL;
    if (!d)
        rc = msc_fail(err, MSC_ENOMEM, "vertex map: out of memory");
    else if (!g)
        rc = err && err->code ? err->code : MSC_EINTERNAL;
    for (int e = half; !rc && e < f->n; e += 2) {
        int src = f->image[e];
        rc = msc_geodesic_distances(g, &src, 1, d, err);
        float *row = f->fields + (size_t)e * f->stride + f->offset;
        for (int u = 0; !rc && u < nb; u++)
            row[u] = (float)(d[u] / f->pb->max_geodesic);
    }
    msc_geodesic_free(g);
    free(d);
    return rc;
}

/* Adds MSC_VMAP_EXTRA landmarks: vertices of a spread by farthest-point
 * sampling away from the samples (and from each other), their images
 * taken from out, and both fields computed (one fast-marching source on
 * each shape per landmark; b's on nthreads threads). fields: room for
 * MSC_VMAP_EXTRA rows of nv_a + nv_b floats. */
static int add_landmarks(const msc_mesh *ma, const msc_profile *pa,
                         const msc_mesh *mb, const msc_profile *pb,
                         const int *out, int nthreads, landmarks *lm,
                         float *fields, msc_err *err)
{
    int rc = MSC_OK, na = ma->nv, nb = mb->nv, first = lm->n, added = 0;
    double *minf = malloc((size_t)na * sizeof *minf);
    double *d = malloc((size_t)na * sizeof *d);
    msc_geodesic *ga = minf && d ? msc_geodesic_new(ma, pa->geodesic, err)
                                 : NULL;
    if (!minf || !d)
        rc = msc_fail(err, MSC_ENOMEM, "vertex map: out of memory");
    else if (!ga)
        rc = err && err->code ? err->code : MSC_EINTERNAL;
    for (int v = 0; !rc && v < na; v++) {
        minf[v] = INFINITY;
        for (int s = 0; s < lm->n; s++)
            if (lm->rows_a[s][v] < minf[v])
                minf[v] = lm->rows_a[s][v];
    }
    for (int e = 0; !rc && e < MSC_VMAP_EXTRA; e++) {
        int x = -1;
        for (int v = 0; v < na; v++)
            if (isfinite(minf[v]) && (x < 0 || minf[v] > minf[x]))
                x = v;
        if (x < 0 || !(minf[x] > 0))
            break;
        float *fa = fields + (size_t)e * (na + nb);
        rc = msc_geodesic_distances(ga, &x, 1, d, err);
        for (int v = 0; !rc && v < na; v++) {
            fa[v] = (float)(d[v] / pa->max_geodesic);
            if (fa[v] < minf[v])
                minf[v] = fa[v];
        }
        if (!rc) {
            lm->rows_a[lm->n] = fa;
            lm->rows_b[lm->n] = fa + na;
            lm->image[lm->n++] = out[x];
            added++;
        }
    }
    msc_geodesic_free(ga);
    free(minf);
    free(d);
    if (!rc && added) {
        image_fields f = {mb, pb, lm->image + first, fields,
                          (size_t)na + nb, (size_t)na, added};
        rc = msc_parallel_for(2, nthreads, image_fields_half, &f, 0, NULL, err);
    }
    return rc;
}

int msc_vertex_map(const msc_mesh *ma, const msc_profile *pa,
                   const msc_mesh *mb, const msc_profile *pb, const int *dense,
                   int nthreads, int *out, msc_err *err)
{
    int rc = check(ma, pa, mb, pb, dense, out, err);
    if (rc)
        return rc;
    adjacency g = {0};
    const int ns = pa->n_samples, cap = ns + MSC_VMAP_EXTRA;
    landmarks lm = {0};
    lm.rows_a = malloc((size_t)cap * sizeof *lm.rows_a);
    lm.rows_b = malloc((size_t)cap * sizeof *lm.rows_b);
    lm.image = malloc((size_t)cap * sizeof *lm.image);
    float *extra = malloc((size_t)MSC_VMAP_EXTRA * (ma->nv + mb->nv) *
                          sizeof *extra + 1);
    float *bt = malloc((size_t)cap * mb->nv * sizeof *bt);
    if (adjacency_build(mb, &g) || !lm.rows_a || !lm.rows_b || !lm.image ||
        !extra || !bt) {
        rc = msc_fail(err, MSC_ENOMEM, "vertex map: out of memory for %d and "
                      "%d vertices", ma->nv, mb->nv);
        goto done;
    }
    for (int i = 0; i < ns; i++) {
        lm.rows_a[i] = pa->fields + (size_t)i * ma->nv;
        lm.rows_b[i] = pb->fields + (size_t)dense[i] * mb->nv;
        lm.image[i] = pb->samples[dense[i]];
    }
    lm.n = ns;
    rc = place_all(ma, mb, &g, &lm, bt, lm.image[0], nthreads, out, err);
    if (rc)
        goto done;
    for (int i = 0; i < ns; i++)
        out[pa->samples[i]] = lm.image[i];
    /* A second pass with landmarks between the samples, placed by the
     * first: nearer anchors, so a finer trilateration. */
    rc = add_landmarks(ma, pa, mb, pb, out, nthreads, &lm, extra, err);
    if (!rc)
        rc = place_all(ma, mb, &g, &lm, bt, lm.image[0], nthreads, out, err);
    if (rc)
        goto done;
    /* samples map exactly as the sample map says */
    for (int i = 0; i < ns; i++)
        out[pa->samples[i]] = lm.image[i];
done:
    free(g.start);
    free(g.nbr);
    free(lm.rows_a);
    free(lm.rows_b);
    free(lm.image);
    free(extra);
    free(bt);
    return rc;
}
