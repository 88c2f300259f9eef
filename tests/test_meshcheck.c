/* Unit tests of mscd's contained mesh validation (server/sandbox/meshcheck.c): the
 * verdicts on good and hostile files, and that a checker which hangs or
 * crashes costs only its own upload. This binary is its own checker: run
 * with --check-mesh it behaves as mscd does, or, when TEST_CHECKER is set,
 * hangs, crashes or prints the verdict TEST_CHECKER holds, on purpose. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sandbox/meshcheck.h"

#define TIMEOUT_MS 1500

static meshcheck *mc;

static const char GOOD[] =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
    "property float y\nproperty float z\nelement face 4\n"
    "property list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int check(const char *bytes, size_t len, msc_format fmt, int maxv,
                 int *nv, int *nf, msc_err *err)
{
    *nv = *nf = -1;
    msc_mesh_oddities odd;
    return meshcheck_run(mc, bytes, len, fmt, maxv, nv, nf, &odd, err);
}

static void test_good_mesh(void **state)
{
    (void)state;
    int nv, nf;
    msc_err err;
    assert_int_equal(check(GOOD, strlen(GOOD), MSC_FORMAT_PLY, 100, &nv, &nf,
                           &err), MSC_OK);
    assert_int_equal(nv, 4);
    assert_int_equal(nf, 4);
    /* the same bytes sniffed */
    assert_int_equal(check(GOOD, strlen(GOOD), MSC_FORMAT_AUTO, 100, &nv, &nf,
                           &err), MSC_OK);
    assert_int_equal(nv, 4);
}

/* The child counts a mesh's oddities and the verdict carries them. */
static void test_oddities_reported(void **state)
{
    (void)state;
    static const char ODD[] =
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
        "property float y\nproperty float z\nelement face 5\n"
        "property list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n0 0 1\n9 9 9\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 1 3 2\n";
    int nv, nf;
    msc_mesh_oddities odd, clean;
    msc_err err;
    assert_int_equal(meshcheck_run(mc, ODD, strlen(ODD), MSC_FORMAT_AUTO, 100, &nv, &nf,
                                   &odd, &err), MSC_OK);
    assert_int_equal(nv, 5);
    assert_int_equal(odd.isolated_vertices, 1);
    assert_int_equal(odd.duplicate_faces, 1);
    assert_int_equal(odd.shared_edges, 0);
    assert_int_equal(meshcheck_run(mc, GOOD, strlen(GOOD), MSC_FORMAT_AUTO, 100, &nv, &nf,
                                   &clean, &err), MSC_OK);
    assert_int_equal(clean.isolated_vertices + clean.duplicate_faces + clean.shared_edges, 0);
}

static void test_vertex_limit(void **state)
{
    (void)state;
    int nv, nf;
    msc_err err;
    assert_int_equal(check(GOOD, strlen(GOOD), MSC_FORMAT_PLY, 3, &nv, &nf,
                           &err), MSC_ELIMIT);
}

/* Each hostile file gets MSC_EINPUT (or MSC_ELIMIT) with a reason, quickly. */
static void test_hostile_meshes(void **state)
{
    (void)state;
    static const char truncated_bin_header[] =
        "ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
        "property float x\nproperty float y\nproperty float z\n"
        "element face 50\nproperty list uchar int vertex_indices\n"
        "end_header\n";
    char truncated[512];
    size_t tl = strlen(truncated_bin_header);
    memcpy(truncated, truncated_bin_header, tl);
    memset(truncated + tl, 0, 60); /* 60 bytes of the 1200+ announced */
    struct { const char *what, *bytes; size_t len; } cases[] = {
        {"no end_header",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
         "property float y\nproperty float z\n0 0 0\n1 0 0\n0 1 0\n", 0},
        {"property before element",
         "ply\nformat ascii 1.0\nproperty float x\nelement vertex 3\n"
         "end_header\n0\n1\n2\n", 0},
        {"absurd count",
         "ply\nformat ascii 1.0\nelement vertex 99999999999999\n"
         "property float x\nproperty float y\nproperty float z\n"
         "end_header\n0 0 0\n", 0},
        {"truncated binary", truncated, tl + 60},
        {"face index out of range",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", 0},
        {"NaN coordinate",
         "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 0},
        {"two components",
         "OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n5 5 5\n6 5 5\n5 6 5\n"
         "3 0 1 2\n3 3 4 5\n", 0},
        {"not a mesh", "\x89PNG\r\n\x1a\n garbage", 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        size_t len = cases[i].len ? cases[i].len : strlen(cases[i].bytes);
        int nv, nf;
        msc_err err = {0};
        double t0 = now_s();
        int rc = check(cases[i].bytes, len, MSC_FORMAT_AUTO, 1000, &nv, &nf,
                       &err);
        double dt = now_s() - t0;
        printf("  %-24s -> %s: %s (%.2f s)\n", cases[i].what,
               msc_status_name(rc), err.msg, dt);
        assert_true(rc == MSC_EINPUT || rc == MSC_ELIMIT);
        assert_true(strlen(err.msg) > 10);
    }
}

static void test_hanging_checker_is_killed(void **state)
{
    (void)state;
    setenv("TEST_CHECKER", "hang", 1);
    int nv, nf;
    msc_err err;
    double t0 = now_s();
    int rc = check(GOOD, strlen(GOOD), MSC_FORMAT_PLY, 100, &nv, &nf, &err);
    double dt = now_s() - t0;
    unsetenv("TEST_CHECKER");
    assert_int_equal(rc, MSC_EINPUT);
    assert_non_null(strstr(err.msg, "did not finish"));
    assert_true(dt >= TIMEOUT_MS / 1000.0 * 0.9);
}

static void test_crashing_checker_is_reported(void **state)
{
    (void)state;
    setenv("TEST_CHECKER", "crash", 1);
    int nv, nf;
    msc_err err;
    int rc = check(GOOD, strlen(GOOD), MSC_FORMAT_PLY, 100, &nv, &nf, &err);
    unsetenv("TEST_CHECKER");
    assert_int_equal(rc, MSC_EINPUT);
    assert_non_null(strstr(err.msg, "crashed"));
    /* and the next check works as before */
    assert_int_equal(check(GOOD, strlen(GOOD), MSC_FORMAT_PLY, 100, &nv, &nf,
                           &err), MSC_OK);
}

/* A checker that claims impossible counts (as one subverted by the bytes
 * it parsed might) is not believed. */
static void test_lying_checker_is_refused(void **state)
{
    (void)state;
    const char *lies[] = {"OK 0 0 0 0 0\n", "OK 500 10 0 0 0\n", "OK 4 -1 0 0 0\n",
                          "OK 4 4 13 0 0\n", "OK 4 4 0 4 0\n", "OK 4 4 0 0 -1\n"};
    for (size_t i = 0; i < sizeof lies / sizeof *lies; i++) {
        setenv("TEST_CHECKER", lies[i], 1);
        int nv, nf;
        msc_err err;
        int rc = check(GOOD, strlen(GOOD), MSC_FORMAT_PLY, 100, &nv, &nf, &err);
        unsetenv("TEST_CHECKER");
        assert_int_equal(rc, MSC_EINTERNAL);
        assert_non_null(strstr(err.msg, "mesh checker reported"));
    }
}

static void test_large_input_is_streamed(void **state)
{
    (void)state;
    /* bigger than a pipe buffer, so writing and reading must interleave */
    size_t n = 3 << 20;
    char *big = malloc(n);
    memcpy(big, GOOD, strlen(GOOD));
    memset(big + strlen(GOOD), '\n', n - strlen(GOOD));
    int nv, nf;
    msc_err err;
    int rc = check(big, n, MSC_FORMAT_PLY, 100, &nv, &nf, &err);
    free(big);
    /* trailing blank lines may be accepted or refused, but a verdict comes */
    if (rc == MSC_OK)
        assert_int_equal(nv, 4);
    else
        assert_true(rc == MSC_EINPUT && !strstr(err.msg, "did not finish"));
}

static void test_missing_checker(void **state)
{
    (void)state;
    meshcheck *bad;
    msc_err err;
    assert_int_equal(meshcheck_new("/nonexistent/mscd", 1, TIMEOUT_MS, &bad,
                                   &err), MSC_OK);
    int nv, nf;
    msc_mesh_oddities odd;
    int rc = meshcheck_run(bad, GOOD, strlen(GOOD), MSC_FORMAT_PLY, 100, &nv,
                           &nf, &odd, &err);
    assert_int_equal(rc, MSC_EINTERNAL);
    meshcheck_free(bad);
}

/* Without /dev/null (an empty /dev in a private mount namespace, as root)
 * the checker refuses to start and says why, instead of failing every
 * upload later with an error that blames the checker's executable. */
static void test_missing_dev_null(void **state)
{
    (void)state;
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (unshare(CLONE_NEWNS) ||
            mount(NULL, "/", NULL, MS_REC | MS_PRIVATE, NULL) ||
            mount("none", "/dev", "tmpfs", 0, "size=64k"))
            _exit(77);
        meshcheck *m = NULL;
        msc_err err = {0};
        int rc = meshcheck_new("/proc/self/exe", 1, TIMEOUT_MS, &m, &err);
        if (rc == MSC_OK) {
            fprintf(stderr, "meshcheck_new succeeded without /dev/null\n");
            _exit(1);
        }
        if (!strstr(err.msg, "/dev/null") || strstr(err.msg, "/proc/self")) {
            fprintf(stderr, "the error does not name /dev/null: %s\n",
                    err.msg);
            _exit(1);
        }
        _exit(0);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    if (WEXITSTATUS(status) == 77)
        skip(); /* not root, or no mount namespaces here */
    assert_int_equal(WEXITSTATUS(status), 0);
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "--check-mesh")) {
        const char *mode = getenv("TEST_CHECKER");
        if (mode && !strcmp(mode, "hang"))
            for (;;)
                pause();
        if (mode && !strcmp(mode, "crash"))
            raise(SIGSEGV);
        if (mode && !strncmp(mode, "OK ", 3)) {
            fputs(mode, stdout); /* a verdict of its own */
            return 0;
        }
        return meshcheck_child_main(argc, argv);
    }
    signal(SIGPIPE, SIG_IGN); /* as mscd does */
    msc_err err;
    if (meshcheck_new("/proc/self/exe", 2, TIMEOUT_MS, &mc, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_mesh),
        cmocka_unit_test(test_vertex_limit),
        cmocka_unit_test(test_oddities_reported),
        cmocka_unit_test(test_hostile_meshes),
        cmocka_unit_test(test_hanging_checker_is_killed),
        cmocka_unit_test(test_crashing_checker_is_reported),
        cmocka_unit_test(test_lying_checker_is_refused),
        cmocka_unit_test(test_large_input_is_streamed),
        cmocka_unit_test(test_missing_checker),
        cmocka_unit_test(test_missing_dev_null),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    meshcheck_free(mc);
    return rc;
}
