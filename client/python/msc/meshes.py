"""Meshes held in memory, for submit: a (V, F) pair of arrays or an object
with .vertices and .faces (a trimesh.Trimesh, say) becomes the bytes of a
binary PLY, made here and uploaded without touching the disk.

The bytes depend only on the arrays (coordinates as float32, which is what
mscd's reader takes in binary PLY; int32 triangle indices), so the same
mesh gives the same SHA-256 every time and the daemon's cache knows it
again.
"""
import numpy as np

from .errors import InvalidArgument


def is_mesh(item):
    """True for what as_ply takes (not a path)."""
    if hasattr(item, "vertices") and hasattr(item, "faces"):
        return True
    return isinstance(item, (tuple, list)) and len(item) == 2 and all(
        hasattr(a, "__len__") and not isinstance(a, (str, bytes)) for a in item)


def as_ply(item, index):
    """(name, bytes) of a mesh given as arrays: the name is the object's
    file name where it has one (trimesh's metadata), else mesh_NNN.ply."""
    if hasattr(item, "vertices") and hasattr(item, "faces"):
        vertices, faces = item.vertices, item.faces
        meta = getattr(item, "metadata", None)
        name = meta.get("file_name") if isinstance(meta, dict) else None
    else:
        vertices, faces = item
        name = None
    name = name if isinstance(name, str) and name else "mesh_%03d.ply" % index
    what = "mesh %d (%s)" % (index, name)
    try:
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces)
    except (TypeError, ValueError) as e:
        raise InvalidArgument("%s: vertices and faces must be arrays: %s" % (what, e)) from None
    if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3:
        raise InvalidArgument("%s: vertices must be a (V, 3) array with V >= 3, not %s"
                              % (what, v.shape))
    if not np.all(np.isfinite(v)):
        raise InvalidArgument("%s: a vertex coordinate is not finite" % what)
    if f.ndim != 2 or f.shape[1] != 3 or len(f) < 1 or not np.issubdtype(f.dtype, np.integer):
        raise InvalidArgument("%s: faces must be an (F, 3) array of integer vertex indices, "
                              "not %s of %s" % (what, f.shape, f.dtype))
    if f.min() < 0 or f.max() >= len(v):
        raise InvalidArgument("%s: a face names vertex %d; there are %d vertices (0..%d)"
                              % (what, f.min() if f.min() < 0 else f.max(), len(v), len(v) - 1))
    header = ("ply\nformat binary_little_endian 1.0\ncomment made by msc (Python)\n"
              "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
              "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
              % (len(v), len(f))).encode("ascii")
    rows = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    rows["n"] = 3
    rows["i"] = f
    return name, header + v.astype("<f4").tobytes() + rows.tobytes()
