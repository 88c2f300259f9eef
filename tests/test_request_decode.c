/* Unit tests of the request boundary (server/net/request_decode.c) and the
 * text rules it applies (proto/text_rules.c): strings are judged over their
 * wire length, in nested and repeated fields too, named by their path;
 * bytes fields and unknown fields are left alone; malformed input and
 * absurd nesting are refused without reading past the buffer. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "frame.h"
#include "net/request_decode.h"
#include "text_rules.h"

/* The packed Request r, malloc'ed; *len its size. */
static uint8_t *pack(const Msc__Request *r, size_t *len)
{
    *len = msc__request__get_packed_size(r);
    uint8_t *b = malloc(*len ? *len : 1);
    assert_non_null(b);
    msc__request__pack(r, b);
    return b;
}

/* Replaces the first occurrence of the n bytes `from` in b with `to` (same
 * length), so a string can carry what a C string cannot (a NUL). */
static void patch(uint8_t *b, size_t len, const char *from, const char *to, size_t n)
{
    for (size_t i = 0; i + n <= len; i++)
        if (memcmp(b + i, from, n) == 0) {
            memcpy(b + i, to, n);
            return;
        }
    fail_msg("pattern not found");
}

static void expect_refused(const uint8_t *b, size_t len, const char *field, const char *what)
{
    Msc__Request *req = (Msc__Request *)1;
    char why[512];
    assert_int_equal(request_decode(b, len, &req, why, sizeof why), REQUEST_BAD_STRING);
    assert_null(req);
    if (strncmp(why, field, strlen(field)) != 0 || !strstr(why, what))
        fail_msg("'%s' does not start with '%s' and say '%s'", why, field, what);
}

static void test_status_job_id(void **state)
{
    (void)state;
    Msc__StatusRequest s = MSC__STATUS_REQUEST__INIT;
    s.job_id = (char *)"j000001Zx";
    Msc__Request r = MSC__REQUEST__INIT;
    r.body_case = MSC__REQUEST__BODY_STATUS;
    r.status = &s;
    size_t len;
    uint8_t *b = pack(&r, &len);
    Msc__Request *req;
    char why[512];
    assert_int_equal(request_decode(b, len, &req, why, sizeof why), REQUEST_OK);
    assert_string_equal(req->status->job_id, "j000001Zx");
    msc__request__free_unpacked(req, NULL);
    patch(b, len, "Z", "\0", 1);
    /* protobuf-c alone would hand over "j000001" */
    req = msc__request__unpack(NULL, len, b);
    assert_string_equal(req->status->job_id, "j000001");
    msc__request__free_unpacked(req, NULL);
    expect_refused(b, len, "status.job_id", "holds a NUL byte at offset 7 of its 9 bytes");
    patch(b, len, "\0", "\xff", 1);
    expect_refused(b, len, "status.job_id", "is not valid UTF-8 at offset 7");
    free(b);
}

/* A repeated string is named with its index; bytes (digests, mesh data)
 * may hold anything. */
static void test_submit_names_and_bytes(void **state)
{
    (void)state;
    uint8_t d[2][32];
    memset(d, 0, sizeof d); /* NUL bytes in a bytes field are fine */
    ProtobufCBinaryData digests[2] = {{32, d[0]}, {32, d[1]}};
    char *names[2] = {(char *)"a.ply", (char *)"b.plyZc"};
    Msc__Params p = MSC__PARAMS__INIT;
    Msc__SubmitRequest s = MSC__SUBMIT_REQUEST__INIT;
    s.n_sha256 = 2;
    s.sha256 = digests;
    s.n_names = 2;
    s.names = names;
    s.params = &p;
    s.name = (char *)"caf\xc3\xa9 run"; /* UTF-8 is welcome */
    Msc__Request r = MSC__REQUEST__INIT;
    r.body_case = MSC__REQUEST__BODY_SUBMIT;
    r.submit = &s;
    size_t len;
    uint8_t *b = pack(&r, &len);
    Msc__Request *req;
    char why[512];
    assert_int_equal(request_decode(b, len, &req, why, sizeof why), REQUEST_OK);
    msc__request__free_unpacked(req, NULL);
    patch(b, len, "Z", "\0", 1);
    expect_refused(b, len, "submit.names[1]", "NUL");
    free(b);
    s.name = (char *)"caf\xc3 run"; /* a cut sequence */
    b = pack(&r, &len);
    expect_refused(b, len, "submit.name ", "not valid UTF-8 at offset 3");
    free(b);
}

static void test_hello_token(void **state)
{
    (void)state;
    Msc__HelloRequest h = MSC__HELLO_REQUEST__INIT;
    h.has_protocol_version = 1;
    h.protocol_version = MSC_PROTOCOL_VERSION;
    h.token = (char *)"s3cretZjunk";
    Msc__Request r = MSC__REQUEST__INIT;
    r.body_case = MSC__REQUEST__BODY_HELLO;
    r.hello = &h;
    size_t len;
    uint8_t *b = pack(&r, &len);
    patch(b, len, "Z", "\0", 1);
    expect_refused(b, len, "hello.token", "NUL");
    free(b);
}

/* Unknown fields (a newer client) are skipped, whatever they hold. */
static void test_unknown_fields(void **state)
{
    (void)state;
    /* Request.ping {} then field 99 (length-delimited) holding a NUL */
    static const uint8_t b[] = {0x12, 0x00, 0x9a, 0x06, 0x02, 'a', 0x00};
    Msc__Request *req;
    char why[512];
    assert_int_equal(request_decode(b, sizeof b, &req, why, sizeof why), REQUEST_OK);
    assert_int_equal(req->body_case, MSC__REQUEST__BODY_PING);
    msc__request__free_unpacked(req, NULL);
}

/* The walk itself on bytes that are not wire format: a length past the
 * end, a cut varint, a group, nesting deeper than any schema has. */
static void test_malformed(void **state)
{
    (void)state;
    char why[512];
    static const uint8_t past_end[] = {0x32, 0x05, 0x0a, 0x01, 'j'};
    static const uint8_t cut_varint[] = {0x30, 0xff};
    static const uint8_t group[] = {0x33, 0x34};
    /* Field number 0, with a minimal and an overlong key (fuzz_request_decode
     * found the second one unpacked by protobuf-c). */
    static const uint8_t field0[] = {0x05, 'R', 0, 'R', 0};
    static const uint8_t field0_long[] = {0x85, 0x00, 'R', 0, 'R', 0};
    const struct {
        const uint8_t *b;
        size_t n;
    } bad[] = {{past_end, sizeof past_end}, {cut_varint, sizeof cut_varint},
               {group, sizeof group}, {field0, sizeof field0},
               {field0_long, sizeof field0_long}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
        assert_int_equal(request_strings_check(&msc__request__descriptor, bad[k].b, bad[k].n,
                                               why, sizeof why),
                         REQUEST_MALFORMED);
    Msc__Request *req = (Msc__Request *)1;
    assert_int_equal(request_decode(field0_long, sizeof field0_long, &req, why, sizeof why),
                     REQUEST_MALFORMED);
    assert_null(req);
    /* msc.proto has no recursive message, so the depth guard is checked on
     * a hand-made one: message Self { optional Self next = 1; }. */
    static ProtobufCFieldDescriptor self_field;
    static ProtobufCMessageDescriptor self_desc;
    static const unsigned index = 0;
    static const ProtobufCIntRange ranges[] = {{1, 0}, {0, 1}};
    self_field = (ProtobufCFieldDescriptor){.name = "next", .id = 1,
                                            .label = PROTOBUF_C_LABEL_OPTIONAL,
                                            .type = PROTOBUF_C_TYPE_MESSAGE,
                                            .descriptor = &self_desc};
    self_desc = (ProtobufCMessageDescriptor){.magic = PROTOBUF_C__MESSAGE_DESCRIPTOR_MAGIC,
                                             .name = "Self", .n_fields = 1,
                                             .fields = &self_field,
                                             .fields_sorted_by_name = &index,
                                             .n_field_ranges = 1, .field_ranges = ranges};
    enum { DEPTH = 40 };
    uint8_t deep[2 * DEPTH];
    for (int i = 0; i < DEPTH; i++) {
        deep[2 * i] = 0x0a;                          /* field 1, length-delimited */
        deep[2 * i + 1] = (uint8_t)(2 * (DEPTH - 1 - i)); /* the rest */
    }
    assert_int_equal(request_strings_check(&self_desc, deep, sizeof deep, why, sizeof why),
                     REQUEST_MALFORMED);
    assert_int_equal(request_strings_check(&self_desc, deep + 2 * (DEPTH - 20), 40, why,
                                           sizeof why),
                     REQUEST_OK);
}

static void test_text_rules(void **state)
{
    (void)state;
    int nul;
    assert_int_equal(msc_text_first_bad((const unsigned char *)"abc", 3, &nul), 3);
    assert_int_equal(msc_text_first_bad((const unsigned char *)"a\0c", 3, &nul), 1);
    assert_true(nul);
    static const char *const bad[] = {"\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80",
                                      "\xf4\x90\x80\x80", "\xf8\x88\x80\x80\x80", "\x80",
                                      "\xe2\x82"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(msc_text_first_bad((const unsigned char *)bad[k], strlen(bad[k]), &nul), 0);
        assert_false(nul);
    }
    assert_int_equal(msc_text_first_bad((const unsigned char *)"\xf0\x9f\x90\x88", 4, NULL), 4);
    assert_true(msc_name_ok("cat.ply"));
    assert_true(msc_name_ok("\xc3\xa9t\xc3\xa9.off"));
    assert_false(msc_name_ok(""));
    assert_false(msc_name_ok("a\nb"));
    assert_false(msc_name_ok("a\x7f"));
    char longest[MSC_NAME_MAX_BYTES + 2];
    memset(longest, 'x', sizeof longest);
    longest[MSC_NAME_MAX_BYTES] = '\0';
    assert_true(msc_name_ok(longest));
    longest[MSC_NAME_MAX_BYTES] = 'x';
    longest[MSC_NAME_MAX_BYTES + 1] = '\0';
    assert_false(msc_name_ok(longest));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_job_id),
        cmocka_unit_test(test_submit_names_and_bytes),
        cmocka_unit_test(test_hello_token),
        cmocka_unit_test(test_unknown_fields),
        cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_text_rules),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
