#!/usr/bin/env bash
# The README against the tree: its Layout table names every folder that
# holds code (and only folders that exist), and the stage table of
# docs/method.md ("How it works") names only files that exist and every
# source file of libmsc, so neither can drift from the code as files and
# folders come and go. Every docs/*.md the README links to exists.
. "$(dirname "$0")/test_lib.sh"
shopt -s nullglob
cd "$(dirname "$0")/.."

layout=$(sed -n '/^## Layout/,/^## /p' README.md | grep '^| `')
[ -n "$layout" ] || fail "no folder table under '## Layout' in README.md"
named=$(printf '%s\n' "$layout" | sed 's/^| `\([^`]*\)`.*/\1/' | sed 's|/$||' | sort -u)
for d in $named; do
    [ -d "$d" ] || fail "README Layout names $d/, which is no folder"
done
for d in $(find core common proto client server tools tests deploy -type f \
           \( -name '*.c' -o -name '*.h' -o -name '*.cpp' -o -name '*.py' -o -name '*.sh' -o -name '*.proto' \) \
           -printf '%h\n' | sort -u); do
    hit=0
    for n in $named; do
        [[ $d == "$n" || $d == "$n"/* ]] && { hit=1; break; }
    done
    [ $hit -eq 1 ] || fail "folder $d/ holds code but is in no row of the README's Layout table"
done

method=docs/method.md
[ -f "$method" ] || fail "$method is missing"
table=$(sed -n '/^## How it works/,/^\*\*The orientation check/p' "$method" | grep '^| ')
[ -n "$table" ] || fail "no stage table under '## How it works' in $method"
pats=$(printf '%s\n' "$table" | grep -o '`\(core\|server\)/[^`]*`' | tr -d '`' | sort -u)
[ -n "$pats" ] || fail "the stage table names no files"
for p in $pats; do
    # shellcheck disable=SC2086
    ls $p >/dev/null 2>&1 || fail "$method stage table names $p, which matches no file"
done
for f in core/*.c core/*/*.c core/*/*.cpp; do
    hit=0
    for p in $pats; do
        # shellcheck disable=SC2053
        [[ $f == $p ]] && { hit=1; break; }
    done
    [ $hit -eq 1 ] || fail "$f is in no row of $method's stage table"
done
links=$(grep -o '](docs/[^)#]*\.md[)#]' README.md | sed 's/^](//; s/[)#]$//' | sort -u)
[ -n "$links" ] || fail "README.md links to no docs/*.md"
for l in $links; do
    [ -f "$l" ] || fail "README.md links to $l, which is no file"
done
echo "ok: README layout: $(echo "$named" | wc -l) folders, every folder with code in a row;" \
    "stage table ($method): $(echo "$pats" | wc -l) names, every libmsc source file in a row;" \
    "$(echo "$links" | wc -l) docs files linked, all there"
