/* The dynamic program of Fig. 3 (Eqs. 4-6): one path kept per candidate of
 * the newest pair graph, each extended by the best fit among the previous
 * step's paths.
 *
 * A kept path carries, besides its choices, its composed extremity maps from
 * every earlier shape to its last shape (N ints each), so appending
 * candidate p to path r induces the maps psi^{r,p}_{k,m+1} = phi_p o
 * comp_k^r, each priced by Eq. 3: D_iso of the dense map its own Sec. 4.2
 * matching gives (path_price.h). Composing dense maps instead would be
 * cheaper, but the composition drifts along the chain (the dense samples of
 * two shapes are not corresponding points), and paths that swap symmetric
 * limbs drift less, so they would win on D.
 *
 * Step m needs up to m R^2 prices; Eq. 6 is solved for each candidate p on
 * its own, in parallel (best first, see best_fit, which prices only the
 * paths that can still win), and the paths are then extended serially in a
 * fixed order. Prices come from the shared memo, a pure function of the map,
 * so the result does not depend on the thread count. The matchings, O(N-hat^3)
 * each, are the cost of the stage: at least R per pair (every candidate's best
 * fit is priced in full), at most min(N!, R^2) per pair. */
#include "path/path_impl.h"

#include <stdlib.h>
#include <string.h>

#include "msc/parallel.h"
#include "util/perm.h"

typedef struct dp_paths {
    int *choice;  /* cap*(M-1): choices of path r at [r*(M-1)] */
    int *ext;     /* cap*(M-1)*ne: extremity map shape k -> last shape of
                     path r at [(r*(M-1) + k)*ne] */
    double *D;    /* cap: accumulated sum of pair distortions */
} dp_paths;

typedef struct dp_ctx {
    const msc_pair_graph *G;
    int M, ne, m;   /* m: current step; paths end at shape m */
    msc_prices *pm;
    const dp_paths *cur;
    int *next_k;    /* G[m].n * G[m-1].n: per (p, r), the next k to price */
    double *sum;    /* G[m].n * G[m-1].n: and the sum of the prices so far */
    int *q;         /* G[m].n: Eq. 6's best fit for each candidate */
    double *best;   /* G[m].n: and its D */
} dp_ctx;

static int *path_ext(const dp_paths *d, const dp_ctx *x, int r, int k)
{
    return d->ext + ((size_t)r * (x->M - 1) + k) * x->ne;
}

/* perm = psi^{r,p}_{k,m+1}: path r's map k -> m, then candidate p. */
static void induced(const dp_ctx *x, int r, int p, int k, int *perm)
{
    msc_perm_compose(x->G[x->m].c[p].map.perm, path_ext(x->cur, x, r, k),
                     x->ne, perm);
}

/* Eq. 6 for candidate p of G[m]: the best fit q among the paths r (ties to
 * the smallest r) and its total, into x->q[p] and x->best[p].
 *
 * Best first: each path's total is known only in part, the prices of its
 * first pairs (k order) summed; prices are >= 0, so that part bounds the
 * total from below (also in floating point, where adding a non-negative
 * number never decreases a sum). The path with the least bound (ties: the
 * smallest r) gets its next price, until that path is complete: its total is
 * then the least of all, and no other path needs to be priced further. The
 * choice is exactly Eq. 6's, with fewer matchings. */
static int best_fit(void *ctx, int p, msc_err *err)
{
    dp_ctx *x = ctx;
    int nr = x->G[x->m - 1].n, perm[MSC_MAX_EXT];
    int *next_k = x->next_k + (size_t)p * nr;
    double *sum = x->sum + (size_t)p * nr, Dp = x->G[x->m].c[p].D;
    for (int r = 0; r < nr; r++) {
        next_k[r] = 0;
        sum[r] = 0;
    }
    for (;;) {
        int r = 0;
        double lo = x->cur->D[0] + sum[0] + Dp;
        for (int i = 1; i < nr; i++) {
            double t = x->cur->D[i] + sum[i] + Dp;
            if (t < lo) {
                lo = t;
                r = i;
            }
        }
        int k = next_k[r];
        if (k == x->m) {
            x->q[p] = r;
            x->best[p] = lo;
            return MSC_OK;
        }
        double d;
        induced(x, r, p, k, perm);
        int rc = msc_prices_get(x->pm, k, x->m + 1, perm, &d, err);
        if (rc)
            return rc;
        sum[r] += d;
        next_k[r] = k + 1;
    }
}

/* Eq. 5 for every p: the best fit q extended by candidate p of G[m], into
 * next. */
static void extend_paths(const dp_ctx *x, dp_paths *next)
{
    int m = x->m, M = x->M, ne = x->ne;
    const msc_pair_graph *g = &x->G[m];
    for (int p = 0; p < g->n; p++) {
        int q = x->q[p];
        memcpy(next->choice + (size_t)p * (M - 1),
               x->cur->choice + (size_t)q * (M - 1), (size_t)m * sizeof(int));
        next->choice[(size_t)p * (M - 1) + m] = p;
        for (int k = 0; k < m; k++)
            induced(x, q, p, k, path_ext(next, x, p, k));
        memcpy(path_ext(next, x, p, m), g->c[p].map.perm,
               (size_t)ne * sizeof(int));
        next->D[p] = x->best[p];
    }
}

static void paths_free(dp_paths *d)
{
    free(d->choice);
    free(d->ext);
    free(d->D);
}

static int paths_alloc(dp_paths *d, int cap, int M, int ne)
{
    d->choice = malloc((size_t)cap * (M - 1) * sizeof *d->choice);
    d->ext = malloc((size_t)cap * (M - 1) * ne * sizeof *d->ext);
    d->D = malloc((size_t)cap * sizeof *d->D);
    return d->choice && d->ext && d->D;
}

int msc_path_dp(const msc_profile *const *P, const msc_pair_graph *G, int M,
                int nthreads, const msc_progress *prog, msc_prices *pm,
                int *choice, msc_err *err)
{
    int ne = P[0]->n_ext, cap = 0;
    for (int m = 0; m < M - 1; m++)
        if (G[m].n > cap)
            cap = G[m].n;
    dp_ctx x = {.G = G, .M = M, .ne = ne, .pm = pm};
    dp_paths a = {0}, b = {0};
    int ok = paths_alloc(&a, cap, M, ne) && paths_alloc(&b, cap, M, ne);
    x.next_k = malloc((size_t)cap * cap * sizeof *x.next_k);
    x.sum = malloc((size_t)cap * cap * sizeof *x.sum);
    x.q = malloc((size_t)cap * sizeof *x.q);
    x.best = malloc((size_t)cap * sizeof *x.best);
    ok = ok && x.next_k && x.sum && x.q && x.best;
    int rc = ok ? MSC_OK
                : msc_fail(err, MSC_ENOMEM, "path: out of memory for dp over "
                           "%d shapes, %d candidates", M, cap);

    /* Pi(1): every candidate of G[0], D_r(1) = its D. */
    dp_paths *cur = &a, *next = &b;
    for (int r = 0; !rc && r < G[0].n; r++) {
        cur->choice[(size_t)r * (M - 1)] = r;
        memcpy(path_ext(cur, &x, r, 0), G[0].c[r].map.perm,
               (size_t)ne * sizeof(int));
        cur->D[r] = G[0].c[r].D;
    }
    for (int m = 1; !rc && m <= M - 2; m++) {
        x.m = m;
        x.cur = cur;
        rc = msc_parallel_for(G[m].n, nthreads, best_fit, &x, MSC_STAGE_PATH,
                              NULL, err);
        if (rc)
            break;
        extend_paths(&x, next);
        dp_paths *t = cur;
        cur = next;
        next = t;
        if (prog && prog->fn && prog->fn(prog->ctx, MSC_STAGE_PATH, m, M - 2))
            rc = msc_fail(err, MSC_ECANCELLED, "path: cancelled");
    }
    if (!rc) {
        const msc_pair_graph *last = &G[M - 2];
        int q = 0;
        for (int r = 1; r < last->n; r++)
            if (cur->D[r] < cur->D[q])
                q = r;
        memcpy(choice, cur->choice + (size_t)q * (M - 1),
               (size_t)(M - 1) * sizeof *choice);
    }
    paths_free(&a);
    paths_free(&b);
    free(x.next_k);
    free(x.sum);
    free(x.q);
    free(x.best);
    return rc;
}
