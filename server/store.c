/* The daemon's SQLite database. Statements are prepared per call: calls are
 * rare next to the work of a job (a few per request, progress at most a few
 * times a second), so a statement cache would buy nothing. */
#include "store.h"
#include "jobid.h"

#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct store {
    sqlite3 *db;
    pthread_mutex_t mu;
};

#define SCHEMA_VERSION 5

static const char SCHEMA[] =
    "CREATE TABLE IF NOT EXISTS meshes("
    " sha256 TEXT PRIMARY KEY, name TEXT NOT NULL, format INTEGER NOT NULL,"
    " vertices INTEGER NOT NULL, faces INTEGER NOT NULL,"
    " bytes INTEGER NOT NULL, mtime_ns INTEGER NOT NULL DEFAULT 0,"
    " used_at REAL NOT NULL DEFAULT 0);"
    "CREATE TABLE IF NOT EXISTS jobs("
    " seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT UNIQUE, name TEXT,"
    " state INTEGER NOT NULL, n_ext INTEGER NOT NULL,"
    " n_samples INTEGER NOT NULL, keep INTEGER NOT NULL,"
    " method INTEGER NOT NULL, geodesic INTEGER NOT NULL,"
    " shapes INTEGER NOT NULL, stage INTEGER NOT NULL DEFAULT 0,"
    " done INTEGER NOT NULL DEFAULT 0, total INTEGER NOT NULL DEFAULT 0,"
    " error TEXT, submitted REAL NOT NULL, started REAL, finished REAL,"
    " profiles_hit INTEGER NOT NULL DEFAULT 0,"
    " profiles_computed INTEGER NOT NULL DEFAULT 0,"
    " t_profile REAL NOT NULL DEFAULT 0, t_graph REAL NOT NULL DEFAULT 0,"
    " t_path REAL NOT NULL DEFAULT 0, variant INTEGER NOT NULL DEFAULT 0,"
    " result_sha256 TEXT, owner TEXT NOT NULL DEFAULT 'default',"
    " error_code INTEGER NOT NULL DEFAULT 0);"
    "CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, seq);"
    "CREATE TABLE IF NOT EXISTS job_shapes("
    " job TEXT NOT NULL REFERENCES jobs(id),"
    " idx INTEGER NOT NULL,"
    " sha256 TEXT NOT NULL REFERENCES meshes(sha256),"
    " name TEXT NOT NULL, PRIMARY KEY(job, idx));"
    "CREATE INDEX IF NOT EXISTS job_shapes_by_mesh ON job_shapes(sha256);";

static const char JOB_COLS[] =
    "id, name, state, n_ext, n_samples, keep, method, geodesic, shapes,"
    " stage, done, total, error, submitted, started, finished,"
    " profiles_hit, profiles_computed, t_profile, t_graph, t_path, variant,"
    " result_sha256, owner, error_code";

/* Schema 1 had no variant: its jobs ran before variants existed, closest to
 * today's paper variant. */
static const char MIGRATE_1_2[] =
    "ALTER TABLE jobs ADD COLUMN variant INTEGER NOT NULL DEFAULT 1;";

/* Schema 3 remembers when a mesh blob was last verified (its mtime then) and
 * used (the garbage collector's grace period), and each result's digest.
 * Meshes of an older store count as used at the upgrade and as never
 * verified, so each is hashed once. */
static const char MIGRATE_2_3[] =
    "ALTER TABLE meshes ADD COLUMN mtime_ns INTEGER NOT NULL DEFAULT 0;"
    "ALTER TABLE meshes ADD COLUMN used_at REAL NOT NULL DEFAULT 0;"
    "UPDATE meshes SET used_at = CAST(strftime('%s', 'now') AS REAL);"
    "ALTER TABLE jobs ADD COLUMN result_sha256 TEXT;";

/* Schema 4: a job belongs to the token name that submitted it. Jobs of an
 * older store were submitted with the one token there was, or none: both
 * are now the name "default" (auth.h). */
static const char MIGRATE_3_4[] =
    "ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT 'default';";

/* After the migrations, so that the column exists in every store: `list`
 * reads one owner's jobs newest first. */
static const char OWNER_INDEX[] =
    "CREATE INDEX IF NOT EXISTS jobs_by_owner ON jobs(owner, seq);";

/* Schema 5 keeps why a job failed as a code (enum mscd_job_error), for
 * JobStatus.error_code. Older failures were recorded as text only: they
 * keep JOB_ERROR_NONE (the code is not guessed from the text), while a
 * cancelled job is known to be cancelled. It runs after 3->4 (job owners). */
static const char MIGRATE_4_5[] =
    "ALTER TABLE jobs ADD COLUMN error_code INTEGER NOT NULL DEFAULT 0;"
    /* state 4 is JOB_CANCELLED, code 4 JOB_ERROR_CANCELLED: a migration
     * keeps the numbers of its schema, whatever the enums become */
    "UPDATE jobs SET error_code=4 WHERE state=4;";

static int db_fail(store *s, msc_err *err, const char *what)
{
    return msc_fail(err, MSC_EINTERNAL, "database: %s: %s", what,
                    sqlite3_errmsg(s->db));
}

static int exec(store *s, const char *sql, msc_err *err)
{
    char *msg = NULL;
    if (sqlite3_exec(s->db, sql, NULL, NULL, &msg) == SQLITE_OK)
        return MSC_OK;
    int rc = msc_fail(err, MSC_EINTERNAL, "database: %s", msg ? msg : "?");
    sqlite3_free(msg);
    return rc;
}

/* Ends the transaction a BEGIN IMMEDIATE opened: COMMIT when rc is MSC_OK,
 * else ROLLBACK and rc. */
static int end_transaction(store *s, int rc, msc_err *err)
{
    msc_err ignored;
    if (rc) {
        exec(s, "ROLLBACK", &ignored);
        return rc;
    }
    return exec(s, "COMMIT", err);
}

/* One value for a '?' of a statement, in order. */
typedef struct sql_arg {
    enum { ARG_INT, ARG_REAL, ARG_TEXT } type;
    long long i;
    double d;
    const char *t; /* NULL binds SQL NULL */
} sql_arg;

static sql_arg arg_int(long long v)
{
    return (sql_arg){.type = ARG_INT, .i = v};
}

static sql_arg arg_real(double v)
{
    return (sql_arg){.type = ARG_REAL, .d = v};
}

static sql_arg arg_text(const char *v)
{
    return (sql_arg){.type = ARG_TEXT, .t = v};
}

/* Prepares sql and binds the n values of a; *st is NULL on failure. The
 * caller holds s->mu (as for every static function below). */
static int prep(store *s, const char *sql, const sql_arg *a, size_t n,
                sqlite3_stmt **st, msc_err *err)
{
    if (sqlite3_prepare_v2(s->db, sql, -1, st, NULL) != SQLITE_OK) {
        *st = NULL;
        return db_fail(s, err, "prepare");
    }
    for (size_t k = 0; k < n; k++) {
        int col = (int)k + 1;
        if (a[k].type == ARG_INT)
            sqlite3_bind_int64(*st, col, a[k].i);
        else if (a[k].type == ARG_REAL)
            sqlite3_bind_double(*st, col, a[k].d);
        else
            sqlite3_bind_text(*st, col, a[k].t, -1, SQLITE_STATIC);
    }
    return MSC_OK;
}

/* Runs a statement that returns no rows. *changes (may be NULL) gets the
 * number of rows it changed: 0 or 1 for the updates of one job by id. */
static int write_args(store *s, const char *sql, const sql_arg *a, size_t n,
                      int *changes, msc_err *err)
{
    sqlite3_stmt *st;
    int rc = prep(s, sql, a, n, &st, err);
    if (!rc && sqlite3_step(st) != SQLITE_DONE)
        rc = db_fail(s, err, "write");
    sqlite3_finalize(st);
    if (changes)
        *changes = rc ? 0 : sqlite3_changes(s->db);
    return rc;
}

/* write_args as one call of the public API: takes the lock. */
static int write_locked(store *s, const char *sql, const sql_arg *a, size_t n,
                        int *changes, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = write_args(s, sql, a, n, changes, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

/* Prepares sql with a and steps it once: *found = 1 with *st on the row, or
 * 0 when there is none. The caller reads the row, then finalizes *st (NULL
 * after a failed prepare, which sqlite3_finalize accepts). */
static int query_row(store *s, const char *sql, const sql_arg *a, size_t n,
                     sqlite3_stmt **st, int *found, const char *what,
                     msc_err *err)
{
    *found = 0;
    int rc = prep(s, sql, a, n, st, err);
    if (rc)
        return rc;
    int r = sqlite3_step(*st);
    if (r == SQLITE_ROW)
        *found = 1;
    else if (r != SQLITE_DONE)
        rc = db_fail(s, err, what);
    return rc;
}

static void text_col(sqlite3_stmt *st, int col, char *out, size_t n)
{
    const unsigned char *t = sqlite3_column_text(st, col);
    snprintf(out, n, "%s", t ? (const char *)t : "");
}

int store_open(const char *path, store **out, msc_err *err)
{
    *out = NULL;
    store *s = calloc(1, sizeof *s);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "no memory for the store");
    pthread_mutex_init(&s->mu, NULL);
    if (sqlite3_open_v2(path, &s->db, SQLITE_OPEN_READWRITE |
                        SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        NULL) != SQLITE_OK) {
        int rc = msc_fail(err, MSC_EINTERNAL, "cannot open database %s: %s",
                          path, s->db ? sqlite3_errmsg(s->db) : "no memory");
        store_close(s);
        return rc;
    }
    sqlite3_busy_timeout(s->db, 5000);
    int rc = exec(s, "PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;"
                  " PRAGMA foreign_keys=ON;", err);
    if (!rc)
        rc = exec(s, SCHEMA, err);
    sqlite3_stmt *st = NULL;
    int found = 0;
    if (!rc)
        rc = query_row(s, "PRAGMA user_version", NULL, 0, &st, &found,
                       "read schema version", err);
    int v = found ? sqlite3_column_int(st, 0) : -1;
    sqlite3_finalize(st);
    /* One transaction from the first migration to the new version number,
     * so a daemon killed in between finds the store as it was. */
    if (!rc && v != SCHEMA_VERSION)
        rc = exec(s, "BEGIN IMMEDIATE", err);
    if (!rc && v != SCHEMA_VERSION) {
        if (v == 1) {
            rc = exec(s, MIGRATE_1_2, err);
            v = 2;
        }
        if (!rc && v == 2) {
            rc = exec(s, MIGRATE_2_3, err);
            v = 3;
        }
        if (!rc && v == 3) {
            rc = exec(s, MIGRATE_3_4, err);
            v = 4;
        }
        if (!rc && v == 4) {
            rc = exec(s, MIGRATE_4_5, err);
            v = 0; /* then stamp the current version */
        }
        if (!rc && v == 0) {
            char sql[64];
            snprintf(sql, sizeof sql, "PRAGMA user_version=%d",
                     SCHEMA_VERSION);
            rc = exec(s, sql, err);
        } else if (!rc) {
            rc = msc_fail(err, MSC_EINPUT, "database %s has schema version "
                          "%d; this mscd knows version %d", path, v,
                          SCHEMA_VERSION);
        }
        rc = end_transaction(s, rc, err);
    }
    if (!rc)
        rc = exec(s, OWNER_INDEX, err);
    if (rc) {
        store_close(s);
        return rc;
    }
    *out = s;
    return MSC_OK;
}

void store_close(store *s)
{
    if (!s)
        return;
    if (s->db)
        sqlite3_close(s->db);
    pthread_mutex_destroy(&s->mu);
    free(s);
}

/* Steps st (prepared with prep) through all its rows into a malloc'ed
 * array, each element of size bytes filled by read(st, element); *rows
 * and *n get the array and its length. Finalizes st. */
static int collect(store *s, sqlite3_stmt *st, size_t size,
                   void (*read)(sqlite3_stmt *st, void *row), void **rows,
                   int *n, const char *what, msc_err *err)
{
    unsigned char *a = NULL;
    int k = 0, cap = 0, r, rc = MSC_OK;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        if (k == cap) {
            int c = cap ? 2 * cap : 8;
            unsigned char *b = realloc(a, (size_t)c * size);
            if (!b) {
                rc = msc_fail(err, MSC_ENOMEM, "no memory for %d rows (%s)",
                              c, what);
                break;
            }
            a = b;
            cap = c;
        }
        read(st, a + (size_t)k++ * size);
    }
    if (!rc && r != SQLITE_DONE)
        rc = db_fail(s, err, what);
    sqlite3_finalize(st);
    if (rc) {
        free(a);
        return rc;
    }
    *rows = a;
    *n = k;
    return MSC_OK;
}

static void read_job(sqlite3_stmt *st, void *row)
{
    store_job *j = row;
    memset(j, 0, sizeof *j);
    text_col(st, 0, j->id, sizeof j->id);
    text_col(st, 1, j->name, sizeof j->name);
    j->state = sqlite3_column_int(st, 2);
    j->params.n_ext = sqlite3_column_int(st, 3);
    j->params.n_samples = sqlite3_column_int(st, 4);
    j->params.keep = sqlite3_column_int(st, 5);
    j->params.method = (msc_method)sqlite3_column_int(st, 6);
    j->params.geodesic = (msc_geodesic_method)sqlite3_column_int(st, 7);
    j->params.variant = (msc_variant)sqlite3_column_int(st, 21);
    j->shapes = sqlite3_column_int(st, 8);
    j->stage = sqlite3_column_int(st, 9);
    j->done = sqlite3_column_int(st, 10);
    j->total = sqlite3_column_int(st, 11);
    text_col(st, 12, j->error, sizeof j->error);
    j->submitted = sqlite3_column_double(st, 13);
    j->started = sqlite3_column_double(st, 14);
    j->finished = sqlite3_column_double(st, 15);
    j->profiles_hit = sqlite3_column_int(st, 16);
    j->profiles_computed = sqlite3_column_int(st, 17);
    j->timing.profile_s = sqlite3_column_double(st, 18);
    j->timing.graph_s = sqlite3_column_double(st, 19);
    j->timing.path_s = sqlite3_column_double(st, 20);
    text_col(st, 22, j->result_sha256, sizeof j->result_sha256);
    text_col(st, 23, j->owner, sizeof j->owner);
    j->error_code = sqlite3_column_int(st, 24);
}

/* The jobs of "SELECT JOB_COLS FROM jobs tail" (a bound to tail's '?');
 * *jobs is malloc'ed, *n of them. */
static int select_jobs(store *s, const char *tail, const sql_arg *a, size_t na,
                       store_job **jobs, int *n, msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT %s FROM jobs %s", JOB_COLS, tail);
    sqlite3_stmt *st;
    void *rows = NULL;
    int rc = prep(s, sql, a, na, &st, err);
    if (rc)
        return rc;
    rc = collect(s, st, sizeof **jobs, read_job, &rows, n, "read jobs", err);
    *jobs = rows;
    return rc;
}

/* RUNNING -> QUEUED with the progress reset: of job id, or of every
 * running job when id is NULL. */
static const char REQUEUE[] =
    "UPDATE jobs SET state=0, stage=0, done=0, total=0, started=NULL"
    " WHERE state=1 AND (?1 IS NULL OR id=?1)";

int store_requeue_interrupted(store *s, store_job **jobs, int *n,
                              msc_err *err)
{
    *jobs = NULL;
    *n = 0;
    const sql_arg all[] = {arg_text(NULL)};
    pthread_mutex_lock(&s->mu);
    int rc = exec(s, "BEGIN IMMEDIATE", err);
    if (!rc) {
        rc = select_jobs(s, "WHERE state=1 ORDER BY seq", NULL, 0, jobs, n,
                         err);
        if (!rc)
            rc = write_args(s, REQUEUE, all, 1, NULL, err);
        rc = end_transaction(s, rc, err);
    }
    pthread_mutex_unlock(&s->mu);
    if (rc) {
        free(*jobs);
        *jobs = NULL;
        *n = 0;
    }
    return rc;
}

#define MESH_COLS "sha256, name, format, vertices, faces, bytes, mtime_ns," \
                  " used_at"

static void read_mesh(sqlite3_stmt *st, void *row)
{
    store_mesh *m = row;
    memset(m, 0, sizeof *m);
    text_col(st, 0, m->sha256, sizeof m->sha256);
    text_col(st, 1, m->name, sizeof m->name);
    m->format = sqlite3_column_int(st, 2);
    m->vertices = sqlite3_column_int(st, 3);
    m->faces = sqlite3_column_int(st, 4);
    m->bytes = sqlite3_column_int64(st, 5);
    m->mtime_ns = sqlite3_column_int64(st, 6);
    m->used_at = sqlite3_column_double(st, 7);
}

int store_get_mesh(store *s, const char *sha256, store_mesh *out, int *found,
                   msc_err *err)
{
    const sql_arg a[] = {arg_text(sha256)};
    sqlite3_stmt *st;
    pthread_mutex_lock(&s->mu);
    int rc = query_row(s, "SELECT " MESH_COLS " FROM meshes WHERE sha256=?",
                       a, 1, &st, found, "read mesh", err);
    if (*found)
        read_mesh(st, out);
    sqlite3_finalize(st);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_put_mesh(store *s, const store_mesh *m, msc_err *err)
{
    const sql_arg a[] = {arg_text(m->sha256), arg_text(m->name),
                         arg_int(m->format), arg_int(m->vertices),
                         arg_int(m->faces), arg_int(m->bytes),
                         arg_int(m->mtime_ns), arg_real(m->used_at)};
    /* A re-upload repairs a damaged copy: the first name and format stay,
     * the file's size and mtime are the new ones. */
    return write_locked(s, "INSERT INTO meshes(sha256, name, format,"
                        " vertices, faces, bytes, mtime_ns, used_at)"
                        " VALUES(?,?,?,?,?,?,?,?) ON CONFLICT(sha256) DO"
                        " UPDATE SET bytes=excluded.bytes,"
                        " mtime_ns=excluded.mtime_ns,"
                        " used_at=excluded.used_at", a, sizeof a / sizeof *a,
                        NULL, err);
}

static int create_job_locked(store *s, const char *owner, const char *name,
                             const msc_params *p, const store_shape *shapes,
                             int M, double now, char id[MSCD_JOB_ID_MAX],
                             msc_err *err)
{
    /* 130 random bits: a clash with any id ever made is not to be expected,
     * and the UNIQUE column would refuse one rather than mix two jobs. seq
     * still orders the queue and the listing. */
    int rc = jobid_new(id, err);
    if (rc)
        return rc;
    const sql_arg job[] = {arg_text(id), arg_text(owner),
                           arg_text(name && *name ? name : NULL),
                           arg_int(p->n_ext), arg_int(p->n_samples),
                           arg_int(p->keep), arg_int(p->method),
                           arg_int(p->geodesic), arg_int(M), arg_real(now),
                           arg_int(p->variant)};
    rc = write_args(s, "INSERT INTO jobs(id, owner, name, state, n_ext,"
                    " n_samples, keep, method, geodesic, shapes, submitted,"
                    " variant) VALUES(?,?,?,0,?,?,?,?,?,?,?,?)", job,
                    sizeof job / sizeof *job, NULL, err);
    /* One statement per shape: M is at most a thousand, and the whole
     * insert is one transaction, so it is one fsync either way. */
    for (int i = 0; !rc && i < M; i++) {
        const sql_arg sh[] = {arg_text(id), arg_int(i),
                              arg_text(shapes[i].sha256),
                              arg_text(shapes[i].name)};
        rc = write_args(s, "INSERT INTO job_shapes(job, idx, sha256, name)"
                        " VALUES(?,?,?,?)", sh, sizeof sh / sizeof *sh, NULL,
                        err);
    }
    return rc;
}

int store_create_job(store *s, const char *owner, const char *name,
                     const msc_params *p, const store_shape *shapes, int M,
                     double now, char id[MSCD_JOB_ID_MAX], msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = exec(s, "BEGIN IMMEDIATE", err);
    if (!rc)
        rc = end_transaction(s, create_job_locked(s, owner, name, p, shapes,
                                                  M, now, id, err), err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static int delete_job_locked(store *s, const char *id, int *changed,
                             msc_err *err)
{
    const sql_arg a[] = {arg_text(id)};
    int rc = write_args(s, "DELETE FROM job_shapes WHERE job=?", a, 1, NULL,
                        err);
    if (!rc)
        rc = write_args(s, "DELETE FROM jobs WHERE id=? AND state >= 2", a, 1,
                        changed, err);
    return rc;
}

int store_delete_job(store *s, const char *id, int *changed, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = exec(s, "BEGIN IMMEDIATE", err);
    if (!rc) {
        rc = delete_job_locked(s, id, changed, err);
        /* a job that is still queued or running keeps its shapes too */
        if (!rc && !*changed)
            rc = MSC_ECANCELLED;
        rc = end_transaction(s, rc, err);
        if (rc == MSC_ECANCELLED)
            rc = MSC_OK;
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_get_job(store *s, const char *id, store_job *out, int *found,
                  msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT %s FROM jobs WHERE id=?", JOB_COLS);
    const sql_arg a[] = {arg_text(id)};
    sqlite3_stmt *st;
    pthread_mutex_lock(&s->mu);
    int rc = query_row(s, sql, a, 1, &st, found, "read job", err);
    if (*found)
        read_job(st, out);
    sqlite3_finalize(st);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static void read_shape(sqlite3_stmt *st, void *row)
{
    store_shape *x = row;
    text_col(st, 0, x->sha256, sizeof x->sha256);
    text_col(st, 1, x->name, sizeof x->name);
    x->format = sqlite3_column_int(st, 2);
    x->vertices = sqlite3_column_int(st, 3);
    x->faces = sqlite3_column_int(st, 4);
}

int store_job_shapes(store *s, const char *id, store_shape **shapes, int *M,
                     msc_err *err)
{
    *shapes = NULL;
    *M = 0;
    const sql_arg a[] = {arg_text(id)};
    sqlite3_stmt *st;
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = prep(s, "SELECT js.sha256, js.name, m.format, m.vertices,"
                  " m.faces FROM job_shapes js JOIN meshes m"
                  " ON m.sha256 = js.sha256 WHERE js.job=? ORDER BY js.idx",
                  a, 1, &st, err);
    if (!rc)
        rc = collect(s, st, sizeof **shapes, read_shape, &rows, M,
                     "read job shapes", err);
    pthread_mutex_unlock(&s->mu);
    *shapes = rows;
    return rc;
}

int store_list_jobs(store *s, const char *owner, int limit, store_job **jobs,
                    int *n, msc_err *err)
{
    *jobs = NULL;
    *n = 0;
    if (limit <= 0)
        return MSC_OK; /* SQLite reads a negative LIMIT as none */
    const sql_arg a[] = {arg_text(owner), arg_int(limit)};
    pthread_mutex_lock(&s->mu);
    int rc = select_jobs(s, "WHERE owner=? ORDER BY seq DESC LIMIT ?", a, 2,
                         jobs, n, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_count(store *s, store_counts *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    sqlite3_stmt *st;
    int found, r = SQLITE_DONE;
    pthread_mutex_lock(&s->mu);
    int rc = prep(s, "SELECT state, COUNT(*) FROM jobs GROUP BY state", NULL,
                  0, &st, err);
    while (!rc && (r = sqlite3_step(st)) == SQLITE_ROW) {
        int state = sqlite3_column_int(st, 0);
        if (state >= 0 && state < 5)
            out->jobs[state] = sqlite3_column_int(st, 1);
    }
    if (!rc && r != SQLITE_DONE)
        rc = db_fail(s, err, "count jobs");
    sqlite3_finalize(st);
    if (!rc) {
        rc = query_row(s, "SELECT COUNT(*) FROM meshes", NULL, 0, &st, &found,
                       "count meshes", err);
        if (found)
            out->meshes = sqlite3_column_int(st, 0);
        sqlite3_finalize(st);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_claim_next(store *s, double now, char id[MSCD_JOB_ID_MAX],
                     int *found, msc_err *err)
{
    sqlite3_stmt *st;
    int M = 0;
    pthread_mutex_lock(&s->mu);
    int rc = query_row(s, "SELECT id, shapes FROM jobs WHERE state=0"
                       " ORDER BY seq LIMIT 1", NULL, 0, &st, found,
                       "find queued job", err);
    if (*found) {
        text_col(st, 0, id, MSCD_JOB_ID_MAX);
        M = sqlite3_column_int(st, 1);
    }
    sqlite3_finalize(st);
    if (!rc && *found) {
        const sql_arg a[] = {arg_real(now), arg_int(M), arg_text(id)};
        rc = write_args(s, "UPDATE jobs SET state=1, started=?, stage=1,"
                        " done=0, total=? WHERE id=? AND state=0", a, 3, NULL,
                        err);
    }
    if (rc)
        *found = 0;
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_set_progress(store *s, const char *id, int stage, int done,
                       int total, msc_err *err)
{
    const sql_arg a[] = {arg_int(stage), arg_int(done), arg_int(total),
                         arg_text(id)};
    return write_locked(s, "UPDATE jobs SET stage=?, done=?, total=?"
                        " WHERE id=? AND state=1", a, 4, NULL, err);
}

int store_finish_job(store *s, const char *id, int profiles_hit,
                     int profiles_computed, const msc_timing *t,
                     const char *result_sha256, double now, int *changed,
                     msc_err *err)
{
    const sql_arg a[] = {arg_real(now), arg_int(profiles_hit),
                         arg_int(profiles_computed), arg_real(t->profile_s),
                         arg_real(t->graph_s), arg_real(t->path_s),
                         arg_text(result_sha256), arg_text(id)};
    return write_locked(s, "UPDATE jobs SET state=2, finished=?,"
                        " profiles_hit=?, profiles_computed=?, t_profile=?,"
                        " t_graph=?, t_path=?, error=NULL, error_code=0,"
                        " result_sha256=?"
                        " WHERE id=? AND state=1", a, sizeof a / sizeof *a,
                        changed, err);
}

int store_fail_job(store *s, const char *id, int state, int code,
                   const char *error, double now, int *changed, msc_err *err)
{
    const sql_arg a[] = {arg_int(state), arg_int(code), arg_text(error),
                         arg_real(now), arg_text(id)};
    return write_locked(s, "UPDATE jobs SET state=?, error_code=?, error=?,"
                        " finished=? WHERE id=? AND state=1", a, 5, changed,
                        err);
}

int store_requeue_job(store *s, const char *id, msc_err *err)
{
    const sql_arg a[] = {arg_text(id)};
    return write_locked(s, REQUEUE, a, 1, NULL, err);
}

int store_cancel_queued(store *s, const char *id, double now, int *changed,
                        msc_err *err)
{
    const sql_arg a[] = {arg_real(now), arg_int(JOB_ERROR_CANCELLED),
                         arg_text(id)};
    return write_locked(s, "UPDATE jobs SET state=4, finished=?, error_code=?,"
                        " error='cancelled before it started'"
                        " WHERE id=? AND state=0", a, 3, changed, err);
}

int store_mesh_verified(store *s, const char *sha256, long long mtime_ns,
                        msc_err *err)
{
    const sql_arg a[] = {arg_int(mtime_ns), arg_text(sha256)};
    return write_locked(s, "UPDATE meshes SET mtime_ns=? WHERE sha256=?", a,
                        2, NULL, err);
}

int store_touch_meshes(store *s, const char *const *sha256, int n, double now,
                       msc_err *err)
{
    if (n <= 0)
        return MSC_OK;
    pthread_mutex_lock(&s->mu);
    /* one transaction: one fsync for the whole collection */
    int rc = exec(s, "BEGIN IMMEDIATE", err);
    if (!rc) {
        for (int i = 0; !rc && i < n; i++) {
            const sql_arg a[] = {arg_real(now), arg_text(sha256[i])};
            rc = write_args(s, "UPDATE meshes SET used_at=? WHERE sha256=?",
                            a, 2, NULL, err);
        }
        rc = end_transaction(s, rc, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_list_meshes(store *s, const char *tail, double used_before,
                      store_mesh **meshes, int *n, msc_err *err)
{
    *meshes = NULL;
    *n = 0;
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT " MESH_COLS " FROM meshes %s", tail);
    const sql_arg a[] = {arg_real(used_before)};
    sqlite3_stmt *st;
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = prep(s, sql, a, strchr(tail, '?') ? 1 : 0, &st, err);
    if (!rc)
        rc = collect(s, st, sizeof **meshes, read_mesh, &rows, n,
                     "read meshes", err);
    pthread_mutex_unlock(&s->mu);
    *meshes = rows;
    return rc;
}

int store_all_meshes(store *s, store_mesh **meshes, int *n, msc_err *err)
{
    return store_list_meshes(s, "ORDER BY sha256", 0, meshes, n, err);
}

/* No job of any state refers to the mesh: what the garbage collector may
 * take. The index job_shapes_by_mesh makes each test one lookup. */
#define MESH_UNUSED "NOT EXISTS (SELECT 1 FROM job_shapes js" \
                    " WHERE js.sha256 = meshes.sha256)"

int store_unused_meshes(store *s, double used_before, store_mesh **meshes,
                        int *n, msc_err *err)
{
    return store_list_meshes(s, "WHERE used_at < ? AND " MESH_UNUSED
                             " ORDER BY sha256", used_before, meshes, n, err);
}

int store_drop_unused_mesh(store *s, const char *sha256, double used_before,
                           int *changed, msc_err *err)
{
    const sql_arg a[] = {arg_text(sha256), arg_real(used_before)};
    return write_locked(s, "DELETE FROM meshes WHERE sha256=? AND used_at < ?"
                        " AND " MESH_UNUSED, a, 2, changed, err);
}

int store_mesh_users(store *s, const char *sha256, int *active, int *final,
                     msc_err *err)
{
    const sql_arg a[] = {arg_text(sha256)};
    sqlite3_stmt *st;
    int found;
    *active = *final = 0;
    pthread_mutex_lock(&s->mu);
    int rc = query_row(s, "SELECT COUNT(DISTINCT CASE WHEN j.state < 2 THEN"
                       " j.id END), COUNT(DISTINCT CASE WHEN j.state >= 2"
                       " THEN j.id END) FROM job_shapes js JOIN jobs j"
                       " ON j.id = js.job WHERE js.sha256=?", a, 1, &st,
                       &found, "count mesh users", err);
    if (found) {
        *active = sqlite3_column_int(st, 0);
        *final = sqlite3_column_int(st, 1);
    }
    sqlite3_finalize(st);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_fail_jobs_needing(store *s, const char *sha256, const char *error,
                            double now, int *changed, msc_err *err)
{
    const sql_arg a[] = {arg_int(JOB_ERROR_STORE), arg_text(error),
                         arg_real(now), arg_text(sha256)};
    return write_locked(s, "UPDATE jobs SET state=3, error_code=?, error=?,"
                        " finished=?"
                        " WHERE state < 2 AND id IN (SELECT job FROM"
                        " job_shapes WHERE sha256=?)", a, 4, changed, err);
}

static void read_ref(sqlite3_stmt *st, void *row)
{
    store_job_ref *r = row;
    memset(r, 0, sizeof *r);
    text_col(st, 0, r->id, sizeof r->id);
    r->state = sqlite3_column_int(st, 1);
    r->finished = sqlite3_column_double(st, 2);
    text_col(st, 3, r->result_sha256, sizeof r->result_sha256);
}

static int job_refs(store *s, const char *tail, const sql_arg *a, size_t na,
                    store_job_ref **jobs, int *n, msc_err *err)
{
    *jobs = NULL;
    *n = 0;
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT id, state, finished, result_sha256"
             " FROM jobs %s", tail);
    sqlite3_stmt *st;
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = prep(s, sql, a, na, &st, err);
    if (!rc)
        rc = collect(s, st, sizeof **jobs, read_ref, &rows, n, "read jobs",
                     err);
    pthread_mutex_unlock(&s->mu);
    *jobs = rows;
    return rc;
}

int store_job_refs(store *s, store_job_ref **jobs, int *n, msc_err *err)
{
    return job_refs(s, "ORDER BY id", NULL, 0, jobs, n, err);
}

int store_finished_before(store *s, double before, int limit,
                          store_job_ref **jobs, int *n, msc_err *err)
{
    const sql_arg a[] = {arg_real(before), arg_int(limit)};
    return job_refs(s, "WHERE state >= 2 AND finished < ?"
                    " ORDER BY finished, seq LIMIT ?", a, 2, jobs, n, err);
}

static void read_key(sqlite3_stmt *st, void *row)
{
    store_profile_key *k = row;
    memset(k, 0, sizeof *k);
    text_col(st, 0, k->sha256, sizeof k->sha256);
    k->n_ext = sqlite3_column_int(st, 1);
    k->n_samples = sqlite3_column_int(st, 2);
    k->geodesic = sqlite3_column_int(st, 3);
}

int store_profile_keys(store *s, store_profile_key **keys, int *n,
                       msc_err *err)
{
    *keys = NULL;
    *n = 0;
    sqlite3_stmt *st;
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = prep(s, "SELECT DISTINCT js.sha256, j.n_ext, j.n_samples,"
                  " j.geodesic FROM job_shapes js JOIN jobs j"
                  " ON j.id = js.job", NULL, 0, &st, err);
    if (!rc)
        rc = collect(s, st, sizeof **keys, read_key, &rows, n,
                     "read profile keys", err);
    pthread_mutex_unlock(&s->mu);
    *keys = rows;
    return rc;
}

int store_requeue_done(store *s, const char *id, int *changed, msc_err *err)
{
    const sql_arg a[] = {arg_text(id)};
    return write_locked(s, "UPDATE jobs SET state=0, stage=0, done=0,"
                        " total=0, started=NULL, finished=NULL,"
                        " result_sha256=NULL WHERE id=? AND state=2", a, 1,
                        changed, err);
}

int store_mesh_dropped(store *s, const char *sha256, msc_err *err)
{
    const sql_arg a[] = {arg_text(sha256)};
    return write_locked(s, "UPDATE meshes SET bytes=-1, mtime_ns=0"
                        " WHERE sha256=?", a, 1, NULL, err);
}

int store_quick_check(store *s, char *out, size_t n, msc_err *err)
{
    sqlite3_stmt *st;
    int found;
    pthread_mutex_lock(&s->mu);
    int rc = query_row(s, "PRAGMA quick_check", NULL, 0, &st, &found,
                       "check the database", err);
    snprintf(out, n, "%s", "no answer");
    if (found)
        text_col(st, 0, out, n);
    sqlite3_finalize(st);
    pthread_mutex_unlock(&s->mu);
    return rc;
}
