/* Ground-truth error of a multiple correspondence, D_grd (Eqs. 7-8). */
#include "msc/metrics.h"

#include "graph/assignment.h"

#include <math.h>
#include <stdlib.h>

static int check_inputs(const msc_result *r, const msc_profile *const *P,
                        const msc_ground_truth *gt, msc_err *err)
{
    if (!r || !P || r->M < 2 || !r->dense)
        return msc_fail(err, MSC_EINPUT, "D_grd: empty result");
    for (int k = 0; k < r->M; k++) {
        const msc_profile *pk = P[k];
        if (!pk || pk->n_samples != r->n_samples || !pk->samples)
            return msc_fail(err, MSC_EINPUT, "D_grd: profile of shape %d "
                            "missing or not of the result's %d samples", k,
                            r->n_samples);
        if (k > 0 && (!pk->fields || !(pk->area > 0) ||
                      !(pk->max_geodesic > 0)))
            return msc_fail(err, MSC_EINPUT, "D_grd: profile of shape %d has "
                            "no distance fields, area or max geodesic; "
                            "compute profiles with keep_fields", k);
        if (gt && (!gt[k].to_ref != !gt[k].from_ref ||
                   (gt[k].from_ref && gt[k].nref < 1)))
            return msc_fail(err, MSC_EINPUT, "D_grd: ground truth of shape "
                            "%d must give both to_ref and from_ref (with nref "
                            "> 0) or neither", k);
    }
    return MSC_OK;
}

/* The true image on shape l of vertex s of shape k, through the common
 * reference; identity where a shape has no ground-truth arrays. */
static int true_image(const msc_ground_truth *gt, const msc_profile *const *P,
                      int k, int l, int s, int *t, msc_err *err)
{
    int ref = gt && gt[k].to_ref ? gt[k].to_ref[s] : s;
    int nref = gt && gt[l].from_ref ? gt[l].nref : P[l]->nv;
    if (ref < 0 || ref >= nref)
        return msc_fail(err, MSC_EINPUT, "D_grd: ground truth sends vertex %d "
                        "of shape %d to reference point %d, outside shape %d's "
                        "0..%d", s, k, ref, l, nref - 1);
    int v = gt && gt[l].from_ref ? gt[l].from_ref[ref] : ref;
    if (v < 0 || v >= P[l]->nv)
        return msc_fail(err, MSC_EINPUT, "D_grd: ground truth of shape %d "
                        "gives vertex %d for reference point %d; it has %d "
                        "vertices", l, v, ref, P[l]->nv);
    *t = v;
    return MSC_OK;
}

/* Eq. 8 for pair p = (k, l): mean over the dense samples of k of the
 * geodesic distance on l (fields of l, normalized by its max geodesic)
 * between the true image and the mapped sample. */
static int pair_error(const msc_result *r, const msc_profile *const *P,
                      const msc_ground_truth *gt, int p, int k, int l,
                      double *mean, msc_err *err)
{
    const msc_profile *pk = P[k], *pl = P[l];
    int n = r->n_samples;
    double sum = 0;
    for (int a = 0; a < n; a++) {
        int s = pk->samples[a], b = r->dense[(size_t)p * n + a], t = 0;
        if (s < 0 || s >= pk->nv || b < 0 || b >= n)
            return msc_fail(err, MSC_EINPUT, "D_grd: pair (%d, %d) maps "
                            "sample %d to %d; samples are 0..%d", k, l, a, b,
                            n - 1);
        int rc = true_image(gt, P, k, l, s, &t, err);
        if (rc)
            return rc;
        double e = pl->fields[(size_t)b * pl->nv + t];
        if (!isfinite(e))
            return msc_fail(err, MSC_EINPUT, "D_grd: the true image of "
                            "sample %d of shape %d is vertex %d of shape %d, "
                            "which no triangle uses", a, k, t, l);
        sum += e;
    }
    *mean = sum / n;
    return MSC_OK;
}

int msc_metric_dgrd(const msc_result *r, const msc_profile *const *P,
                    const msc_ground_truth *gt, double *dgrd,
                    double *dgrd_area, double *pair_dgrd, msc_err *err)
{
    int rc = check_inputs(r, P, gt, err);
    if (rc)
        return rc;
    double sum = 0, sum_area = 0;
    int p = 0; /* pairs in msc_pair_index order: (0,1), (0,2), ..., (1,2) */
    for (int k = 0; k < r->M; k++)
        for (int l = k + 1; l < r->M; l++, p++) {
            double e = 0;
            rc = pair_error(r, P, gt, p, k, l, &e, err);
            if (rc)
                return rc;
            if (pair_dgrd)
                pair_dgrd[p] = e;
            sum += e;
            sum_area += e * P[l]->max_geodesic / sqrt(P[l]->area);
        }
    *dgrd = sum / p;
    if (dgrd_area)
        *dgrd_area = sum_area / p;
    return MSC_OK;
}

int msc_metric_dgrd_floor(const msc_profile *const *P, int M,
                          const msc_ground_truth *gt, double *floor_dgrd,
                          msc_err *err)
{
    if (!P || M < 2 || !P[0] || !floor_dgrd)
        return msc_fail(err, MSC_EINPUT, "D_grd floor: need 2 or more profiles");
    int n = P[0]->n_samples;
    for (int k = 0; k < M; k++)
        if (!P[k] || !P[k]->fields || P[k]->n_samples != n)
            return msc_fail(err, MSC_EINPUT, "D_grd floor: profile %d lacks "
                            "distance fields or has another sample count", k);
    double *cost = malloc((size_t)n * n * sizeof *cost), sum = 0;
    int *assign = malloc((size_t)n * sizeof *assign), pairs = 0, rc = MSC_OK;
    if (!cost || !assign)
        rc = msc_fail(err, MSC_ENOMEM, "D_grd floor: out of memory");
    for (int k = 0; !rc && k < M; k++)
        for (int l = k + 1; !rc && l < M; l++) {
            for (int a = 0; !rc && a < n; a++) {
                int t = 0;
                rc = true_image(gt, P, k, l, P[k]->samples[a], &t, err);
                for (int b = 0; !rc && b < n; b++) {
                    double e = P[l]->fields[(size_t)b * P[l]->nv + t];
                    cost[(size_t)a * n + b] = isfinite(e) ? e : 1e9;
                }
            }
            double total = 0;
            if (!rc)
                rc = msc_assignment_solve(cost, n, assign, &total, err);
            sum += total / n;
            pairs++;
        }
    free(cost);
    free(assign);
    if (!rc)
        *floor_dgrd = sum / pairs;
    return rc;
}
