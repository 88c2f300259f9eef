#!/usr/bin/env bash
# msc-client against a real mscd when things go wrong (issue 8, item 6): a
# bad parameter is refused before anything is uploaded (exit 2); `wait`
# survives a kill -9 and restart of mscd on the same address and sees the
# job finish; Ctrl-C during `submit --wait` says how to cancel the job that
# keeps running (exit 130); a web server on the port is named as not mscd;
# both programs print their version.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/m" 5 2000 31
files=("$T"/m/*.ply)
# Long enough (several seconds on one worker) to be caught while running.
LONG=(--samples 200 --keep 48)

# 1. --version
v=$("$B/mscd" --version) || fail "mscd --version exit $?"
[[ "$v" =~ ^mscd\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || fail "mscd --version printed '$v'"
c=$("$B/msc-client" --version) || fail "msc-client --version exit $?"
[ "$c" = "msc-client ${v#mscd }" ] || fail "msc-client --version printed '$c', mscd '$v'"
pass "--version: $v, $c"

# 2. a bad parameter: exit 2 naming it, and the daemon saw no upload
start_mscd data --workers 1
for bad in "--extremities 11" "--samples 3" "--keep 0" "--variant paper --method sync"; do
    rc=0
    # shellcheck disable=SC2086
    client submit $bad "${files[@]}" >"$T/out" 2>"$T/err" || rc=$?
    [ $rc -eq 2 ] || fail "submit $bad: exit $rc, expected 2: $(cat "$T/err")"
    grep -q -- "${bad%% *}" "$T/err" || fail "submit $bad: not named: $(cat "$T/err")"
    [ ! -s "$T/out" ] || fail "submit $bad printed a job id"
done
! grep -q "stored mesh" "$MSCD_LOG" || fail "a mesh was uploaded despite a bad parameter"
[ "$(client stats | awk '$1 == "meshes" {print $2}')" = 0 ] || fail "the daemon has meshes"
pass "bad parameters refused before any upload: $(head -n 1 "$T/err")"

job_state() {
    client status "$1" 2>/dev/null | awk '$1 == "state" {print $2}'
}
# wait_running JOB: until the job runs (or at most 30 s)
wait_running() {
    local i
    for i in $(seq 1500); do
        [ "$(job_state "$1")" = running ] && return 0
        sleep 0.02
    done
    fail "job $1 never ran"
}

# 3. wait across kill -9 and a restart on the same address
job=$(client submit "${LONG[@]}" "${files[@]}" 2>/dev/null) || fail "submit"
wait_running "$job"
client wait "$job" >"$T/wait.out" 2>"$T/wait.err" &
waiter=$!
sleep 0.5
kill -9 "$MSCD_PID"
wait "$MSCD_PID" 2>/dev/null
sleep 1.5 # the client finds nobody there for a while
addr=$SERVER
start_mscd data --workers 1 --listen "$addr"
[ "$SERVER" = "$addr" ] || fail "restarted on $SERVER, not $addr"
rc=0
wait "$waiter" || rc=$?
[ $rc -eq 0 ] || fail "wait across the restart: exit $rc: $(cat "$T/wait.err")"
grep -q "reconnecting for up to [0-9]* s" "$T/wait.err" ||
    fail "wait did not say it was reconnecting: $(cat "$T/wait.err")"
grep -q "reconnected" "$T/wait.err" || fail "wait did not say it reconnected"
grep -q "job $job: done" "$T/wait.err" || fail "wait did not see the job done"
[ "$(job_state "$job")" = done ] || fail "job $job is not done"
pass "wait across kill -9: $(grep -c . "$T/wait.err") lines on stderr, e.g. $(grep -m1 reconnected "$T/wait.err")"

# 4. Ctrl-C during submit --wait: the job runs on. The client is started
# with SIGINT at its default (a script's background commands ignore it).
python3 -c 'import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
os.execv(sys.argv[1], sys.argv[1:])' "$B/msc-client" --server "$SERVER" submit --wait \
    --extremities 5 "${LONG[@]}" "${files[@]}" >"$T/sw.out" 2>"$T/sw.err" &
submitter=$!
for i in $(seq 1500); do
    [ -s "$T/sw.out" ] && grep -q "job .*: running" "$T/sw.err" && break
    sleep 0.02
done
job2=$(head -n 1 "$T/sw.out")
[ -n "$job2" ] || fail "submit --wait printed no job id: $(cat "$T/sw.err")"
kill -INT "$submitter"
rc=0
wait "$submitter" || rc=$?
[ $rc -eq 130 ] || fail "Ctrl-C during submit --wait: exit $rc, expected 130: $(cat "$T/sw.err")"
grep -qx "msc-client: job $job2 keeps running; cancel it with: msc-client cancel $job2" \
    "$T/sw.err" || fail "Ctrl-C message missing: $(cat "$T/sw.err")"
s=$(job_state "$job2")
[ "$s" = running ] || [ "$s" = queued ] || [ "$s" = done ] || fail "job $job2 is $s after Ctrl-C"
pass "Ctrl-C during submit --wait: exit 130, job $job2 $s"
client cancel "$job2" >/dev/null
stop_mscd

# 5. a web server on the port is not an mscd
/usr/bin/python3 -u -m http.server 0 --bind 127.0.0.1 --directory "$T" >"$T/http.out" 2>&1 &
http=$!
MSCD_PIDS="$MSCD_PIDS $http" # killed at exit like the daemons
for i in $(seq 250); do
    port=$(sed -n 's/.* port \([0-9]*\) .*/\1/p' "$T/http.out")
    [ -n "$port" ] && break
    sleep 0.02
done
[ -n "$port" ] || fail "python3 -m http.server did not start"
rc=0
"$B/msc-client" --server "127.0.0.1:$port" ping 2>"$T/err" || rc=$?
[ $rc -eq 3 ] || fail "ping of a web server: exit $rc"
grep -q "127.0.0.1:$port is not an mscd (it answered like HTTP)" "$T/err" ||
    fail "the web server was not named as such: $(cat "$T/err")"
pass "a web server on the port: $(cat "$T/err")"
kill "$http"
wait "$http" 2>/dev/null || true # its status is that of SIGTERM
