#!/usr/bin/env bash
# make demo: start mscd on a free loopback port with a temporary data dir,
# generate a small synthetic collection, submit it, fetch the maps as JSON,
# print a summary scored against the generator's ground truth, stop mscd.
set -euo pipefail
B=${B:-build}
SHAPES=${DEMO_SHAPES:-6}
VERTICES=${DEMO_VERTICES:-3000}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/msc-demo.XXXXXX")
pid=""
cleanup() {
    if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    fi
    rm -rf "$tmp"
}
trap cleanup EXIT

"$B/mscd" --listen 127.0.0.1:0 --data-dir "$tmp/data" --ready-file "$tmp/ready" \
    >"$tmp/mscd.log" 2>&1 &
pid=$!
for _ in $(seq 100); do
    [ -s "$tmp/ready" ] && break
    kill -0 "$pid" 2>/dev/null || { cat "$tmp/mscd.log" >&2; exit 1; }
    sleep 0.1
done
[ -s "$tmp/ready" ] || { echo "demo: mscd did not start" >&2; cat "$tmp/mscd.log" >&2; exit 1; }
server=$(cat "$tmp/ready")
echo "demo: mscd listening on $server (data in $tmp/data)"

"$B/msc-synth" --creature humanoid --shapes "$SHAPES" --vertices "$VERTICES" \
    --seed 1 --noise 0.1 -o "$tmp/meshes"
echo "demo: generated $SHAPES humanoid poses of about $VERTICES vertices in $tmp/meshes"

job=$("$B/msc-client" --server "$server" submit --name demo --wait "$tmp"/meshes/*.ply)
"$B/msc-client" --server "$server" fetch "$job" -o "$tmp/result.json"
echo "demo: job $job done; result: $tmp/result.json"
"$B/msc-eval" --result "$tmp/result.json" "$tmp"/meshes/*.ply
