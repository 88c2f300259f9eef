/* A minimal deterministic parallel-for: threads pull indices from a shared
 * counter under one mutex. The per-index work (a shape's geodesics, a pair's
 * matchings) is milliseconds or more, so the lock is never the cost. */
#include "msc/parallel.h"

#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

typedef struct pf_state {
    int n, next, done;
    int (*fn)(void *ctx, int i, msc_err *err);
    void *ctx;
    int stage;
    const msc_progress *prog;
    int fail_index;  /* lowest failing index so far, n if none */
    msc_err fail_err;
    pthread_mutex_t mu;
} pf_state;

static void record_failure(pf_state *s, int i, const msc_err *e)
{
    if (i < s->fail_index) {
        s->fail_index = i;
        s->fail_err = *e;
    }
}

static void *pf_worker(void *arg)
{
    pf_state *s = arg;
    for (;;) {
        pthread_mutex_lock(&s->mu);
        if (s->fail_index < s->n || s->next >= s->n) {
            pthread_mutex_unlock(&s->mu);
            return NULL;
        }
        int i = s->next++;
        pthread_mutex_unlock(&s->mu);

        msc_err e = {0};
        int rc = s->fn(s->ctx, i, &e);

        pthread_mutex_lock(&s->mu);
        if (rc) {
            if (!e.code)
                e.code = rc;
            record_failure(s, i, &e);
        } else {
            s->done++;
            if (s->prog && s->prog->fn &&
                s->prog->fn(s->prog->ctx, s->stage, s->done, s->n)) {
                msc_err c;
                msc_fail(&c, MSC_ECANCELLED, "cancelled");
                record_failure(s, -1, &c);
            }
        }
        pthread_mutex_unlock(&s->mu);
    }
}

int msc_parallel_for(int n, int nthreads,
                     int (*fn)(void *ctx, int i, msc_err *err), void *ctx,
                     int stage, const msc_progress *prog, msc_err *err)
{
    if (n <= 0)
        return MSC_OK;
    pf_state s = {.n = n, .fn = fn, .ctx = ctx, .stage = stage, .prog = prog,
                  .fail_index = n};
    pthread_mutex_init(&s.mu, NULL);
    if (nthreads < 1)
        nthreads = 1;
    if (nthreads > n)
        nthreads = n;
    pthread_t *tid = calloc((size_t)nthreads, sizeof *tid);
    int started = 0;
    if (tid)
        for (; started < nthreads - 1; started++)
            if (pthread_create(&tid[started], NULL, pf_worker, &s))
                break;
    pf_worker(&s); /* the caller works too; it alone suffices if threads failed */
    for (int t = 0; t < started; t++)
        pthread_join(tid[t], NULL);
    free(tid);
    pthread_mutex_destroy(&s.mu);
    /* fail_index == -1 marks cancellation; it sorts before any real index. */
    if (s.fail_index < n) {
        if (err)
            *err = s.fail_err;
        return s.fail_err.code ? s.fail_err.code : MSC_EINTERNAL;
    }
    return MSC_OK;
}

int msc_ncpus(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (int)n;
}
