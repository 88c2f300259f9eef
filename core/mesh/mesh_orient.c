/* Consistent, outward face orientation (msc_mesh_orient): edge adjacency by
 * sorting, winding propagated breadth-first, then one outward flip per
 * component by the sign of its volume. */
#include "msc/mesh_orient.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

/* Below this fraction of its magnitude bound (sum of |p0||p1||p2| about the
 * centroid, which bounds |det|) a component's volume is rounding noise: a
 * flat sheet, where "outward" means nothing. Far above the ~1e-16 relative
 * error of the sum, far below any real curvature. */
#define FLAT_VOLUME 1e-9

/* One edge of one face, sorted so the (at most few) faces on an edge meet. */
typedef struct edge_slot {
    uint64_t key; /* lower vertex << 32 | higher vertex */
    int slot;     /* 3 f + k: edge k of face f, from corner k to corner k+1 */
} edge_slot;

static int cmp_edge(const void *pa, const void *pb)
{
    const edge_slot *a = pa, *b = pb;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    /* slots are unique, so the order (and what follows) does not depend on
     * the qsort implementation */
    return (a->slot > b->slot) - (a->slot < b->slot);
}

static int degenerate(const int *t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

/* 1 if edge k of triangle t runs from its lower to its higher vertex. */
static int edge_up(const int *t, int k)
{
    return t[k] < t[(k + 1) % 3];
}

/* across[3 f + k]: the slot of the other face on edge k of face f when that
 * edge is manifold, else -1 (boundary, non-manifold, degenerate face). */
static int build_adjacency(const msc_mesh *m, int *across)
{
    int nf = m->nf, ne = 0;
    edge_slot *e = malloc((size_t)nf * 3 * sizeof *e);
    if (!e)
        return -1;
    for (int f = 0; f < nf; f++) {
        const int *t = m->tri + 3 * f;
        for (int k = 0; k < 3; k++)
            across[3 * f + k] = -1;
        if (degenerate(t))
            continue;
        for (int k = 0; k < 3; k++) {
            uint32_t a = (uint32_t)t[k], b = (uint32_t)t[(k + 1) % 3];
            e[ne].key = a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
            e[ne].slot = 3 * f + k;
            ne++;
        }
    }
    qsort(e, (size_t)ne, sizeof *e, cmp_edge);
    for (int i = 0, j; i < ne; i = j) {
        for (j = i + 1; j < ne && e[j].key == e[i].key; j++)
            ;
        if (j - i == 2) {
            across[e[i].slot] = e[i + 1].slot;
            across[e[i + 1].slot] = e[i].slot;
        }
    }
    free(e);
    return 0;
}

/* Breadth-first winding: flip[f] = 1 if face f is to be reversed, comp[f] its
 * component. Returns the number of components; *ok = 0 on a conflict. */
static int propagate(const msc_mesh *m, const int *across, signed char *flip, int *comp,
                     int *queue, int *ok)
{
    int nc = 0;
    *ok = 1;
    for (int f = 0; f < m->nf; f++)
        flip[f] = -1;
    for (int f0 = 0; f0 < m->nf; f0++) {
        if (flip[f0] >= 0)
            continue;
        int head = 0, tail = 0;
        flip[f0] = 0;
        comp[f0] = nc;
        queue[tail++] = f0;
        while (head < tail) {
            int f = queue[head++];
            for (int k = 0; k < 3; k++) {
                int o = across[3 * f + k];
                if (o < 0)
                    continue;
                int g = o / 3;
                /* as given, the two faces run the edge the same way iff their
                 * low-to-high flags agree; then exactly one must turn */
                int same = edge_up(m->tri + 3 * f, k) == edge_up(m->tri + 3 * g, o % 3);
                int want = flip[f] ^ same;
                if (flip[g] < 0) {
                    flip[g] = (signed char)want;
                    comp[g] = nc;
                    queue[tail++] = g;
                } else if (flip[g] != want) {
                    *ok = 0; /* an odd loop of turns: not orientable */
                }
            }
        }
        nc++;
    }
    return nc;
}

static void reverse(int *t)
{
    int b = t[1];
    t[1] = t[2];
    t[2] = b;
}

/* Per component: centroid of its corners, then the volume about it; reverses
 * the components whose volume is clearly negative. acc: nc*6 zeroed doubles. */
static void outward(const msc_mesh *m, int *tri, const int *comp, int nc, double *acc)
{
    double *cen = acc, *corners = acc + 3 * (size_t)nc;
    double *vol = acc + 4 * (size_t)nc, *bound = acc + 5 * (size_t)nc;
    for (int f = 0; f < m->nf; f++) {
        for (int k = 0; k < 3; k++)
            for (int a = 0; a < 3; a++)
                cen[3 * comp[f] + a] += m->xyz[3 * tri[3 * f + k] + a];
        corners[comp[f]] += 3.0;
    }
    for (int c = 0; c < nc; c++)
        for (int a = 0; a < 3; a++)
            cen[3 * c + a] /= corners[c];
    /* summed in face order, so the result does not depend on anything else */
    for (int f = 0; f < m->nf; f++) {
        const double *c = cen + 3 * comp[f];
        double p[3][3], n[3];
        for (int k = 0; k < 3; k++) {
            const double *x = m->xyz + 3 * tri[3 * f + k];
            for (int a = 0; a < 3; a++)
                p[k][a] = x[a] - c[a];
            n[k] = sqrt(p[k][0] * p[k][0] + p[k][1] * p[k][1] + p[k][2] * p[k][2]);
        }
        double det = p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                     p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                     p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
        vol[comp[f]] += det; /* 6 times the volume: only the sign matters */
        bound[comp[f]] += n[0] * n[1] * n[2];
    }
    for (int f = 0; f < m->nf; f++)
        if (vol[comp[f]] < -FLAT_VOLUME * bound[comp[f]])
            reverse(tri + 3 * f);
}

int msc_mesh_orient(const msc_mesh *m, int *tri_out, int *orientable, msc_err *err)
{
    if (!m || !tri_out)
        return msc_fail(err, MSC_EINPUT, "orienting faces: no %s given",
                        m ? "output array" : "mesh");
    if (m->nv <= 0 || m->nf <= 0 || !m->xyz || !m->tri)
        return msc_fail(err, MSC_EINPUT, "orienting faces: the mesh is empty (%d vertices, %d "
                        "triangles); orientation needs a triangle mesh", m->nv, m->nf);
    if (m->nf > INT_MAX / 3)
        return msc_fail(err, MSC_EINPUT, "orienting faces: %d triangles is more than %d",
                        m->nf, INT_MAX / 3);
    for (int f = 0; f < m->nf; f++)
        for (int k = 0; k < 3; k++)
            if (m->tri[3 * f + k] < 0 || m->tri[3 * f + k] >= m->nv)
                return msc_fail(err, MSC_EINPUT, "orienting faces: face %d refers to vertex "
                                "%d but the mesh has %d vertices", f, m->tri[3 * f + k], m->nv);

    size_t nf = (size_t)m->nf;
    int *across = malloc(nf * 3 * sizeof *across);
    int *comp = malloc(nf * sizeof *comp);
    int *queue = malloc(nf * sizeof *queue);
    signed char *flip = malloc(nf);
    double *acc = NULL;
    int rc = MSC_OK, ok = 1;
    if (!across || !comp || !queue || !flip || build_adjacency(m, across) != 0) {
        rc = msc_fail(err, MSC_ENOMEM, "out of memory orienting %d triangles", m->nf);
        goto done;
    }
    int nc = propagate(m, across, flip, comp, queue, &ok);
    acc = calloc((size_t)nc * 6, sizeof *acc);
    if (!acc) {
        rc = msc_fail(err, MSC_ENOMEM, "out of memory orienting %d triangles", m->nf);
        goto done;
    }
    /* face by face, reading before writing, so tri_out may be m->tri */
    for (int f = 0; f < m->nf; f++) {
        int t[3] = {m->tri[3 * f], m->tri[3 * f + 1], m->tri[3 * f + 2]};
        if (flip[f])
            reverse(t);
        for (int k = 0; k < 3; k++)
            tri_out[3 * f + k] = t[k];
    }
    outward(m, tri_out, comp, nc, acc);
    if (orientable)
        *orientable = ok;
done:
    free(acc);
    free(flip);
    free(queue);
    free(comp);
    free(across);
    return rc;
}
