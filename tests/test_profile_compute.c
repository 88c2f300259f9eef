/* Tests of stage 1, the profile's computation (core/profile/profile_compute.c):
 * farthest-point sampling checked step by step against brute force with the same geodesic solver, the start
 * vertex against the exact average geodesic distance, the geodesic matrix and
 * fields against independent solves, and every refused input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "msc/geodesic.h"
#include "msc/mesh.h"
#include "msc/profile.h"
#include "synth/shapes.h"

/* An nx x ny grid of spacing h in the plane z = 0, its vertices jittered in
 * the plane by up to jitter*h (fixed seed) so that distances have no ties;
 * extra unreferenced vertices are appended after the grid. */
static msc_mesh grid(int nx, int ny, double h, double jitter, int extra)
{
    msc_mesh m = {.nv = nx * ny + extra, .nf = 2 * (nx - 1) * (ny - 1)};
    m.xyz = calloc((size_t)m.nv * 3, sizeof *m.xyz);
    m.tri = malloc((size_t)m.nf * 3 * sizeof *m.tri);
    unsigned seed = 12345;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double *p = m.xyz + 3 * (j * nx + i);
            seed = seed * 1103515245u + 12345u;
            double u = ((seed >> 8) & 0xffff) / 65535.0 - 0.5;
            seed = seed * 1103515245u + 12345u;
            double v = ((seed >> 8) & 0xffff) / 65535.0 - 0.5;
            p[0] = (i + jitter * u) * h;
            p[1] = (j + jitter * v) * h;
        }
    for (int e = 0; e < extra; e++)
        m.xyz[3 * (nx * ny + e)] = -100.0 * (e + 1);
    int *t = m.tri;
    for (int j = 0; j + 1 < ny; j++)
        for (int i = 0; i + 1 < nx; i++) {
            int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
            *t++ = a; *t++ = b; *t++ = d;
            *t++ = a; *t++ = d; *t++ = c;
        }
    return m;
}

static msc_geodesic *solver(const msc_mesh *m, msc_geodesic_method g)
{
    msc_err err = {0};
    msc_geodesic *s = msc_geodesic_new(m, g, &err);
    if (!s)
        fail_msg("geodesic: %s", err.msg);
    return s;
}

/* dist: nv doubles from vertex src. */
static void field(msc_geodesic *s, int src, double *dist)
{
    msc_err err = {0};
    if (msc_geodesic_distances(s, &src, 1, dist, &err))
        fail_msg("geodesic: %s", err.msg);
}

static void compute(const msc_mesh *m, int n_ext, int n_samples,
                    msc_geodesic_method g, int keep, msc_profile *P)
{
    msc_profile_params pp = {.n_ext = n_ext, .n_samples = n_samples,
                             .geodesic = g, .keep_fields = keep};
    msc_err err = {0};
    int rc = msc_profile_compute(m, &pp, P, &err);
    if (rc)
        fail_msg("profile: %s", err.msg);
}

/* Each sample j >= 1 is the vertex farthest (lowest id on ties) from
 * samples 0..j-1, among vertices not yet sampled and with finite distance;
 * geo and fields agree with independent solves; max_geodesic lies between
 * the largest distance in the sample fields and the mesh's diameter. */
static void check_profile_brute(const msc_mesh *m, msc_geodesic_method g,
                                int n_ext, int n)
{
    msc_profile P;
    compute(m, n_ext, n, g, 1, &P);
    assert_int_equal(P.nv, m->nv);
    assert_int_equal(P.nf, m->nf);
    assert_int_equal(P.n_samples, n);
    int nv = m->nv;
    msc_geodesic *s = solver(m, g);
    double *F = malloc((size_t)n * nv * sizeof *F);
    double *minf = malloc((size_t)nv * sizeof *minf);
    for (int v = 0; v < nv; v++)
        minf[v] = INFINITY;
    double maxf = 0;
    for (int j = 0; j < n; j++) {
        if (j > 0) {
            int best = -1;
            for (int v = 0; v < nv; v++) {
                int taken = 0;
                for (int i = 0; i < j; i++)
                    taken |= P.samples[i] == v;
                if (!taken && isfinite(minf[v]) &&
                    (best < 0 || minf[v] > minf[best]))
                    best = v;
            }
            assert_int_equal(P.samples[j], best);
        }
        double *f = F + (size_t)j * nv;
        field(s, P.samples[j], f);
        for (int v = 0; v < nv; v++) {
            if (f[v] < minf[v])
                minf[v] = f[v];
            if (isfinite(f[v]) && f[v] > maxf)
                maxf = f[v];
        }
    }
    assert_true(P.max_geodesic >= maxf);
    double diam = 0, *d = malloc((size_t)nv * sizeof *d);
    for (int v = 0; v < nv; v++) {
        field(s, v, d);
        for (int w = 0; w < nv; w++)
            if (isfinite(d[w]) && d[w] > diam)
                diam = d[w];
    }
    assert_true(P.max_geodesic <= diam);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double dij = F[(size_t)i * nv + P.samples[j]];
            double dji = F[(size_t)j * nv + P.samples[i]];
            double want = i == j ? 0 : (dij + dji) / 2 / P.max_geodesic;
            assert_true(P.geo[i * n + j] == want);
        }
    for (size_t k = 0; k < (size_t)n * nv; k++)
        assert_true(P.fields[k] == (float)(F[k] / P.max_geodesic));
    free(d);
    free(minf);
    free(F);
    msc_geodesic_free(s);
    msc_profile_free(&P);
}

static void test_fps_brute_dijkstra(void **state)
{
    (void)state;
    msc_mesh m = grid(11, 8, 1.0, 0.3, 0);
    check_profile_brute(&m, MSC_GEODESIC_DIJKSTRA, 4, 20);
    msc_mesh_free(&m);
}

static void test_fps_brute_fmm(void **state)
{
    (void)state;
    msc_mesh m = grid(11, 8, 1.0, 0.3, 0);
    check_profile_brute(&m, MSC_GEODESIC_FMM, 6, 30);
    msc_mesh_free(&m);
}

/* The start vertex approximates the maximum of the average geodesic
 * distance: on a jittered rectangle it must be a vertex whose exact average
 * is within 3% of the best (the corners). */
static void test_start_vertex(void **state)
{
    (void)state;
    msc_mesh m = grid(15, 10, 1.0, 0.3, 0);
    msc_profile P;
    compute(&m, 4, 8, MSC_GEODESIC_FMM, 0, &P);
    msc_geodesic *s = solver(&m, MSC_GEODESIC_FMM);
    double *d = malloc((size_t)m.nv * sizeof *d), best = 0, mine = 0;
    for (int v = 0; v < m.nv; v++) {
        field(s, v, d);
        double sum = 0;
        for (int w = 0; w < m.nv; w++)
            sum += d[w];
        if (sum > best)
            best = sum;
        if (v == P.samples[0])
            mine = sum;
    }
    printf("start vertex %d: average distance %.4f of the best %.4f\n",
           P.samples[0], mine / m.nv, best / m.nv);
    assert_true(mine >= 0.97 * best);
    free(d);
    msc_geodesic_free(s);
    msc_profile_free(&P);
    msc_mesh_free(&m);
}

/* On a long strip the first two extremities are its two ends, and they are
 * (nearly) the diameter apart, so geo[0][1] is close to 1. */
static void test_strip_ends(void **state)
{
    (void)state;
    msc_mesh m = grid(40, 4, 1.0, 0.2, 0);
    msc_profile P;
    compute(&m, 2, 10, MSC_GEODESIC_FMM, 0, &P);
    double x0 = m.xyz[3 * P.samples[0]], x1 = m.xyz[3 * P.samples[1]];
    assert_true(fmin(x0, x1) < 1.5);
    assert_true(fmax(x0, x1) > 37.5);
    assert_true(P.geo[1] > 0.97 && P.geo[1] <= 1.0);
    for (int i = 0; i < 100; i++)
        assert_true(P.geo[i] >= 0 && P.geo[i] <= 1.0);
    msc_profile_free(&P);
    msc_mesh_free(&m);
}

/* Vertices that no triangle uses are never sampled, their field entries are
 * INFINITY, and they do not count towards the vertices available. */
static void test_unreferenced(void **state)
{
    (void)state;
    msc_mesh m = grid(4, 3, 1.0, 0.2, 2); /* 12 used vertices + 2 unused */
    msc_profile P;
    compute(&m, 3, 12, MSC_GEODESIC_DIJKSTRA, 1, &P);
    for (int i = 0; i < 12; i++) {
        assert_true(P.samples[i] < 12);
        assert_true(isinf(P.fields[i * m.nv + 12]));
        assert_true(isinf(P.fields[i * m.nv + 13]));
    }
    msc_profile_free(&P);

    msc_profile_params pp = {.n_ext = 3, .n_samples = 13};
    msc_err err = {0};
    assert_int_equal(msc_profile_compute(&m, &pp, &P, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "only 12 vertices"));
    assert_null(P.samples);
    msc_mesh_free(&m);
}

static void expect_refused(const msc_mesh *m, int n_ext, int n, int g,
                           const char *needle)
{
    msc_profile_params pp = {.n_ext = n_ext, .n_samples = n,
                             .geodesic = (msc_geodesic_method)g};
    msc_profile P;
    msc_err err = {0};
    assert_int_not_equal(msc_profile_compute(m, &pp, &P, &err), MSC_OK);
    if (!strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
    assert_null(P.samples);
    assert_null(P.geo);
}

static void test_refusals(void **state)
{
    (void)state;
    msc_mesh m = grid(5, 5, 1.0, 0.2, 0);
    expect_refused(&m, 1, 10, 0, "n_ext (N) = 1");
    expect_refused(&m, MSC_MAX_EXT + 1, 20, 0, "n_ext (N) = 11");
    expect_refused(&m, 6, 5, 0, "n_samples (N-hat) = 5");
    expect_refused(&m, 6, MSC_MAX_SAMPLES + 1, 0, "n_samples (N-hat) = 2001");
    expect_refused(&m, 6, 26, 0, "only 25 vertices");
    expect_refused(&m, 6, 10, 7, "unknown geodesic method 7");
    msc_mesh empty = {0};
    expect_refused(&empty, 6, 10, 0, "empty mesh");
    msc_mesh_free(&m);
}

/* The profile is a function of the mesh and parameters alone: computed
 * twice it is identical, fields included, and n_samples equal to all the
 * vertices samples each once. The area is the rectangle's. */
static void test_deterministic_and_complete(void **state)
{
    (void)state;
    msc_mesh m = grid(6, 5, 0.5, 0.0, 0);
    msc_profile A, B;
    compute(&m, 5, 30, MSC_GEODESIC_FMM, 1, &A);
    compute(&m, 5, 30, MSC_GEODESIC_FMM, 1, &B);
    assert_memory_equal(A.samples, B.samples, 30 * sizeof *A.samples);
    assert_memory_equal(A.geo, B.geo, 900 * sizeof *A.geo);
    assert_memory_equal(A.fields, B.fields, 30 * 30 * sizeof *A.fields);
    assert_true(A.max_geodesic == B.max_geodesic);
    int seen[30] = {0};
    for (int i = 0; i < 30; i++)
        seen[A.samples[i]]++;
    for (int v = 0; v < 30; v++)
        assert_int_equal(seen[v], 1);
    assert_true(fabs(A.area - 2.5 * 2.0) < 1e-12);
    msc_profile_free(&A);
    msc_profile_free(&B);
    msc_mesh_free(&m);
}

/* On a unit sphere the normalizer is half a great circle (pi), the area
 * 4 pi, and the first two samples (start and first extremity) are nearly
 * antipodal. The sphere of 10242 vertices also gives, for the record and
 * never asserted, the profile time of a shape of the evaluation's size at
 * the default N = 6, N-hat = 50. */
static void test_sphere(void **state)
{
    (void)state;
    msc_mesh m;
    assert_int_equal(shapes_icosphere(32, 1.0, &m), 0);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    msc_profile P;
    compute(&m, 6, 50, MSC_GEODESIC_FMM, 0, &P);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("profile of a %d-vertex sphere, N = 6, N-hat = 50: %.1f ms\n",
           m.nv, (t1.tv_sec - t0.tv_sec) * 1e3 +
                     (t1.tv_nsec - t0.tv_nsec) * 1e-6);
    printf("max geodesic %.5f (pi = %.5f), area %.5f (4 pi = %.5f)\n",
           P.max_geodesic, M_PI, P.area, 4 * M_PI);
    assert_true(fabs(P.max_geodesic - M_PI) < 0.01 * M_PI);
    assert_true(fabs(P.area - 4 * M_PI) < 0.01 * 4 * M_PI);
    assert_true(P.geo[1] > 0.98);
    /* 50 well-spread samples on the unit sphere: no two are closer than
     * half the spacing of an even cover (each owns ~4 pi / 50 of area) */
    double close = 1;
    for (int i = 0; i < 50; i++)
        for (int j = i + 1; j < 50; j++)
            close = fmin(close, P.geo[i * 50 + j]);
    assert_true(close * M_PI > 0.5 * sqrt(4 * M_PI / 50));
    msc_profile_free(&P);
    msc_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fps_brute_dijkstra),
        cmocka_unit_test(test_fps_brute_fmm),
        cmocka_unit_test(test_start_vertex),
        cmocka_unit_test(test_strip_ends),
        cmocka_unit_test(test_unreferenced),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_deterministic_and_complete),
        cmocka_unit_test(test_sphere),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
