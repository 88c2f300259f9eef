/* The daemon's SQLite database. Statements are prepared per call: calls are
 * rare next to the work of a job (a few per request, progress at most a few
 * times a second), so a statement cache would buy nothing. */
#include "store.h"

#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct store {
    sqlite3 *db;
    pthread_mutex_t mu;
};

#define SCHEMA_VERSION 1

static const char SCHEMA[] =
    "CREATE TABLE IF NOT EXISTS meshes("
    " sha256 TEXT PRIMARY KEY, name TEXT NOT NULL, format INTEGER NOT NULL,"
    " vertices INTEGER NOT NULL, faces INTEGER NOT NULL,"
    " bytes INTEGER NOT NULL);"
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
    " t_path REAL NOT NULL DEFAULT 0);"
    "CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, seq);"
    "CREATE TABLE IF NOT EXISTS job_shapes("
    " job TEXT NOT NULL REFERENCES jobs(id),"
    " idx INTEGER NOT NULL,"
    " sha256 TEXT NOT NULL REFERENCES meshes(sha256),"
    " name TEXT NOT NULL, PRIMARY KEY(job, idx));";

static const char JOB_COLS[] =
    "id, name, state, n_ext, n_samples, keep, method, geodesic, shapes,"
    " stage, done, total, error, submitted, started, finished,"
    " profiles_hit, profiles_computed, t_profile, t_graph, t_path";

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

static int prep(store *s, const char *sql, sqlite3_stmt **st, msc_err *err)
{
    if (sqlite3_prepare_v2(s->db, sql, -1, st, NULL) == SQLITE_OK)
        return MSC_OK;
    *st = NULL;
    return db_fail(s, err, "prepare");
}

/* Steps a statement that returns no rows, then finalizes it. */
static int run(store *s, sqlite3_stmt *st, msc_err *err)
{
    int rc = sqlite3_step(st) == SQLITE_DONE ? MSC_OK
                                             : db_fail(s, err, "write");
    sqlite3_finalize(st);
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
    if (!rc)
        rc = prep(s, "PRAGMA user_version", &st, err);
    if (!rc) {
        int v = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int(st, 0) : -1;
        sqlite3_finalize(st);
        if (v == 0) {
            char sql[64];
            snprintf(sql, sizeof sql, "PRAGMA user_version=%d",
                     SCHEMA_VERSION);
            rc = exec(s, sql, err);
        }
        else if (v != SCHEMA_VERSION)
            rc = msc_fail(err, MSC_EINPUT, "database %s has schema version "
                          "%d; this mscd knows version %d", path, v,
                          SCHEMA_VERSION);
    }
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

int store_requeue_interrupted(store *s, int *n, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "UPDATE jobs SET state=0, stage=0, done=0, total=0,"
                  " started=NULL WHERE state=1", &st, err);
    if (!rc)
        rc = run(s, st, err);
    *n = rc ? 0 : sqlite3_changes(s->db);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_get_mesh(store *s, const char *sha256, store_mesh *out, int *found,
                   msc_err *err)
{
    *found = 0;
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "SELECT name, format, vertices, faces, bytes FROM meshes"
                  " WHERE sha256=?", &st, err);
    if (!rc) {
        sqlite3_bind_text(st, 1, sha256, -1, SQLITE_STATIC);
        int r = sqlite3_step(st);
        if (r == SQLITE_ROW) {
            *found = 1;
            snprintf(out->sha256, sizeof out->sha256, "%s", sha256);
            text_col(st, 0, out->name, sizeof out->name);
            out->format = sqlite3_column_int(st, 1);
            out->vertices = sqlite3_column_int(st, 2);
            out->faces = sqlite3_column_int(st, 3);
            out->bytes = sqlite3_column_int64(st, 4);
        } else if (r != SQLITE_DONE) {
            rc = db_fail(s, err, "read mesh");
        }
        sqlite3_finalize(st);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_put_mesh(store *s, const store_mesh *m, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "INSERT OR IGNORE INTO meshes(sha256, name, format,"
                  " vertices, faces, bytes) VALUES(?,?,?,?,?,?)", &st, err);
    if (!rc) {
        sqlite3_bind_text(st, 1, m->sha256, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 2, m->name, -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 3, m->format);
        sqlite3_bind_int(st, 4, m->vertices);
        sqlite3_bind_int(st, 5, m->faces);
        sqlite3_bind_int64(st, 6, m->bytes);
        rc = run(s, st, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static int insert_shapes(store *s, const char *id, const store_shape *shapes,
                         int M, msc_err *err)
{
    sqlite3_stmt *st;
    int rc = prep(s, "INSERT INTO job_shapes(job, idx, sha256, name)"
                  " VALUES(?,?,?,?)", &st, err);
    for (int i = 0; !rc && i < M; i++) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 2, i);
        sqlite3_bind_text(st, 3, shapes[i].sha256, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 4, shapes[i].name, -1, SQLITE_STATIC);
        if (sqlite3_step(st) != SQLITE_DONE)
            rc = db_fail(s, err, "insert job shape");
        sqlite3_reset(st);
    }
    sqlite3_finalize(st);
    return rc;
}

static int create_job_locked(store *s, const char *name, const msc_params *p,
                             const store_shape *shapes, int M, double now,
                             char id[MSCD_JOB_ID_MAX], msc_err *err)
{
    sqlite3_stmt *st;
    int rc = prep(s, "INSERT INTO jobs(name, state, n_ext, n_samples, keep,"
                  " method, geodesic, shapes, submitted)"
                  " VALUES(?,0,?,?,?,?,?,?,?)", &st, err);
    if (rc)
        return rc;
    if (name && *name)
        sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    sqlite3_bind_int(st, 2, p->n_ext);
    sqlite3_bind_int(st, 3, p->n_samples);
    sqlite3_bind_int(st, 4, p->keep);
    sqlite3_bind_int(st, 5, (int)p->method);
    sqlite3_bind_int(st, 6, (int)p->geodesic);
    sqlite3_bind_int(st, 7, M);
    sqlite3_bind_double(st, 8, now);
    if ((rc = run(s, st, err)))
        return rc;
    long long seq = sqlite3_last_insert_rowid(s->db);
    snprintf(id, MSCD_JOB_ID_MAX, "j%06lld", seq);
    if ((rc = prep(s, "UPDATE jobs SET id=? WHERE seq=?", &st, err)))
        return rc;
    sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 2, seq);
    if ((rc = run(s, st, err)))
        return rc;
    return insert_shapes(s, id, shapes, M, err);
}

int store_create_job(store *s, const char *name, const msc_params *p,
                     const store_shape *shapes, int M, double now,
                     char id[MSCD_JOB_ID_MAX], msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = exec(s, "BEGIN IMMEDIATE", err);
    if (!rc) {
        rc = create_job_locked(s, name, p, shapes, M, now, id, err);
        msc_err ignored;
        if (rc)
            exec(s, "ROLLBACK", &ignored);
        else
            rc = exec(s, "COMMIT", err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static void read_job(sqlite3_stmt *st, store_job *j)
{
    memset(j, 0, sizeof *j);
    text_col(st, 0, j->id, sizeof j->id);
    text_col(st, 1, j->name, sizeof j->name);
    j->state = sqlite3_column_int(st, 2);
    j->params.n_ext = sqlite3_column_int(st, 3);
    j->params.n_samples = sqlite3_column_int(st, 4);
    j->params.keep = sqlite3_column_int(st, 5);
    j->params.method = (msc_method)sqlite3_column_int(st, 6);
    j->params.geodesic = (msc_geodesic_method)sqlite3_column_int(st, 7);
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
}

int store_get_job(store *s, const char *id, store_job *out, int *found,
                  msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT %s FROM jobs WHERE id=?", JOB_COLS);
    *found = 0;
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, sql, &st, err);
    if (!rc) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
        int r = sqlite3_step(st);
        if (r == SQLITE_ROW) {
            read_job(st, out);
            *found = 1;
        } else if (r != SQLITE_DONE) {
            rc = db_fail(s, err, "read job");
        }
        sqlite3_finalize(st);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_job_shapes(store *s, const char *id, store_shape **shapes, int *M,
                     msc_err *err)
{
    *shapes = NULL;
    *M = 0;
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "SELECT js.sha256, js.name, m.format, m.vertices,"
                  " m.faces FROM job_shapes js JOIN meshes m"
                  " ON m.sha256 = js.sha256 WHERE js.job=? ORDER BY js.idx",
                  &st, err);
    int n = 0, cap = 0, r = SQLITE_DONE;
    store_shape *a = NULL;
    if (!rc) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
        while ((r = sqlite3_step(st)) == SQLITE_ROW) {
            if (n == cap) {
                cap = cap ? 2 * cap : 8;
                store_shape *b = realloc(a, (size_t)cap * sizeof *a);
                if (!b) {
                    rc = msc_fail(err, MSC_ENOMEM, "no memory for shapes");
                    break;
                }
                a = b;
            }
            store_shape *sh = &a[n++];
            text_col(st, 0, sh->sha256, sizeof sh->sha256);
            text_col(st, 1, sh->name, sizeof sh->name);
            sh->format = sqlite3_column_int(st, 2);
            sh->vertices = sqlite3_column_int(st, 3);
            sh->faces = sqlite3_column_int(st, 4);
        }
        if (!rc && r != SQLITE_DONE)
            rc = db_fail(s, err, "read job shapes");
        sqlite3_finalize(st);
    }
    pthread_mutex_unlock(&s->mu);
    if (rc) {
        free(a);
        return rc;
    }
    *shapes = a;
    *M = n;
    return MSC_OK;
}

int store_list_jobs(store *s, int limit, store_job **jobs, int *n,
                    msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT %s FROM jobs ORDER BY seq DESC"
             " LIMIT ?", JOB_COLS);
    *jobs = NULL;
    *n = 0;
    store_job *a = calloc(limit > 0 ? (size_t)limit : 1, sizeof *a);
    if (!a)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d jobs", limit);
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, sql, &st, err), k = 0, r = SQLITE_DONE;
    if (!rc) {
        sqlite3_bind_int(st, 1, limit);
        while (k < limit && (r = sqlite3_step(st)) == SQLITE_ROW)
            read_job(st, &a[k++]);
        if (r != SQLITE_DONE && r != SQLITE_ROW)
            rc = db_fail(s, err, "list jobs");
        sqlite3_finalize(st);
    }
    pthread_mutex_unlock(&s->mu);
    if (rc) {
        free(a);
        return rc;
    }
    *jobs = a;
    *n = k;
    return MSC_OK;
}

int store_count(store *s, store_counts *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "SELECT state, COUNT(*) FROM jobs GROUP BY state", &st,
                  err);
    if (!rc) {
        while (sqlite3_step(st) == SQLITE_ROW) {
            int state = sqlite3_column_int(st, 0);
            if (state >= 0 && state < 5)
                out->jobs[state] = sqlite3_column_int(st, 1);
        }
        sqlite3_finalize(st);
        rc = prep(s, "SELECT COUNT(*) FROM meshes", &st, err);
    }
    if (!rc) {
        if (sqlite3_step(st) == SQLITE_ROW)
            out->meshes = sqlite3_column_int(st, 0);
        sqlite3_finalize(st);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_claim_next(store *s, double now, char id[MSCD_JOB_ID_MAX],
                     int *found, msc_err *err)
{
    *found = 0;
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "SELECT id, shapes FROM jobs WHERE state=0"
                  " ORDER BY seq LIMIT 1", &st, err);
    int M = 0;
    if (!rc) {
        int r = sqlite3_step(st);
        if (r == SQLITE_ROW) {
            text_col(st, 0, id, MSCD_JOB_ID_MAX);
            M = sqlite3_column_int(st, 1);
            *found = 1;
        } else if (r != SQLITE_DONE) {
            rc = db_fail(s, err, "find queued job");
        }
        sqlite3_finalize(st);
    }
    if (!rc && *found) {
        rc = prep(s, "UPDATE jobs SET state=1, started=?, stage=1, done=0,"
                  " total=? WHERE id=? AND state=0", &st, err);
        if (!rc) {
            sqlite3_bind_double(st, 1, now);
            sqlite3_bind_int(st, 2, M);
            sqlite3_bind_text(st, 3, id, -1, SQLITE_STATIC);
            rc = run(s, st, err);
        }
        if (rc)
            *found = 0;
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

/* Runs st (already bound) and reports whether it changed a row. */
static int run_counted(store *s, sqlite3_stmt *st, int *changed,
                          msc_err *err)
{
    int rc = run(s, st, err);
    if (changed)
        *changed = !rc && sqlite3_changes(s->db) > 0;
    return rc;
}

int store_set_progress(store *s, const char *id, int stage, int done,
                       int total, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "UPDATE jobs SET stage=?, done=?, total=?"
                  " WHERE id=? AND state=1", &st, err);
    if (!rc) {
        sqlite3_bind_int(st, 1, stage);
        sqlite3_bind_int(st, 2, done);
        sqlite3_bind_int(st, 3, total);
        sqlite3_bind_text(st, 4, id, -1, SQLITE_STATIC);
        rc = run_counted(s, st, NULL, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_finish_job(store *s, const char *id, int profiles_hit,
                     int profiles_computed, const msc_timing *t, double now,
                     int *changed, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "UPDATE jobs SET state=2, finished=?, profiles_hit=?,"
                  " profiles_computed=?, t_profile=?, t_graph=?, t_path=?,"
                  " error=NULL WHERE id=? AND state=1", &st, err);
    if (!rc) {
        sqlite3_bind_double(st, 1, now);
        sqlite3_bind_int(st, 2, profiles_hit);
        sqlite3_bind_int(st, 3, profiles_computed);
        sqlite3_bind_double(st, 4, t->profile_s);
        sqlite3_bind_double(st, 5, t->graph_s);
        sqlite3_bind_double(st, 6, t->path_s);
        sqlite3_bind_text(st, 7, id, -1, SQLITE_STATIC);
        rc = run_counted(s, st, changed, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_fail_job(store *s, const char *id, int state, const char *error,
                   double now, int *changed, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "UPDATE jobs SET state=?, error=?, finished=?"
                  " WHERE id=? AND state=1", &st, err);
    if (!rc) {
        sqlite3_bind_int(st, 1, state);
        sqlite3_bind_text(st, 2, error, -1, SQLITE_STATIC);
        sqlite3_bind_double(st, 3, now);
        sqlite3_bind_text(st, 4, id, -1, SQLITE_STATIC);
        rc = run_counted(s, st, changed, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_requeue_job(store *s, const char *id, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "UPDATE jobs SET state=0, stage=0, done=0, total=0,"
                  " started=NULL WHERE id=? AND state=1", &st, err);
    if (!rc) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
        rc = run_counted(s, st, NULL, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_cancel_queued(store *s, const char *id, double now, int *changed,
                        msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st;
    int rc = prep(s, "UPDATE jobs SET state=4, finished=?,"
                  " error='cancelled before it started' WHERE id=? AND state=0",
                  &st, err);
    if (!rc) {
        sqlite3_bind_double(st, 1, now);
        sqlite3_bind_text(st, 2, id, -1, SQLITE_STATIC);
        rc = run_counted(s, st, changed, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}
