/* One job's computation in this process, in the pieces both ways of
 * running jobs share: the single daemon's scheduler (scheduler.c: the whole
 * job at once) and a cluster worker (worker.c: one task at a time, a
 * shape's profile, a block of pairs' graphs or the path). Loading the job,
 * stage 1 through the profile cache, stages 2-3 (whole, or in the pieces
 * of msc_match), packing and storing the result. */
#ifndef MSCD_JOBRUN_H
#define MSCD_JOBRUN_H

#include <stdatomic.h>

#include "datadir/cache.h"
#include "msc/error.h"
#include "db/store.h"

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
    int quiet;                 /* progress only checks the interrupt */
    int n_distinct;            /* judged jobs: shapes that are no repeat, */
    msc_mesh *mesh;            /* their meshes */
    msc_judge_shape *own;      /* and judges (msc_judge_all) */
    msc_judge_shape *judge;    /* M, each shape's (a repeat shares its first's) */
    int judged;                /* 1 once every shape has its judge */
} job_run;

/* Loads job id, its shapes (checked) and its parameters; *r is then
 * jobrun_close'd whatever the result. */
int jobrun_open(job_run *r, const jobrun_env *env, const char *id,
                msc_err *err);

/* After try number `tries` (0, 1, ...) to record `what` of job id failed
 * with why (a full disk, a locked or absent database): says so on the
 * first, waits (RECORD_RETRY_S, doubling to RECORD_RETRY_MAX_S) and
 * returns 1 to try again; 0, at once, when env's interrupt is set
 * (shutdown, cancel): the caller gives up. An outcome is not dropped while
 * mscd runs, so a job is not left "running" with nothing running it. */
int jobrun_record_pause(const jobrun_env *env, const char *id, const char *what,
                        int tries, const msc_err *why);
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
/* A cluster's graph task: stage 2 for block b of nb of the job's pairs
 * (store_graph_block_range over msc_match_pairs) on one thread, written to
 * DATA/graphs (graphs.h). Reads the profiles of its pairs alone, but every
 * profile where the pairs depend on them and their file is not written
 * yet (it writes it then). */
int jobrun_graph_block(job_run *r, int b, int nb, msc_err *err);
/* A cluster's path task: every profile, the pairs, the nb blocks from
 * DATA/graphs (one missing, damaged or holding other pairs is computed
 * here instead, on env->workers threads, and logged), then stage 3
 * (msc_match_finish). t->graph_s: the seconds of blocks computed here;
 * t->path_s: stage 3's. */
int jobrun_path(job_run *r, int nb, msc_result *res, msc_timing *t,
                msc_err *err);

/* Packs and stores the result, then marks the job DONE, trying that again
 * until it can (jobrun_record_pause) (hits: profiles from the cache, for
 * the result and the job's row). */
int jobrun_save(job_run *r, int hits, const msc_result *res,
                const msc_timing *t, msc_err *err);

void jobrun_set_progress(job_run *r, int stage, int done, int total);

#endif
