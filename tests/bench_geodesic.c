/* Per-source geodesic time and mean relative error against great-circle
 * distances at about 12.5K vertices, uniform and non-uniform spheres, for
 * fast marching (circular and K&S planar updates) and Dijkstra on edges;
 * also the time on a synthetic humanoid of the same size (no exact
 * distances there), in file order and with its vertices shuffled.
 * Single-threaded; prints figures, asserts nothing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fmm_planar.h"
#include "profile/geodesic_impl.h"
#include "msc/geodesic.h"
#include "msc/mesh.h"
#include "synth/shapes.h"
#include "synth/synth.h"

#define NSRC 20
#define FREQ 35 /* 12252 vertices */

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Against great circles on a sphere of radius r; NAN if r == 0. */
static double mean_rel_error(const msc_mesh *m, double r, int s,
                             const double *d)
{
    if (r == 0.0)
        return NAN;
    const double *p = m->xyz + 3 * s;
    double sum = 0.0;
    int n = 0;
    for (int v = 0; v < m->nv; v++) {
        const double *q = m->xyz + 3 * v;
        double c = (p[0] * q[0] + p[1] * q[1] + p[2] * q[2]) / (r * r);
        double exact = r * acos(fmax(-1.0, fmin(1.0, c)));
        if (exact > 0.0) {
            sum += fabs(d[v] - exact) / exact;
            n++;
        }
    }
    return n ? sum / n : 0.0;
}

static void bench(const char *shape, const msc_mesh *m, double r)
{
    static const struct {
        const char *name;
        msc_geodesic_method method;
        geo_update update;
    } cases[] = {
        {"fmm", MSC_GEODESIC_FMM, NULL},
        {"fmm-planar (K&S)", MSC_GEODESIC_FMM, geo_planar_update},
        {"dijkstra", MSC_GEODESIC_DIJKSTRA, NULL},
    };
    double *d = malloc((size_t)m->nv * sizeof *d);
    if (!d)
        return;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        msc_err err = {0};
        double t0 = now();
        msc_geodesic *g = msc_geodesic_new(m, cases[k].method, &err);
        double t1 = now();
        if (!g) {
            printf("%s: %s\n", shape, err.msg);
            break;
        }
        geo_fmm_set_update(g, cases[k].update);
        double march = 0.0, fastest = INFINITY, error = 0.0;
        for (int i = 0; i < NSRC; i++) {
            int s = (int)((long long)(2 * i + 1) * m->nv / (2 * NSRC));
            double a = now();
            msc_geodesic_distances(g, &s, 1, d, &err);
            double t = now() - a;
            march += t;
            fastest = fmin(fastest, t);
            error += mean_rel_error(m, r, s, d);
        }
        char what[64] = "no exact distances";
        if (!isnan(error))
            snprintf(what, sizeof what, "mean relative error %.3f%%",
                     100.0 * error / NSRC);
        printf("%-18s %5d vertices  %-16s setup %5.1f ms  %5.2f ms/source "
               "(fastest %4.2f)  %s\n", shape, m->nv, cases[k].name,
               1e3 * (t1 - t0), 1e3 * march / NSRC, 1e3 * fastest, what);
        msc_geodesic_free(g);
    }
    free(d);
}

int main(void)
{
    msc_mesh m;
    printf("geodesics, single-threaded, mean over %d sources (and the fastest "
           "one: a shared machine adds noise)\n", NSRC);
    if (shapes_icosphere(FREQ, 1.0, &m) == 0) {
        bench("icosphere", &m, 1.0);
        msc_mesh_free(&m);
    }
    if (shapes_warped_sphere(FREQ, 1.0, 7, &m) == 0) {
        bench("warped sphere", &m, 1.0);
        msc_mesh_free(&m);
    }
    for (int shuffle = 0; shuffle < 2; shuffle++) {
        msc_synth_params p;
        msc_synth_collection c;
        msc_err err = {0};
        msc_synth_params_default(&p);
        p.n_shapes = 1;
        p.target_vertices = 12500;
        p.shuffle = shuffle;
        if (msc_synth_generate(&p, &c, &err) != MSC_OK) {
            printf("humanoid: %s\n", err.msg);
            break;
        }
        bench(shuffle ? "humanoid, shuffled" : "humanoid", &c.shape[0].mesh,
              0.0);
        msc_synth_free(&c);
    }
    return 0;
}
