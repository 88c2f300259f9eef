/* A cluster daemon's share of the work: on a shared store (PostgreSQL)
 * every mscd runs one of these instead of the single-daemon job loop. Each
 * of `workers` threads claims one task at a time (store.h, "A cluster's
 * work queue") as soon as it is free and runs it: a profile or a graph
 * task on that thread, a path task's stage 3 on `workers` threads; another
 * thread renews the leases of what it holds every third of a lease and
 * notices jobs cancelled on other daemons. */
#ifndef MSCD_WORKER_H
#define MSCD_WORKER_H

#include "msc/error.h"
#include "jobs/scheduler.h"

/* The cluster's implementation of scheduler.h (scheduler_start picks it
 * on a shared store): notify looks for tasks now (others' jobs are found
 * by polling, a few times a second); cancel reaches a job wherever it runs
 * (its tasks stop at their next check: at once here, within a renewal
 * elsewhere); stop gives the leases of the tasks being run up, so other
 * daemons take them at once; idle: none of this daemon's threads runs a
 * task. */
int worker_start(const scheduler_config *cfg, scheduler **out, msc_err *err);

#endif
