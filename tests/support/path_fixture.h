/* Test helper for stage 3: collections of point-set profiles (fake_profile.h)
 * with known ground truth, and pair graphs over them, built in milliseconds
 * (no meshes, no geodesics). */
#ifndef MSC_PATH_FIXTURE_H
#define MSC_PATH_FIXTURE_H

#include "msc/graph.h"
#include "msc/profile.h"

typedef struct pfx_collection {
    int M, n_ext, n_samples;
    msc_profile *prof;    /* M */
    const msc_profile **P; /* M pointers into prof, for the core API */
    int *truth;           /* M*n_samples: sample j of shape m is point
                             truth[m*n_samples + j] of the base point set */
    msc_pair_graph *G;    /* M-1 once a pfx_graphs_* call built them */
} pfx_collection;

/* M poses of one random point set of n_samples points (the first n_ext the
 * extremities): each pose relabels the samples by a random permutation that
 * keeps the extremities among themselves, and perturbs every distance by
 * uniform noise of at most noise (pose 0 too, unless noise is 0). If asym,
 * every entry is perturbed on its own, so the matrices are not symmetric.
 * Returns 0, or -1 if out of memory. */
int pfx_make(pfx_collection *c, int M, int n_ext, int n_samples, double noise,
             int asym, unsigned long long seed);

/* The ground-truth map k -> l: map[i] (n_samples for dense, n_ext for
 * extremities when n = n_ext) is the sample of l at the base point of sample
 * i of k. */
void pfx_true_map(const pfx_collection *c, int k, int l, int n, int *map);

/* Hand-made pair graphs of R candidates each, in random order: the true map
 * and R-1 decoys, each a random extremity bijection and the true dense map
 * with a random number (0..max_swaps) of random transpositions. D and d_iso
 * by msc_diso. If dup, candidate 1 of every graph is a copy of candidate 0
 * (for tie tests). Returns 0, or -1 if out of memory. */
int pfx_graphs_random(pfx_collection *c, int R, int max_swaps, int dup,
                      unsigned long long seed);

/* msc_graph_pair on every consecutive pair. Returns its status. */
int pfx_graphs_real(pfx_collection *c, int R, msc_err *err);

void pfx_free(pfx_collection *c);

/* D_iso (Eq. 2) of the composition of the dense maps of candidates
 * choice[k..l-1], k -> l, composed by hand (what msc_result.pair_D_composed
 * holds). map (may be NULL): n_samples ints, gets the composed dense map. */
double pfx_path_pair_D(const pfx_collection *c, const int *choice, int k,
                       int l, int *map);

/* The price of pair (k, l) on the path choice (Eq. 3), by hand: the
 * candidate's D when l = k+1, else D of msc_dense_map on the composition of
 * the extremity maps of candidates choice[k..l-1]: the reference the tests
 * price paths with. perm (may be NULL): n_ext ints, gets that composition. */
double pfx_path_pair_price(const pfx_collection *c, const int *choice, int k,
                           int l, int *perm);

/* Eq. 1 with Eq. 3 prices (path_price.h) of the path choice over P and G:
 * the objective dp and exhaustive minimize (a result reports D_iso of the
 * maps it returns instead). Aborts on error. */
double pfx_eq3_D(const msc_profile *const *P, const msc_pair_graph *G, int M,
                 const int *choice);

#endif
