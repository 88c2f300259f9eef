/* Stage 3: choosing one candidate per consecutive pair (Sec. 5).
 *
 *  dp          Fig. 3, Eqs. 4-6: R paths kept, each with its composed
 *              extremity maps, extended one shape at a time.
 *  sequential  the minimum-D candidate of each consecutive pair, composed.
 *  exhaustive  the exact minimum of Eq. 1 over all paths, branch and bound.
 *
 * dp and exhaustive price a pair (k, l) by Eq. 3: a consecutive pair by its
 * candidate's D, any other pair by D_iso of the dense map that the Sec. 4.2
 * matching gives for the composed extremity map; dp can also price by D_iso
 * of the composed dense map (the paper's Sec. 6 count). Whatever the
 * pricing, a result reports D_iso of the maps it returns (result.h).
 */
#ifndef MSC_PATH_H
#define MSC_PATH_H

#include "error.h"
#include "graph.h"
#include "profile.h"
#include "progress.h"
#include "result.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum msc_method {
    MSC_METHOD_DP = 0,
    MSC_METHOD_SEQUENTIAL = 1,
    MSC_METHOD_EXHAUSTIVE = 2,
    MSC_METHOD_SYNC = 3 /* not a path: direct pairwise maps, synchronized
                           (method_sync.h) */
} msc_method;

/* "dp", "sequential", "exhaustive", "sync": a static string ("unknown" for
 * others); msc_method_parse reads the same names. */
const char *msc_method_name(msc_method m);
int msc_method_parse(const char *name, msc_method *out); /* 0 ok, -1 unknown */

/* The path of method (dp, sequential or exhaustive) into choice (M-1
 * entries). P: M profiles; G: M-1 pair graphs, G[m] between shapes m and
 * m+1 (M >= 2). composed_pricing: dp prices induced maps by D_iso of the
 * composed dense maps (the paper's count, path_dp_composed.h) instead of
 * Eq. 3's fresh matching. nthreads >= 1; the choice is identical for any
 * nthreads. */
int msc_path_choose(msc_method method, int composed_pricing,
                    const msc_profile *const *P, const msc_pair_graph *G,
                    int M, int nthreads, const msc_progress *prog,
                    int *choice, msc_err *err);

/* msc_path_choose with Eq. 3 pricing, then msc_result_from_path: composed
 * maps, scored. */
int msc_path_solve(msc_method method, const msc_profile *const *P,
                   const msc_pair_graph *G, int M, int nthreads,
                   const msc_progress *prog, msc_result *out, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
