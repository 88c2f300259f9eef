/* Test helper: a synthetic collection (synth.h) through stages 1 and 2,
 * for the stage-3 property tests and benchmarks. */
#ifndef MSC_SYNTH_STAGES_H
#define MSC_SYNTH_STAGES_H

#include "msc/error.h"
#include "msc/graph.h"
#include "msc/metrics.h"
#include "msc/profile.h"
#include "synth/synth.h"

typedef struct synth_stages {
    msc_synth_collection c;
    int M;
    msc_profile *prof;          /* M, with distance fields */
    const msc_profile **P;      /* M pointers into prof */
    msc_pair_graph *G;          /* M-1 */
    const msc_ground_truth *gt; /* for msc_metric_dgrd; NULL: identity */
} synth_stages;

/* Generates the collection of p, then profiles (N = the creature's number
 * of tips, n_samples dense samples, FMM geodesics, fields kept) and the
 * pair graphs keeping R candidates, on nthreads threads. On failure
 * (message in err, naming the stage) *out is empty. */
int synth_stages_run(const msc_synth_params *p, int n_samples, int R,
                     int nthreads, synth_stages *out, msc_err *err);

void synth_stages_free(synth_stages *s);

#endif
