/* Tests of the assignment solver (core/graph/assignment.c): optimal against brute
 * force over all permutations for n <= 8, and, for n = 50 and 200, optimal by
 * the absence of a negative cycle in the residual graph (Bellman-Ford), on
 * random, integer-tied, constant and negative costs. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/assignment.h"
#include "brute.h"
#include "fake_profile.h"

enum kind { RANDOM, TIED, CONSTANT, NEGATIVE, NKINDS };

static void fill(enum kind k, int n, unsigned long long *rng, double *c)
{
    for (int i = 0; i < n * n; i++) {
        double u = msc_fake_uniform(rng);
        c[i] = k == RANDOM   ? u
             : k == TIED     ? floor(u * 3)       /* 0, 1, 2 */
             : k == CONSTANT ? 0.75
                             : floor(u * 7) - 5;  /* -5..1, zeros included */
    }
}

static void assert_permutation(const int *p, int n)
{
    unsigned char seen[256] = {0};
    for (int i = 0; i < n; i++) {
        assert_in_range(p[i], 0, n - 1);
        assert_false(seen[p[i]]);
        seen[p[i]] = 1;
    }
}

static double cost_of(const double *c, int n, const int *p)
{
    double t = 0;
    for (int i = 0; i < n; i++)
        t += c[i * n + p[i]];
    return t;
}

static void solve_checked(const double *c, int n, int *assign, double *total)
{
    msc_err err;
    assert_int_equal(msc_assignment_solve(c, n, assign, total, &err), MSC_OK);
    assert_permutation(assign, n);
    assert_true(*total == cost_of(c, n, assign));
    /* deterministic: the same matrix gives the same assignment */
    int again[256];
    double t2;
    assert_int_equal(msc_assignment_solve(c, n, again, &t2, &err), MSC_OK);
    assert_memory_equal(assign, again, (size_t)n * sizeof(int));
}

static void test_brute_force_small(void **state)
{
    (void)state;
    unsigned long long rng = 11;
    double c[64];
    int assign[256];
    for (int n = 1; n <= 8; n++)
        for (int k = 0; k < NKINDS; k++)
            for (int t = 0; t < (n <= 6 ? 60 : 8); t++) {
                fill(k, n, &rng, c);
                double total;
                solve_checked(c, n, assign, &total);
                double best = msc_brute_assignment_min(c, n);
                if (k == RANDOM)
                    assert_float_equal(total, best, 1e-12);
                else
                    assert_true(total == best); /* integers: exact */
            }
}

/* Optimal iff no cycle of column swaps lowers the cost: Bellman-Ford over
 * columns, edge j -> k costing c[row of j][k] - c[row of j][j], must settle
 * within n rounds. */
static void assert_no_negative_cycle(const double *c, int n, const int *assign)
{
    int *row = malloc((size_t)n * sizeof *row);
    double *dist = calloc((size_t)n, sizeof *dist);
    assert_non_null(row);
    assert_non_null(dist);
    for (int i = 0; i < n; i++)
        row[assign[i]] = i;
    int changed = 1;
    for (int round = 0; round <= n && changed; round++) {
        changed = 0;
        for (int j = 0; j < n; j++) {
            const double *ci = c + (size_t)row[j] * n;
            for (int k = 0; k < n; k++) {
                double d = dist[j] + ci[k] - ci[j];
                if (d < dist[k] - 1e-12) {
                    dist[k] = d;
                    changed = 1;
                }
            }
        }
    }
    assert_false(changed);
    free(row);
    free(dist);
}

static void test_optimal_large(void **state)
{
    (void)state;
    unsigned long long rng = 3;
    const int sizes[] = {50, 200};
    double *c = malloc(200 * 200 * sizeof *c);
    int assign[256];
    assert_non_null(c);
    for (size_t s = 0; s < 2; s++)
        for (int k = 0; k < NKINDS; k++)
            for (int t = 0; t < 3; t++) {
                int n = sizes[s];
                fill(k, n, &rng, c);
                double total;
                solve_checked(c, n, assign, &total);
                assert_no_negative_cycle(c, n, assign);
                if (k == CONSTANT)
                    assert_true(total == 0.75 * n);
            }
    free(c);
}

/* A planted permutation with zero cost among positive costs is found. */
static void test_planted(void **state)
{
    (void)state;
    enum { N = 120 };
    unsigned long long rng = 8;
    double *c = malloc(N * N * sizeof *c);
    int p[N], assign[N];
    msc_fake_shuffle(&rng, N, p);
    for (int i = 0; i < N * N; i++)
        c[i] = 0.01 + msc_fake_uniform(&rng);
    for (int i = 0; i < N; i++)
        c[i * N + p[i]] = 0.0;
    double total;
    solve_checked(c, N, assign, &total);
    assert_true(total == 0.0);
    assert_memory_equal(assign, p, sizeof p);
    free(c);
}

static void test_errors(void **state)
{
    (void)state;
    msc_err err;
    double c[4] = {0, 1, NAN, 0};
    int a[2];
    double total = -1;
    assert_int_equal(msc_assignment_solve(c, 2, a, &total, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "row 1, column 0"));
    assert_int_equal(msc_assignment_solve(c, -1, a, &total, &err), MSC_EINPUT);
    assert_int_equal(msc_assignment_solve(NULL, 2, a, &total, &err), MSC_EINPUT);
    assert_int_equal(msc_assignment_solve(NULL, 0, NULL, &total, &err), MSC_OK);
    assert_true(total == 0.0);
    c[2] = INFINITY;
    assert_int_equal(msc_assignment_solve(c, 2, a, NULL, &err), MSC_EINPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_brute_force_small),
        cmocka_unit_test(test_optimal_large),
        cmocka_unit_test(test_planted),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
