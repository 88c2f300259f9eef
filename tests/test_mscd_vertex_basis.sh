#!/usr/bin/env bash
# mscd --vertex-basis K|auto, the eigenfunctions per shape of the per-vertex
# maps' ZoomOut step, with a real daemon: out of range is refused naming
# the option; by default (auto) a shape's basis follows its size and a pair
# uses the smaller; a daemon restarted with a fixed K computes the shapes'
# spectra of that size and the maps anew (a kept map of another basis is
# never served), --check notes the other basis's files, and the collector
# removes them while the new ones stay.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/m" 3 1500 41
synth "$T/big" 1 15000 41
files=("$T"/m/*.ply)
big="$T/big/shape_000.ply"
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
    grep -q "vertex-basis = '$k': must be auto or an integer in 10..300" "$T/bad.out" ||
        fail "--vertex-basis $k: $(cat "$T/bad.out")"
done
"$B/mscd" --help 2>&1 | grep -q -- "--vertex-basis K|auto" || fail "--help does not list --vertex-basis"
pass "--vertex-basis out of range refused, naming the option, auto and 10..300; --help lists it"

# 2. the default, auto: 160 for 1500 vertices, 80 for 15000 (1200000 /
# vertices), and a pair of the two in the smaller basis, 80
start_mscd data --gc-grace 1
job=$(client submit --wait "${files[@]}" 2>/dev/null) || fail "submit"
client fetch "$job" --format vertices --pair 0,1 -o "$T/vauto.txt" || fail "fetch 0,1"
in_range "$T/vauto.txt" || fail "map 0->1 (auto) has lines out of range or not $V0"
[ "$(maps "$job-0-1.kauto$VMAP_SUFFIX")" -eq 1 ] || fail "no kept map $job-0-1.kauto$VMAP_SUFFIX: $(ls "$D/vertexmaps")"
grep -q "(1500 vertices, 160 eigenfunctions) computed" "$MSCD_LOG" || fail "no spectrum of 160 computed"
mixed=$(client submit --wait "${files[0]}" "$big" 2>/dev/null) || fail "submit 1500 + 15000"
client fetch "$mixed" --format vertices --pair 0,1 -o "$T/vmixed.txt" || fail "fetch 1500 -> 15000"
[ "$(wc -l <"$T/vmixed.txt")" -eq "$V0" ] && awk '$1 < 0 || $1 >= 15000 { exit 1 }' "$T/vmixed.txt" ||
    fail "map 1500 -> 15000 has lines out of range or not $V0"
grep -q "(15000 vertices, 80 eigenfunctions) computed" "$MSCD_LOG" || fail "no spectrum of 80 for 15000 vertices"
stop_mscd
# the spectra of 160, kept aside for step 4 (the next daemon's collector,
# at --gc-grace 1, may take them before it stops: how soon is timing)
mkdir -p "$T/k160"
(cd "$D" && find spectra -name '*-k160-*' -print0 | xargs -0 cp -p --parents -t "$T/k160")
[ -n "$(find "$T/k160" -name '*-k160-*')" ] || fail "no spectra of 160 kept"
pass "default basis (auto): 160 eigenfunctions for 1500 vertices, 80 for 15000, a pair of both mapped; kept as JOB-0-1.kauto$VMAP_SUFFIX"

# 3. restarted with 30: the kept map of auto is not served, the spectra and
# the map are computed in 30
start_mscd data --gc-grace 1 --vertex-basis 30
before=$(computed)
client fetch "$job" --format vertices --pair 0,1 -o "$T/v30.txt" || fail "fetch 0,1 with 30"
in_range "$T/v30.txt" || fail "map 0->1 (30) has lines out of range or not $V0"
[ "$(computed)" -eq $((before + 1)) ] || fail "the map of auto was served under --vertex-basis 30"
grep -q "(1500 vertices, 30 eigenfunctions) computed" "$MSCD_LOG" || fail "no spectrum of 30 computed"
[ "$(maps "$job-0-1.k30$VMAP_SUFFIX")" -eq 1 ] || fail "no kept map of 30: $(ls "$D/vertexmaps")"
client fetch "$job" --format vertices --pair 0,1 -o "$T/v30b.txt" || fail "second fetch with 30"
[ "$(computed)" -eq $((before + 1)) ] || fail "the kept map of 30 was computed again"
cmp -s "$T/v30.txt" "$T/v30b.txt" || fail "the kept map of 30 differs from the first"
stop_mscd
pass "restarted with --vertex-basis 30: spectra and map of 30 computed (not the kept auto's), then kept"

# 4. --check with 30 notes the files of another basis (never read): the
# spectra of 160 (put back as step 2 left them), and a map of 45 (the
# daemon's collector at its start may have taken the map of auto
# already); no problem
cp -p -r "$T/k160/spectra" "$D/"
cp "$(find "$D/vertexmaps" -name "$job-0-1.k30$VMAP_SUFFIX")" "$D/vertexmaps/$job-0-1.k45$VMAP_SUFFIX"
touch -d '1 hour ago' "$D/vertexmaps/$job-0-1.k45$VMAP_SUFFIX"
"$B/mscd" --check --data-dir "$D" --vertex-basis 30 >"$T/check.out" 2>&1 ||
    fail "--check with 30: $(cat "$T/check.out")"
grep -q "^note: vertexmaps/$job-0-1.k45$VMAP_SUFFIX: .*another --vertex-basis than 30" "$T/check.out" ||
    fail "--check did not note the map of 45: $(cat "$T/check.out")"
grep -q "^note: spectra/.*-k160-.*another --vertex-basis: it reads 30 eigenfunctions of this mesh's 1500 vertices" "$T/check.out" ||
    fail "--check did not note the spectra of 160: $(cat "$T/check.out")"
grep -q " 0 problem(s)" "$T/check.out" || fail "--check found problems: $(cat "$T/check.out")"
"$B/mscd" --check --data-dir "$D" --vertex-basis auto >"$T/check-auto.out" 2>&1 ||
    fail "--check with auto: $(cat "$T/check-auto.out")"
grep -q "^note: vertexmaps/$job-0-1.k30$VMAP_SUFFIX: .*another --vertex-basis than auto" "$T/check-auto.out" ||
    fail "--check --vertex-basis auto did not note the map of 30: $(cat "$T/check-auto.out")"
grep -q "^note: spectra/.*-k160-" "$T/check-auto.out" &&
    fail "--check --vertex-basis auto noted the spectra of 160 it reads: $(cat "$T/check-auto.out")"
pass "--check --vertex-basis 30 notes a map and the spectra of another basis, no problem; with auto, the map of 30 and not the spectra of 160"

# 5. the collector (woken by a job) removes the files of auto and 45, keeps
# 30's
start_mscd data --gc-grace 1 --vertex-basis 30
sleep 1.2
client submit --wait "${files[@]:0:2}" >/dev/null 2>&1 || fail "submit to wake the collector"
for _ in $(seq 100); do
    [ "$(maps "*.k[4a][5u]*")" -eq 0 ] && [ "$(spectra 160)" -eq 0 ] && [ "$(spectra 80)" -eq 0 ] && break
    sleep 0.1
done
[ "$(maps "*.k[4a][5u]*")" -eq 0 ] && [ "$(spectra 160)" -eq 0 ] && [ "$(spectra 80)" -eq 0 ] ||
    fail "the collector left $(maps "*.k[4a][5u]*") maps of 45 or auto, $(spectra 160) spectra of 160 and $(spectra 80) of 80"
[ "$(maps "$job-0-1.k30$VMAP_SUFFIX")" -eq 1 ] && [ "$(spectra 30)" -ge 2 ] ||
    fail "the collector took files of 30: $(ls "$D/vertexmaps") / $(spectra 30) spectra"
client fetch "$job" --format vertices --pair 0,1 -o "$T/v30c.txt" || fail "fetch after the collection"
cmp -s "$T/v30.txt" "$T/v30c.txt" || fail "the map of 30 changed after the collection"
stop_mscd
pass "the collector removes the other basis's maps and spectra, keeps the current ones"
