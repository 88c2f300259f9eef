/* A path's M-1 chosen maps composed into all M(M-1)/2 pairwise maps
 * (Sec. 5.1), which makes them consistent by construction, and the path's
 * price (Eq. 1) from the consecutive candidates' D and the memo's Eq. 3
 * prices (path_price.h). Composition is O(M^2 (N + N-hat)). */
#include "path/path_impl.h"

#include <string.h>

#include "util/perm.h"

/* All rows (k, l) of a pairwise-map array (n ints per row, pair order):
 * row (k, l) is row (k, l-1) (the identity when l = k+1) followed by the map
 * step(l-1) of the chosen candidate of pair graph l-1. */
static void compose_rows(const msc_pair_graph *G, int M, const int *choice,
                         int n, int dense, int *rows)
{
    for (int k = 0; k < M - 1; k++)
        for (int l = k + 1; l < M; l++) {
            const msc_candidate *c = &G[l - 1].c[choice[l - 1]];
            const int *step = dense ? c->dense : c->map.perm;
            int p = msc_pair_index(M, k, l);
            const int *prev = l == k + 1 ? NULL : rows + (size_t)(p - 1) * n;
            int *out = rows + (size_t)p * n;
            if (prev)
                msc_perm_compose(step, prev, n, out);
            else
                memcpy(out, step, (size_t)n * sizeof *out);
        }
}

void msc_path_compose_ext(const msc_pair_graph *G, int M, const int *choice,
                          int *ext)
{
    compose_rows(G, M, choice, G[0].n_ext, 0, ext);
}

int msc_path_price(const msc_pair_graph *G, int M, const int *choice,
                   const int *ext, msc_prices *pm, double *pair_D, double *D,
                   msc_err *err)
{
    int ne = G[0].n_ext, np = msc_npairs(M);
    for (int k = 0; k < M - 1; k++)
        for (int l = k + 1; l < M; l++) {
            int p = msc_pair_index(M, k, l);
            if (l == k + 1) {
                pair_D[p] = G[k].c[choice[k]].D;
                continue;
            }
            int rc = msc_prices_get(pm, k, l, ext + (size_t)p * ne, &pair_D[p],
                                    err);
            if (rc)
                return rc;
        }
    /* Summed in pair order, so every method's D is computed the same way. */
    double sum = 0;
    for (int p = 0; p < np; p++)
        sum += pair_D[p];
    *D = sum / np;
    return MSC_OK;
}

void msc_result_compose(const msc_pair_graph *G, int M, const int *choice,
                        msc_result *out)
{
    if (out->choice)
        memcpy(out->choice, choice, (size_t)(M - 1) * sizeof *choice);
    msc_path_compose_ext(G, M, choice, out->ext);
    compose_rows(G, M, choice, out->n_samples, 1, out->dense);
}

int msc_result_from_path(const msc_profile *const *P,
                         const msc_pair_graph *G, int M, const int *choice,
                         msc_result *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int rc = msc_path_check(P, G, M, err);
    if (rc)
        return rc;
    if (!choice)
        return msc_fail(err, MSC_EINPUT, "path: no choice vector given");
    for (int m = 0; m < M - 1; m++)
        if (choice[m] < 0 || choice[m] >= G[m].n)
            return msc_fail(err, MSC_EINPUT,
                            "path: choice %d for pair %d-%d is out of range "
                            "(the pair graph has %d candidates)",
                            choice[m], m, m + 1, G[m].n);
    if ((rc = msc_result_alloc(out, M, P[0]->n_ext, P[0]->n_samples, 1,
                               err)))
        return rc;
    msc_result_compose(G, M, choice, out);
    msc_result_score(P, out);
    return MSC_OK;
}
