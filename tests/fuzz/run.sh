#!/usr/bin/env bash
# Runs each libFuzzer harness given for SECONDS on its seed corpus
# (tests/fuzz/corpus/NAME, read only) plus a working corpus of what it finds
# (OUT/work/NAME, kept between runs). A crash, leak, timeout or memory
# blow-up leaves its input in OUT/artifacts/ and fails the run. OUT is
# $FUZZ_OUT, by default build/fuzz.
#   tests/fuzz/run.sh SECONDS build/fuzz/fuzz_NAME...
set -u
secs=$1; shift
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${FUZZ_OUT:-$root/build/fuzz}
fail=0
for h in "$@"; do
    name=$(basename "$h")
    work="$out/work/$name" arts="$out/artifacts" log="$out/$name.log"
    mkdir -p "$work" "$arts"
    TIMEFORMAT='%U %S' # CPU seconds, the harness and its children (meshcheck)
    { time "$h" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="$arts/$name-" "$work" "$root/tests/fuzz/corpus/$name" >"$log" 2>&1
    } 2>"$log.cpu"
    rc=$?
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
    cpu=$(awk '{printf "%.0f", $1 + $2}' "$log.cpu")
    if [ $rc -eq 0 ]; then
        echo "fuzz: $name: ${secs} s, $cpu s CPU, ${runs:-?} inputs, nothing found"
    else
        fail=1
        echo "fuzz: $name FAILED (exit $rc); log $log:"
        grep -E '^(==[0-9]+==ERROR|SUMMARY|.*: runtime error|artifact_prefix|Test unit written)' "$log" | head -8
    fi
done
exit $fail
