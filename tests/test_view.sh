#!/usr/bin/env bash
# msc-client view in a real browser: a job on a small synthetic collection,
# its page opened by Debian's headless chromium (software WebGL). The page's
# own #selftest (see client/view_html.c) checks that every shape is drawn in
# colour, that a click on shape 0 and one on the last shape mark every other
# shape, and that rotating and zooming change the picture; here the marked
# vertex ids are compared with the per-vertex maps fetched from the daemon,
# the listed and outlined flip suspects with the result's, the page is
# checked to load nothing, and a screenshot must not be blank.
# VIEW_SCREENSHOT=FILE also keeps the screenshot (tests/view_screenshot.png
# for the README is made so).
. "$(dirname "$0")/mscd_lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)

command -v chromium >/dev/null ||
    fail "chromium is not installed; the viewer test needs it: apt-get install -y --no-install-recommends chromium (or bash deploy/install-deps.sh)"

# --use-angle=swiftshader: software WebGL that the screenshot shows too
# (--use-gl=swiftshader is refused by this chromium, and its fallback
# leaves WebGL canvases out of screenshots).
browse() {
    timeout 180 chromium --headless --no-sandbox --use-angle=swiftshader \
        --enable-unsafe-swiftshader --disable-gpu-sandbox --virtual-time-budget=8000 \
        --window-size="${WINDOW:-1400,900}" --no-first-run --disable-background-networking \
        --disable-component-update --disable-sync --disable-extensions \
        --user-data-dir="$T/chrome" "$@" 2>>"$T/chromium.log"
}

# selftest NAME: opens $T/NAME.html#selftest, checks it against the job's
# result and maps (LIMIT: the most triangles a shape may show)
selftest() {
    local name=$1 json=$2 maps=$3 limit=$4
    browse --dump-dom "file://$T/$name.html#selftest&up=z" >"$T/$name.dom" ||
        fail "chromium --dump-dom $name.html failed: $(tail -n 5 "$T/chromium.log")"
    /usr/bin/python3 "$HERE/view_check.py" selftest "$T/$name.dom" "$json" "$maps" "$limit" \
        >"$T/$name.check" 2>&1 || fail "$name.html: $(cat "$T/$name.check")"
}

# maps JOB JSON DIR: DIR/0-L.txt for every L, DIR/LAST-0.txt
maps() {
    local job=$1 dir=$3 M l
    mkdir -p "$dir"
    M=$(job_field "$2" "len(r['shapes'])")
    for l in $(seq 1 $((M - 1))); do
        client fetch "$job" --format vertices --pair 0,$l -o "$dir/0-$l.txt" ||
            fail "fetch vertices 0,$l"
    done
    client fetch "$job" --format vertices --pair $((M - 1)),0 -o "$dir/$((M - 1))-0.txt" ||
        fail "fetch vertices $((M - 1)),0"
}

M=4
synth "$T/meshes" $M 1500 11
files=("$T"/meshes/*.ply)
start_mscd data --workers 2
job=$(client submit --name view --wait "${files[@]}" 2>"$T/submit.err") ||
    fail "submit failed: $(cat "$T/submit.err")"
client fetch "$job" -o "$T/result.json" || fail "fetch $job"
names=()
for f in "${files[@]}"; do names+=("$(basename "$f")"); done

# 1. the page: written, self-contained, naming the job and its shapes
client view "$job" -o "$T/view.html" 2>"$T/view.err" || fail "view: $(cat "$T/view.err")"
grep -q "wrote $T/view.html: job $job, $M shapes" "$T/view.err" || fail "view said: $(cat "$T/view.err")"
/usr/bin/python3 "$HERE/view_check.py" page "$T/view.html" "$job" "${names[@]}" >"$T/page.check" 2>&1 ||
    fail "$(cat "$T/page.check")"
bytes=$(stat -c %s "$T/view.html")
pass "view $job: $(cat "$T/page.check")"

# 2. in chromium: drawn, coloured, clicks mark the maps' images
maps "$job" "$T/result.json" "$T/maps"
selftest view "$T/result.json" "$T/maps" 3000
pass "selftest ($M shapes x 1500 vertices, $bytes bytes): $(cat "$T/view.check")"

# 3. decimated for display: at most --max-triangles, ids still the upload's
client view "$job" --max-triangles 700 -o "$T/small.html" 2>"$T/small.err" ||
    fail "view --max-triangles: $(cat "$T/small.err")"
selftest small "$T/result.json" "$T/maps" 700
pass "decimated to 700 triangles a shape: $(cat "$T/small.check")"
# #select=0,V names V itself, not the vertex that stands for it on the
# simplified display (three vertices; most are not the one shown)
for v in 101 777 1234; do
    browse --dump-dom "file://$T/small.html#up=z&select=0,$v" >"$T/sel$v.dom" ||
        fail "chromium --dump-dom small.html#select=0,$v failed"
    grep -q "clicked: vertex $v<" "$T/sel$v.dom" ||
        fail "#select=0,$v shows $(grep -o 'clicked: vertex [0-9]*' "$T/sel$v.dom" || echo nothing)"
done
pass "#select=0,V on the simplified page names vertex V (101, 777, 1234)"

# 4. suspected flips: the paper's method flags some on this collection
job2=$(client submit --variant paper --method dp --wait "${files[@]}" 2>"$T/submit2.err") ||
    fail "submit paper: $(cat "$T/submit2.err")"
client fetch "$job2" -o "$T/paper.json" || fail "fetch $job2"
[ "$(job_field "$T/paper.json" "sum(p['flip_suspect'] for p in r['pairs'])")" -gt 0 ] ||
    echo "note: the paper job has no suspected flips; the flip list is checked empty" >&2
client view "$job2" -o "$T/paper.html" 2>"$T/paper.err" || fail "view paper: $(cat "$T/paper.err")"
maps "$job2" "$T/paper.json" "$T/maps2"
selftest paper "$T/paper.json" "$T/maps2" 3000
pass "flip suspects: $(cat "$T/paper.check")"

# 5. a screenshot is not blank: the paper job (its flip suspects listed and
# outlined), extremity 2 of shape 0 (a hand, on this collection) selected
v=$(job_field "$T/paper.json" "r['shapes'][0]['extremities'][2]")
WINDOW=820,900 browse --screenshot="$T/shot.png" "file://$T/paper.html#up=z&select=0,$v" >/dev/null ||
    fail "chromium --screenshot failed: $(tail -n 5 "$T/chromium.log")"
/usr/bin/python3 "$HERE/view_png.py" "$T/shot.png" >"$T/png.check" 2>&1 || fail "$(cat "$T/png.check")"
if [ -n "${VIEW_SCREENSHOT:-}" ]; then
    cp "$T/shot.png" "$VIEW_SCREENSHOT" || fail "cannot copy the screenshot to $VIEW_SCREENSHOT"
fi
pass "screenshot: $(cat "$T/png.check")"

# 6. the command line
client view >/dev/null 2>"$T/u1.err" && fail "view without JOB worked"
[ $? -eq 2 ] || fail "view without JOB: exit $?"
rc=0
client view "$job" --max-triangles 5 -o "$T/x.html" 2>"$T/u2.err" || rc=$?
[ $rc -eq 2 ] && grep -q "100..1000000" "$T/u2.err" || fail "--max-triangles 5: exit $rc, $(cat "$T/u2.err")"
rc=0
client view j999999 -o "$T/x.html" 2>"$T/u3.err" || rc=$?
[ $rc -eq 1 ] && [ ! -e "$T/x.html" ] || fail "view of an unknown job: exit $rc, $(cat "$T/u3.err")"
client view --help | grep -q "max-triangles" || fail "view --help"
pass "usage errors exit 2, an unknown job 1 and writes nothing"
