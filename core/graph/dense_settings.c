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
#include "graph/dense_settings.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "msc/blas_single_thread.h"
#include "msc/parallel.h"

/* The first is the weight that fixed front-to-back mirrored torsos in an
 * independent prototype; two rounds of refinement do as well as three on
 * the Sumner sets, in two thirds of the time. */
static const msc_dense_opts refined_settings[] = {
    {.orient_weight = 0.1, .refine_rounds = 2},
    {.orient_weight = 0.05, .refine_rounds = 2},
};

#define N_REFINED ((int)(sizeof refined_settings / sizeof *refined_settings))
_Static_assert(N_REFINED <= MSC_MAX_DENSE_SETTINGS, "room for each setting");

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

/* The settings' stage 3, run by msc_parallel_for over the settings. */
typedef struct settings_run {
    msc_variant v;
    const msc_pair_graph *G;
    int npairs, n, threads_each;
    msc_setting_finish finish;
    void *ctx;
    const msc_progress *outer; /* NULL: none */
    pthread_mutex_t mu;        /* serializes outer, guards done */
    int done[MSC_MAX_DENSE_SETTINGS];
    msc_result r[MSC_MAX_DENSE_SETTINGS];
    int have[MSC_MAX_DENSE_SETTINGS];
} settings_run;

/* Setting s's progress: the units of all settings so far, of n times its
 * total. */
typedef struct setting_progress {
    settings_run *run;
    int s;
} setting_progress;

static int spread(void *ctx, int stage, int done, int total)
{
    setting_progress *sp = ctx;
    settings_run *run = sp->run;
    pthread_mutex_lock(&run->mu);
    run->done[sp->s] = done;
    int sum = 0;
    for (int i = 0; i < run->n; i++)
        sum += run->done[i];
    int rc = run->outer->fn(run->outer->ctx, stage, sum, run->n * total);
    pthread_mutex_unlock(&run->mu);
    return rc;
}

static int run_setting(void *ctx, int s, msc_err *err)
{
    settings_run *run = ctx;
    msc_pair_graph *view = calloc((size_t)(run->npairs > 0 ? run->npairs : 1),
                                  sizeof *view);
    if (!view)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d pair graphs",
                        run->npairs);
    int rc = setting_view(run->G, run->npairs, s, view, err);
    setting_progress sp = {run, s};
    msc_progress p = {spread, &sp};
    const msc_dense_opts *opts = msc_variant_dense_opts(run->v, s);
    if (!rc)
        rc = run->finish(run->ctx, view, opts, run->threads_each,
                         run->outer ? &p : NULL, &run->r[s], err);
    if (!rc) {
        run->r[s].orient_weight = opts ? opts->orient_weight : 0;
        run->have[s] = 1;
    }
    for (int i = 0; i < run->npairs; i++)
        free(view[i].c);
    free(view);
    return rc;
}

int msc_dense_settings_finish(msc_variant v, const msc_pair_graph *G,
                              int npairs, msc_setting_finish finish,
                              void *ctx, int nthreads,
                              const msc_progress *prog, msc_result *out,
                              msc_err *err)
{
    memset(out, 0, sizeof *out);
    int n = msc_variant_dense_count(v);
    if (nthreads < 1)
        nthreads = 1;
    /* at once only on a single-threaded BLAS (as mscd runs it): two
     * settings calling a threaded OpenBLAS at once ran slower than one
     * after the other (16 centaurs: 0.31 s against 0.11 s) */
    int at_once = nthreads >= n && msc_blas_is_single_thread() ? n : 1;
    settings_run run = {.v = v, .G = G, .npairs = npairs, .n = n,
                        .threads_each = nthreads / at_once, .finish = finish,
                        .ctx = ctx,
                        .outer = prog && prog->fn ? prog : NULL};
    pthread_mutex_init(&run.mu, NULL);
    int rc = msc_parallel_for(n, at_once, run_setting, &run, 0, NULL, err);
    pthread_mutex_destroy(&run.mu);
    int best = -1;
    for (int s = 0; !rc && s < n; s++)
        if (best < 0 || run.r[s].D < run.r[best].D)
            best = s;
    for (int s = 0; s < n; s++) {
        if (s == best)
            *out = run.r[s];
        else if (run.have[s])
            msc_result_free(&run.r[s]);
    }
    return rc;
}
