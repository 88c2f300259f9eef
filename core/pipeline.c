/* The in-process pipeline: parameter defaults and checks, and the three
 * stages run one after the other with per-stage timings. */
#include "pipeline.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "parallel.h"

/* Stage 3 keeps R paths and prices each append at O(M R^2 N-hat^2) work. */
#define MAX_KEEP 256
/* Every pairwise dense map is kept in the result: npairs * n_samples ints. */
#define MAX_SHAPES 1000
#define MAX_RESULT_ENTRIES ((long long)1 << 27)
/* exhaustive visits up to R^(M-1) paths; branch and bound cuts most, but
 * beyond this the worst case is out of reach. */
#define MAX_EXHAUSTIVE_SHAPES 10

void msc_params_default(msc_params *p)
{
    p->n_ext = 6;
    p->n_samples = 50;
    p->keep = 16;
    p->method = MSC_METHOD_DP;
    p->geodesic = MSC_GEODESIC_FMM;
}

int msc_params_check(const msc_params *p, int M, msc_err *err)
{
    if (p->n_ext < 2 || p->n_ext > MSC_MAX_EXT)
        return msc_fail(err, MSC_EINPUT, "n_ext (N) = %d: must be in 2..%d",
                        p->n_ext, MSC_MAX_EXT);
    if (p->n_samples < p->n_ext || p->n_samples > MSC_MAX_SAMPLES)
        return msc_fail(err, MSC_EINPUT, "n_samples (N-hat) = %d: must be in "
                        "n_ext (%d)..%d", p->n_samples, p->n_ext,
                        MSC_MAX_SAMPLES);
    if (p->keep < 1 || p->keep > MAX_KEEP)
        return msc_fail(err, MSC_EINPUT, "keep (R) = %d: must be in 1..%d",
                        p->keep, MAX_KEEP);
    if (p->method != MSC_METHOD_DP && p->method != MSC_METHOD_SEQUENTIAL &&
        p->method != MSC_METHOD_EXHAUSTIVE)
        return msc_fail(err, MSC_EINPUT, "unknown method %d (dp, sequential "
                        "or exhaustive)", (int)p->method);
    if (p->geodesic != MSC_GEODESIC_FMM && p->geodesic != MSC_GEODESIC_DIJKSTRA)
        return msc_fail(err, MSC_EINPUT, "unknown geodesic method %d (fmm or "
                        "dijkstra)", (int)p->geodesic);
    if (M < 2 || M > MAX_SHAPES)
        return msc_fail(err, MSC_EINPUT, "%d shapes: a collection needs 2..%d",
                        M, MAX_SHAPES);
    if ((long long)M * (M - 1) / 2 * p->n_samples > MAX_RESULT_ENTRIES)
        return msc_fail(err, MSC_ELIMIT, "%d shapes x %d samples: the %d "
                        "pairwise dense maps would exceed %lld entries; use "
                        "fewer samples or split the collection", M,
                        p->n_samples, M * (M - 1) / 2, MAX_RESULT_ENTRIES);
    if (p->method == MSC_METHOD_EXHAUSTIVE && M > MAX_EXHAUSTIVE_SHAPES)
        return msc_fail(err, MSC_ELIMIT, "method exhaustive with %d shapes: "
                        "it searches up to R^(M-1) paths and is limited to "
                        "M <= %d; use dp for larger collections", M,
                        MAX_EXHAUSTIVE_SHAPES);
    return MSC_OK;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

typedef struct graph_ctx {
    const msc_profile *const *P;
    int keep;
    msc_pair_graph *G;
} graph_ctx;

static int graph_one(void *ctx, int i, msc_err *err)
{
    graph_ctx *c = ctx;
    int rc = msc_graph_pair(c->P[i], c->P[i + 1], c->keep, &c->G[i], err);
    if (rc)
        msc_err_prefix(err, "shapes %d and %d", i, i + 1);
    return rc;
}

static void free_graphs(msc_pair_graph *G, int n)
{
    for (int i = 0; i < n; i++)
        msc_pair_graph_free(&G[i]);
}

int msc_graph_all(const msc_profile *const *P, int M, int keep, int nthreads,
                  const msc_progress *prog, msc_pair_graph *G, msc_err *err)
{
    if (M < 2)
        return msc_fail(err, MSC_EINPUT, "%d shapes: a collection needs at "
                        "least 2", M);
    memset(G, 0, (size_t)(M - 1) * sizeof *G);
    graph_ctx c = {.P = P, .keep = keep, .G = G};
    int rc = msc_parallel_for(M - 1, nthreads, graph_one, &c, MSC_STAGE_GRAPH,
                              prog, err);
    if (rc)
        free_graphs(G, M - 1);
    return rc;
}

typedef struct profile_ctx {
    const msc_mesh *meshes;
    msc_profile_params params;
    msc_profile *out;
} profile_ctx;

static int profile_one(void *ctx, int i, msc_err *err)
{
    profile_ctx *c = ctx;
    int rc = msc_profile_compute(&c->meshes[i], &c->params, &c->out[i], err);
    if (rc)
        msc_err_prefix(err, "shape %d", i);
    return rc;
}

static void free_profiles(msc_profile *P, int M)
{
    for (int i = 0; i < M; i++)
        msc_profile_free(&P[i]);
}

int msc_profile_all(const msc_mesh *meshes, int M,
                    const msc_profile_params *params, int nthreads,
                    const msc_progress *prog, msc_profile *profiles,
                    msc_err *err)
{
    memset(profiles, 0, (size_t)M * sizeof *profiles);
    profile_ctx pc = {.meshes = meshes, .out = profiles, .params = *params};
    int rc = msc_parallel_for(M, nthreads, profile_one, &pc, MSC_STAGE_PROFILE,
                              prog, err);
    if (rc)
        free_profiles(profiles, M);
    return rc;
}

/* On failure nothing is left allocated in profiles or out: profiles already
 * computed are freed too. */
int msc_correspond(const msc_mesh *meshes, int M, const msc_params *params,
                   int keep_fields, int nthreads, const msc_progress *prog,
                   msc_profile *profiles, msc_result *out, msc_timing *timing,
                   msc_err *err)
{
    memset(out, 0, sizeof *out);
    if (timing)
        memset(timing, 0, sizeof *timing);
    int rc = msc_params_check(params, M, err);
    if (rc)
        return rc;
    if (nthreads < 1)
        nthreads = 1;

    double t0 = now_s();
    msc_profile_params pp = {.n_ext = params->n_ext,
                             .n_samples = params->n_samples,
                             .geodesic = params->geodesic,
                             .keep_fields = keep_fields};
    rc = msc_profile_all(meshes, M, &pp, nthreads, prog, profiles, err);
    if (rc)
        return rc;
    const msc_profile **P = malloc((size_t)M * sizeof *P);
    msc_pair_graph *G = malloc((size_t)(M - 1) * sizeof *G);
    if (!P || !G) {
        free(P);
        free(G);
        free_profiles(profiles, M);
        return msc_fail(err, MSC_ENOMEM, "no memory for %d shapes", M);
    }
    for (int i = 0; i < M; i++)
        P[i] = &profiles[i];

    double t1 = now_s();
    rc = msc_graph_all(P, M, params->keep, nthreads, prog, G, err);
    double t2 = now_s();
    if (!rc) {
        rc = msc_path_solve(params->method, P, G, M, nthreads, prog, out, err);
        free_graphs(G, M - 1);
    }
    double t3 = now_s();
    free(P);
    free(G);
    if (rc) {
        free_profiles(profiles, M);
        return rc;
    }
    if (timing) {
        timing->profile_s = t1 - t0;
        timing->graph_s = t2 - t1;
        timing->path_s = t3 - t2;
    }
    return MSC_OK;
}
