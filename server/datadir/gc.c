/* The garbage collector and job deletion (gc.h). A pass expires old
 * finished jobs, collects, then, while the store is over its budget,
 * deletes the oldest finished job and collects again. Costs: a collection
 * is a few queries plus one readdir and stat per file of the store, and
 * the budget loop repeats it per deleted job (O(jobs deleted x files));
 * passes are minutes apart and deletions few, so nothing smarter (bytes
 * attributed to jobs in the database) was worth its bookkeeping. */
#include "datadir/gc.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "datadir/blobs.h"
#include "datadir/cache.h"
#include "vertexmaps/fields.h"
#include "jobs/graphs.h"
#include "daemon/log.h"
#include "db/store.h"
#include "vertexmaps/spectra.h"
#include "msc/vertex_map.h"
#include "vertexmaps/vertexmaps.h"

#define GC_INTERVAL_S 600

struct gc {
    const gc_env *env;
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int wake, stopping;
    int over_logged; /* "over budget, nothing to delete" said already */
    pthread_rwlock_t uploads;
};

void gc_uploads_lock(gc *g)
{
    pthread_rwlock_rdlock(&g->uploads);
}

void gc_uploads_unlock(gc *g)
{
    pthread_rwlock_unlock(&g->uploads);
}

int gc_delete_job(const gc_env *env, const char *id, int *changed, int *maps,
                  msc_err *err)
{
    if (maps)
        *maps = 0;
    int rc = store_delete_job(env->st, id, changed, err);
    if (rc || !*changed)
        return rc;
    char path[PATH_MAX];
    msc_err ignored;
    if (!blobs_result_path(env->vmaps->data_dir, id, path, sizeof path,
                           &ignored))
        unlink(path);
    int n = vertexmaps_drop(env->vmaps, id);
    if (maps)
        *maps = n;
    return MSC_OK;
}

/* ---- usage ---- */

static const char *const AREA[GC_KINDS] = {"blobs", "profiles", "results",
                                           "vertexmaps", SPECTRA_AREA,
                                           FIELDS_AREA};
static const int SHARDED[GC_KINDS] = {1, 1, 0, 0, 1, 1};

static int add_usage(void *ctx, const char *name, const char *path,
                     const struct stat *st)
{
    (void)name;
    (void)path;
    long long *acc = ctx; /* bytes, files */
    acc[0] += (long long)st->st_size;
    acc[1]++;
    return 0;
}

void gc_usage_scan(const char *data_dir, gc_usage *u)
{
    memset(u, 0, sizeof *u);
    for (int k = 0; k < GC_KINDS; k++) {
        long long acc[2] = {0, 0};
        blobs_walk(data_dir, AREA[k], SHARDED[k], add_usage, acc);
        u->bytes[k] = acc[0];
        u->files[k] = acc[1];
    }
}

static long long usage_total(const gc_usage *u)
{
    long long t = 0;
    for (int k = 0; k < GC_KINDS; k++)
        t += u->bytes[k];
    return t;
}

/* ---- one collection ---- */

typedef struct sweep {
    const gc_env *env;
    gc *g;
    double cutoff;            /* what changed after this is left alone */
    store_job_ref *jobs;      /* by id */
    int njobs;
    char (*profiles)[CACHE_PROFILE_NAME_MAX]; /* referenced, sorted */
    char (*fields)[FIELDS_NAME_MAX];          /* of those, sorted */
    int nprofiles;
    store_mesh *meshes;       /* every row, by sha256 */
    int nmeshes;
    int removed[GC_KINDS];
    long long freed[GC_KINDS];
} sweep;

static int cmp_name(const void *a, const void *b)
{
    return strcmp(a, b);
}

static int cmp_ref(const void *key, const void *elem)
{
    return strcmp(key, ((const store_job_ref *)elem)->id);
}

static int cmp_mesh(const void *key, const void *elem)
{
    return strcmp(key, ((const store_mesh *)elem)->sha256);
}

static const store_job_ref *find_ref(const sweep *w, const char *id)
{
    return bsearch(id, w->jobs, (size_t)w->njobs, sizeof *w->jobs, cmp_ref);
}

static double mtime_s(const struct stat *st)
{
    return (double)st->st_mtim.tv_sec + st->st_mtim.tv_nsec * 1e-9;
}

static void removed(sweep *w, int kind, const char *path,
                    const struct stat *st)
{
    if (unlink(path) == 0) {
        w->removed[kind]++;
        w->freed[kind] += (long long)st->st_size;
    }
}

/* A job the snapshot does not know may have been created since: ask. */
static int job_exists_now(sweep *w, const char *id, int *state)
{
    store_job j;
    int found = 0;
    msc_err err;
    if (store_get_job(w->env->st, id, &j, &found, &err))
        return 1; /* in doubt, keep */
    *state = found ? j.state : -1;
    return found;
}

static int sweep_blob(void *ctx, const char *name, const char *path,
                      const struct stat *st)
{
    sweep *w = ctx;
    if (mtime_s(st) >= w->cutoff ||
        bsearch(name, w->meshes, (size_t)w->nmeshes, sizeof *w->meshes,
                cmp_mesh))
        return 0;
    /* A blob without a row: a crash between writing and recording, or a
     * row dropped earlier. Checked again under the uploads lock, since a
     * put_mesh writes the blob before its row. */
    pthread_rwlock_wrlock(&w->g->uploads);
    store_mesh m;
    int found = 1;
    msc_err err;
    if (!store_get_mesh(w->env->st, name, &m, &found, &err) && !found)
        removed(w, GC_MESHES, path, st);
    pthread_rwlock_unlock(&w->g->uploads);
    return 0;
}

static int sweep_profile(void *ctx, const char *name, const char *path,
                         const struct stat *st)
{
    sweep *w = ctx;
    if (mtime_s(st) < w->cutoff &&
        !bsearch(name, w->profiles, (size_t)w->nprofiles,
                 sizeof *w->profiles, cmp_name))
        removed(w, GC_PROFILES, path, st);
    return 0;
}

static int sweep_result(void *ctx, const char *name, const char *path,
                        const struct stat *st)
{
    sweep *w = ctx;
    char id[MSCD_JOB_ID_MAX];
    size_t n = strlen(name);
    if (n < 4 || n - 3 >= sizeof id || strcmp(name + n - 3, ".pb"))
        return 0; /* not a result: mscd --check reports it */
    memcpy(id, name, n - 3);
    id[n - 3] = 0;
    int state;
    if (!find_ref(w, id) && !job_exists_now(w, id, &state))
        removed(w, GC_RESULTS, path, st);
    return 0;
}

static int sweep_vertex_map(void *ctx, const char *name, const char *path,
                            const struct stat *st)
{
    sweep *w = ctx;
    char id[MSCD_JOB_ID_MAX];
    int from, to, state;
    int kind = vertexmaps_parse_name(name, w->env->vmaps->vertex_basis, id,
                                     &from, &to);
    if (kind < 0)
        return 0;
    if (kind == 1) { /* made by an older method: never served */
        removed(w, GC_VERTEX_MAPS, path, st);
        return 0;
    }
    const store_job_ref *r = find_ref(w, id);
    if (r ? r->state != JOB_DONE
          : !job_exists_now(w, id, &state) || state != JOB_DONE)
        removed(w, GC_VERTEX_MAPS, path, st);
    return 0;
}

/* A cluster job's stage-2 blocks (graphs.h) last while it is queued or
 * running: its path task removes them; those of a job that failed, was
 * cancelled or deleted, or whose path task's daemon died after the result,
 * go here. */
static int sweep_graphs(void *ctx, const char *name, const char *path,
                        const struct stat *st)
{
    sweep *w = ctx;
    char id[MSCD_JOB_ID_MAX];
    int state;
    if (graphs_parse_name(name, id, sizeof id))
        return 0;
    const store_job_ref *r = find_ref(w, id);
    if (r ? r->state >= JOB_DONE
          : !job_exists_now(w, id, &state) || state >= JOB_DONE)
        unlink(path);
    (void)st;
    return 0;
}

/* A spectrum goes with its mesh's row, or when it is not the file this
 * daemon would read (another version, or another --vertex-basis). */
static int sweep_spectrum(void *ctx, const char *name, const char *path,
                          const struct stat *st)
{
    sweep *w = ctx;
    char sha[MSC_SHA256_HEX_LEN + 1], want[SPECTRA_NAME_MAX];
    if (mtime_s(st) >= w->cutoff || strlen(name) < MSC_SHA256_HEX_LEN)
        return 0;
    memcpy(sha, name, MSC_SHA256_HEX_LEN);
    sha[MSC_SHA256_HEX_LEN] = 0;
    const store_mesh *m = bsearch(sha, w->meshes, (size_t)w->nmeshes,
                                  sizeof *w->meshes, cmp_mesh);
    if (m)
        spectra_name(sha, msc_vmap_basis(w->env->vmaps->vertex_basis,
                                         m->vertices),
                     want, sizeof want);
    if (!m || strcmp(name, want))
        removed(w, GC_SPECTRA, path, st);
    return 0;
}

/* Sample fields go with the last job of their mesh and sampling, or when
 * they are not the file this build would read (another version). */
static int sweep_fields(void *ctx, const char *name, const char *path,
                        const struct stat *st)
{
    sweep *w = ctx;
    if (mtime_s(st) < w->cutoff &&
        !bsearch(name, w->fields, (size_t)w->nprofiles, sizeof *w->fields,
                 cmp_name))
        removed(w, GC_FIELDS, path, st);
    return 0;
}

/* Rows of meshes no job uses, and their blobs. */
static void sweep_meshes(sweep *w)
{
    store_mesh *unused = NULL;
    int n = 0;
    msc_err err;
    if (store_unused_meshes(w->env->st, w->cutoff, &unused, &n, &err)) {
        mscd_log(NULL, "gc: %s", err.msg);
        return;
    }
    for (int i = 0; i < n; i++) {
        char path[PATH_MAX];
        int changed = 0;
        pthread_rwlock_wrlock(&w->g->uploads);
        if (!store_drop_unused_mesh(w->env->st, unused[i].sha256, w->cutoff,
                                    &changed, &err) && changed &&
            !blobs_path(w->env->vmaps->data_dir, "blobs", unused[i].sha256, 1,
                        path, sizeof path, &err)) {
            struct stat st;
            if (stat(path, &st) == 0)
                removed(w, GC_MESHES, path, &st);
        }
        pthread_rwlock_unlock(&w->g->uploads);
    }
    free(unused);
}

static int load_snapshot(sweep *w, msc_err *err)
{
    store_profile_key *keys = NULL;
    int nk = 0;
    int rc = store_job_refs(w->env->st, &w->jobs, &w->njobs, err);
    if (!rc)
        rc = store_all_meshes(w->env->st, &w->meshes, &w->nmeshes, err);
    if (!rc)
        rc = store_profile_keys(w->env->st, &keys, &nk, err);
    if (!rc && (!(w->profiles = malloc(((size_t)nk + 1) *
                                       sizeof *w->profiles)) ||
                !(w->fields = malloc(((size_t)nk + 1) * sizeof *w->fields))))
        rc = msc_fail(err, MSC_ENOMEM, "no memory for %d profile names", nk);
    for (int i = 0; !rc && i < nk; i++) {
        cache_profile_name(keys[i].sha256, keys[i].n_ext, keys[i].n_samples,
                           keys[i].geodesic, w->profiles[i],
                           sizeof w->profiles[i]);
        fields_name(keys[i].sha256, keys[i].n_ext, keys[i].n_samples,
                    keys[i].geodesic, w->fields[i], sizeof w->fields[i]);
    }
    if (!rc) {
        w->nprofiles = nk;
        qsort(w->profiles, (size_t)nk, sizeof *w->profiles, cmp_name);
        qsort(w->fields, (size_t)nk, sizeof *w->fields, cmp_name);
    }
    free(keys);
    return rc;
}

static void collect(gc *g, double cutoff)
{
    sweep w = {.env = g->env, .g = g, .cutoff = cutoff};
    msc_err err;
    const char *dir = g->env->vmaps->data_dir;
    sweep_meshes(&w);
    if (load_snapshot(&w, &err)) {
        mscd_log(NULL, "gc: %s", err.msg);
    } else {
        blobs_walk(dir, "blobs", 1, sweep_blob, &w);
        blobs_walk(dir, "profiles", 1, sweep_profile, &w);
        blobs_walk(dir, "results", 0, sweep_result, &w);
        blobs_walk(dir, "vertexmaps", 0, sweep_vertex_map, &w);
        blobs_walk(dir, SPECTRA_AREA, 1, sweep_spectrum, &w);
        blobs_walk(dir, FIELDS_AREA, 1, sweep_fields, &w);
        blobs_walk(dir, GRAPHS_AREA, 0, sweep_graphs, &w);
    }
    long long freed = 0;
    int any = 0;
    for (int k = 0; k < GC_KINDS; k++) {
        freed += w.freed[k];
        any += w.removed[k];
    }
    if (any)
        mscd_log(NULL, "gc: removed %d meshes, %d profiles, %d results, %d "
                 "vertex maps, %d spectra, %d sample fields that no job "
                 "uses (%lld bytes)",
                 w.removed[GC_MESHES], w.removed[GC_PROFILES],
                 w.removed[GC_RESULTS], w.removed[GC_VERTEX_MAPS],
                 w.removed[GC_SPECTRA], w.removed[GC_FIELDS], freed);
    free(w.jobs);
    free(w.meshes);
    free(w.profiles);
    free(w.fields);
}

/* ---- a pass ---- */

/* Checked between deletions, so a shutdown never waits for a long pass. */
static int stopping(gc *g)
{
    pthread_mutex_lock(&g->mu);
    int s = g->stopping;
    pthread_mutex_unlock(&g->mu);
    return s;
}

static int delete_for(gc *g, const store_job_ref *r, const char *why)
{
    int changed = 0, maps = 0;
    msc_err err;
    if (gc_delete_job(g->env, r->id, &changed, &maps, &err)) {
        mscd_log(r->id, "gc: cannot delete: %s", err.msg);
        return 0;
    }
    if (changed)
        mscd_log(r->id, "gc: deleted (%s), with its result and %d kept "
                 "vertex maps", why, maps);
    return changed;
}

static void expire(gc *g, double now, double cutoff)
{
    const gc_env *cfg = g->env;
    double before = now - (double)cfg->keep_days * 86400.0;
    if (before > cutoff)
        before = cutoff;
    store_job_ref *old = NULL;
    int n = 0;
    msc_err err;
    if (store_finished_before(g->env->st, before, INT_MAX, &old, &n, &err)) {
        mscd_log(NULL, "gc: %s", err.msg);
        return;
    }
    char why[64];
    snprintf(why, sizeof why, "finished over %d days ago, --keep-days",
             cfg->keep_days);
    for (int i = 0; i < n && !stopping(g); i++)
        delete_for(g, &old[i], why);
    free(old);
}

static void fit_budget(gc *g, double cutoff)
{
    const gc_env *cfg = g->env;
    while (!stopping(g)) {
        gc_usage u;
        gc_usage_scan(cfg->vmaps->data_dir, &u);
        long long total = usage_total(&u);
        if (total <= cfg->max_store_bytes) {
            g->over_logged = 0;
            return;
        }
        store_job_ref *oldest = NULL;
        int n = 0;
        msc_err err;
        if (store_finished_before(g->env->st, cutoff, 1, &oldest, &n, &err))
            mscd_log(NULL, "gc: %s", err.msg);
        if (n == 0) {
            if (!g->over_logged)
                mscd_log(NULL, "gc: the store holds %lld bytes, over "
                         "--max-store-bytes %lld, and no finished job older "
                         "than --gc-grace %d s is left to delete", total,
                         cfg->max_store_bytes, cfg->gc_grace_s);
            g->over_logged = 1;
            free(oldest);
            return;
        }
        char why[96];
        snprintf(why, sizeof why, "the store holds %lld bytes, over "
                 "--max-store-bytes", total);
        int gone = delete_for(g, &oldest[0], why);
        free(oldest);
        if (!gone)
            return; /* it changed under us; the next pass looks again */
        collect(g, cutoff);
    }
}

static void run_pass(gc *g)
{
    const gc_env *cfg = g->env;
    double now = mscd_now(), cutoff = now - cfg->gc_grace_s;
    if (cfg->keep_days > 0)
        expire(g, now, cutoff);
    collect(g, cutoff);
    if (cfg->max_store_bytes > 0)
        fit_budget(g, cutoff);
}

static void *gc_main(void *arg)
{
    gc *g = arg;
    pthread_mutex_lock(&g->mu);
    while (!g->stopping) {
        g->wake = 0;
        pthread_mutex_unlock(&g->mu);
        run_pass(g);
        pthread_mutex_lock(&g->mu);
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_sec += GC_INTERVAL_S;
        while (!g->wake && !g->stopping &&
               pthread_cond_timedwait(&g->cv, &g->mu, &ts) != ETIMEDOUT)
            ;
    }
    pthread_mutex_unlock(&g->mu);
    return NULL;
}

int gc_start(const gc_env *env, gc **out, msc_err *err)
{
    *out = NULL;
    gc *g = calloc(1, sizeof *g);
    if (!g)
        return msc_fail(err, MSC_ENOMEM, "no memory for the collector");
    g->env = env;
    pthread_mutex_init(&g->mu, NULL);
    pthread_cond_init(&g->cv, NULL);
    pthread_rwlock_init(&g->uploads, NULL);
    if (pthread_create(&g->thread, NULL, gc_main, g)) {
        pthread_mutex_destroy(&g->mu);
        pthread_cond_destroy(&g->cv);
        pthread_rwlock_destroy(&g->uploads);
        free(g);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the collector "
                        "thread");
    }
    *out = g;
    return MSC_OK;
}

void gc_wake(gc *g)
{
    if (!g)
        return;
    pthread_mutex_lock(&g->mu);
    g->wake = 1;
    pthread_cond_signal(&g->cv);
    pthread_mutex_unlock(&g->mu);
}

void gc_free(gc *g)
{
    if (!g)
        return;
    pthread_mutex_lock(&g->mu);
    g->stopping = 1;
    pthread_cond_signal(&g->cv);
    pthread_mutex_unlock(&g->mu);
    pthread_join(g->thread, NULL);
    pthread_mutex_destroy(&g->mu);
    pthread_cond_destroy(&g->cv);
    pthread_rwlock_destroy(&g->uploads);
    free(g);
}
