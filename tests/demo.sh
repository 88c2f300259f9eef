#!/usr/bin/env bash
# make demo: start mscd on a free loopback port with a temporary data dir,
# generate a small synthetic collection, submit it, fetch the maps as JSON,
# per-vertex maps and coloured PLYs into a folder it keeps (DEMO_OUT,
# default build/demo), score the result against the generator's ground
# truth and say whether it is good, stop mscd.
set -euo pipefail
B=${B:-build}
SHAPES=${DEMO_SHAPES:-6}
VERTICES=${DEMO_VERTICES:-3000}
# Quadrupeds: on synthetic humanoids a 180-degree turn (left/right and
# front/back at once) keeps orientation and is still missed now and then
# (docs/results.md, "Not yet solved"); DEMO_CREATURE=humanoid shows it.
CREATURE=${DEMO_CREATURE:-quadruped}
OUT=${DEMO_OUT:-$B/demo}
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

"$B/msc-synth" --creature "$CREATURE" --shapes "$SHAPES" --vertices "$VERTICES" \
    --seed 1 --noise 0.1 -o "$tmp/meshes"
echo "demo: generated $SHAPES $CREATURE poses of about $VERTICES vertices in $tmp/meshes"

job=$("$B/msc-client" --server "$server" submit --name demo --wait "$tmp"/meshes/*.ply)
rm -rf "$OUT"
mkdir -p "$OUT"
cp -r "$tmp/meshes" "$OUT/meshes"
"$B/msc-client" --server "$server" fetch "$job" -o "$OUT/result.json"
"$B/msc-client" --server "$server" fetch "$job" --format vertices --pair 0,1 -o "$OUT/vertices-0-1.txt"
"$B/msc-client" --server "$server" fetch "$job" --format ply -o "$OUT/ply" 2>/dev/null
if "$B/msc-client" view --help >/dev/null 2>&1; then
    "$B/msc-client" --server "$server" view "$job" -o "$OUT/view.html"
fi
echo "demo: job $job done"
"$B/msc-eval" --result "$OUT/result.json" "$OUT"/meshes/*.ply | tee "$OUT/eval.txt"
grd=$(sed -n 's/^D_grd (Eq. 7): *\([0-9.]*\).*/\1/p' "$OUT/eval.txt")
floor=$(sed -n 's/^D_grd floor: *\([0-9.]*\).*/\1/p' "$OUT/eval.txt")
suspects=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(sum(p["flip_suspect"] for p in r["pairs"]), len(r["pairs"]))' "$OUT/result.json")
verdict=$(awk -v g="$grd" -v f="$floor" 'BEGIN { if (g <= 2 * f) print "good: within twice the sampling floor"; else if (g <= 0.1) print "fair: above twice the floor, but no map is a flip on average"; else print "poor: look for flipped pairs" }')
echo
echo "demo: D_grd $grd of the max geodesic against a sampling floor of $floor"
echo "      (the paper's Table 1 reports 0.13-0.23 for its method on its collections): $verdict;"
echo "      suspected flips: ${suspects% *} of ${suspects#* } pairs"
echo "demo: kept in $OUT: result.json, vertices-0-1.txt (every vertex of shape 0 -> shape 1),"
echo "      ply/ (open in MeshLab: corresponding points share a colour)$([ -f "$OUT/view.html" ] && echo ", view.html")"
[ -f "$OUT/view.html" ] && echo "demo: open the viewer with:  chromium $OUT/view.html   (or any browser)"
exit 0
