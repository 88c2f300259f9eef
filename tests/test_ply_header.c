/* Tests of msc_ply_header_check: every guard has a failing case whose message
 * names the line and the problem, and good headers pass. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "msc/mesh.h"

static const char good_head[] =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by hand, with more words than any header line has\n"
    "obj_info anything at all element property\n"
    "element vertex 3\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "element face 1\n"
    "property list uchar int vertex_indices\n"
    "end_header\n";
static const char good_body[] = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

/* Header text followed by a body of `body` bytes of spaces (room for counts). */
static char *with_body(const char *head, size_t body, size_t *len)
{
    size_t h = strlen(head);
    char *buf = malloc(h + body + 1);
    memcpy(buf, head, h);
    memset(buf + h, ' ', body);
    buf[h + body] = 0;
    *len = h + body;
    return buf;
}

/* Checks that the header fails with EINPUT and every given fragment appears
 * in the message. */
static void expect_fail(const char *head, size_t body, const char *frag1, const char *frag2)
{
    size_t len;
    char *buf = with_body(head, body, &len);
    msc_err err = {0};
    int rc = msc_ply_header_check(buf, len, &err);
    if (rc != MSC_EINPUT || !strstr(err.msg, frag1) || (frag2 && !strstr(err.msg, frag2)))
        print_error("header:\n%s\nrc=%d msg=%s\nwanted '%s' and '%s'\n", head, rc, err.msg,
                    frag1, frag2 ? frag2 : "");
    assert_int_equal(rc, MSC_EINPUT);
    assert_non_null(strstr(err.msg, frag1));
    if (frag2)
        assert_non_null(strstr(err.msg, frag2));
    free(buf);
}

static void test_good_ascii(void **state)
{
    (void)state;
    char buf[512];
    msc_err err = {0};
    snprintf(buf, sizeof buf, "%s%s", good_head, good_body);
    assert_int_equal(msc_ply_header_check(buf, strlen(buf), &err), MSC_OK);
}

static void test_good_binary_crlf_and_all_types(void **state)
{
    (void)state;
    const char *head =
        "ply\r\n"
        "format binary_big_endian 1.0\r\n"
        "element vertex 2\r\n"
        "property float32 x\r\nproperty float y\r\nproperty float z\r\n"
        "property float64 n\r\nproperty double o\r\n"
        "property char a\r\nproperty uchar b\r\nproperty short c\r\nproperty ushort d\r\n"
        "property int e\r\nproperty uint f\r\nproperty int8 g\r\nproperty uint8 h\r\n"
        "property int16 i\r\nproperty uint16 j\r\nproperty int32 k\r\nproperty uint32 l\r\n"
        "property float m\r\n"
        "element face 1\r\n"
        "property list uint8 uint32 vertex_index\r\n"
        "end_header\r\n";
    /* Vertex record: 4+4+4+8+8 + 1+1+2+2+4+4+1+1+2+2+4+4+4 = 60 bytes; face at least 1. */
    size_t len;
    char *buf = with_body(head, 2 * 60 + 1, &len);
    msc_err err = {0};
    assert_int_equal(msc_ply_header_check(buf, len, &err), MSC_OK);
    /* One byte less cannot hold the declared records. */
    assert_int_equal(msc_ply_header_check(buf, len - 1, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "truncated"));
    free(buf);
}

static void test_missing_end_header(void **state)
{
    (void)state;
    expect_fail("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", 0,
                "no end_header", NULL);
    /* An end_header beyond the first MiB is not looked for. */
    size_t n = (1 << 20) + 100;
    char *big = malloc(n + 64);
    strcpy(big, "ply\nformat ascii 1.0\n");
    size_t k = strlen(big);
    while (k + 20 < n) {
        memcpy(big + k, "comment padding...\n", 19);
        k += 19;
    }
    strcpy(big + k, "end_header\n");
    msc_err err = {0};
    assert_int_equal(msc_ply_header_check(big, strlen(big), &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "first 1 MiB"));
    free(big);
}

static void test_first_line_and_format(void **state)
{
    (void)state;
    expect_fail("PLY-ish\nformat ascii 1.0\nend_header\n", 0, "line 1", "'ply'");
    expect_fail("ply\nelement vertex 1\nend_header\n", 0, "line 2", "'format'");
    expect_fail("ply\nformat ascii 2.0\nend_header\n", 0, "line 2", "'2.0'");
    expect_fail("ply\nformat binary_middle_endian 1.0\nend_header\n", 0, "line 2",
                "binary_middle_endian");
    expect_fail("ply\nformat ascii\nend_header\n", 0, "line 2", "format");
    expect_fail("ply\ncomment no format\nend_header\n", 0, "no 'format'", NULL);
    expect_fail("ply\nformat ascii 1.0\nformat ascii 1.0\nend_header\n", 0, "line 3", "once");
}

static void test_property_before_element(void **state)
{
    (void)state;
    expect_fail("ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n", 10,
                "line 3", "'property' before any 'element'");
}

static void test_bad_counts(void **state)
{
    (void)state;
    expect_fail("ply\nformat ascii 1.0\nelement vertex abc\nproperty float x\nend_header\n",
                0, "line 3", "not a number: 'abc'");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 12x\nproperty float x\nend_header\n",
                0, "line 3", "not a number");
    expect_fail("ply\nformat ascii 1.0\nelement vertex -5\nproperty float x\nend_header\n",
                0, "line 3", "negative");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 4294967296\nproperty float x\n"
                "end_header\n", 0, "line 3", "too large");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 99999999999999999999999999\n"
                "property float x\nend_header\n", 0, "line 3", "too large");
    expect_fail("ply\nformat ascii 1.0\nelement vertex\nend_header\n", 0, "line 3",
                "element NAME COUNT");
}

static void test_counts_bounded_by_buffer(void **state)
{
    (void)state;
    const char *bin =
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n";
    expect_fail(bin, 1000, "line 3", "hold at most 83");
    const char *ascii =
        "ply\nformat ascii 1.0\nelement vertex 2000000000\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n";
    expect_fail(ascii, 60, "line 3", "hold at most 10");
    /* Counts add up: the face element has room only for what the vertices left. */
    const char *two =
        "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
        "property float x\nproperty float y\nproperty float z\n"
        "element face 5\nproperty list uchar int vertex_indices\nend_header\n";
    expect_fail(two, 24 + 4, "line 7", "hold at most 4");
}

static void test_unknown_types(void **state)
{
    (void)state;
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
                10, "line 4", "unknown property type");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty list byte int vertex_indices\n"
                "end_header\n", 10, "line 8", "'byte'");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty list uchar float vertex_indices\n"
                "end_header\n", 10, "line 8", "integer");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x junk\nend_header\n",
                10, "line 4", "property TYPE NAME");
    expect_fail("ply\nformat ascii 1.0\nbogus line\nend_header\n", 0, "line 3",
                "unknown header keyword 'bogus'");
}

static void test_reader_requirements(void **state)
{
    (void)state;
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "end_header\n", 10, "line 3", "no property z");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
                "end_header\n", 10, "line 5", "twice");
    expect_fail("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                "end_header\n", 10, "line 3", "before element vertex");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty uchar flags\nend_header\n", 10,
                "line 7", "vertex_indices");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                "property list uchar float texcoord\nend_header\n", 10, "line 9", "texcoord");
    expect_fail("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty int x\n"
                "property float y\nproperty float z\nend_header\n", 12, "line 4",
                "must be float");
    expect_fail("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
                "property float y\nproperty float z\nend_header\n", 16, "line 4",
                "not 'double'");
    expect_fail("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                "property float y\nproperty float z\nelement face 1\n"
                "property list ushort int vertex_indices\nend_header\n", 20, "line 8", "16-bit");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty uchar red\n"
                "property list uchar int vertex_indices\nend_header\n", 10, "line 9",
                "first face property");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement extra 1\nend_header\n", 10, "line 7",
                "no properties");
    expect_fail("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement vertex 1\nproperty float x\nend_header\n", 10,
                "line 7", "second vertex");
}

static void test_empty(void **state)
{
    (void)state;
    msc_err err = {0};
    assert_int_equal(msc_ply_header_check(NULL, 0, &err), MSC_EINPUT);
    assert_int_equal(msc_ply_header_check("", 0, &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "line 1"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_ascii),
        cmocka_unit_test(test_good_binary_crlf_and_all_types),
        cmocka_unit_test(test_missing_end_header),
        cmocka_unit_test(test_first_line_and_format),
        cmocka_unit_test(test_property_before_element),
        cmocka_unit_test(test_bad_counts),
        cmocka_unit_test(test_counts_bounded_by_buffer),
        cmocka_unit_test(test_unknown_types),
        cmocka_unit_test(test_reader_requirements),
        cmocka_unit_test(test_empty),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
