/* Fast marching on triangulated domains [Kimmel & Sethian 1998].
 *
 * Vertices become final in order of distance (Dijkstra's order); when X
 * becomes final, every triangle XYC with C not final updates T(C) from T(X)
 * and, if Y is final, T(Y) -- the "wedge" (X, Y -> C). The update reaches C
 * from inside the triangle or not at all (K&S's causality condition); when
 * it cannot, C gets the edge value T(X) + |XC|.
 *
 * At an obtuse corner C the front may reach C before Y is final, and the
 * triangle's update then degrades to edges. As K&S prescribe, the strip of
 * triangles beyond the opposite edge XY is unfolded into the plane of XYC
 * until a vertex D falls in the section of the angle where XCD and DCY are
 * both non-obtuse; C is then updated from the virtual triangles XCD and YCD
 * instead (wedges X,D->C; Y,D->C; D,X->C; D,Y->C).
 *
 * The in-triangle solve. K&S fit a planar front through T(X), T(Y) (a
 * quadratic in T(C)). Here, by default, the front is circular instead: the
 * virtual point source S with |SX| = T(X), |SY| = T(Y), on the far side of
 * XY, gives T(C) = |SC| when the segment SC crosses XY (the same causality
 * condition). It is exact on developable surfaces and about 8 times more
 * accurate on spheres (0.1% vs 0.8% mean error at 10K vertices, see
 * tests/bench_geodesic.c) at the same cost; the planar update is kept for
 * comparison in the tests (tests/support/fmm_planar.c, through
 * geo_fmm_set_update).
 *
 * Everything geometric -- edge lengths, each wedge's triangle laid out in
 * the plane, unfoldings -- is computed once per mesh and stored per vertex
 * X in the order a march reads it, so a march only solves small quadratics. */
#include "profile/geodesic_impl.h"

#include <math.h>
#include <stdlib.h>

/* Unfolding gives up after this many triangles and the corner falls back to
 * edge updates. The section of an angle t is 180 - t degrees wide, so only
 * corners close to 180 degrees need long strips. */
#define UNFOLD_MAX 24

/* sin^2 of a corner angle below this makes its triangle degenerate. */
#define DEGENERATE_SIN2 1e-12

struct geo_fmm {
    int *w_off;   /* nv+1: wedges of vertex X (CSR) */
    geo_wedge *w; /* wedges, grouped by X */
    int nobtuse, nunfolded;
    geo_update update; /* NULL: circle_update */
};

/* ---- building ---- */

/* Fills w as wedge (X, y -> c) of the triangle with |CX| = lx, |CY| = ly,
 * CX.CY = dot, |CX x CY| = cross, |XY| = lxy. */
static void make_wedge(geo_wedge *w, int y, int c, double lx, double ly,
                       double dot, double cross, double lxy)
{
    w->c = c, w->y = y, w->lx = lx;
    w->y0 = w->y1 = w->ic = 0.0;
    if (lx > 0.0 && ly > 0.0 && lxy > 0.0 &&
        cross * cross > DEGENERATE_SIN2 * lx * lx * ly * ly) {
        w->y0 = dot / lx;
        w->y1 = cross / lx;
        w->ic = 1.0 / lxy;
    }
}

/* The length of a 2-D vector (of the unfolded plane; not a squared
 * length). Coordinates are below 1e100: no need for hypot's care. */
static double len2(const double v[2])
{
    return sqrt(v[0] * v[0] + v[1] * v[1]);
}

/* The same from a planar layout with C at the origin. */
static void make_wedge_2d(geo_wedge *w, int y, int c, const double X[2],
                          const double Y[2])
{
    double d[2] = {X[0] - Y[0], X[1] - Y[1]};
    make_wedge(w, y, c, len2(X), len2(Y), X[0] * Y[0] + X[1] * Y[1],
               fabs(X[0] * Y[1] - X[1] * Y[0]), len2(d));
}

static void sub3(const double *xyz, int a, int b, double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = xyz[3 * a + i] - xyz[3 * b + i];
}

static double len3(const double *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static int corner_of(const int *t, int v)
{
    return t[0] == v ? 0 : t[1] == v ? 1 : 2;
}

/* Corner k of triangle f: C = tri[k], A = tri[k+1], B = tri[k+2], laid out
 * with C at the origin, A on the x axis and B above it. */
typedef struct corner {
    int c, a, b;
    double la, lb, lab, dot, cross;
    double A[2], B[2];
    int obtuse; /* obtuse and not degenerate: unfolding applies */
} corner;

static void corner_layout(const msc_geodesic *g, int f, int k, corner *q)
{
    const double *xyz = g->m->xyz;
    const int *t = g->m->tri + 3 * f;
    double ea[3], eb[3];
    q->c = t[k], q->a = t[(k + 1) % 3], q->b = t[(k + 2) % 3];
    sub3(xyz, q->a, q->c, ea);
    sub3(xyz, q->b, q->c, eb);
    double cr[3] = {ea[1] * eb[2] - ea[2] * eb[1],
                    ea[2] * eb[0] - ea[0] * eb[2],
                    ea[0] * eb[1] - ea[1] * eb[0]};
    q->la = len3(ea), q->lb = len3(eb);
    q->lab = geo_vdist(xyz, q->a, q->b);
    q->dot = ea[0] * eb[0] + ea[1] * eb[1] + ea[2] * eb[2];
    q->cross = len3(cr);
    int flat = !(q->cross * q->cross >
                 DEGENERATE_SIN2 * q->la * q->la * q->lb * q->lb);
    q->obtuse = q->dot < 0.0 && !flat && q->a != q->b && q->c != q->a &&
                q->c != q->b;
    q->A[0] = q->la, q->A[1] = 0.0;
    q->B[0] = q->la > 0.0 ? q->dot / q->la : 0.0;
    q->B[1] = q->la > 0.0 ? q->cross / q->la : 0.0;
}

/* Unfolds the strip of triangles beyond the edge opposite corner k of f
 * (K&S Sec. 5) into the plane of q, looking for a vertex in the section of
 * the obtuse angle at C: the directions making angles of at most 90 degrees
 * with both CA and CB. Returns that vertex and its unfolded position D, or
 * -1. */
static int unfold(const msc_geodesic *g, int f, int k, const corner *q,
                  double D[2])
{
    const double *xyz = g->m->xyz;
    const int *tri = g->m->tri;
    int vl = q->a, vr = q->b;
    double L[2] = {q->A[0], q->A[1]}, R[2] = {q->B[0], q->B[1]};
    int h = g->tri_across[3 * f + k];
    for (int depth = 0; depth < UNFOLD_MAX && h >= 0; depth++) {
        const int *th = tri + 3 * h;
        int w = th[0] != vl && th[0] != vr ? th[0]
                : th[1] != vl && th[1] != vr ? th[1] : th[2];
        if (w == q->c)
            return -1;
        double lr[2] = {R[0] - L[0], R[1] - L[1]}, d = len2(lr);
        if (!(d > 0.0))
            return -1;
        double ex = lr[0] / d, ey = lr[1] / d;
        double nx = -ey, ny = ex; /* normal of LR pointing away from C */
        double side = nx * L[0] + ny * L[1];
        if (side < 0.0)
            nx = -nx, ny = -ny, side = -side;
        if (!(side > 1e-12 * d))
            return -1;
        double lw = geo_vdist(xyz, vl, w), rw = geo_vdist(xyz, vr, w);
        double x = (lw * lw - rw * rw + d * d) / (2.0 * d);
        double y = sqrt(fmax(0.0, lw * lw - x * x));
        double W[2] = {L[0] + x * ex + y * nx, L[1] + x * ey + y * ny};
        double wa = W[0] * q->A[0] + W[1] * q->A[1];
        double wb = W[0] * q->B[0] + W[1] * q->B[1];
        int next;
        if (wa > 0.0 && wb > 0.0) {
            D[0] = W[0], D[1] = W[1];
            return w;
        } else if (wa > 0.0) { /* W before the section: it leaves via W-R */
            next = corner_of(th, vl);
            vl = w, L[0] = W[0], L[1] = W[1];
        } else if (wb > 0.0) { /* W past it: via L-W */
            next = corner_of(th, vr);
            vr = w, R[0] = W[0], R[1] = W[1];
        } else {
            return -1;
        }
        h = g->tri_across[3 * h + next];
    }
    return -1;
}

/* Virtual vertices of the obtuse corners (corner i = 3 f + k): vd[i] = -1
 * where there is none, else vd[i] and its unfolded position vD[2i..2i+1]. */
typedef struct unfolding {
    int *vd;
    double *vD;
} unfolding;

/* The up to four wedges (xs[i], w[i]) of corner k of triangle f. */
static int corner_wedges(const msc_geodesic *g, const unfolding *u, int f,
                         int k, int xs[4], geo_wedge w[4])
{
    corner q;
    corner_layout(g, f, k, &q);
    int i = 3 * f + k, n = 0, d = u->vd[i];
    if (d >= 0) { /* C from C,A,D and C,B,D instead of C,A,B */
        const double *D = u->vD + 2 * i;
        xs[n] = q.a, make_wedge_2d(&w[n++], d, q.c, q.A, D);
        xs[n] = q.b, make_wedge_2d(&w[n++], d, q.c, q.B, D);
        xs[n] = d, make_wedge_2d(&w[n++], q.a, q.c, D, q.A);
        xs[n] = d, make_wedge_2d(&w[n++], q.b, q.c, D, q.B);
        return n;
    }
    /* an obtuse corner that did not unfold gets edges only */
    double cross = q.obtuse ? 0.0 : q.cross;
    if (q.a != q.c) {
        xs[n] = q.a;
        make_wedge(&w[n++], q.b, q.c, q.la, q.lb, q.dot, cross, q.lab);
    }
    if (q.b != q.c) {
        xs[n] = q.b;
        make_wedge(&w[n++], q.a, q.c, q.lb, q.la, q.dot, cross, q.lab);
    }
    return n;
}

typedef struct fan_key {
    double angle;
    int c, i;
} fan_key;

static int cmp_fan(const void *pa, const void *pb)
{
    const fan_key *a = pa, *b = pb;
    if (a->angle != b->angle)
        return a->angle < b->angle ? -1 : 1;
    if (a->c != b->c)
        return a->c < b->c ? -1 : 1;
    return (a->i > b->i) - (a->i < b->i);
}

/* Orders each vertex's wedges by the angle of C around it. A march finds the
 * wedges of X whose C is final in one arc of X's fan (behind the front), so
 * in fan order the "already final" test is predictable; in file order it
 * costs a branch miss every other wedge (about a third of the march time on
 * a mesh with shuffled triangles). */
static int sort_fans(const msc_geodesic *g, geo_fmm *f)
{
    const double *xyz = g->m->xyz;
    const int *tri = g->m->tri;
    int most = 0;
    for (int x = 0; x < g->nv; x++)
        if (f->w_off[x + 1] - f->w_off[x] > most)
            most = f->w_off[x + 1] - f->w_off[x];
    fan_key *key = malloc(((size_t)most + 1) * sizeof *key);
    geo_wedge *copy = malloc(((size_t)most + 1) * sizeof *copy);
    if (!key || !copy) {
        free(key);
        free(copy);
        return -1;
    }
    for (int x = 0; x < g->nv; x++) {
        int n = f->w_off[x + 1] - f->w_off[x];
        geo_wedge *w = f->w + f->w_off[x];
        double nrm[3] = {0.0, 0.0, 0.0}, t1[3], t2[3];
        for (int i = g->vt_off[x]; i < g->vt_off[x + 1]; i++) {
            const int *t = tri + 3 * g->vt_tri[i];
            double a[3], b[3];
            sub3(xyz, t[1], t[0], a);
            sub3(xyz, t[2], t[0], b);
            nrm[0] += a[1] * b[2] - a[2] * b[1];
            nrm[1] += a[2] * b[0] - a[0] * b[2];
            nrm[2] += a[0] * b[1] - a[1] * b[0];
        }
        /* tangent frame: t1 = n x (the axis least aligned with n) */
        int ax = fabs(nrm[0]) <= fabs(nrm[1]) && fabs(nrm[0]) <= fabs(nrm[2])
                     ? 0 : fabs(nrm[1]) <= fabs(nrm[2]) ? 1 : 2;
        double e[3] = {0.0, 0.0, 0.0};
        e[ax] = 1.0;
        t1[0] = nrm[1] * e[2] - nrm[2] * e[1];
        t1[1] = nrm[2] * e[0] - nrm[0] * e[2];
        t1[2] = nrm[0] * e[1] - nrm[1] * e[0];
        t2[0] = nrm[1] * t1[2] - nrm[2] * t1[1];
        t2[1] = nrm[2] * t1[0] - nrm[0] * t1[2];
        t2[2] = nrm[0] * t1[1] - nrm[1] * t1[0];
        for (int i = 0; i < n; i++) {
            double d[3];
            sub3(xyz, w[i].c, x, d);
            key[i].angle = atan2(d[0] * t2[0] + d[1] * t2[1] + d[2] * t2[2],
                                 d[0] * t1[0] + d[1] * t1[1] + d[2] * t1[2]);
            key[i].c = w[i].c;
            key[i].i = i;
            copy[i] = w[i];
        }
        if (n > 32) {
            qsort(key, (size_t)n, sizeof *key, cmp_fan);
        } else { /* the usual dozen: qsort's overhead would dominate */
            for (int i = 1; i < n; i++)
                for (int j = i; j > 0 && cmp_fan(&key[j - 1], &key[j]) > 0;
                     j--) {
                    fan_key tmp = key[j];
                    key[j] = key[j - 1];
                    key[j - 1] = tmp;
                }
        }
        for (int i = 0; i < n; i++)
            w[i] = copy[key[i].i];
    }
    free(key);
    free(copy);
    return 0;
}

/* Unfolds every obtuse corner (the costly part: done once per mesh). */
static int unfold_all(const msc_geodesic *g, geo_fmm *f, unfolding *u)
{
    size_t nc = (size_t)g->nf * 3;
    u->vd = malloc(nc * sizeof *u->vd);
    u->vD = malloc(2 * nc * sizeof *u->vD);
    if (!u->vd || !u->vD)
        return -1;
    for (int t = 0; t < g->nf; t++)
        for (int k = 0; k < 3; k++) {
            corner q;
            int i = 3 * t + k;
            corner_layout(g, t, k, &q);
            u->vd[i] = -1;
            if (!q.obtuse)
                continue;
            f->nobtuse++;
            u->vd[i] = unfold(g, t, k, &q, u->vD + 2 * i);
            f->nunfolded += u->vd[i] >= 0;
        }
    return 0;
}

/* Every corner's wedges, either counted per X (into count[X + 1]) or
 * stored at out[fill[X]++]. */
static void visit_wedges(const msc_geodesic *g, const unfolding *u,
                         int *count, int *fill, geo_wedge *out)
{
    int xs[4];
    geo_wedge w[4];
    for (int t = 0; t < g->nf; t++)
        for (int k = 0; k < 3; k++) {
            int n = corner_wedges(g, u, t, k, xs, w);
            for (int j = 0; j < n; j++) {
                if (out)
                    out[fill[xs[j]]++] = w[j];
                else
                    count[xs[j] + 1]++;
            }
        }
}

/* Wedges grouped by X (CSR): counted, then filled. */
static int build_wedges(const msc_geodesic *g, geo_fmm *f, const unfolding *u)
{
    f->w_off = calloc((size_t)g->nv + 1, sizeof *f->w_off);
    int *fill = malloc(((size_t)g->nv + 1) * sizeof *fill);
    if (!f->w_off || !fill) {
        free(fill);
        return -1;
    }
    visit_wedges(g, u, f->w_off, NULL, NULL);
    for (int v = 0; v < g->nv; v++) {
        f->w_off[v + 1] += f->w_off[v];
        fill[v] = f->w_off[v];
    }
    f->w = malloc(((size_t)f->w_off[g->nv] + 1) * sizeof *f->w);
    if (f->w)
        visit_wedges(g, u, NULL, fill, f->w);
    free(fill);
    return f->w ? 0 : -1;
}

int geo_fmm_build(msc_geodesic *g, msc_err *err)
{
    unfolding u = {NULL, NULL};
    geo_fmm *f = calloc(1, sizeof *f);
    g->fmm = f;
    int ok = f != NULL;
    if (ok) {
        ok = unfold_all(g, f, &u) == 0 && build_wedges(g, f, &u) == 0 &&
             sort_fans(g, f) == 0;
    }
    free(u.vd);
    free(u.vD);
    if (!ok)
        return msc_fail(err, MSC_ENOMEM,
                        "geodesic: out of memory for fast-marching data of a "
                        "mesh of %d triangles", g->nf);
    return MSC_OK;
}

void geo_fmm_free(geo_fmm *f)
{
    if (!f)
        return;
    free(f->w_off);
    free(f->w);
    free(f);
}

void geo_fmm_stats(const msc_geodesic *g, int *obtuse, int *unfolded)
{
    *obtuse = g->fmm ? g->fmm->nobtuse : 0;
    *unfolded = g->fmm ? g->fmm->nunfolded : 0;
}

void geo_fmm_set_update(msc_geodesic *g, geo_update u)
{
    if (g->fmm)
        g->fmm->update = u;
}

/* ---- marching ---- */

/* Circular front: S at distance tx from X and ty from Y beyond XY; T(C) =
 * |SC| if S lies in the angle XCY, else +INFINITY. */
static double circle_update(const geo_wedge *w, double tx, double ty)
{
    double dx = w->y0 - w->lx;
    double e0 = dx * w->ic, e1 = w->y1 * w->ic; /* unit vector X -> Y */
    double along = ((tx - ty) * (tx + ty) + dx * dx + w->y1 * w->y1) *
                   (0.5 * w->ic);
    double h2 = (tx - along) * (tx + along);
    if (!(h2 >= 0.0))
        return INFINITY;
    double h = sqrt(h2);
    double s0 = w->lx + along * e0 + h * e1, s1 = along * e1 - h * e0;
    if (s1 < 0.0 || s0 * w->y1 - s1 * w->y0 < 0.0)
        return INFINITY;
    return sqrt(s0 * s0 + s1 * s1);
}

void geo_fmm_run(msc_geodesic *g, const int *src, int nsrc, double *dist)
{
    const geo_fmm *f = g->fmm;
    geo_update alt = f->update;
    geo_march_begin(g, src, nsrc, dist);
    while (g->heap.n > 0) {
        int x = geo_heap_pop(&g->heap);
        double tx = dist[x];
        g->done[x] = 1;
        /* the march waits mostly on cache misses for wedge lists: start
         * loading the likely next vertex's while this one's are processed */
        if (g->heap.n > 0) {
            const geo_wedge *nw = &f->w[f->w_off[g->heap.e[0].vert]];
            __builtin_prefetch(nw);
            __builtin_prefetch((const char *)nw + 64);
            __builtin_prefetch((const char *)nw + 128);
            __builtin_prefetch((const char *)nw + 192);
        }
        for (int i = f->w_off[x]; i < f->w_off[x + 1]; i++) {
            const geo_wedge *w = &f->w[i];
            if (g->done[w->c])
                continue;
            /* the edge; a front, where there is one, is never longer */
            double d = tx + w->lx;
            if (w->ic > 0.0 && g->done[w->y]) {
                double e = alt ? alt(w, tx, dist[w->y])
                               : circle_update(w, tx, dist[w->y]);
                d = e < d ? e : d;
            }
            if (d < dist[w->c]) {
                dist[w->c] = d;
                geo_heap_set(&g->heap, w->c, d);
            }
        }
    }
}
