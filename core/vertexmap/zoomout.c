/* ZoomOut refinement of a vertex map (zoomout.h). */
#include "vertexmap/zoomout.h"

#include "msc/parallel.h"

#include <cblas.h>
#include <stdlib.h>
#include <string.h>

/* Vertices per unit of parallel work. */
#define CHUNK 512
/* Blocks whose shares of C are held at once: BATCH k^2 doubles, whatever
 * the number of vertices. */
#define BATCH 64

typedef struct zoom_step {
    const msc_spectrum *sa, *sb;
    const msc_adjacency *ga, *gb;
    int K;             /* the basis: the smaller spectrum's size */
    const double *wa;  /* nv_a x K: M_a Phi_a */
    int first;         /* the batch's first block */
    double *gathered;  /* BATCH CHUNK x k: Phi_b[T, :k] of the batch */
    double *partial;   /* BATCH x k x k: each block's share of C */
    double *c;         /* k x k */
    float *cf;         /* k x k: C rounded, for emb */
    const float *qa;   /* nv_a x K: Phi_a rounded */
    const float *pb;   /* nv_b x K: Phi_b rounded */
    float *emb;        /* nv_b x k: Phi_b C^T */
    int k;
    const int *prev;   /* the map before this step */
    int *map;
} zoom_step;

static int rows_of(int i, int n)
{
    return (i + 1) * CHUNK < n ? CHUNK : n - i * CHUNK;
}

/* Block first + i of a's vertices: its rows of Phi_b[T, :k] and its share
 * Wa[blk, :k]^T G[blk] of C. The blocks are fixed, and C sums them in
 * order, so C does not depend on the number of threads. */
static int share_chunk(void *ctx, int i, msc_err *err)
{
    (void)err;
    const zoom_step *z = ctx;
    const int K = z->K, k = z->k, b = z->first + i,
              rows = rows_of(b, z->sa->nv);
    double *g = z->gathered + (size_t)i * CHUNK * k;
    for (int r = 0; r < rows; r++)
        memcpy(g + (size_t)r * k,
               z->sb->phi + (size_t)z->map[b * CHUNK + r] * z->sb->k,
               (size_t)k * sizeof *g);
    cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, k, k, rows, 1.0,
                z->wa + (size_t)b * CHUNK * K, K, g, k, 0.0,
                z->partial + (size_t)i * k * k, k);
    return MSC_OK;
}

/* C (and cf) of the current map: the blocks' shares summed in block order,
 * a batch at a time. */
static int functional_map(zoom_step *z, int blocks, int nthreads,
                          msc_err *err)
{
    const int k = z->k;
    memset(z->c, 0, (size_t)k * k * sizeof *z->c);
    for (z->first = 0; z->first < blocks; z->first += BATCH) {
        int n = blocks - z->first < BATCH ? blocks - z->first : BATCH;
        int rc = msc_parallel_for(n, nthreads, share_chunk, z, 0, NULL, err);
        if (rc)
            return rc;
        for (int i = 0; i < n; i++)
            cblas_daxpy(k * k, 1.0, z->partial + (size_t)i * k * k, 1, z->c,
                        1);
    }
    for (int i = 0; i < k * k; i++)
        z->cf[i] = (float)z->c[i];
    return MSC_OK;
}

/* Block i of b's vertices: their rows of emb = Phi_b[:, :k] C^T. */
static int embed_chunk(void *ctx, int i, msc_err *err)
{
    (void)err;
    const zoom_step *z = ctx;
    const int K = z->K, k = z->k;
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, rows_of(i, z->sb->nv),
                k, k, 1.0f, z->pb + (size_t)i * CHUNK * K, K, z->cf, k,
                0.0f, z->emb + (size_t)i * CHUNK * k, k);
    return MSC_OK;
}

static float dist2(const float *x, const float *y, int k)
{
    float s = 0;
    for (int i = 0; i < k; i++) {
        float d = x[i] - y[i];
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
    const int K = z->K, k = z->k, end = i * CHUNK + rows_of(i, z->sa->nv);
    for (int v = i * CHUNK; v < end; v++) {
        if (!(z->sa->mass[v] > 0))
            continue;
        const float *q = z->qa + (size_t)v * K;
        int u = z->prev[v];
        float du = dist2(z->emb + (size_t)u * k, q, k);
        /* a neighbour's image may be nearer: a wrongly placed patch is
         * taken over from its rim, a few rings a step */
        for (int j = z->ga->start[v]; j < z->ga->start[v + 1]; j++) {
            int w = z->prev[z->ga->nbr[j]];
            float dw = dist2(z->emb + (size_t)w * k, q, k);
            if (dw < du) {
                du = dw;
                u = w;
            }
        }
        for (;;) {
            int best = u;
            for (int j = z->gb->start[u]; j < z->gb->start[u + 1]; j++) {
                int w = z->gb->nbr[j];
                float dw = dist2(z->emb + (size_t)w * k, q, k);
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
    if (!sa || !sb || !ga || !gb || !map || sa->k < MSC_ZOOMOUT_K0 ||
        sb->k < MSC_ZOOMOUT_K0 || ga->nv != sa->nv || gb->nv != sb->nv)
        return msc_fail(err, MSC_EINPUT, "zoomout: need two spectra of "
                        "sizes >= %d and the shapes' vertex graphs",
                        MSC_ZOOMOUT_K0);
    for (int v = 0; v < sa->nv; v++)
        if (map[v] < 0 || map[v] >= sb->nv)
            return msc_fail(err, MSC_EINPUT, "zoomout: vertex %d maps to %d, "
                            "outside 0..%d", v, map[v], sb->nv - 1);
    const int K = sa->k < sb->k ? sa->k : sb->k, na = sa->nv, nb = sb->nv;
    const int blocks_a = (na + CHUNK - 1) / CHUNK,
              blocks_b = (nb + CHUNK - 1) / CHUNK,
              batch = blocks_a < BATCH ? blocks_a : BATCH;
    double *wa = malloc((size_t)na * K * sizeof *wa + 1);
    int *prev = malloc((size_t)na * sizeof *prev + 1);
    float *qa = malloc((size_t)na * K * sizeof *qa + 1),
          *pb = malloc((size_t)nb * K * sizeof *pb + 1);
    zoom_step z = {
        .sa = sa, .sb = sb, .ga = ga, .gb = gb, .K = K, .wa = wa, .qa = qa, .pb = pb,
        .prev = prev, .map = map,
        .gathered = malloc((size_t)batch * CHUNK * K * sizeof *z.gathered + 1),
        .partial = malloc((size_t)batch * K * K * sizeof *z.partial + 1),
        .c = malloc((size_t)K * K * sizeof *z.c),
        .cf = malloc((size_t)K * K * sizeof *z.cf),
        .emb = malloc((size_t)nb * K * sizeof *z.emb + 1)};
    int rc = MSC_OK;
    if (!wa || !z.gathered || !z.partial || !z.c || !z.cf || !qa || !pb ||
        !z.emb || !prev) {
        rc = msc_fail(err, MSC_ENOMEM, "zoomout: out of memory for %d and %d "
                      "vertices x %d eigenfunctions", na, nb, K);
        goto done;
    }
    for (int v = 0; v < na; v++)
        for (int i = 0; i < K; i++) {
            double x = sa->phi[(size_t)v * sa->k + i];
            wa[(size_t)v * K + i] = sa->mass[v] * x;
            qa[(size_t)v * K + i] = (float)x;
        }
    for (int u = 0; u < nb; u++)
        for (int i = 0; i < K; i++)
            pb[(size_t)u * K + i] = (float)sb->phi[(size_t)u * sb->k + i];
    /* K0, then steps of MSC_ZOOMOUT_STEP, or a tenth of k once that is
     * more (the map changes little between close sizes of a large basis,
     * and a step costs O(nv k^2)), and K itself last */
    for (int k = MSC_ZOOMOUT_K0; !rc;
         k += k / 10 > MSC_ZOOMOUT_STEP ? k / 10 : MSC_ZOOMOUT_STEP) {
        if (k > K)
            k = K;
        z.k = k;
        rc = functional_map(&z, blocks_a, nthreads, err);
        if (rc)
            break;
        rc = msc_parallel_for(blocks_b, nthreads, embed_chunk, &z, 0, NULL,
                              err);
        if (rc)
            break;
        memcpy(prev, map, (size_t)na * sizeof *prev);
        rc = msc_parallel_for(blocks_a, nthreads, step_chunk, &z, 0, NULL,
                              err);
        if (k == K)
            break;
    }
done:
    free(wa);
    free(z.gathered);
    free(z.partial);
    free(z.c);
    free(z.cf);
    free(qa);
    free(pb);
    free(z.emb);
    free(prev);
    return rc;
}
