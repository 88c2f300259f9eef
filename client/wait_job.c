/* Waiting for a job to end: polling its status, getting a lost connection
 * back when the daemon restarts (its jobs survive a restart, even kill -9,
 * so the wait should too), and stopping when the caller says so (Ctrl-C in
 * msc-client). */
#include "msc_client.h"

#include <stdarg.h>
#include <stdio.h>
#include <time.h>

#define DEFAULT_POLL_MS 250
/* A long poll's wait, with a daemon that holds statuses: the job's end is
 * seen within the daemon's look (20 ms) instead of up to a poll interval;
 * a stop request (Ctrl-C) waits for the answer, so not longer. */
#define LONG_POLL_MS 1000
#define BACKOFF_FIRST_MS 250
#define BACKOFF_MAX_MS 5000
/* Sleeps are cut into slices this long so a stop request is seen soon. */
#define STOP_SLICE_MS 50

static int stopped(const msc_client_wait_opts *o)
{
    return o->stop && *o->stop;
}

/* Sleeps ms milliseconds unless stopped first; returns 1 when stopped. A
 * signal cuts a slice short, which only makes the check come sooner. */
static int nap(const msc_client_wait_opts *o, int ms)
{
    while (ms > 0 && !stopped(o)) {
        int slice = ms < STOP_SLICE_MS ? ms : STOP_SLICE_MS;
        struct timespec ts = {0, slice * 1000000L};
        nanosleep(&ts, NULL);
        ms -= slice;
    }
    return stopped(o);
}

static void note(const msc_client_wait_opts *o, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static void note(const msc_client_wait_opts *o, const char *fmt, ...)
{
    char text[sizeof ((msc_client_err *)0)->msg + 128];
    if (!o->note)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    o->note(o->ctx, text);
}

static int stop_fail(const char *job_id, msc_client_err *err)
{
    return msc_client_fail(err, MSC_CLIENT_ESTOPPED,
                           "stopped waiting for job %s", job_id);
}

static int budget_s(const msc_client_wait_opts *o)
{
    return o->reconnect_s > 0 ? o->reconnect_s : MSC_CLIENT_RECONNECT_S;
}

/* After err ended the connection *c: closes it and opens another with
 * o->reconnect, backing off, until give_up (monotonic seconds). */
static int reconnect(msc_client **c, const char *job_id,
                     const msc_client_wait_opts *o, double give_up,
                     msc_client_err *err)
{
    int delay = BACKOFF_FIRST_MS, tries = 0;
    msc_client_close(*c);
    *c = NULL;
    for (;;) {
        if (nap(o, delay))
            return stop_fail(job_id, err);
        tries++;
        int rc = o->reconnect(o->ctx, c, err);
        if (!rc) {
            note(o, "reconnected (try %d); still waiting for job %s", tries,
                 job_id);
            return MSC_CLIENT_OK;
        }
        *c = NULL;
        if (!msc_client_err_is_connection(err))
            return rc;
        if (msc_client_mono_s() + delay / 1e3 >= give_up) {
            msc_client_err_prefix(err, "gave up reconnecting after %d s",
                                  budget_s(o));
            return rc;
        }
        delay = delay * 2 > BACKOFF_MAX_MS ? BACKOFF_MAX_MS : delay * 2;
    }
}

static int job_final(Msc__JobState s)
{
    return s == MSC__JOB_STATE__JOB_STATE_DONE || s == MSC__JOB_STATE__JOB_STATE_FAILED ||
           s == MSC__JOB_STATE__JOB_STATE_CANCELLED;
}

int msc_client_wait_job(msc_client **c, const char *job_id,
                        const msc_client_wait_opts *o, Msc__JobStatus **out,
                        msc_client_err *err)
{
    if (out)
        *out = NULL;
    int poll_ms = o->poll_ms > 0 ? o->poll_ms : DEFAULT_POLL_MS;
    Msc__JobStatus *st, *seen = NULL; /* seen: the last status */
    /* The end of the reconnect budget of the outage in progress, or 0. It
     * runs on until a status comes back, so a peer that takes connections
     * but never answers cannot keep the wait going. */
    double give_up = 0;
    for (;;) {
        if (stopped(o)) {
            if (seen)
                msc__job_status__free_unpacked(seen, NULL);
            return stop_fail(job_id, err);
        }
        int rc = seen && msc_client_long_polls(*c)
                     ? msc_client_status_change(*c, job_id, seen,
                                                LONG_POLL_MS, &st, err)
                     : msc_client_status(*c, job_id, &st, err);
        if (rc && o->reconnect && msc_client_err_is_connection(err)) {
            if (give_up == 0) {
                give_up = msc_client_mono_s() + budget_s(o);
                note(o, "%s; reconnecting for up to %d s (the job keeps "
                     "running on the daemon)", err->msg, budget_s(o));
            }
            if ((rc = reconnect(c, job_id, o, give_up, err)) && seen)
                msc__job_status__free_unpacked(seen, NULL);
            if (rc)
                return rc;
            continue;
        }
        /* an answer as seen: the wait ran out, or the daemon is stopping
         * (it then answers at once): poll rather than ask again at once */
        int unchanged = !rc && seen && st->state == seen->state &&
                        st->stage == seen->stage && st->done == seen->done;
        if (seen)
            msc__job_status__free_unpacked(seen, NULL);
        seen = NULL;
        if (rc)
            return rc;
        give_up = 0;
        if (o->progress)
            o->progress(o->ctx, st);
        if (job_final(st->state))
            break;
        seen = st;
        if ((unchanged || !msc_client_long_polls(*c)) && nap(o, poll_ms)) {
            msc__job_status__free_unpacked(seen, NULL);
            return stop_fail(job_id, err);
        }
    }
    int rc = MSC_CLIENT_OK;
    if (st->state == MSC__JOB_STATE__JOB_STATE_FAILED) {
        char why[400];
        char code[40];
        msc_client_sanitize(st->error ? st->error : "no reason given", why,
                            sizeof why);
        /* the code and whether resubmitting helps, for a person deciding */
        if (st->has_error_code &&
            msc_client_enum_name(&msc__job_error__descriptor, st->error_code, NULL,
                                 code, sizeof code))
            rc = msc_client_fail(err, MSC_CLIENT_EJOB, "job %s failed: %s (%s; %s)",
                                 job_id, why, code,
                                 st->has_retryable && st->retryable
                                     ? "submitting it again may succeed"
                                     : "submitting it again fails the same way");
        else
            rc = msc_client_fail(err, MSC_CLIENT_EJOB, "job %s failed: %s", job_id,
                                 why);
    } else if (st->state == MSC__JOB_STATE__JOB_STATE_CANCELLED) {
        rc = msc_client_fail(err, MSC_CLIENT_EJOB, "job %s was cancelled",
                             job_id);
    }
    if (out)
        *out = st;
    else
        msc__job_status__free_unpacked(st, NULL);
    return rc;
}

int msc_client_wait(msc_client *c, const char *job_id, int poll_ms,
                    msc_client_progress_fn fn, void *ctx,
                    Msc__JobStatus **out, msc_client_err *err)
{
    msc_client_wait_opts o = {.poll_ms = poll_ms, .progress = fn, .ctx = ctx};
    return msc_client_wait_job(&c, job_id, &o, out, err);
}
