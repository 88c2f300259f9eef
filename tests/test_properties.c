/* The properties issue 2 asks of stage 3, on real synthetic collections
 * (tools/synth/synth.h): clean, noisy and non-uniformly retriangulated
 * humanoids and quadrupeds of 5..8 shapes at about 2500 vertices, through
 * the real stages (profiles with FMM geodesics, pair graphs, path). Clean
 * collections come with the generator's default asymmetry between left and
 * right limbs (0.1) and with a harder 0.06, where swapping a pair of limbs
 * is closer to an isometry.
 *
 * Checked on every collection:
 *  - dp's D <= sequential's D (the paper's Table 1 finding), except on the
 *    collection marked below, where it fails for a reason found and stated
 *    there;
 *  - exhaustive's D <= dp's D, and <= the D of the ground-truth path when
 *    every true extremity map is among the candidates (it is the optimum);
 *  - on the first three shapes, dp equals exhaustive (choice and D);
 *  - dp gives byte-identical choices and D for 1 and 2 threads.
 * Checked over each set of clean collections (asymmetry 0.1, and 0.06): the
 * sum of dp's D_grd (Eqs. 7-8) is clearly (by 10%) below sequential's. Per
 * collection D_grd need not follow D, so it is printed, with the number of
 * wrong maps (pairs whose D_grd exceeds 0.1 of the maximum geodesic), for
 * dp, sequential, exhaustive and the ground-truth path.
 *
 * D here is the objective the solvers minimize, pairs priced by Eq. 3 (a
 * fresh dense matching of each composed extremity map), not the D_iso of
 * the composed maps a result reports. Priced by the composed dense maps
 * instead, D preferred paths that swap symmetric limbs (the composition
 * drifts less along them), and dp's D_grd was no better than sequential's. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "msc/metrics.h"
#include "msc/path.h"
#include "path/path_dp_composed.h"
#include "path_fixture.h"
#include "synth_stages.h"

enum variant { CLEAN, NOISY, RETRIANGULATED };
static const char *const variant_names[] = {"clean", "noisy",
                                            "retriangulated"};

typedef struct collection_case {
    msc_synth_creature creature;
    enum variant variant;
    int M;
    uint64_t seed;
    double asymmetry;
    int dp_may_lose; /* dp's D above sequential's, explained at the case */
} collection_case;

/* What a collection's test measured, for the summary: dp, sequential,
 * exhaustive and the ground-truth path (NAN when a true map is missing). */
enum { DP, SEQ, EX, TRUTH, NMETH };

typedef struct case_row {
    int done;
    double D[NMETH], grd[NMETH];
    int wrong[NMETH];   /* pairs whose D_grd exceeds 0.1 */
    int flipped[NMETH]; /* pairs whose extremity map is not the true one */
} case_row;

static const collection_case cases[] = {
    {MSC_SYNTH_HUMANOID, CLEAN, 8, 1, 0.1, 0},
    {MSC_SYNTH_HUMANOID, CLEAN, 8, 2, 0.1, 0},
    {MSC_SYNTH_HUMANOID, CLEAN, 7, 3, 0.1, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 7, 1, 0.1, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 6, 2, 0.1, 0},
    /* dp's D 0.03901 against sequential's 0.03879 (numbers at the time of
     * writing). The paths differ in pairs 0-1 and 1-2 only: dp (3, 1, 0, 0,
     * 2, 0), sequential (7, 0, 0, 0, 2, 0). Over shapes 0..2 sequential's
     * prefix is cheaper (pair sums 0.1198 against 0.1202), but adding shape
     * 3, Eq. 6 extends candidate 0 of pair 2-3 from dp's prefix (0.2319
     * against 0.2442 over shapes 0..3), and that prefix is the only one kept
     * ending in that candidate; the pairs (0, 4..6) and (1, 4..6) then
     * favour sequential's prefix (0.8145 against 0.8192 in all). That is the
     * approximation of Eq. 5: a sub-path is fixed before the shapes that
     * would overturn it are seen. dp equals the by-the-letter Fig. 3 in
     * test_path and exhaustive on shapes 0..2 here, as it must; its D_grd
     * equals sequential's (0.0896 against 0.0895). In a sweep of 48
     * collections (both creatures, clean, noisy and retriangulated, M = 7,
     * seeds 1..8) dp lost to sequential on D in 1. */
    {MSC_SYNTH_QUADRUPED, CLEAN, 7, 3, 0.1, 1},
    {MSC_SYNTH_HUMANOID, CLEAN, 7, 1, 0.06, 0},
    {MSC_SYNTH_HUMANOID, CLEAN, 7, 2, 0.06, 0},
    {MSC_SYNTH_HUMANOID, CLEAN, 7, 3, 0.06, 0},
    {MSC_SYNTH_HUMANOID, CLEAN, 8, 4, 0.06, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 7, 1, 0.06, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 7, 2, 0.06, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 7, 3, 0.06, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 8, 4, 0.06, 0},
    {MSC_SYNTH_HUMANOID, NOISY, 6, 2, 0.1, 0},
    {MSC_SYNTH_HUMANOID, NOISY, 6, 3, 0.1, 0},
    {MSC_SYNTH_QUADRUPED, NOISY, 6, 2, 0.1, 0},
    {MSC_SYNTH_HUMANOID, RETRIANGULATED, 7, 3, 0.1, 0},
    {MSC_SYNTH_QUADRUPED, RETRIANGULATED, 5, 3, 0.1, 0},
};
enum { NCASES = sizeof cases / sizeof *cases };
static case_row rows[NCASES];

/* A collection through stages 1 and 2. N is the creature's number of tips
 * (5 for the humanoid, 6 for the quadruped), N-hat = 50, R = 16. */
static void run_stages(const collection_case *cc, synth_stages *s)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.creature = cc->creature;
    sp.n_shapes = cc->M;
    sp.target_vertices = 2500;
    sp.seed = cc->seed;
    sp.asymmetry = cc->asymmetry;
    if (cc->variant == NOISY) {
        /* paper Sec. 7: displacements up to 10 mean edge lengths */
        sp.normal_noise = 1.0;
        sp.shot_noise_fraction = 0.01;
        sp.shot_noise_amplitude = 10;
    }
    sp.retriangulate = cc->variant == RETRIANGULATED;
    msc_err err = {0};
    if (synth_stages_run(&sp, 50, 16, 2, s, &err))
        fail_msg("%s", err.msg);
}

static void solve(const synth_stages *s, msc_method meth, int M, int nthreads,
                  msc_result *r)
{
    msc_err err = {0};
    if (msc_path_solve(meth, s->P, s->G, M, nthreads, NULL, r, &err))
        fail_msg("%s: %s", msc_method_name(meth), err.msg);
    r->D = pfx_eq3_D(s->P, s->G, M, r->choice); /* the solvers' objective */
}

static void true_ext_map(const synth_stages *s, int k, int l, int *perm);

/* The paper variant's path of meth (dp priced by composed dense maps) and
 * the D of the composed maps it returns. */
static void composed_D(const synth_stages *s, msc_method meth, double *D)
{
    int choice[16];
    double pair_D[16 * 15 / 2];
    msc_err err = {0};
    if (msc_path_choose(meth, 1, s->P, s->G, s->M, 2, NULL, choice, &err) ||
        msc_path_price_composed(s->P, s->G, s->M, choice, pair_D, D, &err))
        fail_msg("paper variant %s: %s", msc_method_name(meth), err.msg);
}

/* D, D_grd and the numbers of wrong and flipped maps of r into column j of
 * row. */
static void measure(const synth_stages *s, const msc_result *r, case_row *row,
                    int j)
{
    int np = msc_npairs(r->M);
    double *pair = malloc((size_t)np * sizeof *pair);
    msc_err err = {0};
    if (!pair || msc_metric_dgrd(r, s->P, s->gt, &row->grd[j], NULL, pair,
                                 &err))
        fail_msg("D_grd: %s", err.msg);
    row->D[j] = r->D;
    row->wrong[j] = row->flipped[j] = 0;
    for (int p = 0; p < np; p++)
        row->wrong[j] += pair[p] > 0.1;
    for (int k = 0; k < r->M; k++)
        for (int l = k + 1; l < r->M; l++) {
            int perm[MSC_MAX_EXT];
            true_ext_map(s, k, l, perm);
            row->flipped[j] +=
                memcmp(perm, r->ext + (size_t)msc_pair_index(r->M, k, l) *
                                          r->n_ext,
                       (size_t)r->n_ext * sizeof *perm) != 0;
        }
    free(pair);
}

/* The true map k -> l of the extremities: the extremity of l nearest
 * (geodesically, on l) to the true image of each extremity of k. */
static void true_ext_map(const synth_stages *s, int k, int l, int *perm)
{
    const msc_profile *a = s->P[k], *b = s->P[l];
    for (int i = 0; i < a->n_ext; i++) {
        int v = a->samples[i];
        int ref = s->gt ? s->gt[k].to_ref[v] : v;
        int t = s->gt ? s->gt[l].from_ref[ref] : ref;
        perm[i] = 0;
        for (int j = 1; j < b->n_ext; j++)
            if (b->fields[(size_t)j * b->nv + t] <
                b->fields[(size_t)perm[i] * b->nv + t])
                perm[i] = j;
    }
}

/* The ground-truth path: per pair graph, the candidate whose extremity map
 * is the true one. Returns 0 if some graph lacks it. */
static int truth_path(const synth_stages *s, int *choice)
{
    for (int m = 0; m < s->M - 1; m++) {
        int perm[MSC_MAX_EXT];
        true_ext_map(s, m, m + 1, perm);
        choice[m] = -1;
        for (int j = 0; j < s->G[m].n; j++)
            if (!memcmp(perm, s->G[m].c[j].map.perm,
                        (size_t)s->P[m]->n_ext * sizeof *perm))
                choice[m] = j;
        if (choice[m] < 0)
            return 0;
    }
    return 1;
}

static void print_row(const collection_case *cc, const case_row *row)
{
    printf("%-9s %-5.5s %.2f %d %d |",
           msc_synth_creature_name(cc->creature), variant_names[cc->variant],
           cc->asymmetry, (int)cc->seed, cc->M);
    if (!row->done) {
        printf(" did not complete\n");
        return;
    }
    for (int j = 0; j < NMETH; j++)
        if (j == TRUTH && isnan(row->D[j]))
            printf(" (a true map is not a candidate)");
        else
            printf(" %.4f %.4f %2d %2d |", row->D[j], row->grd[j],
                   row->wrong[j], row->flipped[j]);
    printf("%s\n", row->D[DP] <= row->D[SEQ] ? "" : " dp above seq on D");
}

static void test_collection(void **state)
{
    const collection_case *cc = *state;
    case_row *row = &rows[cc - cases];
    synth_stages s;
    run_stages(cc, &s);
    int M = cc->M;
    msc_result dp, dp1, seq, ex, dp3, ex3, truth;
    solve(&s, MSC_METHOD_DP, M, 2, &dp);
    solve(&s, MSC_METHOD_DP, M, 1, &dp1);
    solve(&s, MSC_METHOD_SEQUENTIAL, M, 2, &seq);
    solve(&s, MSC_METHOD_EXHAUSTIVE, M, 2, &ex);
    solve(&s, MSC_METHOD_DP, 3, 2, &dp3);
    solve(&s, MSC_METHOD_EXHAUSTIVE, 3, 2, &ex3);
    measure(&s, &dp, row, DP);
    measure(&s, &seq, row, SEQ);
    measure(&s, &ex, row, EX);
    row->D[TRUTH] = NAN;
    int choice[16], have_truth = truth_path(&s, choice);
    if (have_truth) {
        msc_err err = {0};
        assert_int_equal(msc_result_from_path(s.P, s.G, M, choice, &truth,
                                              &err), MSC_OK);
        measure(&s, &truth, row, TRUTH);
        msc_result_free(&truth);
    }
    if (!cc->dp_may_lose)
        assert_true(dp.D <= seq.D);
    /* (ex.D <= dp.D holds by construction: exhaustive starts from dp's
     * path; tests/test_path.c checks exhaustive against an enumeration of
     * every path. Against the true path it is a real check.) */
    if (have_truth)
        assert_true(ex.D <= row->D[TRUTH]);
    assert_memory_equal(dp.choice, dp1.choice, (size_t)(M - 1) * sizeof(int));
    assert_memory_equal(&dp.D, &dp1.D, sizeof dp.D);
    assert_memory_equal(dp3.choice, ex3.choice, 2 * sizeof(int));
    assert_true(dp3.D == ex3.D);
    /* The paper variant returns what it prices (D_iso of the composed dense
     * maps): there, dp's D of the returned maps is at most sequential's. */
    double pc_dp, pc_seq;
    composed_D(&s, MSC_METHOD_DP, &pc_dp);
    composed_D(&s, MSC_METHOD_SEQUENTIAL, &pc_seq);
    printf("paper variant, D of the returned maps: dp %.5f, sequential %.5f\n",
           pc_dp, pc_seq);
    assert_true(pc_dp <= pc_seq);
    row->done = 1;
    msc_result *all[] = {&dp, &dp1, &seq, &ex, &dp3, &ex3};
    for (size_t i = 0; i < sizeof all / sizeof *all; i++)
        msc_result_free(all[i]);
    synth_stages_free(&s);
}

/* Every collection: D, D_grd, wrong and flipped maps per method. */
/* The table of every collection; and every one of them was run and
 * measured (a case that stopped early, or a metric that came out NaN,
 * would otherwise only leave a gap in the table). */
static void test_every_collection_measured(void **state)
{
    (void)state;
    printf("creature  kind  asym seed M | per method (dp, seq, ex, truth): "
           "D, D_grd, wrong maps (D_grd > 0.1), flipped maps (extremity map "
           "not the true one)\n");
    for (int i = 0; i < NCASES; i++)
        print_row(&cases[i], &rows[i]);
    for (int i = 0; i < NCASES; i++) {
        if (!rows[i].done)
            fail_msg("collection %d (seed %d) did not complete", i,
                     (int)cases[i].seed);
        for (int j = DP; j <= EX; j++) {
            assert_true(isfinite(rows[i].D[j]) && rows[i].D[j] >= 0);
            assert_true(isfinite(rows[i].grd[j]) && rows[i].grd[j] >= 0);
        }
    }
}

/* The sums of D_grd over the clean collections of one asymmetry: dp's must
 * be clearly below sequential's. */
static void check_clean_set(double asymmetry)
{
    double sum[NMETH] = {0};
    int wrong[NMETH] = {0}, flipped[NMETH] = {0}, pairs = 0;
    for (int i = 0; i < NCASES; i++) {
        const collection_case *cc = &cases[i];
        if (cc->variant != CLEAN || cc->asymmetry != asymmetry)
            continue;
        if (!rows[i].done)
            fail_msg("collection %d (seed %d) did not complete", i,
                     (int)cc->seed);
        for (int j = DP; j <= EX; j++) {
            sum[j] += rows[i].grd[j];
            wrong[j] += rows[i].wrong[j];
            flipped[j] += rows[i].flipped[j];
        }
        pairs += msc_npairs(cc->M);
    }
    printf("clean, asymmetry %.2f, %d pairs: sum of D_grd dp %.4f seq %.4f "
           "ex %.4f; wrong maps dp %d seq %d ex %d; flipped maps dp %d seq %d "
           "ex %d\n", asymmetry, pairs, sum[DP], sum[SEQ], sum[EX], wrong[DP],
           wrong[SEQ], wrong[EX], flipped[DP], flipped[SEQ], flipped[EX]);
    assert_true(sum[DP] < 0.9 * sum[SEQ]);
}

static void test_clean_dgrd_asymmetry_010(void **state)
{
    (void)state;
    check_clean_set(0.1);
}

static void test_clean_dgrd_asymmetry_006(void **state)
{
    (void)state;
    check_clean_set(0.06);
}

int main(void)
{
    struct CMUnitTest tests[NCASES + 3];
    for (int i = 0; i < NCASES; i++) {
        struct CMUnitTest t =
            cmocka_unit_test_prestate(test_collection, (void *)&cases[i]);
        tests[i] = t;
    }
    struct CMUnitTest summary = cmocka_unit_test(test_every_collection_measured);
    struct CMUnitTest a = cmocka_unit_test(test_clean_dgrd_asymmetry_010);
    struct CMUnitTest b = cmocka_unit_test(test_clean_dgrd_asymmetry_006);
    tests[NCASES] = summary;
    tests[NCASES + 1] = a;
    tests[NCASES + 2] = b;
    return cmocka_run_group_tests(tests, NULL, NULL);
}
