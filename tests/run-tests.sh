#!/usr/bin/env bash
# Runs every test binary and script given, prints each one's outcome and a
# closing "N passed, N failed" line; exits non-zero if any failed.
set -u
pass=0; fail=0; failed=""
for t in "$@"; do
    echo "== $t"
    case "$t" in
        *.sh) bash "$t" ;;
        *) "$t" ;;
    esac
    rc=$?
    if [ $rc -eq 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); failed="$failed $t(rc=$rc)"; fi
done
[ -n "$failed" ] && echo "failed:$failed"
echo "tests: $pass passed, $fail failed"
[ $fail -eq 0 ]
