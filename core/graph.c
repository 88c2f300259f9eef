/* Stage 2 for one consecutive pair (Sec. 5.1-5.2): the top R extremity maps
 * by D_iso, each evaluated by its dense map (Sec. 4.2). */
#include "graph.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "orientation.h"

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

int msc_graph_best(const msc_pair_graph *g)
{
    int best = 0;
    for (int i = 1; i < g->n; i++)
        if (g->c[i].D < g->c[best].D)
            best = i;
    return best;
}

int msc_graph_pair(const msc_profile *a, const msc_profile *b, int R,
                   const msc_dense_opts *opt, msc_pair_graph *out,
                   msc_err *err)
{
    if (!out)
        return msc_fail(err, MSC_EINPUT, "pair graph: NULL output");
    memset(out, 0, sizeof *out);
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
    out->c = calloc((size_t)n, sizeof *out->c);
    if (!out->c) {
        rc = msc_fail(err, MSC_ENOMEM, "pair graph: out of memory for %d "
                      "candidates", n);
        goto fail;
    }
    out->n_ext = ne;
    out->n_samples = ns;
    for (int i = 0; i < n; i++) {
        msc_candidate *c = &out->c[i];
        out->n = i + 1; /* so a failure frees what exists */
        c->map = maps[i];
        c->dense = malloc((size_t)ns * sizeof *c->dense);
        if (!c->dense) {
            rc = msc_fail(err, MSC_ENOMEM, "pair graph: out of memory for a "
                          "dense map of %d samples", ns);
            goto fail;
        }
        rc = msc_dense_match(a, b, c->map.perm, opt, c->dense, &c->D, err);
        if (rc) {
            msc_err_prefix(err, "pair graph, candidate %d", i);
            goto fail;
        }
        c->orient = msc_orientation_score(a, b, c->dense);
    }
    free(maps);
    if (opt)
        drop_flipped(out);
    return MSC_OK;
fail:
    free(maps);
    msc_pair_graph_free(out);
    return rc;
}
