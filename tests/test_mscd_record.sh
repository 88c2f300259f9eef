#!/usr/bin/env bash
# How a job ended is recorded even when the database cannot take it at the
# time (issue 19 item 5): with mscd.db locked by another process as the job
# ends, mscd says it cannot record the outcome and tries again; once the
# lock is gone the job is done, `wait` returns and the result fetches. It
# never stays "running" with nothing running it.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/c" 4 12000 4
start_mscd data
job=$(client submit --samples 20 "$T"/c/*.ply 2>"$T/submit.err") || fail "submit: $(cat "$T/submit.err")"
# the lock: taken once the job runs, given up once mscd has said it could
# not record the end (writes wait 5 s for a lock, then fail)
python3 - "$T/data/mscd.db" "$MSCD_LOG" "$job" >"$T/lock.out" 2>&1 <<'PY' &
import sqlite3, sys, time
db, log, job = sys.argv[1:]
con = sqlite3.connect(db, timeout=60, isolation_level=None)
for _ in range(6000):
    state = con.execute("SELECT state FROM jobs WHERE id=?", (job,)).fetchone()[0]
    if state != 0:
        break
    time.sleep(0.01)
con.execute("BEGIN EXCLUSIVE")
if con.execute("SELECT state FROM jobs WHERE id=?", (job,)).fetchone()[0] != 1:
    sys.exit("the job was over before the lock was taken: nothing to test")
print("locked", flush=True)
for _ in range(3000):
    text = open(log).read()
    if job in text and "cannot record" in text:
        break
    time.sleep(0.1)
else:
    sys.exit("mscd never said it could not record the job's end")
state = sqlite3.connect(db, timeout=60).execute("SELECT state FROM jobs WHERE id=?",
                                                (job,)).fetchone()[0]
print("state while locked", state, flush=True)
time.sleep(1)
con.execute("COMMIT")
print("unlocked", flush=True)
PY
locker=$!
wait $locker || fail "the locking process: $(cat "$T/lock.out")"
grep -q "cannot record the job's end: .*; trying again" "$MSCD_LOG" ||
    fail "mscd did not say it would try again: $(grep 'cannot record' "$MSCD_LOG")"
timeout 120 "$B/msc-client" --server "$SERVER" wait "$job" >/dev/null 2>"$T/wait.err" ||
    fail "the job's end was not recorded once the database was free: $(cat "$T/wait.err")"
client status "$job" | grep -q "^state      done" || fail "status: $(client status "$job")"
client fetch "$job" -o "$T/r.json" || fail "fetch"
pass "the end of job $job recorded after the database was locked through it ($(grep -c 'progress not recorded' "$MSCD_LOG") progress writes missed)"
stop_mscd
