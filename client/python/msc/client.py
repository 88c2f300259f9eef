"""The requests of the msc protocol (proto/README.md): hello on connect,
then one method per request. Each sends one Request, reads one Response and
checks it before anything in it is used.
"""
import copy
import hashlib
import os
import time
import warnings

from google.protobuf.message import DecodeError

from . import msc_pb2 as pb
from ._version import __version__
from .meshes import as_ply, is_mesh
from .errors import (Error, InvalidArgument, JobFailed, LimitExceeded, MeshWarning, ProtocolError,
                     from_server, sanitize)
from .result import Result
from .status import Status, enum_prefix, job_id_ok
from .wire import DEFAULT_PORT, IO_TIMEOUT, MAX_FRAME, Connection

DEFAULT_SERVER = "127.0.0.1:%d" % DEFAULT_PORT
CLIENT_NAME = "msc-python " + __version__
PROTOCOL_VERSION = pb.WIRE_PROTOCOL_VERSION
# MAX_FRAME (wire.py): the server's default, until hello says otherwise
TOKEN_MAX = 4096               # mscd's longest token
# submit's keyword arguments naming enum values, and their enums.
ENUM_PARAMS = {"method": pb.Method, "variant": pb.Variant, "geodesic": pb.Geodesic}
# Headroom for the protobuf fields around a put_mesh's bytes.
PUT_MESH_OVERHEAD = 1024
# A long poll's wait: a stop (Ctrl-C) waits for the answer, so not longer.
LONG_POLL_MS = 1000


def _env(name):
    v = os.environ.get(name)
    return v if v else None


def read_token(path):
    """The token file's contents without trailing whitespace, as mscd reads it."""
    with open(path, "rb") as f:
        data = f.read(TOKEN_MAX + 65)
    token = data.rstrip(b" \t\r\n")
    if len(token) > TOKEN_MAX:
        raise InvalidArgument("token file %s: the token is over %d bytes" % (path, TOKEN_MAX))
    if any(c in token for c in b" \t\r\n"):
        # mscd's tokens never hold whitespace (its file's lines are NAME TOKEN)
        raise InvalidArgument("token file %s: holds more than one word; a client's token "
                              "file holds its token alone (from a line NAME TOKEN of "
                              "mscd's token file, only the TOKEN)" % path)
    try:
        return token.decode("utf-8")
    except UnicodeDecodeError:
        raise InvalidArgument("token file %s: not UTF-8 text" % path) from None


def _sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.digest()


def _job_arg(job):
    """A job id, given as one or as what carries one (a Status, a Result)."""
    job = getattr(job, "job_id", job)
    if not job_id_ok(job):
        raise InvalidArgument("%r is not a job id (1 to 64 letters, digits, '_' "
                              "or '-')" % (job,))
    return job


def _params(kwargs):
    """msc.Params from submit's keyword arguments; None leaves a field unset
    (the daemon's default, e.g. method dp for variant paper)."""
    p = pb.Params()
    for key, value in kwargs.items():
        if value is None:
            continue
        if key in ENUM_PARAMS:
            enum = ENUM_PARAMS[key]
            prefix = enum_prefix(enum)
            names = [n[len(prefix):].lower() for n in enum.keys()]
            if not isinstance(value, str) or value.lower() not in names:
                raise InvalidArgument("%s=%r: must be one of %s" % (key, value, ", ".join(names)))
            setattr(p, key, enum.Value(prefix + value.upper()))
        else:
            if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**32:
                raise InvalidArgument("%s=%r: must be a non-negative integer" % (key, value))
            setattr(p, key, value)  # the daemon checks the range and names it
    return p


class Client:
    """One connection to mscd; see msc.connect. Usable as a context manager."""

    def __init__(self, address=None, token_file=None, timeout=IO_TIMEOUT):
        address = address or _env("MSC_SERVER") or DEFAULT_SERVER
        token_file = token_file or _env("MSC_TOKEN_FILE")
        self._token = read_token(token_file) if token_file else None
        self._timeout = timeout
        self._interrupted = False  # a request was cut off part-way
        self.address = address
        self.uploaded = []  # the paths the last submit uploaded
        self.warnings = []  # the last submit's MeshWarning sentences
        self._open()

    def _open(self):
        """Connects and says hello (at connect, and again after a request
        was interrupted part-way)."""
        try:
            self._conn = Connection(self.address, io_timeout=self._timeout)
        except ValueError:
            raise InvalidArgument("bad server address '%s': expected HOST:PORT with a "
                                  "port from 1 to 65535" % self.address) from None
        self.max_frame = MAX_FRAME
        try:
            hello = pb.HelloRequest(protocol_version=PROTOCOL_VERSION, client=CLIENT_NAME)
            if self._token is not None:
                hello.token = self._token
            h = self._call("hello", hello)
            if h.protocol_version != PROTOCOL_VERSION:
                self._bad("hello", "it speaks protocol %d, this client %d"
                          % (h.protocol_version, PROTOCOL_VERSION))
        except BaseException:
            self.close()
            raise
        self.server = sanitize(h.server)
        if h.HasField("max_frame") and h.max_frame > 0:
            self.max_frame = h.max_frame
        self.max_vertices = h.max_vertices if h.HasField("max_vertices") else None
        self.max_shapes = h.max_shapes if h.HasField("max_shapes") else None
        # (min, max) of each parameter as the daemon announced it
        self.limits = {key: (getattr(h, key).min, getattr(h, key).max)
                       for key in ("extremities", "samples", "keep") if h.HasField(key)}
        # what an unset parameter takes, as the daemon announced it
        self.defaults = h.defaults if h.HasField("defaults") else pb.Params()
        # > 0: the daemon holds a status until the job changes (a long poll)
        self.max_status_wait_ms = (h.max_status_wait_ms
                                   if h.HasField("max_status_wait_ms") else 0)

    def close(self):
        """Closes the connection; later calls raise msc.ConnectionError."""
        self._conn.close()

    @property
    def closed(self):
        """True once close() was called or the connection failed (not while
        it is merely to be made again after an interrupted request)."""
        return self._conn.sock is None and not self._interrupted

    def reopened(self):
        """A new Client to the same daemon with the same token and timeout."""
        c = copy.copy(self)
        c._interrupted, c.uploaded = False, []
        c._open()
        return c

    def __repr__(self):
        state = "closed" if self.closed else "open"
        return "<msc.Client %s, %s, %s>" % (self.address, getattr(self, "server", "?"), state)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- one request, one response ----

    def _bad(self, what, why):
        self.close()
        raise ProtocolError("%s sent an invalid answer to the %s request: %s"
                            % (self.address, what, why))

    def _call(self, what, body):
        """Sends Request{what: body}; returns the Response's body of the same
        name (the two oneofs name their members alike). A request cut off
        part-way by anything but the connection itself (Ctrl-C in a wait,
        a signal handler's exception) leaves the stream at an unknown
        place: that connection is dropped, and the next call makes a new
        one, so the client stays usable."""
        if self._interrupted:
            self._interrupted = False
            self._open()
        data = pb.Request(**{what: body}).SerializeToString()
        if len(data) > self.max_frame:
            raise LimitExceeded("the %s request would be %d bytes, over the frame limit of "
                                "%s (%d bytes)" % (what, len(data), self.address, self.max_frame))
        try:
            answer = self._conn.send(data, what)
            if answer is None:
                answer = self._conn.recv(what)
        except Error:
            raise  # the connection's own failure: it is closed, as it says
        except BaseException:
            self._conn.close()
            self._interrupted = True
            raise
        try:
            resp = pb.Response.FromString(answer)
            # Parsing does not check proto2's required fields (nor enum
            # values outside the schema, which leave a field unset).
            complete = resp.IsInitialized()
        except DecodeError:
            complete = False
        if not complete:
            self._bad(what, "%d bytes that are not a complete msc Response (is it mscd, "
                      "protocol %d?)" % (len(answer), PROTOCOL_VERSION))
        if resp.HasField("error"):
            # The server closes after these (proto/README.md, "Hello first").
            if resp.error.code in (pb.ERROR_CODE_UNAUTHENTICATED,
                                   pb.ERROR_CODE_UNSUPPORTED_VERSION):
                self.close()
            raise from_server(resp.error)
        if resp.WhichOneof("body") != what:
            self._bad(what, "a different kind of response (a newer or different protocol?)")
        return getattr(resp, what)

    # ---- the requests ----

    def ping(self):
        """The round trip of one ping, in seconds."""
        t0 = time.monotonic()
        self._call("ping", pb.PingRequest())
        return time.monotonic() - t0

    def missing(self, digests):
        """The subset of these SHA-256 digests (32 bytes each) the daemon lacks."""
        asked = set(digests)
        lacking = list(self._call("missing", pb.MissingRequest(sha256=digests)).sha256)
        if len(lacking) > len(digests) or not set(lacking) <= asked:
            self._bad("missing", "digests that were not asked about")
        return set(lacking)

    def put_mesh(self, path, digest=None):
        """Uploads one mesh file, named by its base name; the daemon reads
        its format from the bytes, whatever the extension says. A refusal
        raises with e.path = path and the daemon's
        message (which names the file)."""
        path = os.fspath(path)
        with open(path, "rb") as f:
            data = f.read()
        return self._put(os.path.basename(path), data, path, digest)

    def _put(self, name, data, path, digest=None):
        if len(data) + PUT_MESH_OVERHEAD > self.max_frame:
            raise LimitExceeded("%s: %d bytes, over the frame limit of %s (%d bytes)"
                                % (name, len(data), self.address, self.max_frame), path=path)
        sha = hashlib.sha256(data).digest()
        if digest is not None and sha != digest:
            raise InvalidArgument("%s changed while it was being uploaded" % path, path=path)
        try:
            r = self._call("put_mesh", pb.PutMeshRequest(name=name, format=pb.MESH_FORMAT_AUTO,
                                                         data=data))
        except Error as e:
            if e.path is None:
                e.path = path
            raise
        if r.sha256 != sha:
            self._bad("put_mesh", "it stored %s under a different SHA-256 than its bytes have" % name)
        return r

    def submit(self, meshes, extremities=None, samples=None, keep=None, method=None,
               variant=None, geodesic=None, name=None):
        """A job over these meshes, in this order; returns its job id. Each
        is a mesh file's path, a (vertices, faces) pair of arrays ((V, 3)
        and (F, 3) triangles) or an object with .vertices and .faces (a
        trimesh.Trimesh): those are uploaded as binary PLY made in memory
        (msc/meshes.py). Uploads only the meshes the daemon lacks
        (self.uploaded lists them: paths, or the names given to arrays).
        Unset parameters take the daemon's defaults. What the daemon found
        odd about the meshes (a repeated file, edges of three triangles, ...)
        is warned about, an msc.MeshWarning a sentence (self.warnings lists
        them too)."""
        if isinstance(meshes, (str, bytes, os.PathLike)):
            raise InvalidArgument("submit takes a list of meshes, not one path")
        # per mesh: (name, path or None, bytes or None)
        items = []
        for i, m in enumerate(meshes):
            if is_mesh(m):
                items.append(as_ply(m, i) + (None,))
            else:
                p = os.fspath(m)
                items.append((os.path.basename(p), None, p))
        params = _params({"extremities": extremities, "samples": samples, "keep": keep,
                          "method": method, "variant": variant, "geodesic": geodesic})
        self._check_limits(params, len(items))
        digests = [_sha256_file(p) if data is None else hashlib.sha256(data).digest()
                   for _, data, p in items]
        lacking = self.missing(list(dict.fromkeys(digests)))
        self.uploaded = []
        for (n, data, p), d in zip(items, digests):
            if d in lacking:
                if data is None:
                    self.put_mesh(p, d)
                else:
                    self._put(n, data, None, d)
                lacking.discard(d)
                self.uploaded.append(p if data is None else n)
        body = pb.SubmitRequest(sha256=digests, names=[n for n, _, _ in items],
                                params=params)
        if name is not None:
            body.name = name
        answer = self._call("submit", body)
        if not job_id_ok(answer.job_id):
            self._bad("submit", "malformed job id")
        self.warnings = [sanitize(w) for w in answer.warnings]
        for w in self.warnings:
            warnings.warn(w, MeshWarning, stacklevel=2)
        return answer.job_id

    def _check_limits(self, params, n):
        """The parameters against the daemon's announced ranges, before
        anything is uploaded (the daemon checks again)."""
        if self.max_shapes is not None and n > self.max_shapes:
            raise LimitExceeded("%d meshes: %s takes at most %d shapes per job"
                                % (n, self.address, self.max_shapes))
        def value_of(key):  # as given, else the daemon's default, else None
            for p in (params, self.defaults):
                if p.HasField(key):
                    return getattr(p, key)
            return None
        for key, (lo, hi) in self.limits.items():
            value = value_of(key)
            if value is None:
                continue
            if key == "samples" and value_of("extremities") is not None:
                lo = max(lo, value_of("extremities"))
            if not lo <= value <= hi:
                raise InvalidArgument("%s=%d: must be %d..%d on %s"
                                      % (key, value, lo, hi, self.address))

    def _job_status(self, what, job, seen=None):
        job = _job_arg(job)
        body = (pb.StatusRequest if what == "status" else pb.CancelRequest)(job_id=job)
        if seen is not None and self.max_status_wait_ms > 0:
            # a long poll: the answer comes when the job is no longer as seen
            body.wait_ms = min(LONG_POLL_MS, self.max_status_wait_ms)
            body.seen_state, body.seen_stage, body.seen_done = seen
        js = self._call(what, body).job
        try:
            st = Status(js)
        except ProtocolError as e:
            self._bad(what, str(e))
        if st.job_id != job:
            self._bad(what, "the status of a different job")
        return st

    def status(self, job):
        """The job's Status now (job: its id, or a Status or Result of it);
        msc.NotFound for a job this token's name did not submit."""
        return self._job_status("status", job)

    def cancel(self, job):
        """The job's status after the cancel (a final job is left as it is)."""
        return self._job_status("cancel", job)

    def list(self, limit=100):
        """This token's name's jobs, newest first, as Status objects (at
        most limit; the daemon caps it at 1000)."""
        if isinstance(limit, bool) or not isinstance(limit, int) or not 1 <= limit <= 1000:
            raise InvalidArgument("limit=%r: must be an integer from 1 to 1000" % (limit,))
        jobs = self._call("list", pb.ListRequest(limit=limit)).jobs
        if len(jobs) > limit:
            self._bad("list", "%d jobs for a limit of %d" % (len(jobs), limit))
        try:
            return [Status(js) for js in jobs]
        except ProtocolError as e:
            self._bad("list", str(e))

    def delete(self, job):
        """Removes a final job (its record, result and kept vertex maps);
        a queued or running one must be cancelled first."""
        job = _job_arg(job)
        if self._call("delete", pb.DeleteRequest(job_id=job)).job_id != job:
            self._bad("delete", "the answer names a different job")

    def stats(self):
        """The daemon's counters as a dict (msc-client stats): jobs by
        state, meshes, cached profiles, cache hits, connections, bytes on
        disk by kind, and worker_stats (a list of dicts) on a cluster."""
        r = self._call("stats", pb.StatsRequest())
        out = {f.name: getattr(r, f.name) for f in r.DESCRIPTOR.fields
               if f.label != f.LABEL_REPEATED}
        out["server"] = sanitize(r.server)
        out["worker_stats"] = [{f.name: getattr(w, f.name) for f in w.DESCRIPTOR.fields}
                               for w in r.worker_stats]
        for w in out["worker_stats"]:
            w["name"] = sanitize(w["name"])
        return out

    def wait(self, job, progress=None, poll=0.25):
        """Asks for the status until the job is final (a long poll where the
        daemon holds statuses until they change, else every poll seconds);
        returns its last Status when DONE. progress (e.g. print) gets the Status each time what it shows
        changes. Raises msc.JobFailed, with the daemon's reason, if the job
        FAILED or was CANCELLED; e.status.error_code and e.status.retryable
        say why and whether submitting again can help."""
        job = _job_arg(job)
        last = seen = None
        while True:
            st = self._job_status("status", job, seen)
            if progress is not None and st.progress_key() != last:
                progress(st)
                last = st.progress_key()
            if st.final:
                break
            # an answer as seen: the wait ran out, or the daemon is
            # stopping (it then answers at once): poll, not ask at once
            if not self.max_status_wait_ms or st.wire_key == seen:
                time.sleep(poll)
            seen = st.wire_key
        if st.state != "done":
            e = JobFailed("job %s failed: %s" % (job, st.error or "no reason given")
                          if st.state == "failed" else "job %s was cancelled" % job)
            e.status = st
            raise e
        return st

    def fetch(self, job):
        """The checked Result of a DONE job (msc.NotReady before)."""
        job = _job_arg(job)
        raw = self._call("fetch", pb.FetchRequest(job_id=job)).result
        if raw.job_id != job:
            self._bad("fetch", "the result of a different job")
        try:
            return Result(raw, self)
        except ProtocolError:
            self.close()  # as after any answer that breaks the protocol
            raise

    def vertex_map_raw(self, job, k, l):
        """The daemon's per-vertex map from shape k to l, unchecked; use
        Result.vertex_map, which checks it against the shapes."""
        body = pb.VertexMapRequest(job_id=_job_arg(job), to=l)
        setattr(body, "from", k)  # `from` is a Python keyword
        return self._call("vertex_map", body).vertices

    def geometry_raw(self, job, k):
        """The daemon's geometry of shape k, unchecked: (xyz, triangles,
        reversed or None); use Result.geometry, which checks it."""
        g = self._call("geometry", pb.GeometryRequest(job_id=_job_arg(job), shape=k))
        return g.xyz, g.triangles, (g.reversed if g.HasField("reversed") else None)


def connect(address=None, token_file=None, timeout=IO_TIMEOUT):
    """A Client connected to mscd at address ("HOST:PORT"; default
    $MSC_SERVER, else 127.0.0.1:7341) that has said hello, with the token
    from token_file (default $MSC_TOKEN_FILE, else none). timeout bounds
    each wait for the daemon, in seconds."""
    return Client(address, token_file, timeout)
