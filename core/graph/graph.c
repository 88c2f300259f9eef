/* Stage 2 for one consecutive pair (Sec. 5.1-5.2): the top R extremity maps
 * by D_iso, each evaluated by its dense map (Sec. 4.2). */
#include "msc/graph.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/enumerate.h"
#include "msc/orientation.h"

#define GRAPH_REFINE 2

void msc_pair_graph_free(msc_pair_graph *g)
{
    if (!g)
        return;
    if (g->c)
        for (int i = 0; i < g->n; i++)
            free(g->c[i].dense);
    free(g->c);
    memset(g, 0, sizeof *g);
}

/* Removes the candidates whose dense maps reverse orientation (a NAN score
 * never counts as reversing), keeping the order of the rest, unless none
 * would be left. */
static void drop_flipped(msc_pair_graph *g)
{
    int kept = 0;
    for (int i = 0; i < g->n; i++)
        kept += !(g->c[i].orient < MSC_ORIENT_FLIP_BELOW);
    if (kept == 0 || kept == g->n)
        return;
    int w = 0;
    for (int i = 0; i < g->n; i++) {
        if (g->c[i].orient < MSC_ORIENT_FLIP_BELOW)
            free(g->c[i].dense);
        else
            g->c[w++] = g->c[i];
    }
    g->n = w;
}

/* Refines the GRAPH_REFINE candidates of least D (ties: lower index),
 * updating their maps, D and scores; the others keep their first matching.
 * Refinement lowers D, so the refined ones stay the contenders. Measured on
 * the Sumner sets, refining 1, 2, 3 or all 16 gives the same D_grd within
 * its noise (about .003); each refined candidate costs several O(N-hat^3)
 * rounds. */
static int refine_best(const msc_profile *a, const msc_profile *b,
                       const msc_dense_opts *opt, msc_pair_graph *g,
                       msc_err *err)
{
    int which[GRAPH_REFINE], nt = 0;
    for (int t = 0; t < GRAPH_REFINE && t < g->n; t++) {
        int best = -1;
        for (int i = 0; i < g->n; i++) {
            int taken = 0;
            for (int u = 0; u < nt; u++)
                taken |= which[u] == i;
            if (!taken && (best < 0 || g->c[i].D < g->c[best].D))
                best = i;
        }
        which[nt++] = best;
    }
    for (int u = 0; u < nt; u++) {
        msc_candidate *c = &g->c[which[u]];
        int rc = msc_dense_refine(a, b, opt, c->dense, &c->D, err);
        if (rc) {
            msc_err_prefix(err, "pair graph, candidate %d", which[u]);
            return rc;
        }
        c->orient = msc_orientation_score(a, b, c->dense);
    }
    return MSC_OK;
}

int msc_graph_best(const msc_pair_graph *g)
{
    int best = 0;
    for (int i = 1; i < g->n; i++)
        if (g->c[i].D < g->c[best].D)
            best = i;
    return best;
}

int msc_graph_leading(const msc_pair_graph *g, int n, int *order)
{
    int got = 0;
    while (got < n) {
        int best = -1;
        for (int i = 0; i < g->n; i++) {
            int skip = 0;
            for (int t = 0; t < got && !skip; t++)
                skip = order[t] == i ||
                       !memcmp(g->c[order[t]].dense, g->c[i].dense,
                               (size_t)g->n_samples * sizeof *g->c[i].dense);
            if (!skip && (best < 0 || g->c[i].D < g->c[best].D))
                best = i;
        }
        if (best < 0)
            break;
        order[got++] = best;
    }
    return got;
}

/* The score of dense (ns ints) on setting s's candidate i: an earlier
 * setting's when that one matched the same, else computed. */
static double score(const msc_profile *a, const msc_profile *b,
                    const msc_pair_graph *out, int s, int i)
{
    const int *dense = out[s].c[i].dense;
    for (int t = 0; t < s; t++)
        if (!memcmp(out[t].c[i].dense, dense,
                    (size_t)a->n_samples * sizeof *dense))
            return out[t].c[i].orient;
    return msc_orientation_score(a, b, dense);
}

static void free_graphs(msc_pair_graph *out, int nset)
{
    for (int s = 0; s < nset; s++)
        msc_pair_graph_free(&out[s]);
}

int msc_graph_pair_settings(const msc_profile *a, const msc_profile *b, int R,
                            const msc_dense_opts *const *opt, int nset,
                            msc_pair_graph *out, msc_err *err)
{
    if (!out || !opt || nset < 1 || nset > MSC_MAX_DENSE_SETTINGS)
        return msc_fail(err, MSC_EINPUT, "pair graph: NULL output or %d "
                        "settings (1..%d)", nset, MSC_MAX_DENSE_SETTINGS);
    memset(out, 0, (size_t)nset * sizeof *out);
    int rc = msc_dense_check_profiles(a, b, "pair graph", err);
    if (rc)
        return rc;
    if (R < 1)
        return msc_fail(err, MSC_EINPUT, "pair graph: R = %d candidate maps "
                        "to keep; need R >= 1", R);
    const int ne = a->n_ext, ns = a->n_samples;
    int cap = msc_enumerate_count(ne, R);

    msc_ext_map *maps = malloc((size_t)cap * sizeof *maps);
    if (!maps)
        return msc_fail(err, MSC_ENOMEM, "pair graph: out of memory for %d "
                        "candidate maps", cap);
    int n = 0;
    rc = msc_enumerate_top(a->geo, ns, b->geo, ns, ne, R, maps, &n, err);
    if (rc)
        goto fail;
    for (int s = 0; s < nset; s++) {
        out[s].c = calloc((size_t)n, sizeof *out[s].c);
        if (!out[s].c) {
            rc = msc_fail(err, MSC_ENOMEM, "pair graph: out of memory for %d "
                          "candidates", n);
            goto fail;
        }
        out[s].n_ext = ne;
        out[s].n_samples = ns;
    }
    /* Every candidate gets the first matching (msc_dense_first_matchings
     * never refines); only the best few are refined (refine_best), since
     * refinement costs O(N-hat^3) a round. */
    for (int i = 0; i < n; i++) {
        int *dense[MSC_MAX_DENSE_SETTINGS];
        double D[MSC_MAX_DENSE_SETTINGS];
        for (int s = 0; s < nset; s++) {
            msc_candidate *c = &out[s].c[i];
            out[s].n = i + 1; /* so a failure frees what exists */
            c->map = maps[i];
            c->dense = dense[s] = malloc((size_t)ns * sizeof *c->dense);
            if (!c->dense) {
                rc = msc_fail(err, MSC_ENOMEM, "pair graph: out of memory for "
                              "a dense map of %d samples", ns);
                goto fail;
            }
        }
        rc = msc_dense_first_matchings(a, b, maps[i].perm, opt, nset, dense,
                                       D, err);
        if (rc) {
            msc_err_prefix(err, "pair graph, candidate %d", i);
            goto fail;
        }
        for (int s = 0; s < nset; s++) {
            out[s].c[i].D = D[s];
            out[s].c[i].orient = score(a, b, out, s, i);
        }
    }
    for (int s = 0; s < nset; s++)
        if (opt[s]) {
            drop_flipped(&out[s]);
            rc = refine_best(a, b, opt[s], &out[s], err);
            if (rc)
                goto fail;
        }
    free(maps);
    return MSC_OK;
fail:
    free(maps);
    free_graphs(out, nset);
    return rc;
}

int msc_graph_pair(const msc_profile *a, const msc_profile *b, int R,
                   const msc_dense_opts *opt, msc_pair_graph *out,
                   msc_err *err)
{
    if (!out)
        return msc_fail(err, MSC_EINPUT, "pair graph: NULL output");
    return msc_graph_pair_settings(a, b, R, &opt, 1, out, err);
}
