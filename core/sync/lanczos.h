/* Thick-restart Lanczos (Wu & Simon, SIAM J. Matrix Anal. Appl. 22, 2000)
 * for the largest eigenvalues of an operator that is self-adjoint in a
 * weighted inner product <x, y> = sum_i w_i x_i y_i, with full
 * reorthogonalization (classical Gram-Schmidt, repeated when it cancels
 * much: Daniel, Gragg, Kaufman & Stewart 1976). Its state is its own, so
 * any number of threads may solve at once; the same problem gives the same
 * bits, alone or beside others. Also the fixed start vector that every
 * Lanczos process of libmsc begins from. */
#ifndef MSC_LANCZOS_H
#define MSC_LANCZOS_H

#include "msc/error.h"

/* y = OP x (n values each); MSC_OK or an error code with err filled. */
typedef int (*msc_lanczos_op)(void *ctx, const double *x, double *y,
                              msc_err *err);

/* The k largest eigenvalues theta (descending) of op on R^n, self-adjoint
 * in the w-inner product (w: n positive weights), and their eigenvectors x
 * (n x k, column i is eigenvector i), w-orthonormal, each with its entry of
 * largest magnitude positive. 1 <= k < n. Every Ritz pair is accurate to
 * ||OP x - theta x||_w <= tol |theta|; m Lanczos vectors (k < m <= n) are
 * kept, at most max_restarts restarts. MSC_ENOMEM, an error of op, or
 * MSC_EINTERNAL when it does not converge. */
int msc_lanczos(int n, const double *w, int k, int m, double tol,
                int max_restarts, msc_lanczos_op op, void *ctx,
                double *theta, double *x, msc_err *err);

/* v: n values in [-0.5, 0.5) from splitmix64 with a fixed seed; not
 * all-ones, which is itself an eigenvector of many of the operators solved
 * and would end the Lanczos process at once. */
void msc_lanczos_start_vector(double *v, int n);

#endif
