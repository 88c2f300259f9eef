/* Tests of the composed-pricing dp (core/path/path_dp_composed.c, the paper as
 * written): against a by-the-letter transcription of Fig. 3 that prices every
 * pair by composing its dense maps from scratch, against plain enumeration
 * of every path on tiny cases, the M = 2 and M = 3 guarantees of Sec. 5.3,
 * thread-count independence, progress and cancellation, and the guards. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"
#include "path/path_dp_composed.h"
#include "path_fixture.h"
#include "path/path_impl.h"

#define MAXM 16

/* The price of pair (k, l) on path (M-1 choices), from nothing but the
 * graphs: the candidate's D if consecutive, else D_iso of the dense maps of
 * candidates path[k..l-1] composed one after the other. */
static double ref_price(const pfx_collection *c, const int *path, int k, int l)
{
    if (l == k + 1)
        return c->G[k].c[path[k]].D;
    int ns = c->n_samples;
    int *id = malloc((size_t)ns * sizeof *id);
    int *map = malloc((size_t)ns * sizeof *map);
    assert_non_null(id);
    assert_non_null(map);
    for (int i = 0; i < ns; i++)
        id[i] = map[i] = i;
    for (int m = k; m < l; m++)
        for (int i = 0; i < ns; i++)
            map[i] = c->G[m].c[path[m]].dense[map[i]];
    double d = msc_diso(c->P[k]->geo, ns, c->P[l]->geo, ns, id, map, ns);
    free(id);
    free(map);
    return d;
}

/* Eq. 1 of a whole path: every pair priced, summed in pair order, mean. */
static double ref_path_D(const pfx_collection *c, const int *path)
{
    double sum = 0;
    for (int k = 0; k < c->M - 1; k++)
        for (int l = k + 1; l < c->M; l++)
            sum += ref_price(c, path, k, l);
    return sum / msc_npairs(c->M);
}

/* Fig. 3 by the letter: for every candidate p, every kept path r is tried in
 * full, D_r(m) + the m+1 new pairs k = 0..m (the last is p's own D); ties to
 * the smallest r; the least Eq. 1 among the final paths wins, ties to the
 * smallest index. */
static void reference_dp(const pfx_collection *c, int *choice)
{
    int M = c->M, R = c->G[0].n;
    for (int m = 1; m < M - 1; m++)
        if (c->G[m].n > R)
            R = c->G[m].n;
    int (*paths)[MAXM] = calloc((size_t)R, sizeof *paths);
    int (*next)[MAXM] = calloc((size_t)R, sizeof *next);
    double *D = calloc((size_t)R, sizeof *D), *ND = calloc((size_t)R, sizeof *ND);
    for (int r = 0; r < c->G[0].n; r++) {
        paths[r][0] = r;
        D[r] = c->G[0].c[r].D;
    }
    for (int m = 1; m <= M - 2; m++) {
        for (int p = 0; p < c->G[m].n; p++) {
            int q = 0;
            double best = INFINITY;
            for (int r = 0; r < c->G[m - 1].n; r++) {
                int path[MAXM];
                memcpy(path, paths[r], sizeof path);
                path[m] = p;
                double t = D[r];
                for (int k = 0; k <= m; k++)
                    t += ref_price(c, path, k, m + 1);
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
    double best = INFINITY;
    for (int r = 0; r < c->G[M - 2].n; r++) {
        double d = ref_path_D(c, paths[r]);
        if (d < best) {
            best = d;
            q = r;
        }
    }
    memcpy(choice, paths[q], (size_t)(M - 1) * sizeof *choice);
    free(paths);
    free(next);
    free(D);
    free(ND);
}

/* Every path in lexicographic order, kept only if strictly better. */
static double enumerate_best(const pfx_collection *c, int *best)
{
    int M = c->M, cur[MAXM] = {0};
    double best_D = INFINITY;
    for (;;) {
        double d = ref_path_D(c, cur);
        if (d < best_D) {
            best_D = d;
            memcpy(best, cur, (size_t)(M - 1) * sizeof *cur);
        }
        int m = M - 2;
        while (m >= 0 && ++cur[m] == c->G[m].n)
            cur[m--] = 0;
        if (m < 0)
            return best_D;
    }
}

static void dp_ok(const pfx_collection *c, int nthreads, int *choice)
{
    msc_err err = {0};
    int rc = msc_path_dp_composed(c->P, c->G, c->M, nthreads, NULL, choice,
                                  &err);
    if (rc)
        fail_msg("dp composed: %s", err.msg);
}

static double price_ok(const pfx_collection *c, const int *choice,
                       double *pair_D)
{
    msc_err err = {0};
    double D = NAN;
    int rc = msc_path_price_composed(c->P, c->G, c->M, choice, pair_D, &D,
                                     &err);
    if (rc)
        fail_msg("price composed: %s", err.msg);
    return D;
}

/* The same choice as the reference, on 1 and 3 threads. */
static void check_against_reference(int M, int ne, int ns, int R, int swaps,
                                    double noise, int asym, int dup,
                                    unsigned long long seeds)
{
    for (unsigned long long seed = 1; seed <= seeds; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, M, ne, ns, noise, asym, seed * 13), 0);
        assert_int_equal(pfx_graphs_random(&c, R, swaps, dup, seed * 17), 0);
        int ref[MAXM], got1[MAXM], got3[MAXM];
        reference_dp(&c, ref);
        dp_ok(&c, 1, got1);
        dp_ok(&c, 3, got3);
        assert_memory_equal(got1, ref, (size_t)(M - 1) * sizeof(int));
        assert_memory_equal(got3, ref, (size_t)(M - 1) * sizeof(int));
        pfx_free(&c);
    }
}

static void test_against_reference(void **state)
{
    (void)state;
    check_against_reference(3, 5, 16, 6, 4, 0.3, 0, 0, 10);
    check_against_reference(4, 5, 20, 5, 5, 0.5, 0, 0, 10);
    check_against_reference(6, 4, 16, 4, 4, 0.1, 0, 0, 10);
    check_against_reference(7, 6, 24, 6, 8, 0.02, 0, 0, 6);
    check_against_reference(5, 5, 16, 4, 4, 0.5, 1, 0, 10);
    check_against_reference(9, 4, 12, 3, 3, 0.05, 0, 0, 6);
    /* Candidate 1 duplicates candidate 0: exact ties in Eq. 6 and at the
     * final pick, which must go to the smallest index. */
    check_against_reference(5, 5, 16, 4, 4, 0.03, 0, 1, 10);
}

/* Graphs from msc_graph_pair (Sec. 4.2 dense maps, sorted by D_iso): the
 * reference agrees, and on nearly isometric poses the dense maps are the
 * true ones, so the path found is the ground truth. */
static void test_real_graphs(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 3; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, 5, 6, 30, 0.002, 0, seed * 7), 0);
        msc_err err = {0};
        assert_int_equal(pfx_graphs_real(&c, 12, &err), MSC_OK);
        int ref[MAXM], got[MAXM], t[30];
        reference_dp(&c, ref);
        dp_ok(&c, 2, got);
        assert_memory_equal(got, ref, 4 * sizeof(int));
        for (int m = 0; m < 4; m++) {
            pfx_true_map(&c, m, m + 1, 30, t);
            assert_memory_equal(c.G[m].c[got[m]].dense, t, sizeof t);
        }
        pfx_free(&c);
    }
}

/* Every pair's price against a from-scratch composition (two of them: the
 * one above and the fixture's), and D is their mean summed in pair order. */
static void test_price_matches_brute(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 7, 5, 20, 0.1, 1, 41), 0);
    assert_int_equal(pfx_graphs_random(&c, 5, 6, 0, 42), 0);
    unsigned long long st = 43;
    for (int trial = 0; trial < 20; trial++) {
        int choice[MAXM];
        for (int m = 0; m < 6; m++) {
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            choice[m] = (int)((st >> 33) % 5);
        }
        double pair_D[21], sum = 0;
        double D = price_ok(&c, choice, pair_D);
        for (int k = 0; k < 6; k++)
            for (int l = k + 1; l < 7; l++) {
                double want = ref_price(&c, choice, k, l);
                int p = msc_pair_index(7, k, l);
                assert_true(pair_D[p] == want);
                assert_true(pair_D[p] == pfx_path_pair_D(&c, choice, k, l,
                                                         NULL));
                sum += want;
            }
        assert_true(D == sum / 21);
    }
    pfx_free(&c);
}

/* Sec. 5.3: for M = 2 dp is the minimum-D candidate. */
static void test_m2_picks_min_D(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 20; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, 2, 6, 24, 0.05, 0, seed), 0);
        assert_int_equal(pfx_graphs_random(&c, 10, 6, seed % 2, seed + 9), 0);
        int want = 0, got;
        for (int j = 1; j < 10; j++)
            if (c.G[0].c[j].D < c.G[0].c[want].D)
                want = j;
        dp_ok(&c, 2, &got);
        assert_int_equal(got, want);
        double pair_D;
        assert_true(price_ok(&c, &got, &pair_D) == c.G[0].c[want].D);
        pfx_free(&c);
    }
}

/* Sec. 5.3: for M = 3 Pi(1) holds every sub-path, so dp is optimal; hence
 * also no worse than sequential. */
static void test_m3_optimal(void **state)
{
    (void)state;
    int beats_sequential = 0;
    for (unsigned long long seed = 1; seed <= 20; seed++) {
        pfx_collection c;
        assert_int_equal(pfx_make(&c, 3, 5, 20, 0.5, 0, seed * 3), 0);
        assert_int_equal(pfx_graphs_random(&c, 8, 5, 0, seed * 5), 0);
        int got[2], best[2], seq[2];
        double best_D = enumerate_best(&c, best);
        dp_ok(&c, 1, got);
        double pair_D[3], D = price_ok(&c, got, pair_D);
        assert_true(D == best_D);
        assert_memory_equal(got, best, sizeof got);
        msc_path_sequential(c.G, 3, seq);
        double seq_D = price_ok(&c, seq, pair_D);
        assert_true(D <= seq_D);
        beats_sequential += D < seq_D;
        pfx_free(&c);
    }
    assert_true(beats_sequential > 0); /* the instances are not trivial */
}

/* For M > 3 nothing bounds dp by sequential: Eq. 5 replaces the path ending
 * at the sequential candidate by that candidate's best fit, which may price
 * the next pairs worse, so the sequential path can be lost (an instance is
 * pinned below). So on tiny cases dp is held to the reference and to every
 * path: optimum <= dp, and dp is above it somewhere (it is a heuristic). */
static void test_against_enumeration(void **state)
{
    (void)state;
    int n = 0, above_opt = 0, above_seq = 0, below_seq = 0;
    for (unsigned long long seed = 1; seed <= 40; seed++) {
        int M = 4 + (int)(seed % 3);
        pfx_collection c;
        assert_int_equal(pfx_make(&c, M, 5, 16, 0.4, seed % 2, seed * 29), 0);
        assert_int_equal(pfx_graphs_random(&c, 4, 5, 0, seed * 31), 0);
        int got[MAXM], ref[MAXM], best[MAXM], seq[MAXM];
        double pair_D[MAXM * MAXM];
        double best_D = enumerate_best(&c, best);
        dp_ok(&c, 2, got);
        reference_dp(&c, ref);
        assert_memory_equal(got, ref, (size_t)(M - 1) * sizeof(int));
        double D = price_ok(&c, got, pair_D);
        msc_path_sequential(c.G, M, seq);
        double seq_D = price_ok(&c, seq, pair_D);
        assert_true(best_D <= D);
        n++;
        above_opt += best_D < D;
        above_seq += D > seq_D;
        below_seq += D < seq_D;
        pfx_free(&c);
    }
    printf("composed dp on %d instances: above the optimum %d, above "
           "sequential %d, below sequential %d\n", n, above_opt, above_seq,
           below_seq);
    assert_true(above_opt > 0); /* dp is a heuristic here, not exhaustive */
}

/* The instance that shows it (found by a search over 1800 fixture
 * collections, M = 4..9: dp above sequential on 11, below on 307, by at
 * most .003 in D). Here dp's path and the reference's agree, and both lose
 * to sequential and to the optimum. */
static void test_not_bounded_by_sequential(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 4, 5, 16, 0.5, 0, 3636), 0);
    assert_int_equal(pfx_graphs_random(&c, 4, 5, 0, 3708), 0);
    int got[3], ref[3], seq[3], best[3];
    double pair_D[6];
    dp_ok(&c, 1, got);
    reference_dp(&c, ref);
    assert_memory_equal(got, ref, sizeof got);
    msc_path_sequential(c.G, 4, seq);
    double D = price_ok(&c, got, pair_D), seq_D = price_ok(&c, seq, pair_D);
    double best_D = enumerate_best(&c, best);
    printf("dp %.6f, sequential %.6f, optimum %.6f\n", D, seq_D, best_D);
    assert_true(D > seq_D);
    assert_true(best_D <= seq_D);
    pfx_free(&c);
}

typedef struct progress_log {
    int calls, last_done, last_total, bad, cancel_after;
} progress_log;

static int log_progress(void *ctx, int stage, int done, int total)
{
    progress_log *l = ctx;
    if (stage != MSC_STAGE_PATH || done != l->last_done + 1 || done > total)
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
    int got[MAXM], ref[MAXM];
    msc_err err = {0};
    progress_log log = {0};
    msc_progress prog = {log_progress, &log};
    assert_int_equal(msc_path_dp_composed(c.P, c.G, 7, 2, &prog, got, &err),
                     MSC_OK);
    reference_dp(&c, ref);
    assert_memory_equal(got, ref, 6 * sizeof(int));
    assert_int_equal(log.bad, 0);
    assert_int_equal(log.calls, 5); /* m = 1..M-2 */
    assert_int_equal(log.last_total, 5);

    for (int after = 1; after <= 5; after++) {
        progress_log stop = {.cancel_after = after};
        prog.ctx = &stop;
        err = (msc_err){0};
        assert_int_equal(msc_path_dp_composed(c.P, c.G, 7, 3, &prog, got,
                                              &err), MSC_ECANCELLED);
        assert_int_equal(err.code, MSC_ECANCELLED);
        assert_int_equal(stop.calls, after); /* stops at once */
    }
    pfx_free(&c);
}

static void test_guards(void **state)
{
    (void)state;
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 4, 4, 12, 0.01, 0, 3), 0);
    assert_int_equal(pfx_graphs_random(&c, 3, 3, 0, 4), 0);
    int choice[3] = {0, 1, 2};
    double pair_D[6], D;
    msc_err err = {0};
    assert_int_equal(msc_path_dp_composed(NULL, c.G, 4, 1, NULL, choice, &err),
                     MSC_EINPUT);
    assert_int_equal(msc_path_dp_composed(c.P, c.G, 4, 1, NULL, NULL, &err),
                     MSC_EINPUT);
    assert_int_equal(msc_path_price_composed(c.P, c.G, 4, choice, NULL, &D,
                                             &err), MSC_EINPUT);
    choice[2] = 3;
    assert_int_equal(msc_path_price_composed(c.P, c.G, 4, choice, pair_D, &D,
                                             &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "out of range"));
    choice[2] = -1;
    assert_int_equal(msc_path_price_composed(c.P, c.G, 4, choice, pair_D, &D,
                                             &err), MSC_EINPUT);
    pfx_free(&c);
}

/* Out of memory fails cleanly: a graph that claims 2^30 candidates asks for
 * 2^30 x 2 x 64 ints of composed maps (512 GiB) at once, which the kernel's
 * default overcommit heuristic refuses before anything is read. Skipped
 * where overcommit is unconditional (the allocation could then succeed and
 * the fake graph would be read past its end). */
static void test_out_of_memory(void **state)
{
    (void)state;
    FILE *f = fopen("/proc/sys/vm/overcommit_memory", "r");
    int mode = -1;
    if (f) {
        if (fscanf(f, "%d", &mode) != 1)
            mode = -1;
        fclose(f);
    }
    if (mode != 0 && mode != 2) {
        skip();
        return;
    }
    pfx_collection c;
    assert_int_equal(pfx_make(&c, 3, 4, 64, 0.01, 0, 8), 0);
    assert_int_equal(pfx_graphs_random(&c, 2, 3, 0, 9), 0);
    int n = c.G[1].n, got[2];
    c.G[1].n = 1 << 30;
    msc_err err = {0};
    assert_int_equal(msc_path_dp_composed(c.P, c.G, 3, 2, NULL, got, &err),
                     MSC_ENOMEM);
    assert_int_equal(err.code, MSC_ENOMEM);
    assert_non_null(strstr(err.msg, "out of memory"));
    c.G[1].n = n;
    pfx_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_reference),
        cmocka_unit_test(test_real_graphs),
        cmocka_unit_test(test_price_matches_brute),
        cmocka_unit_test(test_m2_picks_min_D),
        cmocka_unit_test(test_m3_optimal),
        cmocka_unit_test(test_against_enumeration),
        cmocka_unit_test(test_not_bounded_by_sequential),
        cmocka_unit_test(test_progress_and_cancel),
        cmocka_unit_test(test_guards),
        cmocka_unit_test(test_out_of_memory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
