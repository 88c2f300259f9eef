#!/usr/bin/python3
"""Writes the seed corpora of tests/fuzz/corpus/<harness>/ (committed; run
again only when the protocol or a format changes):

  PYTHONPATH=build/python /usr/bin/python3 tests/fuzz/make_seeds.py

Seeds are small valid inputs of every kind a harness takes: a tetrahedron
and a quad-faced box in each mesh format (STL: the box's quads split), one frame of each request type,
and one connection's worth of requests for the handlers."""
import hashlib
import os
import struct

from msc import msc_pb2 as pb

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
BOX_V = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
BOX_F = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def ply_ascii(v, f):
    head = ("ply\nformat ascii 1.0\ncomment seed\nelement vertex %d\nproperty float x\n"
            "property float y\nproperty float z\nelement face %d\n"
            "property list uchar int vertex_indices\nend_header\n" % (len(v), len(f)))
    body = "".join("%g %g %g\n" % p for p in v) + "".join(
        "%d %s\n" % (len(t), " ".join(map(str, t))) for t in f)
    return (head + body).encode()


def ply_binary(v, f, big):
    e, name = (">", "big") if big else ("<", "little")
    head = ("ply\nformat binary_%s_endian 1.0\nelement vertex %d\nproperty float x\n"
            "property float y\nproperty float z\nproperty uchar red\nelement face %d\n"
            "property list uchar int vertex_indices\nend_header\n" % (name, len(v), len(f)))
    body = b"".join(struct.pack(e + "fffB", *p, 7) for p in v)
    body += b"".join(struct.pack(e + "B%di" % len(t), len(t), *t) for t in f)
    return head.encode() + body


def off(v, f):
    return ("OFF\n# seed\n%d %d 0\n" % (len(v), len(f)) + "".join("%g %g %g\n" % p for p in v)
            + "".join("%d %s\n" % (len(t), " ".join(map(str, t))) for t in f)).encode()


def obj(v, f):
    return ("# seed\no shape\n" + "".join("v %g %g %g\n" % p for p in v) + "vn 0 0 1\n" +
            "".join("f %s\n" % " ".join("%d//1" % (i + 1) for i in t) for t in f)).encode()


def triangles(f):
    return [(t[0], t[i], t[i + 1]) for t in f for i in range(1, len(t) - 1)]


def stl_ascii(v, f):
    facet = ("facet normal 0 0 1\n outer loop\n%s endloop\nendfacet\n")
    return ("solid seed\n" + "".join(facet % "".join("  vertex %g %g %g\n" % v[i] for i in t)
                                     for t in triangles(f)) + "endsolid seed\n").encode()


def stl_binary(v, f):
    tri = triangles(f)
    return (b"solid seed (binary)".ljust(80, b" ") + struct.pack("<I", len(tri)) +
            b"".join(struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *v[i]) for i in t)
                     + b"\0\0" for t in tri))


def meshes():
    out = {}
    for tag, v, f in (("tet", TET_V, TET_F), ("box", BOX_V, BOX_F)):
        out[tag + ".ply"] = ply_ascii(v, f)
        out[tag + "_le.ply"] = ply_binary(v, f, False)
        out[tag + "_be.ply"] = ply_binary(v, f, True)
        out[tag + ".off"] = off(v, f)
        out[tag + ".obj"] = obj(v, f)
        out[tag + ".stl"] = stl_ascii(v, f)
        out[tag + "_b.stl"] = stl_binary(v, f)
    return out


def frame(msg):
    b = msg.SerializeToString()
    return struct.pack(">I", len(b)) + b


def requests():
    tet = ply_ascii(TET_V, TET_F)
    digest = hashlib.sha256(tet).digest()
    r = {}
    r["hello"] = pb.Request(hello=pb.HelloRequest(protocol_version=2, client="seed"))
    r["ping"] = pb.Request(ping=pb.PingRequest())
    r["missing"] = pb.Request(missing=pb.MissingRequest(sha256=[digest, b"\0" * 32]))
    r["put_mesh"] = pb.Request(put_mesh=pb.PutMeshRequest(name="tet.ply", format=pb.MESH_FORMAT_PLY,
                                                          data=tet))
    r["submit"] = pb.Request(submit=pb.SubmitRequest(
        sha256=[digest, digest], names=["a.ply", "b.ply"], name="seed",
        params=pb.Params(extremities=4, samples=10, keep=8)))
    r["status"] = pb.Request(status=pb.StatusRequest(job_id="j000001"))
    r["fetch"] = pb.Request(fetch=pb.FetchRequest(job_id="j000001"))
    r["cancel"] = pb.Request(cancel=pb.CancelRequest(job_id="j000001"))
    r["list"] = pb.Request(list=pb.ListRequest(limit=10))
    r["stats"] = pb.Request(stats=pb.StatsRequest())
    r["vertex_map"] = pb.Request(vertex_map=pb.VertexMapRequest(job_id="j000001", **{"from": 0, "to": 1}))
    r["geometry"] = pb.Request(geometry=pb.GeometryRequest(job_id="j000001", shape=0))
    r["delete"] = pb.Request(**{"delete": pb.DeleteRequest(job_id="j000001")})
    return r


def write(harness, name, data):
    d = os.path.join(ROOT, harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as fh:
        fh.write(data)


def main():
    for name, data in meshes().items():
        for h in ("fuzz_mesh_read", "fuzz_mesh_plan"):
            write(h, name, data)
        if name.endswith(".ply"):
            write("fuzz_ply_header", name, data)
    reqs = requests()
    for name, msg in reqs.items():
        write("fuzz_request_decode", name, msg.SerializeToString())
    # Streams: one frame, several, a cut one, an empty one.
    write("fuzz_frame", "one", frame(reqs["hello"]))
    write("fuzz_frame", "three", frame(reqs["hello"]) + frame(reqs["put_mesh"]) +
          frame(reqs["ping"]))
    write("fuzz_frame", "cut", frame(reqs["submit"])[:-3])
    write("fuzz_frame", "empty_frame", struct.pack(">I", 0))
    # Connections: hello, then each request; one full session.
    hello = frame(reqs["hello"])
    for name, msg in reqs.items():
        if name != "hello":
            write("fuzz_handlers", name, hello + frame(msg))
    write("fuzz_handlers", "session", hello + b"".join(
        frame(reqs[k]) for k in ("missing", "put_mesh", "missing", "submit", "list", "stats",
                                 "status", "cancel", "delete", "ping")))
    write("fuzz_handlers", "no_hello", frame(reqs["ping"]))
    write("fuzz_handlers", "old_hello", frame(pb.Request(hello=pb.HelloRequest(
        protocol_version=1, client="seed"))) + frame(reqs["ping"]))


if __name__ == "__main__":
    main()
