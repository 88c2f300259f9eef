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
 * map (Eq. 3). dense: a->n_samples ints, sample i of a -> sample dense[i] of b. */
int msc_dense_map(const msc_profile *a, const msc_profile *b, const int *perm,
                  int *dense, double *D, msc_err *err);

#endif
