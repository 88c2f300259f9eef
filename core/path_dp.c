/* The dynamic program of Fig. 3 (Eqs. 4-6): one path kept per candidate of
 * the newest pair graph, each extended by the best fit among the previous
 * step's paths.
 *
 * A kept path carries, besides its choices, its composed dense maps from every
 * earlier shape to its last shape, so appending candidate p prices the m new
 * induced maps psi_{k,m+1} = dense_p o comp_k by D_iso alone (no matching;
 * Sec. 6 and DESIGN.md). Pricing all (r, p) at step m is m R^2 evaluations
 * of O(N-hat^2); over all steps O(M^2 R^2 N-hat^2), the cost of the stage.
 *
 * Both terms of each evaluation are pulled back into shape m's sample
 * indexing (path_kernel.c): the target side depends only on p, the source
 * side only on (r, k), so each is gathered once and reused R times, and the
 * inner loop is a contiguous L1 sum. The work is split over paths r, each
 * writing its own row of prices; choices are then made serially in a fixed
 * order, so the result does not depend on the thread count. */
#include "path_impl.h"

#include <stdlib.h>
#include <string.h>

#include "parallel.h"

typedef struct dp_paths {
    int *choice;  /* cap*(M-1): choices of path r at [r*(M-1)] */
    int *comp;    /* cap*(M-1)*ns: dense map shape k -> last shape of path r
                     at [(r*(M-1) + k)*ns] */
    double *D;    /* cap: accumulated sum of pair distortions */
} dp_paths;

typedef struct dp_ctx {
    const msc_profile *const *P;
    const msc_pair_graph *G;
    int M, ns, m;   /* m: current step; paths end at shape m */
    msc_pack pk;
    const dp_paths *cur;
    double *H;      /* G[m].n * pk.len: shape m+1 pulled back through dense_p */
    double *S;      /* G[m-1].n * G[m].n: price of the m-1 earlier new maps */
} dp_ctx;

static int *path_comp(const dp_paths *d, const dp_ctx *x, int r, int k)
{
    return d->comp + ((size_t)r * (x->M - 1) + k) * x->ns;
}

static int pull_target(void *ctx, int p, msc_err *err)
{
    (void)err;
    dp_ctx *x = ctx;
    msc_pack_pullback(&x->pk, x->P[x->m + 1]->geo, x->G[x->m].c[p].dense,
                      x->H + (size_t)p * x->pk.len);
    return MSC_OK;
}

/* S[r][p] = sum_{k<m} D(dense_p o comp_k of path r), in k order. */
static int price_path(void *ctx, int r, msc_err *err)
{
    dp_ctx *x = ctx;
    int np = x->G[x->m].n;
    double *S = x->S + (size_t)r * np;
    double *F = malloc(x->pk.len * sizeof *F);
    int *inv = malloc((size_t)x->ns * sizeof *inv);
    if (!F || !inv) {
        free(F);
        free(inv);
        return msc_fail(err, MSC_ENOMEM, "path: out of memory in dp");
    }
    for (int p = 0; p < np; p++)
        S[p] = 0;
    for (int k = 0; k < x->m; k++) {
        msc_perm_invert(path_comp(x->cur, x, r, k), x->ns, inv);
        msc_pack_pullback(&x->pk, x->P[k]->geo, inv, F);
        for (int p = 0; p < np; p++)
            S[p] += x->pk.scale *
                    msc_pack_l1(&x->pk, F, x->H + (size_t)p * x->pk.len);
    }
    free(F);
    free(inv);
    return MSC_OK;
}

/* Eq. 5 for every p: the best fit q (Eq. 6, ties to the smallest q) extended
 * by candidate p of G[m], into next. */
static void extend_paths(const dp_ctx *x, dp_paths *next)
{
    int m = x->m, M = x->M, ns = x->ns, nr = x->G[m - 1].n;
    const msc_pair_graph *g = &x->G[m];
    for (int p = 0; p < g->n; p++) {
        int q = 0;
        double best = 0;
        for (int r = 0; r < nr; r++) {
            double t = x->cur->D[r] + x->S[(size_t)r * g->n + p] + g->c[p].D;
            if (r == 0 || t < best) {
                best = t;
                q = r;
            }
        }
        const int *dp = g->c[p].dense;
        memcpy(next->choice + (size_t)p * (M - 1),
               x->cur->choice + (size_t)q * (M - 1), (size_t)m * sizeof(int));
        next->choice[(size_t)p * (M - 1) + m] = p;
        for (int k = 0; k < m; k++) {
            const int *from = path_comp(x->cur, x, q, k);
            int *to = path_comp(next, x, p, k);
            for (int i = 0; i < ns; i++)
                to[i] = dp[from[i]];
        }
        memcpy(path_comp(next, x, p, m), dp, (size_t)ns * sizeof(int));
        next->D[p] = best;
    }
}

static void paths_free(dp_paths *d)
{
    free(d->choice);
    free(d->comp);
    free(d->D);
}

static int paths_alloc(dp_paths *d, int cap, int M, int ns)
{
    d->choice = malloc((size_t)cap * (M - 1) * sizeof *d->choice);
    d->comp = malloc((size_t)cap * (M - 1) * ns * sizeof *d->comp);
    d->D = malloc((size_t)cap * sizeof *d->D);
    return d->choice && d->comp && d->D;
}

int msc_path_dp(const msc_profile *const *P, const msc_pair_graph *G, int M,
                int nthreads, const msc_progress *prog, int *choice,
                msc_err *err)
{
    int ns = P[0]->n_samples, cap = 0;
    for (int m = 0; m < M - 1; m++)
        if (G[m].n > cap)
            cap = G[m].n;
    dp_ctx x = {.P = P, .G = G, .M = M, .ns = ns};
    msc_pack_init(&x.pk, P, M);
    dp_paths a = {0}, b = {0};
    int ok = paths_alloc(&a, cap, M, ns) && paths_alloc(&b, cap, M, ns);
    if (M > 2) {
        x.H = malloc((size_t)cap * x.pk.len * sizeof *x.H);
        x.S = malloc((size_t)cap * cap * sizeof *x.S);
        ok = ok && x.H && x.S;
    }
    int rc = ok ? MSC_OK
                : msc_fail(err, MSC_ENOMEM, "path: out of memory for dp over "
                           "%d shapes, %d candidates, %d samples", M, cap, ns);

    /* Pi(1): every candidate of G[0], D_r(1) = its D. */
    dp_paths *cur = &a, *next = &b;
    for (int r = 0; !rc && r < G[0].n; r++) {
        cur->choice[(size_t)r * (M - 1)] = r;
        memcpy(path_comp(cur, &x, r, 0), G[0].c[r].dense,
               (size_t)ns * sizeof(int));
        cur->D[r] = G[0].c[r].D;
    }
    for (int m = 1; !rc && m <= M - 2; m++) {
        x.m = m;
        x.cur = cur;
        rc = msc_parallel_for(G[m].n, nthreads, pull_target, &x,
                              MSC_STAGE_PATH, NULL, err);
        if (!rc)
            rc = msc_parallel_for(G[m - 1].n, nthreads, price_path, &x,
                                  MSC_STAGE_PATH, NULL, err);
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
    free(x.H);
    free(x.S);
    return rc;
}
