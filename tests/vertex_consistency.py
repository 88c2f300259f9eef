#!/usr/bin/python3
"""Consistency of per-vertex maps through a third shape.

usage: vertex_consistency.py MAP_KL MAP_LM MAP_KM MESH_M
Each MAP is one line per vertex of its first shape, the 0-based vertex of
the second it maps to (msc-client fetch --format vertices). Prints the
fraction of vertices v of K for which going K -> L -> M lands on the same
vertex of M as K -> M, and within one edge ring of it, as JSON. Reads the
mesh with the evaluator's meshio (tests/bench_vertex_maps.sh puts
../shared/eval on PYTHONPATH).
"""
import json
import sys

import numpy as np

from meshio import read_mesh


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    kl, lm, km = (np.loadtxt(p, dtype=np.int64, ndmin=1) for p in sys.argv[1:4])
    _, F = read_mesh(sys.argv[4])
    if kl.max() >= len(lm) or len(kl) != len(km):
        sys.exit('the maps do not chain: K->L has %d entries, L->M %d, K->M %d'
                 % (len(kl), len(lm), len(km)))
    via = lm[kl]
    exact = via == km
    edges = set()
    for a, b in ((0, 1), (1, 2), (2, 0)):
        for x, y in zip(F[:, a], F[:, b]):
            edges.add((int(x), int(y)))
            edges.add((int(y), int(x)))
    ring = exact | np.array([(int(x), int(y)) in edges for x, y in zip(via, km)])
    print(json.dumps({'exact': float(exact.mean()), 'one_ring': float(ring.mean())}))


if __name__ == '__main__':
    main()
