/* Shot-noise spikes: single vertices pulled far off the surface (a scanner
 * outlier, the paper's Sec. 7 shot noise). A spike is geodesically far from
 * everything, so farthest-point sampling would pick it as an extremity or a
 * sample, and its distances would set the normalizer; the sampler keeps such
 * vertices out of both (geodesics still pass through them). */
#ifndef MSC_MESH_SPIKES_H
#define MSC_MESH_SPIKES_H

#include "msc/error.h"
#include "msc/mesh.h"

/* A vertex lies farther than this many mean rim edges from the centroid of
 * its one-ring: a sharp needle, not a limb tip (a cone of that height over
 * its ring has an opening angle under 20 degrees). */
#define MSC_SPIKE_RATIO 3.0

/* spike: nv flags, 1 for a spike (see above), 0 otherwise (also for
 * unreferenced vertices). O(nf) time, O(nv) memory. */
int msc_mesh_spikes(const msc_mesh *m, unsigned char *spike, msc_err *err);

#endif
