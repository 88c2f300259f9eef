/* The daemon's shared state, handed to every connection and handler. Each
 * part owns its own locking; this struct only ties them together. */
#ifndef MSCD_H
#define MSCD_H

#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>

#include "net/auth.h"
#include "net/budget.h"
#include "datadir/cache.h"
#include "daemon/config.h"
#include "datadir/gc.h"
#include "sandbox/meshcheck.h"
#include "jobs/scheduler.h"
#include "vertexmaps/spectra_warm.h"
#include "db/store.h"
#include "version.h"

#define MSCD_VERSION MSC_VERSION

typedef struct mscd_server {
    mscd_config cfg;    /* workers resolved (never 0) */
    auth_tokens *tokens; /* NULL: no token required, everybody "default" */
    store *st;
    cache *ca;
    meshcheck *mc;
    scheduler *sch;
    gc *gc;
    spectra_warmer *warm;
    vmap_env vmaps;     /* what per-vertex maps and the warmer are given */
    gc_env gc_env;      /* what the collector is given */
    double started_at;  /* Unix seconds */
    atomic_int stopping; /* set at SIGTERM: no new uploads or jobs */

    /* Open connections (conn.c): their sockets, so shutdown can wake them. */
    pthread_mutex_t conn_mu;
    pthread_cond_t conn_cv;
    int nconn;
    int conn_cap;
    int *conn_fds; /* conn_cap slots, -1 when free */
    unsigned char *conn_state; /* conn_cap: enum in conn.c (hello said...) */
    double *conn_since;        /* conn_cap: mscd_mono() at accept */
    unsigned long long conn_evicted; /* closed to make room, since start */
    budget frames;  /* memory of request frames in flight (inframe.h) */
    budget answers; /* memory of large answers being built and sent */
    char spool_dir[PATH_MAX + 8]; /* DATA/tmp: large frames as they arrive */
} mscd_server;

/* srv->vmaps and srv->gc_env from its options, store and cache (once they
 * are open): the narrow contexts its components get. */
static inline void mscd_server_contexts(mscd_server *srv)
{
    const mscd_config *cfg = &srv->cfg;
    srv->vmaps = (vmap_env){.data_dir = cfg->data_dir,
                            .vertex_basis = cfg->vertex_basis,
                            .max_vertices = cfg->max_vertices, .ca = srv->ca};
    srv->gc_env = (gc_env){.st = srv->st, .vmaps = &srv->vmaps,
                           .keep_days = cfg->keep_days,
                           .max_store_bytes = cfg->max_store_bytes,
                           .gc_grace_s = cfg->gc_grace_s};
}

#endif
