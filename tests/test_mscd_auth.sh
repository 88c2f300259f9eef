#!/usr/bin/env bash
# Security settings: a token-protected daemon refuses a missing or wrong
# token; a non-loopback address without a token is refused at start; bad
# options exit 2; --help exits 0; the connection limit holds.
. "$(dirname "$0")/mscd_lib.sh"

# refusals at start
if "$B/mscd" --listen 0.0.0.0:0 --data-dir "$T/x" 2>"$T/nl.err"; then
    fail "non-loopback listen without a token started"
else
    [ $? -eq 2 ] || fail "non-loopback listen: exit status not 2"
fi
grep -q "token-file" "$T/nl.err" || fail "no hint at --token-file: $(cat "$T/nl.err")"
[ ! -e "$T/x" ] || fail "refused start created the data dir"
"$B/mscd" --data-dir "$T/x" --workers 0 2>/dev/null
[ $? -eq 2 ] || fail "--workers 0 not refused with status 2"
"$B/mscd" --data-dir "$T/x" --frobnicate 1 2>/dev/null
[ $? -eq 2 ] || fail "unknown option not refused with status 2"
"$B/mscd" --listen 127.0.0.1:0 2>/dev/null
[ $? -eq 2 ] || fail "missing --data-dir not refused with status 2"
"$B/mscd" --help >"$T/help" || fail "--help failed"
for opt in --listen --data-dir --workers --token-file --ready-file --max-frame \
    --max-vertices --max-shapes --max-connections --idle-timeout --config; do
    grep -q -- "$opt" "$T/help" || fail "--help does not mention $opt"
done
# a token one byte over the longest is refused, naming the line, not cut off
{ printf '# tokens\n'; head -c 4097 /dev/zero | tr '\0' k; printf '\n'; } >"$T/long_token"
timeout 10 "$B/mscd" --listen 127.0.0.1:0 --data-dir "$T/x" --token-file "$T/long_token" \
    2>"$T/lt.err"
[ $? -eq 2 ] || fail "a 4097-byte token not refused with status 2"
grep -q "long_token:2: the token must be 1..4096 bytes" "$T/lt.err" ||
    fail "long token: $(cat "$T/lt.err")"
[ ! -e "$T/x" ] || fail "refused start created the data dir"
# a config line longer than the reader's buffer is refused, not split in two
{ printf 'idle-timeout = 5 # '; head -c 5000 /dev/zero | tr '\0' c; printf '\n'; } >"$T/long.conf"
"$B/mscd" --data-dir "$T/x" --config "$T/long.conf" 2>"$T/lc.err"
[ $? -eq 2 ] || fail "a config line of 5000 characters not refused with status 2"
grep -q "long.conf:1: line longer than" "$T/lc.err" || fail "long line: $(cat "$T/lc.err")"
# a NUL byte in a config line is refused with its line number, not read as the line's end
printf 'idle-timeout = 5\nmax-shapes = 1\0000\n' >"$T/nul.conf"
"$B/mscd" --data-dir "$T/x" --config "$T/nul.conf" 2>"$T/nc.err"
[ $? -eq 2 ] || fail "a config line with a NUL byte not refused with status 2"
grep -q "nul.conf:2: a NUL byte" "$T/nc.err" || fail "NUL byte: $(cat "$T/nc.err")"
pass "start-up refusals and --help"

# the token file's trailing newline is not part of the token
printf 's3cret-token\n' >"$T/token"
chmod 600 "$T/token"
printf 'wrong-token\n' >"$T/wrong"
start_mscd tok --token-file "$T/token"
python3 "$(dirname "$0")/mscd_wire.py" token "$SERVER" s3cret-token >"$T/wire.out" ||
    fail "raw token checks: $(grep FAIL "$T/wire.out")"
if client ping >/dev/null 2>"$T/none.err"; then fail "ping without a token worked"; fi
grep -qi "token" "$T/none.err" || fail "no token message: $(cat "$T/none.err")"
if client --token-file "$T/wrong" ping >/dev/null 2>&1; then
    fail "ping with a wrong token worked"
fi
client --token-file "$T/token" ping >/dev/null || fail "ping with the token failed"
MSC_TOKEN_FILE="$T/token" client ping >/dev/null || fail "MSC_TOKEN_FILE not used"
grep -q "refused: wrong token" "$MSCD_LOG" || fail "wrong token not logged"
stop_mscd
# the longest token both ends take, with a CRLF after it
{ head -c 4096 /dev/zero | tr '\0' k; printf '\r\n'; } >"$T/token4096"
chmod 600 "$T/token4096"
start_mscd tok4096 --token-file "$T/token4096"
client --token-file "$T/token4096" ping >/dev/null || fail "ping with a 4096-byte token failed"
stop_mscd
pass "token: none and wrong refused, right accepted"

# a config file sets the same options; the command line wins
cat >"$T/mscd.conf" <<CONF
# test config
max-connections = 2   # two at once
idle-timeout = 1
max-shapes = 7
CONF
start_mscd cfg --config "$T/mscd.conf" --max-shapes 5 --idle-timeout 30
grep -q "5 shapes, 2 connections, 30 s idle" "$MSCD_LOG" || fail "config not applied"
python3 "$(dirname "$0")/mscd_wire.py" busy "$SERVER" 2 >"$T/busy.out" ||
    fail "connection limit: $(grep FAIL "$T/busy.out")"
stop_mscd
start_mscd cfg --config "$T/mscd.conf"
# an idle connection is closed after the idle timeout
python3 - "$SERVER" <<'PY' || fail "idle connection not closed"
import socket, sys, time
host, port = sys.argv[1].rsplit(":", 1)
s = socket.create_connection((host, int(port)), timeout=30)
t0 = time.monotonic()
sys.exit(0 if s.recv(1) == b"" and time.monotonic() - t0 < 25 else 1)
PY
grep -q "idle for 1 s; closing" "$MSCD_LOG" || fail "idle close not logged"
stop_mscd
pass "config file, connection limit, idle timeout"

# Sockets that never say hello cannot crowd out clients that do: at the
# limit a new connection takes the place of the oldest one yet to say hello.
# 30 idle clients with the token and 40 silent sockets that come back
# whenever closed, on a daemon of 40 connections: 20 pings in a row with
# the token are all answered, and the idle clients keep their connections.
printf 'crowd-s3cret\n' >"$T/crowd.tok"
chmod 600 "$T/crowd.tok"
start_mscd crowd --token-file "$T/crowd.tok" --max-connections 40
python3 "$(dirname "$0")/mscd_load.py" crowd "$SERVER" crowd-s3cret 30 40 20 >"$T/crowd.out" ||
    fail "crowd: $(grep FAIL "$T/crowd.out")"
client --token-file "$T/crowd.tok" stats >"$T/crowd.stats" || fail "stats"
evicted=$(awk '$1 == "connections_evicted" {print $2}' "$T/crowd.stats")
[ "${evicted:-0}" -gt 0 ] ||
    fail "the silent sockets never reached the limit (connections_evicted ${evicted:-unset}): nothing was tested"
stop_mscd
pass "$(grep 'pings with a token' "$T/crowd.out" | sed 's/^ok: //')"
