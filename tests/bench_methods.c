/* Compares the paper variant (dp, sequential) with the refined one (dp,
 * sync) on synthetic collections: clean, noisy and non-uniformly
 * retriangulated humanoids and quadrupeds. Prints a Markdown table of D
 * (Eq. 1) and D_grd (Eq. 7) of the returned maps, their consistency and the
 * pairs gone wrong — the README's table comes from here.
 *
 * Environment: BENCH_SHAPES (8), BENCH_VERTICES (3000), BENCH_THREADS. */
#include <stdio.h>
#include <stdlib.h>

#include "bench_env.h"
#include "msc/msc.h"
#include "msc/parallel.h"
#include "synth/synth.h"

typedef struct variant {
    const char *name;
    double normal_noise, shot_fraction;
    int retriangulate;
} variant;

/* The configurations compared: the paper as written and the refined
 * variant, at the default N-hat. */
typedef struct config {
    msc_variant variant;
    msc_method method;
} config;

static const config configs[] = {
    {MSC_VARIANT_PAPER, MSC_METHOD_DP},
    {MSC_VARIANT_PAPER, MSC_METHOD_SEQUENTIAL},
    {MSC_VARIANT_REFINED, MSC_METHOD_DP},
    {MSC_VARIANT_REFINED, MSC_METHOD_SYNC},
};

/* Fraction of sample triples k -> l -> m that agree with k -> m. */
static double consistency(const msc_result *r)
{
    long agree = 0, all = 0;
    int M = r->M, ns = r->n_samples;
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++)
            for (int m = l + 1; m < M; m++) {
                const int *kl = r->dense + (size_t)msc_pair_index(M, k, l) * ns;
                const int *lm = r->dense + (size_t)msc_pair_index(M, l, m) * ns;
                const int *km = r->dense + (size_t)msc_pair_index(M, k, m) * ns;
                for (int i = 0; i < ns; i++, all++)
                    agree += lm[kl[i]] == km[i];
            }
    return all ? (double)agree / all : 1;
}

static int run_config(msc_synth_creature creature, const msc_synth_collection *c,
                      const config *cf, const variant *v, int nthreads)
{
    int M = c->n_shapes;
    msc_params params;
    msc_params_default(&params);
    params.variant = cf->variant;
    params.method = cf->method;
    msc_mesh *meshes = calloc((size_t)M, sizeof *meshes);
    msc_profile *P = calloc((size_t)M, sizeof *P);
    const msc_profile **PP = calloc((size_t)M, sizeof *PP);
    msc_err err = {0};
    int rc = !meshes || !P || !PP;
    for (int k = 0; !rc && k < M; k++) {
        meshes[k] = c->shape[k].mesh;
        PP[k] = &P[k];
    }
    msc_profile_params pp = {.n_ext = params.n_ext, .n_samples = params.n_samples,
                             .geodesic = params.geodesic, .keep_fields = 1};
    if (!rc)
        rc = msc_profile_all(meshes, M, &pp, nthreads, NULL, P, &err);
    msc_result r = {0};
    msc_timing t = {0};
    if (!rc)
        rc = msc_match(PP, M, &params, NULL, nthreads, NULL, &r, &t, &err);
    double dgrd = 0, dgrd_area = 0, *pair = calloc((size_t)msc_npairs(M), sizeof *pair);
    if (!rc)
        rc = msc_metric_dgrd(&r, PP, c->same_connectivity ? NULL : c->gt, &dgrd,
                             &dgrd_area, pair, &err);
    if (!rc) {
        int bad = 0, suspects = 0;
        for (int p = 0; p < msc_npairs(M); p++) {
            bad += pair[p] > 0.1;
            suspects += r.flip_suspect[p];
        }
        printf("| %s | %s | %d | %s | %s | %d | %.4f | %.3f | %.3f | %.3f | %d / %d | %d | "
               "%.2f |\n",
               msc_synth_creature_name(creature), v->name, M,
               msc_variant_name(cf->variant), msc_method_name(cf->method),
               params.n_samples, r.D, dgrd, dgrd_area, consistency(&r), bad,
               msc_npairs(M), suspects, t.graph_s + t.path_s);
    } else {
        fprintf(stderr, "bench_methods: %s %s %s: %s\n",
                msc_synth_creature_name(creature), v->name,
                msc_method_name(cf->method), err.msg);
    }
    msc_result_free(&r);
    for (int k = 0; k < M && P; k++)
        msc_profile_free(&P[k]);
    free(pair);
    free(PP);
    free(P);
    free(meshes);
    return rc;
}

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
    int rc = 0;
    for (size_t i = 0; i < sizeof configs / sizeof *configs; i++)
        rc |= run_config(creature, &c, &configs[i], v, nthreads);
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
    printf("%d shapes of about %d vertices per collection; N = 6, R = 16, "
           "fmm\n\n", M, V);
    printf("| creature | collection | M | variant | method | N-hat | D | D_grd (geo) | "
           "D_grd (sqrt area) | consistency | pairs D_grd > .1 | flip suspects | stages 2+3 s |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    int rc = 0;
    for (int c = MSC_SYNTH_HUMANOID; c <= MSC_SYNTH_QUADRUPED; c++)
        for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++)
            rc |= compare((msc_synth_creature)c, &variants[v], M, V, nthreads);
    return rc;
}
