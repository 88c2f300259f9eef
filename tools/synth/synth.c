/* Synthetic collections (synth.h): the template surface of a creature, its
 * random poses by linear blend skinning, per-shape retriangulation, noise
 * and ground truth. */
#include "synth/synth.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "synth/synth_creature.h"
#include "synth/synth_edit.h"
#include "synth/synth_polygonize.h"
#include "synth/synth_rng.h"

#define NBUMPS 8
#define PI 3.14159265358979323846

/* Random streams of synth_rng_stream(seed, shape, purpose). */
enum { STREAM_TEMPLATE, STREAM_POSE, STREAM_RETRI, STREAM_NOISE, STREAM_SHUFFLE, STREAM_SHOT };

static const char *const creature_names[MSC_SYNTH_NCREATURES] = {"humanoid", "quadruped",
                                                                 "centaur"};

const char *msc_synth_creature_name(msc_synth_creature c)
{
    return c >= 0 && c < MSC_SYNTH_NCREATURES ? creature_names[c] : NULL;
}

int msc_synth_creature_from_name(const char *name, msc_synth_creature *out)
{
    for (int c = 0; c < MSC_SYNTH_NCREATURES; c++)
        if (strcmp(name, creature_names[c]) == 0) {
            *out = (msc_synth_creature)c;
            return 0;
        }
    return -1;
}

void msc_synth_params_default(msc_synth_params *p)
{
    memset(p, 0, sizeof *p);
    p->creature = MSC_SYNTH_HUMANOID;
    p->n_shapes = 6;
    p->target_vertices = 5000;
    p->seed = 1;
    p->shot_noise_amplitude = 10;
    p->asymmetry = MSC_SYNTH_DEFAULT_ASYMMETRY;
    p->limb_thickness = 1;
}

/* The rest surface: its implicit function and the remeshing sizing field
 * size(p) = min(lambda * exp(sum of random Gaussian bumps), kappa * limb
 * radius); the second term keeps about 8 edges around the thinnest limbs. */
typedef struct surface {
    synth_creature cr;
    double bump_c[NBUMPS][3], bump_s[NBUMPS], bump_g[NBUMPS];
    double lambda, kappa;
} surface;

static double implicit_cb(void *ctx, const double p[3])
{
    return synth_implicit(&((const surface *)ctx)->cr, p, NULL);
}

static void project_cb(void *ctx, double p[3])
{
    synth_project(&((const surface *)ctx)->cr, p);
}

static double dist2(const double *a, const double *b)
{
    return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
           (a[2] - b[2]) * (a[2] - b[2]);
}

static double modulation(const surface *s, const double p[3])
{
    double x = 0;
    for (int j = 0; j < NBUMPS; j++)
        x += s->bump_g[j] * exp(-dist2(p, s->bump_c[j]) / (2 * s->bump_s[j] * s->bump_s[j]));
    return exp(x);
}

static double size_cb(void *ctx, const double p[3])
{
    const surface *s = ctx;
    return fmin(s->lambda * modulation(s, p), s->kappa * synth_local_radius(&s->cr, p));
}

/* Per triangle of e: area, sizing modulation and limb radius at its
 * centroid (3 nf doubles), for predicting vertex counts. */
static double *triangle_samples(const surface *s, const synth_edit *e)
{
    double *amr = malloc(3 * (size_t)e->nf * sizeof *amr);
    if (!amr)
        return NULL;
    for (int t = 0; t < e->nf; t++) {
        const int *f = e->tri + 3 * t;
        const double *a = e->xyz + 3 * f[0], *b = e->xyz + 3 * f[1], *c = e->xyz + 3 * f[2];
        double u[3], v[3], m[3];
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = c[k] - a[k];
            m[k] = (a[k] + b[k] + c[k]) / 3;
        }
        double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2],
               cz = u[0] * v[1] - u[1] * v[0];
        amr[3 * t] = 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
        amr[3 * t + 1] = modulation(s, m);
        amr[3 * t + 2] = synth_local_radius(&s->cr, m);
    }
    return amr;
}

/* The remesher ends with about this many times the vertices the area
 * estimate gives (edges settle somewhat shorter than their target). */
#define REMESH_SURPLUS 1.2

/* Vertices an isotropic remesh at lambda would make: where the target edge
 * is L, area A holds A / (sqrt(3)/4 L^2) triangles, half as many vertices. */
static double expected_vertices(const surface *s, const double *amr, int nf, double lambda)
{
    double n = 0;
    for (int t = 0; t < nf; t++) {
        double L = fmin(lambda * amr[3 * t + 1], s->kappa * amr[3 * t + 2]);
        n += amr[3 * t] / (sqrt(3.0) / 4 * L * L) / 2;
    }
    return REMESH_SURPLUS * n;
}

/* Sets s->lambda so that remeshing e gives about target vertices (bisection
 * on a log scale; the count decreases with lambda). -1 if out of memory. */
static int solve_lambda(surface *s, const synth_edit *e, int target)
{
    double *amr = triangle_samples(s, e);
    if (!amr)
        return -1;
    double lo = 1e-4, hi = 1.0;
    for (int it = 0; it < 40; it++) {
        double mid = sqrt(lo * hi);
        if (expected_vertices(s, amr, e->nf, mid) > target)
            lo = mid;
        else
            hi = mid;
    }
    s->lambda = sqrt(lo * hi);
    free(amr);
    return 0;
}

static int key_cmp(const void *x, const void *y)
{
    long long a = *(const long long *)x, b = *(const long long *)y;
    return (a > b) - (a < b);
}

/* 0 if m is closed and manifold at its edges (every directed edge once and
 * its reverse once), connected and of genus 0 (V - E + F = 2); 1 if not;
 * -1 if out of memory. */
static int check_surface(const msc_mesh *m)
{
    if (m->nf % 2 || m->nv - m->nf / 2 != 2 || msc_mesh_components(m, NULL) != 1)
        return 1;
    size_t ne = 3 * (size_t)m->nf;
    long long *key = malloc(ne * sizeof *key);
    if (!key)
        return -1;
    for (size_t k = 0; k < ne; k++)
        key[k] = (long long)m->tri[k] * m->nv + m->tri[k % 3 == 2 ? k - 2 : k + 1];
    qsort(key, ne, sizeof *key, key_cmp);
    int rc = 0;
    for (size_t k = 0; k < ne && !rc; k++) {
        long long a = key[k] / m->nv, b = key[k] % m->nv, rev = b * m->nv + a;
        if (a == b || (k > 0 && key[k] == key[k - 1]) ||
            !bsearch(&rev, key, ne, sizeof *key, key_cmp))
            rc = 1;
    }
    free(key);
    return rc;
}

typedef struct template {
    surface s;
    msc_mesh mesh;        /* rest pose */
    synth_weights *w;     /* nv */
    int *adj_start, *adj; /* vertex neighbours (nv+1 offsets into 3 nf) */
    double height;        /* largest extent of the rest pose */
    int n_tips, tip[MSC_SYNTH_MAX_TIPS];
    const char *tip_name[MSC_SYNTH_MAX_TIPS];
} template;

/* Neighbours of every vertex of a closed mesh: in each triangle, the vertex
 * after v is a neighbour, and around v every neighbour is that once. */
static int adjacency(const int *tri, int nf, int nv, int **start, int **adj)
{
    *start = calloc((size_t)nv + 1, sizeof **start);
    *adj = malloc(3 * (size_t)nf * sizeof **adj);
    if (!*start || !*adj)
        return -1;
    for (int k = 0; k < 3 * nf; k++)
        (*start)[tri[k] + 1]++;
    for (int v = 0; v < nv; v++)
        (*start)[v + 1] += (*start)[v];
    for (int k = 0; k < 3 * nf; k++)
        (*adj)[(*start)[tri[k]]++] = tri[k % 3 == 2 ? k - 2 : k + 1];
    for (int v = nv; v > 0; v--)
        (*start)[v] = (*start)[v - 1];
    (*start)[0] = 0;
    return 0;
}

/* From vertex v, steps to the neighbour nearest p as long as that is
 * nearer: the vertex nearest p, unless the surface folds back within an
 * edge or two (it does not here). */
static int walk_nearest(const double *xyz, const int *start, const int *adj, int v,
                        const double p[3])
{
    double best = dist2(xyz + 3 * (size_t)v, p);
    for (;;) {
        int next = v;
        for (int k = start[v]; k < start[v + 1]; k++) {
            double d = dist2(xyz + 3 * (size_t)adj[k], p);
            if (d < best) {
                best = d;
                next = adj[k];
            }
        }
        if (next == v)
            return v;
        v = next;
    }
}

/* The rest surface of T->s as a mesh of exactly target vertices into
 * T->mesh: polygonized on a grid fine enough for the thinnest limb (a few
 * times more vertices than needed), then remeshed to the sizing field. */
static int remesh_template(template *T, int target, uint64_t seed, msc_err *err)
{
    surface *s = &T->s;
    double lo[3], hi[3], h = 0.7 * synth_min_radius(&s->cr);
    synth_bounds(&s->cr, lo, hi);
    T->height = 0;
    for (int k = 0; k < 3; k++) {
        T->height = fmax(T->height, hi[k] - lo[k]);
        lo[k] -= 3 * h;
        hi[k] += 3 * h;
    }
    double *xyz;
    int *tri, nv, nf;
    if (synth_polygonize(implicit_cb, s, lo, hi, h, &xyz, &nv, &tri, &nf))
        return msc_fail(err, MSC_ENOMEM, "synthetic template: out of memory polygonizing");
    synth_edit e;
    int rc = synth_edit_init(&e, xyz, nv, tri, nf, 0);
    free(xyz);
    free(tri);
    if (rc)
        return msc_fail(err, MSC_ENOMEM, "synthetic template: out of memory");
    uint64_t rng = synth_rng_stream(seed, 0, STREAM_TEMPLATE);
    for (int j = 0; j < NBUMPS; j++) {
        memcpy(s->bump_c[j], e.xyz + 3 * (size_t)synth_rng_int(&rng, e.nv), sizeof s->bump_c[j]);
        s->bump_s[j] = synth_rng_range(&rng, 0.05, 0.15) * T->height;
        s->bump_g[j] = synth_rng_range(&rng, -0.8, 0.8);
    }
    synth_geom g = {project_cb, size_cb, s};
    /* Aim the sizing field at the target, remesh, then hit the target
     * exactly with a last round of collapses or splits. */
    rc = synth_edit_relax(&e, &g, 0.5) || solve_lambda(s, &e, target) ||
         synth_edit_remesh(&e, &g, 4) || synth_edit_to_count(&e, &g, target);
    for (int it = 0; it < 2 && !rc; it++)
        rc = synth_edit_delaunay(&e, NULL) || synth_edit_relax(&e, &g, 0.5);
    if (!rc) {
        T->mesh.nv = e.nv;
        T->mesh.nf = e.nf;
        T->mesh.xyz = malloc(3 * (size_t)e.nv * sizeof *T->mesh.xyz);
        T->mesh.tri = malloc(3 * (size_t)e.nf * sizeof *T->mesh.tri);
        rc = !T->mesh.xyz || !T->mesh.tri;
    }
    if (!rc) {
        memcpy(T->mesh.xyz, e.xyz, 3 * (size_t)e.nv * sizeof *e.xyz);
        memcpy(T->mesh.tri, e.tri, 3 * (size_t)e.nf * sizeof *e.tri);
    }
    synth_edit_free(&e);
    return rc ? msc_fail(err, MSC_ENOMEM, "synthetic template: out of memory remeshing") : MSC_OK;
}

/* Each extremity: the template vertex nearest to its bone's tip. */
static void find_tips(template *T)
{
    const synth_creature *cr = &T->s.cr;
    T->n_tips = 0;
    for (int i = 0; i < cr->nbones; i++) {
        if (!cr->bone[i].tip)
            continue;
        double tp[3], best = INFINITY;
        int bv = 0;
        synth_tip_point(cr, i, tp);
        for (int v = 0; v < T->mesh.nv; v++) {
            double d = dist2(T->mesh.xyz + 3 * (size_t)v, tp);
            if (d < best) {
                best = d;
                bv = v;
            }
        }
        T->tip[T->n_tips] = bv;
        T->tip_name[T->n_tips++] = cr->bone[i].tip;
    }
}

static int build_template(const msc_synth_params *p, template *T, msc_err *err)
{
    synth_creature_init(p->creature, p->asymmetry, p->limb_thickness, &T->s.cr);
    T->s.kappa = 2 * PI / 8;
    int rc = remesh_template(T, p->target_vertices, p->seed, err);
    if (rc)
        return rc;
    rc = check_surface(&T->mesh);
    if (rc > 0 || T->mesh.nv != p->target_vertices)
        return msc_fail(err, MSC_EINTERNAL,
                        "synthetic %s template: %d vertices, not a closed connected genus-0 "
                        "surface of %d; this is a bug in the generator",
                        creature_names[p->creature], T->mesh.nv, p->target_vertices);
    T->w = malloc((size_t)T->mesh.nv * sizeof *T->w);
    if (rc || !T->w ||
        adjacency(T->mesh.tri, T->mesh.nf, T->mesh.nv, &T->adj_start, &T->adj))
        return msc_fail(err, MSC_ENOMEM, "synthetic template: out of memory");
    for (int v = 0; v < T->mesh.nv; v++)
        synth_skin_weights(&T->s.cr, T->mesh.xyz + 3 * (size_t)v, &T->w[v]);
    find_tips(T);
    return MSC_OK;
}

static void template_free(template *T)
{
    free(T->mesh.xyz);
    free(T->mesh.tri);
    free(T->w);
    free(T->adj_start);
    free(T->adj);
}

/* The rest-pose mesh of shape k after a non-uniform retriangulation: in
 * three random balls (radius 3.5-8% of the body's size) the edges longer
 * than their neighbourhood's mean are split, the new vertices projected onto
 * the rest surface; in three others (5-11%) short edges are collapsed, two
 * rounds; in three others random edges are flipped. Refined and coarsened
 * balls are then made locally Delaunay again. The sizes are tuned so that
 * the vertex count stays within about 12% of the template's, 0% on average. */
static int retriangulate(const template *T, uint64_t *rng, synth_edit *e)
{
    if (synth_edit_init(e, T->mesh.xyz, T->mesh.nv, T->mesh.tri, T->mesh.nf, 1) ||
        synth_edit_local_size(e, 1.0))
        return -1;
    enum { PER_KIND = 3, KINDS = 3 };
    static const double rmin[KINDS] = {0.035, 0.05, 0.05}, rmax[KINDS] = {0.08, 0.11, 0.11};
    double center[KINDS * PER_KIND][3], radius[KINDS * PER_KIND];
    synth_region region[KINDS], changed = {2 * PER_KIND, center, radius};
    for (int k = 0; k < KINDS; k++) {
        for (int i = k * PER_KIND; i < (k + 1) * PER_KIND; i++) {
            memcpy(center[i], T->mesh.xyz + 3 * (size_t)synth_rng_int(rng, T->mesh.nv),
                   sizeof center[i]);
            radius[i] = synth_rng_range(rng, rmin[k], rmax[k]) * T->height;
        }
        region[k].n = PER_KIND;
        region[k].center = center + k * PER_KIND;
        region[k].radius = radius + k * PER_KIND;
    }
    synth_geom g = {project_cb, NULL, (void *)&T->s};
    if (synth_edit_refine(e, &g, &region[0], 1.05) ||
        synth_edit_coarsen(e, &region[1], 1.5, 2) ||
        synth_edit_flip_random(e, &region[2], 0.5, rng) || synth_edit_delaunay(e, &changed))
        return -1;
    /* The edits tracked a template vertex a few edges away at most; make it
     * the nearest one, both ways. */
    int *start, *adj;
    if (adjacency(e->tri, e->nf, e->nv, &start, &adj)) {
        free(start);
        free(adj);
        return -1;
    }
    for (int v = 0; v < e->nv; v++)
        e->ref[v] = walk_nearest(T->mesh.xyz, T->adj_start, T->adj, e->ref[v],
                                 e->xyz + 3 * (size_t)v);
    for (int r = 0; r < e->nref; r++)
        e->from_ref[r] = walk_nearest(e->xyz, start, adj, e->from_ref[r],
                                      T->mesh.xyz + 3 * (size_t)r);
    free(start);
    free(adj);
    return 0;
}

/* Area-weighted unit vertex normals, nv*3. */
static double *vertex_normals(const msc_mesh *m)
{
    double *n = calloc(3 * (size_t)m->nv, sizeof *n);
    if (!n)
        return NULL;
    for (int t = 0; t < m->nf; t++) {
        const int *f = m->tri + 3 * t;
        const double *a = m->xyz + 3 * f[0], *b = m->xyz + 3 * f[1], *c = m->xyz + 3 * f[2];
        double u[3], v[3];
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = c[k] - a[k];
        }
        double fn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0]};
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                n[3 * (size_t)f[i] + k] += fn[k];
    }
    for (int v = 0; v < m->nv; v++) {
        double *x = n + 3 * (size_t)v, l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        for (int k = 0; k < 3 && l > 0; k++)
            x[k] /= l;
    }
    return n;
}

/* Normal noise, then shot noise (paper Sec. 7), scaled by the clean mesh's
 * mean edge length. */
static int add_noise(const msc_synth_params *p, int k, msc_mesh *m)
{
    double eps = msc_mesh_mean_edge(m);
    if (p->normal_noise > 0) {
        double *n = vertex_normals(m);
        if (!n)
            return -1;
        uint64_t rng = synth_rng_stream(p->seed, (uint64_t)k, STREAM_NOISE);
        for (int v = 0; v < m->nv; v++) {
            double a = synth_rng_range(&rng, -1, 1) * p->normal_noise * eps;
            for (int i = 0; i < 3; i++)
                m->xyz[3 * (size_t)v + i] += a * n[3 * (size_t)v + i];
        }
        free(n);
    }
    int count = (int)lround(p->shot_noise_fraction * m->nv);
    if (count > 0 && p->shot_noise_amplitude > 0) {
        int *idx = malloc((size_t)m->nv * sizeof *idx);
        if (!idx)
            return -1;
        uint64_t rng = synth_rng_stream(p->seed, (uint64_t)k, STREAM_SHOT);
        for (int v = 0; v < m->nv; v++)
            idx[v] = v;
        for (int j = 0; j < count; j++) {
            int r = j + synth_rng_int(&rng, m->nv - j), v = idx[r];
            idx[r] = idx[j];
            idx[j] = v;
            double d[3], l;
            do {
                for (int i = 0; i < 3; i++)
                    d[i] = synth_rng_range(&rng, -1, 1);
                l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            } while (l > 1 || l < 1e-3);
            double a = synth_rng_uniform(&rng) * p->shot_noise_amplitude * eps;
            for (int i = 0; i < 3; i++)
                m->xyz[3 * (size_t)v + i] += a * d[i] / l;
        }
        free(idx);
    }
    return 0;
}

/* Renumbers shape k's vertices by a random permutation. */
static int shuffle(const msc_synth_params *p, int k, int nref, msc_synth_shape *sh)
{
    msc_mesh *m = &sh->mesh;
    int *perm = malloc((size_t)m->nv * sizeof *perm), *to = malloc((size_t)m->nv * sizeof *to);
    double *xyz = malloc(3 * (size_t)m->nv * sizeof *xyz);
    if (!perm || !to || !xyz) {
        free(perm);
        free(to);
        free(xyz);
        return -1;
    }
    uint64_t rng = synth_rng_stream(p->seed, (uint64_t)k, STREAM_SHUFFLE);
    for (int v = 0; v < m->nv; v++)
        perm[v] = v;
    for (int v = m->nv - 1; v > 0; v--) {
        int r = synth_rng_int(&rng, v + 1), x = perm[v];
        perm[v] = perm[r];
        perm[r] = x;
    }
    for (int v = 0; v < m->nv; v++) {
        memcpy(xyz + 3 * (size_t)perm[v], m->xyz + 3 * (size_t)v, 3 * sizeof *xyz);
        to[perm[v]] = sh->to_ref[v];
    }
    for (int i = 0; i < 3 * m->nf; i++)
        m->tri[i] = perm[m->tri[i]];
    for (int r = 0; r < nref; r++)
        sh->from_ref[r] = perm[sh->from_ref[r]];
    free(m->xyz);
    free(sh->to_ref);
    m->xyz = xyz;
    sh->to_ref = to;
    free(perm);
    return 0;
}

static int make_shape(const msc_synth_params *p, const template *T, int k, msc_synth_shape *sh)
{
    synth_pose pose;
    if (k == 0) {
        synth_pose_rest(&T->s.cr, &pose);
    } else {
        uint64_t rng = synth_rng_stream(p->seed, (uint64_t)k, STREAM_POSE);
        synth_pose_random(&T->s.cr, &rng, &pose);
    }
    int nref = T->mesh.nv;
    synth_edit e;
    memset(&e, 0, sizeof e);
    const double *rest = T->mesh.xyz;
    const int *tri = T->mesh.tri;
    int nv = T->mesh.nv, nf = T->mesh.nf;
    if (p->retriangulate) {
        uint64_t rng = synth_rng_stream(p->seed, (uint64_t)k, STREAM_RETRI);
        if (retriangulate(T, &rng, &e)) {
            synth_edit_free(&e);
            return -1;
        }
        rest = e.xyz;
        tri = e.tri;
        nv = e.nv;
        nf = e.nf;
    }
    msc_mesh *m = &sh->mesh;
    m->nv = nv;
    m->nf = nf;
    m->xyz = malloc(3 * (size_t)nv * sizeof *m->xyz);
    m->tri = malloc(3 * (size_t)nf * sizeof *m->tri);
    sh->to_ref = malloc((size_t)nv * sizeof *sh->to_ref);
    sh->from_ref = malloc((size_t)nref * sizeof *sh->from_ref);
    int rc = !m->xyz || !m->tri || !sh->to_ref || !sh->from_ref ? -1 : 0;
    if (!rc) {
        memcpy(m->tri, tri, 3 * (size_t)nf * sizeof *tri);
        for (int v = 0; v < nv; v++) {
            /* Vertices a retriangulation kept sit exactly on their template
             * vertex and share its weights; new ones get their own. */
            const double *x = rest + 3 * (size_t)v;
            int r = p->retriangulate ? e.ref[v] : v;
            const synth_weights *w = &T->w[r];
            synth_weights own;
            if (memcmp(x, T->mesh.xyz + 3 * (size_t)r, 3 * sizeof *x) != 0) {
                synth_skin_weights(&T->s.cr, x, &own);
                w = &own;
            }
            synth_skin(&pose, w, x, m->xyz + 3 * (size_t)v);
        }
        for (int v = 0; v < nv; v++)
            sh->to_ref[v] = p->retriangulate ? e.ref[v] : v;
        for (int r = 0; r < nref; r++)
            sh->from_ref[r] = p->retriangulate ? e.from_ref[r] : r;
    }
    synth_edit_free(&e);
    if (!rc && p->shuffle)
        rc = shuffle(p, k, nref, sh);
    if (!rc)
        rc = add_noise(p, k, m);
    return rc;
}

static int check_params(const msc_synth_params *p, msc_err *err)
{
    if (p->creature < 0 || p->creature >= MSC_SYNTH_NCREATURES)
        return msc_fail(err, MSC_EINPUT, "synthetic creature %d unknown (humanoid, quadruped, centaur)",
                        (int)p->creature);
    if (p->n_shapes < 1 || p->n_shapes > MSC_SYNTH_MAX_SHAPES)
        return msc_fail(err, MSC_EINPUT, "number of shapes %d not in [1, %d]", p->n_shapes,
                        MSC_SYNTH_MAX_SHAPES);
    if (p->target_vertices < MSC_SYNTH_MIN_VERTICES || p->target_vertices > MSC_SYNTH_MAX_VERTICES)
        return msc_fail(err, MSC_EINPUT, "target vertex count %d not in [%d, %d]",
                        p->target_vertices, MSC_SYNTH_MIN_VERTICES, MSC_SYNTH_MAX_VERTICES);
    if (!(p->limb_thickness >= MSC_SYNTH_MIN_LIMB_THICKNESS &&
          p->limb_thickness <= MSC_SYNTH_MAX_LIMB_THICKNESS))
        return msc_fail(err, MSC_EINPUT, "limb thickness %g not in [%g, %g]",
                        p->limb_thickness, MSC_SYNTH_MIN_LIMB_THICKNESS,
                        MSC_SYNTH_MAX_LIMB_THICKNESS);
    if (!(p->asymmetry >= 0 && p->asymmetry <= MSC_SYNTH_MAX_ASYMMETRY))
        return msc_fail(err, MSC_EINPUT, "asymmetry %g not in [0, %g]", p->asymmetry,
                        MSC_SYNTH_MAX_ASYMMETRY);
    if (!(p->normal_noise >= 0 && p->normal_noise <= 100))
        return msc_fail(err, MSC_EINPUT, "normal noise %g not in [0, 100] mean edge lengths",
                        p->normal_noise);
    if (!(p->shot_noise_fraction >= 0 && p->shot_noise_fraction <= 1))
        return msc_fail(err, MSC_EINPUT, "shot noise fraction %g not in [0, 1]",
                        p->shot_noise_fraction);
    if (!(p->shot_noise_amplitude >= 0 && p->shot_noise_amplitude <= 1000))
        return msc_fail(err, MSC_EINPUT, "shot noise amplitude %g not in [0, 1000] mean edge lengths",
                        p->shot_noise_amplitude);
    return MSC_OK;
}

int msc_synth_generate(const msc_synth_params *p, msc_synth_collection *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int rc = check_params(p, err);
    if (rc)
        return rc;
    template T;
    memset(&T, 0, sizeof T);
    rc = build_template(p, &T, err);
    if (rc) {
        template_free(&T);
        return rc;
    }
    out->shape = calloc((size_t)p->n_shapes, sizeof *out->shape);
    out->gt = calloc((size_t)p->n_shapes, sizeof *out->gt);
    if (!out->shape || !out->gt)
        rc = msc_fail(err, MSC_ENOMEM, "synthetic collection: out of memory");
    out->n_shapes = p->n_shapes;
    out->nref = T.mesh.nv;
    out->same_connectivity = !p->retriangulate && !p->shuffle;
    out->n_tips = T.n_tips;
    memcpy(out->tip, T.tip, sizeof T.tip);
    memcpy(out->tip_name, T.tip_name, sizeof T.tip_name);
    for (int k = 0; k < p->n_shapes && !rc; k++) {
        if (make_shape(p, &T, k, &out->shape[k])) {
            rc = msc_fail(err, MSC_ENOMEM, "synthetic shape %d: out of memory", k);
            break;
        }
        out->gt[k].to_ref = out->shape[k].to_ref;
        out->gt[k].from_ref = out->shape[k].from_ref;
        out->gt[k].nref = out->nref;
    }
    template_free(&T);
    if (rc)
        msc_synth_free(out);
    return rc;
}

void msc_synth_free(msc_synth_collection *c)
{
    for (int k = 0; c->shape && k < c->n_shapes; k++) {
        msc_mesh_free(&c->shape[k].mesh);
        free(c->shape[k].to_ref);
        free(c->shape[k].from_ref);
    }
    free(c->shape);
    free(c->gt);
    memset(c, 0, sizeof *c);
}
