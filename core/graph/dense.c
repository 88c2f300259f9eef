/* Dense evaluation of an extremity map (Sec. 4.2, Eq. 3): outlier cut, cost
 * matrix over the dense samples, assignment, D_iso of the dense map. */
#include "msc/dense.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/assignment.h"
#include "graph/distortion.h"
#include "msc/orientation.h"
#include "util/perm.h"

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
    unsigned char seen[MSC_MAX_EXT];
    int i = msc_perm_first_bad(perm, n, seen);
    if (i < n)
        return msc_fail(err, MSC_EINPUT, "dense map: the extremity map is "
                        "not a bijection of 0..%d (entry %d is %d)", n - 1,
                        i, perm[i]);
    return MSC_OK;
}

/* The most orientation anchors a matching uses: the extremities, or the
 * landmarks of a refinement round. */
#define MAX_ORIENT_ANCHORS \
    (MSC_ORIENT_LANDMARKS > MSC_MAX_EXT ? MSC_ORIENT_LANDMARKS : MSC_MAX_EXT)

/* Workspace of one call, in one allocation: the cost matrix, its geodesic
 * part and its orientation determinants (kept apart for matchings that
 * differ only in the orientation term's weight), the anchors' gradient
 * directions on b gathered by anchor (so the cost loops run along
 * contiguous rows of j), the 2 x 2 sums of the orientation term, and the
 * identity sample list. */
typedef struct dense_ws {
    double *cost; /* ns * ns */
    double *geo_cost, *det; /* ns * ns each */
    double *vx, *vy; /* MAX_ORIENT_ANCHORS * ns: gradient of anchor k at j */
    double *m;    /* 4 * ns: the orientation sums of one row */
    int *ident;   /* ns */
    int *prev;    /* ns: the previous round's map */
} dense_ws;

static void *ws_alloc(dense_ws *w, size_t ns)
{
    size_t nd = 3 * ns * ns + 2 * MAX_ORIENT_ANCHORS * ns + 4 * ns;
    double *p = malloc(nd * sizeof(double) + 2 * ns * sizeof(int));
    if (!p)
        return NULL;
    w->cost = p;
    w->geo_cost = p + ns * ns;
    w->det = w->geo_cost + ns * ns;
    w->vx = w->det + ns * ns;
    w->vy = w->vx + MAX_ORIENT_ANCHORS * ns;
    w->m = w->vy + MAX_ORIENT_ANCHORS * ns;
    w->ident = (int *)(p + nd);
    w->prev = w->ident + ns;
    for (size_t s = 0; s < ns; s++)
        w->ident[s] = (int)s;
    return p;
}

/* c_ab over na anchors (sample ca[k] of a with sample cb[k] of b): the inner
 * mean of Eq. 2, |ga(i, ca_k) - gb(j, cb_k)| averaged over k. A dense sample
 * is not one of the anchor pairs, so none is excluded. The geodesic matrices
 * are exactly symmetric, so gb(j, cb_k) is row cb_k of b's: the loop over j
 * streams it, and each cost still sums its terms in anchor order. */
static void geodesic_cost(const msc_profile *a, const msc_profile *b,
                          const int *ca, const int *cb, int na, dense_ws *w)
{
    const int ns = a->n_samples;
    for (int i = 0; i < ns; i++) {
        const double *ga = a->geo + (size_t)i * ns;
        double *ci = w->cost + (size_t)i * ns;
        for (int j = 0; j < ns; j++)
            ci[j] = 0.0;
        for (int k = 0; k < na; k++) {
            const double x = ga[ca[k]], *row = b->geo + (size_t)cb[k] * ns;
            for (int j = 0; j < ns; j++)
                ci[j] += fabs(x - row[j]);
        }
        for (int j = 0; j < ns; j++)
            ci[j] /= na;
    }
}

/* The orientation term's sums into w->det: det[i][j] is the sum over
 * anchor pairs (k < k') of sin_a * sin_b, sin_a the sine of the angle
 * between the gradients of the fields of anchors ca_k and ca_k' at sample
 * i of a, sin_b the same at sample j of b for cb_k, cb_k'. Pairs that keep
 * orientation agree in sign. The sum over pairs is det(sum_k u_k v_k^T)
 * for the 2-D unit gradients u_k at i and v_k at j (Cauchy-Binet), so an
 * entry takes O(na), not O(na^2). na <= MAX_ORIENT_ANCHORS. Returns the
 * number of anchor pairs (nothing is filled when it is 0). */
static double orientation_sums(const msc_profile *a, const msc_profile *b,
                               const int *ca, const int *cb, int na,
                               dense_ws *w)
{
    const int ns = a->n_samples;
    double npairs = na * (na - 1) / 2.0;
    if (npairs <= 0)
        return 0;
    for (int k = 0; k < na; k++)
        for (int j = 0; j < ns; j++) {
            const float *v = b->grad + ((size_t)j * ns + cb[k]) * 2;
            w->vx[(size_t)k * ns + j] = v[0];
            w->vy[(size_t)k * ns + j] = v[1];
        }
    double *m00 = w->m, *m01 = m00 + ns, *m10 = m01 + ns, *m11 = m10 + ns;
    for (int i = 0; i < ns; i++) {
        const float *ga = a->grad + (size_t)i * ns * 2;
        double *di = w->det + (size_t)i * ns;
        for (int j = 0; j < ns; j++)
            m00[j] = m01[j] = m10[j] = m11[j] = 0;
        for (int k = 0; k < na; k++) {
            const double u0 = ga[2 * ca[k]], u1 = ga[2 * ca[k] + 1];
            const double *vx = w->vx + (size_t)k * ns, *vy = w->vy + (size_t)k * ns;
            for (int j = 0; j < ns; j++) {
                m00[j] += u0 * vx[j];
                m01[j] += u0 * vy[j];
                m10[j] += u1 * vx[j];
                m11[j] += u1 * vy[j];
            }
        }
        for (int j = 0; j < ns; j++)
            di[j] = m00[j] * m11[j] - m01[j] * m10[j];
    }
    return npairs;
}

/* w->cost = geo - weight * (the mean of w->det over its npairs anchor
 * pairs): the orientation term added to the geodesic cost geo (ns * ns;
 * may be w->cost itself). */
static void add_orientation(const double *geo, double weight, double npairs,
                            int ns, dense_ws *w)
{
    double scale = weight / npairs;
    for (size_t i = 0; i < (size_t)ns * ns; i++)
        w->cost[i] = geo[i] - scale * w->det[i];
}

/* One matching: the cost over the geodesic anchors (and, when weight > 0,
 * the orientation term over the first no of them), then the assignment. */
static int solve_anchored(const msc_profile *a, const msc_profile *b,
                          const int *ca, const int *cb, int na, int no,
                          double weight, dense_ws *w, int *dense, msc_err *err)
{
    geodesic_cost(a, b, ca, cb, na, w);
    double npairs = weight > 0 ? orientation_sums(a, b, ca, cb, no, w) : 0;
    if (npairs > 0)
        add_orientation(w->cost, weight, npairs, a->n_samples, w);
    int rc = msc_assignment_solve(w->cost, a->n_samples, dense, NULL, err);
    if (rc)
        msc_err_prefix(err, "dense map");
    return rc;
}

static int finish(const msc_profile *a, const msc_profile *b,
                  const int *dense, double *D, msc_err *err)
{
    int ns = a->n_samples;
    double d = msc_diso_map(a->geo, b->geo, dense, ns);
    if (!isfinite(d))
        return msc_fail(err, MSC_EINPUT, "dense map: D_iso is not finite; a "
                        "geodesic matrix holds a non-finite distance");
    if (D)
        *D = d;
    return MSC_OK;
}

static int check_args(const msc_profile *a, const msc_profile *b,
                      const int *perm, const int *dense, msc_err *err)
{
    int rc = msc_dense_check_profiles(a, b, "dense map", err);
    if (rc)
        return rc;
    if (!perm || !dense)
        return msc_fail(err, MSC_EINPUT, "dense map: NULL extremity map or "
                        "output");
    return check_perm(perm, a->n_ext, err);
}

/* The extremity pairs kept by the outlier cut on their individual
 * distortions (the extremity geodesics are the top-left ne x ne block):
 * ca[k] -> cb[k]; returns how many. */
static int kept_extremities(const msc_profile *a, const msc_profile *b,
                            const int *perm, const int *ident, int *ca,
                            int *cb)
{
    const int ne = a->n_ext, ns = a->n_samples;
    double indiv[MSC_MAX_EXT];
    unsigned char keep[MSC_MAX_EXT];
    msc_diso_individual(a->geo, ns, b->geo, ns, ident, perm, ne, indiv);
    msc_outlier_cut(indiv, ne, keep);
    int nk = 0;
    for (int c = 0; c < ne; c++)
        if (keep[c]) {
            ca[nk] = c;
            cb[nk++] = perm[c];
        }
    return nk;
}

int msc_dense_map(const msc_profile *a, const msc_profile *b, const int *perm,
                  int *dense, double *D, msc_err *err)
{
    msc_dense_opts plain = {0};
    return msc_dense_match(a, b, perm, &plain, dense, D, err);
}

/* Re-solves with every match as an anchor: the extremities alone leave many
 * costs tied or nearly so (they are few, and on a human nearly coplanar),
 * and the matching they give is improved by its own matches. The
 * orientation term keeps its landmarks (the first samples: spread out,
 * extremities first). Stops early when a round changes nothing. */
static int refine(const msc_profile *a, const msc_profile *b, double weight,
                  int rounds, dense_ws *w, int *dense, msc_err *err)
{
    const int ns = a->n_samples;
    int nl = ns < MSC_ORIENT_LANDMARKS ? ns : MSC_ORIENT_LANDMARKS, rc = 0;
    for (int r = 0; !rc && r < rounds; r++) {
        memcpy(w->prev, dense, (size_t)ns * sizeof *dense);
        rc = solve_anchored(a, b, w->ident, w->prev, ns, nl, weight, w, dense,
                            err);
        if (!rc && !memcmp(w->prev, dense, (size_t)ns * sizeof *dense))
            break;
    }
    return rc;
}

static double weight_for(const msc_profile *a, const msc_profile *b,
                         const msc_dense_opts *opt)
{
    return opt && msc_orientation_usable(a, b) ? opt->orient_weight : 0;
}

/* The first matching, over the extremity pairs the outlier cut keeps, for
 * each of n settings: the geodesic cost and the orientation sums once,
 * each setting's weight applied to them (as solve_anchored would, to the
 * bit). */
static int first_matchings(const msc_profile *a, const msc_profile *b,
                           const int *perm, const msc_dense_opts *const *opt,
                           int n, int *const *dense, dense_ws *w,
                           msc_err *err)
{
    const int ns = a->n_samples;
    int anchors[2 * MSC_MAX_EXT];
    int *ca = anchors, *cb = anchors + MSC_MAX_EXT;
    int nk = kept_extremities(a, b, perm, w->ident, ca, cb);
    geodesic_cost(a, b, ca, cb, nk, w);
    memcpy(w->geo_cost, w->cost, (size_t)ns * ns * sizeof *w->cost);
    double npairs = -1; /* not summed yet */
    int rc = MSC_OK;
    for (int s = 0; !rc && s < n; s++) {
        double weight = weight_for(a, b, opt[s]);
        if (weight > 0 && npairs < 0)
            npairs = orientation_sums(a, b, ca, cb, nk, w);
        if (weight > 0 && npairs > 0)
            add_orientation(w->geo_cost, weight, npairs, ns, w);
        else
            memcpy(w->cost, w->geo_cost, (size_t)ns * ns * sizeof *w->cost);
        rc = msc_assignment_solve(w->cost, ns, dense[s], NULL, err);
        if (rc)
            msc_err_prefix(err, "dense map");
    }
    return rc;
}

int msc_dense_first_matchings(const msc_profile *a, const msc_profile *b,
                              const int *perm,
                              const msc_dense_opts *const *opt, int n,
                              int *const *dense, double *D, msc_err *err)
{
    int rc = check_args(a, b, perm, n > 0 ? dense[0] : NULL, err);
    if (rc)
        return rc;
    dense_ws w;
    void *block = ws_alloc(&w, (size_t)a->n_samples);
    if (!block)
        return msc_fail(err, MSC_ENOMEM, "dense map: out of memory for %d "
                        "samples", a->n_samples);
    rc = first_matchings(a, b, perm, opt, n, dense, &w, err);
    for (int s = 0; !rc && s < n; s++)
        rc = finish(a, b, dense[s], D ? &D[s] : NULL, err);
    free(block);
    return rc;
}

int msc_dense_match(const msc_profile *a, const msc_profile *b,
                    const int *perm, const msc_dense_opts *opt, int *dense,
                    double *D, msc_err *err)
{
    int rc = msc_dense_first_matchings(a, b, perm, &opt, 1, &dense, D, err);
    if (!rc && opt && opt->refine_rounds > 0)
        rc = msc_dense_refine(a, b, opt, dense, D, err);
    return rc;
}

int msc_dense_refine(const msc_profile *a, const msc_profile *b,
                     const msc_dense_opts *opt, int *dense, double *D,
                     msc_err *err)
{
    int rc = msc_dense_check_profiles(a, b, "dense refinement", err);
    if (rc)
        return rc;
    const int ns = a->n_samples;
    dense_ws w;
    void *block = ws_alloc(&w, (size_t)ns);
    if (!block)
        return msc_fail(err, MSC_ENOMEM, "dense refinement: out of memory "
                        "for %d samples", ns);
    rc = refine(a, b, weight_for(a, b, opt), opt ? opt->refine_rounds : 0, &w,
                dense, err);
    if (!rc)
        rc = finish(a, b, dense, D, err);
    free(block);
    return rc;
}
