/* The cluster's work queue in the store (store.h, "A cluster's work
 * queue"): the tasks of a job, claimed with SELECT ... FOR UPDATE SKIP
 * LOCKED under leases. PostgreSQL only: SQLite's daemon runs whole jobs
 * (store_claim_next). */
#include "db/store_impl.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int need_shared(store *s, msc_err *err)
{
    if (!store_is_shared(s))
        return msc_fail(err, MSC_EINTERNAL, "tasks need a shared store "
                        "(mscd --database)");
    return MSC_OK;
}

int store_graph_blocks(int M, const msc_params *p)
{
    long long pairs = msc_match_pairs_bound(M, p);
    long long nb = (pairs + STORE_GRAPH_BLOCK_PAIRS - 1) /
                   STORE_GRAPH_BLOCK_PAIRS;
    if (nb > M - 1)
        nb = M - 1;
    return nb < 1 ? 1 : (int)nb;
}

void store_graph_block_range(int npairs, int b, int nb, int *lo, int *hi)
{
    *lo = (int)((long long)npairs * b / nb);
    *hi = (int)((long long)npairs * (b + 1) / nb);
}

static int insert_task(store *s, const char *job, int idx, int kind,
                       msc_err *err)
{
    const db_arg a[] = {db_text(job), db_int(idx), db_int(kind)};
    return store_write(s, "INSERT INTO tasks(job, idx, kind) VALUES(?,?,?)",
                       a, 3, NULL, err);
}

int store_tasks_create(store *s, const char *job, const msc_params *p,
                       const store_shape *shapes, int M, msc_err *err)
{
    int rc = MSC_OK;
    /* A mesh repeated in the collection shares its first shape's profile:
     * one task for it. O(M^2) compares, nothing next to one profile. */
    for (int i = 0; !rc && i < M; i++) {
        int first = 1;
        for (int j = 0; j < i && first; j++)
            first = strcmp(shapes[i].sha256, shapes[j].sha256) != 0;
        if (first)
            rc = insert_task(s, job, i, TASK_PROFILE, err);
    }
    int nb = store_graph_blocks(M, p);
    for (int b = 0; !rc && b < nb; b++)
        rc = insert_task(s, job, M + 1 + b, TASK_GRAPH, err);
    if (!rc)
        rc = insert_task(s, job, M, TASK_MATCH, err);
    return rc;
}

int store_tasks_requeue(store *s, const char *job, msc_err *err)
{
    const db_arg a[] = {db_text(job)};
    return store_write(s, "UPDATE tasks SET state=0, leased_by=NULL,"
                       " lease_until=NULL WHERE job=?", a, 1, NULL, err);
}

/* Free tasks of live jobs, fairest first: those of the owner (token name)
 * with the fewest tasks running, so one name's big or many jobs do not
 * hold back another name's; among one owner's, those of the job with the
 * fewest running, so a 70-shape job does not hold back a 3-shape one
 * submitted after it; then by submission. A graph task only once its
 * job's profiles are all done, the path task once its graphs are too.
 * The running counts are taken once per claim (the CTEs), not once per
 * candidate row: per row they made every claim O(tasks^2), most of the
 * database's CPU in a cluster's job. The locks are taken on the task rows
 * alone (OF t) and skipped where another daemon holds one, so concurrent
 * claims never wait for each other nor take the same task. */
static const char CLAIM[] =
    "WITH running AS (SELECT b.job, COUNT(*) AS n FROM tasks b"
    "  WHERE b.state = 0 AND b.lease_until >= ?1 GROUP BY b.job),"
    " owner_running AS (SELECT o.owner, SUM(r.n) AS n FROM running r"
    "  JOIN jobs o ON o.id = r.job GROUP BY o.owner)"
    " SELECT t.job, t.idx, t.kind FROM tasks t JOIN jobs j ON j.id = t.job"
    " LEFT JOIN running r ON r.job = t.job"
    " LEFT JOIN owner_running w ON w.owner = j.owner"
    " WHERE t.state = 0 AND j.state < 2"
    " AND (t.leased_by IS NULL OR t.lease_until < ?1)"
    " AND (t.kind = 1 OR NOT EXISTS (SELECT 1 FROM tasks p"
    "  WHERE p.job = t.job AND p.state = 0"
    "  AND (p.kind = 1 OR (t.kind = 2 AND p.kind = 3))))"
    " ORDER BY COALESCE(w.n, 0), COALESCE(r.n, 0), j.seq, t.idx"
    " LIMIT ?2 FOR UPDATE OF t SKIP LOCKED";

/* Leases the claimed rows of r. */
static int lease_rows(store *s, const db_rows *r, const char *worker,
                      double now, double lease_s, store_task *out, int *n,
                      msc_err *err)
{
    int k = 0, rc = MSC_OK;
    for (int i = 0; !rc && i < r->n; i++) {
        store_task t = {0};
        snprintf(t.job, sizeof t.job, "%s", db_get_text(r, i, 0));
        t.idx = (int)db_get_int(r, i, 1);
        t.kind = (int)db_get_int(r, i, 2);
        if (t.kind != TASK_PROFILE && t.kind != TASK_MATCH &&
            t.kind != TASK_GRAPH)
            continue;
        const db_arg a[] = {db_text(worker), db_real(now + lease_s),
                            db_text(t.job), db_int(t.idx)};
        rc = store_write(s, "UPDATE tasks SET leased_by=?, lease_until=?,"
                         " claims=claims+1 WHERE job=? AND idx=?", a, 4,
                         NULL, err);
        /* The first claim starts the job: stage 1, its profile tasks. */
        const db_arg b[] = {db_real(now), db_text(t.job)};
        if (!rc && t.kind == TASK_PROFILE)
            rc = store_write(s, "UPDATE jobs SET state=1, started=?,"
                             " stage=1, done=0, total=(SELECT COUNT(*)"
                             " FROM tasks WHERE job=jobs.id AND kind=1)"
                             " WHERE id=? AND state=0", b, 2, NULL, err);
        if (!rc)
            out[k++] = t;
    }
    *n = rc ? 0 : k;
    return rc;
}

int store_claim_tasks(store *s, const char *worker, double now,
                      double lease_s, int max, store_task *out, int *n,
                      msc_err *err)
{
    *n = 0;
    int rc = need_shared(s, err);
    if (rc || max < 1)
        return rc;
    const db_arg a[] = {db_real(now), db_int(max)};
    db_rows r = {0};
    pthread_mutex_lock(&s->mu);
    rc = db_begin(s->db, err);
    if (!rc) {
        rc = db_query(s->db, CLAIM, a, 2, &r, NULL, "claim tasks", err);
        if (!rc)
            rc = lease_rows(s, &r, worker, now, lease_s, out, n, err);
        rc = db_end(s->db, rc, err);
    }
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    if (rc)
        *n = 0;
    return rc;
}

int store_renew_leases(store *s, const char *worker, const store_task *tasks,
                       int n, double now, double lease_s, int *stale,
                       msc_err *err)
{
    *stale = 0;
    int rc = need_shared(s, err);
    if (rc)
        return rc;
    const db_arg b[] = {db_text(worker)};
    db_rows r = {0};
    pthread_mutex_lock(&s->mu);
    for (int i = 0; !rc && i < n; i++) {
        const db_arg a[] = {db_real(now + lease_s), db_text(tasks[i].job),
                            db_int(tasks[i].idx), db_text(worker)};
        rc = store_write(s, "UPDATE tasks SET lease_until=? WHERE job=?"
                         " AND idx=? AND leased_by=? AND state=0", a, 4, NULL,
                         err);
    }
    if (!rc)
        rc = db_query(s->db, "SELECT COUNT(*) FROM tasks t JOIN jobs j"
                      " ON j.id = t.job WHERE t.leased_by=? AND t.state=0"
                      " AND j.state >= 2", b, 1, &r, NULL, "check leases",
                      err);
    if (!rc)
        *stale = (int)db_get_int(&r, 0, 0);
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_task_done(store *s, const store_task *t, const char *worker,
                    int hit, double seconds, double now, msc_err *err)
{
    int rc = need_shared(s, err);
    if (rc)
        return rc;
    const db_arg a[] = {db_text(worker), db_int(hit), db_real(seconds),
                        db_real(now), db_text(t->job), db_int(t->idx)};
    const db_arg b[] = {db_text(t->job)};
    pthread_mutex_lock(&s->mu);
    rc = db_begin(s->db, err);
    if (!rc)
        rc = store_write(s, "UPDATE tasks SET state=1, leased_by=NULL,"
                         " lease_until=NULL, ran_by=?, hit=?, seconds=?,"
                         " finished=? WHERE job=? AND idx=? AND state=0", a,
                         6, NULL, err);
    if (!rc && t->kind == TASK_PROFILE)
        rc = store_write(s, "UPDATE jobs SET done=(SELECT COUNT(*) FROM"
                         " tasks WHERE job=jobs.id AND kind=1 AND state=1)"
                         " WHERE id=? AND state=1 AND stage=1", b, 1, NULL,
                         err);
    if (!rc && t->kind == TASK_GRAPH)
        rc = store_write(s, "UPDATE jobs SET stage=2, done=(SELECT COUNT(*)"
                         " FROM tasks WHERE job=jobs.id AND kind=3 AND"
                         " state=1), total=(SELECT COUNT(*) FROM tasks"
                         " WHERE job=jobs.id AND kind=3)"
                         " WHERE id=? AND state=1 AND stage<=2", b, 1, NULL,
                         err);
    rc = db_end(s->db, rc, err);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int store_task_hold(store *s, const store_task *t, const char *worker,
                    double now, double lease_s, int *held, msc_err *err)
{
    *held = 0;
    int rc = need_shared(s, err);
    if (rc)
        return rc;
    const db_arg a[] = {db_real(now + lease_s), db_text(t->job),
                        db_int(t->idx), db_text(worker)};
    return store_write_locked(s, "UPDATE tasks SET lease_until=? WHERE job=?"
                              " AND idx=? AND leased_by=? AND state=0", a, 4,
                              held, err);
}

int store_task_release(store *s, const store_task *t, const char *worker,
                       msc_err *err)
{
    int rc = need_shared(s, err);
    if (rc)
        return rc;
    const db_arg a[] = {db_text(t->job), db_int(t->idx), db_text(worker)};
    return store_write_locked(s, "UPDATE tasks SET leased_by=NULL,"
                              " lease_until=NULL WHERE job=? AND idx=? AND"
                              " leased_by=? AND state=0", a, 3, NULL, err);
}

int store_task_stages(store *s, const char *job, int *hits, int *nb,
                      double *profiles_at, double *graphs_at, msc_err *err)
{
    *hits = *nb = 0;
    *profiles_at = *graphs_at = 0;
    int rc = need_shared(s, err);
    if (rc)
        return rc;
    const db_arg a[] = {db_text(job)};
    db_rows r = {0};
    pthread_mutex_lock(&s->mu);
    /* hits: shapes - profile tasks (the repeats, which cost nothing) +
     * profile tasks that were hits */
    rc = db_query(s->db, "SELECT SUM(CASE WHEN t.kind=3 THEN 1 ELSE 0 END),"
                  " COALESCE(MAX(CASE WHEN t.kind=1 THEN t.finished END), 0),"
                  " COALESCE(MAX(CASE WHEN t.kind=3 THEN t.finished END), 0),"
                  " MAX(j.shapes) - SUM(CASE WHEN t.kind=1 THEN 1 ELSE 0 END)"
                  " + SUM(CASE WHEN t.kind=1 THEN t.hit ELSE 0 END)"
                  " FROM tasks t JOIN jobs j ON j.id = t.job"
                  " WHERE t.job=?", a, 1, &r, NULL,
                  "read the job's stages", err);
    if (!rc && r.n) {
        *nb = (int)db_get_int(&r, 0, 0);
        *profiles_at = db_get_real(&r, 0, 1);
        *graphs_at = db_get_real(&r, 0, 2);
        *hits = (int)db_get_int(&r, 0, 3);
    }
    db_rows_free(&r);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

static void read_stat(const db_rows *r, int i, store_worker_stat *w)
{
    memset(w, 0, sizeof *w);
    snprintf(w->worker, sizeof w->worker, "%s", db_get_text(r, i, 0));
    w->profile_tasks = (int)db_get_int(r, i, 1);
    w->profile_hits = (int)db_get_int(r, i, 2);
    w->match_tasks = (int)db_get_int(r, i, 3);
    w->busy_s = db_get_real(r, i, 4);
    w->last_at = db_get_real(r, i, 5);
    w->graph_tasks = (int)db_get_int(r, i, 6);
}

int store_worker_stats(store *s, store_worker_stat **stats, int *n,
                       msc_err *err)
{
    *stats = NULL;
    *n = 0;
    int rc = need_shared(s, err);
    if (rc)
        return rc;
    db_rows r = {0};
    pthread_mutex_lock(&s->mu);
    rc = db_query(s->db, "SELECT ran_by,"
                  " SUM(CASE WHEN kind=1 THEN 1 ELSE 0 END),"
                  " SUM(CASE WHEN kind=1 THEN hit ELSE 0 END),"
                  " SUM(CASE WHEN kind=2 THEN 1 ELSE 0 END),"
                  " SUM(seconds), MAX(finished),"
                  " SUM(CASE WHEN kind=3 THEN 1 ELSE 0 END) FROM tasks"
                  " WHERE state=1 AND ran_by IS NOT NULL"
                  " GROUP BY ran_by ORDER BY ran_by", NULL, 0, &r, NULL,
                  "read worker stats", err);
    pthread_mutex_unlock(&s->mu);
    if (!rc && r.n) {
        *stats = calloc((size_t)r.n, sizeof **stats);
        if (!*stats)
            rc = msc_fail(err, MSC_ENOMEM, "no memory for worker stats");
        for (int i = 0; !rc && i < r.n; i++)
            read_stat(&r, i, &(*stats)[i]);
        if (!rc)
            *n = r.n;
    }
    db_rows_free(&r);
    return rc;
}
