/* One job's computation (jobrun.h). Progress goes to the database,
 * throttled; the interrupt flag is checked between units of work. */
#include "jobs/jobrun.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "vertexmaps/fields.h"
#include "jobs/graphs.h"
#include "daemon/log.h"
#include "msc/parallel.h"
#include "requests/pbconv.h"

#define PROGRESS_INTERVAL_S 0.25
/* Recording an outcome again: the first pause, and the longest. */
#define RECORD_RETRY_S 0.25
#define RECORD_RETRY_MAX_S 5.0

int jobrun_record_pause(const jobrun_env *env, const char *id, const char *what,
                        int tries, const msc_err *why)
{
    if (atomic_load(env->interrupt))
        return 0;
    if (tries == 0)
        mscd_log(id, "cannot record %s: %s; trying again", what, why->msg);
    double pause = RECORD_RETRY_S;
    for (int i = 0; i < tries && pause < RECORD_RETRY_MAX_S; i++)
        pause *= 2;
    if (pause > RECORD_RETRY_MAX_S)
        pause = RECORD_RETRY_MAX_S;
    /* in slices, so an interrupt is seen within one */
    for (double left = pause; left > 0 && !atomic_load(env->interrupt);
         left -= RECORD_RETRY_S)
        usleep((useconds_t)(RECORD_RETRY_S * 1e6));
    return !atomic_load(env->interrupt);
}

void jobrun_set_progress(job_run *r, int stage, int done, int total)
{
    msc_err err;
    if (store_set_progress(r->env->st, r->job.id, stage, done, total, &err))
        mscd_log(r->job.id, "progress not recorded: %s", err.msg);
    r->last_stage = stage;
    r->last_write = mscd_mono();
}

/* Serialized by the core (msc_progress); a nonzero return cancels. */
static int on_progress(void *ctx, int stage, int done, int total)
{
    job_run *r = ctx;
    if (atomic_load(r->env->interrupt))
        return 1;
    if (r->quiet)
        return 0;
    if (stage != r->last_stage || done >= total ||
        mscd_mono() - r->last_write >= PROGRESS_INTERVAL_S)
        jobrun_set_progress(r, stage, done, total);
    return 0;
}

/* The shapes as the database gave them: M of the job's count, each a
 * SHA-256 in hex (the name of its blob, and 32 bytes of the result). */
static int shapes_check(const store_job *job, const store_shape *shapes,
                        int M, msc_err *err)
{
    if (M != job->shapes || M < 2)
        return msc_fail(err, MSC_EINTERNAL, "job has %d of its %d shapes "
                        "recorded in the database", M, job->shapes);
    unsigned char digest[MSC_SHA256_LEN];
    for (int i = 0; i < M; i++)
        if (msc_sha256_unhex(shapes[i].sha256, digest))
            return msc_fail(err, MSC_EINTERNAL, "shape %d (%s): the database "
                            "holds '%s' as its SHA-256; the database is "
                            "damaged", i, shapes[i].name, shapes[i].sha256);
    return MSC_OK;
}

/* rep[i]: the first shape with shape i's mesh. O(M^2) string compares,
 * nothing next to one profile. */
static void find_repeats(const store_shape *shapes, int M, int *rep)
{
    for (int i = 0; i < M; i++) {
        rep[i] = i;
        for (int j = 0; j < i && rep[i] == i; j++)
            if (!strcmp(shapes[i].sha256, shapes[j].sha256))
                rep[i] = j;
    }
}

int jobrun_open(job_run *r, const jobrun_env *env, const char *id,
                msc_err *err)
{
    memset(r, 0, sizeof *r);
    r->env = env;
    r->prog = (msc_progress){.fn = on_progress, .ctx = r};
    int found = 0;
    int rc = store_get_job(env->st, id, &r->job, &found, err);
    if (!rc && !found)
        rc = msc_fail(err, MSC_EINTERNAL, "job not in the database");
    if (!rc)
        rc = store_job_shapes(env->st, id, &r->shapes, &r->M, err);
    if (!rc)
        rc = shapes_check(&r->job, r->shapes, r->M, err);
    if (rc)
        return rc;
    int M = r->M;
    r->pp = (msc_profile_params){.n_ext = r->job.params.n_ext,
                                 .n_samples = r->job.params.n_samples,
                                 .geodesic = r->job.params.geodesic,
                                 .keep_fields = 1};
    r->prof = calloc((size_t)M, sizeof *r->prof);
    r->P = calloc((size_t)M, sizeof *r->P);
    r->hit = calloc((size_t)M, sizeof *r->hit);
    r->rep = calloc((size_t)M, sizeof *r->rep);
    if (!r->prof || !r->P || !r->hit || !r->rep)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d shapes", M);
    find_repeats(r->shapes, M, r->rep);
    for (int i = 0; i < M; i++)
        r->P[i] = &r->prof[i];
    return MSC_OK;
}

void jobrun_close(job_run *r)
{
    msc_judge_free_all(r->own, r->n_distinct);
    for (int j = 0; r->mesh && j < r->n_distinct; j++)
        msc_mesh_free(&r->mesh[j]);
    free(r->own);
    free(r->judge);
    free(r->mesh);
    for (int i = 0; r->prof && i < r->M; i++)
        msc_profile_free(&r->prof[i]);
    free(r->prof);
    free(r->P);
    free(r->hit);
    free(r->rep);
    free(r->shapes);
    memset(r, 0, sizeof *r);
}

int jobrun_profile(job_run *r, int i, msc_err *err)
{
    if (atomic_load(r->env->interrupt))
        return msc_fail(err, MSC_ECANCELLED, "cancelled");
    if (i < 0 || i >= r->M)
        return msc_fail(err, MSC_EINTERNAL, "shape %d of a job of %d", i,
                        r->M);
    if (r->rep[i] != i)
        return MSC_OK; /* a repeated mesh shares its first profile */
    const store_shape *sh = &r->shapes[i];
    int rc = cache_obtain(r->env->ca, r->job.id, sh->sha256,
                          (msc_format)sh->format, r->env->max_vertices,
                          &r->pp, &r->prof[i], &r->hit[i], err);
    if (rc) {
        msc_err_prefix(err, "shape %d (%s)", i, sh->name);
        return rc;
    }
    /* a computed profile comes with its sample fields (the job's work
     * anyway): kept, a first vertex map of the shape does not compute them
     * again; then dropped, the job does not use them */
    if (!r->hit[i])
        fields_keep(r->env->data_dir, r->job.id, sh->sha256, &r->prof[i]);
    if (!msc_params_judged(&r->job.params)) { /* the judge reads them */
        free(r->prof[i].fields);
        r->prof[i].fields = NULL;
    }
    return MSC_OK;
}

/* What judging needs of the j-th distinct shape (shape[j], no repeat)
 * beyond its profile: its mesh and its sample fields (kept or computed). */
typedef struct judge_inputs {
    job_run *r;
    const int *shape;
} judge_inputs;

static int judge_inputs_one(void *ctx, int j, msc_err *err)
{
    const judge_inputs *in = ctx;
    job_run *r = in->r;
    int i = in->shape[j];
    if (atomic_load(r->env->interrupt))
        return msc_fail(err, MSC_ECANCELLED, "cancelled");
    const store_shape *sh = &r->shapes[i];
    int rc = cache_load_mesh(r->env->ca, sh->sha256, (msc_format)sh->format,
                             r->env->max_vertices, &r->mesh[j], err);
    if (!rc && !r->prof[i].fields)
        rc = fields_get(r->env->data_dir, sh->sha256, &r->mesh[j],
                        &r->prof[i], err);
    if (rc)
        msc_err_prefix(err, "shape %d (%s), for its fold judge", i, sh->name);
    return rc;
}

/* Every shape's judge, if the job is judged (msc_params_judged): the
 * distinct shapes' inputs, then msc_judge_all over them; r->judged says
 * whether all could be made (else no pair is judged). After stage 1. */
static int jobrun_judges(job_run *r, msc_err *err)
{
    if (!msc_params_judged(&r->job.params) || r->own)
        return MSC_OK;
    int M = r->M, n = 0;
    int *shape = malloc(2 * (size_t)M * sizeof *shape);
    int *pos = shape ? shape + M : NULL;
    const msc_profile **P = malloc((size_t)M * sizeof *P);
    r->mesh = calloc((size_t)M, sizeof *r->mesh);
    r->own = calloc((size_t)M, sizeof *r->own);
    r->judge = calloc((size_t)M, sizeof *r->judge);
    int rc = MSC_OK;
    if (!shape || !P || !r->mesh || !r->own || !r->judge)
        rc = msc_fail(err, MSC_ENOMEM, "no memory for %d judges", M);
    for (int i = 0; !rc && i < M; i++)
        if (r->rep[i] == i) {
            P[n] = &r->prof[i];
            pos[i] = n;
            shape[n++] = i;
        }
    r->n_distinct = n;
    judge_inputs in = {r, shape};
    if (!rc)
        rc = msc_parallel_for(n, r->env->workers, judge_inputs_one, &in, 0,
                              NULL, err);
    int usable = 0;
    if (!rc)
        rc = msc_judge_all(r->mesh, P, n, r->env->workers, r->own, &usable,
                           err);
    for (int i = 0; !rc && usable && i < M; i++)
        r->judge[i] = r->own[pos[r->rep[i]]];
    r->judged = !rc && usable;
    free(shape);
    free(P);
    return rc;
}

static int profile_one(void *ctx, int i, msc_err *err)
{
    return jobrun_profile(ctx, i, err);
}

int jobrun_profiles(job_run *r, msc_err *err)
{
    int rc = msc_parallel_for(r->M, r->env->workers, profile_one, r,
                              MSC_STAGE_PROFILE, &r->prog, err);
    if (rc) {
        if (rc != MSC_ECANCELLED)
            msc_err_prefix(err, "stage 1 (profiles)");
        return rc;
    }
    for (int i = 0; i < r->M; i++)
        if (r->rep[i] != i) {
            r->P[i] = &r->prof[r->rep[i]];
            r->hit[i] = 1;
        }
    return MSC_OK;
}

int jobrun_hits(const job_run *r)
{
    int h = 0;
    for (int i = 0; i < r->M; i++)
        h += r->hit[i];
    return h;
}

int jobrun_match(job_run *r, msc_result *res, msc_timing *t, msc_err *err)
{
    const msc_params *p = &r->job.params;
    int rc = jobrun_judges(r, err);
    if (!rc)
        rc = msc_match(r->P, r->M, p, r->judged ? r->judge : NULL,
                       r->env->workers, &r->prog, res, t, err);
    if (rc && rc != MSC_ECANCELLED)
        msc_err_prefix(err, "stages 2-3 (%s, %s)", msc_method_name(p->method),
                       msc_variant_name(p->variant));
    return rc;
}

/* Shape i's profile, through its first shape's (read once). */
static int need_profile(job_run *r, int i, msc_err *err)
{
    int j = r->rep[i], rc = MSC_OK;
    if (!r->prof[j].samples)
        rc = jobrun_profile(r, j, err);
    r->P[i] = &r->prof[j];
    return rc;
}

/* The job's pairs (msc_match_pairs). Where they depend on the profiles, a
 * graph task (use_file) takes them from the job's pairs file, or reads
 * every profile and writes it; the path task reads every profile anyway
 * and trusts no file. */
static int job_pairs(job_run *r, int use_file, int **k, int **l, int *n,
                     msc_err *err)
{
    const msc_params *p = &r->job.params;
    const char *dir = r->env->data_dir, *id = r->job.id;
    int rc = MSC_OK;
    if (msc_match_pairs_read_profiles(r->M, p)) {
        if (use_file && graphs_read_pairs(dir, id, k, l, n)) {
            int ok = *n >= r->M - 1;
            for (int i = 0; ok && i < *n; i++)
                ok = (*l)[i] < r->M;
            if (ok)
                return MSC_OK;
            free(*k);
            free(*l);
        }
        for (int i = 0; !rc && i < r->M; i++)
            rc = need_profile(r, i, err);
    }
    if (!rc)
        rc = msc_match_pairs(r->P, r->M, p, k, l, n, err);
    msc_err werr;
    if (!rc && use_file && msc_match_pairs_read_profiles(r->M, p) &&
        graphs_write(dir, id, -1, *k, *l, NULL, *n, &werr))
        mscd_log(id, "pairs not written (each graph task reads every "
                 "profile instead): %s", werr.msg);
    return rc;
}

int jobrun_graph_block(job_run *r, int b, int nb, msc_err *err)
{
    if (atomic_load(r->env->interrupt))
        return msc_fail(err, MSC_ECANCELLED, "cancelled");
    int *k = NULL, *l = NULL, n = 0, lo = 0, hi = 0;
    r->quiet = 1; /* the job's stage-2 progress counts blocks */
    int rc = job_pairs(r, 1, &k, &l, &n, err);
    if (!rc && (b < 0 || b >= nb))
        rc = msc_fail(err, MSC_EINTERNAL, "graph block %d of %d", b, nb);
    if (!rc)
        store_graph_block_range(n, b, nb, &lo, &hi);
    for (int i = lo; !rc && i < hi; i++) {
        rc = need_profile(r, k[i], err);
        if (!rc)
            rc = need_profile(r, l[i], err);
    }
    msc_pair_graph *G = calloc((size_t)(hi > lo ? hi - lo : 1), sizeof *G);
    if (!rc && !G)
        rc = msc_fail(err, MSC_ENOMEM, "no memory for %d pair graphs",
                      hi - lo);
    if (!rc)
        rc = msc_match_graphs(r->P, &r->job.params, k + lo, l + lo, hi - lo,
                              1, &r->prog, G, err);
    if (!rc) {
        rc = graphs_write(r->env->data_dir, r->job.id, b, k + lo, l + lo, G,
                          hi - lo, err);
        msc_pair_graphs_free(G, hi - lo);
    } else {
        free(G);
    }
    if (rc && rc != MSC_ECANCELLED)
        msc_err_prefix(err, "stage 2, pairs %d..%d of %d", lo, hi - 1, n);
    free(k);
    free(l);
    return rc;
}

/* Block b's graphs into G + lo (hi - lo entries): from its file, or
 * computed here (b < 0: there is no file). */
static int path_block(job_run *r, int b, const int *k, const int *l, int lo,
                      int hi, msc_pair_graph *G, double *computed_s,
                      msc_err *err)
{
    char why[256];
    if (b >= 0 && graphs_read(r->env->data_dir, r->job.id, b, k + lo, l + lo,
                              hi - lo, G + lo, why, sizeof why))
        return MSC_OK;
    if (b >= 0)
        mscd_log(r->job.id, "graph block %d (pairs %d..%d): %s; computing it "
                 "here", b, lo, hi - 1, why);
    double t0 = mscd_mono();
    int rc = msc_match_graphs(r->P, &r->job.params, k + lo, l + lo, hi - lo,
                              r->env->workers, &r->prog, G + lo, err);
    *computed_s += mscd_mono() - t0;
    return rc;
}

int jobrun_path(job_run *r, int nb, msc_result *res, msc_timing *t,
                msc_err *err)
{
    memset(res, 0, sizeof *res);
    r->quiet = 1;
    int rc = jobrun_profiles(r, err);
    r->quiet = 0;
    int *k = NULL, *l = NULL, n = 0;
    if (!rc)
        rc = job_pairs(r, 0, &k, &l, &n, err);
    msc_pair_graph *G = rc ? NULL : calloc((size_t)n, sizeof *G);
    if (!rc && !G)
        rc = msc_fail(err, MSC_ENOMEM, "no memory for %d pair graphs", n);
    double computed = 0;
    /* a job queued before its stage 2 was cut in blocks has none: then
     * all its pairs are computed here, as one block */
    int blocks = nb > 0 ? nb : 1;
    for (int b = 0; !rc && b < blocks; b++) {
        int lo, hi;
        store_graph_block_range(n, b, blocks, &lo, &hi);
        rc = path_block(r, nb > 0 ? b : -1, k, l, lo, hi, G, &computed,
                        err);
    }
    double t0 = mscd_mono();
    if (!rc)
        rc = jobrun_judges(r, err);
    if (!rc)
        rc = msc_match_finish(r->P, r->M, &r->job.params, k, l, n, G,
                              r->judged ? r->judge : NULL, r->env->workers,
                              &r->prog, res, err);
    t->graph_s = computed;
    t->path_s = mscd_mono() - t0;
    if (G)
        msc_pair_graphs_free(G, n);
    free(k);
    free(l);
    if (rc && rc != MSC_ECANCELLED)
        msc_err_prefix(err, "stages 2-3 (%s, %s)",
                       msc_method_name(r->job.params.method),
                       msc_variant_name(r->job.params.variant));
    return rc;
}

int jobrun_save(job_run *r, int hits, const msc_result *res,
                const msc_timing *t, msc_err *err)
{
    int M = r->M, rc;
    const char *data_dir = r->env->data_dir, *id = r->job.id;
    const char **names = calloc((size_t)M, sizeof *names);
    const unsigned char **sha = calloc((size_t)M, sizeof *sha);
    unsigned char *digests = malloc((size_t)M * MSC_SHA256_LEN);
    shape_warnings *warn = malloc((size_t)M * sizeof *warn);
    if (!names || !sha || !digests || !warn) {
        rc = msc_fail(err, MSC_ENOMEM, "no memory to pack the result");
        goto out;
    }
    for (int i = 0; i < M; i++) {
        names[i] = r->shapes[i].name;
        sha[i] = digests + (size_t)i * MSC_SHA256_LEN;
        /* checked by shapes_check when the job was loaded */
        (void)msc_sha256_unhex(r->shapes[i].sha256,
                         digests + (size_t)i * MSC_SHA256_LEN);
        shape_warnings_of(r->shapes, M, i, &warn[i]);
    }
    pbconv_job pj = {.id = id, .name = r->job.name,
                     .params = r->job.params, .M = M, .names = names,
                     .sha256 = sha, .P = r->P, .warnings = warn,
                     .result = res, .timing = *t,
                     .profiles_hit = hits, .profiles_computed = M - hits};
    unsigned char *buf = NULL;
    size_t len = 0;
    char path[PATH_MAX];
    rc = pbconv_result_pack(&pj, &buf, &len, err);
    if (!rc)
        rc = blobs_result_path(data_dir, id, path, sizeof path, err);
    if (!rc)
        rc = blobs_write(data_dir, path, buf, len, err);
    /* The digest lets fetch and mscd --check tell a damaged result file
     * from a whole one. */
    unsigned char digest[MSC_SHA256_LEN];
    char hex[MSC_SHA256_HEX_LEN + 1];
    if (!rc) {
        msc_sha256_buf(buf, len, digest);
        msc_sha256_hex(digest, hex);
    }
    free(buf);
    int changed = 0;
    if (!rc) {
        int tries = 0;
        while ((rc = store_finish_job(r->env->st, id, hits, M - hits, t, hex,
                                      mscd_now(), &changed, err)) &&
               jobrun_record_pause(r->env, id, "the job's end", tries++, err))
            ;
    }
    if (!rc && !changed) {
        unlink(path); /* cancelled while the last stage ran */
        mscd_log(id, "finished after it was cancelled; result discarded");
    } else if (!rc) {
        mscd_log(id, "done: D=%.6g D_path=%.6g, profiles %d hit %d "
                 "computed, %.2f+%.2f+%.2f s", res->D, res->D_tilde, hits,
                 M - hits, t->profile_s, t->graph_s, t->path_s);
    }
out:
    free(names);
    free(sha);
    free(digests);
    free(warn);
    return rc;
}
