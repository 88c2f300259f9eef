/* Shot-noise spikes (core/mesh/mesh_spikes.h): found where they are, not on
 * clean or non-uniform meshes, and kept out of a profile's samples. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh_spikes.h"
#include "msc/profile.h"
#include "synth/shapes.h"

static int count(const unsigned char *f, int n)
{
    int c = 0;
    for (int i = 0; i < n; i++)
        c += f[i];
    return c;
}

/* Clean meshes, uniform and not: no spike. */
static void test_clean_meshes(void **state)
{
    (void)state;
    msc_mesh m;
    msc_err err = {0};
    assert_int_equal(shapes_icosphere(16, 1.0, &m), 0);
    unsigned char *s = malloc((size_t)m.nv);
    assert_int_equal(msc_mesh_spikes(&m, s, &err), MSC_OK);
    assert_int_equal(count(s, m.nv), 0);
    free(s);
    msc_mesh_free(&m);
    assert_int_equal(shapes_warped_sphere(16, 1.0, 5, &m), 0);
    s = malloc((size_t)m.nv);
    assert_int_equal(msc_mesh_spikes(&m, s, &err), MSC_OK);
    assert_int_equal(count(s, m.nv), 0);
    free(s);
    msc_mesh_free(&m);
}

/* Every 97th vertex of a sphere pulled out along its normal by 10 mean edge
 * lengths: exactly those are spikes, and none of them becomes a sample. */
static void test_spiky_sphere(void **state)
{
    (void)state;
    msc_mesh m;
    msc_err err = {0};
    assert_int_equal(shapes_icosphere(16, 1.0, &m), 0);
    double e = msc_mesh_mean_edge(&m);
    for (int v = 0; v < m.nv; v += 97)
        for (int k = 0; k < 3; k++)
            m.xyz[3 * v + k] *= 1 + 10 * e;
    unsigned char *s = malloc((size_t)m.nv);
    assert_int_equal(msc_mesh_spikes(&m, s, &err), MSC_OK);
    for (int v = 0; v < m.nv; v++)
        assert_int_equal(s[v], v % 97 == 0);
    msc_profile_params pp = {.n_ext = 6, .n_samples = 60,
                             .geodesic = MSC_GEODESIC_FMM};
    msc_profile p;
    assert_int_equal(msc_profile_compute(&m, &pp, &p, &err), MSC_OK);
    for (int i = 0; i < p.n_samples; i++)
        assert_int_not_equal(p.samples[i] % 97, 0);
    /* the normalizer is the sphere's own diameter (pi), not a spike's */
    assert_true(fabs(p.max_geodesic - M_PI) < 0.05 * M_PI);
    msc_profile_free(&p);
    free(s);
    msc_mesh_free(&m);
}

static void test_guards(void **state)
{
    (void)state;
    unsigned char s[1];
    msc_err err = {0};
    assert_int_equal(msc_mesh_spikes(NULL, s, &err), MSC_EINPUT);
    msc_mesh empty = {0};
    assert_int_equal(msc_mesh_spikes(&empty, s, &err), MSC_EINPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_meshes),
        cmocka_unit_test(test_spiky_sphere),
        cmocka_unit_test(test_guards),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
