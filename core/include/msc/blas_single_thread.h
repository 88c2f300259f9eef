/* Running the BLAS on the calling thread only (msc_blas_single_thread). */
#ifndef MSC_BLAS_SINGLE_THREAD_H
#define MSC_BLAS_SINGLE_THREAD_H

#ifdef __cplusplus
extern "C" {
#endif

/* Asks an OpenBLAS, if that is the BLAS the process was linked with, to run
 * each call on the calling thread. A program that runs libmsc on threads of
 * its own (mscd does) should call it once at start: OpenBLAS's pthread
 * build otherwise wakes its own threads for every dgemm and dgemv of ZoomOut
 * and Lanczos, and on a machine whose cores are already busy they spin in
 * sched_yield, slowing ZoomOut (docs/results.md, "Behind the constants"). Any other BLAS: no
 * effect. Looked up at run time, so libmsc links with any BLAS. */
void msc_blas_single_thread(void);

/* 1 if the BLAS runs each call on the calling thread (OpenBLAS set so, or
 * another BLAS, taken as such), else 0. */
int msc_blas_is_single_thread(void);

#ifdef __cplusplus
}
#endif

#endif
