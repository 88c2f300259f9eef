/* Thick-restart Lanczos with full reorthogonalization, and the Lanczos
 * start vector (lanczos.h). */
#include "sync/lanczos.h"

#include <cblas.h>
#include <lapack.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SEED 0x9e3779b97f4a7c15u
/* A second Gram-Schmidt pass when the first kept less than this fraction
 * of the norm; a vector the second pass shrinks as much again lies in the
 * span of the basis (to rounding). */
#define REORTH 0.7071067811865476
/* Rows of V per block of the restart's product V Y. */
#define ROWS 512

typedef struct lanczos {
    int n, m;
    const double *w;
    double *V;    /* n x (m + 1), column-major: the basis, then the residual */
    double *u;    /* n: w .* the vector being orthogonalized */
    double *h;    /* m: Gram-Schmidt coefficients of one pass */
    double *c;    /* m: their sum over the passes */
    double *T;    /* m x m: OP projected on the basis */
    double *Y;    /* m x m: its eigenvectors, by eigenvalue descending */
    double *ev;   /* m: its eigenvalues, descending */
    double *work; /* lwork: dsyev's */
    double *tmp;  /* ROWS x m: a block of rows of V Y */
    int lwork;
} lanczos;

static void fill(double *v, int n, uint64_t s)
{
    for (int i = 0; i < n; i++) {
        uint64_t z = (s += SEED);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
        z ^= z >> 31;
        v[i] = (double)(z >> 11) * 0x1.0p-53 - 0.5;
    }
}

void msc_lanczos_start_vector(double *v, int n)
{
    fill(v, n, SEED);
}

/* ||x||_w, leaving w .* x in u. */
static double wnorm(const lanczos *z, const double *x)
{
    for (int i = 0; i < z->n; i++)
        z->u[i] = z->w[i] * x[i];
    return sqrt(cblas_ddot(z->n, z->u, 1, x, 1));
}

/* x made w-orthogonal to the first cols basis vectors, the coefficients
 * removed in c; returns ||x||_w after, 0 if x lies in their span. */
static double orthogonalize(lanczos *z, int cols, double *x)
{
    memset(z->c, 0, (size_t)cols * sizeof *z->c);
    double before = wnorm(z, x), after = 0;
    for (int pass = 0; pass < 2; pass++) {
        cblas_dgemv(CblasColMajor, CblasTrans, z->n, cols, 1.0, z->V, z->n,
                    z->u, 1, 0.0, z->h, 1);
        cblas_dgemv(CblasColMajor, CblasNoTrans, z->n, cols, -1.0, z->V,
                    z->n, z->h, 1, 1.0, x, 1);
        cblas_daxpy(cols, 1.0, z->h, 1, z->c, 1);
        after = wnorm(z, x);
        if (after > REORTH * before)
            return after;
        before = after;
    }
    return 0;
}

/* Steps j = p .. m-1: the basis extended to m vectors, T's columns p..m-1
 * filled; returns the last beta (the residual's norm) in *beta. */
static int extend(lanczos *z, int p, msc_lanczos_op op, void *ctx,
                  double *beta, msc_err *err)
{
    const int n = z->n, m = z->m;
    for (int j = p; j < m; j++) {
        double *f = z->V + (size_t)(j + 1) * n;
        int rc = op(ctx, z->V + (size_t)j * n, f, err);
        if (rc)
            return rc;
        /* the three-term recurrence (after a restart, the arrowhead's row)
         * first; Gram-Schmidt then only removes what rounding left */
        int lo = j == p ? 0 : j - 1;
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, j - lo, -1.0,
                    z->V + (size_t)lo * n, n, z->T + lo + (size_t)j * m, 1,
                    1.0, f, 1);
        wnorm(z, f);
        double alpha = cblas_ddot(n, z->u, 1, z->V + (size_t)j * n, 1);
        cblas_daxpy(n, -alpha, z->V + (size_t)j * n, 1, f, 1);
        double b = orthogonalize(z, j + 1, f);
        z->T[j + (size_t)j * m] = alpha + z->c[j];
        if (b == 0 && j + 1 < m) {
            /* an invariant subspace: go on from a new direction (m <= n,
             * so one is left), coupled to nothing */
            fill(f, n, SEED + (uint64_t)j + 1);
            cblas_dscal(n, 1 / orthogonalize(z, j + 1, f), f, 1);
        } else if (b > 0) {
            cblas_dscal(n, 1 / b, f, 1);
        }
        if (j + 1 < m)
            z->T[j + 1 + (size_t)j * m] = z->T[j + (size_t)(j + 1) * m] = b;
        *beta = b;
    }
    return MSC_OK;
}

/* T's eigenpairs into ev and Y, descending. */
static int eigen(lanczos *z, msc_err *err)
{
    const int m = z->m;
    int info;
    memcpy(z->Y, z->T, (size_t)m * m * sizeof *z->Y);
    LAPACK_dsyev("V", "U", &m, z->Y, &m, z->ev, z->work, &z->lwork, &info);
    if (info)
        return msc_fail(err, MSC_EINTERNAL, "lanczos: dsyev failed with info "
                        "%d (m = %d)", info, m);
    for (int i = 0, j = m - 1; i < j; i++, j--) {
        double t = z->ev[i];
        z->ev[i] = z->ev[j];
        z->ev[j] = t;
        cblas_dswap(m, z->Y + (size_t)i * m, 1, z->Y + (size_t)j * m, 1);
    }
    return MSC_OK;
}

/* The thick restart: the first p Ritz vectors and the residual direction
 * become the new basis, T their arrowhead (Ritz values on the diagonal,
 * beta times each one's last coordinate on the row and column p). */
static void restart(lanczos *z, int p, double beta)
{
    const int n = z->n, m = z->m;
    for (int r = 0; r < n; r += ROWS) {
        int rows = n - r < ROWS ? n - r : ROWS;
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, rows, p, m,
                    1.0, z->V + r, n, z->Y, m, 0.0, z->tmp, rows);
        for (int i = 0; i < p; i++)
            memcpy(z->V + (size_t)i * n + r, z->tmp + (size_t)i * rows,
                   (size_t)rows * sizeof *z->tmp);
    }
    memcpy(z->V + (size_t)p * n, z->V + (size_t)m * n, (size_t)n * sizeof *z->V);
    memset(z->T, 0, (size_t)m * m * sizeof *z->T);
    for (int i = 0; i < p; i++) {
        z->T[i + (size_t)i * m] = z->ev[i];
        z->T[i + (size_t)p * m] = z->T[p + (size_t)i * m] =
            beta * z->Y[m - 1 + (size_t)i * m];
    }
}

/* Each column's entry of largest magnitude (the first of equals) made
 * positive. */
static void fix_signs(double *x, int n, int k)
{
    for (int i = 0; i < k; i++) {
        double *col = x + (size_t)i * n;
        int at = (int)cblas_idamax(n, col, 1);
        if (col[at] < 0)
            cblas_dscal(n, -1.0, col, 1);
    }
}

int msc_lanczos(int n, const double *w, int k, int m, double tol,
                int max_restarts, msc_lanczos_op op, void *ctx,
                double *theta, double *x, msc_err *err)
{
    if (k < 1 || k >= m || m > n)
        return msc_fail(err, MSC_EINPUT, "lanczos: need 1 <= k < m <= n "
                        "(k = %d, m = %d, n = %d)", k, m, n);
    lanczos z = {.n = n, .m = m, .w = w, .lwork = 66 * m};
    z.V = malloc((size_t)n * (m + 1) * sizeof *z.V);
    z.u = malloc((size_t)n * sizeof *z.u);
    z.h = malloc((size_t)m * sizeof *z.h);
    z.c = malloc((size_t)m * sizeof *z.c);
    z.T = calloc((size_t)m * m, sizeof *z.T);
    z.Y = malloc((size_t)m * m * sizeof *z.Y);
    z.ev = malloc((size_t)m * sizeof *z.ev);
    z.work = malloc((size_t)z.lwork * sizeof *z.work);
    z.tmp = malloc((size_t)ROWS * m * sizeof *z.tmp);
    int rc = MSC_OK;
    if (!z.V || !z.u || !z.h || !z.c || !z.T || !z.Y || !z.ev || !z.work ||
        !z.tmp) {
        rc = msc_fail(err, MSC_ENOMEM, "lanczos: out of memory for %d "
                      "vectors of %d", m + 1, n);
        goto done;
    }
    msc_lanczos_start_vector(z.V, n);
    cblas_dscal(n, 1 / wnorm(&z, z.V), z.V, 1);
    double beta = 0;
    for (int p = 0, restarts = 0;; restarts++) {
        rc = extend(&z, p, op, ctx, &beta, err);
        if (!rc)
            rc = eigen(&z, err);
        if (rc)
            goto done;
        int nconv = 0;
        for (int i = 0; i < k; i++)
            nconv += fabs(beta * z.Y[m - 1 + (size_t)i * m]) <=
                     tol * fabs(z.ev[i]);
        if (nconv == k)
            break;
        if (restarts == max_restarts) {
            rc = msc_fail(err, MSC_EINTERNAL, "lanczos: %d of %d eigenpairs "
                          "converged after %d restarts (n = %d, m = %d)",
                          nconv, k, restarts, n, m);
            goto done;
        }
        /* keep the wanted, and up to half the rest as the wanted converge */
        p = k + (nconv < (m - k) / 2 ? nconv : (m - k) / 2);
        if (p >= m)
            p = m - 1;
        restart(&z, p, beta);
    }
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, k, m, 1.0, z.V,
                n, z.Y, m, 0.0, x, n);
    memcpy(theta, z.ev, (size_t)k * sizeof *theta);
    fix_signs(x, n, k);
done:
    free(z.V);
    free(z.u);
    free(z.h);
    free(z.c);
    free(z.T);
    free(z.Y);
    free(z.ev);
    free(z.work);
    free(z.tmp);
    return rc;
}
