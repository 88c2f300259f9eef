/* Tests of the synthetic collections (tools/synth/synth.h) and the PLY
 * writer: every surface is one closed genus-0 manifold of the requested
 * size, poses keep the connectivity and are nearly isometric (edge lengths
 * and geodesic distances), the extremities are where the skeleton puts
 * them and move between poses, the body is mirror-symmetric at asymmetry 0
 * and asymmetric by the stated amount by default, output is deterministic,
 * noise has the
 * stated size, retriangulation and shuffling carry a ground truth that
 * checks out against the clean collection, and PLY and ground-truth files
 * read back to what was written. */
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
#include <unistd.h>

#include "msc/geodesic.h"
#include "msc/mesh.h"
#include "synth/ply_write.h"
#include "synth/synth.h"

#define SEED 7
#define NSHAPES 4
#define NV 3000

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static msc_synth_params params(msc_synth_creature c, int nshapes, int nv)
{
    msc_synth_params p;
    msc_synth_params_default(&p);
    p.creature = c;
    p.n_shapes = nshapes;
    p.target_vertices = nv;
    p.seed = SEED;
    return p;
}

static msc_synth_collection generate(const msc_synth_params *p)
{
    msc_synth_collection c;
    msc_err err = {0};
    double t0 = now_s();
    int rc = msc_synth_generate(p, &c, &err);
    if (rc)
        fail_msg("generate: %s", err.msg);
    printf("# %s, %d shapes, %d vertices, asymmetry %g%s%s%s: %.2f s\n",
           msc_synth_creature_name(p->creature), p->n_shapes, p->target_vertices, p->asymmetry,
           p->retriangulate ? ", retriangulated" : "", p->shuffle ? ", shuffled" : "",
           p->normal_noise > 0 || p->shot_noise_fraction > 0 ? ", noisy" : "", now_s() - t0);
    return c;
}

/* The clean humanoid collection most tests compare against, made once. */
static msc_synth_collection clean;

static int setup(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, NSHAPES, NV);
    msc_err err = {0};
    return msc_synth_generate(&p, &clean, &err);
}

static int teardown(void **state)
{
    (void)state;
    msc_synth_free(&clean);
    return 0;
}

static const double *X(const msc_mesh *m, int v)
{
    return m->xyz + 3 * (size_t)v;
}

static double dist(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

static int cmp_ll(const void *x, const void *y)
{
    long long a = *(const long long *)x, b = *(const long long *)y;
    return (a > b) - (a < b);
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

/* One connected closed orientable manifold of genus 0: every directed edge
 * once, its reverse once, V - E + F = 2; no triangle flatter than `flat`
 * (area over longest edge squared; 0.43 for an equilateral one, 0.01 for a
 * smallest angle near 1.2 degrees). */
static void assert_closed_sphere(const msc_mesh *m, double flat)
{
    assert_int_equal(msc_mesh_components(m, NULL), 1);
    assert_int_equal(m->nf % 2, 0);
    assert_int_equal(m->nv - 3 * m->nf / 2 + m->nf, 2);
    size_t ne = 3 * (size_t)m->nf;
    long long *key = malloc(ne * sizeof *key);
    for (size_t k = 0; k < ne; k++) {
        int a = m->tri[k], b = m->tri[k % 3 == 2 ? k - 2 : k + 1];
        assert_in_range(a, 0, m->nv - 1);
        assert_int_not_equal(a, b);
        key[k] = (long long)a * m->nv + b;
    }
    qsort(key, ne, sizeof *key, cmp_ll);
    for (size_t k = 1; k < ne; k++)
        assert_true(key[k] != key[k - 1]);
    for (size_t k = 0; k < ne; k++) {
        long long rev = key[k] % m->nv * m->nv + key[k] / m->nv;
        assert_non_null(bsearch(&rev, key, ne, sizeof *key, cmp_ll));
    }
    free(key);
    for (int t = 0; t < m->nf; t++) {
        const double *a = X(m, m->tri[3 * t]), *b = X(m, m->tri[3 * t + 1]),
                     *c = X(m, m->tri[3 * t + 2]);
        double ab = dist(a, b), bc = dist(b, c), ca = dist(c, a), s = (ab + bc + ca) / 2;
        double area = sqrt(fmax(0, s * (s - ab) * (s - bc) * (s - ca)));
        assert_true(area > flat * fmax(ab, fmax(bc, ca)) * fmax(ab, fmax(bc, ca)));
    }
}

/* Edge lengths of every triangle corner (each edge twice), nf*3. */
static double *corner_edges(const msc_mesh *m)
{
    double *L = malloc(3 * (size_t)m->nf * sizeof *L);
    for (int t = 0; t < m->nf; t++)
        for (int i = 0; i < 3; i++)
            L[3 * t + i] = dist(X(m, m->tri[3 * t + i]), X(m, m->tri[3 * t + (i + 1) % 3]));
    return L;
}

static void test_bad_params(void **state)
{
    (void)state;
    msc_synth_params ok = params(MSC_SYNTH_HUMANOID, 2, 2000), p;
    msc_synth_collection c;
    msc_err err;
    /* the message names the parameter */
    static const char *const field[] = {
        "creature", "number of shapes", "target vertex", "target vertex",
        "normal noise", "normal noise", "shot noise fraction", "shot noise amplitude",
        "asymmetry", "asymmetry", "asymmetry",
    };
    for (int i = 0; i < 11; i++) {
        p = ok;
        switch (i) {
        case 0: p.creature = MSC_SYNTH_NCREATURES; break;
        case 1: p.n_shapes = 0; break;
        case 2: p.target_vertices = MSC_SYNTH_MIN_VERTICES - 1; break;
        case 3: p.target_vertices = MSC_SYNTH_MAX_VERTICES + 1; break;
        case 4: p.normal_noise = -0.1; break;
        case 5: p.normal_noise = NAN; break;
        case 6: p.shot_noise_fraction = 1.5; break;
        case 7: p.shot_noise_amplitude = INFINITY; break;
        case 8: p.asymmetry = -0.01; break;
        case 9: p.asymmetry = MSC_SYNTH_MAX_ASYMMETRY * 1.01; break;
        default: p.asymmetry = NAN; break;
        }
        memset(&err, 0, sizeof err);
        assert_int_equal(msc_synth_generate(&p, &c, &err), MSC_EINPUT);
        assert_non_null(strstr(err.msg, field[i]));
        assert_int_equal(c.n_shapes, 0);
        assert_null(c.shape);
    }
    msc_synth_creature cr;
    assert_int_equal(msc_synth_creature_from_name("centaur", &cr), 0);
    assert_int_equal(cr, MSC_SYNTH_CENTAUR);
    assert_int_equal(msc_synth_creature_from_name("dragon", &cr), -1);
    assert_string_equal(msc_synth_creature_name(MSC_SYNTH_QUADRUPED), "quadruped");
    assert_null(msc_synth_creature_name(MSC_SYNTH_NCREATURES));
}

/* Every creature at a few sizes and asymmetries (up to the largest allowed):
 * closed genus-0 surfaces of exactly the
 * requested size, the same triangles in every pose, the named extremities,
 * and a non-uniform triangulation (the 90th percentile edge 1.7 times the
 * 10th or more; about 2-3.5 times). */
static void test_surfaces(void **state)
{
    (void)state;
    static const struct {
        msc_synth_creature c;
        int nv;
        double asymmetry;
        int ntips;
        const char *first_tip, *last_tip;
    } cases[] = {
        {MSC_SYNTH_HUMANOID, 1000, MSC_SYNTH_DEFAULT_ASYMMETRY, 5, "head", "foot_l"},
        {MSC_SYNTH_HUMANOID, 2000, MSC_SYNTH_MAX_ASYMMETRY, 5, "head", "foot_l"},
        {MSC_SYNTH_QUADRUPED, 2500, MSC_SYNTH_DEFAULT_ASYMMETRY, 6, "tail", "head"},
        {MSC_SYNTH_QUADRUPED, 2000, MSC_SYNTH_MAX_ASYMMETRY, 6, "tail", "head"},
        {MSC_SYNTH_CENTAUR, 3000, 0, 8, "tail", "hand_r"},
        {MSC_SYNTH_CENTAUR, 2000, MSC_SYNTH_MAX_ASYMMETRY, 8, "tail", "hand_r"},
        {MSC_SYNTH_HUMANOID, 15000, MSC_SYNTH_DEFAULT_ASYMMETRY, 5, "head", "foot_l"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        msc_synth_params p = params(cases[i].c, 2, cases[i].nv);
        p.asymmetry = cases[i].asymmetry;
        msc_synth_collection c = generate(&p);
        assert_int_equal(c.n_shapes, 2);
        assert_int_equal(c.nref, cases[i].nv);
        assert_true(c.same_connectivity);
        assert_int_equal(c.n_tips, cases[i].ntips);
        assert_string_equal(c.tip_name[0], cases[i].first_tip);
        assert_string_equal(c.tip_name[c.n_tips - 1], cases[i].last_tip);
        for (int k = 0; k < 2; k++) {
            const msc_mesh *m = &c.shape[k].mesh;
            assert_int_equal(m->nv, cases[i].nv);
            /* Rest pose: a remeshed surface, smallest angles near 20 degrees;
             * bent joints crease, on the inner side of a bend. */
            assert_closed_sphere(m, k == 0 ? 0.05 : 1e-4);
            assert_int_equal(m->nf, c.shape[0].mesh.nf);
            assert_memory_equal(m->tri, c.shape[0].mesh.tri, 3 * (size_t)m->nf * sizeof *m->tri);
        }
        /* Extremities are distinct vertices at the ends of the body: each is
         * farther than 0.15 m from every other (the feet are the closest). */
        for (int a = 0; a < c.n_tips; a++)
            for (int b = a + 1; b < c.n_tips; b++)
                assert_true(dist(X(&c.shape[0].mesh, c.tip[a]), X(&c.shape[0].mesh, c.tip[b])) > 0.15);
        double *L = corner_edges(&c.shape[0].mesh);
        size_t n = 3 * (size_t)c.shape[0].mesh.nf;
        qsort(L, n, sizeof *L, cmp_double);
        double spread = L[n - n / 10] / L[n / 10];
        printf("#   edge length 10%%..90%%: %.4f..%.4f m (x%.2f)\n", L[n / 10], L[n - n / 10], spread);
        assert_true(spread > 1.7);
        free(L);
        msc_synth_free(&c);
    }
}

/* Linear blend skinning bends limbs without stretching them: over all
 * edges, lengths change by a few percent on average between the rest pose
 * and any other (the brief allows 10%); that is what bending a joint by up
 * to 60 degrees takes, spread over its blending zone; half the edges change
 * by less than 2%. */
static void test_edges_nearly_rigid(void **state)
{
    (void)state;
    double *L0 = corner_edges(&clean.shape[0].mesh);
    size_t n = 3 * (size_t)clean.shape[0].mesh.nf;
    double *r = malloc(n * sizeof *r);
    for (int k = 1; k < clean.n_shapes; k++) {
        double *L = corner_edges(&clean.shape[k].mesh), sum = 0;
        for (size_t i = 0; i < n; i++) {
            r[i] = fabs(L[i] / L0[i] - 1);
            sum += r[i];
        }
        qsort(r, n, sizeof *r, cmp_double);
        printf("#   pose %d: relative edge length change: mean %.4f, median %.4f, 90%% %.4f\n",
               k, sum / n, r[n / 2], r[n - n / 10]);
        assert_true(sum / n < 0.08);
        assert_true(r[n / 2] < 0.02);
        free(L);
    }
    free(r);
    free(L0);
}

/* Geodesic distances from every extremity (fast marching) agree between
 * the rest pose and every other pose to within a few percent: the poses are
 * nearly isometric, which is what the correspondence method assumes. */
static void test_geodesics_nearly_isometric(void **state)
{
    (void)state;
    int nv = clean.shape[0].mesh.nv;
    double *d0 = malloc((size_t)nv * sizeof *d0), *d = malloc((size_t)nv * sizeof *d);
    msc_err err = {0};
    msc_geodesic *g0 = msc_geodesic_new(&clean.shape[0].mesh, MSC_GEODESIC_FMM, &err);
    assert_non_null(g0);
    for (int k = 1; k < clean.n_shapes; k++) {
        msc_geodesic *g = msc_geodesic_new(&clean.shape[k].mesh, MSC_GEODESIC_FMM, &err);
        assert_non_null(g);
        double worst = 0;
        for (int j = 0; j < clean.n_tips; j++) {
            int src = clean.tip[j];
            assert_int_equal(msc_geodesic_distances(g0, &src, 1, d0, &err), 0);
            assert_int_equal(msc_geodesic_distances(g, &src, 1, d, &err), 0);
            double sum = 0, dmax = 0;
            for (int v = 0; v < nv; v++)
                dmax = fmax(dmax, d0[v]);
            for (int v = 0; v < nv; v++)
                sum += fabs(d[v] - d0[v]);
            worst = fmax(worst, sum / nv / dmax);
        }
        printf("#   pose %d: geodesics from the extremities differ by %.2f%% of the "
               "longest on average (worst extremity)\n", k, 100 * worst);
        assert_true(worst < 0.03);
        msc_geodesic_free(g);
    }
    msc_geodesic_free(g0);
    free(d0);
    free(d);
}

static int tip(const msc_synth_collection *c, const char *name)
{
    for (int j = 0; j < c->n_tips; j++)
        if (strcmp(c->tip_name[j], name) == 0)
            return c->tip[j];
    fail_msg("no extremity %s", name);
    return -1;
}

/* Geodesic distance on m from vertex a to vertex b (fast marching). */
static double geodesic(const msc_mesh *m, int a, int b)
{
    msc_err err = {0};
    msc_geodesic *g = msc_geodesic_new(m, MSC_GEODESIC_FMM, &err);
    assert_non_null(g);
    double *d = malloc((size_t)m->nv * sizeof *d);
    assert_int_equal(msc_geodesic_distances(g, &a, 1, d, &err), 0);
    double x = d[b];
    free(d);
    msc_geodesic_free(g);
    return x;
}

/* How much longer the path from the head to the right extremity is than to
 * the left one (relative): hand_r/hand_l for limb = "hand", foot_* for "foot". */
static double side_excess(const msc_synth_collection *c, int k, const char *limb)
{
    char r[16], l[16];
    snprintf(r, sizeof r, "%s_r", limb);
    snprintf(l, sizeof l, "%s_l", limb);
    const msc_mesh *m = &c->shape[k].mesh;
    int head = tip(c, "head");
    return geodesic(m, head, tip(c, r)) / geodesic(m, head, tip(c, l)) - 1;
}

static double area_right_minus_left(const msc_mesh *m, double *total)
{
    double left = 0, right = 0;
    for (int t = 0; t < m->nf; t++) {
        const double *a = X(m, m->tri[3 * t]), *b = X(m, m->tri[3 * t + 1]),
                     *c = X(m, m->tri[3 * t + 2]);
        double u[3], v[3];
        for (int i = 0; i < 3; i++) {
            u[i] = b[i] - a[i];
            v[i] = c[i] - a[i];
        }
        double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2],
               cz = u[0] * v[1] - u[1] * v[0], area = 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
        if (a[0] + b[0] + c[0] > 0)
            right += area;
        else
            left += area;
    }
    *total = left + right;
    return right - left;
}

/* At asymmetry 0 the rest pose is exactly left-right symmetric (x -> -x),
 * up to the triangulation: mirrored extremities within 2 cm, as much area
 * on each side, the head on the axis, and the geodesic paths from the head
 * to either hand (or foot) as long to within 2.5%: the extremities are the
 * vertices nearest to the skeleton's tips, so each path may be off by about
 * half an edge at either end (2 cm here, of 1.1 m). */
static void test_symmetric_at_zero(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, 1, NV);
    p.asymmetry = 0;
    msc_synth_collection c = generate(&p);
    const msc_mesh *rest = &c.shape[0].mesh;
    const double *hl = X(rest, tip(&c, "hand_l")), *hr = X(rest, tip(&c, "hand_r"));
    const double *fl = X(rest, tip(&c, "foot_l")), *fr = X(rest, tip(&c, "foot_r"));
    const double *head = X(rest, tip(&c, "head"));
    double mirror_h[3] = {-hr[0], hr[1], hr[2]}, mirror_f[3] = {-fr[0], fr[1], fr[2]};
    assert_true(dist(hl, mirror_h) < 0.02);
    assert_true(dist(fl, mirror_f) < 0.02);
    assert_true(fabs(head[0]) < 0.02);
    assert_true(fl[2] < 0.1 && fr[2] < 0.1);
    double total, diff = area_right_minus_left(rest, &total);
    assert_true(fabs(diff) < 0.02 * total);
    double hands = side_excess(&c, 0, "hand"), feet = side_excess(&c, 0, "foot");
    printf("#   asymmetry 0: head to right hand %+.2f%%, to right foot %+.2f%% longer than "
           "to the left; area right - left %+.2f%%\n", 100 * hands, 100 * feet,
           100 * diff / total);
    assert_true(fabs(hands) < 0.025 && fabs(feet) < 0.025);
    msc_synth_free(&c);
}

/* The default rest pose: hands out to the sides, the head on top, feet on
 * or near the ground, toes forward; in the other poses the joints moved the
 * extremities. */
static void test_extremities(void **state)
{
    (void)state;
    const msc_mesh *rest = &clean.shape[0].mesh;
    const double *hl = X(rest, tip(&clean, "hand_l")), *hr = X(rest, tip(&clean, "hand_r"));
    const double *fl = X(rest, tip(&clean, "foot_l")), *fr = X(rest, tip(&clean, "foot_r"));
    const double *head = X(rest, tip(&clean, "head"));
    assert_true(hr[0] > 0.4 && hl[0] < -0.4); /* facing +y: right is +x */
    assert_true(head[2] > 1.7 && fabs(head[0]) < 0.05);
    /* toes forward, the right foot on the ground, the shorter left leg's
     * foot up to 0.1 m above it */
    assert_true(fr[2] < 0.1 && fl[2] < 0.2 && fl[1] > 0.1 && fr[1] > 0.1);
    double apart0 = dist(hl, hr), spread = 0;
    for (int k = 1; k < clean.n_shapes; k++) {
        const msc_mesh *m = &clean.shape[k].mesh;
        double moved = 0;
        for (int j = 0; j < clean.n_tips; j++)
            moved = fmax(moved, dist(X(m, clean.tip[j]), X(rest, clean.tip[j])));
        assert_true(moved > 0.15);
        double apart = dist(X(m, tip(&clean, "hand_l")), X(m, tip(&clean, "hand_r")));
        spread = fmax(spread, fabs(apart - apart0));
        printf("#   pose %d: an extremity moved %.2f m; hands %.2f m apart (rest %.2f)\n", k,
               moved, apart, apart0);
    }
    assert_true(spread > 0.1);
}

/* By default the body is asymmetric by MSC_SYNTH_DEFAULT_ASYMMETRY = a, and
 * intrinsically so, in every pose: the geodesic from the head to the right
 * hand is longer than to the left one by about a (the right arm, (1 + a)
 * times as long, is 60% of that path; the head leaning left and the higher
 * left shoulder make up the rest), and the head to right foot path longer
 * than the left one by about a/2 (the left leg, (1 - a) times as long, is
 * half of it). Extrinsically the right hand is away from the mirror image
 * of the left one. */
static void test_asymmetric_by_default(void **state)
{
    (void)state;
    msc_synth_params p;
    msc_synth_params_default(&p);
    double a = p.asymmetry;
    assert_true(a == MSC_SYNTH_DEFAULT_ASYMMETRY && a > 0);
    for (int k = 0; k < clean.n_shapes; k++) {
        double hands = side_excess(&clean, k, "hand"), feet = side_excess(&clean, k, "foot");
        printf("#   pose %d: head to right hand %+.2f%%, to right foot %+.2f%% longer than to "
               "the left (asymmetry %g)\n", k, 100 * hands, 100 * feet, a);
        assert_true(hands > 0.6 * a && hands < 1.4 * a);
        assert_true(feet > 0.3 * a && feet < 0.8 * a);
    }
    const msc_mesh *rest = &clean.shape[0].mesh;
    const double *hl = X(rest, tip(&clean, "hand_l")), *hr = X(rest, tip(&clean, "hand_r"));
    double mirror_l[3] = {-hl[0], hl[1], hl[2]};
    assert_true(dist(hr, mirror_l) > 0.5 * a);
}

static void ply_bytes(const msc_synth_collection *c, int k, char **buf, size_t *len)
{
    msc_err err = {0};
    assert_int_equal(msc_ply_write_buffer(&c->shape[k].mesh, MSC_PLY_WRITE_BINARY_LE, NULL, buf,
                                          len, &err), 0);
}

/* Same parameters, same bytes; shape k does not depend on how many shapes
 * were asked for; another seed gives other poses. */
static void test_deterministic(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, 2, NV);
    msc_synth_collection c = generate(&p);
    p.seed = SEED + 1;
    msc_synth_collection other = generate(&p);
    for (int k = 0; k < 2; k++) {
        char *a, *b;
        size_t la, lb;
        ply_bytes(&clean, k, &a, &la);
        ply_bytes(&c, k, &b, &lb);
        assert_int_equal(la, lb);
        assert_memory_equal(a, b, la);
        free(b);
        ply_bytes(&other, k, &b, &lb);
        assert_true(la != lb || memcmp(a, b, la) != 0);
        free(a);
        free(b);
    }
    msc_synth_free(&c);
    msc_synth_free(&other);
}

/* Noise changes positions by what the parameters say, relative to the
 * clean shape's mean edge length eps, and nothing else: normal noise moves
 * every vertex along its normal by at most A eps (uniform, so by A eps / 2
 * on average); shot noise moves exactly round(F nv) vertices by at most
 * K eps (K eps / 2 on average) and leaves the rest where they were. */
static void test_noise(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, NSHAPES, NV);
    p.normal_noise = 0.5;
    msc_synth_collection nn = generate(&p);
    p.normal_noise = 0;
    p.shot_noise_fraction = 0.05;
    msc_synth_collection sn = generate(&p);
    for (int k = 0; k < NSHAPES; k++) {
        const msc_mesh *m0 = &clean.shape[k].mesh, *m1 = &nn.shape[k].mesh, *m2 = &sn.shape[k].mesh;
        double eps = msc_mesh_mean_edge(m0), sum = 0, big = 0, shot_sum = 0;
        int moved = 0;
        assert_memory_equal(m1->tri, m0->tri, 3 * (size_t)m0->nf * sizeof *m0->tri);
        assert_memory_equal(m2->tri, m0->tri, 3 * (size_t)m0->nf * sizeof *m0->tri);
        double *n = calloc(3 * (size_t)m0->nv, sizeof *n);
        for (int t = 0; t < m0->nf; t++) {
            const int *f = m0->tri + 3 * t;
            double u[3], v[3];
            for (int i = 0; i < 3; i++) {
                u[i] = X(m0, f[1])[i] - X(m0, f[0])[i];
                v[i] = X(m0, f[2])[i] - X(m0, f[0])[i];
            }
            double fn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                            u[0] * v[1] - u[1] * v[0]};
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    n[3 * f[i] + j] += fn[j];
        }
        for (int v = 0; v < m0->nv; v++) {
            double d[3], ln = sqrt(n[3 * v] * n[3 * v] + n[3 * v + 1] * n[3 * v + 1] +
                                   n[3 * v + 2] * n[3 * v + 2]);
            for (int i = 0; i < 3; i++)
                d[i] = X(m1, v)[i] - X(m0, v)[i];
            double len = dist(X(m1, v), X(m0, v)), along = fabs(d[0] * n[3 * v] + d[1] * n[3 * v + 1] + d[2] * n[3 * v + 2]) / ln;
            assert_true(len <= 0.5 * eps * (1 + 1e-9));
            assert_true(fabs(along - len) <= 1e-9 + 1e-6 * len);
            sum += len;
            big = fmax(big, len);
            double s = dist(X(m2, v), X(m0, v));
            assert_true(s <= 10 * eps * (1 + 1e-9));
            if (s > 0) {
                moved++;
                shot_sum += s;
            }
        }
        free(n);
        double mean = sum / m0->nv;
        printf("#   shape %d: eps %.4f; normal noise mean %.3f eps (max %.3f); %d shot "
               "vertices, mean %.2f eps\n", k, eps, mean / eps, big / eps, moved,
               shot_sum / moved / eps);
        assert_true(fabs(mean / eps - 0.25) < 0.02);
        assert_true(big / eps > 0.49);
        assert_int_equal(moved, (int)lround(0.05 * m0->nv));
        assert_true(fabs(shot_sum / moved / eps - 5) < 1.0);
    }
    msc_synth_free(&nn);
    msc_synth_free(&sn);
}

static void assert_gt_in_range(const msc_synth_collection *c)
{
    for (int k = 0; k < c->n_shapes; k++) {
        const msc_synth_shape *s = &c->shape[k];
        assert_ptr_equal(c->gt[k].to_ref, s->to_ref);
        assert_ptr_equal(c->gt[k].from_ref, s->from_ref);
        assert_int_equal(c->gt[k].nref, c->nref);
        for (int v = 0; v < s->mesh.nv; v++)
            assert_in_range(s->to_ref[v], 0, c->nref - 1);
        for (int r = 0; r < c->nref; r++)
            assert_in_range(s->from_ref[r], 0, s->mesh.nv - 1);
    }
}

static void test_identity_ground_truth(void **state)
{
    (void)state;
    assert_true(clean.same_connectivity);
    assert_int_equal(clean.nref, NV);
    assert_gt_in_range(&clean);
    for (int k = 0; k < clean.n_shapes; k++) {
        for (int v = 0; v < NV; v++)
            assert_int_equal(clean.shape[k].to_ref[v], v);
        for (int r = 0; r < NV; r++)
            assert_int_equal(clean.shape[k].from_ref[r], r);
    }
}

/* A retriangulated collection has the same template and poses as the clean
 * one with the same seed, so its ground truth can be checked against it:
 * a kept vertex sits exactly where its template vertex does in the clean
 * shape, a new one within an edge of it; from_ref[r] is within an edge of
 * template vertex r. Each shape is triangulated differently, non-uniformly,
 * and stays a closed genus-0 surface within 15% of the template's size. */
static void test_retriangulated_ground_truth(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, NSHAPES, NV);
    p.retriangulate = 1;
    msc_synth_collection c = generate(&p);
    assert_false(c.same_connectivity);
    assert_int_equal(c.nref, NV);
    assert_gt_in_range(&c);
    int total_new = 0, total_merged = 0;
    for (int k = 0; k < c.n_shapes; k++) {
        const msc_mesh *m = &c.shape[k].mesh, *ref = &clean.shape[k].mesh;
        assert_closed_sphere(m, 1e-4);
        assert_true(abs(m->nv - NV) < 0.15 * NV);
        assert_true(m->nv != NV || memcmp(m->tri, ref->tri, 3 * (size_t)m->nf * sizeof *m->tri));
        double eps = msc_mesh_mean_edge(ref), far = 0, sum = 0;
        int exact = 0;
        for (int v = 0; v < m->nv; v++) {
            double d = dist(X(m, v), X(ref, c.shape[k].to_ref[v]));
            far = fmax(far, d);
            exact += d == 0;
        }
        assert_true(far < 1.5 * eps);
        int collapsed = 0;
        for (int r = 0; r < c.nref; r++) {
            double d = dist(X(m, c.shape[k].from_ref[r]), X(ref, r));
            far = fmax(far, d);
            sum += d;
            collapsed += d > 0;
            /* A vertex at template vertex r stands for r. */
            if (d == 0)
                assert_int_equal(c.shape[k].to_ref[c.shape[k].from_ref[r]], r);
        }
        printf("#   shape %d: %d vertices, %d kept, %d new; %d template vertices merged; "
               "ground truth off by %.2f eps at most\n", k, m->nv, exact, m->nv - exact,
               collapsed, far / eps);
        /* coarsened balls have edges up to about twice the mean */
        assert_true(far < 2.5 * eps);
        assert_true(sum / c.nref < 0.1 * eps);
        assert_true(exact > 0.7 * m->nv);
        total_new += m->nv - exact;
        total_merged += collapsed;
        /* Extremities stay put: every tip has a vertex of this shape on it. */
        for (int j = 0; j < c.n_tips; j++)
            assert_true(dist(X(m, c.shape[k].from_ref[c.tip[j]]), X(ref, c.tip[j])) < 2.5 * eps);
    }
    /* A few percent of the surface is refined, a few percent coarsened. */
    assert_true(total_new > 0.02 * NV * c.n_shapes);
    assert_true(total_merged > 0.01 * NV * c.n_shapes);
    for (int k = 1; k < c.n_shapes; k++)
        assert_true(c.shape[k].mesh.nv != c.shape[0].mesh.nv ||
                    memcmp(c.shape[k].mesh.tri, c.shape[0].mesh.tri,
                           3 * (size_t)c.shape[0].mesh.nf * sizeof(int)) != 0);
    msc_synth_free(&c);
}

/* Shuffling only renames vertices: the ground truth is a permutation and
 * maps the clean shape onto the shuffled one exactly. */
static void test_shuffled_ground_truth(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, NSHAPES, NV);
    p.shuffle = 1;
    msc_synth_collection c = generate(&p);
    assert_false(c.same_connectivity);
    assert_gt_in_range(&c);
    for (int k = 0; k < c.n_shapes; k++) {
        const msc_synth_shape *s = &c.shape[k];
        const msc_mesh *ref = &clean.shape[k].mesh;
        int fixed = 0;
        assert_int_equal(s->mesh.nv, NV);
        assert_closed_sphere(&s->mesh, 1e-4);
        for (int v = 0; v < NV; v++) {
            assert_memory_equal(X(&s->mesh, v), X(ref, s->to_ref[v]), 3 * sizeof(double));
            assert_int_equal(s->from_ref[s->to_ref[v]], v);
            fixed += s->to_ref[v] == v;
        }
        assert_true(fixed < NV / 100);
        for (int t = 0; t < ref->nf; t++)
            for (int i = 0; i < 3; i++)
                assert_int_equal(s->to_ref[s->mesh.tri[3 * t + i]], ref->tri[3 * t + i]);
    }
    msc_synth_free(&c);
}

static void test_gt_round_trip(void **state)
{
    (void)state;
    const int to[] = {2, 0, 1, 1, 0}, from[] = {1, 2, 0};
    char *buf;
    size_t len;
    msc_err err = {0};
    assert_int_equal(msc_synth_gt_format(to, 5, from, 3, &buf, &len, &err), 0);
    const char expect[] = "msc-gt 1 5 3\n2\n0\n1\n1\n0\n1\n2\n0\n";
    assert_int_equal(len, strlen(expect));
    assert_memory_equal(buf, expect, len);
    int *t, *f, nv, nref;
    assert_int_equal(msc_synth_gt_parse(buf, len, &t, &nv, &f, &nref, &err), 0);
    assert_int_equal(nv, 5);
    assert_int_equal(nref, 3);
    assert_memory_equal(t, to, sizeof to);
    assert_memory_equal(f, from, sizeof from);
    free(t);
    free(f);
    free(buf);
    /* A real one: the retriangulated shape 1 of a small collection. */
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, 2, 1500);
    p.retriangulate = 1;
    msc_synth_collection c = generate(&p);
    const msc_synth_shape *s = &c.shape[1];
    assert_int_equal(msc_synth_gt_format(s->to_ref, s->mesh.nv, s->from_ref, c.nref, &buf, &len, &err), 0);
    assert_int_equal(msc_synth_gt_parse(buf, len, &t, &nv, &f, &nref, &err), 0);
    assert_int_equal(nv, s->mesh.nv);
    assert_int_equal(nref, c.nref);
    assert_memory_equal(t, s->to_ref, (size_t)nv * sizeof *t);
    assert_memory_equal(f, s->from_ref, (size_t)nref * sizeof *f);
    free(t);
    free(f);
    free(buf);
    msc_synth_free(&c);
}

static void test_gt_parse_refuses(void **state)
{
    (void)state;
    static const struct {
        const char *text, *msg;
    } bad[] = {
        {"", "does not start"},
        {"msc-gt 2 1 1\n0\n0\n", "does not start"},
        {"msc-gt 1\n", "does not start"},
        {"msc-gt 1 ", "header"},
        {"msc-gt 1 0 1\n0\n", "header"},
        {"msc-gt 1 2 x\n0\n0\n0\n", "header"},
        {"msc-gt 1 -1 1\n0\n", "header"},
        {"msc-gt 1 2000000000 2000000000\n0\n0\n", "header"},
        {"msc-gt 1 99999999999999999999 1\n0\n", "header"},
        {"msc-gt 1 3 3\n0\n1\n2\n0\n1\n", "ends at from_ref[2]"},
        {"msc-gt 1 2 2\n0\n2\n0\n1\n", "to_ref[1] is not an index below 2"},
        {"msc-gt 1 2 2\n0\n1\n0\n5\n", "from_ref[1] is not an index below 2"},
        {"msc-gt 1 2 2\n0\n-1\n0\n1\n", "to_ref[1] is not a decimal"},
        {"msc-gt 1 2 2\n0\n1x\n0\n1\n", "to_ref[1] is not a decimal"},
        {"msc-gt 1 2 2\n0\n1\n0\n1\n7\n", "text after"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int *t = NULL, *f = NULL, nv = -7, nref = -7;
        msc_err err = {0};
        assert_int_equal(msc_synth_gt_parse(bad[i].text, strlen(bad[i].text), &t, &nv, &f,
                                            &nref, &err), MSC_EINPUT);
        if (!strstr(err.msg, bad[i].msg))
            fail_msg("case %zu: \"%s\" lacks \"%s\"", i, err.msg, bad[i].msg);
        assert_null(t);
        assert_null(f);
        assert_int_equal(nv, -7);
    }
    /* Not NUL-terminated: the parser stops at len. */
    const char text[] = "msc-gt 1 1 1\n0\n0\n999";
    int *t, *f, nv, nref;
    msc_err err = {0};
    assert_int_equal(msc_synth_gt_parse(text, strlen(text) - 3, &t, &nv, &f, &nref, &err), 0);
    free(t);
    free(f);
}

/* PLY files read back through core's reader (OpenMesh) to the mesh written,
 * up to float32 rounding; binary and ascii give identical meshes. */
static void test_ply_round_trip(void **state)
{
    (void)state;
    const msc_mesh *m = &clean.shape[1].mesh;
    msc_mesh back[2];
    msc_ply_write_encoding enc[2] = {MSC_PLY_WRITE_BINARY_LE, MSC_PLY_WRITE_ASCII};
    for (int e = 0; e < 2; e++) {
        char *buf;
        size_t len;
        msc_err err = {0};
        assert_int_equal(msc_ply_write_buffer(m, enc[e], "test shape", &buf, &len, &err), 0);
        assert_memory_equal(buf, "ply\nformat ", 11);
        assert_non_null(strstr(buf, e ? "format ascii 1.0\ncomment test shape\n"
                                      : "format binary_little_endian 1.0\ncomment test shape\n"));
        assert_int_equal(msc_ply_header_check(buf, len, &err), 0);
        assert_int_equal(msc_mesh_read(buf, len, MSC_FORMAT_PLY, NULL, &back[e], &err), 0);
        free(buf);
        assert_int_equal(back[e].nv, m->nv);
        assert_int_equal(back[e].nf, m->nf);
        assert_memory_equal(back[e].tri, m->tri, 3 * (size_t)m->nf * sizeof *m->tri);
        for (int i = 0; i < 3 * m->nv; i++)
            assert_true(back[e].xyz[i] == (double)(float)m->xyz[i]);
    }
    assert_memory_equal(back[0].xyz, back[1].xyz, 3 * (size_t)m->nv * sizeof(double));
    msc_mesh_free(&back[0]);
    msc_mesh_free(&back[1]);
    /* Little endian whatever the host: the first coordinate's bytes. */
    char *buf;
    size_t len;
    msc_err err = {0};
    assert_int_equal(msc_ply_write_buffer(m, MSC_PLY_WRITE_BINARY_LE, NULL, &buf, &len, &err), 0);
    const char *body = strstr(buf, "end_header\n") + strlen("end_header\n");
    float f = (float)m->xyz[0];
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    for (int i = 0; i < 4; i++)
        assert_int_equal((unsigned char)body[i], (u >> (8 * i)) & 0xff);
    assert_int_equal(len, (size_t)(body - buf) + 12 * (size_t)m->nv + 13 * (size_t)m->nf);
    free(buf);
}

static void test_ply_file(void **state)
{
    (void)state;
    const msc_mesh *m = &clean.shape[2].mesh;
    char path[] = "/tmp/msc-test-synth-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    msc_err err = {0};
    assert_int_equal(msc_ply_write_file(m, MSC_PLY_WRITE_ASCII, NULL, path, &err), 0);
    char *want, *got = malloc(1 << 22);
    size_t wl;
    assert_int_equal(msc_ply_write_buffer(m, MSC_PLY_WRITE_ASCII, NULL, &want, &wl, &err), 0);
    FILE *f = fopen(path, "rb");
    size_t gl = fread(got, 1, 1 << 22, f);
    fclose(f);
    unlink(path);
    assert_int_equal(gl, wl);
    assert_memory_equal(got, want, wl);
    free(want);
    free(got);
    assert_int_equal(msc_ply_write_file(m, MSC_PLY_WRITE_BINARY_LE, NULL,
                                        "/nonexistent-dir/x.ply", &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "/nonexistent-dir/x.ply"));
}

static void test_ply_refuses(void **state)
{
    (void)state;
    double xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int tri[3] = {0, 1, 3};
    msc_mesh m = {3, 1, xyz, tri};
    char *buf = NULL;
    size_t len;
    msc_err err = {0};
    assert_int_equal(msc_ply_write_buffer(&m, MSC_PLY_WRITE_ASCII, NULL, &buf, &len, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "vertex 3"));
    tri[2] = 2;
    assert_int_equal(msc_ply_write_buffer(&m, MSC_PLY_WRITE_ASCII, "two\nlines", &buf, &len, &err),
                     MSC_EINPUT);
    assert_null(buf);
    m.nf = -1;
    assert_int_equal(msc_ply_write_buffer(&m, MSC_PLY_WRITE_ASCII, NULL, &buf, &len, &err),
                     MSC_EINPUT);
    m.nf = 1;
    assert_int_equal(msc_ply_write_buffer(&m, MSC_PLY_WRITE_ASCII, NULL, &buf, &len, &err), 0);
    const char expect[] = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                          "property float y\nproperty float z\nelement face 1\n"
                          "property list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_int_equal(len, strlen(expect));
    assert_memory_equal(buf, expect, len);
    free(buf);
}

/* Time for the benchmark's collection size, printed, never asserted. */
/* The benchmark's size (12,500 vertices): every shape has exactly that many
 * vertices and shape 0's triangles, in order (identity ground truth). */
static void test_large_collection(void **state)
{
    (void)state;
    msc_synth_params p = params(MSC_SYNTH_HUMANOID, 12, 12500);
    msc_synth_collection c = generate(&p);
    assert_true(c.same_connectivity);
    for (int k = 0; k < 12; k++) {
        assert_int_equal(c.shape[k].mesh.nv, 12500);
        assert_int_equal(c.shape[k].mesh.nf, c.shape[0].mesh.nf);
        assert_memory_equal(c.shape[k].mesh.tri, c.shape[0].mesh.tri,
                            (size_t)c.shape[0].mesh.nf * 3 * sizeof(int));
    }
    msc_synth_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_surfaces),
        cmocka_unit_test(test_edges_nearly_rigid),
        cmocka_unit_test(test_geodesics_nearly_isometric),
        cmocka_unit_test(test_symmetric_at_zero),
        cmocka_unit_test(test_extremities),
        cmocka_unit_test(test_asymmetric_by_default),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_identity_ground_truth),
        cmocka_unit_test(test_retriangulated_ground_truth),
        cmocka_unit_test(test_shuffled_ground_truth),
        cmocka_unit_test(test_gt_round_trip),
        cmocka_unit_test(test_gt_parse_refuses),
        cmocka_unit_test(test_ply_round_trip),
        cmocka_unit_test(test_ply_file),
        cmocka_unit_test(test_ply_refuses),
        cmocka_unit_test(test_large_collection),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
