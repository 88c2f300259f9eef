#!/usr/bin/python3
"""How isometric a per-vertex map is, beside the true map's own figure.

usage: vertex_distortion.py MAP_KL MESH_K MESH_L
MAP_KL is one line per vertex of K, the 0-based vertex of L it maps to
(msc-client fetch --format vertices). K and L share connectivity, so the
true map is the identity. Both maps are scored by the same intrinsic
measure the method minimizes: for 200 fixed anchor vertices a, the mean
over vertices v of |g_K(v, a) - g_L(T(v), T(a))| / sqrt(area of K), with
g the edge-graph geodesic. Prints {"ours": ..., "true": ...} as JSON.

Why: where the poses are not isometric, the true map distorts more than a
wrong one can, and no intrinsic method will find it; a pair whose map is
less distorted than the truth is at the limit of the isometry assumption,
not short of it. Reads meshes with the evaluator's meshio and geodesic
modules (tests/bench_vertex_maps.sh puts ../shared/eval on PYTHONPATH).
"""
import json
import sys

import numpy as np
import scipy.sparse.csgraph as csgraph

from geodesic import edge_graph, surface_area
from meshio import read_mesh

ANCHORS = 200


def distortion(ga, wb, anchors, T, scale):
    gb = csgraph.dijkstra(wb, indices=T[anchors])
    return float(np.abs(ga - gb[:, T]).mean() / scale)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    T = np.loadtxt(sys.argv[1], dtype=np.int64, ndmin=1)
    Va, Fa = read_mesh(sys.argv[2])
    Vb, Fb = read_mesh(sys.argv[3])
    if len(T) != len(Va) or len(Va) != len(Vb) or T.min() < 0 or T.max() >= len(Vb):
        sys.exit('the map does not fit the meshes: %d lines, %d and %d vertices'
                 % (len(T), len(Va), len(Vb)))
    anchors = np.random.default_rng(0).choice(len(Va), min(ANCHORS, len(Va)), replace=False)
    ga = csgraph.dijkstra(edge_graph(Va, Fa), indices=anchors)
    wb = edge_graph(Vb, Fb)
    scale = np.sqrt(surface_area(Va, Fa))
    print(json.dumps({'ours': distortion(ga, wb, anchors, T, scale),
                      'true': distortion(ga, wb, anchors, np.arange(len(Va)), scale)}))


if __name__ == '__main__':
    main()
