#!/usr/bin/env bash
# Hostile input: meshes that hang, crash or fool a parser, and frames that
# are garbage, oversized or cut short. Each fails only its own request with
# a clear error naming the file; the daemon keeps answering everyone else.
. "$(dirname "$0")/mscd_lib.sh"

H="$T/hostile"
mkdir -p "$H"
synth "$T/good" 2 1200 41
good=("$T"/good/*.ply)

hdr='ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n'
printf "$hdr"'0 0 0\n1 0 0\n0 1 0\n' >"$H/no_end_header.ply"
printf 'ply\nformat ascii 1.0\nproperty float x\nelement vertex 3\nend_header\n0\n1\n2\n' \
    >"$H/property_first.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 4294967297\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n' \
    >"$H/absurd_count.ply"
printf 'ply\nformat ascii 1.0\nelement vertex abc\nproperty float x\nend_header\n' \
    >"$H/non_numeric_count.ply"
{
    printf 'ply\nformat binary_little_endian 1.0\nelement vertex 1000\n'
    printf 'property float x\nproperty float y\nproperty float z\n'
    printf 'element face 2000\nproperty list uchar int vertex_indices\nend_header\n'
    head -c 500 /dev/zero
} >"$H/truncated_binary.ply"
printf "$hdr"'element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n' \
    >"$H/bad_face_index.ply"
printf 'OFF\n4 2 0\n0 0 0\nnan 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n' >"$H/nan_coords.off"
printf 'v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n' >"$H/inf_coords.obj"
printf 'OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n5 5 5\n6 5 5\n5 6 5\n3 0 1 2\n3 3 4 5\n' \
    >"$H/disconnected.off"
head -c 4096 /dev/urandom >"$H/random_bytes.ply"

start_mscd data --max-vertices 1000 --max-shapes 50

# 1. through msc-client: refused, exit 4, the file named, nothing queued
for f in "$H"/*; do
    name=$(basename "$f")
    rc=0
    client submit "$f" "${good[0]}" >"$T/out" 2>"$T/err" || rc=$?
    [ $rc -eq 4 ] || fail "$name: msc-client exit $rc, expected 4: $(cat "$T/err")"
    grep -q "$name" "$T/err" || fail "$name: error does not name the file: $(cat "$T/err")"
    [ ! -s "$T/out" ] || fail "$name: a job id was printed"
    ping_fast
    echo "ok: $name: $(head -n 1 "$T/err")"
done

# 2. over --max-vertices: LIMIT_EXCEEDED, naming the file
rc=0
client submit "${good[@]}" >/dev/null 2>"$T/err" || rc=$?
[ $rc -eq 4 ] || fail "mesh over --max-vertices: exit $rc: $(cat "$T/err")"
grep -q "$(basename "${good[0]}")" "$T/err" || fail "limit error does not name the file"
grep -qi "vert" "$T/err" || fail "limit error does not say vertices: $(cat "$T/err")"
pass "mesh over --max-vertices refused: $(head -n 1 "$T/err")"

# 3. the same files sent raw (no client-side checks at all), then garbage,
# oversized and truncated frames
python3 "$(dirname "$0")/mscd_wire.py" hostile "$SERVER" "$H"/* >"$T/wire1.out" ||
    fail "raw hostile uploads: $(grep FAIL "$T/wire1.out")"
python3 "$(dirname "$0")/mscd_wire.py" garbage "$SERVER" 50 >"$T/wire2.out" ||
    fail "raw garbage frames: $(grep FAIL "$T/wire2.out")"
pass "raw uploads and frames: $(grep -c '^ok' "$T/wire1.out" "$T/wire2.out" | tr '\n' ' ')checks"

# 4. and after all that the daemon still does real work
stop_mscd
start_mscd data
job=$(client submit --samples 20 --wait "${good[@]}" 2>"$T/err") ||
    fail "good job after hostile input: $(cat "$T/err")"
client fetch "$job" -o "$T/good.json" || fail "fetch"
"$B/msc-run" --samples 20 -o "$T/ref.json" "${good[@]}" || fail "msc-run"
same_maps "$T/good.json" "$T/ref.json" || fail "good job result differs"
! grep -qi "segfault\|abort" "$MSCD_LOG" || fail "crash in the log"
pass "a good job still runs correctly afterwards"
stop_mscd
