/* The refined variant's orientation weights and the choice of result among
 * them by D (dense_settings.h).
 *
 * Why several: the orientation term's weight decides which candidate maps
 * survive, and the best weight differs from one collection to the next. On
 * the Sumner sets 0.1 gives D_grd .059 / .077 / .076 (horse / cat / lion)
 * and 0.05 gives .083 / .082 / .069; on 71 synthetic humanoids 0.05 is the
 * better one. In every one of these collections, and in 11 of 12 synthetic
 * ones (bench_methods, two seeds), the weight whose final, synchronized
 * result had the lower D had the lower (or an equal) D_grd: a map set
 * with flipped pairs synchronizes into maps that distort more. Choosing by
 * the final D is the paper's objective (Eq. 1); choosing per pair, or by
 * stage 2's D, does not work (each picks the smallest weight, whose
 * pairwise maps distort least before synchronization). Weight 0.2 never
 * won by more than noise, so two weights are tried, at about 1.6 times the
 * cost of stages 2 and 3 (stage 2 shares what it can between them:
 * msc_graph_pair_settings). */
#include "dense_settings.h"

#include <stdlib.h>
#include <string.h>

/* The first is the weight that fixed front-to-back mirrored torsos in an
 * independent prototype; two rounds of refinement do as well as three on
 * the Sumner sets, in two thirds of the time. */
static const msc_dense_opts refined_settings[] = {
    {.orient_weight = 0.1, .refine_rounds = 2},
    {.orient_weight = 0.05, .refine_rounds = 2},
};

#define N_REFINED ((int)(sizeof refined_settings / sizeof *refined_settings))

int msc_variant_dense_count(msc_variant v)
{
    return v == MSC_VARIANT_PAPER ? 1 : N_REFINED;
}

const msc_dense_opts *msc_variant_dense_opts(msc_variant v, int s)
{
    return v == MSC_VARIANT_PAPER || s < 0 || s >= N_REFINED
               ? NULL : &refined_settings[s];
}

int msc_dense_settings_append(msc_pair_graph *g, msc_pair_graph *more, int s,
                              msc_err *err)
{
    for (int i = 0; i < more->n; i++)
        more->c[i].setting = s;
    if (g->n == 0) {
        free(g->c);
        *g = *more;
        memset(more, 0, sizeof *more);
        return MSC_OK;
    }
    msc_candidate *c = realloc(g->c, (size_t)(g->n + more->n) * sizeof *c);
    if (!c) {
        msc_pair_graph_free(g);
        msc_pair_graph_free(more);
        return msc_fail(err, MSC_ENOMEM, "pair graph: no memory for %d "
                        "candidates", g->n + more->n);
    }
    memcpy(c + g->n, more->c, (size_t)more->n * sizeof *c);
    g->c = c;
    g->n += more->n;
    free(more->c);
    memset(more, 0, sizeof *more);
    return MSC_OK;
}

/* view[i]: pair i's candidates of setting s, copied by value. */
static int setting_view(const msc_pair_graph *G, int npairs, int s,
                        msc_pair_graph *view, msc_err *err)
{
    for (int i = 0; i < npairs; i++) {
        view[i] = (msc_pair_graph){.n_ext = G[i].n_ext,
                                   .n_samples = G[i].n_samples};
        view[i].c = malloc((size_t)(G[i].n > 0 ? G[i].n : 1) *
                           sizeof *view[i].c);
        if (!view[i].c)
            return msc_fail(err, MSC_ENOMEM, "no memory for pair graph %d",
                            i);
        for (int j = 0; j < G[i].n; j++)
            if (G[i].c[j].setting == s)
                view[i].c[view[i].n++] = G[i].c[j];
        if (view[i].n == 0)
            return msc_fail(err, MSC_EINPUT, "pair graph %d has no candidate "
                            "of dense setting %d; stage 2 must match every "
                            "setting", i, s);
    }
    return MSC_OK;
}

/* Setting s of n reports its units after those of the settings before. */
typedef struct spread_progress {
    const msc_progress *outer;
    int s, n;
} spread_progress;

static int spread(void *ctx, int stage, int done, int total)
{
    spread_progress *sp = ctx;
    return sp->outer->fn(sp->outer->ctx, stage, sp->s * total + done,
                         sp->n * total);
}

int msc_dense_settings_finish(msc_variant v, const msc_pair_graph *G,
                              int npairs, msc_setting_finish finish,
                              void *ctx, const msc_progress *prog,
                              msc_result *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int n = msc_variant_dense_count(v);
    msc_pair_graph *view = calloc((size_t)(npairs > 0 ? npairs : 1),
                                  sizeof *view);
    if (!view)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d pair graphs",
                        npairs);
    int rc = MSC_OK, have = 0;
    for (int s = 0; !rc && s < n; s++) {
        rc = setting_view(G, npairs, s, view, err);
        spread_progress sp = {prog, s, n};
        msc_progress p = {spread, &sp};
        msc_result r;
        const msc_dense_opts *opts = msc_variant_dense_opts(v, s);
        if (!rc)
            rc = finish(ctx, view, opts, prog && prog->fn ? &p : NULL, &r,
                        err);
        if (!rc)
            r.orient_weight = opts ? opts->orient_weight : 0;
        if (!rc && (!have || r.D < out->D)) {
            if (have)
                msc_result_free(out);
            *out = r;
            have = 1;
        } else if (!rc) {
            msc_result_free(&r);
        }
        for (int i = 0; i < npairs; i++) {
            free(view[i].c);
            view[i] = (msc_pair_graph){0};
        }
    }
    free(view);
    if (rc && have)
        msc_result_free(out);
    return rc;
}
