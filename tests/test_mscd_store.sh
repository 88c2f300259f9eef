#!/usr/bin/env bash
# Store integrity with a real mscd: a stored mesh truncated or overwritten
# on disk is reported missing, a re-upload of the right bytes repairs it and
# the next job succeeds with the same maps; `mscd --check` passes on a clean
# data directory, refuses one a daemon holds, names a damaged blob, profile,
# result, vertex map, spectrum and sample fields (exit 1); `--repair` drops them, after which
# --check passes, the damaged result is recomputed and the mesh uploaded
# again.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/meshes" 3 1500 21
files=("$T"/meshes/*.ply)
D="$T/data"
blob_of() { # the stored blob of a mesh file
    local h
    h=$(sha256sum "$1" | cut -c1-64)
    echo "$D/blobs/${h:0:2}/$h"
}
uploads() { grep -c 'uploaded' "$1" || true; }

start_mscd data --workers 2
job=$(client submit --wait "${files[@]}" 2>"$T/s1.err") || fail "submit: $(cat "$T/s1.err")"
client fetch "$job" -o "$T/ref.json" || fail "fetch $job"
# The warmer reads every blob of a done job (for its spectra and sample
# fields); damaging one before it is through would have it find the damage
# first (and drop the blob), not the upload check this test is about.
for _ in $(seq 600); do grep -q "$job.*warmed the spectra" "$MSCD_LOG" && break; sleep 0.1; done
grep -q "$job.*warmed the spectra" "$MSCD_LOG" || fail "the warmer did not finish job $job's spectra in 60 s"

# 1. a truncated blob: reported missing, re-uploaded, the next job succeeds
b1=$(blob_of "${files[1]}")
size=$(stat -c %s "$b1")
truncate -s 100 "$b1"
job2=$(client submit --wait "${files[@]}" 2>"$T/s2.err") || fail "submit after truncation: $(cat "$T/s2.err")"
[ "$(uploads "$T/s2.err")" -eq 1 ] && grep -q "uploaded .*shape_001.ply" "$T/s2.err" ||
    fail "expected exactly shape_001.ply to be uploaded again: $(cat "$T/s2.err")"
[ "$(stat -c %s "$b1")" -eq "$size" ] || fail "the re-upload did not repair the blob"
cmp -s "$b1" "${files[1]}" || fail "the repaired blob differs from the file"
grep -q "shape_001.ply): the stored copy is damaged: 100 bytes on disk" "$MSCD_LOG" ||
    fail "the daemon did not say the copy was damaged"
client fetch "$job2" -o "$T/j2.json" || fail "fetch $job2"
same_maps "$T/j2.json" "$T/ref.json" || fail "the job after the repair differs"
pass "truncated mesh reported missing, re-uploaded, job $job2 has the same maps"

# 2. same size, other bytes (its mtime changes): rehashed, found, repaired
b2=$(blob_of "${files[2]}")
printf 'X' | dd of="$b2" bs=1 seek=300 conv=notrunc 2>/dev/null
job3=$(client submit --wait "${files[@]}" 2>"$T/s3.err") || fail "submit after overwrite: $(cat "$T/s3.err")"
[ "$(uploads "$T/s3.err")" -eq 1 ] && grep -q "uploaded .*shape_002.ply" "$T/s3.err" ||
    fail "expected exactly shape_002.ply to be uploaded again: $(cat "$T/s3.err")"
cmp -s "$b2" "${files[2]}" || fail "the overwritten blob was not repaired"
client fetch "$job3" -o "$T/j3.json" || fail "fetch $job3"
same_maps "$T/j3.json" "$T/ref.json" || fail "the job after the second repair differs"
# and an untouched store uploads nothing (the mtime is remembered: no rehash needed)
client submit --wait "${files[@]}" >/dev/null 2>"$T/s4.err" || fail "submit 4"
[ "$(uploads "$T/s4.err")" -eq 0 ] || fail "a whole store re-uploaded: $(cat "$T/s4.err")"
pass "overwritten mesh (same size) rehashed, re-uploaded, same maps"

# 3. mscd --check: refused while the daemon runs, passes on a clean directory
client fetch "$job" --format vertices --pair 0,1 -o "$T/vm.txt" || fail "vertex map"
if "$B/mscd" --check --data-dir "$D" >"$T/c0.out" 2>&1; then fail "--check ran on a live daemon's directory"; else rc=$?; fi
[ "$rc" -eq 2 ] && grep -q "in use" "$T/c0.out" || fail "--check on a live dir: rc $rc, $(cat "$T/c0.out")"
stop_mscd
"$B/mscd" --check --data-dir "$D" >"$T/c1.out" 2>&1 || fail "--check of a clean directory: $(cat "$T/c1.out")"
grep -q "0 problem(s)" "$T/c1.out" || fail "clean check: $(cat "$T/c1.out")"
if "$B/mscd" --check --data-dir "$T/nowhere" >/dev/null 2>&1; then fail "--check of a missing dir passed"; fi
pass "--check refuses a live directory (exit 2), passes a clean one: $(tail -n 1 "$T/c1.out")"

# 4. damage of every kind, with mtimes kept (bit rot): --check names each
b0=$(blob_of "${files[0]}")
rot() { # rot FILE OFFSET: one byte changed (its complement), mtime kept
    local b
    touch -r "$1" "$T/stamp"
    b=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
    printf "\\$(printf '%03o' $((255 - b)))" | dd of="$1" bs=1 seek="$2" conv=notrunc 2>/dev/null
    touch -r "$T/stamp" "$1"
}
rot "$b0" 500
prof=$(ls "$D"/profiles/*/* | head -n 1)
rot "$prof" 2000
rot "$D/results/$job.pb" 40
vmap=$(ls "$D"/vertexmaps/"$job"-0-1.kauto$VMAP_SUFFIX) || fail "no kept vertex map"
rot "$vmap" 100
spec=$(ls "$D"/spectra/*/*.lbs | head -n 1) || fail "no kept spectrum"
rot "$spec" 3000
fld=$(ls "$D"/fields/*/*.f32 | head -n 1) || fail "no kept sample fields"
rot "$fld" 3000
if "$B/mscd" --check --data-dir "$D" >"$T/c2.out" 2>&1; then fail "--check passed a damaged store"; else rc=$?; fi
[ "$rc" -eq 1 ] || fail "--check of a damaged store: exit $rc"
for f in "${b0#"$D"/}" "${prof#"$D"/}" "results/$job.pb" "vertexmaps/$job-0-1.kauto$VMAP_SUFFIX" "${spec#"$D"/}" "${fld#"$D"/}"; do
    grep -q "^problem: $f: " "$T/c2.out" || fail "--check did not name $f: $(cat "$T/c2.out")"
done
grep -q "^problem: .*shape_000.ply: its bytes hash to" "$T/c2.out" || fail "blob problem: $(cat "$T/c2.out")"
grep -q "^problem: results/$job.pb: .*SHA-256 differs" "$T/c2.out" || fail "result problem: $(cat "$T/c2.out")"
grep -q "^problem: ${spec#"$D"/}: spectrum digest mismatch" "$T/c2.out" || fail "spectrum problem: $(cat "$T/c2.out")"
grep -q "^problem: ${fld#"$D"/}: fields digest mismatch" "$T/c2.out" || fail "fields problem: $(cat "$T/c2.out")"
pass "--check names the damaged blob, profile, result, vertex map, spectrum and sample fields (exit 1)"

# 5. --repair drops them; --check then passes; the daemon recomputes the job
# whose result was damaged and the next submit uploads the mesh again
"$B/mscd" --check --repair --data-dir "$D" >"$T/c3.out" 2>&1
[ $? -eq 1 ] || fail "--repair should still report what it found: $(cat "$T/c3.out")"
grep -q "repaired: job $job queued again" "$T/c3.out" || fail "repair: $(cat "$T/c3.out")"
[ ! -e "$b0" ] && [ ! -e "$prof" ] && [ ! -e "$vmap" ] && [ ! -e "$spec" ] && [ ! -e "$fld" ] ||
    fail "--repair left a damaged file"
"$B/mscd" --check --data-dir "$D" >"$T/c4.out" 2>&1 || fail "--check after --repair: $(cat "$T/c4.out")"
start_mscd data --workers 2
# job needed shape_000's mesh, which --repair dropped: it fails, saying so
client wait "$job" >/dev/null 2>&1
client status "$job" >"$T/st.out" 2>&1
grep -q "dropped by mscd --check --repair" "$T/st.out" || fail "job $job after repair: $(cat "$T/st.out")"
job5=$(client submit --wait "${files[@]}" 2>"$T/s5.err") || fail "submit after repair: $(cat "$T/s5.err")"
[ "$(uploads "$T/s5.err")" -eq 1 ] && grep -q "uploaded .*shape_000.ply" "$T/s5.err" ||
    fail "expected shape_000.ply to be uploaded again: $(cat "$T/s5.err")"
client fetch "$job5" -o "$T/j5.json" || fail "fetch $job5"
same_maps "$T/j5.json" "$T/ref.json" || fail "the job after --repair differs"
pass "--repair: damaged files dropped, --check passes, the mesh uploaded again, same maps"

# 6. a damaged result alone: --repair queues its job again and the daemon
# recomputes the same maps
client fetch "$job5" -o "$T/j5a.json" || fail "fetch $job5"
stop_mscd
rot "$D/results/$job5.pb" 60
"$B/mscd" --check --repair --data-dir "$D" >"$T/c5.out" 2>&1
grep -q "repaired: job $job5 queued again" "$T/c5.out" || fail "repair of a result: $(cat "$T/c5.out")"
start_mscd data --workers 2
client wait "$job5" >/dev/null 2>&1 || fail "$job5 was not recomputed: $(client status "$job5")"
client fetch "$job5" -o "$T/j5b.json" || fail "fetch $job5 after its recomputation"
same_maps "$T/j5b.json" "$T/j5a.json" || fail "the recomputed result differs"
pass "a damaged result is recomputed after --repair, with the same maps"

# 7. a kept vertex map with one bit flipped (an entry still in range): not
# served, recomputed, the same map as before
client fetch "$job5" --format vertices --pair 0,1 -o "$T/vm5a.txt" || fail "vertex map of $job5"
stop_mscd
vm5=$(ls "$D"/vertexmaps/"$job5"-0-1.*.u32) || fail "no kept vertex map of $job5"
touch -r "$vm5" "$T/stamp"
b=$(od -An -tu1 -j 48 -N1 "$vm5" | tr -d ' ')
printf "\\$(printf '%03o' $((b ^ 1)))" | dd of="$vm5" bs=1 seek=48 conv=notrunc 2>/dev/null
touch -r "$T/stamp" "$vm5"
if "$B/mscd" --check --data-dir "$D" >"$T/c6.out" 2>&1; then fail "--check passed a flipped vertex map"; fi
grep -q "^problem: vertexmaps/$job5-0-1" "$T/c6.out" || fail "--check on a flipped map: $(cat "$T/c6.out")"
start_mscd data --workers 2
n0=$(grep -c "$job5 vertex map 0->1 computed" "$MSCD_LOG")
client fetch "$job5" --format vertices --pair 0,1 -o "$T/vm5b.txt" || fail "vertex map of $job5 again"
[ "$(grep -c "$job5 vertex map 0->1 computed" "$MSCD_LOG")" -eq $((n0 + 1)) ] ||
    fail "the flipped kept map was served, not recomputed"
cmp -s "$T/vm5a.txt" "$T/vm5b.txt" || fail "the recomputed vertex map differs"
pass "a kept vertex map with one bit flipped: --check names it, the daemon recomputes it"
stop_mscd
