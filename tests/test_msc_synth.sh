#!/usr/bin/env bash
# msc-synth, the command line: --help, usage errors (exit 2), failures
# (exit 1), byte-identical output for the same options, --asymmetry (its
# default as documented, 0 a different body), ascii output, and
# ground-truth files exactly when the shapes do not share the template's
# connectivity (stale ones removed).
. "$(dirname "$0")/test_lib.sh"
S="$B/msc-synth"

"$S" --help >"$T/help" || fail "--help exited $?"
for word in --creature --shapes --vertices --seed --asymmetry --limb-thickness --noise --shot-noise \
    --shot-amplitude --retriangulate --shuffle --ascii --output "msc-gt 1 NV NREF" "Exit status"; do
    grep -q -- "$word" "$T/help" || fail "--help does not mention $word"
done
pass "--help"

usage() {
    "$S" "$@" >"$T/out" 2>"$T/err"
    rc=$?
    [ $rc -eq 2 ] || fail "msc-synth $* exited $rc, not 2"
    [ -s "$T/err" ] || fail "msc-synth $* printed no error"
}
usage
usage -o
usage --frobnicate -o "$T/x"
usage --shapes 0 -o "$T/x"
usage --shapes 3x -o "$T/x"
usage --vertices 999 -o "$T/x"
usage --vertices 100001 -o "$T/x"
usage --noise -1 -o "$T/x"
usage --noise nan -o "$T/x"
usage --shot-noise 1.5 -o "$T/x"
usage --creature dragon -o "$T/x"
usage --asymmetry -0.01 -o "$T/x"
usage --asymmetry 0.21 -o "$T/x"
usage --asymmetry nan -o "$T/x"
usage --seed -3 -o "$T/x"
usage --shapes 2
[ ! -e "$T/x" ] || fail "a usage error created the output directory"
pass "usage errors exit 2"

touch "$T/file"
"$S" --shapes 1 --vertices 1000 -o "$T/file/sub" 2>"$T/err"
[ $? -eq 1 ] || fail "an impossible output directory should exit 1"
grep -q "cannot create directory" "$T/err" || fail "unclear error: $(cat "$T/err")"
pass "unwritable output exits 1"

"$S" --shapes 3 --vertices 1500 --seed 5 -o "$T/a/deep" >/dev/null || fail "generate a"
"$S" --shapes 3 --vertices 1500 --seed 5 -o "$T/b" >/dev/null || fail "generate b"
"$S" --shapes 3 --vertices 1500 --seed 6 -o "$T/c" >/dev/null || fail "generate c"
[ "$(ls "$T/a/deep" | tr '\n' ' ')" = "shape_000.ply shape_001.ply shape_002.ply " ] ||
    fail "unexpected files: $(ls "$T/a/deep")"
for k in 000 001 002; do
    cmp -s "$T/a/deep/shape_$k.ply" "$T/b/shape_$k.ply" || fail "shape_$k.ply differs between runs"
    cmp -s "$T/a/deep/shape_$k.ply" "$T/c/shape_$k.ply" && [ $k != 000 ] &&
        fail "seed 6 gave the same shape_$k.ply as seed 5"
    head -c 200 "$T/a/deep/shape_$k.ply" | grep -q "format binary_little_endian 1.0" ||
        fail "shape_$k.ply is not binary little endian"
    head -c 300 "$T/a/deep/shape_$k.ply" | grep -q "element vertex 1500" ||
        fail "shape_$k.ply does not have 1500 vertices"
done
pass "same options, same bytes; binary little endian by default"

default=$(sed -n 's/.* 0 to 0\.2; default \([0-9.]*\):.*/\1/p' "$T/help")
[ -n "$default" ] || fail "--help does not state the default asymmetry"
# is_default OPT DEFAULT OTHER: with OPT DEFAULT msc-synth makes the
# default body ($T/b) byte for byte, with OPT OTHER another one.
is_default() {
    local d="$T/d$1" o="$T/o$1" k
    "$S" --shapes 3 --vertices 1500 --seed 5 "$1" "$2" -o "$d" >/dev/null || fail "$1 $2"
    "$S" --shapes 3 --vertices 1500 --seed 5 "$1" "$3" -o "$o" >/dev/null || fail "$1 $3"
    for k in 000 001; do
        cmp -s "$T/b/shape_$k.ply" "$d/shape_$k.ply" ||
            fail "$1 $2 (the documented default) differs from the default"
        cmp -s "$T/b/shape_$k.ply" "$o/shape_$k.ply" && fail "$1 $3 gave the default body"
    done
}
is_default --asymmetry "$default" 0
pass "--asymmetry: default $default as documented, 0 differs"

usage --limb-thickness 0.3 -o "$T/x"
usage --limb-thickness 1.6 -o "$T/x"
is_default --limb-thickness 1 0.5
pass "--limb-thickness: 1 is the default, 0.5 differs, 0.3 and 1.6 refused"

"$S" --shapes 2 --vertices 1200 --ascii --creature quadruped -o "$T/asc" >/dev/null || fail "ascii"
head -n 12 "$T/asc/shape_001.ply" | grep -q "^format ascii 1.0$" || fail "not ascii"
head -n 12 "$T/asc/shape_001.ply" | grep -q "^comment msc-synth quadruped seed 1 shape 1 of 2$" ||
    fail "no comment line"
lines=$(wc -l <"$T/asc/shape_001.ply")
faces=$(sed -n 's/^element face //p' "$T/asc/shape_001.ply")
header=$(grep -n -m1 '^end_header$' "$T/asc/shape_001.ply" | cut -d: -f1)
[ "$lines" -eq $((header + 1200 + faces)) ] || fail "ascii file has $lines lines"
pass "ascii output"

"$S" --shapes 2 --vertices 1500 --retriangulate -o "$T/r" >"$T/out" || fail "retriangulate"
grep -q "ground truth" "$T/out" || fail "summary does not mention the ground truth"
for k in 000 001; do
    [ -f "$T/r/shape_$k.gt" ] || fail "no shape_$k.gt"
    nv=$(head -c 300 "$T/r/shape_$k.ply" | sed -n 's/^element vertex //p')
    read -r magic version gnv gnref <"$T/r/shape_$k.gt"
    [ "$magic $version" = "msc-gt 1" ] || fail "shape_$k.gt header: $magic $version"
    [ "$gnv" = "$nv" ] && [ "$gnref" = 1500 ] || fail "shape_$k.gt: $gnv $gnref for $nv vertices"
    [ "$(wc -l <"$T/r/shape_$k.gt")" -eq $((1 + nv + 1500)) ] || fail "shape_$k.gt length"
done
"$S" --shapes 2 --vertices 1500 -o "$T/r" >/dev/null || fail "clean over retriangulated"
[ ! -e "$T/r/shape_000.gt" ] && [ ! -e "$T/r/shape_001.gt" ] || fail "stale .gt files left"
"$S" --shapes 1 --vertices 1000 --shuffle -o "$T/s" >/dev/null || fail "shuffle"
[ -f "$T/s/shape_000.gt" ] || fail "--shuffle wrote no ground truth"
pass "ground-truth files"
