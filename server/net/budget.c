/* A counting budget under one mutex. Waiters are woken by every release;
 * with at most a few waiters (frames completed on disk and waiting to be
 * read back) a broadcast costs nothing worth a queue. */
#include "net/budget.h"

#include <errno.h>
#include <time.h>

void budget_init(budget *b, size_t limit)
{
    pthread_mutex_init(&b->mu, NULL);
    pthread_cond_init(&b->cv, NULL);
    b->limit = limit;
    b->used = 0;
    b->closed = 0;
}

void budget_fini(budget *b)
{
    pthread_mutex_destroy(&b->mu);
    pthread_cond_destroy(&b->cv);
}

/* Caller holds b->mu. */
static int fits(const budget *b, size_t n)
{
    return b->used == 0 || (n <= b->limit && b->used <= b->limit - n);
}

int budget_try(budget *b, size_t n)
{
    pthread_mutex_lock(&b->mu);
    int ok = !b->closed && fits(b, n);
    if (ok)
        b->used += n;
    pthread_mutex_unlock(&b->mu);
    return ok;
}

/* Waits until n bytes fit, or the budget is closed, or until passes (NULL:
 * never), then takes them if they fit. 0 when taken, else -1. */
static int wait_until(budget *b, size_t n, const struct timespec *until)
{
    pthread_mutex_lock(&b->mu);
    int timed_out = 0;
    while (!b->closed && !fits(b, n) && !timed_out)
        timed_out = until ? pthread_cond_timedwait(&b->cv, &b->mu, until) ==
                                ETIMEDOUT
                          : pthread_cond_wait(&b->cv, &b->mu) != 0;
    int rc = b->closed || !fits(b, n) ? -1 : 0;
    if (!rc)
        b->used += n;
    pthread_mutex_unlock(&b->mu);
    return rc;
}

int budget_wait(budget *b, size_t n)
{
    return wait_until(b, n, NULL);
}

int budget_wait_for(budget *b, size_t n, int seconds)
{
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += seconds;
    return wait_until(b, n, &until);
}

void budget_release(budget *b, size_t n)
{
    pthread_mutex_lock(&b->mu);
    b->used = n <= b->used ? b->used - n : 0;
    pthread_cond_broadcast(&b->cv);
    pthread_mutex_unlock(&b->mu);
}

void budget_close(budget *b)
{
    pthread_mutex_lock(&b->mu);
    b->closed = 1;
    pthread_cond_broadcast(&b->cv);
    pthread_mutex_unlock(&b->mu);
}

size_t budget_used(budget *b)
{
    pthread_mutex_lock(&b->mu);
    size_t n = b->used;
    pthread_mutex_unlock(&b->mu);
    return n;
}
