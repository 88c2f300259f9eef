/* Consistent maps from direct pairwise maps, synchronized (sync.h): the
 * multi-shape method beyond the paper (--method sync), and the last step of
 * the refined variant of the path methods.
 *
 * Pairs. All M(M-1)/2 pairs when M <= MSC_SYNC_ALL_PAIRS_UP_TO; beyond, the
 * M-1 chain links (m, m+1) plus, for each shape, its MSC_SYNC_NEIGHBOURS
 * nearest shapes by a cheap isometry-invariant descriptor (the histogram of
 * its normalized sample geodesics), so the work grows as M, not M^2, and
 * the pair graph stays connected. */
#ifndef MSC_METHOD_SYNC_H
#define MSC_METHOD_SYNC_H

#include "msc/dense.h"
#include "msc/error.h"
#include "msc/fold_judge.h"
#include "msc/graph.h"
#include "msc/profile.h"
#include "msc/progress.h"
#include "msc/result.h"

#define MSC_SYNC_ALL_PAIRS_UP_TO 16
#define MSC_SYNC_NEIGHBOURS 10

/* The pairs (k[i], l[i]), k < l, in pair order (result.h); *k and *l are
 * malloc'ed (free both). P: M profiles. */
int msc_sync_pair_set(const msc_profile *const *P, int M, int **k, int **l,
                      int *n, msc_err *err);

/* --method sync, after stage 2: pair i is (k[i], l[i]) of
 * msc_sync_pair_set with its graph G[i] (msc_graph_pair: the top R
 * extremity maps densely matched, the orientation-reversing ones dropped;
 * any graph holding the least-D candidate will do; with a judge, its
 * MSC_JUDGE_CANDIDATES leading ones). Each pair's least-D candidate, or
 * with J (M judge shapes, or NULL) the one its fold judge prefers among
 * the leading ones, improved through two-hop ways round, then the dense
 * maps and the extremity maps synchronized, and out (choice NULL) filled
 * and scored (msc_result_score). */
int msc_sync_from_graphs(const msc_profile *const *P, int M,
                         const int *k, const int *l, int npairs,
                         const msc_pair_graph *G, const msc_dense_opts *opt,
                         const msc_judge_shape *J, int nthreads,
                         const msc_progress *prog, msc_result *out,
                         msc_err *err);

/* The refined variant's output of a path method: out holds composed maps
 * (msc_result_compose). Each pair of msc_sync_pair_set has its composed
 * dense map refined with opt (msc_dense_refine); the refined maps are then
 * synchronized into out->dense. out->ext (compositions, consistent already)
 * is kept. Scores are left to the caller. */
int msc_sync_refine_result(const msc_profile *const *P, int M,
                           const msc_dense_opts *opt, int nthreads,
                           const msc_progress *prog, msc_result *out,
                           msc_err *err);

#endif
