/* Local edits of closed triangle meshes (split, half-edge collapse, flip) in
 * batches, remeshing to a sizing field, and ground-truth tracking.
 *
 * Edits run in batches over a vertex->triangle incidence built at the start
 * of the batch. An edit of edge (a,b) with opposite vertices c and d changes
 * the incidence of exactly a, b, c, d (and of the new vertex of a split);
 * triangles themselves are rewritten in place. So an edit is checked on
 * up-to-date data as long as none of its own a, b, c, d was touched earlier
 * in the batch: those four get marked stale, later edits that need a stale
 * vertex wait for the next batch. This keeps every edit O(valence) without
 * a half-edge structure, at the price of rebuilding the incidence (O(n)) per
 * batch; a remesh takes a few dozen batches. */
#include "synth/synth_edit.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "synth/synth_rng.h"

#define PI 3.14159265358979323846

typedef enum op_kind {
    OP_SPLIT,
    OP_COLLAPSE,
    OP_FLIP_VALENCE,
    OP_FLIP_DELAUNAY,
    OP_FLIP_RANDOM
} op_kind;

typedef struct op_spec {
    op_kind kind;
    double lo;      /* collapse edges shorter than lo * size */
    double hi;      /* split edges longer than hi * size; a collapse may not
                       make an edge longer than hi * size (0: no limit) */
    double min_cos; /* a collapse may turn a triangle's normal, a flip may
                       fold the two new triangles, by at most acos(min_cos) */
    double min_angle; /* nor may a collapse make an angle smaller (radians) */
    const synth_region *region; /* both ends inside; NULL: everywhere */
    int old_only;   /* only edges between vertices older than the run */
    int until_done; /* batches go on while any edit is made (else they stop
                       when few are) */
    int max_batches;
    int max_ops;    /* total edits, -1 for no limit */
    double prob;    /* OP_FLIP_RANDOM */
    uint64_t *rng;
} op_spec;

typedef struct cand {
    double key;
    int a, b;
} cand;

static void sub(const double *p, const double *q, double r[3])
{
    r[0] = p[0] - q[0];
    r[1] = p[1] - q[1];
    r[2] = p[2] - q[2];
}

static double dot(const double u[3], const double v[3])
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

static double dist(const double *p, const double *q)
{
    double d[3];
    sub(p, q, d);
    return sqrt(dot(d, d));
}

/* Unnormalized normal (twice the area) of triangle p0 p1 p2. */
static void normal(const double *p0, const double *p1, const double *p2, double n[3])
{
    double u[3], v[3];
    sub(p1, p0, u);
    sub(p2, p0, v);
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

static double cosine(const double u[3], const double v[3])
{
    double l = sqrt(dot(u, u) * dot(v, v));
    return l > 0 ? dot(u, v) / l : -1;
}

/* Angle at p between p->q and p->r. */
static double angle(const double *p, const double *q, const double *r)
{
    double u[3], v[3];
    sub(q, p, u);
    sub(r, p, v);
    double c = cosine(u, v);
    return acos(c < -1 ? -1 : c > 1 ? 1 : c);
}

/* Cotangent of the angle at p between p->q and p->r. */
static double cotangent(const double *p, const double *q, const double *r)
{
    double u[3], v[3], n[3];
    sub(q, p, u);
    sub(r, p, v);
    normal(p, q, r, n);
    double s = sqrt(dot(n, n));
    return s > 0 ? dot(u, v) / s : INFINITY;
}

static double min_angle(const double *p0, const double *p1, const double *p2)
{
    return fmin(angle(p0, p1, p2), fmin(angle(p1, p2, p0), angle(p2, p0, p1)));
}

static const double *P(const synth_edit *e, int v)
{
    return e->xyz + 3 * (size_t)v;
}

static int grow(void **p, size_t n, size_t elem)
{
    void *q = realloc(*p, n * elem);
    if (!q)
        return -1;
    *p = q;
    return 0;
}

static int reserve(synth_edit *e, int nv, int nf)
{
    if (nv > e->capv) {
        int cap = nv > 2 * e->capv ? nv : 2 * e->capv;
        size_t n = (size_t)cap;
        if (grow((void **)&e->xyz, 3 * n, sizeof *e->xyz) ||
            grow((void **)&e->size, n, sizeof *e->size) ||
            grow((void **)&e->merged, n, sizeof *e->merged) ||
            grow((void **)&e->stale, n, sizeof *e->stale) ||
            grow((void **)&e->mark, n, sizeof *e->mark) ||
            (e->ref && grow((void **)&e->ref, n, sizeof *e->ref)))
            return -1;
        memset(e->mark + e->capv, 0, (n - (size_t)e->capv) * sizeof *e->mark);
        e->capv = cap;
    }
    if (nf > e->capf) {
        int cap = nf > 2 * e->capf ? nf : 2 * e->capf;
        if (grow((void **)&e->tri, 3 * (size_t)cap, sizeof *e->tri))
            return -1;
        e->capf = cap;
    }
    return 0;
}

int synth_edit_init(synth_edit *e, const double *xyz, int nv, const int *tri, int nf,
                    int track)
{
    memset(e, 0, sizeof *e);
    if (track) {
        e->ref = malloc((size_t)nv * sizeof *e->ref);
        e->from_ref = malloc((size_t)nv * sizeof *e->from_ref);
        if (!e->ref || !e->from_ref) {
            synth_edit_free(e);
            return -1;
        }
        for (int v = 0; v < nv; v++)
            e->ref[v] = e->from_ref[v] = v;
        e->ref_xyz = xyz;
        e->nref = nv;
    }
    if (reserve(e, nv, nf)) {
        synth_edit_free(e);
        return -1;
    }
    memcpy(e->xyz, xyz, 3 * (size_t)nv * sizeof *xyz);
    memcpy(e->tri, tri, 3 * (size_t)nf * sizeof *tri);
    memset(e->size, 0, (size_t)nv * sizeof *e->size);
    e->nv = nv;
    e->nf = nf;
    return 0;
}

void synth_edit_free(synth_edit *e)
{
    free(e->xyz);
    free(e->tri);
    free(e->size);
    free(e->ref);
    free(e->from_ref);
    free(e->merged);
    free(e->stale);
    free(e->vstart);
    free(e->vtri);
    free(e->mark);
    memset(e, 0, sizeof *e);
}

static int build_incidence(synth_edit *e)
{
    if (grow((void **)&e->vstart, (size_t)e->nv + 1, sizeof *e->vstart) ||
        grow((void **)&e->vtri, 3 * (size_t)e->nf + 1, sizeof *e->vtri))
        return -1;
    memset(e->vstart, 0, ((size_t)e->nv + 1) * sizeof *e->vstart);
    for (int k = 0; k < 3 * e->nf; k++)
        e->vstart[e->tri[k] + 1]++;
    for (int v = 0; v < e->nv; v++)
        e->vstart[v + 1] += e->vstart[v];
    for (int t = 0; t < e->nf; t++)
        for (int i = 0; i < 3; i++) {
            int v = e->tri[3 * t + i];
            e->vtri[e->vstart[v]++] = t;
        }
    for (int v = e->nv; v > 0; v--)
        e->vstart[v] = e->vstart[v - 1];
    e->vstart[0] = 0;
    memset(e->stale, 0, (size_t)e->nv);
    for (int v = 0; v < e->nv; v++)
        e->merged[v] = -1;
    return 0;
}

static int valence(const synth_edit *e, int v)
{
    return e->vstart[v + 1] - e->vstart[v];
}

/* t1 holds a->b with third vertex c, t2 holds b->a with third vertex d. */
static int find_edge(const synth_edit *e, int a, int b, int *t1, int *t2, int *c, int *d)
{
    *t1 = *t2 = *c = *d = -1;
    for (int k = e->vstart[a]; k < e->vstart[a + 1]; k++) {
        int t = e->vtri[k];
        const int *f = e->tri + 3 * t;
        for (int i = 0; i < 3; i++)
            if (f[i] == a) {
                if (f[(i + 1) % 3] == b) {
                    *t1 = t;
                    *c = f[(i + 2) % 3];
                }
                if (f[(i + 2) % 3] == b) {
                    *t2 = t;
                    *d = f[(i + 1) % 3];
                }
            }
    }
    return *t1 >= 0 && *t2 >= 0;
}

static void replace(int *f, int from, int to)
{
    for (int i = 0; i < 3; i++)
        if (f[i] == from)
            f[i] = to;
}

static void set_tri(synth_edit *e, int t, int a, int b, int c)
{
    e->tri[3 * t] = a;
    e->tri[3 * t + 1] = b;
    e->tri[3 * t + 2] = c;
}

/* Capacity for the new vertex and two triangles was reserved by the batch. */
static int do_split(synth_edit *e, const synth_geom *g, int a, int b, int t1, int t2, int c,
                    int d)
{
    int m = e->nv++;
    double *p = e->xyz + 3 * (size_t)m;
    for (int k = 0; k < 3; k++)
        p[k] = 0.5 * (P(e, a)[k] + P(e, b)[k]);
    if (g && g->project)
        g->project(g->ctx, p);
    e->size[m] = g && g->size ? g->size(g->ctx, p) : 0.5 * (e->size[a] + e->size[b]);
    if (e->ref) {
        int ra = e->ref[a], rb = e->ref[b];
        double da = dist(p, e->ref_xyz + 3 * (size_t)ra), db = dist(p, e->ref_xyz + 3 * (size_t)rb);
        e->ref[m] = db < da ? rb : ra;
    }
    e->merged[m] = -1;
    e->stale[m] = 1;
    replace(e->tri + 3 * t1, b, m);
    set_tri(e, e->nf++, m, b, c);
    replace(e->tri + 3 * t2, a, m);
    set_tri(e, e->nf++, m, a, d);
    return m;
}

/* Link condition (the only neighbours rem and keep share are the two
 * opposite vertices) and geometry of collapsing rem into keep. */
static int collapse_ok(synth_edit *e, const op_spec *s, int keep, int rem)
{
    int s1 = ++e->stamp, s2 = ++e->stamp, common = 0;
    for (int k = e->vstart[keep]; k < e->vstart[keep + 1]; k++)
        for (int i = 0; i < 3; i++)
            e->mark[e->tri[3 * e->vtri[k] + i]] = s1;
    for (int k = e->vstart[rem]; k < e->vstart[rem + 1]; k++) {
        const int *f = e->tri + 3 * e->vtri[k];
        for (int i = 0; i < 3; i++) {
            int x = f[i];
            if (x != keep && x != rem && e->mark[x] == s1) {
                e->mark[x] = s2;
                common++;
            }
        }
    }
    if (common != 2)
        return 0;
    for (int k = e->vstart[rem]; k < e->vstart[rem + 1]; k++) {
        const int *f = e->tri + 3 * e->vtri[k];
        if (f[0] == keep || f[1] == keep || f[2] == keep)
            continue;
        const double *q[3];
        for (int i = 0; i < 3; i++)
            q[i] = P(e, f[i] == rem ? keep : f[i]);
        double n0[3], n1[3];
        normal(P(e, f[0]), P(e, f[1]), P(e, f[2]), n0);
        normal(q[0], q[1], q[2], n1);
        if (cosine(n0, n1) < s->min_cos || min_angle(q[0], q[1], q[2]) < s->min_angle)
            return 0;
        if (s->hi > 0)
            for (int i = 0; i < 3; i++) {
                int x = f[i];
                if (x != rem && dist(P(e, keep), P(e, x)) > s->hi * 0.5 * (e->size[keep] + e->size[x]))
                    return 0;
            }
    }
    return 1;
}

static void do_collapse(synth_edit *e, int keep, int rem)
{
    for (int k = e->vstart[rem]; k < e->vstart[rem + 1]; k++) {
        int *f = e->tri + 3 * e->vtri[k];
        if (f[0] == keep || f[1] == keep || f[2] == keep)
            f[0] = -1;
        else
            replace(f, rem, keep);
    }
    e->merged[rem] = keep;
}

static int has_edge(const synth_edit *e, int c, int d)
{
    for (int k = e->vstart[c]; k < e->vstart[c + 1]; k++) {
        const int *f = e->tri + 3 * e->vtri[k];
        if (f[0] == d || f[1] == d || f[2] == d)
            return 1;
    }
    return 0;
}

static int flip_ok(synth_edit *e, const op_spec *s, int a, int b, int c, int d)
{
    if (c == d || valence(e, a) <= 3 || valence(e, b) <= 3 || has_edge(e, c, d))
        return 0;
    const double *pa = P(e, a), *pb = P(e, b), *pc = P(e, c), *pd = P(e, d);
    double n1[3], n2[3], m1[3], m2[3], sum[3];
    normal(pa, pb, pc, n1);
    normal(pb, pa, pd, n2);
    normal(pc, pa, pd, m1);
    normal(pc, pd, pb, m2);
    if (cosine(m1, m2) < s->min_cos)
        return 0;
    double l1 = sqrt(dot(n1, n1)), l2 = sqrt(dot(n2, n2));
    if (l1 <= 0 || l2 <= 0)
        return 0;
    for (int k = 0; k < 3; k++)
        sum[k] = n1[k] / l1 + n2[k] / l2;
    if (dot(m1, sum) <= 0 || dot(m2, sum) <= 0)
        return 0;
    switch (s->kind) {
    case OP_FLIP_VALENCE: {
        int va = valence(e, a) - 6, vb = valence(e, b) - 6;
        int vc = valence(e, c) - 6, vd = valence(e, d) - 6;
        int before = va * va + vb * vb + vc * vc + vd * vd;
        int after = (va - 1) * (va - 1) + (vb - 1) * (vb - 1) + (vc + 1) * (vc + 1) +
                    (vd + 1) * (vd + 1);
        return after < before;
    }
    case OP_FLIP_DELAUNAY:
        /* the angles at c and d sum to more than pi */
        return cotangent(pc, pa, pb) + cotangent(pd, pa, pb) < -1e-9;
    default: {
        if (synth_rng_uniform(s->rng) >= s->prob)
            return 0;
        double before = fmin(min_angle(pa, pb, pc), min_angle(pb, pa, pd));
        double after = fmin(min_angle(pc, pa, pd), min_angle(pc, pd, pb));
        return after >= fmin(before, 15.0 * PI / 180.0);
    }
    }
}

static int in_region(const synth_edit *e, const op_spec *s, int v)
{
    if (!s->region)
        return 1;
    for (int i = 0; i < s->region->n; i++)
        if (dist(P(e, v), s->region->center[i]) <= s->region->radius[i])
            return 1;
    return 0;
}

/* Candidates in buckets of their key (a stable counting sort: O(n), and
 * within a bucket the scan order, so deterministic); a full sort costs a
 * fifth of a remesh and buys nothing visible. */
#define NBUCKETS 256

static int bucket_sort(cand **c, int n)
{
    cand *out = malloc(((size_t)n + 1) * sizeof *out);
    if (!out)
        return -1;
    int start[NBUCKETS + 1] = {0};
    for (int i = 0; i < n; i++)
        start[(int)((*c)[i].key * NBUCKETS) + 1]++;
    for (int b = 0; b < NBUCKETS; b++)
        start[b + 1] += start[b];
    for (int i = 0; i < n; i++)
        out[start[(int)((*c)[i].key * NBUCKETS)]++] = (*c)[i];
    free(*c);
    *c = out;
    return 0;
}

/* Each edge once (as the half-edge with a < b), filtered; splits longest
 * and collapses shortest first, flips in triangle order. */
static int collect(const synth_edit *e, const op_spec *s, int old, cand **out, int *n)
{
    cand *c = malloc(((size_t)3 * e->nf / 2 + 1) * sizeof *c);
    unsigned char *in = malloc((size_t)e->nv + 1);
    if (!c || !in) {
        free(c);
        free(in);
        return -1;
    }
    for (int v = 0; v < e->nv; v++)
        in[v] = v < old && in_region(e, s, v);
    int k = 0;
    for (int t = 0; t < e->nf; t++)
        for (int i = 0; i < 3; i++) {
            int a = e->tri[3 * t + i], b = e->tri[3 * t + (i + 1) % 3];
            if (a > b || !in[a] || !in[b])
                continue;
            double r = dist(P(e, a), P(e, b)) / (0.5 * (e->size[a] + e->size[b]));
            if (s->kind == OP_SPLIT && !(r > s->hi))
                continue;
            if (s->kind == OP_COLLAPSE && !(r < s->lo))
                continue;
            /* in [0, 1): longest first for splits, shortest for collapses */
            c[k].key = s->kind == OP_SPLIT ? 1 / (1 + r) : s->kind == OP_COLLAPSE ? r / (1 + r) : 0;
            c[k].a = a;
            c[k].b = b;
            k++;
        }
    free(in);
    if ((s->kind == OP_SPLIT || s->kind == OP_COLLAPSE) && bucket_sort(&c, k)) {
        free(c);
        return -1;
    }
    *out = c;
    *n = k;
    return 0;
}

/* Drops dead triangles and merged vertices, keeping the order of the rest. */
static int compact(synth_edit *e)
{
    int *id = malloc(((size_t)e->nv + 1) * sizeof *id);
    if (!id)
        return -1;
    int n = 0;
    for (int v = 0; v < e->nv; v++)
        if (e->merged[v] < 0) {
            id[v] = n;
            memmove(e->xyz + 3 * (size_t)n, e->xyz + 3 * (size_t)v, 3 * sizeof *e->xyz);
            e->size[n] = e->size[v];
            if (e->ref)
                e->ref[n] = e->ref[v];
            n++;
        }
    for (int v = 0; v < e->nv; v++)
        if (e->merged[v] >= 0)
            id[v] = id[e->merged[v]];
    if (e->from_ref)
        for (int r = 0; r < e->nref; r++)
            e->from_ref[r] = id[e->from_ref[r]];
    int m = 0;
    for (int t = 0; t < e->nf; t++) {
        if (e->tri[3 * t] < 0)
            continue;
        for (int i = 0; i < 3; i++)
            e->tri[3 * m + i] = id[e->tri[3 * t + i]];
        m++;
    }
    e->nv = n;
    e->nf = m;
    free(id);
    return 0;
}

static int apply(synth_edit *e, const synth_geom *g, const op_spec *s, int a, int b)
{
    int t1, t2, c, d;
    if (e->stale[a] || e->stale[b] || !find_edge(e, a, b, &t1, &t2, &c, &d) || e->stale[c] ||
        e->stale[d])
        return 0;
    switch (s->kind) {
    case OP_SPLIT:
        do_split(e, g, a, b, t1, t2, c, d);
        break;
    case OP_COLLAPSE:
        if (collapse_ok(e, s, a, b))
            do_collapse(e, a, b);
        else if (collapse_ok(e, s, b, a))
            do_collapse(e, b, a);
        else
            return 0;
        break;
    default:
        if (!flip_ok(e, s, a, b, c, d))
            return 0;
        set_tri(e, t1, c, a, d);
        set_tri(e, t2, c, d, b);
        break;
    }
    e->stale[a] = e->stale[b] = e->stale[c] = e->stale[d] = 1;
    return 1;
}

static int run(synth_edit *e, const synth_geom *g, const op_spec *s)
{
    /* Vertex ids survive batches that only split. */
    int total = 0, old = s->old_only ? e->nv : INT_MAX;
    for (int batch = 0; batch < s->max_batches; batch++) {
        cand *c;
        int n, applied = 0;
        if (build_incidence(e) || collect(e, s, old, &c, &n))
            return -1;
        if (s->kind == OP_SPLIT && reserve(e, e->nv + n, e->nf + 2 * n)) {
            free(c);
            return -1;
        }
        for (int k = 0; k < n && (s->max_ops < 0 || total < s->max_ops); k++)
            if (apply(e, g, s, c[k].a, c[k].b)) {
                applied++;
                total++;
            }
        free(c);
        if (compact(e))
            return -1;
        /* The last few batches would each rebuild everything for a handful
         * of edits; what they would do is left to the next iteration. */
        if (applied == 0 || (!s->until_done && s->max_ops < 0 && applied < e->nv / 500))
            break;
    }
    return 0;
}

int synth_edit_local_size(synth_edit *e, double factor)
{
    int *count = calloc((size_t)e->nv, sizeof *count);
    if (!count)
        return -1;
    memset(e->size, 0, (size_t)e->nv * sizeof *e->size);
    for (int t = 0; t < e->nf; t++)
        for (int i = 0; i < 3; i++) {
            int a = e->tri[3 * t + i], b = e->tri[3 * t + (i + 1) % 3];
            double l = dist(P(e, a), P(e, b));
            e->size[a] += l;
            e->size[b] += l;
            count[a] += 1;
            count[b] += 1;
        }
    for (int v = 0; v < e->nv; v++)
        e->size[v] = count[v] ? factor * e->size[v] / count[v] : 0;
    free(count);
    return 0;
}

int synth_edit_relax(synth_edit *e, const synth_geom *g, double lambda)
{
    if (build_incidence(e))
        return -1;
    double *np = malloc(3 * (size_t)e->nv * sizeof *np);
    if (!np)
        return -1;
    for (int v = 0; v < e->nv; v++) {
        double c[3] = {0, 0, 0}, n[3] = {0, 0, 0}, *q = np + 3 * (size_t)v;
        int val = valence(e, v);
        memcpy(q, P(e, v), 3 * sizeof *q);
        if (val == 0)
            continue;
        for (int k = e->vstart[v]; k < e->vstart[v + 1]; k++) {
            const int *f = e->tri + 3 * e->vtri[k];
            double fn[3];
            normal(P(e, f[0]), P(e, f[1]), P(e, f[2]), fn);
            for (int i = 0; i < 3; i++) {
                n[i] += fn[i];
                if (f[i] != v)
                    for (int j = 0; j < 3; j++)
                        c[j] += P(e, f[i])[j];
            }
        }
        double d[3], ln = sqrt(dot(n, n));
        for (int j = 0; j < 3; j++)
            d[j] = c[j] / (2.0 * val) - q[j];
        if (ln > 0) {
            double dn = dot(d, n) / (ln * ln);
            for (int j = 0; j < 3; j++)
                d[j] -= dn * n[j];
        }
        for (int j = 0; j < 3; j++)
            q[j] += lambda * d[j];
        if (g && g->project)
            g->project(g->ctx, q);
    }
    memcpy(e->xyz, np, 3 * (size_t)e->nv * sizeof *np);
    free(np);
    return 0;
}

static void update_sizes(synth_edit *e, const synth_geom *g)
{
    if (g->size)
        for (int v = 0; v < e->nv; v++)
            e->size[v] = g->size(g->ctx, P(e, v));
}

int synth_edit_remesh(synth_edit *e, const synth_geom *g, int iterations)
{
    op_spec split = {.kind = OP_SPLIT, .hi = 4.0 / 3.0, .max_batches = 8, .max_ops = -1};
    op_spec collapse = {.kind = OP_COLLAPSE, .lo = 0.8, .hi = 4.0 / 3.0, .min_cos = 0.5,
                        .max_batches = 8, .max_ops = -1};
    op_spec flip = {.kind = OP_FLIP_VALENCE, .min_cos = 0.5, .max_batches = 4, .max_ops = -1};
    for (int it = 0; it < iterations; it++) {
        update_sizes(e, g);
        if (run(e, g, &split) || run(e, g, &collapse) || run(e, g, &flip) ||
            synth_edit_relax(e, g, 0.5))
            return -1;
    }
    update_sizes(e, g);
    return 0;
}

int synth_edit_to_count(synth_edit *e, const synth_geom *g, int target)
{
    for (int round = 0; round < 50 && e->nv != target; round++) {
        int nv = e->nv;
        op_spec s = {.min_cos = 0.5, .max_batches = 1};
        if (nv > target) {
            s.kind = OP_COLLAPSE;
            s.lo = INFINITY;
            s.hi = 2.0;
            s.max_ops = nv - target;
        } else {
            s.kind = OP_SPLIT;
            s.hi = 0;
            s.max_ops = target - nv;
        }
        if (run(e, g, &s))
            return -1;
        if (e->nv == nv)
            break;
    }
    return 0;
}

int synth_edit_refine(synth_edit *e, const synth_geom *g, const synth_region *r,
                      double factor)
{
    op_spec s = {.kind = OP_SPLIT, .hi = factor, .region = r, .old_only = 1, .until_done = 1,
                 .max_batches = 10, .max_ops = -1};
    return run(e, g, &s);
}

int synth_edit_coarsen(synth_edit *e, const synth_region *r, double factor, int rounds)
{
    op_spec s = {.kind = OP_COLLAPSE, .lo = factor, .hi = 2.5 * factor, .min_cos = 0.7,
                 .min_angle = 10 * PI / 180, .region = r, .max_batches = rounds, .max_ops = -1};
    return run(e, NULL, &s);
}

int synth_edit_flip_random(synth_edit *e, const synth_region *r, double prob, uint64_t *rng)
{
    op_spec s = {.kind = OP_FLIP_RANDOM, .min_cos = 0.5, .region = r, .max_batches = 1,
                 .max_ops = -1, .prob = prob, .rng = rng};
    return run(e, NULL, &s);
}

int synth_edit_delaunay(synth_edit *e, const synth_region *r)
{
    op_spec s = {.kind = OP_FLIP_DELAUNAY, .min_cos = 0.5, .region = r, .max_batches = 6,
                 .max_ops = -1};
    return run(e, NULL, &s);
}
