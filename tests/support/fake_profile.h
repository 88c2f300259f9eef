/* Test helper: msc_profile structs built from point sets (Euclidean distances
 * normalized by their maximum), so stage-2 tests need no meshes or
 * geodesics. */
#ifndef MSC_FAKE_PROFILE_H
#define MSC_FAKE_PROFILE_H

#include "msc/profile.h"

/* Deterministic pseudo-random numbers for tests: uniform in [0, 1). */
double msc_fake_uniform(unsigned long long *state);

/* n points uniform in the unit cube: pts gets 3 n doubles. */
void msc_fake_points(unsigned long long *state, int n, double *pts);

/* Profile over ns points (3 ns doubles), the first ne being the extremities:
 * samples[i] = i, geo = Euclidean distances / their maximum. Returns 0, or -1
 * if out of memory. Free with msc_fake_profile_free. */
int msc_fake_profile(const double *pts, int ne, int ns, msc_profile *out);

/* The same shape with its samples relabelled: sample j of out is sample q[j]
 * of src (q must keep the extremities 0..ne-1 among themselves), and every
 * distance gets uniform noise of at most noise (kept symmetric, zero on the
 * diagonal). Returns 0, or -1 if out of memory. */
int msc_fake_profile_permuted(const msc_profile *src, const int *q,
                              double noise, unsigned long long *state,
                              msc_profile *out);

/* A random permutation of 0..n-1 into p. */
void msc_fake_shuffle(unsigned long long *state, int n, int *p);

void msc_fake_profile_free(msc_profile *p);

#endif
