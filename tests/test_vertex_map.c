/* Per-vertex maps (msc/vertex_map.h) on a synthetic collection with
 * ground truth (same connectivity: vertex v corresponds to vertex v), both
 * directions of every pair: every entry is in range; the geodesic-coordinate
 * extension alone maps the samples as the sample map says and stays below
 * 1.2 times the sample map's error; the ZoomOut refinement (the default)
 * stays below that too and below the extension it starts from, and uses
 * the first eigenfunctions of the larger of two spectra of different
 * sizes; the basis each shape gets by its size. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/geodesic.h"
#include "msc/pipeline.h"
#include "msc/vertex_map.h"
#include "synth/synth.h"

#define M 4
#define SOURCES 150
/* A basis smaller than the collection's (msc_vmap_basis of its size). */
#define SMALL_BASIS 40

/* A copy of s's first k eigenfunctions (k <= s->k). */
static msc_spectrum first_of(const msc_spectrum *s, int k)
{
    msc_spectrum t = {.nv = s->nv, .k = k};
    t.phi = malloc((size_t)s->nv * k * sizeof *t.phi);
    t.mass = malloc((size_t)s->nv * sizeof *t.mass);
    t.lambda = malloc((size_t)k * sizeof *t.lambda);
    assert_true(t.phi && t.mass && t.lambda);
    for (int v = 0; v < s->nv; v++)
        memcpy(t.phi + (size_t)v * k, s->phi + (size_t)v * s->k, (size_t)k * sizeof *t.phi);
    memcpy(t.mass, s->mass, (size_t)s->nv * sizeof *t.mass);
    memcpy(t.lambda, s->lambda, (size_t)k * sizeof *t.lambda);
    return t;
}

/* Mean geodesic distance on mesh l between the true image of vertex v
 * (v itself) and got[v], over SOURCES vertices v spread by index, /
 * max_geodesic; for the samples, over the sample vertices of k mapped by
 * the sample map. */
static double mean_error(const msc_mesh *ml, const msc_profile *pl,
                         const int *from, const int *to, int n)
{
    msc_err err = {0};
    msc_geodesic *g = msc_geodesic_new(ml, MSC_GEODESIC_FMM, &err);
    assert_non_null(g);
    double *d = malloc((size_t)ml->nv * sizeof *d), sum = 0;
    assert_non_null(d);
    for (int i = 0; i < n; i++) {
        int src = from[i];
        assert_int_equal(msc_geodesic_distances(g, &src, 1, d, &err), MSC_OK);
        sum += d[to[i]];
    }
    free(d);
    msc_geodesic_free(g);
    return sum / n / pl->max_geodesic;
}

static void test_synthetic_collection(void **state)
{
    (void)state;
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.n_shapes = M;
    sp.target_vertices = 2500;
    msc_synth_collection c;
    msc_err err = {0};
    assert_int_equal(msc_synth_generate(&sp, &c, &err), MSC_OK);
    assert_true(c.same_connectivity);
    msc_mesh meshes[M];
    for (int k = 0; k < M; k++)
        meshes[k] = c.shape[k].mesh;
    msc_params p;
    msc_params_default(&p);
    msc_profile prof[M];
    msc_result r;
    assert_int_equal(msc_correspond(meshes, M, &p, 1, 2, NULL, prof, &r, NULL,
                                    &err), MSC_OK);
    msc_spectrum spec[M];
    for (int k = 0; k < M; k++)
        assert_int_equal(msc_spectrum_compute(&meshes[k], msc_vmap_basis(0, meshes[k].nv),
                                              &spec[k], &err),
                         MSC_OK);
    int nv = meshes[0].nv, ns = r.n_samples;
    int *out = malloc((size_t)nv * sizeof *out), *dense = malloc((size_t)ns * sizeof *dense);
    int *src = malloc((size_t)nv * sizeof *src), *img = malloc((size_t)nv * sizeof *img);
    assert_non_null(out);
    assert_non_null(dense);
    for (int k = 0; k < M; k++)
        for (int l = 0; l < M; l++) {
            if (k == l)
                continue;
            /* the sample map k -> l, either order of the stored pair */
            const int *d = r.dense + (size_t)msc_pair_index(M, k < l ? k : l, k < l ? l : k) * ns;
            for (int i = 0; i < ns; i++) {
                if (k < l)
                    dense[i] = d[i];
                else
                    dense[d[i]] = i;
            }
            assert_int_equal(msc_vertex_map(&meshes[k], &prof[k], &meshes[l], &prof[l],
                                            dense, NULL, NULL, 2, out, &err), MSC_OK);
            for (int v = 0; v < nv; v++)
                assert_true(out[v] >= 0 && out[v] < meshes[l].nv);
            for (int i = 0; i < ns; i++)
                assert_int_equal(out[prof[k].samples[i]], prof[l].samples[dense[i]]);
            for (int i = 0; i < ns; i++) {
                src[i] = prof[k].samples[i]; /* its true image on l */
                img[i] = prof[l].samples[dense[i]];
            }
            double at_samples = mean_error(&meshes[l], &prof[l], src, img, ns);
            for (int i = 0; i < SOURCES; i++) {
                src[i] = (int)((long long)i * nv / SOURCES);
                img[i] = out[src[i]];
            }
            double extended = mean_error(&meshes[l], &prof[l], src, img, SOURCES);
            assert_int_equal(msc_vertex_map(&meshes[k], &prof[k], &meshes[l], &prof[l],
                                            dense, &spec[k], &spec[l], 2, out, &err), MSC_OK);
            for (int v = 0; v < nv; v++)
                assert_true(out[v] >= 0 && out[v] < meshes[l].nv);
            for (int i = 0; i < SOURCES; i++)
                img[i] = out[src[i]];
            double refined = mean_error(&meshes[l], &prof[l], src, img, SOURCES);
            if (k == 0 && l == 1) {
                /* ZoomOut's functional map sums fixed blocks of vertices
                 * in order: one thread gives the same map as two */
                int *one = malloc((size_t)nv * sizeof *one);
                assert_non_null(one);
                assert_int_equal(msc_vertex_map(&meshes[k], &prof[k], &meshes[l], &prof[l],
                                                dense, &spec[k], &spec[l], 1, one, &err),
                                 MSC_OK);
                assert_memory_equal(one, out, (size_t)nv * sizeof *one);
                /* spectra of two sizes: the larger's first eigenfunctions,
                 * the same map as with those alone */
                msc_spectrum small;
                assert_int_equal(msc_spectrum_compute(&meshes[l], SMALL_BASIS, &small, &err),
                                 MSC_OK);
                msc_spectrum cut = first_of(&spec[k], SMALL_BASIS);
                int *two = malloc((size_t)nv * sizeof *two);
                assert_non_null(two);
                assert_int_equal(msc_vertex_map(&meshes[k], &prof[k], &meshes[l], &prof[l],
                                                dense, &spec[k], &small, 2, one, &err),
                                 MSC_OK);
                assert_int_equal(msc_vertex_map(&meshes[k], &prof[k], &meshes[l], &prof[l],
                                                dense, &cut, &small, 2, two, &err),
                                 MSC_OK);
                assert_memory_equal(one, two, (size_t)nv * sizeof *one);
                assert_memory_not_equal(one, out, (size_t)nv * sizeof *one);
                free(two);
                free(one);
                msc_spectrum_free(&small);
                msc_spectrum_free(&cut);
            }
            print_message("vertex map %d -> %d: error %.4f refined, %.4f extended, %.4f at "
                          "the samples\n", k, l, refined, extended, at_samples);
            assert_true(extended <= 1.2 * at_samples);
            assert_true(refined <= 1.2 * at_samples);
            assert_true(refined <= 0.6 * extended);
        }
    free(out);
    free(dense);
    free(src);
    free(img);
    msc_result_free(&r);
    for (int k = 0; k < M; k++) {
        msc_profile_free(&prof[k]);
        msc_spectrum_free(&spec[k]);
    }
    msc_synth_free(&c);
}

static void test_basis_by_size(void **state)
{
    (void)state;
    assert_int_equal(msc_vmap_basis(0, 5000), MSC_VMAP_SPECTRUM_AUTO_MAX);
    assert_int_equal(msc_vmap_basis(0, 7500), 160);
    assert_int_equal(msc_vmap_basis(0, 7501), 159);
    assert_int_equal(msc_vmap_basis(0, 10000), 120);
    assert_int_equal(msc_vmap_basis(0, 12500), 96);
    assert_int_equal(msc_vmap_basis(0, 20000), MSC_VMAP_SPECTRUM);
    assert_int_equal(msc_vmap_basis(0, 2000000), MSC_VMAP_SPECTRUM);
    assert_int_equal(msc_vmap_basis(0, 0), MSC_VMAP_SPECTRUM_AUTO_MAX);
    assert_int_equal(msc_vmap_basis(45, 5000), 45);
    assert_int_equal(msc_vmap_basis(45, 50000), 45);
}

static void test_guards(void **state)
{
    (void)state;
    msc_err err = {0};
    msc_mesh m = {0};
    msc_profile p = {0};
    int out[1], dense[1] = {0};
    assert_int_equal(msc_vertex_map(NULL, &p, &m, &p, dense, NULL, NULL, 1, out, &err), MSC_EINPUT);
    assert_int_equal(msc_vertex_map(&m, &p, &m, &p, dense, NULL, NULL, 1, out, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "distance fields"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_synthetic_collection),
        cmocka_unit_test(test_basis_by_size),
        cmocka_unit_test(test_guards),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
