/* A cluster worker (worker.h). Why batches of profile tasks: a daemon's
 * `workers` threads stay busy on stage 1 without one claim per thread, and
 * a batch is claimed in one transaction. Why one match task alone: it
 * already runs stages 2-3 on all the threads (core's msc_match does not
 * expose its pairs as separate units, so the match is one task). */
#include "worker.h"

#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "job_error.h"
#include "jobrun.h"
#include "log.h"
#include "parallel.h"

#define MAX_BATCH 256      /* tasks claimed at once: --workers' maximum */
#define POLL_S 0.25        /* idle: look for others' tasks this often */
#define RETRY_S 1.0        /* after a failed claim (database unreachable) */

enum interrupt { INT_NONE = 0, INT_CANCEL = 1, INT_SHUTDOWN = 2 };

struct worker {
    scheduler_config cfg;
    char data_dir[PATH_MAX];
    char name[MSCD_WORKER_MAX];
    pthread_t thread, renewer;
    int renewer_started;
    pthread_mutex_t mu;
    pthread_cond_t cv;   /* wakes the claiming thread */
    pthread_cond_t rcv;  /* wakes the renewer (to stop) */
    int wake, stopping;
    atomic_int interrupt; /* enum interrupt, for the batch being run */
    jobrun_env env;
    store_task batch[MAX_BATCH]; /* under mu: what is being run */
    int nbatch;
};

/* A batch of profile tasks, one slot per task. */
typedef struct batch {
    worker *w;
    const store_task *t;
} batch;

static void wait_s(pthread_cond_t *cv, pthread_mutex_t *mu, double s)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    long long ns = ts.tv_nsec + (long long)(s * 1e9);
    ts.tv_sec += (time_t)(ns / 1000000000);
    ts.tv_nsec = (long)(ns % 1000000000);
    pthread_cond_timedwait(cv, mu, &ts);
}

/* A task that did not finish: given back when interrupted (shutdown, or
 * its job cancelled), else its job failed, with the task's reason. */
static void task_failed(worker *w, const store_task *t, int rc,
                        const msc_err *terr)
{
    msc_err err;
    int changed;
    if (rc == MSC_ECANCELLED) {
        if (store_task_release(w->cfg.st, t, w->name, &err))
            mscd_log(t->job, "cannot give task %d back: %s (it is taken "
                     "over when its lease runs out)", t->idx, err.msg);
        else if (atomic_load(&w->interrupt) == INT_SHUTDOWN)
            mscd_log(t->job, "task %d interrupted by shutdown; given back "
                     "to the cluster", t->idx);
        return;
    }
    /* a match task also saves the result: a store failure there says so */
    int code = job_error_classify(rc, t->kind == TASK_PROFILE
                                          ? JOB_PHASE_PROFILE
                                          : JOB_PHASE_MATCH);
    mscd_log(t->job, "failed (%s): %s", job_error_name(code), terr->msg);
    if (store_fail_job(w->cfg.st, t->job, JOB_FAILED, code, terr->msg,
                       mscd_now(), &changed, &err))
        mscd_log(t->job, "cannot record the failure: %s", err.msg);
}

static void task_done(worker *w, const store_task *t, int hit, double secs)
{
    msc_err err;
    if (store_task_done(w->cfg.st, t, w->name, hit, secs, mscd_now(), &err))
        mscd_log(t->job, "task %d done but not recorded: %s (it runs again "
                 "when its lease runs out)", t->idx, err.msg);
}

/* One profile task: stage 1 of one shape into the shared cache. */
static int run_profile(void *ctx, int i, msc_err *unused)
{
    (void)unused;
    batch *b = ctx;
    worker *w = b->w;
    const store_task *t = &b->t[i];
    double t0 = mscd_mono();
    job_run r;
    msc_err err = {0};
    int rc = jobrun_open(&r, &w->env, t->job, &err);
    if (!rc)
        rc = jobrun_profile(&r, t->idx, &err);
    int hit = !rc && r.hit[t->idx];
    if (!rc)
        mscd_log(t->job, "shape %d (%s): profile %s in %.2f s", t->idx,
                 r.shapes[t->idx].name, hit ? "from the cache" : "computed",
                 mscd_mono() - t0);
    jobrun_close(&r);
    if (rc)
        task_failed(w, t, rc, &err);
    else
        task_done(w, t, hit, mscd_mono() - t0);
    return MSC_OK; /* each task's outcome is its own */
}

/* The match task: every profile from the cache, stages 2-3, the result. */
static void run_match(worker *w, const store_task *t)
{
    double t0 = mscd_mono();
    job_run r;
    msc_err err = {0};
    msc_result res = {0};
    msc_timing tm = {0};
    int hits = 0, held = 0;
    int rc = jobrun_open(&r, &w->env, t->job, &err);
    if (!rc) {
        const msc_params *p = &r.job.params;
        mscd_log(t->job, "matching: %d shapes, N=%d N-hat=%d R=%d, %s, %s, "
                 "%s, %d workers", r.M, p->n_ext, p->n_samples, p->keep,
                 msc_method_name(p->method), msc_variant_name(p->variant),
                 msc_geodesic_name(p->geodesic), w->cfg.workers);
        rc = jobrun_profiles(&r, &err);
    }
    if (!rc)
        rc = store_task_hits(w->cfg.st, t->job, &hits, &err);
    /* Stage 1's time is the cluster's: from the job's first claim. */
    double match_at = mscd_now();
    if (!rc)
        rc = jobrun_match(&r, &res, &tm, &err);
    if (!rc) {
        tm.profile_s = r.job.started > 0 && match_at > r.job.started
                           ? match_at - r.job.started : 0;
        rc = store_task_hold(w->cfg.st, t, w->name, mscd_now(),
                             w->cfg.lease_s, &held, &err);
    }
    if (!rc && !held)
        mscd_log(t->job, "lease of the match ran out meanwhile; the worker "
                 "that took it over records the result");
    else if (!rc)
        rc = jobrun_save(&r, hits, &res, &tm, &err);
    if (!rc && held)
        task_done(w, t, 0, mscd_mono() - t0);
    if (rc)
        task_failed(w, t, rc, &err);
    msc_result_free(&res);
    jobrun_close(&r);
}

static void run_batch(worker *w, const store_task *t, int n)
{
    if (t[0].kind == TASK_MATCH) {
        run_match(w, &t[0]);
        return;
    }
    batch b = {.w = w, .t = t};
    msc_err err;
    msc_parallel_for(n, w->cfg.workers, run_profile, &b, MSC_STAGE_PROFILE,
                     NULL, &err);
}

static void *worker_main(void *arg)
{
    worker *w = arg;
    store_task got[MAX_BATCH];
    int max = w->cfg.workers < MAX_BATCH ? w->cfg.workers : MAX_BATCH;
    pthread_mutex_lock(&w->mu);
    while (!w->stopping) {
        w->wake = 0;
        pthread_mutex_unlock(&w->mu);
        int n = 0;
        msc_err err;
        int rc = store_claim_tasks(w->cfg.st, w->name, mscd_now(),
                                   w->cfg.lease_s, max, got, &n, &err);
        pthread_mutex_lock(&w->mu);
        if (rc) {
            mscd_log(NULL, "worker: %s; retrying in 1 s", err.msg);
            wait_s(&w->cv, &w->mu, RETRY_S);
            continue;
        }
        if (!n) {
            if (!w->wake && !w->stopping)
                wait_s(&w->cv, &w->mu, POLL_S);
            continue;
        }
        if (w->stopping) {
            for (int i = 0; i < n; i++)
                store_task_release(w->cfg.st, &got[i], w->name, &err);
            break;
        }
        memcpy(w->batch, got, (size_t)n * sizeof *got);
        w->nbatch = n;
        atomic_store(&w->interrupt, INT_NONE);
        pthread_mutex_unlock(&w->mu);
        run_batch(w, got, n);
        pthread_mutex_lock(&w->mu);
        w->nbatch = 0;
        /* A job's result is recorded by its match task (a failed profile
         * task adds nothing to collect or warm): the hook gets the job, the
         * warmer checks it is DONE. */
        if (got[0].kind == TASK_MATCH && w->cfg.job_ended)
            w->cfg.job_ended(w->cfg.job_ended_ctx, got[0].job);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

/* Renews the leases every third of a lease (at most every 5 s), and stops
 * a batch whose job was cancelled or failed on another daemon. */
static void *renew_main(void *arg)
{
    worker *w = arg;
    double every = w->cfg.lease_s / 3.0;
    if (every > 5)
        every = 5;
    pthread_mutex_lock(&w->mu);
    while (!w->stopping) {
        pthread_mutex_unlock(&w->mu);
        int stale = 0;
        msc_err err;
        if (store_renew_leases(w->cfg.st, w->name, mscd_now(),
                               w->cfg.lease_s, &stale, &err))
            mscd_log(NULL, "worker: leases not renewed: %s", err.msg);
        pthread_mutex_lock(&w->mu);
        if (stale && w->nbatch &&
            atomic_load(&w->interrupt) == INT_NONE)
            atomic_store(&w->interrupt, INT_CANCEL);
        if (!w->stopping)
            wait_s(&w->rcv, &w->mu, every);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

int worker_start(const scheduler_config *cfg, worker **out, msc_err *err)
{
    worker *w = calloc(1, sizeof *w);
    if (!w)
        return msc_fail(err, MSC_ENOMEM, "no memory for the worker");
    w->cfg = *cfg;
    snprintf(w->data_dir, sizeof w->data_dir, "%s", cfg->data_dir);
    w->cfg.data_dir = w->data_dir;
    if (cfg->worker_name && cfg->worker_name[0]) {
        snprintf(w->name, sizeof w->name, "%s", cfg->worker_name);
    } else {
        char host[64] = "localhost";
        gethostname(host, sizeof host - 1);
        host[sizeof host - 1] = 0;
        snprintf(w->name, sizeof w->name, "%s:%d", host, (int)getpid());
    }
    w->cfg.worker_name = w->name;
    if (w->cfg.lease_s < 1)
        w->cfg.lease_s = 1;
    w->env = (jobrun_env){.st = cfg->st, .ca = cfg->ca,
                          .data_dir = w->data_dir, .workers = cfg->workers,
                          .max_vertices = cfg->max_vertices,
                          .interrupt = &w->interrupt};
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->cv, NULL);
    pthread_cond_init(&w->rcv, NULL);
    if (pthread_create(&w->renewer, NULL, renew_main, w) == 0)
        w->renewer_started = 1;
    if (!w->renewer_started ||
        pthread_create(&w->thread, NULL, worker_main, w)) {
        if (w->renewer_started) {
            worker_stop(w);
        }
        pthread_mutex_destroy(&w->mu);
        pthread_cond_destroy(&w->cv);
        pthread_cond_destroy(&w->rcv);
        free(w);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the worker "
                        "threads");
    }
    mscd_log(NULL, "cluster worker %s: up to %d tasks at once, %d s leases",
             w->name, cfg->workers, w->cfg.lease_s);
    *out = w;
    return MSC_OK;
}

void worker_notify(worker *w)
{
    pthread_mutex_lock(&w->mu);
    w->wake = 1;
    pthread_cond_signal(&w->cv);
    pthread_mutex_unlock(&w->mu);
}

int worker_cancel(worker *w, const char *id, msc_err *err)
{
    int changed = 0;
    int rc = store_cancel_queued(w->cfg.st, id, mscd_now(), &changed, err);
    if (!rc && !changed)
        rc = store_fail_job(w->cfg.st, id, JOB_CANCELLED, JOB_ERROR_CANCELLED,
                            "cancelled while running, by a client request",
                            mscd_now(), &changed, err);
    if (rc || !changed)
        return rc;
    pthread_mutex_lock(&w->mu);
    for (int i = 0; i < w->nbatch; i++)
        if (!strcmp(w->batch[i].job, id))
            atomic_store(&w->interrupt, INT_CANCEL);
    pthread_mutex_unlock(&w->mu);
    mscd_log(id, "cancel requested");
    return MSC_OK;
}

/* The claiming thread first, then the renewer: the batch's tasks are
 * given back by the first, so nothing is left to renew. */
void worker_stop(worker *w)
{
    pthread_mutex_lock(&w->mu);
    int was = w->stopping;
    w->stopping = 1;
    atomic_store(&w->interrupt, INT_SHUTDOWN);
    pthread_cond_broadcast(&w->cv);
    pthread_mutex_unlock(&w->mu);
    if (was)
        return;
    if (w->thread)
        pthread_join(w->thread, NULL);
    pthread_mutex_lock(&w->mu);
    pthread_cond_broadcast(&w->rcv);
    pthread_mutex_unlock(&w->mu);
    if (w->renewer_started)
        pthread_join(w->renewer, NULL);
}

void worker_free(worker *w)
{
    if (!w)
        return;
    worker_stop(w);
    pthread_mutex_destroy(&w->mu);
    pthread_cond_destroy(&w->cv);
    pthread_cond_destroy(&w->rcv);
    free(w);
}
