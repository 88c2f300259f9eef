/* What every ARPACK caller in libmsc shares: the process-wide lock (ARPACK
 * keeps its Lanczos state between reverse-communication calls in Fortran
 * SAVE variables, so one solve at a time per process), the workspace with
 * the fixed start vector (lanczos.h) that makes its results the same on
 * every run, and the BLAS's own threading. */
#ifndef MSC_ARPACK_SHARED_H
#define MSC_ARPACK_SHARED_H

#include <arpack/arpack.h>

#include "msc/error.h"

/* dsaupd/dseupd's workspace for an n x n problem with ncv Lanczos
 * vectors, resid filled with the start vector. */
typedef struct msc_arpack_work {
    int n, ncv, lworkl;
    double *v;     /* n x ncv */
    double *workd; /* 3 n */
    double *resid; /* n */
    double *workl; /* lworkl = ncv (ncv + 8) */
    a_int *select; /* ncv */
} msc_arpack_work;

/* MSC_ENOMEM (message prefixed by who) or MSC_OK; free with
 * msc_arpack_work_free either way. */
int msc_arpack_work_alloc(msc_arpack_work *w, int n, int ncv,
                          const char *who, msc_err *err);
void msc_arpack_work_free(msc_arpack_work *w);

void msc_arpack_lock(void);
void msc_arpack_unlock(void);

/* Asks an OpenBLAS, if that is the BLAS the process was linked with, to run
 * each call on the calling thread. A program that runs libmsc on threads of
 * its own (mscd does) should call it once at start: OpenBLAS's pthread
 * build otherwise wakes its own threads for every dgemm and dgemv of ZoomOut
 * and ARPACK, and on a machine whose cores are already busy they spin in
 * sched_yield (measured: ZoomOut about 25% slower). Any other BLAS: no
 * effect. Looked up at run time, so libmsc links with any BLAS. */
void msc_blas_single_thread(void);

#endif
