/* build/msc-client as a pipeline runs it, against the scripted fake server
 * (tests/support/fake_mscd.c) on a loopback port: what it sends, what it
 * prints on stdout and stderr, and its exit codes (0 ok, 1 job failed or
 * server refused, 2 usage, 3 connection or protocol, 4 input file). The
 * binary is found next to this test's directory (build/tests/.. ). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "fake_mscd.h"
#include "frame.h"
#include "result_fixture.h"
#include "sha256.h"
#include "version.h"

#include <dirent.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static char client_path[4096];
static char workdir[] = "/tmp/msc-test-cli-XXXXXX";

typedef struct run {
    int rc;
    char out[65536], err[8192];
} run;

static void slurp(const char *path, char *buf, size_t len)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t n = fread(buf, 1, len - 1, f);
    buf[n] = '\0';
    fclose(f);
}

/* Runs msc-client with args (NULL-terminated); r gets exit code and output. */
static void run_client(run *r, const char *const *args)
{
    char outp[4200], errp[4200];
    snprintf(outp, sizeof outp, "%s/stdout", workdir);
    snprintf(errp, sizeof errp, "%s/stderr", workdir);
    const char *argv[32] = {client_path};
    size_t n = 1;
    for (; args[n - 1]; n++) {
        assert_true(n < 31);
        argv[n] = args[n - 1];
    }
    argv[n] = NULL;
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int o = open(outp, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int e = open(errp, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int in = open("/dev/null", O_RDONLY);
        if (o < 0 || e < 0 || in < 0)
            _exit(127);
        dup2(o, 1);
        dup2(e, 2);
        dup2(in, 0);
        execv(client_path, (char *const *)argv);
        _exit(127);
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    r->rc = WEXITSTATUS(status);
    slurp(outp, r->out, sizeof r->out);
    slurp(errp, r->err, sizeof r->err);
}

/* run_client with --server f (started here on a loopback port) before args;
 * f is stopped after, so its record of requests is final. */
static void run_on(fake_mscd *f, run *r, const char *const *args)
{
    char addr[64];
    fake_mscd_start_tcp(f, addr, sizeof addr);
    const char *argv[32] = {"--server", addr};
    size_t n = 2;
    for (; args[n - 2]; n++) {
        assert_true(n < 31);
        argv[n] = args[n - 2];
    }
    argv[n] = NULL;
    run_client(r, argv);
    fake_mscd_stop(f);
}

static char *write_file(const char *name, const char *content)
{
    static char paths[8][4200];
    static int next;
    char *p = paths[next++ % 8];
    snprintf(p, sizeof paths[0], "%s/%s", workdir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(content, f);
    fclose(f);
    return p;
}

static void reply_status(fake_mscd *f, const char *job, Msc__JobState state, int stage,
                         uint32_t done, uint32_t total, const char *error)
{
    Msc__JobStatus js = MSC__JOB_STATUS__INIT;
    js.job_id = (char *)job;
    js.has_state = 1;
    js.state = state;
    js.has_stage = js.has_done = js.has_total = stage > 0;
    js.stage = (Msc__Stage)stage;
    js.done = done;
    js.total = total;
    js.error = (char *)error;
    fake_mscd_status(f, &js);
}

static void test_usage(void **state)
{
    (void)state;
    run r;
    run_client(&r, (const char *[]){"--help", NULL});
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "usage: msc-client [--server HOST:PORT] [--token-file F] COMMAND"));
    assert_non_null(strstr(r.out, "exit codes:"));
    run_client(&r, (const char *[]){"submit", "--help", NULL});
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "--extremities N"));
    assert_non_null(strstr(r.out, "  --extremities N      extremities per shape, N, 2..10 "
                                  "(default 6)\n"));
    assert_non_null(strstr(r.out, "  --samples N          dense samples per shape, N-hat, "
                                  "N..2000 (default 50)\n"));
    assert_non_null(strstr(r.out, "  --keep R             extremity maps kept per pair, R, "
                                  "1..256 (default 16)\n"));
    assert_non_null(strstr(r.out, "  --method M           sync, dp, sequential or exhaustive "
                                  "(default sync;\n"
                                  "                       dp with --variant paper; "
                                  "exhaustive: at most\n"));
    assert_non_null(strstr(r.out, "  --variant V          refined (default: "));
    run_client(&r, (const char *[]){"fetch", "--help", NULL});
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "--format json|csv"));

    const char *const *bad[] = {
        (const char *[]){NULL},
        (const char *[]){"--frobnicate", "ping", NULL},
        (const char *[]){"frobnicate", NULL},
        (const char *[]){"status", NULL},
        (const char *[]){"status", "a", "b", NULL},
        (const char *[]){"submit", NULL},
        (const char *[]){"submit", "--keep", "many", "a.ply", NULL},
        (const char *[]){"submit", "--method", "greedy", "a.ply", NULL},
        (const char *[]){"submit", "--variant", "fancy", "a.ply", NULL},
        (const char *[]){"submit", "--variant", "sync", "a.ply", NULL},
        (const char *[]){"submit", "--geodesic", "heat", "a.ply", NULL},
        (const char *[]){"submit", "--bogus", "a.ply", NULL},
        (const char *[]){"fetch", "j-1", "--format", "xml", NULL},
        (const char *[]){"fetch", "j-1", "-o", NULL},
        (const char *[]){"ping", "extra", NULL},
        (const char *[]){"--server", "host:0", "ping", NULL},
        (const char *[]){"--token-file", "/nonexistent/token", "ping", NULL},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        run_client(&r, bad[k]);
        assert_int_equal(r.rc, 2);
        assert_string_equal(r.out, "");
        assert_non_null(strstr(r.err, "msc-client"));
    }
    run_client(&r, (const char *[]){"submit", "--method", "greedy", "a.ply", NULL});
    assert_string_equal(r.err, "msc-client submit: --method: 'greedy' is not sync, dp, "
                               "sequential or exhaustive\nTry 'msc-client submit --help'.\n");
    run_client(&r, (const char *[]){"submit", "--variant", "fancy", "a.ply", NULL});
    assert_string_equal(r.err, "msc-client submit: --variant: 'fancy' is not refined or "
                               "paper\nTry 'msc-client submit --help'.\n");
}

static void test_version(void **state)
{
    (void)state;
    run r;
    run_client(&r, (const char *[]){"--version", NULL});
    assert_int_equal(r.rc, 0);
    assert_string_equal(r.out, "msc-client " MSC_VERSION "\n");
    assert_string_equal(r.err, "");
}

/* Every submit parameter is checked before the files are read or the
 * server is contacted (nobody listens on addr: trying would be exit 3),
 * named as on the command line, exit 2. */
static void test_submit_checked_first(void **state)
{
    (void)state;
    char addr[64], ten[11][16];
    fake_mscd_refused_addr(addr, sizeof addr);
    const char *a = write_file("a.ply", "ply\n"), *b = write_file("b.ply", "ply\n");
    const char *weird = write_file("new\nline.ply", "ply\n");
    static const struct {
        const char *args[6];
        const char *why;
    } bad[] = {
        {{"--extremities", "11"}, "--extremities 11: must be 2..10"},
        {{"--extremities", "1"}, "--extremities 1: must be 2..10"},
        {{"--samples", "5"}, "--samples 5: must be 6..2000 (at least the 6 extremities)"},
        {{"--extremities", "9", "--samples", "8"},
         "--samples 8: must be 9..2000 (at least the 9 extremities)"},
        {{"--samples", "2001"}, "--samples 2001: must be 6..2000 (at least the 6 extremities)"},
        {{"--keep", "0"}, "--keep 0: must be 1..256"},
        {{"--keep", "257"}, "--keep 257: must be 1..256"},
        {{"--variant", "paper", "--method", "sync"},
         "--method sync does not go with --variant paper (the paper's methods are dp, "
         "sequential and exhaustive)"},
        {{"--name", ""}, "--name: must be 1..255 bytes of UTF-8 text without control "
                         "characters"},
        {{"--name", "a\tb"}, "--name: must be 1..255 bytes of UTF-8 text without control "
                              "characters"},
        {{"--name", "\xff"}, "--name: must be 1..255 bytes of UTF-8 text without control "
                              "characters"},
    };
    run r;
    char want[1024];
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        const char *argv[16] = {"--server", addr, "submit"};
        size_t n = 3;
        for (size_t i = 0; bad[k].args[i]; i++)
            argv[n++] = bad[k].args[i];
        argv[n++] = a;
        argv[n++] = b;
        argv[n] = NULL;
        run_client(&r, argv);
        snprintf(want, sizeof want, "msc-client submit: %s\nTry 'msc-client submit "
                 "--help'.\n", bad[k].why);
        assert_int_equal(r.rc, 2);
        assert_string_equal(r.err, want);
        assert_string_equal(r.out, "");
    }
    /* one file is not a collection; exhaustive has a shape limit */
    run_client(&r, (const char *[]){"--server", addr, "submit", a, NULL});
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "expects at least 2 MESH files (a collection), not 1"));
    /* a directory is named as one, whatever else is wrong */
    char dir[4200];
    snprintf(dir, sizeof dir, "%s", a);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = 0;
    run_client(&r, (const char *[]){"--server", addr, "submit", slash ? dir : ".", NULL});
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "is a directory; give the mesh files in it"));
    const char *argv[20] = {"--server", addr, "submit", "--method", "exhaustive"};
    for (int i = 0; i < 11; i++) {
        snprintf(ten[i], sizeof ten[i], "%d.ply", i);
        argv[5 + i] = ten[i];
    }
    run_client(&r, argv);
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "--method exhaustive takes at most 10 MESH files, not 11"));
    run_client(&r, (const char *[]){"--server", addr, "submit", a, weird, NULL});
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "a file name names its shape"));

    /* the server's own limit on shapes, from its hello: nothing after it */
    Msc__HelloResponse h = MSC__HELLO_RESPONSE__INIT;
    h.has_protocol_version = 1;
    h.protocol_version = MSC_PROTOCOL_VERSION;
    h.server = (char *)"mscd test";
    h.has_max_shapes = 1;
    h.max_shapes = 2;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_body(f, "hello", &h.base);
    run_on(f, &r, (const char *[]){"submit", a, b, write_file("c.ply", "ply\n"), NULL});
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "3 MESH files: this server takes at most 2 shapes per job "
                                  "(mscd --max-shapes)"));
    assert_int_equal(fake_mscd_nrequests(f), 1);
    fake_mscd_free(f);

    /* and its parameter ranges: a server that takes fewer extremities or
     * samples than this build refuses nothing it need not see */
    Msc__Range ext = MSC__RANGE__INIT, samples = MSC__RANGE__INIT;
    ext.has_min = ext.has_max = samples.has_min = samples.has_max = 1;
    ext.min = 3;
    ext.max = 8;
    samples.min = 3;
    samples.max = 100;
    h.has_max_shapes = 0;
    h.extremities = &ext;
    h.samples = &samples;
    const struct {
        const char *opt, *value, *said;
    } narrower[] = {
        {"--extremities", "9", "--extremities 9: must be 3..8"},
        {"--samples", "101", "--samples 101: must be 6..100"},
    };
    for (size_t i = 0; i < sizeof narrower / sizeof narrower[0]; i++) {
        f = fake_mscd_new();
        fake_mscd_body(f, "hello", &h.base);
        run_on(f, &r, (const char *[]){"submit", narrower[i].opt, narrower[i].value, a, b,
                                       NULL});
        assert_int_equal(r.rc, 2);
        assert_non_null(strstr(r.err, narrower[i].said));
        assert_int_equal(fake_mscd_nrequests(f), 1); /* the hello, nothing more */
        fake_mscd_free(f);
    }
}

/* Something else on the port (a web server, ssh) is named as not mscd,
 * not as a frame of absurd length. */
static void test_not_mscd(void **state)
{
    (void)state;
    static const struct {
        const char *answer, *said;
    } peers[] = {
        {"HTTP/1.0 400 Bad Request\r\nContent-Length: 0\r\n\r\n", "it answered like HTTP"},
        {"<!DOCTYPE HTML>\n<html><body>Bad request</body></html>\n", "it answered like HTTP"},
        {"SSH-2.0-OpenSSH_9.2p1\r\n", "it answered with text starting 'SSH-'"},
    };
    for (size_t k = 0; k < sizeof peers / sizeof peers[0]; k++) {
        fake_mscd *f = fake_mscd_new();
        fake_mscd_raw(f, peers[k].answer, strlen(peers[k].answer), 1);
        char addr[64], want[256];
        fake_mscd_start_tcp(f, addr, sizeof addr);
        run r;
        run_client(&r, (const char *[]){"--server", addr, "ping", NULL});
        fake_mscd_stop(f);
        fake_mscd_free(f);
        snprintf(want, sizeof want, "msc-client: %s is not an mscd (%s); check --server or "
                 "MSC_SERVER\n", addr, peers[k].said);
        assert_int_equal(r.rc, 3);
        assert_string_equal(r.err, want);
    }
}

static void test_connect_refused(void **state)
{
    (void)state;
    char addr[64], want[200];
    fake_mscd_refused_addr(addr, sizeof addr);
    run r;
    run_client(&r, (const char *[]){"--server", addr, "ping", NULL});
    assert_int_equal(r.rc, 3);
    snprintf(want, sizeof want, "msc-client: cannot connect to %s: connection refused "
             "(is mscd running? set --server or MSC_SERVER)\n", addr);
    assert_string_equal(r.err, want);
    /* MSC_SERVER is the default */
    setenv("MSC_SERVER", addr, 1);
    run_client(&r, (const char *[]){"list", NULL});
    unsetenv("MSC_SERVER");
    assert_int_equal(r.rc, 3);
    assert_string_equal(r.err, want);
}

/* A missing mesh is reported before any network use: exit 4, not 3. */
static void test_missing_file_before_network(void **state)
{
    (void)state;
    char addr[64], missing[4200];
    fake_mscd_refused_addr(addr, sizeof addr);
    snprintf(missing, sizeof missing, "%s/nope.ply", workdir);
    run r;
    run_client(&r, (const char *[]){"--server", addr, "submit", write_file("a.ply", "ply\n"),
                                    missing, NULL});
    assert_int_equal(r.rc, 4);
    char want[4400];
    snprintf(want, sizeof want, "msc-client: %s: No such file or directory\n", missing);
    assert_string_equal(r.err, want);
}

static void test_submit_uploads_only_missing(void **state)
{
    (void)state;
    const char *ca = "ply\nformat ascii 1.0\n", *cb = "OFF\n3 1 0\n";
    char *a = write_file("a.ply", ca), *b = write_file("b.off", cb);
    char *token = write_file("token", "s3cret\n");
    uint8_t sa[32], sb[32];
    msc_sha256_buf(ca, strlen(ca), sa);
    msc_sha256_buf(cb, strlen(cb), sb);
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_missing(f, sb, 1);
    fake_mscd_put(f, sb, 32, 3, 1);
    fake_mscd_submit(f, "j-1");
    run r;
    run_on(f, &r, (const char *[]){"--token-file", token, "submit", "--name", "walk",
                                   "--extremities", "4", "--method", "sequential", a, b,
                                   "--keep", "8", NULL});
    assert_int_equal(r.rc, 0);
    assert_string_equal(r.out, "j-1\n");

    assert_int_equal(fake_mscd_nrequests(f), 4);
    const Msc__Request *q = fake_mscd_request(f, 0);
    assert_int_equal(q->hello->protocol_version, MSC_PROTOCOL_VERSION);
    assert_string_equal(q->hello->token, "s3cret");
    q = fake_mscd_request(f, 1);
    assert_int_equal(q->missing->n_sha256, 2);
    assert_memory_equal(q->missing->sha256[0].data, sa, 32);
    assert_memory_equal(q->missing->sha256[1].data, sb, 32);
    q = fake_mscd_request(f, 2);
    assert_string_equal(q->put_mesh->name, "b.off");
    assert_int_equal(q->put_mesh->format, MSC__MESH_FORMAT__MESH_FORMAT_AUTO);
    assert_int_equal(q->put_mesh->data.len, strlen(cb));
    assert_memory_equal(q->put_mesh->data.data, cb, strlen(cb));
    q = fake_mscd_request(f, 3);
    const Msc__SubmitRequest *s = q->submit;
    assert_int_equal(s->n_sha256, 2);
    assert_memory_equal(s->sha256[0].data, sa, 32);
    assert_memory_equal(s->sha256[1].data, sb, 32);
    assert_int_equal(s->n_names, 2);
    assert_string_equal(s->names[0], "a.ply");
    assert_string_equal(s->names[1], "b.off");
    assert_string_equal(s->name, "walk");
    assert_true(s->params->has_extremities && s->params->extremities == 4);
    assert_true(s->params->has_keep && s->params->keep == 8);
    assert_true(s->params->has_method && s->params->method == MSC__METHOD__METHOD_SEQUENTIAL);
    assert_false(s->params->has_samples);
    assert_false(s->params->has_geodesic);
    assert_false(s->params->has_variant); /* unset: the server's default */
    fake_mscd_free(f);
}

/* --method sync and --variant refined|paper reach the request as given. */
static void test_submit_method_and_variant(void **state)
{
    (void)state;
    char *a = write_file("a.ply", "A"), *b = write_file("b.ply", "B");
    static const struct {
        const char *method, *variant;
        Msc__Method m;
        Msc__Variant v;
    } cases[] = {
        {"sync", "refined", MSC__METHOD__METHOD_SYNC, MSC__VARIANT__VARIANT_REFINED},
        {"dp", "paper", MSC__METHOD__METHOD_DP, MSC__VARIANT__VARIANT_PAPER},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fake_mscd *f = fake_mscd_new();
        fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
        fake_mscd_missing(f, NULL, 0);
        fake_mscd_submit(f, "j-3");
        run r;
        run_on(f, &r, (const char *[]){"submit", "--method", cases[k].method, "--variant",
                                       cases[k].variant, a, b, NULL});
        assert_int_equal(r.rc, 0);
        assert_string_equal(r.out, "j-3\n");
        assert_int_equal(fake_mscd_nrequests(f), 3);
        const Msc__Params *p = fake_mscd_request(f, 2)->submit->params;
        assert_true(p->has_method && p->method == cases[k].m);
        assert_true(p->has_variant && p->variant == cases[k].v);
        assert_false(p->has_samples);
        fake_mscd_free(f);
    }
}

/* --wait: plain progress lines on a non-terminal, one per change; a failed
 * job exits 1 with its reason, and stdout still holds only the job id. */
static void test_submit_wait_failed(void **state)
{
    (void)state;
    char *a = write_file("a.ply", "A"), *b = write_file("b.ply", "B");
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_missing(f, NULL, 0);
    fake_mscd_submit(f, "j-2");
    reply_status(f, "j-2", MSC__JOB_STATE__JOB_STATE_QUEUED, 0, 0, 0, NULL);
    reply_status(f, "j-2", MSC__JOB_STATE__JOB_STATE_RUNNING, MSC__STAGE__STAGE_PROFILE, 1, 2, NULL);
    reply_status(f, "j-2", MSC__JOB_STATE__JOB_STATE_RUNNING, MSC__STAGE__STAGE_PROFILE, 1, 2, NULL);
    reply_status(f, "j-2", MSC__JOB_STATE__JOB_STATE_FAILED, 0, 0, 0, "shape 1 (b.ply): 2 components");
    run r;
    run_on(f, &r, (const char *[]){"submit", "--wait", a, b, NULL});
    assert_int_equal(r.rc, 1);
    assert_string_equal(r.out, "j-2\n");
    assert_string_equal(r.err, "job j-2: queued\n"
                               "job j-2: running: stage 1 of 3, shape profiles "
                               "(geodesics, samples): 1/2 steps, 50%\n"
                               "job j-2: failed\n"
                               "msc-client: job j-2 failed: shape 1 (b.ply): 2 components\n");
    assert_int_equal(fake_mscd_nrequests(f), 7);
    fake_mscd_free(f);
}

static void test_wait_done(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    reply_status(f, "j-3", MSC__JOB_STATE__JOB_STATE_RUNNING, MSC__STAGE__STAGE_GRAPH, 0, 3, NULL);
    reply_status(f, "j-3", MSC__JOB_STATE__JOB_STATE_DONE, MSC__STAGE__STAGE_PATH, 1, 1, NULL);
    run r;
    run_on(f, &r, (const char *[]){"wait", "j-3", NULL});
    assert_int_equal(r.rc, 0);
    assert_string_equal(r.out, "");
    assert_string_equal(r.err, "job j-3: running: stage 2 of 3, candidate maps of each "
                               "pair: 0/3 steps, 0%\njob j-3: done\n");
    fake_mscd_free(f);
}

static void test_upload_refused(void **state)
{
    (void)state;
    const char *content = "ply\nformat ascii 1.0\nproperty float x\n";
    char *a = write_file("bad.ply", content), *b = write_file("good.ply", "x");
    uint8_t sa[32];
    msc_sha256_buf(content, strlen(content), sa);
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_missing(f, sa, 1);
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH, "PLY header: 'property' before any 'element'");
    run r;
    run_on(f, &r, (const char *[]){"submit", a, b, NULL});
    assert_int_equal(r.rc, 4);
    assert_string_equal(r.out, "");
    char want[4400];
    snprintf(want, sizeof want, "msc-client: %s: PLY header: 'property' before any 'element'\n", a);
    assert_string_equal(r.err, want);
    assert_int_equal(fake_mscd_nrequests(f), 3);
    fake_mscd_free(f);
}

static void test_unauthenticated(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED, "this server needs a token");
    run r;
    run_on(f, &r, (const char *[]){"stats", NULL});
    assert_int_equal(r.rc, 3);
    assert_string_equal(r.err, "msc-client: this server needs a token (check --token-file "
                               "or MSC_TOKEN_FILE)\n");
    assert_null(fake_mscd_request(f, 0)->hello->token);
    fake_mscd_free(f);
}

/* A server at its connection limit answers the hello with LIMIT_EXCEEDED:
 * a refusal at hello, exit 3 like the others. */
static void test_busy_at_hello(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED, "the server has its maximum of 64 "
                    "connections open; retry in a moment");
    run r;
    run_on(f, &r, (const char *[]){"list", NULL});
    fake_mscd_free(f);
    assert_int_equal(r.rc, 3);
    assert_string_equal(r.err, "msc-client: the server has its maximum of 64 connections "
                               "open; retry in a moment\n");
}

/* The longest token mscd takes (4096 bytes, then trailing whitespace) is
 * sent whole; one byte more is a usage error before any network use. */
static void test_token_lengths(void **state)
{
    (void)state;
    static char text[4096 + 8];
    memset(text, 'k', 4096);
    strcpy(text + 4096, "\r\n");
    char *longest = write_file("token4096", text);
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_ping(f);
    run r;
    run_on(f, &r, (const char *[]){"--token-file", longest, "ping", NULL});
    assert_int_equal(r.rc, 0);
    const char *sent = fake_mscd_request(f, 0)->hello->token;
    assert_int_equal(strlen(sent), 4096);
    assert_int_equal(strspn(sent, "k"), 4096);
    fake_mscd_free(f);

    strcpy(text + 4096, "k\n");
    char *over = write_file("token4097", text), addr[64];
    fake_mscd_refused_addr(addr, sizeof addr);
    run_client(&r, (const char *[]){"--server", addr, "--token-file", over, "ping", NULL});
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "over 4096 bytes"));
}

static void test_garbage_answer(void **state)
{
    (void)state;
    static const uint8_t garbage[] = {0, 0, 0, 3, 0xff, 0xff, 0xff};
    fake_mscd *f = fake_mscd_new();
    fake_mscd_raw(f, garbage, sizeof garbage, 1);
    run r;
    run_on(f, &r, (const char *[]){"ping", NULL});
    assert_int_equal(r.rc, 3);
    assert_non_null(strstr(r.err, "not an msc Response"));
    fake_mscd_free(f);
}

static void serve_fetch(fake_mscd *f)
{
    result_fixture fx;
    result_fixture_init(&fx);
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_fetch(f, &fx.r);
}

static int starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

/* fetch to stdout (json) and to a file (csv, atomically: no temporary file
 * is left next to it). */
static void test_fetch(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    serve_fetch(f);
    run r;
    run_on(f, &r, (const char *[]){"fetch", "job-7", NULL});
    assert_int_equal(r.rc, 0);
    assert_true(starts_with(r.out, "{\"job\":\"job-7\",\"name\":\"walk\","));
    assert_int_equal(count_lines(r.out), 1);
    assert_string_equal(fake_mscd_request(f, 1)->fetch->job_id, "job-7");
    fake_mscd_free(f);

    char out[4200];
    snprintf(out, sizeof out, "%s/maps.csv", workdir);
    f = fake_mscd_new();
    serve_fetch(f);
    run_on(f, &r, (const char *[]){"fetch", "job-7", "--format", "csv", "-o", out, NULL});
    fake_mscd_free(f);
    assert_int_equal(r.rc, 0);
    assert_string_equal(r.out, "");
    char text[4096];
    slurp(out, text, sizeof text);
    assert_true(starts_with(text, "# pair from,to,distortion,orientation,flip_suspect\n"
                                  "# pair 0,1,0.125,,0\n"
                                  "# pair 0,2,0.1,,0\n"
                                  "# pair 1,2,0.333333333,,0\n"
                                  "from,to,kind,index,vertex_from,vertex_to\n"
                                  "0,1,extremity,0,4,11\n"));
    assert_int_equal(count_lines(text), 20);
    DIR *d = opendir(workdir);
    assert_non_null(d);
    for (struct dirent *e; (e = readdir(d));)
        assert_null(strstr(e->d_name, ".tmp."));
    closedir(d);
}

static void test_fetch_not_ready(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_NOT_READY, "job j-4 is still running (graph 1/3)");
    char out[4200];
    snprintf(out, sizeof out, "%s/never.json", workdir);
    run r;
    run_on(f, &r, (const char *[]){"fetch", "j-4", "-o", out, NULL});
    fake_mscd_free(f);
    assert_int_equal(r.rc, 1);
    assert_string_equal(r.err, "msc-client: job j-4 is still running (graph 1/3)\n");
    assert_int_equal(access(out, F_OK), -1);
}

static void test_ping_status_cancel(void **state)
{
    (void)state;
    fake_mscd *f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_ping(f);
    run r;
    run_on(f, &r, (const char *[]){"ping", NULL});
    fake_mscd_free(f);
    assert_int_equal(r.rc, 0);
    double ms = -1;
    char tail[8] = "";
    assert_int_equal(sscanf(r.out, "ok mscd 0.1 (protocol 2) %lf %7s", &ms, tail), 2);
    assert_true(ms >= 0);
    assert_string_equal(tail, "ms");

    f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    reply_status(f, "j-5", MSC__JOB_STATE__JOB_STATE_RUNNING, MSC__STAGE__STAGE_PATH, 2, 4, NULL);
    run_on(f, &r, (const char *[]){"status", "j-5", NULL});
    fake_mscd_free(f);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "job        j-5\n"));
    assert_non_null(strstr(r.out, "state      running path 2/4\n"));
    /* times it does not have are left out, not shown as "-" */
    assert_null(strstr(r.out, "-\n"));
    assert_null(strstr(r.out, "started"));
    assert_null(strstr(r.out, "finished"));

    f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    Msc__JobStatus js = MSC__JOB_STATUS__INIT;
    js.job_id = (char *)"j-7";
    js.has_state = 1;
    js.state = MSC__JOB_STATE__JOB_STATE_RUNNING;
    js.has_submitted_at = js.has_started_at = 1;
    js.submitted_at = 1700000000;
    js.started_at = 1700000001;
    fake_mscd_status(f, &js);
    run_on(f, &r, (const char *[]){"status", "j-7", NULL});
    fake_mscd_free(f);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "submitted  2023-11-14 22:13:20 UTC\n"
                                  "started    2023-11-14 22:13:21 UTC\n"));
    assert_null(strstr(r.out, "-\n"));
    assert_null(strstr(r.out, "finished"));

    f = fake_mscd_new();
    fake_mscd_hello(f, MSC_PROTOCOL_VERSION, 0);
    fake_mscd_error(f, MSC__ERROR_CODE__ERROR_CODE_NOT_FOUND, "no job j-6");
    run_on(f, &r, (const char *[]){"cancel", "j-6", NULL});
    assert_int_equal(fake_mscd_request(f, 1)->body_case, MSC__REQUEST__BODY_CANCEL);
    fake_mscd_free(f);
    assert_int_equal(r.rc, 1);
    assert_string_equal(r.err, "msc-client: no job j-6\n");
}

static int setup(void **state)
{
    (void)state;
    return mkdtemp(workdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    DIR *d = opendir(workdir);
    if (d) {
        char p[4400];
        for (struct dirent *e; (e = readdir(d));)
            if (e->d_name[0] != '.') {
                snprintf(p, sizeof p, "%s/%s", workdir, e->d_name);
                unlink(p);
            }
        closedir(d);
    }
    rmdir(workdir);
    return 0;
}

int main(int argc, char **argv)
{
    (void)argc;
    char self[4096];
    snprintf(self, sizeof self, "%s", argv[0]);
    snprintf(client_path, sizeof client_path, "%s/../msc-client", dirname(self));
    if (access(client_path, X_OK) != 0) {
        fprintf(stderr, "test_cli: %s not found; run make first\n", client_path);
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_usage),
        cmocka_unit_test(test_version),
        cmocka_unit_test(test_submit_checked_first),
        cmocka_unit_test(test_not_mscd),
        cmocka_unit_test(test_connect_refused),
        cmocka_unit_test(test_missing_file_before_network),
        cmocka_unit_test(test_submit_uploads_only_missing),
        cmocka_unit_test(test_submit_method_and_variant),
        cmocka_unit_test(test_submit_wait_failed),
        cmocka_unit_test(test_wait_done),
        cmocka_unit_test(test_upload_refused),
        cmocka_unit_test(test_unauthenticated),
        cmocka_unit_test(test_busy_at_hello),
        cmocka_unit_test(test_token_lengths),
        cmocka_unit_test(test_garbage_answer),
        cmocka_unit_test(test_fetch),
        cmocka_unit_test(test_fetch_not_ready),
        cmocka_unit_test(test_ping_status_cancel),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
