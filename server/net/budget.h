/* A memory budget: one count of bytes, shared by every connection, that
 * request frames held in memory (--frame-memory) or answers being built and
 * sent (--answer-memory) draw from, so a crowd of large uploads or of
 * clients that ask and do not read cannot grow the daemon past it. */
#ifndef MSCD_BUDGET_H
#define MSCD_BUDGET_H

#include <pthread.h>
#include <stddef.h>

typedef struct budget {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    size_t limit;
    size_t used;
    int closed; /* shutting down: waiters give up */
} budget;

void budget_init(budget *b, size_t limit);
void budget_fini(budget *b);

/* Takes n bytes if they fit now. A request larger than the whole limit fits
 * only when nothing else is held, so any single frame can still proceed.
 * Returns 1 when taken. */
int budget_try(budget *b, size_t n);

/* Waits until n bytes fit (same rule), then takes them. Returns 0 when
 * taken, -1 once budget_close was called. */
int budget_wait(budget *b, size_t n);
/* budget_wait for at most seconds: -1 also when they have passed. */
int budget_wait_for(budget *b, size_t n, int seconds);

void budget_release(budget *b, size_t n);

/* Wakes every waiter for good: budget_wait fails from now on. */
void budget_close(budget *b);

/* Bytes held now (for stats and logs). */
size_t budget_used(budget *b);

#endif
