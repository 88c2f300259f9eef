/* Tests of core/path/path_price.c, the memo of induced-map prices (Eq. 3): ranks
 * of permutations, prices against msc_dense_map, the batch interface and its
 * independence from the thread count, concurrent use, and errors. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "msc/dense.h"
#include "msc/parallel.h"
#include "path_fixture.h"
#include "path/path_price.h"
#include "util/perm.h"

/* The idx-th permutation of 0..n-1 in lexicographic order (factorial
 * number system). */
static void nth_perm(int idx, int n, int *p)
{
    int fact = 1, used = 0;
    for (int i = 2; i < n; i++)
        fact *= i;
    for (int i = 0; i < n; i++) {
        int d = idx / fact, v = 0;
        idx %= fact;
        if (i < n - 1)
            fact /= n - 1 - i;
        for (;; v++)
            if (!(used & 1 << v) && d-- == 0)
                break;
        used |= 1 << v;
        p[i] = v;
    }
}

/* Every tuple of n values in 0..n-1, in lexicographic order (an odometer):
 * the permutations among them must get ranks 0, 1, 2, ... and nth_perm must
 * give them back. */
static void test_rank_is_lexicographic(void **state)
{
    (void)state;
    for (int n = 1; n <= 7; n++) {
        int t[7] = {0}, want = 0, q[7];
        for (;;) {
            unsigned seen = 0;
            for (int i = 0; i < n; i++)
                seen |= 1u << t[i];
            if (seen == (1u << n) - 1) {
                assert_int_equal(msc_perm_rank(t, n), want);
                nth_perm(want++, n, q);
                assert_memory_equal(q, t, (size_t)n * sizeof *t);
            }
            int i = n - 1;
            while (i >= 0 && ++t[i] == n)
                t[i--] = 0;
            if (i < 0)
                break;
        }
        int fact = 1;
        for (int i = 2; i <= n; i++)
            fact *= i;
        assert_int_equal(want, fact);
    }
    int rev[10];
    for (int i = 0; i < 10; i++)
        rev[i] = 9 - i;
    assert_int_equal(msc_perm_rank(rev, 10), 3628800 - 1);
}

/* Ground-truth price: msc_dense_map itself. */
static double dense_D(const pfx_collection *c, int k, int l, const int *perm)
{
    int dense[40];
    double D;
    msc_err err = {0};
    assert_int_equal(msc_dense_map(c->P[k], c->P[l], perm, dense, &D, &err),
                     MSC_OK);
    return D;
}

static void test_get_remembers(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 4, 5, 30, 0.02, 0, 3), 0);
    msc_prices *pm;
    msc_err err = {0};
    assert_int_equal(msc_prices_new(c.P, 4, &pm, &err), MSC_OK);
    int q[5];
    /* Asked twice: the same values, a matching only the first time. */
    for (int twice = 0; twice < 2; twice++) {
        for (int i = 0; i < 40; i++) {
            double D;
            nth_perm(3 * i, 5, q);
            assert_int_equal(msc_prices_get(pm, 0, 2, q, &D, &err), MSC_OK);
            assert_true(D == dense_D(&c, 0, 2, q));
        }
        assert_int_equal(msc_prices_matchings(pm), 40);
    }
    /* Another pair is another table. */
    double D;
    assert_int_equal(msc_prices_get(pm, 1, 3, q, &D, &err), MSC_OK);
    assert_true(D == dense_D(&c, 1, 3, q));
    assert_int_equal(msc_prices_matchings(pm), 41);
    msc_prices_free(pm);
    msc_prices_free(NULL);
    pfx_free(&c);
}

/* Every pair of 6 shapes, the first 30 maps of each, asked twice (so queued
 * once): settle on 1 and on 3 threads gives the same prices, msc_dense_map's. */
static void test_batch_any_thread_count(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 6, 4, 20, 0.05, 0, 5), 0);
    msc_prices *pm[2];
    msc_err err = {0};
    for (int t = 0; t < 2; t++) {
        assert_int_equal(msc_prices_new(c.P, 6, &pm[t], &err), MSC_OK);
        for (int twice = 0; twice < 2; twice++)
            for (int k = 0; k < 6; k++)
                for (int l = k + 1; l < 6; l++)
                    for (int i = 0; i < 24; i++) {
                        int p[4];
                        nth_perm(i, 4, p);
                        assert_int_equal(msc_prices_want(pm[t], k, l, p, &err),
                                         MSC_OK);
                    }
        assert_int_equal(msc_prices_settle(pm[t], t ? 3 : 1, &err), MSC_OK);
        assert_int_equal(msc_prices_matchings(pm[t]), 15 * 24);
    }
    for (int k = 0; k < 6; k++)
        for (int l = k + 1; l < 6; l++)
            for (int i = 0; i < 24; i++) {
                int p[4];
                double a, b;
                nth_perm(i, 4, p);
                assert_int_equal(msc_prices_get(pm[0], k, l, p, &a, &err),
                                 MSC_OK);
                assert_int_equal(msc_prices_get(pm[1], k, l, p, &b, &err),
                                 MSC_OK);
                assert_memory_equal(&a, &b, sizeof a);
                assert_true(a == dense_D(&c, k, l, p));
            }
    /* Nothing queued: settling again does nothing. */
    assert_int_equal(msc_prices_settle(pm[1], 2, &err), MSC_OK);
    assert_int_equal(msc_prices_matchings(pm[1]), 15 * 24);
    msc_prices_free(pm[0]);
    msc_prices_free(pm[1]);
    pfx_free(&c);
}

typedef struct race {
    const pfx_collection *c;
    msc_prices *pm;
    double got[240];
} race;

static int race_one(void *ctx, int i, msc_err *err)
{
    race *x = ctx;
    int p[4], k = i / 24 % 3;
    nth_perm(i % 24, 4, p);
    return msc_prices_get(x->pm, k, k + 2, p, &x->got[i], err);
}

/* Several threads asking for the same maps at once. */
static void test_concurrent_get(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 5, 4, 40, 0.02, 0, 9), 0);
    race x = {.c = &c};
    msc_err err = {0};
    assert_int_equal(msc_prices_new(c.P, 5, &x.pm, &err), MSC_OK);
    assert_int_equal(msc_parallel_for(240, 4, race_one, &x, 0, NULL, &err),
                     MSC_OK);
    for (int i = 0; i < 240; i++) {
        int p[4], k = i / 24 % 3;
        nth_perm(i % 24, 4, p);
        assert_true(x.got[i] == dense_D(&c, k, k + 2, p));
    }
    long n = msc_prices_matchings(x.pm);
    assert_true(n >= 72 && n <= 240);
    msc_prices_free(x.pm);
    pfx_free(&c);
}

/* A memo for 71 shapes costs nothing until used; a far pair works. */
static void test_many_shapes(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 71, 6, 12, 0.02, 0, 13), 0);
    msc_prices *pm;
    msc_err err = {0};
    assert_int_equal(msc_prices_new(c.P, 71, &pm, &err), MSC_OK);
    int p[6] = {5, 4, 3, 2, 1, 0};
    double D;
    assert_int_equal(msc_prices_get(pm, 3, 70, p, &D, &err), MSC_OK);
    assert_true(D == dense_D(&c, 3, 70, p));
    assert_int_equal(msc_prices_matchings(pm), 1);
    msc_prices_free(pm);
    pfx_free(&c);
}

/* A price that cannot be computed fails with the pair named, by both
 * interfaces. */
static void test_errors(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 3, 4, 10, 0.02, 0, 17), 0);
    c.prof[2].geo[13] = NAN;
    msc_prices *pm;
    msc_err err = {0};
    assert_int_equal(msc_prices_new(c.P, 3, &pm, &err), MSC_OK);
    int p[4] = {0, 1, 2, 3};
    double D;
    assert_int_equal(msc_prices_get(pm, 0, 2, p, &D, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "map 0-2"));
    msc_err err2 = {0};
    assert_int_equal(msc_prices_want(pm, 0, 2, p, &err2), MSC_OK);
    assert_int_equal(msc_prices_settle(pm, 2, &err2), MSC_EINPUT);
    assert_non_null(strstr(err2.msg, "map 0-2"));
    /* The healthy pair still works. */
    assert_int_equal(msc_prices_get(pm, 0, 1, p, &D, &err), MSC_OK);
    msc_prices_free(pm);
    pfx_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rank_is_lexicographic),
        cmocka_unit_test(test_get_remembers),
        cmocka_unit_test(test_batch_any_thread_count),
        cmocka_unit_test(test_concurrent_get),
        cmocka_unit_test(test_many_shapes),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
