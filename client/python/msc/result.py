"""A fetched result (msc.Result), checked once, with its maps as numpy arrays.

The result comes from the network, so every count and index in it is
bounded here before anything follows it, as client/result_check.c does for
msc-client: a Result that breaks proto/README.md ("Results") raises
msc.ProtocolError instead of giving wrong maps or out-of-range indices.
"""
import math
import operator
import os
from collections import namedtuple

import numpy as np

from .errors import InvalidArgument, ProtocolError, sanitize
from .status import job_id_ok, params_dict

class Shape(namedtuple("Shape", "index name sha256 vertices faces extremities samples "
                       "oriented warnings")):
    """One shape of a result: sha256 is hex; vertices and faces are counts
    (n_vertices and n_faces say so too: trimesh's .vertices is an array);
    extremities and samples are vertex ids (numpy arrays); warnings, what
    was odd about its mesh (a tuple of sentences, empty when nothing was)."""
    __slots__ = ()

    @property
    def n_vertices(self):
        return self.vertices

    @property
    def n_faces(self):
        return self.faces
# The quality of the map between shapes k < l; orientation is None when
# the check is off for the pair.
Pair = namedtuple("Pair", "k l distortion orientation flip_suspect")


# Every shape on the reference's connectivity (Result.registration):
# vertices (M, V_ref, 3), faces (F_ref, 3) wound outward when known,
# stretch (M, V_ref) and folded (M, F_ref; None when a winding is unknown),
# as docs/cli.md ("Registered meshes") defines them.
Registration = namedtuple("Registration", "reference vertices faces stretch folded")


def _ply_name(shape):
    """NNN-name.ply as msc-client names a shape's file: the name's bytes
    outside [A-Za-z0-9._-] replaced by '_', at most 95 of them, the
    extension dropped; 'shape' for an empty or hidden name."""
    keep = b"abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_."
    base = bytes(c if c in keep else ord("_") for c in shape.name.encode("utf-8")[:95])
    dot = base.rfind(b".")
    if dot > 0:
        base = base[:dot]
    name = base.decode("ascii") if base and not base.startswith(b".") else "shape"
    return "%03d-%s.ply" % (shape.index, name)


def _ids(values):
    return np.fromiter(values, dtype=np.int64, count=len(values))


def _is_permutation(a, n):
    return len(a) == n and np.array_equal(np.sort(a), np.arange(n))


def _check(ok, why):
    if not ok:
        raise ProtocolError("mscd sent an invalid result: " + why)


class Result:
    """job_id, name, params (dict), shapes (list of Shape), pairs (list of
    Pair, in the order (0,1), (0,2), ..., (M-2,M-1)), path (M-1 extremity
    permutations), distortion (D), distortion_path (D-tilde),
    orientation_weight (the refined variant's lambda the result was chosen
    with; 0 for the paper variant, None from an older daemon), universe
    ((M, N-hat) array: row m holds shape m's samples as points of the
    collection's universe, shape 0's samples; every pair map follows from
    it) and universe_extremities ((M, N)), both None from an older daemon, timing
    (seconds per stage), profiles_hit, profiles_computed, raw (the
    msc.Result message).

    vertex_map and transfer ask the daemon through the client that fetched
    the result; once that client is closed (after its `with` block), they
    connect anew to the same daemon with the same token."""

    def __init__(self, raw, client=None):
        self.raw = raw
        self._client = client
        self._vertex_maps = {}
        _check(job_id_ok(raw.job_id), "malformed job id")
        self.job_id = raw.job_id
        self.name = sanitize(raw.name) if raw.HasField("name") else None
        try:
            self.params = params_dict(raw.params)
        except ProtocolError as e:
            _check(False, str(e))
        M, N, NH = len(raw.shapes), raw.params.extremities, raw.params.samples
        _check(M >= 2, "%d shapes; a result has at least 2" % M)
        _check(1 <= N <= NH, "%d extremities and %d samples (need 1 <= N <= N-hat)" % (N, NH))
        _check(len(raw.path) == M - 1 and len(raw.pairs) == M * (M - 1) // 2,
               "%d path maps and %d pair maps for %d shapes" % (len(raw.path), len(raw.pairs), M))
        t = raw.timing
        _check(all(map(math.isfinite, (raw.distortion, raw.distortion_path,
                                       t.profile_s, t.graph_s, t.path_s))),
               "a non-finite distortion or timing")
        self.distortion = raw.distortion
        self.distortion_path = raw.distortion_path
        self.orientation_weight = (raw.orientation_weight
                                   if raw.HasField("orientation_weight") else None)
        _check(self.orientation_weight is None or 0 <= self.orientation_weight <= 1,
               "orientation weight %r is not in [0, 1]" % (self.orientation_weight,))
        self.timing = {"profile": t.profile_s, "graph": t.graph_s, "path": t.path_s}
        self.profiles_hit = raw.profiles_hit
        self.profiles_computed = raw.profiles_computed
        self.shapes = [self._shape(m, s, N, NH) for m, s in enumerate(raw.shapes)]
        self.path = []
        for m, p in enumerate(raw.path):
            perm = _ids(p.perm)
            _check(_is_permutation(perm, N),
                   "path map %d is not a permutation of the %d extremities" % (m, N))
            self.path.append(perm)
        # Index maps of each pair k < l: entry i is the index on shape l of
        # extremity (sample) i of shape k.
        self._ext, self._smp = {}, {}
        self.pairs = []
        expected = ((k, l) for k in range(M) for l in range(k + 1, M))
        for pm, (k, l) in zip(raw.pairs, expected):
            f = getattr(pm, "from")  # `from` is a Python keyword
            _check((f, pm.to) == (k, l), "pair (%d, %d) where (%d, %d) belongs" % (f, pm.to, k, l))
            ext, smp = _ids(pm.extremities), _ids(pm.samples)
            _check(_is_permutation(ext, N) and _is_permutation(smp, NH),
                   "the map from shape %d to %d is not a bijection of %d extremities "
                   "and %d samples" % (k, l, N, NH))
            has_o = pm.HasField("orientation")
            _check(math.isfinite(pm.distortion) and (not has_o or 0 <= pm.orientation <= 1),
                   "the map from shape %d to %d has a non-finite distortion or an "
                   "orientation outside [0, 1]" % (k, l))
            self._ext[k, l], self._smp[k, l] = ext, smp
            self.pairs.append(Pair(k, l, pm.distortion, pm.orientation if has_o else None,
                                   pm.HasField("flip_suspect") and pm.flip_suspect))
        self.universe = self.universe_extremities = None
        if any(len(s.universe_samples) or len(s.universe_extremities) for s in raw.shapes):
            self.universe = self._universe(raw, "universe_samples", NH, self._smp)
            self.universe_extremities = self._universe(raw, "universe_extremities", N,
                                                       self._ext)

    def __repr__(self):
        return "<msc.Result %s: %d shapes, %d samples, D=%.4g>" % (
            self.job_id, len(self.shapes), self.params["samples"], self.distortion)

    @staticmethod
    def _universe(raw, field, n, maps):
        """Every shape's `field`, checked: bijections, shape 0's the identity,
        every pair map what they say."""
        u = []
        for m, s in enumerate(raw.shapes):
            a = _ids(getattr(s, field))
            _check(_is_permutation(a, n), "shape %d: its %s are not a bijection of %d"
                   % (m, field, n))
            u.append(a)
        u = np.array(u)
        _check(np.array_equal(u[0], np.arange(n)), "shape 0's %s are not the universe" % field)
        for (k, l), mp in maps.items():
            _check(np.array_equal(u[l][mp], u[k]),
                   "the map from shape %d to %d is not what the universe says" % (k, l))
        return u

    @staticmethod
    def _shape(m, s, N, NH):
        _check(s.index == m, "shape %d has index %d" % (m, s.index))
        _check(len(s.sha256) == 32, "shape %d: a SHA-256 of %d bytes" % (m, len(s.sha256)))
        ext, smp = _ids(s.extremities), _ids(s.samples)
        _check(len(ext) == N and len(smp) == NH,
               "shape %d has %d extremities and %d samples, the job asked for %d and %d"
               % (m, len(ext), len(smp), N, NH))
        _check(s.vertices >= 1 and ext.max() < s.vertices and smp.max() < s.vertices,
               "shape %d: a vertex id beyond its %d vertices" % (m, s.vertices))
        # Unset means the check was on (as msc-client's JSON writes it).
        oriented = not s.HasField("oriented") or s.oriented
        return Shape(m, sanitize(s.name), s.sha256.hex(), s.vertices, s.faces, ext, smp, oriented,
                     tuple(sanitize(w) for w in s.warnings))

    def _pair_args(self, k, l):
        try:
            k, l = operator.index(k), operator.index(l)
        except TypeError:
            raise InvalidArgument("shape indices must be integers") from None
        M = len(self.shapes)
        if not (0 <= k < M and 0 <= l < M) or k == l:
            raise InvalidArgument("shapes (%d, %d): need two different shape indices "
                                  "from 0 to %d" % (k, l, M - 1))
        return k, l

    def pair(self, k, l):
        """The Pair (quality) of the map between shapes k and l, either order."""
        k, l = sorted(self._pair_args(k, l))
        return self.pairs[k * len(self.shapes) - k * (k + 1) // 2 + (l - k - 1)]

    def _point_map(self, k, l, kind, maps):
        k, l = self._pair_args(k, l)
        a, b = getattr(self.shapes[k], kind), getattr(self.shapes[l], kind)
        if k < l:
            return np.column_stack((a, b[maps[k, l]]))
        # The reverse of l -> k: row i is point i of shape k, whose partner
        # is the point of l that maps to it (the inverse permutation).
        return np.column_stack((a, b[np.argsort(maps[l, k])]))

    def samples(self, k, l):
        """(N-hat, 2) array: row i is [sample i of shape k, its vertex on shape l]."""
        return self._point_map(k, l, "samples", self._smp)

    def extremities(self, k, l):
        """(N, 2) array: row i is [extremity i of shape k, its vertex on shape l]."""
        return self._point_map(k, l, "extremities", self._ext)

    def vertex_map(self, k, l):
        """(V_k,) array: entry v is the vertex of shape l that vertex v of
        shape k maps to. Asked of the daemon once, then kept (read-only)."""
        k, l = self._pair_args(k, l)
        if (k, l) not in self._vertex_maps:
            vertices = self._asker().vertex_map_raw(self.job_id, k, l)
            vk, vl = self.shapes[k].vertices, self.shapes[l].vertices
            if len(vertices) != vk:
                raise ProtocolError("mscd sent a vertex map from shape %d to %d with %d "
                                    "entries; shape %d has %d vertices" % (k, l, len(vertices), k, vk))
            m = _ids(vertices)
            if vk and m.max() >= vl:
                raise ProtocolError("mscd sent a vertex map from shape %d to %d with a "
                                    "vertex id beyond the %d vertices of shape %d" % (k, l, vl, l))
            m.flags.writeable = False
            self._vertex_maps[k, l] = m
        return self._vertex_maps[k, l]

    def _asker(self):
        """The client to ask the daemon with: the one that fetched the
        result or, once that is closed (after its `with` block, say), a
        connection of its own to the same daemon with the same token."""
        if self._client is None:
            raise InvalidArgument("this result has no client to ask the daemon with")
        if self._client.closed:
            self._client = self._client.reopened()
        return self._client

    def geometry(self, k):
        """Shape k as the daemon read it: (xyz (V_k, 3) float array,
        triangles (F_k, 3) int array in the file's winding, reversed
        (F_k,) bool array, True where the daemon's outward winding reverses
        the triangle, or None when the mesh could not be wound)."""
        k = operator.index(k)
        if not 0 <= k < len(self.shapes):
            raise InvalidArgument("shape %d: the result has shapes 0..%d"
                                  % (k, len(self.shapes) - 1))
        xyz, tri, rev = self._asker().geometry_raw(self.job_id, k)
        V = self.shapes[k].vertices
        if len(xyz) != 3 * V or len(tri) % 3:
            raise ProtocolError("mscd sent geometry of shape %d that does not fit its %d "
                                "vertices" % (k, V))
        xyz = np.array(xyz, dtype=float).reshape(V, 3)
        tri = _ids(tri).reshape(-1, 3)
        if not np.isfinite(xyz).all() or (len(tri) and tri.max() >= V):
            raise ProtocolError("mscd sent geometry of shape %d with a non-finite "
                                "coordinate or a triangle beyond its vertices" % k)
        if rev is not None:
            rev = np.frombuffer(rev, dtype=np.uint8)
            if len(rev) != len(tri) or rev.max(initial=0) > 1:
                raise ProtocolError("mscd sent geometry of shape %d with a winding that "
                                    "does not fit its triangles" % k)
            rev = rev.astype(bool)
        return xyz, tri, rev

    def default_reference(self):
        """The shape of least total distortion to the others (ties: the
        lower index): the reference of registration() by default."""
        total = np.zeros(len(self.shapes))
        for p in self.pairs:
            total[p.k] += p.distortion
            total[p.l] += p.distortion
        return int(np.argmin(total))

    def registration(self, reference=None):
        """Every shape on the reference's connectivity (a Registration):
        vertex v of shape k at the vertex of k that reference vertex v maps
        to (vertex_map(reference, k)), with stretch and folds per shape, as
        `msc-client fetch --format registered` writes them."""
        ref = self.default_reference() if reference is None else operator.index(reference)
        xr, tri, rev_r = self.geometry(ref)
        if rev_r is not None:
            tri = np.where(rev_r[:, None], tri[:, [0, 2, 1]], tri)
        M, V = len(self.shapes), len(xr)
        X = np.empty((M, V, 3))
        stretch = np.empty((M, V))
        folded = None if rev_r is None else np.zeros((M, len(tri)), dtype=np.uint8)
        lr = [np.linalg.norm(xr[tri[:, c]] - xr[tri[:, (c + 1) % 3]], axis=1) for c in range(3)]
        for k in range(M):
            xk, tk, rev_k = (xr, tri, None) if k == ref else self.geometry(k)
            m = np.arange(V) if k == ref else self.vertex_map(ref, k)
            X[k] = x = xk[m]
            num, den = np.zeros(V), np.zeros(V)
            for c in range(3):
                a, b = tri[:, c], tri[:, (c + 1) % 3]
                ls = np.linalg.norm(x[a] - x[b], axis=1)
                for v in (a, b):
                    np.add.at(num, v, ls)
                    np.add.at(den, v, lr[c])
            stretch[k] = np.where(den > 0, num / np.where(den > 0, den, 1), -1)
            if folded is None:
                continue
            if k != ref:
                if rev_k is None:
                    folded = None
                    continue
                tk = np.where(rev_k[:, None], tk[:, [0, 2, 1]], tk)
            fn = np.cross(xk[tk[:, 1]] - xk[tk[:, 0]], xk[tk[:, 2]] - xk[tk[:, 0]])
            vn = np.zeros_like(xk)
            for c in range(3):
                np.add.at(vn, tk[:, c], fn)
            u = m[tri]
            n = np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]])
            side = np.einsum("ij,ij->i", n, vn[u[:, 0]] + vn[u[:, 1]] + vn[u[:, 2]])
            collapsed = (u[:, 0] == u[:, 1]) | (u[:, 1] == u[:, 2]) | (u[:, 0] == u[:, 2])
            folded[k] = np.where(collapsed, 2, side < 0)
        return Registration(ref, X, tri, stretch, folded)

    def write_registered(self, directory, reference=None):
        """Writes every shape on the reference's connectivity as
        directory/NNN-name.ply (created if missing), the files `msc-client
        fetch --format registered -o directory` writes: binary PLY with x y
        z and stretch per vertex, the reference's triangles and, when the
        windings are known, folded per triangle. Returns the paths."""
        g = self.registration(reference)
        os.makedirs(directory, exist_ok=True)
        nv, nf = g.vertices.shape[1], len(g.faces)
        head = ("ply\nformat binary_little_endian 1.0\ncomment registered by msc-client\n"
                "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                "property float stretch\nelement face %d\n"
                "property list uchar int vertex_indices\n%send_header\n"
                % (nv, nf, "property uchar folded\n" if g.folded is not None else ""))
        vdt = np.dtype([("xyz", "<f4", 3), ("stretch", "<f4")])
        fdt = np.dtype([("n", "u1"), ("i", "<i4", 3)] +
                       ([("folded", "u1")] if g.folded is not None else []))
        paths = []
        for k, shape in enumerate(self.shapes):
            v = np.empty(nv, vdt)
            v["xyz"], v["stretch"] = g.vertices[k], g.stretch[k]
            f = np.empty(nf, fdt)
            f["n"], f["i"] = 3, g.faces
            if g.folded is not None:
                f["folded"] = g.folded[k]
            path = os.path.join(directory, _ply_name(shape))
            with open(path, "wb") as out:
                out.write(head.encode())
                out.write(v.tobytes())
                out.write(f.tobytes())
            paths.append(path)
        return paths

    def registered(self, reference=None):
        """(M, V_ref, 3) array: every shape on the reference's vertices
        (registration(reference).vertices), so that a PCA of the collection
        is one line."""
        return self.registration(reference).vertices

    def transfer(self, k, l, values):
        """Per-vertex values of shape k (labels, numbers, or rows of an array
        with V_k rows) carried to shape l: vertex u of shape l takes
        values[vertex_map(l, k)[u]], so every vertex of l gets one."""
        k, l = self._pair_args(k, l)
        values = np.asarray(values)
        if values.ndim == 0 or values.shape[0] != self.shapes[k].vertices:
            raise InvalidArgument("transfer from shape %d needs one value per vertex (%d), "
                                  "got %s" % (k, self.shapes[k].vertices,
                                              "a scalar" if values.ndim == 0 else values.shape[0]))
        return values[self.vertex_map(l, k)]
