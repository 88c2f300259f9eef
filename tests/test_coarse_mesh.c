/* The fold judge's coarse triangulation (core/vertexmap/coarse_mesh.c) on a
 * synthetic humanoid (a closed surface of genus 0, wound outward): about
 * the asked number of seeds, the kept vertices among them, each at its
 * own position, triangles that face outward as the surface under them does
 * and close up into a sphere again; asked for far more seeds than it has
 * vertices, the mesh comes back as it was (every vertex a seed, every
 * triangle its own); the same answer twice. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/mesh_orient.h"
#include "msc/msc.h"
#include "synth/synth.h"
#include "util/vec3.h"
#include "vertexmap/coarse_mesh.h"

typedef struct fixture {
    msc_synth_collection c;
    msc_mesh wound; /* shape 0 with its triangles wound outward */
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.n_shapes = 1;
    sp.target_vertices = 8000;
    msc_err err = {0};
    if (!f || msc_synth_generate(&sp, &f->c, &err))
        return -1;
    const msc_mesh *m = &f->c.shape[0].mesh;
    int orientable = 0;
    f->wound = (msc_mesh){m->nv, m->nf, m->xyz,
                          malloc((size_t)m->nf * 3 * sizeof(int))};
    if (!f->wound.tri || msc_mesh_orient(m, f->wound.tri, &orientable, &err) ||
        !orientable)
        return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    free(f->wound.tri);
    msc_synth_free(&f->c);
    free(f);
    return 0;
}

static void face_normal(const msc_mesh *m, const int *t, double n[3])
{
    double e1[3], e2[3];
    sub3(m->xyz + 3 * t[1], m->xyz + 3 * t[0], e1);
    sub3(m->xyz + 3 * t[2], m->xyz + 3 * t[0], e2);
    cross3(e1, e2, n);
}

static int cmp_edge(const void *x, const void *y)
{
    const int *a = x, *b = y;
    return a[0] != b[0] ? (a[0] > b[0]) - (a[0] < b[0])
                        : (a[1] > b[1]) - (a[1] < b[1]);
}

static void test_coarse(void **state)
{
    fixture *f = *state;
    const msc_mesh *m = &f->wound;
    int keep[3] = {17, m->nv / 2, m->nv - 1};
    msc_mesh c;
    int *orig;
    msc_err err = {0};
    assert_int_equal(msc_coarse_mesh(m, 1000, keep, 3, &c, &orig, &err), 0);
    assert_in_range(c.nv, 500, 2000);
    for (int i = 0; i < c.nv; i++) {
        assert_true(i == 0 || orig[i] > orig[i - 1]);
        assert_memory_equal(c.xyz + 3 * i, m->xyz + 3 * orig[i],
                            3 * sizeof(double));
    }
    for (int k = 0; k < 3; k++) {
        int found = 0;
        for (int i = 0; i < c.nv; i++)
            found |= orig[i] == keep[k];
        assert_true(found);
    }
    /* outward: against the area-weighted normal of the fine surface at the
     * three seeds */
    double *vn = calloc((size_t)m->nv * 3, sizeof *vn);
    assert_non_null(vn);
    for (int t = 0; t < m->nf; t++) {
        double n[3];
        face_normal(m, m->tri + 3 * t, n);
        for (int k = 0; k < 3; k++)
            for (int d = 0; d < 3; d++)
                vn[3 * m->tri[3 * t + k] + d] += n[d];
    }
    int outward = 0;
    for (int t = 0; t < c.nf; t++) {
        double n[3], s = 0;
        face_normal(&c, c.tri + 3 * t, n);
        for (int k = 0; k < 3; k++)
            s += dot3(n, vn + 3 * orig[c.tri[3 * t + k]]);
        outward += s > 0;
    }
    free(vn);
    assert_true(outward >= c.nf - c.nf / 100);
    /* a closed surface again: every edge on two triangles, once each way,
     * for nearly all edges, and V - E + F = 2 up to a few defects */
    int *e = malloc((size_t)c.nf * 6 * sizeof *e);
    assert_non_null(e);
    for (int t = 0; t < c.nf; t++)
        for (int k = 0; k < 3; k++) {
            e[6 * t + 2 * k] = c.tri[3 * t + k];
            e[6 * t + 2 * k + 1] = c.tri[3 * t + (k + 1) % 3];
        }
    qsort(e, (size_t)c.nf * 3, 2 * sizeof *e, cmp_edge);
    int paired = 0;
    for (int i = 0; i < c.nf * 3; i++) {
        int rev[2] = {e[2 * i + 1], e[2 * i]};
        paired += bsearch(rev, e, (size_t)c.nf * 3, 2 * sizeof *e,
                          cmp_edge) != NULL;
    }
    free(e);
    assert_true(paired >= 3 * c.nf - 3 * c.nf / 100);
    int used = 0;
    char *on = calloc((size_t)c.nv, 1);
    assert_non_null(on);
    for (int i = 0; i < 3 * c.nf; i++)
        on[c.tri[i]] = 1;
    for (int i = 0; i < c.nv; i++)
        used += on[i];
    free(on);
    int euler = used - 3 * c.nf / 2 + c.nf;
    assert_true(euler >= -8 && euler <= 12);

    msc_mesh again;
    int *orig2;
    assert_int_equal(msc_coarse_mesh(m, 1000, keep, 3, &again, &orig2, &err),
                     0);
    assert_int_equal(again.nv, c.nv);
    assert_int_equal(again.nf, c.nf);
    assert_memory_equal(again.tri, c.tri, (size_t)c.nf * 3 * sizeof(int));
    assert_memory_equal(orig2, orig, (size_t)c.nv * sizeof(int));
    msc_mesh_free(&again);
    free(orig2);
    msc_mesh_free(&c);
    free(orig);
}

static void test_already_coarse(void **state)
{
    fixture *f = *state;
    const msc_mesh *m = &f->wound;
    msc_mesh c;
    int *orig;
    msc_err err = {0};
    assert_int_equal(msc_coarse_mesh(m, 100 * m->nv, NULL, 0, &c, &orig, &err),
                     0);
    char *on = calloc((size_t)m->nv, 1);
    assert_non_null(on);
    for (int i = 0; i < 3 * m->nf; i++)
        on[m->tri[i]] = 1;
    int used = 0;
    for (int v = 0; v < m->nv; v++)
        used += on[v];
    free(on);
    assert_int_equal(c.nv, used); /* the vertices of triangles, all */
    assert_int_equal(c.nf, m->nf);
    for (int i = 0; i < 3 * c.nf; i++) /* in the mesh's numbering */
        c.tri[i] = orig[c.tri[i]];
    /* each triangle once, wound as it was (the order may differ) */
    char *seen = calloc((size_t)m->nf, 1);
    assert_non_null(seen);
    for (int t = 0; t < c.nf; t++) {
        int found = -1;
        for (int s = 0; s < m->nf && found < 0; s++)
            for (int r = 0; r < 3 && found < 0; r++)
                if (!seen[s] && c.tri[3 * t] == m->tri[3 * s + r] &&
                    c.tri[3 * t + 1] == m->tri[3 * s + (r + 1) % 3] &&
                    c.tri[3 * t + 2] == m->tri[3 * s + (r + 2) % 3])
                    found = s;
        assert_true(found >= 0);
        seen[found] = 1;
    }
    free(seen);
    msc_mesh_free(&c);
    free(orig);
}

static void test_refuses(void **state)
{
    fixture *f = *state;
    msc_mesh c;
    int *orig, bad = f->wound.nv;
    msc_err err = {0};
    assert_int_equal(msc_coarse_mesh(&f->wound, 100, &bad, 1, &c, &orig, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "outside"));
    assert_null(orig);
    assert_null(c.tri);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coarse),
        cmocka_unit_test(test_already_coarse),
        cmocka_unit_test(test_refuses),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
