#!/usr/bin/env bash
# Durability: kill -9 in the middle of a job, restart, and the job finishes
# with the same result as in process; a finished result survives restarts;
# SIGTERM in the middle of a job exits 0 and the job resumes at the next
# start. A job killed after stage 1 must take all its profiles from the
# cache (each profile is stored as soon as it is computed).
. "$(dirname "$0")/mscd_lib.sh"

M=5
synth "$T/meshes" $M 2000 31
files=("$T"/meshes/*.ply)
# Large enough that a job runs for a while on one worker.
P=(--samples 200 --keep 48)

# state and stage of a job, e.g. "running graph"
job_state() {
    client status "$1" 2>/dev/null | awk '$1 == "state" {print $2, $3}'
}

# wait_for_stage JOB: polls until the job is running in stage 2 or 3 (prints
# "caught"), or has ended (prints its state).
wait_for_stage() {
    local s i
    for i in $(seq 3000); do
        s=$(job_state "$1")
        case "$s" in
            "running graph"* | "running path"*) echo caught; return ;;
            done* | failed* | cancelled*) echo "$s"; return ;;
        esac
        sleep 0.02
    done
    echo "timeout"
}

start_mscd data --workers 1

# A finished job, to check that results survive.
small=$(client submit --samples 20 --wait "${files[@]:0:2}" 2>/dev/null) || fail "small job"
client fetch "$small" -o "$T/small.json" || fail "fetch small"

# 1. kill -9 in stage 2 or 3, up to three tries with fresh parameters
caught=""
for try in 1 2 3; do
    params=("${P[@]}" --extremities $((4 + try)))
    job=$(client submit "${params[@]}" "${files[@]}" 2>/dev/null) || fail "submit"
    outcome=$(wait_for_stage "$job")
    [ "$outcome" = caught ] || { echo "note: try $try: job $outcome before the kill"; continue; }
    kill -9 "$MSCD_PID"
    wait "$MSCD_PID" 2>/dev/null
    caught=$job
    break
done
# Stages 2 and 3 of these jobs take seconds on one worker (polled every
# 20 ms): a job never caught mid-run in three tries is a failure, not a
# pass that tested nothing.
[ -n "$caught" ] || fail "never caught a job in stage 2 or 3 (three tries)"
start_mscd data --workers 1
grep -q "$caught interrupted in stage [23] .* by an unclean stop; queued again" \
    "$MSCD_LOG" || fail "the killed job was not queued again"
client wait "$job" 2>/dev/null || fail "job $job did not finish after the restart"
client fetch "$job" -o "$T/killed.json" || fail "fetch $job"
"$B/msc-run" "${params[@]}" -o "$T/ref.json" "${files[@]}" || fail "msc-run"
same_maps "$T/killed.json" "$T/ref.json" || fail "result after kill -9 differs"
[ "$(job_field "$T/killed.json" "r['cache']['profiles_hit']")" -eq $M ] ||
    fail "killed after stage 1, yet profiles were recomputed"
client fetch "$small" -o "$T/small2.json" || fail "the finished result is gone"
cmp -s "$T/small.json" "$T/small2.json" || fail "the finished result changed"
pass "kill -9 mid-job ($caught): resumed, same result, profiles cached"

# 2. SIGTERM mid-job: exit 0, queued again, finished at the next start
params=("${P[@]}" --extremities 4)
job=$(client submit "${params[@]}" "${files[@]}" 2>/dev/null) || fail "submit"
outcome=$(wait_for_stage "$job")
[ "$outcome" = caught ] || fail "job $outcome before the SIGTERM: not caught mid-run"
stop_mscd
grep -q "$job interrupted by shutdown; queued again" "$MSCD_LOG" ||
    fail "SIGTERM did not checkpoint $job"
start_mscd data --workers 1
client wait "$job" 2>/dev/null || fail "job $job did not finish after SIGTERM"
client fetch "$job" -o "$T/term.json" || fail "fetch $job"
"$B/msc-run" "${params[@]}" -o "$T/ref2.json" "${files[@]}" || fail "msc-run"
same_maps "$T/term.json" "$T/ref2.json" || fail "result after SIGTERM differs"
pass "SIGTERM mid-job ($outcome): exit 0, resumed, same result"
stop_mscd
