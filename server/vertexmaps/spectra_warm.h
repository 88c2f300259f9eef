/* The spectra warmer: after a job is done, one thread computes the spectra
 * (server/vertexmaps/spectra.h) of its shapes that are not kept yet, and their sample
 * distance fields (server/vertexmaps/fields.h) where the job did not keep them (its
 * profiles came from the cache, the fields did not), so that the first
 * per-vertex map a user fetches does not wait for them (together they are
 * most of a first map's time). A fetch that needs one the warmer is
 * computing waits for it rather than computing it twice. It warms only
 * while the scheduler is idle (it waits before each shape): warming on one
 * thread beside the next job made that job 1.35 times as long (20
 * humanoids of 12.5K vertices submitted right after another 20, 2 cores:
 * 3.2-3.5 s against 2.4-2.7 s), and a lab's script submits job after job. It runs at the daemon's priority: a lower one made
 * a fetch that waits for it wait for its slowed computation under load. */
#ifndef MSCD_SPECTRA_WARM_H
#define MSCD_SPECTRA_WARM_H

#include "msc/error.h"
#include "db/store.h"
#include "jobs/scheduler.h"
#include "vertexmaps/vertexmaps.h"

typedef struct spectra_warmer spectra_warmer;

/* env and st outlive the warmer. */
int spectra_warmer_start(const vmap_env *env, store *st, spectra_warmer **out,
                         msc_err *err);
/* Job id ended: warm its shapes if it is done. Never blocks for long;
 * when many jobs wait, the oldest is dropped (its maps compute their own
 * spectra and fields). */
void spectra_warmer_add(spectra_warmer *w, const char *job);
/* The scheduler whose idle time the warmer uses; until it is set, the
 * warmer waits. */
void spectra_warmer_defer_to(spectra_warmer *w, scheduler *s);
/* Ends the thread (after the shape it is warming) and frees w. */
void spectra_warmer_free(spectra_warmer *w);

#endif
