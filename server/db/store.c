/* The daemon's database, written once over db.h for both engines: SQLite
 * in the data directory (the default) or PostgreSQL (--database, shared by
 * several daemons). The SQL here is the common dialect of both; the
 * schemas differ (SQLite's below, PostgreSQL's in store_pg.c) and so do a
 * few statements that only a cluster needs (store_tasks.c). */
#include "db/store_impl.h"
#include "requests/jobid.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SCHEMA_VERSION 7

static const char SCHEMA[] =
    "CREATE TABLE IF NOT EXISTS meshes("
    " sha256 TEXT PRIMARY KEY, name TEXT NOT NULL, format INTEGER NOT NULL,"
    " vertices INTEGER NOT NULL, faces INTEGER NOT NULL,"
    " bytes INTEGER NOT NULL, mtime_ns INTEGER NOT NULL DEFAULT 0,"
    " used_at REAL NOT NULL DEFAULT 0, shared_edges INTEGER,"
    " isolated_vertices INTEGER, duplicate_faces INTEGER);"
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
    "CREATE INDEX IF NOT EXISTS job_shapes_by_mesh ON job_shapes(sha256);"
    /* Who uploaded a mesh, under which name: a mesh is a job's only for
     * the names that uploaded it themselves (a digest alone is no
     * capability), and is named as its submitter named it. */
    "CREATE TABLE IF NOT EXISTS mesh_uploads("
    " sha256 TEXT NOT NULL, owner TEXT NOT NULL, name TEXT NOT NULL,"
    " PRIMARY KEY(sha256, owner));";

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

/* Schema 6 records who uploaded each mesh (mesh_uploads, created by the
 * schema itself): an older store's meshes count as uploaded by the owners
 * of the jobs that use them, under those jobs' names, and a mesh no job
 * uses by "default". Shared with PostgreSQL's version 4. */
const char STORE_UPLOADS_BACKFILL[] =
    "INSERT INTO mesh_uploads(sha256, owner, name)"
    " SELECT js.sha256, j.owner, MIN(js.name) FROM job_shapes js"
    " JOIN jobs j ON j.id = js.job GROUP BY js.sha256, j.owner"
    " ON CONFLICT DO NOTHING;"
    "INSERT INTO mesh_uploads(sha256, owner, name)"
    " SELECT m.sha256, 'default', m.name FROM meshes m WHERE NOT EXISTS"
    " (SELECT 1 FROM mesh_uploads u WHERE u.sha256 = m.sha256)"
    " ON CONFLICT DO NOTHING;";

/* Schema 7 keeps each mesh's oddities (msc_mesh_oddities), counted at
 * upload; a mesh stored before has none recorded (NULL: not known). Shared
 * with PostgreSQL's version 5. */
const char STORE_ODDITIES_COLUMNS[] =
    "ALTER TABLE meshes ADD COLUMN shared_edges INTEGER;"
    "ALTER TABLE meshes ADD COLUMN isolated_vertices INTEGER;"
    "ALTER TABLE meshes ADD COLUMN duplicate_faces INTEGER;";

int store_write(store *s, const char *sql, const db_arg *a, size_t n,
                int *changes, msc_err *err)
{
    return db_query(s->db, sql, a, n, NULL, changes, "write", err);
}

int store_write_locked(store *s, const char *sql, const db_arg *a, size_t n,
                       int *changes, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = store_write(s, sql, a, n, changes, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

/* A query with the lock held by the caller: rows in *r (freed by the
 * caller, also after a failure, which leaves it empty). */
static int query(store *s, const char *sql, const db_arg *a, size_t n,
                 db_rows *r, const char *what, msc_err *err)
{
    return db_query(s->db, sql, a, n, r, NULL, what, err);
}

static void text_col(const db_rows *r, int row, int col, char *out, size_t n)
{
    snprintf(out, n, "%s", db_get_text(r, row, col));
}

/* Migrates SQLite's schema from version v (0: a new store) to this build's
 * and stamps it in PRAGMA user_version, in one transaction from the first
 * migration to the new version number, so a daemon killed in between finds
 * the store as it was. */
static int sqlite_migrate(store *s, const char *path, int v, msc_err *err)
{
    int rc = db_begin(s->db, err);
    if (rc)
        return rc;
    if (v == 1) {
        rc = db_exec(s->db, MIGRATE_1_2, err);
        v = 2;
    }
    if (!rc && v == 2) {
        rc = db_exec(s->db, MIGRATE_2_3, err);
        v = 3;
    }
    if (!rc && v == 3) {
        rc = db_exec(s->db, MIGRATE_3_4, err);
        v = 4;
    }
    if (!rc && v == 4) {
        rc = db_exec(s->db, MIGRATE_4_5, err);
        v = 5;
    }
    if (!rc && v == 5) {
        rc = db_exec(s->db, STORE_UPLOADS_BACKFILL, err);
        v = 6;
    }
    if (!rc && v == 6) {
        rc = db_exec(s->db, STORE_ODDITIES_COLUMNS, err);
        v = 0; /* then stamp the current version */
    }
    if (!rc && v == 0) {
        char sql[64];
        snprintf(sql, sizeof sql, "PRAGMA user_version=%d", SCHEMA_VERSION);
        rc = db_exec(s->db, sql, err);
    } else if (!rc) {
        rc = msc_fail(err, MSC_EINPUT, "database %s has schema version %d; "
                      "this mscd knows version %d", path, v, SCHEMA_VERSION);
    }
    return db_end(s->db, rc, err);
}

/* SQLite's schema: created, or migrated from an older version. */
static int sqlite_schema(store *s, const char *path, msc_err *err)
{
    db_rows r;
    int rc = db_exec(s->db, SCHEMA, err);
    if (!rc)
        rc = query(s, "PRAGMA user_version", NULL, 0, &r,
                   "read schema version", err);
    int v = !rc && r.n ? (int)db_get_int(&r, 0, 0) : -1;
    if (!rc)
        db_rows_free(&r);
    if (!rc && v != SCHEMA_VERSION)
        rc = sqlite_migrate(s, path, v, err);
    if (!rc)
        rc = db_exec(s->db, OWNER_INDEX, err);
    return rc;
}

/* Opens the store on one engine: pg selects PostgreSQL (target a conninfo)
 * over SQLite (target a file path). */
static int open_store(const char *target, int pg, store **out, msc_err *err)
{
    *out = NULL;
    store *s = calloc(1, sizeof *s);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "no memory for the store");
    pthread_mutex_init(&s->mu, NULL);
    int rc = pg ? db_open_pg(target, &s->db, err)
                : db_open_sqlite(target, &s->db, err);
    if (!rc)
        rc = pg ? store_pg_schema(s->db, err) : sqlite_schema(s, target, err);
    if (rc) {
        store_close(s);
        return rc;
    }
    *out = s;
    return MSC_OK;
}

int store_open(const char *path, store **out, msc_err *err)
{
    return open_store(path, 0, out, err);
}

int store_open_pg(const char *conninfo, store **out, msc_err *err)
{
    return open_store(conninfo, 1, out, err);
}

void store_close(store *s)
{
    if (!s)
        return;
    db_close(s->db);
    pthread_mutex_destroy(&s->mu);
    free(s);
}

int store_is_shared(const store *s)
{
    return db_kind_of(s->db) == DB_PG;
}

/* Each row of r read by read(r, i, element) into a malloc'ed array of
 * elements of size bytes; *rows and *n get the array and its length. */
static int collect(const db_rows *r, size_t size,
                   void (*read)(const db_rows *r, int i, void *row),
                   void **rows, int *n, const char *what, msc_err *err)
{
    unsigned char *a = malloc((size_t)(r->n ? r->n : 1) * size);
    if (!a)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d rows (%s)", r->n,
                        what);
    for (int i = 0; i < r->n; i++)
        read(r, i, a + (size_t)i * size);
    *rows = a;
    *n = r->n;
    return MSC_OK;
}

/* query and collect in one: the rows of sql as an array. */
static int query_all(store *s, const char *sql, const db_arg *a, size_t na,
                     size_t size,
                     void (*read)(const db_rows *r, int i, void *row),
                     void **rows, int *n, const char *what, msc_err *err)
{
    db_rows r;
    *rows = NULL;
    *n = 0;
    int rc = query(s, sql, a, na, &r, what, err);
    if (!rc)
        rc = collect(&r, size, read, rows, n, what, err);
    db_rows_free(&r);
    return rc;
}

static void read_job(const db_rows *r, int i, void *row)
{
    store_job *j = row;
    memset(j, 0, sizeof *j);
    text_col(r, i, 0, j->id, sizeof j->id);
    text_col(r, i, 1, j->name, sizeof j->name);
    j->state = (int)db_get_int(r, i, 2);
    j->params.n_ext = (int)db_get_int(r, i, 3);
    j->params.n_samples = (int)db_get_int(r, i, 4);
    j->params.keep = (int)db_get_int(r, i, 5);
    j->params.method = (msc_method)db_get_int(r, i, 6);
    j->params.geodesic = (msc_geodesic_method)db_get_int(r, i, 7);
    j->params.variant = (msc_variant)db_get_int(r, i, 21);
    j->shapes = (int)db_get_int(r, i, 8);
    j->stage = (int)db_get_int(r, i, 9);
    j->done = (int)db_get_int(r, i, 10);
    j->total = (int)db_get_int(r, i, 11);
    text_col(r, i, 12, j->error, sizeof j->error);
    j->submitted = db_get_real(r, i, 13);
    j->started = db_get_real(r, i, 14);
    j->finished = db_get_real(r, i, 15);
    j->profiles_hit = (int)db_get_int(r, i, 16);
    j->profiles_computed = (int)db_get_int(r, i, 17);
    j->timing.profile_s = db_get_real(r, i, 18);
    j->timing.graph_s = db_get_real(r, i, 19);
    j->timing.path_s = db_get_real(r, i, 20);
    text_col(r, i, 22, j->result_sha256, sizeof j->result_sha256);
    text_col(r, i, 23, j->owner, sizeof j->owner);
    j->error_code = (int)db_get_int(r, i, 24);
}

/* The jobs of "SELECT JOB_COLS FROM jobs tail" (a bound to tail's '?');
 * *jobs is malloc'ed, *n of them. */
static int select_jobs(store *s, const char *tail, const db_arg *a, size_t na,
                       store_job **jobs, int *n, msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT %s FROM jobs %s", JOB_COLS, tail);
    void *rows = NULL;
    int rc = query_all(s, sql, a, na, sizeof **jobs, read_job, &rows, n,
                       "read jobs", err);
    *jobs = rows;
    return rc;
}

/* RUNNING -> QUEUED with the progress reset: of job id, or of every
 * running job when id is NULL. */
static const char REQUEUE[] =
    "UPDATE jobs SET state=0, stage=0, done=0, total=0, started=NULL"
    " WHERE state=1 AND (CAST(?1 AS TEXT) IS NULL OR id=?1)";

int store_requeue_interrupted(store *s, store_job **jobs, int *n,
                              msc_err *err)
{
    *jobs = NULL;
    *n = 0;
    /* In a cluster a running job may be another daemon's: its tasks' leases
     * say when it was left (store_tasks.c). */
    if (store_is_shared(s))
        return MSC_OK;
    const db_arg all[] = {db_text(NULL)};
    pthread_mutex_lock(&s->mu);
    int rc = db_begin(s->db, err);
    if (!rc) {
        rc = select_jobs(s, "WHERE state=1 ORDER BY seq", NULL, 0, jobs, n,
                         err);
        if (!rc)
            rc = store_write(s, REQUEUE, all, 1, NULL, err);
        rc = db_end(s->db, rc, err);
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
                  " used_at, shared_edges, isolated_vertices, duplicate_faces"
#define MESH_NCOLS 11

/* Columns at..at+2 of row i: the oddities, if recorded. */
static void read_oddities(const db_rows *r, int i, int at, msc_mesh_oddities *o,
                          int *known)
{
    *known = !db_is_null(r, i, at);
    o->shared_edges = *known ? (int)db_get_int(r, i, at) : 0;
    o->isolated_vertices = *known ? (int)db_get_int(r, i, at + 1) : 0;
    o->duplicate_faces = *known ? (int)db_get_int(r, i, at + 2) : 0;
}

static void read_mesh(const db_rows *r, int i, void *row)
{
    store_mesh *m = row;
    memset(m, 0, sizeof *m);
    text_col(r, i, 0, m->sha256, sizeof m->sha256);
    text_col(r, i, 1, m->name, sizeof m->name);
    m->format = (int)db_get_int(r, i, 2);
    m->vertices = (int)db_get_int(r, i, 3);
    m->faces = (int)db_get_int(r, i, 4);
    m->bytes = db_get_int(r, i, 5);
    m->mtime_ns = db_get_int(r, i, 6);
    m->used_at = db_get_real(r, i, 7);
    read_oddities(r, i, 8, &m->odd, &m->odd_known);
}

int store_get_mesh(store *s, const char *sha256, store_mesh *out, int *found,
                   msc_err *err)
{
    const db_arg a[] = {db_text(sha256)};
    db_rows r;
    pthread_mutex_lock(&s->mu);
    int rc = query(s, "SELECT " MESH_COLS " FROM meshes WHERE sha256=?", a, 1,
                   &r, "read mesh", err);
    *found = !rc && r.n > 0;
    if (*found)
        read_mesh(&r, 0, out);
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

/* Each owner's first name for a mesh stays. */
static const char ADD_UPLOAD[] =
    "INSERT INTO mesh_uploads(sha256, owner, name) VALUES(?,?,?)"
    " ON CONFLICT DO NOTHING";

int store_add_upload(store *s, const char *sha256, const char *owner,
                     const char *name, msc_err *err)
{
    const db_arg a[] = {db_text(sha256), db_text(owner), db_text(name)};
    return store_write_locked(s, ADD_UPLOAD, a, 3, NULL, err);
}

int store_put_mesh(store *s, const store_mesh *m, const char *owner,
                   msc_err *err)
{
    const db_arg a[] = {db_text(m->sha256), db_text(m->name),
                        db_int(m->format), db_int(m->vertices),
                        db_int(m->faces), db_int(m->bytes),
                        db_int(m->mtime_ns), db_real(m->used_at),
                        db_int(m->odd.shared_edges),
                        db_int(m->odd.isolated_vertices),
                        db_int(m->odd.duplicate_faces)};
    const db_arg b[] = {db_text(m->sha256), db_text(owner), db_text(m->name)};
    pthread_mutex_lock(&s->mu);
    int rc = db_begin(s->db, err);
    /* A re-upload repairs a damaged copy: the first name and format stay,
     * the file's size and mtime are the new ones. */
    if (!rc)
        rc = store_write(s, "INSERT INTO meshes(sha256, name, format,"
                         " vertices, faces, bytes, mtime_ns, used_at,"
                         " shared_edges, isolated_vertices, duplicate_faces)"
                         " VALUES(?,?,?,?,?,?,?,?,?,?,?) ON CONFLICT(sha256)"
                         " DO UPDATE SET bytes=excluded.bytes,"
                         " mtime_ns=excluded.mtime_ns,"
                         " used_at=excluded.used_at,"
                         " shared_edges=excluded.shared_edges,"
                         " isolated_vertices=excluded.isolated_vertices,"
                         " duplicate_faces=excluded.duplicate_faces", a,
                         sizeof a / sizeof *a, NULL, err);
    if (!rc)
        rc = store_write(s, ADD_UPLOAD, b, 3, NULL, err);
    rc = db_end(s->db, rc, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_get_owned_mesh(store *s, const char *sha256, const char *owner,
                         store_mesh *out, int *found, msc_err *err)
{
    const db_arg a[] = {db_text(sha256), db_text(owner)};
    db_rows r;
    pthread_mutex_lock(&s->mu);
    /* the mesh, and owner's name for it: NULL where owner never uploaded
     * it (column MESH_NCOLS) */
    int rc = query(s, "SELECT " MESH_COLS ", (SELECT u.name FROM"
                   " mesh_uploads u WHERE u.sha256 = meshes.sha256 AND"
                   " u.owner = ?2) FROM meshes WHERE sha256 = ?1", a, 2, &r,
                   "read mesh", err);
    *found = !rc && r.n > 0 && !db_is_null(&r, 0, MESH_NCOLS);
    if (*found) {
        read_mesh(&r, 0, out);
        text_col(&r, 0, MESH_NCOLS, out->name, sizeof out->name);
    }
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static int create_job_locked(store *s, const char *owner, const char *name,
                             const msc_params *p, const store_shape *shapes,
                             int M, double now, char id[MSCD_JOB_ID_MAX],
                             msc_err *err)
{
    /* 130 random bits: a clash with any id ever made is not to be expected,
     * and the UNIQUE column would refuse one rather than mix two jobs. seq
     * (an AUTOINCREMENT or a BIGSERIAL) still orders the queue, the
     * listing and a cluster's claims. */
    int rc = jobid_new(id, err);
    if (rc)
        return rc;
    const db_arg job[] = {db_text(id), db_text(owner),
                          db_text(name && *name ? name : NULL),
                          db_int(p->n_ext), db_int(p->n_samples),
                          db_int(p->keep), db_int(p->method),
                          db_int(p->geodesic), db_int(M), db_real(now),
                          db_int(p->variant)};
    rc = store_write(s, "INSERT INTO jobs(id, owner, name, state, n_ext,"
                     " n_samples, keep, method, geodesic, shapes, submitted,"
                     " variant) VALUES(?,?,?,0,?,?,?,?,?,?,?,?)", job,
                     sizeof job / sizeof *job, NULL, err);
    /* One statement per shape: M is at most a thousand, and the whole
     * insert is one transaction, so it is one fsync either way. */
    for (int i = 0; !rc && i < M; i++) {
        const db_arg sh[] = {db_text(id), db_int(i),
                             db_text(shapes[i].sha256),
                             db_text(shapes[i].name)};
        rc = store_write(s, "INSERT INTO job_shapes(job, idx, sha256, name)"
                         " VALUES(?,?,?,?)", sh, sizeof sh / sizeof *sh,
                         NULL, err);
    }
    if (!rc && store_is_shared(s))
        rc = store_tasks_create(s, id, p, shapes, M, err);
    return rc;
}

int store_create_job(store *s, const char *owner, const char *name,
                     const msc_params *p, const store_shape *shapes, int M,
                     double now, char id[MSCD_JOB_ID_MAX], msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = db_begin(s->db, err);
    if (!rc)
        rc = db_end(s->db, create_job_locked(s, owner, name, p, shapes, M,
                                             now, id, err), err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static int delete_job_locked(store *s, const char *id, int *changed,
                             msc_err *err)
{
    const db_arg a[] = {db_text(id)};
    int rc = store_write(s, "DELETE FROM job_shapes WHERE job=?", a, 1, NULL,
                         err);
    if (!rc)
        rc = store_write(s, "DELETE FROM jobs WHERE id=? AND state >= 2", a,
                         1, changed, err);
    return rc;
}

int store_delete_job(store *s, const char *id, int *changed, msc_err *err)
{
    pthread_mutex_lock(&s->mu);
    int rc = db_begin(s->db, err);
    if (!rc) {
        rc = delete_job_locked(s, id, changed, err);
        /* a job that is still queued or running keeps its shapes too */
        if (!rc && !*changed)
            rc = MSC_ECANCELLED;
        rc = db_end(s->db, rc, err);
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
    const db_arg a[] = {db_text(id)};
    db_rows r;
    pthread_mutex_lock(&s->mu);
    int rc = query(s, sql, a, 1, &r, "read job", err);
    *found = !rc && r.n > 0;
    if (*found)
        read_job(&r, 0, out);
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static void read_shape(const db_rows *r, int i, void *row)
{
    store_shape *x = row;
    text_col(r, i, 0, x->sha256, sizeof x->sha256);
    text_col(r, i, 1, x->name, sizeof x->name);
    x->format = (int)db_get_int(r, i, 2);
    x->vertices = (int)db_get_int(r, i, 3);
    x->faces = (int)db_get_int(r, i, 4);
    read_oddities(r, i, 5, &x->odd, &x->odd_known);
}

int store_job_shapes(store *s, const char *id, store_shape **shapes, int *M,
                     msc_err *err)
{
    const db_arg a[] = {db_text(id)};
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = query_all(s, "SELECT js.sha256, js.name, m.format, m.vertices,"
                       " m.faces, m.shared_edges, m.isolated_vertices,"
                       " m.duplicate_faces FROM job_shapes js JOIN meshes m"
                       " ON m.sha256 = js.sha256 WHERE js.job=?"
                       " ORDER BY js.idx", a, 1, sizeof **shapes, read_shape,
                       &rows, M, "read job shapes", err);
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
    const db_arg a[] = {db_text(owner), db_int(limit)};
    pthread_mutex_lock(&s->mu);
    int rc = select_jobs(s, "WHERE owner=? ORDER BY seq DESC LIMIT ?", a, 2,
                         jobs, n, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_count(store *s, store_counts *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    db_rows r;
    pthread_mutex_lock(&s->mu);
    int rc = query(s, "SELECT state, COUNT(*) FROM jobs GROUP BY state", NULL,
                   0, &r, "count jobs", err);
    for (int i = 0; !rc && i < r.n; i++) {
        long long state = db_get_int(&r, i, 0);
        if (state >= 0 && state < 5)
            out->jobs[state] = (int)db_get_int(&r, i, 1);
    }
    db_rows_free(&r);
    if (!rc)
        rc = query(s, "SELECT COUNT(*) FROM meshes", NULL, 0, &r,
                   "count meshes", err);
    if (!rc)
        out->meshes = (int)db_get_int(&r, 0, 0);
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_claim_next(store *s, double now, char id[MSCD_JOB_ID_MAX],
                     int *found, msc_err *err)
{
    db_rows r;
    pthread_mutex_lock(&s->mu);
    /* Round robin by owner: the queued job of the owner whose last job
     * started longest ago (never: first), then in submission order; one
     * owner's queue runs first in, first out. */
    int rc = query(s, "SELECT id, shapes FROM jobs j WHERE state=0"
                   " ORDER BY COALESCE((SELECT MAX(k.started) FROM jobs k"
                   " WHERE k.owner=j.owner), -1), seq LIMIT 1", NULL, 0, &r,
                   "find queued job", err);
    *found = !rc && r.n > 0;
    int M = 0;
    if (*found) {
        text_col(&r, 0, 0, id, MSCD_JOB_ID_MAX);
        M = (int)db_get_int(&r, 0, 1);
    }
    db_rows_free(&r);
    if (!rc && *found) {
        const db_arg a[] = {db_real(now), db_int(M), db_text(id)};
        rc = store_write(s, "UPDATE jobs SET state=1, started=?, stage=1,"
                         " done=0, total=? WHERE id=? AND state=0", a, 3,
                         NULL, err);
    }
    if (rc)
        *found = 0;
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_set_progress(store *s, const char *id, int stage, int done,
                       int total, msc_err *err)
{
    const db_arg a[] = {db_int(stage), db_int(done), db_int(total),
                        db_text(id)};
    return store_write_locked(s, "UPDATE jobs SET stage=?, done=?, total=?"
                              " WHERE id=? AND state=1", a, 4, NULL, err);
}

int store_finish_job(store *s, const char *id, int profiles_hit,
                     int profiles_computed, const msc_timing *t,
                     const char *result_sha256, double now, int *changed,
                     msc_err *err)
{
    const db_arg a[] = {db_real(now), db_int(profiles_hit),
                        db_int(profiles_computed), db_real(t->profile_s),
                        db_real(t->graph_s), db_real(t->path_s),
                        db_text(result_sha256), db_text(id)};
    return store_write_locked(s, "UPDATE jobs SET state=2, finished=?,"
                              " profiles_hit=?, profiles_computed=?,"
                              " t_profile=?, t_graph=?, t_path=?,"
                              " error=NULL, error_code=0, result_sha256=?"
                              " WHERE id=? AND state=1", a,
                              sizeof a / sizeof *a, changed, err);
}

int store_fail_job(store *s, const char *id, int state, int code,
                   const char *error, double now, int *changed, msc_err *err)
{
    const db_arg a[] = {db_int(state), db_int(code), db_text(error),
                        db_real(now), db_text(id)};
    return store_write_locked(s, "UPDATE jobs SET state=?, error_code=?,"
                              " error=?, finished=? WHERE id=? AND state=1",
                              a, 5, changed, err);
}

int store_requeue_job(store *s, const char *id, msc_err *err)
{
    const db_arg a[] = {db_text(id)};
    return store_write_locked(s, REQUEUE, a, 1, NULL, err);
}

int store_cancel_queued(store *s, const char *id, double now, int *changed,
                        msc_err *err)
{
    const db_arg a[] = {db_real(now), db_int(JOB_ERROR_CANCELLED),
                        db_text(id)};
    return store_write_locked(s, "UPDATE jobs SET state=4, finished=?,"
                              " error_code=?,"
                              " error='cancelled before it started'"
                              " WHERE id=? AND state=0", a, 3, changed, err);
}

int store_mesh_verified(store *s, const char *sha256, long long mtime_ns,
                        msc_err *err)
{
    const db_arg a[] = {db_int(mtime_ns), db_text(sha256)};
    return store_write_locked(s, "UPDATE meshes SET mtime_ns=?"
                              " WHERE sha256=?", a, 2, NULL, err);
}

int store_touch_meshes(store *s, const char *const *sha256, int n, double now,
                       msc_err *err)
{
    if (n <= 0)
        return MSC_OK;
    pthread_mutex_lock(&s->mu);
    /* one transaction: one fsync for the whole collection */
    int rc = db_begin(s->db, err);
    if (!rc) {
        for (int i = 0; !rc && i < n; i++) {
            const db_arg a[] = {db_real(now), db_text(sha256[i])};
            rc = store_write(s, "UPDATE meshes SET used_at=? WHERE sha256=?",
                             a, 2, NULL, err);
        }
        rc = db_end(s->db, rc, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static int list_meshes(store *s, const char *tail, double used_before,
                       store_mesh **meshes, int *n, msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT " MESH_COLS " FROM meshes %s", tail);
    const db_arg a[] = {db_real(used_before)};
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = query_all(s, sql, a, strchr(tail, '?') ? 1 : 0, sizeof **meshes,
                       read_mesh, &rows, n, "read meshes", err);
    pthread_mutex_unlock(&s->mu);
    *meshes = rows;
    return rc;
}

int store_all_meshes(store *s, store_mesh **meshes, int *n, msc_err *err)
{
    return list_meshes(s, "ORDER BY sha256", 0, meshes, n, err);
}

/* No job of any state refers to the mesh: what the garbage collector may
 * take. The index job_shapes_by_mesh makes each test one lookup. */
#define MESH_UNUSED "NOT EXISTS (SELECT 1 FROM job_shapes js" \
                    " WHERE js.sha256 = meshes.sha256)"

int store_unused_meshes(store *s, double used_before, store_mesh **meshes,
                        int *n, msc_err *err)
{
    return list_meshes(s, "WHERE used_at < ? AND " MESH_UNUSED
                       " ORDER BY sha256", used_before, meshes, n, err);
}

int store_drop_unused_mesh(store *s, const char *sha256, double used_before,
                           int *changed, msc_err *err)
{
    const db_arg a[] = {db_text(sha256), db_real(used_before)};
    pthread_mutex_lock(&s->mu);
    int rc = db_begin(s->db, err);
    if (!rc)
        rc = store_write(s, "DELETE FROM meshes WHERE sha256=? AND"
                         " used_at < ? AND " MESH_UNUSED, a, 2, changed, err);
    if (!rc && *changed)
        rc = store_write(s, "DELETE FROM mesh_uploads WHERE sha256=?", a, 1,
                         NULL, err);
    rc = db_end(s->db, rc, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_mesh_users(store *s, const char *sha256, int *active, int *final,
                     msc_err *err)
{
    const db_arg a[] = {db_text(sha256)};
    db_rows r;
    *active = *final = 0;
    pthread_mutex_lock(&s->mu);
    int rc = query(s, "SELECT COUNT(DISTINCT CASE WHEN j.state < 2 THEN"
                   " j.id END), COUNT(DISTINCT CASE WHEN j.state >= 2"
                   " THEN j.id END) FROM job_shapes js JOIN jobs j"
                   " ON j.id = js.job WHERE js.sha256=?", a, 1, &r,
                   "count mesh users", err);
    if (!rc && r.n) {
        *active = (int)db_get_int(&r, 0, 0);
        *final = (int)db_get_int(&r, 0, 1);
    }
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_fail_jobs_needing(store *s, const char *sha256, const char *error,
                            double now, int *changed, msc_err *err)
{
    const db_arg a[] = {db_int(JOB_ERROR_STORE), db_text(error),
                        db_real(now), db_text(sha256)};
    return store_write_locked(s, "UPDATE jobs SET state=3, error_code=?,"
                              " error=?, finished=? WHERE state < 2 AND id IN"
                              " (SELECT job FROM job_shapes WHERE sha256=?)",
                              a, 4, changed, err);
}

static void read_ref(const db_rows *r, int i, void *row)
{
    store_job_ref *x = row;
    memset(x, 0, sizeof *x);
    text_col(r, i, 0, x->id, sizeof x->id);
    x->state = (int)db_get_int(r, i, 1);
    x->finished = db_get_real(r, i, 2);
    text_col(r, i, 3, x->result_sha256, sizeof x->result_sha256);
}

static int job_refs(store *s, const char *tail, const db_arg *a, size_t na,
                    store_job_ref **jobs, int *n, msc_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT id, state, finished, result_sha256"
             " FROM jobs %s", tail);
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = query_all(s, sql, a, na, sizeof **jobs, read_ref, &rows, n,
                       "read jobs", err);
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
    const db_arg a[] = {db_real(before), db_int(limit)};
    return job_refs(s, "WHERE state >= 2 AND finished < ?"
                    " ORDER BY finished, seq LIMIT ?", a, 2, jobs, n, err);
}

static void read_key(const db_rows *r, int i, void *row)
{
    store_profile_key *k = row;
    memset(k, 0, sizeof *k);
    text_col(r, i, 0, k->sha256, sizeof k->sha256);
    k->n_ext = (int)db_get_int(r, i, 1);
    k->n_samples = (int)db_get_int(r, i, 2);
    k->geodesic = (int)db_get_int(r, i, 3);
}

int store_profile_keys(store *s, store_profile_key **keys, int *n,
                       msc_err *err)
{
    void *rows = NULL;
    pthread_mutex_lock(&s->mu);
    int rc = query_all(s, "SELECT DISTINCT js.sha256, j.n_ext, j.n_samples,"
                       " j.geodesic FROM job_shapes js JOIN jobs j"
                       " ON j.id = js.job", NULL, 0, sizeof **keys, read_key,
                       &rows, n, "read profile keys", err);
    pthread_mutex_unlock(&s->mu);
    *keys = rows;
    return rc;
}

int store_requeue_done(store *s, const char *id, int *changed, msc_err *err)
{
    const db_arg a[] = {db_text(id)};
    pthread_mutex_lock(&s->mu);
    int rc = db_begin(s->db, err);
    if (!rc) {
        rc = store_write(s, "UPDATE jobs SET state=0, stage=0, done=0,"
                         " total=0, started=NULL, finished=NULL,"
                         " result_sha256=NULL WHERE id=? AND state=2", a, 1,
                         changed, err);
        /* in a cluster the job runs again as its tasks do */
        if (!rc && *changed && store_is_shared(s))
            rc = store_tasks_requeue(s, id, err);
        rc = db_end(s->db, rc, err);
    }
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_mesh_dropped(store *s, const char *sha256, msc_err *err)
{
    const db_arg a[] = {db_text(sha256)};
    return store_write_locked(s, "UPDATE meshes SET bytes=-1, mtime_ns=0"
                              " WHERE sha256=?", a, 1, NULL, err);
}

int store_quick_check(store *s, char *out, size_t n, msc_err *err)
{
    db_rows r;
    /* PostgreSQL checks its own pages (and has no quick_check): there the
     * check is that the schema answers. */
    const char *sql = store_is_shared(s)
        ? "SELECT CASE WHEN COUNT(*) >= 0 THEN 'ok' END FROM jobs"
        : "PRAGMA quick_check";
    pthread_mutex_lock(&s->mu);
    int rc = query(s, sql, NULL, 0, &r, "check the database", err);
    snprintf(out, n, "%s", "no answer");
    if (!rc && r.n)
        text_col(&r, 0, 0, out, n);
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}
