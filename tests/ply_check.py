"""Checks the coloured PLY files of `msc-client fetch --format ply` (used by
tests/test_mscd_e2e.sh, with /usr/bin/python3 and numpy): each file has the
vertex and face counts of its shape in the fetched result, faces are
triangles within range, and, on a same-connectivity collection (vertex v
of every shape is the same point), corresponding vertices share colours.

usage: ply_check.py RESULT.json DIR"""
import json
import os
import sys

import numpy as np


def read_ply(path):
    with open(path, 'rb') as f:
        data = f.read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    header = data[:end].decode().split('\n')
    assert header[1] == 'format binary_little_endian 1.0', header[1]
    nv = int([h for h in header if h.startswith('element vertex')][0].split()[2])
    nf = int([h for h in header if h.startswith('element face')][0].split()[2])
    vdt = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('r', 'u1'), ('g', 'u1'), ('b', 'u1')])
    verts = np.frombuffer(data, vdt, nv, end)
    fdt = np.dtype([('n', 'u1'), ('i', '<i4', 3)])
    faces = np.frombuffer(data, fdt, nf, end + nv * vdt.itemsize)
    assert end + nv * vdt.itemsize + nf * fdt.itemsize == len(data), 'trailing bytes'
    return verts, faces


def main():
    r = json.load(open(sys.argv[1]))
    colours = []
    for s in r['shapes']:
        name = os.path.splitext(s['name'])[0]
        verts, faces = read_ply(os.path.join(sys.argv[2], '%03d-%s.ply' % (s['index'], name)))
        assert len(verts) == s['vertices'], (len(verts), s['vertices'])
        assert len(faces) == s['faces'], (len(faces), s['faces'])
        assert (faces['n'] == 3).all() and faces['i'].min() >= 0 and faces['i'].max() < len(verts)
        rgb = np.stack([verts['r'], verts['g'], verts['b']], 1).astype(float)
        assert rgb.std(0).min() > 20, 'colours do not vary: %s' % rgb.std(0)
        colours.append(rgb)
    for k, rgb in enumerate(colours[1:], 1):
        diff = np.abs(rgb - colours[0]).mean()
        assert diff < 20, 'shape %d: corresponding vertices differ by %.1f on average' % (k, diff)
        print('shape %d: mean colour difference to shape 0 at corresponding vertices %.1f / 255' % (k, diff))


if __name__ == '__main__':
    main()
