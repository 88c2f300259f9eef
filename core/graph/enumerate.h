/* Map enumeration (Sec. 5.2): the N! bijections between the extremities of two
 * shapes ranked by D_iso (Eq. 2), top R kept. */
#ifndef MSC_ENUMERATE_H
#define MSC_ENUMERATE_H

#include "msc/error.h"
#include "msc/graph.h" /* msc_ext_map, the public type of a ranked map */

/* min(cap, n!) for n >= 0, cap >= 1: how many maps msc_enumerate_top
 * writes for R = cap, i.e. the size its out array needs. */
int msc_enumerate_count(int n, int cap);

/* ga, gb: normalized geodesic matrices whose first n rows/columns are the
 * extremities (strides lda, ldb). Writes the min(R, n!) best maps to out,
 * ascending by d_iso, ties broken by lexicographically smaller perm; *nout
 * gets their count; out must hold msc_enumerate_count(n, R) maps. Uses
 * branch and bound, exact: the result equals, bit for bit, that of scoring
 * all n! maps with msc_diso and sorting them (tests/support/brute.h).
 * 1 <= n <= MSC_MAX_EXT, R >= 1, strides >= n; only the n x n blocks are
 * read, and they must be finite (need not be symmetric). */
int msc_enumerate_top(const double *ga, int lda, const double *gb, int ldb,
                      int n, int R, msc_ext_map *out, int *nout, msc_err *err);

#endif
