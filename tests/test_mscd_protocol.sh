#!/usr/bin/env bash
# Protocol version 2 (issue 8, item 7) against a real mscd: the hello
# announces the limits mscd was started with; a version 1 hello is told to
# upgrade; a failed job's status carries its code and whether resubmitting
# can help, a cancelled one no error text; a PLY named x.obj is read by its
# bytes, through msc-client and on the wire (tests/mscd_wire.py); STL,
# binary and ASCII, is read as the surface it lists.
. "$(dirname "$0")/mscd_lib.sh"
WIRE="$(dirname "$0")/mscd_wire.py"

synth "$T/c" 3 1500 13
meshes=("$T"/c/*.ply)

# 1. the hello's limits are mscd's options (and the fixed ones its code's)
opts=(max-frame=50000000 max-vertices=40000 max-shapes=30 idle-timeout=120
      hello-timeout=7 frame-timeout=9 frame-min-rate=100000)
args=()
for o in "${opts[@]}"; do args+=("--${o%%=*}" "${o#*=}"); done
start_mscd data "${args[@]}"
python3 "$WIRE" hello "$SERVER" "${opts[@]}" >"$T/hello.out" ||
    fail "hello: $(grep FAIL "$T/hello.out")"
pass "hello announces the limits; versions 1 and none refused: $(grep -c '^ok' "$T/hello.out") checks"
grep -q "upgrade the client" "$T/hello.out" || fail "no upgrade advice: $(cat "$T/hello.out")"

# the client checks parameters against the announced limits (here the
# shapes limit, which differs from the client's own), before any upload
seq_files=()
for i in $(seq 31); do seq_files+=("${meshes[0]}"); done
rc=0
client submit "${seq_files[@]}" >/dev/null 2>"$T/many.err" || rc=$?
[ $rc -eq 2 ] && grep -q "at most 30 shapes" "$T/many.err" ||
    fail "31 shapes on a --max-shapes 30 server: exit $rc: $(cat "$T/many.err")"
! grep -q "stored mesh" "$MSCD_LOG" || fail "something was uploaded before the refusal"
pass "msc-client checks against the announced limits: $(head -n 1 "$T/many.err")"

# 2. a PLY named x.obj is read by its bytes, through msc-client too
cp "${meshes[0]}" "$T/x.obj"
job=$(client submit --samples 20 --wait "$T/x.obj" "${meshes[1]}" 2>"$T/sniff.err") ||
    fail "a PLY named x.obj: $(cat "$T/sniff.err")"
client fetch "$job" -o "$T/sniff.json" || fail "fetch of the x.obj job"
job2=$(client submit --samples 20 --wait "${meshes[0]}" "${meshes[1]}" 2>"$T/plain.err") ||
    fail "the same meshes by their own names: $(cat "$T/plain.err")"
client fetch "$job2" -o "$T/plain.json" || fail "fetch"
python3 - "$T/sniff.json" "$T/plain.json" <<'EOF' || fail "the x.obj job's maps differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["pairs"] == b["pairs"] and a["path"] == b["path"], "maps differ"
EOF
python3 "$WIRE" sniff "$SERVER" "${meshes[2]}" >"$T/sniff.out" ||
    fail "sniff on the wire: $(grep FAIL "$T/sniff.out")"
pass "a PLY named x.obj is read by its bytes; the maps are those of x.ply"

# 2b. the same two meshes as binary and as ASCII STL (corners, not shared
# vertices): read back as the same surfaces, vertex and face counts kept
python3 - "${meshes[0]}" "$T/a.stl" binary "${meshes[1]}" "$T/b.stl" ascii <<'EOF' ||
import struct, sys
def read_ply(path):  # msc-synth's binary PLY: float x y z, uchar-int triangles
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    head = data[:end].decode().split("\n")
    nv = int([h for h in head if h.startswith("element vertex")][0].split()[2])
    nf = int([h for h in head if h.startswith("element face")][0].split()[2])
    v = [struct.unpack_from("<3f", data, end + 12 * i) for i in range(nv)]
    at = end + 12 * nv
    f = [struct.unpack_from("<3i", data, at + 13 * i + 1) for i in range(nf)]
    return v, f
for src, dst, kind in zip(sys.argv[1::3], sys.argv[2::3], sys.argv[3::3]):
    v, f = read_ply(src)
    if kind == "binary":
        out = b"solid from msc-synth".ljust(80, b" ") + struct.pack("<I", len(f))
        out += b"".join(struct.pack("<12f", 0, 0, 0, *v[a], *v[b], *v[c]) + b"\0\0"
                        for a, b, c in f)
        open(dst, "wb").write(out)
    else:
        with open(dst, "w") as o:
            o.write("solid from msc-synth\n")
            for t in f:
                o.write("facet normal 0 0 0\n outer loop\n")
                o.write("".join("  vertex %r %r %r\n" % v[i] for i in t))
                o.write(" endloop\nendfacet\n")
            o.write("endsolid\n")
EOF
    fail "writing the STL files"
job=$(client submit --samples 20 --wait "$T/a.stl" "$T/b.stl" 2>"$T/stl.err") ||
    fail "binary and ASCII STL: $(cat "$T/stl.err")"
client fetch "$job" -o "$T/stl.json" || fail "fetch of the STL job"
python3 - "$T/plain.json" "$T/stl.json" <<'EOF' || fail "the STL shapes differ from the PLY ones"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for s, t in zip(a["shapes"], b["shapes"]):
    assert (s["vertices"], s["faces"]) == (t["vertices"], t["faces"]), (s, t)
EOF
pass "binary and ASCII STL: $(job_field "$T/stl.json" '[s["vertices"] for s in r["shapes"]]') vertices, as their PLY files"

# 3. a failed job: code and retryable in its status; a cancelled one: none
# of the error text, its own code
tet() { printf 'OFF\n4 4 0\n0 0 0\n%s 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' "$1"; }
tet 1 >"$T/tet0.off"
tet 2 >"$T/tet1.off"
rc=0
failed=$(client submit --wait "$T/tet0.off" "$T/tet1.off" 2>"$T/failed.err") || rc=$?
[ $rc -ne 0 ] && [ -n "$failed" ] || fail "tetrahedra with N-hat 50: exit $rc"
grep -q "invalid_mesh; submitting it again fails the same way" "$T/failed.err" ||
    fail "the failure does not give its code: $(cat "$T/failed.err")"
client status "$failed" >"$T/failed.status" || fail "status of the failed job"
grep -q "^error_code invalid_mesh" "$T/failed.status" && grep -q "^retryable  no" "$T/failed.status" ||
    fail "status of the failed job: $(cat "$T/failed.status")"

running=$(client submit --samples 200 "${meshes[@]}") || fail "a long job"
queued=$(client submit --samples 150 "${meshes[@]}") || fail "a queued job"
client cancel "$queued" >/dev/null || fail "cancel"
client status "$queued" >"$T/cancelled.status" || fail "status of the cancelled job"
grep -q "^state      cancelled" "$T/cancelled.status" || fail "not cancelled: $(cat "$T/cancelled.status")"
! grep -q "^error " "$T/cancelled.status" || fail "a cancelled job shows an error: $(cat "$T/cancelled.status")"
grep -q "^error_code cancelled" "$T/cancelled.status" && grep -q "^retryable  yes" "$T/cancelled.status" ||
    fail "status of the cancelled job: $(cat "$T/cancelled.status")"
python3 "$WIRE" jobs "$SERVER" "$failed" "$queued" >"$T/jobs.out" ||
    fail "job statuses on the wire: $(grep FAIL "$T/jobs.out")"
pass "failed: invalid_mesh, not retryable; cancelled: no error text, retryable"
client cancel "$running" >/dev/null || fail "cancel the long job"
stop_mscd
