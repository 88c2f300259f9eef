#!/usr/bin/env bash
# Long polls of a job's status (StatusRequest.wait_ms), with a real daemon
# and the Python package's requests: the hello says how long the daemon
# holds a status; a status the client has already seen is held until the
# wait is over (and no longer than that bound), one that has changed is
# answered at once, and a running job's status comes back when it changes;
# msc-client wait and Python's wait (which long-poll) end with the job.
. "$(dirname "$0")/mscd_lib.sh"

PY=/usr/bin/python3
"$PY" -c 'import google.protobuf' 2>/dev/null ||
    fail "$PY lacks protobuf: apt-get install python3-protobuf"
synth "$T/a" 2 1500 61
synth "$T/b" 2 1500 62
start_mscd data --workers 2
done_job=$(client submit --wait "$T"/a/*.ply 2>/dev/null) || fail "submit A"

PYTHONPATH="$B/python" PYTHONDONTWRITEBYTECODE=1 timeout 120 "$PY" - "$SERVER" "$done_job" "$T"/b/*.ply <<'PY' || fail "long polls (above)"
import sys, time
import msc
from msc import msc_pb2 as pb

addr, done_job, meshes = sys.argv[1], sys.argv[2], sys.argv[3:]
c = msc.connect(addr)
assert c.max_status_wait_ms == 5000, c.max_status_wait_ms

def poll(job, seen, wait_ms):
    q = pb.StatusRequest(job_id=job, wait_ms=wait_ms, seen_state=seen.state,
                         seen_stage=seen.stage, seen_done=seen.done)
    t = time.monotonic()
    js = c._call("status", q).job
    return js, time.monotonic() - t

now = c._call("status", pb.StatusRequest(job_id=done_job)).job
assert now.state == pb.JOB_STATE_DONE, now
# as seen: held for the wait
js, dt = poll(done_job, now, 800)
assert js.state == pb.JOB_STATE_DONE and 0.78 <= dt < 10, (js.state, dt)
# a wait over the bound is cut to it
js, dt = poll(done_job, now, 60000)
assert 4.9 <= dt < 20, dt
# changed since it was seen: at once
old = pb.JobStatus(state=pb.JOB_STATE_RUNNING, stage=now.stage, done=now.done)
js, dt = poll(done_job, old, 5000)
assert js.state == pb.JOB_STATE_DONE and dt < 2.5, (js.state, dt)
# a running job: each answer differs from what was seen, until it is done
slow = c.submit(meshes, samples=400)
seen = c._call("status", pb.StatusRequest(job_id=slow)).job
answers = 0
while seen.state not in (pb.JOB_STATE_DONE, pb.JOB_STATE_FAILED):
    js, dt = poll(slow, seen, 5000)
    if dt < 4.9:
        assert (js.state, js.stage, js.done) != (seen.state, seen.stage, seen.done), (js, seen)
    seen = js
    answers += 1
    assert answers < 200
assert seen.state == pb.JOB_STATE_DONE and answers >= 2, (seen, answers)
# Python's wait long-polls to the end
st = c.wait(done_job)
assert st.state == "done"
print("long polls: %d answers while the job ran" % answers)
PY
pass "hello says 5000 ms; a seen status is held for the wait (cut to 5 s), a changed one answered at once; a running job's answers each differ"

# msc-client wait ends with the job (its long polls), with the job's state
slow2=$(client submit --samples 400 "$T"/a/*.ply "$T"/b/shape_000.ply 2>/dev/null) || fail "submit C"
client wait "$slow2" >"$T/wait.out" 2>&1 || fail "msc-client wait: $(cat "$T/wait.out")"
client status "$slow2" | grep -qi "done" || fail "msc-client wait returned before the job was done: $(client status "$slow2")"
pass "msc-client wait ends when the job is done"

# Its progress: not on a terminal, a plain line per stage change and per
# tenth, the stage in words; on one (script(1) gives it a terminal), one
# redrawn line with a bar, a percentage and, on a long stage, the time left.
for stage in "stage 1 of 3, shape profiles" "stage 2 of 3, candidate maps of each pair" \
             "stage 3 of 3, matching and synchronization"; do
    grep -q "^job $slow2: running: $stage.*steps, [0-9]*%" "$T/wait.out" ||
        fail "no line for '$stage': $(cat "$T/wait.out")"
done
lines=$(grep -c "^job $slow2:" "$T/wait.out")
[ "$lines" -le 40 ] || fail "$lines progress lines for 3 stages: $(cat "$T/wait.out")"
tail -n 1 "$T/wait.out" | grep -q "^job $slow2: done$" || fail "last line: $(tail -n 1 "$T/wait.out")"
slow3=$(client submit --samples 400 "$T"/b/*.ply "$T"/a/shape_001.ply 2>/dev/null) || fail "submit D"
script -qec "\"$B/msc-client\" --server $SERVER wait $slow3" "$T/typescript" >/dev/null ||
    fail "msc-client wait on a terminal: $(cat "$T/typescript")"
tr '\r' '\n' <"$T/typescript" | grep -q '^.\[K\[[#.]\{20\}\] [123]/3 [a-z]* [0-9]*/[0-9]* [0-9]*%' ||
    fail "no progress bar on a terminal: $(cat -v "$T/typescript")"
grep -q "left" "$T/typescript" || echo "note: no stage long enough for a time estimate" >&2
stop_mscd
pass "progress: $lines plain lines when not a terminal; on one, a bar with the stage and a percentage"
