/* Tests of dense evaluation (core/graph/dense.c): the outlier cut on hand-made
 * lists, the dense map on isometric copies (recovers the relabelling, D = 0)
 * and against a brute-force transcription of Sec. 4.2 on small profiles. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/dense.h"
#include "graph/distortion.h"
#include "brute.h"
#include "fake_profile.h"

/* Expects the cut of v[0..n) to keep exactly the flags in want. */
static void check_cut(const double *v, int n, const char *want)
{
    unsigned char keep[16];
    int kept = msc_outlier_cut(v, n, keep), count = 0;
    for (int i = 0; i < n; i++) {
        if (keep[i] != (want[i] == '1'))
            fail_msg("value %d (%g): kept %d, expected %c", i, v[i], keep[i],
                     want[i]);
        count += keep[i];
    }
    assert_int_equal(kept, count);
}

static void test_cut_short_lists(void **state)
{
    (void)state;
    const double v[2] = {0.0, 100.0};
    check_cut(v, 0, "");
    check_cut(v, 1, "1");
    check_cut(v, 2, "11");
    const double w[3] = {0.0, 1.0, 100.0}; /* only two differences: no jump */
    check_cut(w, 3, "111");
}

static void test_cut_no_jump(void **state)
{
    (void)state;
    const double even[5] = {1, 2, 3, 4, 5};
    check_cut(even, 5, "11111");
    /* a difference equal to the sum of the first two is not larger */
    const double eq[4] = {0, 1, 2, 4};
    check_cut(eq, 4, "1111");
    const double same[4] = {0.3, 0.3, 0.3, 0.3};
    check_cut(same, 4, "1111");
}

static void test_cut_jumps(void **state)
{
    (void)state;
    /* sorted 1 2 3 4 10: threshold 2, jump 4 -> 10 */
    const double end[5] = {10, 1, 4, 2, 3};
    check_cut(end, 5, "01111");
    /* sorted 1 2 3 7 8 9: jump 3 -> 7, everything above 3 dropped */
    const double mid[6] = {8, 1, 9, 3, 7, 2};
    check_cut(mid, 6, "010101");
    /* the first jump counts, not the largest: 2 -> 5 before 6 -> 20 */
    const double first[6] = {0, 1, 2, 5, 6, 20};
    check_cut(first, 6, "111000");
    /* jump right after the third value */
    const double third[4] = {0.5, 0.25, 0.0, 2.0};
    check_cut(third, 4, "1110");
}

static void test_cut_ties(void **state)
{
    (void)state;
    /* 0 0 0 .5 .5: threshold 0, so any rise is a jump; ties at the cut stay */
    const double zero[5] = {0.5, 0, 0.5, 0, 0};
    check_cut(zero, 5, "01011");
    /* 1 1 2 2 5 5: threshold 0 + 1; equal neighbours are no jump */
    const double pairs[6] = {5, 2, 1, 5, 2, 1};
    check_cut(pairs, 6, "011011");
    /* several values equal to the one before the jump are all kept */
    const double atcut[6] = {0, 1, 2, 2, 2, 9};
    check_cut(atcut, 6, "111110");
}

static int *identity(int n)
{
    int *p = malloc((size_t)n * sizeof *p);
    for (int i = 0; i < n; i++)
        p[i] = i;
    return p;
}

static void test_identical_profiles(void **state)
{
    (void)state;
    enum { NE = 6, NS = 50 };
    unsigned long long rng = 21;
    double pts[3 * NS];
    msc_fake_points(&rng, NS, pts);
    msc_profile a, b;
    assert_int_equal(msc_fake_profile(pts, NE, NS, &a), 0);
    int *id = identity(NS);
    assert_int_equal(msc_fake_profile_permuted(&a, id, 0.0, &rng, &b), 0);
    int dense[NS];
    double D = -1;
    msc_err err;
    assert_int_equal(msc_dense_map(&a, &b, id, dense, &D, &err), MSC_OK);
    assert_memory_equal(dense, id, sizeof dense);
    assert_true(D == 0.0);
    free(id);
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
}

/* b is a relabelled copy of a (extremities among themselves, dense samples
 * among themselves): the true extremity map gives back the relabelling,
 * exactly without noise and also with a little noise. */
static void test_permuted_copy(void **state)
{
    (void)state;
    enum { NE = 6, NS = 80 };
    unsigned long long rng = 31;
    for (int t = 0; t < 6; t++) {
        double pts[3 * NS];
        msc_fake_points(&rng, NS, pts);
        msc_profile a, b;
        assert_int_equal(msc_fake_profile(pts, NE, NS, &a), 0);
        int q[NS], qe[NE], qd[NS - NE], inv[NS];
        msc_fake_shuffle(&rng, NE, qe);
        msc_fake_shuffle(&rng, NS - NE, qd);
        for (int j = 0; j < NS; j++)
            q[j] = j < NE ? qe[j] : NE + qd[j - NE];
        for (int j = 0; j < NS; j++)
            inv[q[j]] = j;
        double noise = t % 2 ? 1e-4 : 0.0;
        assert_int_equal(msc_fake_profile_permuted(&a, q, noise, &rng, &b), 0);
        int dense[NS];
        double D;
        msc_err err;
        assert_int_equal(msc_dense_map(&a, &b, inv, dense, &D, &err), MSC_OK);
        assert_memory_equal(dense, inv, sizeof dense);
        if (noise == 0.0)
            assert_true(D == 0.0);
        else
            assert_true(D > 0.0 && D < noise);
        msc_fake_profile_free(&a);
        msc_fake_profile_free(&b);
    }
}

/* Sec. 4.2 written out: individual distortions of the extremity pairs, the
 * cut, c_ab over the kept pairs, and the optimum over all 7! dense maps. */
static void test_against_brute_force(void **state)
{
    (void)state;
    enum { NS = 7 };
    unsigned long long rng = 41;
    for (int t = 0; t < 40; t++) {
        int ne = 3 + t % 4;
        double pa[3 * NS], pb[3 * NS];
        msc_fake_points(&rng, NS, pa);
        msc_fake_points(&rng, NS, pb);
        msc_profile a, b;
        assert_int_equal(msc_fake_profile(pa, ne, NS, &a), 0);
        assert_int_equal(msc_fake_profile(pb, ne, NS, &b), 0);
        int perm[MSC_MAX_EXT];
        msc_fake_shuffle(&rng, ne, perm);

        double ind[MSC_MAX_EXT];
        unsigned char keep[MSC_MAX_EXT];
        for (int i = 0; i < ne; i++) {
            double s = 0;
            for (int j = 0; j < ne; j++)
                if (j != i)
                    s += fabs(a.geo[i * NS + j] - b.geo[perm[i] * NS + perm[j]]);
            ind[i] = s / (ne - 1);
        }
        int nk = msc_outlier_cut(ind, ne, keep);
        double c[NS * NS];
        for (int x = 0; x < NS; x++)
            for (int y = 0; y < NS; y++) {
                double s = 0;
                for (int k = 0; k < ne; k++)
                    if (keep[k])
                        s += fabs(a.geo[x * NS + k] - b.geo[y * NS + perm[k]]);
                c[x * NS + y] = s / nk;
            }
        int dense[NS];
        double best = msc_brute_assignment_min(c, NS), D;
        msc_err err;
        assert_int_equal(msc_dense_map(&a, &b, perm, dense, &D, &err), MSC_OK);
        double got = 0, dsum = 0;
        for (int x = 0; x < NS; x++) {
            got += c[x * NS + dense[x]];
            double s = 0;
            for (int z = 0; z < NS; z++)
                if (z != x)
                    s += fabs(a.geo[x * NS + z] - b.geo[dense[x] * NS + dense[z]]);
            dsum += s / (NS - 1);
        }
        assert_float_equal(got, best, 1e-12);
        assert_float_equal(D, dsum / NS, 1e-12);
        msc_fake_profile_free(&a);
        msc_fake_profile_free(&b);
    }
}

static void test_errors(void **state)
{
    (void)state;
    enum { NS = 10 };
    unsigned long long rng = 51;
    double pts[3 * NS];
    msc_fake_points(&rng, NS, pts);
    msc_profile a, b, c;
    assert_int_equal(msc_fake_profile(pts, 4, NS, &a), 0);
    assert_int_equal(msc_fake_profile(pts, 5, NS, &b), 0);
    assert_int_equal(msc_fake_profile(pts, 4, NS - 1, &c), 0);
    int perm[5] = {0, 1, 2, 3, 4}, dense[NS];
    double D;
    msc_err err;
    assert_int_equal(msc_dense_map(&a, &b, perm, dense, &D, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "4 and 5 extremities"));
    assert_int_equal(msc_dense_map(&a, &c, perm, dense, &D, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "10 and 9 dense samples"));
    int dup[4] = {0, 1, 1, 3}, out[4] = {0, 1, 2, 4};
    assert_int_equal(msc_dense_map(&a, &a, dup, dense, &D, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "not a bijection"));
    assert_int_equal(msc_dense_map(&a, &a, out, dense, &D, &err), MSC_EINPUT);
    assert_int_equal(msc_dense_map(&a, NULL, perm, dense, &D, &err), MSC_EINPUT);
    assert_int_equal(msc_dense_map(&a, &a, NULL, dense, &D, &err), MSC_EINPUT);
    a.geo[3] = NAN;
    assert_int_equal(msc_dense_map(&a, &a, perm, dense, &D, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "not finite"));
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
    msc_fake_profile_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cut_short_lists),
        cmocka_unit_test(test_cut_no_jump),
        cmocka_unit_test(test_cut_jumps),
        cmocka_unit_test(test_cut_ties),
        cmocka_unit_test(test_identical_profiles),
        cmocka_unit_test(test_permuted_copy),
        cmocka_unit_test(test_against_brute_force),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
