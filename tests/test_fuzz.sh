#!/usr/bin/env bash
# The short fuzz runs of make test: every harness of build/fuzz (make test
# builds them) replays its seed corpus, which holds every input a past run
# found a bug with, then fuzzes for FUZZ_TEST_SECONDS (3) more. Fails on any
# crash, sanitizer report, leak or timeout; the input is kept and named.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
secs=${FUZZ_TEST_SECONDS:-3}
out=$(mktemp -d /tmp/test_fuzz.XXXXXX)
harnesses=$(find "$root/build/fuzz" -maxdepth 1 -type f -executable -name "fuzz_*" | sort)
[ -n "$harnesses" ] || { echo "test_fuzz: no harnesses in build/fuzz (make test builds them)"; exit 1; }
# shellcheck disable=SC2086
if FUZZ_OUT=$out bash "$root/tests/fuzz/run.sh" "$secs" $harnesses; then
    rm -rf "$out"
    echo "test_fuzz: ok"
else
    echo "test_fuzz: FAILED; inputs and logs in $out"
    exit 1
fi
