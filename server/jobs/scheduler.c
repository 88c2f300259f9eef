/* The job scheduler's interface (scheduler.h), forwarded to the
 * implementation scheduler_start chose: the single daemon's (single.c) or
 * a cluster worker (worker.c). */
#include "jobs/scheduler.h"

#include "db/store.h"
#include "jobs/single.h"
#include "jobs/worker.h"

int scheduler_start(const scheduler_config *cfg, scheduler **out,
                    msc_err *err)
{
    *out = NULL;
    return store_is_shared(cfg->st) ? worker_start(cfg, out, err)
                                    : single_start(cfg, out, err);
}

void scheduler_notify(scheduler *s)
{
    s->ops->notify(s);
}

int scheduler_cancel(scheduler *s, const char *id, msc_err *err)
{
    return s->ops->cancel(s, id, err);
}

void scheduler_stop(scheduler *s)
{
    s->ops->stop(s);
}

int scheduler_idle(scheduler *s)
{
    return s->ops->idle(s);
}

void scheduler_free(scheduler *s)
{
    if (s)
        s->ops->free(s);
}
