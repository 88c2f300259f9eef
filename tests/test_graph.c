/* Tests of the per-pair graph (core/graph/graph.c): candidates are the enumeration's
 * top R in its order, each with the dense map and D of msc_dense_map; input
 * checks name the problem. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/enumerate.h"
#include "fake_profile.h"
#include "msc/dense.h"
#include "msc/graph.h"

/* a and a relabelled noisy copy b; inv (ns ints) gets the true map a -> b. */
static void make_pair(unsigned long long *rng, int ne, int ns, msc_profile *a,
                      msc_profile *b, int *inv)
{
    double *pts = malloc((size_t)ns * 3 * sizeof *pts);
    int *q = malloc((size_t)ns * sizeof *q);
    msc_fake_points(rng, ns, pts);
    assert_int_equal(msc_fake_profile(pts, ne, ns, a), 0);
    msc_fake_shuffle(rng, ne, q);
    for (int j = ne; j < ns; j++)
        q[j] = j;
    for (int j = 0; j < ns; j++)
        inv[q[j]] = j;
    assert_int_equal(msc_fake_profile_permuted(a, q, 1e-4, rng, b), 0);
    free(q);
    free(pts);
}

static void test_candidates(void **state)
{
    (void)state;
    enum { NE = 6, NS = 50, R = 16 };
    unsigned long long rng = 61;
    msc_profile a, b;
    int inv[NS];
    make_pair(&rng, NE, NS, &a, &b, inv);
    msc_pair_graph g;
    msc_err err;
    assert_int_equal(msc_graph_pair(&a, &b, R, NULL, &g, &err), MSC_OK);
    assert_int_equal(g.n, R);
    assert_int_equal(g.n_ext, NE);
    assert_int_equal(g.n_samples, NS);

    msc_ext_map maps[R];
    int nm;
    assert_int_equal(msc_enumerate_top(a.geo, NS, b.geo, NS, NE, R, maps, &nm,
                                       &err), MSC_OK);
    assert_int_equal(nm, R);
    for (int i = 0; i < R; i++) {
        assert_memory_equal(&g.c[i].map, &maps[i], sizeof maps[i]);
        int dense[NS];
        double D;
        assert_int_equal(msc_dense_map(&a, &b, maps[i].perm, dense, &D, &err),
                         MSC_OK);
        assert_memory_equal(g.c[i].dense, dense, sizeof dense);
        assert_true(g.c[i].D == D);
    }
    /* the planted map ranks first and its dense map is the relabelling */
    assert_memory_equal(g.c[0].map.perm, inv, NE * sizeof(int));
    assert_memory_equal(g.c[0].dense, inv, sizeof inv);
    assert_true(g.c[0].D < 1e-4);
    msc_pair_graph_free(&g);
    assert_null(g.c);
    msc_pair_graph_free(&g); /* freeing twice is harmless */
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
}

static void test_fewer_maps_than_r(void **state)
{
    (void)state;
    enum { NE = 3, NS = 12 };
    unsigned long long rng = 71;
    msc_profile a, b;
    int inv[NS];
    make_pair(&rng, NE, NS, &a, &b, inv);
    msc_pair_graph g;
    msc_err err;
    assert_int_equal(msc_graph_pair(&a, &b, 16, NULL, &g, &err), MSC_OK);
    assert_int_equal(g.n, 6);
    for (int i = 1; i < g.n; i++)
        assert_true(g.c[i - 1].map.d_iso <= g.c[i].map.d_iso);
    msc_pair_graph_free(&g);
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
}

static void test_errors(void **state)
{
    (void)state;
    unsigned long long rng = 81;
    double pts[3 * 12];
    msc_fake_points(&rng, 12, pts);
    msc_profile a, b, c;
    assert_int_equal(msc_fake_profile(pts, 4, 12, &a), 0);
    assert_int_equal(msc_fake_profile(pts, 5, 12, &b), 0);
    assert_int_equal(msc_fake_profile(pts, 4, 11, &c), 0);
    msc_pair_graph g;
    msc_err err;
    assert_int_equal(msc_graph_pair(&a, &b, 4, NULL, &g, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "4 and 5 extremities"));
    assert_int_equal(g.n, 0);
    assert_null(g.c);
    assert_int_equal(msc_graph_pair(&a, &c, 4, NULL, &g, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "12 and 11 dense samples"));
    assert_int_equal(msc_graph_pair(&a, &a, 0, NULL, &g, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "R = 0"));
    assert_int_equal(msc_graph_pair(&a, NULL, 4, NULL, &g, &err), MSC_EINPUT);
    assert_int_equal(msc_graph_pair(&a, &a, 4, NULL, NULL, &err), MSC_EINPUT);
    /* a failure in a candidate's dense map frees everything */
    a.geo[5 * 12 + 7] = -INFINITY; /* a dense sample, not an extremity */
    assert_int_equal(msc_graph_pair(&a, &a, 4, NULL, &g, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "candidate 0"));
    assert_null(g.c);
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
    msc_fake_profile_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_candidates),
        cmocka_unit_test(test_fewer_maps_than_r),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
