#!/usr/bin/env python3
"""Hostile connection load against a running mscd, for
tests/test_mscd_slowloris.sh (loopback only; frames built with mscd_wire).

usage: mscd_load.py SCENARIO HOST:PORT [ARGS...]   (exit status 0 = passed)
  siege READY IDLE TRICKLE STALLED FRAME_LEN DEADLINE_BASE MIN_RATE HOLD
      opens STALLED connections that say hello, announce a FRAME_LEN-byte
      frame and send all of it but 1 MiB, then stall; IDLE connections that
      say hello and stay silent; TRICKLE connections that say hello and then
      send a frame one byte every 2 s. Writes READY once all are open, then
      waits (at most HOLD s) for the daemon to close every trickling and
      stalled one, and checks each was closed at its deadline (DEADLINE_BASE
      + length / MIN_RATE s after its first byte) and every idle one is still
      open.
  deadlines HELLO_TIMEOUT FRAME_TIMEOUT
      a silent connection and one trickling a hello are closed after
      HELLO_TIMEOUT s; a frame over 64 KiB before hello is refused from its
      header; one of exactly 64 KiB is read (and refused as garbage); a peer
      that never reads its answers is left for FRAME_TIMEOUT + 2 s (the
      caller checks the daemon's log for its close).
  crowd TOKEN N_IDLE N_SILENT PINGS
      N_IDLE connections say hello with TOKEN and stay; N_SILENT never say
      hello and connect again 50 ms after the daemon closes one; meanwhile
      PINGS clients with TOKEN connect one after another and ping: every
      ping must be answered, and every idle connection still be open.
"""
import os
import resource
import select
import socket
import struct
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mscd_wire as w  # noqa: E402

TRICKLE_EVERY_S = 2.0
TRICKLE_FRAME_LEN = 1000
PRE_HELLO_MAX = 65536
MISSING_DIGESTS = 1000  # mscd's default --max-shapes
SLACK_S = 5.0  # how late past its deadline a close may be seen (busy machine)


def raise_fd_limit():
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < hard:
        resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))


class Peer:
    """One hostile connection and when its deadline should close it."""

    def __init__(self, kind, conn, first_byte_at, deadline_s):
        self.kind = kind
        self.conn = conn
        self.first_byte_at = first_byte_at
        self.deadline_s = deadline_s
        self.closed_after = None  # seconds after the first byte

    def mark_closed(self, now):
        if self.closed_after is None:
            self.closed_after = now - self.first_byte_at


def greeted(addr):
    """A connection past its hello; only a failure is reported (there are
    a thousand of them)."""
    c = w.Conn(addr)
    r = c.call(w.hello())
    if r is None or r[0] != w.OK:
        w.check(False, "hello -> %r" % (r,))
    return c


def open_stalled(addr, frame_len, base, rate):
    c = greeted(addr)
    chunk = b"\0" * (1 << 20)
    t0 = time.monotonic()
    c.send_raw(struct.pack(">I", frame_len))
    left = frame_len - len(chunk)  # all but the last MiB
    try:
        while left > 0:
            n = min(left, len(chunk))
            c.s.sendall(chunk[:n] if n < len(chunk) else chunk)
            left -= n
    except OSError as e:
        w.check(False, "stalled upload could send only %d of %d bytes "
                "within %.1f s: %s" % (frame_len - len(chunk) - left,
                                       frame_len, time.monotonic() - t0, e))
    return Peer("stalled", c, t0, base + frame_len / rate)


def open_trickler(addr, base, rate):
    c = greeted(addr)
    t0 = time.monotonic()
    c.send_raw(struct.pack(">I", TRICKLE_FRAME_LEN)[:1])
    p = Peer("trickling", c, t0, base + TRICKLE_FRAME_LEN / rate)
    p.sent = 1
    return p


def watch(peers, hold):
    """Polls until every peer is closed or hold s have passed; trickling
    peers get one more byte every TRICKLE_EVERY_S."""
    poller = select.poll()
    by_fd = {}
    for p in peers:
        fd = p.conn.s.fileno()
        by_fd[fd] = p
        poller.register(fd, select.POLLIN | select.POLLHUP | select.POLLERR)
    end = time.monotonic() + hold
    next_trickle = time.monotonic() + TRICKLE_EVERY_S
    frame = struct.pack(">I", TRICKLE_FRAME_LEN) + b"\0" * TRICKLE_FRAME_LEN
    while by_fd and time.monotonic() < end:
        wait = max(0.0, min(next_trickle, end) - time.monotonic())
        for fd, _ in poller.poll(wait * 1000):
            by_fd[fd].mark_closed(time.monotonic())
            poller.unregister(fd)
            del by_fd[fd]
        if time.monotonic() >= next_trickle:
            next_trickle += TRICKLE_EVERY_S
            for fd, p in list(by_fd.items()):
                if p.kind != "trickling" or p.sent >= len(frame) - 1:
                    continue
                try:
                    p.conn.s.send(frame[p.sent:p.sent + 1])
                    p.sent += 1
                except OSError:
                    p.mark_closed(time.monotonic())
                    poller.unregister(fd)
                    del by_fd[fd]


def summarize(kind, peers):
    mine = [p for p in peers if p.kind == kind]
    closed = [p.closed_after for p in mine if p.closed_after is not None]
    deadline = mine[0].deadline_s if mine else 0
    early = [t for t in closed if t < deadline - 0.5]
    late = [t for t in closed if t > deadline + SLACK_S]
    span = "%.1f..%.1f s" % (min(closed), max(closed)) if closed else "-"
    w.check(len(closed) == len(mine) and not early and not late,
            "%s: %d/%d closed by the daemon, %s after their first byte "
            "(deadline %.1f s)" % (kind, len(closed), len(mine), span,
                                   deadline))


def scenario_siege(addr, ready, n_idle, n_trickle, n_stalled, frame_len,
                   base, rate, hold):
    raise_fd_limit()
    t0 = time.monotonic()
    peers = [open_stalled(addr, frame_len, base, rate)
             for _ in range(n_stalled)]
    t1 = time.monotonic()
    idle = [greeted(addr) for _ in range(n_idle)]
    t2 = time.monotonic()
    peers += [open_trickler(addr, base, rate) for _ in range(n_trickle)]
    print("setup: %d stalled uploads in %.1f s, %d idle in %.1f s, "
          "%d trickling in %.1f s" % (n_stalled, t1 - t0, n_idle, t2 - t1,
                                      n_trickle, time.monotonic() - t2),
          flush=True)
    with open(ready + ".tmp", "w") as f:
        f.write("ready\n")
    os.rename(ready + ".tmp", ready)
    watch(peers, hold)
    summarize("trickling", peers)
    summarize("stalled", peers)
    # every idle connection still open: none readable (no EOF, no error)
    poller = select.poll()
    for c in idle:
        poller.register(c.s.fileno(), select.POLLIN | select.POLLHUP)
    gone = len(poller.poll(0))
    w.check(gone == 0, "idle: %d/%d still open" % (n_idle - gone, n_idle))
    r = idle[0].call(w.PING)
    w.expect(r, w.OK, "ping on an idle connection after the siege")
    for c in idle:
        c.close()


def closed_within(c, lo, hi, what):
    t0 = time.monotonic()
    c.s.settimeout(hi + SLACK_S)
    try:
        eof = c.s.recv(1) == b""
    except ConnectionResetError:
        eof = True
    except socket.timeout:
        eof = False
    t = time.monotonic() - t0
    w.check(eof and lo <= t <= hi + SLACK_S,
            "%s: closed after %.1f s (expected about %.1f..%.1f)" %
            (what, t, lo, hi))


def scenario_deadlines(addr, hello_timeout, frame_timeout):
    silent = w.Conn(addr)
    closed_within(silent, hello_timeout - 0.5, hello_timeout,
                  "a connection that never says hello")
    silent.close()

    # a hello trickled one byte every 0.5 s never completes in time
    c = w.Conn(addr)
    msg = w.hello()
    frame = struct.pack(">I", len(msg)) + msg
    t0 = time.monotonic()
    closed = False
    for i in range(len(frame)):
        try:
            c.s.send(frame[i:i + 1])
        except OSError:
            closed = True
            break
        r, _, _ = select.select([c.s], [], [], 0.5)
        if r:
            closed = c.s.recv(1) == b""
            break
    t = time.monotonic() - t0
    w.check(closed and hello_timeout - 0.5 <= t <= hello_timeout + SLACK_S,
            "a hello trickled a byte every 0.5 s: closed after %.1f s "
            "(hello timeout %.0f s)" % (t, hello_timeout))
    c.close()

    c = w.Conn(addr)
    c.send_raw(struct.pack(">I", PRE_HELLO_MAX + 1))
    w.expect(c.recv(), w.LIMIT_EXCEEDED, "a %d-byte frame before hello"
             % (PRE_HELLO_MAX + 1), "before hello")
    w.check(c.closed(), "closed after it")
    c.close()

    c = w.Conn(addr)
    w.expect(c.call(b"\xff" * PRE_HELLO_MAX), w.BAD_REQUEST,
             "a %d-byte garbage frame before hello is read" % PRE_HELLO_MAX)
    c.close()

    # a peer that sends requests but never reads the answers: once the
    # daemon's send blocks, the answer's deadline closes the connection
    host, port = addr.rsplit(":", 1)
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connect
    s.connect((host, int(port)))
    msg = w.hello()
    s.sendall(struct.pack(">I", len(msg)) + msg)
    many = w.request(3, b"".join(w.field_bytes(1, os.urandom(32))
                                 for _ in range(MISSING_DIGESTS)))
    frame = struct.pack(">I", len(many)) + many
    s.setblocking(False)
    sent, cap = 0, 1000 * len(frame)
    while sent < cap:
        try:
            sent += s.send(frame[sent % len(frame):])
        except BlockingIOError:
            _, ready, _ = select.select([], [s], [], 1.0)
            if not ready:
                break  # no progress for 1 s: the daemon stopped reading
    w.check(sent < cap, "requests pile up unread: %d bytes sent before the "
            "daemon stopped reading" % sent)
    # wait for the daemon to close it (it then resets the connection, its
    # receive buffer full of our unread requests); a loaded machine takes
    # longer to get there than the deadline alone
    end = time.time() + frame_timeout + 30
    while time.time() < end:
        try:
            s.send(b"\0")
        except (ConnectionResetError, BrokenPipeError):
            break
        except BlockingIOError:
            pass
        time.sleep(0.5)
    s.close()

    c = w.greeted(addr)
    w.expect(c.call(w.PING), w.OK, "hello and ping still work")
    c.close()


def scenario_crowd(addr, token, n_idle, n_silent, pings):
    import threading
    idle = []
    for _ in range(n_idle):
        c = w.Conn(addr)
        r = c.call(w.hello(token=token))
        w.check(r is not None and r[0] == w.OK, "idle client's hello -> %r" % (r,))
        idle.append(c)
    stop = threading.Event()
    reconnects = [0]

    def silent():
        while not stop.is_set():
            try:
                c = w.Conn(addr, timeout=1)
            except OSError:
                time.sleep(0.05)
                continue
            c.s.settimeout(0.5)
            while not stop.is_set():
                try:
                    if c.s.recv(1) == b"":
                        break  # closed by the daemon: come again
                except socket.timeout:
                    continue
                except OSError:
                    break
            c.close()
            reconnects[0] += 1
            time.sleep(0.05)

    threads = [threading.Thread(target=silent) for _ in range(n_silent)]
    for t in threads:
        t.start()
    time.sleep(1.0)  # the silent ones fill what the idle ones left
    answered = 0
    for i in range(pings):
        try:
            c = w.Conn(addr)
            r = c.call(w.hello(token=token))
            if r is not None and r[0] == w.OK:
                r = c.call(w.PING)
                answered += r is not None and r[0] == w.OK
            c.close()
        except OSError:
            pass
        time.sleep(0.1)
    stop.set()
    for t in threads:
        t.join()
    w.check(answered == pings, "%d of %d pings with a token answered beside %d idle clients "
            "and %d that never say hello (%d reconnects)" % (answered, pings, n_idle, n_silent,
                                                           reconnects[0]))
    open_idle = 0
    for c in idle:
        c.s.settimeout(5)
        r = c.call(w.PING)
        open_idle += r is not None and r[0] == w.OK
        c.close()
    w.check(open_idle == n_idle, "%d of %d idle clients still served" % (open_idle, n_idle))


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    scenario, addr, rest = argv[1], argv[2], argv[3:]
    if scenario == "siege" and len(rest) == 8:
        scenario_siege(addr, rest[0], int(rest[1]), int(rest[2]), int(rest[3]),
                       int(rest[4]), float(rest[5]), float(rest[6]),
                       float(rest[7]))
    elif scenario == "deadlines" and len(rest) == 2:
        scenario_deadlines(addr, float(rest[0]), float(rest[1]))
    elif scenario == "crowd" and len(rest) == 4:
        scenario_crowd(addr, rest[0], int(rest[1]), int(rest[2]), int(rest[3]))
    else:
        sys.exit(__doc__)
    if w.failures:
        print("%d check(s) failed" % len(w.failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
