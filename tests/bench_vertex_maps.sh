#!/usr/bin/env bash
# Per-vertex maps on real meshes, when they are at hand: the Sumner pose
# sets (same connectivity, so the ground truth is the identity) through a
# real mscd with the default job; every map from shape 0 scored by the
# independent evaluator (../shared/eval/evaluate_vertex_map.py: mean error
# over all vertices / sqrt(area)) beside the error of the same pair's sample
# map at its samples, the target vertices hit, consistency through a third
# shape (0 -> l -> l+1 against 0 -> l+1), the map's distortion beside the
# true map's (tests/vertex_distortion.py: pairs where ours is the lower are
# at the limit of the isometry assumption) and the time of a first fetch.
# Prints the table; asserts nothing. Skipped, saying why, without the data
# or python3-scipy.
set -u
cd "$(dirname "$0")/.."
eval_dir=$(cd ../shared/eval 2>/dev/null && pwd)
data=../shared/data/sumner
if [ -z "$eval_dir" ] || [ ! -d "$data" ]; then
    echo "bench_vertex_maps: skipped (no ../shared/data/sumner or ../shared/eval here)"
    exit 0
fi
py=/usr/bin/python3
if ! $py -c 'import scipy' 2>/dev/null; then
    echo "bench_vertex_maps: skipped (the evaluator needs scipy: apt-get install python3-scipy)"
    exit 0
fi
tmp=$(mktemp -d); pid=
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"' EXIT
build/mscd --listen 127.0.0.1:0 --data-dir "$tmp/data" --ready-file "$tmp/ready" >"$tmp/mscd.log" 2>&1 & pid=$!
for _ in $(seq 100); do [ -s "$tmp/ready" ] && break; sleep 0.1; done
client() { build/msc-client --server "$(cat "$tmp/ready")" "$@"; }
echo "Per-vertex maps, Sumner sets, maps 0 -> l (error / sqrt(area)):"
printf '| set | vertices | pairs | error over all vertices (mean, worst) | error at the samples | pairs <= .03 | worst ratio to the samples | target vertices hit | 0->l->l+1 = 0->l+1 (exact / one ring) | distortion, ours / true map (mean) | pairs over .03 less distorted than the truth | first fetch s |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for c in horse cat lion; do
    files=($(ls "$data/$c-poses/$c"-[0-9]*.obj | sort -V))
    M=${#files[@]}
    job=$(client submit --wait "${files[@]}" 2>/dev/null | tail -n 1) || { echo "$c: submit failed"; continue; }
    client fetch "$job" -o "$tmp/$c.json"
    $py "$eval_dir/evaluate.py" --per-pair "$tmp/$c.json" "${files[@]}" >"$tmp/$c.eval" 2>&1
    : >"$tmp/$c.rows"
    for l in $(seq 1 $((M - 1))); do
        t0=$(date +%s.%N)
        client fetch "$job" --pair 0,$l --format vertices -o "$tmp/m0$l.txt"
        t1=$(date +%s.%N)
        v=$($py "$eval_dir/evaluate_vertex_map.py" "$tmp/m0$l.txt" "${files[0]}" "${files[$l]}" | sed -n 's/^SUMMARY //p')
        s=$(awk -v l=$l '$1 == "pair" && $2 == "0-" && $3 == l { for (i = 4; i <= NF; i++) if ($i ~ /^DgrdA=/) { sub("DgrdA=", "", $i); print $i } }' "$tmp/$c.eval")
        dist=$(PYTHONPATH="$eval_dir" $py tests/vertex_distortion.py "$tmp/m0$l.txt" "${files[0]}" "${files[$l]}")
        echo "$l $(echo "$t1 - $t0" | bc) $s $dist $v" >>"$tmp/$c.rows"
    done
    cons=""
    for l in $(seq 1 $((M - 2))); do
        m=$((l + 1))
        client fetch "$job" --pair $l,$m --format vertices -o "$tmp/m$l$m.txt"
        cons="$cons $(PYTHONPATH="$eval_dir" $py tests/vertex_consistency.py "$tmp/m0$l.txt" "$tmp/m$l$m.txt" "$tmp/m0$m.txt" "${files[$m]}")"
    done
    $py - "$c" "${files[0]}" "$tmp/$c.rows" "$cons" <<'PY'
import json, sys
c, mesh, rows, cons = sys.argv[1:5]
nv = sum(1 for line in open(mesh) if line.startswith('v '))
R = []
for line in open(rows):
    l, t, s, rest = line.split(' ', 3)
    d, v = rest.split('} ', 1)
    R.append((float(t), float(s), json.loads(v), json.loads(d + '}')))
err = [r[2]['errA'] for r in R]
ratio = [r[2]['errA'] / r[1] for r in R]
cov = [r[2]['coverage'] for r in R]
C = [json.loads(x) for x in cons.replace('} {', '}\n{').split('\n') if x.strip()]
over = [r for r in R if r[2]['errA'] > 0.03]
print('| %s | %d | %d | %.3f, %.3f | %.3f | %d / %d | %.2f | %.0f%% | %.0f%% / %.0f%% | %.4f / %.4f | %d / %d | %.2f |' % (
    c, nv, len(R), sum(err) / len(err), max(err), sum(r[1] for r in R) / len(R),
    sum(e <= 0.03 for e in err), len(err), max(ratio), 100 * sum(cov) / len(cov),
    100 * sum(x['exact'] for x in C) / len(C), 100 * sum(x['one_ring'] for x in C) / len(C),
    sum(r[3]['ours'] for r in R) / len(R), sum(r[3]['true'] for r in R) / len(R),
    sum(r[3]['ours'] <= r[3]['true'] for r in over), len(over),
    max(r[0] for r in R)))
PY
done
