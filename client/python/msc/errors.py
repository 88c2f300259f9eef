"""The exceptions of the msc package.

Every failure is an msc.Error. A refusal by the daemon is the subclass of
its ErrorCode (proto/README.md, "Errors") and carries the daemon's message,
which names the file, job or parameter involved; e.code is that code.
"""
import builtins

from . import msc_pb2 as pb


class Error(Exception):
    """Base class; code is an msc.ErrorCode value or None for local errors."""

    code = None

    def __init__(self, message, code=None, path=None):
        super().__init__(message)
        self.message = message
        if code is not None:
            self.code = code
        self.path = path  # the mesh file a put_mesh refusal is about, else None

    def __str__(self):
        return self.message


# Also a builtins.ConnectionError, so code that already catches OSError or
# ConnectionError around network calls keeps working.
class ConnectionError(Error, builtins.ConnectionError):
    """Cannot connect, or the connection broke or timed out."""


class ProtocolError(Error):
    """The daemon's answer breaks the protocol; the connection is closed."""


class InvalidArgument(Error, ValueError):
    """A local argument is unusable (unknown method name, shape index, ...)."""


class BadRequest(Error):
    code = pb.ERROR_CODE_BAD_REQUEST


class Unauthenticated(Error):
    code = pb.ERROR_CODE_UNAUTHENTICATED


class NotFound(Error):
    code = pb.ERROR_CODE_NOT_FOUND


class InvalidMesh(Error):
    code = pb.ERROR_CODE_INVALID_MESH


class LimitExceeded(Error):
    code = pb.ERROR_CODE_LIMIT_EXCEEDED


class UnsupportedVersion(Error):
    code = pb.ERROR_CODE_UNSUPPORTED_VERSION


class NotReady(Error):
    code = pb.ERROR_CODE_NOT_READY


class JobFailed(Error):
    """The job FAILED or was CANCELLED; status (from wait) is its last Status."""

    code = pb.ERROR_CODE_JOB_FAILED
    status = None


class Internal(Error):
    code = pb.ERROR_CODE_INTERNAL


class ShuttingDown(Error):
    code = pb.ERROR_CODE_SHUTTING_DOWN


class MeshWarning(UserWarning):
    """Odd but accepted input, as the daemon describes it: edges of three
    or more triangles, vertices in no triangle, repeated triangles, a file
    given twice (Client.submit warns with one per sentence; Shape.warnings
    keeps them with the result)."""


_BY_CODE = {cls.code: cls for cls in (
    BadRequest, Unauthenticated, NotFound, InvalidMesh, LimitExceeded,
    UnsupportedVersion, NotReady, JobFailed, Internal, ShuttingDown)}


def sanitize(text):
    """Text from the network with control characters replaced by '?', so
    printing it cannot drive a terminal (as msc-client does)."""
    return "".join("?" if ord(ch) < 0x20 or 0x7F <= ord(ch) <= 0x9F else ch
                   for ch in text)


def from_server(error):
    """The exception for a Response.error."""
    cls = _BY_CODE.get(error.code, Error)
    message = sanitize(error.message)
    if not message:
        message = pb.ErrorCode.Name(error.code)[len("ERROR_CODE_"):] if error.code in _BY_CODE else \
            "error %d" % error.code
    return cls(message, code=error.code)
