/* What every ARPACK caller in libmsc shares: the process-wide lock (ARPACK
 * keeps its Lanczos state between reverse-communication calls in Fortran
 * SAVE variables, so one solve at a time per process) and the fixed start
 * vector that makes its results the same on every run. */
#ifndef MSC_ARPACK_SHARED_H
#define MSC_ARPACK_SHARED_H

void msc_arpack_lock(void);
void msc_arpack_unlock(void);

/* v: N values in [-0.5, 0.5) from splitmix64 with a fixed seed; not
 * all-ones, which is itself an eigenvector of many of the operators solved
 * and would end the Lanczos process at once. */
void msc_arpack_start_vector(double *v, int N);

#endif
