/* The store's lifecycle: deleting a finished job with its files, expiring
 * finished jobs older than --keep-days, keeping the store under
 * --max-store-bytes (oldest finished jobs first), and collecting what no
 * remaining job refers to: meshes, cached profiles, results, kept vertex
 * maps, the spectra of meshes that are gone and the sample fields of
 * profiles no job uses (or of another version). Queued and running jobs are never deleted, and nothing they
 * refer to is collected; nothing younger than --gc-grace is either (a mesh
 * uploaded for a submit that has not come yet, a job just finished).
 * One thread, woken after a delete, after each job, and every
 * GC_INTERVAL_S. */
#ifndef MSCD_GC_H
#define MSCD_GC_H

#include <pthread.h>

#include "msc/error.h"
#include "db/store.h"
#include "vertexmaps/vertexmaps.h"

typedef struct gc gc;

/* What the collector needs of the daemon; it outlives the collector. */
typedef struct gc_env {
    store *st;
    const vmap_env *vmaps;     /* the data directory, --vertex-basis */
    int keep_days;             /* --keep-days; 0: none */
    long long max_store_bytes; /* --max-store-bytes; 0: no limit */
    int gc_grace_s;            /* --gc-grace */
} gc_env;

/* The store's bytes by kind (what `stats` reports). */
enum gc_kind { GC_MESHES, GC_PROFILES, GC_RESULTS, GC_VERTEX_MAPS,
               GC_SPECTRA, GC_FIELDS, GC_KINDS };
typedef struct gc_usage {
    long long bytes[GC_KINDS];
    long long files[GC_KINDS];
} gc_usage;

/* The thread is started by gc_start and runs one pass at once. */
int gc_start(const gc_env *env, gc **out, msc_err *err);
/* Look again soon (a job was deleted or ended). Never blocks for long. */
void gc_wake(gc *g);
/* Ends the thread (after its current pass) and frees g. */
void gc_free(gc *g);

/* put_mesh holds this (shared) from writing a blob to recording it, and
 * the collector (exclusive) from dropping a mesh's row to unlinking its
 * blob, so a re-upload racing a collection never loses its new blob. */
void gc_uploads_lock(gc *g);
void gc_uploads_unlock(gc *g);

/* Removes a final (DONE, FAILED, CANCELLED) job: its record first (a
 * crash after that leaves only files nothing refers to, which the next
 * pass collects), then its result and kept vertex maps. *changed = 0 when
 * the job is unknown or not final. *maps: vertex maps removed (may be
 * NULL). Meshes and profiles go at the next pass, if unused. */
int gc_delete_job(const gc_env *env, const char *id, int *changed,
                  int *maps, msc_err *err);

/* Walks the areas (O(files)). */
void gc_usage_scan(const char *data_dir, gc_usage *u);

#endif
