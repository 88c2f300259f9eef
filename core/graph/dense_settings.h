/* The refined variant's dense settings (orientation weights, dense.h) and
 * the choice among them: stage 2 matches every pair once per setting, each
 * candidate tagged with its setting; stage 3 runs once per setting on that
 * setting's candidates alone (the settings at once when there are threads
 * for each), and the result of least D (Eq. 1) is kept. */
#ifndef MSC_DENSE_SETTINGS_H
#define MSC_DENSE_SETTINGS_H

#include "msc/dense.h"
#include "msc/error.h"
#include "msc/graph.h"
#include "msc/pipeline.h"
#include "msc/progress.h"
#include "msc/result.h"

/* Moves the candidates of more (a graph of the same pair, as
 * msc_graph_pair gives it) to the end of g, tagged with setting s; more
 * is left zeroed. On MSC_ENOMEM both are freed. */
int msc_dense_settings_append(msc_pair_graph *g, msc_pair_graph *more, int s,
                              msc_err *err);

/* Stage 3 on one setting's graphs, on nthreads threads: view[i] holds pair
 * i's candidates of that setting (shallow: their dense maps stay with the
 * caller's graphs). Called for several settings at once, so it must only
 * read ctx; its result must not depend on nthreads. */
typedef int (*msc_setting_finish)(void *ctx, const msc_pair_graph *view,
                                  const msc_dense_opts *opt, int nthreads,
                                  const msc_progress *prog, msc_result *out,
                                  msc_err *err);

/* finish for each of v's settings on G's candidates of that setting (each
 * pair must have some), the result of least D into out (ties: the lower
 * setting). With at least as many threads as settings, and a
 * single-threaded BLAS (msc_blas_single_thread, as mscd runs), the settings
 * run at once, each on nthreads / settings threads (stage 3 is partly
 * serial: at 71 shapes, 42% of it on one thread), else one after the other
 * on all; the result is the same. Progress (serialized) counts every setting's
 * units. On failure (the lowest failing setting's) out is zeroed. */
int msc_dense_settings_finish(msc_variant v, const msc_pair_graph *G,
                              int npairs, msc_setting_finish finish,
                              void *ctx, int nthreads,
                              const msc_progress *prog, msc_result *out,
                              msc_err *err);

#endif
