/* Tests of the choice among dense settings (core/graph/dense_settings.c): the
 * least-D result is kept (ties: the first setting), each setting's stage 3
 * sees its own candidates alone, progress runs on across the settings, and
 * failures leave nothing allocated; one after the other (one thread) and
 * at once (two threads, each setting then on one), the same. Stage 3 itself is stood in for by a
 * function returning the D it is told to. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "msc/blas_single_thread.h"
#include "graph/dense_settings.h"

#define NPAIRS 3

typedef struct fake {
    double D[2];   /* the D each setting's "stage 3" returns */
    int fail_at;   /* setting that fails, or -1 */
    int threads;   /* given to msc_dense_settings_finish */
    int calls[2];  /* each setting's: written by its own call alone */
    int seen[2];   /* candidates each setting's view held */
    int last_done, last_total; /* progress as the caller saw it */
} fake;

static int fake_finish(void *ctx, const msc_pair_graph *view,
                       const msc_dense_opts *opt, int nthreads,
                       const msc_progress *prog, msc_result *out,
                       msc_err *err)
{
    fake *f = ctx;
    int s = opt == msc_variant_dense_opts(MSC_VARIANT_REFINED, 1);
    assert_ptr_equal(opt, msc_variant_dense_opts(MSC_VARIANT_REFINED, s));
    f->calls[s]++;
    /* two threads on a single-threaded BLAS: the two settings at once,
     * one thread each */
    assert_int_equal(nthreads, 1);
    for (int i = 0; i < NPAIRS; i++) {
        f->seen[s] += view[i].n;
        for (int j = 0; j < view[i].n; j++)
            assert_int_equal(view[i].c[j].setting, s);
    }
    for (int u = 1; u <= 2 && prog; u++)
        prog->fn(prog->ctx, MSC_STAGE_PATH, u, 2);
    if (s == f->fail_at)
        return msc_fail(err, MSC_EINTERNAL, "setting %d failed", s);
    int rc = msc_result_alloc(out, 2, 2, 2, 0, err);
    out->D = f->D[s];
    out->D_tilde = s; /* which one it was */
    return rc;
}

static int watch(void *ctx, int stage, int done, int total)
{
    fake *f = ctx;
    assert_int_equal(stage, MSC_STAGE_PATH);
    assert_true(done > f->last_done); /* never goes back */
    f->last_done = done;
    f->last_total = total;
    return 0;
}

/* Pair i has i + 1 candidates of each setting, interleaved. */
static void graphs(msc_pair_graph *G)
{
    for (int i = 0; i < NPAIRS; i++) {
        G[i] = (msc_pair_graph){.n = 2 * (i + 1), .n_ext = 2, .n_samples = 2};
        G[i].c = calloc((size_t)G[i].n, sizeof *G[i].c);
        for (int j = 0; j < G[i].n; j++)
            G[i].c[j].setting = j % 2;
    }
}

static msc_result choose(fake *f, const msc_pair_graph *G, int expect_rc)
{
    msc_result r;
    msc_err err = {0};
    msc_progress prog = {watch, f};
    assert_int_equal(msc_dense_settings_finish(MSC_VARIANT_REFINED, G, NPAIRS,
                                               fake_finish, f, f->threads,
                                               &prog, &r, &err), expect_rc);
    return r;
}

static void least_D(int threads)
{
    msc_pair_graph G[NPAIRS];
    graphs(G);
    fake f = {.D = {0.5, 0.4}, .fail_at = -1, .threads = threads};
    msc_result r = choose(&f, G, MSC_OK);
    assert_int_equal(f.calls[0], 1);
    assert_int_equal(f.calls[1], 1);
    assert_int_equal(f.seen[0], 1 + 2 + 3);
    assert_int_equal(f.seen[1], 1 + 2 + 3);
    assert_true(r.D == 0.4 && r.D_tilde == 1);
    /* the result names the weight it was chosen with */
    assert_true(r.orient_weight ==
                msc_variant_dense_opts(MSC_VARIANT_REFINED, 1)->orient_weight);
    assert_int_equal(f.last_done, 4);
    assert_int_equal(f.last_total, 4);
    msc_result_free(&r);

    f = (fake){.D = {0.3, 0.4}, .fail_at = -1, .threads = threads};
    r = choose(&f, G, MSC_OK);
    assert_true(r.D == 0.3 && r.D_tilde == 0);
    assert_true(r.orient_weight ==
                msc_variant_dense_opts(MSC_VARIANT_REFINED, 0)->orient_weight);
    msc_result_free(&r);

    f = (fake){.D = {0.4, 0.4}, .fail_at = -1, .threads = threads};
    r = choose(&f, G, MSC_OK);
    assert_true(r.D_tilde == 0); /* a tie keeps the first */
    msc_result_free(&r);
    for (int i = 0; i < NPAIRS; i++)
        free(G[i].c);
}

static void test_least_D(void **state)
{
    (void)state;
    least_D(1);
}

static void test_least_D_at_once(void **state)
{
    (void)state;
    msc_blas_single_thread(); /* as mscd runs */
    assert_true(msc_blas_is_single_thread());
    least_D(2);
}

static void test_failures(void **state)
{
    msc_blas_single_thread(); /* so that two threads run both at once */
    (void)state;
    msc_pair_graph G[NPAIRS];
    graphs(G);
    for (int s = 0; s < 2; s++)
        for (int threads = 1; threads <= 2; threads++) {
            fake f = {.D = {0.5, 0.4}, .fail_at = s, .threads = threads};
            msc_result r = choose(&f, G, MSC_EINTERNAL);
            assert_null(r.dense);
            /* one after the other, a failure stops the rest; at once,
             * the other may have started */
            int calls = f.calls[0] + f.calls[1];
            if (threads == 1)
                assert_int_equal(calls, s + 1);
            else
                assert_true(calls >= s + 1 && calls <= 2);
        }
    /* a pair without candidates of setting 1 (stage 2 must match both) */
    G[1].c[1].setting = G[1].c[3].setting = 0;
    fake f = {.D = {0.5, 0.4}, .fail_at = -1};
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_dense_settings_finish(MSC_VARIANT_REFINED, G, NPAIRS,
                                               fake_finish, &f, 1, NULL, &r,
                                               &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "pair graph 1 has no candidate of dense "
                           "setting 1"));
    assert_null(r.dense);
    for (int i = 0; i < NPAIRS; i++)
        free(G[i].c);
}

static void test_append(void **state)
{
    (void)state;
    msc_pair_graph g = {0}, more = {.n = 2, .n_ext = 2, .n_samples = 2};
    more.c = calloc(2, sizeof *more.c);
    more.c[1].D = 7;
    msc_err err = {0};
    assert_int_equal(msc_dense_settings_append(&g, &more, 0, &err), MSC_OK);
    assert_null(more.c);
    assert_int_equal(g.n, 2);
    more = (msc_pair_graph){.n = 1, .n_ext = 2, .n_samples = 2};
    more.c = calloc(1, sizeof *more.c);
    more.c[0].D = 9;
    assert_int_equal(msc_dense_settings_append(&g, &more, 1, &err), MSC_OK);
    assert_int_equal(g.n, 3);
    assert_true(g.c[1].D == 7 && g.c[1].setting == 0);
    assert_true(g.c[2].D == 9 && g.c[2].setting == 1);
    assert_int_equal(more.n, 0);
    msc_pair_graph_free(&g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_least_D),
        cmocka_unit_test(test_least_D_at_once),
        cmocka_unit_test(test_failures),
        cmocka_unit_test(test_append),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
