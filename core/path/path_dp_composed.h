/* Fig. 3 with composed pricing, the paper as written (Eqs. 4-6 and the
 * Sec. 6 cost count): a pair (k, l) of a path is priced by D_iso (Eq. 2) of
 * the path's COMPOSED DENSE MAP k -> l, consecutive pairs by their
 * candidate's D. The default dp (path_dp.c) prices each induced map by Eq. 3
 * instead; this is the `--variant paper` solver. Not part of the public API.
 *
 * Why both exist: composed dense maps drift along the chain (the dense
 * samples of two shapes are not corresponding points), and paths that swap
 * symmetric limbs drift less, so this pricing can prefer flipped paths
 * (docs/results.md, "Behind the constants"). It is kept to reproduce the paper.
 *
 * Inputs, both functions: P (M profiles) and G (M-1 pair graphs, G[m]
 * between shapes m and m+1) accepted by msc_path_check (path_impl.h); only
 * NULL pointers are refused here. */
#ifndef MSC_PATH_DP_COMPOSED_H
#define MSC_PATH_DP_COMPOSED_H

#include "msc/error.h"
#include "msc/graph.h"
#include "msc/profile.h"
#include "msc/progress.h"

/* Fig. 3 (Eqs. 4-6), composed pricing. choice: M-1 ints, index into G[m]'s
 * candidates. Eq. 6 ties go to the smallest r; the final path is the kept
 * path of least msc_path_price_composed D (ties: the smallest last
 * candidate). Exact (the same choice as evaluating every term of Eq. 6) and
 * the same for any nthreads >= 1.
 *
 * prog (may be NULL) is called once per step m = 1..M-2 with (MSC_STAGE_PATH,
 * m, M-2); a nonzero return stops with MSC_ECANCELLED.
 *
 * Time: at most R^2 m D_iso evaluations of N-hat^2 at step m, O(M^2 R^2
 * N-hat^2) in all (Sec. 6), less in practice (Eq. 6 stops pricing a path once
 * it cannot win), plus R msc_path_price_composed calls for the final pick.
 * Memory: R paths x (M-1) composed dense maps x N-hat ints, twice (the step's
 * paths and the next step's), plus R x N-hat ints of scratch: for M = 71,
 * R = 16, N-hat = 300, 2.7 MB. Fails with MSC_ENOMEM, nothing leaked. */
int msc_path_dp_composed(const msc_profile *const *P, const msc_pair_graph *G,
                         int M, int nthreads, const msc_progress *prog,
                         int *choice, msc_err *err);

/* The composed-pricing D of the path choice (M-1 ints, checked against the
 * candidate counts): pair_D (msc_npairs(M) doubles, pair order of result.h)
 * gets D_iso of each pair's composed dense map k -> l (a consecutive pair:
 * its candidate's D), *D their mean, summed in pair order (Eq. 1). Shared by
 * msc_path_dp_composed's final pick and by whoever reports its result, so the
 * D reported is the D the path was chosen by. O(M^2 N-hat^2) time. */
int msc_path_price_composed(const msc_profile *const *P,
                            const msc_pair_graph *G, int M, const int *choice,
                            double *pair_D, double *D, msc_err *err);

#endif
