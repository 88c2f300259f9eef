#!/usr/bin/env bash
# Runs every test binary and script given, prints each one's outcome and a
# closing "N passed, N failed, N skipped" line; exits non-zero if any
# failed. A test that cannot run here (what it needs is not installed)
# exits 77 after saying why (the automake convention): counted as
# skipped, and under CI (CI set) as failed, since CI installs everything.
set -u
SKIP=77
pass=0; fail=0; skip=0; failed=""; skipped=""
for t in "$@"; do
    echo "== $t"
    case "$t" in
        *.sh) bash "$t" ;;
        *) "$t" ;;
    esac
    rc=$?
    if [ $rc -eq 0 ]; then
        pass=$((pass + 1))
    elif [ $rc -eq $SKIP ] && [ -z "${CI:-}" ]; then
        skip=$((skip + 1)); skipped="$skipped $t"
    else
        fail=$((fail + 1)); failed="$failed $t(rc=$rc${CI:+$([ $rc -eq $SKIP ] && echo ', skipped under CI')})"
    fi
done
[ -n "$skipped" ] && echo "skipped:$skipped"
[ -n "$failed" ] && echo "failed:$failed"
echo "tests: $pass passed, $fail failed, $skip skipped"
[ $fail -eq 0 ]
