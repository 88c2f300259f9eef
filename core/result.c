/* A multiple correspondence from a path: composing the M-1 chosen maps into
 * all M(M-1)/2 pairwise maps and pricing each (Sec. 5.1, Eqs. 1, 3 and 9).
 * Composition makes the maps consistent by construction; the prices are
 * those of the paper: each pair's composed extremity map evaluated by its own
 * dense matching (pair_price.h). Cost: O(M^2 N-hat^2) for composing and for
 * pair_D_composed, plus the matchings not already in the memo. */
#include "result.h"

#include <stdlib.h>
#include <string.h>

#include "distortion.h"
#include "path_impl.h"

int msc_npairs(int M)
{
    return M < 2 ? 0 : M * (M - 1) / 2;
}

int msc_pair_index(int M, int k, int l)
{
    if (k < 0 || l <= k || l >= M)
        return -1;
    return k * (2 * M - k - 1) / 2 + (l - k - 1);
}

void msc_result_free(msc_result *r)
{
    if (!r)
        return;
    free(r->choice);
    free(r->ext);
    free(r->dense);
    free(r->pair_D);
    free(r->pair_D_composed);
    memset(r, 0, sizeof *r);
}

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
            for (int i = 0; i < n; i++)
                out[i] = step[prev ? prev[i] : i];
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

int msc_result_build(const msc_profile *const *P, const msc_pair_graph *G,
                     int M, const int *choice, msc_prices *pm, int nthreads,
                     msc_result *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int ne = P[0]->n_ext, ns = P[0]->n_samples, np = msc_npairs(M);
    out->M = M;
    out->n_ext = ne;
    out->n_samples = ns;
    out->choice = malloc((size_t)(M - 1) * sizeof *out->choice);
    out->ext = malloc((size_t)np * ne * sizeof *out->ext);
    out->dense = malloc((size_t)np * ns * sizeof *out->dense);
    out->pair_D = malloc((size_t)np * sizeof *out->pair_D);
    out->pair_D_composed = malloc((size_t)np * sizeof *out->pair_D_composed);
    int *ident = malloc((size_t)ns * sizeof *ident);
    if (!out->choice || !out->ext || !out->dense || !out->pair_D ||
        !out->pair_D_composed || !ident) {
        free(ident);
        msc_result_free(out);
        return msc_fail(err, MSC_ENOMEM,
                        "path: out of memory for %d pairwise maps of %d samples",
                        np, ns);
    }
    memcpy(out->choice, choice, (size_t)(M - 1) * sizeof *choice);
    msc_path_compose_ext(G, M, choice, out->ext);
    compose_rows(G, M, choice, ns, 1, out->dense);
    for (int i = 0; i < ns; i++)
        ident[i] = i;
    for (int k = 0; k < M - 1; k++)
        for (int l = k + 1; l < M; l++) {
            int p = msc_pair_index(M, k, l);
            out->pair_D_composed[p] = msc_diso(P[k]->geo, ns, P[l]->geo, ns,
                                               ident, out->dense + (size_t)p * ns,
                                               ns);
        }
    free(ident);

    int rc = MSC_OK;
    for (int k = 0; k < M - 1 && !rc; k++)
        for (int l = k + 2; l < M && !rc; l++)
            rc = msc_prices_want(pm, k, l,
                                 out->ext + (size_t)msc_pair_index(M, k, l) * ne,
                                 err);
    if (!rc)
        rc = msc_prices_settle(pm, nthreads, err);
    if (!rc)
        rc = msc_path_price(G, M, choice, out->ext, pm, out->pair_D, &out->D,
                            err);
    if (rc) {
        msc_result_free(out);
        return rc;
    }
    double path_sum = 0;
    for (int m = 0; m < M - 1; m++)
        path_sum += out->pair_D[msc_pair_index(M, m, m + 1)];
    out->D_tilde = path_sum / (M - 1);
    return MSC_OK;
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
    msc_prices *pm;
    rc = msc_prices_new(P, M, &pm, err);
    if (rc)
        return rc;
    rc = msc_result_build(P, G, M, choice, pm, 1, out, err);
    msc_prices_free(pm);
    return rc;
}
