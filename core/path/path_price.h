/* The price of an induced map (Eq. 3), memoized: for shapes k < l and an
 * extremity map psi_kl (a bijection of the N extremities, k -> l), D(psi_kl)
 * is D_iso of the dense map that the Sec. 4.2 matching gives for psi_kl
 * (msc_dense_map). Stage 3 prices every pair of a path this way (Eq. 1).
 *
 * A price is a pure function of (k, l, psi_kl), so remembering it changes no
 * result; it only saves the matching (O(N-hat^2 N) costs plus an O(N-hat^3)
 * assignment) when a map comes back, which it does all the time: many paths
 * share their sub-paths, and the maps between two shapes are products of
 * only R candidates per step. Each pair has its own table, allocated on first
 * use, keyed by the map's rank among the N! bijections, so memory is bounded
 * by the distinct maps actually priced (16 bytes each, in tables at most
 * half full) whatever M is. Not part of the public API. */
#ifndef MSC_PATH_PRICE_H
#define MSC_PATH_PRICE_H

#include "msc/error.h"
#include "msc/profile.h"

typedef struct msc_prices msc_prices;

/* Memo for the M profiles P (not copied; they must outlive it), which
 * msc_path_check has accepted. */
int msc_prices_new(const msc_profile *const *P, int M, msc_prices **out,
                   msc_err *err);
void msc_prices_free(msc_prices *pm);

/* D(psi_kl) for perm (P[0]->n_ext ints, a bijection, extremity i of k ->
 * extremity perm[i] of l), 0 <= k < l < M: remembered, or computed by
 * msc_dense_map and remembered. Safe to call from several threads at once
 * (two threads may both compute a missing price; they get the same value). */
int msc_prices_get(msc_prices *pm, int k, int l, const int *perm, double *D,
                   msc_err *err);

/* Batch use, from one thread while no other uses pm: msc_prices_want queues
 * perm for pricing unless it is known or queued already; msc_prices_settle
 * then computes everything queued on nthreads threads (each price on its
 * own, so the memo's contents do not depend on nthreads) and remembers it. */
int msc_prices_want(msc_prices *pm, int k, int l, const int *perm,
                    msc_err *err);
int msc_prices_settle(msc_prices *pm, int nthreads, msc_err *err);

/* Dense matchings solved since msc_prices_new (prices computed, each map
 * once unless two threads raced on it); for benchmarks. */
long msc_prices_matchings(msc_prices *pm);

#endif
