/* The client library against a scripted fake server (tests/support/
 * fake_mscd.c): a round trip of every request type, checking both what the
 * client sent and what it returned; then a hostile server (truncated,
 * oversized, garbage, unknown and mistyped frames, malformed answers,
 * silence) must give clean errors, never a crash or a bad value. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "fake_mscd.h"
#include "frame.h"
#include "msc_client.h"
#include "result_fixture.h"
#include "sha256.h"
#include "text_rules.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- helpers ---- */

static msc_client *client_on(fake_mscd *f)
{
    msc_client *c = msc_client_from_fd(fake_mscd_start_pair(f), "fake");
    assert_non_null(c);
    msc_client_set_timeout(c, 5000);
    return c;
}

/* Closes the client and waits for the fake server, so its record is final. */
static void finish(fake_mscd *f, msc_client *c)
{
    msc_client_close(c);
    fake_mscd_stop(f);
}

static Msc__JobStatus job_status(const char *id, Msc__JobState state)
{
    Msc__JobStatus js = MSC__JOB_STATUS__INIT;
    js.job_id = (char *)id;
    js.has_state = 1;
    js.state = state;
    return js;
}

static void digest_of(int k, uint8_t *d)
{
    memset(d, 0, MSC_SHA256_LEN);
    d[0] = (uint8_t)k;
    d[31] = (uint8_t)(255 - k);
}

/* ---- round trips ---- */

static void test_hello_round_trip(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 1000);
    msc_client *c = client_on(f);
    Msc__HelloResponse *h = NULL;
    msc_client_err err;
    assert_int_equal(msc_client_hello(c, "s3cret", "tester", &h, &err), MSC_CLIENT_OK);
    assert_string_equal(h->server, "mscd 0.1");
    assert_int_equal(h->max_frame, 1000);
    msc__hello_response__free_unpacked(h, NULL);

    /* The server's frame limit now applies to requests, before sending. */
    static uint8_t big[2000];
    assert_int_equal(msc_client_put_mesh(c, "big.ply", MSC__MESH_FORMAT__MESH_FORMAT_PLY, big,
                                         sizeof big, NULL, &err), MSC_CLIENT_EINPUT);
    assert_non_null(strstr(err.msg, "frame limit"));
    finish(f, c);

    assert_int_equal(fake_mscd_nrequests(f), 1);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_int_equal(q->body_case, MSC__REQUEST__BODY_HELLO);
    assert_int_equal(q->hello->protocol_version, MSC_PROTOCOL_VERSION);
    assert_string_equal(q->hello->token, "s3cret");
    assert_string_equal(q->hello->client, "tester");
    fake_mscd_free(f);
}

static void test_hello_without_token(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    msc_client *c = client_on(f);
    msc_client_err err;
    assert_int_equal(msc_client_hello(c, NULL, NULL, NULL, &err), MSC_CLIENT_OK);
    finish(f, c);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_null(q->hello->token);
    assert_null(q->hello->client);
    fake_mscd_free(f);
}

/* The server closes after UNAUTHENTICATED, so the client must not try to
 * use the connection again. */
static void test_hello_refused(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED, "wrong token");
    msc_client *c = client_on(f);
    msc_client_err err;
    assert_int_equal(msc_client_hello(c, "nope", NULL, NULL, &err), MSC_CLIENT_ESERVER);
    assert_int_equal(err.server_code, MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED);
    assert_string_equal(err.msg, "wrong token");
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_EPROTO);
    assert_non_null(strstr(err.msg, "connect again"));
    finish(f, c);
    assert_int_equal(fake_mscd_nrequests(f), 1);
    fake_mscd_free(f);
}

static void test_hello_wrong_version(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, 3, 0);
    msc_client *c = client_on(f);
    msc_client_err err;
    Msc__HelloResponse *h = (Msc__HelloResponse *)&err; /* must be left alone */
    assert_int_equal(msc_client_hello(c, NULL, NULL, &h, &err), MSC_CLIENT_EPROTO);
    assert_non_null(strstr(err.msg, "protocol 3"));
    assert_ptr_equal(h, (Msc__HelloResponse *)&err);
    finish(f, c);
    fake_mscd_free(f);
}

static void test_ping(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_ping(f);
    fake_mscd_ping(f);
    msc_client *c = client_on(f);
    msc_client_err err;
    double ms = -1;
    assert_int_equal(msc_client_ping(c, &ms, &err), MSC_CLIENT_OK);
    assert_true(ms >= 0 && isfinite(ms));
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_OK);
    finish(f, c);
    assert_int_equal(fake_mscd_nrequests(f), 2);
    assert_int_equal(fake_mscd_request(f, 1)->body_case, MSC__REQUEST__BODY_PING);
    fake_mscd_free(f);
}

static void test_missing_round_trip(void **state)
{
    (void)state;
    uint8_t digests[4 * 32];
    for (int i = 0; i < 4; i++)
        digest_of(i, digests + 32 * i);
    memcpy(digests + 3 * 32, digests, 32); /* shape 3 is shape 0 again */
    uint8_t lack[2 * 32];
    memcpy(lack, digests + 2 * 32, 32);
    memcpy(lack + 32, digests, 32);
    fake_mscd *f = fake_mscd_new();
    fake_mscd_missing(f, lack, 2);
    msc_client *c = client_on(f);
    unsigned char lacking[4];
    msc_client_err err;
    assert_int_equal(msc_client_missing(c, digests, 4, lacking, &err), MSC_CLIENT_OK);
    assert_int_equal(lacking[0], 1);
    assert_int_equal(lacking[1], 0);
    assert_int_equal(lacking[2], 1);
    assert_int_equal(lacking[3], 1);
    finish(f, c);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_int_equal(q->body_case, MSC__REQUEST__BODY_MISSING);
    assert_int_equal(q->missing->n_sha256, 4);
    for (int i = 0; i < 4; i++) {
        assert_int_equal(q->missing->sha256[i].len, 32);
        assert_memory_equal(q->missing->sha256[i].data, digests + 32 * i, 32);
    }
    fake_mscd_free(f);
}

static void test_missing_malicious(void **state)
{
    (void)state;
    uint8_t digests[2 * 32], other[32], shortd[32];
    digest_of(1, digests);
    digest_of(2, digests + 32);
    digest_of(9, other);
    memcpy(shortd, digests, 32);
    ProtobufCBinaryData unasked[1] = {{32, other}};
    ProtobufCBinaryData truncated[1] = {{31, shortd}};
    ProtobufCBinaryData too_many[3] = {{32, digests}, {32, digests + 32}, {32, digests}};
    struct {
        ProtobufCBinaryData *d;
        size_t n;
        const char *why;
    } cases[] = {{unasked, 1, "not asked"}, {truncated, 1, "not asked"},
                 {too_many, 3, "more digests"}};
    for (size_t k = 0; k < 3; k++) {
        fake_mscd *f = fake_mscd_new();
        fake_mscd_missing_raw(f, cases[k].d, cases[k].n);
        msc_client *c = client_on(f);
        unsigned char lacking[2];
        msc_client_err err;
        assert_int_equal(msc_client_missing(c, digests, 2, lacking, &err), MSC_CLIENT_EPROTO);
        assert_non_null(strstr(err.msg, cases[k].why));
        finish(f, c);
        fake_mscd_free(f);
    }
}

static void test_put_mesh_round_trip(void **state)
{
    (void)state;
    const uint8_t data[] = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    uint8_t sha[32];
    msc_sha256_buf(data, sizeof data - 1, sha);
    fake_mscd *f = fake_mscd_new();
    fake_mscd_put(f, sha, 32, 502, 1000);
    msc_client *c = client_on(f);
    Msc__PutMeshResponse *out = NULL;
    msc_client_err err;
    assert_int_equal(msc_client_put_mesh(c, "tri.off", MSC__MESH_FORMAT__MESH_FORMAT_OFF, data,
                                         sizeof data - 1, &out, &err), MSC_CLIENT_OK);
    assert_int_equal(out->vertices, 502);
    assert_int_equal(out->faces, 1000);
    assert_memory_equal(out->sha256.data, sha, 32);
    msc__put_mesh_response__free_unpacked(out, NULL);
    finish(f, c);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_int_equal(q->body_case, MSC__REQUEST__BODY_PUT_MESH);
    assert_string_equal(q->put_mesh->name, "tri.off");
    assert_int_equal(q->put_mesh->format, MSC__MESH_FORMAT__MESH_FORMAT_OFF);
    assert_int_equal(q->put_mesh->data.len, sizeof data - 1);
    assert_memory_equal(q->put_mesh->data.data, data, sizeof data - 1);
    fake_mscd_free(f);
}

static void test_put_mesh_wrong_digest(void **state)
{
    (void)state;
    uint8_t wrong[32] = {1}, sha[32];
    msc_sha256_buf("x", 1, sha);
    for (int k = 0; k < 2; k++) {
        fake_mscd *f = fake_mscd_new();
        fake_mscd_put(f, k ? sha : wrong, k ? 16 : 32, 502, 1000);
        msc_client *c = client_on(f);
        msc_client_err err;
        Msc__PutMeshResponse *out = NULL;
        assert_int_equal(msc_client_put_mesh(c, "x.ply", MSC__MESH_FORMAT__MESH_FORMAT_PLY,
                                             (const uint8_t *)"x", 1, &out, &err),
                         MSC_CLIENT_EPROTO);
        assert_null(out);
        assert_non_null(strstr(err.msg, "different SHA-256"));
        finish(f, c);
        fake_mscd_free(f);
    }
}

static char *temp_file(const char *suffix, const char *content)
{
    char *path = malloc(64);
    assert_non_null(path);
    snprintf(path, 64, "/tmp/msc-test-XXXXXX%s", suffix);
    int fd = mkstemps(path, (int)strlen(suffix));
    assert_true(fd >= 0);
    assert_int_equal(write(fd, content, strlen(content)), (ssize_t)strlen(content));
    close(fd);
    return path;
}

/* put_file names the upload by the base name, takes the format from the
 * extension, reports the digest of what it sent, and prefixes a refusal
 * with the path. */
static void test_put_file(void **state)
{
    (void)state;
    const char *content = "OFF\n0 0 0\n";
    char *path = temp_file(".OFF", content);
    uint8_t sha[32];
    msc_sha256_buf(content, strlen(content), sha);
    fake_mscd *f = fake_mscd_new();
    fake_mscd_put(f, sha, 32, 502, 1000);
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH, "0 vertices; a mesh needs at least 3");
    /* as mscd says it: the base name first, which the path replaces */
    char named[128];
    snprintf(named, sizeof named, "%s: 0 vertices; a mesh needs at least 3",
             strrchr(path, '/') + 1);
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH, named);
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, named);
    msc_client *c = client_on(f);
    uint8_t sent[32];
    msc_client_err err;
    assert_int_equal(msc_client_put_file(c, path, sent, NULL, &err), MSC_CLIENT_OK);
    assert_memory_equal(sent, sha, 32);
    assert_int_equal(msc_client_put_file(c, path, NULL, NULL, &err), MSC_CLIENT_ESERVER);
    assert_int_equal(err.server_code, MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH);
    char want[256];
    snprintf(want, sizeof want, "%s: 0 vertices; a mesh needs at least 3", path);
    assert_string_equal(err.msg, want);
    assert_true(msc_client_err_is_file(&err));
    assert_int_equal(msc_client_put_file(c, path, NULL, NULL, &err), MSC_CLIENT_ESERVER);
    assert_string_equal(err.msg, want);
    /* not about the file: left as the server said it */
    assert_int_equal(msc_client_put_file(c, path, NULL, NULL, &err), MSC_CLIENT_ESERVER);
    assert_string_equal(err.msg, named);
    assert_false(msc_client_err_is_file(&err));
    finish(f, c);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_string_equal(q->put_mesh->name, strrchr(path, '/') + 1);
    /* the server reads the format from the bytes, not the extension */
    assert_int_equal(q->put_mesh->format, MSC__MESH_FORMAT__MESH_FORMAT_AUTO);
    assert_memory_equal(q->put_mesh->data.data, content, strlen(content));
    unlink(path);
    free(path);
    fake_mscd_free(f);
}

static void test_put_file_unreadable(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    msc_client *c = client_on(f);
    msc_client_err err;
    assert_int_equal(msc_client_put_file(c, "/nonexistent/leg.ply", NULL, NULL, &err),
                     MSC_CLIENT_EINPUT);
    assert_string_equal(err.msg, "/nonexistent/leg.ply: no such file or directory");
    assert_int_equal(msc_client_put_file(c, "/tmp", NULL, NULL, &err), MSC_CLIENT_EINPUT);
    assert_string_equal(err.msg, "/tmp: not a regular file");
    finish(f, c);
    assert_int_equal(fake_mscd_nrequests(f), 0);
    fake_mscd_free(f);
}

static void test_submit_round_trip(void **state)
{
    (void)state;
    uint8_t digests[3 * 32];
    for (int i = 0; i < 3; i++)
        digest_of(i + 5, digests + 32 * i);
    const char *names[3] = {"a.ply", "b.ply", "c.ply"};
    Msc__Params params = MSC__PARAMS__INIT;
    params.has_extremities = 1;
    params.extremities = 4;
    params.has_method = 1;
    params.method = MSC__METHOD__METHOD_EXHAUSTIVE;
    params.has_variant = 1;
    params.variant = MSC__VARIANT__VARIANT_PAPER;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_submit(f, "j-000042");
    fake_mscd_submit(f, "j-000043");
    msc_client *c = client_on(f);
    Msc__SubmitResponse *job = NULL;
    msc_client_err err;
    assert_int_equal(msc_client_submit(c, digests, 3, names, &params, "walk", &job, &err),
                     MSC_CLIENT_OK);
    assert_string_equal(job->job_id, "j-000042");
    msc__submit_response__free_unpacked(job, NULL);
    assert_int_equal(msc_client_submit(c, digests, 2, NULL, NULL, NULL, &job, &err),
                     MSC_CLIENT_OK);
    assert_string_equal(job->job_id, "j-000043");
    msc__submit_response__free_unpacked(job, NULL);
    finish(f, c);

    const Msc__SubmitRequest *s = fake_mscd_request(f, 0)->submit;
    assert_int_equal(s->n_sha256, 3);
    for (int i = 0; i < 3; i++)
        assert_memory_equal(s->sha256[i].data, digests + 32 * i, 32);
    assert_int_equal(s->n_names, 3);
    assert_string_equal(s->names[2], "c.ply");
    assert_string_equal(s->name, "walk");
    assert_non_null(s->params);
    assert_true(s->params->has_extremities);
    assert_int_equal(s->params->extremities, 4);
    assert_true(s->params->has_method);
    assert_int_equal(s->params->method, MSC__METHOD__METHOD_EXHAUSTIVE);
    assert_true(s->params->has_variant);
    assert_int_equal(s->params->variant, MSC__VARIANT__VARIANT_PAPER);
    assert_false(s->params->has_samples); /* unset: the server's default */
    assert_false(s->params->has_keep);
    assert_false(s->params->has_geodesic);

    s = fake_mscd_request(f, 1)->submit;
    assert_int_equal(s->n_sha256, 2);
    assert_int_equal(s->n_names, 0);
    assert_null(s->params);
    assert_null(s->name);
    fake_mscd_free(f);
}

static void test_submit_bad_job_id(void **state)
{
    (void)state;
    const char *bad[] = {"", "two words", "tab\there", "\x1b[2J", "caf\xc3\xa9"};
    uint8_t d[32];
    digest_of(1, d);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        fake_mscd *f = fake_mscd_new();
        fake_mscd_submit(f, bad[k]);
        msc_client *c = client_on(f);
        Msc__SubmitResponse untouched, *job = &untouched;
        msc_client_err err;
        assert_int_equal(msc_client_submit(c, d, 1, NULL, NULL, NULL, &job, &err),
                         MSC_CLIENT_EPROTO);
        assert_null(job);
        assert_non_null(strstr(err.msg, "malformed job id"));
        finish(f, c);
        fake_mscd_free(f);
    }
}

static void test_status_round_trip(void **state)
{
    (void)state;
    Msc__Params p = MSC__PARAMS__INIT;
    Msc__JobStatus js = job_status("j-1", MSC__JOB_STATE__JOB_STATE_RUNNING);
    js.has_stage = js.has_done = js.has_total = 1;
    js.stage = MSC__STAGE__STAGE_GRAPH;
    js.done = 2;
    js.total = 5;
    js.params = &p;
    js.has_profiles_hit = 1;
    js.profiles_hit = 3;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_status(f, &js);
    msc_client *c = client_on(f);
    Msc__JobStatus *out = NULL;
    msc_client_err err;
    assert_int_equal(msc_client_status(c, "j-1", &out, &err), MSC_CLIENT_OK);
    assert_string_equal(out->job_id, "j-1");
    assert_int_equal(out->state, MSC__JOB_STATE__JOB_STATE_RUNNING);
    assert_int_equal(out->stage, MSC__STAGE__STAGE_GRAPH);
    assert_int_equal(out->done, 2);
    assert_int_equal(out->total, 5);
    assert_int_equal(out->profiles_hit, 3);
    /* unset parameters stay unset: their defaults are the server's
     * (HelloResponse.defaults), not the .proto's */
    assert_false(out->params->has_samples);
    assert_false(out->params->has_extremities);
    assert_false(out->params->has_method);
    assert_false(out->params->has_variant);
    msc__job_status__free_unpacked(out, NULL);
    finish(f, c);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_int_equal(q->body_case, MSC__REQUEST__BODY_STATUS);
    assert_string_equal(q->status->job_id, "j-1");
    fake_mscd_free(f);
}

/* Answers that name another job or carry enum values outside the schema. */
static void test_status_malicious(void **state)
{
    (void)state;
    for (int k = 0; k < 4; k++) {
        Msc__Params p = MSC__PARAMS__INIT;
        Msc__JobStatus js = job_status(k == 0 ? "j-2" : "j-1", MSC__JOB_STATE__JOB_STATE_RUNNING);
        if (k == 1)
            js.state = (Msc__JobState)9;
        if (k == 2) {
            js.has_stage = 1;
            js.stage = (Msc__Stage)-3;
        }
        if (k == 3) {
            p.has_method = 1;
            p.method = (Msc__Method)77;
            js.params = &p;
        }
        fake_mscd *f = fake_mscd_new();
        fake_mscd_status(f, &js);
        msc_client *c = client_on(f);
        Msc__JobStatus *out = NULL;
        msc_client_err err;
        assert_int_equal(msc_client_status(c, "j-1", &out, &err), MSC_CLIENT_EPROTO);
        assert_null(out);
        finish(f, c);
        fake_mscd_free(f);
    }
}

static void test_job_id_argument_checked(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    msc_client *c = client_on(f);
    Msc__JobStatus *out;
    Msc__Result *r;
    msc_client_err err;
    assert_int_equal(msc_client_status(c, "a b", &out, &err), MSC_CLIENT_EINPUT);
    assert_int_equal(msc_client_cancel(c, "", &out, &err), MSC_CLIENT_EINPUT);
    assert_int_equal(msc_client_fetch(c, "x\n", &r, &err), MSC_CLIENT_EINPUT);
    assert_non_null(strstr(err.msg, "not a job id"));
    finish(f, c);
    assert_int_equal(fake_mscd_nrequests(f), 0);
    fake_mscd_free(f);
}

static void test_cancel(void **state)
{
    (void)state;
    Msc__JobStatus js = job_status("j-9", MSC__JOB_STATE__JOB_STATE_CANCELLED);
    Msc__CancelResponse cr = MSC__CANCEL_RESPONSE__INIT;
    cr.job = &js;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_body(f, "cancel", &cr.base);
    msc_client *c = client_on(f);
    Msc__JobStatus *out;
    msc_client_err err;
    assert_int_equal(msc_client_cancel(c, "j-9", &out, &err), MSC_CLIENT_OK);
    assert_int_equal(out->state, MSC__JOB_STATE__JOB_STATE_CANCELLED);
    msc__job_status__free_unpacked(out, NULL);
    finish(f, c);
    assert_int_equal(fake_mscd_request(f, 0)->body_case, MSC__REQUEST__BODY_CANCEL);
    assert_string_equal(fake_mscd_request(f, 0)->cancel->job_id, "j-9");
    fake_mscd_free(f);
}

typedef struct seen {
    int n;
    int state[8], stage[8];
    uint32_t done[8];
} seen;

static void record(void *ctx, const Msc__JobStatus *st)
{
    seen *s = ctx;
    if (s->n < 8) {
        s->state[s->n] = st->state;
        s->stage[s->n] = st->has_stage ? (int)st->stage : 0;
        s->done[s->n] = st->done;
    }
    s->n++;
}

/* wait polls until a final state, showing every status to the callback. */
static void test_wait(void **state)
{
    (void)state;
    const Msc__JobState final[3] = {MSC__JOB_STATE__JOB_STATE_DONE, MSC__JOB_STATE__JOB_STATE_FAILED,
                                    MSC__JOB_STATE__JOB_STATE_CANCELLED};
    const int want_rc[3] = {MSC_CLIENT_OK, MSC_CLIENT_EJOB, MSC_CLIENT_EJOB};
    const char *want_msg[3] = {NULL, "job j-5 failed: shape 2 (leg.ply): 2 components",
                               "job j-5 was cancelled"};
    for (int k = 0; k < 3; k++) {
        fake_mscd *f = fake_mscd_new();
        Msc__JobStatus q = job_status("j-5", MSC__JOB_STATE__JOB_STATE_QUEUED);
        fake_mscd_status(f, &q);
        Msc__JobStatus r1 = job_status("j-5", MSC__JOB_STATE__JOB_STATE_RUNNING);
        r1.has_stage = r1.has_done = r1.has_total = 1;
        r1.stage = MSC__STAGE__STAGE_PROFILE;
        r1.done = 1;
        r1.total = 3;
        fake_mscd_status(f, &r1);
        Msc__JobStatus end = job_status("j-5", final[k]);
        end.error = k == 1 ? (char *)"shape 2 (leg.ply): 2 components" : NULL;
        fake_mscd_status(f, &end);
        msc_client *c = client_on(f);
        seen s = {0};
        Msc__JobStatus *out = NULL;
        msc_client_err err;
        assert_int_equal(msc_client_wait(c, "j-5", 1, record, &s, &out, &err), want_rc[k]);
        assert_int_equal(s.n, 3);
        assert_int_equal(s.state[0], MSC__JOB_STATE__JOB_STATE_QUEUED);
        assert_int_equal(s.state[1], MSC__JOB_STATE__JOB_STATE_RUNNING);
        assert_int_equal(s.stage[1], MSC__STAGE__STAGE_PROFILE);
        assert_int_equal(s.done[1], 1);
        assert_int_equal(s.state[2], final[k]);
        assert_int_equal(out->state, final[k]);
        if (want_msg[k])
            assert_string_equal(err.msg, want_msg[k]);
        msc__job_status__free_unpacked(out, NULL);
        finish(f, c);
        assert_int_equal(fake_mscd_nrequests(f), 3);
        fake_mscd_free(f);
    }
}

static void test_list(void **state)
{
    (void)state;
    Msc__JobStatus a = job_status("j-2", MSC__JOB_STATE__JOB_STATE_DONE);
    Msc__JobStatus b = job_status("j-1", MSC__JOB_STATE__JOB_STATE_FAILED);
    Msc__JobStatus bad = job_status("j 3", MSC__JOB_STATE__JOB_STATE_DONE);
    Msc__JobStatus *good[2] = {&a, &b}, *evil[3] = {&a, &b, &bad};
    fake_mscd *f = fake_mscd_new();
    fake_mscd_list(f, good, 2);
    fake_mscd_list(f, evil, 3);
    msc_client *c = client_on(f);
    Msc__ListResponse *l = NULL;
    msc_client_err err;
    assert_int_equal(msc_client_list(c, 7, &l, &err), MSC_CLIENT_OK);
    assert_int_equal(l->n_jobs, 2);
    assert_string_equal(l->jobs[0]->job_id, "j-2");
    assert_int_equal(l->jobs[1]->state, MSC__JOB_STATE__JOB_STATE_FAILED);
    msc__list_response__free_unpacked(l, NULL);
    assert_int_equal(msc_client_list(c, 0, &l, &err), MSC_CLIENT_EPROTO);
    assert_null(l);
    finish(f, c);
    const Msc__ListRequest *q = fake_mscd_request(f, 0)->list;
    assert_true(q->has_limit);
    assert_int_equal(q->limit, 7);
    q = fake_mscd_request(f, 1)->list;
    assert_false(q->has_limit);
    assert_int_equal(q->limit, 100); /* the proto default */
    fake_mscd_free(f);
}

static void test_stats(void **state)
{
    (void)state;
    Msc__StatsResponse s = MSC__STATS_RESPONSE__INIT;
    s.server = (char *)"mscd 0.1";
    s.has_workers = 1;
    s.workers = 2;
    s.has_cache_hits = 1;
    s.cache_hits = 1ull << 40;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_body(f, "stats", &s.base);
    msc_client *c = client_on(f);
    Msc__StatsResponse *out;
    msc_client_err err;
    assert_int_equal(msc_client_stats(c, &out, &err), MSC_CLIENT_OK);
    assert_string_equal(out->server, "mscd 0.1");
    assert_int_equal(out->workers, 2);
    assert_true(out->cache_hits == 1ull << 40);
    assert_false(out->has_meshes);
    msc__stats_response__free_unpacked(out, NULL);
    finish(f, c);
    assert_int_equal(fake_mscd_request(f, 0)->body_case, MSC__REQUEST__BODY_STATS);
    fake_mscd_free(f);
}

static void test_fetch_round_trip(void **state)
{
    (void)state;
    result_fixture fx;
    result_fixture_init(&fx);
    fx.params.has_variant = 1;
    fx.params.variant = MSC__VARIANT__VARIANT_PAPER;
    fx.shape[1].has_oriented = 1;
    fx.shape[1].oriented = 0;
    fx.pair[0].has_orientation = 1;
    fx.pair[0].orientation = 0.25;
    fx.pair[0].has_flip_suspect = 1;
    fx.pair[0].flip_suspect = 1;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_fetch(f, &fx.r);
    msc_client *c = client_on(f);
    Msc__Result *r = NULL;
    msc_client_err err;
    assert_int_equal(msc_client_fetch(c, "job-7", &r, &err), MSC_CLIENT_OK);
    assert_int_equal(r->n_shapes, 3);
    assert_int_equal(r->shapes[1]->vertices, 12);
    assert_int_equal(r->shapes[2]->samples[2], 6);
    assert_int_equal(r->n_pairs, 3);
    assert_int_equal(r->pairs[1]->samples[0], 2);
    assert_true(r->pairs[2]->distortion == 1.0 / 3.0);
    assert_true(r->timing->path_s == 0.0625);
    assert_int_equal(r->params->method, MSC__METHOD__METHOD_SEQUENTIAL);
    assert_true(r->params->has_variant);
    assert_int_equal(r->params->variant, MSC__VARIANT__VARIANT_PAPER);
    assert_false(r->shapes[0]->has_oriented);
    assert_true(r->shapes[1]->has_oriented);
    assert_false(r->shapes[1]->oriented);
    assert_true(r->pairs[0]->has_orientation);
    assert_true(r->pairs[0]->orientation == 0.25);
    assert_true(r->pairs[0]->has_flip_suspect && r->pairs[0]->flip_suspect);
    assert_false(r->pairs[1]->has_orientation);
    assert_false(r->pairs[1]->has_flip_suspect);
    msc__result__free_unpacked(r, NULL);
    finish(f, c);
    assert_string_equal(fake_mscd_request(f, 0)->fetch->job_id, "job-7");
    fake_mscd_free(f);
}

/* Each breaks one rule of proto/README.md "Results". */
static void break_pair_index(result_fixture *f) { f->pair_samples[1][2] = 3; }
static void break_pair_dup(result_fixture *f) { f->pair_samples[2][1] = 0; }
static void break_pair_len(result_fixture *f) { f->pair[0].n_samples = 2; }
static void break_pair_ext_len(result_fixture *f) { f->pair[2].n_extremities = 3; f->pair[2].extremities = f->pair_samples[2]; }
static void break_pair_order(result_fixture *f) { f->pair[0].from = 1; f->pair[0].to = 0; }
static void break_pair_beyond(result_fixture *f) { f->pair[2].to = 3; }
static void break_npairs(result_fixture *f) { f->r.n_pairs = 2; }
static void break_npath(result_fixture *f) { f->r.n_path = 1; }
static void break_path_perm(result_fixture *f) { f->perm[1][0] = 2; }
static void break_shape_index(result_fixture *f) { f->shape[1].index = 2; }
static void break_vertex_id(result_fixture *f) { f->samples[2][2] = 8; }
static void break_ext_vertex(result_fixture *f) { f->ext[0][1] = 4000000000u; }
static void break_shape_counts(result_fixture *f) { f->shape[1].n_samples = 2; }
static void break_sha(result_fixture *f) { f->shape[2].sha256.len = 31; }
static void break_one_shape(result_fixture *f) { f->r.n_shapes = 1; f->r.n_path = 0; f->r.n_pairs = 0; }
static void break_params(result_fixture *f) { f->params.extremities = 4; }
static void break_params_order(result_fixture *f) { f->params.extremities = 5; f->params.samples = 3; }
static void break_method(result_fixture *f) { f->params.method = (Msc__Method)7; }
static void break_nan(result_fixture *f) { f->pair[1].distortion = NAN; }
static void break_inf(result_fixture *f) { f->r.distortion = INFINITY; }
static void break_timing(result_fixture *f) { f->timing.graph_s = NAN; }
static void break_job(result_fixture *f) { f->r.job_id = (char *)"job-8"; }
static void break_job_id(result_fixture *f) { f->r.job_id = (char *)"job 7"; }

/* The universe form: a result with it passes; one whose universe is not
 * what its pairs say, or only partly there, does not. */
static void test_universe_checked(void **state)
{
    (void)state;
    result_fixture fx;
    msc_client_err err;
    result_fixture_init(&fx);
    result_fixture_add_universe(&fx);
    assert_int_equal(msc_result_check(&fx.r, &err), MSC_CLIENT_OK);
    fx.uni_samples[2][0] = 2;  /* a bijection still, but not the pairs' */
    fx.uni_samples[2][2] = 1;
    assert_int_equal(msc_result_check(&fx.r, &err), MSC_CLIENT_EPROTO);
    assert_non_null(strstr(err.msg, "universe"));
    result_fixture_add_universe(&fx);
    fx.uni_ext[0][0] = 1;      /* shape 0's are the universe */
    fx.uni_ext[0][1] = 0;
    assert_int_equal(msc_result_check(&fx.r, &err), MSC_CLIENT_EPROTO);
    result_fixture_add_universe(&fx);
    fx.shape[1].n_universe_samples = 0; /* all shapes or none */
    assert_int_equal(msc_result_check(&fx.r, &err), MSC_CLIENT_EPROTO);
}

static void test_fetch_malicious(void **state)
{
    (void)state;
    void (*breaks[])(result_fixture *) = {
        break_pair_index, break_pair_dup, break_pair_len, break_pair_ext_len,
        break_pair_order, break_pair_beyond, break_npairs, break_npath,
        break_path_perm, break_shape_index, break_vertex_id, break_ext_vertex,
        break_shape_counts, break_sha, break_one_shape, break_params,
        break_params_order, break_method, break_nan, break_inf, break_timing,
        break_job, break_job_id};
    for (size_t k = 0; k < sizeof breaks / sizeof breaks[0]; k++) {
        result_fixture fx;
        result_fixture_init(&fx);
        breaks[k](&fx);
        msc_client_err err;
        if (breaks[k] != break_job)
            assert_int_not_equal(msc_result_check(&fx.r, &err), MSC_CLIENT_OK);
        fake_mscd *f = fake_mscd_new();
        fake_mscd_fetch(f, &fx.r);
        msc_client *c = client_on(f);
        Msc__Result *r = (Msc__Result *)&fx; /* must become NULL */
        assert_int_equal(msc_client_fetch(c, "job-7", &r, &err), MSC_CLIENT_EPROTO);
        assert_null(r);
        assert_non_null(strstr(err.msg, "invalid answer to the fetch request"));
        finish(f, c);
        fake_mscd_free(f);
    }
}

static void test_fetch_refused(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_NOT_READY, "job j-3 is running (graph 2/5)");
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_JOB_FAILED, "job j-3 failed: shape 1: empty");
    msc_client *c = client_on(f);
    Msc__Result *r;
    msc_client_err err;
    assert_int_equal(msc_client_fetch(c, "j-3", &r, &err), MSC_CLIENT_ESERVER);
    assert_int_equal(err.server_code, MSC__ERROR_CODE__ERROR_CODE_NOT_READY);
    assert_string_equal(err.msg, "job j-3 is running (graph 2/5)");
    /* an error leaves the connection usable */
    assert_int_equal(msc_client_fetch(c, "j-3", &r, &err), MSC_CLIENT_ESERVER);
    assert_int_equal(err.server_code, MSC__ERROR_CODE__ERROR_CODE_JOB_FAILED);
    finish(f, c);
    assert_int_equal(fake_mscd_nrequests(f), 2);
    fake_mscd_free(f);
}

/* ---- hostile frames ---- */

static void test_bad_frames(void **state)
{
    (void)state;
    static const uint8_t truncated[] = {0, 0, 0, 100, 'x', 'x', 'x', 'x', 'x'};
    static const uint8_t header_only[] = {0, 0, 0};
    static const uint8_t oversized[] = {0xff, 0xff, 0xff, 0xf0, 1, 2, 3};
    static const uint8_t garbage[] = {0, 0, 0, 5, 0xff, 0xff, 0xff, 0xff, 0xff};
    /* a Response with only field 99 (unknown), varint 1 */
    static const uint8_t unknown[] = {0, 0, 0, 3, 0x98, 0x06, 0x01};
    static const uint8_t empty[] = {0, 0, 0, 0};
    /* Error.message set ("x"), Error.code missing */
    static const uint8_t missing_code[] = {0, 0, 0, 5, 0x0a, 0x03, 0x12, 0x01, 'x'};
    struct {
        const uint8_t *bytes;
        size_t len;
        const char *why;
    } cases[] = {
        {truncated, sizeof truncated, "broke while reading"},
        {header_only, sizeof header_only, "broke while reading"},
        {oversized, sizeof oversized, "over the client's limit"},
        {garbage, sizeof garbage, "not an msc Response"},
        {unknown, sizeof unknown, "different kind of response"},
        {empty, sizeof empty, "different kind of response"},
        {missing_code, sizeof missing_code, "an error without a code"},
        {NULL, 0, "closed the connection without answering"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fake_mscd *f = fake_mscd_new();
        fake_mscd_raw(f, cases[k].bytes, cases[k].len, 1);
        msc_client *c = client_on(f);
        msc_client_err err;
        assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_EPROTO);
        assert_non_null(strstr(err.msg, cases[k].why));
        assert_non_null(strstr(err.msg, "ping"));
        /* and the connection is not used again */
        assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_EPROTO);
        assert_non_null(strstr(err.msg, "unusable"));
        finish(f, c);
        assert_int_equal(fake_mscd_nrequests(f), 1);
        fake_mscd_free(f);
    }
}

/* A well-formed Response of the wrong kind. */
static void test_wrong_response_kind(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_ping(f);
    msc_client *c = client_on(f);
    Msc__JobStatus *out;
    msc_client_err err;
    assert_int_equal(msc_client_status(c, "j-1", &out, &err), MSC_CLIENT_EPROTO);
    assert_non_null(strstr(err.msg, "different kind of response"));
    assert_null(out);
    finish(f, c);
    fake_mscd_free(f);
}

static void test_silent_server(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_silence(f);
    msc_client *c = client_on(f);
    msc_client_set_timeout(c, 50);
    msc_client_err err;
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_EPROTO);
    assert_non_null(strstr(err.msg, "did not answer the ping request"));
    finish(f, c);
    fake_mscd_free(f);
}

static void test_error_message_sanitized(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "disk \x1b[31mfull\r\n\xc2\x9b" "2J ok \xc3\xa9");
    fake_mscd_error(f, (Msc__ErrorCode)99, "");
    msc_client *c = client_on(f);
    msc_client_err err;
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_ESERVER);
    assert_string_equal(err.msg, "disk ?[31mfull???2J ok \xc3\xa9");
    assert_int_equal(err.server_code, MSC__ERROR_CODE__ERROR_CODE_INTERNAL);
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_ESERVER);
    assert_string_equal(err.msg, "error 99");
    finish(f, c);
    fake_mscd_free(f);
}

/* The server reads the header of an oversized put_mesh, answers
 * LIMIT_EXCEEDED and closes: the client's send fails, yet it reports the
 * server's reason. */
static void test_server_refuses_oversized_frame(void **state)
{
    (void)state;
    size_t n = 8u << 20;
    uint8_t *data = calloc(n, 1);
    assert_non_null(data);
    fake_mscd *f = fake_mscd_new();
    Msc__Error e = MSC__ERROR__INIT;
    e.has_code = 1;
    e.code = MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED;
    e.message = (char *)"frame of 8388621 bytes is over the limit of 1048576 (--max-frame)";
    Msc__Response r = MSC__RESPONSE__INIT;
    r.error = &e;
    fake_mscd_refuse_frame(f, &r);
    msc_client *c = client_on(f);
    msc_client_err err;
    assert_int_equal(msc_client_put_mesh(c, "big.ply", MSC__MESH_FORMAT__MESH_FORMAT_PLY, data, n,
                                         NULL, &err), MSC_CLIENT_ESERVER);
    assert_int_equal(err.server_code, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED);
    assert_non_null(strstr(err.msg, "--max-frame"));
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_EPROTO);
    finish(f, c);
    free(data);
    fake_mscd_free(f);
}

/* ---- TCP ---- */

static void test_tcp_connect(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_ping(f);
    char addr[64];
    fake_mscd_start_tcp(f, addr, sizeof addr);
    msc_client *c;
    msc_client_err err;
    assert_int_equal(msc_client_connect(addr, 2000, &c, &err), MSC_CLIENT_OK);
    assert_int_equal(msc_client_hello(c, NULL, "t", NULL, &err), MSC_CLIENT_OK);
    assert_int_equal(msc_client_ping(c, NULL, &err), MSC_CLIENT_OK);
    finish(f, c);
    assert_int_equal(fake_mscd_nrequests(f), 2);
    fake_mscd_free(f);
}

static void test_connect_refused(void **state)
{
    (void)state;
    char addr[64], want[160];
    fake_mscd_refused_addr(addr, sizeof addr);
    snprintf(want, sizeof want, "cannot connect to %s: connection refused (is mscd "
             "running? set --server or MSC_SERVER)", addr);
    msc_client *c = (msc_client *)addr; /* must become NULL */
    msc_client_err err;
    assert_int_equal(msc_client_connect(addr, 2000, &c, &err), MSC_CLIENT_ECONNECT);
    assert_null(c);
    assert_string_equal(err.msg, want);
}

static void test_bad_addresses(void **state)
{
    (void)state;
    const char *bad[] = {"host:0", "host:65536", "host:12a", ":7341", "[::1",
                         "[::1]x", "host:", "[]:80", "host:123456"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        msc_client *c;
        msc_client_err err;
        assert_int_equal(msc_client_connect(bad[k], 100, &c, &err), MSC_CLIENT_EINPUT);
        assert_null(c);
        assert_non_null(strstr(err.msg, "bad server address"));
    }
    msc_client *c;
    msc_client_err err;
    assert_int_equal(msc_client_connect("no-such-host.invalid:7341", 100, &c, &err),
                     MSC_CLIENT_ECONNECT);
    assert_non_null(strstr(err.msg, "cannot resolve 'no-such-host.invalid'"));
}

/* ---- helpers of the library ---- */

static void test_sha256(void **state)
{
    (void)state;
    uint8_t d[32];
    char hex[65];
    msc_sha256_buf("abc", 3, d); /* FIPS 180-2, appendix B.1 */
    msc_sha256_hex(d, hex);
    assert_string_equal(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    msc_sha256_buf("", 0, d);
    msc_sha256_hex(d, hex);
    assert_string_equal(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    /* the file version streams in 64 KiB blocks: cross a block boundary */
    size_t n = 200000;
    char *big = malloc(n + 1);
    assert_non_null(big);
    for (size_t i = 0; i < n; i++)
        big[i] = (char)('a' + i % 26);
    big[n] = '\0';
    char *path = temp_file(".bin", big);
    uint8_t want[32];
    msc_sha256_buf(big, n, want);
    assert_int_equal(msc_sha256_file(path, d, NULL), 0);
    assert_memory_equal(d, want, 32);
    unlink(path);
    assert_int_equal(msc_sha256_file(path, d, NULL), -1);
    assert_int_equal(msc_sha256_file("/tmp", d, NULL), -1);
    free(path);
    free(big);
}

static void test_text_helpers(void **state)
{
    (void)state;
    /* one rule for both ends (proto/text_rules.c): old and new daemon ids */
    assert_true(msc_job_id_ok("j000001"));
    assert_true(msc_job_id_ok("jq3v7bm2xk4ahd5wz6pe2ny7rc"));
    assert_true(msc_job_id_ok("A_b-9"));
    assert_false(msc_job_id_ok("a:b/c_d.e")); /* never a path, whatever the id */
    assert_false(msc_job_id_ok(".."));
    assert_false(msc_job_id_ok(""));
    assert_false(msc_job_id_ok(NULL));
    assert_false(msc_job_id_ok("a b"));
    assert_false(msc_job_id_ok("\xc3\xa9"));
    char id[MSC_JOB_ID_MAX_BYTES + 2];
    memset(id, 'x', sizeof id);
    id[MSC_JOB_ID_MAX_BYTES] = '\0';
    assert_true(msc_job_id_ok(id));
    id[MSC_JOB_ID_MAX_BYTES] = 'x';
    id[MSC_JOB_ID_MAX_BYTES + 1] = '\0';
    assert_false(msc_job_id_ok(id));

    char out[8];
    msc_client_sanitize("abcdefghij", out, sizeof out);
    assert_string_equal(out, "abcdefg");
    msc_client_sanitize("a\x7f\x01", out, sizeof out);
    assert_string_equal(out, "a??");
    msc_client_sanitize(NULL, out, sizeof out);
    assert_string_equal(out, "");

    char b[32];
    assert_string_equal(msc_client_enum_name(&msc__method__descriptor, 0, NULL, b, sizeof b), "dp");
    assert_string_equal(msc_client_enum_name(&msc__geodesic__descriptor, 1, NULL, b, sizeof b),
                        "dijkstra");
    assert_string_equal(msc_client_enum_name(&msc__stage__descriptor, 2, "STAGE_", b, sizeof b),
                        "graph");
    assert_string_equal(msc_client_enum_name(&msc__method__descriptor, 3, NULL, b, sizeof b),
                        "sync");
    assert_null(msc_client_enum_name(&msc__method__descriptor, 4, NULL, b, sizeof b));
    assert_string_equal(msc_client_enum_name(&msc__variant__descriptor, 0, NULL, b, sizeof b),
                        "refined");
    assert_string_equal(msc_client_enum_name(&msc__variant__descriptor, 1, NULL, b, sizeof b),
                        "paper");
    assert_null(msc_client_enum_name(&msc__variant__descriptor, 2, NULL, b, sizeof b));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hello_round_trip),
        cmocka_unit_test(test_hello_without_token),
        cmocka_unit_test(test_hello_refused),
        cmocka_unit_test(test_hello_wrong_version),
        cmocka_unit_test(test_ping),
        cmocka_unit_test(test_missing_round_trip),
        cmocka_unit_test(test_missing_malicious),
        cmocka_unit_test(test_put_mesh_round_trip),
        cmocka_unit_test(test_put_mesh_wrong_digest),
        cmocka_unit_test(test_put_file),
        cmocka_unit_test(test_put_file_unreadable),
        cmocka_unit_test(test_submit_round_trip),
        cmocka_unit_test(test_submit_bad_job_id),
        cmocka_unit_test(test_status_round_trip),
        cmocka_unit_test(test_status_malicious),
        cmocka_unit_test(test_job_id_argument_checked),
        cmocka_unit_test(test_cancel),
        cmocka_unit_test(test_wait),
        cmocka_unit_test(test_list),
        cmocka_unit_test(test_stats),
        cmocka_unit_test(test_fetch_round_trip),
        cmocka_unit_test(test_universe_checked),
        cmocka_unit_test(test_fetch_malicious),
        cmocka_unit_test(test_fetch_refused),
        cmocka_unit_test(test_bad_frames),
        cmocka_unit_test(test_wrong_response_kind),
        cmocka_unit_test(test_silent_server),
        cmocka_unit_test(test_error_message_sanitized),
        cmocka_unit_test(test_server_refuses_oversized_frame),
        cmocka_unit_test(test_tcp_connect),
        cmocka_unit_test(test_connect_refused),
        cmocka_unit_test(test_bad_addresses),
        cmocka_unit_test(test_sha256),
        cmocka_unit_test(test_text_helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
