/* Tests of map enumeration (core/graph/enumerate.c): the branch-and-bound top R
 * equals the brute-force top R exactly (maps, order and values), on random,
 * tied, constant and asymmetric matrices, and finds the planted map of a
 * near-isometric pair. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brute.h"
#include "graph/distortion.h"
#include "graph/enumerate.h"
#include "fake_profile.h"

enum kind { CONTINUOUS, TIED, BINARY, CONSTANT, ASYMMETRIC, NKINDS };

/* n x n in [0, 1]; symmetric with zero diagonal except ASYMMETRIC. */
static void fill(enum kind k, int n, unsigned long long *rng, double cst,
                 double *g)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double u = msc_fake_uniform(rng);
            double v = k == CONTINUOUS || k == ASYMMETRIC ? u
                       : k == TIED                     ? floor(u * 5) / 4
                       : k == BINARY                   ? (u < 0.5)
                                                       : cst;
            if (i == j)
                g[i * n + j] = k == ASYMMETRIC ? v : 0.0;
            else if (j > i || k == ASYMMETRIC)
                g[i * n + j] = v;
            else
                g[i * n + j] = g[j * n + i];
        }
}

static int factorial(int n)
{
    return n <= 1 ? 1 : n * factorial(n - 1);
}

static void assert_same_maps(const msc_ext_map *x, const msc_ext_map *y,
                             int count, int n)
{
    for (int r = 0; r < count; r++) {
        if (memcmp(x[r].perm, y[r].perm, (size_t)n * sizeof(int)) != 0 ||
            memcmp(&x[r].d_iso, &y[r].d_iso, sizeof(double)) != 0)
            fail_msg("rank %d differs: d %.17g vs %.17g", r, x[r].d_iso,
                     y[r].d_iso);
    }
}

static int lex_less(const int *p, const int *q, int n)
{
    for (int i = 0; i < n; i++)
        if (p[i] != q[i])
            return p[i] < q[i];
    return 0;
}

/* The full brute-force ranking holds every permutation once, each with its
 * Eq. 2 value, in (d_iso, perm) order. */
static void check_full_ranking(const double *ga, const double *gb, int n,
                               const msc_ext_map *all, int count)
{
    const int id[MSC_MAX_EXT] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    assert_int_equal(count, factorial(n));
    for (int r = 0; r < count; r++) {
        assert_true(all[r].d_iso ==
                    msc_diso(ga, n, gb, n, id, all[r].perm, n));
        if (r > 0)
            assert_true(all[r - 1].d_iso < all[r].d_iso ||
                        (all[r - 1].d_iso == all[r].d_iso &&
                         lex_less(all[r - 1].perm, all[r].perm, n)));
    }
}

static void compare_on(const double *ga, const double *gb, int n,
                       msc_ext_map *all, msc_ext_map *top)
{
    msc_err err;
    int nall = 0, ntop = 0, nf = factorial(n);
    assert_int_equal(msc_brute_enumerate(ga, n, gb, n, n, nf, all, &nall, &err),
                     MSC_OK);
    check_full_ranking(ga, gb, n, all, nall);
    const int Rs[] = {1, 2, 5, 16, nf, nf + 3};
    for (size_t t = 0; t < sizeof Rs / sizeof Rs[0]; t++) {
        int R = Rs[t];
        assert_int_equal(msc_enumerate_top(ga, n, gb, n, n, R, top, &ntop, &err),
                         MSC_OK);
        assert_int_equal(ntop, R < nf ? R : nf);
        assert_same_maps(top, all, ntop, n);
        if (R <= 16) {
            int nb = 0;
            assert_int_equal(msc_brute_enumerate(ga, n, gb, n, n, R, top, &nb,
                                                 &err), MSC_OK);
            assert_int_equal(nb, ntop);
            assert_same_maps(top, all, nb, n);
        }
    }
}

static void test_top_equals_brute_small(void **state)
{
    (void)state;
    unsigned long long rng = 1234;
    msc_ext_map *all = malloc(40330 * sizeof *all);
    msc_ext_map *top = malloc(40330 * sizeof *top);
    assert_non_null(all);
    assert_non_null(top);
    double ga[64], gb[64];
    for (int n = 2; n <= 8; n++) {
        int trials = n <= 6 ? 40 : n == 7 ? 12 : 4;
        for (int t = 0; t < trials; t++)
            for (int k = 0; k < NKINDS; k++) {
                fill(k, n, &rng, 0.5, ga);
                /* CONSTANT: equal (every map ties at 0) or different
                 * constants on alternate trials */
                fill(k, n, &rng, t % 2 ? 0.5 : 0.2, gb);
                compare_on(ga, gb, n, all, top);
            }
    }
    free(all);
    free(top);
}

/* Brute force and branch and bound over all 9! maps, a few matrices. */
static void test_top_equals_brute_n9(void **state)
{
    (void)state;
    enum { N = 9, R = 16 };
    unsigned long long rng = 99;
    double ga[N * N], gb[N * N];
    msc_ext_map top[R], ref[R];
    msc_err err;
    const enum kind kinds[] = {CONTINUOUS, TIED, CONSTANT, ASYMMETRIC};
    for (size_t t = 0; t < sizeof kinds / sizeof kinds[0]; t++) {
        fill(kinds[t], N, &rng, 0.3, ga);
        fill(kinds[t], N, &rng, 0.3, gb);
        int nt = 0, nr = 0;
        assert_int_equal(msc_enumerate_top(ga, N, gb, N, N, R, top, &nt, &err),
                         MSC_OK);
        assert_int_equal(msc_brute_enumerate(ga, N, gb, N, N, R, ref, &nr, &err),
                         MSC_OK);
        assert_int_equal(nt, R);
        assert_int_equal(nr, R);
        assert_same_maps(top, ref, R, N);
    }
}

/* gb is ga relabelled by q plus noise: the top map is q's inverse, for every
 * n, and equals brute force also in this (heavily pruned) regime. */
static void test_near_isometric(void **state)
{
    (void)state;
    unsigned long long rng = 5;
    for (int n = 3; n <= 9; n++)
        for (int t = 0; t < 5; t++) {
            double pts[3 * MSC_MAX_EXT];
            msc_fake_points(&rng, n, pts);
            msc_profile a, b;
            int q[MSC_MAX_EXT];
            msc_fake_shuffle(&rng, n, q);
            assert_int_equal(msc_fake_profile(pts, n, n, &a), 0);
            assert_int_equal(msc_fake_profile_permuted(&a, q, 1e-4, &rng, &b), 0);
            msc_ext_map top[16], ref[16];
            int nt = 0, nr = 0;
            msc_err err;
            assert_int_equal(msc_enumerate_top(a.geo, n, b.geo, n, n, 16, top,
                                               &nt, &err), MSC_OK);
            for (int j = 0; j < n; j++)
                assert_int_equal(top[0].perm[q[j]], j);
            assert_true(top[0].d_iso < 1e-4);
            assert_int_equal(msc_brute_enumerate(a.geo, n, b.geo, n, n, 16, ref,
                                                 &nr, &err), MSC_OK);
            assert_int_equal(nt, nr);
            assert_same_maps(top, ref, nt, n);
            msc_fake_profile_free(&a);
            msc_fake_profile_free(&b);
        }
}

/* Strides larger than n: only the top-left block is read. */
static void test_stride(void **state)
{
    (void)state;
    enum { N = 5, LD = 8 };
    unsigned long long rng = 77;
    double sa[N * N], sb[N * N], ga[LD * LD], gb[LD * LD];
    fill(CONTINUOUS, N, &rng, 0, sa);
    fill(CONTINUOUS, N, &rng, 0, sb);
    for (int i = 0; i < LD * LD; i++)
        ga[i] = gb[i] = NAN; /* outside the block: must not be read */
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            ga[i * LD + j] = sa[i * N + j];
            gb[i * LD + j] = sb[i * N + j];
        }
    msc_ext_map x[10], y[10];
    int nx, ny;
    msc_err err;
    assert_int_equal(msc_enumerate_top(ga, LD, gb, LD, N, 10, x, &nx, &err), MSC_OK);
    assert_int_equal(msc_enumerate_top(sa, N, sb, N, N, 10, y, &ny, &err), MSC_OK);
    assert_int_equal(nx, ny);
    assert_same_maps(x, y, nx, N);
}

static void test_n1_and_errors(void **state)
{
    (void)state;
    double g[4] = {0, 0.5, 0.5, 0};
    msc_ext_map out[4];
    int nout = -1;
    msc_err err;
    assert_int_equal(msc_enumerate_top(g, 2, g, 2, 1, 5, out, &nout, &err), MSC_OK);
    assert_int_equal(nout, 1);
    assert_int_equal(out[0].perm[0], 0);
    assert_true(out[0].d_iso == 0.0);

    assert_int_equal(msc_enumerate_top(g, 2, g, 2, 2, 0, out, &nout, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "R = 0"));
    assert_int_equal(msc_enumerate_top(g, 2, g, 2, 11, 1, out, &nout, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "11 extremities"));
    assert_int_equal(msc_enumerate_top(g, 1, g, 2, 2, 1, out, &nout, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "stride"));
    g[1] = NAN;
    assert_int_equal(msc_enumerate_top(g, 2, g, 2, 2, 1, out, &nout, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "not finite"));
    assert_int_equal(msc_enumerate_top(NULL, 2, g, 2, 2, 1, out, &nout, &err),
                     MSC_EINPUT);
}

static void test_count(void **state)
{
    (void)state;
    assert_int_equal(msc_enumerate_count(0, 5), 1);
    assert_int_equal(msc_enumerate_count(3, 5), 5);
    assert_int_equal(msc_enumerate_count(3, 100), 6);
    assert_int_equal(msc_enumerate_count(10, 2147483647), 3628800);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_top_equals_brute_small),
        cmocka_unit_test(test_top_equals_brute_n9),
        cmocka_unit_test(test_near_isometric),
        cmocka_unit_test(test_stride),
        cmocka_unit_test(test_n1_and_errors),
        cmocka_unit_test(test_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
