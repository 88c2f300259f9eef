/* Tests of mesh input (msc_mesh_read in all formats, malformed and hostile
 * files), validation, connected components, area and mean edge length.
 * Every file is built here; expected meshes are compared exactly (all
 * coordinates are representable in single precision). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "msc/mesh.h"

/* ---- known meshes ---- */

typedef struct shape {
    int nv, nf;
    const double *v;
    const int *f; /* triangles */
} shape;

static const double tetra_v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
static const int tetra_f[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
static const shape tetra = {4, 4, tetra_v, tetra_f};

static const double octa_v[] = {1.5, 0, 0, -1.25, 0, 0, 0, 0.75, 0,
                                0, -2, 0, 0, 0, 3.125, 0, 0, -0.5};
static const int octa_f[] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                             2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
static const shape octa = {6, 8, octa_v, octa_f};

/* Two tetrahedra sharing vertex 0: a pinched (non-manifold) vertex. */
static const double pinch_v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1,
                                 -1, 0, 0, 0, -1, 0, 0, 0, -1};
static const int pinch_f[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,
                              0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6};
static const shape pinch = {7, 8, pinch_v, pinch_f};

/* Three triangles on the edge 0-1: a non-manifold edge. */
static const double fin_v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
static const int fin_f[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
static const shape fin = {5, 3, fin_v, fin_f};

/* An open tube (two rings of 6): a surface with two boundary loops. */
static double tube_v[12 * 3];
static int tube_f[12 * 3];
static shape tube = {12, 12, tube_v, tube_f};

static void make_tube(void)
{
    const double c[6][2] = {{1, 0}, {0.5, 0.875}, {-0.5, 0.875}, {-1, 0}, {-0.5, -0.875},
                            {0.5, -0.875}};
    for (int r = 0; r < 2; r++)
        for (int i = 0; i < 6; i++) {
            tube_v[3 * (6 * r + i)] = c[i][0];
            tube_v[3 * (6 * r + i) + 1] = c[i][1];
            tube_v[3 * (6 * r + i) + 2] = r;
        }
    for (int i = 0; i < 6; i++) {
        int a = i, b = (i + 1) % 6, a2 = a + 6, b2 = b + 6;
        int *f = &tube_f[6 * i];
        f[0] = a, f[1] = b, f[2] = b2;
        f[3] = a, f[4] = b2, f[5] = a2;
    }
}

/* A tetrahedron and, apart from it, one triangle: two components. */
static const double two_v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 5, 5, 5, 6, 5, 5, 5, 6, 5};
static const int two_f[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 4, 5, 6};
static const shape two = {7, 5, two_v, two_f};

/* ---- writing files ---- */

typedef struct text {
    char *p;
    size_t n;
    FILE *f;
} text;

static FILE *text_open(text *t)
{
    t->p = NULL;
    t->n = 0;
    t->f = open_memstream(&t->p, &t->n);
    return t->f;
}

static char *text_close(text *t)
{
    fclose(t->f);
    return t->p;
}

/* s as an ascii PLY, OFF or OBJ file (malloc'ed text). */
static char *text_file(const shape *s, msc_format fmt)
{
    text t;
    FILE *f = text_open(&t);
    int obj = fmt == MSC_FORMAT_OBJ;
    if (fmt == MSC_FORMAT_PLY)
        fprintf(f, "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\n"
                "property float y\nproperty float z\nelement face %d\n"
                "property list uchar int vertex_indices\nend_header\n", s->nv, s->nf);
    else if (fmt == MSC_FORMAT_OFF)
        fprintf(f, "OFF\n%d %d 0\n", s->nv, s->nf);
    else
        fprintf(f, "# made by test_mesh\n");
    for (int i = 0; i < s->nv; i++)
        fprintf(f, "%s%g %g %g\n", obj ? "v " : "", s->v[3 * i], s->v[3 * i + 1],
                s->v[3 * i + 2]);
    for (int i = 0; i < s->nf; i++)
        fprintf(f, "%s %d %d %d\n", obj ? "f" : "3", s->f[3 * i] + obj, s->f[3 * i + 1] + obj,
                s->f[3 * i + 2] + obj);
    return text_close(&t);
}

typedef struct bytes {
    unsigned char p[4096];
    size_t n;
    int big;
} bytes;

static void put(bytes *b, const void *d, size_t n)
{
    assert_true(b->n + n <= sizeof b->p);
    /* Values are given in host (little-endian) order and flipped for big. */
    for (size_t i = 0; i < n; i++)
        b->p[b->n + i] = ((const unsigned char *)d)[b->big && n > 1 ? n - 1 - i : i];
    b->n += n;
}

static void put_text(bytes *b, const char *s)
{
    int big = b->big;
    b->big = 0;
    put(b, s, strlen(s));
    b->big = big;
}

static void put_f32(bytes *b, float v) { put(b, &v, 4); }
static void put_f64(bytes *b, double v) { put(b, &v, 8); }
static void put_i32(bytes *b, int32_t v) { put(b, &v, 4); }
static void put_i16(bytes *b, int16_t v) { put(b, &v, 2); }
static void put_u8(bytes *b, uint8_t v) { put(b, &v, 1); }

/* Binary PLY of s with a comment just before end_header (which OpenMesh
 * itself misreads) and extra properties of many types around the ones read. */
static void ply_binary(const shape *s, int big, bytes *b)
{
    char head[1024];
    b->n = 0;
    b->big = big;
    snprintf(head, sizeof head,
             "ply\nformat %s 1.0\ncomment extras around x y z\nelement vertex %d\n"
             "property uchar red\nproperty float x\nproperty double nx\nproperty float y\n"
             "property int ny\nproperty float z\nproperty short flags\n"
             "element face %d\n"
             "property list uchar int vertex_indices\nproperty double quality\n"
             "property uchar red\n"
             "comment last line before end_header\nend_header\n",
             big ? "binary_big_endian" : "binary_little_endian", s->nv, s->nf);
    put_text(b, head);
    for (int i = 0; i < s->nv; i++) {
        put_u8(b, 200);
        put_f32(b, (float)s->v[3 * i]);
        put_f64(b, -1.5);
        put_f32(b, (float)s->v[3 * i + 1]);
        put_i32(b, -7);
        put_f32(b, (float)s->v[3 * i + 2]);
        put_i16(b, 12345);
    }
    for (int i = 0; i < s->nf; i++) {
        put_u8(b, 3);
        for (int k = 0; k < 3; k++)
            put_i32(b, s->f[3 * i + k]);
        put_f64(b, 0.25);
        put_u8(b, 9);
    }
}

/* ---- checking ---- */

static void expect_shape(const msc_mesh *m, const shape *s)
{
    assert_int_equal(m->nv, s->nv);
    assert_int_equal(m->nf, s->nf);
    for (int i = 0; i < 3 * s->nv; i++)
        assert_true(m->xyz[i] == s->v[i]);
    for (int i = 0; i < 3 * s->nf; i++)
        assert_int_equal(m->tri[i], s->f[i]);
}

static int read_text(const char *data, msc_format fmt, const msc_read_options *opt,
                     msc_mesh *m, msc_err *err)
{
    return msc_mesh_read(data, strlen(data), fmt, opt, m, err);
}

/* len bytes of data read as fmt give exactly s. */
static void expect_bytes_ok(const void *data, size_t len, msc_format fmt, const shape *s)
{
    msc_mesh m;
    msc_err err = {0};
    int rc = msc_mesh_read(data, len, fmt, NULL, &m, &err);
    if (rc)
        print_error("read failed: %s\n", err.msg);
    assert_int_equal(rc, MSC_OK);
    expect_shape(&m, s);
    msc_mesh_free(&m);
}

static void expect_read_ok(const char *data, msc_format fmt, const shape *s)
{
    expect_bytes_ok(data, strlen(data), fmt, s);
}

/* Fails with code and a message holding both fragments; *out stays empty. */
static void expect_read_fail(const void *data, size_t len, msc_format fmt,
                             const msc_read_options *opt, int code, const char *frag1,
                             const char *frag2)
{
    msc_mesh m;
    msc_err err = {0};
    int rc = msc_mesh_read(data, len, fmt, opt, &m, &err);
    if (rc != code || !strstr(err.msg, frag1) || (frag2 && !strstr(err.msg, frag2)))
        print_error("rc=%d msg=%s\nwanted %d with '%s' and '%s'\n", rc, err.msg, code, frag1,
                    frag2 ? frag2 : "");
    assert_int_equal(rc, code);
    assert_non_null(strstr(err.msg, frag1));
    if (frag2)
        assert_non_null(strstr(err.msg, frag2));
    assert_int_equal(m.nv, 0);
    assert_null(m.xyz);
    assert_null(m.tri);
}

static void expect_text_fail(const char *data, msc_format fmt, const char *frag1,
                             const char *frag2)
{
    expect_read_fail(data, strlen(data), fmt, NULL, MSC_EINPUT, frag1, frag2);
}

/* A file (after a fixed prefix) that must fail with both fragments. */
typedef struct fail_case {
    const char *data, *frag1, *frag2;
} fail_case;

static void expect_cases(const char *prefix, const fail_case *c, size_t n, msc_format fmt)
{
    char buf[1024];
    for (size_t i = 0; i < n; i++) {
        snprintf(buf, sizeof buf, "%s%s", prefix, c[i].data);
        expect_text_fail(buf, fmt, c[i].frag1, c[i].frag2);
    }
}

/* ---- reading good files ---- */

static void test_ascii_ply(void **state)
{
    (void)state;
    char *d = text_file(&octa, MSC_FORMAT_PLY);
    expect_read_ok(d, MSC_FORMAT_PLY, &octa);
    expect_read_ok(d, MSC_FORMAT_AUTO, &octa);
    free(d);
}

static void test_binary_ply_round_trip(void **state)
{
    (void)state;
    bytes b;
    for (int big = 0; big < 2; big++) {
        ply_binary(&octa, big, &b);
        expect_bytes_ok(b.p, b.n, MSC_FORMAT_AUTO, &octa);
        /* Every cut of the body fails cleanly: early cuts in the header
         * check (counts the bytes cannot hold), later ones in the body scan. */
        size_t body = b.n - (size_t)octa.nf * (8 + 1 + 12 + 1) - (size_t)octa.nv * 27;
        for (size_t cut = body; cut < b.n; cut += 7)
            expect_read_fail(b.p, cut, MSC_FORMAT_PLY, NULL, MSC_EINPUT, "truncated", NULL);
        expect_read_fail(b.p, b.n - 1, MSC_FORMAT_PLY, NULL, MSC_EINPUT,
                         "ends inside face 7 of 8", NULL);
    }
}

/* Elements OpenMesh only skips, before, between and after the ones it reads;
 * CRLF line ends. */
static void test_ply_extra_elements(void **state)
{
    (void)state;
    expect_read_ok("ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty float x\r\n"
                   "property uchar red\r\nproperty float y\r\nproperty float z\r\n"
                   "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\n"
                   "element face 4\r\nproperty list uchar int vertex_indices\r\n"
                   "property uchar red\r\nelement tail 1\r\n"
                   "property list uchar float junk\r\nend_header\r\n"
                   "0 7 0 0\r\n1 7 0 0\r\n0 7 1 0\r\n0 7 0 1\r\n0 1\r\n"
                   "3 0 2 1 9\r\n3 0 1 3 9\r\n3 0 3 2 9\r\n3 1 2 3 9\r\n2 1.5 1\r\n",
                   MSC_FORMAT_AUTO, &tetra);
    /* 16-bit list types, which OpenMesh cannot name as list counts. */
    expect_read_ok("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 4\n"
                   "property list int16 ushort vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                   MSC_FORMAT_PLY, &tetra);
    bytes b = {.n = 0, .big = 1};
    put_text(&b, "ply\nformat binary_big_endian 1.0\nelement other 2\nproperty double q\n"
             "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 4\nproperty list int uint vertex_indices\nend_header\n");
    put_f64(&b, 1);
    put_f64(&b, 2);
    for (int i = 0; i < 12; i++)
        put_f32(&b, (float)tetra_v[i]);
    for (int i = 0; i < 4; i++) {
        put_i32(&b, 3);
        for (int k = 0; k < 3; k++)
            put_i32(&b, tetra_f[3 * i + k]);
    }
    expect_bytes_ok(b.p, b.n, MSC_FORMAT_AUTO, &tetra);
}

/* Every integer type as list count and item: ascii reads them all; binary
 * all but the 16-bit ones, which OpenMesh 9 cannot read. */
static void test_ply_list_types(void **state)
{
    (void)state;
    static const char *const names[] = {"char", "uchar", "short", "ushort", "int", "uint",
                                        "int8", "uint8", "int16", "uint16", "int32", "uint32"};
    static const int size[] = {1, 1, 2, 2, 4, 4, 1, 1, 2, 2, 4, 4};
    char buf[1024];
    for (int c = 0; c < 12; c++)
        for (int i = 0; i < 12; i++) {
            snprintf(buf, sizeof buf, "ply\nformat ascii 1.0\nelement vertex 4\n"
                     "property float x\nproperty float y\nproperty float z\nelement face 4\n"
                     "property list %s %s vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                     "0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n", names[c], names[i]);
            expect_read_ok(buf, MSC_FORMAT_PLY, &tetra);
            bytes b = {.n = 0, .big = 0};
            snprintf(buf, sizeof buf, "ply\nformat binary_little_endian 1.0\n"
                     "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                     "element face 4\nproperty list %s %s vertex_indices\nend_header\n",
                     names[c], names[i]);
            put_text(&b, buf);
            for (int k = 0; k < 12; k++)
                put_f32(&b, (float)tetra_v[k]);
            for (int f = 0; f < 4; f++) {
                put(&b, &(int32_t){3}, (size_t)size[c]);
                for (int k = 0; k < 3; k++)
                    put(&b, &(int32_t){tetra_f[3 * f + k]}, (size_t)size[i]);
            }
            msc_mesh m;
            msc_err err = {0};
            int rc = msc_mesh_read(b.p, b.n, MSC_FORMAT_PLY, NULL, &m, &err);
            if (size[c] == 2 || size[i] == 2) {
                assert_int_equal(rc, MSC_EINPUT);
                assert_non_null(strstr(err.msg, "16-bit"));
            } else {
                assert_int_equal(rc, MSC_OK);
                expect_shape(&m, &tetra);
                msc_mesh_free(&m);
            }
        }
}

static void test_ascii_off(void **state)
{
    (void)state;
    char *d = text_file(&octa, MSC_FORMAT_OFF);
    expect_read_ok(d, MSC_FORMAT_OFF, &octa);
    expect_read_ok(d, MSC_FORMAT_AUTO, &octa);
    free(d);
    /* NOFF: normals on the vertex lines are skipped; counts on the header
     * line, as ModelNet writes them, are accepted. */
    expect_read_ok("NOFF\n4 4 0\n0 0 0 1 1 1\n1 0 0 1 1 1\n0 1 0 1 1 1\n0 0 1 1 1 1\n"
                   "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n", MSC_FORMAT_AUTO, &tetra);
    expect_read_ok("OFF4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n"
                   "3 1 2 3\n", MSC_FORMAT_AUTO, &tetra);
    expect_read_ok("OFF 4 4 0\n\n0 0 0\n1 0 0\n\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n"
                   "3 1 2 3\n", MSC_FORMAT_OFF, &tetra);
}

static void test_obj_quads_and_corners(void **state)
{
    (void)state;
    /* A unit cube of quads, with texture and normal parts, negative
     * (relative) indices, a vertex after the faces that use it, and a
     * material library named /dev/zero, which OpenMesh would read forever. */
    const char *cube =
        "mtllib /dev/zero\n"
        "# cube\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\n"
        "vt 0 0\nvn 0 0 1\n"
        "usemtl none\n"
        "f 1/1/1 4/1/1 3/1/1 2/1/1\n"
        "f 5//1 6//1 7//1 8//1\n"
        "f -7 -6 6 5\n"
        "f 2 3 7 6\n"
        "f 3 4 8 7\n"
        "f 4/1 1/1 5/1 8/1\n"
        "v 0 1 1\n";
    static const double cv[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    static const int cf[] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                             1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    const shape s = {8, 12, cv, cf};
    expect_read_ok(cube, MSC_FORMAT_OBJ, &s);
    expect_read_ok(cube, MSC_FORMAT_AUTO, &s);
    char *d = text_file(&octa, MSC_FORMAT_OBJ);
    expect_read_ok(d, MSC_FORMAT_AUTO, &octa);
    free(d);
}

static void test_quads_fan_in_ply_and_off(void **state)
{
    (void)state;
    static const double qv[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1};
    static const int qf[] = {0, 1, 2, 0, 2, 3, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
    const shape s = {5, 6, qv, qf};
    expect_read_ok("ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 5\n"
                   "property list uchar int vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n"
                   "4 0 1 2 3\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n", MSC_FORMAT_PLY, &s);
    expect_read_ok("OFF\n5 5 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n"
                   "4 0 1 2 3\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n", MSC_FORMAT_OFF, &s);
}

/* Non-manifold spots make OpenMesh duplicate vertices when it builds its
 * topology; the result must still be the file's vertices and faces. */
static void test_nonmanifold_in_file_order(void **state)
{
    (void)state;
    const shape *shapes[] = {&pinch, &fin, &tube};
    for (int i = 0; i < 3; i++) {
        static const msc_format fmts[] = {MSC_FORMAT_PLY, MSC_FORMAT_OFF, MSC_FORMAT_OBJ};
        for (int k = 0; k < 3; k++) {
            char *d = text_file(shapes[i], fmts[k]);
            expect_read_ok(d, fmts[k], shapes[i]);
            free(d);
        }
        bytes b;
        ply_binary(shapes[i], 1, &b);
        expect_bytes_ok(b.p, b.n, MSC_FORMAT_PLY, shapes[i]);
    }
}

static void test_degenerate_faces_dropped(void **state)
{
    (void)state;
    /* "3 0 0 1" and "2 1 2" give no triangle; the quad 0 1 1 2 gives one. */
    static const int f[] = {0, 1, 2, 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    const shape s = {4, 5, tetra_v, f};
    expect_read_ok("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 7\n"
                   "property list uchar int vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                   "4 0 1 1 2\n3 0 0 1\n3 0 2 1\n2 1 2\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                   MSC_FORMAT_PLY, &s);
    /* OBJ drops repeated corners before triangulating, as OpenMesh does. */
    expect_read_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                   "f 1 2 2 3\nf 1 1 2\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
                   MSC_FORMAT_OBJ, &s);
}

/* ---- hostile and malformed input ---- */

static void test_ply_guards_reach_reader(void **state)
{
    (void)state;
    expect_text_fail("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                     "comment and no end\n", MSC_FORMAT_AUTO, "no end_header", NULL);
    expect_text_fail("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                     "0 0 0\n1 0 0\n", MSC_FORMAT_AUTO, "line 5", "keyword '0'");
    expect_text_fail("ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\n"
                     "end_header\n0\n", MSC_FORMAT_PLY, "line 3", "before any 'element'");
    expect_text_fail("ply\nformat ascii 1.0\nelement vertex abc\nproperty float x\n"
                     "end_header\n", MSC_FORMAT_PLY, "line 3", "not a number");
    expect_text_fail("ply\nformat ascii 1.0\nelement vertex 4294967297\nproperty float x\n"
                     "end_header\n", MSC_FORMAT_PLY, "line 3", "too large");
    expect_text_fail("ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                     "property float x\nproperty float y\nproperty float z\nend_header\n"
                     "abcdefghijkl", MSC_FORMAT_PLY, "line 3", "hold at most 1");
    expect_text_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n"
                     "end_header\n0\n", MSC_FORMAT_PLY, "line 4", "'quad'");
}

static const char ply3_head[] =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

static void test_ply_body_guards(void **state)
{
    (void)state;
    static const fail_case cases[] = {
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "line 13", "face 0 refers to vertex 7 but the "
         "file has 3 vertices"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "line 13", "refers to vertex -1"},
        {"0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1 has a non-finite "
         "coordinate (nan)"},
        {"0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", "vertex 1 has a non-finite", "(inf)"},
        {"0 0 0\n1 0 1e39\n0 1 0\n3 0 1 2\n", "vertex 1 has a non-finite", "(1e39)"},
        {"0 0 0\n1 0 0x1\n0 1 0\n3 0 1 2\n", "line 11", "expected a coordinate, found '0x1'"},
        {"0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1 has fewer values"},
        {"0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1 has more values"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "line 13", "face 0 has fewer values"},
        {"0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n", "line 13", "at most 1024"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n", "line 13", "expected an integer, found '2.5'"},
        /* Blank padding gets past the header's bound on the counts. */
        {"0 0 0\n1 0 0\n                    \n", "ends inside vertex 2 of 3", NULL},
        {"0 0 0\n1 0 0\n0 1 0\n        \n", "ends inside face 0 of 1", NULL},
    };
    expect_cases(ply3_head, cases, sizeof cases / sizeof cases[0], MSC_FORMAT_PLY);
}

static void test_binary_ply_bad_values(void **state)
{
    (void)state;
    for (int big = 0; big < 2; big++) {
        bytes b;
        size_t face0 = 0;
        ply_binary(&tetra, big, &b);
        /* Vertex 1's x is at: header, one 27-byte vertex record, then red. */
        size_t head = b.n - 4 * 27 - 4 * 22;
        bytes v = {.n = 0, .big = big};
        put_f32(&v, NAN);
        memcpy(b.p + head + 27 + 1, v.p, 4);
        expect_read_fail(b.p, b.n, MSC_FORMAT_PLY, NULL, MSC_EINPUT,
                         "vertex 1 has a non-finite coordinate (nan)", NULL);
        /* An index past the vertices, in face 2. */
        ply_binary(&tetra, big, &b);
        face0 = head + 4 * 27;
        v.n = 0;
        put_i32(&v, 40);
        memcpy(b.p + face0 + 2 * 22 + 1 + 4, v.p, 4);
        expect_read_fail(b.p, b.n, MSC_FORMAT_PLY, NULL, MSC_EINPUT,
                         "face 2 refers to vertex 40 but the file has 4 vertices", NULL);
        /* A list count of 255 with too few bytes behind it. */
        ply_binary(&tetra, big, &b);
        b.p[face0 + 3 * 22] = 255;
        expect_read_fail(b.p, b.n, MSC_FORMAT_PLY, NULL, MSC_EINPUT,
                         "ends inside face 3 of 4", NULL);
    }
}

static void test_off_guards(void **state)
{
    (void)state;
    static const fail_case cases[] = {
        {"OFF BINARY\n3 1 0\n", "binary OFF", "convert"},
        {"4OFF\n1 0 0\n0 0 0 1\n", "line 1", "'4OFF'"},
        {"OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
         "ends after 1 of 2000000000 faces", NULL},
        {"OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "line 2",
         "4000000000 is out of range"},
        {"OFF\n3000000000 1 0\n", "line 2", "out of range"},
        {"OFF\n3 1\n0 0 0\n", "line 2", "three counts"},
        {"OFF\n3 1 0 7\n0 0 0\n", "line 2", "found more"},
        {"OFF\n# comment\n3 1 0\n", "line 2", "expected an integer, found '#'"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n", "ends after 2 of 3 vertices", NULL},
        {"OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "line 4",
         "vertex 1 has a non-finite coordinate (nan)"},
        {"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "line 4", "three coordinates"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "line 6",
         "face 0 refers to vertex 3 but the file has 3 vertices"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n", "line 6", "face colors"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "line 6", "fewer than its 3"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000 0 1\n", "line 6", "at most 1024"},
    };
    expect_cases("", cases, sizeof cases / sizeof cases[0], MSC_FORMAT_OFF);
}

static void test_obj_guards(void **state)
{
    (void)state;
    static const fail_case cases[] = {
        {"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "line 2",
         "vertex 1 has a non-finite coordinate (nan)"},
        {"v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", "line 2", "three coordinates"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4", "index '4' is out of range"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "line 4", "index '0'"},
        {"v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n", "line 3", "'-3'"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "line 4", "found 'x'"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n", "line 4", "three parts"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/x\n", "line 4", "found 'x'"},
        {"v 0 0 0\nvt 0 nan\n", "line 2", "texture coordinate"},
    };
    expect_cases("", cases, sizeof cases / sizeof cases[0], MSC_FORMAT_AUTO);
    /* A face of 1025 corners. */
    text t;
    FILE *f = text_open(&t);
    fprintf(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
    for (int i = 0; i < 1025; i++)
        fprintf(f, " %d", 1 + i % 3);
    fprintf(f, "\n");
    char *d = text_close(&t);
    expect_text_fail(d, MSC_FORMAT_OBJ, "line 4", "at most 1024");
    free(d);
}

static void test_unknown_and_empty(void **state)
{
    (void)state;
    /* told by the bytes, so the message offers no renaming */
    expect_text_fail("mesh 1\nfacet normal 0 0 1\n", MSC_FORMAT_AUTO, "unknown mesh format",
                     "not a PLY, OFF, OBJ or STL mesh");
    expect_read_fail("", 0, MSC_FORMAT_AUTO, NULL, MSC_EINPUT, "empty", NULL);
    expect_read_fail(NULL, 10, MSC_FORMAT_PLY, NULL, MSC_EINPUT, "empty", NULL);
    /* A PLY buffer read as OFF names what it found. */
    char *d = text_file(&tetra, MSC_FORMAT_PLY);
    expect_text_fail(d, MSC_FORMAT_OFF, "line 1", "'ply'");
    free(d);
}

/* ---- STL ---- */

/* s's triangles as ASCII STL (keywords in the given case) or binary STL
 * (header text, then the triangles); corners as the faces list them. */
static char *stl_ascii(const shape *s, int upper)
{
    text t;
    FILE *f = text_open(&t);
    fprintf(f, upper ? "SOLID test\n" : "solid test\n");
    for (int i = 0; i < s->nf; i++) {
        fprintf(f, upper ? " FACET NORMAL 0 0 1\n  OUTER LOOP\n" : " facet normal 0 0 1\n"
                "  outer loop\n");
        for (int k = 0; k < 3; k++) {
            const double *v = s->v + 3 * s->f[3 * i + k];
            fprintf(f, "   %s %g %g %g\n", upper ? "VERTEX" : "vertex", v[0], v[1], v[2]);
        }
        fprintf(f, upper ? "  ENDLOOP\n ENDFACET\n" : "  endloop\n endfacet\n");
    }
    fprintf(f, "endsolid test\n");
    return text_close(&t);
}

static void stl_binary(const shape *s, const char *header, bytes *b)
{
    char head[80] = {0};
    b->n = 0;
    b->big = 0;
    memcpy(head, header, strlen(header));
    put(b, head, 80);
    put_i32(b, s->nf);
    for (int i = 0; i < s->nf; i++) {
        put_f32(b, 0);
        put_f32(b, 0);
        put_f32(b, 1);
        for (int k = 0; k < 3; k++)
            for (int a = 0; a < 3; a++)
                put_f32(b, (float)s->v[3 * s->f[3 * i + k] + a]);
        put_i16(b, 0);
    }
}

/* s as an STL reader sees it: vertices numbered by first appearance. */
static void stl_expected(const shape *s, double *v, int *f, shape *out)
{
    int id[64], nv = 0;
    assert_true(s->nv <= 64);
    for (int i = 0; i < s->nv; i++)
        id[i] = -1;
    for (int i = 0; i < 3 * s->nf; i++) {
        int w = s->f[i];
        if (id[w] < 0) {
            id[w] = nv++;
            memcpy(v + 3 * id[w], s->v + 3 * w, 3 * sizeof *v);
        }
        f[i] = id[w];
    }
    *out = (shape){nv, s->nf, v, f};
}

static void test_stl_ascii_and_binary(void **state)
{
    (void)state;
    double v[3 * 64];
    int f[3 * 64];
    shape want;
    stl_expected(&octa, v, f, &want);
    assert_true(want.v[3] != octa.v[3]); /* the order is not the file's */
    for (int upper = 0; upper < 2; upper++) {
        char *d = stl_ascii(&octa, upper);
        expect_read_ok(d, MSC_FORMAT_AUTO, &want);
        expect_read_ok(d, MSC_FORMAT_STL, &want);
        free(d);
    }
    /* a binary header that starts like ASCII STL, as many exporters write */
    bytes b;
    stl_binary(&octa, "solid made by an exporter", &b);
    expect_bytes_ok(b.p, b.n, MSC_FORMAT_AUTO, &want);
}

static void test_stl_merges_corners(void **state)
{
    (void)state;
    /* -0 is 0; a triangle whose corners merge into two vertices is dropped;
     * solids may follow one another */
    const char *d =
        "solid a\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        "vertex 0 1 0\nendloop\nendfacet\nendsolid a\n\n"
        "solid b\nfacet normal 0 0 0\nouter loop\nvertex -0 0 0\nvertex 0 0 1\n"
        "vertex 1 0 0\nendloop\nendfacet\n"
        "facet normal 0 0 0\nouter loop\nvertex 0 0 1\nvertex 0 0 1\nvertex 1 0 0\n"
        "endloop\nendfacet\n"
        "facet normal 0 0 0\nouter loop\nvertex 0 1 0\nvertex 0 0 1\nvertex 1 0 0\n"
        "endloop\nendfacet\n"
        "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 0 0 1\n"
        "endloop\nendfacet\nendsolid b\n";
    static const double tv[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const int tf[] = {0, 1, 2, 0, 3, 1, 2, 3, 1, 0, 2, 3};
    const shape want = {4, 4, tv, tf};
    expect_read_ok(d, MSC_FORMAT_AUTO, &want);
}

static void test_stl_guards(void **state)
{
    (void)state;
    static const fail_case cases[] = {
        {"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
         "vertex 1 1 0\nendloop\nendfacet\nendsolid\n", "line 7", "more than 3 corners"},
        {"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", "line 6",
         "'vertex x y z' (a facet has 3)"},
        {"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n",
         "line 5", "three finite numbers"},
        {"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\nvertex 0 1 0\n", "line 5",
         "three finite numbers"},
        {"facet normal 0 0\nouter loop\n", "line 2", "three finite numbers"},
        {"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e-35 0 0\nvertex 0 1 0\n"
         "endloop\nendfacet\nendsolid\n", "triangle 0", "too close to 0"},
        {"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
         "endloop\nendfacet\n", "STL", "without 'endsolid'"},
        {"facet normal 0 0 1\nloop\n", "line 3", "'outer loop'"},
        {"face 1 2 3\n", "line 2", "expected 'facet' or 'endsolid', found 'face'"},
        {"endsolid\nv 0 0 0\n", "line 3", "'solid' or the end of the data"},
    };
    expect_cases("solid x\n", cases, sizeof cases / sizeof cases[0], MSC_FORMAT_AUTO);
    /* binary: a triangle count larger than the data is not binary STL, so
     * the bytes are read as ASCII, which they are not (OpenMesh would read
     * past the end for four billion triangles) */
    bytes b;
    stl_binary(&tetra, "solid x", &b);
    memset(b.p + 80, 0xff, 4);
    expect_read_fail(b.p, b.n, MSC_FORMAT_STL, NULL, MSC_EINPUT,
                     "count of 4294967295 triangles needs 214748364834 bytes", "has 284");
    /* a non-finite corner in binary */
    stl_binary(&tetra, "binary", &b);
    float nan = NAN;
    memcpy(b.p + 84 + 50 + 12 + 4, &nan, 4);
    expect_read_fail(b.p, b.n, MSC_FORMAT_AUTO, NULL, MSC_EINPUT, "STL triangle 1",
                     "not finite");
    /* the vertex limit counts distinct corners */
    msc_read_options opt = {.max_vertices = 3};
    char *d = stl_ascii(&tetra, 0);
    expect_read_fail(d, strlen(d), MSC_FORMAT_AUTO, &opt, MSC_ELIMIT,
                     "4 vertices exceeds the limit of 3", NULL);
    free(d);
}

/* ---- validation ---- */

static void test_no_vertices_no_faces(void **state)
{
    (void)state;
    const char *no_faces[] = {
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n",
        "OFF\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 1 2\n", /* only a degenerate face */
    };
    for (int i = 0; i < 4; i++)
        expect_text_fail(no_faces[i], MSC_FORMAT_AUTO, "no faces: the file has 4 vertices but "
                         "no faces; correspondence needs a triangle mesh", NULL);
    expect_text_fail("OFF\n0 0 0\n", MSC_FORMAT_AUTO, "no vertices", NULL);
    expect_text_fail("# nothing\n", MSC_FORMAT_AUTO, "no vertices", NULL);
    expect_text_fail("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                     "property float y\nproperty float z\nend_header\n", MSC_FORMAT_AUTO,
                     "no vertices", NULL);
}

static void test_vertex_limit(void **state)
{
    (void)state;
    msc_read_options opt = {.max_vertices = 3};
    char *d[3] = {text_file(&tetra, MSC_FORMAT_PLY), text_file(&tetra, MSC_FORMAT_OFF),
                 text_file(&tetra, MSC_FORMAT_OBJ)};
    for (int i = 0; i < 3; i++) {
        expect_read_fail(d[i], strlen(d[i]), MSC_FORMAT_AUTO, &opt, MSC_ELIMIT,
                         "4 vertices exceeds the limit of 3 (--max-vertices)", NULL);
        free(d[i]);
    }
    /* The limit applies before the body is looked at. */
    char buf[256] = "ply\nformat binary_little_endian 1.0\nelement vertex 5\n"
                    "property float x\nproperty float y\nproperty float z\nend_header\n";
    expect_read_fail(buf, strlen(buf) + 60, MSC_FORMAT_PLY, &opt, MSC_ELIMIT,
                     "5 vertices exceeds", NULL);
    opt.max_vertices = -1;
    expect_read_fail("v 0 0 0\n", 8, MSC_FORMAT_OBJ, &opt, MSC_EINPUT, "max_vertices", NULL);
}

static void test_components(void **state)
{
    (void)state;
    char *d = text_file(&two, MSC_FORMAT_OFF);
    expect_text_fail(d, MSC_FORMAT_OFF, "2 connected components (largest has 80% of the "
                     "triangles); correspondence needs one connected surface", NULL);
    msc_read_options opt = {.keep_largest_component = 1};
    msc_mesh m;
    msc_err err = {0};
    assert_int_equal(read_text(d, MSC_FORMAT_OFF, &opt, &m, &err), MSC_OK);
    const shape kept = {7, 4, two_v, two_f};
    expect_shape(&m, &kept);
    msc_mesh_free(&m);
    free(d);
}

static void test_validate_in_memory(void **state)
{
    (void)state;
    double v[12];
    int f[12];
    memcpy(v, tetra_v, sizeof v);
    memcpy(f, tetra_f, sizeof f);
    msc_mesh m = {4, 4, v, f};
    msc_err err = {0};
    assert_int_equal(msc_mesh_validate(&m, NULL, &err), MSC_OK);
    v[7] = INFINITY;
    assert_int_equal(msc_mesh_validate(&m, NULL, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "vertex 2 has a non-finite coordinate (inf)"));
    v[7] = 1;
    f[10] = 4;
    assert_int_equal(msc_mesh_validate(&m, NULL, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "face 3 refers to vertex 4 but the file has 4 vertices"));
    f[10] = 2;
    msc_read_options opt = {.max_vertices = 2};
    assert_int_equal(msc_mesh_validate(&m, &opt, &err), MSC_ELIMIT);
    assert_non_null(strstr(err.msg, "4 vertices exceeds the limit of 2 (--max-vertices)"));
    m.nf = 0;
    assert_int_equal(msc_mesh_validate(&m, NULL, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "no faces: the file has 4 vertices"));
    m.nv = 0;
    assert_int_equal(msc_mesh_validate(&m, NULL, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "no vertices"));
}

static void test_component_ids(void **state)
{
    (void)state;
    /* Vertices 0 and 5 unused; triangles {6,1,2} {3,4,7} {2,6,8}. */
    double v[9 * 3] = {0};
    int f[] = {6, 1, 2, 3, 4, 7, 2, 6, 8};
    msc_mesh m = {9, 3, v, f};
    int comp[9];
    static const int want[9] = {-1, 0, 0, 1, 1, -1, 0, 1, 0};
    assert_int_equal(msc_mesh_components(&m, comp), 2);
    for (int i = 0; i < 9; i++)
        assert_int_equal(comp[i], want[i]);
    assert_int_equal(msc_mesh_components(&m, NULL), 2);
    m.nf = 0;
    assert_int_equal(msc_mesh_components(&m, comp), 0);
    /* Three components that merge into one by a last triangle. */
    int g[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 2, 5, 8};
    msc_mesh m2 = {9, 4, v, g};
    assert_int_equal(msc_mesh_components(&m2, comp), 1);
    m2.nf = 3;
    assert_int_equal(msc_mesh_components(&m2, comp), 3);
    assert_int_equal(comp[8], 2);
}

static void test_area_and_mean_edge(void **state)
{
    (void)state;
    static const double cv[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    int cf[] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    msc_mesh m = {8, 12, (double *)cv, cf};
    assert_true(fabs(msc_mesh_area(&m) - 6.0) < 1e-12);
    /* 12 unit edges and 6 face diagonals, each counted twice. */
    assert_true(fabs(msc_mesh_mean_edge(&m) - (12 + 6 * sqrt(2.0)) / 18) < 1e-12);
    msc_mesh t = {4, 4, (double *)tetra_v, (int *)tetra_f};
    assert_true(fabs(msc_mesh_area(&t) - (1.5 + sqrt(3.0) / 2)) < 1e-12);
    msc_mesh e = {0};
    assert_true(msc_mesh_area(&e) == 0 && msc_mesh_mean_edge(&e) == 0);
}

static void test_format_names(void **state)
{
    (void)state;
    assert_int_equal(msc_format_from_name("scan.PLY"), MSC_FORMAT_PLY);
    assert_int_equal(msc_format_from_name("/a.b/leg.off"), MSC_FORMAT_OFF);
    assert_int_equal(msc_format_from_name("x.Obj"), MSC_FORMAT_OBJ);
    assert_int_equal(msc_format_from_name("x.STL"), MSC_FORMAT_STL);
    assert_int_equal(msc_format_from_name("x.stlb"), MSC_FORMAT_AUTO);
    assert_int_equal(msc_format_from_name("dir.ply/mesh"), MSC_FORMAT_AUTO);
    assert_int_equal(msc_format_from_name("ply"), MSC_FORMAT_AUTO);
    assert_int_equal(msc_format_from_name(NULL), MSC_FORMAT_AUTO);
    assert_string_equal(msc_format_name(MSC_FORMAT_PLY), "ply");
    assert_string_equal(msc_format_name(MSC_FORMAT_OFF), "off");
    assert_string_equal(msc_format_name(MSC_FORMAT_OBJ), "obj");
    assert_string_equal(msc_format_name(MSC_FORMAT_STL), "stl");
    assert_string_equal(msc_format_name(MSC_FORMAT_AUTO), "auto");
}

/* ---- out of memory ---- */

/* A binary PLY of an n x n grid of vertices (malloc'ed). */
static unsigned char *grid_ply(int n, size_t *len)
{
    char head[256];
    int nf = 2 * (n - 1) * (n - 1);
    int h = snprintf(head, sizeof head, "ply\nformat binary_little_endian 1.0\n"
                     "element vertex %d\nproperty float x\nproperty float y\n"
                     "property float z\nelement face %d\n"
                     "property list uchar int vertex_indices\nend_header\n", n * n, nf);
    *len = (size_t)h + 12 * (size_t)n * n + 13 * (size_t)nf;
    unsigned char *buf = malloc(*len), *p = buf + h;
    memcpy(buf, head, (size_t)h);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            float v[3] = {(float)i, (float)j, (float)((i * j) % 3)};
            memcpy(p, v, 12);
            p += 12;
        }
    for (int j = 0; j + 1 < n; j++)
        for (int i = 0; i + 1 < n; i++) {
            int a = j * n + i, t[2][3] = {{a, a + 1, a + n + 1}, {a, a + n + 1, a + n}};
            for (int k = 0; k < 2; k++) {
                *p++ = 3;
                memcpy(p, t[k], 12);
                p += 12;
            }
        }
    return buf;
}

/* Address space in use now, in bytes. */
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

/* Under growing address-space limits, every read either succeeds or fails
 * with MSC_ENOMEM: no abort from an uncaught bad_alloc, no crash. */
static void test_out_of_memory(void **state)
{
    (void)state;
#ifdef __SANITIZE_ADDRESS__
    skip(); /* an address-space limit leaves AddressSanitizer no room */
#endif
    size_t len;
    unsigned char *buf = grid_ply(100, &len);
    int ok = 0, nomem = 0;
    for (int step = 0; step < 48; step++) {
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            struct rlimit lim;
            lim.rlim_cur = lim.rlim_max = address_space() + (size_t)step * 128 * 1024;
            setrlimit(RLIMIT_AS, &lim);
            msc_mesh m;
            msc_err err = {0};
            int rc = msc_mesh_read(buf, len, MSC_FORMAT_PLY, NULL, &m, &err);
            _exit(rc == MSC_OK && m.nv == 10000 && m.nf == 2 * 99 * 99 ? 0
                  : rc == MSC_ENOMEM && m.xyz == NULL ? 1 : 2);
        }
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        assert_true(WIFEXITED(status));
        assert_true(WEXITSTATUS(status) <= 1);
        ok += WEXITSTATUS(status) == 0;
        nomem += WEXITSTATUS(status) == 1;
    }
    assert_true(ok > 0 && nomem > 0);
    free(buf);
}

/* ---- concurrency ---- */

typedef struct job {
    const void *data;
    size_t len;
    const shape *s;
    int ok;
} job;

static void *read_many(void *arg)
{
    job *j = arg;
    j->ok = 1;
    for (int i = 0; i < 40; i++) {
        msc_mesh m;
        msc_err err = {0};
        if (msc_mesh_read(j->data, j->len, MSC_FORMAT_AUTO, NULL, &m, &err) != MSC_OK ||
            m.nv != j->s->nv || m.nf != j->s->nf ||
            memcmp(m.tri, j->s->f, 3 * sizeof(int) * (size_t)m.nf) != 0)
            j->ok = 0;
        msc_mesh_free(&m);
    }
    return NULL;
}

static void test_concurrent_reads(void **state)
{
    (void)state;
    bytes b;
    char *obj = text_file(&pinch, MSC_FORMAT_OBJ), *off = text_file(&tube, MSC_FORMAT_OFF);
    ply_binary(&octa, 0, &b);
    job jobs[3] = {{b.p, b.n, &octa, 0}, {obj, strlen(obj), &pinch, 0},
                   {off, strlen(off), &tube, 0}};
    pthread_t th[3];
    for (int i = 0; i < 3; i++)
        assert_int_equal(pthread_create(&th[i], NULL, read_many, &jobs[i]), 0);
    for (int i = 0; i < 3; i++) {
        pthread_join(th[i], NULL);
        assert_true(jobs[i].ok);
    }
    free(obj);
    free(off);
}

int main(void)
{
    make_tube();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ascii_ply),
        cmocka_unit_test(test_binary_ply_round_trip),
        cmocka_unit_test(test_ply_extra_elements),
        cmocka_unit_test(test_ply_list_types),
        cmocka_unit_test(test_ascii_off),
        cmocka_unit_test(test_obj_quads_and_corners),
        cmocka_unit_test(test_quads_fan_in_ply_and_off),
        cmocka_unit_test(test_nonmanifold_in_file_order),
        cmocka_unit_test(test_degenerate_faces_dropped),
        cmocka_unit_test(test_ply_guards_reach_reader),
        cmocka_unit_test(test_ply_body_guards),
        cmocka_unit_test(test_binary_ply_bad_values),
        cmocka_unit_test(test_off_guards),
        cmocka_unit_test(test_obj_guards),
        cmocka_unit_test(test_unknown_and_empty),
        cmocka_unit_test(test_stl_ascii_and_binary),
        cmocka_unit_test(test_stl_merges_corners),
        cmocka_unit_test(test_stl_guards),
        cmocka_unit_test(test_no_vertices_no_faces),
        cmocka_unit_test(test_vertex_limit),
        cmocka_unit_test(test_components),
        cmocka_unit_test(test_validate_in_memory),
        cmocka_unit_test(test_component_ids),
        cmocka_unit_test(test_area_and_mean_edge),
        cmocka_unit_test(test_format_names),
        cmocka_unit_test(test_out_of_memory),
        cmocka_unit_test(test_concurrent_reads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
