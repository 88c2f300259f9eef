/* One job's computation in this process, in the pieces both ways of
 * running jobs share: the single daemon's scheduler (scheduler.c: the whole
 * job at once) and a cluster worker (worker.c: one task, a shape's profile
 * or the match, at a time). Loading the job, stage 1 through the profile
 * cache, stages 2-3, packing and storing the result. */
#ifndef MSCD_JOBRUN_H
#define MSCD_JOBRUN_H

#include <stdatomic.h>

#include "cache.h"
#include "msc/error.h"
#include "store.h"

/* What a run needs of the daemon. */
typedef struct jobrun_env {
    store *st;
    cache *ca;
    const char *data_dir;
    int workers;      /* threads for a stage, >= 1 */
    int max_vertices; /* for reading stored meshes */
    atomic_int *interrupt; /* nonzero: stop at the next check */
} jobrun_env;

typedef struct job_run {
    const jobrun_env *env;
    store_job job;
    store_shape *shapes;       /* M, from the database */
    int M;
    msc_profile_params pp;
    msc_profile *prof;         /* M */
    const msc_profile **P;     /* M pointers into prof */
    int *rep;                  /* M: first shape with the same mesh */
    int *hit;                  /* M: 1 if from the cache (or a repeat) */
    msc_progress prog;         /* to the database, throttled */
    int last_stage;
    double last_write;
} job_run;

/* Loads job id, its shapes (checked) and its parameters; *r is then
 * jobrun_close'd whatever the result. */
int jobrun_open(job_run *r, const jobrun_env *env, const char *id,
                msc_err *err);
void jobrun_close(job_run *r);

/* Stage 1 for shape i (a repeated mesh: nothing, it shares its first
 * shape's profile), through the cache. */
int jobrun_profile(job_run *r, int i, msc_err *err);
/* Stage 1 for every shape on env->workers threads, then the repeats point
 * at their first shape's profile. */
int jobrun_profiles(job_run *r, msc_err *err);
/* Shapes whose profile came from the cache (repeats count as hits). */
int jobrun_hits(const job_run *r);
/* Stages 2-3 on the profiles; *res and t's graph and path times. */
int jobrun_match(job_run *r, msc_result *res, msc_timing *t, msc_err *err);
/* Packs and stores the result, then marks the job DONE (hits: profiles
 * from the cache, for the result and the job's row). */
int jobrun_save(job_run *r, int hits, const msc_result *res,
                const msc_timing *t, msc_err *err);

void jobrun_set_progress(job_run *r, int stage, int done, int total);

#endif
