# Shared by tests/test_mscd_*.sh (sourced, not run), over test_lib.sh: real
# mscd daemons on free loopback ports, every one this script started killed
# (by pid) at exit even when a check fails, and a failure shows the last
# lines of the daemon's log.
. "$(dirname "${BASH_SOURCE[0]}")/test_lib.sh"
# The kept vertex maps' file suffix (".vN.u32"), read from the two lines
# of server/vertexmaps/ that say it, so a new map version needs no test edit.
VMAP_SUFFIX=$(cd "$(dirname "${BASH_SOURCE[0]}")/../server/vertexmaps" &&
    printf '.v%s%s' "$(sed -n 's/^#define VERTEXMAPS_VERSION \([0-9]*\)$/\1/p' vertexmaps.h)" \
        "$(sed -n 's/^#define MAP_EXT "\(.*\)"$/\1/p' vertexmaps.c)")
case $VMAP_SUFFIX in
.v[0-9]*.?*) ;;
*) fail "cannot read the vertex maps' suffix from server/vertexmaps/ (got '$VMAP_SUFFIX')" ;;
esac
MSCD_PIDS=""
MSCD_PID=""
SERVER=""
MSCD_LOG=""

mscd_kill_all() {
    local p
    for p in $MSCD_PIDS; do
        kill -9 "$p" 2>/dev/null
    done
    wait 2>/dev/null
}
EXIT_HOOKS+=(mscd_kill_all)

mscd_log_tail() {
    if [ -n "$MSCD_LOG" ] && [ -f "$MSCD_LOG" ]; then
        echo "--- last lines of $MSCD_LOG"
        tail -n 30 "$MSCD_LOG"
    fi
}
FAIL_HOOKS+=(mscd_log_tail)

# start_mscd NAME [mscd options...]: mscd on 127.0.0.1:0 with data dir
# $T/NAME (kept across restarts of the same NAME), log $T/NAME.log. Sets
# MSCD_PID, SERVER (HOST:PORT from the ready file) and MSCD_LOG.
start_mscd() {
    local name=$1
    shift
    MSCD_LOG="$T/$name.log"
    rm -f "$T/$name.ready"
    "$B/mscd" --listen 127.0.0.1:0 --data-dir "$T/$name" \
        --ready-file "$T/$name.ready" "$@" >>"$MSCD_LOG" 2>&1 &
    MSCD_PID=$!
    MSCD_PIDS="$MSCD_PIDS $MSCD_PID"
    local i
    for i in $(seq 600); do
        [ -s "$T/$name.ready" ] && break
        kill -0 "$MSCD_PID" 2>/dev/null || fail "mscd exited at start"
        sleep 0.05
    done
    [ -s "$T/$name.ready" ] || fail "mscd wrote no ready file in 30 s"
    SERVER=$(cat "$T/$name.ready")
}

# stop_mscd: SIGTERM, which must end the daemon with status 0.
stop_mscd() {
    kill -TERM "$MSCD_PID"
    local rc=0
    wait "$MSCD_PID" || rc=$?
    [ "$rc" -eq 0 ] || fail "mscd exited with status $rc after SIGTERM"
}

client() {
    "$B/msc-client" --server "$SERVER" "$@"
}

# synth DIR SHAPES VERTICES SEED: a humanoid collection in DIR.
synth() {
    "$B/msc-synth" --creature humanoid --shapes "$2" --vertices "$3" \
        --seed "$4" -o "$1" >/dev/null || fail "msc-synth failed"
}

# job_field JSON_FILE PYTHON_EXPR: prints an expression of the result `r`.
job_field() {
    python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print($2)" "$1"
}

# same_maps A.json B.json: exit 0 if the two results agree on everything
# but the job id and name, timings and cache statistics.
same_maps() {
    python3 - "$1" "$2" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for d in (a, b):
    for k in ("job", "name", "timing_s", "cache"):
        d.pop(k, None)
if a != b:
    diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    sys.exit("results differ in: %s" % ", ".join(diff))
EOF
}

# Ping must come back within a second; a slower answer that still comes is
# reported but is not a failure (the machine may be busy), no answer is.
ping_fast() {
    timeout 1 "$B/msc-client" --server "$SERVER" ping >/dev/null 2>&1 && return 0
    echo "note: ping took over 1 s; retrying with 10 s" >&2
    timeout 10 "$B/msc-client" --server "$SERVER" ping >/dev/null ||
        fail "mscd does not answer ping"
}

for tool in mscd msc-client msc-run msc-synth; do
    [ -x "$B/$tool" ] || fail "$B/$tool is not built"
done
