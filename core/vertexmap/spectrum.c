/* Laplace-Beltrami eigenbasis by shift-invert Lanczos (lanczos.h) over a
 * CHOLMOD factor (spectrum.h). */
#include "msc/spectrum.h"

#include "sync/lanczos.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <suitesparse/cholmod.h>

/* sigma of the shift-invert: just below the spectrum (lambda >= 0), so
 * L - sigma M is positive definite though L is singular; on the unit-area
 * mesh the first nonzero eigenvalue of a body is about 10 or more, so the
 * lowest k are the best separated eigenvalues of (L - sigma M)^-1 M. */
#define SHIFT (-1e-2)
/* Triangles smaller than this fraction of the total area have no reliable
 * angles (cot blows up); they carry no area worth keeping either. */
#define DEGENERATE 1e-14
/* Lanczos accuracy (ARPACK's criterion, and the value this file gave it):
 * residuals below 1e-9 of each eigenvalue of the inverse, eigenvectors good
 * to about 1e-9 relative, far below what moves a nearest neighbour in a
 * vertex map. */
#define TOL 1e-9
enum { MAX_RESTARTS = 300 };
/* Lanczos vectors kept for k eigenpairs: fewer than ARPACK's usual 2 k + 20
 * take about as many solves with less memory traffic per step (docs/results.md, "Behind the constants"). */
#define KRYLOV(k) ((k) + 40)

/* The system L - sigma M on the used vertices, numbered 0..n-1. */
typedef struct lb_system {
    int n;
    int *compact;     /* nv: used vertex -> 0..n-1, else -1 */
    double *mass;     /* nv, unit total */
    cholmod_sparse *A;
} lb_system;

/* The edges u = a - o, w = b - o; returns |u x w|, *dot = u . w. */
static double corner(const double *a, const double *b, const double *o,
                     double *dot)
{
    double u[3], w[3];
    for (int i = 0; i < 3; i++) {
        u[i] = a[i] - o[i];
        w[i] = b[i] - o[i];
    }
    double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2],
           z = u[0] * w[1] - u[1] * w[0];
    *dot = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
    return sqrt(x * x + y * y + z * z);
}

static double tri_area(const double *a, const double *b, const double *c)
{
    double dot;
    return 0.5 * corner(b, c, a, &dot);
}

/* cot of the angle at l in triangle (i, j, l). */
static double cot_at(const double *pi, const double *pj, const double *pl)
{
    double dot, cross = corner(pi, pj, pl, &dot);
    return dot / cross;
}

static int build_system(const msc_mesh *m, lb_system *s, cholmod_common *c,
                        msc_err *err)
{
    const double *p = m->xyz;
    double total = 0;
    for (int f = 0; f < m->nf; f++) {
        const int *t = m->tri + 3 * f;
        total += tri_area(p + 3 * t[0], p + 3 * t[1], p + 3 * t[2]);
    }
    if (!(total > 0) || !isfinite(total))
        return msc_fail(err, MSC_EINPUT, "spectrum: the mesh has no triangle "
                        "of positive area");
    s->compact = malloc((size_t)m->nv * sizeof *s->compact);
    s->mass = calloc((size_t)m->nv, sizeof *s->mass);
    double *diag = calloc((size_t)m->nv, sizeof *diag);
    cholmod_triplet *T = NULL;
    int rc = MSC_OK;
    if (!s->compact || !s->mass || !diag) {
        rc = msc_fail(err, MSC_ENOMEM, "spectrum: out of memory for the "
                      "Laplacian of %d vertices", m->nv);
        goto done;
    }
    for (int v = 0; v < m->nv; v++)
        s->compact[v] = -1;
    for (int f = 0; f < m->nf; f++) {
        const int *t = m->tri + 3 * f;
        double a = tri_area(p + 3 * t[0], p + 3 * t[1], p + 3 * t[2]);
        if (!(a > DEGENERATE * total))
            continue;
        for (int k = 0; k < 3; k++) {
            s->mass[t[k]] += a / (3 * total);
            s->compact[t[k]] = 0;
        }
    }
    s->n = 0;
    for (int v = 0; v < m->nv; v++)
        if (s->compact[v] == 0)
            s->compact[v] = s->n++;
    /* stype 1: the upper triangle, duplicates summed */
    T = cholmod_allocate_triplet((size_t)s->n, (size_t)s->n,
                                 (size_t)m->nf * 3 + (size_t)s->n, 1,
                                 CHOLMOD_REAL, c);
    if (!T) {
        rc = msc_fail(err, MSC_ENOMEM, "spectrum: out of memory for the "
                      "Laplacian of %d vertices", m->nv);
        goto done;
    }
    int *ri = T->i, *ci = T->j;
    double *x = T->x;
    size_t nz = 0;
    for (int f = 0; f < m->nf; f++) {
        const int *t = m->tri + 3 * f;
        if (!(tri_area(p + 3 * t[0], p + 3 * t[1], p + 3 * t[2]) >
              DEGENERATE * total))
            continue;
        for (int k = 0; k < 3; k++) {
            int i = t[k], j = t[(k + 1) % 3], l = t[(k + 2) % 3];
            double w = 0.5 * cot_at(p + 3 * i, p + 3 * j, p + 3 * l);
            int a = s->compact[i], b = s->compact[j];
            ri[nz] = a < b ? a : b;
            ci[nz] = a < b ? b : a;
            x[nz++] = -w;
            diag[i] += w;
            diag[j] += w;
        }
    }
    for (int v = 0; v < m->nv; v++)
        if (s->compact[v] >= 0) {
            ri[nz] = ci[nz] = s->compact[v];
            x[nz++] = diag[v] - SHIFT * s->mass[v];
        }
    T->nnz = nz;
    s->A = cholmod_triplet_to_sparse(T, nz, c);
    if (!s->A)
        rc = msc_fail(err, MSC_ENOMEM, "spectrum: out of memory for the "
                      "Laplacian of %d vertices", m->nv);
done:
    cholmod_free_triplet(&T, c);
    free(diag);
    return rc;
}

/* The operator (L - sigma M)^-1 M, self-adjoint in the M inner product. */
typedef struct lb_solver {
    int n;
    const double *mass_c; /* n: masses by compact index */
    cholmod_factor *L;
    cholmod_dense *B, *X, *Y, *E;
    cholmod_common *c;
} lb_solver;

static int apply(void *ctx, const double *x, double *y, msc_err *err)
{
    lb_solver *sv = ctx;
    double *b = sv->B->x;
    for (int i = 0; i < sv->n; i++)
        b[i] = sv->mass_c[i] * x[i];
    if (!cholmod_solve2(CHOLMOD_A, sv->L, sv->B, NULL, &sv->X, NULL, &sv->Y,
                        &sv->E, sv->c))
        return msc_fail(err, MSC_ENOMEM, "spectrum: the sparse solve failed "
                        "(CHOLMOD status %d)", sv->c->status);
    memcpy(y, sv->X->x, (size_t)sv->n * sizeof *y);
    return MSC_OK;
}

/* The eigenpairs (theta = 1 / (lambda - sigma), descending, so lambda
 * ascends) into out's row-major layout at the original vertex numbers. */
static int store(const lb_system *s, int nv, int k, const double *theta,
                 const double *z, msc_spectrum *out, msc_err *err)
{
    out->phi = calloc((size_t)nv * k, sizeof *out->phi);
    out->lambda = malloc((size_t)k * sizeof *out->lambda);
    if (!out->phi || !out->lambda)
        return msc_fail(err, MSC_ENOMEM, "spectrum: out of memory for %d x "
                        "%d eigenfunctions", nv, k);
    for (int i = 0; i < k; i++) {
        out->lambda[i] = SHIFT + 1 / theta[i];
        const double *col = z + (size_t)i * s->n;
        for (int v = 0; v < nv; v++)
            if (s->compact[v] >= 0)
                out->phi[(size_t)v * k + i] = col[s->compact[v]];
    }
    return MSC_OK;
}

int msc_spectrum_compute(const msc_mesh *m, int k, msc_spectrum *out,
                         msc_err *err)
{
    if (!m || !out || k < 1)
        return msc_fail(err, MSC_EINPUT, "spectrum: need a mesh, an output "
                        "and k >= 1 (k = %d)", k);
    memset(out, 0, sizeof *out);
    cholmod_common c;
    cholmod_start(&c);
    c.print = 0; /* errors come back as status codes, not on stderr */
    c.supernodal = CHOLMOD_SIMPLICIAL;
    lb_system s = {0};
    lb_solver sv = {0};
    double *d = NULL, *z = NULL, *mass_c = NULL;
    int rc = build_system(m, &s, &c, err);
    if (!rc && s.n <= k)
        rc = msc_fail(err, MSC_EINPUT, "spectrum: %d eigenfunctions need more "
                      "than %d used vertices", k, s.n);
    if (rc)
        goto done;
    d = malloc((size_t)k * sizeof *d);
    z = malloc((size_t)s.n * k * sizeof *z);
    mass_c = malloc((size_t)s.n * sizeof *mass_c);
    sv = (lb_solver){s.n, mass_c, cholmod_analyze(s.A, &c),
                     cholmod_allocate_dense((size_t)s.n, 1, (size_t)s.n,
                                            CHOLMOD_REAL, &c),
                     NULL, NULL, NULL, &c};
    if (!d || !z || !mass_c || !sv.L || !sv.B) {
        rc = msc_fail(err, MSC_ENOMEM, "spectrum: out of memory for %d "
                      "vertices", m->nv);
        goto done;
    }
    for (int v = 0; v < m->nv; v++)
        if (s.compact[v] >= 0)
            mass_c[s.compact[v]] = s.mass[v];
    if (!cholmod_factorize(s.A, sv.L, &c) || c.status != CHOLMOD_OK) {
        rc = c.status == CHOLMOD_OUT_OF_MEMORY
                 ? msc_fail(err, MSC_ENOMEM, "spectrum: out of memory for the "
                            "Cholesky factor of %d vertices", s.n)
                 : msc_fail(err, MSC_EINTERNAL, "spectrum: the Laplacian is "
                            "not positive definite after the shift (CHOLMOD "
                            "status %d); the mesh has degenerate triangles",
                            c.status);
        goto done;
    }
    rc = msc_lanczos(s.n, mass_c, k, s.n < KRYLOV(k) ? s.n : KRYLOV(k), TOL,
                     MAX_RESTARTS, apply, &sv, d, z, err);
    if (!rc)
        rc = store(&s, m->nv, k, d, z, out, err);
    if (!rc) {
        out->nv = m->nv;
        out->k = k;
        out->mass = s.mass;
        s.mass = NULL;
    }
done:
    if (rc)
        msc_spectrum_free(out);
    cholmod_free_factor(&sv.L, &c);
    cholmod_free_dense(&sv.B, &c);
    cholmod_free_dense(&sv.X, &c);
    cholmod_free_dense(&sv.Y, &c);
    cholmod_free_dense(&sv.E, &c);
    cholmod_free_sparse(&s.A, &c);
    cholmod_finish(&c);
    free(s.compact);
    free(s.mass);
    free(d);
    free(z);
    free(mass_c);
    return rc;
}

void msc_spectrum_free(msc_spectrum *s)
{
    if (!s)
        return;
    free(s->phi);
    free(s->mass);
    free(s->lambda);
    memset(s, 0, sizeof *s);
}
