/* Internals of stage 3 shared by path.c, path_compose.c and the three solvers
 * (path_dp.c, path_sequential.c, path_exhaustive.c). Not part of the public
 * API. */
#ifndef MSC_PATH_IMPL_H
#define MSC_PATH_IMPL_H

#include "msc/error.h"
#include "msc/graph.h"
#include "msc/profile.h"
#include "msc/progress.h"
#include "msc/result.h"
#include "path/path_price.h"

/* Bound on M so that pair counts and array sizes stay far from int overflow;
 * the pairwise maps alone are M(M-1)/2 * N-hat ints. */
#define MSC_PATH_MAX_SHAPES 10000

/* Refuses what the solvers would otherwise trust: 2 <= M <=
 * MSC_PATH_MAX_SHAPES, every profile and graph present, one n_ext and
 * n_samples throughout, n >= 1 candidates per graph, every extremity map and
 * dense map a permutation, every D finite and >= 0. */
int msc_path_check(const msc_profile *const *P, const msc_pair_graph *G,
                   int M, msc_err *err);

/* ---- Pricing a path (path_compose.c) -------------------------------------
 * Every method's D is computed by these two, the same way. */

/* The composed extremity maps of the path choice (M-1 entries): ext gets
 * msc_npairs(M)*n_ext ints in the layout of msc_result.ext. */
void msc_path_compose_ext(const msc_pair_graph *G, int M, const int *choice,
                          int *ext);

/* pair_D (msc_npairs(M)) of the path choice whose composed extremity maps
 * are ext (as msc_path_compose_ext gives them): a consecutive pair costs its
 * candidate's D, any other pair its price (Eq. 3, msc_prices_get). *D gets
 * Eq. 1, the mean summed in pair order. */
int msc_path_price(const msc_pair_graph *G, int M, const int *choice,
                   const int *ext, msc_prices *pm, double *pair_D, double *D,
                   msc_err *err);

/* Copies choice (when out has room for it) and composes its maps into
 * out->ext and out->dense; out allocated by msc_result_alloc. */
void msc_result_compose(const msc_pair_graph *G, int M, const int *choice,
                        msc_result *out);

/* ---- Solvers: each writes choice (M-1 entries); inputs already checked;
 * pm: a memo for P (msc_prices_new), shared so that no map is priced twice */

/* Fig. 3, Eqs. 4-6. */
int msc_path_dp(const msc_profile *const *P, const msc_pair_graph *G, int M,
                int nthreads, const msc_progress *prog, msc_prices *pm,
                int *choice, msc_err *err);

/* The minimum-D candidate of each pair (ties: smallest index). */
void msc_path_sequential(const msc_pair_graph *G, int M, int *choice);

/* Exact minimum of Eq. 1 by branch and bound, starting from the incumbent
 * path start (M-1 entries, e.g. dp's); ties go to the lexicographically
 * smallest choice vector, so the result is the same for any nthreads.
 * lb_budget: work allowed for pricing up front every map a sub-path can
 * induce, which gives the lower bounds of the pairs (in sample pairs:
 * N-hat^2 per dense matching; MSC_EXHAUSTIVE_LB_BUDGET by default; tests vary
 * it, the result must not change). */
#define MSC_EXHAUSTIVE_LB_BUDGET 5e7
int msc_path_exhaustive(const msc_profile *const *P, const msc_pair_graph *G,
                        int M, const int *start, double lb_budget,
                        int nthreads, const msc_progress *prog,
                        msc_prices *pm, int *choice, msc_err *err);

#endif
