/* Test helpers: reference answers found by trying every permutation,
 * independent of the solvers they check (core/graph/assignment.c, the branch and
 * bound of core/graph/enumerate.c). */
#ifndef MSC_BRUTE_H
#define MSC_BRUTE_H

#include "msc/error.h"
#include "msc/graph.h" /* msc_ext_map */

/* Steps p (n ints, a permutation of 0..n-1) to the next one in lexicographic
 * order; returns 0, leaving p as it was, when p is the last. */
int msc_brute_next_perm(int *p, int n);

/* Minimum over all n! permutations p of sum_i c[i * n + p[i]]; 1 <= n <= 10.
 * c: n*n row-major. */
double msc_brute_assignment_min(const double *c, int n);

/* What msc_enumerate_top computes, by scoring all n! extremity maps with
 * msc_diso and sorting them: the min(R, n!) best into out, ascending by
 * d_iso, ties by lexicographically smaller perm; *nout their count. ga, gb,
 * lda, ldb, n and R as for msc_enumerate_top (1 <= n <= MSC_MAX_EXT, R >= 1,
 * strides >= n; MSC_EINPUT otherwise). Holds up to 2 R + 4096 maps. */
int msc_brute_enumerate(const double *ga, int lda, const double *gb, int ldb,
                        int n, int R, msc_ext_map *out, int *nout,
                        msc_err *err);

#endif
