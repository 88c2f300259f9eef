/* Tests of core/geodesic*.c: fast marching and Dijkstra against analytic
 * distances (great circles on spheres, straight lines on flat sheets, paths
 * through the pinch of a non-manifold mesh), Dijkstra against brute force,
 * degenerate and non-manifold input, reuse, determinism and every refused
 * input. The error tables are printed; the bounds asserted are the issue's
 * (mean relative error of fast marching at most 1%). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmm_planar.h"
#include "profile/geodesic_impl.h"
#include "msc/geodesic.h"
#include "msc/mesh.h"
#include "synth/shapes.h"
#include "synth/synth_rng.h"

#define NSRC 5

/* Exact distances from vertex s: the great circle on a sphere of radius r
 * centred at the origin (r > 0), or the straight line (r == 0). */
static void analytic(const msc_mesh *m, int s, double r, double *out)
{
    const double *p = m->xyz + 3 * s;
    for (int v = 0; v < m->nv; v++) {
        const double *q = m->xyz + 3 * v;
        double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
        if (r > 0.0) {
            double c = (p[0] * q[0] + p[1] * q[1] + p[2] * q[2]) / (r * r);
            out[v] = r * acos(fmax(-1.0, fmin(1.0, c)));
        } else {
            out[v] = sqrt(dx * dx + dy * dy + dz * dz);
        }
    }
}

/* Mean of |d - exact| / exact over the vertices with mask[v] (all if NULL)
 * and exact > 0, i.e. every vertex but the sources. */
static double mean_rel_error(const double *d, const double *exact, int nv,
                             const unsigned char *mask)
{
    double sum = 0.0;
    int n = 0;
    for (int v = 0; v < nv; v++)
        if ((!mask || mask[v]) && exact[v] > 0.0) {
            sum += fabs(d[v] - exact[v]) / exact[v];
            n++;
        }
    assert_true(n > 0);
    return sum / n;
}

typedef struct method_case {
    const char *name;
    msc_geodesic_method method;
    geo_update update;
} method_case;

static const method_case methods[3] = {
    {"fmm", MSC_GEODESIC_FMM, NULL},
    {"fmm-planar (K&S)", MSC_GEODESIC_FMM, geo_planar_update},
    {"dijkstra", MSC_GEODESIC_DIJKSTRA, NULL},
};

static msc_geodesic *solver(const msc_mesh *m, const method_case *mc)
{
    msc_err err = {0};
    msc_geodesic *g = msc_geodesic_new(m, mc->method, &err);
    if (!g)
        fail_msg("msc_geodesic_new: %s", err.msg);
    geo_fmm_set_update(g, mc->update);
    return g;
}

static void solve(msc_geodesic *g, const int *src, int nsrc, double *d)
{
    msc_err err = {0};
    assert_int_equal(msc_geodesic_distances(g, src, nsrc, d, &err), MSC_OK);
}

/* Mean relative error of each method over the sources, checked finite;
 * err[3] gets fmm, fmm-planar, dijkstra. */
static void errors_over_sources(const char *shape, const msc_mesh *m, double r,
                                const int *src, int nsrc,
                                const unsigned char *mask, double err[3])
{
    double *d = malloc((size_t)m->nv * sizeof *d);
    double *exact = malloc((size_t)m->nv * sizeof *exact);
    assert_non_null(d);
    assert_non_null(exact);
    for (int k = 0; k < 3; k++) {
        msc_geodesic *g = solver(m, &methods[k]);
        err[k] = 0.0;
        for (int i = 0; i < nsrc; i++) {
            solve(g, &src[i], 1, d);
            for (int v = 0; v < m->nv; v++)
                assert_true(isfinite(d[v]) && d[v] >= 0.0);
            assert_true(d[src[i]] == 0.0);
            analytic(m, src[i], r, exact);
            err[k] += mean_rel_error(d, exact, m->nv, mask) / nsrc;
        }
        msc_geodesic_free(g);
    }
    printf("  %-22s %6d vertices: mean relative error fmm %.3f%%, "
           "fmm-planar (K&S) %.3f%%, dijkstra %.3f%%\n",
           shape, m->nv, 100 * err[0], 100 * err[1], 100 * err[2]);
    free(d);
    free(exact);
}

/* The bound, fast marching (either update) within 1%, on the mean
 * over the sources; Dijkstra is reported, and as edge paths zig-zag it is
 * more than dijkstra_min. */
static void check_accuracy(const char *shape, const msc_mesh *m, double r,
                           const int *src, const unsigned char *mask,
                           double dijkstra_min)
{
    double err[3];
    errors_over_sources(shape, m, r, src, NSRC, mask, err);
    assert_true(err[0] <= 0.01);
    assert_true(err[1] <= 0.01);
    assert_true(err[2] > dijkstra_min);
    assert_true(err[2] > 2.0 * err[0]);
}

static void spread_sources(int nv, int *src, int nsrc)
{
    for (int i = 0; i < nsrc; i++)
        src[i] = (int)((long long)(2 * i + 1) * nv / (2 * nsrc));
}

static void test_names(void **state)
{
    (void)state;
    msc_geodesic_method m;
    assert_int_equal(msc_geodesic_parse("fmm", &m), 0);
    assert_int_equal(m, MSC_GEODESIC_FMM);
    assert_int_equal(msc_geodesic_parse("dijkstra", &m), 0);
    assert_int_equal(m, MSC_GEODESIC_DIJKSTRA);
    assert_int_equal(msc_geodesic_parse("heat", &m), -1);
    assert_int_equal(msc_geodesic_parse(NULL, &m), -1);
    assert_string_equal(msc_geodesic_name(MSC_GEODESIC_FMM), "fmm");
    assert_string_equal(msc_geodesic_name(MSC_GEODESIC_DIJKSTRA), "dijkstra");
}

static void test_sphere(void **state)
{
    (void)state;
    msc_mesh m;
    double r = 2.5;
    int src[NSRC];
    assert_int_equal(shapes_icosphere(32, r, &m), 0);
    assert_int_equal(m.nv, 10242);
    assert_int_equal(m.nf, 20480);
    /* a closed manifold: every edge has a triangle on each side */
    msc_err e = {0};
    msc_geodesic *g = msc_geodesic_new(&m, MSC_GEODESIC_FMM, &e);
    assert_non_null(g);
    for (int i = 0; i < 3 * m.nf; i++)
        assert_true(g->tri_across[i] >= 0);
    msc_geodesic_free(g);
    spread_sources(m.nv, src, NSRC);
    check_accuracy("icosphere", &m, r, src, NULL, 0.02);
    msc_mesh_free(&m);
}

static void test_warped_sphere(void **state)
{
    (void)state;
    msc_mesh m;
    double r = 1.5;
    assert_int_equal(shapes_warped_sphere(32, r, 7, &m), 0);
    /* the sources include the two poles: the finest and coarsest parts */
    int src[NSRC], top = 0, bottom = 0;
    for (int v = 0; v < m.nv; v++) {
        if (m.xyz[3 * v + 2] > m.xyz[3 * top + 2])
            top = v;
        if (m.xyz[3 * v + 2] < m.xyz[3 * bottom + 2])
            bottom = v;
    }
    spread_sources(m.nv, src, NSRC);
    src[0] = top;
    src[1] = bottom;
    /* it is non-uniform: edge lengths spread over orders of magnitude and
     * many corners are obtuse; unfolding splits nearly all of them */
    msc_err e = {0};
    msc_geodesic *g = msc_geodesic_new(&m, MSC_GEODESIC_FMM, &e);
    assert_non_null(g);
    int obtuse, unfolded;
    geo_fmm_stats(g, &obtuse, &unfolded);
    msc_geodesic_free(g);
    double lmin = INFINITY, lmax = 0.0;
    for (int f = 0; f < m.nf; f++)
        for (int k = 0; k < 3; k++) {
            const double *p = m.xyz + 3 * m.tri[3 * f + k];
            const double *q = m.xyz + 3 * m.tri[3 * f + (k + 1) % 3];
            double l = sqrt((p[0] - q[0]) * (p[0] - q[0]) +
                            (p[1] - q[1]) * (p[1] - q[1]) +
                            (p[2] - q[2]) * (p[2] - q[2]));
            lmin = fmin(lmin, l);
            lmax = fmax(lmax, l);
        }
    printf("  warped sphere: edges %.2g..%.2g, %d of %d triangles have an "
           "obtuse corner, %d unfolded\n", lmin, lmax, obtuse, m.nf, unfolded);
    assert_true(lmax > 50.0 * lmin);
    assert_true(obtuse > m.nf / 10);
    assert_true(unfolded > obtuse * 9 / 10);
    check_accuracy("warped sphere", &m, r, src, NULL, 0.02);
    msc_mesh_free(&m);
}

static void test_grid(void **state)
{
    (void)state;
    msc_mesh m;
    int n = 100;
    assert_int_equal(shapes_grid(n, 3.0, 0.3, 11, &m), 0);
    /* centre, a corner, the middle of a side and two points between */
    int src[NSRC] = {50 + 50 * (n + 1), 0, 50, 20 + 70 * (n + 1),
                     83 + 31 * (n + 1)};
    check_accuracy("jittered grid", &m, 0.0, src, NULL, 0.02);
    msc_mesh_free(&m);
}

/* Every apex of this sheet is obtuse (127 degrees): the planar update relies
 * on unfolding here, and all corners off the boundary must unfold. */
static void test_obtuse_sheet(void **state)
{
    (void)state;
    msc_mesh m;
    int nx = 40, ny = 160;
    double dx = 0.04, dy = 0.01;
    assert_int_equal(shapes_brick_grid(nx, ny, dx, dy, &m), 0);
    unsigned char *inner = malloc((size_t)m.nv);
    assert_non_null(inner);
    for (int v = 0; v < m.nv; v++)
        inner[v] = m.xyz[3 * v] >= 0.5 * dx && m.xyz[3 * v] <= nx * dx;
    int src[NSRC] = {20 + 80 * (nx + 1), 5 + 10 * (nx + 1),
                     33 + 151 * (nx + 1), 1 + 1 * (nx + 1), 38 + 3 * (nx + 1)};
    msc_err e = {0};
    msc_geodesic *g = msc_geodesic_new(&m, MSC_GEODESIC_FMM, &e);
    assert_non_null(g);
    int obtuse, unfolded;
    geo_fmm_stats(g, &obtuse, &unfolded);
    msc_geodesic_free(g);
    assert_int_equal(obtuse, m.nf);
    assert_true(unfolded >= m.nf - 2 * nx - 2 * ny);
    /* edges zig-zag badly across the rows */
    check_accuracy("obtuse sheet", &m, 0.0, src, inner, 0.2);
    free(inner);
    msc_mesh_free(&m);
}

/* Dijkstra equals Floyd-Warshall on the edge graph of a small jittered grid,
 * and fast marching is never longer than Dijkstra (every update is at most
 * an edge update) nor shorter than the straight line by more than 1%. */
static void test_dijkstra_brute_force(void **state)
{
    (void)state;
    msc_mesh m;
    assert_int_equal(shapes_grid(6, 1.0, 0.3, 5, &m), 0);
    int nv = m.nv;
    double *w = malloc((size_t)nv * nv * sizeof *w);
    double *d = malloc((size_t)nv * sizeof *d);
    double *f = malloc((size_t)nv * sizeof *f);
    double *exact = malloc((size_t)nv * sizeof *exact);
    assert_true(w && d && f && exact);
    for (int i = 0; i < nv * nv; i++)
        w[i] = i % (nv + 1) == 0 ? 0.0 : INFINITY;
    for (int t = 0; t < m.nf; t++)
        for (int k = 0; k < 3; k++) {
            int a = m.tri[3 * t + k], b = m.tri[3 * t + (k + 1) % 3];
            const double *p = m.xyz + 3 * a, *q = m.xyz + 3 * b;
            double l = hypot(p[0] - q[0], p[1] - q[1]);
            w[a * nv + b] = w[b * nv + a] = l;
        }
    for (int k = 0; k < nv; k++)
        for (int i = 0; i < nv; i++)
            for (int j = 0; j < nv; j++)
                if (w[i * nv + k] + w[k * nv + j] < w[i * nv + j])
                    w[i * nv + j] = w[i * nv + k] + w[k * nv + j];
    msc_geodesic *gd = solver(&m, &methods[2]);
    msc_geodesic *gf = solver(&m, &methods[0]);
    for (int s = 0; s < nv; s++) {
        solve(gd, &s, 1, d);
        solve(gf, &s, 1, f);
        analytic(&m, s, 0.0, exact);
        for (int v = 0; v < nv; v++) {
            assert_float_equal(d[v], w[s * nv + v], 1e-12);
            assert_true(f[v] <= d[v] * (1.0 + 1e-12));
            assert_true(f[v] >= exact[v] * 0.99);
        }
    }
    msc_geodesic_free(gd);
    msc_geodesic_free(gf);
    free(w);
    free(d);
    free(f);
    free(exact);
    msc_mesh_free(&m);
}

/* Several sources: the distance to the nearest. Dijkstra's field is exactly
 * the minimum of its single-source fields; fast marching's is within 1% of
 * the minimum of the great-circle distances. */
static void test_multi_source(void **state)
{
    (void)state;
    msc_mesh m;
    double r = 1.0;
    assert_int_equal(shapes_icosphere(20, r, &m), 0);
    int src[3] = {17, 1500, 3333};
    double *d = malloc((size_t)m.nv * sizeof *d);
    double *one = malloc((size_t)m.nv * sizeof *one);
    double *best = malloc((size_t)m.nv * sizeof *best);
    double *exact = malloc((size_t)m.nv * sizeof *exact);
    assert_true(d && one && best && exact);
    msc_geodesic *gd = solver(&m, &methods[2]);
    solve(gd, src, 3, d);
    for (int v = 0; v < m.nv; v++)
        best[v] = INFINITY;
    for (int i = 0; i < 3; i++) {
        solve(gd, &src[i], 1, one);
        for (int v = 0; v < m.nv; v++)
            best[v] = fmin(best[v], one[v]);
    }
    for (int v = 0; v < m.nv; v++)
        assert_float_equal(d[v], best[v], 1e-12);
    msc_geodesic_free(gd);

    for (int v = 0; v < m.nv; v++)
        best[v] = INFINITY;
    for (int i = 0; i < 3; i++) {
        analytic(&m, src[i], r, exact);
        for (int v = 0; v < m.nv; v++)
            best[v] = fmin(best[v], exact[v]);
    }
    msc_geodesic *gf = solver(&m, &methods[0]);
    solve(gf, src, 3, d);
    for (int i = 0; i < 3; i++)
        assert_true(d[src[i]] == 0.0);
    double e = mean_rel_error(d, best, m.nv, NULL);
    printf("  3 sources on a sphere: fmm mean relative error %.3f%%\n",
           100 * e);
    assert_true(e <= 0.01);
    msc_geodesic_free(gf);
    free(d);
    free(one);
    free(best);
    free(exact);
    msc_mesh_free(&m);
}

/* Two flat sheets at right angles that share only one vertex (whose fan is
 * two separate fans): the way from one to the other is through that vertex. */
static void test_pinched_vertex(void **state)
{
    (void)state;
    msc_mesh a, b;
    int n = 60;
    assert_int_equal(shapes_grid(n, 1.0, 0.2, 3, &a), 0);
    assert_int_equal(shapes_grid(n, 1.0, 0.2, 4, &b), 0);
    int per = a.nv, pinch = n + n * (n + 1); /* corner (1, 1) of sheet a */
    msc_mesh m = {.nv = 2 * per - 1, .nf = 2 * a.nf};
    m.xyz = malloc((size_t)m.nv * 3 * sizeof *m.xyz);
    m.tri = malloc((size_t)m.nf * 3 * sizeof *m.tri);
    assert_true(m.xyz && m.tri);
    memcpy(m.xyz, a.xyz, (size_t)per * 3 * sizeof *m.xyz);
    memcpy(m.tri, a.tri, (size_t)a.nf * 3 * sizeof *m.tri);
    /* sheet b: vertex (u, v) at (1 + v, 1, u), its corner 0 is the pinch */
    for (int i = 1; i < per; i++) {
        double *p = m.xyz + 3 * (per + i - 1);
        p[0] = 1.0 + b.xyz[3 * i + 1];
        p[1] = 1.0;
        p[2] = b.xyz[3 * i];
    }
    for (int i = 0; i < 3 * b.nf; i++)
        m.tri[3 * a.nf + i] = b.tri[i] == 0 ? pinch : per + b.tri[i] - 1;
    double *d = malloc((size_t)m.nv * sizeof *d);
    double *exact = malloc((size_t)m.nv * sizeof *exact);
    unsigned char *on_b = malloc((size_t)m.nv);
    assert_true(d && exact && on_b);
    int s = 17 + 23 * (n + 1);
    const double *P = m.xyz + 3 * pinch, *S = m.xyz + 3 * s;
    double sp = hypot(P[0] - S[0], P[1] - S[1]);
    for (int v = 0; v < m.nv; v++) {
        const double *q = m.xyz + 3 * v;
        on_b[v] = v >= per;
        exact[v] = on_b[v] ? sp + sqrt((q[0] - P[0]) * (q[0] - P[0]) +
                                       (q[2] - P[2]) * (q[2] - P[2]))
                           : hypot(q[0] - S[0], q[1] - S[1]);
    }
    for (int k = 0; k < 3; k++) {
        msc_geodesic *g = solver(&m, &methods[k]);
        solve(g, &s, 1, d);
        for (int v = 0; v < m.nv; v++)
            assert_true(isfinite(d[v]));
        double e = mean_rel_error(d, exact, m.nv, on_b);
        printf("  pinched vertex, far sheet: %s mean relative error %.3f%%\n",
               methods[k].name, 100 * e);
        if (k < 2)
            assert_true(e <= 0.01);
        msc_geodesic_free(g);
    }
    free(d);
    free(exact);
    free(on_b);
    msc_mesh_free(&a);
    msc_mesh_free(&b);
    msc_mesh_free(&m);
}

/* A grid with junk added: zero-area triangles along its straight boundary,
 * a triangle of three vertices at one position, a triangle with a repeated
 * index, an unreferenced vertex and a separate triangle. The grid keeps
 * its accuracy, the junk gets the obvious values, nothing is NaN. */
static void test_degenerate_input(void **state)
{
    (void)state;
    msc_mesh g0;
    int n = 40;
    assert_int_equal(shapes_grid(n, 1.0, 0.3, 9, &g0), 0);
    int base = g0.nv, centre = n / 2 + (n / 2) * (n + 1);
    int dup1 = base, dup2 = base + 1, spur = base + 2, lone = base + 3;
    int far0 = base + 4;
    msc_mesh m = {.nv = base + 7, .nf = g0.nf + n / 2 + 4};
    m.xyz = malloc((size_t)m.nv * 3 * sizeof *m.xyz);
    m.tri = malloc((size_t)m.nf * 3 * sizeof *m.tri);
    assert_true(m.xyz && m.tri);
    memcpy(m.xyz, g0.xyz, (size_t)base * 3 * sizeof *m.xyz);
    memcpy(m.tri, g0.tri, (size_t)g0.nf * 3 * sizeof *m.tri);
    const double extra[7][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0},
                                {9, 9, 9}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}};
    for (int i = 0; i < 7; i++)
        memcpy(m.xyz + 3 * (base + i), extra[i], sizeof extra[i]);
    memcpy(m.xyz + 3 * dup1, m.xyz + 3 * centre, 3 * sizeof *m.xyz);
    memcpy(m.xyz + 3 * dup2, m.xyz + 3 * centre, 3 * sizeof *m.xyz);
    memcpy(m.xyz + 3 * spur, m.xyz + 3 * centre, 3 * sizeof *m.xyz);
    m.xyz[3 * spur + 2] = 0.25;
    int *t = m.tri + 3 * g0.nf;
    for (int i = 0; i + 2 <= n; i += 2) { /* collinear: on the edge y = 0 */
        *t++ = i, *t++ = i + 1, *t++ = i + 2;
    }
    int junk[4][3] = {{centre, dup1, dup2}, {centre, centre, spur},
                      {far0, far0 + 1, far0 + 2}, {dup1, dup2, dup2}};
    memcpy(t, junk, sizeof junk);
    double *d = malloc((size_t)m.nv * sizeof *d);
    double *clean = malloc((size_t)m.nv * sizeof *clean);
    double *exact = malloc((size_t)m.nv * sizeof *exact);
    assert_true(d && clean && exact);
    int s = 7 + 9 * (n + 1);
    analytic(&g0, s, 0.0, exact);
    for (int k = 0; k < 3; k++) {
        msc_geodesic *gc = solver(&g0, &methods[k]);
        solve(gc, &s, 1, clean);
        msc_geodesic_free(gc);
        msc_geodesic *g = solver(&m, &methods[k]);
        solve(g, &s, 1, d);
        for (int v = 0; v < m.nv; v++)
            assert_false(isnan(d[v]));
        for (int v = 0; v < base; v++)
            assert_true(isfinite(d[v]));
        assert_true(d[dup1] == d[centre]);
        assert_true(d[dup2] == d[centre]);
        assert_true(d[spur] == d[centre] + 0.25);
        assert_true(isinf(d[lone]) && d[lone] > 0);
        for (int i = 0; i < 3; i++)
            assert_true(isinf(d[far0 + i]));
        double e = mean_rel_error(d, exact, base, NULL);
        double ec = mean_rel_error(clean, exact, base, NULL);
        printf("  grid with junk: %s mean relative error %.3f%% (%.3f%% "
               "without the junk)\n", methods[k].name, 100 * e, 100 * ec);
        assert_true(fabs(e - ec) < 0.001); /* the junk changes nothing much */
        /* from the separate triangle only that triangle is reached */
        solve(g, &far0, 1, d);
        assert_float_equal(d[far0 + 1], 1.0, 1e-12);
        assert_float_equal(d[far0 + 2], 1.0, 1e-12);
        for (int v = 0; v < base; v++)
            assert_true(isinf(d[v]));
        /* a source referenced by no triangle reaches nothing else */
        solve(g, &lone, 1, d);
        assert_true(d[lone] == 0.0);
        for (int v = 0; v < m.nv; v++)
            assert_true(v == lone || isinf(d[v]));
        msc_geodesic_free(g);
    }
    free(d);
    free(clean);
    free(exact);
    msc_mesh_free(&g0);
    msc_mesh_free(&m);
}

/* Random triangle soups (repeated indices, coincident and collinear points,
 * edges shared by many triangles): never NaN, fast marching reaches exactly
 * what Dijkstra reaches and is never longer. */
static void test_triangle_soup(void **state)
{
    (void)state;
    uint64_t seed = 99;
    for (int round = 0; round < 200; round++) {
        msc_mesh m = {.nv = 5 + round % 40, .nf = 1 + round % 70};
        m.xyz = malloc((size_t)m.nv * 3 * sizeof *m.xyz);
        m.tri = malloc((size_t)m.nf * 3 * sizeof *m.tri);
        double *d = malloc((size_t)m.nv * sizeof *d);
        double *f = malloc((size_t)m.nv * sizeof *f);
        assert_true(m.xyz && m.tri && d && f);
        for (int i = 0; i < 3 * m.nv; i++) /* mostly a coarse lattice: ties */
            m.xyz[i] = round % 3 ? (double)(synth_rng_next(&seed) % 4)
                                 : synth_rng_uniform(&seed);
        for (int i = 0; i < 3 * m.nf; i++)
            m.tri[i] = (int)(synth_rng_next(&seed) % (uint64_t)m.nv);
        msc_geodesic *gd = solver(&m, &methods[2]);
        msc_geodesic *gf = solver(&m, &methods[(round / 2) % 2]);
        int s[2] = {round % m.nv, (7 * round) % m.nv};
        int ns = 1 + round % 2;
        solve(gd, s, ns, d);
        solve(gf, s, ns, f);
        assert_true(f[s[0]] == 0.0 && f[s[ns - 1]] == 0.0);
        for (int v = 0; v < m.nv; v++) {
            assert_false(isnan(f[v]));
            assert_int_equal(isinf(f[v]) != 0, isinf(d[v]) != 0);
            if (isinf(d[v]))
                continue;
            assert_true(f[v] <= d[v] * (1.0 + 1e-12));
            assert_true(f[v] >= 0.0);
        }
        msc_geodesic_free(gd);
        msc_geodesic_free(gf);
        free(d);
        free(f);
        msc_mesh_free(&m);
    }
}

/* One solver serves many sources with the same bits as a fresh one. */
static void test_reuse_is_deterministic(void **state)
{
    (void)state;
    msc_mesh m;
    assert_int_equal(shapes_warped_sphere(12, 1.0, 3, &m), 0);
    size_t bytes = (size_t)m.nv * sizeof(double);
    double *a = malloc(bytes), *b = malloc(bytes), *c = malloc(bytes);
    assert_true(a && b && c);
    for (int k = 0; k < 3; k += 2) {
        int s1 = 5, s2[2] = {100, 900};
        msc_geodesic *g = solver(&m, &methods[k]);
        solve(g, &s1, 1, a);
        solve(g, s2, 2, b);
        solve(g, &s1, 1, b);
        msc_geodesic *h = solver(&m, &methods[k]);
        solve(h, &s1, 1, c);
        assert_memory_equal(a, b, bytes);
        assert_memory_equal(a, c, bytes);
        msc_geodesic_free(g);
        msc_geodesic_free(h);
    }
    free(a);
    free(b);
    free(c);
    msc_mesh_free(&m);
}

static void test_refused_input(void **state)
{
    (void)state;
    msc_mesh m;
    msc_err err = {0};
    assert_int_equal(shapes_grid(3, 1.0, 0.0, 1, &m), 0);
    assert_null(msc_geodesic_new(NULL, MSC_GEODESIC_FMM, &err));
    assert_int_equal(err.code, MSC_EINPUT);
    assert_null(msc_geodesic_new(&m, (msc_geodesic_method)7, &err));
    assert_int_equal(err.code, MSC_EINPUT);

    msc_mesh empty = m;
    empty.nf = 0;
    assert_null(msc_geodesic_new(&empty, MSC_GEODESIC_FMM, &err));
    assert_int_equal(err.code, MSC_EINPUT);
    assert_non_null(strstr(err.msg, "0 triangles"));

    m.tri[4] = m.nv;
    assert_null(msc_geodesic_new(&m, MSC_GEODESIC_DIJKSTRA, &err));
    assert_int_equal(err.code, MSC_EINPUT);
    assert_non_null(strstr(err.msg, "triangle 1"));
    m.tri[4] = -1;
    assert_null(msc_geodesic_new(&m, MSC_GEODESIC_FMM, &err));
    assert_int_equal(err.code, MSC_EINPUT);
    m.tri[4] = 1;

    m.xyz[7] = NAN;
    assert_null(msc_geodesic_new(&m, MSC_GEODESIC_FMM, &err));
    assert_int_equal(err.code, MSC_EINPUT);
    assert_non_null(strstr(err.msg, "vertex 2"));
    m.xyz[7] = 1e200; /* its square overflows */
    assert_null(msc_geodesic_new(&m, MSC_GEODESIC_FMM, &err));
    assert_int_equal(err.code, MSC_EINPUT);
    m.xyz[7] = 0.5;

    msc_geodesic *g = msc_geodesic_new(&m, MSC_GEODESIC_FMM, &err);
    assert_non_null(g);
    double d[16];
    int src[2] = {0, 16};
    assert_int_equal(msc_geodesic_distances(g, src, 0, d, &err), MSC_EINPUT);
    assert_int_equal(msc_geodesic_distances(g, NULL, 1, d, &err), MSC_EINPUT);
    assert_int_equal(msc_geodesic_distances(g, src, 2, d, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "vertex 16"));
    src[1] = -1;
    assert_int_equal(msc_geodesic_distances(g, src, 2, d, &err), MSC_EINPUT);
    assert_int_equal(msc_geodesic_distances(g, src, 1, NULL, &err), MSC_EINPUT);
    assert_int_equal(msc_geodesic_distances(NULL, src, 1, d, &err), MSC_EINPUT);
    assert_int_equal(msc_geodesic_distances(g, src, 1, d, &err), MSC_OK);
    msc_geodesic_free(g);
    msc_geodesic_free(NULL);
    msc_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_warped_sphere),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_obtuse_sheet),
        cmocka_unit_test(test_dijkstra_brute_force),
        cmocka_unit_test(test_multi_source),
        cmocka_unit_test(test_pinched_vertex),
        cmocka_unit_test(test_degenerate_input),
        cmocka_unit_test(test_triangle_soup),
        cmocka_unit_test(test_reuse_is_deterministic),
        cmocka_unit_test(test_refused_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
