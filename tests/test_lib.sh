# Shared by every shell test (sourced, not run): B, the build folder; T, a
# scratch directory removed at exit (a test writes nowhere else); fail and
# pass, the verdict lines. A library sourced after this one adds what must
# happen before T goes to EXIT_HOOKS (mscd_lib.sh kills its daemons) and
# what a failure should show to FAIL_HOOKS (the daemon's last log lines).
set -u
B=${B:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/build}
T=$(mktemp -d "${TMPDIR:-/tmp}/$(basename "$0" .sh).XXXXXX")
EXIT_HOOKS=()
FAIL_HOOKS=()

test_exit() {
    local h
    for h in "${EXIT_HOOKS[@]}"; do
        "$h"
    done
    rm -rf "$T"
}
trap test_exit EXIT

fail() {
    local h
    echo "FAIL: $*" >&2
    for h in "${FAIL_HOOKS[@]}"; do
        "$h" >&2
    done
    exit 1
}

pass() {
    echo "ok: $*"
}
