/* The dynamic program of Fig. 3 (Eqs. 4-6) priced as the paper writes it: a
 * kept path carries its composed dense maps from every earlier shape to its
 * last shape, and appending a candidate prices each new induced pair by D_iso
 * of the composed dense map.
 *
 * Path r of step m ends at shape m and holds comp_k = k -> m for k < m
 * (N-hat ints each). Appending candidate p of G[m] (dense map d_p, m -> m+1)
 * induces k -> m+1 = d_p o comp_k, priced by msc_diso, and the pair (m, m+1)
 * costs the candidate's D. Eq. 6 for p: the r minimizing D_r(m) + sum over
 * k <= m of those prices, summed in that order (D_r first, k ascending, the
 * candidate's D last), ties to the smallest r; Eq. 5 extends r by p. The
 * final pick is by msc_path_price_composed (Eq. 1 summed in pair order): it
 * equals the accumulated total / npairs up to rounding, and picking by it
 * makes the returned path the least-D kept path as any report prices it.
 *
 * Deviation from the paper: none in the result. Eq. 6 is solved with an
 * early stop, exact: the paths are visited by increasing D_r (ties: smaller
 * r), and a path's pricing stops once its partial sum can no longer win;
 * prices are >= 0 and adding a non-negative double never decreases a sum, so
 * a stopped path's total could not have won, and the winner's total is
 * summed in the order above, bit for bit.
 *
 * Each candidate p is solved and extended on its own (msc_parallel_for; it
 * reads the step's paths and writes only its own next path), so the result
 * does not depend on the thread count. Cost: up to m R^2 D_iso evaluations
 * of O(N-hat^2) at step m, O(M^2 R^2 N-hat^2) in all, as Sec. 6 counts;
 * composing a map is O(N-hat), never the cost. */
#include "path/path_dp_composed.h"

#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"
#include "msc/result.h"
#include "msc/parallel.h"
#include "util/perm.h"

typedef struct cp_paths {
    int *choice; /* cap*(M-1): path r's choices at [r*(M-1)] */
    int *comp;   /* cap*(M-1)*ns: composed dense map k -> last shape of path
                    r at [(r*(M-1) + k)*ns] */
    double *D;   /* cap: accumulated sum of pair prices */
} cp_paths;

typedef struct cp_order {
    double D;
    int r;
} cp_order;

typedef struct cp_ctx {
    const msc_profile *const *P;
    const msc_pair_graph *G;
    int M, ns, m;         /* m: current step; paths of cur end at shape m */
    const int *ident;     /* ns: 0..ns-1, the sample side of shape k */
    const cp_paths *cur;
    cp_paths *next;
    const cp_order *order; /* G[m-1].n: cur's paths by (D, r) */
    int *scratch;          /* cap*ns: candidate p's induced map at [p*ns] */
    double *final_D;       /* cap: the kept paths' D, for the final pick */
} cp_ctx;

static int *comp_map(const cp_paths *d, const cp_ctx *x, int r, int k)
{
    return d->comp + ((size_t)r * (x->M - 1) + k) * x->ns;
}

/* Eq. 6 for candidate p of G[m], then Eq. 5 into next's path p. */
static int fit_and_extend(void *ctx, int p, msc_err *err)
{
    (void)err;
    cp_ctx *x = ctx;
    int m = x->m, M = x->M, ns = x->ns, nr = x->G[m - 1].n;
    const msc_candidate *cand = &x->G[m].c[p];
    const double *gl = x->P[m + 1]->geo;
    int *map = x->scratch + (size_t)p * ns, q = -1;
    double best = 0;
    for (int i = 0; i < nr; i++) {
        int r = x->order[i].r;
        double t = x->cur->D[r];
        int k = 0;
        for (; k < m; k++) {
            if (q >= 0 && (t > best || (t == best && r > q)))
                break;
            msc_perm_compose(cand->dense, comp_map(x->cur, x, r, k), ns, map);
            t += msc_diso(x->P[k]->geo, ns, gl, ns, x->ident, map, ns);
        }
        if (k < m)
            continue;
        t += cand->D;
        if (q < 0 || t < best || (t == best && r < q)) {
            best = t;
            q = r;
        }
    }
    int *ch = x->next->choice + (size_t)p * (M - 1);
    memcpy(ch, x->cur->choice + (size_t)q * (M - 1), (size_t)m * sizeof *ch);
    ch[m] = p;
    for (int k = 0; k < m; k++)
        msc_perm_compose(cand->dense, comp_map(x->cur, x, q, k), ns,
                comp_map(x->next, x, p, k));
    memcpy(comp_map(x->next, x, p, m), cand->dense, (size_t)ns * sizeof(int));
    x->next->D[p] = best;
    return MSC_OK;
}

static int cmp_order(const void *a, const void *b)
{
    const cp_order *u = a, *v = b;
    if (u->D != v->D)
        return u->D < v->D ? -1 : 1;
    return (u->r > v->r) - (u->r < v->r);
}

static int price_kept(void *ctx, int r, msc_err *err)
{
    cp_ctx *x = ctx;
    double *pair_D = malloc((size_t)msc_npairs(x->M) * sizeof *pair_D);
    if (!pair_D)
        return msc_fail(err, MSC_ENOMEM, "path: out of memory for the prices "
                        "of %d pairs", msc_npairs(x->M));
    int rc = msc_path_price_composed(x->P, x->G, x->M,
                                     x->cur->choice + (size_t)r * (x->M - 1),
                                     pair_D, &x->final_D[r], err);
    free(pair_D);
    return rc;
}

static void paths_free(cp_paths *d)
{
    free(d->choice);
    free(d->comp);
    free(d->D);
}

static int paths_alloc(cp_paths *d, int cap, int M, int ns)
{
    d->choice = malloc((size_t)cap * (M - 1) * sizeof *d->choice);
    d->comp = malloc((size_t)cap * (M - 1) * ns * sizeof *d->comp);
    d->D = malloc((size_t)cap * sizeof *d->D);
    return d->choice && d->comp && d->D;
}

int msc_path_dp_composed(const msc_profile *const *P, const msc_pair_graph *G,
                         int M, int nthreads, const msc_progress *prog,
                         int *choice, msc_err *err)
{
    if (!P || !G || !choice)
        return msc_fail(err, MSC_EINPUT, "path: no profiles, pair graphs or "
                        "choice vector given");
    int ns = P[0]->n_samples, cap = 0;
    for (int m = 0; m < M - 1; m++)
        if (G[m].n > cap)
            cap = G[m].n;
    cp_paths a = {0}, b = {0};
    int ok = paths_alloc(&a, cap, M, ns) && paths_alloc(&b, cap, M, ns);
    int *ident = malloc((size_t)ns * sizeof *ident);
    int *scratch = malloc((size_t)cap * ns * sizeof *scratch);
    cp_order *order = malloc((size_t)cap * sizeof *order);
    double *final_D = malloc((size_t)cap * sizeof *final_D);
    ok = ok && ident && scratch && order && final_D;
    int rc = ok ? MSC_OK
                : msc_fail(err, MSC_ENOMEM, "path: out of memory for dp over "
                           "%d shapes, %d candidates, %d samples (composed "
                           "pricing)", M, cap, ns);
    cp_ctx x = {.P = P, .G = G, .M = M, .ns = ns, .ident = ident,
                .order = order, .scratch = scratch, .final_D = final_D};

    /* Pi(1): every candidate of G[0], D_r(1) = its D. */
    cp_paths *cur = &a, *next = &b;
    for (int i = 0; !rc && i < ns; i++)
        ident[i] = i;
    for (int r = 0; !rc && r < G[0].n; r++) {
        cur->choice[(size_t)r * (M - 1)] = r;
        memcpy(comp_map(cur, &x, r, 0), G[0].c[r].dense,
               (size_t)ns * sizeof(int));
        cur->D[r] = G[0].c[r].D;
    }
    for (int m = 1; !rc && m <= M - 2; m++) {
        int nr = G[m - 1].n;
        for (int r = 0; r < nr; r++)
            order[r] = (cp_order){cur->D[r], r};
        qsort(order, (size_t)nr, sizeof *order, cmp_order);
        x.m = m;
        x.cur = cur;
        x.next = next;
        rc = msc_parallel_for(G[m].n, nthreads, fit_and_extend, &x,
                              MSC_STAGE_PATH, NULL, err);
        if (rc)
            break;
        cp_paths *t = cur;
        cur = next;
        next = t;
        if (prog && prog->fn && prog->fn(prog->ctx, MSC_STAGE_PATH, m, M - 2))
            rc = msc_fail(err, MSC_ECANCELLED, "path: cancelled");
    }
    if (!rc) {
        int n = G[M - 2].n;
        x.cur = cur;
        rc = msc_parallel_for(n, nthreads, price_kept, &x, MSC_STAGE_PATH,
                              NULL, err);
        int q = 0;
        for (int r = 1; !rc && r < n; r++)
            if (final_D[r] < final_D[q])
                q = r;
        if (!rc)
            memcpy(choice, cur->choice + (size_t)q * (M - 1),
                   (size_t)(M - 1) * sizeof *choice);
    }
    paths_free(&a);
    paths_free(&b);
    free(ident);
    free(scratch);
    free(order);
    free(final_D);
    return rc;
}

int msc_path_price_composed(const msc_profile *const *P,
                            const msc_pair_graph *G, int M, const int *choice,
                            double *pair_D, double *D, msc_err *err)
{
    if (!P || !G || !choice || !pair_D || !D)
        return msc_fail(err, MSC_EINPUT, "path: no profiles, pair graphs, "
                        "choice vector or output given");
    /* msc_path_check does not see the choice vector; a bad index would read
     * past a candidate array. */
    for (int m = 0; m < M - 1; m++)
        if (choice[m] < 0 || choice[m] >= G[m].n)
            return msc_fail(err, MSC_EINPUT, "path: choice %d for pair %d-%d "
                            "is out of range (%d candidates)", choice[m], m,
                            m + 1, G[m].n);
    int ns = P[0]->n_samples;
    int *ident = malloc((size_t)ns * sizeof *ident);
    int *map = malloc((size_t)ns * sizeof *map);
    if (!ident || !map) {
        free(ident);
        free(map);
        return msc_fail(err, MSC_ENOMEM, "path: out of memory for a dense map "
                        "of %d samples", ns);
    }
    for (int i = 0; i < ns; i++)
        ident[i] = i;
    for (int k = 0; k < M - 1; k++) {
        const msc_candidate *c = &G[k].c[choice[k]];
        memcpy(map, c->dense, (size_t)ns * sizeof *map);
        pair_D[msc_pair_index(M, k, k + 1)] = c->D;
        for (int l = k + 2; l < M; l++) {
            /* Extended in place: map k -> l-1 becomes k -> l. */
            msc_perm_compose(G[l - 1].c[choice[l - 1]].dense, map, ns, map);
            pair_D[msc_pair_index(M, k, l)] =
                msc_diso(P[k]->geo, ns, P[l]->geo, ns, ident, map, ns);
        }
    }
    free(ident);
    free(map);
    double sum = 0;
    for (int p = 0; p < msc_npairs(M); p++)
        sum += pair_D[p];
    *D = sum / msc_npairs(M);
    return MSC_OK;
}
