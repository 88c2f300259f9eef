/* Maps between index sets as int arrays (map[i] = the image of i): the one
 * composition, permutation check and rank that the dense matching, the
 * path methods and the price memo share. */
#ifndef MSC_PERM_H
#define MSC_PERM_H

/* out[i] = step[from[i]], i < n: first from, then step. out may be from
 * (extended in place), not step. */
void msc_perm_compose(const int *step, const int *from, int n, int *out);

/* n if map (n entries) is a permutation of 0..n-1; else the first i whose
 * map[i] is out of range or repeats an earlier entry. seen: n bytes of
 * scratch. */
int msc_perm_first_bad(const int *map, int n, unsigned char *seen);

/* The rank of perm (n ints, a bijection of 0..n-1, n <= MSC_MAX_EXT) among
 * the n! bijections in lexicographic order (its Lehmer code): 0..n!-1; the
 * price memo's key. O(n^2). */
int msc_perm_rank(const int *perm, int n);

#endif
