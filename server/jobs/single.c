/* The single daemon's scheduler (single.h). One job at a time: jobs of a
 * few shapes are short, and one job with all workers finishes sooner than
 * two sharing them; the cost is that a large job delays the jobs queued
 * behind it. */
#include "jobs/single.h"

#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "requests/job_error.h"
#include "jobs/jobrun.h"
#include "daemon/log.h"

enum interrupt { INT_NONE = 0, INT_CANCEL = 1, INT_SHUTDOWN = 2 };

typedef struct single {
    scheduler base;                /* first: a single is a scheduler */
    scheduler_config cfg;
    char data_dir[PATH_MAX];
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int wake, stopping;
    int idle;                      /* waiting: the queue was empty */
    char running[MSCD_JOB_ID_MAX]; /* "" when no job runs */
    atomic_int interrupt;          /* enum interrupt, for the running job */
    jobrun_env env;
} single;

/* The three stages; on success *res holds the result, on failure *phase
 * says which part failed (enum mscd_job_phase). */
static int run_stages(job_run *r, msc_result *res, msc_timing *t, int *phase,
                      msc_err *err)
{
    double t0 = mscd_mono();
    jobrun_set_progress(r, MSC_STAGE_PROFILE, 0, r->M);
    *phase = JOB_PHASE_PROFILE;
    int rc = jobrun_profiles(r, err);
    if (rc)
        return rc;
    mscd_log(r->job.id, "stage 1 done: %d of %d profiles from the cache",
             jobrun_hits(r), r->M);
    double t1 = mscd_mono();
    *phase = JOB_PHASE_MATCH;
    rc = jobrun_match(r, res, t, err);
    t->profile_s = t1 - t0;
    return rc;
}

/* Records how the job ended when it did not finish. */
static void record_end(single *s, const char *id, int rc, int phase,
                       const msc_err *jerr)
{
    msc_err err;
    int changed;
    if (rc == MSC_ECANCELLED && atomic_load(&s->interrupt) == INT_SHUTDOWN) {
        /* not retried: the next start requeues what was running */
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
        int tries = 0;
        while (store_fail_job(s->cfg.st, id, JOB_FAILED, code, jerr->msg,
                              mscd_now(), &changed, &err) &&
               jobrun_record_pause(&s->env, id, "the job's failure", tries++,
                                   &err))
            ;
        if (tries)
            mscd_log(id, "%s", atomic_load(&s->interrupt)
                                   ? "the failure is not recorded: stopped "
                                     "meanwhile"
                                   : "the failure is recorded");
    }
}

static void run_job(single *s, const char *id)
{
    job_run r;
    msc_err err = {0};
    msc_result res = {0};
    msc_timing t = {0};
    int phase = JOB_PHASE_LOAD;
    int rc = jobrun_open(&r, &s->env, id, &err);
    if (!rc) {
        const msc_params *p = &r.job.params;
        mscd_log(id, "running: %d shapes, N=%d N-hat=%d R=%d, %s, %s, %s, "
                 "%d workers", r.M, p->n_ext, p->n_samples, p->keep,
                 msc_method_name(p->method), msc_variant_name(p->variant),
                 msc_geodesic_name(p->geodesic), s->cfg.workers);
        rc = run_stages(&r, &res, &t, &phase, &err);
    }
    if (!rc) {
        phase = JOB_PHASE_SAVE;
        rc = jobrun_save(&r, jobrun_hits(&r), &res, &t, &err);
    }
    if (rc)
        record_end(s, id, rc, phase, &err);
    msc_result_free(&res);
    jobrun_close(&r);
}

static void *scheduler_main(void *arg)
{
    single *s = arg;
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
            s->idle = 1;
            while (!s->wake && !s->stopping)
                pthread_cond_wait(&s->cv, &s->mu);
            s->idle = 0;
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

static const scheduler_ops SINGLE_OPS;

int single_start(const scheduler_config *cfg, scheduler **out, msc_err *err)
{
    single *s = calloc(1, sizeof *s);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "no memory for the scheduler");
    s->base.ops = &SINGLE_OPS;
    s->cfg = *cfg;
    snprintf(s->data_dir, sizeof s->data_dir, "%s", cfg->data_dir);
    s->cfg.data_dir = s->data_dir;
    s->env = (jobrun_env){.st = cfg->st, .ca = cfg->ca,
                          .data_dir = s->data_dir, .workers = cfg->workers,
                          .max_vertices = cfg->max_vertices,
                          .interrupt = &s->interrupt};
    pthread_mutex_init(&s->mu, NULL);
    pthread_cond_init(&s->cv, NULL);
    if (pthread_create(&s->thread, NULL, scheduler_main, s)) {
        pthread_mutex_destroy(&s->mu);
        pthread_cond_destroy(&s->cv);
        free(s);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the scheduler "
                        "thread");
    }
    *out = &s->base;
    return MSC_OK;
}

static void single_notify(scheduler *base)
{
    single *s = (single *)base;
    pthread_mutex_lock(&s->mu);
    s->wake = 1;
    pthread_cond_signal(&s->cv);
    pthread_mutex_unlock(&s->mu);
}

static int single_cancel(scheduler *base, const char *id, msc_err *err)
{
    single *s = (single *)base;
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

static void single_stop(scheduler *base)
{
    single *s = (single *)base;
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

static int single_idle(scheduler *base)
{
    single *s = (single *)base;
    pthread_mutex_lock(&s->mu);
    int idle = s->idle;
    pthread_mutex_unlock(&s->mu);
    return idle;
}

static void single_free(scheduler *base)
{
    single *s = (single *)base;
    single_stop(base);
    pthread_mutex_destroy(&s->mu);
    pthread_cond_destroy(&s->cv);
    free(s);
}

static const scheduler_ops SINGLE_OPS = {single_notify, single_cancel,
                                         single_stop, single_idle,
                                         single_free};
