/* A cluster daemon's share of the work: on a shared store (PostgreSQL)
 * every mscd runs one of these instead of the single-daemon job loop. Each
 * of `workers` threads claims one task at a time (store.h, "A cluster's
 * work queue") as soon as it is free and runs it: a profile or a graph
 * task on that thread, a path task's stage 3 on `workers` threads; another
 * thread renews the leases of what it holds every third of a lease and
 * notices jobs cancelled on other daemons. The calls mirror scheduler.h's,
 * which forwards to them. */
#ifndef MSCD_WORKER_H
#define MSCD_WORKER_H

#include "msc/error.h"
#include "jobs/scheduler.h"

typedef struct worker worker;

int worker_start(const scheduler_config *cfg, worker **out, msc_err *err);
/* A job was queued here: look for tasks now (others' jobs are found by
 * polling, a few times a second). */
void worker_notify(worker *w);
/* Cancels a QUEUED or RUNNING job, wherever it runs (its tasks stop at
 * their next check: at once here, within a renewal elsewhere). */
int worker_cancel(worker *w, const char *id, msc_err *err);
/* Stops claiming; the tasks being run are interrupted and their leases
 * given up, so other daemons take them at once. Returns when the threads
 * have ended. */
void worker_stop(worker *w);
void worker_free(worker *w);
/* 1 while none of this daemon's threads runs a task. */
int worker_idle(worker *w);

#endif
