/* Stage 1, a shape's profile computed (msc_profile_compute, Sec. 3, 4.1):
 * the start vertex, farthest-point sampling of extremities and dense
 * samples, and the normalized geodesic matrix among them; profile.c holds
 * the profile's ownership and byte image.
 *
 * One farthest-point run gives both sample sets: its first n_ext samples are
 * the extremities, and continuing it to n_samples gives the dense samples
 * (the paper leaves it open; this continuation is what makes them
 * nested), so samples[0..n_ext) are the extremities.
 *
 * max_geodesic, the normalizer of Sec. 4.1, is the largest finite distance in
 * any field computed here (start search and samples). The extremities' fields
 * reach the far ends of the shape, so this is the diameter up to where the
 * samples fall; computing the exact diameter would need all-pairs fields. */
#include "msc/profile.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "msc/mesh_orient.h"
#include "mesh/mesh_spikes.h"
#include "msc/orientation.h"

/* Sources used to approximate the average geodesic distance function. */
#define START_SOURCES 16
/* Working memory bound: one double distance field per sample is kept until
 * the geodesic matrix is filled (n_samples * nv doubles, 1 GiB here). */
#define MAX_FIELD_ENTRIES ((size_t)1 << 27)

typedef struct sampler {
    const msc_mesh *m;
    msc_geodesic *solver;
    const unsigned char *spike; /* nv: never a sample, never the normalizer */
    double max_geodesic; /* largest finite distance to a non-spike vertex */
} sampler;

/* One single-source field; also updates the running max_geodesic. */
static int solve(sampler *s, int src, double *dist, msc_err *err)
{
    int rc = msc_geodesic_distances(s->solver, &src, 1, dist, err);
    if (rc)
        return rc;
    for (int v = 0; v < s->m->nv; v++)
        if (!s->spike[v] && isfinite(dist[v]) && dist[v] > s->max_geodesic)
            s->max_geodesic = dist[v];
    return MSC_OK;
}

/* The vertex of largest finite score not yet taken; ties go to the lowest
 * vertex id. -1 if none is left. */
static int argmax_free(const double *score, const unsigned char *taken, int nv)
{
    int best = -1;
    for (int v = 0; v < nv; v++)
        if (!taken[v] && isfinite(score[v]) &&
            (best < 0 || score[v] > score[best]))
            best = v;
    return best;
}

static void take_min(double *minf, const double *f, int nv)
{
    for (int v = 0; v < nv; v++)
        if (f[v] < minf[v])
            minf[v] = f[v];
}

/* Farthest-point sampling [Eldar et al. 1997]: src[0] is given; each next
 * source is the vertex farthest from all earlier ones (lowest id on ties).
 * fields: n*nv, field i of src[i]; the first `solved` of them are filled in
 * already. reuse (may be NULL): nreuse fields of sources reuse_src[] from an
 * earlier run; a source found there is copied, not solved again (a field
 * depends only on its source vertex, so this is exact). */
typedef struct fps_job {
    int n;
    int *src;
    double *fields;
    int solved;
    const int *reuse_src;
    const double *reuse_fields;
    int nreuse;
} fps_job;

static int field_of(sampler *s, const fps_job *job, int src, double *f,
                    msc_err *err)
{
    for (int r = 0; r < job->nreuse; r++)
        if (job->reuse_src[r] == src) {
            memcpy(f, job->reuse_fields + (size_t)r * s->m->nv,
                   (size_t)s->m->nv * sizeof *f);
            return MSC_OK;
        }
    return solve(s, src, f, err);
}

static int fps(sampler *s, fps_job *job, double *minf, unsigned char *taken,
               msc_err *err)
{
    int nv = s->m->nv;
    for (int v = 0; v < nv; v++) {
        minf[v] = INFINITY;
        taken[v] = s->spike[v];
    }
    for (int i = 0; i < job->n; i++) {
        if (i > 0) {
            job->src[i] = argmax_free(minf, taken, nv);
            if (job->src[i] < 0)
                return msc_fail(err, MSC_EINTERNAL,
                                "farthest-point sampling ran out of vertices "
                                "after %d samples", i);
        }
        double *f = job->fields + (size_t)i * nv;
        if (i >= job->solved) {
            int rc = field_of(s, job, job->src[i], f, err);
            if (rc)
                return rc;
        }
        taken[job->src[i]] = 1;
        take_min(minf, f, nv);
    }
    return MSC_OK;
}

/* The start vertex of Sec. 3: the maximum of the average geodesic distance
 * function [Hilaga et al. 2001]. Its exact value needs all nv fields; we
 * approximate the mean over the surface by the mean over k sources spread
 * evenly by farthest-point sampling from the lowest referenced vertex (a
 * quadrature with roughly equal cells), and take the argmax of that mean,
 * lowest vertex id on ties. On nearly isometric shapes this lands on the same
 * extreme region (a limb tip), which is all the sampling needs. */
static int find_start(sampler *s, fps_job *job, double *work,
                      unsigned char *taken, int *start, msc_err *err)
{
    int nv = s->m->nv;
    int rc = fps(s, job, work, taken, err);
    if (rc)
        return rc;
    for (int v = 0; v < nv; v++) {
        double sum = 0;
        for (int i = 0; i < job->n; i++)
            sum += job->fields[(size_t)i * nv + v];
        work[v] = sum; /* the sum ranks like the mean */
        taken[v] = s->spike[v];
    }
    *start = argmax_free(work, taken, nv);
    return MSC_OK;
}

/* Vertices a sample can be: reached by the field f, not a spike. */
static int count_candidates(const sampler *s, const double *f)
{
    int c = 0;
    for (int v = 0; v < s->m->nv; v++)
        c += isfinite(f[v]) && !s->spike[v];
    return c;
}

static int check_params(const msc_mesh *m, const msc_profile_params *p,
                        msc_err *err)
{
    if (!m || !p || m->nv < 1 || m->nf < 1 || !m->xyz || !m->tri)
        return msc_fail(err, MSC_EINPUT, "profile: empty mesh");
    if (p->n_ext < MSC_MIN_EXT || p->n_ext > MSC_MAX_EXT)
        return msc_fail(err, MSC_EINPUT,
                        "n_ext (N) = %d: must be in %d..%d", p->n_ext,
                        MSC_MIN_EXT, MSC_MAX_EXT);
    if (p->n_samples < p->n_ext || p->n_samples > MSC_MAX_SAMPLES)
        return msc_fail(err, MSC_EINPUT,
                        "n_samples (N-hat) = %d: must be in n_ext (%d)..%d",
                        p->n_samples, p->n_ext, MSC_MAX_SAMPLES);
    if (p->geodesic != MSC_GEODESIC_FMM && p->geodesic != MSC_GEODESIC_DIJKSTRA)
        return msc_fail(err, MSC_EINPUT, "unknown geodesic method %d",
                        (int)p->geodesic);
    if ((size_t)p->n_samples * (size_t)m->nv > MAX_FIELD_ENTRIES)
        return msc_fail(err, MSC_ELIMIT,
                        "n_samples %d x %d vertices needs more than %zu "
                        "distance entries of working memory; use fewer "
                        "samples or a coarser mesh",
                        p->n_samples, m->nv, MAX_FIELD_ENTRIES);
    return MSC_OK;
}

/* The first source: the lowest vertex used by a triangle that is not a
 * spike (a spike's field would set the normalizer); nv if none. */
static int lowest_referenced(const sampler *s)
{
    const msc_mesh *m = s->m;
    int lo = m->nv;
    for (size_t i = 0; i < (size_t)m->nf * 3; i++)
        if (m->tri[i] < lo && !s->spike[m->tri[i]])
            lo = m->tri[i];
    return lo;
}

/* geo[i][j] = (d(i,j) + d(j,i)) / 2 / max_geodesic: fast marching is not
 * exactly symmetric, and the matrix must be. */
static void fill_geo(msc_profile *out, const double *F, int nv)
{
    int n = out->n_samples;
    for (int i = 0; i < n; i++) {
        out->geo[(size_t)i * n + i] = 0;
        for (int j = i + 1; j < n; j++) {
            double dij = F[(size_t)i * nv + out->samples[j]];
            double dji = F[(size_t)j * nv + out->samples[i]];
            double g = (dij + dji) / 2 / out->max_geodesic;
            out->geo[(size_t)i * n + j] = g;
            out->geo[(size_t)j * n + i] = g;
        }
    }
}

static int fill_fields(msc_profile *out, const double *F, msc_err *err)
{
    size_t len = (size_t)out->n_samples * out->nv;
    out->fields = malloc(len * sizeof *out->fields);
    if (!out->fields)
        return msc_fail(err, MSC_ENOMEM, "profile: no memory for %zu-entry "
                        "distance fields", len);
    for (size_t i = 0; i < len; i++)
        out->fields[i] = (float)(F[i] / out->max_geodesic);
    return MSC_OK;
}

/* The gradient directions of every sample field at every sample, on the
 * mesh as wound by msc_profile_compute (consistently outward when it could
 * be; a non-orientable mesh keeps them in its own winding, unused). */
static int fill_grad(const msc_mesh *m, msc_profile *out, const double *F,
                     msc_err *err)
{
    size_t n = (size_t)out->n_samples;
    out->grad = malloc(n * n * 2 * sizeof *out->grad);
    if (!out->grad)
        return msc_fail(err, MSC_ENOMEM, "profile: no memory for %zu "
                        "gradients", n * n);
    return msc_sample_gradients(m, m->tri, out->samples, out->n_samples, F,
                                out->grad, err);
}

/* Cost: k = min(16, reachable) start-search solves plus n_samples solves,
 * minus any sample whose source the start search already solved. */
static int compute(sampler *s, const msc_profile_params *p, msc_profile *out,
                   msc_err *err)
{
    const msc_mesh *m = s->m;
    int nv = m->nv, rc;
    double *work = malloc((size_t)nv * sizeof *work);
    unsigned char *taken = malloc((size_t)nv);
    int start_src[START_SOURCES];
    fps_job start = {.n = 1, .src = start_src};
    start.fields = malloc((size_t)START_SOURCES * nv * sizeof *start.fields);
    fps_job dense = {.n = p->n_samples, .src = out->samples,
                     .reuse_src = start_src, .reuse_fields = start.fields};
    dense.fields = malloc((size_t)p->n_samples * nv * sizeof *dense.fields);
    if (!work || !taken || !start.fields || !dense.fields) {
        rc = msc_fail(err, MSC_ENOMEM, "profile: no memory for %d distance "
                      "fields of %d vertices", p->n_samples + START_SOURCES, nv);
        goto done;
    }

    start_src[0] = lowest_referenced(s);
    if (start_src[0] >= nv) {
        rc = msc_fail(err, MSC_EINPUT, "profile: no vertex is used by a "
                      "triangle (or every one is a spike)");
        goto done;
    }
    rc = solve(s, start_src[0], start.fields, err);
    if (rc)
        goto done;
    int reachable = count_candidates(s, start.fields);
    if (p->n_samples > reachable) {
        rc = msc_fail(err, MSC_EINPUT,
                      "n_samples (N-hat) = %d but the mesh has only %d "
                      "vertices on its surface", p->n_samples, reachable);
        goto done;
    }
    start.n = reachable < START_SOURCES ? reachable : START_SOURCES;
    start.solved = 1;
    rc = find_start(s, &start, work, taken, &out->samples[0], err);
    if (rc)
        goto done;

    dense.nreuse = start.n;
    rc = fps(s, &dense, work, taken, err);
    if (rc)
        goto done;

    out->max_geodesic = s->max_geodesic;
    if (!(out->max_geodesic > 0)) {
        rc = msc_fail(err, MSC_EINPUT, "profile: the mesh has zero geodesic "
                      "extent (all used vertices coincide)");
        goto done;
    }
    fill_geo(out, dense.fields, nv);
    rc = fill_grad(m, out, dense.fields, err);
    if (!rc && p->keep_fields)
        rc = fill_fields(out, dense.fields, err);
done:
    free(work);
    free(taken);
    free(start.fields);
    free(dense.fields);
    return rc;
}

/* Geodesics are computed on a consistently wound copy of m, so that a
 * file's face winding changes nothing: *wound gets m with its triangles
 * reoriented (wound->tri malloc'ed; the caller frees it after the solver,
 * which refers to *wound). NULL, with nothing left allocated, on failure. */
static msc_geodesic *wound_solver(const msc_mesh *m, msc_geodesic_method gm,
                                  msc_mesh *wound, int *oriented, msc_err *err)
{
    *wound = *m;
    wound->tri = malloc((size_t)m->nf * 3 * sizeof *wound->tri);
    if (!wound->tri) {
        msc_fail(err, MSC_ENOMEM, "profile: no memory for %d triangles", m->nf);
        return NULL;
    }
    msc_geodesic *g = NULL;
    if (!msc_mesh_orient(m, wound->tri, oriented, err)) {
        g = msc_geodesic_new(wound, gm, err);
        if (!g && err && !err->code)
            msc_fail(err, MSC_EINTERNAL, "profile: no geodesic solver");
    }
    if (!g) {
        free(wound->tri);
        wound->tri = NULL;
    }
    return g;
}

int msc_profile_compute(const msc_mesh *m, const msc_profile_params *p,
                        msc_profile *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int rc = check_params(m, p, err);
    if (rc)
        return rc;
    out->nv = m->nv;
    out->nf = m->nf;
    out->n_ext = p->n_ext;
    out->n_samples = p->n_samples;
    out->geodesic = p->geodesic;
    out->area = msc_mesh_area(m);
    out->samples = malloc((size_t)p->n_samples * sizeof *out->samples);
    out->geo = malloc((size_t)p->n_samples * p->n_samples * sizeof *out->geo);
    if (!out->samples || !out->geo) {
        msc_profile_free(out);
        return msc_fail(err, MSC_ENOMEM, "profile: no memory for %d samples",
                        p->n_samples);
    }
    /* Everything is computed on the consistently wound copy (wound_solver),
     * the gradients included. */
    msc_mesh wound;
    unsigned char *spike = malloc((size_t)m->nv);
    sampler s = {.m = &wound, .spike = spike};
    if (!spike)
        rc = msc_fail(err, MSC_ENOMEM, "profile: no memory for %d vertices",
                      m->nv);
    else if (!(s.solver = wound_solver(m, p->geodesic, &wound, &out->oriented,
                                       err)))
        rc = err && err->code ? err->code : MSC_EINTERNAL;
    if (!rc)
        rc = msc_mesh_spikes(m, spike, err);
    if (!rc)
        rc = compute(&s, p, out, err);
    if (s.solver) {
        msc_geodesic_free(s.solver);
        free(wound.tri);
    }
    free(spike);
    if (rc)
        msc_profile_free(out);
    return rc;
}

int msc_profile_add_fields(const msc_mesh *m, msc_profile *p, msc_err *err)
{
    if (!m || !p || !p->samples || p->nv != m->nv || p->fields)
        return msc_fail(err, MSC_EINPUT, "profile fields: the profile is not "
                        "this mesh's, or already has its fields");
    msc_mesh wound;
    int oriented, rc = MSC_OK;
    double *F = malloc((size_t)p->n_samples * m->nv * sizeof *F);
    msc_geodesic *g = NULL;
    if (!F)
        rc = msc_fail(err, MSC_ENOMEM, "profile fields: no memory for %d x %d "
                      "distances", p->n_samples, m->nv);
    else if (!(g = wound_solver(m, p->geodesic, &wound, &oriented, err)))
        rc = err && err->code ? err->code : MSC_EINTERNAL;
    for (int i = 0; !rc && i < p->n_samples; i++)
        rc = msc_geodesic_distances(g, &p->samples[i], 1,
                                    F + (size_t)i * m->nv, err);
    if (!rc)
        rc = fill_fields(p, F, err);
    if (g) {
        msc_geodesic_free(g);
        free(wound.tri);
    }
    free(F);
    return rc;
}
