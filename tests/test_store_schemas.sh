#!/usr/bin/env bash
# The job database is written twice, once per engine (server/db/store.c for
# SQLite, server/db/store_pg.c for PostgreSQL): a daemon on each makes its
# schema, and both must have the same tables with the same columns, so a
# column added to one and forgotten in the other fails here. PostgreSQL's
# own: tasks (a cluster's task queue; a single daemon runs its jobs
# itself) and schema_version (SQLite keeps its version in user_version).
# Skipped only without PostgreSQL.
. "$(dirname "$0")/mscd_lib.sh"
. "$(dirname "$0")/pg_lib.sh"

if ! pg_available; then
    echo "skip: PostgreSQL 15 is not installed ($PG_BIN/initdb, user postgres)"
    exit 77
fi
pg_start
start_mscd lite
stop_mscd
start_mscd pg --database "$PG_DB"
stop_mscd

/usr/bin/python3 - "$T/lite/mscd.db" >"$T/lite.cols" <<'PY' || fail "cannot read the SQLite schema"
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type='table' AND name NOT LIKE 'sqlite_%'"):
    for row in db.execute("PRAGMA table_info(%s)" % t):
        print("%s.%s" % (t, row[1]))
PY
psql_q "SELECT table_name || '.' || column_name FROM information_schema.columns
        WHERE table_schema = 'public' AND table_name NOT IN ('tasks', 'schema_version')" \
    >"$T/pg.cols" || fail "cannot read the PostgreSQL schema"
[ "$(psql_q "SELECT COUNT(*) FROM information_schema.tables WHERE table_schema = 'public'
             AND table_name IN ('tasks', 'schema_version')")" = 2 ] ||
    fail "PostgreSQL has no tasks or schema_version table"
sort -o "$T/lite.cols" "$T/lite.cols"
sort -o "$T/pg.cols" "$T/pg.cols"
[ "$(wc -l <"$T/lite.cols")" -ge 10 ] || fail "only $(wc -l <"$T/lite.cols") SQLite columns"
diff "$T/lite.cols" "$T/pg.cols" >"$T/diff" ||
    fail "the SQLite (<) and PostgreSQL (>) schemas differ: $(cat "$T/diff")"
pass "SQLite and PostgreSQL: the same $(cut -d. -f1 "$T/lite.cols" | sort -u | wc -l) tables, $(wc -l <"$T/lite.cols") columns"
