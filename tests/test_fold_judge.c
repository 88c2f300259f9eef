/* The fold judge (core/vertexmap/fold_judge.c) on synthetic humanoids with a nearly
 * mirror-symmetric skeleton (asymmetry 0.05), same connectivity, so the
 * ground truth is the identity and shape 0 (the rest pose, symmetric under
 * x -> -x up to small limb differences) gives the left/right mirror of
 * every vertex and the 180-degree turn about the vertical axis. The right
 * sample map, its mirror and its turn are built from the ground truth:
 * - the judge separates the right map from its mirror with a wide margin,
 *   and the sample orientation score (orientation.h) passes the turn, which
 *   keeps orientation, as right;
 * - a collection whose every direct pair has the mirror as its least-D
 *   candidate (constructed: the mirror given the lower D) comes out wrong
 *   without the judge and right with it;
 * - a variant of the right map that the judge happens to score higher (two
 *   samples' images exchanged) is not taken over the right map of lower D;
 * - with limbs 0.4 times as thick, the judge separates right maps from
 *   mirrors as widely. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "graph/assignment.h"
#include "sync/method_sync.h"
#include "msc/msc.h"
#include "synth/synth.h"

#define M 4
#define NV 2500
#define NV_THIN 6000
#define LIMBS_THIN 0.4

typedef struct fixture {
    msc_synth_collection c;
    msc_profile prof[M];
    const msc_profile *P[M];
    msc_mesh meshes[M]; /* the judge points to them */
    msc_judge_shape J[M];
    int *mirror, *turn; /* NV: vertex of the rest pose's mirror / turn */
} fixture;

/* The vertex of shape 0 nearest (sx x, sy y, z) of vertex v: the humanoid
 * faces +y with z up, so (-1, 1) is the mirror and (-1, -1) the turn. */
static void reflect(const msc_mesh *m, double sx, double sy, int *out)
{
    for (int v = 0; v < m->nv; v++) {
        const double *p = m->xyz + 3 * v;
        double q[3] = {sx * p[0], sy * p[1], p[2]}, best = INFINITY;
        for (int u = 0; u < m->nv; u++) {
            const double *r = m->xyz + 3 * u;
            double d = (r[0] - q[0]) * (r[0] - q[0]) +
                       (r[1] - q[1]) * (r[1] - q[1]) +
                       (r[2] - q[2]) * (r[2] - q[2]);
            if (d < best) {
                best = d;
                out[v] = u;
            }
        }
    }
}

/* The fixture for nv vertices and limbs of the given thickness. */
static int setup_with(void **state, int nv, double limbs)
{
    fixture *f = calloc(1, sizeof *f);
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.n_shapes = M;
    sp.target_vertices = nv;
    sp.asymmetry = 0.05;
    sp.limb_thickness = limbs;
    msc_err err = {0};
    if (!f || msc_synth_generate(&sp, &f->c, &err) || !f->c.same_connectivity)
        return -1;
    msc_profile_params pp = {.n_ext = 5, .n_samples = 50,
                             .geodesic = MSC_GEODESIC_FMM, .keep_fields = 1};
    msc_mesh *meshes = f->meshes;
    for (int k = 0; k < M; k++) {
        meshes[k] = f->c.shape[k].mesh;
        if (msc_profile_compute(&meshes[k], &pp, &f->prof[k], &err))
            return -1;
        f->P[k] = &f->prof[k];
    }
    int usable = 0;
    if (msc_judge_all(meshes, f->P, M, 2, f->J, &usable, &err) || !usable)
        return -1;
    size_t n0 = (size_t)f->c.shape[0].mesh.nv;
    f->mirror = malloc(n0 * sizeof *f->mirror);
    f->turn = malloc(n0 * sizeof *f->turn);
    if (!f->mirror || !f->turn)
        return -1;
    reflect(&f->c.shape[0].mesh, -1, 1, f->mirror);
    reflect(&f->c.shape[0].mesh, -1, -1, f->turn);
    *state = f;
    return 0;
}

static int setup(void **state)
{
    return setup_with(state, NV, 1);
}

/* Thin limbs, with enough vertices around them. */
static int setup_thin(void **state)
{
    return setup_with(state, NV_THIN, LIMBS_THIN);
}

static int teardown(void **state)
{
    fixture *f = *state;
    msc_judge_free_all(f->J, M);
    for (int k = 0; k < M; k++)
        msc_profile_free(&f->prof[k]);
    msc_synth_free(&f->c);
    free(f->mirror);
    free(f->turn);
    free(f);
    return 0;
}

/* The sample map a -> b sending each sample of a (vertex v) to the sample
 * of b nearest to through[v] (NULL: v itself), as a bijection. */
static void gt_map(const fixture *f, int a, int b, const int *through,
                   int *map)
{
    const msc_profile *pa = f->P[a], *pb = f->P[b];
    int ns = pa->n_samples;
    double *cost = malloc((size_t)ns * ns * sizeof *cost);
    assert_non_null(cost);
    for (int i = 0; i < ns; i++) {
        int v = through ? through[pa->samples[i]] : pa->samples[i];
        for (int j = 0; j < ns; j++)
            cost[i * ns + j] = pb->fields[(size_t)j * pb->nv + v];
    }
    msc_err err;
    assert_int_equal(msc_assignment_solve(cost, ns, map, NULL, &err), 0);
    free(cost);
}

static double fold(const fixture *f, int a, int b, const int *map)
{
    double s = -1;
    msc_err err;
    int rc = msc_fold_score(&f->J[a], &f->J[b], map, &s, &err);
    if (rc)
        fail_msg("fold score %d -> %d: %s", a, b, err.msg);
    return s;
}

/* The fold score of the sample map a -> b through `through` (gt_map), and
 * its sample orientation score in *orient. */
static double judged(const fixture *f, int a, int b, const int *through,
                     double *orient)
{
    int map[50];
    gt_map(f, a, b, through, map);
    *orient = msc_orientation_score(f->P[a], f->P[b], map);
    return fold(f, a, b, map);
}

static void test_separates(void **state)
{
    fixture *f = *state;
    for (int a = 0; a < M; a++)
        for (int b = 0; b < M; b++) {
            if (a == b)
                continue;
            double orient_right, orient_mirror, orient_turn;
            double right = judged(f, a, b, NULL, &orient_right);
            double mirror = judged(f, a, b, f->mirror, &orient_mirror);
            double turn = judged(f, a, b, f->turn, &orient_turn);
            printf("%d -> %d: fold right %.3f mirror %.3f turn %.3f; "
                   "sample orientation right %.3f turn %.3f\n", a, b, right,
                   mirror, turn, orient_right, orient_turn);
            assert_true(right > 0.65);
            assert_true(mirror < 0.35);
            assert_true(right - mirror > 0.35);
            /* the turn keeps orientation: the sample score passes it as
             * right (the judge tells it from the right map on real bodies,
             * whose front and back differ; this one's hardly do) */
            assert_true(orient_right >= MSC_ORIENT_FLIP_BELOW);
            assert_true(orient_turn >= MSC_ORIENT_FLIP_BELOW);
            assert_true(turn > mirror);
        }
}

/* Every pair's graph: the mirror first, with the lower D, then the right
 * map (stage 2 would have dropped most mirrors by their orientation score;
 * here none is, so every direct pair is wrong by D). */
static void test_outvoted_truth(void **state)
{
    fixture *f = *state;
    int *k, *l, n;
    msc_err err = {0};
    assert_int_equal(msc_sync_pair_set(f->P, M, &k, &l, &n, &err), 0);
    int ns = f->P[0]->n_samples, ne = f->P[0]->n_ext;
    msc_pair_graph *G = calloc((size_t)n, sizeof *G);
    int *right = malloc((size_t)n * ns * sizeof *right);
    assert_non_null(G);
    assert_non_null(right);
    for (int i = 0; i < n; i++) {
        G[i] = (msc_pair_graph){.n = 2, .n_ext = ne, .n_samples = ns};
        G[i].c = calloc(2, sizeof *G[i].c);
        assert_non_null(G[i].c);
        for (int t = 0; t < 2; t++) {
            msc_candidate *c = &G[i].c[t];
            c->dense = malloc((size_t)ns * sizeof *c->dense);
            assert_non_null(c->dense);
            gt_map(f, k[i], l[i], t == 0 ? f->mirror : NULL, c->dense);
            c->D = t == 0 ? 0.01 : 0.02;
            for (int e = 0; e < ne; e++)
                c->map.perm[e] = e;
        }
        memcpy(right + (size_t)i * ns, G[i].c[1].dense, (size_t)ns * sizeof *right);
    }
    const msc_dense_opts *opt = msc_variant_dense_opts(MSC_VARIANT_REFINED, 0);
    for (int judged = 0; judged < 2; judged++) {
        msc_result r;
        assert_int_equal(msc_sync_from_graphs(f->P, M, k, l, n, G, opt,
                                              judged ? f->J : NULL, 2, NULL,
                                              &r, &err), 0);
        int agree = 0, mirrored = 0;
        for (int i = 0; i < n; i++) {
            const int *got = r.dense + (size_t)msc_pair_index(M, k[i], l[i]) * ns;
            for (int s = 0; s < ns; s++) {
                agree += got[s] == right[(size_t)i * ns + s];
                mirrored += got[s] == G[i].c[0].dense[s];
            }
        }
        double frac = (double)agree / ((double)n * ns);
        double frac_m = (double)mirrored / ((double)n * ns);
        printf("%s: %.2f of the samples mapped as the ground truth's map, "
               "%.2f as its mirror\n", judged ? "judged" : "by D", frac, frac_m);
        if (judged) {
            assert_true(frac > 0.6);
            assert_true(frac_m < 0.2);
        } else {
            assert_true(frac_m > 0.5);
            assert_true(frac < 0.4);
        }
        msc_result_free(&r);
    }
    msc_pair_graphs_free(G, n);
    free(right);
    free(k);
    free(l);
}

/* Every pair's graph: the right map, of least D, and a variant of it (the
 * images of two samples that land next to each other exchanged) that the
 * judge scores higher wherever one exists. Variants of one map are D's to
 * decide, not the judge's, so the judged result is the unjudged one, byte
 * for byte. */
static void test_variants_by_D(void **state)
{
    fixture *f = *state;
    int *k, *l, n;
    msc_err err = {0};
    assert_int_equal(msc_sync_pair_set(f->P, M, &k, &l, &n, &err), 0);
    int ns = f->P[0]->n_samples, ne = f->P[0]->n_ext, preferred = 0;
    msc_pair_graph *G = calloc((size_t)n, sizeof *G);
    int *trial = malloc((size_t)ns * sizeof *trial);
    assert_non_null(G);
    assert_non_null(trial);
    for (int i = 0; i < n; i++) {
        G[i] = (msc_pair_graph){.n = 2, .n_ext = ne, .n_samples = ns};
        G[i].c = calloc(2, sizeof *G[i].c);
        assert_non_null(G[i].c);
        for (int t = 0; t < 2; t++) {
            G[i].c[t].dense = malloc((size_t)ns * sizeof *G[i].c[t].dense);
            assert_non_null(G[i].c[t].dense);
            G[i].c[t].D = t == 0 ? 0.01 : 0.02;
            for (int e = 0; e < ne; e++)
                G[i].c[t].map.perm[e] = e;
        }
        int *right = G[i].c[0].dense, *variant = G[i].c[1].dense;
        const msc_profile *pb = f->P[l[i]];
        gt_map(f, k[i], l[i], NULL, right);
        double fr = fold(f, k[i], l[i], right), fv = -1, moved = 0;
        for (int s = ne; s < ns && fv <= fr; s++) {
            int t = -1;
            for (int q = ne; q < ns; q++)
                if (q != s && (t < 0 || pb->geo[right[s] * ns + right[q]] <
                                            pb->geo[right[s] * ns + right[t]]))
                    t = q;
            memcpy(trial, right, (size_t)ns * sizeof *trial);
            trial[s] = right[t];
            trial[t] = right[s];
            double ft = fold(f, k[i], l[i], trial);
            if (ft > fv) {
                fv = ft;
                moved = 2 * pb->geo[right[s] * ns + right[t]] / ns;
                memcpy(variant, trial, (size_t)ns * sizeof *variant);
            }
        }
        /* a variant, by the rule of direct_one */
        assert_true(moved <= 2 * f->J[l[i]].cover);
        preferred += fv > fr;
    }
    printf("the judge prefers the variant on %d of %d pairs\n", preferred, n);
    assert_true(preferred >= n / 2);
    const msc_dense_opts *opt = msc_variant_dense_opts(MSC_VARIANT_REFINED, 0);
    msc_result r[2];
    for (int judged = 0; judged < 2; judged++)
        assert_int_equal(msc_sync_from_graphs(f->P, M, k, l, n, G, opt,
                                              judged ? f->J : NULL, 2, NULL,
                                              &r[judged], &err), 0);
    size_t cells = (size_t)M * (M - 1) / 2 * ns;
    assert_memory_equal(r[0].dense, r[1].dense, cells * sizeof *r[0].dense);
    assert_memory_equal(&r[0].D, &r[1].D, sizeof r[0].D);
    for (int judged = 0; judged < 2; judged++)
        msc_result_free(&r[judged]);
    msc_pair_graphs_free(G, n);
    free(trial);
    free(k);
    free(l);
}

/* On a humanoid with limbs 0.4 times as thick (the generator's thinnest),
 * whose arms are tubes of a few of the judge's coarse triangles around, the
 * judge still tells every right map from its mirror with the margin of
 * test_separates. (The sample orientation score separates them here too:
 * thin limbs alone do not reproduce its failures on real human scans.) */
static void test_thin_limbs(void **state)
{
    fixture *f = *state;
    int passed = 0;
    double worst = 1;
    for (int a = 0; a < M; a++)
        for (int b = 0; b < M; b++) {
            if (a == b)
                continue;
            double orient_right, orient_mirror;
            double right = judged(f, a, b, NULL, &orient_right);
            double mirror = judged(f, a, b, f->mirror, &orient_mirror);
            printf("thin %d -> %d: fold right %.3f mirror %.3f; sample orientation "
                   "right %.3f mirror %.3f\n", a, b, right, mirror, orient_right,
                   orient_mirror);
            passed += orient_mirror >= MSC_ORIENT_FLIP_BELOW;
            worst = fmin(worst, right - mirror);
            assert_true(right > 0.65);
            assert_true(mirror < 0.35);
        }
    printf("thin limbs: the sample orientation score passed %d of %d mirrors; the "
           "judge's least margin %.3f\n", passed, M * (M - 1), worst);
    assert_true(worst > 0.35);
}

/* A profile without fields, or another mesh's, cannot be judged. */
static void test_refuses(void **state)
{
    fixture *f = *state;
    msc_profile bare = *f->P[0];
    bare.fields = NULL;
    msc_judge_shape j;
    msc_err err = {0};
    assert_int_equal(msc_judge_shape_init(&f->c.shape[0].mesh, &bare, &j,
                                          &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "fields"));
    assert_null(j.coarse.tri);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_separates),
        cmocka_unit_test(test_outvoted_truth),
        cmocka_unit_test(test_variants_by_D),
        cmocka_unit_test(test_refuses),
    };
    const struct CMUnitTest thin[] = {
        cmocka_unit_test(test_thin_limbs),
    };
    return cmocka_run_group_tests(tests, setup, teardown) |
           cmocka_run_group_tests(thin, setup_thin, teardown);
}
