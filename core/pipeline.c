/* The in-process pipeline: parameter defaults and checks, and the three
 * stages run one after the other with per-stage timings. */
#include "msc/pipeline.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "graph/dense_settings.h"
#include "sync/method_sync.h"
#include "msc/parallel.h"
#include "path/path_impl.h"

#define MAX_SHAPES 1000

static const char *const variant_names[] = {"refined", "paper"};

const char *msc_variant_name(msc_variant v)
{
    return v == MSC_VARIANT_REFINED || v == MSC_VARIANT_PAPER
               ? variant_names[v] : "unknown";
}

int msc_variant_parse(const char *name, msc_variant *out)
{
    for (int v = 0; name && v <= MSC_VARIANT_PAPER; v++)
        if (!strcmp(name, variant_names[v])) {
            *out = (msc_variant)v;
            return 0;
        }
    return -1;
}

msc_method msc_variant_default_method(msc_variant v)
{
    return v == MSC_VARIANT_PAPER ? MSC_METHOD_DP : MSC_METHOD_SYNC;
}

void msc_params_default(msc_params *p)
{
    p->variant = MSC_VARIANT_REFINED;
    p->n_ext = MSC_DEFAULT_EXTREMITIES;
    p->n_samples = MSC_DEFAULT_SAMPLES;
    p->keep = MSC_DEFAULT_KEEP;
    p->method = msc_variant_default_method(p->variant);
    p->geodesic = MSC_GEODESIC_FMM;
}

int msc_params_check(const msc_params *p, int M, msc_err *err)
{
    if (p->n_ext < MSC_MIN_EXT || p->n_ext > MSC_MAX_EXT)
        return msc_fail(err, MSC_EINPUT, "n_ext (N) = %d: must be in %d..%d",
                        p->n_ext, MSC_MIN_EXT, MSC_MAX_EXT);
    if (p->n_samples < p->n_ext || p->n_samples > MSC_MAX_SAMPLES)
        return msc_fail(err, MSC_EINPUT, "n_samples (N-hat) = %d: must be in "
                        "n_ext (%d)..%d", p->n_samples, p->n_ext,
                        MSC_MAX_SAMPLES);
    if (p->keep < MSC_MIN_KEEP || p->keep > MSC_MAX_KEEP)
        return msc_fail(err, MSC_EINPUT, "keep (R) = %d: must be in %d..%d",
                        p->keep, MSC_MIN_KEEP, MSC_MAX_KEEP);
    if ((int)p->method < 0 || (int)p->method > MSC_METHOD_SYNC)
        return msc_fail(err, MSC_EINPUT, "unknown method %d (dp, sequential, "
                        "exhaustive or sync)", (int)p->method);
    if (p->variant != MSC_VARIANT_REFINED && p->variant != MSC_VARIANT_PAPER)
        return msc_fail(err, MSC_EINPUT, "unknown variant %d (refined or "
                        "paper)", (int)p->variant);
    if (p->variant == MSC_VARIANT_PAPER && p->method == MSC_METHOD_SYNC)
        return msc_fail(err, MSC_EINPUT, "method sync is not the paper's; "
                        "with variant paper use dp, sequential or "
                        "exhaustive");
    if (p->geodesic != MSC_GEODESIC_FMM && p->geodesic != MSC_GEODESIC_DIJKSTRA)
        return msc_fail(err, MSC_EINPUT, "unknown geodesic method %d (fmm or "
                        "dijkstra)", (int)p->geodesic);
    if (M < 2 || M > MAX_SHAPES)
        return msc_fail(err, MSC_EINPUT, "%d shapes: a collection needs 2..%d",
                        M, MAX_SHAPES);
    if ((long long)M * (M - 1) / 2 * p->n_samples > MSC_MAX_RESULT_ENTRIES)
        return msc_fail(err, MSC_ELIMIT, "%d shapes x %d samples: the %d "
                        "pairwise dense maps would exceed %lld entries; use "
                        "fewer samples or split the collection", M,
                        p->n_samples, M * (M - 1) / 2, MSC_MAX_RESULT_ENTRIES);
    if (p->method == MSC_METHOD_EXHAUSTIVE && M > MSC_MAX_EXHAUSTIVE_SHAPES)
        return msc_fail(err, MSC_ELIMIT, "method exhaustive with %d shapes: "
                        "it searches up to R^(M-1) paths and is limited to "
                        "M <= %d; use dp for larger collections", M,
                        MSC_MAX_EXHAUSTIVE_SHAPES);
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
    const int *k, *l;
    int keep, best_only;
    int nset; /* each pair matched with each of opt[0..nset-1] */
    const msc_dense_opts *opt[MSC_MAX_DENSE_SETTINGS];
    msc_pair_graph *G;
} graph_ctx;

/* Keeps the MSC_JUDGE_CANDIDATES distinct candidates of least D, by
 * ascending D (msc_graph_leading), the least-D one first: all that sync
 * reads of a graph. */
static void keep_leading(msc_pair_graph *g)
{
    int order[MSC_JUDGE_CANDIDATES];
    int n = msc_graph_leading(g, MSC_JUDGE_CANDIDATES, order);
    msc_candidate kept[MSC_JUDGE_CANDIDATES];
    for (int t = 0; t < n; t++)
        kept[t] = g->c[order[t]];
    for (int i = 0; i < g->n; i++) {
        int keep = 0;
        for (int t = 0; t < n; t++)
            keep |= order[t] == i;
        if (!keep)
            free(g->c[i].dense);
    }
    memcpy(g->c, kept, (size_t)n * sizeof *kept);
    g->n = n;
}

static int graph_one(void *ctx, int i, msc_err *err)
{
    graph_ctx *c = ctx;
    msc_pair_graph g[MSC_MAX_DENSE_SETTINGS];
    int rc = msc_graph_pair_settings(c->P[c->k[i]], c->P[c->l[i]], c->keep,
                                     c->opt, c->nset, g, err);
    for (int s = 0; s < c->nset; s++) {
        if (!rc && c->best_only)
            keep_leading(&g[s]);
        if (!rc)
            rc = msc_dense_settings_append(&c->G[i], &g[s], s, err);
        else
            msc_pair_graph_free(&g[s]);
    }
    if (rc) {
        msc_pair_graph_free(&c->G[i]);
        msc_err_prefix(err, "shapes %d and %d", c->k[i], c->l[i]);
    }
    return rc;
}

static void free_graphs(msc_pair_graph *G, int n)
{
    for (int i = 0; i < n; i++)
        msc_pair_graph_free(&G[i]);
}

/* msc_graph_pair for each pair (k[i], l[i]) and each of c's settings, in
 * parallel; c holds the settings. */
static int graphs(const msc_profile *const *P, const int *k, const int *l,
                  int n, int keep, int best_only, graph_ctx c, int nthreads,
                  const msc_progress *prog, msc_pair_graph *G, msc_err *err)
{
    memset(G, 0, (size_t)n * sizeof *G);
    c.P = P;
    c.k = k;
    c.l = l;
    c.keep = keep;
    c.best_only = best_only;
    c.G = G;
    int rc = msc_parallel_for(n, nthreads, graph_one, &c, MSC_STAGE_GRAPH,
                              prog, err);
    if (rc)
        free_graphs(G, n);
    return rc;
}

/* The consecutive pairs (m, m+1) of M shapes. */
static int chain(int M, int **k, int **l, msc_err *err)
{
    *k = malloc((size_t)(M - 1) * sizeof **k);
    *l = malloc((size_t)(M - 1) * sizeof **l);
    if (!*k || !*l) {
        free(*k);
        free(*l);
        *k = *l = NULL;
        return msc_fail(err, MSC_ENOMEM, "no memory for %d pairs", M - 1);
    }
    for (int m = 0; m + 1 < M; m++) {
        (*k)[m] = m;
        (*l)[m] = m + 1;
    }
    return MSC_OK;
}

int msc_graph_all(const msc_profile *const *P, int M, int keep,
                  const msc_dense_opts *opt, int nthreads,
                  const msc_progress *prog, msc_pair_graph *G, msc_err *err)
{
    if (M < 2)
        return msc_fail(err, MSC_EINPUT, "%d shapes: a collection needs at "
                        "least 2", M);
    int *k, *l;
    int rc = chain(M, &k, &l, err);
    if (!rc)
        rc = graphs(P, k, l, M - 1, keep, 0,
                    (graph_ctx){.nset = 1, .opt = {opt}}, nthreads, prog, G,
                    err);
    free(k);
    free(l);
    return rc;
}

int msc_params_judged(const msc_params *p)
{
    return p->variant == MSC_VARIANT_REFINED && p->method == MSC_METHOD_SYNC;
}

typedef struct judge_ctx {
    const msc_mesh *meshes;
    const msc_profile *const *P;
    msc_judge_shape *J;
    int *unusable; /* per shape: 1 if its mesh cannot be judged */
} judge_ctx;

static int judge_one(void *ctx, int i, msc_err *err)
{
    judge_ctx *c = ctx;
    int rc = msc_judge_shape_init(&c->meshes[i], c->P[i], &c->J[i], err);
    if (rc == MSC_EINPUT) { /* not orientable: judged by nothing */
        c->unusable[i] = 1;
        return MSC_OK;
    }
    if (rc)
        msc_err_prefix(err, "shape %d", i);
    return rc;
}

void msc_judge_free_all(msc_judge_shape *J, int M)
{
    for (int i = 0; J && i < M; i++)
        msc_judge_shape_free(&J[i]);
}

int msc_judge_all(const msc_mesh *meshes, const msc_profile *const *P, int M,
                  int nthreads, msc_judge_shape *J, int *usable, msc_err *err)
{
    *usable = 0;
    memset(J, 0, (size_t)M * sizeof *J);
    int *unusable = calloc((size_t)(M > 0 ? M : 1), sizeof *unusable);
    if (!unusable)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d shapes", M);
    judge_ctx c = {meshes, P, J, unusable};
    int rc = msc_parallel_for(M, nthreads < 1 ? 1 : nthreads, judge_one, &c,
                              0, NULL, err);
    int all = !rc;
    for (int i = 0; i < M; i++)
        all &= !unusable[i];
    free(unusable);
    if (rc || !all)
        msc_judge_free_all(J, M);
    *usable = all;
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

int msc_match_pairs_read_profiles(int M, const msc_params *params)
{
    return params->method == MSC_METHOD_SYNC && M > MSC_SYNC_ALL_PAIRS_UP_TO;
}

int msc_match_pairs_bound(int M, const msc_params *params)
{
    if (M < 2)
        return 0;
    if (params->method != MSC_METHOD_SYNC)
        return M - 1;
    long long all = (long long)M * (M - 1) / 2;
    if (M <= MSC_SYNC_ALL_PAIRS_UP_TO)
        return (int)all;
    long long near = (long long)(M - 1) + (long long)M * MSC_SYNC_NEIGHBOURS;
    return (int)(near < all ? near : all);
}

int msc_match_pairs(const msc_profile *const *P, int M,
                    const msc_params *params, int **k, int **l, int *n,
                    msc_err *err)
{
    *k = *l = NULL;
    *n = 0;
    int rc = msc_params_check(params, M, err);
    if (rc)
        return rc;
    if (params->method == MSC_METHOD_SYNC)
        return msc_sync_pair_set(P, M, k, l, n, err);
    rc = chain(M, k, l, err);
    if (!rc)
        *n = M - 1;
    return rc;
}

int msc_match_graphs(const msc_profile *const *P, const msc_params *params,
                     const int *k, const int *l, int n, int nthreads,
                     const msc_progress *prog, msc_pair_graph *G,
                     msc_err *err)
{
    graph_ctx c = {.nset = msc_variant_dense_count(params->variant)};
    for (int s = 0; s < c.nset; s++)
        c.opt[s] = msc_variant_dense_opts(params->variant, s);
    return graphs(P, k, l, n, params->keep,
                  params->method == MSC_METHOD_SYNC, c,
                  nthreads < 1 ? 1 : nthreads, prog, G, err);
}

/* A path method from the graphs of the consecutive pairs: path, composed
 * maps; in the refined variant the maps are then refined and
 * synchronized. */
static int finish_path(const msc_profile *const *P, int M,
                       const msc_params *params, const msc_pair_graph *G,
                       const msc_dense_opts *opt, int nthreads,
                       const msc_progress *prog, msc_result *out,
                       msc_err *err)
{
    int *choice = malloc((size_t)(M - 1) * sizeof *choice);
    if (!choice)
        return msc_fail(err, MSC_ENOMEM, "no memory for a path of %d shapes",
                        M);
    int rc = msc_path_choose(params->method,
                             params->variant == MSC_VARIANT_PAPER, P, G, M,
                             nthreads, prog, choice, err);
    if (!rc)
        rc = msc_result_alloc(out, M, P[0]->n_ext, P[0]->n_samples, 1, err);
    if (!rc)
        msc_result_compose(G, M, choice, out);
    if (!rc && opt)
        rc = msc_sync_refine_result(P, M, opt, nthreads, prog, out, err);
    if (!rc)
        msc_result_score(P, out);
    else
        msc_result_free(out);
    free(choice);
    return rc;
}

typedef struct finish_ctx {
    const msc_profile *const *P;
    int M;
    const msc_params *params;
    const int *k, *l;
    int npairs;
    const msc_judge_shape *J;
} finish_ctx;

/* Stage 3 on one dense setting's graphs. */
static int finish_one(void *ctx, const msc_pair_graph *G,
                      const msc_dense_opts *opt, int nthreads,
                      const msc_progress *prog, msc_result *out,
                      msc_err *err)
{
    const finish_ctx *c = ctx;
    if (c->params->method == MSC_METHOD_SYNC)
        return msc_sync_from_graphs(c->P, c->M, c->k, c->l, c->npairs, G,
                                    opt, c->J, nthreads, prog, out, err);
    return finish_path(c->P, c->M, c->params, G, opt, nthreads, prog, out,
                       err);
}

int msc_match_finish(const msc_profile *const *P, int M,
                     const msc_params *params, const int *k, const int *l,
                     int npairs, const msc_pair_graph *G,
                     const msc_judge_shape *judge, int nthreads,
                     const msc_progress *prog, msc_result *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int rc = msc_params_check(params, M, err);
    if (rc)
        return rc;
    if (nthreads < 1)
        nthreads = 1;
    int path = params->method != MSC_METHOD_SYNC;
    if (path && npairs != M - 1)
        return msc_fail(err, MSC_EINPUT, "%d pair graphs for a path over %d "
                        "shapes: need %d", npairs, M, M - 1);
    for (int i = 0; i < npairs; i++)
        if (path ? k[i] != i || l[i] != i + 1
                 : k[i] < 0 || k[i] >= l[i] || l[i] >= M || G[i].n < 1)
            return msc_fail(err, MSC_EINPUT, "pair graph %d: shapes (%d, %d)"
                            " with %d candidates is not a pair stage 3 reads"
                            " here", i, k[i], l[i], G[i].n);
    finish_ctx c = {P, M, params, k, l, npairs,
                    msc_params_judged(params) ? judge : NULL};
    return msc_dense_settings_finish(params->variant, G, npairs, finish_one,
                                     &c, nthreads, prog, out, err);
}

int msc_match(const msc_profile *const *P, int M, const msc_params *params,
              const msc_judge_shape *judge, int nthreads,
              const msc_progress *prog, msc_result *out, msc_timing *timing,
              msc_err *err)
{
    memset(out, 0, sizeof *out);
    if (timing)
        timing->graph_s = timing->path_s = 0;
    int *k = NULL, *l = NULL, n = 0;
    double t0 = now_s();
    int rc = msc_match_pairs(P, M, params, &k, &l, &n, err);
    if (rc)
        return rc;
    msc_pair_graph *G = calloc((size_t)n, sizeof *G);
    if (!G)
        rc = msc_fail(err, MSC_ENOMEM, "no memory for %d pair graphs", n);
    if (!rc)
        rc = msc_match_graphs(P, params, k, l, n, nthreads, prog, G, err);
    double t1 = now_s();
    if (!rc) {
        rc = msc_match_finish(P, M, params, k, l, n, G, judge, nthreads, prog,
                              out, err);
        free_graphs(G, n);
    }
    if (!rc && timing) {
        timing->graph_s = t1 - t0;
        timing->path_s = now_s() - t1;
    }
    free(G);
    free(k);
    free(l);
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
    int judged = msc_params_judged(params);
    msc_profile_params pp = {.n_ext = params->n_ext,
                             .n_samples = params->n_samples,
                             .geodesic = params->geodesic,
                             .keep_fields = keep_fields || judged};
    rc = msc_profile_all(meshes, M, &pp, nthreads, prog, profiles, err);
    if (rc)
        return rc;
    const msc_profile **P = malloc((size_t)M * sizeof *P);
    msc_judge_shape *J = judged ? calloc((size_t)M, sizeof *J) : NULL;
    if (!P || (judged && !J)) {
        free(P);
        free(J);
        free_profiles(profiles, M);
        return msc_fail(err, MSC_ENOMEM, "no memory for %d shapes", M);
    }
    for (int i = 0; i < M; i++)
        P[i] = &profiles[i];
    int usable = 0;
    if (judged)
        rc = msc_judge_all(meshes, P, M, nthreads, J, &usable, err);
    double t1 = now_s();
    msc_timing t = {0};
    if (!rc)
        rc = msc_match(P, M, params, usable ? J : NULL, nthreads, prog, out,
                       &t, err);
    msc_judge_free_all(J, judged ? M : 0);
    free(J);
    free(P);
    for (int i = 0; !rc && !keep_fields && i < M; i++) {
        free(profiles[i].fields);
        profiles[i].fields = NULL;
    }
    if (rc) {
        free_profiles(profiles, M);
        return rc;
    }
    if (timing) {
        *timing = t;
        timing->profile_s = t1 - t0;
    }
    return MSC_OK;
}
