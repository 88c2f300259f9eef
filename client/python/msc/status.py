"""A job's status (msc.JobStatus) as a small checked Python object.

str(status) is a one-line summary, so wait(job, progress=print) reads well
while a progress function can still use the fields.
"""
from . import msc_pb2 as pb
from .errors import ProtocolError, sanitize

JOB_ID_MAX = 64
JOB_ID_CHARS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")
FINAL = ("done", "failed", "cancelled")


def job_id_ok(s):
    """1 to 64 letters, digits, '_' or '-' (proto/README.md; the C ends use
    msc_job_id_ok of proto/text_rules.c, the same rule)."""
    return isinstance(s, str) and 1 <= len(s) <= JOB_ID_MAX and \
        all(ch in JOB_ID_CHARS for ch in s)


def enum_prefix(enum):
    """"METHOD_" for Method, "JOB_STATE_" for JobState: msc.proto prefixes
    every value with its enum's name in upper snake case."""
    name = enum.DESCRIPTOR.name
    return "".join("_" + ch if ch.isupper() and i else ch
                   for i, ch in enumerate(name)).upper() + "_"


def enum_name(enum, value):
    """"sync" for Method METHOD_SYNC; ProtocolError for a value not in the schema."""
    try:
        return enum.Name(value)[len(enum_prefix(enum)):].lower()
    except ValueError:
        raise ProtocolError("unknown %s value %d" % (enum.DESCRIPTOR.name, value)) from None


def params_dict(p):
    return {"extremities": p.extremities, "samples": p.samples, "keep": p.keep,
            "method": enum_name(pb.Method, p.method),
            "geodesic": enum_name(pb.Geodesic, p.geodesic),
            "variant": enum_name(pb.Variant, p.variant)}


class Status:
    """job_id, name, state ('queued', 'running', 'done', 'failed',
    'cancelled'), stage ('profile', 'graph', 'path' or None), done, total,
    error (why it failed, or None), error_code ('invalid_mesh',
    'invalid_params', 'limit', 'cancelled', 'internal', 'store', 'resources',
    or None), retryable (whether submitting the same collection again can
    succeed, or None), shapes, profiles_hit, profiles_computed,
    submitted_at / started_at / finished_at (Unix seconds or None), params
    (a dict or None)."""

    def __init__(self, js):
        if not job_id_ok(js.job_id):
            raise ProtocolError("a job status with a malformed job id")
        self.job_id = js.job_id
        self.name = sanitize(js.name) if js.HasField("name") else None
        self.state = enum_name(pb.JobState, js.state)
        stage = enum_name(pb.Stage, js.stage) if js.HasField("stage") else "none"
        self.stage = None if stage == "none" else stage
        self.done = js.done
        self.total = js.total
        self.error = sanitize(js.error) if js.HasField("error") else None
        # a code newer than this client is shown by its number
        self.error_code = None
        if js.HasField("error_code"):
            try:
                self.error_code = enum_name(pb.JobError, js.error_code)
            except ProtocolError:
                self.error_code = str(js.error_code)
        self.retryable = js.retryable if js.HasField("retryable") else None
        self.shapes = js.shapes
        self.profiles_hit = js.profiles_hit
        self.profiles_computed = js.profiles_computed
        self.submitted_at = js.submitted_at if js.HasField("submitted_at") else None
        self.started_at = js.started_at if js.HasField("started_at") else None
        self.finished_at = js.finished_at if js.HasField("finished_at") else None
        self.params = params_dict(js.params) if js.HasField("params") else None
        # (state, stage, done) as sent: what a long poll says it saw
        self.wire_key = (js.state, js.stage, js.done)

    @property
    def final(self):
        return self.state in FINAL

    def progress_key(self):
        """What a progress display shows; wait reports when it changes."""
        return self.state, self.stage, self.done, self.total

    def __str__(self):
        s = "%s %s" % (self.job_id, self.state)
        if self.state == "running" and self.stage:
            s += ": %s %d/%d" % (self.stage, self.done, self.total)
        if self.error:
            s += ": " + self.error
        return s

    def __repr__(self):
        return "<msc.Status %s>" % self
