/* Evaluation measures of Sec. 7.1 beyond D and D-tilde (which msc_result
 * carries): the ground-truth error D_grd, Eqs. 7-8. */
#ifndef MSC_METRICS_H
#define MSC_METRICS_H

#include "error.h"
#include "profile.h"
#include "result.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Ground truth of one shape against a common reference (the template the
 * poses were made from): to_ref[v] is the reference point of vertex v (nv
 * ints), from_ref[r] a vertex of this shape at reference point r (nref ints).
 * The true image of vertex v of shape k on shape l is then
 * l.from_ref[k.to_ref[v]]. Identity when both pointers are NULL (same
 * connectivity across the collection). */
typedef struct msc_ground_truth {
    const int *to_ref;
    const int *from_ref;
    int nref;
} msc_ground_truth;

/* Eqs. 7-8 over the dense samples: for every pair k < l and sample a of k,
 * the geodesic distance on l between the true image of a and the sample the
 * map sends it to. P[l]->fields must be present. gt: M entries, or NULL for
 * identity. *dgrd: normalized by each target's maximum geodesic distance (the
 * paper); *dgrd_area (may be NULL): by the square root of its surface area.
 * pair_dgrd (npairs, may be NULL): per pair, max-geodesic normalized. */
int msc_metric_dgrd(const msc_result *r, const msc_profile *const *P,
                    const msc_ground_truth *gt, double *dgrd,
                    double *dgrd_area, double *pair_dgrd, msc_err *err);

/* The sampling floor of D_grd: per pair k < l, the least mean error any
 * bijection between the two sample sets can have (a minimum-cost matching
 * of k's samples' true images to l's samples), averaged over the pairs;
 * max-geodesic normalized. Fields required, as for msc_metric_dgrd.
 * O(M^2 N-hat^3). */
int msc_metric_dgrd_floor(const msc_profile *const *P, int M,
                          const msc_ground_truth *gt, double *floor_dgrd,
                          msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
