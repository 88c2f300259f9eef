/* Map enumeration (Sec. 5.2): the top R of the n! extremity bijections by
 * D_iso (Eq. 2), exactly, by branch and bound over partial permutations.
 *
 * The R best maps seen are kept in a max-heap stored in the caller's output
 * array, ordered by (d_iso, perm lexicographically), and every complete map
 * is scored with msc_diso itself, so the result agrees bit for bit, order
 * included, with scoring all n! maps (the tests' reference,
 * tests/support/brute.c). */
#include "graph/enumerate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"

/* Bounds are computed by summing in another order than msc_diso, so they may
 * exceed the exact distortion of a completion by a few ulps; a subtree is
 * dropped only when its bound beats the R-th best by more than this relative
 * slack. The slack costs no exactness, only a little pruning. */
#define BOUND_SLACK 1e-9

typedef struct topr {
    msc_ext_map *heap; /* max-heap of the best maps so far, worst at [0] */
    int size, cap, n;
} topr;

/* Total order on maps: by d_iso, then lexicographically by perm. */
static int map_cmp(const msc_ext_map *x, const msc_ext_map *y, int n)
{
    if (x->d_iso < y->d_iso)
        return -1;
    if (x->d_iso > y->d_iso)
        return 1;
    for (int i = 0; i < n; i++)
        if (x->perm[i] != y->perm[i])
            return x->perm[i] < y->perm[i] ? -1 : 1;
    return 0;
}

static void sift_down(topr *t, int i)
{
    for (;;) {
        int l = 2 * i + 1, r = l + 1, m = i;
        if (l < t->size && map_cmp(&t->heap[l], &t->heap[m], t->n) > 0)
            m = l;
        if (r < t->size && map_cmp(&t->heap[r], &t->heap[m], t->n) > 0)
            m = r;
        if (m == i)
            return;
        msc_ext_map tmp = t->heap[i];
        t->heap[i] = t->heap[m];
        t->heap[m] = tmp;
        i = m;
    }
}

static void offer(topr *t, const msc_ext_map *m)
{
    if (t->size < t->cap) {
        int i = t->size++;
        t->heap[i] = *m;
        while (i > 0) {
            int p = (i - 1) / 2;
            if (map_cmp(&t->heap[p], &t->heap[i], t->n) >= 0)
                break;
            msc_ext_map tmp = t->heap[i];
            t->heap[i] = t->heap[p];
            t->heap[p] = tmp;
            i = p;
        }
    } else if (map_cmp(m, &t->heap[0], t->n) < 0) {
        t->heap[0] = *m;
        sift_down(t, 0);
    }
}

/* Heap sort in place: the max-heap becomes ascending. */
static void finish(topr *t)
{
    int size = t->size;
    while (t->size > 1) {
        msc_ext_map tmp = t->heap[0];
        t->heap[0] = t->heap[t->size - 1];
        t->heap[t->size - 1] = tmp;
        t->size--;
        sift_down(t, 0);
    }
    t->size = size;
}

static void score_and_offer(topr *t, const double *ga, int lda,
                            const double *gb, int ldb, const int *perm)
{
    _Static_assert(MSC_MAX_EXT == 10, "ident below lists MSC_MAX_EXT ids");
    static const int ident[MSC_MAX_EXT] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    msc_ext_map m;
    memset(&m, 0, sizeof m);
    memcpy(m.perm, perm, (size_t)t->n * sizeof *perm);
    m.d_iso = msc_diso(ga, lda, gb, ldb, ident, perm, t->n);
    offer(t, &m);
}

int msc_enumerate_count(int n, int cap)
{
    long long f = 1;
    for (int i = 2; i <= n && f < cap; i++)
        f *= i;
    return f < cap ? (int)f : cap;
}

static int check_args(const double *ga, int lda, const double *gb, int ldb,
                      int n, int R, msc_ext_map *out, int *nout, msc_err *err)
{
    if (!ga || !gb || !out || !nout)
        return msc_fail(err, MSC_EINPUT, "map enumeration: NULL argument");
    if (n < 1 || n > MSC_MAX_EXT)
        return msc_fail(err, MSC_EINPUT,
                        "map enumeration: %d extremities; supported are 1..%d",
                        n, MSC_MAX_EXT);
    if (lda < n || ldb < n)
        return msc_fail(err, MSC_EINPUT,
                        "map enumeration: matrix stride (%d, %d) is smaller "
                        "than the %d extremities", lda, ldb, n);
    if (R < 1)
        return msc_fail(err, MSC_EINPUT,
                        "map enumeration: R = %d maps to keep; need R >= 1", R);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            if (!isfinite(ga[(size_t)i * lda + j]) ||
                !isfinite(gb[(size_t)i * ldb + j]))
                return msc_fail(err, MSC_EINPUT,
                                "map enumeration: geodesic distance between "
                                "extremities %d and %d is not finite", i, j);
    return MSC_OK;
}

static void topr_init(topr *t, msc_ext_map *out, int n, int R)
{
    t->heap = out;
    t->size = 0;
    t->n = n;
    t->cap = msc_enumerate_count(n, R);
}

/* Branch and bound. Rows (extremities of a) are assigned in order 0..n-1.
 * With rows < k assigned, the D_iso numerator (the sum over ordered pairs,
 * i.e. over unordered pairs of w below) splits into
 *   fixed:  pairs among assigned rows (known),
 *   cross:  pairs (unassigned i, assigned j), given i's column c: cross[i][c],
 *   free:   pairs among unassigned rows (>= 0).
 * The bound is fixed + sum over unassigned i of min over free columns c of
 * cross[i][c] (each row on its own, so columns may repeat: a valid bound,
 * cheap to keep up incrementally, O(n^2) per node). */
typedef struct bnb {
    const double *ga, *gb;
    int lda, ldb, n;
    topr top;
    double scale; /* numerator -> D_iso: 1 / (n (n - 1)) */
    int perm[MSC_MAX_EXT];
    /* cross[k]: the cross table with rows < k assigned */
    double cross[MSC_MAX_EXT + 1][MSC_MAX_EXT][MSC_MAX_EXT];
} bnb;

/* Both ordered terms of the pair (i, j) mapped to (c, d); the matrices need
 * not be symmetric. */
static double pair_cost(const bnb *s, int i, int j, int c, int d)
{
    return fabs(s->ga[(size_t)i * s->lda + j] - s->gb[(size_t)c * s->ldb + d]) +
           fabs(s->ga[(size_t)j * s->lda + i] - s->gb[(size_t)d * s->ldb + c]);
}

/* Fills cross[k + 1] from cross[k] for row k placed at column c, and returns
 * the bound's cross part for rows > k. */
static double extend(bnb *s, int k, int c, unsigned used)
{
    const int n = s->n;
    double lb = 0.0;
    for (int i = k + 1; i < n; i++) {
        double best = INFINITY;
        for (int d = 0; d < n; d++) {
            if (used & (1u << d))
                continue;
            double v = s->cross[k][i][d] + pair_cost(s, i, k, d, c);
            s->cross[k + 1][i][d] = v;
            if (v < best)
                best = v;
        }
        lb += best;
    }
    return lb;
}

static int pruned(const bnb *s, double bound)
{
    if (s->top.size < s->top.cap)
        return 0;
    return bound * s->scale > s->top.heap[0].d_iso * (1.0 + BOUND_SLACK);
}

static void search(bnb *s, int k, unsigned used, double fixed)
{
    const int n = s->n;
    if (k == n) {
        score_and_offer(&s->top, s->ga, s->lda, s->gb, s->ldb, s->perm);
        return;
    }
    /* Children are visited by ascending bound, so good maps fill the heap
     * early and tighten pruning; ties keep column order. */
    int cols[MSC_MAX_EXT], m = 0;
    double bound[MSC_MAX_EXT];
    for (int c = 0; c < n; c++) {
        if (used & (1u << c))
            continue;
        double b = fixed + s->cross[k][k][c] + extend(s, k, c, used | (1u << c));
        int p = m++;
        while (p > 0 && bound[p - 1] > b) {
            bound[p] = bound[p - 1];
            cols[p] = cols[p - 1];
            p--;
        }
        bound[p] = b;
        cols[p] = c;
    }
    for (int q = 0; q < m; q++) {
        if (pruned(s, bound[q]))
            return; /* the rest have larger bounds */
        int c = cols[q];
        s->perm[k] = c;
        if (m > 1)
            extend(s, k, c, used | (1u << c));
        search(s, k + 1, used | (1u << c), fixed + s->cross[k][k][c]);
    }
}

int msc_enumerate_top(const double *ga, int lda, const double *gb, int ldb,
                      int n, int R, msc_ext_map *out, int *nout, msc_err *err)
{
    int rc = check_args(ga, lda, gb, ldb, n, R, out, nout, err);
    if (rc)
        return rc;
    bnb *s = calloc(1, sizeof *s);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "map enumeration: out of memory");
    s->ga = ga;
    s->gb = gb;
    s->lda = lda;
    s->ldb = ldb;
    s->n = n;
    s->scale = n > 1 ? 1.0 / ((double)n * (n - 1)) : 0.0;
    topr_init(&s->top, out, n, R);
    search(s, 0, 0u, 0.0);
    finish(&s->top);
    *nout = s->top.size;
    free(s);
    return MSC_OK;
}
