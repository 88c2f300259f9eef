/* The daemon's database: jobs, meshes and the shapes of each job; in a
 * cluster also the tasks jobs are cut into. Two engines behind this one
 * interface (store.c over db.h):
 *  - SQLite, DATA/mscd.db (WAL mode, synchronous=FULL, so a committed
 *    change survives kill -9 and power loss), the default: one daemon per
 *    data directory;
 *  - PostgreSQL (mscd --database CONNINFO): several daemons share the
 *    database and one data directory, and claim tasks under leases.
 * One connection shared by all threads behind one mutex: every call is a
 * short transaction, and the heavy data (meshes, profiles, results) lives
 * in files (blobs.h), not in the database. */
#ifndef MSCD_STORE_H
#define MSCD_STORE_H

#include "datadir/blobs.h"
#include "requests/job_error.h"
#include "msc/mesh_oddities.h"
#include "msc/pipeline.h"
#include "text_rules.h"

#define MSCD_JOB_ID_MAX (MSC_JOB_ID_MAX_BYTES + 1) /* any well-formed id */
#define MSCD_OWNER_MAX 65 /* a token's name (auth.h) and its NUL */
#define MSCD_NAME_MAX (MSC_NAME_MAX_BYTES + 1) /* a name and its NUL */
#define MSCD_ERROR_MAX 1024

/* The values of Msc__JobState. */
enum mscd_job_state {
    JOB_QUEUED = 0,
    JOB_RUNNING = 1,
    JOB_DONE = 2,
    JOB_FAILED = 3,
    JOB_CANCELLED = 4
};

typedef struct store store;

typedef struct store_mesh {
    char sha256[MSC_SHA256_HEX_LEN + 1];
    char name[MSCD_NAME_MAX];   /* the name it was first uploaded with */
    int format;                 /* msc_format it was checked with */
    int vertices, faces;
    long long bytes;            /* the blob's size; -1: dropped as damaged */
    long long mtime_ns;         /* the blob's mtime when last verified; 0: never */
    double used_at;             /* Unix seconds: last upload or `missing` hit */
    msc_mesh_oddities odd;      /* counted at upload */
    int odd_known;              /* 0: stored before oddities were counted */
} store_mesh;

typedef struct store_shape {
    char sha256[MSC_SHA256_HEX_LEN + 1];
    char name[MSCD_NAME_MAX];   /* display name in this job */
    int format, vertices, faces;
    msc_mesh_oddities odd;      /* its mesh's (store_mesh) */
    int odd_known;
} store_shape;

typedef struct store_job {
    char id[MSCD_JOB_ID_MAX];
    char owner[MSCD_OWNER_MAX]; /* the token name that submitted it */
    char name[MSCD_NAME_MAX];   /* "" if none */
    int state;                  /* enum mscd_job_state */
    msc_params params;
    int shapes;                 /* M */
    int stage, done, total;     /* stage: enum msc_stage, 0 before any */
    char error[MSCD_ERROR_MAX]; /* FAILED / CANCELLED: why */
    int error_code;             /* enum mscd_job_error; NONE unless final */
    double submitted, started, finished; /* Unix seconds; 0 if not yet */
    int profiles_hit, profiles_computed;
    msc_timing timing;
    char result_sha256[MSC_SHA256_HEX_LEN + 1]; /* DONE: of the result file; "" if unknown */
} store_job;

/* What the garbage collector and mscd --check need of a job. */
typedef struct store_job_ref {
    char id[MSCD_JOB_ID_MAX];
    int state;
    double finished;
    char result_sha256[MSC_SHA256_HEX_LEN + 1];
} store_job_ref;

/* The parameters a cached profile is made for (cache.h names its file). */
typedef struct store_profile_key {
    char sha256[MSC_SHA256_HEX_LEN + 1];
    int n_ext, n_samples, geodesic;
} store_profile_key;

typedef struct store_counts {
    int jobs[5]; /* per enum mscd_job_state */
    int meshes;
} store_counts;

/* Opens (creating or migrating the schema if needed) the SQLite database
 * file at path. */
int store_open(const char *path, store **out, msc_err *err);
/* The same on PostgreSQL: conninfo is a libpq connection string or a
 * postgresql:// URI. */
int store_open_pg(const char *conninfo, store **out, msc_err *err);
void store_close(store *s);
/* 1 when several daemons may share the store (PostgreSQL): jobs then run
 * as tasks (below), not one at a time from store_claim_next. */
int store_is_shared(const store *s);

/* At start: jobs a killed daemon left RUNNING go back to QUEUED (they keep
 * their submission order). *jobs: those jobs as they were left (stage and
 * progress), malloc'ed, *n of them, oldest first. */
int store_requeue_interrupted(store *s, store_job **jobs, int *n,
                              msc_err *err);

/* *found = 0 if the mesh is not stored. */
int store_get_mesh(store *s, const char *sha256, store_mesh *out, int *found,
                   msc_err *err);
/* Records a mesh whose blob is already written, with its size, mtime and
 * used_at; a second put of the same digest (a repaired copy) keeps the
 * first name and format and takes the new size, mtime and used_at. */
int store_put_mesh(store *s, const store_mesh *m, const char *owner,
                   msc_err *err);
/* Records that owner uploaded the stored mesh sha256 as name (kept if
 * owner had already). */
int store_add_upload(store *s, const char *sha256, const char *owner,
                     const char *name, msc_err *err);
/* The mesh as owner may use it: stored, and uploaded by owner (found 0
 * otherwise, as for an unknown digest), with owner's name for it. */
int store_get_owned_mesh(store *s, const char *sha256, const char *owner,
                         store_mesh *out, int *found, msc_err *err);
/* The blob was hashed and matched: remember its mtime. */
int store_mesh_verified(store *s, const char *sha256, long long mtime_ns,
                        msc_err *err);
/* The meshes a client was just told are stored (or re-uploaded) are in use:
 * the garbage collector leaves them alone for its grace period, so a
 * submit between `missing` and `submit` finds them. One transaction. */
int store_touch_meshes(store *s, const char *const *sha256, int n, double now,
                       msc_err *err);
/* Every mesh row, by digest; *meshes malloc'ed. */
int store_all_meshes(store *s, store_mesh **meshes, int *n, msc_err *err);
/* Meshes no job refers to and unused since before used_before. */
int store_unused_meshes(store *s, double used_before, store_mesh **meshes,
                        int *n, msc_err *err);
/* Removes the row if it is still unused (checked in the same statement, so
 * a submit that just referred to it wins); *changed = 1 if removed. */
int store_drop_unused_mesh(store *s, const char *sha256, double used_before,
                           int *changed, msc_err *err);
/* How many queued or running (*active) and final (*final) jobs refer to it. */
int store_mesh_users(store *s, const char *sha256, int *active, int *final,
                     msc_err *err);
/* Marks every queued or running job over the mesh FAILED with error
 * (JOB_ERROR_STORE: its mesh is gone). */
int store_fail_jobs_needing(store *s, const char *sha256, const char *error,
                            double now, int *changed, msc_err *err);
/* Every job in id order (strcmp's, so callers can bsearch), light; *jobs
 * malloc'ed. */
int store_job_refs(store *s, store_job_ref **jobs, int *n, msc_err *err);
/* Final jobs finished before `before`, oldest first, at most limit. */
int store_finished_before(store *s, double before, int limit,
                          store_job_ref **jobs, int *n, msc_err *err);
/* The (mesh, N, N-hat, geodesic) of every shape of every job, distinct. */
int store_profile_keys(store *s, store_profile_key **keys, int *n,
                       msc_err *err);
/* The mesh's blob was dropped as damaged (mscd --check --repair) while
 * jobs still name it: bytes -1 until a re-upload records it again. */
int store_mesh_dropped(store *s, const char *sha256, msc_err *err);
/* SQLite's quick_check: out is "ok" for a sound database file. */
int store_quick_check(store *s, char *out, size_t n, msc_err *err);
/* DONE -> QUEUED (its result was lost): the next start recomputes it. */
int store_requeue_done(store *s, const char *id, int *changed, msc_err *err);

/* A new QUEUED job of owner over M shapes (sha256 and name of each). id:
 * the new job id, random (jobid.h); stores made before schema 4 hold
 * sequential ids ("j000042") too. */
int store_create_job(store *s, const char *owner, const char *name,
                     const msc_params *p,
                     const store_shape *shapes, int M, double now,
                     char id[MSCD_JOB_ID_MAX], msc_err *err);

int store_get_job(store *s, const char *id, store_job *out, int *found,
                  msc_err *err);
/* The job's shapes in collection order, with their mesh's format and
 * counts; *shapes is malloc'ed (M entries). */
int store_job_shapes(store *s, const char *id, store_shape **shapes, int *M,
                     msc_err *err);
/* The jobs of owner, newest first, at most limit; *jobs is malloc'ed. */
int store_list_jobs(store *s, const char *owner, int limit, store_job **jobs,
                    int *n, msc_err *err);
int store_count(store *s, store_counts *out, msc_err *err);

/* The next QUEUED job, moved to RUNNING: round robin by owner (the owner
 * whose last job started longest ago), first in, first out within one
 * owner; *found = 0 when none is queued. */
int store_claim_next(store *s, double now, char id[MSCD_JOB_ID_MAX],
                     int *found, msc_err *err);

/* The calls below change a RUNNING job only; on a job in any other state
 * (e.g. cancelled meanwhile) they change nothing and set *changed = 0
 * (changed may be NULL). */
int store_set_progress(store *s, const char *id, int stage, int done,
                       int total, msc_err *err);
/* result_sha256: hex digest of the stored result file. */
int store_finish_job(store *s, const char *id, int profiles_hit,
                     int profiles_computed, const msc_timing *t,
                     const char *result_sha256, double now, int *changed,
                     msc_err *err);
/* state: JOB_FAILED or JOB_CANCELLED; code: enum mscd_job_error. */
int store_fail_job(store *s, const char *id, int state, int code,
                   const char *error, double now, int *changed, msc_err *err);
/* RUNNING -> QUEUED, progress reset: the job was checkpointed at shutdown. */
int store_requeue_job(store *s, const char *id, msc_err *err);

/* QUEUED -> CANCELLED; *changed = 0 if the job was not QUEUED. */
/* Removes a finished, failed or cancelled job and its shape rows in one
 * transaction; *changed = 0 (nothing removed) when it is unknown, queued or
 * running. The meshes stay: other jobs may share them. */
int store_delete_job(store *s, const char *id, int *changed, msc_err *err);

int store_cancel_queued(store *s, const char *id, double now, int *changed,
                        msc_err *err);

/* ---- A cluster's work queue (store_tasks.c; shared stores only) ----
 * A job is cut into tasks when it is created: one profile task per
 * distinct mesh (stage 1 of that shape, through the shared profile cache),
 * store_graph_blocks graph tasks (stage 2 for a block of the job's pairs,
 * msc_match_pairs cut into equal runs, into DATA/graphs: graphs.h),
 * claimable once every profile task of the job is done, and one path task
 * (TASK_MATCH: stage 3 from the profiles and the blocks), claimable once
 * the graph tasks are done too. Any daemon claims tasks (SELECT ... FOR
 * UPDATE SKIP LOCKED, so two never take the same row) under a lease it
 * renews; a task whose lease ran out is claimed again. Results do not
 * depend on who ran what: profiles are a function of the mesh and
 * parameters, a block of the profiles, and the path task reads them all
 * (computing itself any block whose file is missing or damaged). */
enum store_task_kind { TASK_PROFILE = 1, TASK_MATCH = 2, TASK_GRAPH = 3 };

/* How many graph tasks a job of M shapes gets: its pairs (at most
 * msc_match_pairs_bound) in blocks of about STORE_GRAPH_BLOCK_PAIRS, and
 * at most M-1 blocks, so that none is empty. */
#define STORE_GRAPH_BLOCK_PAIRS 16
int store_graph_blocks(int M, const msc_params *p);
/* The pairs [*lo, *hi) of npairs that block b of nb holds. */
void store_graph_block_range(int npairs, int b, int nb, int *lo, int *hi);

#define MSCD_WORKER_MAX 96

typedef struct store_task {
    char job[MSCD_JOB_ID_MAX];
    int idx;  /* TASK_PROFILE: the shape; TASK_MATCH: M; TASK_GRAPH:
                 M + 1 + its block */
    int kind; /* enum store_task_kind */
} store_task;

/* Claims up to max tasks (a worker thread asks for one) for worker,
 * leased until now + lease_s; their jobs become RUNNING. Order: the jobs
 * of the owner with the fewest tasks running first (so one name does not
 * hold back another), then the job's own running tasks (so a large job
 * does not hold back a small one of the same owner submitted after it),
 * then by submission, then by shape. *n: how many were claimed (0:
 * nothing to do). */
int store_claim_tasks(store *s, const char *worker, double now,
                      double lease_s, int max, store_task *out, int *n,
                      msc_err *err);
/* Extends the leases of the n tasks worker is running (tasks) to now +
 * lease_s; any other lease it holds (a task it no longer runs) is left to
 * run out, so another daemon takes the task over. *stale: how many of its
 * tasks belong to jobs that are no longer running (cancelled or failed
 * meanwhile, by any daemon): their work can stop. */
int store_renew_leases(store *s, const char *worker, const store_task *tasks,
                       int n, double now,
                       double lease_s, int *stale, msc_err *err);
/* The task is done (hit: its profile came from the cache); the job's
 * stage-1 progress follows. A task another worker finished first (after
 * this one's lease ran out) is left as that worker recorded it. */
int store_task_done(store *s, const store_task *t, const char *worker,
                    int hit, double seconds, double now, msc_err *err);
/* Just before a task's result is written: extends the lease if worker
 * still holds it (*held = 1), else (*held = 0) the lease ran out and the
 * task may be another worker's now, so this one's result is dropped. */
int store_task_hold(store *s, const store_task *t, const char *worker,
                    double now, double lease_s, int *held, msc_err *err);
/* Gives the lease up (shutdown): the task is claimable at once. */
int store_task_release(store *s, const store_task *t, const char *worker,
                       msc_err *err);
/* How many of the job's shapes took their profile from the cache (*hits:
 * profile tasks that were hits, and shapes repeating an earlier shape's
 * mesh), its graph tasks (*nb), and when (Unix seconds, 0 if none) its
 * last profile and last graph task finished. */
int store_task_stages(store *s, const char *job, int *hits, int *nb,
                      double *profiles_at, double *graphs_at, msc_err *err);

/* What each worker ran (done tasks of the jobs still stored). */
typedef struct store_worker_stat {
    char worker[MSCD_WORKER_MAX];
    int profile_tasks, profile_hits, graph_tasks, match_tasks;
    double busy_s;   /* seconds spent in its tasks */
    double last_at;  /* Unix seconds: its last finished task */
} store_worker_stat;
int store_worker_stats(store *s, store_worker_stat **stats, int *n,
                       msc_err *err);

#endif
