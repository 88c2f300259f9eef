#!/usr/bin/env bash
# mscd --vertex-basis K, the eigenfunctions per shape of the per-vertex
# maps' ZoomOut step, with a real daemon: out of range is refused naming
# the option; a daemon restarted with another K computes the shapes'
# spectra of that size and the maps anew (a kept map of another K is never
# served), --check notes the other K's files, and the collector removes
# them while the new ones stay.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/m" 3 1500 41
files=("$T"/m/*.ply)
D="$T/data"
V0=$(awk '/^element vertex/ { print $3; exit }' "${files[0]}")
maps() { find "$D/vertexmaps" -type f -name "$1" | wc -l; }
spectra() { find "$D/spectra" -type f -name "*-k$1-*" | wc -l; }
computed() { grep -c "vertex map 0->1 computed" "$MSCD_LOG"; }
# in_range FILE: V0 lines, each a vertex id of shape 1 (same count here)
in_range() {
    [ "$(wc -l <"$1")" -eq "$V0" ] && awk -v n="$V0" '$1 < 0 || $1 >= n { exit 1 }' "$1"
}

# 1. out of range: refused at start, the message names the option and range
for k in 9 301 x; do
    if "$B/mscd" --listen 127.0.0.1:0 --data-dir "$T/bad" --vertex-basis "$k" >"$T/bad.out" 2>&1; then
        fail "--vertex-basis $k was accepted"
    fi
    grep -q "vertex-basis = '$k': must be an integer in 10..300" "$T/bad.out" ||
        fail "--vertex-basis $k: $(cat "$T/bad.out")"
done
"$B/mscd" --help 2>&1 | grep -q -- "--vertex-basis K" || fail "--help does not list --vertex-basis"
pass "--vertex-basis out of range refused, naming the option and 10..300; --help lists it"

# 2. the default, 60
start_mscd data --gc-grace 1
job=$(client submit --wait "${files[@]}" 2>/dev/null) || fail "submit"
client fetch "$job" --format vertices --pair 0,1 -o "$T/v60.txt" || fail "fetch 0,1"
in_range "$T/v60.txt" || fail "map 0->1 (60) has lines out of range or not $V0"
[ "$(maps "$job-0-1.k60.v3.u32")" -eq 1 ] || fail "no kept map $job-0-1.k60.v3.u32: $(ls "$D/vertexmaps")"
grep -q "(1500 vertices, 60 eigenfunctions) computed" "$MSCD_LOG" || fail "no spectrum of 60 computed"
stop_mscd
pass "default basis: spectra of 60 eigenfunctions, the map kept as JOB-0-1.k60.v3.u32"

# 3. restarted with 30: the kept map of 60 is not served, the spectra and
# the map are computed in 30
start_mscd data --gc-grace 1 --vertex-basis 30
before=$(computed)
client fetch "$job" --format vertices --pair 0,1 -o "$T/v30.txt" || fail "fetch 0,1 with 30"
in_range "$T/v30.txt" || fail "map 0->1 (30) has lines out of range or not $V0"
[ "$(computed)" -eq $((before + 1)) ] || fail "the map of 60 was served under --vertex-basis 30"
grep -q "(1500 vertices, 30 eigenfunctions) computed" "$MSCD_LOG" || fail "no spectrum of 30 computed"
[ "$(maps "$job-0-1.k30.v3.u32")" -eq 1 ] || fail "no kept map of 30: $(ls "$D/vertexmaps")"
client fetch "$job" --format vertices --pair 0,1 -o "$T/v30b.txt" || fail "second fetch with 30"
[ "$(computed)" -eq $((before + 1)) ] || fail "the kept map of 30 was computed again"
cmp -s "$T/v30.txt" "$T/v30b.txt" || fail "the kept map of 30 differs from the first"
stop_mscd
pass "restarted with --vertex-basis 30: spectra and map of 30 computed (not the kept 60's), then kept"

# 4. --check with 30 notes the files of another basis (never read): the
# spectra of 60, and a map of 45 (the daemon's collector at its start may
# have taken the map of 60 already); no problem
cp "$(find "$D/vertexmaps" -name "$job-0-1.k30.v3.u32")" "$D/vertexmaps/$job-0-1.k45.v3.u32"
touch -d '1 hour ago' "$D/vertexmaps/$job-0-1.k45.v3.u32"
"$B/mscd" --check --data-dir "$D" --vertex-basis 30 >"$T/check.out" 2>&1 ||
    fail "--check with 30: $(cat "$T/check.out")"
grep -q "^note: vertexmaps/$job-0-1.k45.v3.u32: .*another --vertex-basis than 30" "$T/check.out" ||
    fail "--check did not note the map of 45: $(cat "$T/check.out")"
grep -q "^note: spectra/.*-k60-.*another --vertex-basis than 30" "$T/check.out" ||
    fail "--check did not note the spectra of 60: $(cat "$T/check.out")"
grep -q " 0 problem(s)" "$T/check.out" || fail "--check found problems: $(cat "$T/check.out")"
pass "--check --vertex-basis 30 notes a map and the spectra of another basis, no problem"

# 5. the collector (woken by a job) removes the files of 60 and 45, keeps
# 30's
start_mscd data --gc-grace 1 --vertex-basis 30
sleep 1.2
client submit --wait "${files[@]:0:2}" >/dev/null 2>&1 || fail "submit to wake the collector"
for _ in $(seq 100); do
    [ "$(maps "*.k[46][05].*")" -eq 0 ] && [ "$(spectra 60)" -eq 0 ] && break
    sleep 0.1
done
[ "$(maps "*.k[46][05].*")" -eq 0 ] && [ "$(spectra 60)" -eq 0 ] ||
    fail "the collector left $(maps "*.k[46][05].*") maps of 45 or 60 and $(spectra 60) spectra of 60"
[ "$(maps "$job-0-1.k30.v3.u32")" -eq 1 ] && [ "$(spectra 30)" -ge 2 ] ||
    fail "the collector took files of 30: $(ls "$D/vertexmaps") / $(spectra 30) spectra"
client fetch "$job" --format vertices --pair 0,1 -o "$T/v30c.txt" || fail "fetch after the collection"
cmp -s "$T/v30.txt" "$T/v30c.txt" || fail "the map of 30 changed after the collection"
stop_mscd
pass "the collector removes the other basis's maps and spectra, keeps the current ones"
