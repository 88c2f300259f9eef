/* Benchmark of stage 3 (printed, never asserted):
 *  - dp over M = 71 shapes, R = 16, N-hat = 50 and 200, on point-set
 *    collections (tests/support/path_fixture.h, pair graphs by
 *    msc_graph_pair; no meshes or geodesics) and on synthetic creatures
 *    (2500 vertices, through the real stages 1 and 2), with the number of
 *    induced-map prices Eq. 6 needs, the dense matchings actually solved and
 *    the memo's hit rate; then the whole of stage 3 (dp and pricing the
 *    result), and sequential (its result priced the same way);
 *  - exhaustive search at M = 6, 7, 8 (R = 16), on point sets and on
 *    creatures (the case that matters: symmetric limbs make many paths cost
 *    nearly the same).
 * MSC_BENCH_THREADS sets the thread count (default 2). */
#include <stdio.h>
#include <stdlib.h>

#include "bench_env.h"
#include "msc/path.h"
#include "path_fixture.h"
#include "path/path_impl.h"
#include "synth_stages.h"

/* Solves once and prints the time. */
static void run(const char *label, msc_method meth,
                const msc_profile *const *P, const msc_pair_graph *G, int M,
                int nthreads)
{
    msc_result r;
    msc_err err = {0};
    double t0 = bench_now_s();
    int rc = msc_path_solve(meth, P, G, M, nthreads, NULL, &r, &err);
    double t = bench_now_s() - t0;
    if (rc) {
        printf("%-52s failed: %s\n", label, err.msg);
        return;
    }
    printf("%-52s %8.3f s   D = %.6f\n", label, t, r.D);
    msc_result_free(&r);
}

/* dp alone, with its memo's counts. */
static void run_dp(const char *label, const msc_profile *const *P,
                   const msc_pair_graph *G, int M, int nthreads)
{
    long needed = 0;
    for (int m = 1; m <= M - 2; m++)
        needed += (long)G[m - 1].n * G[m].n * m;
    msc_prices *pm;
    msc_err err = {0};
    int *choice = malloc((size_t)(M - 1) * sizeof *choice);
    if (!choice || msc_prices_new(P, M, &pm, &err)) {
        printf("%-52s out of memory\n", label);
        free(choice);
        return;
    }
    double t0 = bench_now_s();
    int rc = msc_path_dp(P, G, M, nthreads, NULL, pm, choice, &err);
    double t = bench_now_s() - t0;
    long solved = msc_prices_matchings(pm);
    if (rc)
        printf("%-52s failed: %s\n", label, err.msg);
    else
        printf("%-52s %8.3f s   Eq. 6 prices %ld, matchings %ld (%.1f per "
               "pair; memo hit rate %.1f%%)\n", label, t, needed, solved,
               (double)solved / ((M - 1) * (M - 2) / 2),
               100.0 * (1.0 - (double)solved / needed));
    msc_prices_free(pm);
    free(choice);
}

/* One collection: dp on nthreads threads (and first on 1 if one_thread),
 * then stage 3 in full, and sequential. */
static void bench_collection(const char *what, const msc_profile *const *P,
                             const msc_pair_graph *G, int M, int ns,
                             int nthreads, int one_thread)
{
    char label[96];
    const int threads[2] = {1, nthreads};
    for (int i = one_thread && nthreads > 1 ? 0 : 1; i < 2; i++) {
        snprintf(label, sizeof label, "dp M = %d, %s, N-hat = %d, %d thr", M,
                 what, ns, threads[i]);
        run_dp(label, P, G, M, threads[i]);
    }
    snprintf(label, sizeof label, "  stage 3 (dp + result), %d thr", nthreads);
    run(label, MSC_METHOD_DP, P, G, M, nthreads);
    snprintf(label, sizeof label, "  sequential (+ result), %d thr", nthreads);
    run(label, MSC_METHOD_SEQUENTIAL, P, G, M, nthreads);
}

static int point_sets(pfx_collection *c, int M, int ns, double noise)
{
    msc_err err = {0};
    if (pfx_make(c, M, 6, ns, noise, 0, 7)) {
        printf("out of memory\n");
        return -1;
    }
    if (pfx_graphs_real(c, 16, &err)) {
        printf("graphs: %s\n", err.msg);
        pfx_free(c);
        return -1;
    }
    return 0;
}

static int creatures(msc_synth_creature cr, int M, int ns, int nthreads,
                     synth_stages *s)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.creature = cr;
    sp.n_shapes = M;
    sp.target_vertices = 2500;
    msc_err err = {0};
    if (synth_stages_run(&sp, ns, 16, nthreads, s, &err)) {
        printf("synthetic collection: %s\n", err.msg);
        return -1;
    }
    return 0;
}

static void bench_dp(int nthreads)
{
    const int sizes[2] = {50, 200};
    for (int z = 0; z < 2; z++) {
        pfx_collection c;
        if (point_sets(&c, 71, sizes[z], 0.02))
            return;
        bench_collection("point sets", c.P, c.G, 71, sizes[z], nthreads,
                         z == 0);
        pfx_free(&c);
        for (int cr = MSC_SYNTH_HUMANOID; cr <= MSC_SYNTH_QUADRUPED; cr++) {
            synth_stages s;
            if (creatures((msc_synth_creature)cr, 71, sizes[z], nthreads, &s))
                return;
            bench_collection(msc_synth_creature_name((msc_synth_creature)cr),
                             s.P, s.G, 71, sizes[z], nthreads, z == 0);
            synth_stages_free(&s);
        }
    }
}

/* noise 0.02: nearly isometric (D about 0.013); 0.1: distances badly
 * perturbed (D about 0.1), so the pair minima conflict. */
static void bench_exhaustive_point_sets(int nthreads)
{
    const double noise[2] = {0.02, 0.1};
    for (int n = 0; n < 2; n++)
        for (int M = 6; M <= 8; M++) {
            pfx_collection c;
            if (point_sets(&c, M, 50, noise[n]))
                return;
            char label[96];
            snprintf(label, sizeof label, "exhaustive M = %d, point sets, "
                     "noise %.2f", M, noise[n]);
            run(label, MSC_METHOD_EXHAUSTIVE, c.P, c.G, M, nthreads);
            pfx_free(&c);
        }
}

static void bench_exhaustive_creatures(int nthreads)
{
    for (int cr = MSC_SYNTH_HUMANOID; cr <= MSC_SYNTH_QUADRUPED; cr++)
        for (int M = 6; M <= 8; M++) {
            synth_stages s;
            if (creatures((msc_synth_creature)cr, M, 50, nthreads, &s))
                return;
            char label[96];
            snprintf(label, sizeof label, "exhaustive M = %d, clean %s, N = %d",
                     M, msc_synth_creature_name((msc_synth_creature)cr),
                     s.c.n_tips);
            run(label, MSC_METHOD_EXHAUSTIVE, s.P, s.G, M, nthreads);
            snprintf(label, sizeof label, "dp         M = %d, clean %s", M,
                     msc_synth_creature_name((msc_synth_creature)cr));
            run(label, MSC_METHOD_DP, s.P, s.G, M, nthreads);
            synth_stages_free(&s);
        }
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    int nthreads = bench_env_int("MSC_BENCH_THREADS", 2);
    printf("stage 3 (path), R = 16\n");
    bench_dp(nthreads);
    bench_exhaustive_point_sets(nthreads);
    bench_exhaustive_creatures(nthreads);
    return 0;
}
