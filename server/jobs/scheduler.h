/* The job scheduler: one interface, two implementations. On a store of
 * its own, the single daemon's (single.h: a FIFO of queued jobs, one at a
 * time on all workers); on a shared store (a cluster on PostgreSQL), a
 * cluster worker (worker.h: jobs run as tasks claimed from the database,
 * by whichever daemon is free). */
#ifndef MSCD_SCHEDULER_H
#define MSCD_SCHEDULER_H

#include "datadir/cache.h"
#include "msc/error.h"
#include "db/store.h"

typedef struct scheduler scheduler;

/* What an implementation provides; its own struct starts with a scheduler
 * (as db.h's engines start with a db). */
typedef struct scheduler_ops {
    void (*notify)(scheduler *s);
    int (*cancel)(scheduler *s, const char *id, msc_err *err);
    void (*stop)(scheduler *s);
    int (*idle)(scheduler *s);
    void (*free)(scheduler *s);
} scheduler_ops;

struct scheduler {
    const scheduler_ops *ops;
};

typedef struct scheduler_config {
    store *st;
    cache *ca;
    const char *data_dir;
    int workers;      /* >= 1 */
    int max_vertices; /* for reading stored meshes */
    int lease_s;      /* cluster: task lease */
    const char *worker_name; /* cluster: "" or NULL: HOST:PID */
    /* Called (may be NULL) on the scheduler thread after each job ends,
     * with its id, with the scheduler's lock held (a cluster's: on the
     * worker's thread after each match task, with the worker's lock held):
     * must not block (the garbage collector and the spectra warmer only
     * wake their threads). */
    void (*job_ended)(void *ctx, const char *job);
    void *job_ended_ctx;
} scheduler_config;

int scheduler_start(const scheduler_config *cfg, scheduler **out,
                    msc_err *err);

/* A job was queued: look at the queue. */
void scheduler_notify(scheduler *s);

/* Cancels a QUEUED or RUNNING job (a RUNNING one is marked CANCELLED at
 * once; its workers stop at their next check). A final job is left as it
 * is. */
int scheduler_cancel(scheduler *s, const char *id, msc_err *err);

/* Stops the scheduler: a running job is interrupted at its next check and
 * put back to QUEUED (its cached profiles are the checkpoint); returns when
 * the scheduler thread has ended. Connections still being served may go on
 * calling scheduler_notify (no effect) and scheduler_cancel (of queued jobs)
 * until scheduler_free. */
void scheduler_stop(scheduler *s);
void scheduler_free(scheduler *s);

/* 1 while the scheduler waits for work: no job runs and the queue was
 * empty when it last looked (after a job it looks before it is idle, so a
 * job queued behind another keeps it busy); a cluster's: no task runs on
 * this daemon. Background work (the spectra warmer) waits for it. */
int scheduler_idle(scheduler *s);

#endif
