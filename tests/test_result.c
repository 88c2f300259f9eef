/* Tests of core/result.c: pair indexing, composition of a path into all
 * pairwise maps (against ground truth and hand composition), their prices
 * (Eqs. 1, 9), consistency over every triple, and the input guards. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fake_profile.h"
#include "path_fixture.h"
#include "result.h"

static void test_pair_index(void **state)
{
    (void)state;
    assert_int_equal(msc_npairs(0), 0);
    assert_int_equal(msc_npairs(1), 0);
    assert_int_equal(msc_npairs(2), 1);
    assert_int_equal(msc_npairs(71), 71 * 70 / 2);
    for (int M = 2; M <= 9; M++) {
        int want = 0;
        for (int k = 0; k < M; k++)
            for (int l = k + 1; l < M; l++)
                assert_int_equal(msc_pair_index(M, k, l), want++);
        assert_int_equal(want, msc_npairs(M));
        assert_int_equal(msc_pair_index(M, 1, 1), -1);
        assert_int_equal(msc_pair_index(M, 2, 1), -1);
        assert_int_equal(msc_pair_index(M, -1, 1), -1);
        assert_int_equal(msc_pair_index(M, 0, M), -1);
    }
}

/* The true candidate of every graph (found by its maps; a decoy may share
 * the true dense map). */
static void true_path(const pfx_collection *c, int *choice)
{
    int ns = c->n_samples, ne = c->n_ext;
    int *t = malloc((size_t)ns * sizeof *t), te[MSC_MAX_EXT];
    for (int m = 0; m < c->M - 1; m++) {
        pfx_true_map(c, m, m + 1, ns, t);
        pfx_true_map(c, m, m + 1, ne, te);
        choice[m] = -1;
        for (int j = 0; j < c->G[m].n; j++)
            if (!memcmp(c->G[m].c[j].dense, t, (size_t)ns * sizeof *t) &&
                !memcmp(c->G[m].c[j].map.perm, te, (size_t)ne * sizeof *te))
                choice[m] = j;
        assert_true(choice[m] >= 0);
    }
    free(t);
}

static void test_truth_path_gives_true_maps(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 6, 5, 30, 0.005, 0, 11), 0);
    assert_int_equal(pfx_graphs_random(&c, 6, 7, 0, 12), 0);
    int choice[5], t[30];
    true_path(&c, choice);
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_result_from_path(c.P, c.G, c.M, choice, &r, &err),
                     MSC_OK);
    assert_int_equal(r.M, 6);
    assert_int_equal(r.n_ext, 5);
    assert_int_equal(r.n_samples, 30);
    assert_memory_equal(r.choice, choice, sizeof choice);
    for (int k = 0; k < c.M; k++)
        for (int l = k + 1; l < c.M; l++) {
            int p = msc_pair_index(c.M, k, l);
            pfx_true_map(&c, k, l, 30, t);
            assert_memory_equal(r.dense + p * 30, t, 30 * sizeof(int));
            pfx_true_map(&c, k, l, 5, t);
            assert_memory_equal(r.ext + p * 5, t, 5 * sizeof(int));
        }
    msc_result_free(&r);
    msc_result_free(&r); /* freeing twice is harmless */
    pfx_free(&c);
}

/* Any path: pair maps equal hand composition, pair_D equals msc_diso of it,
 * consecutive pair_D equals the candidate's D, D and D_tilde are the means. */
static void test_prices_and_means(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 7, 6, 25, 0.01, 0, 21), 0);
    assert_int_equal(pfx_graphs_random(&c, 5, 6, 0, 22), 0);
    unsigned long long st = 23;
    for (int trial = 0; trial < 10; trial++) {
        int choice[6], map[25];
        for (int m = 0; m < 6; m++)
            choice[m] = (int)(msc_fake_uniform(&st) * 5);
        msc_result r;
        msc_err err = {0};
        assert_int_equal(msc_result_from_path(c.P, c.G, 7, choice, &r, &err),
                         MSC_OK);
        double sum = 0, path = 0;
        for (int k = 0; k < 7; k++)
            for (int l = k + 1; l < 7; l++) {
                int p = msc_pair_index(7, k, l);
                double want = pfx_path_pair_D(&c, choice, k, l, map);
                assert_memory_equal(r.dense + p * 25, map, sizeof map);
                assert_true(r.pair_D[p] == want);
                sum += r.pair_D[p];
                if (l == k + 1) {
                    assert_float_equal(r.pair_D[p],
                                       c.G[k].c[choice[k]].D, 1e-12);
                    path += r.pair_D[p];
                    assert_memory_equal(r.ext + p * 6,
                                        c.G[k].c[choice[k]].map.perm,
                                        6 * sizeof(int));
                }
            }
        assert_float_equal(r.D, sum / 21, 1e-15);
        assert_float_equal(r.D_tilde, path / 6, 1e-15);
        msc_result_free(&r);
    }
    pfx_free(&c);
}

/* For every triple k < l < m: (l -> m) o (k -> l) == (k -> m). */
static void test_consistency_every_triple(void **state)
{
    (void)state;
    enum { M = 8, NE = 6, NS = 20 };
    pfx_collection c;
    assert_int_equal(pfx_make(&c, M, NE, NS, 0.01, 0, 31), 0);
    assert_int_equal(pfx_graphs_random(&c, 4, 5, 0, 32), 0);
    int choice[M - 1] = {3, 1, 0, 2, 2, 1, 3};
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_result_from_path(c.P, c.G, M, choice, &r, &err),
                     MSC_OK);
    int triples = 0;
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++)
            for (int m = l + 1; m < M; m++) {
                const int *kl = r.dense + msc_pair_index(M, k, l) * NS;
                const int *lm = r.dense + msc_pair_index(M, l, m) * NS;
                const int *km = r.dense + msc_pair_index(M, k, m) * NS;
                for (int i = 0; i < NS; i++)
                    assert_int_equal(lm[kl[i]], km[i]);
                const int *ekl = r.ext + msc_pair_index(M, k, l) * NE;
                const int *elm = r.ext + msc_pair_index(M, l, m) * NE;
                const int *ekm = r.ext + msc_pair_index(M, k, m) * NE;
                for (int i = 0; i < NE; i++)
                    assert_int_equal(elm[ekl[i]], ekm[i]);
                triples++;
            }
    assert_int_equal(triples, M * (M - 1) * (M - 2) / 6);
    msc_result_free(&r);
    pfx_free(&c);
}

static void expect_input_error(pfx_collection *c, int M, const int *choice,
                               const char *needle)
{
    msc_result r;
    memset(&r, 0xff, sizeof r);
    msc_err err = {0};
    assert_int_equal(msc_result_from_path(c->P, c->G, M, choice, &r, &err),
                     MSC_EINPUT);
    assert_int_equal(err.code, MSC_EINPUT);
    if (!strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
    /* Nothing allocated, and the result is safe to free. */
    assert_null(r.choice);
    assert_null(r.dense);
    msc_result_free(&r);
}

static void test_input_guards(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 4, 4, 12, 0.01, 0, 41), 0);
    assert_int_equal(pfx_graphs_random(&c, 3, 3, 0, 42), 0);
    int choice[3] = {0, 1, 2};
    expect_input_error(&c, 1, choice, "shapes");
    expect_input_error(&c, 4, NULL, "choice");
    choice[1] = 3;
    expect_input_error(&c, 4, choice, "out of range");
    choice[1] = -1;
    expect_input_error(&c, 4, choice, "out of range");
    choice[1] = 1;

    int save = c.G[2].c[1].dense[4];
    c.G[2].c[1].dense[4] = c.G[2].c[1].dense[5];
    expect_input_error(&c, 4, choice, "not a bijection");
    c.G[2].c[1].dense[4] = 99;
    expect_input_error(&c, 4, choice, "not a bijection");
    c.G[2].c[1].dense[4] = save;

    save = c.G[0].c[2].map.perm[0];
    c.G[0].c[2].map.perm[0] = c.G[0].c[2].map.perm[1];
    expect_input_error(&c, 4, choice, "extremity map");
    c.G[0].c[2].map.perm[0] = save;

    double d = c.G[1].c[0].D;
    c.G[1].c[0].D = NAN;
    expect_input_error(&c, 4, choice, "distortion");
    c.G[1].c[0].D = d;

    c.G[1].n_samples = 11;
    expect_input_error(&c, 4, choice, "samples");
    c.G[1].n_samples = 12;
    c.prof[3].n_samples = 11;
    expect_input_error(&c, 4, choice, "same parameters");
    c.prof[3].n_samples = 12;
    int n = c.G[2].n;
    c.G[2].n = 0;
    expect_input_error(&c, 4, choice, "no candidate");
    c.G[2].n = n;
    pfx_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pair_index),
        cmocka_unit_test(test_truth_path_gives_true_maps),
        cmocka_unit_test(test_prices_and_means),
        cmocka_unit_test(test_consistency_every_triple),
        cmocka_unit_test(test_input_guards),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
