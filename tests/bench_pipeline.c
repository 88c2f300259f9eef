/* End-to-end benchmark of the core pipeline on a synthetic collection the
 * size of the paper's SCAPE run (71 shapes of about 12.5K vertices): stage
 * times, peak memory and the resulting D and D_grd, for the defaults, for
 * N-hat = 100, for the paper variant and for N = 9. A cached job skips stage
 * 1, so its time is that of stages 2 and 3. Prints figures; asserts nothing
 * about time.
 *
 * Environment: BENCH_SHAPES (71), BENCH_VERTICES (12500), BENCH_THREADS
 * (number of cores). The BLAS runs single-threaded, as in mscd
 * (msc_blas_single_thread). */
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

#include "bench_env.h"
#include "msc/blas_single_thread.h"
#include "msc/msc.h"
#include "msc/parallel.h"
#include "synth/synth.h"

static long peak_rss_mib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024;
}

static int run(const msc_synth_collection *c, const char *label,
               msc_variant variant, int n_ext, int n_samples, int nthreads)
{
    int M = c->n_shapes;
    msc_mesh *meshes = calloc((size_t)M, sizeof *meshes);
    msc_profile *P = calloc((size_t)M, sizeof *P);
    const msc_profile **PP = calloc((size_t)M, sizeof *PP);
    if (!meshes || !P || !PP)
        return 1;
    for (int k = 0; k < M; k++) {
        meshes[k] = c->shape[k].mesh;
        PP[k] = &P[k];
    }
    msc_params params;
    msc_params_default(&params);
    params.variant = variant;
    params.method = msc_variant_default_method(variant);
    params.n_ext = n_ext;
    params.n_samples = n_samples;
    msc_result r = {0};
    msc_timing t = {0};
    msc_err err = {0};
    double t0 = bench_now_s();
    int rc = msc_correspond(meshes, M, &params, 1, nthreads, NULL, P, &r, &t, &err);
    double wall = bench_now_s() - t0;
    if (rc) {
        fprintf(stderr, "bench_pipeline: %s: %s\n", label, err.msg);
        return 1;
    }
    double dgrd = 0, dgrd_area = 0;
    rc = msc_metric_dgrd(&r, PP, c->same_connectivity ? NULL : c->gt, &dgrd,
                         &dgrd_area, NULL, &err);
    printf("%-24s M=%d N=%d N-hat=%-3d threads=%d  profile %.2f s  graph %.3f s  "
           "path %.2f s  total (cold) %.2f s  cached (stages 2+3) %.2f s  peak RSS %ld MiB  "
           "D %.4f  D~ %.4f  D_grd %.3f\n",
           label, M, n_ext, n_samples, nthreads, t.profile_s, t.graph_s, t.path_s,
           wall, t.graph_s + t.path_s, peak_rss_mib(), r.D, r.D_tilde, rc ? -1.0 : dgrd);
    msc_result_free(&r);
    for (int k = 0; k < M; k++)
        msc_profile_free(&P[k]);
    free(P);
    free(PP);
    free(meshes);
    return 0;
}

int main(void)
{
    msc_blas_single_thread(); /* as mscd does */
    int M = bench_env_int("BENCH_SHAPES", 71);
    int V = bench_env_int("BENCH_VERTICES", 12500);
    int nthreads = bench_env_int("BENCH_THREADS", msc_ncpus());
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.creature = MSC_SYNTH_HUMANOID;
    sp.n_shapes = M;
    sp.target_vertices = V;
    sp.seed = 71;
    msc_synth_collection c = {0};
    msc_err err = {0};
    double t0 = bench_now_s();
    if (msc_synth_generate(&sp, &c, &err)) {
        fprintf(stderr, "bench_pipeline: generator: %s\n", err.msg);
        return 1;
    }
    printf("generated %d humanoids of %d vertices in %.2f s\n", M,
           c.shape[0].mesh.nv, bench_now_s() - t0);
    int rc = run(&c, "defaults (refined, sync)", MSC_VARIANT_REFINED, 6, 50, nthreads);
    rc |= run(&c, "refined, N-hat = 100", MSC_VARIANT_REFINED, 6, 100, nthreads);
    rc |= run(&c, "paper (dp), N-hat = 50", MSC_VARIANT_PAPER, 6, 50, nthreads);
    msc_synth_free(&c);

    sp.creature = MSC_SYNTH_CENTAUR;
    sp.n_shapes = M < 16 ? M : 16;
    if (msc_synth_generate(&sp, &c, &err)) {
        fprintf(stderr, "bench_pipeline: generator: %s\n", err.msg);
        return 1;
    }
    rc |= run(&c, "N = 9 (centaur)", MSC_VARIANT_REFINED, 9, 50, nthreads);
    msc_synth_free(&c);
    return rc;
}
