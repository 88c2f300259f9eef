/* The orientation check (msc/orientation.h) on real profiles: a creature
 * against itself and against its exact mirror image, a copy with some faces'
 * winding reversed, and a surface that cannot be oriented. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/orientation.h"
#include "msc/pipeline.h"
#include "synth/synth.h"

/* Dense enough that the nearest-sample stand-in for the true map (sample
 * spacing about 0.05 of the diameter) keeps its error small. */
#define NS 200

static msc_synth_collection creature(double asymmetry)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.n_shapes = 1;
    sp.target_vertices = 2500;
    sp.asymmetry = asymmetry;
    msc_synth_collection c;
    msc_err err = {0};
    if (msc_synth_generate(&sp, &c, &err))
        fail_msg("synth: %s", err.msg);
    return c;
}

static void profile(const msc_mesh *m, msc_profile *p)
{
    msc_profile_params pp = {.n_ext = 5, .n_samples = NS,
                             .geodesic = MSC_GEODESIC_FMM};
    msc_err err = {0};
    if (msc_profile_compute(m, &pp, p, &err))
        fail_msg("profile: %s", err.msg);
}

/* A copy of m: mirrored in x (with every triangle's winding reversed, so
 * it stays outward), and/or with every third triangle reversed. */
static msc_mesh copy(const msc_mesh *m, int mirror, int scramble)
{
    msc_mesh o = {.nv = m->nv, .nf = m->nf};
    o.xyz = malloc((size_t)m->nv * 3 * sizeof *o.xyz);
    o.tri = malloc((size_t)m->nf * 3 * sizeof *o.tri);
    assert_non_null(o.xyz);
    assert_non_null(o.tri);
    memcpy(o.xyz, m->xyz, (size_t)m->nv * 3 * sizeof *o.xyz);
    memcpy(o.tri, m->tri, (size_t)m->nf * 3 * sizeof *o.tri);
    for (int v = 0; mirror && v < m->nv; v++)
        o.xyz[3 * v] = -o.xyz[3 * v];
    for (int f = 0; f < m->nf; f++)
        if ((mirror != 0) != (scramble && f % 3 == 0)) {
            int t = o.tri[3 * f + 1];
            o.tri[3 * f + 1] = o.tri[3 * f + 2];
            o.tri[3 * f + 2] = t;
        }
    return o;
}

static void free_mesh(msc_mesh *m)
{
    free(m->xyz);
    free(m->tri);
}

/* Sample i of a -> the sample of b nearest in space (b overlaps a). */
static void nearest_map(const msc_mesh *ma, const msc_profile *a,
                        const msc_mesh *mb, const msc_profile *b, int *map)
{
    for (int i = 0; i < a->n_samples; i++) {
        const double *p = ma->xyz + 3 * a->samples[i];
        double best = INFINITY;
        for (int j = 0; j < b->n_samples; j++) {
            const double *q = mb->xyz + 3 * b->samples[j];
            double d = (p[0] - q[0]) * (p[0] - q[0]) +
                       (p[1] - q[1]) * (p[1] - q[1]) +
                       (p[2] - q[2]) * (p[2] - q[2]);
            if (d < best) {
                best = d;
                map[i] = j;
            }
        }
    }
}

/* The identity map scores 1 against the shape itself; against the mirror
 * image the same vertex map (left hand to the mirrored left hand, which
 * lies where the right hand was) reverses orientation and scores <= .1,
 * while the map to the nearest point in space (left to left) scores >= .9. */
static void test_mirror_image(void **state)
{
    (void)state;
    msc_synth_collection c = creature(0);
    const msc_mesh *m = &c.shape[0].mesh;
    msc_mesh mir = copy(m, 1, 0);
    msc_profile a, b;
    profile(m, &a);
    profile(&mir, &b);
    assert_true(a.oriented && b.oriented);
    /* geodesics do not see a mirror: same samples */
    assert_memory_equal(a.samples, b.samples, NS * sizeof(int));
    int ident[NS], near[NS];
    for (int i = 0; i < NS; i++)
        ident[i] = i;
    nearest_map(m, &a, &mir, &b, near);
    double self = msc_orientation_score(&a, &a, ident);
    double flipped = msc_orientation_score(&a, &b, ident);
    double truth = msc_orientation_score(&a, &b, near);
    print_message("self %.3f, mirrored vertex map %.3f, nearest-point map "
                  "%.3f\n", self, flipped, truth);
    assert_true(self == 1.0);
    assert_true(flipped <= 0.1);
    assert_true(truth >= 0.9);
    msc_profile_free(&a);
    msc_profile_free(&b);
    free_mesh(&mir);
    msc_synth_free(&c);
}

/* Reversing the winding of some faces changes nothing: the profile (its
 * gradients included) is byte-identical to the consistent mesh's. */
static void test_scrambled_winding(void **state)
{
    (void)state;
    msc_synth_collection c = creature(0.1);
    msc_mesh scr = copy(&c.shape[0].mesh, 0, 1);
    msc_profile a, b;
    profile(&c.shape[0].mesh, &a);
    profile(&scr, &b);
    unsigned char *ba, *bb;
    size_t la, lb;
    msc_err err = {0};
    assert_int_equal(msc_profile_serialize(&a, &ba, &la, &err), MSC_OK);
    assert_int_equal(msc_profile_serialize(&b, &bb, &lb, &err), MSC_OK);
    assert_int_equal(la, lb);
    assert_memory_equal(ba, bb, la);
    assert_true(a.oriented);
    free(ba);
    free(bb);
    msc_profile_free(&a);
    msc_profile_free(&b);
    free_mesh(&scr);
    msc_synth_free(&c);
}

/* A Moebius strip of rows x n vertices, half a turn, ends glued reversed. */
static msc_mesh moebius(int n, int rows)
{
    msc_mesh m = {.nv = n * rows, .nf = 2 * n * (rows - 1)};
    m.xyz = malloc((size_t)m.nv * 3 * sizeof *m.xyz);
    m.tri = malloc((size_t)m.nf * 3 * sizeof *m.tri);
    assert_non_null(m.xyz);
    assert_non_null(m.tri);
    const double pi = acos(-1.0);
    for (int i = 0; i < n; i++)
        for (int r = 0; r < rows; r++) {
            double t = 2 * pi * i / n, s = (double)r / (rows - 1) - 0.5;
            double *p = m.xyz + 3 * (r * n + i);
            p[0] = (2 + s * cos(t / 2)) * cos(t);
            p[1] = (2 + s * cos(t / 2)) * sin(t);
            p[2] = s * sin(t / 2);
        }
    int f = 0;
    for (int i = 0; i < n; i++)
        for (int r = 0; r + 1 < rows; r++) {
            int a = r * n + i, b = (r + 1) * n + i, c, d;
            if (i + 1 < n) {
                c = (r + 1) * n + i + 1;
                d = r * n + i + 1;
            } else { /* the half turn: row r meets row rows-1-r */
                c = (rows - 2 - r) * n;
                d = (rows - 1 - r) * n;
            }
            const int q[6] = {a, b, c, a, c, d};
            memcpy(m.tri + 3 * f, q, sizeof q);
            f += 2;
        }
    return m;
}

/* A non-orientable surface: the profile says so, the check is off for its
 * pairs (score NAN), and a result carries that: no score, no flip flag. */
static void test_non_orientable(void **state)
{
    (void)state;
    msc_mesh mb[2] = {moebius(120, 5), moebius(120, 5)};
    for (int v = 0; v < mb[1].nv; v++)
        mb[1].xyz[3 * v + 2] *= 1.01; /* a second pose, nearly the same */
    msc_params p;
    msc_params_default(&p);
    p.n_samples = 40;
    msc_profile prof[2];
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_correspond(mb, 2, &p, 0, 1, NULL, prof, &r, NULL,
                                    &err), MSC_OK);
    assert_false(prof[0].oriented);
    assert_false(prof[1].oriented);
    assert_false(msc_orientation_usable(&prof[0], &prof[1]));
    assert_true(isnan(r.pair_orient[0]));
    assert_false(r.flip_suspect[0]);
    assert_true(isfinite(r.D));
    msc_result_free(&r);
    for (int k = 0; k < 2; k++) {
        msc_profile_free(&prof[k]);
        free_mesh(&mb[k]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mirror_image),
        cmocka_unit_test(test_scrambled_winding),
        cmocka_unit_test(test_non_orientable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
