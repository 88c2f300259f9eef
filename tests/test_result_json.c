/* The outputs of `msc-client fetch` on the hand-built result of
 * tests/support/result_fixture.h. JSON (client/result_json.c): the exact
 * text, then the parsed document key by key, with every pair's vertex ids
 * worked out by hand from the index maps (va on shape `from`, vb on shape
 * `to`, 0-based). CSV (client/result_csv.c): the exact text. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "msc_client.h"
#include "result_fixture.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HEX(b) b b b b b b b b b b b b b b b b b b b b b b b b b b b b b b b b

static const char expected[] =
    "{\"job\":\"job-7\",\"name\":\"walk\","
    "\"params\":{\"extremities\":2,\"samples\":3,\"keep\":4,\"method\":\"sequential\","
    "\"geodesic\":\"dijkstra\",\"variant\":\"refined\"},"
    "\"shapes\":["
    "{\"index\":0,\"name\":\"a.ply\",\"sha256\":\"" HEX("10") "\",\"vertices\":10,"
    "\"faces\":16,\"extremities\":[4,7],\"samples\":[4,7,1],\"oriented\":true},"
    "{\"index\":1,\"name\":\"b.off\",\"sha256\":\"" HEX("20") "\",\"vertices\":12,"
    "\"faces\":20,\"extremities\":[0,11],\"samples\":[0,11,5],\"oriented\":true},"
    "{\"index\":2,\"name\":\"c.obj\",\"sha256\":\"" HEX("30") "\",\"vertices\":8,"
    "\"faces\":12,\"extremities\":[3,2],\"samples\":[3,2,6],\"oriented\":true}],"
    "\"path\":[[1,0],[0,1]],"
    "\"pairs\":["
    "{\"from\":0,\"to\":1,\"extremities\":[[4,11],[7,0]],"
    "\"samples\":[[4,11],[7,0],[1,5]],\"distortion\":0.125,"
    "\"orientation\":null,\"flip_suspect\":false},"
    "{\"from\":0,\"to\":2,\"extremities\":[[4,2],[7,3]],"
    "\"samples\":[[4,6],[7,3],[1,2]],\"distortion\":0.10000000000000001,"
    "\"orientation\":null,\"flip_suspect\":false},"
    "{\"from\":1,\"to\":2,\"extremities\":[[0,3],[11,2]],"
    "\"samples\":[[0,3],[11,6],[5,2]],\"distortion\":0.33333333333333331,"
    "\"orientation\":null,\"flip_suspect\":false}],"
    "\"distortion\":{\"overall\":0.25,\"path\":0.20000000000000001},"
    "\"timing_s\":{\"profile\":1.5,\"graph\":0.25,\"path\":0.0625},"
    "\"cache\":{\"profiles_hit\":1,\"profiles_computed\":2}}\n";

static const char expected_csv[] =
    "# pair from,to,distortion,orientation,flip_suspect\n"
    "# pair 0,1,0.125,,0\n"
    "# pair 0,2,0.1,,0\n"
    "# pair 1,2,0.333333333,,0\n"
    "from,to,kind,index,vertex_from,vertex_to\n"
    "0,1,extremity,0,4,11\n"
    "0,1,extremity,1,7,0\n"
    "0,1,sample,0,4,11\n"
    "0,1,sample,1,7,0\n"
    "0,1,sample,2,1,5\n"
    "0,2,extremity,0,4,2\n"
    "0,2,extremity,1,7,3\n"
    "0,2,sample,0,4,6\n"
    "0,2,sample,1,7,3\n"
    "0,2,sample,2,1,2\n"
    "1,2,extremity,0,0,3\n"
    "1,2,extremity,1,11,2\n"
    "1,2,sample,0,0,3\n"
    "1,2,sample,1,11,6\n"
    "1,2,sample,2,5,2\n";

typedef int (*writer_fn)(FILE *f, const Msc__Result *r, msc_client_err *err);

/* Runs a writer into memory; *text is malloc'ed. */
static int write_to_text(writer_fn write, const Msc__Result *r, char **text,
                         msc_client_err *err)
{
    size_t len;
    FILE *f = open_memstream(text, &len);
    assert_non_null(f);
    int rc = write(f, r, err);
    fclose(f);
    return rc;
}

static int write_json(const Msc__Result *r, char **text, msc_client_err *err)
{
    return write_to_text(msc_result_write_json, r, text, err);
}

/* The JSON of the fixture as it is; malloc'ed. */
static char *fixture_json(void)
{
    result_fixture fx;
    result_fixture_init(&fx);
    char *text;
    msc_client_err err;
    assert_int_equal(write_json(&fx.r, &text, &err), MSC_CLIENT_OK);
    return text;
}

static void test_exact_text(void **state)
{
    (void)state;
    char *text = fixture_json();
    assert_string_equal(text, expected);
    free(text);
}

/* keys: exactly these, in this order. */
static void assert_keys(json_t *o, const char *const *keys, size_t n)
{
    assert_true(json_is_object(o));
    assert_int_equal(json_object_size(o), n);
    size_t i = 0;
    for (void *it = json_object_iter(o); it; it = json_object_iter_next(o, it), i++)
        assert_string_equal(json_object_iter_key(it), keys[i]);
}

static void assert_ints(json_t *a, const int *want, size_t n)
{
    assert_true(json_is_array(a));
    assert_int_equal(json_array_size(a), n);
    for (size_t i = 0; i < n; i++) {
        assert_true(json_is_integer(json_array_get(a, i)));
        assert_int_equal(json_integer_value(json_array_get(a, i)), want[i]);
    }
}

/* [[va, vb], ...] as a flat list va0, vb0, va1, ... */
static void assert_pairs(json_t *a, const int *want, size_t n)
{
    assert_true(json_is_array(a));
    assert_int_equal(json_array_size(a), n);
    for (size_t i = 0; i < n; i++)
        assert_ints(json_array_get(a, i), want + 2 * i, 2);
}

static void assert_real(json_t *v, double want)
{
    assert_true(json_is_real(v));
    assert_true(json_real_value(v) == want); /* 17 digits: exact */
}

static void test_schema(void **state)
{
    (void)state;
    char *text = fixture_json();
    json_error_t jerr;
    json_t *doc = json_loads(text, 0, &jerr);
    free(text);
    assert_non_null(doc);

    static const char *const top[] = {"job", "name", "params", "shapes", "path",
                                      "pairs", "distortion", "timing_s", "cache"};
    assert_keys(doc, top, 9);
    assert_string_equal(json_string_value(json_object_get(doc, "job")), "job-7");
    assert_string_equal(json_string_value(json_object_get(doc, "name")), "walk");

    json_t *params = json_object_get(doc, "params");
    static const char *const pkeys[] = {"extremities", "samples", "keep", "method", "geodesic",
                                        "variant"};
    assert_keys(params, pkeys, 6);
    assert_int_equal(json_integer_value(json_object_get(params, "extremities")), 2);
    assert_int_equal(json_integer_value(json_object_get(params, "samples")), 3);
    assert_int_equal(json_integer_value(json_object_get(params, "keep")), 4);
    assert_string_equal(json_string_value(json_object_get(params, "method")), "sequential");
    assert_string_equal(json_string_value(json_object_get(params, "geodesic")), "dijkstra");
    assert_string_equal(json_string_value(json_object_get(params, "variant")), "refined");

    static const char *const skeys[] = {"index", "name", "sha256", "vertices", "faces",
                                        "extremities", "samples", "oriented"};
    static const int ext[3][2] = {{4, 7}, {0, 11}, {3, 2}};
    static const int samples[3][3] = {{4, 7, 1}, {0, 11, 5}, {3, 2, 6}};
    static const int vertices[3] = {10, 12, 8}, faces[3] = {16, 20, 12};
    static const char *const names[3] = {"a.ply", "b.off", "c.obj"};
    static const char *const sha[3] = {HEX("10"), HEX("20"), HEX("30")};
    json_t *shapes = json_object_get(doc, "shapes");
    assert_int_equal(json_array_size(shapes), 3);
    for (int m = 0; m < 3; m++) {
        json_t *s = json_array_get(shapes, (size_t)m);
        assert_keys(s, skeys, 8);
        assert_int_equal(json_integer_value(json_object_get(s, "index")), m);
        assert_string_equal(json_string_value(json_object_get(s, "name")), names[m]);
        assert_string_equal(json_string_value(json_object_get(s, "sha256")), sha[m]);
        assert_int_equal(json_integer_value(json_object_get(s, "vertices")), vertices[m]);
        assert_int_equal(json_integer_value(json_object_get(s, "faces")), faces[m]);
        assert_ints(json_object_get(s, "extremities"), ext[m], 2);
        assert_ints(json_object_get(s, "samples"), samples[m], 3);
        assert_true(json_is_true(json_object_get(s, "oriented"))); /* unset: true */
    }

    /* path keeps extremity indices */
    static const int path[2][2] = {{1, 0}, {0, 1}};
    json_t *jpath = json_object_get(doc, "path");
    assert_int_equal(json_array_size(jpath), 2);
    for (int m = 0; m < 2; m++)
        assert_ints(json_array_get(jpath, (size_t)m), path[m], 2);

    /* Worked by hand: pair (0,2) samples map {2, 0, 1} sends sample 0 of
     * shape 0 (vertex 4) to sample 2 of shape 2 (vertex 6), and so on. */
    static const int from[3] = {0, 0, 1}, to[3] = {1, 2, 2};
    static const int pext[3][4] = {{4, 11, 7, 0}, {4, 2, 7, 3}, {0, 3, 11, 2}};
    static const int psamp[3][6] = {{4, 11, 7, 0, 1, 5}, {4, 6, 7, 3, 1, 2},
                                    {0, 3, 11, 6, 5, 2}};
    static const double pD[3] = {0.125, 0.1, 1.0 / 3.0};
    static const char *const pkeys2[] = {"from", "to", "extremities", "samples", "distortion",
                                         "orientation", "flip_suspect"};
    json_t *pairs = json_object_get(doc, "pairs");
    assert_int_equal(json_array_size(pairs), 3);
    for (int p = 0; p < 3; p++) {
        json_t *o = json_array_get(pairs, (size_t)p);
        assert_keys(o, pkeys2, 7);
        assert_int_equal(json_integer_value(json_object_get(o, "from")), from[p]);
        assert_int_equal(json_integer_value(json_object_get(o, "to")), to[p]);
        assert_pairs(json_object_get(o, "extremities"), pext[p], 2);
        assert_pairs(json_object_get(o, "samples"), psamp[p], 3);
        assert_real(json_object_get(o, "distortion"), pD[p]);
        assert_true(json_is_null(json_object_get(o, "orientation"))); /* unset: null */
        assert_true(json_is_false(json_object_get(o, "flip_suspect")));
    }

    json_t *d = json_object_get(doc, "distortion");
    static const char *const dkeys[] = {"overall", "path"};
    assert_keys(d, dkeys, 2);
    assert_real(json_object_get(d, "overall"), 0.25);
    assert_real(json_object_get(d, "path"), 0.2);

    json_t *t = json_object_get(doc, "timing_s");
    static const char *const tkeys[] = {"profile", "graph", "path"};
    assert_keys(t, tkeys, 3);
    assert_real(json_object_get(t, "profile"), 1.5);
    assert_real(json_object_get(t, "graph"), 0.25);
    assert_real(json_object_get(t, "path"), 0.0625);

    json_t *cache = json_object_get(doc, "cache");
    static const char *const ckeys[] = {"profiles_hit", "profiles_computed"};
    assert_keys(cache, ckeys, 2);
    assert_int_equal(json_integer_value(json_object_get(cache, "profiles_hit")), 1);
    assert_int_equal(json_integer_value(json_object_get(cache, "profiles_computed")), 2);
    json_decref(doc);
}

/* Doubles that need all 17 digits survive the text. */
static void test_full_precision(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    const double hard[3] = {0.1 + 0.2, 1e-300 * 3.14159, 2.0 / 3.0 * 1e10};
    for (int p = 0; p < 3; p++)
        fx.pair[p].distortion = hard[p];
    char *text;
    msc_client_err err;
    assert_int_equal(write_json(&fx.r, &text, &err), MSC_CLIENT_OK);
    json_t *doc = json_loads(text, 0, NULL);
    free(text);
    assert_non_null(doc);
    json_t *pairs = json_object_get(doc, "pairs");
    for (int p = 0; p < 3; p++)
        assert_real(json_object_get(json_array_get(pairs, (size_t)p), "distortion"), hard[p]);
    json_decref(doc);
}

/* The universe form, where the result has it, after "oriented". */
static void test_universe_json(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    result_fixture_add_universe(&fx);
    char *text;
    msc_client_err err;
    assert_int_equal(write_json(&fx.r, &text, &err), MSC_CLIENT_OK);
    assert_non_null(strstr(text, "\"samples\":[3,2,6],\"oriented\":true,"
                                 "\"universe\":{\"extremities\":[1,0],"
                                 "\"samples\":[1,2,0]}}"));
    free(text);
}

/* The orientation fields when set: a shape not oriented, a pair's score
 * (17 digits in the JSON, %.6g in the CSV comments), a suspected flip, and
 * variant paper. */
static void test_orientation_fields(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    fx.params.has_variant = 1;
    fx.params.variant = MSC__VARIANT__VARIANT_PAPER;
    fx.shape[0].has_oriented = 1;
    fx.shape[0].oriented = 1;
    fx.shape[2].has_oriented = 1;
    fx.shape[2].oriented = 0;
    fx.pair[0].has_orientation = 1;
    fx.pair[0].orientation = 2.0 / 3.0;
    fx.pair[0].has_flip_suspect = 1;
    fx.pair[0].flip_suspect = 0;
    fx.pair[1].has_orientation = 1;
    fx.pair[1].orientation = 0.125;
    fx.pair[1].has_flip_suspect = 1;
    fx.pair[1].flip_suspect = 1;
    /* pair (1,2): orientation unset (the check is off), flip_suspect set
     * but false */
    fx.pair[2].has_flip_suspect = 1;
    fx.pair[2].flip_suspect = 0;
    char *text;
    msc_client_err err;
    assert_int_equal(write_json(&fx.r, &text, &err), MSC_CLIENT_OK);
    assert_non_null(strstr(text, "\"geodesic\":\"dijkstra\",\"variant\":\"paper\"},"));
    assert_non_null(strstr(text, "\"samples\":[4,7,1],\"oriented\":true}"));
    assert_non_null(strstr(text, "\"samples\":[0,11,5],\"oriented\":true}"));
    assert_non_null(strstr(text, "\"samples\":[3,2,6],\"oriented\":false}"));
    assert_non_null(strstr(text, "\"distortion\":0.125,\"orientation\":0.66666666666666663,"
                                 "\"flip_suspect\":false}"));
    assert_non_null(strstr(text, "\"distortion\":0.10000000000000001,\"orientation\":0.125,"
                                 "\"flip_suspect\":true}"));
    assert_non_null(strstr(text, "\"distortion\":0.33333333333333331,\"orientation\":null,"
                                 "\"flip_suspect\":false}"));
    json_t *doc = json_loads(text, 0, NULL);
    free(text);
    assert_non_null(doc);
    json_t *pairs = json_object_get(doc, "pairs");
    assert_real(json_object_get(json_array_get(pairs, 0), "orientation"), 2.0 / 3.0);
    assert_real(json_object_get(json_array_get(pairs, 1), "orientation"), 0.125);
    json_decref(doc);

    assert_int_equal(write_to_text(msc_result_write_csv, &fx.r, &text, &err), MSC_CLIENT_OK);
    static const char head[] = "# pair from,to,distortion,orientation,flip_suspect\n"
                               "# pair 0,1,0.125,0.666667,0\n"
                               "# pair 0,2,0.1,0.125,1\n"
                               "# pair 1,2,0.333333333,,0\n";
    assert_int_equal(strncmp(text, head, strlen(head)), 0);
    /* the header and rows are as without them */
    assert_string_equal(text + strlen(head), strstr(expected_csv, "from,to,kind,"));
    free(text);
}

static void test_unnamed_job_is_null(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    fx.r.name = NULL;
    char *text;
    msc_client_err err;
    assert_int_equal(write_json(&fx.r, &text, &err), MSC_CLIENT_OK);
    assert_non_null(strstr(text, "{\"job\":\"job-7\",\"name\":null,\"params\":"));
    free(text);
}

/* jansson refuses strings that are not UTF-8: a clean error, no output. */
static void test_bad_utf8_name(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    fx.shape[1].name = (char *)"b\xff.off";
    char *text;
    msc_client_err err;
    assert_int_equal(write_json(&fx.r, &text, &err), MSC_CLIENT_EPROTO);
    assert_non_null(strstr(err.msg, "not UTF-8"));
    assert_string_equal(text, "");
    free(text);
}

/* An invalid result is refused by both writers before anything is written. */
static void test_invalid_result_refused(void **state)
{
    (void)state;
    const writer_fn writers[2] = {msc_result_write_json, msc_result_write_csv};
    for (int k = 0; k < 2; k++) {
        result_fixture fx;
        result_fixture_init(&fx);
        if (k)
            fx.pair[1].from = 2;
        else
            fx.pair_samples[0][0] = 7;
        char *text;
        msc_client_err err;
        assert_int_equal(write_to_text(writers[k], &fx.r, &text, &err), MSC_CLIENT_EPROTO);
        assert_string_equal(text, "");
        free(text);
    }
}

static void test_csv_exact_text(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    char *text;
    msc_client_err err;
    assert_int_equal(write_to_text(msc_result_write_csv, &fx.r, &text, &err), MSC_CLIENT_OK);
    assert_string_equal(text, expected_csv);
    free(text);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_text),
        cmocka_unit_test(test_schema),
        cmocka_unit_test(test_full_precision),
        cmocka_unit_test(test_orientation_fields),
        cmocka_unit_test(test_universe_json),
        cmocka_unit_test(test_unnamed_job_is_null),
        cmocka_unit_test(test_bad_utf8_name),
        cmocka_unit_test(test_invalid_result_refused),
        cmocka_unit_test(test_csv_exact_text),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
