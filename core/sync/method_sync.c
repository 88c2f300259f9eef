/* Direct pairwise maps synchronized into consistent ones (method_sync.h).
 *
 * Why: along a chain (dp, sequential) one wrong link spoils every pair across
 * it, and a path has no way to outvote it. With maps between many pairs, a
 * wrong one is a minority among the cycles it lies on, and synchronization
 * (sync.h) replaces it by what the others agree on. Where wrong maps are not
 * a minority (a shape most of whose partners are mapped turned around),
 * synchronization makes them all agree on the wrong answer: the orientation
 * check of the candidates (graph.h) and, given the meshes, the fold judge
 * of each pair's leading candidates (fold_judge.h) are what keep them a
 * minority. */
#include "sync/method_sync.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/fold_judge.h"
#include "msc/graph.h"
#include "msc/orientation.h"
#include "msc/parallel.h"
#include "util/perm.h"
#include "sync/sync.h"

#define DESC_BINS 32
/* Ways round tried per pair: the two most likely do as well as all (docs/results.md, "Behind the constants"). */
#define TWO_HOP_VIA 2

/* Histogram of the normalized geodesics among the samples (each in [0, 1]),
 * as fractions: nearly the same for two poses of one body. */
static void descriptor(const msc_profile *p, double *h)
{
    int n = p->n_samples;
    long count = 0;
    memset(h, 0, DESC_BINS * sizeof *h);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            int b = (int)(p->geo[(size_t)i * n + j] * DESC_BINS);
            h[b < 0 ? 0 : b >= DESC_BINS ? DESC_BINS - 1 : b] += 1;
            count++;
        }
    for (int b = 0; count && b < DESC_BINS; b++)
        h[b] /= (double)count;
}

static double l1(const double *a, const double *b)
{
    double s = 0;
    for (int i = 0; i < DESC_BINS; i++)
        s += fabs(a[i] - b[i]);
    return s;
}

/* want[k*M + l] = 1 for the chain links and each shape's nearest shapes
 * (ties to the lower index). */
static int mark_neighbours(const msc_profile *const *P, int M,
                           unsigned char *want, msc_err *err)
{
    double *h = malloc((size_t)M * DESC_BINS * sizeof *h);
    double *d = malloc((size_t)M * sizeof *d);
    unsigned char *taken = malloc((size_t)M);
    if (!h || !d || !taken) {
        free(h);
        free(d);
        free(taken);
        return msc_fail(err, MSC_ENOMEM, "sync: no memory for the "
                        "descriptors of %d shapes", M);
    }
    for (int m = 0; m < M; m++)
        descriptor(P[m], h + (size_t)m * DESC_BINS);
    for (int m = 0; m + 1 < M; m++)
        want[(size_t)m * M + m + 1] = 1;
    for (int k = 0; k < M; k++) {
        for (int l = 0; l < M; l++) {
            d[l] = l1(h + (size_t)k * DESC_BINS, h + (size_t)l * DESC_BINS);
            taken[l] = l == k;
        }
        for (int t = 0; t < MSC_SYNC_NEIGHBOURS && t < M - 1; t++) {
            int best = -1;
            for (int l = 0; l < M; l++)
                if (!taken[l] && (best < 0 || d[l] < d[best]))
                    best = l;
            taken[best] = 1;
            int a = k < best ? k : best, b = k < best ? best : k;
            want[(size_t)a * M + b] = 1;
        }
    }
    free(h);
    free(d);
    free(taken);
    return MSC_OK;
}

int msc_sync_pair_set(const msc_profile *const *P, int M, int **k, int **l,
                      int *n, msc_err *err)
{
    *k = *l = NULL;
    *n = 0;
    unsigned char *want = calloc((size_t)M * M, 1);
    if (!want)
        return msc_fail(err, MSC_ENOMEM, "sync: no memory for the pairs of "
                        "%d shapes", M);
    int rc = MSC_OK;
    if (M <= MSC_SYNC_ALL_PAIRS_UP_TO)
        memset(want, 1, (size_t)M * M);
    else
        rc = mark_neighbours(P, M, want, err);
    int cnt = 0;
    for (int a = 0; a < M; a++)
        for (int b = a + 1; b < M; b++)
            cnt += want[(size_t)a * M + b];
    *k = malloc((size_t)(cnt ? cnt : 1) * sizeof **k);
    *l = malloc((size_t)(cnt ? cnt : 1) * sizeof **l);
    if (!rc && (!*k || !*l))
        rc = msc_fail(err, MSC_ENOMEM, "sync: no memory for %d pairs", cnt);
    for (int a = 0; !rc && a < M; a++)
        for (int b = a + 1; b < M; b++)
            if (want[(size_t)a * M + b]) {
                (*k)[*n] = a;
                (*l)[(*n)++] = b;
            }
    free(want);
    if (rc) {
        free(*k);
        free(*l);
        *k = *l = NULL;
        *n = 0;
    }
    return rc;
}

/* The pairs and their maps: dense[i] (n_samples ints) and ext[i] (n_ext)
 * for pair (k[i], l[i]). */
typedef struct pair_maps {
    const msc_profile *const *P;
    int M, npairs;
    const msc_dense_opts *opt;
    int *k, *l;
    int *dense, *ext;
    double *D;           /* npairs: D_iso of dense[i] */
    int *index;          /* M*M: pair index of (k, l), k < l, or -1 */
    const int *first;    /* two hops: the maps of the first pass */
    int *better;         /* two hops: npairs*n_samples, the improved maps */
    const int *composed; /* refine: out->dense of the composed result */
    const msc_pair_graph *G;     /* direct: the pairs' graphs */
    const msc_judge_shape *J;    /* M shapes, or NULL: no judge */
    double *fold;                /* judged: npairs, the best fold score of
                                    dense[i]'s group (direct_one) */
} pair_maps;

static void pair_maps_free(pair_maps *pm)
{
    free(pm->k);
    free(pm->l);
    free(pm->dense);
    free(pm->ext);
    free(pm->D);
    free(pm->index);
    free(pm->better);
    free(pm->fold);
}

/* pm for the npairs pairs (k[i], l[i]) (pm takes k and l, which must be
 * malloc'ed; on failure they are freed). */
static int pair_maps_init(const msc_profile *const *P, int M,
                          const msc_dense_opts *opt, int *k, int *l,
                          int npairs, pair_maps *pm, msc_err *err)
{
    memset(pm, 0, sizeof *pm);
    pm->P = P;
    pm->M = M;
    pm->opt = opt;
    pm->k = k;
    pm->l = l;
    pm->npairs = npairs;
    size_t n = (size_t)pm->npairs;
    pm->dense = malloc(n * P[0]->n_samples * sizeof *pm->dense);
    pm->better = malloc(n * P[0]->n_samples * sizeof *pm->better);
    pm->ext = malloc(n * P[0]->n_ext * sizeof *pm->ext);
    pm->D = malloc(n * sizeof *pm->D);
    pm->index = malloc((size_t)M * M * sizeof *pm->index);
    pm->fold = malloc(n * sizeof *pm->fold);
    if (pm->index) {
        for (int i = 0; i < M * M; i++)
            pm->index[i] = -1;
        for (int i = 0; i < pm->npairs; i++)
            pm->index[pm->k[i] * M + pm->l[i]] = i;
    }
    if (!pm->dense || !pm->better || !pm->ext || !pm->D || !pm->index ||
        !pm->fold) {
        pair_maps_free(pm);
        return msc_fail(err, MSC_ENOMEM, "sync: no memory for the maps of "
                        "%zu pairs", n);
    }
    return MSC_OK;
}

static int pair_maps_new(const msc_profile *const *P, int M,
                         const msc_dense_opts *opt, pair_maps *pm,
                         msc_err *err)
{
    int *k, *l, n;
    int rc = msc_sync_pair_set(P, M, &k, &l, &n, err);
    if (rc)
        return rc;
    return pair_maps_init(P, M, opt, k, l, n, pm, err);
}

/* 1 if the sample maps x and y into shape l are variants of one map: the
 * mean distance on l between their images of each sample is within twice
 * the covering radius of l's samples, as two maps both within the sampling
 * noise of the truth can be no farther apart. */
static int same_map(const pair_maps *pm, int l, const int *x, const int *y)
{
    const msc_profile *b = pm->P[l];
    int ns = b->n_samples;
    double s = 0;
    for (int q = 0; q < ns; q++)
        s += b->geo[(size_t)x[q] * ns + y[q]];
    return s / ns <= 2 * pm->J[l].cover;
}

/* Pair i's MSC_JUDGE_CANDIDATES distinct candidates of least D (order, n
 * of them, returned) grouped into the different maps they are: candidate t
 * joins the group of the first group's leader group[t] (by D) it is a
 * variant of (same_map). *groups: how many. */
static int group_leading(const pair_maps *pm, int i, int *order, int *group,
                         int *groups)
{
    const msc_pair_graph *g = &pm->G[i];
    int n = msc_graph_leading(g, MSC_JUDGE_CANDIDATES, order);
    *groups = 0;
    for (int t = 0; t < n; t++) {
        group[t] = t;
        for (int u = 0; u < t && group[t] == t; u++)
            if (group[u] == u && same_map(pm, pm->l[i], g->c[order[u]].dense,
                                          g->c[order[t]].dense))
                group[t] = u;
        *groups += group[t] == t;
    }
    return n;
}

/* The fold scores of pair i's leading candidates order[0..n) into fold. */
static int fold_all(const pair_maps *pm, int i, const int *order, int n,
                    double *fold, msc_err *err)
{
    const msc_pair_graph *g = &pm->G[i];
    int k = pm->k[i], l = pm->l[i];
    for (int t = 0; t < n; t++) {
        int rc = msc_fold_score(&pm->J[k], &pm->J[l], g->c[order[t]].dense,
                                &fold[t], err);
        if (rc) {
            msc_err_prefix(err, "shapes %d and %d", k, l);
            return rc;
        }
    }
    return MSC_OK;
}

/* Pair i's first-pass map: without a judge its least-D candidate. With one,
 * the leader (least D) of the group of its leading candidates
 * (group_leading) whose best fold score is highest: between different maps
 * the judge decides, between variants of one map D. With one group no fold
 * is scored (pm->fold[i] stays NAN until two_hop_one needs it). */
static int direct_one(void *ctx, int i, msc_err *err)
{
    pair_maps *pm = ctx;
    const msc_pair_graph *g = &pm->G[i];
    int ns = pm->P[0]->n_samples, ne = pm->P[0]->n_ext;
    int pick = msc_graph_best(g);
    pm->fold[i] = NAN;
    int order[MSC_JUDGE_CANDIDATES], group[MSC_JUDGE_CANDIDATES], groups = 0;
    int n = pm->J ? group_leading(pm, i, order, group, &groups) : 0;
    if (groups > 1) {
        double fold[MSC_JUDGE_CANDIDATES] = {0}, best[MSC_JUDGE_CANDIDATES] = {0};
        int rc = fold_all(pm, i, order, n, fold, err);
        if (rc)
            return rc;
        for (int t = 0; t < n; t++)
            best[t] = fold[t];
        for (int t = 0; t < n; t++)
            if (fold[t] > best[group[t]])
                best[group[t]] = fold[t];
        int lead = 0;
        for (int t = 1; t < n; t++)
            if (group[t] == t && best[t] > best[lead])
                lead = t;
        pick = order[lead];
        pm->fold[i] = best[lead];
    }
    const msc_candidate *c = &g->c[pick];
    memcpy(pm->dense + (size_t)i * ns, c->dense, (size_t)ns * sizeof(int));
    pm->D[i] = c->D;
    memcpy(pm->ext + (size_t)i * ne, c->map.perm, (size_t)ne * sizeof(int));
    return MSC_OK;
}

/* pm->fold[i] when direct_one left it unscored: the best fold score of the
 * one group, all of pair i's leading candidates. */
static int first_fold(const pair_maps *pm, int i, double *f, msc_err *err)
{
    int order[MSC_JUDGE_CANDIDATES], group[MSC_JUDGE_CANDIDATES], groups;
    double fold[MSC_JUDGE_CANDIDATES] = {0};
    int n = group_leading(pm, i, order, group, &groups);
    int rc = fold_all(pm, i, order, n, fold, err);
    *f = fold[0];
    for (int t = 1; !rc && t < n; t++)
        if (fold[t] > *f)
            *f = fold[t];
    return rc;
}

/* The first pass's map a -> b (either order), into map (n_samples). 0 if the
 * pair has none. */
static int first_map(const pair_maps *pm, int a, int b, int *map)
{
    int ns = pm->P[0]->n_samples;
    int i = a < b ? pm->index[a * pm->M + b] : pm->index[b * pm->M + a];
    if (i < 0)
        return 0;
    const int *m = pm->first + (size_t)i * ns;
    for (int s = 0; s < ns; s++) {
        if (a < b)
            map[s] = m[s];
        else
            map[m[s]] = s;
    }
    return 1;
}

/* The third shapes m with direct maps to both k and l, the TWO_HOP_VIA of
 * least D(k, m) + D(m, l) (ties: lower m): the ways round most likely to be
 * right. */
static int pick_via(const pair_maps *pm, int k, int l, int *via)
{
    double cost[TWO_HOP_VIA];
    int n = 0, M = pm->M;
    const int lim = TWO_HOP_VIA;
    for (int m = 0; m < M; m++) {
        if (m == k || m == l)
            continue;
        int a = k < m ? pm->index[k * M + m] : pm->index[m * M + k];
        int b = m < l ? pm->index[m * M + l] : pm->index[l * M + m];
        if (a < 0 || b < 0)
            continue;
        double c = pm->D[a] + pm->D[b];
        int pos = n < lim ? n++ : lim;
        while (pos > 0 && cost[pos - 1] > c) {
            if (pos < lim) {
                cost[pos] = cost[pos - 1];
                via[pos] = via[pos - 1];
            }
            pos--;
        }
        if (pos < lim) {
            cost[pos] = c;
            via[pos] = m;
        }
    }
    return n;
}

/* Pair i's map improved through the third shapes of pick_via: the first
 * pass's k -> m -> l, refined, replaces k -> l when it keeps orientation and
 * has a lower D; judged, a way round that is another map, not a variant
 * of it (same_map), replaces it when its fold score is higher instead, as D prefers a turned
 * body as often as not. A wrong direct map of k (its extremities did not
 * correspond, so no candidate was right) is then replaced by the way round
 * through a shape k does match. Reads only the first pass, so pairs are
 * independent. */
static int two_hop_one(void *ctx, int i, msc_err *err)
{
    pair_maps *pm = ctx;
    int k = pm->k[i], l = pm->l[i], ns = pm->P[0]->n_samples, rc = 0;
    int *best = pm->better + (size_t)i * ns;
    memcpy(best, pm->first + (size_t)i * ns, (size_t)ns * sizeof *best);
    double bestD = pm->D[i], bestF = pm->J ? pm->fold[i] : NAN;
    int *km = malloc(3 * (size_t)ns * sizeof *km);
    if (!km)
        return msc_fail(err, MSC_ENOMEM, "sync: out of memory");
    int *ml = km + ns, *kl = ml + ns;
    int via[TWO_HOP_VIA], nvia = pick_via(pm, k, l, via);
    for (int t = 0; !rc && t < nvia; t++) {
        int m = via[t];
        first_map(pm, k, m, km);
        first_map(pm, m, l, ml);
        msc_perm_compose(ml, km, ns, kl);
        double D;
        rc = msc_dense_refine(pm->P[k], pm->P[l], pm->opt, kl, &D, err);
        int far = pm->J && !same_map(pm, l, best, kl);
        if (!rc && far && isnan(bestF))
            rc = first_fold(pm, i, &bestF, err);
        if (!rc && far) {
            double f;
            rc = msc_fold_score(&pm->J[k], &pm->J[l], kl, &f, err);
            if (!rc && f > bestF) {
                bestF = f;
                bestD = D;
                memcpy(best, kl, (size_t)ns * sizeof *best);
            }
        } else if (!rc && D < bestD &&
                   !(msc_orientation_score(pm->P[k], pm->P[l], kl) <
                     MSC_ORIENT_FLIP_BELOW)) {
            bestD = D;
            memcpy(best, kl, (size_t)ns * sizeof *best);
        }
    }
    free(km);
    if (rc)
        msc_err_prefix(err, "shapes %d and %d", k, l);
    return rc;
}

/* The composed dense map of pair i, refined. */
static int refine_one(void *ctx, int i, msc_err *err)
{
    pair_maps *pm = ctx;
    int k = pm->k[i], l = pm->l[i], ns = pm->P[0]->n_samples;
    int *map = pm->dense + (size_t)i * ns;
    memcpy(map, pm->composed + (size_t)msc_pair_index(pm->M, k, l) * ns,
           (size_t)ns * sizeof *map);
    int rc = msc_dense_refine(pm->P[k], pm->P[l], pm->opt, map, NULL, err);
    if (rc)
        msc_err_prefix(err, "shapes %d and %d", k, l);
    return rc;
}

/* Synchronizes the n-entry maps of every pair (maps[i*n]) and writes all
 * M(M-1)/2 synchronized maps into rows (result layout). */
static int synchronize(const pair_maps *pm, const int *maps, int n, int *rows,
                       msc_err *err)
{
    int M = pm->M;
    msc_sync_pair *sp = malloc((size_t)pm->npairs * sizeof *sp);
    int *to_ref = malloc((size_t)M * n * sizeof *to_ref);
    if (!sp || !to_ref) {
        free(sp);
        free(to_ref);
        return msc_fail(err, MSC_ENOMEM, "sync: no memory for %d shapes", M);
    }
    for (int i = 0; i < pm->npairs; i++)
        sp[i] = (msc_sync_pair){.k = pm->k[i], .l = pm->l[i],
                                .map = maps + (size_t)i * n, .w = 1};
    int rc = msc_sync_solve(M, n, sp, pm->npairs, to_ref, err);
    for (int k = 0; !rc && k < M; k++)
        for (int l = k + 1; l < M; l++)
            msc_sync_map(to_ref, n, k, l,
                         rows + (size_t)msc_pair_index(M, k, l) * n);
    free(sp);
    free(to_ref);
    return rc;
}

int msc_sync_from_graphs(const msc_profile *const *P, int M,
                         const int *k, const int *l, int npairs,
                         const msc_pair_graph *G, const msc_dense_opts *opt,
                         const msc_judge_shape *J, int nthreads,
                         const msc_progress *prog, msc_result *out,
                         msc_err *err)
{
    memset(out, 0, sizeof *out);
    size_t n = (size_t)(npairs > 0 ? npairs : 1);
    int *kk = malloc(n * sizeof *kk), *ll = malloc(n * sizeof *ll);
    if (!kk || !ll) {
        free(kk);
        free(ll);
        return msc_fail(err, MSC_ENOMEM, "sync: no memory for %d pairs",
                        npairs);
    }
    memcpy(kk, k, (size_t)npairs * sizeof *kk);
    memcpy(ll, l, (size_t)npairs * sizeof *ll);
    pair_maps pm;
    int rc = pair_maps_init(P, M, opt, kk, ll, npairs, &pm, err);
    if (rc)
        return rc;
    for (int i = 0; !rc && i < npairs; i++)
        if (G[i].n < 1)
            rc = msc_fail(err, MSC_EINPUT, "sync: pair (%d, %d) has an empty "
                          "graph", k[i], l[i]);
    pm.G = G;
    pm.J = J;
    if (!rc)
        rc = msc_parallel_for(pm.npairs, nthreads, direct_one, &pm,
                              MSC_STAGE_PATH, prog, err);
    if (!rc) {
        pm.first = pm.dense;
        rc = msc_parallel_for(pm.npairs, nthreads, two_hop_one, &pm,
                              MSC_STAGE_PATH, prog, err);
        int *t = pm.dense;
        pm.dense = pm.better;
        pm.better = t;
    }
    if (!rc)
        rc = msc_result_alloc(out, M, P[0]->n_ext, P[0]->n_samples, 0, err);
    if (!rc)
        rc = synchronize(&pm, pm.dense, P[0]->n_samples, out->dense, err);
    if (!rc)
        rc = synchronize(&pm, pm.ext, P[0]->n_ext, out->ext, err);
    pair_maps_free(&pm);
    if (rc) {
        msc_result_free(out);
        return rc;
    }
    msc_result_score(P, out);
    return MSC_OK;
}

int msc_sync_refine_result(const msc_profile *const *P, int M,
                           const msc_dense_opts *opt, int nthreads,
                           const msc_progress *prog, msc_result *out,
                           msc_err *err)
{
    pair_maps pm;
    int rc = pair_maps_new(P, M, opt, &pm, err);
    if (rc)
        return rc;
    pm.composed = out->dense;
    rc = msc_parallel_for(pm.npairs, nthreads, refine_one, &pm,
                          MSC_STAGE_PATH, prog, err);
    if (!rc)
        rc = synchronize(&pm, pm.dense, P[0]->n_samples, out->dense, err);
    pair_maps_free(&pm);
    return rc;
}
