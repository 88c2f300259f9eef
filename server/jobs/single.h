/* The single daemon's implementation of scheduler.h (scheduler_start picks
 * it on a store of its own): a FIFO of QUEUED jobs (the database, in
 * submission order, so the queue survives restarts), run one at a time by
 * one thread that drives a pool of `workers` threads through the three
 * stages: stage 1 across shapes (through the profile cache), stage 2
 * across pairs, stage 3. Progress goes to the database, throttled;
 * cancellation is checked between units of work. */
#ifndef MSCD_SINGLE_H
#define MSCD_SINGLE_H

#include "jobs/scheduler.h"
#include "msc/error.h"

int single_start(const scheduler_config *cfg, scheduler **out, msc_err *err);

#endif
