/* Dense evaluation of an extremity map (Sec. 4.2, Eq. 3): outlier cut, cost
 * matrix over the dense samples, assignment, D_iso of the dense map. */
#include "dense.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "assignment.h"
#include "distortion.h"

/* The three smallest of the multiset, ascending (n >= 3). */
static void three_smallest(const double *x, int n, double s[3])
{
    s[0] = s[1] = s[2] = INFINITY;
    for (int i = 0; i < n; i++) {
        double v = x[i];
        if (v < s[2]) {
            int p = 2;
            while (p > 0 && s[p - 1] > v) {
                s[p] = s[p - 1];
                p--;
            }
            s[p] = v;
        }
    }
}

/* Walks the sorted list by distinct values instead of sorting a copy: equal
 * neighbours differ by 0, which is never a jump, and no buffer is needed.
 * O(n * distinct values); n is the number of extremities (<= 10). */
int msc_outlier_cut(const double *indiv, int n, unsigned char *keep)
{
    for (int i = 0; i < n; i++)
        keep[i] = 1;
    if (n < 3)
        return n;
    double s[3];
    three_smallest(indiv, n, s);
    double jump = (s[1] - s[0]) + (s[2] - s[1]);
    for (double cur = s[0];;) {
        double next = INFINITY;
        for (int i = 0; i < n; i++)
            if (indiv[i] > cur && indiv[i] < next)
                next = indiv[i];
        if (next == INFINITY)
            return n; /* no significant jump */
        if (next - cur > jump) {
            int kept = 0;
            for (int i = 0; i < n; i++) {
                keep[i] = indiv[i] <= cur;
                kept += keep[i];
            }
            return kept;
        }
        cur = next;
    }
}

int msc_dense_check_profiles(const msc_profile *a, const msc_profile *b,
                             const char *what, msc_err *err)
{
    if (!a || !b || !a->geo || !b->geo)
        return msc_fail(err, MSC_EINPUT, "%s: profile or its geodesic matrix "
                        "is missing", what);
    if (a->n_ext != b->n_ext)
        return msc_fail(err, MSC_EINPUT, "%s: the shapes have %d and %d "
                        "extremities; profiles paired must share n_ext", what,
                        a->n_ext, b->n_ext);
    if (a->n_samples != b->n_samples)
        return msc_fail(err, MSC_EINPUT, "%s: the shapes have %d and %d dense "
                        "samples; profiles paired must share n_samples", what,
                        a->n_samples, b->n_samples);
    if (a->n_ext < 1 || a->n_ext > MSC_MAX_EXT || a->n_samples < a->n_ext)
        return msc_fail(err, MSC_EINPUT, "%s: n_ext = %d, n_samples = %d; need "
                        "1 <= n_ext <= %d and n_samples >= n_ext", what,
                        a->n_ext, a->n_samples, MSC_MAX_EXT);
    return MSC_OK;
}

static int check_perm(const int *perm, int n, msc_err *err)
{
    unsigned seen = 0;
    for (int i = 0; i < n; i++) {
        if (perm[i] < 0 || perm[i] >= n || (seen & (1u << perm[i])))
            return msc_fail(err, MSC_EINPUT, "dense map: the extremity map is "
                            "not a bijection of 0..%d (entry %d is %d)", n - 1,
                            i, perm[i]);
        seen |= 1u << perm[i];
    }
    return MSC_OK;
}

/* Workspace of one call, in one allocation: the cost matrix, each sample's
 * distances to the kept extremities gathered into short contiguous rows (so
 * the O(ns^2 * kept) cost loop streams), and the identity sample list. */
typedef struct dense_ws {
    double *cost; /* ns * ns */
    double *ra;   /* ns * kept: ga(sample, kept extremity c); sized for
                     kept = n_ext, the most the cut can keep */
    double *rb;   /* ns * kept: gb(sample, perm[c]) */
    int *ident;   /* ns */
} dense_ws;

static void *ws_alloc(dense_ws *w, size_t ns, size_t kept)
{
    size_t nd = ns * ns + 2 * ns * kept;
    double *p = malloc(nd * sizeof(double) + ns * sizeof(int));
    if (!p)
        return NULL;
    w->cost = p;
    w->ra = p + ns * ns;
    w->rb = w->ra + ns * kept;
    w->ident = (int *)(p + nd);
    return p;
}

int msc_dense_map(const msc_profile *a, const msc_profile *b, const int *perm,
                  int *dense, double *D, msc_err *err)
{
    int rc = msc_dense_check_profiles(a, b, "dense map", err);
    if (rc)
        return rc;
    if (!perm || !dense)
        return msc_fail(err, MSC_EINPUT, "dense map: NULL extremity map or "
                        "output");
    const int ne = a->n_ext, ns = a->n_samples;
    if ((rc = check_perm(perm, ne, err)))
        return rc;

    dense_ws w;
    void *block = ws_alloc(&w, (size_t)ns, (size_t)ne);
    if (!block)
        return msc_fail(err, MSC_ENOMEM, "dense map: out of memory for %d "
                        "samples", ns);
    for (int s = 0; s < ns; s++)
        w.ident[s] = s;

    /* Outlier cut on the individual distortions of the extremity pairs; the
     * extremity geodesics are the top-left ne x ne block. */
    double indiv[MSC_MAX_EXT];
    unsigned char keep[MSC_MAX_EXT];
    msc_diso_individual(a->geo, ns, b->geo, ns, w.ident, perm, ne, indiv);
    msc_outlier_cut(indiv, ne, keep);
    int kc[MSC_MAX_EXT], nk = 0;
    for (int c = 0; c < ne; c++)
        if (keep[c])
            kc[nk++] = c;
    for (int s = 0; s < ns; s++) {
        const double *ga = a->geo + (size_t)s * ns;
        const double *gb = b->geo + (size_t)s * ns;
        for (int k = 0; k < nk; k++) {
            w.ra[(size_t)s * nk + k] = ga[kc[k]];
            w.rb[(size_t)s * nk + k] = gb[perm[kc[k]]];
        }
    }
    /* c_ab: the inner mean of Eq. 2 for the pair (a, b) over the kept
     * extremity pairs. A dense sample is not one of those pairs, so none is
     * excluded (the first ne samples are extremities, but as dense samples
     * they are matched afresh). */
    for (int i = 0; i < ns; i++) {
        const double *ri = w.ra + (size_t)i * nk;
        double *ci = w.cost + (size_t)i * ns;
        for (int j = 0; j < ns; j++) {
            const double *rj = w.rb + (size_t)j * nk;
            double s = 0.0;
            for (int k = 0; k < nk; k++)
                s += fabs(ri[k] - rj[k]);
            ci[j] = s / nk;
        }
    }
    rc = msc_assignment_solve(w.cost, ns, dense, NULL, err);
    if (rc) {
        free(block);
        msc_err_prefix(err, "dense map");
        return rc;
    }
    double d = msc_diso(a->geo, ns, b->geo, ns, w.ident, dense, ns);
    free(block);
    if (!isfinite(d))
        return msc_fail(err, MSC_EINPUT, "dense map: D_iso is not finite; a "
                        "geodesic matrix holds a non-finite distance");
    if (D)
        *D = d;
    return MSC_OK;
}
