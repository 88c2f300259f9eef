#!/usr/bin/env python3
"""Raw-frame checks of a running mscd, for tests/test_mscd_*.sh.

Speaks proto/msc.proto by hand (python3 here has no protobuf package): a
few Request messages are encoded field by field and Responses decoded into
{field number: [values]}. Used where msc-client would refuse to send what
the test needs: garbage, oversized or truncated frames, hostile meshes sent
without any client-side check, hellos with wrong tokens.

usage: mscd_wire.py SCENARIO HOST:PORT [ARGS...]   (exit status 0 = passed)
  garbage MAX_SHAPES       malformed requests each get the right error
                           (MAX_SHAPES: the daemon's --max-shapes)
  hostile FILE...          each file refused by put_mesh, naming the file
  token TOKEN              hello with no, wrong and right token
  busy N                   N connections are served, the next is refused
  strings JOB              strings with a NUL or invalid UTF-8 refused with
                           BAD_REQUEST naming the field (JOB: a real job id,
                           so a cut-short id would be found)
  token_nul TOKEN          hello with TOKEN + NUL + junk refused, not let in
  hello OPTION=VALUE...    the hello of protocol 2 announces these limits
                           (max_frame=N, ..., as mscd was started); older
                           and newer versions get UNSUPPORTED_VERSION
  jobs FAILED CANCELLED    the status of a failed job carries its code and
                           retryable flag, a cancelled one no error text
  sniff PLY_FILE           a PLY named x.obj is read by its bytes (AUTO);
                           an explicit format is taken at its word
"""
import hashlib
import os
import socket
import struct
import sys
import time

# Error codes of msc.ErrorCode
OK, BAD_REQUEST, UNAUTHENTICATED, NOT_FOUND, INVALID_MESH, LIMIT_EXCEEDED, \
    UNSUPPORTED_VERSION, NOT_READY, JOB_FAILED, INTERNAL, SHUTTING_DOWN = range(11)


def varint(n):
    out = b""
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out += bytes([b | 0x80])
        else:
            return out + bytes([b])


def field_varint(num, v):
    return varint(num << 3) + varint(v)


def field_bytes(num, data):
    if isinstance(data, str):
        data = data.encode()
    return varint(num << 3 | 2) + varint(len(data)) + data


def request(body_field, body=b""):
    return field_bytes(body_field, body)


PROTOCOL_VERSION = 2


def hello(version=PROTOCOL_VERSION, token=None, client="mscd_wire.py"):
    body = (field_varint(1, version) if version is not None else b"") + \
        field_bytes(3, client)
    if token is not None:
        body += field_bytes(2, token)
    return request(1, body)


PING = request(2)


def put_mesh(name, data, fmt=None):
    """fmt: a MeshFormat number (AUTO 0, PLY 1, OFF 2, OBJ 3), None unset."""
    body = field_bytes(1, name) + field_bytes(3, data)
    if fmt is not None:
        body += field_varint(2, fmt)
    return request(4, body)


def decode(buf):
    """{field number: [values]}; varints as int, others as bytes."""
    fields, i = {}, 0
    while i < len(buf):
        key, i = read_varint(buf, i)
        num, wt = key >> 3, key & 7
        if wt == 0:
            v, i = read_varint(buf, i)
        elif wt == 2:
            n, i = read_varint(buf, i)
            v, i = buf[i:i + n], i + n
        elif wt == 1:
            v, i = buf[i:i + 8], i + 8
        elif wt == 5:
            v, i = buf[i:i + 4], i + 4
        else:
            raise ValueError("wire type %d" % wt)
        fields.setdefault(num, []).append(v)
    return fields


def read_varint(buf, i):
    shift = n = 0
    while True:
        b = buf[i]
        i += 1
        n |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return n, i


class Conn:
    def __init__(self, addr, timeout=30):
        host, port = addr.rsplit(":", 1)
        self.s = socket.create_connection((host.strip("[]"), int(port)),
                                          timeout=timeout)

    def send_raw(self, data):
        self.s.sendall(data)

    def send(self, msg):
        self.send_raw(struct.pack(">I", len(msg)) + msg)

    def _read(self, n):
        buf = b""
        while len(buf) < n:
            chunk = self.s.recv(n - len(buf))
            if not chunk:
                return None
            buf += chunk
        return buf

    def recv(self):
        """(error code or OK, message, body field number) or None at EOF."""
        hdr = self._read(4)
        if hdr is None:
            return None
        (n,) = struct.unpack(">I", hdr)
        fields = decode(self._read(n) or b"")
        if 1 in fields:
            err = decode(fields[1][0])
            return err.get(1, [0])[0], err.get(2, [b""])[0].decode(), None
        body = [k for k in fields if k != 1]
        return OK, "", body[0] if body else None

    def call(self, msg):
        self.send(msg)
        return self.recv()

    def call_body(self, msg):
        """(error code or OK, message, {field: [values]} of the body)."""
        self.send(msg)
        hdr = self._read(4)
        if hdr is None:
            return None
        (n,) = struct.unpack(">I", hdr)
        fields = decode(self._read(n) or b"")
        if 1 in fields:
            err = decode(fields[1][0])
            return err.get(1, [0])[0], err.get(2, [b""])[0].decode(), {}
        body = [k for k in fields if k != 1]
        return OK, "", decode(fields[body[0]][0]) if body else {}

    def closed(self):
        """True if the server closed the connection (EOF within 10 s)."""
        self.s.settimeout(10)
        try:
            return self.s.recv(1) == b""
        except (ConnectionResetError, socket.timeout):
            return False

    def close(self):
        self.s.close()


failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def expect(resp, code, what, contains=None):
    got = resp[0] if resp else "connection closed"
    msg = resp[1] if resp else ""
    ok = resp is not None and resp[0] == code and (contains is None or contains in msg)
    check(ok, "%s -> %s %r (expected %s%s)" % (what, got, msg, code,
                                             " naming %r" % contains if contains else ""))


def greeted(addr):
    c = Conn(addr)
    expect(c.call(hello()), OK, "hello")
    return c


def ping_ok(addr, what):
    t0 = time.monotonic()
    c = greeted(addr)
    r = c.call(PING)
    c.close()
    check(r is not None and r[0] == OK and r[2] == 3,
          "%s: ping answered in %.3f s" % (what, time.monotonic() - t0))


def scenario_garbage(addr, max_shapes):
    c = greeted(addr)
    expect(c.call(b"\xff\xfe\xfd\xfc garbage \x00\x01"), BAD_REQUEST, "garbage frame")
    expect(c.call(PING), OK, "ping on the same connection after garbage")
    expect(c.call(field_varint(99, 1)), BAD_REQUEST, "request with an unknown body")
    expect(c.call(b""), BAD_REQUEST, "empty frame")
    expect(c.call(hello()), BAD_REQUEST, "second hello")
    expect(c.call(request(3, field_bytes(1, b"x" * 31))), BAD_REQUEST,
           "missing with a 31-byte digest", "32")
    expect(c.call(request(5, field_bytes(1, os.urandom(32)) + field_bytes(1, os.urandom(32)))),
           NOT_FOUND, "submit of digests never uploaded", "upload")
    expect(c.call(request(5, field_bytes(1, os.urandom(32)))), BAD_REQUEST,
           "submit of one mesh", "at least 2")
    two = field_bytes(1, os.urandom(32)) + field_bytes(1, os.urandom(32))
    expect(c.call(request(5, two + field_bytes(2, "a.ply"))), BAD_REQUEST,
           "submit of 2 meshes with 1 name", "1 names for 2 meshes")
    expect(c.call(request(5, two + field_bytes(2, "a.ply") + field_bytes(2, "b\x1b.ply"))),
           BAD_REQUEST, "submit with a name holding a control character", "names[1]")
    expect(c.call(request(5, two + field_bytes(3, field_varint(2, 10 ** 9)))), BAD_REQUEST,
           "submit with N-hat = 10^9", "n_samples")
    many = b"".join(field_bytes(1, os.urandom(32)) for _ in range(max_shapes + 1))
    expect(c.call(request(3, many)), LIMIT_EXCEEDED,
           "missing with more digests than shapes per job", "--max-shapes")
    expect(c.call(request(5, many)), LIMIT_EXCEEDED,
           "submit of more shapes than allowed", "--max-shapes")
    r = c.call(request(9, field_varint(1, 2 ** 32 - 1)))
    check(r is not None and r[0] == OK and r[2] == 10, "list with limit 2^32-1 -> %r" % (r,))
    expect(c.call(request(6, field_bytes(1, "j999999"))), NOT_FOUND, "status of an unknown job")
    expect(c.call(request(6, field_bytes(1, "a b"))), BAD_REQUEST, "status of a malformed job id")
    expect(c.call(request(7, field_bytes(1, "j999999"))), NOT_FOUND, "fetch of an unknown job")
    expect(c.call(request(7, field_bytes(1, "../../../etc/passwd"))), BAD_REQUEST,
           "fetch of a job id that is a path", "job id")
    expect(c.call(request(7, field_bytes(1, "j" * 65))), BAD_REQUEST,
           "fetch of a 65-character job id")
    expect(c.call(put_mesh("empty.ply", b"")), INVALID_MESH, "empty mesh", "empty.ply")
    expect(c.call(put_mesh("bad\nname.ply", b"ply\n")), BAD_REQUEST, "mesh name with a newline")
    expect(c.call(put_mesh(b"\xed\xa0\x80.ply", b"ply\n")), BAD_REQUEST,
           "mesh name that is not UTF-8 (a surrogate)")
    # no field is required in protocol 2: what a request lacks is refused here
    expect(c.call(request(6)), BAD_REQUEST, "status without a job id", "job id")
    expect(c.call(request(4, field_bytes(3, b"OFF\n"))), BAD_REQUEST, "put_mesh without a name",
           "name")
    expect(c.call(request(4, field_bytes(1, "n.off"))), INVALID_MESH, "put_mesh without data",
           "empty")
    expect(c.call(PING), OK, "ping after all of the above")
    # an announced length over the limit: refused unread, then closed
    c.send_raw(struct.pack(">I", 0x7FFFFFF0))
    expect(c.recv(), LIMIT_EXCEEDED, "oversized frame", "limit")
    check(c.closed(), "connection closed after the oversized frame")
    c.close()

    c = Conn(addr)
    expect(c.call(b"\x08\x01 not a hello"), BAD_REQUEST, "garbage as the first frame")
    check(c.closed(), "connection closed after a bad first frame")
    c.close()

    c = Conn(addr)
    expect(c.call(PING), BAD_REQUEST, "ping before hello", "hello")
    check(c.closed(), "connection closed after a request before hello")
    c.close()

    c = Conn(addr)
    expect(c.call(hello(version=3)), UNSUPPORTED_VERSION, "hello with protocol version 3")
    check(c.closed(), "connection closed after an unsupported version")
    c.close()

    # a frame cut short by the peer: no answer, nothing else affected
    c = greeted(addr)
    c.send_raw(struct.pack(">I", 1000) + b"0123456789")
    c.close()
    c = greeted(addr)
    c.send_raw(struct.pack(">I", 1000)[:2])
    c.close()
    ping_ok(addr, "after truncated frames")


def lacking(addr, digest):
    """True if the daemon says it has not stored digest."""
    c = greeted(addr)
    c.send(request(3, field_bytes(1, digest)))
    hdr = c._read(4)
    fields = decode(c._read(struct.unpack(">I", hdr)[0]))
    c.close()
    return (decode(fields[4][0]).get(1, []) if 4 in fields else []) == [digest]


def scenario_hostile(addr, files):
    for path in files:
        name = os.path.basename(path)
        data = open(path, "rb").read()
        c = greeted(addr)
        r = c.call(put_mesh(name, data))
        check(r is not None and r[0] in (INVALID_MESH, LIMIT_EXCEEDED) and name in r[1],
              "put_mesh %s -> %s %r" % (name, r and r[0], r and r[1]))
        expect(c.call(PING), OK, "same connection still usable after %s" % name)
        c.close()
        ping_ok(addr, "after " + name)
        check(lacking(addr, hashlib.sha256(data).digest()), "%s was not stored" % name)


def scenario_token(addr, token):
    c = Conn(addr)
    expect(c.call(PING), UNAUTHENTICATED, "ping before hello")
    check(c.closed(), "closed after a request before hello")
    c = Conn(addr)
    expect(c.call(hello()), UNAUTHENTICATED, "hello without a token", "token")
    check(c.closed(), "closed after hello without a token")
    for wrong in (token + "x", token[:-1], "", token.upper() + "!"):
        c = Conn(addr)
        expect(c.call(hello(token=wrong)), UNAUTHENTICATED, "hello with a wrong token")
        check(c.closed(), "closed after a wrong token")
    c = Conn(addr)
    expect(c.call(hello(token=token)), OK, "hello with the right token")
    expect(c.call(PING), OK, "ping after the right token")
    c.close()


def scenario_busy(addr, n):
    held = [greeted(addr) for _ in range(n)]
    c = Conn(addr)
    expect(c.call(hello()), LIMIT_EXCEEDED, "hello over the connection limit", "connections")
    check(c.closed(), "closed when over the limit")
    # over the limit, a large first frame is not read: refused from its header
    c = Conn(addr)
    c.send_raw(struct.pack(">I", 100 << 20))
    expect(c.recv(), LIMIT_EXCEEDED, "100 MiB first frame over the connection limit",
           "connections")
    check(c.closed(), "closed after it")
    held.pop().close()
    time.sleep(0.2)  # the server notices the close
    for attempt in range(50):
        c = Conn(addr)
        r = c.call(hello())
        if r and r[0] == OK:
            break
        time.sleep(0.1)
    expect(r, OK, "hello once a connection was freed")
    expect(c.call(PING), OK, "ping on it")
    for h in held + [c]:
        h.close()


def scenario_strings(addr, job):
    job = job.encode()
    # Each bad string on its own connection after hello: refused, and the
    # connection stays usable. (field number of the body, its bytes, field)
    nul_id = job + b"\x00x"
    cases = [
        (6, field_bytes(1, nul_id), "status.job_id", "NUL"),
        (7, field_bytes(1, nul_id), "fetch.job_id", "NUL"),
        (8, field_bytes(1, nul_id), "cancel.job_id", "NUL"),
        (13, field_bytes(1, nul_id), "delete.job_id", "NUL"),
        (11, field_bytes(1, nul_id) + field_varint(2, 0) + field_varint(3, 1),
         "vertex_map.job_id", "NUL"),
        (12, field_bytes(1, nul_id) + field_varint(2, 0), "geometry.job_id", "NUL"),
        (6, field_bytes(1, job[:-1] + b"\xff"), "status.job_id", "UTF-8"),
        (6, field_bytes(1, b"j\xc3("), "status.job_id", "UTF-8"),           # cut sequence
        (6, field_bytes(1, b"j\xc0\xaf"), "status.job_id", "UTF-8"),        # overlong '/'
        (6, field_bytes(1, b"j\xed\xa0\x80"), "status.job_id", "UTF-8"),   # surrogate
        (4, field_bytes(1, b"cat.ply\x00/../x") + field_bytes(3, b"ply\n"),
         "put_mesh.name", "NUL"),
        (4, field_bytes(1, b"cat\xfe.ply") + field_bytes(3, b"ply\n"),
         "put_mesh.name", "UTF-8"),
        (5, field_bytes(1, os.urandom(32)) + field_bytes(1, os.urandom(32)) +
         field_bytes(2, "a.ply") + field_bytes(2, b"b.ply\x00c"), "submit.names[1]", "NUL"),
        (5, field_bytes(1, os.urandom(32)) + field_bytes(1, os.urandom(32)) +
         field_bytes(4, b"run\x00 7"), "submit.name", "NUL"),
        (5, field_bytes(1, os.urandom(32)) + field_bytes(1, os.urandom(32)) +
         field_bytes(4, b"run \xf5\x80\x80\x80"), "submit.name", "UTF-8"),  # > U+10FFFF
    ]
    c = greeted(addr)
    for body_field, body, name, kind in cases:
        r = c.call(request(body_field, body))
        expect(r, BAD_REQUEST, "%s with %s (%r)" % (name, kind, body[:40]), name)
        check(r is not None and kind in r[1], "the message says %s: %r" % (kind, r and r[1]))
    expect(c.call(PING), OK, "ping on the same connection after the bad strings")
    # the same job id without the junk still works, so the refusals above
    # were the strings' doing
    expect(c.call(request(6, field_bytes(1, job))), OK, "status of the job itself")
    c.close()
    # a name cut at the NUL was not stored as "cat.ply" either
    mesh = b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    c = greeted(addr)
    expect(c.call(put_mesh(b"cat.off\x00/../x", mesh)), BAD_REQUEST,
           "put_mesh of real bytes under a name with a NUL", "put_mesh.name")
    c.close()
    check(lacking(addr, hashlib.sha256(mesh).digest()), "nothing was stored for it")
    # before hello: refused and closed
    c = Conn(addr)
    expect(c.call(hello(client=b"mscd_wire\x00.py")), BAD_REQUEST,
           "hello with a NUL in its client name", "hello.client")
    check(c.closed(), "closed after a bad hello")
    c = Conn(addr)
    expect(c.call(request(6, field_bytes(1, nul_id))), BAD_REQUEST,
           "status with a NUL before hello", "status.job_id")
    check(c.closed(), "closed after it")
    ping_ok(addr, "after the bad strings")


def scenario_token_nul(addr, token):
    for junk in (b"\x00", b"\x00junk", b"\x00" + token.encode()):
        c = Conn(addr)
        expect(c.call(hello(token=token.encode() + junk)), BAD_REQUEST,
               "hello with the token followed by %r" % junk, "hello.token")
        check(c.closed(), "closed after it")
    c = Conn(addr)
    expect(c.call(hello(token=token.encode()[:-1] + b"\xff")), BAD_REQUEST,
           "hello with a token that is not UTF-8", "hello.token")
    c = Conn(addr)
    expect(c.call(hello(token=token)), OK, "hello with the right token")
    expect(c.call(PING), OK, "ping after the right token")
    c.close()


def scenario_hello(addr, options):
    """options: NAME=VALUE as mscd was started; the hello must say each."""
    # version 1 (and none at all): told to upgrade, naming both versions
    for version, what in ((1, "protocol version 1"), (None, "no protocol version")):
        c = Conn(addr)
        r = c.call(hello(version=version))
        expect(r, UNSUPPORTED_VERSION, "hello with %s" % what)
        if version == 1:
            check(r is not None and "version 1" in r[1] and "version 2" in r[1] and
                  "upgrade" in r[1], "the v1 client is told to upgrade: %r" % (r[1] if r else r,))
        check(c.closed(), "connection closed after %s" % what)
        c.close()
    c = Conn(addr)
    r = c.call_body(hello())
    check(r is not None and r[0] == OK, "hello of protocol 2: %r" % (r,))
    h = r[2] if r else {}
    c.close()

    def one(num):
        return h.get(num, [None])[0]

    def rng(num):
        v = one(num)
        if v is None:
            return None
        d = decode(v)
        return d.get(1, [None])[0], d.get(2, [None])[0]

    check(one(1) == PROTOCOL_VERSION and (one(2) or b"").startswith(b"mscd "),
          "hello says protocol %r, server %r" % (one(1), one(2)))
    # the ranges mscd checks parameters against (msc/profile.h, pipeline.h)
    want = {"extremities": (6, (2, 10)), "samples": (7, (2, 2000)), "keep": (8, (1, 256))}
    for name, (num, expected) in want.items():
        check(rng(num) == expected, "hello: %s range %r, expected %r" % (name, rng(num), expected))
    fixed = {"max_exhaustive_shapes": (9, 10), "max_result_entries": (10, 1 << 27),
             "max_hello_frame": (11, 65536)}
    for name, (num, expected) in fixed.items():
        check(one(num) == expected, "hello: %s = %r, expected %r" % (name, one(num), expected))
    fields = {"max_frame": 3, "max_vertices": 4, "max_shapes": 5, "hello_timeout": 12,
              "idle_timeout": 13, "frame_timeout": 14, "frame_min_rate": 15}
    for opt in options:
        name, value = opt.split("=", 1)
        key = name.replace("-", "_")
        check(one(fields[key]) == int(value),
              "hello: %s = %r, mscd was started with --%s %s" % (key, one(fields[key]), name, value))


def job_status(addr, job):
    c = greeted(addr)
    r = c.call_body(request(6, field_bytes(1, job)))
    c.close()
    check(r is not None and r[0] == OK and 1 in r[2], "status of %s: %r" % (job, r and r[:2]))
    return decode(r[2][1][0]) if r and 1 in r[2] else {}


def scenario_jobs(addr, failed, cancelled):
    JOB_ERROR_INVALID_MESH, JOB_ERROR_CANCELLED = 1, 4
    js = job_status(addr, failed)
    check(js.get(3) == [3], "failed job: state %r, expected FAILED (3)" % js.get(3))
    check(7 in js and js[7][0], "failed job: error text %r" % js.get(7))
    check(js.get(15) == [JOB_ERROR_INVALID_MESH],
          "failed job: error_code %r, expected JOB_ERROR_INVALID_MESH" % js.get(15))
    check(js.get(16) == [0], "failed job: retryable %r, expected false" % js.get(16))
    js = job_status(addr, cancelled)
    check(js.get(3) == [4], "cancelled job: state %r, expected CANCELLED (4)" % js.get(3))
    check(7 not in js, "cancelled job: no error text (got %r)" % js.get(7))
    check(js.get(15) == [JOB_ERROR_CANCELLED],
          "cancelled job: error_code %r, expected JOB_ERROR_CANCELLED" % js.get(15))
    check(js.get(16) == [1], "cancelled job: retryable %r, expected true" % js.get(16))


def scenario_sniff(addr, ply):
    data = open(ply, "rb").read()
    data += b"\n"  # a digest of its own, so it is checked here, not found stored
    c = greeted(addr)
    r = c.call_body(put_mesh("x.obj", data))
    check(r is not None and r[0] == OK and r[2].get(1) == [hashlib.sha256(data).digest()],
          "a PLY named x.obj, format unset (AUTO): stored by its bytes: %r" % (r and r[:2],))
    r = c.call_body(put_mesh("x.obj", data + b"\n", fmt=0))
    check(r is not None and r[0] == OK, "the same, format AUTO sent: %r" % (r and r[:2],))
    expect(c.call(put_mesh("x.ply", data + b"\n\n", fmt=3)), INVALID_MESH,
           "a PLY sent with format OBJ: read as OBJ, as asked", "x.ply")
    c.close()


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    scenario, addr, rest = argv[1], argv[2], argv[3:]
    if scenario == "garbage":
        scenario_garbage(addr, int(rest[0]))
    elif scenario == "hostile":
        scenario_hostile(addr, rest)
    elif scenario == "token":
        scenario_token(addr, rest[0])
    elif scenario == "busy":
        scenario_busy(addr, int(rest[0]))
    elif scenario == "strings":
        scenario_strings(addr, rest[0])
    elif scenario == "token_nul":
        scenario_token_nul(addr, rest[0])
    elif scenario == "hello":
        scenario_hello(addr, rest)
    elif scenario == "jobs":
        scenario_jobs(addr, rest[0], rest[1])
    elif scenario == "sniff":
        scenario_sniff(addr, rest[0])
    else:
        sys.exit(__doc__)
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
