/* Test helper for stage 3: point-set collections with ground truth and their
 * pair graphs, hand-made or by msc_graph_pair. */
#include "path_fixture.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"
#include "fake_profile.h"
#include "msc/dense.h"
#include "path/path_impl.h"

/* Random permutation keeping 0..ne-1 among themselves. */
static void shuffle_keeping_ext(unsigned long long *st, int ne, int ns, int *q)
{
    msc_fake_shuffle(st, ne, q);
    msc_fake_shuffle(st, ns - ne, q + ne);
    for (int i = ne; i < ns; i++)
        q[i] += ne;
}

static void perturb_each_entry(msc_profile *p, double noise,
                               unsigned long long *st)
{
    int n = p->n_samples;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            if (i != j)
                p->geo[(size_t)i * n + j] +=
                    noise * (2.0 * msc_fake_uniform(st) - 1.0);
}

int pfx_make(pfx_collection *c, int M, int n_ext, int n_samples, double noise,
             int asym, unsigned long long seed)
{
    memset(c, 0, sizeof *c);
    c->M = M;
    c->n_ext = n_ext;
    c->n_samples = n_samples;
    unsigned long long st = seed;
    double *pts = malloc((size_t)3 * n_samples * sizeof *pts);
    msc_profile base;
    c->prof = calloc((size_t)M, sizeof *c->prof);
    c->P = calloc((size_t)M, sizeof *c->P);
    c->truth = malloc((size_t)M * n_samples * sizeof *c->truth);
    if (!pts || !c->prof || !c->P || !c->truth) {
        free(pts);
        pfx_free(c);
        return -1;
    }
    msc_fake_points(&st, n_samples, pts);
    int rc = msc_fake_profile(pts, n_ext, n_samples, &base);
    free(pts);
    if (rc) {
        pfx_free(c);
        return -1;
    }
    for (int m = 0; !rc && m < M; m++) {
        int *q = c->truth + (size_t)m * n_samples;
        shuffle_keeping_ext(&st, n_ext, n_samples, q);
        rc = msc_fake_profile_permuted(&base, q, asym ? 0.0 : noise, &st,
                                       &c->prof[m]);
        if (!rc && asym)
            perturb_each_entry(&c->prof[m], noise, &st);
        c->P[m] = &c->prof[m];
    }
    msc_fake_profile_free(&base);
    if (rc)
        pfx_free(c);
    return rc ? -1 : 0;
}

void pfx_true_map(const pfx_collection *c, int k, int l, int n, int *map)
{
    const int *tk = c->truth + (size_t)k * c->n_samples;
    const int *tl = c->truth + (size_t)l * c->n_samples;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            if (tl[j] == tk[i])
                map[i] = j;
}

static double dense_diso(const pfx_collection *c, int k, int l, const int *map)
{
    int ns = c->n_samples;
    int *id = malloc((size_t)ns * sizeof *id);
    for (int i = 0; i < ns; i++)
        id[i] = i;
    double d = msc_diso(c->P[k]->geo, ns, c->P[l]->geo, ns, id, map, ns);
    free(id);
    return d;
}

static void make_decoy(const pfx_collection *c, int m, int max_swaps,
                       unsigned long long *st, msc_candidate *cand)
{
    int ne = c->n_ext, ns = c->n_samples;
    msc_fake_shuffle(st, ne, cand->map.perm);
    pfx_true_map(c, m, m + 1, ns, cand->dense);
    int swaps = (int)(msc_fake_uniform(st) * (max_swaps + 1));
    for (int s = 0; s < swaps; s++) {
        int a = (int)(msc_fake_uniform(st) * ns);
        int b = (int)(msc_fake_uniform(st) * ns);
        int t = cand->dense[a];
        cand->dense[a] = cand->dense[b];
        cand->dense[b] = t;
    }
}

int pfx_graphs_random(pfx_collection *c, int R, int max_swaps, int dup,
                      unsigned long long seed)
{
    int ne = c->n_ext, ns = c->n_samples;
    unsigned long long st = seed;
    int ext_id[MSC_MAX_EXT];
    for (int i = 0; i < ne; i++)
        ext_id[i] = i;
    c->G = calloc((size_t)(c->M - 1), sizeof *c->G);
    if (!c->G)
        return -1;
    for (int m = 0; m < c->M - 1; m++) {
        msc_pair_graph *g = &c->G[m];
        g->c = calloc((size_t)R, sizeof *g->c);
        if (!g->c)
            return -1;
        g->n = R;
        g->n_ext = ne;
        g->n_samples = ns;
        int truth_at = (int)(msc_fake_uniform(&st) * R);
        for (int j = 0; j < R; j++) {
            msc_candidate *cand = &g->c[j];
            cand->dense = malloc((size_t)ns * sizeof *cand->dense);
            if (!cand->dense)
                return -1;
            if (dup && j == 1) {
                cand->map = g->c[0].map;
                memcpy(cand->dense, g->c[0].dense, (size_t)ns * sizeof(int));
            } else if (j == truth_at) {
                pfx_true_map(c, m, m + 1, ne, cand->map.perm);
                pfx_true_map(c, m, m + 1, ns, cand->dense);
            } else {
                make_decoy(c, m, max_swaps, &st, cand);
            }
            cand->map.d_iso = msc_diso(c->P[m]->geo, ns, c->P[m + 1]->geo,
                                       ns, ext_id, cand->map.perm, ne);
            cand->D = dense_diso(c, m, m + 1, cand->dense);
        }
    }
    return 0;
}

int pfx_graphs_real(pfx_collection *c, int R, msc_err *err)
{
    c->G = calloc((size_t)(c->M - 1), sizeof *c->G);
    if (!c->G)
        return msc_fail(err, MSC_ENOMEM, "fixture: out of memory");
    for (int m = 0; m < c->M - 1; m++) {
        int rc = msc_graph_pair(c->P[m], c->P[m + 1], R, NULL, &c->G[m], err);
        if (rc)
            return rc;
    }
    return MSC_OK;
}

void pfx_free(pfx_collection *c)
{
    if (c->G)
        for (int m = 0; m < c->M - 1; m++)
            msc_pair_graph_free(&c->G[m]);
    if (c->prof)
        for (int m = 0; m < c->M; m++)
            msc_fake_profile_free(&c->prof[m]);
    free(c->G);
    free(c->prof);
    free(c->P);
    free(c->truth);
    memset(c, 0, sizeof *c);
}

double pfx_path_pair_D(const pfx_collection *c, const int *choice, int k,
                       int l, int *map)
{
    int ns = c->n_samples;
    int *cur = malloc((size_t)ns * sizeof *cur);
    for (int i = 0; i < ns; i++)
        cur[i] = i;
    for (int m = k; m < l; m++) {
        const int *d = c->G[m].c[choice[m]].dense;
        for (int i = 0; i < ns; i++)
            cur[i] = d[cur[i]];
    }
    double D = dense_diso(c, k, l, cur);
    if (map)
        memcpy(map, cur, (size_t)ns * sizeof *map);
    free(cur);
    return D;
}

double pfx_path_pair_price(const pfx_collection *c, const int *choice, int k,
                           int l, int *perm)
{
    int ne = c->n_ext, cur[MSC_MAX_EXT];
    for (int i = 0; i < ne; i++)
        cur[i] = i;
    for (int m = k; m < l; m++) {
        const int *e = c->G[m].c[choice[m]].map.perm;
        for (int i = 0; i < ne; i++)
            cur[i] = e[cur[i]];
    }
    if (perm)
        memcpy(perm, cur, (size_t)ne * sizeof *perm);
    if (l == k + 1)
        return c->G[k].c[choice[k]].D;
    int *dense = malloc((size_t)c->n_samples * sizeof *dense);
    double D = NAN;
    msc_err err = {0};
    if (!dense || msc_dense_map(c->P[k], c->P[l], cur, dense, &D, &err))
        D = NAN;
    free(dense);
    return D;
}

double pfx_eq3_D(const msc_profile *const *P, const msc_pair_graph *G, int M,
                 const int *choice)
{
    int np = msc_npairs(M);
    int *ext = malloc((size_t)np * P[0]->n_ext * sizeof *ext);
    double *pair_D = malloc((size_t)np * sizeof *pair_D), D = 0;
    msc_prices *pm = NULL;
    msc_err err = {0};
    int rc = !ext || !pair_D || msc_prices_new(P, M, &pm, &err);
    if (!rc) {
        msc_path_compose_ext(G, M, choice, ext);
        rc = msc_path_price(G, M, choice, ext, pm, pair_D, &D, &err);
    }
    if (rc) {
        fprintf(stderr, "eq3 price: %s\n", err.msg);
        abort();
    }
    msc_prices_free(pm);
    free(ext);
    free(pair_D);
    return D;
}
