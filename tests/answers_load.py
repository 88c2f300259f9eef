"""Clients that ask for large answers and never read them, for
tests/test_mscd_answers.sh (loopback; frames from build/python's msc_pb2,
/usr/bin/python3).

usage: answers_load.py HOST:PORT JOB SHAPE CONNS REQUESTS READY HOLD
  opens CONNS connections, each saying hello and then sending REQUESTS
  geometry requests for shape SHAPE of JOB at once without reading a
  byte; writes READY once all are sent, keeps them open HOLD seconds (or
  until READY is removed), then closes them."""
import os
import socket
import struct
import sys
import time

from msc import msc_pb2 as pb


def frame(req):
    data = req.SerializeToString()
    return struct.pack(">I", len(data)) + data


def main():
    host, port = sys.argv[1].rsplit(":", 1)
    job, shape, conns, requests = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
    ready, hold = sys.argv[6], float(sys.argv[7])
    hello = frame(pb.Request(hello=pb.HelloRequest(protocol_version=pb.WIRE_PROTOCOL_VERSION,
                                                   client="answers_load.py")))
    ask = frame(pb.Request(geometry=pb.GeometryRequest(job_id=job, shape=shape)))
    socks = []
    for _ in range(conns):
        s = socket.create_connection((host, int(port)), timeout=30)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        s.sendall(hello + ask * requests)
        socks.append(s)
    with open(ready, "w") as f:
        f.write("%d\n" % conns)
    end = time.monotonic() + hold
    while time.monotonic() < end and os.path.exists(ready):
        time.sleep(0.1)
    for s in socks:
        s.close()


if __name__ == "__main__":
    main()
