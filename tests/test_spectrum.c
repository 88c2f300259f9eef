/* The Laplace-Beltrami eigenbasis (msc/spectrum.h) against the sphere's
 * known spectrum: on a unit-area sphere (r^2 = 1 / 4 pi) the eigenvalues
 * are 4 pi l (l + 1) with multiplicity 2 l + 1 (0; 8 pi x 3; 24 pi x 5;
 * 48 pi x 7), the eigenfunctions M-orthonormal; on a bumpy sphere against
 * a dense generalized eigensolver (LAPACK dsygv) of the cotangent Laplacian
 * built here again, eigenvectors with their sign. Also: vertices no
 * triangle uses get 0 and change nothing else, scale does not matter, bad
 * input is refused, and the bits are the same on a second run and with two
 * threads computing at once. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <lapack.h>
#include <math.h>
#include <pthread.h>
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

/* Each vertex of m moved along its ray by a smooth bump: no symmetry
 * left, so every eigenvalue is simple. */
static void bump(msc_mesh *m)
{
    for (int v = 0; v < m->nv; v++) {
        double *p = m->xyz + 3 * v;
        double f = 1 + 0.15 * sin(3 * p[0] + 1) * cos(2 * p[1] + 0.7) +
                   0.1 * (p[2] + 0.3) * (p[2] + 0.3);
        for (int x = 0; x < 3; x++)
            p[x] *= f;
    }
}

static double cot_at(const double *a, const double *b, const double *o)
{
    double u[3], w[3];
    for (int i = 0; i < 3; i++) {
        u[i] = a[i] - o[i];
        w[i] = b[i] - o[i];
    }
    double c[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                   u[0] * w[1] - u[1] * w[0]};
    return (u[0] * w[0] + u[1] * w[1] + u[2] * w[2]) /
           sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

static void test_dense_reference(void **state)
{
    (void)state;
    enum { KD = 40 };
    msc_mesh m;
    icosphere(2, 1.0, 0, &m); /* 162 vertices */
    bump(&m);
    const int n = m.nv;
    double *A = calloc((size_t)n * n, sizeof *A), *B = calloc((size_t)n * n, sizeof *B);
    double *ev = malloc((size_t)n * sizeof *ev), *work = malloc((size_t)66 * n * sizeof *work);
    assert_non_null(A);
    assert_non_null(B);
    assert_non_null(ev);
    assert_non_null(work);
    double total = 0;
    for (int f = 0; f < m.nf; f++) {
        const double *a = m.xyz + 3 * m.tri[3 * f], *b = m.xyz + 3 * m.tri[3 * f + 1],
                     *c = m.xyz + 3 * m.tri[3 * f + 2];
        double u[3], w[3];
        for (int i = 0; i < 3; i++) {
            u[i] = b[i] - a[i];
            w[i] = c[i] - a[i];
        }
        double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        double area = 0.5 * sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        total += area;
        for (int k = 0; k < 3; k++) {
            int i = m.tri[3 * f + k], j = m.tri[3 * f + (k + 1) % 3], l = m.tri[3 * f + (k + 2) % 3];
            double cw = 0.5 * cot_at(m.xyz + 3 * i, m.xyz + 3 * j, m.xyz + 3 * l);
            A[i + (size_t)j * n] -= cw;
            A[j + (size_t)i * n] -= cw;
            A[i + (size_t)i * n] += cw;
            A[j + (size_t)j * n] += cw;
            B[i + (size_t)i * n] += area / 3;
        }
    }
    for (int i = 0; i < n; i++)
        B[i + (size_t)i * n] /= total;
    int itype = 1, lwork = 66 * n, info;
    LAPACK_dsygv(&itype, "V", "U", &n, A, &n, B, &n, ev, work, &lwork, &info);
    assert_int_equal(info, 0);
    msc_spectrum s;
    msc_err err = {0};
    assert_int_equal(msc_spectrum_compute(&m, KD, &s, &err), MSC_OK);
    assert_true(fabs(s.lambda[0]) < 1e-9);
    for (int i = 1; i < KD; i++) {
        assert_true(ev[i] > ev[i - 1] * (1 + 1e-4)); /* simple */
        assert_true(fabs(s.lambda[i] - ev[i]) < 1e-9 * ev[i]);
        /* the reference's sign made the solver's: largest entry positive */
        const double *ref = A + (size_t)i * n;
        int at = 0;
        for (int v = 1; v < n; v++)
            if (fabs(ref[v]) > fabs(ref[at]))
                at = v;
        double sign = ref[at] > 0 ? 1 : -1;
        for (int v = 0; v < n; v++)
            assert_true(fabs(s.phi[(size_t)v * KD + i] - sign * ref[v]) < 1e-7);
    }
    msc_spectrum_free(&s);
    free(A);
    free(B);
    free(ev);
    free(work);
    free_mesh(&m);
}

typedef struct spectrum_job {
    const msc_mesh *m;
    msc_spectrum s;
    int rc;
} spectrum_job;

static void *spectrum_main(void *arg)
{
    spectrum_job *j = arg;
    msc_err err;
    j->rc = msc_spectrum_compute(j->m, 60, &j->s, &err);
    return NULL;
}

/* Two spectra computed at once on two threads: the same bits as alone. */
static void test_threads(void **state)
{
    (void)state;
    msc_mesh m;
    icosphere(4, 1.0, 0, &m); /* 2562 vertices */
    bump(&m);
    spectrum_job j[3] = {{&m, {0}, -1}, {&m, {0}, -1}, {&m, {0}, -1}};
    spectrum_main(&j[0]);
    pthread_t th[2];
    for (int t = 0; t < 2; t++)
        assert_int_equal(pthread_create(&th[t], NULL, spectrum_main, &j[t + 1]), 0);
    for (int t = 0; t < 2; t++)
        assert_int_equal(pthread_join(th[t], NULL), 0);
    for (int t = 0; t < 3; t++) {
        assert_int_equal(j[t].rc, MSC_OK);
        assert_memory_equal(j[t].s.lambda, j[0].s.lambda, 60 * sizeof(double));
        assert_memory_equal(j[t].s.phi, j[0].s.phi, (size_t)m.nv * 60 * sizeof(double));
    }
    for (int t = 0; t < 3; t++)
        msc_spectrum_free(&j[t].s);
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
        cmocka_unit_test(test_dense_reference),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_unused_vertices),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
