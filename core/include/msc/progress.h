/* Progress reporting and cancellation for long-running core stages. */
#ifndef MSC_PROGRESS_H
#define MSC_PROGRESS_H

#ifdef __cplusplus
extern "C" {
#endif

enum msc_stage { MSC_STAGE_PROFILE = 1, MSC_STAGE_GRAPH = 2, MSC_STAGE_PATH = 3 };

/* Called with (stage, units done, units total); may be called from worker
 * threads, but never concurrently (callers serialize it). Return nonzero to
 * cancel: the stage then stops and returns MSC_ECANCELLED. May be NULL. */
typedef struct msc_progress {
    int (*fn)(void *ctx, int stage, int done, int total);
    void *ctx;
} msc_progress;

#ifdef __cplusplus
}
#endif

#endif
