/* Dense evaluation of a coarse map (Sec. 4.2, Eq. 3). */
#ifndef MSC_DENSE_H
#define MSC_DENSE_H

#include "error.h"
#include "profile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The outlier cut of Sec. 4.2 on n individual distortions (inner sums of
 * Eq. 2): sorted ascending, the first jump between consecutive values larger
 * than the sum of the first two differences marks the cut; pairs with a value
 * larger than the value before the jump are dropped. keep: n flags.
 * Returns the number kept (all n when there is no such jump or n < 3). */
int msc_outlier_cut(const double *indiv, int n, unsigned char *keep);

/* Dense map for the extremity map perm (a -> b): cost c_ab (inner sum of
 * Eq. 2 over the extremity pairs kept by the outlier cut), minimum-cost
 * perfect matching over the n_samples samples, and D = D_iso of that dense
 * map (Eq. 3). perm: a->n_ext ints, a bijection. dense: a->n_samples ints,
 * sample i of a -> sample dense[i] of b. D may be NULL. Fails (MSC_EINPUT)
 * on profiles that cannot be paired, a perm that is not a bijection, or
 * non-finite distances. One workspace allocation of n_samples^2 doubles
 * (plus the assignment solver's O(n_samples)); O(n_samples^2 n_ext) for the
 * costs, O(n_samples^3) worst case for the matching. */
int msc_dense_map(const msc_profile *a, const msc_profile *b, const int *perm,
                  int *dense, double *D, msc_err *err);

/* How a dense map is solved beyond Sec. 4.2. Zeroed, it is the paper's. */
typedef struct msc_dense_opts {
    double orient_weight; /* lambda: weight of the orientation term (orientation.h)
                             added to each cost, lambda times the mean over
                             anchor pairs of -sin_a * sin_b; 0 = off. Ignored
                             for pairs where msc_orientation_usable is 0. */
    int refine_rounds;    /* re-solves with every current match as an anchor
                             (and the first MSC_ORIENT_LANDMARKS matches as
                             orientation anchors); stops early once a round
                             changes nothing. O(n_samples^3) each. */
} msc_dense_opts;

/* msc_dense_map with opt (NULL = the paper's): the matching of Sec. 4.2,
 * orientation-aware when opt->orient_weight > 0, then refined. */
int msc_dense_match(const msc_profile *a, const msc_profile *b,
                    const int *perm, const msc_dense_opts *opt, int *dense,
                    double *D, msc_err *err);

/* The first matchings of msc_dense_match (no refinement rounds) for n >= 1
 * settings at once, opt[s] (NULL: the paper's) for s < n: dense[s]
 * (n_samples ints each) and D[s] (D may be NULL), the same bits as n calls
 * of msc_dense_match with refine_rounds 0. The settings' costs differ only
 * in the orientation term's weight, so the geodesic cost and the
 * orientation sums are computed once. */
int msc_dense_first_matchings(const msc_profile *a, const msc_profile *b,
                              const int *perm,
                              const msc_dense_opts *const *opt, int n,
                              int *const *dense, double *D, msc_err *err);

/* The refinement rounds of opt alone, from the bijection dense (a ->
 * b, n_samples ints, overwritten by the result); *D (may be NULL) gets D_iso
 * of the result. */
int msc_dense_refine(const msc_profile *a, const msc_profile *b,
                     const msc_dense_opts *opt, int *dense, double *D,
                     msc_err *err);

/* Checks that a and b can be paired: both have geodesic matrices, the same
 * n_ext (1..MSC_MAX_EXT) and the same n_samples (>= n_ext). what names the
 * caller in the message. Shared by msc_dense_map and msc_graph_pair. */
int msc_dense_check_profiles(const msc_profile *a, const msc_profile *b,
                             const char *what, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
