/* The exhaustive baseline ("exponential" in Sec. 7): the exact minimum of
 * Eq. 1 over all prod(n_m) paths, by depth-first branch and bound.
 *
 * In the indexing of any one shape, every pairwise distortion is an L1
 * distance between two packed geodesic matrices (D_kl = ||A_k - A_l||, A_k
 * shape k's matrix seen through the composed map). A node at level L fixes
 * the maps among shapes 0..L; their summed distortion S is a lower bound for
 * all completions (every term is >= 0). Added to it, for each shape l not yet
 * reached:
 *  - the pairs (k <= L, l) cost at least min over ANY matrix X of
 *    sum_k ||A_k - X||, which per entry is the spread of the L+1 values about
 *    their median ("median bound"; kept per entry along the search, so a
 *    child's costs one pass). It is never below the triangle inequality's
 *    S / L, which serves where the median bound is not yet known;
 *  - per pair (k, l), the minimum of D(psi_kl) over all sub-paths from k to
 *    l, computed exactly for short gaps l-k within a work budget, 0 beyond;
 *    this also bounds the pairs among unreached shapes.
 * The incumbent starts as the caller's path (dp's); children are priced in
 * ascending order of their own D, each new pair's price given up as soon as
 * the child is beaten, and visited by ascending price.
 *
 * Threads split the root's children and share the incumbent. Exactness, and
 * so the same answer for any thread count: the bounds use the pricing
 * kernel, which agrees with msc_diso up to rounding, so a subtree is cut only
 * when its bound exceeds the incumbent by a relative 1e-9, and a complete
 * path replaces the incumbent only after msc_result_from_path recomputes its
 * D exactly as every method's D is computed; ties go to the lexicographically
 * smallest choice vector. Still exponential in M: on collections where many
 * paths cost nearly the same (symmetric shapes, heavy noise) most nodes
 * survive until the last levels. M is capped, and progress can cancel. */
#include "path_impl.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "parallel.h"
#include "result.h"

#define EX_MAX_SHAPES 12
#define EX_SLACK 1e-9
#define EX_CANCEL_EVERY 4096

typedef struct ex_child {
    double inc; /* price of the pairs the child adds */
    double mc;  /* its median bound */
    int j;      /* candidate index */
} ex_child;

/* The problem, precomputed once and read by every thread, and the shared
 * incumbent. */
typedef struct ex_problem {
    const msc_profile *const *P;
    const msc_pair_graph *G;
    int M, npairs, cap;
    msc_pack pk;
    size_t *first;  /* M-1: graph m's first slot in by_D, H and E */
    int *by_D;      /* per graph, its candidate indices by ascending D */
    double *H;      /* per candidate of G[m]: shape m+1 seen from shape m */
    int *E;         /* per candidate of G[m]: entry map seeing a matrix of
                       shape m from shape m+1 */
    double *own;    /* M: each shape's matrix in its own indexing */
    double *lb;     /* M*M: lower bound of D(psi_kl) at [k*M + l] */
    double *lbK;    /* M*M: at level L, sum_{k<=L} lb[k][l] at [L*M + l] */
    double *ff;     /* M: at level L, sum of lb over pairs of unreached shapes */
    const msc_progress *prog;
    pthread_mutex_t mu; /* guards everything below */
    int *best;
    double best_D;      /* the incumbent's D, as msc_result_from_path has it */
    int done0, cancelled;
} ex_problem;

/* One thread's search state, per level L (a node whose last shape is L). */
typedef struct ex_search {
    ex_problem *x;
    double *F;      /* level L: shapes 0..L-1 seen from shape L */
    double *V;      /* level L: per entry, the L+1 values of shapes 0..L sorted */
    double *lo, *hi; /* level L: per entry, the median interval of those */
    double *mc;     /* M: level L's median bound */
    double *width;  /* M: level L's sum of hi - lo */
    ex_child *kids; /* (M-1)*cap */
    int *cur;       /* M-1: choices on the way to the node */
    double best_D;  /* copy of the shared incumbent's D */
    long nodes;
} ex_search;

static const double *ex_H(const ex_problem *x, int m, int j)
{
    return x->H + (x->first[m] + (size_t)j) * x->pk.len;
}

static const int *ex_E(const ex_problem *x, int m, int j)
{
    return x->E + (x->first[m] + (size_t)j) * x->pk.len;
}

static double *ex_F(const ex_search *s, int L, int k)
{
    return s->F + ((size_t)L * (L - 1) / 2 + k) * s->x->pk.len;
}

static double *ex_V(const ex_search *s, int L)
{
    return s->V + (size_t)L * (L + 1) / 2 * s->x->pk.len;
}

static int cmp_child(const void *a, const void *b)
{
    const ex_child *p = a, *q = b;
    if (p->inc != q->inc)
        return p->inc < q->inc ? -1 : 1;
    return (p->j > q->j) - (p->j < q->j);
}

/* ---- lower bounds precomputed for pairs --------------------------------- */

/* F + (t-1)*len: shape k seen from shape k+t through some sub-path. Prices
 * its extensions into lb[k][k+t+1], recursing up to gap gmax. */
static void lb_walk(ex_problem *x, int k, int t, int gmax, double *F)
{
    int m = k + t;
    size_t len = x->pk.len;
    const double *Ft = F + (size_t)(t - 1) * len;
    double *lb = &x->lb[(size_t)k * x->M + m + 1];
    for (int j = 0; j < x->G[m].n; j++) {
        double d = x->pk.scale * msc_pack_l1(&x->pk, Ft, ex_H(x, m, j));
        if (d < *lb)
            *lb = d;
        if (t + 1 < gmax && m + 1 < x->M - 1) {
            msc_pack_gather(&x->pk, Ft, ex_E(x, m, j), F + (size_t)t * len);
            lb_walk(x, k, t + 1, gmax, F);
        }
    }
}

/* Largest gap whose exact sub-path minima fit in the budget. */
static int lb_gap(const ex_problem *x, double budget)
{
    int gmax = 1;
    for (int g = 2; g < x->M; g++) {
        double work = 0;
        for (int k = 0; k + g < x->M; k++) {
            double paths = 1;
            for (int m = k; m < k + g; m++)
                paths *= x->G[m].n;
            work += paths;
        }
        if (work * (double)x->pk.len > budget)
            break;
        gmax = g;
    }
    return gmax;
}

static int lb_compute(ex_problem *x, double budget)
{
    int M = x->M, gmax = lb_gap(x, budget);
    double *F = malloc((size_t)gmax * x->pk.len * sizeof *F);
    if (!F)
        return MSC_ENOMEM;
    for (size_t i = 0; i < (size_t)M * M; i++)
        x->lb[i] = 0;
    for (int k = 0; k < M - 1; k++) {
        for (int l = k + 1; l <= k + gmax && l < M; l++)
            x->lb[(size_t)k * M + l] = INFINITY;
        for (int i = 0; i < x->G[k].n; i++) {
            double *lb1 = &x->lb[(size_t)k * M + k + 1];
            if (x->G[k].c[i].D < *lb1)
                *lb1 = x->G[k].c[i].D;
            if (gmax > 1 && k + 1 < M - 1) {
                msc_pack_gather(&x->pk, x->own + (size_t)k * x->pk.len,
                                ex_E(x, k, i), F);
                lb_walk(x, k, 1, gmax, F);
            }
        }
    }
    for (int L = 0; L < M; L++) {
        x->ff[L] = 0;
        for (int l = L + 1; l < M; l++) {
            double s = 0;
            for (int k = 0; k <= L; k++)
                s += x->lb[(size_t)k * M + l];
            x->lbK[(size_t)L * M + l] = s;
            for (int l2 = l + 1; l2 < M; l2++)
                x->ff[L] += x->lb[(size_t)l * M + l2];
        }
    }
    free(F);
    return MSC_OK;
}

/* ---- search ------------------------------------------------------------- */

/* Lower bound on the sum of all pair distortions below a node at level L
 * (L >= 1) whose reached pairs sum to S, mc its median bound (0: unknown). */
static double ex_bound(const ex_problem *x, int L, double S, double mc)
{
    double b = S + x->ff[L], tri = S / L, reach = mc > tri ? mc : tri;
    for (int l = L + 1; l < x->M; l++) {
        double lk = x->lbK[(size_t)L * x->M + l];
        b += lk > reach ? lk : reach;
    }
    return b;
}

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
    msc_result r;
    int rc = msc_result_from_path(x->P, x->G, x->M, s->cur, &r, err);
    if (rc)
        return rc;
    pthread_mutex_lock(&x->mu);
    if (r.D < x->best_D ||
        (r.D == x->best_D && lex_less(s->cur, x->best, x->M - 1))) {
        x->best_D = r.D;
        memcpy(x->best, s->cur, (size_t)(x->M - 1) * sizeof *x->best);
    }
    s->best_D = x->best_D;
    pthread_mutex_unlock(&x->mu);
    msc_result_free(&r);
    return MSC_OK;
}

/* Level L+1 from level L and candidate j of G[L]: every reached shape seen
 * from the new shape, and the sorted values with their median bound. */
static void ex_enter(ex_search *s, int L, int j)
{
    const ex_problem *x = s->x;
    size_t len = x->pk.len;
    const int *E = ex_E(x, L, j);
    for (int k = 0; k < L; k++)
        msc_pack_gather(&x->pk, ex_F(s, L, k), E, ex_F(s, L + 1, k));
    msc_pack_gather(&x->pk, x->own + (size_t)L * len, E, ex_F(s, L + 1, L));
    int n = L + 2; /* values per entry at level L+1 */
    const double *from = ex_V(s, L), *own = x->own + (size_t)(L + 1) * len;
    double *to = ex_V(s, L + 1), mc = 0, width = 0;
    for (size_t e = 0; e < len; e++) {
        const double *a = from + (size_t)E[e] * (n - 1);
        double *b = to + e * n, v = own[e];
        int i = 0;
        for (; i < n - 1 && a[i] <= v; i++)
            b[i] = a[i];
        b[i] = v;
        for (; i < n - 1; i++)
            b[i + 1] = a[i];
        s->lo[(L + 1) * len + e] = b[(n - 1) / 2];
        s->hi[(L + 1) * len + e] = b[n / 2];
        width += b[n / 2] - b[(n - 1) / 2];
        for (i = 0; i < n / 2; i++)
            mc += b[n - 1 - i] - b[i];
    }
    s->mc[L + 1] = x->pk.scale * mc;
    s->width[L + 1] = width;
}

/* The median bound of child j of a node at level L: the node's, plus how
 * far the child's new values fall outside the median intervals. The
 * distance from x to [lo, hi] is (|x - lo| + |x - hi| - (hi - lo)) / 2, so
 * two L1 passes. It bounds both the child's new pairs (their sum is
 * sum_k ||A_k - X|| with X the new shape) and, for each unreached shape, its
 * pairs with the child's reached shapes. */
static double child_mc(const ex_search *s, int L, int j)
{
    const ex_problem *x = s->x;
    size_t len = x->pk.len;
    const double *Hj = ex_H(x, L, j);
    double out = msc_pack_l1(&x->pk, s->lo + L * len, Hj) +
                 msc_pack_l1(&x->pk, s->hi + L * len, Hj) - s->width[L];
    return s->mc[L] + (out > 0 ? 0.5 * x->pk.scale * out : 0);
}

/* Prices child j of a node at level L: its D plus the L pairs (k, L+1),
 * k < L, the longest gaps (loosest bounds) first, given up as soon as the
 * child is beaten (returns 0). Until all are known, the new pairs cost at
 * least the known ones plus the others' lower bounds, and at least the
 * median bound. */
static int price_child(const ex_search *s, int L, int j, double S,
                       ex_child *out)
{
    const ex_problem *x = s->x;
    const double *Hj = ex_H(x, L, j);
    double known = x->G[L].c[j].D, rest = 0, mc = child_mc(s, L, j);
    for (int k = 0; k < L; k++)
        rest += x->lb[(size_t)k * x->M + L + 1];
    for (int k = 0;; k++) {
        double lo = known + rest > mc ? known + rest : mc;
        if (ex_beaten(s, ex_bound(x, L + 1, S + lo, mc)))
            return 0;
        if (k == L)
            break;
        rest -= x->lb[(size_t)k * x->M + L + 1];
        known += x->pk.scale * msc_pack_l1(&x->pk, ex_F(s, L, k), Hj);
    }
    out->inc = known;
    out->mc = mc;
    out->j = j;
    return 1;
}

static int ex_expand(ex_search *s, int L, double S, msc_err *err);

/* Child c of the node at level L, its reached pairs summing to S: prune it,
 * complete it or descend. */
static int ex_visit(ex_search *s, int L, const ex_child *c, double S,
                    msc_err *err)
{
    const ex_problem *x = s->x;
    if (ex_beaten(s, ex_bound(x, L + 1, S, c->mc)))
        return MSC_OK;
    s->cur[L] = c->j;
    if (L + 1 == x->M - 1)
        return ex_leaf(s, err);
    ex_enter(s, L, c->j);
    return ex_expand(s, L + 1, S, err);
}

/* Expands the node at level L (L >= 1) whose reached pairs sum to S: its
 * children are the candidates of G[L]. */
static int ex_expand(ex_search *s, int L, double S, msc_err *err)
{
    const ex_problem *x = s->x;
    int n = x->G[L].n, live = 0;
    ex_child *kids = s->kids + (size_t)L * x->cap;
    int rc = ex_sync(s, ++s->nodes % EX_CANCEL_EVERY == 0, err);
    if (rc)
        return rc;
    double rest = 0;
    for (int k = 0; k < L; k++)
        rest += x->lb[(size_t)k * x->M + L + 1];
    for (int o = 0; o < n; o++) {
        int j = x->by_D[x->first[L] + o];
        /* Grows with the child's D: every later child is beaten too. */
        if (ex_beaten(s, ex_bound(x, L + 1, S + x->G[L].c[j].D + rest, 0)))
            break;
        live += price_child(s, L, j, S, &kids[live]);
    }
    qsort(kids, (size_t)live, sizeof *kids, cmp_child);
    for (int o = 0; o < live && !rc; o++) {
        double Sj = S + kids[o].inc;
        /* Grows with the child's price: every later child is beaten too. */
        if (ex_beaten(s, ex_bound(x, L + 1, Sj, 0)))
            break;
        rc = ex_visit(s, L, &kids[o], Sj, err);
    }
    return rc;
}

static void search_free(ex_search *s)
{
    free(s->F);
    free(s->V);
    free(s->lo);
    free(s->hi);
    free(s->mc);
    free(s->width);
    free(s->kids);
    free(s->cur);
}

/* Level 0 (shape 0 alone): its one value per entry, median bound 0. */
static int search_init(ex_search *s, ex_problem *x)
{
    int M = x->M;
    size_t len = x->pk.len, tri = (size_t)M * (M + 1) / 2;
    memset(s, 0, sizeof *s);
    s->x = x;
    s->F = malloc(tri * len * sizeof *s->F);
    s->V = malloc(tri * len * sizeof *s->V);
    s->lo = malloc((size_t)M * len * sizeof *s->lo);
    s->hi = malloc((size_t)M * len * sizeof *s->hi);
    s->mc = calloc((size_t)M, sizeof *s->mc);
    s->width = calloc((size_t)M, sizeof *s->width);
    s->kids = malloc((size_t)(M - 1) * x->cap * sizeof *s->kids);
    s->cur = malloc((size_t)(M - 1) * sizeof *s->cur);
    if (!s->F || !s->V || !s->lo || !s->hi || !s->mc || !s->width ||
        !s->kids || !s->cur) {
        search_free(s);
        return MSC_ENOMEM;
    }
    memcpy(s->V, x->own, len * sizeof *s->V);
    memcpy(s->lo, x->own, len * sizeof *s->lo);
    memcpy(s->hi, x->own, len * sizeof *s->hi);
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
    ex_child c = {.inc = x->G[0].c[j].D, .mc = child_mc(&s, 0, j), .j = j};
    int rc = ex_sync(&s, 0, err);
    if (!rc)
        rc = ex_visit(&s, 0, &c, c.inc, err);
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
    free(x->H);
    free(x->E);
    free(x->own);
    free(x->lb);
    free(x->lbK);
    free(x->ff);
    free(x->best);
}

/* Graph m's candidates: targets and entry maps, and their order by D. */
static void prepare_graph(ex_problem *x, int m, int *inv, ex_child *scratch)
{
    const msc_pair_graph *g = &x->G[m];
    for (int j = 0; j < g->n; j++) {
        size_t slot = (x->first[m] + (size_t)j) * x->pk.len;
        msc_pack_pullback(&x->pk, x->P[m + 1]->geo, g->c[j].dense, x->H + slot);
        msc_perm_invert(g->c[j].dense, x->pk.n, inv);
        msc_pack_entry_map(&x->pk, inv, x->E + slot);
        scratch[j].inc = g->c[j].D;
        scratch[j].j = j;
    }
    qsort(scratch, (size_t)g->n, sizeof *scratch, cmp_child);
    for (int o = 0; o < g->n; o++)
        x->by_D[x->first[m] + o] = scratch[o].j;
}

static int problem_init(ex_problem *x, double lb_budget)
{
    int M = x->M, ns = x->pk.n;
    size_t nc = 0, len = x->pk.len;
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
    x->H = malloc(nc * len * sizeof *x->H);
    x->E = malloc(nc * len * sizeof *x->E);
    x->own = malloc((size_t)M * len * sizeof *x->own);
    x->lb = malloc((size_t)M * M * sizeof *x->lb);
    x->lbK = malloc((size_t)M * M * sizeof *x->lbK);
    x->ff = malloc((size_t)M * sizeof *x->ff);
    x->best = malloc((size_t)(M - 1) * sizeof *x->best);
    int *inv = malloc((size_t)ns * sizeof *inv);
    ex_child *scratch = malloc((size_t)x->cap * sizeof *scratch);
    int rc = x->by_D && x->H && x->E && x->own && x->lb && x->lbK && x->ff &&
                     x->best && inv && scratch
                 ? MSC_OK
                 : MSC_ENOMEM;
    if (!rc) {
        for (int i = 0; i < ns; i++)
            inv[i] = i;
        for (int m = 0; m < M; m++)
            msc_pack_pullback(&x->pk, x->P[m]->geo, inv, x->own + m * len);
        for (int m = 0; m < M - 1; m++)
            prepare_graph(x, m, inv, scratch);
        rc = lb_compute(x, lb_budget);
    }
    free(inv);
    free(scratch);
    return rc;
}

int msc_path_exhaustive(const msc_profile *const *P, const msc_pair_graph *G,
                        int M, const int *start, double lb_budget,
                        int nthreads, const msc_progress *prog, int *choice,
                        msc_err *err)
{
    if (M > EX_MAX_SHAPES)
        return msc_fail(err, MSC_ELIMIT, "path: exhaustive search over %d "
                        "shapes is exponential in the number of shapes; it "
                        "allows at most %d (use dp for more)", M,
                        EX_MAX_SHAPES);
    ex_problem x = {.P = P, .G = G, .M = M, .npairs = msc_npairs(M),
                    .prog = prog};
    msc_pack_init(&x.pk, P, M);
    if (problem_init(&x, lb_budget)) {
        problem_free(&x);
        return msc_fail(err, MSC_ENOMEM, "path: out of memory for exhaustive "
                        "search over %d shapes", M);
    }
    msc_result r;
    int rc = msc_result_from_path(P, G, M, start, &r, err);
    if (!rc) {
        x.best_D = r.D;
        memcpy(x.best, start, (size_t)(M - 1) * sizeof *start);
        msc_result_free(&r);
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
