/* Test meshes with known geodesics, built in memory as msc_mesh (free them
 * with msc_mesh_free): spheres (great-circle distances) and flat sheets
 * (Euclidean distances), uniformly and non-uniformly triangulated. */
#ifndef MSC_SYNTH_SHAPES_H
#define MSC_SYNTH_SHAPES_H

#include "msc/mesh.h"

/* Geodesic sphere of radius r: an icosahedron whose faces are split into
 * freq^2 triangles, projected onto the sphere. 10 freq^2 + 2 vertices,
 * 20 freq^2 triangles (freq 32: 10242 vertices; freq 35: 12252).
 * Returns 0, or -1 if out of memory. */
int shapes_icosphere(int freq, double r, msc_mesh *out);

/* The same connectivity made non-uniform: vertices jittered along the sphere
 * (by up to 0.3 of the edge length), then pulled toward the pole +z by
 * mapping the polar angle p to pi (p/pi)^2. Triangles near +z shrink by
 * orders of magnitude, those near -z double, the ones between are stretched
 * up to 2:1 and many are obtuse. Deterministic for a seed. */
int shapes_warped_sphere(int freq, double r, unsigned long long seed,
                         msc_mesh *out);

/* Flat n x n grid of squares over [0, size]^2 in the plane z = 0, each square
 * cut along a randomly chosen diagonal; interior vertices moved by up to
 * jitter times the spacing along x and y. (n+1)^2 vertices, vertex
 * i + j (n+1) starts at (i, j) size/n. */
int shapes_grid(int n, double size, double jitter, unsigned long long seed,
                msc_mesh *out);

/* Flat sheet of isosceles triangles of base dx and height dy (rows of nx+1
 * vertices at height j dy, odd rows shifted by dx/2): with dx > 2 dy every
 * apex angle is obtuse (dx = 4 dy gives 127 degrees). Only the rectangle
 * [dx/2, nx dx] x [0, ny dy] is convex, so Euclidean distances are
 * geodesic between its points. (nx+1)(ny+1) vertices. */
int shapes_brick_grid(int nx, int ny, double dx, double dy, msc_mesh *out);

#endif
