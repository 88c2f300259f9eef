/* Compares the three path methods (dp, sequential, exhaustive) on synthetic
 * collections: clean, noisy and non-uniformly retriangulated humanoids and
 * quadrupeds. Prints a Markdown table of D (Eq. 1), D-tilde (Eq. 9) and
 * D_grd (Eq. 7) — the README's table comes from here. Stages 1 and 2 are
 * computed once per collection and shared by the three methods, as they do
 * not depend on the method.
 *
 * Environment: BENCH_SHAPES (8), BENCH_VERTICES (3000), BENCH_THREADS. */
#include <stdio.h>
#include <stdlib.h>

#include "bench_env.h"
#include "msc.h"
#include "synth.h"

typedef struct variant {
    const char *name;
    double normal_noise, shot_fraction;
    int retriangulate;
} variant;

static int compare(msc_synth_creature creature, const variant *v, int M, int V,
                   int nthreads)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.creature = creature;
    sp.n_shapes = M;
    sp.target_vertices = V;
    sp.seed = 7;
    sp.normal_noise = v->normal_noise;
    sp.shot_noise_fraction = v->shot_fraction;
    sp.retriangulate = v->retriangulate;
    msc_synth_collection c = {0};
    msc_err err = {0};
    if (msc_synth_generate(&sp, &c, &err)) {
        fprintf(stderr, "bench_methods: generator: %s\n", err.msg);
        return 1;
    }
    msc_mesh *meshes = calloc((size_t)M, sizeof *meshes);
    msc_profile *P = calloc((size_t)M, sizeof *P);
    const msc_profile **PP = calloc((size_t)M, sizeof *PP);
    msc_pair_graph *G = calloc((size_t)M, sizeof *G);
    int rc = !meshes || !P || !PP || !G;
    for (int k = 0; !rc && k < M; k++) {
        meshes[k] = c.shape[k].mesh;
        PP[k] = &P[k];
    }
    msc_params params;
    msc_params_default(&params);
    msc_profile_params pp = {.n_ext = params.n_ext, .n_samples = params.n_samples,
                             .geodesic = params.geodesic, .keep_fields = 1};
    if (!rc)
        rc = msc_profile_all(meshes, M, &pp, nthreads, NULL, P, &err);
    if (!rc)
        rc = msc_graph_all(PP, M, params.keep, nthreads, NULL, G, &err);
    const msc_method methods[3] = {MSC_METHOD_DP, MSC_METHOD_SEQUENTIAL,
                                   MSC_METHOD_EXHAUSTIVE};
    for (int i = 0; !rc && i < 3; i++) {
        msc_result r = {0};
        double t0 = bench_now_s();
        rc = msc_path_solve(methods[i], PP, G, M, nthreads, NULL, &r, &err);
        double t = bench_now_s() - t0;
        double dgrd = 0, dgrd_area = 0;
        if (!rc)
            rc = msc_metric_dgrd(&r, PP, c.same_connectivity ? NULL : c.gt, &dgrd,
                                 &dgrd_area, NULL, &err);
        if (!rc)
            printf("| %s | %s | %d | %s | %.4f | %.4f | %.3f | %.3f | %.2f |\n",
                   msc_synth_creature_name(creature), v->name, M,
                   msc_method_name(methods[i]), r.D, r.D_tilde, dgrd, dgrd_area, t);
        msc_result_free(&r);
    }
    if (rc)
        fprintf(stderr, "bench_methods: %s %s: %s\n",
                msc_synth_creature_name(creature), v->name, err.msg);
    for (int k = 0; k < M - 1 && G; k++)
        msc_pair_graph_free(&G[k]);
    for (int k = 0; k < M && P; k++)
        msc_profile_free(&P[k]);
    free(G);
    free(PP);
    free(P);
    free(meshes);
    msc_synth_free(&c);
    return rc;
}

int main(void)
{
    int M = bench_env_int("BENCH_SHAPES", 8);
    int V = bench_env_int("BENCH_VERTICES", 3000);
    int nthreads = bench_env_int("BENCH_THREADS", msc_ncpus());
    const variant variants[] = {
        {"clean", 0, 0, 0},
        {"noise 0.5 + shot 1%", 0.5, 0.01, 0},
        {"non-uniform retriangulation", 0, 0, 1},
    };
    printf("%d shapes of about %d vertices per collection; N = 6, N-hat = 50, R = 16, fmm\n\n",
           M, V);
    printf("| creature | collection | M | method | D | D~ | D_grd (geo) | D_grd (sqrt area) | path s |\n");
    printf("|---|---|---|---|---|---|---|---|---|\n");
    int rc = 0;
    for (int c = MSC_SYNTH_HUMANOID; c <= MSC_SYNTH_QUADRUPED; c++)
        for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++)
            rc |= compare((msc_synth_creature)c, &variants[v], M, V, nthreads);
    return rc;
}
