/* Permutation synchronization [Pachauri, Kondor & Singh 2013]: the top n
 * eigenvectors of the pair-map block matrix W by thick-restart Lanczos
 * (lanczos.h; W is applied by walking the pairs and never stored), then one
 * linear assignment per shape. */
#include "sync/sync.h"

#include "graph/assignment.h"
#include "sync/lanczos.h"
#include "util/perm.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Restarts allowed: the bound stops an input whose top n eigenvalues are
 * barely separated from the rest (too much noise for its pair graph)
 * instead of running for minutes. */
enum { MAX_RESTARTS = 300 };

typedef struct sync_op {
    int M, n;
    const msc_sync_pair *pairs;
    int npairs;
    const double *split; /* M*n: the diagonal added to W (see below) */
} sync_op;

/* Lanczos from one start vector sees one direction per distinct eigenvalue:
 * with consistent maps the top eigenvalue of W has multiplicity n exactly
 * (nearly consistent maps keep most of it), and the eigensolver, finding
 * the other copies only by chance, returns exact but lower eigenpairs in
 * place of missing copies (ARPACK did for about half of the consistent
 * collections tried; msc_lanczos failed test_noisy and test_sparse without
 * the split). A tiny deterministic diagonal (relative SPLIT of the largest
 * pair weight) splits the multiplicity; it moves the top subspace by about
 * SPLIT / gap, far below what changes a rounding. The split copies are then
 * only about SPLIT / (M^1.5 n) apart relative to the eigenvalue (1e-12 at
 * M = 70, n = 100), and TOL, the residual allowed relative to each
 * eigenvalue, is kept at that level, about a hundred times above rounding
 * (1e-9 still passed tests/test_sync.c, 1e-6 missed copies in three of its
 * tests). Only the subspace is used (round_rows: V_k V_0^T), so the basis
 * the solver picks inside the cluster does not matter. */
#define SPLIT 1e-6
#define TOL 1e-12
/* Lanczos vectors kept for n eigenvectors (ARPACK's usual 2 n + 20; the
 * extra 20 cut the restarts when the top n eigenvalues are close to the
 * next ones). */
#define KRYLOV(n) (2 * (n) + 20)

static void split_diagonal(double *d, int N, double wmax)
{
    uint64_t s = 0x2545f4914f6cdd1du;
    for (int i = 0; i < N; i++) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        d[i] = SPLIT * wmax * (double)(s >> 11) * 0x1.0p-53;
    }
}

/* y = W x. Block l of y gets w P_kl x_k, i.e. y_l[map[i]] += w x_k[i], and
 * block k gets w P_kl^T x_l, i.e. y_k[i] += w x_l[map[i]]. Pairs in input
 * order, so the sums are rounded the same way on every run. */
static void sync_apply(const sync_op *o, const double *x, double *y)
{
    const size_t n = (size_t)o->n;
    for (size_t i = 0; i < (size_t)o->M * n; i++)
        y[i] = (1 + o->split[i]) * x[i];
    for (int p = 0; p < o->npairs; p++) {
        const msc_sync_pair *q = &o->pairs[p];
        const double *xk = x + q->k * n, *xl = x + q->l * n;
        double *yk = y + q->k * n, *yl = y + q->l * n;
        for (size_t i = 0; i < n; i++) {
            yl[q->map[i]] += q->w * xk[i];
            yk[i] += q->w * xl[q->map[i]];
        }
    }
}

static int find_root(int *parent, int s)
{
    while (parent[s] != s)
        s = parent[s] = parent[parent[s]];
    return s;
}

/* Shapes, maps and weights valid, and the pair graph connected. */
static int check_input(int M, int n, const msc_sync_pair *pairs, int npairs,
                       const int *to_ref, msc_err *err)
{
    if (M < 1 || n < 1 || npairs < 0 || !to_ref || (npairs > 0 && !pairs))
        return msc_fail(err, MSC_EINPUT, "sync: invalid arguments (M = %d, "
                        "n = %d, npairs = %d, pairs or to_ref NULL); need "
                        "M >= 1, n >= 1, npairs >= 0", M, n, npairs);
    if ((long long)M * n > INT_MAX)
        return msc_fail(err, MSC_ELIMIT, "sync: M * n = %lld exceeds the "
                        "eigensolver's int index range", (long long)M * n);
    unsigned char *seen = malloc((size_t)n);
    int *parent = malloc((size_t)M * sizeof *parent);
    if (!seen || !parent) {
        free(seen);
        free(parent);
        return msc_fail(err, MSC_ENOMEM, "sync: out of memory for M = %d, "
                        "n = %d", M, n);
    }
    int rc = MSC_OK;
    for (int s = 0; s < M; s++)
        parent[s] = s;
    for (int p = 0; p < npairs && rc == MSC_OK; p++) {
        const msc_sync_pair *q = &pairs[p];
        if (q->k < 0 || q->k >= q->l || q->l >= M) {
            rc = msc_fail(err, MSC_EINPUT, "sync: pair %d has shapes k = %d, "
                          "l = %d; need 0 <= k < l < M = %d", p, q->k, q->l, M);
            break;
        }
        if (!q->map) {
            rc = msc_fail(err, MSC_EINPUT, "sync: pair %d (%d -> %d) has no "
                          "map", p, q->k, q->l);
            break;
        }
        if (!isfinite(q->w) || q->w <= 0) {
            rc = msc_fail(err, MSC_EINPUT, "sync: pair %d (%d -> %d) has "
                          "weight %g; need a finite weight > 0", p, q->k,
                          q->l, q->w);
            break;
        }
        int i = msc_perm_first_bad(q->map, n, seen);
        int j = i < n ? q->map[i] : 0;
        if (i < n && (j < 0 || j >= n)) {
            rc = msc_fail(err, MSC_EINPUT, "sync: pair %d (%d -> %d) maps "
                          "sample %d to %d, outside 0..%d", p, q->k, q->l, i,
                          j, n - 1);
            break;
        }
        if (i < n) {
            rc = msc_fail(err, MSC_EINPUT, "sync: pair %d (%d -> %d) is not a "
                          "bijection: sample %d of shape %d is hit twice", p,
                          q->k, q->l, j, q->l);
            break;
        }
        parent[find_root(parent, q->k)] = find_root(parent, q->l);
    }
    for (int s = 1; s < M && rc == MSC_OK; s++)
        if (find_root(parent, s) != find_root(parent, 0))
            rc = msc_fail(err, MSC_EINPUT, "sync: shape %d is not connected "
                          "to shape 0 by the pairs given; the pair graph must "
                          "connect all %d shapes", s, M);
    free(seen);
    free(parent);
    return rc;
}

static int apply(void *ctx, const double *x, double *y, msc_err *err)
{
    (void)err;
    sync_apply(ctx, x, y);
    return MSC_OK;
}

/* The top n eigenvectors of W into z (Mn x n, column-major). */
static int top_eigenvectors(const sync_op *o, double *z, msc_err *err)
{
    const int n = o->n, N = o->M * n;
    /* M >= 3 here, so N >= 3n > n: msc_lanczos's k < m <= N holds. */
    const int m = N < KRYLOV(n) ? N : KRYLOV(n);
    double *w = malloc((size_t)N * sizeof *w);
    double *theta = malloc((size_t)n * sizeof *theta);
    int rc = MSC_OK;
    if (!w || !theta) {
        rc = msc_fail(err, MSC_ENOMEM, "sync: out of memory for %d x %d "
                      "entries", o->M, n);
    } else {
        for (int i = 0; i < N; i++)
            w[i] = 1;
        rc = msc_lanczos(N, w, n, m, TOL, MAX_RESTARTS, apply, (void *)o,
                         theta, z, err);
        if (rc == MSC_EINTERNAL)
            msc_err_prefix(err, "sync: the pair maps may be too "
                           "contradictory or the pair graph too weakly "
                           "connected (add pairs or drop unreliable ones)");
    }
    free(w);
    free(theta);
    return rc;
}

/* Row k of to_ref: the permutation maximizing sum_j S[j][to_ref[k n + j]]
 * with S = V_k V_0^T (n x n, samples of k by samples of 0); LAPJV minimizes,
 * so it gets -S. */
static int round_rows(const double *z, int M, int n, int *to_ref, msc_err *err)
{
    const size_t N = (size_t)M * n, nn = (size_t)n;
    double *c = malloc(nn * nn * sizeof *c);
    if (!c)
        return msc_fail(err, MSC_ENOMEM, "sync: out of memory for an %d x %d "
                        "score matrix", n, n);
    /* V_0 V_0^T is positive semidefinite, so S[i][j] <= (S[i][i] +
     * S[j][j]) / 2 and the identity attains the maximum: row 0 is the
     * identity by this bound, not by a special case. */
    for (int i = 0; i < n; i++)
        to_ref[i] = i;
    int rc = MSC_OK;
    for (int k = 1; k < M && rc == MSC_OK; k++) {
        memset(c, 0, nn * nn * sizeof *c);
        for (int e = 0; e < n; e++) {
            const double *col = z + e * N;
            for (size_t j = 0; j < nn; j++) {
                double a = col[k * nn + j];
                double *cj = c + j * nn;
                for (size_t i = 0; i < nn; i++)
                    cj[i] -= a * col[i];
            }
        }
        rc = msc_assignment_solve(c, n, to_ref + k * nn, NULL, err);
        if (rc != MSC_OK)
            msc_err_prefix(err, "sync: rounding shape %d", k);
    }
    free(c);
    return rc;
}

/* M = 2: no eigensolver (the spectral step is a relaxation, and nothing
 * needs reconciling): the permutation 0 -> 1 agreeing with the most pair
 * weight, found exactly by an assignment on the vote matrix. For a single
 * pair that is its map: row 0 the identity, row 1 its inverse. */
static int two_shapes(int n, const msc_sync_pair *pairs, int npairs,
                      int *to_ref, msc_err *err)
{
    const size_t nn = (size_t)n;
    double *c = calloc(nn * nn, sizeof *c);
    int *perm = malloc(nn * sizeof *perm);
    int rc = MSC_OK;
    if (!c || !perm) {
        rc = msc_fail(err, MSC_ENOMEM, "sync: out of memory for an %d x %d "
                      "vote matrix", n, n);
    } else {
        for (int p = 0; p < npairs; p++)
            for (size_t i = 0; i < nn; i++)
                c[i * nn + pairs[p].map[i]] -= pairs[p].w;
        rc = msc_assignment_solve(c, n, perm, NULL, err);
        for (int i = 0; rc == MSC_OK && i < n; i++) {
            to_ref[i] = i;
            to_ref[n + perm[i]] = i;
        }
    }
    free(c);
    free(perm);
    return rc;
}

int msc_sync_solve(int M, int n, const msc_sync_pair *pairs, int npairs,
                   int *to_ref, msc_err *err)
{
    int rc = check_input(M, n, pairs, npairs, to_ref, err);
    if (rc != MSC_OK)
        return rc;
    if (M == 1 || n == 1) {
        for (int i = 0; i < M * n; i++)
            to_ref[i] = i % n;
        return MSC_OK;
    }
    if (M == 2)
        return two_shapes(n, pairs, npairs, to_ref, err);
    double *z = malloc((size_t)M * n * n * sizeof *z);
    if (!z)
        return msc_fail(err, MSC_ENOMEM, "sync: out of memory for the %d x %d "
                        "eigenvectors", M * n, n);
    double *split = malloc((size_t)M * n * sizeof *split);
    if (!split) {
        free(z);
        return msc_fail(err, MSC_ENOMEM, "sync: out of memory for %d x %d "
                        "entries", M, n);
    }
    double wmax = 0;
    for (int p = 0; p < npairs; p++)
        wmax = pairs[p].w > wmax ? pairs[p].w : wmax;
    split_diagonal(split, M * n, wmax > 1 ? wmax : 1);
    sync_op o = {M, n, pairs, npairs, split};
    rc = top_eigenvectors(&o, z, err);
    free(split);
    if (rc == MSC_OK)
        rc = round_rows(z, M, n, to_ref, err);
    free(z);
    return rc;
}

void msc_sync_map(const int *to_ref, int n, int k, int l, int *map)
{
    const int *rk = to_ref + (size_t)k * n, *rl = to_ref + (size_t)l * n;
    for (int i = 0; i < n; i++)
        map[rl[i]] = i;
    /* map = map o row k, gathered in place along the cycles of row k so that
     * no scratch array is needed; an entry already written holds ~value. */
    for (int s = 0; s < n; s++) {
        if (map[s] < 0)
            continue;
        int first = map[s];
        for (int i = s;;) {
            int j = rk[i];
            map[i] = ~(j == s ? first : map[j]);
            if (j == s)
                break;
            i = j;
        }
    }
    for (int i = 0; i < n; i++)
        map[i] = ~map[i];
}
