"""Checks the registered PLY files of `msc-client fetch --format registered`
(used by tests/test_mscd_e2e.sh, with /usr/bin/python3 and numpy) against
what they are made of, recomputed here from the coloured PLYs of
`--format ply` (each shape's own geometry) and the vertex maps from the
reference (`--format vertices`, MAPDIR/REF-K.txt): every file has the
reference's vertices and triangles; vertex v of shape k's file is vertex
map[v] of shape k; the stretch is as docs/cli.md defines it; the folded
flags are as defined, on meshes wound consistently outward as msc-synth
writes them; and, on a collection whose maps are right, a quarter of the
triangles at most fold (a mirrored map folds most).

usage: registered_check.py RESULT.json PLYDIR MAPDIR REF REGDIR"""
import json
import os
import sys

import numpy as np

from ply_check import read_ply


def read_registered(path):
    with open(path, 'rb') as f:
        data = f.read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    header = data[:end].decode().split('\n')
    nv = int([h for h in header if h.startswith('element vertex')][0].split()[2])
    nf = int([h for h in header if h.startswith('element face')][0].split()[2])
    assert 'property float stretch' in header and 'property uchar folded' in header, header
    vdt = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('s', '<f4')])
    fdt = np.dtype([('n', 'u1'), ('i', '<i4', 3), ('folded', 'u1')])
    verts = np.frombuffer(data, vdt, nv, end)
    faces = np.frombuffer(data, fdt, nf, end + nv * vdt.itemsize)
    assert end + nv * vdt.itemsize + nf * fdt.itemsize == len(data), 'trailing bytes'
    return verts, faces


def name_of(s):
    return '%03d-%s.ply' % (s['index'], os.path.splitext(s['name'])[0])


def main():
    r = json.load(open(sys.argv[1]))
    plydir, mapdir, ref, regdir = sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
    shapes = r['shapes']
    rv, rf = read_ply(os.path.join(plydir, name_of(shapes[ref])))
    xr = np.stack([rv['x'], rv['y'], rv['z']], 1).astype(float)
    tri = rf['i'].astype(int)
    for s in shapes:
        k = s['index']
        gv, gf = read_ply(os.path.join(plydir, name_of(s)))
        xk = np.stack([gv['x'], gv['y'], gv['z']], 1).astype(float)
        m = (np.arange(len(xr)) if k == ref else
             np.loadtxt(os.path.join(mapdir, '%d-%d.txt' % (ref, k)), dtype=int))
        verts, faces = read_registered(os.path.join(regdir, name_of(s)))
        assert len(verts) == len(xr) and len(faces) == len(tri), (len(verts), len(faces))
        assert np.array_equal(faces['i'], tri), 'shape %d: not the reference triangles' % k
        x = np.stack([verts['x'], verts['y'], verts['z']], 1).astype(float)
        assert np.array_equal(x, xk[m]), 'shape %d: a vertex not at its image' % k
        # stretch: incident edge lengths (once per triangle) over the reference's
        num, den = np.zeros(len(xr)), np.zeros(len(xr))
        for c in range(3):
            a, b = tri[:, c], tri[:, (c + 1) % 3]
            ls = np.linalg.norm(x[a] - x[b], axis=1)
            lr = np.linalg.norm(xr[a] - xr[b], axis=1)
            for v in (a, b):
                np.add.at(num, v, ls)
                np.add.at(den, v, lr)
        want = np.where(den > 0, num / np.where(den > 0, den, 1), -1)
        assert np.allclose(verts['s'], want, rtol=1e-4, atol=1e-5), 'shape %d: stretch' % k
        # folds: the image of a reference triangle against shape k's
        # outward vertex normals at its corners
        gt = gf['i'].astype(int)
        fn = np.cross(xk[gt[:, 1]] - xk[gt[:, 0]], xk[gt[:, 2]] - xk[gt[:, 0]])
        vn = np.zeros_like(xk)
        for c in range(3):
            np.add.at(vn, gt[:, c], fn)
        u = m[tri]
        n = np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]])
        side = np.einsum('ij,ij->i', n, vn[u[:, 0]] + vn[u[:, 1]] + vn[u[:, 2]])
        collapsed = (u[:, 0] == u[:, 1]) | (u[:, 1] == u[:, 2]) | (u[:, 0] == u[:, 2])
        want_f = np.where(collapsed, 2, (side < 0).astype(int))
        assert np.array_equal(faces['folded'], want_f), 'shape %d: folded flags' % k
        # a right nearest-vertex map folds a few percent (neighbours
        # landing out of order), a mirrored one most
        frac = (faces['folded'] == 1).mean()
        assert frac < 0.25, 'shape %d: %.1f%% of triangles fold' % (k, 100 * frac)
        print('shape %d: %d of %d triangles folded or collapsed, stretch median %.3f'
              % (k, (faces['folded'] != 0).sum(), len(tri), np.median(verts['s'])))


if __name__ == '__main__':
    main()
