/* Dense evaluation of a coarse map (Sec. 4.2, Eq. 3). */
#ifndef MSC_DENSE_H
#define MSC_DENSE_H

#include "error.h"
#include "profile.h"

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

/* Checks that a and b can be paired: both have geodesic matrices, the same
 * n_ext (1..MSC_MAX_EXT) and the same n_samples (>= n_ext). what names the
 * caller in the message. Shared by msc_dense_map and msc_graph_pair. */
int msc_dense_check_profiles(const msc_profile *a, const msc_profile *b,
                             const char *what, msc_err *err);

#endif
