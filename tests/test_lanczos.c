/* Thick-restart Lanczos (core/sync/lanczos.h) on diagonal operators, whose
 * eigenpairs are known: D is self-adjoint in any diagonally weighted inner
 * product, its eigenvectors the unit vectors scaled to unit weighted norm.
 * Clustered eigenvalues that take restarts; a space exhausted early (few
 * distinct eigenvalues, m = n), which also finds every copy of a repeated
 * eigenvalue, and a multiple of the identity (each step ends the space
 * exactly: the new direction); the same bits on two
 * threads at once as alone; a failing operator, no convergence and bad
 * arguments refused. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "sync/lanczos.h"

typedef struct diag {
    int n;
    const double *d;
    int calls, fail_at; /* fail_at > 0: the fail_at-th call fails */
} diag;

static int apply(void *ctx, const double *x, double *y, msc_err *err)
{
    diag *D = ctx;
    if (++D->calls == D->fail_at)
        return msc_fail(err, MSC_ENOMEM, "op: no memory (call %d)", D->calls);
    for (int i = 0; i < D->n; i++)
        y[i] = D->d[i] * x[i];
    return MSC_OK;
}

/* n weights in [0.5, 1.5), a deterministic scramble. */
static double *weights(int n)
{
    double *w = malloc((size_t)n * sizeof *w);
    assert_non_null(w);
    for (int i = 0; i < n; i++)
        w[i] = 0.5 + (double)((i * 7919u) % 1000u) / 1000;
    return w;
}

/* theta[i] is D's i-th largest eigenvalue (counting copies), x[:, i] a
 * w-orthonormal eigenvector to tol, its largest entry positive. */
static void check(int n, const double *w, const double *d, int k,
                  const double *theta, const double *x, double tol)
{
    for (int i = 0; i < k; i++) {
        /* the i-th largest eigenvalue of D */
        int above = 0;
        for (int a = 0; a < n; a++)
            above += d[a] > theta[i] * (1 + 1e-12);
        assert_true(above <= i);
        int same = 0;
        for (int a = 0; a < n; a++)
            same += fabs(d[a] - theta[i]) <= 1e-12 * theta[i];
        assert_true(same >= 1 && above + same > i);
        double res = 0;
        for (int a = 0; a < n; a++) {
            double r = d[a] * x[(size_t)i * n + a] - theta[i] * x[(size_t)i * n + a];
            res += w[a] * r * r;
        }
        assert_true(sqrt(res) <= tol * theta[i]);
        for (int j = 0; j < k; j++) {
            double dot = 0;
            for (int a = 0; a < n; a++)
                dot += w[a] * x[(size_t)i * n + a] * x[(size_t)j * n + a];
            assert_true(fabs(dot - (i == j)) < 1e-12);
        }
        int at = 0;
        for (int a = 1; a < n; a++)
            if (fabs(x[(size_t)i * n + a]) > fabs(x[(size_t)i * n + at]))
                at = a;
        assert_true(x[(size_t)i * n + at] > 0);
    }
}

/* 2000 eigenvalues 1 / (1 + a), a scrambled; the top 30 are clustered
 * relative to the rest, so 30 + 10 vectors take restarts. */
static void test_clustered(void **state)
{
    (void)state;
    enum { N = 2000, K = 30 };
    double *w = weights(N), d[N];
    for (int i = 0; i < N; i++)
        d[i] = 1.0 / (1 + (i * 1237 % N));
    diag D = {N, d, 0, 0};
    double theta[K], *x = malloc((size_t)N * K * sizeof *x);
    assert_non_null(x);
    msc_err err = {0};
    assert_int_equal(msc_lanczos(N, w, K, K + 10, 1e-10, 300, apply, &D,
                                 theta, x, &err), MSC_OK);
    assert_true(D.calls > K + 10); /* it restarted */
    for (int i = 0; i < K; i++)
        assert_true(fabs(theta[i] - 1.0 / (1 + i)) < 1e-12);
    check(N, w, d, K, theta, x, 1e-10);
    free(x);
    free(w);
}

/* Five distinct eigenvalues, four copies each: the Krylov space of one
 * start vector ends after five steps, and the new directions find the
 * other copies. */
static void test_exhausted(void **state)
{
    (void)state;
    enum { N = 20, K = 12 };
    double *w = weights(N), d[N];
    for (int i = 0; i < N; i++)
        d[i] = 1 + i % 5;
    diag D = {N, d, 0, 0};
    double theta[K], x[N * K];
    msc_err err = {0};
    assert_int_equal(msc_lanczos(N, w, K, N, 1e-10, 10, apply, &D, theta, x,
                                 &err), MSC_OK);
    const double want[K] = {5, 5, 5, 5, 4, 4, 4, 4, 3, 3, 3, 3};
    for (int i = 0; i < K; i++)
        assert_true(fabs(theta[i] - want[i]) < 1e-12);
    check(N, w, d, K, theta, x, 1e-10);
    /* a multiple of the identity: each step's vector is exactly in the
     * span, every new direction is the fresh one */
    for (int i = 0; i < N; i++)
        d[i] = 2;
    assert_int_equal(msc_lanczos(N, w, K, N, 1e-10, 10, apply, &D, theta, x,
                                 &err), MSC_OK);
    for (int i = 0; i < K; i++)
        assert_true(theta[i] == 2);
    check(N, w, d, K, theta, x, 1e-10);
    free(w);
}

typedef struct solve_job {
    int n, k;
    const double *w, *d;
    double *theta, *x;
    int rc;
} solve_job;

static void *solve_main(void *arg)
{
    solve_job *s = arg;
    diag D = {s->n, s->d, 0, 0};
    msc_err err;
    s->rc = msc_lanczos(s->n, s->w, s->k, s->k + 20, 1e-9, 300, apply, &D,
                        s->theta, s->x, &err);
    return NULL;
}

static void test_threads(void **state)
{
    (void)state;
    enum { N = 3000, K = 20 };
    double *w = weights(N), d[N];
    for (int i = 0; i < N; i++)
        d[i] = 1.0 / (1 + (i * 1237 % N)) + 1e-3 * (i % 7);
    solve_job s[3];
    for (int t = 0; t < 3; t++) {
        s[t] = (solve_job){N, K, w, d, malloc(K * sizeof(double)),
                           malloc((size_t)N * K * sizeof(double)), -1};
        assert_non_null(s[t].theta);
        assert_non_null(s[t].x);
    }
    solve_main(&s[0]); /* alone */
    pthread_t th[2];
    for (int t = 0; t < 2; t++)
        assert_int_equal(pthread_create(&th[t], NULL, solve_main, &s[t + 1]), 0);
    for (int t = 0; t < 2; t++)
        assert_int_equal(pthread_join(th[t], NULL), 0);
    for (int t = 0; t < 3; t++) {
        assert_int_equal(s[t].rc, MSC_OK);
        assert_memory_equal(s[t].theta, s[0].theta, K * sizeof(double));
        assert_memory_equal(s[t].x, s[0].x, (size_t)N * K * sizeof(double));
    }
    check(N, w, d, K, s[0].theta, s[0].x, 1e-9);
    for (int t = 0; t < 3; t++) {
        free(s[t].theta);
        free(s[t].x);
    }
    free(w);
}

static void test_failures(void **state)
{
    (void)state;
    enum { N = 500, K = 10 };
    double *w = weights(N), d[N];
    for (int i = 0; i < N; i++)
        d[i] = 1.0 / (1 + i);
    double theta[K], *x = malloc((size_t)N * K * sizeof *x);
    assert_non_null(x);
    msc_err err = {0};
    diag D = {N, d, 0, 7};
    assert_int_equal(msc_lanczos(N, w, K, 30, 1e-9, 300, apply, &D, theta, x,
                                 &err), MSC_ENOMEM);
    assert_non_null(strstr(err.msg, "call 7"));
    D = (diag){N, d, 0, 0};
    assert_int_equal(msc_lanczos(N, w, K, K + 1, 1e-14, 0, apply, &D, theta, x,
                                 &err), MSC_EINTERNAL);
    assert_non_null(strstr(err.msg, "converged"));
    assert_int_equal(msc_lanczos(N, w, K, K, 1e-9, 300, apply, &D, theta, x,
                                 &err), MSC_EINPUT);
    assert_int_equal(msc_lanczos(N, w, K, N + 1, 1e-9, 300, apply, &D, theta, x,
                                 &err), MSC_EINPUT);
    assert_int_equal(msc_lanczos(N, w, 0, 30, 1e-9, 300, apply, &D, theta, x,
                                 &err), MSC_EINPUT);
    free(x);
    free(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clustered),
        cmocka_unit_test(test_exhausted),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
