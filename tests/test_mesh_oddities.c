/* Tests of msc_mesh_oddities_find and _describe (core/mesh/mesh_oddities.c):
 * each kind counted on small meshes built here, none on a clean one, and
 * the sentences that tell a user what was found and what is done. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "msc/mesh_oddities.h"

static const double XYZ[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 5, 5, 5};

static msc_mesh mesh(int nv, const int *tri, int nf)
{
    return (msc_mesh){nv, nf, (double *)XYZ, (int *)tri};
}

static msc_mesh_oddities find(msc_mesh m)
{
    msc_mesh_oddities o;
    msc_err err = {0};
    assert_int_equal(msc_mesh_oddities_find(&m, &o, &err), MSC_OK);
    return o;
}

static void test_clean_tetrahedron(void **state)
{
    (void)state;
    static const int tet[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    msc_mesh_oddities o = find(mesh(4, tet, 4));
    assert_int_equal(o.shared_edges, 0);
    assert_int_equal(o.isolated_vertices, 0);
    assert_int_equal(o.duplicate_faces, 0);
    char text[MSC_ODDITY_KINDS][MSC_WARNING_MAX];
    assert_int_equal(msc_mesh_oddities_describe(&o, text), 0);
}

static void test_each_kind(void **state)
{
    (void)state;
    /* three triangles on edge 0-1 */
    static const int fin[] = {0, 1, 2, 1, 0, 4, 0, 1, 3};
    msc_mesh_oddities o = find(mesh(5, fin, 3));
    assert_int_equal(o.shared_edges, 1);
    assert_int_equal(o.isolated_vertices, 0);
    assert_int_equal(o.duplicate_faces, 0);
    /* a tetrahedron, one face twice (in another winding), vertices 4 and 5
     * in no triangle: the copy is a duplicate, not three shared edges */
    static const int dup[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 1, 0, 2};
    o = find(mesh(6, dup, 5));
    assert_int_equal(o.shared_edges, 0);
    assert_int_equal(o.isolated_vertices, 2);
    assert_int_equal(o.duplicate_faces, 1);
}

static void test_describe(void **state)
{
    (void)state;
    char text[MSC_ODDITY_KINDS][MSC_WARNING_MAX];
    msc_mesh_oddities o = {.shared_edges = 1, .isolated_vertices = 12, .duplicate_faces = 3};
    assert_int_equal(msc_mesh_oddities_describe(&o, text), 3);
    assert_non_null(strstr(text[0], "1 edge is shared by 3 or more triangles"));
    assert_non_null(strstr(text[0], "kept"));
    assert_non_null(strstr(text[1], "12 vertices are in no triangle"));
    assert_non_null(strstr(text[1], "mask them out"));
    assert_non_null(strstr(text[2], "3 triangles repeat the 3 vertices of an earlier one"));
    o = (msc_mesh_oddities){.isolated_vertices = 1};
    assert_int_equal(msc_mesh_oddities_describe(&o, text), 1);
    assert_non_null(strstr(text[0], "1 vertex is in no triangle: it takes no part"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_tetrahedron),
        cmocka_unit_test(test_each_kind),
        cmocka_unit_test(test_describe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
