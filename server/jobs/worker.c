/* A cluster worker (worker.h). Why one claim per thread: each of the
 * daemon's `workers` threads claims its next task the moment it is free,
 * so no thread waits for a batch's slowest task, and profile, graph and
 * path tasks mix freely. A path task runs stage 3 on `workers` threads of
 * its own (msc_parallel_for); the others run on the thread that claimed
 * them. Idle threads do not all poll: one looks for others' tasks a few
 * times a second, the rest sleep until a claim succeeds (there may be
 * more) or a job is submitted here. */
#include "jobs/worker.h"

#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "jobs/graphs.h"
#include "requests/job_error.h"
#include "jobs/jobrun.h"
#include "daemon/log.h"

#define MAX_THREADS 256    /* --workers' maximum */
#define POLL_S 0.25        /* idle: look for others' tasks this often */
#define RETRY_S 1.0        /* after a failed claim (database unreachable) */

enum interrupt { INT_NONE = 0, INT_CANCEL = 1, INT_SHUTDOWN = 2 };

typedef struct worker worker;

/* One claiming thread and the task it runs. */
typedef struct slot {
    struct worker *w;
    pthread_t thread;
    int started;
    int busy;             /* under mu: t is being run */
    store_task t;
    atomic_int interrupt; /* enum interrupt, for t */
    jobrun_env env;
} slot;

struct worker {
    scheduler base;      /* first: a worker is a scheduler */
    scheduler_config cfg;
    char data_dir[PATH_MAX];
    char name[MSCD_WORKER_MAX];
    pthread_t renewer;
    int renewer_started;
    pthread_mutex_t mu;
    pthread_cond_t cv;   /* wakes idle claiming threads */
    pthread_cond_t rcv;  /* wakes the renewer (to stop) */
    int wake, stopping;
    int poller;          /* an idle thread is polling the database */
    int nslots;
    slot slots[MAX_THREADS];
};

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
static void task_failed(slot *sl, int rc, const msc_err *terr)
{
    worker *w = sl->w;
    const store_task *t = &sl->t;
    msc_err err;
    int changed;
    if (rc == MSC_ECANCELLED) {
        if (store_task_release(w->cfg.st, t, w->name, &err))
            mscd_log(t->job, "cannot give task %d back: %s (it is taken "
                     "over when its lease runs out)", t->idx, err.msg);
        else if (atomic_load(&sl->interrupt) == INT_SHUTDOWN)
            mscd_log(t->job, "task %d interrupted by shutdown; given back "
                     "to the cluster", t->idx);
        return;
    }
    /* a path task also saves the result: a store failure there says so */
    int code = job_error_classify(rc, t->kind == TASK_PROFILE
                                          ? JOB_PHASE_PROFILE
                                          : JOB_PHASE_MATCH);
    mscd_log(t->job, "failed (%s): %s", job_error_name(code), terr->msg);
    if (store_fail_job(w->cfg.st, t->job, JOB_FAILED, code, terr->msg,
                       mscd_now(), &changed, &err))
        mscd_log(t->job, "cannot record the failure: %s", err.msg);
}

/* Records a finished task, trying again (jobrun_record_pause: the database
 * may be away for a while) for as long as its lease lasts: the slot stays
 * busy meanwhile, so the renewer keeps the lease. Then it is left to run
 * out, and the task runs again, here or on another daemon. */
static void task_done(slot *sl, int hit, double secs)
{
    worker *w = sl->w;
    msc_err err;
    double until = mscd_mono() + w->cfg.lease_s;
    char what[64];
    snprintf(what, sizeof what, "that task %d is done", sl->t.idx);
    int rc, tries = 0;
    while ((rc = store_task_done(w->cfg.st, &sl->t, w->name, hit, secs,
                                 mscd_now(), &err)) &&
           mscd_mono() < until &&
           jobrun_record_pause(&sl->env, sl->t.job, what, tries++, &err))
        ;
    if (rc)
        mscd_log(sl->t.job, "task %d done but not recorded: %s (it runs "
                 "again when its lease runs out)", sl->t.idx, err.msg);
    else if (tries)
        mscd_log(sl->t.job, "task %d recorded after %d tries", sl->t.idx,
                 tries + 1);
}

/* A profile task: stage 1 of one shape into the shared cache. A graph
 * task: stage 2 of a block of pairs into DATA/graphs. */
static void run_unit(slot *sl)
{
    const store_task *t = &sl->t;
    double t0 = mscd_mono();
    job_run r;
    msc_err err = {0};
    int hit = 0, b = -1, nb = 0;
    double p_at, g_at;
    int rc = jobrun_open(&r, &sl->env, t->job, &err);
    if (!rc && t->kind == TASK_PROFILE) {
        rc = jobrun_profile(&r, t->idx, &err);
        hit = !rc && r.hit[t->idx];
        if (!rc)
            mscd_log(t->job, "shape %d (%s): profile %s in %.2f s", t->idx,
                     r.shapes[t->idx].name,
                     hit ? "from the cache" : "computed", mscd_mono() - t0);
    } else if (!rc) {
        b = t->idx - r.M - 1;
        rc = store_task_stages(sl->w->cfg.st, t->job, &hit, &nb, &p_at,
                               &g_at, &err);
        hit = 0;
        if (!rc)
            rc = jobrun_graph_block(&r, b, nb, &err);
        if (!rc)
            mscd_log(t->job, "graph block %d of %d in %.2f s", b, nb,
                     mscd_mono() - t0);
    }
    jobrun_close(&r);
    if (rc)
        task_failed(sl, rc, &err);
    else
        task_done(sl, hit, mscd_mono() - t0);
}

/* The path task: every profile from the cache, the graph blocks, stage 3,
 * the result; then the blocks are removed. */
static void run_path(slot *sl)
{
    worker *w = sl->w;
    const store_task *t = &sl->t;
    double t0 = mscd_mono();
    job_run r;
    msc_err err = {0};
    msc_result res = {0};
    msc_timing tm = {0};
    int hits = 0, held = 0, nb = 0;
    double p_at = 0, g_at = 0;
    int rc = jobrun_open(&r, &sl->env, t->job, &err);
    if (!rc) {
        const msc_params *p = &r.job.params;
        mscd_log(t->job, "path: %d shapes, N=%d N-hat=%d R=%d, %s, %s, %s, "
                 "%d workers", r.M, p->n_ext, p->n_samples, p->keep,
                 msc_method_name(p->method), msc_variant_name(p->variant),
                 msc_geodesic_name(p->geodesic), w->cfg.workers);
    }
    if (!rc)
        rc = store_task_stages(w->cfg.st, t->job, &hits, &nb, &p_at, &g_at,
                               &err);
    if (!rc)
        rc = jobrun_path(&r, nb, &res, &tm, &err);
    if (!rc) {
        /* The stages' times are the cluster's: stage 1 from the job's
         * first claim to its last profile, stage 2 to its last block (and
         * any block computed here), stage 3 this task's. */
        double start = r.job.started;
        tm.profile_s = start > 0 && p_at > start ? p_at - start : 0;
        tm.graph_s += nb > 0 && g_at > p_at && p_at > 0 ? g_at - p_at : 0;
        rc = store_task_hold(w->cfg.st, t, w->name, mscd_now(),
                             w->cfg.lease_s, &held, &err);
    }
    if (!rc && !held)
        mscd_log(t->job, "lease of the path task ran out meanwhile; the "
                 "worker that took it over records the result");
    else if (!rc)
        rc = jobrun_save(&r, hits, &res, &tm, &err);
    if (!rc && held) {
        task_done(sl, 0, mscd_mono() - t0);
        graphs_remove(w->data_dir, t->job, nb);
    }
    if (rc)
        task_failed(sl, rc, &err);
    msc_result_free(&res);
    jobrun_close(&r);
}

static void *slot_main(void *arg)
{
    slot *sl = arg;
    worker *w = sl->w;
    pthread_mutex_lock(&w->mu);
    while (!w->stopping) {
        pthread_mutex_unlock(&w->mu);
        int n = 0;
        msc_err err;
        store_task got;
        int rc = store_claim_tasks(w->cfg.st, w->name, mscd_now(),
                                   w->cfg.lease_s, 1, &got, &n, &err);
        pthread_mutex_lock(&w->mu);
        if (rc) {
            mscd_log(NULL, "worker: %s; retrying in 1 s", err.msg);
            wait_s(&w->cv, &w->mu, RETRY_S);
            continue;
        }
        if (!n) {
            if (w->wake) {
                w->wake = 0;
            } else if (w->poller) {
                pthread_cond_wait(&w->cv, &w->mu);
            } else if (!w->stopping) {
                w->poller = 1;
                wait_s(&w->cv, &w->mu, POLL_S);
                w->poller = 0;
            }
            continue;
        }
        if (w->stopping) {
            store_task_release(w->cfg.st, &got, w->name, &err);
            break;
        }
        /* there may be more: let a sleeping thread look too */
        pthread_cond_signal(&w->cv);
        sl->t = got;
        sl->busy = 1;
        atomic_store(&sl->interrupt, INT_NONE);
        pthread_mutex_unlock(&w->mu);
        if (got.kind == TASK_MATCH)
            run_path(sl);
        else
            run_unit(sl);
        pthread_mutex_lock(&w->mu);
        sl->busy = 0;
        /* A job's result is recorded by its path task (a failed task adds
         * nothing to collect or warm): the hook gets the job, the warmer
         * checks it is DONE. */
        if (got.kind == TASK_MATCH && w->cfg.job_ended)
            w->cfg.job_ended(w->cfg.job_ended_ctx, got.job);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

/* Under mu: interrupts the busy slots running a task of job id. */
static void interrupt_job(worker *w, const char *id)
{
    for (int i = 0; i < w->nslots; i++)
        if (w->slots[i].busy && !strcmp(w->slots[i].t.job, id) &&
            atomic_load(&w->slots[i].interrupt) == INT_NONE)
            atomic_store(&w->slots[i].interrupt, INT_CANCEL);
}

/* Under mu, with stale tasks held: interrupts the tasks of jobs that are
 * no longer running (cancelled or failed on another daemon). */
static void interrupt_stale(worker *w)
{
    for (int i = 0; i < w->nslots; i++) {
        if (!w->slots[i].busy)
            continue;
        char id[MSCD_JOB_ID_MAX];
        snprintf(id, sizeof id, "%s", w->slots[i].t.job);
        store_job j;
        int found = 0;
        msc_err err;
        pthread_mutex_unlock(&w->mu);
        int rc = store_get_job(w->cfg.st, id, &j, &found, &err);
        pthread_mutex_lock(&w->mu);
        if (!rc && (!found || j.state >= JOB_DONE))
            interrupt_job(w, id);
    }
}

/* Renews the leases every third of a lease (at most every 5 s), and stops
 * the tasks whose job was cancelled or failed on another daemon. */
static void *renew_main(void *arg)
{
    worker *w = arg;
    double every = w->cfg.lease_s / 3.0;
    if (every > 5)
        every = 5;
    pthread_mutex_lock(&w->mu);
    while (!w->stopping) {
        pthread_mutex_unlock(&w->mu);
        int stale = 0, n = 0;
        msc_err err;
        store_task running[MAX_THREADS];
        pthread_mutex_lock(&w->mu);
        for (int i = 0; i < w->nslots; i++)
            if (w->slots[i].busy)
                running[n++] = w->slots[i].t;
        pthread_mutex_unlock(&w->mu);
        if (store_renew_leases(w->cfg.st, w->name, running, n, mscd_now(),
                               w->cfg.lease_s, &stale, &err))
            mscd_log(NULL, "worker: leases not renewed: %s", err.msg);
        pthread_mutex_lock(&w->mu);
        if (stale)
            interrupt_stale(w);
        if (!w->stopping)
            wait_s(&w->rcv, &w->mu, every);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

static const scheduler_ops WORKER_OPS;
static void worker_stop(scheduler *s);

int worker_start(const scheduler_config *cfg, scheduler **out, msc_err *err)
{
    worker *w = calloc(1, sizeof *w);
    if (!w)
        return msc_fail(err, MSC_ENOMEM, "no memory for the worker");
    w->base.ops = &WORKER_OPS;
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
    w->nslots = cfg->workers < 1 ? 1
                : cfg->workers > MAX_THREADS ? MAX_THREADS : cfg->workers;
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->cv, NULL);
    pthread_cond_init(&w->rcv, NULL);
    int ok = pthread_create(&w->renewer, NULL, renew_main, w) == 0;
    w->renewer_started = ok;
    for (int i = 0; ok && i < w->nslots; i++) {
        slot *sl = &w->slots[i];
        sl->w = w;
        /* a path task's stage 3 uses all the daemon's threads; profile and
         * graph tasks run on their own */
        sl->env = (jobrun_env){.st = cfg->st, .ca = cfg->ca,
                               .data_dir = w->data_dir,
                               .workers = cfg->workers,
                               .max_vertices = cfg->max_vertices,
                               .interrupt = &sl->interrupt};
        ok = pthread_create(&sl->thread, NULL, slot_main, sl) == 0;
        sl->started = ok;
    }
    if (!ok) {
        worker_stop(&w->base);
        pthread_mutex_destroy(&w->mu);
        pthread_cond_destroy(&w->cv);
        pthread_cond_destroy(&w->rcv);
        free(w);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the worker "
                        "threads");
    }
    mscd_log(NULL, "cluster worker %s: %d threads, each claiming its own "
             "tasks, %d s leases", w->name, w->nslots, w->cfg.lease_s);
    *out = &w->base;
    return MSC_OK;
}

static void worker_notify(scheduler *s)
{
    worker *w = (worker *)s;
    pthread_mutex_lock(&w->mu);
    w->wake = 1;
    pthread_cond_broadcast(&w->cv);
    pthread_mutex_unlock(&w->mu);
}

static int worker_cancel(scheduler *s, const char *id, msc_err *err)
{
    worker *w = (worker *)s;
    int changed = 0;
    int rc = store_cancel_queued(w->cfg.st, id, mscd_now(), &changed, err);
    if (!rc && !changed)
        rc = store_fail_job(w->cfg.st, id, JOB_CANCELLED, JOB_ERROR_CANCELLED,
                            "cancelled while running, by a client request",
                            mscd_now(), &changed, err);
    if (rc || !changed)
        return rc;
    pthread_mutex_lock(&w->mu);
    interrupt_job(w, id);
    pthread_mutex_unlock(&w->mu);
    mscd_log(id, "cancel requested");
    return MSC_OK;
}

/* The claiming threads first, then the renewer: the tasks being run are
 * given back by their threads, so nothing is left to renew. */
static void worker_stop(scheduler *s)
{
    worker *w = (worker *)s;
    pthread_mutex_lock(&w->mu);
    int was = w->stopping;
    w->stopping = 1;
    for (int i = 0; i < w->nslots; i++)
        atomic_store(&w->slots[i].interrupt, INT_SHUTDOWN);
    pthread_cond_broadcast(&w->cv);
    pthread_mutex_unlock(&w->mu);
    if (was)
        return;
    for (int i = 0; i < w->nslots; i++)
        if (w->slots[i].started)
            pthread_join(w->slots[i].thread, NULL);
    pthread_mutex_lock(&w->mu);
    pthread_cond_broadcast(&w->rcv);
    pthread_mutex_unlock(&w->mu);
    if (w->renewer_started)
        pthread_join(w->renewer, NULL);
}

static int worker_idle(scheduler *s)
{
    worker *w = (worker *)s;
    pthread_mutex_lock(&w->mu);
    int busy = 0;
    for (int i = 0; i < w->nslots; i++)
        busy |= w->slots[i].busy;
    pthread_mutex_unlock(&w->mu);
    return !busy;
}

static void worker_free(scheduler *s)
{
    worker *w = (worker *)s;
    worker_stop(s);
    pthread_mutex_destroy(&w->mu);
    pthread_cond_destroy(&w->cv);
    pthread_cond_destroy(&w->rcv);
    free(w);
}

static const scheduler_ops WORKER_OPS = {worker_notify, worker_cancel,
                                         worker_stop, worker_idle,
                                         worker_free};
