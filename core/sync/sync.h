/* Permutation synchronization [Pachauri, Kondor & Singh, "Solving the
 * multi-way matching problem by permutation synchronization", NIPS 2013]:
 * from bijections between some pairs of M shapes of n samples each, possibly
 * contradicting one another, one bijection per shape onto a common universe,
 * so that every map derived from them is consistent (going k -> l -> m is the
 * same as k -> m).
 *
 * Convention. A pair map sends sample i of k to sample map[i] of l. Its
 * permutation matrix P_kl (n x n, rows indexed by samples of l, columns by
 * samples of k) has P_kl[map[i]][i] = 1, so P_kl carries a function on the
 * samples of k to one on the samples of l. The block matrix W (Mn x Mn,
 * block (row l, column k) for the samples of l and k) has W_lk = w P_kl,
 * W_kl = w P_kl^T, W_kk = I and zero blocks for pairs not given. If the maps
 * are consistent, W_lk = R_l^T R_k with R_k[to_ref[k n + i]][i] = 1 (paper,
 * Sec. 3: W = U U^T with U's block k equal to R_k^T), and the top n
 * eigenvectors of W span exactly the columns of U. (The solver adds a tiny
 * diagonal to W so that Lanczos can find all n copies of a repeated top
 * eigenvalue; see core/sync/sync.c.) */
#ifndef MSC_SYNC_H
#define MSC_SYNC_H

#include "msc/error.h"

typedef struct msc_sync_pair {
    int k, l;          /* shapes, 0 <= k < l < M */
    const int *map;    /* n ints, a bijection: sample i of k -> sample map[i] of l */
    double w;          /* weight > 0 (e.g. a confidence); 1 if unsure */
} msc_sync_pair;

/* Synchronizes the pair maps (paper, Sec. 4: the top n eigenvectors V of W,
 * Mn x n, block V_k n x n; each block rounded to a permutation).
 *
 * Inputs: M >= 1 shapes of n >= 1 samples; pairs: npairs pair maps, any
 * subset of the k < l as long as they connect all M shapes (a pair given
 * twice counts twice: its blocks add).
 * Output: to_ref, M*n ints. Row k is a bijection: sample i of shape k ->
 * universe point to_ref[k*n+i]. The universe is shape 0's samples (row 0 is
 * the identity); row k is the assignment maximizing the trace of
 * V_k V_0^T against it. The synchronized map k -> l is then
 * inverse(row l) o (row k) (msc_sync_map), consistent on every triple by
 * construction. If the pair maps are already consistent, they are returned
 * exactly.
 *
 * Fails with MSC_EINPUT on bad sizes, a NULL pointer, a pair with shapes out
 * of range or k >= l, a map that is not a bijection, a weight that is not
 * finite and positive, or a pair graph that leaves a shape unconnected (the
 * message names it); MSC_ELIMIT if M*n does not fit an int; MSC_EINTERNAL if
 * the eigensolver does not converge; MSC_ENOMEM. to_ref is unspecified on
 * failure.
 *
 * Deterministic: the same input gives the same output (fixed start vector
 * and diagonal, no threads of its own; with the reference BLAS that
 * deploy/install-deps.sh installs. A threaded OpenBLAS may round differently
 * from one thread count to another.) Thread-safe: concurrent calls run at
 * once and give the same bits as alone.
 *
 * Cost: M <= 2 and n == 1 are exact and need no eigensolver (M = 2: one
 * n x n assignment). Otherwise thick-restart Lanczos (lanczos.h) with
 * m = min(Mn, 2n + 20) Lanczos vectors; one product by W walks the pairs,
 * O(M n + npairs n), and W is never stored; the rest of a Lanczos step,
 * O(Mn m), dominates. Memory: Mn (m + n + 4) + 3 m^2 + 512 m + n^2
 * doubles, growing as M n^2. Times measured by tests/test_sync.c: docs/results.md, "Behind the constants". */
int msc_sync_solve(int M, int n, const msc_sync_pair *pairs, int npairs,
                   int *to_ref, msc_err *err);

/* The synchronized map k -> l from to_ref (M*n ints, as from
 * msc_sync_solve): map (n ints) sends sample i of k to sample map[i] of l.
 * Any k, l < M (k == l gives the identity). */
void msc_sync_map(const int *to_ref, int n, int k, int l, int *map);

#endif
