/* A multiple correspondence: its storage and the scores of whatever maps it
 * holds (D_iso, Eqs. 1 and 9; orientation), O(M^2 N-hat^2). The maps are
 * a path's compositions (path_compose.c) or put in by the methods that
 * synchronize (method_sync.c, pipeline.c). */
#include "msc/result.h"

#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"
#include "msc/orientation.h"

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
    free(r->samples);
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
    out->samples = calloc((size_t)M * n_samples, sizeof *out->samples);
    out->pair_D = calloc(np, sizeof *out->pair_D);
    out->pair_orient = calloc(np, sizeof *out->pair_orient);
    out->flip_suspect = calloc(np, 1);
    if ((with_choice && !out->choice) || !out->ext || !out->dense ||
        !out->samples || !out->pair_D || !out->pair_orient ||
        !out->flip_suspect) {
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
    for (int m = 0; m < M; m++)
        memcpy(out->samples + (size_t)m * ns, P[m]->samples,
               (size_t)ns * sizeof *out->samples);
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

int msc_result_vertex_pairs(const msc_result *r, int k, int l, int *vk,
                            int *vl, msc_err *err)
{
    if (!r || k < 0 || l < 0 || k >= r->M || l >= r->M || k == l)
        return msc_fail(err, MSC_EINPUT, "pair %d, %d: need two different "
                        "shapes in 0..%d", k, l, r ? r->M - 1 : -1);
    int ns = r->n_samples, lo = k < l ? k : l, hi = k < l ? l : k;
    const int *map = r->dense + (size_t)msc_pair_index(r->M, lo, hi) * ns;
    const int *sk = r->samples + (size_t)k * ns;
    const int *sl = r->samples + (size_t)l * ns;
    for (int i = 0; i < ns; i++)
        vk[i] = sk[i];
    /* map takes sample i of lo to sample map[i] of hi */
    for (int i = 0; i < ns; i++) {
        if (k < l)
            vl[i] = sl[map[i]];
        else
            vl[map[i]] = sl[i];
    }
    return MSC_OK;
}
