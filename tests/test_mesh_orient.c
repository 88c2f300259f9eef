/* Tests of msc_mesh_orient: closed, inverted and randomly flipped spheres come
 * back outward and identical; open sheets, spheres with a hole and several
 * components; a Moebius strip (not orientable) against the same band without
 * the twist; non-manifold and degenerate faces; bad input; out of memory. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "msc/mesh_orient.h"
#include "synth/shapes.h"
#include "synth/synth_rng.h"

/* Outward octahedron (the one of test_mesh.c). */
static const double octa_v[] = {1.5, 0, 0, -1.25, 0, 0, 0, 0.75, 0,
                                0, -2, 0, 0, 0, 3.125, 0, 0, -0.5};
static const int octa_f[] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                             2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};

/* ---- helpers ---- */

static msc_mesh make(int nv, int nf)
{
    msc_mesh m = {nv, nf, malloc((size_t)nv * 3 * sizeof(double)),
                  malloc((size_t)nf * 3 * sizeof(int))};
    assert_non_null(m.xyz);
    assert_non_null(m.tri);
    return m;
}

static msc_mesh octa(void)
{
    msc_mesh m = make(6, 8);
    memcpy(m.xyz, octa_v, sizeof octa_v);
    memcpy(m.tri, octa_f, sizeof octa_f);
    return m;
}

static msc_mesh icosphere(int freq)
{
    msc_mesh m;
    assert_int_equal(shapes_icosphere(freq, 1.0, &m), 0);
    return m;
}

static msc_mesh copy(const msc_mesh *a)
{
    msc_mesh m = make(a->nv, a->nf);
    memcpy(m.xyz, a->xyz, (size_t)a->nv * 3 * sizeof(double));
    memcpy(m.tri, a->tri, (size_t)a->nf * 3 * sizeof(int));
    return m;
}

/* a then b, b's vertices renumbered after a's and moved by shift. */
static msc_mesh join(const msc_mesh *a, const msc_mesh *b, const double shift[3])
{
    msc_mesh m = make(a->nv + b->nv, a->nf + b->nf);
    memcpy(m.xyz, a->xyz, (size_t)a->nv * 3 * sizeof(double));
    memcpy(m.tri, a->tri, (size_t)a->nf * 3 * sizeof(int));
    for (int v = 0; v < b->nv; v++)
        for (int k = 0; k < 3; k++)
            m.xyz[3 * (a->nv + v) + k] = b->xyz[3 * v + k] + shift[k];
    for (int i = 0; i < 3 * b->nf; i++)
        m.tri[3 * a->nf + i] = b->tri[i] + a->nv;
    return m;
}

static void reverse(int *t)
{
    int b = t[1];
    t[1] = t[2];
    t[2] = b;
}

/* Reverses each face with probability 1/2 (face 0 only if flip_first). */
static void flip_some(int *tri, int nf, uint64_t seed, int flip_first)
{
    for (int f = 0; f < nf; f++)
        if (synth_rng_int(&seed, 2) && (f > 0 || flip_first))
            reverse(tri + 3 * f);
}

static void flip_all(int *tri, int nf)
{
    for (int f = 0; f < nf; f++)
        reverse(tri + 3 * f);
}

typedef struct dir_edge {
    int lo, hi, up; /* up: traversed lo -> hi */
} dir_edge;

static int cmp_dir_edge(const void *pa, const void *pb)
{
    const dir_edge *a = pa, *b = pb;
    if (a->lo != b->lo)
        return a->lo - b->lo;
    return a->hi - b->hi;
}

/* Manifold edges (exactly two non-degenerate faces) not traversed once each
 * way, out of *n_manifold (may be NULL). */
static int bad_edges(const int *tri, int nf, int *n_manifold)
{
    dir_edge *e = malloc((size_t)nf * 3 * sizeof *e);
    assert_non_null(e);
    int ne = 0, bad = 0, manifold = 0;
    for (int f = 0; f < nf; f++) {
        const int *t = tri + 3 * f;
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            continue;
        for (int k = 0; k < 3; k++) {
            int a = t[k], b = t[(k + 1) % 3];
            e[ne++] = (dir_edge){a < b ? a : b, a < b ? b : a, a < b};
        }
    }
    qsort(e, (size_t)ne, sizeof *e, cmp_dir_edge);
    for (int i = 0, j; i < ne; i = j) {
        for (j = i + 1; j < ne && e[j].lo == e[i].lo && e[j].hi == e[i].hi; j++)
            ;
        if (j - i == 2) {
            manifold++;
            bad += e[i].up == e[i + 1].up;
        }
    }
    free(e);
    if (n_manifold)
        *n_manifold = manifold;
    return bad;
}

/* Every output face is its input face, as given or reversed (a,b,c)->(a,c,b). */
static void assert_same_faces(const int *out, const int *in, int nf)
{
    for (int f = 0; f < nf; f++) {
        const int *o = out + 3 * f, *i = in + 3 * f;
        assert_int_equal(o[0], i[0]);
        assert_true((o[1] == i[1] && o[2] == i[2]) || (o[1] == i[2] && o[2] == i[1]));
    }
}

/* 6 times the signed volume about the origin (closed meshes around it). */
static double volume6(const msc_mesh *m, const int *tri)
{
    double v = 0.0;
    for (int f = 0; f < m->nf; f++) {
        const double *p = m->xyz + 3 * tri[3 * f], *q = m->xyz + 3 * tri[3 * f + 1],
                     *r = m->xyz + 3 * tri[3 * f + 2];
        v += p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0]) +
             p[2] * (q[0] * r[1] - q[1] * r[0]);
    }
    return v;
}

/* Orients m (which must succeed) into a fresh array. */
static int *orient(const msc_mesh *m, int *orientable)
{
    int *out = malloc((size_t)m->nf * 3 * sizeof *out);
    assert_non_null(out);
    msc_err err = {0};
    *orientable = -1;
    assert_int_equal(msc_mesh_orient(m, out, orientable, &err), MSC_OK);
    assert_int_equal(err.code, MSC_OK);
    assert_same_faces(out, m->tri, m->nf);
    return out;
}

/* Orients a copy of m with its faces changed by edit, and checks that it
 * comes back as want exactly. */
static void assert_orients_to(const msc_mesh *m, const int *want, void (*edit)(msc_mesh *, uint64_t),
                              uint64_t seed)
{
    msc_mesh e = copy(m);
    edit(&e, seed);
    int ok;
    int *out = orient(&e, &ok);
    assert_int_equal(ok, 1);
    assert_memory_equal(out, want, (size_t)m->nf * 3 * sizeof *out);
    free(out);
    msc_mesh_free(&e);
}

static void edit_some(msc_mesh *m, uint64_t seed) { flip_some(m->tri, m->nf, seed, 1); }
static void edit_some_but_first(msc_mesh *m, uint64_t seed) { flip_some(m->tri, m->nf, seed, 0); }
static void edit_all(msc_mesh *m, uint64_t seed) { (void)seed; flip_all(m->tri, m->nf); }
static void edit_all_and_some(msc_mesh *m, uint64_t seed)
{
    flip_all(m->tri, m->nf);
    flip_some(m->tri, m->nf, seed, 1);
}

/* ---- tests ---- */

/* 1. Already consistent and outward: unchanged. */
static void test_outward_unchanged(void **state)
{
    (void)state;
    msc_mesh ms[3] = {octa(), icosphere(1), icosphere(4)};
    for (int i = 0; i < 3; i++) {
        assert_true(volume6(&ms[i], ms[i].tri) > 0.0); /* the premise */
        assert_int_equal(bad_edges(ms[i].tri, ms[i].nf, NULL), 0);
        int ok;
        int *out = orient(&ms[i], &ok);
        assert_int_equal(ok, 1);
        assert_memory_equal(out, ms[i].tri, (size_t)ms[i].nf * 3 * sizeof *out);
        free(out);
        msc_mesh_free(&ms[i]);
    }
}

/* 2. A random subset reversed (face 0 included or not): back to exactly the
 * consistent array, whatever the subset. */
static void test_random_flips(void **state)
{
    (void)state;
    msc_mesh ms[2] = {octa(), icosphere(4)};
    for (int i = 0; i < 2; i++) {
        for (uint64_t seed = 1; seed <= 8; seed++)
            assert_orients_to(&ms[i], ms[i].tri, edit_some, seed);
        msc_mesh_free(&ms[i]);
    }
}

/* In place (tri_out == m->tri) gives the same. */
static void test_in_place(void **state)
{
    (void)state;
    msc_mesh m = icosphere(3), e = copy(&m);
    flip_some(e.tri, e.nf, 7, 1);
    int ok = -1;
    msc_err err = {0};
    assert_int_equal(msc_mesh_orient(&e, e.tri, &ok, &err), MSC_OK);
    assert_int_equal(ok, 1);
    assert_memory_equal(e.tri, m.tri, (size_t)m.nf * 3 * sizeof *m.tri);
    msc_mesh_free(&e);
    msc_mesh_free(&m);
}

/* 3. All faces reversed (consistent but inward): back outward. */
static void test_inverted(void **state)
{
    (void)state;
    msc_mesh ms[2] = {octa(), icosphere(4)};
    for (int i = 0; i < 2; i++) {
        assert_orients_to(&ms[i], ms[i].tri, edit_all, 0);
        assert_orients_to(&ms[i], ms[i].tri, edit_all_and_some, 3);
        msc_mesh_free(&ms[i]);
    }
}

/* Tilts the sheet z = 0 out of its plane and moves it off the origin, so
 * that its volume is rounding noise rather than exactly 0. */
static void tilt(msc_mesh *m, double angle)
{
    double c = cos(angle), s = sin(angle);
    for (int v = 0; v < m->nv; v++) {
        double *p = m->xyz + 3 * v, x = p[0], y = p[1];
        p[0] = 100.0 + c * x;
        p[1] = -30.0 + s * c * y - s * x * 0.3;
        p[2] = 7.0 + s * x + c * y * 0.9;
    }
}

/* 4a. A flat sheet has no outside: it becomes consistent with the winding of
 * its lowest-index face (also where rounding makes its volume not quite 0). */
static void test_open_sheet(void **state)
{
    (void)state;
    for (int t = 0; t < 6; t++) {
        msc_mesh g;
        assert_int_equal(shapes_grid(8, 1.0, 0.2, 5 + (uint64_t)t, &g), 0);
        if (t)
            tilt(&g, 0.37 * t);
        assert_int_equal(bad_edges(g.tri, g.nf, NULL), 0);
        for (uint64_t seed = 1; seed <= 4; seed++)
            assert_orients_to(&g, g.tri, edit_some_but_first, seed);
        /* face 0 reversed: the whole sheet follows it */
        msc_mesh e = copy(&g);
        flip_some(e.tri, e.nf, 9, 0);
        reverse(e.tri);
        int ok;
        int *out = orient(&e, &ok);
        assert_int_equal(ok, 1);
        int manifold;
        assert_int_equal(bad_edges(out, e.nf, &manifold), 0);
        assert_true(manifold > 100);
        flip_all(g.tri, g.nf);
        assert_memory_equal(out, g.tri, (size_t)g.nf * 3 * sizeof *out);
        free(out);
        msc_mesh_free(&e);
        msc_mesh_free(&g);
    }
}

/* 4b. A sphere with a wide hole (an open scan) still comes back outward. */
static void test_sphere_with_hole(void **state)
{
    (void)state;
    msc_mesh m = icosphere(4);
    int k = 0;
    for (int f = 0; f < m.nf; f++) {
        double z = 0.0;
        for (int c = 0; c < 3; c++)
            z += m.xyz[3 * m.tri[3 * f + c] + 2] / 3.0;
        if (z < 0.3) /* drops a cap of about a third of the sphere */
            memmove(m.tri + 3 * k++, m.tri + 3 * f, 3 * sizeof *m.tri);
    }
    assert_true(k < m.nf * 3 / 4);
    m.nf = k;
    assert_orients_to(&m, m.tri, edit_all, 0);
    for (uint64_t seed = 1; seed <= 4; seed++)
        assert_orients_to(&m, m.tri, edit_some, seed);
    msc_mesh_free(&m);
}

/* 4c. Two components, one of them inward, each with random flips: each
 * oriented (and outward) on its own. */
static void test_two_components(void **state)
{
    (void)state;
    msc_mesh s = icosphere(2), o = octa();
    const double shift[3] = {10, -3, 2};
    msc_mesh both = join(&s, &o, shift);
    msc_mesh e = copy(&both);
    flip_all(e.tri + 3 * s.nf, o.nf);
    flip_some(e.tri, e.nf, 11, 1);
    int ok;
    int *out = orient(&e, &ok);
    assert_int_equal(ok, 1);
    assert_memory_equal(out, both.tri, (size_t)both.nf * 3 * sizeof *out);
    free(out);
    msc_mesh_free(&e);
    msc_mesh_free(&both);
    msc_mesh_free(&o);
    msc_mesh_free(&s);
}

/* A band of n quads around a circle of radius 2, width 1, cut into
 * triangles; with twist, it turns half a turn and its ends are glued
 * top-to-bottom (a Moebius strip), else it is an open cylinder. */
static msc_mesh band(int n, int twist)
{
    msc_mesh m = make(2 * n, 2 * n);
    const double pi = acos(-1.0);
    for (int i = 0; i < n; i++) {
        double t = 2 * pi * i / n;
        for (int side = 0; side < 2; side++) {
            double s = side ? -0.5 : 0.5, *p = m.xyz + 3 * (side * n + i);
            double r = twist ? 2 + s * cos(t / 2) : 2;
            p[0] = r * cos(t);
            p[1] = r * sin(t);
            p[2] = twist ? s * sin(t / 2) : s;
        }
    }
    for (int i = 0; i < n; i++) {
        int a = i, b = n + i, c = n + (i + 1) % n, d = (i + 1) % n;
        if (twist && i == n - 1) { /* the half turn: top meets bottom */
            c = 0;
            d = n;
        }
        const int q[6] = {a, b, c, a, c, d};
        memcpy(m.tri + 6 * i, q, sizeof q);
    }
    return m;
}

/* 5. Moebius strip: not orientable, still filled in; the same band without
 * the twist is orientable and comes back consistent. */
static void test_moebius(void **state)
{
    (void)state;
    msc_mesh tube = band(12, 0);
    assert_int_equal(bad_edges(tube.tri, tube.nf, NULL), 0);
    assert_orients_to(&tube, tube.tri, edit_some, 2);
    assert_orients_to(&tube, tube.tri, edit_all, 0);
    msc_mesh_free(&tube);

    msc_mesh mo = band(12, 1);
    int manifold;
    bad_edges(mo.tri, mo.nf, &manifold);
    assert_int_equal(manifold, mo.nf); /* rungs and diagonals; the rails are the boundary */
    for (uint64_t seed = 0; seed <= 3; seed++) {
        msc_mesh e = copy(&mo);
        if (seed)
            flip_some(e.tri, e.nf, seed, 1);
        int ok;
        int *out = orient(&e, &ok);
        assert_int_equal(ok, 0);
        assert_true(bad_edges(out, e.nf, NULL) >= 1);
        free(out);
        msc_mesh_free(&e);
    }
    msc_mesh_free(&mo);
}

/* 6a. Three triangles on one edge: no crash, each its own component. */
static void test_fin(void **state)
{
    (void)state;
    static const double fin_v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
    static const int fin_f[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    msc_mesh m = make(5, 3);
    memcpy(m.xyz, fin_v, sizeof fin_v);
    memcpy(m.tri, fin_f, sizeof fin_f);
    int ok;
    int *out = orient(&m, &ok);
    assert_int_equal(ok, 1);
    assert_memory_equal(out, fin_f, sizeof fin_f); /* flat, alone: as given */
    free(out);
    msc_mesh_free(&m);
}

/* 6b. A fin on an edge of a flipped-about octahedron makes that edge
 * non-manifold; the rest still comes back consistent and outward. */
static void test_nonmanifold_edge(void **state)
{
    (void)state;
    msc_mesh o = octa(), fin = make(1, 1);
    memcpy(fin.xyz, (double[3]){1, 1, 1}, 3 * sizeof(double));
    msc_mesh m = join(&o, &fin, (double[3]){0, 0, 0});
    memcpy(m.tri + 3 * o.nf, (int[3]){0, 2, 6}, 3 * sizeof(int)); /* on edge 0-2 */
    msc_mesh_free(&fin);
    for (uint64_t seed = 1; seed <= 4; seed++) {
        msc_mesh e = copy(&m);
        flip_some(e.tri, e.nf, seed, 1);
        int ok, manifold;
        int *out = orient(&e, &ok);
        assert_int_equal(ok, 1);
        assert_memory_equal(out, o.tri, (size_t)o.nf * 3 * sizeof *out);
        assert_int_equal(bad_edges(out, e.nf, &manifold), 0);
        assert_int_equal(manifold, 11); /* the octahedron's 12 but 0-2 */
        free(out);
        msc_mesh_free(&e);
    }
    /* the fin first, wound along 0 -> 2 like octahedron face 0: were the
     * edge crossed, the fin would join the octahedron and turn */
    memmove(m.tri + 3, m.tri, 3 * (size_t)o.nf * sizeof *m.tri);
    memcpy(m.tri, (int[3]){0, 2, 6}, 3 * sizeof(int));
    for (uint64_t seed = 1; seed <= 4; seed++) {
        msc_mesh e = copy(&m);
        flip_some(e.tri, e.nf, seed, 0);
        int ok;
        int *out = orient(&e, &ok);
        assert_int_equal(ok, 1);
        assert_memory_equal(out, m.tri, (size_t)m.nf * 3 * sizeof *out);
        free(out);
        msc_mesh_free(&e);
    }
    msc_mesh_free(&m);
    msc_mesh_free(&o);
}

/* 6c. Degenerate faces (a repeated vertex) take part in no adjacency. A
 * degenerate face runs its one real edge both ways, so counted there it
 * would make that edge non-manifold: on the only edge joining two
 * triangles it would cut them apart, on a boundary edge of an open
 * octahedron it would do no harm. Either way it is left as it is. */
static void test_degenerate_face(void **state)
{
    (void)state;
    /* two triangles on edge 0-1, the second wound like the first */
    msc_mesh two = make(4, 3);
    memcpy(two.xyz, (double[12]){0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0}, 12 * sizeof(double));
    memcpy(two.tri, (int[9]){0, 1, 1, 0, 1, 2, 0, 1, 3}, 9 * sizeof(int));
    int ok;
    int *out = orient(&two, &ok);
    assert_int_equal(ok, 1);
    assert_memory_equal(out, ((int[9]){0, 1, 1, 0, 1, 2, 0, 3, 1}), 9 * sizeof(int));
    free(out);
    msc_mesh_free(&two);

    msc_mesh o = octa(), m = make(6, 8);
    memcpy(m.xyz, o.xyz, 6 * 3 * sizeof(double));
    memcpy(m.tri, (int[3]){0, 2, 2}, 3 * sizeof(int));
    /* the octahedron without face 4 (2 0 5), so edge 0-2 is on the boundary */
    memcpy(m.tri + 3, o.tri, 4 * 3 * sizeof(int));
    memcpy(m.tri + 15, o.tri + 15, 3 * 3 * sizeof(int));
    msc_mesh want = copy(&m);
    for (uint64_t seed = 1; seed <= 4; seed++)
        assert_orients_to(&m, want.tri, edit_some_but_first, seed);
    assert_orients_to(&m, want.tri, edit_all, 0);
    msc_mesh_free(&want);
    msc_mesh_free(&m);
    msc_mesh_free(&o);
}

/* 7. NULL and empty input: MSC_EINPUT with a message, output untouched. */
static void test_bad_input(void **state)
{
    (void)state;
    msc_mesh o = octa();
    int out[24], ok = 7;
    memset(out, 0x5a, sizeof out);
    msc_mesh cases[5];
    for (int i = 0; i < 5; i++)
        cases[i] = o;
    cases[0].nv = 0;
    cases[1].nf = 0;
    cases[2].xyz = NULL;
    cases[3].tri = NULL;
    int bad_tri[24];
    memcpy(bad_tri, octa_f, sizeof bad_tri);
    bad_tri[13] = 6;
    cases[4].tri = bad_tri;
    for (int i = 0; i < 6; i++) {
        msc_err err = {0};
        int rc = i < 5 ? msc_mesh_orient(&cases[i], out, &ok, &err)
                       : msc_mesh_orient(NULL, out, &ok, &err);
        assert_int_equal(rc, MSC_EINPUT);
        assert_int_equal(err.code, MSC_EINPUT);
        assert_true(err.msg[0] != '\0');
    }
    msc_err err = {0};
    assert_int_equal(msc_mesh_orient(&o, NULL, &ok, &err), MSC_EINPUT);
    assert_int_equal(ok, 7);
    for (size_t i = 0; i < sizeof out; i++)
        assert_int_equal(((unsigned char *)out)[i], 0x5a);
    /* orientable and err may be NULL */
    assert_int_equal(msc_mesh_orient(&o, out, NULL, NULL), MSC_OK);
    assert_memory_equal(out, octa_f, sizeof octa_f);
    assert_int_equal(msc_mesh_orient(NULL, out, NULL, NULL), MSC_EINPUT);
    msc_mesh_free(&o);
}

static size_t address_space(void)
{
    unsigned long pages = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (f) {
        if (fscanf(f, "%lu", &pages) != 1)
            pages = 0;
        fclose(f);
    }
    return pages * (size_t)sysconf(_SC_PAGESIZE);
}

/* Under growing address-space limits the call either succeeds (with the
 * right answer) or fails with MSC_ENOMEM: never a crash. */
static void test_out_of_memory(void **state)
{
    (void)state;
#ifdef __SANITIZE_ADDRESS__
    skip(); /* an address-space limit leaves AddressSanitizer no room */
#endif
    msc_mesh m = icosphere(24), e = copy(&m); /* 11520 faces, ~0.7 MB of work */
    flip_some(e.tri, e.nf, 4, 1);
    int *out = malloc((size_t)m.nf * 3 * sizeof *out);
    assert_non_null(out);
    int ok = 0, nomem = 0;
    for (int step = 0; step < 40; step++) {
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            struct rlimit lim;
            lim.rlim_cur = lim.rlim_max = address_space() + (size_t)step * 32 * 1024;
            setrlimit(RLIMIT_AS, &lim);
            int orientable = -1;
            msc_err err = {0};
            int rc = msc_mesh_orient(&e, out, &orientable, &err);
            _exit(rc == MSC_OK && orientable == 1 &&
                  memcmp(out, m.tri, (size_t)m.nf * 3 * sizeof *out) == 0 ? 0
                  : rc == MSC_ENOMEM ? 1 : 2);
        }
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        assert_true(WIFEXITED(status));
        assert_true(WEXITSTATUS(status) <= 1);
        ok += WEXITSTATUS(status) == 0;
        nomem += WEXITSTATUS(status) == 1;
    }
    assert_true(ok > 0 && nomem > 0);
    free(out);
    msc_mesh_free(&e);
    msc_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_outward_unchanged),
        cmocka_unit_test(test_random_flips),
        cmocka_unit_test(test_in_place),
        cmocka_unit_test(test_inverted),
        cmocka_unit_test(test_open_sheet),
        cmocka_unit_test(test_sphere_with_hole),
        cmocka_unit_test(test_two_components),
        cmocka_unit_test(test_moebius),
        cmocka_unit_test(test_fin),
        cmocka_unit_test(test_nonmanifold_edge),
        cmocka_unit_test(test_degenerate_face),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_out_of_memory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
