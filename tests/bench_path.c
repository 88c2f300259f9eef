/* Benchmark of stage 3 (printed, never asserted):
 *  - dp over M = 71 shapes, R = 16, N-hat = 50 and 200, on point-set
 *    collections (tests/support/path_fixture.h) whose pair graphs come from
 *    msc_graph_pair: no meshes or geodesics, so it times the DP alone;
 *  - exhaustive search at M = 6, 7, 8 (R = 16), on point sets and on
 *    synthetic creatures through the real stages 1 and 2 (the case that
 *    matters: symmetric limbs make many paths cost nearly the same).
 * MSC_BENCH_THREADS sets the thread count (default 2). */
#include <stdio.h>

#include "bench_env.h"
#include "path.h"
#include "path_fixture.h"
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

static void bench_dp(int nthreads)
{
    const int sizes[2] = {50, 200};
    for (int s = 0; s < 2; s++) {
        pfx_collection c;
        if (point_sets(&c, 71, sizes[s], 0.02))
            return;
        char label[96];
        const int threads[2] = {1, nthreads};
        for (int t = 0; t < (nthreads > 1 ? 2 : 1); t++) {
            snprintf(label, sizeof label, "dp M = 71, N-hat = %d, %d thread(s)",
                     sizes[s], threads[t]);
            run(label, MSC_METHOD_DP, c.P, c.G, c.M, threads[t]);
        }
        snprintf(label, sizeof label, "sequential M = 71, N-hat = %d",
                 sizes[s]);
        run(label, MSC_METHOD_SEQUENTIAL, c.P, c.G, c.M, 1);
        pfx_free(&c);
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
            msc_synth_params sp;
            msc_synth_params_default(&sp);
            sp.creature = (msc_synth_creature)cr;
            sp.n_shapes = M;
            sp.target_vertices = 2500;
            synth_stages s;
            msc_err err = {0};
            if (synth_stages_run(&sp, 50, 16, nthreads, &s, &err)) {
                printf("synthetic collection: %s\n", err.msg);
                return;
            }
            char label[96];
            snprintf(label, sizeof label, "exhaustive M = %d, clean %s, N = %d",
                     M, msc_synth_creature_name(sp.creature), s.c.n_tips);
            run(label, MSC_METHOD_EXHAUSTIVE, s.P, s.G, M, nthreads);
            snprintf(label, sizeof label, "dp         M = %d, clean %s", M,
                     msc_synth_creature_name(sp.creature));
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
