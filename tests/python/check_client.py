"""Checks of the Python package msc, for tests/test_python.sh (run with
PYTHONPATH=build/python against a real mscd). Prints "ok: ..." per check,
"skip: ..." for what the daemon cannot do yet; exits non-zero at the first
failed check.

usage: check_client.py main SERVER MESH_DIR TMP_DIR MSCD_LOG
       check_client.py token SERVER TOKEN_FILE TMP_DIR
"""
import glob
import math
import os
import signal
import socket
import struct
import sys
import threading

import numpy as np

import msc
from msc import msc_pb2 as pb


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)


def raises(cls, fn, *args, **kwargs):
    """The exception of class cls that fn(*args, **kwargs) raises."""
    try:
        fn(*args, **kwargs)
    except cls as e:
        return e
    except Exception as e:
        sys.exit("FAIL: %s(%s) raised %s (%s), not %s"
                 % (fn.__name__, args, type(e).__name__, e, cls.__name__))
    sys.exit("FAIL: %s(%s) raised nothing, expected %s" % (fn.__name__, args, cls.__name__))


def ok(what):
    print("ok: " + what, flush=True)


def stored_meshes(log):
    with open(log) as f:
        return sum("stored mesh" in line for line in f)


# ---- the example of the README, end to end ----

def example(server, files, log):
    os.environ["MSC_SERVER"] = server  # connect() without an address uses it
    with msc.connect() as c:
        job = c.submit(files, samples=100, name="python")
        check(c.uploaded == files, "first submit uploaded %s" % c.uploaded)
        check(stored_meshes(log) == len(files), "the daemon did not store every mesh")
        seen = []
        st = c.wait(job, progress=seen.append)
        check(st.state == "done" and seen and seen[-1].state == "done",
              "wait: %s, progress %s" % (st, seen))
        check(all(isinstance(s, msc.Status) and str(s).startswith(job) for s in seen),
              "progress gets Status objects that print as a short line: %s" % seen)
        ok("submit uploaded %d meshes, wait reported %s" % (len(files), [str(s) for s in seen]))

        job2 = c.submit(files, samples=100)
        check(job2 != job and c.uploaded == [], "second submit uploaded %s" % c.uploaded)
        c.wait(job2)
        check(stored_meshes(log) == len(files), "the daemon stored meshes twice")
        check(c.status(job2).profiles_hit == len(files), "second job: no cache hits")
        ok("second submit %s uploaded nothing and hit the profile cache" % job2)

        r = c.fetch(job)
        M, V = len(files), [s.vertices for s in r.shapes]
        check(len(r.shapes) == M and r.name == "python" and
              [s.name for s in r.shapes] == [os.path.basename(f) for f in files],
              "shapes: %s" % [s.name for s in r.shapes])
        check(r.params["samples"] == 100 and r.params["method"] == "sync", "params %s" % r.params)
        check(r.orientation_weight in (0.1, 0.05), "orientation weight %r" % r.orientation_weight)
        # the universe form: every pair's samples map is what it says
        u = r.universe
        check(u is not None and u.shape == (M, 100) and r.universe_extremities.shape[0] == M,
              "universe %r" % (None if u is None else u.shape,))
        for k in range(M):
            for l in range(M):
                if k != l:
                    inv = np.argsort(u[l])  # universe point -> sample of l
                    want = r.shapes[l].samples[inv[u[k]]]
                    check(np.array_equal(r.samples(k, l)[:, 1], want),
                          "pair %d -> %d differs from the universe's" % (k, l))
        ok("universe form: %d shapes x %d samples, every pair as it says" % u.shape)

        # what msc-client does besides: list, stats, delete, job objects, reprs
        listed = c.list()
        check([s.job_id for s in listed][:2] == [job2, job] and all(s.state == "done" for s in listed[:2]),
              "list: %s" % listed)
        check(c.list(limit=1)[0].job_id == job2, "list limit=1: %s" % c.list(limit=1))
        raises(msc.InvalidArgument, c.list, 0)
        st = c.stats()
        check(st["jobs_done"] >= 2 and st["meshes"] >= M and st["server"].startswith("mscd ") and
              st["worker_stats"] == [], "stats: %s" % st)
        check(c.status(r).job_id == job and c.status(listed[0]).job_id == job2,
              "a Result or Status as the job")
        check(repr(c).startswith("<msc.Client %s, mscd " % c.address) and repr(c).endswith("open>") and
              repr(r).startswith("<msc.Result %s: %d shapes, 100 samples, D=" % (job, M)),
              "reprs: %r %r" % (c, r))
        c.delete(listed[0])
        raises(msc.NotFound, c.status, job2)
        check([s.job_id for s in c.list()][:1] == [job], "list after delete: %s" % c.list())
        ok("list, stats, delete of a Status, status of a Result; %r, %r" % (c, r))
        check(len(r.pairs) == M * (M - 1) // 2 and
              all(math.isfinite(p.distortion) for p in r.pairs) and
              r.pair(1, 0) == r.pairs[0] and r.pair(0, 1).l == 1,
              "pairs: %s" % r.pairs)
        for k in range(M):
            for l in range(M):
                if k == l:
                    continue
                s = r.samples(k, l)
                check(s.shape == (100, 2) and s.dtype.kind == "i", "samples(%d, %d) %s" % (k, l, s.shape))
                check(0 <= s.min() and s[:, 0].max() < V[k] and s[:, 1].max() < V[l],
                      "samples(%d, %d) out of range" % (k, l))
                check(np.array_equal(s[:, 0], r.shapes[k].samples),
                      "samples(%d, %d): row i is not sample i of shape %d" % (k, l, k))
                check(r.extremities(k, l).shape == (r.params["extremities"], 2),
                      "extremities(%d, %d)" % (k, l))
        fwd, back = r.samples(0, 1), r.samples(1, 0)
        check(set(map(tuple, fwd)) == set(map(tuple, back[:, ::-1])), "samples(1, 0) is not the reverse")
        # Consistency (README "Output"): 0 -> 1 -> 2 is 0 -> 2, sample for sample.
        m01, m12, m02 = (dict(map(tuple, r.samples(k, l))) for k, l in ((0, 1), (1, 2), (0, 2)))
        check(all(m12[m01[v]] == m02[v] for v in m01), "the maps are not consistent")
        ok("fetch %s: %d shapes, samples maps (N-hat, 2), in range, reversible, consistent"
           % (job, M))

        for bad in ((0, 0), (0, M), (-1, 1)):
            raises(msc.InvalidArgument, r.samples, *bad)
        ok("samples of a shape with itself or beyond the collection: msc.InvalidArgument")

        try:
            vm = r.vertex_map(0, 1)
        except msc.BadRequest as e:
            print("skip: vertex_map and transfer: this mscd answers the vertex_map request "
                  "with BAD_REQUEST (not implemented yet?): %s" % e, flush=True)
            return r
        check(vm.shape == (V[0],) and vm.dtype.kind == "i" and vm.min() >= 0 and vm.max() < V[1],
              "vertex_map(0, 1): %s entries in [%d, %d] for %d -> %d vertices"
              % (vm.shape, vm.min(), vm.max(), V[0], V[1]))
        back = r.vertex_map(1, 0)
        check(back.shape == (V[1],) and back.max() < V[0], "vertex_map(1, 0)")
        check(r.vertex_map(0, 1) is vm and not vm.flags.writeable, "vertex maps are kept, read-only")
        labels = ["left" if x % 2 else "right" for x in range(V[0])]
        moved = r.transfer(0, 1, labels)
        check(moved.shape == (V[1],) and
              all(moved[u] == labels[back[u]] for u in range(V[1])),
              "transfer(0, 1) of labels is not labels[vertex_map(1, 0)]")
        colours = np.arange(V[0] * 3, dtype=float).reshape(V[0], 3)
        check(r.transfer(0, 1, colours).shape == (V[1], 3), "transfer of per-vertex rows")
        raises(msc.InvalidArgument, r.transfer, 0, 1, labels[:-1])
        agree = np.mean(vm[r.shapes[0].samples] == r.samples(0, 1)[:, 1])
        ok("vertex_map(0, 1): %d entries below %d (%.0f%% agree with the samples map); "
           "transfer of %d labels to %d vertices" % (V[0], V[1], 100 * agree, V[0], V[1]))
        return r


def registration(r, tmp):
    """registered(): every shape on the reference's vertices at their
    images; the reference by default the shape of least total distortion;
    the arrays kept in TMP/registration.npz (with the job id) for
    test_python.sh to hold against msc-client's --format registered."""
    total = [sum(p.distortion for p in r.pairs if k in (p.k, p.l)) for k in range(len(r.shapes))]
    ref = min(range(len(r.shapes)), key=lambda k: (total[k], k))
    g = r.registration()
    check(g.reference == ref == r.default_reference(),
          "default reference %d, not the shape of least total distortion %d" % (g.reference, ref))
    M, V = len(r.shapes), r.shapes[ref].vertices
    check(g.vertices.shape == (M, V, 3) and g.stretch.shape == (M, V), "registration shapes")
    check(g.folded is not None and g.folded.shape == (M, len(g.faces)), "folds known")
    for k in range(M):
        xk = r.geometry(k)[0]
        m = np.arange(V) if k == ref else r.vertex_map(ref, k)
        check(np.array_equal(g.vertices[k], xk[m]), "shape %d: a vertex not at its image" % k)
        check((g.folded[k] == 1).mean() < 0.25, "shape %d: most triangles fold" % k)
    check(np.array_equal(r.registered(), g.vertices), "registered() is registration().vertices")
    other = (ref + 1) % M
    check(r.registration(other).reference == other, "registration(%d)" % other)
    raises(msc.InvalidArgument, r.registration, M)
    np.savez(os.path.join(tmp, "registration.npz"), job=r.job_id, reference=g.reference,
             vertices=g.vertices, faces=g.faces, stretch=g.stretch, folded=g.folded)
    ok("registration on reference %d: (%d, %d, 3) vertices at their images, %d of %d "
       "triangles folded on the worst shape" % (ref, M, V, max((f == 1).sum() for f in g.folded),
                                                 len(g.faces)))


# ---- refusals and failures ----

def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


TET = "OFF\n4 4 0\n0 0 0\n%g 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"


def refusals(server, files, tmp):
    with msc.connect(server) as c:
        garbage = write(os.path.join(tmp, "garbage.ply"), "this is not a mesh\n")
        short = write(os.path.join(tmp, "short.off"), "OFF\n10 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n")
        for bad in (garbage, short):
            e = raises(msc.InvalidMesh, c.submit, [files[0], bad])
            check(isinstance(e, msc.Error) and e.code == pb.ERROR_CODE_INVALID_MESH and e.path == bad and
                  os.path.basename(bad) in str(e), "refused %s: %r (path %s)" % (bad, str(e), e.path))
            ok("invalid mesh %s: msc.InvalidMesh naming it: %s" % (os.path.basename(bad), e))
        c.ping()
        ok("the connection is still usable after a refused mesh")

        check(c.limits == {"extremities": (2, 10), "samples": (2, 2000), "keep": (1, 256)},
              "the hello's limits: %r" % c.limits)
        e = raises(msc.InvalidArgument, c.submit, files[:2], samples=1)
        check(isinstance(e, msc.Error) and "samples=1: must be 6..2000" in str(e),
              "samples=1: %s" % e)
        ok("samples=1: msc.InvalidArgument from the hello's limits, before any upload: %s" % e)
        e = raises(msc.BadRequest, c.submit, files[:2], variant="paper", method="sync")
        ok("variant paper with method sync: msc.BadRequest: %s" % e)
        e = raises(msc.InvalidArgument, c.submit, files[:2], method="nope")
        check(isinstance(e, msc.Error) and "method" in str(e), "method=nope: %s" % e)
        ok("method='nope': msc.InvalidArgument (an msc.Error): %s" % e)
        raises(msc.InvalidArgument, c.submit, files[0])
        raises(msc.InvalidArgument, c.status, "no spaces allowed")

        e = raises(msc.NotFound, c.status, "j999999")
        raises(msc.NotFound, c.fetch, "j999999")
        ok("unknown job: msc.NotFound: %s" % e)

        # Two tetrahedra upload fine, but have fewer vertices than N-hat.
        tets = [write(os.path.join(tmp, "tet%d.off" % i), TET % (i + 1)) for i in range(2)]
        job = c.submit(tets)
        e = raises(msc.JobFailed, c.wait, job)
        check(e.status.state == "failed" and "tet0.off" in str(e), "failed job: %s" % e)
        check(e.status.error_code == "invalid_mesh" and e.status.retryable is False,
              "failed job's code: %r, retryable %r" % (e.status.error_code, e.status.retryable))
        raises(msc.JobFailed, c.fetch, job)
        ok("a failing job: wait and fetch raise msc.JobFailed: %s" % e)

        # A job queued behind a running one is not ready, and can be cancelled.
        first = c.submit(files, samples=200, geodesic="dijkstra")
        queued = c.submit(files, samples=150)
        e = raises(msc.NotReady, c.fetch, queued)
        check(c.cancel(queued).state == "cancelled", "cancel")
        e = raises(msc.JobFailed, c.wait, queued)
        check(e.status.state == "cancelled" and "cancelled" in str(e), "cancelled: %s" % e)
        check(e.status.error is None and e.status.error_code == "cancelled" and
              e.status.retryable is True, "cancelled: error %r, code %r, retryable %r"
              % (e.status.error, e.status.error_code, e.status.retryable))
        c.wait(first)
        ok("fetch of a queued job: msc.NotReady; wait of a cancelled one: msc.JobFailed")

    c.close()
    raises(msc.ConnectionError, c.ping)
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    free = "127.0.0.1:%d" % s.getsockname()[1]
    s.close()  # nothing listens there now
    e = raises(msc.ConnectionError, msc.connect, free)
    check(isinstance(e, msc.Error) and isinstance(e, ConnectionError) and free in str(e),
          "unreachable: %s" % e)
    ok("unreachable server: msc.ConnectionError: %s" % e)
    raises(msc.InvalidArgument, msc.connect, "127.0.0.1:99999")


# ---- answers that break the protocol, from a fake daemon ----

def frame(resp):
    data = resp.SerializeToString()
    return struct.pack(">I", len(data)) + data


def read_frame(conn):
    head = b""
    while len(head) < 4:
        chunk = conn.recv(4 - len(head))
        if not chunk:
            return False
        head += chunk
    (n,) = struct.unpack(">I", head)
    while n:
        n -= len(conn.recv(min(n, 65536)))
    return True


def fake_mscd(answers):
    """Address of a one-connection fake daemon that answers hello, then each
    request with the next of answers (raw bytes), then closes."""
    srv = socket.create_server(("127.0.0.1", 0))
    hello = frame(pb.Response(hello=pb.HelloResponse(protocol_version=2, server="fake")))

    def run():
        conn, _ = srv.accept()
        srv.close()
        with conn:
            for a in [hello] + answers:
                if not read_frame(conn):
                    return
                conn.sendall(a)

    threading.Thread(target=run, daemon=True).start()
    return "127.0.0.1:%d" % srv.getsockname()[1]


def sphere(n, stretch):
    """A UV sphere of n rings, stretched along its axes: (V, 3), (F, 3)."""
    t = np.linspace(0, np.pi, n + 1)[1:-1]
    p = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    tt, pp = np.meshgrid(t, p, indexing="ij")
    v = np.column_stack((np.sin(tt).ravel() * np.cos(pp).ravel(),
                         np.sin(tt).ravel() * np.sin(pp).ravel(), np.cos(tt).ravel()))
    v = np.vstack(([0, 0, 1], v, [0, 0, -1])) * stretch
    ring = lambda r, j: 1 + r * 2 * n + j % (2 * n)  # noqa: E731
    f = [(0, ring(0, j), ring(0, j + 1)) for j in range(2 * n)]
    for r in range(n - 2):
        for j in range(2 * n):
            f += [(ring(r, j), ring(r + 1, j), ring(r + 1, j + 1)),
                  (ring(r, j), ring(r + 1, j + 1), ring(r, j + 1))]
    last = len(v) - 1
    f += [(last, ring(n - 2, j + 1), ring(n - 2, j)) for j in range(2 * n)]
    return v, np.array(f)


class FakeTrimesh:
    """What submit reads of a trimesh.Trimesh."""
    def __init__(self, vertices, faces, file_name):
        self.vertices, self.faces = vertices, faces
        self.metadata = {"file_name": file_name}


def arrays(server):
    """Meshes as numpy arrays and as a trimesh-like object, uploaded as
    binary PLY made in memory; the same arrays again upload nothing."""
    meshes = [sphere(14, s) for s in ((1, 1, 1.6), (1.1, 1, 1.5), (1, 1.2, 1.7))]
    items = [meshes[0], FakeTrimesh(*meshes[1], file_name="b.ply"), list(meshes[2])]
    with msc.connect(server) as c:
        job = c.submit(items, samples=30)
        check(c.uploaded == ["mesh_000.ply", "b.ply", "mesh_002.ply"],
              "uploaded %s" % c.uploaded)
        c.wait(job)
        r = c.fetch(job)
        check([s.name for s in r.shapes] == c.uploaded, "names %s" % [s.name for s in r.shapes])
        check(all(s.n_vertices == len(m[0]) and s.n_faces == len(m[1])
                  for s, m in zip(r.shapes, meshes)), "counts %s" % (r.shapes,))
        job2 = c.submit(items, samples=30)
        check(c.uploaded == [], "the same arrays uploaded again: %s" % c.uploaded)
        c.wait(job2)
        bad = (meshes[0][0], meshes[0][1] + len(meshes[0][0]))
        e = raises(msc.InvalidArgument, c.submit, [meshes[0], bad])
        check("mesh 1" in str(e) and "names vertex" in str(e), "bad faces: %s" % e)
        e = raises(msc.InvalidArgument, c.submit, [meshes[0], (meshes[0][0][:, :2], meshes[0][1])])
        check("(V, 3)" in str(e), "bad vertices: %s" % e)
    ok("meshes as arrays and a trimesh-like object: job %s, %d shapes of %d vertices; "
       "again: nothing uploaded; bad arrays: %s" % (job, len(meshes), len(meshes[0][0]), e))


def interrupted():
    """Ctrl-C while a request waits for its answer (here SIGALRM raising
    KeyboardInterrupt while the fake daemon holds a status): the client
    drops that connection and answers the next call on a new one, instead
    of reading the stale answer."""
    srv = socket.create_server(("127.0.0.1", 0))
    hello = frame(pb.Response(hello=pb.HelloResponse(protocol_version=2, server="fake")))
    done = pb.JobStatus(job_id="j2", state=pb.JOB_STATE_DONE)
    stale = frame(pb.Response(status=pb.StatusResponse(job=pb.JobStatus(
        job_id="j2", state=pb.JOB_STATE_RUNNING))))
    seen = []

    def run():
        with srv:
            a, _ = srv.accept()          # the first connection: its status
            with a:                      # is held until the client gives up
                read_frame(a)
                a.sendall(hello)
                read_frame(a)
                seen.append("held")
                b, _ = srv.accept()      # the client came back
                with b:
                    for answer in (hello, frame(pb.Response(status=pb.StatusResponse(job=done))),
                                   frame(pb.Response(ping=pb.PingResponse()))):
                        if not read_frame(b):
                            return
                        b.sendall(answer)
                try:
                    a.sendall(stale)     # too late: nobody reads it
                except OSError:
                    pass

    threading.Thread(target=run, daemon=True).start()
    c = msc.Client("127.0.0.1:%d" % srv.getsockname()[1], timeout=10)

    def stop(signum, frm):
        raise KeyboardInterrupt
    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    try:
        raises(KeyboardInterrupt, c.status, "j2")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    check(seen == ["held"], "the fake daemon did not hold the status: %s" % seen)
    st = c.status("j2")
    check(st.state == "done", "after Ctrl-C, status says %s" % st)
    c.ping()
    c.close()
    ok("Ctrl-C while a status was held: the next status and ping are answered, "
       "on a new connection")


def hostile(r):
    fetched = frame(pb.Response(fetch=pb.FetchResponse(result=r.raw)))
    V0, V1 = r.shapes[0].vertices, r.shapes[1].vertices

    def vmap(vertices):
        return frame(pb.Response(vertex_map=pb.VertexMapResponse(vertices=vertices)))

    for what, vertices in (("short", [0] * (V0 - 1)), ("out of range", [V1] * V0)):
        c = msc.connect(fake_mscd([fetched, vmap(vertices)]))
        e = raises(msc.ProtocolError, c.fetch(r.job_id).vertex_map, 0, 1)
        ok("a vertex map %s: msc.ProtocolError: %s" % (what, e))
        c.close()

    other = pb.JobStatus(job_id="j1", state=pb.JOB_STATE_DONE)
    bad_status = (
        ("garbage bytes", struct.pack(">I", 3) + b"\xff\xff\xff", msc.ProtocolError),
        ("a 1 GiB frame", struct.pack(">I", 1 << 30), msc.ConnectionError),
        ("half a frame", struct.pack(">I", 100) + b"\x00", msc.ConnectionError),
        ("the wrong body", frame(pb.Response(ping=pb.PingResponse())), msc.ProtocolError),
        ("another job's status", frame(pb.Response(status=pb.StatusResponse(job=other))),
         msc.ProtocolError),
    )
    for what, answer, cls in bad_status:
        c = msc.connect(fake_mscd([answer]))
        e = raises(cls, c.status, "j2")
        raises(msc.ConnectionError, c.ping)  # closed after a broken answer
        ok("status answered with %s: %s: %s" % (what, cls.__name__, e))

    def corrupt(change):
        bad = pb.Result()
        bad.CopyFrom(r.raw)
        change(bad)
        return raises(msc.ProtocolError, msc.Result, bad)

    nh = r.params["samples"]
    cases = {
        "sample vertex id past the mesh": lambda b: b.shapes[0].samples.__setitem__(0, b.shapes[0].vertices),
        "pair map not a permutation": lambda b: b.pairs[0].samples.__setitem__(0, b.pairs[0].samples[1]),
        "sample index past N-hat": lambda b: b.pairs[1].samples.__setitem__(0, nh),
        "pairs out of order": lambda b: b.pairs[0].__setattr__("to", 2),
        "a path map missing": lambda b: b.path.pop(),
        "N-hat not the samples' count": lambda b: b.params.__setattr__("samples", nh + 1),
        "orientation above 1": lambda b: b.pairs[0].__setattr__("orientation", 1.5),
        "non-finite distortion": lambda b: b.__setattr__("distortion", float("nan")),
        "shape index": lambda b: b.shapes[1].__setattr__("index", 0),
        "a universe not the pairs'": lambda b: b.shapes[1].universe_samples.__setitem__(
            slice(0, 2), list(reversed(b.shapes[1].universe_samples[0:2]))),
    }
    for what, change in cases.items():
        corrupt(change)
    c = msc.connect(fake_mscd([frame(pb.Response(fetch=pb.FetchResponse(result=r.raw)))]))
    raises(msc.ProtocolError, c.fetch, "j-other")
    ok("results with %s: msc.ProtocolError" % ", ".join(cases))


def main_checks(server, mesh_dir, tmp, log):
    files = sorted(glob.glob(os.path.join(mesh_dir, "*.ply")))
    check(len(files) >= 3, "need 3 meshes in %s" % mesh_dir)
    r = example(server, files, log)
    check(r._client.closed, "the example's client is still open")
    vm = r.vertex_map(1, 2)  # its `with` block has closed the client
    check(len(vm) == r.shapes[1].vertices and vm.max() < r.shapes[2].vertices,
          "vertex_map(1, 2) after the with block: %d entries" % len(vm))
    ok("vertex_map after the client's with block: on a connection of its own")
    registration(r, tmp)
    refusals(server, files, tmp)
    arrays(server)
    interrupted()
    hostile(r)


def token_checks(server, token_file, tmp):
    wrong = write(os.path.join(tmp, "wrong.token"), "not-the-token\n")
    e = raises(msc.Unauthenticated, msc.connect, server, token_file=wrong)
    ok("wrong token: msc.Unauthenticated: %s" % e)
    raises(msc.Unauthenticated, msc.connect, server)
    with msc.connect(server, token_file=token_file) as c:
        c.ping()
    os.environ["MSC_TOKEN_FILE"] = token_file
    with msc.connect(server) as c:
        c.ping()
    ok("the right token, from token_file= and from MSC_TOKEN_FILE")


if __name__ == "__main__":
    scenario, args = sys.argv[1], sys.argv[2:]
    {"main": main_checks, "token": token_checks}[scenario](*args)
