/* Running out of memory in the computation: msc_correspond (stages 1-3,
 * on two threads) and a per-vertex map with its two spectra, each run once
 * per chosen allocation with that one allocation failing (malloc, calloc
 * and realloc of libmsc's code are wrapped at link time: -Wl,--wrap in the
 * Makefile). Every run must either give the same result as a run without
 * failures or fail with MSC_ENOMEM and a message; an abort, a crash or a
 * wrong result fails the test. mscd runs these in its workers, so a failed
 * allocation there must fail one job, never the daemon. Allocations inside
 * the shared libraries (CHOLMOD, OpenBLAS, OpenMesh) are not
 * wrapped. (Reading meshes under an address-space limit: test_mesh.c.) */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "msc/pipeline.h"
#include "msc/spectrum.h"
#include "msc/vertex_map.h"
#include "synth/synth.h"

#define NSHAPES 3
/* Runs per computation: every allocation fails in turn, or, beyond this
 * many, a choice spread evenly over them. */
#define MAX_RUNS 400

enum { RUN_SAME = 0, RUN_NOMEM = 1, RUN_WRONG = 2 };

void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);

static atomic_long allocations; /* counted since the computation began */
static long fail_at;            /* the one to fail, 1-based; 0: none */

static int fails_now(void)
{
    return atomic_fetch_add(&allocations, 1) + 1 == fail_at;
}

void *__wrap_malloc(size_t n)
{
    return fails_now() ? NULL : __real_malloc(n);
}

void *__wrap_calloc(size_t k, size_t n)
{
    return fails_now() ? NULL : __real_calloc(k, n);
}

void *__wrap_realloc(void *p, size_t n)
{
    return fails_now() ? NULL : __real_realloc(p, n);
}

static msc_synth_collection collection(void)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.n_shapes = NSHAPES;
    sp.target_vertices = 1500;
    msc_synth_collection c;
    msc_err err = {0};
    if (msc_synth_generate(&sp, &c, &err))
        fail_msg("synth: %s", err.msg);
    return c;
}

/* What one computation makes: its bytes to compare, or an error. */
typedef struct outcome {
    int rc;
    msc_err err;
    int *bytes; /* n ints */
    size_t n;
} outcome;

typedef void (*computation)(const msc_synth_collection *c, outcome *o);

static void correspond(const msc_synth_collection *c, outcome *o)
{
    msc_mesh meshes[NSHAPES];
    for (int k = 0; k < NSHAPES; k++)
        meshes[k] = c->shape[k].mesh;
    msc_params p;
    msc_params_default(&p);
    p.n_samples = 30;
    msc_profile prof[NSHAPES];
    msc_result r;
    o->rc = msc_correspond(meshes, NSHAPES, &p, 0, 2, NULL, prof, &r, NULL,
                           &o->err);
    if (o->rc)
        return;
    o->n = (size_t)msc_npairs(NSHAPES) * r.n_samples;
    o->bytes = malloc(o->n * sizeof *o->bytes);
    if (o->bytes)
        memcpy(o->bytes, r.dense, o->n * sizeof *o->bytes);
    else
        o->rc = msc_fail(&o->err, MSC_ENOMEM, "test: no memory for a copy");
    for (int k = 0; k < NSHAPES; k++)
        msc_profile_free(&prof[k]);
    msc_result_free(&r);
}

/* Shape 0 -> shape 1 from the sample map i -> i (any bijection serves:
 * only the bytes are compared), both spectra computed here. */
static void vertex_map(const msc_synth_collection *c, outcome *o)
{
    const msc_mesh *ma = &c->shape[0].mesh, *mb = &c->shape[1].mesh;
    msc_profile_params pp = {.n_ext = 6, .n_samples = 30,
                             .geodesic = MSC_GEODESIC_FMM, .keep_fields = 1};
    msc_profile pa = {0}, pb = {0};
    msc_spectrum sa = {0}, sb = {0};
    int *ident = NULL;
    o->rc = msc_profile_compute(ma, &pp, &pa, &o->err);
    if (!o->rc)
        o->rc = msc_profile_compute(mb, &pp, &pb, &o->err);
    if (!o->rc)
        o->rc = msc_spectrum_compute(ma, MSC_VMAP_SPECTRUM, &sa, &o->err);
    if (!o->rc)
        o->rc = msc_spectrum_compute(mb, MSC_VMAP_SPECTRUM, &sb, &o->err);
    if (!o->rc) {
        ident = malloc(30 * sizeof *ident);
        o->n = (size_t)ma->nv;
        o->bytes = malloc(o->n * sizeof *o->bytes);
        if (!ident || !o->bytes)
            o->rc = msc_fail(&o->err, MSC_ENOMEM, "test: no memory");
    }
    if (!o->rc) {
        for (int i = 0; i < 30; i++)
            ident[i] = i;
        o->rc = msc_vertex_map(ma, &pa, mb, &pb, ident, &sa, &sb, 2, o->bytes,
                               &o->err);
    }
    free(ident);
    msc_spectrum_free(&sa);
    msc_spectrum_free(&sb);
    msc_profile_free(&pa);
    msc_profile_free(&pb);
}

static void outcome_free(outcome *o)
{
    free(o->bytes);
    memset(o, 0, sizeof *o);
}

static int run_failing(computation f, const msc_synth_collection *c,
                       const outcome *want, long n, const char *what)
{
    fflush(stdout);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        outcome got = {0};
        atomic_store(&allocations, 0);
        fail_at = n;
        f(c, &got);
        fail_at = 0;
        int res = got.rc == MSC_ENOMEM && got.err.msg[0] ? RUN_NOMEM
                  : got.rc == MSC_OK && got.n == want->n &&
                          !memcmp(got.bytes, want->bytes,
                                  want->n * sizeof *want->bytes)
                      ? RUN_SAME
                      : RUN_WRONG;
        if (res == RUN_WRONG)
            fprintf(stderr, "%s, allocation %ld failing: rc %d, %s\n", what,
                    n, got.rc, got.err.msg);
        _exit(res);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    if (!WIFEXITED(status))
        fail_msg("%s, allocation %ld failing: killed by signal %d", what, n,
                 WTERMSIG(status));
    if (WEXITSTATUS(status) == RUN_WRONG)
        fail_msg("%s, allocation %ld failing: neither the result nor "
                 "MSC_ENOMEM", what, n);
    return WEXITSTATUS(status);
}

/* f once without failures (counting its allocations), then with each
 * allocation (or MAX_RUNS of them) failing in a child of its own. */
static void failing_each(computation f, const char *what)
{
    msc_synth_collection c = collection();
    outcome want = {0};
    atomic_store(&allocations, 0);
    f(&c, &want);
    long total = atomic_load(&allocations);
    if (want.rc)
        fail_msg("%s without failures: %s", what, want.err.msg);
    int same = 0, nomem = 0;
    long runs = total < MAX_RUNS ? total : MAX_RUNS;
    for (long i = 0; i < runs; i++) {
        long n = 1 + i * total / runs;
        int res = run_failing(f, &c, &want, n, what);
        same += res == RUN_SAME;
        nomem += res == RUN_NOMEM;
    }
    /* The runs that still give the result failed an allocation with a way
     * round: msc_parallel_for without its thread list works on the caller
     * alone. */
    printf("%s: %ld allocations; with one of them failing, %d runs failed "
           "with MSC_ENOMEM and %d still gave the result\n", what, total,
           nomem, same);
    assert_true(nomem > 0);
    outcome_free(&want);
    msc_synth_free(&c);
}

static void test_correspond(void **state)
{
    (void)state;
    failing_each(correspond, "msc_correspond");
}

static void test_vertex_map(void **state)
{
    (void)state;
    failing_each(vertex_map, "vertex map with spectra");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_correspond),
        cmocka_unit_test(test_vertex_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
