/* The cost of a first per-vertex map of two 20K-vertex shapes, in process
 * (msc/vertex_map.h): the sample distance fields of both profiles and
 * each shape's Laplace-Beltrami spectrum (both kept by mscd per mesh, so
 * paid once per shape; its warmer computes them after a job), the
 * geodesic-coordinate extension and the ZoomOut refinement; and the error over all
 * vertices against the samples' (synthetic quadrupeds, same connectivity).
 * The spectra are timed one after the other and both at once, on two
 * threads, as mscd computes a pair's missing ones.
 * Prints figures; asserts nothing about time.
 *
 * Environment: BENCH_VERTICES (20000, 12500 and 7200 in turn), BENCH_BASIS
 * (mscd --vertex-basis: by each shape's size), BENCH_THREADS (2, as mscd
 * uses).
 * The BLAS runs single-threaded, as in mscd (msc_blas_single_thread). */
#include <stdio.h>
#include <stdlib.h>

#include "msc/blas_single_thread.h"
#include "bench_env.h"
#include "msc/geodesic.h"
#include "msc/msc.h"
#include "msc/spectrum.h"
#include "msc/vertex_map.h"
#include "msc/parallel.h"
#include "synth/synth.h"

#define SOURCES 200

/* Mean geodesic error on b of vertices spread by index (identity truth). */
static double error_of(const msc_mesh *mb, const msc_profile *pb,
                       const int *map)
{
    msc_err err = {0};
    msc_geodesic *g = msc_geodesic_new(mb, MSC_GEODESIC_FMM, &err);
    double *d = malloc((size_t)mb->nv * sizeof *d), sum = 0;
    if (!g || !d)
        return -1;
    for (int i = 0; i < SOURCES; i++) {
        int v = (int)((long long)i * mb->nv / SOURCES);
        msc_geodesic_distances(g, &v, 1, d, &err);
        sum += d[map[v]];
    }
    free(d);
    msc_geodesic_free(g);
    return sum / SOURCES / pb->max_geodesic;
}

/* Both shapes' spectra, computed as mscd does: each on its own thread. */
typedef struct spectra {
    const msc_mesh *m;
    int basis; /* mscd --vertex-basis; 0: auto */
    msc_spectrum s[2];
} spectra;

static int spectrum_one(void *ctx, int k, msc_err *err)
{
    spectra *sp = ctx;
    return msc_spectrum_compute(&sp->m[k], msc_vmap_basis(sp->basis, sp->m[k].nv),
                                &sp->s[k], err);
}

static int bench_size(int nv, int basis, int threads)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.creature = MSC_SYNTH_QUADRUPED;
    sp.n_shapes = 2;
    sp.target_vertices = nv;
    msc_synth_collection c;
    msc_err err = {0};
    if (msc_synth_generate(&sp, &c, &err)) {
        fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
        return 1;
    }
    msc_mesh meshes[2] = {c.shape[0].mesh, c.shape[1].mesh};
    msc_params p;
    msc_params_default(&p);
    msc_profile prof[2];
    msc_result r;
    if (msc_correspond(meshes, 2, &p, 1, threads, NULL, prof, &r, NULL, &err)) {
        fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
        return 1;
    }
    double t0 = bench_now_s();
    for (int k = 0; k < 2; k++) {
        free(prof[k].fields); /* as mscd has them: profiles from its cache */
        prof[k].fields = NULL;
        if (msc_profile_add_fields(&meshes[k], &prof[k], &err)) {
            fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
            return 1;
        }
    }
    double t_fields = bench_now_s() - t0;
    spectra sp2 = {meshes, basis, {{0}}};
    t0 = bench_now_s();
    for (int k = 0; k < 2; k++)
        if (spectrum_one(&sp2, k, &err)) {
            fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
            return 1;
        }
    double t_spec = bench_now_s() - t0;
    msc_spectrum *s = sp2.s;
    for (int k = 0; k < 2; k++)
        msc_spectrum_free(&s[k]);
    t0 = bench_now_s();
    if (msc_parallel_for(2, threads, spectrum_one, &sp2, 0, NULL, &err)) {
        fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
        return 1;
    }
    double t_both = bench_now_s() - t0;
    int *out = malloc((size_t)meshes[0].nv * sizeof *out);
    int *ext = malloc((size_t)meshes[0].nv * sizeof *ext);
    if (!out || !ext)
        return 1;
    t0 = bench_now_s();
    if (msc_vertex_map(&meshes[0], &prof[0], &meshes[1], &prof[1], r.dense, NULL, NULL,
                       threads, ext, &err)) {
        fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
        return 1;
    }
    double t_ext = bench_now_s() - t0;
    t0 = bench_now_s();
    if (msc_vertex_map(&meshes[0], &prof[0], &meshes[1], &prof[1], r.dense, &s[0], &s[1],
                       threads, out, &err)) {
        fprintf(stderr, "bench_vertex_map: %s\n", err.msg);
        return 1;
    }
    double t_all = bench_now_s() - t0;
    printf("vertex map 0 -> 1, %d and %d vertices, basis %d, %d threads: sample fields %.2f s, "
           "spectra %.2f s one after the other, %.2f s at once (once per shape), "
           "extension %.2f s, ZoomOut %.2f s; first map with kept spectra and fields "
           "%.2f s (without reading them back), with kept spectra %.2f s, with none "
           "%.2f s; error / max geodesic: refined %.4f, extension %.4f\n",
           meshes[0].nv, meshes[1].nv, s[0].k < s[1].k ? s[0].k : s[1].k, threads, t_fields, t_spec, t_both, t_ext,
           t_all - t_ext, t_all, t_fields + t_all, t_fields + t_all + t_both,
           error_of(&meshes[1], &prof[1], out), error_of(&meshes[1], &prof[1], ext));
    free(out);
    free(ext);
    for (int k = 0; k < 2; k++) {
        msc_spectrum_free(&s[k]);
        msc_profile_free(&prof[k]);
    }
    msc_result_free(&r);
    msc_synth_free(&c);
    return 0;
}

int main(void)
{
    /* the sizes of real scans: the 20K of the first-fetch target, humans of
     * 12.5K, animals of 7K (each with its default basis, msc_vmap_basis) */
    const int sizes[] = {20000, 12500, 7200};
    int nv = bench_env_int("BENCH_VERTICES", 0);
    int basis = bench_env_int("BENCH_BASIS", 0);
    int threads = bench_env_int("BENCH_THREADS", 2);
    msc_blas_single_thread(); /* as mscd does */
    for (int i = 0; i < (nv ? 1 : 3); i++)
        if (bench_size(nv ? nv : sizes[i], basis, threads))
            return 1;
    return 0;
}
