# Shared by tests/test_mscd_cluster.sh and tests/bench_cluster.sh (sourced
# after mscd_lib.sh): a private PostgreSQL for one script, in $T/pg, owned
# by the `postgres` system user that Debian's package creates, listening
# only on a Unix socket in $T/pgsock (no TCP), stopped at exit.
PG_BIN=${PG_BIN:-/usr/lib/postgresql/15/bin}
PG_DB=""

# pg_available: 0 if this machine can run a private PostgreSQL.
pg_available() {
    [ -x "$PG_BIN/initdb" ] && [ -x "$PG_BIN/pg_ctl" ] &&
        id postgres >/dev/null 2>&1 && command -v runuser >/dev/null
}

# pg_run CMD...: CMD as the postgres user. initdb and the server write to
# /dev/null; where it is not a device (some containers have a plain file
# writable by root only), they get a writable sink bind-mounted over it in a
# mount namespace of their own, which nothing else sees.
pg_run() {
    if [ -c /dev/null ]; then
        runuser -u postgres -- "$@"
        return
    fi
    [ -f "$T/devnull" ] || { : >"$T/devnull"; chmod 666 "$T/devnull"; }
    unshare -m sh -c 'mount --bind "$1" /dev/null || exit 1; shift
        exec runuser -u postgres -- "$@"' sh "$T/devnull" "$@"
}

pg_stop() {
    [ -d "$T/pg" ] && pg_run "$PG_BIN/pg_ctl" -D "$T/pg" -m immediate stop \
        >/dev/null 2>&1
    return 0
}

# pg_start: initdb and start; sets PG_DB to a libpq connection string for
# database "msc", stopped at exit before anything else (EXIT_HOOKS).
pg_start() {
    chmod 755 "$T"
    mkdir -p "$T/pg" "$T/pgsock"
    : >"$T/pg.log"
    chown postgres "$T/pg" "$T/pgsock" "$T/pg.log"
    pg_run "$PG_BIN/initdb" -D "$T/pg" -A trust -U postgres \
        >"$T/initdb.log" 2>&1 || { cat "$T/initdb.log" >&2; fail "initdb failed"; }
    EXIT_HOOKS=(pg_stop "${EXIT_HOOKS[@]}")
    pg_run "$PG_BIN/pg_ctl" -D "$T/pg" -l "$T/pg.log" -w \
        -o "-k $T/pgsock -c listen_addresses='' -p 5433 -c fsync=off" start \
        >/dev/null 2>&1 || { cat "$T/pg.log" >&2; fail "PostgreSQL did not start"; }
    "$PG_BIN/psql" -h "$T/pgsock" -p 5433 -U postgres -X -q \
        -c "CREATE DATABASE msc" postgres || fail "cannot create database msc"
    PG_DB="host=$T/pgsock port=5433 user=postgres dbname=msc"
}

# psql_q SQL: one query's rows, unaligned, no header.
psql_q() {
    psql "$PG_DB" -X -A -t -q -c "$1"
}
