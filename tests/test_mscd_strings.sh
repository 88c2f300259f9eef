#!/usr/bin/env bash
# Strings in requests (issue 8, item 2): a job id, mesh name, job or shape
# name, client name or token with a NUL byte or invalid UTF-8 is refused
# with BAD_REQUEST naming the field, on the wire (tests/mscd_wire.py sends
# what msc-client never would), before a cut-short copy can match anything.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/c" 2 1000 7
start_mscd data
job=$(client submit --samples 10 --wait "$T"/c/*.ply 2>"$T/err") ||
    fail "a job to aim at: $(cat "$T/err")"
python3 "$(dirname "$0")/mscd_wire.py" strings "$SERVER" "$job" >"$T/wire.out" ||
    fail "bad strings: $(grep FAIL "$T/wire.out")"
pass "bad strings refused: $(grep -c '^ok' "$T/wire.out") checks"
client status "$job" >/dev/null || fail "the job is still there"
stop_mscd

# a token server: "TOKEN\0junk" must not pass for TOKEN
printf 's3cret-token\n' >"$T/token"
start_mscd tok --token-file "$T/token"
python3 "$(dirname "$0")/mscd_wire.py" token_nul "$SERVER" s3cret-token >"$T/tok.out" ||
    fail "token with a NUL: $(grep FAIL "$T/tok.out")"
pass "token with a NUL or invalid UTF-8 refused: $(grep -c '^ok' "$T/tok.out") checks"
stop_mscd
