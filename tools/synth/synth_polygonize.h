/* Marching tetrahedra: the zero set of an implicit function as a closed,
 * consistently oriented triangle mesh. Internal to the generator. */
#ifndef MSC_SYNTH_POLYGONIZE_H
#define MSC_SYNTH_POLYGONIZE_H

/* Samples f (negative inside) on the grid lo + h (i, j, k) covering the box
 * [lo, hi], splits every cube into the six tetrahedra of its Kuhn
 * (Freudenthal) subdivision and puts one vertex on every sign-changing
 * edge. The result is a closed 2-manifold (each component of the zero set
 * that stays inside the box), outward oriented. f must be positive on the
 * box's boundary. *xyz (nv*3) and *tri (nf*3) are malloc'ed.
 * Returns 0, or -1 if out of memory (nothing allocated then). */
int synth_polygonize(double (*f)(void *ctx, const double p[3]), void *ctx,
                     const double lo[3], const double hi[3], double h,
                     double **xyz, int *nv, int **tri, int *nf);

#endif
