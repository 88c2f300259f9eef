/* A multiple correspondence: its storage, the composition of a path's M-1
 * chosen maps into all M(M-1)/2 pairwise maps (Sec. 5.1), and the scores of
 * whatever maps it holds (D_iso, Eqs. 1 and 9; orientation). Composition
 * makes the maps consistent by construction. Cost: O(M^2 N-hat^2). */
#include "msc/result.h"

#include <stdlib.h>
#include <string.h>

#include "distortion.h"
#include "msc/orientation.h"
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
    free(r->pair_orient);
    free(r->flip_suspect);
    memset(r, 0, sizeof *r);
}

int msc_result_alloc(msc_result *out, int M, int n_ext, int n_samples,
                     int with_choice, msc_err *err)
{
    memset(out, 0, sizeof *out);
    size_t np = (size_t)msc_npairs(M);
    out->M = M;
    out->n_ext = n_ext;
    out->n_samples = n_samples;
    out->choice = with_choice ? calloc((size_t)M, sizeof *out->choice) : NULL;
    out->ext = calloc(np * n_ext, sizeof *out->ext);
    out->dense = calloc(np * n_samples, sizeof *out->dense);
    out->pair_D = calloc(np, sizeof *out->pair_D);
    out->pair_orient = calloc(np, sizeof *out->pair_orient);
    out->flip_suspect = calloc(np, 1);
    if ((with_choice && !out->choice) || !out->ext || !out->dense ||
        !out->pair_D || !out->pair_orient || !out->flip_suspect) {
        msc_result_free(out);
        return msc_fail(err, MSC_ENOMEM, "out of memory for %zu pairwise "
                        "maps of %d samples", np, n_samples);
    }
    return MSC_OK;
}

void msc_result_score(const msc_profile *const *P, msc_result *out)
{
    int M = out->M, ns = out->n_samples, np = msc_npairs(M);
    double sum = 0, path_sum = 0;
    for (int k = 0; k < M - 1; k++)
        for (int l = k + 1; l < M; l++) {
            int p = msc_pair_index(M, k, l);
            const int *map = out->dense + (size_t)p * ns;
            out->pair_D[p] = msc_diso_map(P[k]->geo, P[l]->geo, map, ns);
            out->pair_orient[p] = msc_orientation_score(P[k], P[l], map);
            out->flip_suspect[p] = out->pair_orient[p] < MSC_ORIENT_FLIP_BELOW;
        }
    /* Summed in pair order, so every method's D is computed the same way. */
    for (int p = 0; p < np; p++)
        sum += out->pair_D[p];
    for (int m = 0; m < M - 1; m++)
        path_sum += out->pair_D[msc_pair_index(M, m, m + 1)];
    out->D = sum / np;
    out->D_tilde = path_sum / (M - 1);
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
