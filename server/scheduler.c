/* The job scheduler (see scheduler.h). One job at a time: jobs of a few
 * shapes are short, and one job with all workers finishes sooner than two
 * sharing them; the cost is that a large job delays the jobs queued behind
 * it. */
#include "scheduler.h"

#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "log.h"
#include "parallel.h"
#include "pbconv.h"

#define PROGRESS_INTERVAL_S 0.25

enum interrupt { INT_NONE = 0, INT_CANCEL = 1, INT_SHUTDOWN = 2 };

struct scheduler {
    scheduler_config cfg;
    char data_dir[PATH_MAX];
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int wake, stopping;
    char running[MSCD_JOB_ID_MAX]; /* "" when idle */
    atomic_int interrupt;          /* enum interrupt, for the running job */
};

/* One running job. */
typedef struct job_run {
    scheduler *s;
    const store_job *job;
    const store_shape *shapes;
    int M;
    msc_profile_params pp;
    msc_profile *prof;         /* M */
    const msc_profile **P;     /* M pointers into prof */
    int *rep;                  /* M: first shape with the same mesh */
    int *hit;                  /* M: 1 if from the cache (or a repeat) */
    msc_progress prog;
    int last_stage;
    double last_write;
} job_run;

static void set_progress(job_run *r, int stage, int done, int total)
{
    msc_err err;
    if (store_set_progress(r->s->cfg.st, r->job->id, stage, done, total,
                           &err))
        mscd_log(r->job->id, "progress not recorded: %s", err.msg);
    r->last_stage = stage;
    r->last_write = mscd_mono();
}

/* Serialized by the core (msc_progress); a nonzero return cancels. */
static int on_progress(void *ctx, int stage, int done, int total)
{
    job_run *r = ctx;
    if (atomic_load(&r->s->interrupt))
        return 1;
    if (stage != r->last_stage || done >= total ||
        mscd_mono() - r->last_write >= PROGRESS_INTERVAL_S)
        set_progress(r, stage, done, total);
    return 0;
}

static int profile_one(void *ctx, int i, msc_err *err)
{
    job_run *r = ctx;
    if (atomic_load(&r->s->interrupt))
        return msc_fail(err, MSC_ECANCELLED, "cancelled");
    if (r->rep[i] != i)
        return MSC_OK; /* a repeated mesh shares its first profile */
    const store_shape *sh = &r->shapes[i];
    int rc = cache_obtain(r->s->cfg.ca, r->job->id, sh->sha256,
                          (msc_format)sh->format, r->s->cfg.max_vertices,
                          &r->pp, &r->prof[i], &r->hit[i], err);
    if (rc)
        msc_err_prefix(err, "shape %d (%s)", i, sh->name);
    return rc;
}

static int count_hits(const job_run *r)
{
    int h = 0;
    for (int i = 0; i < r->M; i++)
        h += r->hit[i];
    return h;
}

/* The three stages; on success *res holds the result, on failure *phase
 * says which part failed (enum mscd_job_phase). */
static int run_stages(job_run *r, msc_result *res, msc_timing *t, int *phase,
                      msc_err *err)
{
    int workers = r->s->cfg.workers, M = r->M;
    const msc_params *p = &r->job->params;
    double t0 = mscd_mono();
    set_progress(r, MSC_STAGE_PROFILE, 0, M);
    *phase = JOB_PHASE_PROFILE;
    int rc = msc_parallel_for(M, workers, profile_one, r, MSC_STAGE_PROFILE,
                              &r->prog, err);
    if (rc) {
        if (rc != MSC_ECANCELLED)
            msc_err_prefix(err, "stage 1 (profiles)");
        return rc;
    }
    for (int i = 0; i < M; i++)
        if (r->rep[i] != i) {
            r->P[i] = &r->prof[r->rep[i]];
            r->hit[i] = 1;
        }
    mscd_log(r->job->id, "stage 1 done: %d of %d profiles from the cache",
             count_hits(r), M);
    double t1 = mscd_mono();
    *phase = JOB_PHASE_MATCH;
    rc = msc_match(r->P, M, p, workers, &r->prog, res, t, err);
    if (rc && rc != MSC_ECANCELLED)
        msc_err_prefix(err, "stages 2-3 (%s, %s)", msc_method_name(p->method),
                       msc_variant_name(p->variant));
    t->profile_s = t1 - t0;
    return rc;
}

/* Packs and stores the result, then marks the job DONE. */
static int save_result(job_run *r, const msc_result *res, const msc_timing *t,
                       msc_err *err)
{
    int M = r->M, rc;
    const char **names = calloc((size_t)M, sizeof *names);
    const unsigned char **sha = calloc((size_t)M, sizeof *sha);
    unsigned char *digests = malloc((size_t)M * MSCD_SHA256_LEN);
    if (!names || !sha || !digests) {
        rc = msc_fail(err, MSC_ENOMEM, "no memory to pack the result");
        goto out;
    }
    for (int i = 0; i < M; i++) {
        names[i] = r->shapes[i].name;
        sha[i] = digests + (size_t)i * MSCD_SHA256_LEN;
        /* checked by shapes_check when the job started */
        (void)mscd_unhex(r->shapes[i].sha256,
                         digests + (size_t)i * MSCD_SHA256_LEN);
    }
    int hits = count_hits(r);
    pbconv_job pj = {.id = r->job->id, .name = r->job->name,
                     .params = r->job->params, .M = M, .names = names,
                     .sha256 = sha, .P = r->P, .result = res, .timing = *t,
                     .profiles_hit = hits, .profiles_computed = M - hits};
    unsigned char *buf = NULL;
    size_t len = 0;
    char path[PATH_MAX];
    rc = pbconv_result_pack(&pj, &buf, &len, err);
    if (!rc)
        rc = blobs_result_path(r->s->data_dir, r->job->id, path, sizeof path,
                               err);
    if (!rc)
        rc = blobs_write(r->s->data_dir, path, buf, len, err);
    /* The digest lets fetch and mscd --check tell a damaged result file
     * from a whole one. */
    unsigned char digest[MSCD_SHA256_LEN];
    char hex[MSCD_HEX_LEN + 1];
    if (!rc) {
        mscd_sha256(buf, len, digest);
        mscd_hex(digest, hex);
    }
    free(buf);
    int changed = 0;
    if (!rc)
        rc = store_finish_job(r->s->cfg.st, r->job->id, hits, M - hits, t,
                              hex, mscd_now(), &changed, err);
    if (!rc && !changed) {
        unlink(path); /* cancelled while the last stage ran */
        mscd_log(r->job->id, "finished after it was cancelled; result "
                 "discarded");
    } else if (!rc) {
        mscd_log(r->job->id, "done: D=%.6g D_path=%.6g, profiles %d hit %d "
                 "computed, %.2f+%.2f+%.2f s", res->D, res->D_tilde, hits,
                 M - hits, t->profile_s, t->graph_s, t->path_s);
    }
out:
    free(names);
    free(sha);
    free(digests);
    return rc;
}

/* Records how the job ended when it did not finish. */
static void record_end(scheduler *s, const char *id, int rc, int phase,
                       const msc_err *jerr)
{
    msc_err err;
    int changed;
    if (rc == MSC_ECANCELLED && atomic_load(&s->interrupt) == INT_SHUTDOWN) {
        if (store_requeue_job(s->cfg.st, id, &err))
            mscd_log(id, "cannot requeue at shutdown: %s", err.msg);
        else
            mscd_log(id, "interrupted by shutdown; queued again, it resumes "
                     "from its cached profiles at the next start");
    } else if (rc == MSC_ECANCELLED) {
        mscd_log(id, "cancelled");
    } else {
        int code = job_error_classify(rc, phase);
        mscd_log(id, "failed (%s): %s", job_error_name(code), jerr->msg);
        if (store_fail_job(s->cfg.st, id, JOB_FAILED, code, jerr->msg,
                           mscd_now(), &changed, &err))
            mscd_log(id, "cannot record the failure: %s", err.msg);
    }
}

/* The shapes as the database gave them: M of the job's count, each a
 * SHA-256 in hex (the name of its blob, and 32 bytes of the result). */
static int shapes_check(const store_job *job, const store_shape *shapes,
                        int M, msc_err *err)
{
    if (M != job->shapes || M < 2)
        return msc_fail(err, MSC_EINTERNAL, "job has %d of its %d shapes "
                        "recorded in the database", M, job->shapes);
    unsigned char digest[MSCD_SHA256_LEN];
    for (int i = 0; i < M; i++)
        if (mscd_unhex(shapes[i].sha256, digest))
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

static void run_job(scheduler *s, const char *id)
{
    store_job job;
    store_shape *shapes = NULL;
    int found = 0, M = 0, phase = JOB_PHASE_LOAD;
    msc_err err = {0};
    int rc = store_get_job(s->cfg.st, id, &job, &found, &err);
    if (!rc && !found)
        rc = msc_fail(&err, MSC_EINTERNAL, "job not in the database");
    if (!rc)
        rc = store_job_shapes(s->cfg.st, id, &shapes, &M, &err);
    if (!rc)
        rc = shapes_check(&job, shapes, M, &err);
    job_run r = {.s = s, .job = &job, .shapes = shapes, .M = M,
                 .prog = {.fn = on_progress}};
    r.prog.ctx = &r;
    msc_result res = {0};
    msc_timing t = {0};
    if (!rc) {
        mscd_log(id, "running: %d shapes, N=%d N-hat=%d R=%d, %s, %s, %s, "
                 "%d workers", M, job.params.n_ext, job.params.n_samples,
                 job.params.keep, msc_method_name(job.params.method),
                 msc_variant_name(job.params.variant),
                 msc_geodesic_name(job.params.geodesic), s->cfg.workers);
        r.pp = (msc_profile_params){.n_ext = job.params.n_ext,
                                    .n_samples = job.params.n_samples,
                                    .geodesic = job.params.geodesic};
        r.prof = calloc((size_t)M, sizeof *r.prof);
        r.P = calloc((size_t)M, sizeof *r.P);
        r.hit = calloc((size_t)M, sizeof *r.hit);
        r.rep = calloc((size_t)M, sizeof *r.rep);
        if (!r.prof || !r.P || !r.hit || !r.rep)
            rc = msc_fail(&err, MSC_ENOMEM, "no memory for %d shapes", M);
    }
    if (!rc) {
        find_repeats(shapes, M, r.rep);
        for (int i = 0; i < M; i++)
            r.P[i] = &r.prof[i];
        rc = run_stages(&r, &res, &t, &phase, &err);
    }
    if (!rc) {
        phase = JOB_PHASE_SAVE;
        rc = save_result(&r, &res, &t, &err);
    }
    if (rc)
        record_end(s, id, rc, phase, &err);
    msc_result_free(&res);
    for (int i = 0; r.prof && i < M; i++)
        msc_profile_free(&r.prof[i]);
    free(r.prof);
    free(r.P);
    free(r.hit);
    free(r.rep);
    free(shapes);
}

static void *scheduler_main(void *arg)
{
    scheduler *s = arg;
    pthread_mutex_lock(&s->mu);
    while (!s->stopping) {
        char id[MSCD_JOB_ID_MAX];
        int found = 0;
        msc_err err;
        s->wake = 0;
        if (store_claim_next(s->cfg.st, mscd_now(), id, &found, &err)) {
            mscd_log(NULL, "scheduler: %s; retrying in 1 s", err.msg);
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            ts.tv_sec += 1;
            pthread_cond_timedwait(&s->cv, &s->mu, &ts);
            continue;
        }
        if (!found) {
            while (!s->wake && !s->stopping)
                pthread_cond_wait(&s->cv, &s->mu);
            continue;
        }
        snprintf(s->running, sizeof s->running, "%s", id);
        atomic_store(&s->interrupt, INT_NONE);
        pthread_mutex_unlock(&s->mu);
        run_job(s, id);
        pthread_mutex_lock(&s->mu);
        s->running[0] = 0;
        if (s->cfg.job_ended)
            s->cfg.job_ended(s->cfg.job_ended_ctx, id);
    }
    pthread_mutex_unlock(&s->mu);
    return NULL;
}

int scheduler_start(const scheduler_config *cfg, scheduler **out,
                    msc_err *err)
{
    scheduler *s = calloc(1, sizeof *s);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "no memory for the scheduler");
    s->cfg = *cfg;
    snprintf(s->data_dir, sizeof s->data_dir, "%s", cfg->data_dir);
    s->cfg.data_dir = s->data_dir;
    pthread_mutex_init(&s->mu, NULL);
    pthread_cond_init(&s->cv, NULL);
    if (pthread_create(&s->thread, NULL, scheduler_main, s)) {
        pthread_mutex_destroy(&s->mu);
        pthread_cond_destroy(&s->cv);
        free(s);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the scheduler "
                        "thread");
    }
    *out = s;
    return MSC_OK;
}

void scheduler_notify(scheduler *s)
{
    pthread_mutex_lock(&s->mu);
    s->wake = 1;
    pthread_cond_signal(&s->cv);
    pthread_mutex_unlock(&s->mu);
}

int scheduler_cancel(scheduler *s, const char *id, msc_err *err)
{
    int changed = 0, rc;
    pthread_mutex_lock(&s->mu);
    if (!strcmp(s->running, id)) {
        rc = store_fail_job(s->cfg.st, id, JOB_CANCELLED, JOB_ERROR_CANCELLED,
                            "cancelled while "
                            "running, by a client request", mscd_now(),
                            &changed, err);
        if (!rc && changed)
            atomic_store(&s->interrupt, INT_CANCEL);
    } else {
        rc = store_cancel_queued(s->cfg.st, id, mscd_now(), &changed, err);
    }
    pthread_mutex_unlock(&s->mu);
    if (!rc && changed)
        mscd_log(id, "cancel requested");
    return rc;
}

void scheduler_stop(scheduler *s)
{
    pthread_mutex_lock(&s->mu);
    int joined = s->stopping;
    s->stopping = 1;
    if (s->running[0])
        atomic_store(&s->interrupt, INT_SHUTDOWN);
    pthread_cond_signal(&s->cv);
    pthread_mutex_unlock(&s->mu);
    if (!joined)
        pthread_join(s->thread, NULL);
}

void scheduler_free(scheduler *s)
{
    if (!s)
        return;
    scheduler_stop(s);
    pthread_mutex_destroy(&s->mu);
    pthread_cond_destroy(&s->cv);
    free(s);
}
