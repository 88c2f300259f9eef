/* Linear assignment on a dense cost matrix: Jonker-Volgenant's shortest
 * augmenting path method [Jonker & Volgenant 1987].
 *
 * Start: column reduction (v[j] = column minimum) and a greedy assignment of
 * each column to the first row attaining its minimum, when that row is still
 * free. Then, for each free row in index order, a Dijkstra search over
 * columns on reduced costs finds the shortest augmenting path, and the column
 * prices v are updated so reduced costs stay non-negative.
 *
 * JV's augmenting row reduction is left out on purpose: with floating-point
 * costs its price decrements can round to nothing and stall, and on the
 * matrices here (N-hat <= 2000) the O(n^3) worst case of the Dijkstra phase
 * alone is affordable. Ties are broken by lowest index, preferring a free
 * column among equally near ones, so the result depends only on the matrix. */
#include "graph/assignment.h"

#include <math.h>
#include <stdlib.h>

typedef struct lap {
    const double *c;
    int n;
    double *v, *d; /* column prices; path lengths in the current search */
    int *x, *y;    /* row -> column, column -> row, -1 if unassigned */
    int *pred;     /* row from which the current path reaches each column */
    int *scanned;  /* columns in the order they were closed */
    unsigned char *closed;
} lap;

static void column_reduction(lap *s)
{
    const int n = s->n;
    for (int i = 0; i < n; i++)
        s->x[i] = -1;
    for (int j = 0; j < n; j++) {
        int imin = 0;
        double vmin = s->c[j];
        for (int i = 1; i < n; i++)
            if (s->c[(size_t)i * n + j] < vmin) {
                vmin = s->c[(size_t)i * n + j];
                imin = i;
            }
        s->v[j] = vmin;
        s->y[j] = -1;
        if (s->x[imin] < 0) {
            s->x[imin] = j;
            s->y[j] = imin;
        }
    }
}

/* Dijkstra from free row f over columns; returns the free column ending the
 * shortest augmenting path, with pred[] describing it. */
static int shortest_path(lap *s, int f, int *nscanned)
{
    const int n = s->n;
    const double *row = s->c + (size_t)f * n;
    for (int j = 0; j < n; j++) {
        s->d[j] = row[j] - s->v[j];
        s->pred[j] = f;
        s->closed[j] = 0;
    }
    int ns = 0;
    for (;;) {
        int jmin = -1;
        for (int j = 0; j < n; j++) {
            if (s->closed[j])
                continue;
            if (jmin < 0 || s->d[j] < s->d[jmin] ||
                (s->d[j] == s->d[jmin] && s->y[j] < 0 && s->y[jmin] >= 0))
                jmin = j;
        }
        s->closed[jmin] = 1;
        s->scanned[ns++] = jmin;
        if (s->y[jmin] < 0) {
            *nscanned = ns;
            return jmin;
        }
        /* Extend through the row assigned to jmin, whose reduced cost there
         * is zero: its other columns are reached at d[jmin] + reduced cost. */
        int i = s->y[jmin];
        const double *ri = s->c + (size_t)i * n;
        double h = ri[jmin] - s->v[jmin] - s->d[jmin];
        for (int j = 0; j < n; j++) {
            if (s->closed[j])
                continue;
            double dj = ri[j] - s->v[j] - h;
            if (dj < s->d[j]) {
                s->d[j] = dj;
                s->pred[j] = i;
            }
        }
    }
}

static void augment(lap *s, int f)
{
    int ns;
    int end = shortest_path(s, f, &ns);
    double dend = s->d[end];
    for (int k = 0; k < ns - 1; k++) {
        int j = s->scanned[k];
        s->v[j] += s->d[j] - dend;
    }
    for (int j = end;;) {
        int i = s->pred[j];
        s->y[j] = i;
        int next = s->x[i];
        s->x[i] = j;
        if (i == f)
            break;
        j = next;
    }
}

int msc_assignment_solve(const double *cost, int n, int *assign,
                         double *total, msc_err *err)
{
    if (n < 0 || (n > 0 && (!cost || !assign)))
        return msc_fail(err, MSC_EINPUT, "assignment: invalid arguments "
                        "(n = %d, cost or assign NULL)", n);
    if ((size_t)n > 46340)
        return msc_fail(err, MSC_ELIMIT, "assignment: %d x %d cost matrix is "
                        "too large", n, n);
    for (size_t k = 0; k < (size_t)n * n; k++)
        if (!isfinite(cost[k]))
            return msc_fail(err, MSC_EINPUT, "assignment: cost of row %zu, "
                            "column %zu is not finite", k / n, k % n);
    if (n == 0) {
        if (total)
            *total = 0.0;
        return MSC_OK;
    }
    size_t nn = (size_t)n;
    void *block = malloc(nn * (2 * sizeof(double) + 4 * sizeof(int) + 1));
    if (!block)
        return msc_fail(err, MSC_ENOMEM, "assignment: out of memory for "
                        "n = %d", n);
    lap s;
    s.c = cost;
    s.n = n;
    s.v = block;
    s.d = s.v + nn;
    s.x = assign;
    s.y = (int *)(s.d + nn);
    s.pred = s.y + nn;
    s.scanned = s.pred + nn;
    s.closed = (unsigned char *)(s.scanned + nn);

    column_reduction(&s);
    for (int i = 0; i < n; i++)
        if (s.x[i] < 0)
            augment(&s, i);

    if (total) {
        double t = 0.0;
        for (int i = 0; i < n; i++)
            t += cost[(size_t)i * n + assign[i]];
        *total = t;
    }
    free(block);
    return MSC_OK;
}
