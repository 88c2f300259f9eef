/* The exhaustive baseline ("exponential" in Sec. 7): the exact minimum of
 * Eq. 1 over all prod(n_m) paths, by depth-first branch and bound, with the
 * prices every method uses: a consecutive pair costs its candidate's D, any
 * other pair (k, l) the price of its composed extremity map (Eq. 3,
 * path_price.h).
 *
 * A node at level L fixes the maps among shapes 0..L; the prices of their
 * pairs sum to S. Prices are >= 0, so S plus a lower bound for every pair not
 * yet reached bounds all completions. Per pair (k, l): for l = k+1 the least
 * D among the candidates of G[k]; for longer gaps the least price of any map
 * a sub-path from k to l can induce. Those maps are the products of the
 * candidates' extremity maps, at most N! per pair; they are priced up front,
 * gap by gap while the work fits a budget (bound 0 beyond), in parallel, so
 * that the search then finds the prices it needs in the memo. The incumbent
 * starts as the caller's path (dp's); children are priced in ascending order
 * of their own D, each child's new pairs given up as soon as it is beaten,
 * and visited by ascending price.
 *
 * Threads split the root's children and share the incumbent and the memo.
 * Exactness, and so the same answer for any thread count: partial sums differ
 * from Eq. 1's pair-order sum only by rounding, so a subtree is cut only when
 * its bound exceeds the incumbent by a relative 1e-9, and a complete path
 * replaces the incumbent only after msc_path_price computes its D exactly as
 * every method's D is computed; ties go to the lexicographically smallest
 * choice vector. Still exponential in M: where many paths cost nearly the
 * same (symmetric shapes, heavy noise) many nodes survive until the last
 * levels. M is capped, and progress can cancel. */
#include "path/path_impl.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "msc/parallel.h"
#include "util/perm.h"

#define EX_MAX_SHAPES 12
#define EX_SLACK 1e-9
#define EX_CANCEL_EVERY 4096

typedef struct ex_child {
    double inc; /* price of the pairs the child adds */
    int j;      /* candidate index */
} ex_child;

/* The problem, precomputed once and read by every thread, and the shared
 * incumbent. */
typedef struct ex_problem {
    const msc_pair_graph *G;
    int M, ne, npairs, cap;
    msc_prices *pm;
    size_t *first;  /* M-1: graph m's first slot in by_D */
    int *by_D;      /* per graph, its candidate indices by ascending D */
    double *lb;     /* M*M: lower bound of the price of pair (k, l) at
                       [k*M + l] */
    double *lbs;    /* M*M: sum of lb[k'][l] over k <= k' <= l-2 at [k*M + l] */
    double *rest;   /* M: sum of lb over the pairs (k, l) with l > L at [L] */
    const msc_progress *prog;
    pthread_mutex_t mu; /* guards everything below */
    int *best;
    double best_D;      /* the incumbent's D, as msc_path_price has it */
    int done0, cancelled;
} ex_problem;

/* One thread's search state. */
typedef struct ex_search {
    ex_problem *x;
    int *ext;       /* level L: composed maps k -> L, k < L, at
                       [(L(L-1)/2 + k) * ne] */
    ex_child *kids; /* (M-1)*cap */
    int *cur;       /* M-1: choices on the way to the node */
    int *leaf_ext;  /* npairs*ne: a complete path's composed maps */
    double *leaf_D; /* npairs: and their prices */
    double best_D;  /* copy of the shared incumbent's D */
    long nodes;
} ex_search;

static int *ex_ext(const ex_search *s, int L, int k)
{
    return s->ext + ((size_t)L * (L - 1) / 2 + k) * s->x->ne;
}

static int cmp_child(const void *a, const void *b)
{
    const ex_child *p = a, *q = b;
    if (p->inc != q->inc)
        return p->inc < q->inc ? -1 : 1;
    return (p->j > q->j) - (p->j < q->j);
}

/* ---- lower bounds of the pairs ------------------------------------------ */

/* Distinct extremity maps from some shape k to shape k+g, ne ints each. */
typedef struct ex_reach {
    int *perm;
    int n, cap;
} ex_reach;

/* next = the distinct maps step o pi, pi in cur, step the map of a candidate
 * of G[m]. seen: a clear bitset over the N! ranks, left clear. */
static int reach_step(const ex_problem *x, int m, const ex_reach *cur,
                      ex_reach *next, unsigned char *seen)
{
    int ne = x->ne, q[MSC_MAX_EXT];
    next->n = 0;
    for (int i = 0; i < cur->n; i++)
        for (int j = 0; j < x->G[m].n; j++) {
            msc_perm_compose(x->G[m].c[j].map.perm, cur->perm + (size_t)i * ne,
                             ne, q);
            int r = msc_perm_rank(q, ne);
            if (seen[r >> 3] & (1u << (r & 7)))
                continue;
            seen[r >> 3] |= (unsigned char)(1u << (r & 7));
            if (next->n == next->cap) {
                int cap = next->cap ? 2 * next->cap : 64;
                int *p = realloc(next->perm, (size_t)cap * ne * sizeof *p);
                if (!p)
                    return MSC_ENOMEM;
                next->perm = p;
                next->cap = cap;
            }
            memcpy(next->perm + (size_t)next->n++ * ne, q,
                   (size_t)ne * sizeof *q);
        }
    for (int i = 0; i < next->n; i++) {
        int r = msc_perm_rank(next->perm + (size_t)i * ne, ne);
        seen[r >> 3] &= (unsigned char)~(1u << (r & 7));
    }
    return MSC_OK;
}

/* lb[k][k+g] for gap g >= 2 from the maps each k reaches (reach[k], gap
 * g-1, replaced by those of gap g): the least price of every map of gap g,
 * if pricing them fits the budget (cost per map), which it then spends;
 * otherwise *over = 1 and nothing is priced. */
static int lb_gap(ex_problem *x, int g, ex_reach *reach, ex_reach *next,
                  unsigned char *seen, double *budget, double cost,
                  int nthreads, int *over, msc_err *err)
{
    int M = x->M;
    double total = 0;
    *over = 0;
    for (int k = 0; k + g < M; k++) {
        if (reach_step(x, k + g - 1, &reach[k], &next[k], seen))
            return msc_fail(err, MSC_ENOMEM, "path: out of memory for the "
                            "bounds of the exhaustive search");
        total += next[k].n;
    }
    if (total * cost > *budget) {
        *over = 1;
        return MSC_OK;
    }
    *budget -= total * cost;
    int rc = MSC_OK;
    for (int k = 0; k + g < M && !rc; k++)
        for (int i = 0; i < next[k].n && !rc; i++)
            rc = msc_prices_want(x->pm, k, k + g,
                                 next[k].perm + (size_t)i * x->ne, err);
    if (!rc)
        rc = msc_prices_settle(x->pm, nthreads, err);
    for (int k = 0; k + g < M && !rc; k++) {
        double lo = INFINITY, d;
        for (int i = 0; i < next[k].n && !rc; i++) {
            rc = msc_prices_get(x->pm, k, k + g,
                                next[k].perm + (size_t)i * x->ne, &d, err);
            if (!rc && d < lo)
                lo = d;
        }
        x->lb[(size_t)k * M + k + g] = lo;
        ex_reach t = reach[k];
        reach[k] = next[k];
        next[k] = t;
    }
    return rc;
}

static int lb_compute(ex_problem *x, double budget, int ns, int nthreads,
                      msc_err *err)
{
    int M = x->M, ne = x->ne;
    size_t nfact = 1;
    for (int i = 2; i <= ne; i++)
        nfact *= (size_t)i;
    for (size_t i = 0; i < (size_t)M * M; i++)
        x->lb[i] = 0;
    for (int k = 0; k < M - 1; k++) {
        double *lb1 = &x->lb[(size_t)k * M + k + 1];
        *lb1 = INFINITY;
        for (int j = 0; j < x->G[k].n; j++)
            if (x->G[k].c[j].D < *lb1)
                *lb1 = x->G[k].c[j].D;
    }
    ex_reach *reach = calloc((size_t)M, sizeof *reach);
    ex_reach *next = calloc((size_t)M, sizeof *next);
    unsigned char *seen = calloc(nfact / 8 + 1, 1);
    int ident[MSC_MAX_EXT], rc = reach && next && seen ? MSC_OK : MSC_ENOMEM;
    for (int i = 0; i < ne; i++)
        ident[i] = i;
    ex_reach start = {.perm = ident, .n = 1, .cap = 1};
    for (int k = 0; k < M - 1 && !rc; k++)
        rc = reach_step(x, k, &start, &reach[k], seen);
    if (rc)
        rc = msc_fail(err, MSC_ENOMEM, "path: out of memory for the bounds "
                      "of the exhaustive search");
    int over = 0;
    for (int g = 2; g < M && !rc && !over; g++)
        rc = lb_gap(x, g, reach, next, seen, &budget, (double)ns * ns,
                    nthreads, &over, err);
    for (int k = 0; reach && next && k < M; k++) {
        free(reach[k].perm);
        free(next[k].perm);
    }
    free(reach);
    free(next);
    free(seen);
    for (int l = 1; l < M; l++) {
        x->lbs[(size_t)(l - 1) * M + l] = 0;
        for (int k = l - 2; k >= 0; k--)
            x->lbs[(size_t)k * M + l] =
                x->lbs[(size_t)(k + 1) * M + l] + x->lb[(size_t)k * M + l];
    }
    for (int L = 0; L < M; L++) {
        x->rest[L] = 0;
        for (int l = L + 1; l < M; l++)
            for (int k = 0; k < l; k++)
                x->rest[L] += x->lb[(size_t)k * M + l];
    }
    return rc;
}

/* ---- search ------------------------------------------------------------- */

static int ex_beaten(const ex_search *s, double sum)
{
    return sum / s->x->npairs > s->best_D * (1 + EX_SLACK);
}

static int lex_less(const int *a, const int *b, int n)
{
    for (int i = 0; i < n; i++)
        if (a[i] != b[i])
            return a[i] < b[i];
    return 0;
}

/* Re-reads the incumbent; every EX_CANCEL_EVERY calls also asks progress
 * whether to go on. */
static int ex_sync(ex_search *s, int ask, msc_err *err)
{
    ex_problem *x = s->x;
    pthread_mutex_lock(&x->mu);
    if (ask && !x->cancelled && x->prog && x->prog->fn &&
        x->prog->fn(x->prog->ctx, MSC_STAGE_PATH, x->done0, x->G[0].n))
        x->cancelled = 1;
    s->best_D = x->best_D;
    int stop = x->cancelled;
    pthread_mutex_unlock(&x->mu);
    return stop ? msc_fail(err, MSC_ECANCELLED, "path: cancelled") : MSC_OK;
}

/* A complete path within slack of the incumbent: price it exactly. */
static int ex_leaf(ex_search *s, msc_err *err)
{
    ex_problem *x = s->x;
    double D;
    msc_path_compose_ext(x->G, x->M, s->cur, s->leaf_ext);
    int rc = msc_path_price(x->G, x->M, s->cur, s->leaf_ext, x->pm, s->leaf_D,
                            &D, err);
    if (rc)
        return rc;
    pthread_mutex_lock(&x->mu);
    if (D < x->best_D ||
        (D == x->best_D && lex_less(s->cur, x->best, x->M - 1))) {
        x->best_D = D;
        memcpy(x->best, s->cur, (size_t)(x->M - 1) * sizeof *x->best);
    }
    s->best_D = x->best_D;
    pthread_mutex_unlock(&x->mu);
    return MSC_OK;
}

/* Prices child j of a node at level L whose reached pairs sum to S: its D
 * plus the L pairs (k, L+1), k < L, the longest gaps (loosest bounds) first,
 * given up as soon as the child is beaten (*live = 0). */
static int price_child(const ex_search *s, int L, int j, double S,
                       ex_child *out, int *live, msc_err *err)
{
    const ex_problem *x = s->x;
    const int *pj = x->G[L].c[j].map.perm;
    double known = x->G[L].c[j].D, d;
    int perm[MSC_MAX_EXT];
    *live = 0;
    for (int k = 0;; k++) {
        double pending = x->lbs[(size_t)k * x->M + L + 1];
        if (ex_beaten(s, S + known + pending + x->rest[L + 1]))
            return MSC_OK;
        if (k == L)
            break;
        msc_perm_compose(pj, ex_ext(s, L, k), x->ne, perm);
        int rc = msc_prices_get(x->pm, k, L + 1, perm, &d, err);
        if (rc)
            return rc;
        known += d;
    }
    out->inc = known;
    out->j = j;
    *live = 1;
    return MSC_OK;
}

static int ex_expand(ex_search *s, int L, double S, msc_err *err);

/* Takes candidate j of G[L] below the node at level L, the pairs among
 * shapes 0..L+1 summing to S: completes the path or descends. */
static int ex_visit(ex_search *s, int L, int j, double S, msc_err *err)
{
    const ex_problem *x = s->x;
    const int *pj = x->G[L].c[j].map.perm;
    s->cur[L] = j;
    if (L + 1 == x->M - 1)
        return ex_leaf(s, err);
    for (int k = 0; k < L; k++)
        msc_perm_compose(pj, ex_ext(s, L, k), x->ne, ex_ext(s, L + 1, k));
    memcpy(ex_ext(s, L + 1, L), pj, (size_t)x->ne * sizeof *pj);
    return ex_expand(s, L + 1, S, err);
}

/* Expands the node at level L (L >= 1) whose reached pairs sum to S: its
 * children are the candidates of G[L]. */
static int ex_expand(ex_search *s, int L, double S, msc_err *err)
{
    const ex_problem *x = s->x;
    int n = x->G[L].n, live = 0, ok;
    ex_child *kids = s->kids + (size_t)L * x->cap;
    int rc = ex_sync(s, ++s->nodes % EX_CANCEL_EVERY == 0, err);
    double pending = x->lbs[(size_t)0 * x->M + L + 1] + x->rest[L + 1];
    for (int o = 0; o < n && !rc; o++) {
        int j = x->by_D[x->first[L] + o];
        /* Grows with the child's D: every later child is beaten too. */
        if (ex_beaten(s, S + x->G[L].c[j].D + pending))
            break;
        rc = price_child(s, L, j, S, &kids[live], &ok, err);
        live += ok;
    }
    qsort(kids, (size_t)live, sizeof *kids, cmp_child);
    for (int o = 0; o < live && !rc; o++) {
        double Sj = S + kids[o].inc;
        /* Grows with the child's price: every later child is beaten too. */
        if (ex_beaten(s, Sj + x->rest[L + 1]))
            break;
        rc = ex_visit(s, L, kids[o].j, Sj, err);
    }
    return rc;
}

static void search_free(ex_search *s)
{
    free(s->ext);
    free(s->kids);
    free(s->cur);
    free(s->leaf_ext);
    free(s->leaf_D);
}

static int search_init(ex_search *s, ex_problem *x)
{
    int M = x->M;
    memset(s, 0, sizeof *s);
    s->x = x;
    s->ext = malloc((size_t)M * (M - 1) / 2 * x->ne * sizeof *s->ext);
    s->kids = malloc((size_t)(M - 1) * x->cap * sizeof *s->kids);
    s->cur = malloc((size_t)(M - 1) * sizeof *s->cur);
    s->leaf_ext = malloc((size_t)x->npairs * x->ne * sizeof *s->leaf_ext);
    s->leaf_D = malloc((size_t)x->npairs * sizeof *s->leaf_D);
    if (!s->ext || !s->kids || !s->cur || !s->leaf_ext || !s->leaf_D) {
        search_free(s);
        return MSC_ENOMEM;
    }
    return MSC_OK;
}

/* Task i of the parallel search: the subtree of the root's i-th child in
 * order of D. */
static int root_task(void *ctx, int i, msc_err *err)
{
    ex_problem *x = ctx;
    ex_search s;
    if (search_init(&s, x))
        return msc_fail(err, MSC_ENOMEM, "path: out of memory for exhaustive "
                        "search");
    int j = x->by_D[x->first[0] + i];
    double S = x->G[0].c[j].D;
    int rc = ex_sync(&s, 0, err);
    if (!rc && !ex_beaten(&s, S + x->rest[1]))
        rc = ex_visit(&s, 0, j, S, err);
    search_free(&s);
    pthread_mutex_lock(&x->mu);
    x->done0++;
    if (!rc && !x->cancelled && x->prog && x->prog->fn &&
        x->prog->fn(x->prog->ctx, MSC_STAGE_PATH, x->done0, x->G[0].n))
        x->cancelled = 1;
    if (!rc && x->cancelled)
        rc = msc_fail(err, MSC_ECANCELLED, "path: cancelled");
    pthread_mutex_unlock(&x->mu);
    return rc;
}

/* ---- setup -------------------------------------------------------------- */

static void problem_free(ex_problem *x)
{
    free(x->first);
    free(x->by_D);
    free(x->lb);
    free(x->lbs);
    free(x->rest);
    free(x->best);
}

/* Graph m's candidates by ascending D (ties: index). */
static void order_graph(ex_problem *x, int m, ex_child *scratch)
{
    const msc_pair_graph *g = &x->G[m];
    for (int j = 0; j < g->n; j++) {
        scratch[j].inc = g->c[j].D;
        scratch[j].j = j;
    }
    qsort(scratch, (size_t)g->n, sizeof *scratch, cmp_child);
    for (int o = 0; o < g->n; o++)
        x->by_D[x->first[m] + o] = scratch[o].j;
}

static int problem_init(ex_problem *x)
{
    int M = x->M;
    size_t nc = 0;
    x->first = malloc((size_t)(M - 1) * sizeof *x->first);
    if (!x->first)
        return MSC_ENOMEM;
    for (int m = 0; m < M - 1; m++) {
        x->first[m] = nc;
        nc += (size_t)x->G[m].n;
        if (x->G[m].n > x->cap)
            x->cap = x->G[m].n;
    }
    x->by_D = malloc(nc * sizeof *x->by_D);
    x->lb = malloc((size_t)M * M * sizeof *x->lb);
    x->lbs = malloc((size_t)M * M * sizeof *x->lbs);
    x->rest = malloc((size_t)M * sizeof *x->rest);
    x->best = malloc((size_t)(M - 1) * sizeof *x->best);
    ex_child *scratch = malloc((size_t)x->cap * sizeof *scratch);
    int rc = x->by_D && x->lb && x->lbs && x->rest && x->best && scratch
                 ? MSC_OK
                 : MSC_ENOMEM;
    for (int m = 0; !rc && m < M - 1; m++)
        order_graph(x, m, scratch);
    free(scratch);
    return rc;
}

/* The incumbent: the start path, priced. */
static int start_incumbent(ex_problem *x, const int *start, msc_err *err)
{
    int *ext = malloc((size_t)x->npairs * x->ne * sizeof *ext);
    double *pair_D = malloc((size_t)x->npairs * sizeof *pair_D);
    int rc = ext && pair_D ? MSC_OK
                           : msc_fail(err, MSC_ENOMEM, "path: out of memory "
                                      "for exhaustive search");
    if (!rc) {
        msc_path_compose_ext(x->G, x->M, start, ext);
        rc = msc_path_price(x->G, x->M, start, ext, x->pm, pair_D, &x->best_D,
                            err);
    }
    memcpy(x->best, start, (size_t)(x->M - 1) * sizeof *start);
    free(ext);
    free(pair_D);
    return rc;
}

int msc_path_exhaustive(const msc_profile *const *P, const msc_pair_graph *G,
                        int M, const int *start, double lb_budget,
                        int nthreads, const msc_progress *prog,
                        msc_prices *pm, int *choice, msc_err *err)
{
    if (M > EX_MAX_SHAPES)
        return msc_fail(err, MSC_ELIMIT, "path: exhaustive search over %d "
                        "shapes is exponential in the number of shapes; it "
                        "allows at most %d (use dp for more)", M,
                        EX_MAX_SHAPES);
    ex_problem x = {.G = G, .M = M, .ne = P[0]->n_ext,
                    .npairs = msc_npairs(M), .pm = pm, .prog = prog};
    int rc = problem_init(&x)
                 ? msc_fail(err, MSC_ENOMEM, "path: out of memory for "
                            "exhaustive search over %d shapes", M)
                 : MSC_OK;
    if (!rc)
        rc = lb_compute(&x, lb_budget, P[0]->n_samples, nthreads, err);
    if (!rc)
        rc = start_incumbent(&x, start, err);
    if (!rc) {
        pthread_mutex_init(&x.mu, NULL);
        rc = msc_parallel_for(G[0].n, nthreads, root_task, &x, MSC_STAGE_PATH,
                              NULL, err);
        pthread_mutex_destroy(&x.mu);
    }
    if (!rc)
        memcpy(choice, x.best, (size_t)(M - 1) * sizeof *choice);
    problem_free(&x);
    return rc;
}
