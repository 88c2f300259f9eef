/* Tests of Eq. 2 (core/graph/distortion.c) against hand-computed values and a
 * direct transcription of the formula. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "graph/distortion.h"
#include "fake_profile.h"

static void test_hand_example(void **state)
{
    (void)state;
    /* pair deviations: (0,1) 0, (0,2) 1, (1,2) 2 */
    const double ga[9] = {0, 1, 2, 1, 0, 3, 2, 3, 0};
    const double gb[9] = {0, 1, 1, 1, 0, 1, 1, 1, 0};
    const int id[3] = {0, 1, 2};
    double ind[3];
    msc_diso_individual(ga, 3, gb, 3, id, id, 3, ind);
    assert_float_equal(ind[0], 0.5, 1e-15);
    assert_float_equal(ind[1], 1.0, 1e-15);
    assert_float_equal(ind[2], 1.5, 1e-15);
    assert_float_equal(msc_diso(ga, 3, gb, 3, id, id, 3), 1.0, 1e-15);
}

static void test_small_n(void **state)
{
    (void)state;
    const double g[4] = {0, 0.5, 0.5, 0};
    const double h[4] = {0, 0.1, 0.1, 0};
    const int id[2] = {0, 1};
    double ind[2] = {-1, -1};
    assert_true(msc_diso(g, 2, h, 2, id, id, 0) == 0.0);
    assert_true(msc_diso(g, 2, h, 2, id, id, 1) == 0.0);
    msc_diso_individual(g, 2, h, 2, id, id, 1, ind);
    assert_true(ind[0] == 0.0);
    /* n = 2: each pair's only other pair differs by 0.4 */
    assert_float_equal(msc_diso(g, 2, h, 2, id, id, 2), 0.4, 1e-15);
    msc_diso_individual(g, 2, h, 2, id, id, 2, ind);
    assert_float_equal(ind[0], 0.4, 1e-15);
    assert_float_equal(ind[1], 0.4, 1e-15);
}

static void test_constant(void **state)
{
    (void)state;
    enum { N = 6 };
    double one[N * N], zero[N * N];
    for (int i = 0; i < N * N; i++) {
        one[i] = i % (N + 1) ? 1.0 : 0.0;
        zero[i] = 0.0;
    }
    const int id[N] = {0, 1, 2, 3, 4, 5}, rev[N] = {5, 4, 3, 2, 1, 0};
    assert_float_equal(msc_diso(one, N, zero, N, id, rev, N), 1.0, 1e-15);
    assert_true(msc_diso(one, N, one, N, id, rev, N) == 0.0);
}

/* Eq. 2 written out directly, with strides and index lists that skip rows. */
static void test_against_formula(void **state)
{
    (void)state;
    enum { LD = 13, N = 7 };
    unsigned long long rng = 42;
    double ga[LD * LD], gb[LD * LD];
    for (int t = 0; t < 20; t++) {
        for (int i = 0; i < LD * LD; i++) {
            ga[i] = msc_fake_uniform(&rng); /* not even symmetric */
            gb[i] = msc_fake_uniform(&rng);
        }
        int pa[N], pb[N], qa[LD], qb[LD];
        msc_fake_shuffle(&rng, LD, qa);
        msc_fake_shuffle(&rng, LD, qb);
        for (int i = 0; i < N; i++) {
            pa[i] = qa[i];
            pb[i] = qb[i];
        }
        double outer = 0.0, ind[N];
        msc_diso_individual(ga, LD, gb, LD, pa, pb, N, ind);
        for (int i = 0; i < N; i++) {
            double inner = 0.0;
            for (int j = 0; j < N; j++)
                if (j != i)
                    inner += fabs(ga[pa[i] * LD + pa[j]] - gb[pb[i] * LD + pb[j]]);
            assert_float_equal(ind[i], inner / (N - 1), 1e-14);
            outer += inner / (N - 1);
        }
        double d = msc_diso(ga, LD, gb, LD, pa, pb, N);
        assert_float_equal(d, outer / N, 1e-14);

        /* relabelling the pairs jointly does not change D */
        int r[N], ra[N], rb[N];
        msc_fake_shuffle(&rng, N, r);
        for (int i = 0; i < N; i++) {
            ra[i] = pa[r[i]];
            rb[i] = pb[r[i]];
        }
        assert_float_equal(msc_diso(ga, LD, gb, LD, ra, rb, N), d, 1e-14);
    }
}

static void test_isometric_copy_is_zero(void **state)
{
    (void)state;
    unsigned long long rng = 7;
    double pts[3 * 20];
    msc_fake_points(&rng, 20, pts);
    msc_profile a, b;
    assert_int_equal(msc_fake_profile(pts, 5, 20, &a), 0);
    int q[20];
    for (int i = 0; i < 20; i++)
        q[i] = (i * 7) % 20;
    assert_int_equal(msc_fake_profile_permuted(&a, q, 0.0, &rng, &b), 0);
    /* sample j of b is sample q[j] of a: the pairs (q[j], j) are isometric */
    int id[20];
    for (int j = 0; j < 20; j++)
        id[j] = j;
    assert_true(msc_diso(a.geo, 20, b.geo, 20, q, id, 20) == 0.0);
    assert_true(msc_diso(a.geo, 20, b.geo, 20, id, id, 20) > 0.05);
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_example),
        cmocka_unit_test(test_small_n),
        cmocka_unit_test(test_constant),
        cmocka_unit_test(test_against_formula),
        cmocka_unit_test(test_isometric_copy_is_zero),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
