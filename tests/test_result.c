/* Tests of core/result.c and core/path/path_compose.c: pair indexing,
 * composition of a path into all pairwise maps (against ground truth and
 * hand composition), their prices (Eq. 3 by a fresh matching of the composed
 * extremity map, against msc_dense_map by hand; Eqs. 1, 9), consistency over
 * every triple, and the input guards. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"
#include "fake_profile.h"
#include "msc/dense.h"
#include "msc/result.h"
#include "path_fixture.h"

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

/* Any path: pair maps equal hand composition; pair_D is msc_diso of exactly
 * the dense map returned (the composition), which differs from Eq. 3's
 * fresh matching of the composed extremity map; D and D_tilde are the
 * means. */
static void test_prices_and_means(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 7, 6, 25, 0.01, 0, 21), 0);
    assert_int_equal(pfx_graphs_random(&c, 5, 6, 0, 22), 0);
    unsigned long long st = 23;
    int rematched_differs = 0;
    for (int trial = 0; trial < 10; trial++) {
        int choice[6], map[25], perm[6];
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
                double composed = pfx_path_pair_D(&c, choice, k, l, map);
                double price = pfx_path_pair_price(&c, choice, k, l, perm);
                assert_memory_equal(r.dense + p * 25, map, sizeof map);
                assert_memory_equal(r.ext + p * 6, perm, sizeof perm);
                assert_true(r.pair_D[p] == composed);
                rematched_differs += price != composed;
                sum += r.pair_D[p];
                if (l == k + 1) {
                    assert_true(r.pair_D[p] == c.G[k].c[choice[k]].D);
                    path += r.pair_D[p];
                }
            }
        assert_float_equal(r.D, sum / 21, 1e-15);
        assert_float_equal(r.D_tilde, path / 6, 1e-15);
        msc_result_free(&r);
    }
    /* What is returned is not what Eq. 3 would price. */
    assert_true(rematched_differs > 0);
    pfx_free(&c);
}

/* With graphs from msc_graph_pair, a candidate's D is msc_dense_map's D of
 * its extremity map, so pricing a consecutive pair by re-matching would give
 * the candidate's D exactly: the two rules agree. M = 2: pair_D is that D. */
static void test_consecutive_price_is_candidate_D(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 4, 6, 30, 0.02, 0, 51), 0);
    msc_err err = {0};
    assert_int_equal(pfx_graphs_real(&c, 8, &err), MSC_OK);
    int dense[30];
    for (int m = 0; m < 3; m++)
        for (int j = 0; j < c.G[m].n; j++) {
            const msc_candidate *cand = &c.G[m].c[j];
            double D;
            assert_int_equal(msc_dense_map(c.P[m], c.P[m + 1], cand->map.perm,
                                           dense, &D, &err), MSC_OK);
            assert_true(D == cand->D);
            assert_memory_equal(dense, cand->dense, sizeof dense);
        }
    for (int j = 0; j < c.G[0].n; j++) {
        msc_result r;
        assert_int_equal(msc_result_from_path(c.P, c.G, 2, &j, &r, &err),
                         MSC_OK);
        assert_true(r.pair_D[0] == c.G[0].c[j].D);
        assert_true(r.D == r.pair_D[0] && r.D_tilde == r.pair_D[0]);
        msc_result_free(&r);
    }
    pfx_free(&c);
}

/* M = 3 by hand: the stored dense map (0, 2) is the composition, and pair
 * (0, 2) is priced by D_iso of that composition, not by a fresh matching of
 * the composed extremity map. */
static void test_m3_by_hand(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 3, 5, 20, 0.03, 0, 61), 0);
    assert_int_equal(pfx_graphs_random(&c, 4, 8, 0, 62), 0);
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
            int choice[2] = {a, b}, perm[5], comp[20];
            const int *e0 = c.G[0].c[a].map.perm, *e1 = c.G[1].c[b].map.perm;
            const int *d0 = c.G[0].c[a].dense, *d1 = c.G[1].c[b].dense;
            for (int i = 0; i < 5; i++)
                perm[i] = e1[e0[i]];
            for (int i = 0; i < 20; i++)
                comp[i] = d1[d0[i]];
            double D02 = msc_diso_map(c.P[0]->geo, c.P[2]->geo, comp, 20);
            msc_err err = {0};
            msc_result r;
            assert_int_equal(msc_result_from_path(c.P, c.G, 3, choice, &r,
                                                  &err), MSC_OK);
            assert_true(r.pair_D[1] == D02);
            assert_memory_equal(r.ext + 5, perm, sizeof perm);
            assert_memory_equal(r.dense + 20, comp, sizeof comp);
            double want = (c.G[0].c[a].D + D02) + c.G[1].c[b].D;
            assert_true(r.D == want / 3);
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

/* A result names its samples' vertices itself: after the profiles are gone,
 * msc_result_vertex_pairs gives pair (k, l) in either order, vk in shape
 * k's sample order and vl their images, the inverse map for k > l. */
static void test_vertex_pairs_outlive_profiles(void **state)
{
    (void)state;
    enum { M = 4, NE = 6, NS = 20 };
    pfx_collection c;
    assert_int_equal(pfx_make(&c, M, NE, NS, 0.01, 0, 41), 0);
    assert_int_equal(pfx_graphs_random(&c, 3, 5, 0, 42), 0);
    for (int m = 0; m < M; m++)
        for (int i = 0; i < NS; i++)
            c.prof[m].samples[i] = 1000 * m + 7 * i + 3; /* distinct ids */
    int choice[M - 1] = {2, 0, 1};
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_result_from_path(c.P, c.G, M, choice, &r, &err),
                     MSC_OK);
    pfx_free(&c);
    int vk[NS], vl[NS], wk[NS], wl[NS];
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++) {
            const int *map = r.dense + msc_pair_index(M, k, l) * NS;
            assert_int_equal(msc_result_vertex_pairs(&r, k, l, vk, vl, &err),
                             MSC_OK);
            assert_int_equal(msc_result_vertex_pairs(&r, l, k, wk, wl, &err),
                             MSC_OK);
            for (int i = 0; i < NS; i++) {
                assert_int_equal(vk[i], 1000 * k + 7 * i + 3);
                assert_int_equal(vl[i], 1000 * l + 7 * map[i] + 3);
                /* the reverse pair: sample map[i] of l goes back to i */
                assert_int_equal(wk[map[i]], vl[i]);
                assert_int_equal(wl[map[i]], vk[i]);
            }
        }
    assert_int_equal(msc_result_vertex_pairs(&r, 1, 1, vk, vl, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "two different shapes in 0..3"));
    assert_int_equal(msc_result_vertex_pairs(&r, 0, M, vk, vl, &err),
                     MSC_EINPUT);
    msc_result_free(&r);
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
        cmocka_unit_test(test_consecutive_price_is_candidate_D),
        cmocka_unit_test(test_m3_by_hand),
        cmocka_unit_test(test_consistency_every_triple),
        cmocka_unit_test(test_vertex_pairs_outlive_profiles),
        cmocka_unit_test(test_input_guards),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
