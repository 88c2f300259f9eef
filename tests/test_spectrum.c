/* The Laplace-Beltrami eigenbasis (msc/spectrum.h) against the sphere's
 * known spectrum: on a unit-area sphere (r^2 = 1 / 4 pi) the eigenvalues
 * are 4 pi l (l + 1) with multiplicity 2 l + 1 (0; 8 pi x 3; 24 pi x 5;
 * 48 pi x 7), the eigenfunctions M-orthonormal. Also: vertices no triangle
 * uses get 0 and change nothing else, scale does not matter, bad input is
 * refused, and the bits are the same on a second run. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/spectrum.h"

#define K 16

/* An icosahedron subdivided `levels` times, projected onto the sphere of
 * radius r; extra unused vertices appended at the end. */
static void icosphere(int levels, double r, int extra, msc_mesh *m)
{
    static const double t = 1.6180339887498949;
    static const double iv[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                     {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                     {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    static const int it[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                  {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                  {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                  {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    int nf = 20, nv = 12;
    for (int l = 0; l < levels; l++) {
        nv += 3 * nf / 2;
        nf *= 4;
    }
    m->xyz = malloc((size_t)(nv + extra) * 3 * sizeof *m->xyz);
    m->tri = malloc((size_t)nf * 3 * sizeof *m->tri);
    assert_non_null(m->xyz);
    assert_non_null(m->tri);
    memcpy(m->xyz, iv, sizeof iv);
    memcpy(m->tri, it, sizeof it);
    m->nv = 12;
    m->nf = 20;
    for (int l = 0; l < levels; l++) {
        /* edge midpoints, numbered from base in order of first use */
        int *key = malloc((size_t)m->nf * 3 * 2 * sizeof *key), nkey = 0, base = m->nv;
        int *tri = malloc((size_t)m->nf * 12 * sizeof *tri);
        assert_non_null(key);
        assert_non_null(tri);
        for (int f = 0; f < m->nf; f++) {
            int mid[3];
            for (int c = 0; c < 3; c++) {
                int a = m->tri[3 * f + c], b = m->tri[3 * f + (c + 1) % 3];
                int lo = a < b ? a : b, hi = a < b ? b : a, found = -1;
                for (int q = 0; q < nkey && found < 0; q++)
                    if (key[2 * q] == lo && key[2 * q + 1] == hi)
                        found = base + q;
                if (found < 0) {
                    key[2 * nkey] = lo;
                    key[2 * nkey + 1] = hi;
                    found = m->nv;
                    for (int x = 0; x < 3; x++)
                        m->xyz[3 * m->nv + x] = (m->xyz[3 * a + x] + m->xyz[3 * b + x]) / 2;
                    m->nv++;
                    nkey++;
                }
                mid[c] = found;
            }
            const int *v = m->tri + 3 * f;
            int nt[4][3] = {{v[0], mid[0], mid[2]}, {v[1], mid[1], mid[0]},
                            {v[2], mid[2], mid[1]}, {mid[0], mid[1], mid[2]}};
            memcpy(tri + 12 * f, nt, sizeof nt);
        }
        memcpy(m->tri, tri, (size_t)m->nf * 12 * sizeof *tri);
        m->nf *= 4;
        free(key);
        free(tri);
    }
    for (int v = 0; v < m->nv; v++) {
        double *p = m->xyz + 3 * v, n = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int x = 0; x < 3; x++)
            p[x] *= r / n;
    }
    for (int e = 0; e < extra; e++)
        for (int x = 0; x < 3; x++)
            m->xyz[3 * (m->nv + e) + x] = 5.0 + e;
    m->nv += extra;
}

static void free_mesh(msc_mesh *m)
{
    free(m->xyz);
    free(m->tri);
}

static void test_sphere_spectrum(void **state)
{
    (void)state;
    msc_mesh m;
    icosphere(3, 1.0, 0, &m); /* 642 vertices */
    msc_spectrum s;
    msc_err err = {0};
    assert_int_equal(msc_spectrum_compute(&m, K, &s, &err), MSC_OK);
    assert_int_equal(s.nv, m.nv);
    assert_int_equal(s.k, K);
    const double pi = 3.14159265358979;
    const double want[K] = {0,       8 * pi,  8 * pi,  8 * pi,  24 * pi, 24 * pi,
                            24 * pi, 24 * pi, 24 * pi, 48 * pi, 48 * pi, 48 * pi,
                            48 * pi, 48 * pi, 48 * pi, 48 * pi};
    assert_true(fabs(s.lambda[0]) < 1e-6);
    for (int i = 1; i < K; i++) {
        assert_true(s.lambda[i] >= s.lambda[i - 1]);
        assert_true(fabs(s.lambda[i] - want[i]) < 0.03 * want[i]); /* 2.2% at l = 3 */
    }
    double total = 0;
    for (int v = 0; v < m.nv; v++)
        total += s.mass[v];
    assert_true(fabs(total - 1) < 1e-12);
    for (int i = 0; i < K; i++)
        for (int j = 0; j < K; j++) {
            double dot = 0;
            for (int v = 0; v < m.nv; v++)
                dot += s.mass[v] * s.phi[(size_t)v * K + i] * s.phi[(size_t)v * K + j];
            assert_true(fabs(dot - (i == j)) < 1e-6);
        }
    /* same bits again; the same eigenvalues at another scale */
    msc_spectrum again, big;
    assert_int_equal(msc_spectrum_compute(&m, K, &again, &err), MSC_OK);
    assert_memory_equal(again.phi, s.phi, (size_t)m.nv * K * sizeof *s.phi);
    for (int v = 0; v < m.nv * 3; v++)
        m.xyz[v] *= 1000;
    assert_int_equal(msc_spectrum_compute(&m, K, &big, &err), MSC_OK);
    for (int i = 1; i < K; i++)
        assert_true(fabs(big.lambda[i] - s.lambda[i]) < 1e-6 * s.lambda[i]);
    msc_spectrum_free(&s);
    msc_spectrum_free(&again);
    msc_spectrum_free(&big);
    free_mesh(&m);
}

static void test_unused_vertices(void **state)
{
    (void)state;
    msc_mesh m, plain;
    icosphere(2, 1.0, 3, &m);
    icosphere(2, 1.0, 0, &plain);
    msc_spectrum s, p;
    msc_err err = {0};
    assert_int_equal(msc_spectrum_compute(&m, K, &s, &err), MSC_OK);
    assert_int_equal(msc_spectrum_compute(&plain, K, &p, &err), MSC_OK);
    for (int i = 0; i < K; i++)
        assert_true(fabs(s.lambda[i] - p.lambda[i]) < 1e-9 * (1 + p.lambda[i]));
    for (int v = plain.nv; v < m.nv; v++) {
        assert_true(s.mass[v] == 0);
        for (int i = 0; i < K; i++)
            assert_true(s.phi[(size_t)v * K + i] == 0);
    }
    msc_spectrum_free(&s);
    msc_spectrum_free(&p);
    free_mesh(&m);
    free_mesh(&plain);
}

static void test_bad_input(void **state)
{
    (void)state;
    msc_mesh m;
    icosphere(0, 1.0, 0, &m); /* 12 vertices */
    msc_spectrum s;
    msc_err err = {0};
    assert_int_equal(msc_spectrum_compute(&m, 12, &s, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "used vertices"));
    assert_int_equal(msc_spectrum_compute(&m, 0, &s, &err), MSC_EINPUT);
    for (int v = 0; v < m.nv * 3; v++)
        m.xyz[v] = 0; /* every triangle collapsed */
    assert_int_equal(msc_spectrum_compute(&m, 4, &s, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "positive area"));
    free_mesh(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_spectrum),
        cmocka_unit_test(test_unused_vertices),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
