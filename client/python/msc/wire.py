"""One TCP connection to mscd and its framing (proto/README.md, "Framing"):
every frame is a 4-byte big-endian length and that many bytes of one
protobuf message. This module moves bytes; client.py gives them meaning.

After any failure the stream position is unknown (a frame may be half read
or half sent), so the connection is closed and refuses further use instead
of misreading later frames.
"""
import socket
import struct

from . import msc_pb2 as pb
from .errors import ConnectionError

DEFAULT_PORT = pb.WIRE_DEFAULT_PORT
# The largest answer accepted, as msc-client's (proto/msc.proto, Wire): a
# length from the network must be bounded before anything is allocated.
MAX_FRAME = pb.WIRE_DEFAULT_MAX_FRAME
CONNECT_TIMEOUT = 5.0
IO_TIMEOUT = 120.0       # per wait for bytes, not per call
EXPLAIN_TIMEOUT = 1.0    # for the server's reason after a refused send


def split_address(addr):
    """(host, port) from "HOST:PORT", "HOST", "[V6]:PORT" or a bare IPv6."""
    host, port = addr, None
    if addr.startswith("["):
        close = addr.find("]")
        rest = addr[close + 1:] if close > 0 else None
        if rest is None or (rest and not rest.startswith(":")):
            raise ValueError(addr)
        host, port = addr[1:close], rest[1:] if rest else None
    elif addr.count(":") == 1:
        host, port = addr.split(":")
    if not host:
        raise ValueError(addr)
    if port is None:
        return host, DEFAULT_PORT
    if not (port.isdigit() and port.isascii() and len(port) <= 5 and 1 <= int(port) <= 65535):
        raise ValueError(addr)
    return host, int(port)


class Connection:
    def __init__(self, addr, connect_timeout=CONNECT_TIMEOUT, io_timeout=IO_TIMEOUT):
        self.label = addr
        self.io_timeout = io_timeout
        host, port = split_address(addr)  # ValueError: the caller words it
        try:
            self.sock = socket.create_connection((host, port), timeout=connect_timeout)
        except socket.gaierror as e:
            raise ConnectionError("cannot resolve '%s': %s (set MSC_SERVER or pass "
                                  "the address to msc.connect)" % (host, e.strerror)) from None
        except OSError as e:
            raise ConnectionError("cannot connect to %s: %s (is mscd running? set "
                                  "MSC_SERVER or pass the address to msc.connect)"
                                  % (addr, e.strerror or e)) from None
        self.sock.settimeout(io_timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def close(self):
        if self.sock is not None:
            self.sock.close()
            self.sock = None

    def _live(self):
        if self.sock is None:
            raise ConnectionError("the connection to %s is closed (after an earlier "
                                  "error, or by close()); connect again" % self.label)
        return self.sock

    def send(self, data, what):
        """Sends one frame. On failure reads what the server said before it
        closed (it refuses an oversized frame with LIMIT_EXCEEDED) and
        returns those bytes, or raises ConnectionError."""
        sock = self._live()
        try:
            sock.sendall(struct.pack(">I", len(data)) + data)
            return None
        except OSError:
            pass
        try:
            sock.settimeout(EXPLAIN_TIMEOUT)
            reason = self.recv(what)
        except ConnectionError:
            reason = None
        self.close()
        if reason is None:
            raise ConnectionError("lost the connection to %s while sending the %s "
                                  "request" % (self.label, what))
        return reason

    def recv(self, what):
        """The body of the next frame."""
        head = self._read(4, what)
        (n,) = struct.unpack(">I", head)
        if n > MAX_FRAME:
            self.close()
            raise ConnectionError("%s announced a %d-byte answer to the %s request, "
                                  "over the client's limit of %d bytes"
                                  % (self.label, n, what, MAX_FRAME))
        return self._read(n, what)

    def _read(self, n, what):
        sock = self._live()
        timeout = sock.gettimeout()
        buf = bytearray()
        try:
            while len(buf) < n:
                chunk = sock.recv(min(n - len(buf), 1 << 20))
                if not chunk:
                    break
                buf += chunk
        except socket.timeout:
            self.close()
            raise ConnectionError("%s did not answer the %s request within %g s"
                                  % (self.label, what, timeout)) from None
        except OSError as e:
            self.close()
            raise ConnectionError("the connection to %s broke while reading the answer "
                                  "to the %s request: %s" % (self.label, what, e)) from None
        if len(buf) < n:
            self.close()
            raise ConnectionError("%s closed the connection without answering the %s "
                                  "request" % (self.label, what))
        sock.settimeout(self.io_timeout)
        return bytes(buf)
