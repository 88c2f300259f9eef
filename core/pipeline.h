/* The whole computation for one collection, in process: stage 1 (profiles,
 * parallel across shapes), stage 2 (pair graphs, parallel across pairs),
 * stage 3 (path). The daemon runs the same stage functions with its cache
 * in between; this is the reference it must agree with. */
#ifndef MSC_PIPELINE_H
#define MSC_PIPELINE_H

#include "error.h"
#include "geodesic.h"
#include "mesh.h"
#include "path.h"
#include "profile.h"
#include "progress.h"
#include "result.h"

typedef struct msc_params {
    int n_ext;                    /* N, default 6 */
    int n_samples;                /* N-hat, default 50 */
    int keep;                     /* R, default 16 */
    msc_method method;            /* default dp */
    msc_geodesic_method geodesic; /* default fmm */
} msc_params;

void msc_params_default(msc_params *p);
/* Checks ranges; the message names the bad parameter and its allowed range. */
int msc_params_check(const msc_params *p, int M, msc_err *err);

typedef struct msc_timing {
    double profile_s, graph_s, path_s;
} msc_timing;

/* Stage 1 for all shapes, in parallel: profiles must hold M. On failure the
 * message names the shape and nothing is left allocated. */
int msc_profile_all(const msc_mesh *meshes, int M,
                    const msc_profile_params *params, int nthreads,
                    const msc_progress *prog, msc_profile *profiles,
                    msc_err *err);

/* Stage 2 for all consecutive pairs: G must hold M-1 graphs. */
int msc_graph_all(const msc_profile *const *P, int M, int keep, int nthreads,
                  const msc_progress *prog, msc_pair_graph *G, msc_err *err);

/* meshes: M meshes. profiles: M profiles, filled (keep_fields selects whether
 * distance fields are kept). On error the message names the failing shape. */
int msc_correspond(const msc_mesh *meshes, int M, const msc_params *params,
                   int keep_fields, int nthreads, const msc_progress *prog,
                   msc_profile *profiles, msc_result *out, msc_timing *timing,
                   msc_err *err);

#endif
