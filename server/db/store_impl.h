/* Inside the store (store.c, store_pg.c, store_tasks.c): the connection,
 * the lock every public call takes, and the helpers all three share. Not
 * for other callers: they see store.h. */
#ifndef MSCD_STORE_IMPL_H
#define MSCD_STORE_IMPL_H

#include <pthread.h>

#include "db/db.h"
#include "db/store.h"

struct store {
    db *db;
    pthread_mutex_t mu;
};

/* A statement that returns no rows, with the lock held by the caller;
 * *changes (may be NULL) gets the rows it changed. */
int store_write(store *s, const char *sql, const db_arg *a, size_t n,
                int *changes, msc_err *err);
/* store_write as one call of the public API: takes the lock. */
int store_write_locked(store *s, const char *sql, const db_arg *a, size_t n,
                       int *changes, msc_err *err);

/* PostgreSQL's schema, created or migrated to this build's version under
 * an advisory lock (several daemons may start at once). */
int store_pg_schema(db *d, msc_err *err);

/* In the transaction of store_create_job: the tasks of a new job. */
int store_tasks_create(store *s, const char *job, const msc_params *p,
                       const store_shape *shapes, int M, msc_err *err);
/* In the transaction of store_requeue_done: its tasks to do again. */
int store_tasks_requeue(store *s, const char *job, msc_err *err);

/* The backfill of who uploaded each mesh, for an older store (store.c). */
extern const char STORE_UPLOADS_BACKFILL[];
extern const char STORE_ODDITIES_COLUMNS[];

#endif
