#!/usr/bin/env bash
# The spectra warmer yields to jobs, with a real daemon: a job queued behind
# another runs before the first one's shapes are warmed (the warmer waits
# while the scheduler has work, so it takes no core from the next job), and
# once the daemon is idle both jobs' shapes are warmed; a fetch while a job
# runs computes what it needs itself.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/a" 2 1500 51
synth "$T/b" 2 1500 52
SLOW=400
# line LOG PATTERN: the number of the first line that shows it (0: none)
line() { grep -n "$1" "$MSCD_LOG" | head -n 1 | cut -d: -f1 | awk '{ print $1 + 0 } END { if (!NR) print 0 }'; }
wait_line() {
    local i
    for i in $(seq 600); do
        [ "$(line "$1")" -gt 0 ] && return 0
        sleep 0.1
    done
    fail "the log never showed '$1' in 60 s: $(tail -n 5 "$MSCD_LOG")"
}

# 1. A, then B queued behind it before A ends (small meshes, quick to
# upload and to warm; many samples, slow to match): B runs, then A is
# warmed
start_mscd data --workers 2
jobA=$(client submit --samples "$SLOW" "$T"/a/*.ply 2>/dev/null) || fail "submit A"
jobB=$(client submit --samples "$SLOW" "$T"/b/*.ply 2>/dev/null) || fail "submit B"
client wait "$jobB" >/dev/null 2>&1 || fail "wait B"
wait_line "$jobA warmed the spectra"
wait_line "$jobB warmed the spectra"
a_done=$(line "$jobA done:"); b_run=$(line "$jobB running:"); b_done=$(line "$jobB done:")
a_warm=$(line "$jobA warmed the spectra"); b_warm=$(line "$jobB warmed the spectra")
[ "$a_done" -gt 0 ] && [ "$b_run" -gt "$a_done" ] || fail "A did not end before B ran: $(cat "$MSCD_LOG")"
[ "$a_warm" -gt "$b_done" ] || fail "A was warmed while B ran (line $a_warm, B done at $b_done): $(cat "$MSCD_LOG")"
[ "$b_warm" -gt "$b_done" ] || fail "B warmed before it was done: $(cat "$MSCD_LOG")"
pass "a job queued behind another runs before the first job's shapes are warmed; both are warmed once idle"

# 2. a job D done, a slow job C behind it: a map of D's fetched while C
# runs (its shapes' spectra may wait for the warmer's turn: the fetch
# computes them) is whole and in range
synth "$T/c" 2 1500 53
synth "$T/d" 2 1500 54
jobD=$(client submit --wait "$T"/d/*.ply 2>/dev/null) || fail "submit D"
jobC=$(client submit --samples "$SLOW" "$T"/c/*.ply 2>/dev/null) || fail "submit C"
client fetch "$jobD" --format vertices --pair 0,1 -o "$T/d01.txt" || fail "fetch D 0->1 while C runs"
V=$(awk '/^element vertex/ { print $3; exit }' "$T"/d/shape_000.ply)
[ "$(wc -l <"$T/d01.txt")" -eq "$V" ] && awk -v n="$V" '$1 < 0 || $1 >= n { exit 1 }' "$T/d01.txt" ||
    fail "map 0->1 of D has lines out of range or not $V"
client wait "$jobC" >/dev/null 2>&1 || fail "wait C"
wait_line "$jobC warmed the spectra"
stop_mscd
pass "a map fetched while another job runs is whole; the later job is warmed once idle"
