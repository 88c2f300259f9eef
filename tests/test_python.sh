#!/usr/bin/env bash
# The Python package msc (client/python, built into build/python) against a
# real mscd: the README example end to end (uploads only what the daemon
# lacks, wait, fetch, sample maps, vertex maps and transfer), refused meshes,
# bad parameters, failed and cancelled jobs, an unreachable server, tokens,
# and answers that break the protocol (tests/python/check_client.py).
. "$(dirname "$0")/mscd_lib.sh"

# Debian's python3: the one python3-protobuf and python3-numpy install into.
PY=/usr/bin/python3
CHECKS="$(dirname "$0")/python/check_client.py"
[ -x "$PY" ] || fail "$PY is missing: apt-get install python3 python3-protobuf python3-numpy"
"$PY" -c 'import google.protobuf, numpy' 2>/dev/null ||
    fail "$PY lacks protobuf or numpy: apt-get install python3-protobuf python3-numpy"
[ -f "$B/python/msc/msc_pb2.py" ] && [ -f "$B/python/msc/__init__.py" ] ||
    fail "$B/python/msc is not built: run make"
unset MSC_SERVER MSC_TOKEN_FILE
py() {
    PYTHONPATH="$B/python" PYTHONDONTWRITEBYTECODE=1 timeout 300 "$PY" "$CHECKS" "$@"
}

synth "$T/meshes" 3 1500 21
start_mscd data --workers 2
py main "$SERVER" "$T/meshes" "$T" "$MSCD_LOG" || fail "the Python client checks failed (above)"
pass "msc (Python) against mscd: example, refusals, failures, hostile answers"

# Python's registration and msc-client's registered PLYs: the same figures
job=$("$PY" -c 'import numpy, sys; print(numpy.load(sys.argv[1])["job"])' "$T/registration.npz")
client fetch "$job" --format registered -o "$T/reg" 2>"$T/reg.err" ||
    fail "fetch --format registered: $(cat "$T/reg.err")"
(cd "$(dirname "$0")" && "$PY" - "$T/registration.npz" "$T/reg" <<'EOF'
import glob, sys
import numpy as np
from registered_check import read_registered
g = np.load(sys.argv[1])
files = sorted(glob.glob(sys.argv[2] + "/*.ply"))
assert len(files) == len(g["vertices"]), files
for k, f in enumerate(files):
    v, t = read_registered(f)
    x = np.stack([v["x"], v["y"], v["z"]], 1)
    assert np.array_equal(x, g["vertices"][k].astype(np.float32)), "shape %d: vertices" % k
    assert np.allclose(v["s"], g["stretch"][k], rtol=1e-5, atol=1e-6), "shape %d: stretch" % k
    assert np.array_equal(t["i"], g["faces"]), "shape %d: faces" % k
    assert np.array_equal(t["folded"], g["folded"][k]), "shape %d: folds" % k
EOF
) || fail "Python's registration and msc-client's registered PLYs differ (above)"
# Result.write_registered writes those files: the same names, the same
# bytes but for stretch's last bits (numpy sums in its own order)
PYTHONPATH="$B/python" "$PY" - "$SERVER" "$job" "$T/reg" "$T/pyreg" <<'EOF' ||
import os, sys
import numpy as np
import msc
server, job, cdir, pydir = sys.argv[1:]
with msc.connect(server) as c:
    paths = c.fetch(job).write_registered(pydir)
assert sorted(map(os.path.basename, paths)) == sorted(os.listdir(cdir)), (paths, os.listdir(cdir))
for p in paths:
    a, b = open(p, "rb").read(), open(os.path.join(cdir, os.path.basename(p)), "rb").read()
    end = a.index(b"end_header\n") + 11
    assert a[:end] == b[:end] and len(a) == len(b), "%s: header or size" % p
    nv = int(a[:end].split(b"element vertex ")[1].split()[0])
    va = np.frombuffer(a, "<f4", 4 * nv, end).reshape(nv, 4)
    vb = np.frombuffer(b, "<f4", 4 * nv, end).reshape(nv, 4)
    assert np.array_equal(va[:, :3], vb[:, :3]), "%s: positions" % p
    assert np.allclose(va[:, 3], vb[:, 3], rtol=1e-6, atol=1e-7), "%s: stretch" % p
    assert a[end + 16 * nv:] == b[end + 16 * nv:], "%s: faces and folds" % p
EOF
    fail "Result.write_registered and msc-client's files differ (above)"
pass "Python's registration and Result.write_registered equal msc-client's --format registered (names, vertices, faces, stretch, folds)"

printf 'py-secret-token\n' >"$T/token"
start_mscd tokened --token-file "$T/token"
py token "$SERVER" "$T/token" "$T" || fail "the Python client's token checks failed (above)"
pass "msc (Python) with a token-protected mscd"
