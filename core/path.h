/* Stage 3: choosing one candidate per consecutive pair (Sec. 5).
 *
 *  dp          Fig. 3, Eqs. 4-6: R paths kept, each with its composed
 *              extremity maps, extended one shape at a time.
 *  sequential  the minimum-D candidate of each consecutive pair, composed.
 *  exhaustive  the exact minimum of Eq. 1 over all paths, branch and bound.
 *
 * All three price a pair (k, l) the way the paper does (Eqs. 1, 3): a
 * consecutive pair by its candidate's D, any other pair by D_iso of the dense
 * map that the Sec. 4.2 matching gives for the composed extremity map (see
 * result.h). The output maps are compositions of the chosen path's maps.
 */
#ifndef MSC_PATH_H
#define MSC_PATH_H

#include "error.h"
#include "graph.h"
#include "profile.h"
#include "progress.h"
#include "result.h"

typedef enum msc_method {
    MSC_METHOD_DP = 0,
    MSC_METHOD_SEQUENTIAL = 1,
    MSC_METHOD_EXHAUSTIVE = 2
} msc_method;

const char *msc_method_name(msc_method m);
int msc_method_parse(const char *name, msc_method *out); /* 0 ok, -1 unknown */

/* P: M profiles; G: M-1 pair graphs, G[m] between shapes m and m+1 (M >= 2).
 * nthreads >= 1; the result is identical for any nthreads. */
int msc_path_solve(msc_method method, const msc_profile *const *P,
                   const msc_pair_graph *G, int M, int nthreads,
                   const msc_progress *prog, msc_result *out, msc_err *err);

#endif
