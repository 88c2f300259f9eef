#!/usr/bin/env bash
# Odd input is accepted and said (issue 21), with a real mscd: a mesh with
# a vertex in no triangle, an edge of three triangles and a repeated
# triangle, and a file given twice. msc-client warns on stderr at submit
# (again when the meshes are already stored), the result keeps each
# shape's warnings (JSON "warnings"; absent for a clean shape), and the
# Python package warns with msc.MeshWarning and keeps them in
# Result.shapes[k].warnings.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/c" 2 1000 3
# shape_001 with one vertex in no triangle, one new vertex whose triangle
# sits on an existing edge (three triangles there), and a repeated triangle
python3 - "$T/c/shape_001.ply" "$T/odd.ply" <<'EOF' || fail "writing odd.ply"
import struct, sys
data = open(sys.argv[1], "rb").read()
end = data.index(b"end_header\n") + len(b"end_header\n")
head = data[:end].decode().split("\n")
nv = int([h for h in head if h.startswith("element vertex")][0].split()[2])
nf = int([h for h in head if h.startswith("element face")][0].split()[2])
v = [struct.unpack_from("<3f", data, end + 12 * i) for i in range(nv)]
f = [struct.unpack_from("<3i", data, end + 12 * nv + 13 * i + 1) for i in range(nf)]
a, b, c = f[0]
fin = tuple(x + 0.01 for x in v[c])
v += [(9.0, 9.0, 9.0), fin]            # nv: isolated; nv + 1: the fin's tip
f += [(b, a, nv + 1), f[5]]            # a third triangle on edge a-b; f[5] again
with open(sys.argv[2], "w") as o:
    o.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
            "end_header\n" % (len(v), len(f)))
    o.writelines("%r %r %r\n" % p for p in v)
    o.writelines("3 %d %d %d\n" % t for t in f)
EOF
clean="$T/c/shape_000.ply"

start_mscd data
expect_warnings() { # expect_warnings STDERR-FILE
    for w in "shape 1 (odd.ply): 1 vertex is in no triangle" \
             "shape 1 (odd.ply): 1 edge is shared by 3 or more triangles" \
             "shape 1 (odd.ply): 1 triangle repeats the 3 vertices of an earlier one" \
             "shape 2 (shape_000.ply): the same file as shape 0 (shape_000.ply)"; do
        grep -qF "msc-client: warning: $w" "$1" || fail "no warning '$w' in: $(cat "$1")"
    done
    [ "$(grep -c 'msc-client: warning:' "$1")" -eq 4 ] || fail "not 4 warnings: $(cat "$1")"
}
job=$(client submit --samples 20 --wait "$clean" "$T/odd.ply" "$clean" 2>"$T/first.err") ||
    fail "the odd collection: $(cat "$T/first.err")"
expect_warnings "$T/first.err"
pass "odd input accepted and said at submit: $(grep -c 'warning:' "$T/first.err") warnings"

client fetch "$job" -o "$T/r.json" || fail "fetch"
python3 - "$T/r.json" <<'EOF' || fail "the result's warnings"
import json, sys
s = json.load(open(sys.argv[1]))["shapes"]
assert "warnings" not in s[0], s[0].get("warnings")
assert len(s[1]["warnings"]) == 3 and len(s[2]["warnings"]) == 1, (s[1], s[2])
assert s[1]["warnings"][0].startswith("1 edge is shared"), s[1]["warnings"]
assert s[2]["warnings"][0].startswith("the same file as shape 0"), s[2]["warnings"]
EOF
pass "the result keeps each shape's warnings (JSON), none for the clean one"

# stored already: nothing uploaded, the same warnings
client submit --samples 20 "$clean" "$T/odd.ply" "$clean" >/dev/null 2>"$T/again.err" ||
    fail "the same collection again: $(cat "$T/again.err")"
! grep -q "uploaded" "$T/again.err" || fail "uploaded again: $(cat "$T/again.err")"
expect_warnings "$T/again.err"
pass "a collection of stored meshes is warned about the same way"

PYTHONPATH="$B/python" /usr/bin/python3 - "$SERVER" "$clean" "$T/odd.ply" <<'EOF' ||
import sys, warnings
import msc
server, clean, odd = sys.argv[1:]
with msc.Client(server) as c:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        job = c.submit([odd, clean], samples=20)
    got = [str(w.message) for w in caught if issubclass(w.category, msc.MeshWarning)]
    assert len(got) == 3 and all(g.startswith("shape 0 (odd.ply): ") for g in got), got
    assert c.warnings == got, c.warnings
    c.wait(job)
    r = c.fetch(job)
    assert len(r.shapes[0].warnings) == 3 and r.shapes[1].warnings == (), r.shapes
EOF
    fail "Python: MeshWarning and Result.shapes[k].warnings"
pass "Python: msc.MeshWarning at submit, Result.shapes[k].warnings"
stop_mscd
