/* Tests of D_grd (core/metrics.c, Eqs. 7-8) on hand-made profiles whose
 * "meshes" are four vertices on a line, so every expected value is worked out
 * by hand: the identity is error-free, a known swap costs what it should,
 * ground truth through a reference is composed in the right direction, and
 * bad inputs are refused. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/metrics.h"

#define NV 4
#define NS 3
#define NSHAPES 3

/* Reference vertex positions on a unit-length line (the max geodesic). */
static const double X[NV] = {0.0, 1.0 / 6, 3.0 / 6, 1.0};
static const int REF_SAMPLES[NS] = {0, 2, 3};

/* A shape whose vertex v lies at reference point ref_of[v] (NULL: v itself),
 * sampled at the images of REF_SAMPLES; fields are distances on the line. */
static msc_profile shape(const int *ref_of, double max_geodesic, double area)
{
    msc_profile p = {.nv = NV, .nf = 2, .n_ext = 2, .n_samples = NS,
                     .max_geodesic = max_geodesic, .area = area};
    p.samples = malloc(NS * sizeof *p.samples);
    p.geo = calloc(NS * NS, sizeof *p.geo);
    p.fields = malloc(NS * NV * sizeof *p.fields);
    double x[NV];
    for (int v = 0; v < NV; v++)
        x[v] = X[ref_of ? ref_of[v] : v];
    for (int a = 0; a < NS; a++)
        for (int v = 0; v < NV; v++)
            if ((ref_of ? ref_of[v] : v) == REF_SAMPLES[a])
                p.samples[a] = v;
    for (int b = 0; b < NS; b++)
        for (int v = 0; v < NV; v++)
            p.fields[b * NV + v] = (float)fabs(x[p.samples[b]] - x[v]);
    return p;
}

/* Fields are floats: values agree to float precision. */
static void assert_near(double got, double want, double tol)
{
    if (fabs(got - want) > tol)
        fail_msg("got %.9g, want %.9g", got, want);
}

/* A result with every pairwise dense map the identity on sample indices. */
static msc_result identity_result(void)
{
    msc_result r = {.M = NSHAPES, .n_ext = 2, .n_samples = NS};
    r.dense = malloc(3 * NS * sizeof *r.dense);
    for (int p = 0; p < 3; p++)
        for (int a = 0; a < NS; a++)
            r.dense[p * NS + a] = a;
    return r;
}

typedef struct fixture {
    msc_profile prof[NSHAPES];
    const msc_profile *P[NSHAPES];
    msc_result r;
} fixture;

static void setup(fixture *f, const int *ref_of_1)
{
    f->prof[0] = shape(NULL, 1.0, 1.0);
    f->prof[1] = shape(ref_of_1, 2.0, 16.0);
    f->prof[2] = shape(NULL, 1.0, 4.0);
    for (int k = 0; k < NSHAPES; k++)
        f->P[k] = &f->prof[k];
    f->r = identity_result();
}

static void teardown(fixture *f)
{
    for (int k = 0; k < NSHAPES; k++)
        msc_profile_free(&f->prof[k]);
    free(f->r.dense);
}

static void dgrd(fixture *f, const msc_ground_truth *gt, double *d,
                 double *da, double *pair)
{
    msc_err err = {0};
    if (msc_metric_dgrd(&f->r, f->P, gt, d, da, pair, &err))
        fail_msg("dgrd: %s", err.msg);
}

static void test_identity_is_zero(void **state)
{
    (void)state;
    fixture f;
    setup(&f, NULL);
    double d = -1, da = -1, pair[3] = {-1, -1, -1};
    dgrd(&f, NULL, &d, &da, pair);
    assert_true(d == 0 && da == 0);
    for (int p = 0; p < 3; p++)
        assert_true(pair[p] == 0);
    teardown(&f);
}

/* Pair (0,1) swaps samples 0 and 1 (vertices 0 and 2, 3/6 apart): two of
 * its three samples are 0.5 off, so its D_grd is 1/3 and the mean over the
 * three pairs is 1/9. Shape 1 has max geodesic 2 and area 16, so the area
 * normalization scales its errors by 2/4: 1/18. */
static void expect_swap(fixture *f, const msc_ground_truth *gt)
{
    f->r.dense[0] = 1;
    f->r.dense[1] = 0;
    double d, da, pair[3];
    dgrd(f, gt, &d, &da, pair);
    assert_near(pair[0], 1.0 / 3, 1e-7);
    assert_true(pair[1] == 0 && pair[2] == 0);
    assert_near(d, 1.0 / 9, 1e-7);
    assert_near(da, 1.0 / 18, 1e-7);
    /* the same swap on pair (1,2) lands on shape 2 (max geodesic 1, area 4) */
    f->r.dense[0] = 0;
    f->r.dense[1] = 1;
    f->r.dense[2 * NS + 0] = 1;
    f->r.dense[2 * NS + 1] = 0;
    dgrd(f, gt, &d, &da, pair);
    assert_near(pair[2], 1.0 / 3, 1e-7);
    assert_near(d, 1.0 / 9, 1e-7);
    assert_near(da, 1.0 / 3 * 0.5 / 3, 1e-7);
}

static void test_known_swap(void **state)
{
    (void)state;
    fixture f;
    setup(&f, NULL);
    expect_swap(&f, NULL);
    teardown(&f);
}

/* Shape 1 lists its vertices in reverse (vertex v at reference point 3-v):
 * with that ground truth the identity on samples is again exact, and the
 * swaps cost the same; without it the identity looks wrong. */
static void test_reference_ground_truth(void **state)
{
    (void)state;
    static const int rev[NV] = {3, 2, 1, 0};
    fixture f;
    setup(&f, rev);
    msc_ground_truth gt[NSHAPES] = {{0}, {rev, rev, NV}, {0}};
    double d, da;
    dgrd(&f, gt, &d, &da, NULL);
    assert_true(d == 0);
    dgrd(&f, NULL, &d, &da, NULL);
    assert_true(d > 0.1);
    expect_swap(&f, gt);
    teardown(&f);
}

static void expect_refused(fixture *f, const msc_ground_truth *gt,
                           const char *needle)
{
    double d;
    msc_err err = {0};
    assert_int_equal(msc_metric_dgrd(&f->r, f->P, gt, &d, NULL, NULL, &err),
                     MSC_EINPUT);
    if (!strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
}

static void test_refusals(void **state)
{
    (void)state;
    static const int bad_to[NV] = {0, 1, 2, 9};
    static const int bad_from[NV] = {0, 1, 2, -1};
    static const int ok[NV] = {0, 1, 2, 3};
    fixture f;
    setup(&f, NULL);
    msc_ground_truth gt[NSHAPES] = {{bad_to, ok, NV}, {0}, {0}};
    expect_refused(&f, gt, "to reference point 9");
    gt[0] = (msc_ground_truth){ok, ok, NV};
    gt[1] = (msc_ground_truth){ok, bad_from, NV};
    expect_refused(&f, gt, "gives vertex -1");
    gt[1] = (msc_ground_truth){ok, NULL, NV};
    expect_refused(&f, gt, "both to_ref and from_ref");

    f.r.dense[4] = NS;
    expect_refused(&f, NULL, "maps sample 1 to 3");
    f.r.dense[4] = 1;

    /* the true image of a sample is a vertex no triangle uses */
    f.prof[2].fields[0 * NV + 0] = INFINITY;
    expect_refused(&f, NULL, "no triangle uses");
    f.prof[2].fields[0] = 0;

    float *fl = f.prof[1].fields;
    f.prof[1].fields = NULL;
    expect_refused(&f, NULL, "keep_fields");
    f.prof[1].fields = fl;

    f.r.n_samples = 2;
    expect_refused(&f, NULL, "not of the result's 2 samples");
    f.r.n_samples = NS;
    f.r.M = 1;
    expect_refused(&f, NULL, "empty result");
    teardown(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identity_is_zero),
        cmocka_unit_test(test_known_swap),
        cmocka_unit_test(test_reference_ground_truth),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
