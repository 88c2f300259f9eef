/* PostgreSQL's schema for the store: the columns of SQLite's schema 4
 * (store.c) in PostgreSQL's types (64-bit integers where SQLite's INTEGER
 * holds sizes and times in nanoseconds, DOUBLE PRECISION for REAL), plus
 * the cluster's tasks. Keys compare as bytes (COLLATE "C"), so ORDER BY
 * sorts them as strcmp does, as the garbage collector's and mscd --check's
 * binary searches expect, whatever the database's locale. Versioned in
 * its own table, schema_version: each
 * daemon creates or migrates the schema at start, one at a time under an
 * advisory lock, since a cluster's daemons often start together. */
#include "db/store_impl.h"

#include <stdio.h>

/* Version 1: SQLite's schema 3 and the tasks. Version 2: jobs.owner, as
 * SQLite's schema 4. Version 3: jobs.error_code, as SQLite's schema 5.
 * Version 4: mesh_uploads, as SQLite's schema 6. */
#define PG_SCHEMA_VERSION 5

/* Any 64-bit number the daemons agree on: the advisory lock of schema
 * changes ("msc" and the port). */
#define SCHEMA_LOCK_KEY 7341001

static const char PG_SCHEMA[] =
    "CREATE TABLE IF NOT EXISTS schema_version(version INTEGER NOT NULL);"
    "CREATE TABLE IF NOT EXISTS meshes("
    " sha256 TEXT COLLATE \"C\" PRIMARY KEY, name TEXT NOT NULL,"
    " format INTEGER NOT NULL,"
    " vertices INTEGER NOT NULL, faces INTEGER NOT NULL,"
    " bytes BIGINT NOT NULL, mtime_ns BIGINT NOT NULL DEFAULT 0,"
    " used_at DOUBLE PRECISION NOT NULL DEFAULT 0, shared_edges INTEGER,"
    " isolated_vertices INTEGER, duplicate_faces INTEGER);"
    "CREATE TABLE IF NOT EXISTS jobs("
    " seq BIGSERIAL PRIMARY KEY, id TEXT COLLATE \"C\" UNIQUE, name TEXT,"
    " state INTEGER NOT NULL, n_ext INTEGER NOT NULL,"
    " n_samples INTEGER NOT NULL, keep INTEGER NOT NULL,"
    " method INTEGER NOT NULL, geodesic INTEGER NOT NULL,"
    " shapes INTEGER NOT NULL, stage INTEGER NOT NULL DEFAULT 0,"
    " done INTEGER NOT NULL DEFAULT 0, total INTEGER NOT NULL DEFAULT 0,"
    " error TEXT, submitted DOUBLE PRECISION NOT NULL,"
    " started DOUBLE PRECISION, finished DOUBLE PRECISION,"
    " profiles_hit INTEGER NOT NULL DEFAULT 0,"
    " profiles_computed INTEGER NOT NULL DEFAULT 0,"
    " t_profile DOUBLE PRECISION NOT NULL DEFAULT 0,"
    " t_graph DOUBLE PRECISION NOT NULL DEFAULT 0,"
    " t_path DOUBLE PRECISION NOT NULL DEFAULT 0,"
    " variant INTEGER NOT NULL DEFAULT 0, result_sha256 TEXT,"
    " owner TEXT NOT NULL DEFAULT 'default',"
    " error_code INTEGER NOT NULL DEFAULT 0);"
    "CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, seq);"
    "CREATE TABLE IF NOT EXISTS job_shapes("
    " job TEXT COLLATE \"C\" NOT NULL REFERENCES jobs(id),"
    " idx INTEGER NOT NULL,"
    " sha256 TEXT COLLATE \"C\" NOT NULL REFERENCES meshes(sha256),"
    " name TEXT NOT NULL, PRIMARY KEY(job, idx));"
    "CREATE INDEX IF NOT EXISTS job_shapes_by_mesh ON job_shapes(sha256);"
    "CREATE TABLE IF NOT EXISTS mesh_uploads("
    " sha256 TEXT COLLATE \"C\" NOT NULL, owner TEXT NOT NULL,"
    " name TEXT NOT NULL, PRIMARY KEY(sha256, owner));"
    /* state: 0 to do, 1 done. A task to do is free when leased_by is NULL
     * or lease_until has passed. ran_by: the worker that finished it. */
    "CREATE TABLE IF NOT EXISTS tasks("
    " job TEXT COLLATE \"C\" NOT NULL REFERENCES jobs(id)"
    "  ON DELETE CASCADE,"
    " idx INTEGER NOT NULL, kind INTEGER NOT NULL,"
    " state INTEGER NOT NULL DEFAULT 0, leased_by TEXT,"
    " lease_until DOUBLE PRECISION, claims INTEGER NOT NULL DEFAULT 0,"
    " ran_by TEXT, hit INTEGER NOT NULL DEFAULT 0,"
    " seconds DOUBLE PRECISION, finished DOUBLE PRECISION,"
    " PRIMARY KEY(job, idx));"
    "CREATE INDEX IF NOT EXISTS tasks_to_do ON tasks(state, job)"
    " WHERE state = 0;";

/* Version 2: a job belongs to the token name that submitted it; a version 1
 * cluster's jobs were submitted with the one token there was, or none, and
 * are now the name "default" (auth.h), as in SQLite's migration 3 -> 4. */
static const char PG_MIGRATE_1_2[] =
    "ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT 'default';";

/* Version 3: why a job failed, as a code (SQLite's migration 4 -> 5, whose
 * comment says why old failures keep none). */
static const char PG_MIGRATE_2_3[] =
    "ALTER TABLE jobs ADD COLUMN error_code INTEGER NOT NULL DEFAULT 0;"
    "UPDATE jobs SET error_code=4 WHERE state=4;";

/* After the migrations, so that the column exists in every database: `list`
 * reads one owner's jobs newest first. */
static const char PG_OWNER_INDEX[] =
    "CREATE INDEX IF NOT EXISTS jobs_by_owner ON jobs(owner, seq);";

int store_pg_schema(db *d, msc_err *err)
{
    char lock[96];
    snprintf(lock, sizeof lock, "SELECT pg_advisory_xact_lock(%d)",
             SCHEMA_LOCK_KEY);
    int rc = db_begin(d, err);
    if (rc)
        return rc;
    rc = db_exec(d, lock, err);
    if (!rc)
        rc = db_exec(d, PG_SCHEMA, err);
    db_rows r = {0};
    if (!rc)
        rc = db_query(d, "SELECT MAX(version) FROM schema_version", NULL, 0,
                      &r, NULL, "read schema version", err);
    int fresh = !rc && db_is_null(&r, 0, 0);
    int v = rc || fresh ? 0 : (int)db_get_int(&r, 0, 0);
    db_rows_free(&r);
    /* Migrations from older versions, each from v to v + 1, all in the
     * transaction that stamps the new version. */
    int migrated = 0;
    if (!rc && v == 1) {
        rc = db_exec(d, PG_MIGRATE_1_2, err);
        v = 2;
        migrated = 1;
    }
    if (!rc && v == 2) {
        rc = db_exec(d, PG_MIGRATE_2_3, err);
        v = 3;
        migrated = 1;
    }
    if (!rc && v == 3) {
        rc = db_exec(d, STORE_UPLOADS_BACKFILL, err);
        v = 4;
        migrated = 1;
    }
    if (!rc && v == 4) {
        rc = db_exec(d, STORE_ODDITIES_COLUMNS, err);
        v = 5;
        migrated = 1;
    }
    if (!rc && (fresh || migrated)) {
        const db_arg a[] = {db_int(PG_SCHEMA_VERSION)};
        rc = db_query(d, "INSERT INTO schema_version(version) VALUES(?)", a,
                      1, NULL, NULL, "stamp schema version", err);
    } else if (!rc && v != PG_SCHEMA_VERSION) {
        rc = msc_fail(err, MSC_EINPUT, "the PostgreSQL database has schema "
                      "version %d; this mscd knows version %d", v,
                      PG_SCHEMA_VERSION);
    }
    if (!rc)
        rc = db_exec(d, PG_OWNER_INDEX, err);
    return db_end(d, rc, err);
}
