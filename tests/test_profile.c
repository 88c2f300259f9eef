/* Tests of the profile byte image (core/profile/profile.c): exact round trips, the
 * fixed little-endian layout, and refusal of every corrupted, truncated,
 * extended or inconsistent image without crashing. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/profile.h"

/* A hand-made profile: n distinct samples among nv vertices, a symmetric
 * geodesic matrix with a zero diagonal, and (if fields) fields with one
 * INFINITY entry per sample (an unused vertex). Values are irrational so
 * that any rounding would show. */
static msc_profile make(int n_ext, int n, int nv, int fields)
{
    msc_profile p = {.nv = nv, .nf = 2 * nv, .n_ext = n_ext, .n_samples = n,
                     .geodesic = MSC_GEODESIC_DIJKSTRA,
                     .max_geodesic = sqrt(2.0), .area = M_PI};
    p.samples = malloc((size_t)n * sizeof *p.samples);
    p.geo = malloc((size_t)n * n * sizeof *p.geo);
    for (int i = 0; i < n; i++)
        p.samples[i] = (3 * i + 1) % nv; /* distinct: nv is not a multiple of 3 */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            p.geo[i * n + j] = fabs(sin(i + 1.0) - sin(j + 1.0));
    p.oriented = 1;
    p.grad = malloc((size_t)n * n * 2 * sizeof *p.grad);
    for (int k = 0; k < n * n; k++) {
        p.grad[2 * k] = (float)cos(k + 0.5);
        p.grad[2 * k + 1] = (float)sin(k + 0.5);
    }
    if (fields) {
        p.fields = malloc((size_t)n * nv * sizeof *p.fields);
        for (int k = 0; k < n * nv; k++)
            p.fields[k] = (float)(k % nv == nv - 1 ? INFINITY : cos(k) + 1.0);
    }
    return p;
}

static void image(const msc_profile *p, unsigned char **buf, size_t *len)
{
    msc_err err = {0};
    if (msc_profile_serialize(p, buf, len, &err))
        fail_msg("serialize: %s", err.msg);
}

static void assert_same(const msc_profile *a, const msc_profile *b)
{
    assert_int_equal(a->nv, b->nv);
    assert_int_equal(a->nf, b->nf);
    assert_int_equal(a->n_ext, b->n_ext);
    assert_int_equal(a->n_samples, b->n_samples);
    assert_int_equal(a->geodesic, b->geodesic);
    assert_memory_equal(&a->max_geodesic, &b->max_geodesic, sizeof(double));
    assert_memory_equal(&a->area, &b->area, sizeof(double));
    int n = a->n_samples;
    assert_memory_equal(a->samples, b->samples, (size_t)n * sizeof(int));
    assert_memory_equal(a->geo, b->geo, (size_t)n * n * sizeof(double));
    assert_int_equal(a->oriented, b->oriented);
    assert_memory_equal(a->grad, b->grad, (size_t)n * n * 2 * sizeof(float));
    assert_true(!a->fields == !b->fields);
    if (a->fields)
        assert_memory_equal(a->fields, b->fields,
                            (size_t)n * a->nv * sizeof(float));
}

static void round_trip(int fields)
{
    msc_profile p = make(3, 7, 11, fields), q;
    unsigned char *buf, *buf2;
    size_t len, len2;
    image(&p, &buf, &len);
    msc_err err = {0};
    assert_int_equal(msc_profile_deserialize(buf, len, &q, &err), MSC_OK);
    assert_same(&p, &q);
    image(&q, &buf2, &len2);
    assert_int_equal(len, len2);
    assert_memory_equal(buf, buf2, len);
    free(buf);
    free(buf2);
    msc_profile_free(&p);
    msc_profile_free(&q);
}

static void test_round_trip_fields(void **state)
{
    (void)state;
    round_trip(1);
}

static void test_round_trip_no_fields(void **state)
{
    (void)state;
    round_trip(0);
}

/* The layout is fixed little-endian, whatever the host. */
static void test_layout(void **state)
{
    (void)state;
    msc_profile p = make(3, 7, 11, 1);
    unsigned char *b;
    size_t len;
    image(&p, &b, &len);
    assert_int_equal(len, 56 + 7 * 4 + 49 * 8 + 98 * 4 + 77 * 4 + 8);
    assert_memory_equal(b, "MSCP", 4);
    static const unsigned char head[] = {
        2, 0, 0, 0, MSC_ALGO_VERSION, 0, 0, 0, 3, 0, 0, 0, 7, 0, 0, 0,
        1, 0, 0, 0, 11, 0, 0, 0, 22, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    assert_memory_equal(b + 4, head, sizeof head);
    /* sqrt(2) = 0x3FF6A09E667F3BCD, lowest byte first */
    static const unsigned char maxg[] = {0xCD, 0x3B, 0x7F, 0x66,
                                         0x9E, 0xA0, 0xF6, 0x3F};
    assert_memory_equal(b + 40, maxg, 8);
    assert_int_equal(b[56], 1); /* samples[0] = 1 */
    assert_int_equal(b[60], 4); /* samples[1] = 4 */
    free(b);
    msc_profile_free(&p);
}

static void expect_refused(const unsigned char *b, size_t len,
                           const char *needle)
{
    msc_profile q;
    msc_err err = {0};
    assert_int_not_equal(msc_profile_deserialize(b, len, &q, &err), MSC_OK);
    assert_int_equal(err.code, MSC_EINPUT);
    if (needle && !strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
    assert_null(q.samples);
    assert_null(q.geo);
    assert_null(q.fields);
}

/* Every single-byte change is refused: the checksum catches any of them. */
static void test_every_byte_flip(void **state)
{
    (void)state;
    msc_profile p = make(2, 4, 5, 1);
    unsigned char *b;
    size_t len;
    image(&p, &b, &len);
    for (size_t i = 0; i < len; i++)
        for (int bit = 0; bit < 8; bit += 7) {
            b[i] ^= (unsigned char)(1u << bit);
            expect_refused(b, len, NULL);
            b[i] ^= (unsigned char)(1u << bit);
        }
    free(b);
    msc_profile_free(&p);
}

static void test_truncated_and_trailing(void **state)
{
    (void)state;
    msc_profile p = make(2, 4, 5, 1);
    unsigned char *b;
    size_t len;
    image(&p, &b, &len);
    for (size_t n = 0; n < len; n++) {
        /* a copy of exactly n bytes, so a read past it would be caught by
         * tools like valgrind or ASan */
        unsigned char *c = malloc(n ? n : 1);
        memcpy(c, b, n);
        expect_refused(c, n, NULL);
        free(c);
    }
    unsigned char *longer = malloc(len + 1);
    memcpy(longer, b, len);
    longer[len] = 0;
    expect_refused(longer, len + 1, "need");
    expect_refused(NULL, 0, "no buffer");
    free(longer);
    free(b);
    msc_profile_free(&p);
}

/* The checksum as the format defines it, so that a test can forge images
 * whose only fault is the one it plants. */
static void reseal(unsigned char *b, size_t len)
{
    uint64_t h = 14695981039346656037ull;
    for (size_t i = 0; i + 8 < len; i++)
        h = (h ^ b[i]) * 1099511628211ull;
    for (int i = 0; i < 8; i++)
        b[len - 8 + i] = (unsigned char)(h >> (8 * i));
}

static void put32(unsigned char *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}

/* Well-sealed images whose header or contents are out of range. */
static void forged(size_t off, uint32_t v, const char *needle)
{
    msc_profile p = make(3, 7, 11, 1);
    unsigned char *b;
    size_t len;
    image(&p, &b, &len);
    put32(b + off, v);
    reseal(b, len);
    expect_refused(b, len, needle);
    free(b);
    msc_profile_free(&p);
}

static void test_forged_header(void **state)
{
    (void)state;
    forged(0, 0x5043534e, "bad magic");
    forged(4, 3, "format version 3");
    forged(8, MSC_ALGO_VERSION + 1, "algorithm version");
    forged(12, 1, "n_ext 1");
    forged(12, MSC_MAX_EXT + 1, "n_ext 11");
    forged(12, 8, "n_samples 7 not in n_ext (8)");
    forged(16, MSC_MAX_SAMPLES + 1, "n_samples 2001");
    forged(16, 0xffffffffu, "n_samples 4294967295");
    forged(16, 8, "need"); /* consistent header, wrong length */
    forged(20, 2, "unknown geodesic method 2");
    forged(24, 6, "cannot hold 7 samples");
    forged(24, 0x80000000u, "cannot hold");
    forged(24, 12, "need"); /* fields would be longer */
    forged(28, 0, "cannot hold");
    forged(32, 2, "fields flag 2");
    forged(32, 0, "need");
    forged(36, 2, "oriented flag 2");
    forged(40 + 4, 0xfff80000u, "max geodesic"); /* NaN */
    forged(48 + 4, 0x80000000u, "area");         /* -area */
}

static void test_forged_contents(void **state)
{
    (void)state;
    forged(56, 11, "sample 0 is vertex 11");
    forged(56 + 4, 1, "sampled twice");
    size_t geo = 56 + 7 * 4;
    forged(geo + 8 * 1 + 4, 0x3ff00000u, "entry (0, 1)"); /* asymmetric */
    forged(geo + 4, 0x3ff00000u, "entry (0, 0)");         /* diagonal */
    forged(geo + 8 * 8 + 4, 0x7ff80000u, "entry (1, 1)"); /* NaN */
    size_t grad = geo + 49 * 8;
    forged(grad + 4 * 3, 0x40000000u, "gradient entry 3"); /* 2.0f */
    size_t fields = grad + 98 * 4;
    forged(fields + 4 * 3, 0xbf800000u, "field entry 3"); /* -1.0f */
    forged(fields + 4 * 5, 0x7fc00000u, "field entry 5"); /* NaN */
}

static void test_serialize_refuses_empty(void **state)
{
    (void)state;
    msc_profile p = {0};
    unsigned char *b = (unsigned char *)1;
    size_t len = 1;
    msc_err err = {0};
    assert_int_equal(msc_profile_serialize(&p, &b, &len, &err), MSC_EINPUT);
    assert_null(b);
    assert_int_equal(len, 0);
    msc_profile_free(&p); /* freeing an empty profile is harmless */
    msc_profile_free(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_fields),
        cmocka_unit_test(test_round_trip_no_fields),
        cmocka_unit_test(test_layout),
        cmocka_unit_test(test_every_byte_flip),
        cmocka_unit_test(test_truncated_and_trailing),
        cmocka_unit_test(test_forged_header),
        cmocka_unit_test(test_forged_contents),
        cmocka_unit_test(test_serialize_refuses_empty),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
