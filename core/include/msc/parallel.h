/* A minimal deterministic parallel-for over indices on POSIX threads. */
#ifndef MSC_PARALLEL_H
#define MSC_PARALLEL_H

#include "error.h"
#include "progress.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Runs fn(ctx, i, err_i) for i in [0, n) on up to nthreads threads. Work is
 * handed out in index order; each call must write only its own outputs, so
 * results do not depend on nthreads. Stops handing out work after the first
 * failure; returns the failure of the lowest failing index (its message in
 * err). prog (may be NULL) is called, serialized, after each index with
 * (stage, done, n); a nonzero return cancels with MSC_ECANCELLED. */
int msc_parallel_for(int n, int nthreads,
                     int (*fn)(void *ctx, int i, msc_err *err), void *ctx,
                     int stage, const msc_progress *prog, msc_err *err);

/* Online processors, at least 1. */
int msc_ncpus(void);

#ifdef __cplusplus
}
#endif

#endif
