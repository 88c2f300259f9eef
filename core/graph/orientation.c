/* Gradient directions of the sample distance fields at the samples, and the
 * orientation score of a dense map built on them (orientation.h). */
#include "msc/orientation.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/vec3.h"

/* Below this fraction of the mean gradient length on the incident
 * triangles, the averaged gradient is taken as undefined: the field's
 * gradients disagree around the vertex (at the source itself, or on a cut
 * locus where fronts from two sides meet). */
#define GRAD_DEFINED 0.3
/* Sines of smaller magnitude carry no reliable sign. */
#define SIN_MIN 0.1

/* Incident triangles of each sample, as offsets into one list (CSR). */
typedef struct ring {
    int *start; /* ns+1 */
    int *face;  /* start[ns] */
} ring;

static int ring_build(const msc_mesh *m, const int *tri, const int *samples,
                      int ns, ring *r)
{
    int *slot = malloc((size_t)m->nv * sizeof *slot);
    r->start = calloc((size_t)ns + 1, sizeof *r->start);
    r->face = NULL;
    if (!slot || !r->start) {
        free(slot);
        return -1;
    }
    for (int v = 0; v < m->nv; v++)
        slot[v] = -1;
    for (int s = 0; s < ns; s++)
        slot[samples[s]] = s;
    for (size_t c = 0; c < (size_t)m->nf * 3; c++)
        if (slot[tri[c]] >= 0)
            r->start[slot[tri[c]] + 1]++;
    for (int s = 0; s < ns; s++)
        r->start[s + 1] += r->start[s];
    r->face = malloc((size_t)(r->start[ns] ? r->start[ns] : 1) * sizeof *r->face);
    int *fill = malloc((size_t)ns * sizeof *fill);
    if (!r->face || !fill) {
        free(slot);
        free(fill);
        return -1;
    }
    memcpy(fill, r->start, (size_t)ns * sizeof *fill);
    for (size_t c = 0; c < (size_t)m->nf * 3; c++)
        if (slot[tri[c]] >= 0)
            r->face[fill[slot[tri[c]]]++] = (int)(c / 3);
    free(fill);
    free(slot);
    return 0;
}

/* The right-handed tangent frame at vertex v from its incident triangles:
 * n the area-weighted normal, t1 along the first incident edge. 0 if the
 * neighbourhood is degenerate. */
static int frame_at(const msc_mesh *m, const int *tri, const int *faces,
                    int nfaces, int v, double n[3], double t1[3], double t2[3])
{
    n[0] = n[1] = n[2] = 0;
    int other = -1;
    for (int k = 0; k < nfaces; k++) {
        const int *t = tri + (size_t)faces[k] * 3;
        double e1[3], e2[3], fn[3];
        sub3(m->xyz + 3 * t[1], m->xyz + 3 * t[0], e1);
        sub3(m->xyz + 3 * t[2], m->xyz + 3 * t[0], e2);
        cross3(e1, e2, fn);
        for (int i = 0; i < 3; i++)
            n[i] += fn[i];
        if (other < 0)
            other = t[0] != v ? t[0] : t[1];
    }
    double len = sqrt(dot3(n, n));
    if (!(len > 0) || other < 0)
        return 0;
    for (int i = 0; i < 3; i++)
        n[i] /= len;
    double e[3];
    sub3(m->xyz + 3 * other, m->xyz + 3 * v, e);
    double en = dot3(e, n);
    for (int i = 0; i < 3; i++)
        t1[i] = e[i] - en * n[i];
    len = sqrt(dot3(t1, t1));
    if (!(len > 0))
        return 0;
    for (int i = 0; i < 3; i++)
        t1[i] /= len;
    cross3(n, t1, t2);
    return 1;
}

/* Gradient of the linear interpolant of f on triangle t: sum over corners of
 * f_i (N x e_i) / |N|^2, e_i the edge opposite corner i, counter-clockwise.
 * Weighted by the area (|N| / 2), the common factor 1/2 dropped. Returns
 * the weighted length of the unweighted gradient. */
static double face_grad(const msc_mesh *m, const int *t, const double *f,
                        double g[3])
{
    const double *p0 = m->xyz + 3 * t[0], *p1 = m->xyz + 3 * t[1],
                 *p2 = m->xyz + 3 * t[2];
    double e1[3], e2[3], N[3];
    sub3(p1, p0, e1);
    sub3(p2, p0, e2);
    cross3(e1, e2, N);
    double nn = dot3(N, N);
    g[0] = g[1] = g[2] = 0;
    if (!(nn > 0) || !isfinite(f[t[0]]) || !isfinite(f[t[1]]) ||
        !isfinite(f[t[2]]))
        return 0;
    double e[3][3], c[3];
    sub3(p2, p1, e[0]);
    sub3(p0, p2, e[1]);
    sub3(p1, p0, e[2]);
    for (int i = 0; i < 3; i++) {
        cross3(N, e[i], c);
        for (int k = 0; k < 3; k++)
            g[k] += f[t[i]] * c[k];
    }
    double w = sqrt(nn) / nn; /* area weight |N| times the 1 / |N|^2 */
    for (int k = 0; k < 3; k++)
        g[k] *= w;
    return sqrt(dot3(g, g));
}

int msc_sample_gradients(const msc_mesh *m, const int *tri, const int *samples,
                         int ns, const double *fields, float *grad,
                         msc_err *err)
{
    if (!m || !tri || !samples || !fields || !grad || ns < 1)
        return msc_fail(err, MSC_EINPUT, "sample gradients: missing input");
    ring r;
    if (ring_build(m, tri, samples, ns, &r)) {
        free(r.start);
        free(r.face);
        return msc_fail(err, MSC_ENOMEM, "sample gradients: out of memory "
                        "for %d samples", ns);
    }
    memset(grad, 0, (size_t)ns * ns * 2 * sizeof *grad);
    for (int s = 0; s < ns; s++) {
        const int *faces = r.face + r.start[s];
        int nfaces = r.start[s + 1] - r.start[s];
        double n[3], t1[3], t2[3];
        if (!frame_at(m, tri, faces, nfaces, samples[s], n, t1, t2))
            continue;
        for (int j = 0; j < ns; j++) {
            if (j == s)
                continue;
            const double *f = fields + (size_t)j * m->nv;
            double g[3] = {0, 0, 0}, lensum = 0;
            for (int k = 0; k < nfaces; k++) {
                double fg[3];
                lensum += face_grad(m, tri + (size_t)faces[k] * 3, f, fg);
                for (int i = 0; i < 3; i++)
                    g[i] += fg[i];
            }
            double x = dot3(g, t1), y = dot3(g, t2), len = hypot(x, y);
            if (!(len > GRAD_DEFINED * lensum) || !(len > 0))
                continue;
            grad[((size_t)s * ns + j) * 2] = (float)(x / len);
            grad[((size_t)s * ns + j) * 2 + 1] = (float)(y / len);
        }
    }
    free(r.start);
    free(r.face);
    return MSC_OK;
}

int msc_orientation_usable(const msc_profile *a, const msc_profile *b)
{
    return a && b && a->oriented && b->oriented && a->grad && b->grad &&
           a->n_samples == b->n_samples;
}

/* sin of the angle from the gradient of field i to that of field j at
 * sample s (the 2-D cross product of unit vectors; 0 if either is unset). */
static double sin_at(const msc_profile *p, int s, int i, int j)
{
    const float *gi = p->grad + ((size_t)s * p->n_samples + i) * 2;
    const float *gj = p->grad + ((size_t)s * p->n_samples + j) * 2;
    return (double)gi[0] * gj[1] - (double)gi[1] * gj[0];
}

double msc_orientation_score(const msc_profile *a, const msc_profile *b,
                             const int *dense)
{
    if (!msc_orientation_usable(a, b) || !dense)
        return NAN;
    int ns = a->n_samples;
    int L = ns < MSC_ORIENT_LANDMARKS ? ns : MSC_ORIENT_LANDMARKS;
    long agree = 0, counted = 0;
    for (int s = 0; s < ns; s++) {
        int t = dense[s];
        for (int i = 0; i < L; i++) {
            if (i == s)
                continue;
            for (int j = i + 1; j < L; j++) {
                if (j == s)
                    continue;
                double sa = sin_at(a, s, i, j);
                if (fabs(sa) < SIN_MIN)
                    continue;
                double sb = sin_at(b, t, dense[i], dense[j]);
                if (fabs(sb) < SIN_MIN)
                    continue;
                counted++;
                agree += (sa > 0) == (sb > 0);
            }
        }
    }
    return counted ? (double)agree / (double)counted : NAN;
}
