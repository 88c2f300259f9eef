#!/usr/bin/env bash
# mscd's options come from one table (server/daemon/config.c): what it
# prints as a config file is deploy/mscd.conf.example, as a Markdown table
# the one in docs/operations.md, and every option is in --help; the
# printed config file, its example values uncommented, is one mscd starts
# with, so the defaults it states are values mscd takes.
. "$(dirname "$0")/mscd_lib.sh"
root=$(cd "$(dirname "$0")/.." && pwd)

"$B/mscd" --print-config >"$T/conf" || fail "mscd --print-config failed"
diff -u "$root/deploy/mscd.conf.example" "$T/conf" >"$T/diff" ||
    fail "deploy/mscd.conf.example is not what mscd --print-config prints" \
        "(regenerate it: build/mscd --print-config > deploy/mscd.conf.example):" \
        "$(cat "$T/diff")"
"$B/mscd" --print-options >"$T/table" || fail "mscd --print-options failed"
sed -n '/^<!-- mscd --print-options -->$/,/^<!-- end of mscd --print-options -->$/p' \
    "$root/docs/operations.md" | sed '1d;$d' >"$T/doc"
[ -s "$T/doc" ] || fail "docs/operations.md has no block between the mscd --print-options markers"
diff -u "$T/doc" "$T/table" >"$T/diff" ||
    fail "docs/operations.md's options table is not what mscd --print-options prints:" \
        "$(cat "$T/diff")"
pass "deploy/mscd.conf.example and docs/operations.md's table are what mscd prints"

"$B/mscd" --help >"$T/help" || fail "mscd --help failed"
n=0
for opt in $(sed -n 's/^| `\(--[a-z-]*\) .*/\1/p' "$T/table"); do
    grep -q -- "^  $opt " "$T/help" || fail "--help does not list $opt"
    n=$((n + 1))
done
[ "$n" -ge 20 ] || fail "only $n options in the table"
pass "$n options, each in --help"

# The example values (numbers, auto, the listen address) uncommented.
sed -n 's/^# \([a-z-]*\) = \([0-9][0-9]*\|auto\|127\.0\.0\.1:[0-9]*\)$/\1 = \2/p' "$T/conf" |
    sed 's/^listen = .*/listen = 127.0.0.1:0/' >"$T/live.conf"
[ "$(wc -l <"$T/live.conf")" -ge 15 ] || fail "too few example values: $(cat "$T/live.conf")"
start_mscd cfg --config "$T/live.conf"
stop_mscd
pass "mscd starts with the $(wc -l <"$T/live.conf") example values of the printed config file"
