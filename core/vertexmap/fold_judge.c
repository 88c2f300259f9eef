/* The fold judge of a pair's candidate maps (fold_judge.h). */
#include "msc/fold_judge.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "image_bytes.h"
#include "mesh/mesh_adjacency.h"
#include "msc/mesh_orient.h"
#include "util/vec3.h"
#include "vertexmap/coarse_mesh.h"
#include "vertexmap/vertex_map_impl.h"

/* The judge's extension: a rough start suffices, ZoomOut refines it, and a
 * pair's candidates are judged many times over, so a vertex looks at its 8
 * nearest samples and descends from one start instead of 32 and 3. */
#define JUDGE_ANCHORS 8
#define JUDGE_STARTS 1

/* The scores a source shape's maps got: a list, as a shape is the source
 * of a few dozen scored maps at most. */
typedef struct memo_entry {
    const msc_judge_shape *b;
    uint64_t hash;
    int *dense;
    double score;
} memo_entry;

struct msc_fold_memo {
    pthread_mutex_t mu;
    memo_entry *e;
    int n, cap;
};

static uint64_t map_hash(const int *d, int n)
{
    return msc_fnv1a((const unsigned char *)d, (size_t)n * sizeof *d);
}

/* 1 and *score if a scored this map to b before. */
static int memo_find(const msc_judge_shape *a, const msc_judge_shape *b,
                     const int *d, int n, uint64_t h, double *score)
{
    struct msc_fold_memo *m = a->memo;
    int found = 0;
    pthread_mutex_lock(&m->mu);
    for (int i = 0; i < m->n && !found; i++)
        if (m->e[i].b == b && m->e[i].hash == h &&
            !memcmp(m->e[i].dense, d, (size_t)n * sizeof *d)) {
            *score = m->e[i].score;
            found = 1;
        }
    pthread_mutex_unlock(&m->mu);
    return found;
}

/* Keeps the score (out of memory: not kept, computed again if asked). */
static void memo_add(const msc_judge_shape *a, const msc_judge_shape *b,
                     const int *d, int n, uint64_t h, double score)
{
    struct msc_fold_memo *m = a->memo;
    int *copy = malloc((size_t)n * sizeof *copy);
    if (!copy)
        return;
    memcpy(copy, d, (size_t)n * sizeof *d);
    pthread_mutex_lock(&m->mu);
    if (m->n == m->cap) {
        int cap = m->cap ? 2 * m->cap : 16;
        memo_entry *e = realloc(m->e, (size_t)cap * sizeof *e);
        if (e) {
            m->e = e;
            m->cap = cap;
        }
    }
    if (m->n < m->cap) {
        m->e[m->n++] = (memo_entry){b, h, copy, score};
        copy = NULL;
    }
    pthread_mutex_unlock(&m->mu);
    free(copy);
}

/* (p1 - p0) x (p2 - p0) of triangle (u, v, w) of m's coordinates. */
static void face_normal(const msc_mesh *m, int u, int v, int w, double n[3])
{
    double e1[3], e2[3];
    sub3(m->xyz + 3 * v, m->xyz + 3 * u, e1);
    sub3(m->xyz + 3 * w, m->xyz + 3 * u, e2);
    cross3(e1, e2, n);
}

void msc_judge_shape_free(msc_judge_shape *s)
{
    if (!s)
        return;
    free(s->coarse.xyz);
    free(s->coarse.tri);
    free(s->view.samples);
    free(s->view.fields);
    free(s->normal);
    msc_spectrum_free(&s->spectrum);
    if (s->graph)
        msc_adjacency_free(s->graph);
    free(s->graph);
    if (s->memo) {
        for (int i = 0; i < s->memo->n; i++)
            free(s->memo->e[i].dense);
        free(s->memo->e);
        pthread_mutex_destroy(&s->memo->mu);
        free(s->memo);
    }
    memset(s, 0, sizeof *s);
}

/* The largest distance of a vertex of m to its nearest sample of p. */
static double covering_radius(const msc_mesh *m, const msc_profile *p)
{
    double cover = 0;
    for (int v = 0; v < m->nv; v++) {
        double near = INFINITY;
        for (int q = 0; q < p->n_samples; q++)
            near = fmin(near, p->fields[(size_t)q * m->nv + v]);
        cover = fmax(cover, near);
    }
    return cover;
}

/* out->coarse and out->view: m (its triangles wound outward in tri)
 * coarsened with p's samples among the seeds, and p's samples and fields
 * restricted to the seeds. */
static int coarsen(const msc_mesh *m, const int *tri, const msc_profile *p,
                   msc_judge_shape *out, msc_err *err)
{
    msc_mesh wound = {m->nv, m->nf, m->xyz, (int *)tri};
    int *orig = NULL;
    int rc = msc_coarse_mesh(&wound, MSC_JUDGE_VERTICES, p->samples,
                             p->n_samples, &out->coarse, &orig, err);
    msc_mesh *c = &out->coarse;
    msc_profile *v = &out->view;
    if (!rc) {
        *v = (msc_profile){.nv = c->nv, .nf = c->nf, .n_ext = p->n_ext,
                           .n_samples = p->n_samples, .geodesic = p->geodesic,
                           .max_geodesic = p->max_geodesic, .area = p->area,
                           .oriented = 1};
        v->samples = malloc((size_t)p->n_samples * sizeof *v->samples);
        v->fields = malloc((size_t)p->n_samples * c->nv * sizeof *v->fields);
        if (!v->samples || !v->fields)
            rc = msc_fail(err, MSC_ENOMEM, "fold judge: out of memory for "
                          "%d vertices", c->nv);
    }
    /* the samples are the first seeds, in m's order among the others */
    for (int q = 0, i = 0; !rc && q < p->n_samples; q++) {
        while (orig[i] != p->samples[q])
            i = (i + 1) % c->nv;
        v->samples[q] = i;
    }
    for (int q = 0; !rc && q < p->n_samples; q++)
        for (int i = 0; i < c->nv; i++)
            v->fields[(size_t)q * c->nv + i] =
                p->fields[(size_t)q * m->nv + orig[i]];
    free(orig);
    return rc;
}

int msc_judge_shape_init(const msc_mesh *m, const msc_profile *p,
                         msc_judge_shape *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    if (!m || !p || !p->fields || p->nv != m->nv || p->nf != m->nf)
        return msc_fail(err, MSC_EINPUT, "fold judge: needs the mesh and its "
                        "profile with distance fields");
    out->mesh = m;
    out->profile = p;
    out->cover = covering_radius(m, p);
    out->memo = calloc(1, sizeof *out->memo);
    int *tri = malloc((size_t)m->nf * 3 * sizeof *tri + 1);
    if (!out->memo || !tri) {
        free(out->memo);
        free(tri);
        out->memo = NULL;
        return msc_fail(err, MSC_ENOMEM, "fold judge: out of memory for %d "
                        "triangles", m->nf);
    }
    pthread_mutex_init(&out->memo->mu, NULL);
    int orientable = 0;
    int rc = msc_mesh_orient(m, tri, &orientable, err);
    if (!rc && !orientable)
        rc = msc_fail(err, MSC_EINPUT, "fold judge: the mesh is not "
                      "orientable");
    if (!rc)
        rc = coarsen(m, tri, p, out, err);
    free(tri);
    msc_mesh *c = &out->coarse;
    if (!rc) {
        out->normal = calloc((size_t)c->nv * 3 + 1, sizeof *out->normal);
        if (!out->normal)
            rc = msc_fail(err, MSC_ENOMEM, "fold judge: out of memory for %d "
                          "vertices", c->nv);
    }
    for (int f = 0; !rc && f < c->nf; f++) {
        const int *t = c->tri + 3 * (size_t)f;
        double n[3];
        face_normal(c, t[0], t[1], t[2], n);
        for (int i = 0; i < 3; i++)
            for (int d = 0; d < 3; d++)
                out->normal[3 * (size_t)t[i] + d] += n[d];
    }
    if (!rc)
        rc = msc_spectrum_compute(c, MSC_JUDGE_BASIS, &out->spectrum, err);
    if (!rc && !(out->graph = calloc(1, sizeof *out->graph)))
        rc = msc_fail(err, MSC_ENOMEM, "fold judge: out of memory");
    if (!rc)
        rc = msc_adjacency_build(c, out->graph, err);
    if (rc)
        msc_judge_shape_free(out);
    return rc;
}

int msc_fold_score(const msc_judge_shape *a, const msc_judge_shape *b,
                   const int *dense, double *score, msc_err *err)
{
    const msc_mesh *ma = &a->coarse, *mb = &b->coarse;
    int ns = a->view.n_samples;
    uint64_t h = map_hash(dense, ns);
    if (memo_find(a, b, dense, ns, h, score))
        return MSC_OK;
    int *map = malloc((size_t)ma->nv * sizeof *map);
    if (!map)
        return msc_fail(err, MSC_ENOMEM, "fold judge: out of memory for %d "
                        "vertices", ma->nv);
    int rc = msc_vertex_map_with(ma, &a->view, a->graph, mb, &b->view, b->graph, dense,
                                 &a->spectrum, &b->spectrum, JUDGE_ANCHORS,
                                 JUDGE_STARTS, 1, map, err);
    long kept = 0, counted = 0;
    for (int f = 0; !rc && f < ma->nf; f++) {
        const int *t = ma->tri + 3 * (size_t)f;
        int u = map[t[0]], v = map[t[1]], w = map[t[2]];
        if (u == v || v == w || u == w)
            continue;
        double n[3], s = 0;
        face_normal(mb, u, v, w, n);
        for (int d = 0; d < 3; d++)
            s += n[d] * (b->normal[3 * (size_t)u + d] +
                         b->normal[3 * (size_t)v + d] +
                         b->normal[3 * (size_t)w + d]);
        counted++;
        kept += s > 0;
    }
    free(map);
    if (!rc) {
        *score = counted ? (double)kept / (double)counted : 0;
        memo_add(a, b, dense, ns, h, *score);
    }
    return rc;
}
