/* Tests of stage 3 (core/path*.c) on point-set collections: dp against a
 * by-the-letter transcription of Fig. 3, exhaustive against plain
 * enumeration of every path, the M = 2 and M = 3 optimality of dp, the order
 * exhaustive <= dp, ties, determinism over thread counts, progress and
 * cancellation, and the input guards. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "msc/path.h"
#include "path_fixture.h"
#include "path/path_impl.h"

/* The path of method, with r->D replaced by pfx_eq3_D of it: these tests check
 * the solvers against their objective. */
static void solve_ok(msc_method method, const pfx_collection *c, int nthreads,
                     msc_result *r)
{
    msc_err err = {0};
    int rc = msc_path_solve(method, c->P, c->G, c->M, nthreads, NULL, r, &err);
    if (rc)
        fail_msg("%s: %s", msc_method_name(method), err.msg);
    r->D = pfx_eq3_D(c->P, c->G, c->M, r->choice);
}

/* Plain enumeration: every path priced by pfx_eq3_D, in lexicographic order,
 * kept only if strictly better. worst (may be NULL) gets the costliest
 * path. */
static double enumerate_best(const pfx_collection *c, int *best, int *worst)
{
    int M = c->M, cur[16] = {0};
    double best_D = INFINITY, worst_D = -1;
    for (;;) {
        double D = pfx_eq3_D(c->P, c->G, M, cur);
        if (D < best_D) {
            best_D = D;
            memcpy(best, cur, (size_t)(M - 1) * sizeof *cur);
        }
        if (worst && D > worst_D) {
            worst_D = D;
            memcpy(worst, cur, (size_t)(M - 1) * sizeof *cur);
        }
        int m = M - 2;
        while (m >= 0 && ++cur[m] == c->G[m].n)
            cur[m--] = 0;
        if (m < 0)
            return best_D;
    }
}

/* Fig. 3 by the letter: every induced map composed explicitly and priced by
 * Eq. 3 (pfx_path_pair_price: a fresh dense matching of the composed
 * extremity map); ties to the smallest r. */
static void reference_dp(const pfx_collection *c, int *choice)
{
    int M = c->M, R = c->G[0].n;
    int (*paths)[16] = calloc((size_t)R, sizeof *paths);
    int (*next)[16] = calloc((size_t)R, sizeof *next);
    double *D = calloc((size_t)R, sizeof *D), *ND = calloc((size_t)R, sizeof *ND);
    for (int r = 0; r < R; r++) {
        paths[r][0] = r;
        D[r] = c->G[0].c[r].D;
    }
    for (int m = 1; m <= M - 2; m++) {
        for (int p = 0; p < c->G[m].n; p++) {
            int q = 0;
            double best = INFINITY;
            for (int r = 0; r < c->G[m - 1].n; r++) {
                int path[16];
                memcpy(path, paths[r], sizeof path);
                path[m] = p;
                double t = D[r];
                for (int k = 0; k <= m; k++)
                    t += pfx_path_pair_price(c, path, k, m + 1, NULL);
                if (t < best) {
                    best = t;
                    q = r;
                }
            }
            memcpy(next[p], paths[q], sizeof next[p]);
            next[p][m] = p;
            ND[p] = best;
        }
        memcpy(paths, next, (size_t)R * sizeof *paths);
        memcpy(D, ND, (size_t)R * sizeof *D);
    }
    int q = 0;
    for (int r = 1; r < c->G[M - 2].n; r++)
        if (D[r] < D[q])
            q = r;
    memcpy(choice, paths[q], (size_t)(M - 1) * sizeof *choice);
    free(paths);
    free(next);
    free(D);
    free(ND);
}

static void test_method_names(void **state)
{
    (void)state;
    msc_method m;
    for (int i = 0; i <= MSC_METHOD_EXHAUSTIVE; i++) {
        assert_int_equal(msc_method_parse(msc_method_name((msc_method)i), &m), 0);
        assert_int_equal(m, i);
    }
    assert_string_equal(msc_method_name(MSC_METHOD_DP), "dp");
    assert_int_equal(msc_method_parse("exponential", &m), -1);
    assert_int_equal(msc_method_parse(NULL, &m), -1);
    assert_string_equal(msc_method_name((msc_method)7), "unknown");
}

static void test_m2_all_methods_pick_min_D(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 20; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, 2, 6, 30, 0.01, 0, seed), 0);
        assert_int_equal(pfx_graphs_random(&c, 12, 7, 0, seed + 100), 0);
        int want = 0;
        for (int j = 1; j < 12; j++)
            if (c.G[0].c[j].D < c.G[0].c[want].D)
                want = j;
        for (int meth = 0; meth <= MSC_METHOD_EXHAUSTIVE; meth++) {
            msc_result r;
            solve_ok((msc_method)meth, &c, 2, &r);
            assert_int_equal(r.choice[0], want);
            assert_float_equal(r.D, c.G[0].c[want].D, 1e-12);
            msc_result_free(&r);
        }
        pfx_free(&c);
    }
}

static void test_m3_dp_equals_exhaustive(void **state)
{
    (void)state;
    int differ_from_sequential = 0;
    for (unsigned long long seed = 1; seed <= 30; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, 3, 6, 24, 0.5, 0, seed), 0);
        assert_int_equal(pfx_graphs_random(&c, 10, 6, 0, seed + 7), 0);
        msc_result dp, ex, seq;
        solve_ok(MSC_METHOD_DP, &c, 1, &dp);
        solve_ok(MSC_METHOD_EXHAUSTIVE, &c, 1, &ex);
        solve_ok(MSC_METHOD_SEQUENTIAL, &c, 1, &seq);
        assert_memory_equal(dp.choice, ex.choice, 2 * sizeof(int));
        assert_true(dp.D == ex.D);
        assert_true(ex.D <= seq.D);
        differ_from_sequential += ex.D < seq.D;
        msc_result_free(&dp);
        msc_result_free(&ex);
        msc_result_free(&seq);
        pfx_free(&c);
    }
    /* The instances are not all trivial: context beats the sequential pick. */
    assert_true(differ_from_sequential > 0);
}

/* dp against Fig. 3 transcribed; exhaustive against plain enumeration;
 * exhaustive <= dp and <= sequential. Symmetric and asymmetric matrices. */
static void check_against_references(int M, int R, int ns, int asym,
                                     unsigned long long seeds, int *dp_gap)
{
    for (unsigned long long seed = 1; seed <= seeds; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, M, 5, ns, 0.5, asym, seed * 31), 0);
        assert_int_equal(pfx_graphs_random(&c, R, ns / 4, 0, seed * 37), 0);
        int ref[16], best[16];
        msc_result dp, ex, seq;
        solve_ok(MSC_METHOD_DP, &c, 2, &dp);
        solve_ok(MSC_METHOD_EXHAUSTIVE, &c, 2, &ex);
        solve_ok(MSC_METHOD_SEQUENTIAL, &c, 2, &seq);
        reference_dp(&c, ref);
        assert_memory_equal(dp.choice, ref, (size_t)(M - 1) * sizeof(int));
        double best_D = enumerate_best(&c, best, NULL);
        assert_memory_equal(ex.choice, best, (size_t)(M - 1) * sizeof(int));
        assert_true(ex.D == best_D);
        assert_true(ex.D <= dp.D);
        assert_true(ex.D <= seq.D);
        *dp_gap += ex.D < dp.D;
        msc_result_free(&dp);
        msc_result_free(&ex);
        msc_result_free(&seq);
        pfx_free(&c);
    }
}

static void test_against_references(void **state)
{
    (void)state;
    int gap = 0;
    check_against_references(4, 5, 20, 0, 10, &gap);
    check_against_references(5, 4, 16, 0, 10, &gap);
    check_against_references(6, 3, 16, 0, 10, &gap);
    check_against_references(5, 4, 16, 1, 10, &gap);
    /* Some instances where dp is not optimal, so exhaustive is exercised. */
    printf("dp above the optimum on %d of 40 instances\n", gap);
    assert_true(gap > 0);
}

/* The search is exact whatever the lower bounds (none beyond consecutive
 * pairs, some gaps, all gaps) and whatever the starting incumbent. Starting
 * from the worst path makes every pruning decision count: an inadmissible
 * bound would cut off the optimum. */
static void check_bounds_and_start(int M, int R, double noise, int swaps,
                                   unsigned long long seed)
{
    const double budgets[3] = {0, 3e4, 1e12}; /* 16 samples: 256 a matching */
    pfx_collection c;
    assert_int_equal(pfx_make(&c, M, 5, 16, noise, 0, seed), 0);
    assert_int_equal(pfx_graphs_random(&c, R, swaps, 0, seed + 60), 0);
    int best[16], got[16], starts[2][16] = {{0}};
    enumerate_best(&c, best, starts[1]);
    for (int b = 0; b < 3; b++)
        for (int s = 0; s < 2; s++) {
            msc_err err = {0};
            msc_prices *pm;
            assert_int_equal(msc_prices_new(c.P, M, &pm, &err), MSC_OK);
            assert_int_equal(msc_path_exhaustive(c.P, c.G, M, starts[s],
                                                 budgets[b], 1 + s, NULL, pm,
                                                 got, &err),
                             MSC_OK);
            assert_memory_equal(got, best, (size_t)(M - 1) * sizeof(int));
            msc_prices_free(pm);
        }
    pfx_free(&c);
}

static void test_exhaustive_bounds_and_start(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 25; seed++) {
        check_bounds_and_start(6, 4, 0.3, 4, seed);
        check_bounds_and_start(6, 4, 0.02, 1, seed + 100);
        check_bounds_and_start(7, 3, 0.01, 2, seed + 200);
    }
}

/* Candidate 1 duplicates candidate 0 in every graph, so exact ties abound:
 * exhaustive must return the lexicographically smallest optimal path, and dp
 * the smallest r at every tie of Eq. 6 (as Fig. 3 transcribed does). */
static void test_exhaustive_ties(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 10; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, 5, 5, 16, 0.03, 0, seed), 0);
        assert_int_equal(pfx_graphs_random(&c, 4, 4, 1, seed + 50), 0);
        int best[16];
        double best_D = enumerate_best(&c, best, NULL);
        msc_result ex;
        solve_ok(MSC_METHOD_EXHAUSTIVE, &c, 1, &ex);
        assert_memory_equal(ex.choice, best, 4 * sizeof(int));
        assert_true(ex.D == best_D);
        for (int m = 0; m < 4; m++)
            assert_int_not_equal(ex.choice[m], 1);
        msc_result dp;
        int ref[16];
        solve_ok(MSC_METHOD_DP, &c, 2, &dp);
        reference_dp(&c, ref);
        assert_memory_equal(dp.choice, ref, 4 * sizeof(int));
        msc_result_free(&dp);
        msc_result_free(&ex);
        pfx_free(&c);
    }
}

/* With graphs from msc_graph_pair on slightly noisy poses, the true maps are
 * among the candidates and every method recovers the ground truth. */
static void test_real_graphs_recover_truth(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 6, 6, 40, 0.002, 0, 77), 0);
    msc_err err = {0};
    assert_int_equal(pfx_graphs_real(&c, 16, &err), MSC_OK);
    int t[40];
    for (int meth = 0; meth <= MSC_METHOD_EXHAUSTIVE; meth++) {
        msc_result r;
        solve_ok((msc_method)meth, &c, 2, &r);
        for (int k = 0; k < 6; k++)
            for (int l = k + 1; l < 6; l++) {
                pfx_true_map(&c, k, l, 40, t);
                assert_memory_equal(r.dense + msc_pair_index(6, k, l) * 40, t,
                                    sizeof t);
            }
        msc_result_free(&r);
    }
    pfx_free(&c);
}

static void assert_results_equal(const msc_result *a, const msc_result *b)
{
    int np = msc_npairs(a->M);
    assert_int_equal(a->M, b->M);
    assert_memory_equal(a->choice, b->choice, (size_t)(a->M - 1) * sizeof(int));
    assert_memory_equal(a->ext, b->ext, (size_t)np * a->n_ext * sizeof(int));
    assert_memory_equal(a->dense, b->dense,
                        (size_t)np * a->n_samples * sizeof(int));
    assert_memory_equal(a->pair_D, b->pair_D, (size_t)np * sizeof(double));
    assert_memory_equal(&a->D, &b->D, sizeof a->D);
    assert_memory_equal(&a->D_tilde, &b->D_tilde, sizeof a->D_tilde);
}

/* Identical output for 1, 2 and 3 threads, and identical to pricing the
 * chosen path afresh (the solvers' shared memo changes nothing). */
static void test_determinism_over_threads(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 9, 6, 30, 0.03, 0, 91), 0);
    assert_int_equal(pfx_graphs_random(&c, 8, 7, 0, 92), 0);
    for (int meth = 0; meth <= MSC_METHOD_EXHAUSTIVE; meth++) {
        msc_result r1, r;
        msc_err err = {0};
        solve_ok((msc_method)meth, &c, 1, &r1);
        assert_int_equal(msc_result_from_path(c.P, c.G, c.M, r1.choice, &r,
                                              &err), MSC_OK);
        r.D = pfx_eq3_D(c.P, c.G, c.M, r.choice);
        assert_results_equal(&r1, &r);
        msc_result_free(&r);
        for (int nt = 2; nt <= 3; nt++) {
            solve_ok((msc_method)meth, &c, nt, &r);
            assert_results_equal(&r1, &r);
            msc_result_free(&r);
        }
        msc_result_free(&r1);
    }
    pfx_free(&c);
}

typedef struct progress_log {
    int calls, last_done, last_total, bad, cancel_after;
} progress_log;

static int log_progress(void *ctx, int stage, int done, int total)
{
    progress_log *l = ctx;
    if (stage != MSC_STAGE_PATH || done < l->last_done || done > total)
        l->bad++;
    l->calls++;
    l->last_done = done;
    l->last_total = total;
    return l->cancel_after && l->calls >= l->cancel_after;
}

static void test_progress_and_cancel(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 7, 5, 20, 0.03, 0, 5), 0);
    assert_int_equal(pfx_graphs_random(&c, 6, 5, 0, 6), 0);
    msc_result r;
    msc_err err = {0};
    progress_log log = {0};
    msc_progress prog = {log_progress, &log};
    assert_int_equal(msc_path_solve(MSC_METHOD_DP, c.P, c.G, 7, 2, &prog, &r,
                                    &err), MSC_OK);
    assert_int_equal(log.bad, 0);
    assert_int_equal(log.calls, 5); /* m = 1..M-2 */
    assert_int_equal(log.last_done, 5);
    assert_int_equal(log.last_total, 5);
    msc_result_free(&r);

    for (int meth = 0; meth <= MSC_METHOD_EXHAUSTIVE; meth += 2) {
        progress_log stop = {.cancel_after = meth ? 6 : 2};
        prog.ctx = &stop;
        assert_int_equal(msc_path_solve((msc_method)meth, c.P, c.G, 7, 2,
                                        &prog, &r, &err), MSC_ECANCELLED);
        assert_int_equal(err.code, MSC_ECANCELLED);
        assert_null(r.choice);
        msc_result_free(&r);
    }
    pfx_free(&c);
}

static void expect_error(const pfx_collection *c, msc_method meth, int M,
                         int nthreads, int code, const char *needle)
{
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_path_solve(meth, c->P, c->G, M, nthreads, NULL, &r,
                                    &err), code);
    if (!strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
    assert_null(r.choice);
    msc_result_free(&r);
}

static void test_input_guards(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 13, 4, 12, 0.01, 0, 3), 0);
    assert_int_equal(pfx_graphs_random(&c, 2, 3, 0, 4), 0);
    expect_error(&c, MSC_METHOD_DP, 1, 1, MSC_EINPUT, "shapes");
    expect_error(&c, MSC_METHOD_DP, 4, 0, MSC_EINPUT, "threads");
    expect_error(&c, (msc_method)9, 4, 1, MSC_EINPUT, "method");
    expect_error(&c, MSC_METHOD_EXHAUSTIVE, 13, 1, MSC_ELIMIT, "use dp");
    c.G[5].n_ext = 5;
    expect_error(&c, MSC_METHOD_SEQUENTIAL, 8, 1, MSC_EINPUT, "extremities");
    c.G[5].n_ext = 4;
    c.prof[2].n_ext = 3;
    expect_error(&c, MSC_METHOD_DP, 8, 1, MSC_EINPUT, "same parameters");
    c.prof[2].n_ext = 4;
    double *geo = c.prof[4].geo;
    c.prof[4].geo = NULL;
    expect_error(&c, MSC_METHOD_DP, 8, 1, MSC_EINPUT, "shape 4");
    c.prof[4].geo = geo;
    int *d = c.G[6].c[1].dense;
    c.G[6].c[1].dense = NULL;
    expect_error(&c, MSC_METHOD_DP, 8, 1, MSC_EINPUT, "dense map is missing");
    c.G[6].c[1].dense = d;
    c.G[0].c[0].D = -1;
    expect_error(&c, MSC_METHOD_DP, 8, 1, MSC_EINPUT, "non-negative");
    /* Only the first M profiles and M-1 graphs are looked at. */
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_path_solve(MSC_METHOD_DP, c.P + 1, c.G + 1, 12, 1,
                                    NULL, &r, &err), MSC_OK);
    msc_result_free(&r);
    pfx_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_method_names),
        cmocka_unit_test(test_m2_all_methods_pick_min_D),
        cmocka_unit_test(test_m3_dp_equals_exhaustive),
        cmocka_unit_test(test_against_references),
        cmocka_unit_test(test_exhaustive_bounds_and_start),
        cmocka_unit_test(test_exhaustive_ties),
        cmocka_unit_test(test_real_graphs_recover_truth),
        cmocka_unit_test(test_determinism_over_threads),
        cmocka_unit_test(test_progress_and_cancel),
        cmocka_unit_test(test_input_guards),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
