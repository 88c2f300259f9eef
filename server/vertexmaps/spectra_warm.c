/* The spectra warmer's thread and queue (spectra_warm.h). */
#include "vertexmaps/spectra_warm.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vertexmaps/fields.h"
#include "daemon/log.h"
#include "msc/vertex_map.h"
#include "vertexmaps/vertexmaps.h"
#include "vertexmaps/spectra.h"

/* Jobs waiting to be warmed; a burst of more drops the oldest. */
#define QUEUE 32

struct spectra_warmer {
    const vmap_env *env;
    store *st;
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    char queue[QUEUE][MSCD_JOB_ID_MAX];
    int head, count;
    int stopping;
    scheduler *sch; /* NULL until set: then the warmer waits */
};

/* How often a waiting warmer looks whether the scheduler is idle. */
#define IDLE_POLL_MS 100

/* Keeps shape sh's spectrum and sample fields (job j's sampling),
 * whichever are missing: 1 if it did, 0 if none was missing or it failed
 * (logged). */
static int warm_shape(const vmap_env *env, const store_job *j,
                      const store_shape *sh, int k)
{
    const char *dir = env->data_dir;
    msc_profile_params pp = {.n_ext = j->params.n_ext,
                             .n_samples = j->params.n_samples,
                             .geodesic = j->params.geodesic};
    const int basis = msc_vmap_basis(env->vertex_basis, sh->vertices);
    int need_spectrum = !spectra_kept(dir, sh->sha256, sh->vertices, basis);
    int need_fields = !fields_kept(dir, sh->sha256, &pp, sh->vertices);
    if (!need_spectrum && !need_fields)
        return 0;
    msc_mesh m = {0};
    msc_spectrum s = {0};
    msc_profile p = {0};
    msc_err err;
    int rc = cache_load_mesh(env->ca, sh->sha256, (msc_format)sh->format,
                             env->max_vertices, &m, &err);
    if (!rc && need_spectrum)
        rc = spectra_get(dir, sh->sha256, &m, basis, &s, &err);
    if (!rc && need_fields) {
        /* the job's profile, cached when it ran; without it a fetch
         * computes the profile with its fields */
        if (!cache_get(env->ca, j->id, sh->sha256, &pp, &p))
            rc = msc_fail(&err, MSC_EINPUT, "its profile is not cached");
        else
            rc = fields_get(dir, sh->sha256, &m, &p, &err);
    }
    if (rc)
        mscd_log(j->id, "shape %d not warmed for vertex maps: %s", k,
                 err.msg);
    msc_profile_free(&p);
    msc_spectrum_free(&s);
    msc_mesh_free(&m);
    return !rc;
}

/* Waits until the scheduler is idle; 0 if the warmer is stopping. The
 * scheduler is asked without w->mu held: its job_ended hook takes w->mu
 * under the scheduler's lock. */
static int wait_idle(spectra_warmer *w)
{
    for (;;) {
        pthread_mutex_lock(&w->mu);
        scheduler *sch = w->sch;
        int stop = w->stopping;
        pthread_mutex_unlock(&w->mu);
        if (stop)
            return 0;
        if (sch && scheduler_idle(sch))
            return 1;
        pthread_mutex_lock(&w->mu);
        if (!w->stopping) {
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            long long ns = ts.tv_nsec + IDLE_POLL_MS * 1000000LL;
            ts.tv_sec += (time_t)(ns / 1000000000);
            ts.tv_nsec = (long)(ns % 1000000000);
            pthread_cond_timedwait(&w->cv, &w->mu, &ts);
        }
        pthread_mutex_unlock(&w->mu);
    }
}

static void warm_job(spectra_warmer *w, const char *id)
{
    store_job j;
    store_shape *shapes = NULL;
    int found = 0, M = 0;
    msc_err err;
    if (store_get_job(w->st, id, &j, &found, &err) || !found ||
        j.state != JOB_DONE ||
        store_job_shapes(w->st, id, &shapes, &M, &err))
        return;
    int computed = 0;
    for (int k = 0; k < M && wait_idle(w); k++)
        computed += warm_shape(w->env, &j, &shapes[k], k);
    if (computed)
        mscd_log(id, "warmed the spectra and sample fields of %d shape(s) "
                 "for vertex maps", computed);
    free(shapes);
}

static void *warm_main(void *arg)
{
    spectra_warmer *w = arg;
    pthread_mutex_lock(&w->mu);
    for (;;) {
        while (!w->count && !w->stopping)
            pthread_cond_wait(&w->cv, &w->mu);
        if (w->stopping)
            break;
        char id[MSCD_JOB_ID_MAX];
        memcpy(id, w->queue[w->head], sizeof id);
        w->head = (w->head + 1) % QUEUE;
        w->count--;
        pthread_mutex_unlock(&w->mu);
        warm_job(w, id);
        pthread_mutex_lock(&w->mu);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

int spectra_warmer_start(const vmap_env *env, store *st, spectra_warmer **out,
                         msc_err *err)
{
    spectra_warmer *w = calloc(1, sizeof *w);
    if (!w)
        return msc_fail(err, MSC_ENOMEM, "no memory for the spectra warmer");
    w->env = env;
    w->st = st;
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->cv, NULL);
    if (pthread_create(&w->thread, NULL, warm_main, w)) {
        pthread_mutex_destroy(&w->mu);
        pthread_cond_destroy(&w->cv);
        free(w);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the spectra "
                        "warmer thread");
    }
    *out = w;
    return MSC_OK;
}

void spectra_warmer_add(spectra_warmer *w, const char *job)
{
    if (!w)
        return;
    pthread_mutex_lock(&w->mu);
    if (w->count == QUEUE) {
        w->head = (w->head + 1) % QUEUE;
        w->count--;
    }
    snprintf(w->queue[(w->head + w->count) % QUEUE], MSCD_JOB_ID_MAX, "%s",
             job);
    w->count++;
    pthread_cond_signal(&w->cv);
    pthread_mutex_unlock(&w->mu);
}

void spectra_warmer_defer_to(spectra_warmer *w, scheduler *s)
{
    if (!w)
        return;
    pthread_mutex_lock(&w->mu);
    w->sch = s;
    pthread_mutex_unlock(&w->mu);
}

void spectra_warmer_free(spectra_warmer *w)
{
    if (!w)
        return;
    pthread_mutex_lock(&w->mu);
    w->stopping = 1;
    pthread_cond_signal(&w->cv);
    pthread_mutex_unlock(&w->mu);
    pthread_join(w->thread, NULL);
    pthread_mutex_destroy(&w->mu);
    pthread_cond_destroy(&w->cv);
    free(w);
}
