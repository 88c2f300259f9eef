/* Isometric deviation of a correspondence, Eq. 2 of the paper. */
#ifndef MSC_DISTORTION_H
#define MSC_DISTORTION_H

/* A correspondence of n pairs (pa[i] on shape a, pb[i] on shape b), both
 * indices into normalized geodesic matrices ga (row stride lda) and gb
 * (stride ldb). Eq. 2: mean over pairs of the mean over the *other* pairs of
 * |g(a_i, a_j) - g(b_i, b_j)|. Returns 0 for n < 2. */
double msc_diso(const double *ga, int lda, const double *gb, int ldb,
                const int *pa, const int *pb, int n);

/* The inner summation of Eq. 2 for each pair i: out[i] = mean over j != i of
 * |g(a_i, a_j) - g(b_i, b_j)|. out: n doubles (all 0 for n < 2). */
void msc_diso_individual(const double *ga, int lda, const double *gb, int ldb,
                         const int *pa, const int *pb, int n, double *out);

/* msc_diso of a map between all n samples of two shapes: pair i is (i,
 * map[i]); ga and gb are n x n. Same value, bit for bit, as msc_diso with
 * pa the identity. */
double msc_diso_map(const double *ga, const double *gb, const int *map, int n);

#endif
