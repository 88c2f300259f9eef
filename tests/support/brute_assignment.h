/* Test helper: the reference answer for small assignment problems, by trying
 * every permutation (independent of core/assignment.c). */
#ifndef MSC_BRUTE_ASSIGNMENT_H
#define MSC_BRUTE_ASSIGNMENT_H

/* Minimum over all n! permutations p of sum_i c[i * n + p[i]]; 1 <= n <= 10.
 * c: n*n row-major. */
double msc_brute_assignment_min(const double *c, int n);

#endif
