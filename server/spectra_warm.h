/* The spectra warmer: after a job is done, one thread computes the spectra
 * (server/spectra.h) of its shapes that are not kept yet, and their sample
 * distance fields (server/fields.h) where the job did not keep them (its
 * profiles came from the cache, the fields did not), so that the first
 * per-vertex map a user fetches does not wait for them (together they are
 * most of a first map's time). A fetch that needs one the warmer is computing waits for
 * it rather than computing it twice. It runs at the
 * daemon's priority: a lower one made such a fetch wait for the warmer's
 * slowed computation under load. One thread, so it
 * takes at most one core from the next job. */
#ifndef MSCD_SPECTRA_WARM_H
#define MSCD_SPECTRA_WARM_H

#include "msc/error.h"

struct mscd_server;
typedef struct spectra_warmer spectra_warmer;

int spectra_warmer_start(struct mscd_server *srv, spectra_warmer **out,
                         msc_err *err);
/* Job id ended: warm its shapes if it is done. Never blocks for long;
 * when many jobs wait, the oldest is dropped (its maps compute their own
 * spectra and fields). */
void spectra_warmer_add(spectra_warmer *w, const char *job);
/* Ends the thread (after the shape it is warming) and frees w. */
void spectra_warmer_free(spectra_warmer *w);

#endif
