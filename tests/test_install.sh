#!/usr/bin/env bash
# make install into a staged root, then the installed library used as an
# outsider would: tests/examples/*.c compiled as C with the flags of
# `pkg-config --cflags --libs --static msc` alone (no -I into the tree), the
# example run on a synthetic collection and its summary checked against
# msc-run (the same msc_correspond, through the tree's own build), and the
# umbrella header compiled and linked once as C++ (extern "C" guards).
. "$(dirname "$0")/test_lib.sh"
ROOT=$(cd "$(dirname "$0")/.." && pwd)

# 1. the staged install: its files, and the headers are exactly msc.h and
#    what it includes, each of whose own includes is installed too.
make -s --no-print-directory -C "$ROOT" install DESTDIR="$T/root" PREFIX=/usr \
    >"$T/install.log" 2>&1 || fail "make install: $(cat "$T/install.log")"
S=$T/root/usr
for f in bin/mscd bin/msc-client lib/libmsc.a include/msc/msc.h lib/pkgconfig/msc.pc; do
    [ -s "$S/$f" ] || fail "make install did not install $f"
done
want=$( (echo msc.h; sed -n 's/^#include "\([^"]*\)".*/\1/p' "$S/include/msc/msc.h") | sort)
have=$(cd "$S/include/msc" && ls | sort)
[ "$want" = "$have" ] ||
    fail "installed headers are not msc.h and what it includes: $(diff <(echo "$want") <(echo "$have") | tr '\n' ' ')"
for h in "$S"/include/msc/*.h; do
    for inc in $(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$h"); do
        [ -f "$S/include/msc/$inc" ] || fail "$(basename "$h") includes $inc, which is not public"
    done
done
pass "make install: programs, libmsc.a, $(echo "$have" | wc -l) public headers, msc.pc"

# 1b. the Python package, where Debian's python3 finds it under the prefix
#     (no PYTHONPATH in a real install: its folder is on sys.path).
site=$(/usr/bin/python3 -c 'import sys; print("/usr/lib/python%d.%d/dist-packages" % sys.version_info[:2])')
/usr/bin/python3 -c "import sys; sys.exit('$site' not in sys.path)" ||
    fail "$site, where make install PREFIX=/usr puts msc, is not on python3's path"
got=$(cd "$T" && PYTHONPATH="$T/root$site" /usr/bin/python3 -c 'import msc; print(msc.__file__, msc.__version__)') ||
    fail "the installed Python package does not import"
want="$T/root$site/msc/__init__.py $("$S/bin/msc-client" --version | sed 's/^msc-client //')"
[ "$got" = "$want" ] || fail "the installed Python package: '$got', not '$want'"
pass "make install: the Python package msc in $site ($got)"

# 2. pkg-config alone; the staged .pc says prefix=/usr, so the sysroot puts
#    -I and -L back under the staging root.
pc() {
    PKG_CONFIG_SYSROOT_DIR="$T/root" PKG_CONFIG_PATH="$S/lib/pkgconfig" pkg-config "$@"
}
flags=$(pc --cflags --libs --static msc) || fail "pkg-config --static msc failed"
case "$flags" in *"$ROOT/"*) fail "pkg-config points into the source tree: $flags" ;; esac
version=$(pc --modversion msc)
[ "$("$S/bin/msc-client" --version)" = "msc-client $version" ] ||
    fail "msc.pc's version $version is not msc-client's: $("$S/bin/msc-client" --version)"
for ex in "$ROOT"/tests/examples/*.c; do
    # shellcheck disable=SC2086  # the flags are words
    cc -Wall -Wextra -Werror -o "$T/$(basename "$ex" .c)" "$ex" $flags 2>"$T/cc.err" ||
        fail "$(basename "$ex") does not build with pkg-config alone: $(cat "$T/cc.err")"
done
pass "tests/examples built as C with: pkg-config --cflags --libs --static msc"

# 3. correspond on a synthetic collection: one line per pair, the same D and
#    first sample match as msc-run's result for the same files.
M=3
"$B/msc-synth" --shapes $M --vertices 1500 --seed 5 -o "$T/meshes" >/dev/null ||
    fail "msc-synth failed"
files=("$T"/meshes/*.ply)
"$T/correspond" "${files[@]}" >"$T/out" 2>"$T/err" || fail "correspond failed: $(cat "$T/err")"
"$B/msc-run" -o "$T/ref.json" "${files[@]}" || fail "msc-run failed"
/usr/bin/python3 - "$T/ref.json" "$version" $M >"$T/want" <<'PY' || fail "cannot read msc-run's result"
import json, sys
r = json.load(open(sys.argv[1]))
print("libmsc %s, method %s: %s shapes, D %.6f" % (sys.argv[2], r["params"]["method"],
      sys.argv[3], r["distortion"]["overall"]))
for p in r["pairs"]:
    print("pair %d %d: D %.6f, %d extremities, %d samples, vertex %d -> vertex %d" % (
        p["from"], p["to"], p["distortion"], len(p["extremities"]), len(p["samples"]),
        p["samples"][0][0], p["samples"][0][1]))
PY
diff "$T/want" "$T/out" >"$T/diff" || fail "correspond's summary is not msc-run's result: $(cat "$T/diff")"
[ "$(grep -c '^pair ' "$T/out")" -eq $((M * (M - 1) / 2)) ] || fail "not one line per pair: $(cat "$T/out")"
pass "correspond: $(head -1 "$T/out")"

# 4. the umbrella header as C++: it compiles, and its functions link with C
#    names (a missing extern "C" would leave msc_version undefined).
echo '#include <msc/msc.h>' >"$T/umbrella.cc"
# shellcheck disable=SC2046
g++ -x c++ -fsyntax-only -Wall -Wextra -Werror $(pc --cflags msc) "$T/umbrella.cc" 2>"$T/cxx.err" ||
    fail "<msc/msc.h> is not valid C++: $(cat "$T/cxx.err")"
cat >"$T/version.cc" <<'CC'
#include <cstdio>
#include <msc/msc.h>
int main() { std::printf("%s\n", msc_version()); return MSC_VERSION_NUMBER < 0; }
CC
# shellcheck disable=SC2086
g++ -o "$T/version" "$T/version.cc" $flags 2>"$T/cxx.err" || fail "a C++ caller does not link: $(cat "$T/cxx.err")"
[ "$("$T/version")" = "$version" ] || fail "msc_version() from C++: $("$T/version")"
pass "<msc/msc.h> compiles and links as C++"
