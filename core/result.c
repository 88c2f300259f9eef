/* A multiple correspondence from a path: composing the M-1 chosen maps into
 * all M(M-1)/2 pairwise maps and pricing each (Sec. 5.1, Eqs. 1 and 9).
 * Composition makes the maps consistent by construction. Cost: O(M^2 N-hat^2)
 * for the M(M-1)/2 D_iso evaluations. */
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
    memset(r, 0, sizeof *r);
}

/* Row (k, l) from row (k, l-1) (or the identity when l = k+1) followed by
 * the chosen candidate of pair graph l-1. */
static void compose_row(const int *prev, const int *step, int n, int *out)
{
    for (int i = 0; i < n; i++)
        out[i] = step[prev ? prev[i] : i];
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

    int ne = P[0]->n_ext, ns = P[0]->n_samples, np = msc_npairs(M);
    out->M = M;
    out->n_ext = ne;
    out->n_samples = ns;
    out->choice = malloc((size_t)(M - 1) * sizeof *out->choice);
    out->ext = malloc((size_t)np * ne * sizeof *out->ext);
    out->dense = malloc((size_t)np * ns * sizeof *out->dense);
    out->pair_D = malloc((size_t)np * sizeof *out->pair_D);
    int *ident = malloc((size_t)ns * sizeof *ident);
    if (!out->choice || !out->ext || !out->dense || !out->pair_D || !ident) {
        free(ident);
        msc_result_free(out);
        return msc_fail(err, MSC_ENOMEM,
                        "path: out of memory for %d pairwise maps of %d samples",
                        np, ns);
    }
    memcpy(out->choice, choice, (size_t)(M - 1) * sizeof *choice);
    for (int i = 0; i < ns; i++)
        ident[i] = i;

    double sum = 0, path_sum = 0;
    for (int k = 0; k < M - 1; k++) {
        for (int l = k + 1; l < M; l++) {
            const msc_candidate *c = &G[l - 1].c[choice[l - 1]];
            int p = msc_pair_index(M, k, l), q = p - 1; /* q: pair (k, l-1) */
            int first = l == k + 1;
            compose_row(first ? NULL : out->ext + (size_t)q * ne, c->map.perm,
                        ne, out->ext + (size_t)p * ne);
            compose_row(first ? NULL : out->dense + (size_t)q * ns, c->dense,
                        ns, out->dense + (size_t)p * ns);
            out->pair_D[p] = msc_diso(P[k]->geo, ns, P[l]->geo, ns, ident,
                                      out->dense + (size_t)p * ns, ns);
        }
    }
    /* Summed in pair order, so every method's D is computed the same way. */
    for (int p = 0; p < np; p++)
        sum += out->pair_D[p];
    for (int m = 0; m < M - 1; m++)
        path_sum += out->pair_D[msc_pair_index(M, m, m + 1)];
    out->D = sum / np;
    out->D_tilde = path_sum / (M - 1);
    free(ident);
    return MSC_OK;
}
