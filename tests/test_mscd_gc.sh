#!/usr/bin/env bash
# Lifecycle with a real mscd: delete plus the garbage collector shrink the
# data directory (profiles, vertex maps and sample fields, then meshes no
# job uses and their spectra) while the
# other jobs stay intact and fetch byte-identical; fresh uploads are kept
# for --gc-grace; stats shows the bytes by kind; --keep-days drops jobs
# finished too long ago; --max-store-bytes drops the oldest finished jobs
# first and never a queued or running one (nor one finished within the
# grace period).
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/a" 3 1500 31
synth "$T/b" 3 1500 32
synth "$T/c" 3 1500 33
A=("$T"/a/*.ply)
Bm=("$T"/b/*.ply)
Cm=("$T"/c/*.ply)
D="$T/data"
count() { find "$D/$1" -type f | wc -l; }
stat_of() { client stats | awk -v k="$1" '$1 == k { print $2 }'; }
# wait_log PATTERN: the daemon's log shows it within 10 s
wait_log() {
    local i
    for i in $(seq 100); do
        grep -q "$1" "$MSCD_LOG" && return 0
        sleep 0.1
    done
    fail "the log never showed '$1'"
}
# final_jobs: ids of the finished jobs in submission order (daemon stopped)
final_jobs() {
    python3 - "$D/mscd.db" <<'EOF'
import sqlite3, sys
for (i,) in sqlite3.connect(sys.argv[1]).execute("SELECT id FROM jobs WHERE state >= 2 ORDER BY seq"):
    print(i)
EOF
}
# deleted_for_budget: the jobs the budget deleted, in the order it did
deleted_for_budget() {
    awk '/gc: deleted \(the store holds/ { print $2 }' "$MSCD_LOG"
}
# backdate JOB SECONDS: the job finished that long ago (daemon stopped)
backdate() {
    python3 - "$D/mscd.db" "$1" "$2" <<'EOF'
import sqlite3, sys, time
db = sqlite3.connect(sys.argv[1])
db.execute("UPDATE jobs SET finished=? WHERE id=?", (time.time() - float(sys.argv[3]), sys.argv[2]))
db.commit()
EOF
}

# --gc-grace 1, not 0: a pass that runs after some job (they wake it)
# while a submit is between its upload and its job must not take the fresh
# meshes; what the test deletes is older than a second.
start_mscd data --workers 2 --gc-grace 1
jobA=$(client submit --wait "${A[@]}" 2>/dev/null) || fail "submit A"
jobA30=$(client submit --samples 30 --wait "${A[@]}" 2>/dev/null) || fail "submit A, 30 samples"
jobB=$(client submit --wait "${Bm[@]}" 2>/dev/null) || fail "submit B"
client fetch "$jobA" --format vertices --pair 0,1 -o "$T/vm.txt" || fail "vertex map of $jobA"
for j in $jobA30 $jobB; do client fetch "$j" -o "$T/$j.before.json" || fail "fetch $j"; done
client fetch "$jobB" --format csv -o "$T/$jobB.before.csv" || fail "fetch csv $jobB"
# each job keeps the sample fields of the profiles it computed (one per
# mesh and sampling: A's and B's at N-hat 50, A's at 30), the warmer the
# spectra (one per mesh: A30 has A's)
for j in $jobA $jobB; do wait_log "$j warmed the spectra and sample fields"; done
[ "$(count blobs)" -eq 6 ] && [ "$(count profiles)" -eq 9 ] && [ "$(count vertexmaps)" -eq 1 ] &&
    [ "$(count spectra)" -eq 6 ] && [ "$(count fields)" -eq 9 ] ||
    fail "before: $(count blobs) blobs, $(count profiles) profiles, $(count vertexmaps) vertex maps, $(count spectra) spectra, $(count fields) fields"

# stats: bytes by kind, as on disk
client stats >"$T/stats1" || fail "stats"
for k in meshes:blobs profiles:profiles results:results vertex_maps:vertexmaps spectra:spectra fields:fields; do
    want=$(find "$D/${k#*:}" -type f -printf '%s\n' | awk '{ s += $1 } END { print s + 0 }')
    got=$(awk -v k="bytes_${k%%:*}" '$1 == k { print $2 }' "$T/stats1")
    [ "$got" = "$want" ] || fail "stats bytes_${k%%:*} = '$got', on disk $want: $(cat "$T/stats1")"
done
total1=$(awk '$1 == "bytes_total" { print $2 }' "$T/stats1")
pass "stats: bytes by kind match the files ($total1 bytes in all)"

# 1. delete A (N-hat 50): its result, vertex map, profiles and sample
# fields go; the meshes and their spectra stay, job A30 uses them
sleep 1.2
client delete "$jobA" >/dev/null || fail "delete $jobA"
wait_log "gc: removed 0 meshes, 3 profiles, .*, 0 spectra, 3 sample fields"
[ "$(count blobs)" -eq 6 ] && [ "$(count profiles)" -eq 6 ] && [ "$(count vertexmaps)" -eq 0 ] &&
    [ "$(count spectra)" -eq 6 ] && [ "$(count fields)" -eq 6 ] && [ ! -e "$D/results/$jobA.pb" ] ||
    fail "after deleting $jobA: $(count blobs) blobs, $(count profiles) profiles, $(count vertexmaps) maps, $(count fields) fields"
# 2. delete A30: now A's meshes are unused and go too, with their spectra
# and sample fields
sleep 1.2
client delete "$jobA30" >/dev/null || fail "delete $jobA30"
wait_log "gc: removed 3 meshes, 3 profiles, .*, 3 spectra, 3 sample fields"
[ "$(count blobs)" -eq 3 ] && [ "$(count profiles)" -eq 3 ] && [ "$(count spectra)" -eq 3 ] &&
    [ "$(count fields)" -eq 3 ] || fail "after deleting $jobA30: $(count blobs) blobs, $(count spectra) spectra, $(count fields) fields"
for f in "${A[@]}"; do
    h=$(sha256sum "$f" | cut -c1-64)
    [ ! -e "$D/blobs/${h:0:2}/$h" ] || fail "mesh $f survived"
done
total2=$(stat_of bytes_total)
[ "$total2" -lt "$total1" ] || fail "the store did not shrink: $total1 -> $total2"
client fetch "$jobB" -o "$T/$jobB.after.json" || fail "fetch $jobB after the collection"
client fetch "$jobB" --format csv -o "$T/$jobB.after.csv" || fail "fetch csv $jobB"
cmp -s "$T/$jobB.before.json" "$T/$jobB.after.json" && cmp -s "$T/$jobB.before.csv" "$T/$jobB.after.csv" ||
    fail "$jobB changed"
# its meshes were kept: a new job over them uploads nothing
client submit --wait "${Bm[@]}" >/dev/null 2>"$T/sB.err" || fail "resubmit B"
! grep -q uploaded "$T/sB.err" || fail "B's meshes were collected: $(cat "$T/sB.err")"
# and A's are asked for again
client submit --wait "${A[@]}" >/dev/null 2>"$T/sA.err" || fail "resubmit A"
[ "$(grep -c uploaded "$T/sA.err")" -eq 3 ] || fail "A after collection: $(cat "$T/sA.err")"
pass "delete + gc: $total1 -> $total2 bytes, spectra and sample fields with their meshes and jobs; $jobB fetches byte-identical, its meshes kept"
stop_mscd

# 3. the grace period: meshes of a deleted job, fresh, stay
start_mscd data --workers 2 --gc-grace 3600
jobC=$(client submit --wait "${Cm[@]}" 2>/dev/null) || fail "submit C"
client delete "$jobC" >/dev/null || fail "delete $jobC"
sleep 1.5
[ "$(count blobs)" -eq 9 ] || fail "fresh meshes were collected within the grace period"
client submit --wait "${Cm[@]}" >/dev/null 2>"$T/sC.err" || fail "resubmit C"
! grep -q uploaded "$T/sC.err" || fail "C's fresh meshes were collected: $(cat "$T/sC.err")"
pass "--gc-grace: the meshes of a deleted job stay while fresh"
stop_mscd

# 4. --keep-days: jobs finished 10 days ago go, recent ones stay
ids=$(final_jobs)
old=$(echo "$ids" | head -n 2)
for j in $old; do backdate "$j" $((10 * 86400)); done
start_mscd data --workers 2 --gc-grace 1 --keep-days 5
for j in $old; do wait_log "$j gc: deleted (finished over 5 days ago"; done
for j in $old; do
    if client status "$j" >/dev/null 2>&1; then fail "$j outlived --keep-days"; fi
done
kept=$(client list | awk 'NR > 1' | wc -l)
[ "$kept" -eq $(($(echo "$ids" | wc -l) - 2)) ] || fail "--keep-days deleted more than the old jobs"
pass "--keep-days 5: the 2 jobs finished 10 days ago deleted, $kept recent ones kept"

# 5. --max-store-bytes: the oldest finished jobs go first; a queued job
# (and what it needs) never; a job finished within the grace period stays
e1=$(client submit --wait "${A[@]}" 2>/dev/null) || fail "submit e1"
e2=$(client submit --samples 40 --wait "${A[@]}" 2>/dev/null) || fail "submit e2"
synth "$T/r" 4 4000 34
R=("$T"/r/*.ply)
run=$(client submit --samples 100 "${R[@]}" 2>/dev/null) || fail "submit the long job"
stop_mscd # it is checkpointed: queued again at the next start
all=$(final_jobs)
n=0
for j in $all; do n=$((n + 1)); backdate "$j" $((1000 - n)); done # seq order = finish order
backdate "$e2" 0 # finished just now: within the grace period
start_mscd data --workers 2 --gc-grace 30 --max-store-bytes 1
client wait "$run" >/dev/null 2>"$T/run.err" || fail "the queued job failed: $(cat "$T/run.err") $(client status "$run")"
wait_log "no finished job older than --gc-grace"
first=$(deleted_for_budget | head -n 1)
[ "$first" = "$(echo "$all" | head -n 1)" ] || fail "the first job deleted was $first, not the oldest"
order=$(deleted_for_budget | tr '\n' ' ')
[ "$order" = "$(echo "$all" | grep -v "^$e2\$" | tr '\n' ' ')" ] || fail "deleted in the order $order"
client status "$e2" >/dev/null || fail "$e2, finished within the grace period, was deleted"
client fetch "$run" -o "$T/run.json" || fail "fetch the long job"
pass "--max-store-bytes: deleted oldest first ($order), kept the queued job $run and the fresh $e2"
stop_mscd
