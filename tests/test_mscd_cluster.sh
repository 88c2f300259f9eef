#!/usr/bin/env bash
# Three mscd on one PostgreSQL and one data directory (a private server
# started here, on a Unix socket only): a 12-shape job submitted through
# the first and fetched through the third equals the same job on a single
# SQLite mscd; its profile tasks and its graph tasks (stage 2 in blocks of
# pairs) each ran on at least two workers; list, status and stats are
# cluster-wide; kill -9 of a worker holding a graph task, and of the one
# holding the path task, mid-job, still ends with the same result once the
# lease runs out; two
# clients submitting at once to different daemons get single-node results;
# two named tokens reach their own jobs through any daemon and each other's
# through none (NOT_FOUND as for an unknown id, own-only list); a cancel
# through one daemon stops the job's tasks on the others;
# mscd --check works on the shared store. Skipped only without PostgreSQL.
. "$(dirname "$0")/mscd_lib.sh"
. "$(dirname "$0")/pg_lib.sh"

if ! pg_available; then
    echo "skip: PostgreSQL 15 is not installed ($PG_BIN/initdb, user postgres;" \
        "deploy/install-deps.sh installs it)"
    exit 77
fi
pg_start

synth "$T/c12" 12 2500 31
synth "$T/c8" 8 1500 32
synth "$T/c6" 6 1500 33

# The single-node references, on SQLite.
start_mscd single --workers 2
for spec in "c12 r12" "c8 r8" "c6 r6"; do
    set -- $spec
    dir=$1 ref=$2
    shift 2
    j=$(client submit --wait "$@" "$T/$dir"/*.ply 2>/dev/null) || fail "single node: $ref"
    client fetch "$j" -o "$T/$ref.json" || fail "single node: fetch $ref"
done
stop_mscd
pass "single-node references"

# Every daemon reads the same token file: two names and a bare token
# (default), which the steps before 6 use.
cat >"$T/cluster.tok" <<'TOK'
alice  alice-c1uster
bob    bob-c1uster
shared-c1uster
TOK
printf 'alice-c1uster\n' >"$T/alice"
printf 'bob-c1uster\n' >"$T/bob"
printf 'shared-c1uster\n' >"$T/default"
chmod 600 "$T"/cluster.tok "$T"/alice "$T"/bob "$T"/default

declare -A PID SRV
for n in 1 2 3; do
    start_mscd "node$n" --database "$PG_DB" --data-dir "$T/shared" --workers 1 \
        --lease 3 --worker-name "w$n" --token-file "$T/cluster.tok"
    PID[$n]=$MSCD_PID
    SRV[$n]=$SERVER
done
as() { # as WHO NODE msc-client arguments...
    local who=$1 n=$2
    shift 2
    "$B/msc-client" --server "${SRV[$n]}" --token-file "$T/$who" "$@"
}
on() { local n=$1; shift; as default "$n" "$@"; }

# 1. Submit through the first, wait and fetch through the third.
job=$(on 1 submit --name big "$T"/c12/*.ply 2>/dev/null) || fail "submit through node 1"
on 3 wait "$job" 2>/dev/null || fail "wait through node 3: $(on 3 status "$job")"
on 3 fetch "$job" -o "$T/big.json" || fail "fetch through node 3"
same_maps "$T/big.json" "$T/r12.json" || fail "cluster result differs from single node"
pass "12-shape job through node 1, fetched through node 3, equals the single node's"

# 2. Its profile tasks ran on at least two workers; it had 5 graph tasks
# (stage 2, a block of pairs each: sync maps all 66 pairs of 12 shapes, in
# blocks of 16), and the blocks' files went with the job. (Whether 5 short
# blocks spread depends on timing; the 18 of step 5 are checked.)
spread=$(psql_q "SELECT COUNT(DISTINCT ran_by) FROM tasks WHERE job='$job' AND kind=1")
[ "$spread" -ge 2 ] || fail "profile tasks ran on $spread worker(s): \
$(psql_q "SELECT idx, ran_by FROM tasks WHERE job='$job'")"
blocks=$(psql_q "SELECT COUNT(*) FROM tasks WHERE job='$job' AND kind=3 AND state=1")
[ "$blocks" -eq 5 ] || fail "$blocks graph tasks done, not 5: \
$(psql_q "SELECT idx, kind, state, ran_by FROM tasks WHERE job='$job'")"
ls "$T/shared/graphs" | grep -q "^$job" && fail "graph files of $job left: $(ls "$T/shared/graphs")"
pass "profile tasks spread over $spread workers; $blocks graph tasks, their files removed"

# 3. Cluster-wide list, status, stats.
on 2 list | grep -q "$job" || fail "node 2's list lacks $job"
on 2 status "$job" | grep -q "done" || fail "node 2's status of $job: $(on 2 status "$job")"
on 3 stats >"$T/stats.txt" || fail "stats"
[ "$(awk '$1 == "jobs_done" {print $2}' "$T/stats.txt")" -ge 1 ] || fail "stats: no job done"
for w in w1 w2 w3; do
    ran=$(psql_q "SELECT COUNT(*) FROM tasks WHERE ran_by='$w'")
    [ "$ran" -eq 0 ] || grep -q "^worker *$w " "$T/stats.txt" ||
        fail "stats does not show worker $w: $(cat "$T/stats.txt")"
done
pass "list, status and stats are cluster-wide; stats names each worker"

# kill_holder JOB KIND WHAT: waits until a task of KIND of JOB is leased,
# kill -9's the daemon holding it; sets holder (its name) and k (its node).
kill_holder() {
    local job=$1 kind=$2 what=$3 i st
    holder=""
    for i in $(seq 600); do
        holder=$(psql_q "SELECT leased_by FROM tasks WHERE job='$job' AND kind=$kind AND state=0 AND leased_by IS NOT NULL LIMIT 1")
        [ -n "$holder" ] && break
        st=$(psql_q "SELECT state FROM jobs WHERE id='$job'")
        [ "$st" -ge 2 ] && fail "job $job ended (state $st) before its $what was seen leased"
        sleep 0.05
    done
    [ -n "$holder" ] || fail "no $what of $job was ever claimed"
    k=${holder#w}
    kill -9 "${PID[$k]}"
    wait "${PID[$k]}" 2>/dev/null
}

# 4. kill -9 of a worker holding a graph task, mid-stage-2: the block is
# claimed again once its lease runs out; the daemon is then started again.
# 26 shapes: sync beyond 16 shapes, whose pairs depend on the profiles
# (the pairs file), in 18 blocks, so stage 2 lasts long enough to be seen.
mix=("$T"/c12/*.ply "$T"/c8/*.ply "$T"/c6/*.ply)
jobg=$(on 1 submit --samples 60 "${mix[@]}") || fail "submit through node 1"
kill_holder "$jobg" 3 "graph task"
survivor=$(( k % 3 + 1 ))
on $survivor wait "$jobg" 2>/dev/null || fail "after kill -9 of $holder: $(on $survivor status "$jobg")"
on $survivor fetch "$jobg" -o "$T/killedg.json" || fail "fetch after the kill"
start_mscd single --workers 2
client submit --wait --samples 60 "${mix[@]}" >"$T/rg.id" 2>/dev/null || fail "single node: the reference of steps 4 and 5"
client fetch "$(cat "$T/rg.id")" -o "$T/rg.json" || fail "single node: fetch"
stop_mscd
same_maps "$T/killedg.json" "$T/rg.json" || fail "result after kill -9 in stage 2 differs from single node"
again=$(psql_q "SELECT COUNT(*) FROM tasks WHERE job='$jobg' AND kind=3 AND claims > 1 AND ran_by <> '$holder'")
[ "$again" -ge 1 ] || fail "no graph task was claimed again: $(psql_q "SELECT idx, kind, claims, ran_by FROM tasks WHERE job='$jobg'")"
start_mscd "node$k" --database "$PG_DB" --data-dir "$T/shared" --workers 1 \
    --lease 3 --worker-name "w$k" --token-file "$T/cluster.tok"
PID[$k]=$MSCD_PID
SRV[$k]=$SERVER
pass "kill -9 of $holder mid-stage-2: $again block(s) claimed again, same result; w$k started again"

# 5. kill -9 of the worker holding the path task, mid-job (the same 26
# shapes: stage 3 of sync over 26 shapes lasts long enough to be seen).
job2=$(on 2 submit --samples 60 "${mix[@]}") || fail "submit through node 2"
kill_holder "$job2" 2 "path task"
survivor=$(( k % 3 + 1 ))
t0=$(date +%s%N)
on $survivor wait "$job2" 2>/dev/null || fail "after kill -9 of $holder: $(on $survivor status "$job2")"
on $survivor fetch "$job2" -o "$T/killed.json" || fail "fetch after the kill"
same_maps "$T/killed.json" "$T/rg.json" || fail "result after kill -9 differs from single node"
ran=$(psql_q "SELECT ran_by || ' after ' || claims || ' claims' FROM tasks WHERE job='$job2' AND kind=2")
case "$ran" in "$holder "*) fail "the killed worker is recorded as finishing: $ran" ;; esac
gspread=$(psql_q "SELECT COUNT(DISTINCT ran_by) FROM tasks WHERE job='$job2' AND kind=3")
[ "$gspread" -ge 2 ] || fail "graph tasks ran on $gspread worker(s): \
$(psql_q "SELECT idx, ran_by FROM tasks WHERE job='$job2' AND kind=3")"
pass "its 18 graph tasks ran on $gspread workers; kill -9 of $holder mid-path: taken over ($ran), done $(( ($(date +%s%N) - t0) / 1000000 )) ms later, same result"

# 6. Two clients at once, to the two live daemons.
live=()
for n in 1 2 3; do [ "$n" -ne "$k" ] && live+=("$n"); done
(
    j=$(on "${live[0]}" submit --wait "$T"/c8/*.ply 2>/dev/null) &&
        on "${live[1]}" fetch "$j" -o "$T/con8.json"
) &
pa=$!
(
    j=$(on "${live[1]}" submit --wait "$T"/c6/*.ply 2>/dev/null) &&
        on "${live[0]}" fetch "$j" -o "$T/con6.json"
) &
pb=$!
wait $pa || fail "concurrent client A"
wait $pb || fail "concurrent client B"
same_maps "$T/con8.json" "$T/r8.json" || fail "concurrent 8-shape job differs"
same_maps "$T/con6.json" "$T/r6.json" || fail "concurrent 6-shape job differs"
pass "two clients at once on nodes ${live[0]} and ${live[1]}: single-node results"

# 7. Two names, each submitting through another daemon: each reaches its
# own job through both, the other's through neither.
ja=$(as alice "${live[0]}" submit --wait --samples 20 "$T"/c6/*.ply 2>"$T/a.err") ||
    fail "alice's submit through node ${live[0]}: $(cat "$T/a.err")"
jb=$(as bob "${live[1]}" submit --wait --samples 20 "$T"/c6/*.ply 2>"$T/b.err") ||
    fail "bob's submit through node ${live[1]}: $(cat "$T/b.err")"
[ "$(psql_q "SELECT owner FROM jobs WHERE id IN ('$ja', '$jb') ORDER BY owner")" = \
  "$(printf 'alice\nbob')" ] || fail "owners in the database: $(psql_q "SELECT id, owner FROM jobs")"
ghost=jaaaaaaaaaaaaaaaaaaaaaaaaaa
nf() { # nf WHO NODE JOB CMD: the command fails as for a job that does not exist
    local who=$1 n=$2 job=$3 cmd=$4 rc want got
    as "$who" "$n" "$cmd" "$job" >/dev/null 2>"$T/nf.err"
    rc=$?
    as "$who" "$n" "$cmd" "$ghost" >/dev/null 2>"$T/ghost.err"
    want=$(sed "s/$ghost/JOB/g" "$T/ghost.err")
    got=$(sed "s/$job/JOB/g" "$T/nf.err")
    [ $rc -eq 1 ] || fail "$who $cmd $job on node $n: exit $rc, not 1: $(cat "$T/nf.err")"
    grep -qi "no job" "$T/nf.err" || fail "$who $cmd $job on node $n: $(cat "$T/nf.err")"
    [ "$got" = "$want" ] || fail "$who $cmd $job on node $n: '$got', not '$want'"
}
for n in "${live[@]}"; do
    as alice "$n" fetch "$ja" -o "$T/a$n.json" || fail "alice: fetch of her job on node $n"
    as bob "$n" status "$jb" >/dev/null || fail "bob: status of his job on node $n"
    for cmd in status wait fetch cancel delete; do
        nf bob "$n" "$ja" "$cmd"
        nf alice "$n" "$jb" "$cmd"
    done
    as alice "$n" list >"$T/la.txt" || fail "alice's list on node $n"
    as bob "$n" list >"$T/lb.txt" || fail "bob's list on node $n"
    grep -q "$ja" "$T/la.txt" && ! grep -q "$jb" "$T/la.txt" ||
        fail "alice's list on node $n: $(cat "$T/la.txt")"
    grep -q "$jb" "$T/lb.txt" && ! grep -q "$ja" "$T/lb.txt" ||
        fail "bob's list on node $n: $(cat "$T/lb.txt")"
    on "$n" list | grep -q "$ja\|$jb" && fail "default's list on node $n shows alice's or bob's job"
done
[ "$(psql_q "SELECT state FROM jobs WHERE id IN ('$ja', '$jb')")" = "$(printf '2\n2')" ] ||
    fail "a refused cancel or delete changed a job: $(psql_q "SELECT id, state FROM jobs WHERE id IN ('$ja', '$jb')")"
pass "alice (node ${live[0]}) and bob (node ${live[1]}): own jobs through both daemons, the other's NOT_FOUND through both"

# 7b. The fair order: bob's small job, submitted just after alice's big
# one, is claimed between her tasks instead of after all of them (by
# submission alone, every one of her profile tasks would be claimed first).
# Her profile tasks (1000 samples) each take many times what his whole job
# does, so on a busy machine too his job ends while hers are still queued;
# only the order of claims decides.
jbig=$(as alice "${live[0]}" submit --samples 1000 "$T"/c12/*.ply 2>"$T/fa.err") ||
    fail "alice's big submit: $(cat "$T/fa.err")"
jsmall=$(as bob "${live[1]}" submit --wait --samples 20 "$T"/c8/*.ply 2>"$T/fb.err") ||
    fail "bob's small submit: $(cat "$T/fb.err")"
left=$(psql_q "SELECT COUNT(*) FROM tasks WHERE job='$jbig' AND kind=1 AND state=0 AND leased_by IS NULL")
[ "$left" -gt 0 ] || fail "bob's job waited for alice's: when it was done, none of her 12 profile tasks was left unclaimed ($(psql_q "SELECT state, stage FROM jobs WHERE id='$jbig'"))"
as alice "${live[0]}" cancel "$jbig" >/dev/null || fail "cancel alice's big job"
pass "fair order: bob's small job done while $left of alice's 12 profile tasks were still unclaimed"

# 8. Cancel through one daemon stops the job's tasks on the others.
job3=$(on "${live[0]}" submit --samples 70 "$T"/c12/*.ply 2>/dev/null) || fail "submit job 3"
for i in $(seq 400); do
    [ "$(psql_q "SELECT state FROM jobs WHERE id='$job3'")" = 1 ] && break
    sleep 0.05
done
on "${live[1]}" cancel "$job3" >/dev/null || fail "cancel through node ${live[1]}"
on "${live[0]}" status "$job3" | grep -qi cancel || fail "not cancelled: $(on "${live[0]}" status "$job3")"
for i in $(seq 100); do
    held=$(psql_q "SELECT COUNT(*) FROM tasks WHERE job='$job3' AND state=0 AND leased_by IS NOT NULL AND lease_until > EXTRACT(EPOCH FROM now())")
    [ "$held" -eq 0 ] && break
    sleep 0.1
done
[ "$held" -eq 0 ] || fail "$held task(s) of the cancelled job still held"
pass "cancel through node ${live[1]}: every worker let go of the job's tasks"

# 8b. PostgreSQL restarted under running daemons: each re-opens its
# connection (and prepares its statements anew in the new session); a job
# submitted afterwards completes with the single node's result.
pg_run "$PG_BIN/pg_ctl" -D "$T/pg" -m fast -w stop >/dev/null 2>&1 || fail "stop PostgreSQL"
pg_run "$PG_BIN/pg_ctl" -D "$T/pg" -l "$T/pg.log" -w \
    -o "-k $T/pgsock -c listen_addresses='' -p 5433 -c fsync=off" start \
    >/dev/null 2>&1 || fail "PostgreSQL did not start again"
jr=""
for attempt in 1 2 3; do
    jr=$(on "${live[0]}" submit --wait "$T"/c6/*.ply 2>"$T/pr.err") && break
    jr=""
    sleep 1
done
[ -n "$jr" ] || fail "no job completed after PostgreSQL's restart: $(cat "$T/pr.err")"
on "${live[1]}" fetch "$jr" -o "$T/pr.json" || fail "fetch after PostgreSQL's restart"
same_maps "$T/pr.json" "$T/r6.json" || fail "the job after PostgreSQL's restart differs"
pass "PostgreSQL restarted: daemons reconnected, job $jr (attempt $attempt) equals the single node's"

# 8c. PostgreSQL away for 5 s mid-job (longer than a 3 s lease): tasks that
# finish meanwhile cannot be recorded; their leases are not renewed by a
# daemon that no longer runs them, so they run again, and the job finishes,
# with the maps of the same job run undisturbed.
jo=$(on "${live[0]}" submit --samples 90 "$T"/c8/*.ply 2>"$T/po.err") || fail "submit: $(cat "$T/po.err")"
for i in $(seq 400); do
    [ "$(psql_q "SELECT state FROM jobs WHERE id='$jo'")" = 1 ] && break
    sleep 0.05
done
pg_run "$PG_BIN/pg_ctl" -D "$T/pg" -m fast -w stop >/dev/null 2>&1 || fail "stop PostgreSQL"
sleep 5
pg_run "$PG_BIN/pg_ctl" -D "$T/pg" -l "$T/pg.log" -w \
    -o "-k $T/pgsock -c listen_addresses='' -p 5433 -c fsync=off" start \
    >/dev/null 2>&1 || fail "PostgreSQL did not start again"
cat "$T"/node*.log | grep -q "$jo.*cannot record that task [0-9]* is done" ||
    fail "no task of $jo finished while PostgreSQL was away: nothing was tested"
timeout 300 "$B/msc-client" --server "${SRV[${live[1]}]}" --token-file "$T/default" \
    wait "$jo" >/dev/null 2>"$T/pow.err" || fail "the job did not finish after the outage: $(cat "$T/pow.err")"
on "${live[1]}" fetch "$jo" -o "$T/po.json" || fail "fetch after the outage"
jp=$(on "${live[0]}" submit --wait --samples 90 "$T"/c8/*.ply 2>/dev/null) || fail "the same job again"
on "${live[0]}" fetch "$jp" -o "$T/pp.json" || fail "fetch the same job again"
same_maps "$T/po.json" "$T/pp.json" || fail "the job through the outage differs"
pass "PostgreSQL away 5 s mid-job: unrecorded tasks ran again, job $jo finished, identical"

# 9. The survivors stop cleanly; mscd --check on the shared store.
for n in "${live[@]}"; do
    MSCD_PID=${PID[$n]}
    stop_mscd
done
"$B/mscd" --check --database "$PG_DB" --data-dir "$T/shared" >"$T/check.txt" 2>&1 ||
    fail "mscd --check on the cluster's store: $(cat "$T/check.txt")"
grep -q "0 problem(s)" "$T/check.txt" || fail "check: $(cat "$T/check.txt")"
pass "mscd --check --database: $(tail -n 1 "$T/check.txt")"
