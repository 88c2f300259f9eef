#!/usr/bin/env bash
# Connections an attacker cannot starve (issue 8, item 1). With 1000 idle
# connections, 64 trickling a frame one byte every 2 s and 8 stalled near
# the end of 250 MiB uploads, all at once on the default connection limit
# and frame memory: ping answers within 1 s, a small job runs and gives the
# same maps as msc-run, mscd's resident memory stays under 1 GiB, and every
# trickling and stalled peer is closed at its frame deadline (short ones
# here, to keep the test fast) while the idle ones stay. And: a connection
# that never says hello is closed at the hello deadline; a frame over 64 KiB
# before hello is refused; a peer that does not read its answers is closed.
. "$(dirname "$0")/mscd_lib.sh"
TESTS="$(cd "$(dirname "$0")" && pwd)"
export TESTS
LOAD="$TESTS/mscd_load.py"

RSS_LIMIT_KB=$((1024 * 1024))
FRAME_LEN=$((250 << 20))
FRAME_TIMEOUT=15           # s: trickling peers closed 15 s after their first byte
FRAME_MIN_RATE=$((24 << 20)) # B/s: a stalled 250 MiB upload 15 + 10.4 s after its first

vm_kb() { awk -v k="$2:" '$1 == k {print $2}' "/proc/$1/status"; }

# 0. the options: in --help, refused out of range, taken from a config file
"$B/mscd" --help >"$T/help" || fail "--help failed"
for opt in --hello-timeout --frame-timeout --frame-min-rate --frame-memory; do
    grep -q -- "$opt" "$T/help" || fail "--help does not mention $opt"
done
for bad in "--hello-timeout 0" "--frame-timeout x" "--frame-min-rate 0" \
    "--frame-memory 1000"; do
    # shellcheck disable=SC2086
    "$B/mscd" --data-dir "$T/x" $bad 2>/dev/null
    [ $? -eq 2 ] || fail "$bad not refused with status 2"
done
printf 'hello-timeout = 2\nframe-timeout = 2\nidle-timeout = 60\nframe-memory = 67108864\n' \
    >"$T/deadlines.conf"

# 1. the hello deadline, the size limit before hello, answers not read
start_mscd hello --config "$T/deadlines.conf"
grep -q "60 s idle, 2 s to hello, frames within 2 s + n / 262144 B/s, 67108864 bytes" \
    "$MSCD_LOG" || fail "config file not applied: $(head -n 1 "$MSCD_LOG")"
python3 "$LOAD" deadlines "$SERVER" 2 2 >"$T/hello.out" ||
    fail "hello deadline: $(grep FAIL "$T/hello.out")"
grep -q "no hello within 2 s" "$MSCD_LOG" || fail "hello deadline not logged"
grep -q "frames before hello are limited to 65536 bytes" "$MSCD_LOG" ||
    fail "pre-hello size limit not logged"
grep -q "answer was not read within 2 s" "$MSCD_LOG" ||
    fail "a peer not reading its answers was not closed"
# a mesh over 1 MiB goes through the spool file and is stored intact
"$B/msc-synth" --creature humanoid --shapes 2 --vertices 30000 --seed 3 \
    -o "$T/big" >/dev/null || fail "msc-synth failed"
big=$(ls "$T"/big/*.ply | head -n 1)
[ "$(stat -c %s "$big")" -gt $((1 << 20)) ] || fail "$big is not over 1 MiB"
python3 - "$SERVER" "$big" <<'PY' >/dev/null || fail "upload of a mesh over 1 MiB"
import hashlib, os, sys
sys.path.insert(0, os.path.join(os.environ.get("TESTS", "tests")))
import mscd_wire as w
data = open(sys.argv[2], "rb").read()
c = w.greeted(sys.argv[1])
c.send(w.put_mesh(os.path.basename(sys.argv[2]), data))
hdr = c._read(4)
fields = w.decode(c._read(int.from_bytes(hdr, "big")))
body = w.decode(fields[5][0]) if 5 in fields else {}
sys.exit(0 if body.get(1) == [hashlib.sha256(data).digest()] else
         "put_mesh answered %r" % fields)
PY
[ -z "$(ls -A "$T/hello/tmp")" ] || fail "spool files left in DATA/tmp"
stop_mscd
pass "hello deadline, 64 KiB before hello, answers not read ($(grep -c '^ok' "$T/hello.out") checks); a $(stat -c %s "$big")-byte mesh stored through the spool"

# 2. the siege
synth "$T/good" 2 1200 41
good=("$T"/good/*.ply)
"$B/msc-run" --samples 20 -o "$T/ref.json" "${good[@]}" || fail "msc-run"
start_mscd siege --hello-timeout 3 --idle-timeout 120 \
    --frame-timeout "$FRAME_TIMEOUT" --frame-min-rate "$FRAME_MIN_RATE"
PID=$MSCD_PID
(
    while kill -0 "$PID" 2>/dev/null; do
        vm_kb "$PID" VmRSS 2>/dev/null
        sleep 0.2
    done
) >"$T/rss" &
RSS_LOOP=$!
python3 "$LOAD" siege "$SERVER" "$T/load.ready" 1000 64 8 "$FRAME_LEN" \
    "$FRAME_TIMEOUT" "$FRAME_MIN_RATE" 45 >"$T/load.out" 2>&1 &
LOAD_PID=$!
for i in $(seq 600); do
    [ -e "$T/load.ready" ] && break
    kill -0 "$LOAD_PID" 2>/dev/null || fail "load generator: $(cat "$T/load.out")"
    sleep 0.1
done
[ -e "$T/load.ready" ] || fail "load generator not ready in 60 s: $(cat "$T/load.out")"
head -n 1 "$T/load.out"

conns=$(client stats | awk '$1 == "connections" {print $2}')
[ "${conns:-0}" -ge 1072 ] || fail "stats shows ${conns:-no} connections, expected >= 1072"
slow=0; times=""
for i in 1 2 3 4 5; do
    t0=$(date +%s.%N)
    timeout 10 "$B/msc-client" --server "$SERVER" ping >/dev/null ||
        fail "no ping answer under load"
    t=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {printf "%.3f", b - a}')
    times="$times $t"
    awk -v t="$t" 'BEGIN {exit !(t < 1)}' || slow=$((slow + 1))
done
# one slow answer may be the shared machine; more is the daemon
[ $slow -le 1 ] || fail "ping under load took over 1 s $slow times of 5:$times"
rss=$(vm_kb "$PID" VmRSS)
pass "under load ($conns connections): ping in$times s; VmRSS $((rss / 1024)) MiB"
job=$(client submit --samples 20 --wait "${good[@]}" 2>"$T/err") ||
    fail "small job under load: $(cat "$T/err")"
client fetch "$job" -o "$T/good.json" || fail "fetch under load"
same_maps "$T/good.json" "$T/ref.json" || fail "job under load: result differs from msc-run"
kill -0 "$LOAD_PID" 2>/dev/null || fail "the load ended before the job did: $(cat "$T/load.out")"
pass "a small job ran under load, same maps as msc-run"

wait "$LOAD_PID" || fail "siege: $(grep FAIL "$T/load.out")"
grep '^ok' "$T/load.out"
grep -q "was not whole within" "$MSCD_LOG" || fail "frame deadline not logged"
ping_fast
peak=$(sort -n "$T/rss" | tail -n 1)
hwm=$(vm_kb "$PID" VmHWM)
kill "$RSS_LOOP" 2>/dev/null
[ "${peak:-0}" -gt 0 ] || fail "no VmRSS sampled"
[ "$peak" -lt $RSS_LIMIT_KB ] || fail "VmRSS reached $((peak / 1024)) MiB"
[ "$hwm" -lt $RSS_LIMIT_KB ] || fail "VmHWM is $((hwm / 1024)) MiB"
[ -z "$(ls -A "$T/siege/tmp")" ] || fail "spool files left in DATA/tmp: $(ls "$T/siege/tmp")"
stop_mscd
pass "siege: peak VmRSS $((peak / 1024)) MiB (VmHWM $((hwm / 1024)) MiB), deadlines held"
