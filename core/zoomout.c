/* ZoomOut refinement of a vertex map (zoomout.h). */
#include "zoomout.h"

#include "parallel.h"

#include <cblas.h>
#include <stdlib.h>
#include <string.h>

/* Vertices per unit of parallel work. */
#define CHUNK 512

typedef struct zoom_step {
    const msc_spectrum *sa;
    const msc_adjacency *ga, *gb;
    const double *emb; /* nv_b x k: Phi_b C^T */
    int k;
    const int *prev;   /* the map before this step */
    int *map;
} zoom_step;

static double dist2(const double *x, const double *y, int k)
{
    double s = 0;
    for (int i = 0; i < k; i++) {
        double d = x[i] - y[i];
        s += d * d;
    }
    return s;
}

/* Vertices [i CHUNK, (i + 1) CHUNK) of a: steepest descent on b from each
 * one's current image (every step lowers the distance, so it ends). Each
 * vertex reads only its own entry of map, so chunks run in any order. */
static int step_chunk(void *ctx, int i, msc_err *err)
{
    (void)err;
    const zoom_step *z = ctx;
    const int K = z->sa->k, k = z->k;
    int end = (i + 1) * CHUNK < z->sa->nv ? (i + 1) * CHUNK : z->sa->nv;
    for (int v = i * CHUNK; v < end; v++) {
        if (!(z->sa->mass[v] > 0))
            continue;
        const double *q = z->sa->phi + (size_t)v * K;
        int u = z->prev[v];
        double du = dist2(z->emb + (size_t)u * k, q, k);
        /* a neighbour's image may be nearer: a wrongly placed patch is
         * taken over from its rim, a few rings a step */
        for (int j = z->ga->start[v]; j < z->ga->start[v + 1]; j++) {
            int w = z->prev[z->ga->nbr[j]];
            double dw = dist2(z->emb + (size_t)w * k, q, k);
            if (dw < du) {
                du = dw;
                u = w;
            }
        }
        for (;;) {
            int best = u;
            for (int j = z->gb->start[u]; j < z->gb->start[u + 1]; j++) {
                int w = z->gb->nbr[j];
                double dw = dist2(z->emb + (size_t)w * k, q, k);
                if (dw < du) {
                    du = dw;
                    best = w;
                }
            }
            if (best == u)
                break;
            u = best;
        }
        z->map[v] = u;
    }
    return MSC_OK;
}

int msc_zoomout(const msc_spectrum *sa, const msc_spectrum *sb,
                const msc_adjacency *ga, const msc_adjacency *gb, int nthreads,
                int *map, msc_err *err)
{
    if (!sa || !sb || !ga || !gb || !map || sa->k != sb->k ||
        sa->k < MSC_ZOOMOUT_K0 || ga->nv != sa->nv || gb->nv != sb->nv)
        return msc_fail(err, MSC_EINPUT, "zoomout: need two spectra of one "
                        "size >= %d and the target's vertex graph",
                        MSC_ZOOMOUT_K0);
    for (int v = 0; v < sa->nv; v++)
        if (map[v] < 0 || map[v] >= sb->nv)
            return msc_fail(err, MSC_EINPUT, "zoomout: vertex %d maps to %d, "
                            "outside 0..%d", v, map[v], sb->nv - 1);
    const int K = sa->k, na = sa->nv, nb = sb->nv;
    double *wa = malloc((size_t)na * K * sizeof *wa + 1);
    double *gathered = malloc((size_t)na * K * sizeof *gathered + 1);
    double *emb = malloc((size_t)nb * K * sizeof *emb + 1);
    double *c = malloc((size_t)K * K * sizeof *c);
    int *prev = malloc((size_t)na * sizeof *prev + 1);
    int rc = MSC_OK;
    if (!wa || !gathered || !emb || !c || !prev) {
        rc = msc_fail(err, MSC_ENOMEM, "zoomout: out of memory for %d and %d "
                      "vertices x %d eigenfunctions", na, nb, K);
        goto done;
    }
    for (int v = 0; v < na; v++)
        for (int i = 0; i < K; i++)
            wa[(size_t)v * K + i] = sa->mass[v] * sa->phi[(size_t)v * K + i];
    /* K0, K0 + STEP, ..., and K itself last, whatever the stride leaves */
    for (int k = MSC_ZOOMOUT_K0; !rc; k += MSC_ZOOMOUT_STEP) {
        if (k > K)
            k = K;
        for (int v = 0; v < na; v++)
            memcpy(gathered + (size_t)v * K, sb->phi + (size_t)map[v] * K,
                   (size_t)K * sizeof *gathered);
        /* C = Wa[:, :k]^T G[:, :k], then emb = Phi_b[:, :k] C^T */
        cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, k, k, na, 1.0, wa,
                    K, gathered, K, 0.0, c, k);
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, nb, k, k, 1.0,
                    sb->phi, K, c, k, 0.0, emb, k);
        memcpy(prev, map, (size_t)na * sizeof *prev);
        zoom_step z = {sa, ga, gb, emb, k, prev, map};
        rc = msc_parallel_for((na + CHUNK - 1) / CHUNK, nthreads, step_chunk,
                              &z, 0, NULL, err);
        if (k == K)
            break;
    }
done:
    free(wa);
    free(gathered);
    free(emb);
    free(c);
    free(prev);
    return rc;
}
