#!/usr/bin/env bash
# End to end on loopback with a real mscd: submit -> wait -> fetch gives
# exactly the maps core computes in process (msc-run) on the same files; a
# second submit of the same files uploads nothing and takes every profile
# from the cache; bad parameters and cancel behave as documented.
. "$(dirname "$0")/mscd_lib.sh"

M=4
synth "$T/meshes" $M 1500 11
files=("$T"/meshes/*.ply)
[ ${#files[@]} -eq $M ] || fail "msc-synth made ${#files[@]} meshes, not $M"
start_mscd data --workers 2

# 1. first submission: every mesh uploaded, every profile computed
job=$(client submit --name e2e --wait "${files[@]}" 2>"$T/submit1.err") ||
    fail "submit --wait failed: $(cat "$T/submit1.err")"
[ "$(grep -c 'uploaded' "$T/submit1.err")" -eq $M ] ||
    fail "expected $M uploads: $(cat "$T/submit1.err")"
client fetch "$job" -o "$T/first.json" || fail "fetch $job failed"
"$B/msc-run" -o "$T/ref.json" "${files[@]}" || fail "msc-run failed"
same_maps "$T/first.json" "$T/ref.json" || fail "mscd and msc-run disagree"
[ "$(job_field "$T/first.json" "r['cache']['profiles_computed']")" -eq $M ] ||
    fail "first job should compute all $M profiles"
[ "$(job_field "$T/first.json" "r['name']")" = e2e ] || fail "job name lost"
"$B/msc-eval" --result "$T/first.json" "${files[@]}" >"$T/eval1" ||
    fail "the result's claims do not hold: $(cat "$T/eval1")"
grep -q '^claims: *ok' "$T/eval1" || fail "msc-eval: $(cat "$T/eval1")"
[ "$(job_field "$T/first.json" "r['params']['variant'] + ' ' + r['params']['method'] + ' ' + str(r['params']['samples'])")" = "refined sync 50" ] ||
    fail "default params: $(job_field "$T/first.json" "r['params']")"
[ "$(job_field "$T/first.json" "r['orientation_weight'] in (0.1, 0.05)")" = True ] ||
    fail "orientation weight: $(job_field "$T/first.json" "r.get('orientation_weight')")"
pass "first job $job equals the in-process result; its distortions are its maps' D_iso, its maps consistent"

# 1b. per-vertex maps: one line per vertex of K, each a vertex of L;
# computed once, then served from the store; both directions; transfer
V0=$(job_field "$T/first.json" "r['shapes'][0]['vertices']")
V1=$(job_field "$T/first.json" "r['shapes'][1]['vertices']")
client fetch "$job" --format vertices --pair 0,1 -o "$T/v01.txt" 2>"$T/v01.err" || fail "fetch vertices 0,1"
grep -q "per-vertex map 0 -> 1 computed on the daemon in" "$T/v01.err" ||
    fail "the first fetch of a vertex map does not say it was computed: $(cat "$T/v01.err")"
[ "$(wc -l <"$T/v01.txt")" -eq "$V0" ] || fail "vertex map 0->1 has $(wc -l <"$T/v01.txt") lines, not $V0"
awk -v n="$V1" '$1 !~ /^[0-9]+$/ || $1 >= n { bad = 1 } END { exit bad }' "$T/v01.txt" ||
    fail "vertex map 0->1 has an entry outside 0..$((V1 - 1))"
client fetch "$job" --format vertices --pair 0,1 -o "$T/v01b.txt" 2>"$T/v01b.err" || fail "second fetch vertices"
[ ! -s "$T/v01b.err" ] || fail "a kept vertex map's fetch said: $(cat "$T/v01b.err")"
cmp -s "$T/v01.txt" "$T/v01b.txt" || fail "the kept vertex map differs"
[ "$(grep -c "vertex map 0->1 computed" "$MSCD_LOG")" -eq 1 ] ||
    fail "vertex map 0->1 was computed $(grep -c "vertex map 0->1 computed" "$MSCD_LOG") times"
client fetch "$job" --format vertices --pair 1,0 -o "$T/v10.txt" || fail "fetch vertices 1,0"
[ "$(wc -l <"$T/v10.txt")" -eq "$V1" ] || fail "vertex map 1->0 has the wrong length"
seq 0 $((V0 - 1)) | sed 's/^/label/' >"$T/labels0.txt"
client transfer "$job" --from 0 --to 1 --values "$T/labels0.txt" -o "$T/labels1.txt" ||
    fail "transfer failed"
sed 's/^/label/' "$T/v10.txt" | cmp -s - "$T/labels1.txt" ||
    fail "transfer does not follow the vertex map 1->0"
{ cat "$T/labels0.txt"; echo extra; } >"$T/labels_long.txt"
if client transfer "$job" --from 0 --to 1 --values "$T/labels_long.txt" >/dev/null 2>"$T/tr.err"; then
    fail "transfer accepted a file with the wrong number of lines"
else
    [ $? -eq 4 ] && grep -q "one value per vertex" "$T/tr.err" || fail "transfer: $(cat "$T/tr.err")"
fi
if client fetch "$job" --format vertices --pair 0,0 >/dev/null 2>"$T/pair.err"; then
    fail "a vertex map from a shape to itself was accepted"
fi
grep -q "two different shapes" "$T/pair.err" || fail "pair 0,0: $(cat "$T/pair.err")"
pass "per-vertex maps: $V0 lines in range, kept after the first fetch, both directions, transfer"

# 1c. coloured PLY files: the uploaded geometry, corresponding points coloured alike
client fetch "$job" --format ply -o "$T/ply" 2>"$T/ply.err" || fail "fetch ply: $(cat "$T/ply.err")"
[ "$(ls "$T/ply" | wc -l)" -eq $M ] || fail "expected $M PLY files: $(ls "$T/ply")"
/usr/bin/python3 "$(dirname "$0")/ply_check.py" "$T/first.json" "$T/ply" >"$T/ply.out" 2>&1 ||
    fail "PLY output: $(cat "$T/ply.out")"
if client fetch "$job" --format ply >/dev/null 2>"$T/ply2.err"; then fail "ply without -o worked"; fi
grep -q "needs -o DIR" "$T/ply2.err" || fail "ply without -o: $(cat "$T/ply2.err")"
pass "coloured PLY per shape: counts as uploaded, $(tail -n 1 "$T/ply.out")"

# 1d. registered meshes: every shape on the reference's triangles, the
# reference by default the shape of least total distortion to the others
ref=$(job_field "$T/first.json" "min(range($M), key=lambda k: (sum(p['distortion'] for p in r['pairs'] if k in (p['from'], p['to'])), k))")
client fetch "$job" --format registered -o "$T/reg" 2>"$T/reg.err" ||
    fail "fetch registered: $(cat "$T/reg.err")"
grep -q "^msc-client: reference shape $ref " "$T/reg.err" ||
    fail "default reference is not shape $ref: $(cat "$T/reg.err")"
[ "$(grep -c 'reference triangles, .* folded, .* collapsed; stretch median' "$T/reg.err")" -eq $M ] ||
    fail "a line per registered shape expected: $(cat "$T/reg.err")"
mkdir -p "$T/maps"
for k in $(seq 0 $((M - 1))); do
    [ "$k" -eq "$ref" ] && continue
    client fetch "$job" --format vertices --pair "$ref,$k" -o "$T/maps/$ref-$k.txt" ||
        fail "fetch vertices $ref,$k"
done
(cd "$(dirname "$0")" && /usr/bin/python3 registered_check.py "$T/first.json" "$T/ply" \
    "$T/maps" "$ref" "$T/reg") >"$T/reg.out" 2>&1 || fail "registered output: $(cat "$T/reg.out")"
other=$(( (ref + 1) % M ))
client fetch "$job" --format registered --reference "$other" -o "$T/reg2" 2>"$T/reg2.err" ||
    fail "fetch registered --reference $other: $(cat "$T/reg2.err")"
grep -q "^msc-client: reference shape $other " "$T/reg2.err" || fail "--reference $other: $(cat "$T/reg2.err")"
if client fetch "$job" --format registered --reference $M -o "$T/reg3" 2>"$T/reg3.err"; then
    fail "--reference $M accepted"
fi
grep -q "is not a shape among 0..$((M - 1))" "$T/reg3.err" || fail "--reference $M: $(cat "$T/reg3.err")"
pass "registered meshes on reference $ref: positions at the vertex maps' images, stretch and folds as defined, $(tail -n 1 "$T/reg.out")"

# 2. the same files again: nothing uploaded, every profile a cache hit,
# the same maps
job2=$(client submit --wait "${files[@]}" 2>"$T/submit2.err") ||
    fail "second submit failed: $(cat "$T/submit2.err")"
[ "$job2" != "$job" ] || fail "a second submission must be a new job"
! grep -q uploaded "$T/submit2.err" || fail "second submit uploaded: $(cat "$T/submit2.err")"
[ "$(grep -c 'stored mesh' "$MSCD_LOG")" -eq $M ] || fail "the daemon stored meshes twice"
client fetch "$job2" -o "$T/second.json" || fail "fetch $job2 failed"
[ "$(job_field "$T/second.json" "r['cache']['profiles_hit']")" -eq $M ] ||
    fail "second job: profiles_hit should be $M"
same_maps "$T/second.json" "$T/first.json" || fail "second result differs"
client stats >"$T/stats" || fail "stats failed"
grep -Eq "^meshes +$M\$" "$T/stats" || fail "stats: $(cat "$T/stats")"
pass "second job $job2: no uploads, $M cache hits, same maps"

# 2b. each shape's spectrum is computed once, for every map and job it
# takes part in, and a map from kept spectra equals one from fresh ones
client fetch "$job2" --format vertices --pair 0,1 -o "$T/v01c.txt" || fail "fetch vertices of $job2"
cmp -s "$T/v01.txt" "$T/v01c.txt" || fail "vertex map 0->1 from kept spectra differs from fresh"
# (the PLY files of 1c took every shape's)
[ "$(grep -c 'spectrum of .* computed' "$MSCD_LOG")" -eq $M ] ||
    fail "spectra computed $(grep -c 'spectrum of .* computed' "$MSCD_LOG") times for $M shapes"
ls "$T"/data/spectra/*/*.lbs >/dev/null 2>&1 || fail "no kept spectra in DATA/spectra"
pass "spectra: computed once per shape, kept, the same maps from kept ones"

# 2c. each shape's sample fields too: the job that computed its profile
# keeps them (nothing computes them again). Missing ones are computed by a
# fetch and kept: a
# pair's two at once, then another pair sharing a shape computes only the
# other one's; damaged ones are computed again; the maps are the same
# bytes from fresh fields as from kept ones
fields_computed() { grep -c "sample fields of $1.* computed" "$MSCD_LOG"; }
fields_file() { # the kept fields of a mesh file (N-hat 50)
    local h
    h=$(sha256sum "$1" | cut -c1-64)
    ls "$T"/data/fields/"${h:0:2}"/"$h"-*-s50-*.f32
}
h12() { sha256sum "$1" | cut -c1-12; }
[ "$(fields_computed "")" -eq 0 ] ||
    fail "sample fields computed $(fields_computed "") times, though the job kept them"
for k in $(seq 0 $((M - 1))); do
    fld[$k]=$(fields_file "${files[$k]}") || fail "the job did not keep the sample fields of shape $k"
done
for k in 1 2 3; do
    fh[$k]=$(h12 "${files[$k]}")
    fc[$k]=$(fields_computed "${fh[$k]}")
done
cp "${fld[1]}" "$T/fields1"
rm "${fld[1]}" "${fld[2]}" "${fld[3]}"
client fetch "$job2" --format vertices --pair 1,2 -o "$T/w12.txt" || fail "fetch 1,2 of $job2"
[ "$(fields_computed "${fh[1]}")" -eq $((fc[1] + 1)) ] && [ "$(fields_computed "${fh[2]}")" -eq $((fc[2] + 1)) ] &&
    [ "$(fields_computed "${fh[3]}")" -eq "${fc[3]}" ] || fail "pair 1,2 did not compute the fields of shapes 1 and 2 alone"
client fetch "$job2" --format vertices --pair 2,3 -o "$T/w23.txt" || fail "fetch 2,3 of $job2"
[ "$(fields_computed "${fh[2]}")" -eq $((fc[2] + 1)) ] || fail "pair 2,3 computed shape 2's kept fields again"
[ "$(fields_computed "${fh[3]}")" -eq $((fc[3] + 1)) ] || fail "pair 2,3 did not compute shape 3's fields"
cmp -s "$T/fields1" "${fld[1]}" || fail "shape 1's fields computed again differ from the first ones"
touch -r "${fld[1]}" "$T/stamp"
b=$(od -An -tu1 -j 5000 -N1 "${fld[1]}" | tr -d ' ') # one byte complemented
printf "\\$(printf '%03o' $((255 - b)))" | dd of="${fld[1]}" bs=1 seek=5000 conv=notrunc 2>/dev/null
touch -r "$T/stamp" "${fld[1]}"
client fetch "$job2" --format vertices --pair 1,3 -o "$T/w13.txt" || fail "fetch 1,3 of $job2"
[ "$(fields_computed "${fh[1]}")" -eq $((fc[1] + 2)) ] || fail "damaged fields of shape 1 were not computed again"
cmp -s "$T/fields1" "${fld[1]}" || fail "damaged fields of shape 1 were not rewritten whole"
for p in 12 23 13; do
    client fetch "$job" --format vertices --pair "${p:0:1},${p:1:1}" -o "$T/k$p.txt" || fail "fetch $p of $job"
    cmp -s "$T/w$p.txt" "$T/k$p.txt" || fail "vertex map ${p:0:1}->${p:1:1} from kept fields differs from fresh"
done
[ "$(fields_computed "")" -eq 4 ] || fail "kept fields were computed again"
pass "sample fields: kept per shape by the job, a pair's missing ones computed by its fetch, damaged ones again, the same maps from kept ones"

# 3. other parameters and the CSV output, against msc-run again
job3=$(client submit --extremities 5 --samples 30 --keep 8 --method sequential \
    --geodesic dijkstra --wait "${files[@]:0:3}" 2>/dev/null) || fail "submit 3 failed"
client fetch "$job3" -o "$T/third.json" || fail "fetch $job3 failed"
"$B/msc-run" --extremities 5 --samples 30 --keep 8 --method sequential \
    --geodesic dijkstra -o "$T/ref3.json" "${files[@]:0:3}" || fail "msc-run 3 failed"
same_maps "$T/third.json" "$T/ref3.json" || fail "job 3 and msc-run disagree"
client fetch "$job3" --format csv -o "$T/third.csv" || fail "fetch csv failed"
# a quality comment per pair and its header, then 3 pairs x (5 extremities
# + 30 samples) rows and a header
[ "$(wc -l <"$T/third.csv")" -eq $((1 + 3 + 3 * 35 + 1)) ] || fail "csv has $(wc -l <"$T/third.csv") lines"
[ "$(grep -c '^# pair [0-9],[0-9],[0-9.e-]*,[0-9.e-]*,[01]$' "$T/third.csv")" -eq 3 ] ||
    fail "csv quality comments: $(head -4 "$T/third.csv")"
pass "job $job3 (N=5, N-hat=30, R=8, sequential, dijkstra) equals msc-run"

# 3c. delete: the job, its result and its kept vertex maps go; other jobs stay
client fetch "$job3" --format vertices --pair 0,2 -o "$T/vm.txt" || fail "vertices of $job3"
ls "$T/data/vertexmaps/$job3-"* >/dev/null 2>&1 || fail "no kept vertex map for $job3"
[ -f "$T/data/results/$job3.pb" ] || fail "no stored result for $job3"
client delete "$job3" >"$T/del.out" || fail "delete $job3 failed"
grep -q "$job3 deleted" "$T/del.out" || fail "delete said: $(cat "$T/del.out")"
! ls "$T/data/vertexmaps/$job3-"* >/dev/null 2>&1 || fail "$job3's vertex maps survived its deletion"
[ ! -f "$T/data/results/$job3.pb" ] || fail "$job3's result survived its deletion"
if client status "$job3" >/dev/null 2>&1; then fail "a deleted job still has a status"; fi
client fetch "$job" -o "$T/first-again.json" || fail "fetch $job after deleting $job3"
same_maps "$T/first-again.json" "$T/first.json" || fail "deleting $job3 changed $job"
pass "delete $job3: record, result and kept maps gone; $job intact"

# 3a. the paper variant: dp unless a method is given, composed maps, against
# msc-run; its claims hold too
jobp=$(client submit --variant paper --method dp --wait "${files[@]}" 2>/dev/null) ||
    fail "submit --variant paper failed"
client fetch "$jobp" -o "$T/paper.json" || fail "fetch $jobp failed"
"$B/msc-run" --variant paper --method dp -o "$T/refp.json" "${files[@]}" || fail "msc-run paper"
[ "$(job_field "$T/paper.json" "r['orientation_weight']")" = 0.0 ] ||
    fail "paper variant's orientation weight: $(job_field "$T/paper.json" "r.get('orientation_weight')")"
same_maps "$T/paper.json" "$T/refp.json" || fail "paper job and msc-run disagree"
[ "$(job_field "$T/paper.json" "r['params']['variant'] + ' ' + r['params']['method']")" = "paper dp" ] ||
    fail "paper params: $(job_field "$T/paper.json" "r['params']")"
"$B/msc-eval" --result "$T/paper.json" "${files[@]}" >"$T/evalp" || fail "paper claims: $(cat "$T/evalp")"
rc=0
client submit --variant paper --method sync "${files[@]}" >/dev/null 2>"$T/badv.err" || rc=$?
[ $rc -eq 2 ] || fail "variant paper with method sync: exit $rc, expected 2 (refused before upload)"
grep -q -- "--method sync does not go with --variant paper" "$T/badv.err" ||
    fail "paper+sync: $(cat "$T/badv.err")"
pass "job $jobp (--variant paper) equals msc-run, claims hold"

# 3b. the same mesh twice in one collection: its profile computed once
rep=("${files[0]}" "${files[1]}" "${files[0]}")
jobr=$(client submit --samples 25 --wait "${rep[@]}" 2>/dev/null) || fail "submit repeat"
client fetch "$jobr" -o "$T/rep.json" || fail "fetch $jobr"
"$B/msc-run" --samples 25 -o "$T/refr.json" "${rep[@]}" || fail "msc-run repeat"
same_maps "$T/rep.json" "$T/refr.json" || fail "repeated-mesh job and msc-run disagree"
[ "$(job_field "$T/rep.json" "r['cache']['profiles_computed']")" -eq 2 ] ||
    fail "a repeated mesh was computed twice"
pass "job $jobr with a repeated mesh equals msc-run, 2 profiles computed"

# 4. a job that fails says which shape and stage, and why
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' \
    >"$T/tet.ply"
if bad=$(client submit --wait "${files[0]}" "$T/tet.ply" 2>"$T/fail.err"); then
    fail "a job over a 4-vertex mesh with 50 samples succeeded"
fi
client status "$bad" | grep -q "shape 1 (tet.ply)" || fail "failure does not name the shape: $(client status "$bad")"
if client fetch "$bad" >/dev/null 2>"$T/fetch.err"; then fail "fetch of a failed job worked"; fi
grep -q "vertices" "$T/fetch.err" || fail "fetch of a failed job: $(cat "$T/fetch.err")"
pass "failed job: $(grep -o 'stage 1.*' "$T/fetch.err" | head -n 1)"

# 5. cancel: a queued job at once, a running one at its next check
big=$(client submit --samples 200 --keep 48 "${files[@]}" 2>/dev/null) || fail "submit big"
queued=$(client submit --samples 190 --keep 48 "${files[@]}" 2>/dev/null) || fail "submit queued"
if client delete "$queued" >/dev/null 2>"$T/delq.err"; then fail "a queued job was deleted"; fi
grep -q "cancel it first" "$T/delq.err" || fail "delete of a queued job: $(cat "$T/delq.err")"
client cancel "$queued" | grep -q cancelled || fail "queued job not cancelled"
client cancel "$big" >"$T/cancel" || fail "cancel of $big failed"
grep -Eq "cancelled|done" "$T/cancel" || fail "cancel: $(cat "$T/cancel")"
if grep -q cancelled "$T/cancel"; then
    if client wait "$big" 2>/dev/null; then fail "wait on a cancelled job succeeded"; fi
fi
if client fetch "$queued" >/dev/null 2>"$T/fetch.err"; then fail "fetch of a cancelled job"; fi
grep -q cancelled "$T/fetch.err" || fail "fetch of a cancelled job: $(cat "$T/fetch.err")"
client delete "$queued" >/dev/null || fail "delete of a cancelled job failed"
pass "cancel of a queued and a running job; a queued job cannot be deleted, a cancelled one can"

# 6. a bad parameter is refused with its name as on the command line,
# before anything is sent (exit 2); nothing is queued
rc=0
client submit --extremities 1 "${files[@]}" >/dev/null 2>"$T/bad.err" || rc=$?
[ $rc -eq 2 ] || fail "N=1: exit $rc, expected 2: $(cat "$T/bad.err")"
grep -q -- "--extremities 1: must be 2..10" "$T/bad.err" ||
    fail "no parameter named in: $(cat "$T/bad.err")"
pass "bad parameter refused: $(cat "$T/bad.err")"

# 7. list, status, cancel of a final job (unchanged, no error)
client list >"$T/list" || fail "list failed"
for j in "$job" "$job2" "$jobp"; do
    grep -q "^$j " "$T/list" || fail "list lacks $j"
done
! grep -q "^$job3 " "$T/list" || fail "list shows the deleted $job3"
client cancel "$job" >/dev/null || fail "cancel of a done job failed"
client status "$job" | grep -q done || fail "cancel changed a done job"
if client fetch j424242 >/dev/null 2>"$T/nf.err"; then fail "fetch of an unknown job"; fi
pass "list, status, cancel of a done job, unknown job"

stop_mscd
pass "SIGTERM: clean exit"
