/* Geodesic-coordinate extension of a sample map to every vertex, then its
 * ZoomOut refinement (vertex_map.h). */
#include "vertexmap/vertex_map_impl.h"

#include "mesh/mesh_adjacency.h"
#include "msc/parallel.h"
#include "vertexmap/zoomout.h"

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


/* Points with known images: their distance fields on a (rows_a, nv_a
 * floats each) and at their images on b (rows_b), and the image vertex. */
typedef struct landmarks {
    int n;
    int max_anchors; /* <= MSC_VMAP_ANCHORS */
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
        int lim = lm->max_anchors;
        int pos = an->n < lim ? an->n++ : lim;
        while (pos > 0 && an->dist[pos - 1] > d) {
            if (pos < lim) {
                an->dist[pos] = an->dist[pos - 1];
                an->sample[pos] = an->sample[pos - 1];
            }
            pos--;
        }
        if (pos < lim) {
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
static int descend(const msc_adjacency *g, const anchors *an, int u, double *cu)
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

int msc_vmap_basis(int fixed, int nv)
{
    if (fixed > 0)
        return fixed;
    int k = nv > 0 ? MSC_VMAP_BUDGET / nv : MSC_VMAP_SPECTRUM_AUTO_MAX;
    return k < MSC_VMAP_SPECTRUM            ? MSC_VMAP_SPECTRUM
           : k > MSC_VMAP_SPECTRUM_AUTO_MAX ? MSC_VMAP_SPECTRUM_AUTO_MAX
                                            : k;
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
    const msc_adjacency *g;
    const landmarks *lm;
    const float *bt;
    int fallback, starts;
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
        for (int t = 0; t < pj->starts && t < an.n; t++) {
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
                     const msc_adjacency *g, const landmarks *lm, float *bt,
                     int fallback, int starts, int nthreads, int *out,
                     msc_err *err)
{
    for (int k = 0; k < lm->n; k++)
        for (int u = 0; u < mb->nv; u++)
            bt[(size_t)u * lm->n + k] = lm->rows_b[k][u];
    place_job pj = {ma, g, lm, bt, fallback, starts, out};
    return msc_parallel_for((ma->nv + PLACE_CHUNK - 1) / PLACE_CHUNK, nthreads,
                            place_chunk, &pj, 0, NULL, err);
}

int msc_vertex_map_with(const msc_mesh *ma, const msc_profile *pa,
                        const msc_adjacency *ga, const msc_mesh *mb,
                        const msc_profile *pb, const msc_adjacency *gb,
                        const int *dense, const msc_spectrum *sa,
                        const msc_spectrum *sb, int anchors, int starts,
                        int nthreads, int *out, msc_err *err)
{
    int rc = check(ma, pa, mb, pb, dense, out, err);
    if (rc)
        return rc;
    const int ns = pa->n_samples;
    landmarks lm = {0};
    lm.rows_a = malloc((size_t)ns * sizeof *lm.rows_a);
    lm.rows_b = malloc((size_t)ns * sizeof *lm.rows_b);
    lm.image = malloc((size_t)ns * sizeof *lm.image);
    float *bt = malloc((size_t)ns * mb->nv * sizeof *bt);
    if (!lm.rows_a || !lm.rows_b || !lm.image || !bt) {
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
    lm.max_anchors = anchors < 1 ? 1
                     : anchors > MSC_VMAP_ANCHORS ? MSC_VMAP_ANCHORS : anchors;
    rc = place_all(ma, mb, gb, &lm, bt, lm.image[0], starts < 1 ? 1 : starts,
                   nthreads, out, err);
    if (rc)
        goto done;
    for (int i = 0; i < ns; i++)
        out[pa->samples[i]] = lm.image[i];
    if (sa && sb)
        rc = msc_zoomout(sa, sb, ga, gb, nthreads, out, err);
done:
    free(lm.rows_a);
    free(lm.rows_b);
    free(lm.image);
    free(bt);
    return rc;
}

int msc_vertex_map(const msc_mesh *ma, const msc_profile *pa,
                   const msc_mesh *mb, const msc_profile *pb, const int *dense,
                   const msc_spectrum *sa, const msc_spectrum *sb,
                   int nthreads, int *out, msc_err *err)
{
    msc_adjacency ga = {0}, gb = {0};
    int rc = ma && mb ? msc_adjacency_build(mb, &gb, err) : MSC_OK;
    if (!rc && ma && mb && sa && sb)
        rc = msc_adjacency_build(ma, &ga, err);
    if (!rc)
        rc = msc_vertex_map_with(ma, pa, &ga, mb, pb, &gb, dense, sa, sb,
                                 MSC_VMAP_ANCHORS, STARTS, nthreads, out, err);
    msc_adjacency_free(&ga);
    msc_adjacency_free(&gb);
    return rc;
}
