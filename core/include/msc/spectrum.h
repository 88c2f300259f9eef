/* The Laplace-Beltrami eigenbasis of a triangle mesh: the k eigenfunctions
 * of lowest frequency of the cotangent Laplacian with a lumped mass matrix,
 * L phi = lambda M phi, on the mesh scaled to unit area (so that two poses of
 * one body get comparable bases). It is what functional maps are written in
 * (Ovsjanikov et al. 2012) and what core/vertexmap/zoomout.c refines vertex maps with.
 *
 * L is the stiffness matrix of linear finite elements (Pinkall & Polthier
 * 1993): L_ij = -(cot a_ij + cot b_ij) / 2 for an edge ij with opposite
 * angles a_ij, b_ij; M is diagonal, a third of the area of the triangles
 * around each vertex. Solved by thick-restart Lanczos on (L - sigma M)^-1 M
 * (shift-invert, sigma slightly below 0, so L - sigma M is positive
 * definite) with CHOLMOD's sparse Cholesky factor of L - sigma M. */
#ifndef MSC_SPECTRUM_H
#define MSC_SPECTRUM_H

#include "error.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct msc_spectrum {
    int nv, k;
    double *phi;    /* nv x k, row-major: phi[v * k + i] is eigenfunction i
                       at vertex v; M-orthonormal (sum_v mass[v] phi_i phi_j
                       = delta_ij); 0 at vertices no triangle uses; each
                       one's value of largest magnitude is positive */
    double *mass;   /* nv lumped masses on the unit-area mesh (sum 1) */
    double *lambda; /* k eigenvalues, ascending (lambda[0] ~ 0) */
} msc_spectrum;

/* The k (1 <= k < number of used vertices) lowest eigenpairs of m into out
 * (owned by the caller: msc_spectrum_free). Triangles of (numerically) zero
 * area are left out, as their angles are undefined. Deterministic: the same
 * mesh gives the same bits on the same machine, also with other spectra
 * computed at once on other threads. Fails with MSC_EINPUT when
 * the mesh has no triangle of positive area or fewer than k + 1 used
 * vertices, MSC_ENOMEM, or MSC_EINTERNAL when the solver fails. O(k) sparse
 * solves and O(nv k^2) for the Lanczos basis. */
int msc_spectrum_compute(const msc_mesh *m, int k, msc_spectrum *out,
                         msc_err *err);

void msc_spectrum_free(msc_spectrum *s);

#ifdef __cplusplus
}
#endif

#endif
