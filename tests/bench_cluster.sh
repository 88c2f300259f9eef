#!/usr/bin/env bash
# Benchmark (printed, not asserted): one job on a synthetic collection
# (BENCH_SHAPES shapes of BENCH_VERTICES vertices, cold cache) on a single
# SQLite mscd, then on clusters of 1, 2 and 3 mscd on one private
# PostgreSQL (each cluster its own database and data directory); time per
# stage and wall time from submit to done, and the overhead against the
# single node. Then queue latency: BENCH_JOBS small jobs submitted at once
# to a 3-node cluster, submit to first task claimed (jobs.started -
# jobs.submitted) and the time to drain them. Every daemon gets
# --workers BENCH_THREADS (default 2: this machine's cores), so a cluster
# on one machine shows the cost of coordination, not a speed-up. Beside
# the wall times, the CPU seconds the job cost every mscd and (for a
# cluster) the PostgreSQL server: on a shared machine wall time swings
# with other load, CPU time far less, and a cluster's extra CPU is what
# coordination costs.
. "$(dirname "$0")/mscd_lib.sh"
. "$(dirname "$0")/pg_lib.sh"

SHAPES=${BENCH_SHAPES:-71}
VERTS=${BENCH_VERTICES:-1500}
JOBS=${BENCH_JOBS:-100}
THREADS=${BENCH_THREADS:-2}

if ! pg_available; then
    echo "skip: PostgreSQL 15 is not installed ($PG_BIN/initdb)"
    exit 0
fi
pg_start
synth "$T/c" "$SHAPES" "$VERTS" 41
synth "$T/small" 2 1000 42

ms() { date +%s%3N; }

# cpu_ticks PID...: user + system clock ticks of these processes so far.
cpu_ticks() {
    local p
    for p in "$@"; do awk '{print $14 + $15}' "/proc/$p/stat" 2>/dev/null; done |
        awk '{s += $1} END {print s + 0}'
}
# pg_ticks: the same for the PostgreSQL server: the postmaster with the
# backends it has reaped, and the ones still running.
pg_ticks() {
    local pm
    pm=$(head -n 1 "$T/pg/postmaster.pid")
    { awk '{print $14 + $15 + $16 + $17}' "/proc/$pm/stat"
      cpu_ticks $(pgrep -P "$pm"); } | awk '{s += $1} END {print s + 0}'
}
# pg_or_0: pg_ticks when $JOB_DB is set (a cluster), else 0.
pg_or_0() {
    if [ -n "${JOB_DB:-}" ]; then pg_ticks; else echo 0; fi
}
HZ=$(getconf CLK_TCK)

# job_s JOB: seconds from its submit to its end, as the database has them
# (no upload, no client polling): PostgreSQL when $JOB_DB is set, else the
# single node's SQLite file.
job_s() {
    local q="SELECT finished - submitted FROM jobs WHERE id='$1'"
    if [ -n "${JOB_DB:-}" ]; then
        psql "$JOB_DB" -X -A -t -q -c "$q"
    else
        python3 -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute(sys.argv[2]).fetchone()[0])" \
            "$T/single/mscd.db" "$q"
    fi
}

# run_job LABEL PID...: submits $T/c through $SERVER, waits, prints a table
# row: the stages' times as the result has them, the job's time in the
# database, the client's wall time (upload and polling included), the job
# time's difference from the single node's, and the CPU seconds of the
# daemons PID... (and PostgreSQL when $JOB_DB is set) with their
# difference from the single node's.
run_job() {
    local t0 t1 j js c0 c1 p0 p1 label=$1
    shift
    c0=$(cpu_ticks "$@")
    p0=$(pg_or_0)
    t0=$(ms)
    j=$(client submit "$T"/c/*.ply 2>/dev/null) || fail "$label: submit"
    client wait "$j" 2>/dev/null || fail "$label: $(client status "$j")"
    t1=$(ms)
    c1=$(cpu_ticks "$@")
    p1=$(pg_or_0)
    client fetch "$j" -o "$T/$label.json" || fail "$label: fetch"
    js=$(job_s "$j")
    python3 - "$T/$label.json" "$label" "$((t1 - t0))" "$js" "${BASE_S:-0}" \
        "$((c1 - c0 + p1 - p0))" "$HZ" "${BASE_CPU:-0}" "$((p1 - p0))" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
t = r["timing_s"]
wall, js, base = int(sys.argv[3]) / 1000, float(sys.argv[4]), float(sys.argv[5])
cpu, cbase = int(sys.argv[6]) / int(sys.argv[7]), float(sys.argv[8])
over = "%+.1f%%" % (100 * (js - base) / base) if base else "-"
pg = int(sys.argv[9]) / int(sys.argv[7])
cover = "%+.1f%%" % (100 * (cpu - cbase) / cbase) if cbase else "-"
print("%-12s %9.2f %9.2f %9.2f %9.2f %9.2f %9s %9.2f %9.2f %9s" % (sys.argv[2],
      t["profile"], t["graph"], t["path"], js, wall, over, cpu, pg, cover))
EOF
    echo "$js" >"$T/$label.s"
    echo "$(((c1 - c0 + p1 - p0) * 1000 / HZ))" | awk '{print $1 / 1000}' >"$T/$label.cpu"
}

echo "one job: $SHAPES shapes x $VERTS vertices, cold cache, --workers $THREADS per mscd"
printf '%-12s %9s %9s %9s %9s %9s %9s %9s %9s %9s\n' setup profile_s graph_s path_s job_s wall_s overhead cpu_s of_it_pg cpu_over
start_mscd single --workers "$THREADS"
run_job sqlite "$MSCD_PID"
stop_mscd
BASE_S=$(cat "$T/sqlite.s")
BASE_CPU=$(cat "$T/sqlite.cpu")

for nodes in 1 2 3; do
    psql "$PG_DB" -X -q -c "CREATE DATABASE msc$nodes" || fail "create database"
    db="${PG_DB/dbname=msc/dbname=msc$nodes}"
    pids=""
    first=""
    for n in $(seq "$nodes"); do
        start_mscd "n${nodes}_$n" --database "$db" --data-dir "$T/shared$nodes" \
            --workers "$THREADS" --worker-name "w$n"
        pids="$pids $MSCD_PID"
        [ -z "$first" ] && first=$SERVER
    done
    SERVER=$first
    JOB_DB=$db run_job "cluster_$nodes" $pids
    same_maps "$T/cluster_$nodes.json" "$T/sqlite.json" ||
        echo "note: cluster of $nodes gave other maps than the single node"
    psql "$db" -X -A -t -q -F ' ' -c "SELECT ran_by,
      SUM(CASE WHEN kind=1 THEN 1 ELSE 0 END), SUM(CASE WHEN kind=3 THEN 1 ELSE 0 END),
      SUM(CASE WHEN kind=2 THEN 1 ELSE 0 END) FROM tasks GROUP BY ran_by ORDER BY ran_by" |
        awk '{printf "  %s ran %d profile, %d graph, %d path tasks\n", $1, $2, $3, $4}'
    for p in $pids; do MSCD_PID=$p; stop_mscd; done
done

# Queue latency: JOBS small jobs at once to a 3-node cluster.
psql "$PG_DB" -X -q -c "CREATE DATABASE mscq" || fail "create database"
db="${PG_DB/dbname=msc/dbname=mscq}"
pids=""
for n in 1 2 3; do
    start_mscd "q$n" --database "$db" --data-dir "$T/sharedq" \
        --workers "$THREADS" --worker-name "q$n"
    pids="$pids $MSCD_PID"
done
# submits go round the three daemons, as a load balancer would send them
servers=()
for n in 1 2 3; do servers+=("$(cat "$T/q$n.ready")"); done
client submit --wait "$T"/small/*.ply >/dev/null 2>&1 || fail "warm-up job"
t0=$(ms)
for i in $(seq "$JOBS"); do
    "$B/msc-client" --server "${servers[$((i % 3))]}" submit --keep $((i % 16 + 1)) \
        "$T"/small/*.ply >/dev/null 2>&1 ||
        fail "queue job $i"
done
t1=$(ms)
for i in $(seq 1200); do
    left=$(psql "$db" -X -A -t -q -c "SELECT COUNT(*) FROM jobs WHERE state < 2")
    [ "$left" -eq 0 ] && break
    sleep 0.1
done
t2=$(ms)
psql "$db" -X -A -t -q -F ' ' -c "SELECT
  percentile_cont(0.5) WITHIN GROUP (ORDER BY started - submitted),
  percentile_cont(0.9) WITHIN GROUP (ORDER BY started - submitted),
  MAX(started - submitted), MIN(started - submitted)
  FROM jobs WHERE seq > 1" | awk -v n="$JOBS" -v took=$((t1 - t0)) -v drain=$((t2 - t0)) '{
  printf "queue: %d jobs (2 shapes each) submitted in %.2f s to 3 nodes, all done %.2f s after the first submit\n", n, took / 1000, drain / 1000
  printf "queue latency (submit to first task claimed): min %.3f s, median %.3f s, p90 %.3f s, max %.3f s\n", $4, $1, $2, $3 }'
psql "$db" -X -A -t -q -F ' ' -c "SELECT ran_by, COUNT(*) FROM tasks GROUP BY ran_by ORDER BY ran_by" |
    awk '{printf "  %s ran %d tasks\n", $1, $2}'
for p in $pids; do MSCD_PID=$p; stop_mscd; done
