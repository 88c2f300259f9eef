/* Linear assignment: minimum-cost perfect matching on a dense n x n cost
 * matrix [Jonker & Volgenant 1987, LAPJV]. The dense map of Sec. 4.2 is
 * bipartite, so this replaces the paper's Blossom V. */
#ifndef MSC_ASSIGNMENT_H
#define MSC_ASSIGNMENT_H

#include "msc/error.h"

/* cost: n*n row-major, finite. assign: n ints, row i -> column assign[i]
 * (a permutation). *total (may be NULL) gets the summed cost. Deterministic
 * for a given matrix. */
int msc_assignment_solve(const double *cost, int n, int *assign,
                         double *total, msc_err *err);

#endif
