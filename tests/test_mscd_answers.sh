#!/usr/bin/env bash
# Answers have a memory bound (--answer-memory): 30 connections that each
# ask for a large mesh's geometry ten times over and never read leave mscd
# well under what their answers would take unbounded (about 6 MB each),
# while a fresh client is still served; once they are gone the memory is
# given back. A mesh most of whose vertices are on no triangle is refused
# at upload, naming the file and the counts.
. "$(dirname "$0")/mscd_lib.sh"

PY=/usr/bin/python3
"$PY" -c 'import google.protobuf' 2>/dev/null ||
    fail "$PY lacks protobuf: apt-get install python3-protobuf"
vm_kb() { awk -v k="$2:" '$1 == k {print $2}' "/proc/$1/status"; }

synth "$T/meshes" 2 60000 5
start_mscd data --workers 2 --answer-memory ${ANSWER_MEMORY:-16777216}
job=$(client submit --wait "$T"/meshes/*.ply 2>"$T/submit.err") ||
    fail "submit failed: $(cat "$T/submit.err")"
client fetch "$job" -o "$T/r.json" || fail "fetch failed"
client ping >/dev/null || fail "ping failed"
# the job's end warms the shapes' spectra for vertex maps: let it finish
for _ in $(seq 600); do grep -q "warmed the spectra" "$MSCD_LOG" && break; sleep 0.1; done
grep -q "warmed the spectra" "$MSCD_LOG" || fail "the spectra were not warmed in 60 s"
base=$(vm_kb "$MSCD_PID" VmRSS)

# 1. 30 connections x 10 geometry requests, none read
CONNS=30
PYTHONPATH="$B/python" "$PY" "$(dirname "$0")/answers_load.py" "$SERVER" "$job" 0 $CONNS 10 \
    "$T/ready" 60 2>"$T/load.err" &
load=$!
for _ in $(seq 300); do [ -s "$T/ready" ] && break; sleep 0.1; done
[ -s "$T/ready" ] || fail "the load did not start: $(cat "$T/load.err")"
peak=0
for _ in $(seq 30); do
    rss=$(vm_kb "$MSCD_PID" VmRSS)
    [ "$rss" -gt "$peak" ] && peak=$rss
    sleep 0.1
done
client ping >/dev/null || fail "ping under the load failed"
client fetch "$job" -o "$T/r2.json" 2>"$T/fetch2.err" ||
    grep -q "busy" "$T/fetch2.err" || fail "fetch under the load: $(cat "$T/fetch2.err")"
grew=$(((peak - base) / 1024))
[ "$grew" -lt 80 ] ||
    fail "$CONNS unread geometry answers grew mscd by $grew MiB with --answer-memory 16 MiB"
rm -f "$T/ready"
wait "$load" || fail "the load failed: $(cat "$T/load.err")"
pass "$CONNS connections asking and not reading: mscd grew by $grew MiB (16 MiB for answers), ping and fetch still answered"

# 2. once they are gone, the memory is given back
for _ in $(seq 100); do
    rss=$(vm_kb "$MSCD_PID" VmRSS)
    [ $(((rss - base) / 1024)) -lt 24 ] && break
    sleep 0.2
done
[ $(((rss - base) / 1024)) -lt 24 ] ||
    fail "mscd still holds $(((rss - base) / 1024)) MiB more than before the load"
pass "after the load: $(((rss - base) / 1024)) MiB over the resident size before it"

# 3. a mesh of 5000 vertices and one triangle is refused at upload
{
    printf 'ply\nformat ascii 1.0\nelement vertex 5000\nproperty float x\nproperty float y\n'
    printf 'property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n'
    for i in $(seq 0 4999); do echo "$i 0 0"; done | awk '{print $1, $1 % 7, $1 % 11}'
    echo "3 0 1 2"
} >"$T/stray.ply"
if client submit "$T/stray.ply" "$T"/meshes/*.ply >/dev/null 2>"$T/stray.err"; then
    fail "a mesh of 5000 vertices and one triangle was accepted"
else
    rc=$?
fi
[ "$rc" -eq 4 ] && grep -q "stray.ply" "$T/stray.err" &&
    grep -q "4997 of the 5000 vertices are on no triangle" "$T/stray.err" ||
    fail "stray vertices: exit $rc: $(cat "$T/stray.err")"
pass "a mesh mostly of unused vertices refused at upload (exit 4): $(head -n 1 "$T/stray.err")"
