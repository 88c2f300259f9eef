#!/usr/bin/env bash
# The README's stage table ("How it works") against the tree: every file or
# pattern it names exists, and every source file of libmsc (core/ and
# core/meshio/) is named by one, so the table cannot drift from the code as
# files come and go. (core/synth/, the synthetic generator, is no stage.)
set -u
shopt -s nullglob
cd "$(dirname "$0")/.."
fail() { echo "FAIL: $*"; exit 1; }
table=$(sed -n '/^## How it works/,/^\*\*The orientation check/p' README.md | grep '^| ')
[ -n "$table" ] || fail "no stage table under '## How it works' in README.md"
pats=$(printf '%s\n' "$table" | grep -o '`\(core\|server\)/[^`]*`' | tr -d '`' | sort -u)
[ -n "$pats" ] || fail "the stage table names no files"
for p in $pats; do
    # shellcheck disable=SC2086
    ls $p >/dev/null 2>&1 || fail "README stage table names $p, which matches no file"
done
for f in core/*.c core/*.cpp core/meshio/*.c core/meshio/*.cpp; do
    hit=0
    for p in $pats; do
        # shellcheck disable=SC2053
        [[ $f == $p ]] && { hit=1; break; }
    done
    [ $hit -eq 1 ] || fail "$f is in no row of the README's stage table"
done
echo "ok: README stage table: $(echo "$pats" | wc -l) names, every libmsc source file in a row"
