/* The daemon's database: jobs, meshes and the shapes of each job, in SQLite
 * (DATA/mscd.db, WAL mode, synchronous=FULL, so a committed change survives
 * kill -9 and power loss). One connection shared by all threads behind one
 * mutex: every call is a short transaction, and the heavy data (meshes,
 * profiles, results) lives in files (blobs.h), not in the database. */
#ifndef MSCD_STORE_H
#define MSCD_STORE_H

#include "blobs.h"
#include "pipeline.h"
#include "text_rules.h"

#define MSCD_JOB_ID_MAX 32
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
    char sha256[MSCD_HEX_LEN + 1];
    char name[MSCD_NAME_MAX];   /* the name it was first uploaded with */
    int format;                 /* msc_format it was checked with */
    int vertices, faces;
    long long bytes;
} store_mesh;

typedef struct store_shape {
    char sha256[MSCD_HEX_LEN + 1];
    char name[MSCD_NAME_MAX];   /* display name in this job */
    int format, vertices, faces;
} store_shape;

typedef struct store_job {
    char id[MSCD_JOB_ID_MAX];
    char name[MSCD_NAME_MAX];   /* "" if none */
    int state;                  /* enum mscd_job_state */
    msc_params params;
    int shapes;                 /* M */
    int stage, done, total;     /* stage: enum msc_stage, 0 before any */
    char error[MSCD_ERROR_MAX]; /* FAILED / CANCELLED: why */
    double submitted, started, finished; /* Unix seconds; 0 if not yet */
    int profiles_hit, profiles_computed;
    msc_timing timing;
} store_job;

typedef struct store_counts {
    int jobs[5]; /* per enum mscd_job_state */
    int meshes;
} store_counts;

/* Opens (creating if needed) the database file. */
int store_open(const char *path, store **out, msc_err *err);
void store_close(store *s);

/* At start: jobs a killed daemon left RUNNING go back to QUEUED (they keep
 * their submission order). *jobs: those jobs as they were left (stage and
 * progress), malloc'ed, *n of them, oldest first. */
int store_requeue_interrupted(store *s, store_job **jobs, int *n,
                              msc_err *err);

/* *found = 0 if the mesh is not stored. */
int store_get_mesh(store *s, const char *sha256, store_mesh *out, int *found,
                   msc_err *err);
/* Records a mesh whose blob is already written; a second put of the same
 * digest keeps the first row. */
int store_put_mesh(store *s, const store_mesh *m, msc_err *err);

/* A new QUEUED job over M shapes (sha256 and name of each). id: the new job
 * id, "j" and a zero-padded sequence number, never reused. */
int store_create_job(store *s, const char *name, const msc_params *p,
                     const store_shape *shapes, int M, double now,
                     char id[MSCD_JOB_ID_MAX], msc_err *err);

int store_get_job(store *s, const char *id, store_job *out, int *found,
                  msc_err *err);
/* The job's shapes in collection order, with their mesh's format and
 * counts; *shapes is malloc'ed (M entries). */
int store_job_shapes(store *s, const char *id, store_shape **shapes, int *M,
                     msc_err *err);
/* Newest first, at most limit; *jobs is malloc'ed. */
int store_list_jobs(store *s, int limit, store_job **jobs, int *n,
                    msc_err *err);
int store_count(store *s, store_counts *out, msc_err *err);

/* The oldest QUEUED job, moved to RUNNING; *found = 0 when none is queued. */
int store_claim_next(store *s, double now, char id[MSCD_JOB_ID_MAX],
                     int *found, msc_err *err);

/* The calls below change a RUNNING job only; on a job in any other state
 * (e.g. cancelled meanwhile) they change nothing and set *changed = 0
 * (changed may be NULL). */
int store_set_progress(store *s, const char *id, int stage, int done,
                       int total, msc_err *err);
int store_finish_job(store *s, const char *id, int profiles_hit,
                     int profiles_computed, const msc_timing *t, double now,
                     int *changed, msc_err *err);
/* state: JOB_FAILED or JOB_CANCELLED. */
int store_fail_job(store *s, const char *id, int state, const char *error,
                   double now, int *changed, msc_err *err);
/* RUNNING -> QUEUED, progress reset: the job was checkpointed at shutdown. */
int store_requeue_job(store *s, const char *id, msc_err *err);

/* QUEUED -> CANCELLED; *changed = 0 if the job was not QUEUED. */
/* Removes a finished, failed or cancelled job and its shape rows in one
 * transaction; *changed = 0 (nothing removed) when it is unknown, queued or
 * running. The meshes stay: other jobs may share them. */
int store_delete_job(store *s, const char *id, int *changed, msc_err *err);

int store_cancel_queued(store *s, const char *id, double now, int *changed,
                        msc_err *err);

#endif
