/* Internals of stage 3 shared by result.c, path.c, path_kernel.c and the
 * three solvers (path_dp.c, path_sequential.c, path_exhaustive.c). Not part
 * of the public API. */
#ifndef MSC_PATH_IMPL_H
#define MSC_PATH_IMPL_H

#include <stddef.h>

#include "error.h"
#include "graph.h"
#include "profile.h"
#include "progress.h"

/* Bound on M so that pair counts and array sizes stay far from int overflow;
 * the pairwise maps alone are M(M-1)/2 * N-hat ints. */
#define MSC_PATH_MAX_SHAPES 10000

/* Refuses what the solvers would otherwise trust: 2 <= M <=
 * MSC_PATH_MAX_SHAPES, every profile and graph present, one n_ext and
 * n_samples throughout, n >= 1 candidates per graph, every extremity map and
 * dense map a permutation, every D finite and >= 0. */
int msc_path_check(const msc_profile *const *P, const msc_pair_graph *G,
                   int M, msc_err *err);

/* ---- The pricing kernel (path_kernel.c) ------------------------------------
 * D_iso of a dense map between shapes a and b (Eq. 2 with the identity on
 * a's samples) is scale * sum over sample pairs of |g_a - g_b o psi|. Both
 * terms are "pulled back" into one sample indexing, packed in one order, so
 * pricing is a single contiguous L1 loop with no index lookups. With
 * symmetric geodesic matrices only the pairs s < t are packed (half the work);
 * otherwise every ordered pair s != t, so the value equals msc_diso's either
 * way. */
typedef struct msc_pack {
    int n;        /* samples */
    int sym;      /* all geodesic matrices exactly symmetric */
    size_t len;   /* packed entries: n(n-1)/2 if sym, else n(n-1) */
    double scale; /* D_iso = scale * L1 of two packed matrices */
} msc_pack;

void msc_pack_init(msc_pack *pk, const msc_profile *const *P, int M);

/* out[s,t] = g[map[s], map[t]] for the packed pairs (s, t): the geodesic
 * matrix g (n*n, row-major) seen through map (n ints, a permutation).
 * out: pk->len doubles. */
void msc_pack_pullback(const msc_pack *pk, const double *g, const int *map,
                       double *out);

/* sum |a[i] - b[i]| over pk->len entries. */
double msc_pack_l1(const msc_pack *pk, const double *a, const double *b);

/* The same reindexing as an entry map: for a matrix A in the indexing of
 * shape a and inv (n ints) taking samples of shape b to samples of a,
 * A seen from b is out[e] = A[emap[e]]. emap: pk->len ints. */
void msc_pack_entry_map(const msc_pack *pk, const int *inv, int *emap);
void msc_pack_gather(const msc_pack *pk, const double *src, const int *emap,
                     double *out);

/* inv[map[i]] = i, n entries. */
void msc_perm_invert(const int *map, int n, int *inv);

/* ---- Solvers: each writes choice (M-1 entries); inputs already checked ---- */

/* Fig. 3, Eqs. 4-6. */
int msc_path_dp(const msc_profile *const *P, const msc_pair_graph *G, int M,
                int nthreads, const msc_progress *prog, int *choice,
                msc_err *err);

/* The minimum-D candidate of each pair (ties: smallest index). */
void msc_path_sequential(const msc_pair_graph *G, int M, int *choice);

/* Exact minimum of Eq. 1 by branch and bound, starting from the incumbent
 * path start (M-1 entries, e.g. dp's); ties go to the lexicographically
 * smallest choice vector, so the result is the same for any nthreads.
 * lb_budget: kernel entries allowed for the exact short-gap lower bounds
 * (MSC_EXHAUSTIVE_LB_BUDGET; tests vary it, the result must not change). */
#define MSC_EXHAUSTIVE_LB_BUDGET 2e8
int msc_path_exhaustive(const msc_profile *const *P, const msc_pair_graph *G,
                        int M, const int *start, double lb_budget,
                        int nthreads, const msc_progress *prog, int *choice,
                        msc_err *err);

#endif
