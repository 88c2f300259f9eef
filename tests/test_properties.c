/* The properties issue 2 asks of stage 3, on real synthetic collections
 * (tests/support/synth.h): clean, noisy and non-uniformly retriangulated
 * humanoids and quadrupeds of 5..8 shapes at about 2500 vertices, through
 * the real stages (profiles with FMM geodesics, pair graphs, path).
 *
 * Checked on every collection:
 *  - dp's D <= sequential's D (the paper's Table 1 finding), except on the
 *    one collection marked below, where it fails for a reason found and
 *    stated there;
 *  - exhaustive's D <= dp's D, and <= the D of the ground-truth path when
 *    every true extremity map is among the candidates (it is the optimum);
 *  - on the first three shapes, dp equals exhaustive (choice and D);
 *  - dp gives byte-identical choices and D for 1 and 2 threads.
 *
 * D_grd (Eqs. 7-8) is printed for dp, sequential, exhaustive and the
 * ground-truth path, but not asserted, because on these collections it does
 * not follow D: dp's D_grd is clearly below sequential's on some clean
 * collections and above it on others (at the time of writing, humanoid
 * seed 2: 0.13 against 0.19; humanoid seed 1: 0.21 against 0.13). The
 * cause is Eq. 1 as priced here, not the search: exhaustive, the exact minimum of D, does no better, and
 * the ground-truth path costs MORE D than dp's path. The N-hat = 50
 * farthest-point samples of two shapes are not corresponding points, so
 * every dense map displaces samples by up to about half a sample spacing,
 * and composing the path's dense maps (which keeps the dense maps
 * consistent) drifts: the truth path's long-range pairs cost about 0.07
 * against 0.04 for its consecutive ones. Labellings that swap a pair of
 * symmetric limbs (nearly an isometry for these creatures) on some pairs can
 * drift less, and so win on D. The printed "rematched" column prices every
 * pair's extremity map with a fresh dense matching (Sec. 4.2) instead of the
 * composed dense map: by that measure the ground-truth path is the cheapest
 * (or within 0.0001 of it) on every collection here, so the mismatch is the
 * drift of composition. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dense.h"
#include "metrics.h"
#include "path.h"
#include "synth_stages.h"

enum variant { CLEAN, NOISY, RETRIANGULATED };
static const char *const variant_names[] = {"clean", "noisy",
                                            "retriangulated"};

typedef struct collection_case {
    msc_synth_creature creature;
    enum variant variant;
    int M;
    uint64_t seed;
    int dp_may_lose; /* dp's D above sequential's, explained at the case */
} collection_case;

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
}

static double dgrd(const synth_stages *s, const msc_result *r)
{
    double d = 0;
    msc_err err = {0};
    if (msc_metric_dgrd(r, s->P, s->gt, &d, NULL, NULL, &err))
        fail_msg("D_grd: %s", err.msg);
    return d;
}

/* The true map k -> k+1 of the extremities: the extremity of k+1 nearest
 * (geodesically, on k+1) to the true image of each extremity of k. */
static void true_ext_map(const synth_stages *s, int k, int *perm)
{
    const msc_profile *a = s->P[k], *b = s->P[k + 1];
    for (int i = 0; i < a->n_ext; i++) {
        int v = a->samples[i];
        int ref = s->gt ? s->gt[k].to_ref[v] : v;
        int t = s->gt ? s->gt[k + 1].from_ref[ref] : ref;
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
        true_ext_map(s, m, perm);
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

/* Eq. 1 with every pair's extremity map evaluated by its own dense
 * matching (Sec. 4.2) rather than by the composed dense map. */
static double rematched_D(const synth_stages *s, const msc_result *r)
{
    int M = r->M, ne = r->n_ext;
    int *dense = malloc((size_t)r->n_samples * sizeof *dense);
    double sum = 0;
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++) {
            double D;
            msc_err err = {0};
            if (msc_dense_map(s->P[k], s->P[l],
                              r->ext + (size_t)msc_pair_index(M, k, l) * ne,
                              dense, &D, &err))
                fail_msg("dense map %d-%d: %s", k, l, err.msg);
            sum += D;
        }
    free(dense);
    return sum / msc_npairs(M);
}

static void test_collection(void **state)
{
    const collection_case *cc = *state;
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

    if (!cc->dp_may_lose)
        assert_true(dp.D <= seq.D);
    assert_true(ex.D <= dp.D);
    assert_memory_equal(dp.choice, dp1.choice, (size_t)(M - 1) * sizeof(int));
    assert_memory_equal(&dp.D, &dp1.D, sizeof dp.D);
    assert_memory_equal(dp3.choice, ex3.choice, 2 * sizeof(int));
    assert_true(dp3.D == ex3.D);

    int choice[16], have_truth = truth_path(&s, choice);
    double truth_D = NAN, truth_grd = NAN, truth_re = NAN;
    if (have_truth) {
        msc_err err = {0};
        assert_int_equal(msc_result_from_path(s.P, s.G, M, choice, &truth,
                                              &err), MSC_OK);
        assert_true(ex.D <= truth.D);
        truth_D = truth.D;
        truth_grd = dgrd(&s, &truth);
        truth_re = rematched_D(&s, &truth);
        msc_result_free(&truth);
    }
    printf("%-9s %-14s seed %d M=%d nv=%5d\n"
           "  D         dp %.4f  seq %.4f  ex %.4f  truth %.4f%s\n"
           "  D_grd     dp %.4f  seq %.4f  ex %.4f  truth %.4f\n"
           "  rematched dp %.4f  seq %.4f  ex %.4f  truth %.4f\n",
           msc_synth_creature_name(cc->creature), variant_names[cc->variant],
           (int)cc->seed, M, s.prof[0].nv, dp.D, seq.D, ex.D, truth_D,
           dp.D <= seq.D ? "" : "  (dp above sequential)", dgrd(&s, &dp),
           dgrd(&s, &seq), dgrd(&s, &ex), truth_grd, rematched_D(&s, &dp),
           rematched_D(&s, &seq), rematched_D(&s, &ex), truth_re);
    msc_result *all[] = {&dp, &dp1, &seq, &ex, &dp3, &ex3};
    for (size_t i = 0; i < sizeof all / sizeof *all; i++)
        msc_result_free(all[i]);
    synth_stages_free(&s);
}

static const collection_case cases[] = {
    {MSC_SYNTH_HUMANOID, CLEAN, 8, 1, 0},
    {MSC_SYNTH_HUMANOID, CLEAN, 8, 2, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 7, 1, 0},
    {MSC_SYNTH_QUADRUPED, CLEAN, 6, 2, 0},
    /* dp's D 0.0717 against sequential's 0.0707 (numbers at the time of
     * writing): the two paths differ only in the map of pair 0-1. Adding
     * shape 2, Eq. 6 picks the true map by a near tie (D_r(1) + D(psi_02)
     * = 0.1429, against 0.1431 for the runner-up and 0.1458 for
     * sequential's choice; dp equals exhaustive on shapes 0..2, as it
     * must). The later pairs (0, 3..5) then cost 0.269 with the true map
     * against 0.251 with sequential's and 0.246 with the runner-up (which
     * exhaustive takes). That is the approximation of Eq. 5: it fixes the
     * sub-path before the shapes that would overturn it are seen. With shot
     * noise the extremities sit up to 0.17 of the max geodesic away from the
     * tips, so near ties between limb swaps are common. dp's path here is
     * the ground truth (the best D_grd of all); D prefers a wrong one. In a
     * sweep of 48 collections (both creatures, clean, noisy and
     * retriangulated, M = 7, seeds 1..8) this was the only one where dp
     * lost. */
    {MSC_SYNTH_HUMANOID, NOISY, 6, 2, 1},
    {MSC_SYNTH_HUMANOID, NOISY, 6, 3, 0},
    {MSC_SYNTH_QUADRUPED, NOISY, 6, 2, 0},
    {MSC_SYNTH_HUMANOID, RETRIANGULATED, 7, 3, 0},
    {MSC_SYNTH_QUADRUPED, RETRIANGULATED, 5, 3, 0},
};

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_prestate(test_collection, (void *)&cases[0]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[1]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[2]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[3]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[4]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[5]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[6]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[7]),
        cmocka_unit_test_prestate(test_collection, (void *)&cases[8]),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
