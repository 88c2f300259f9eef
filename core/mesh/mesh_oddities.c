/* Counting a mesh's oddities and saying what they mean (mesh_oddities.h). */
#include "msc/mesh_oddities.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A triangle's vertices in increasing order, or an edge's two and -1. */
typedef struct key3 {
    int v[3];
} key3;

static int cmp_key3(const void *a, const void *b)
{
    const key3 *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x->v[i] != y->v[i])
            return x->v[i] < y->v[i] ? -1 : 1;
    return 0;
}

static void sort3(int *v)
{
    int t;
    if (v[0] > v[1])
        t = v[0], v[0] = v[1], v[1] = t;
    if (v[1] > v[2])
        t = v[1], v[1] = v[2], v[2] = t;
    if (v[0] > v[1])
        t = v[0], v[0] = v[1], v[1] = t;
}

/* The length of the run of keys equal to k[i] in sorted keys. */
static size_t run_at(const key3 *k, size_t n, size_t i)
{
    size_t j = i + 1;
    while (j < n && !cmp_key3(&k[i], &k[j]))
        j++;
    return j - i;
}

int msc_mesh_oddities_find(const msc_mesh *m, msc_mesh_oddities *out,
                           msc_err *err)
{
    memset(out, 0, sizeof *out);
    size_t nf = (size_t)m->nf, ne = 0;
    key3 *t = malloc((nf + 1) * sizeof *t), *e = malloc((3 * nf + 1) * sizeof *e);
    unsigned char *used = calloc((size_t)m->nv + 1, 1);
    if (!t || !e || !used) {
        free(t);
        free(e);
        free(used);
        return msc_fail(err, MSC_ENOMEM, "out of memory for the %d triangles "
                        "of the mesh", m->nf);
    }
    for (size_t f = 0; f < nf; f++) {
        memcpy(t[f].v, m->tri + 3 * f, sizeof t[f].v);
        sort3(t[f].v);
        for (int i = 0; i < 3; i++)
            used[m->tri[3 * f + i]] = 1;
    }
    qsort(t, nf, sizeof *t, cmp_key3);
    /* the edges of each distinct triangle: a copy of a triangle is
     * reported as such, not again as the edges it shares */
    for (size_t i = 0, r; i < nf; i += r) {
        r = run_at(t, nf, i);
        out->duplicate_faces += (int)r - 1;
        const int *v = t[i].v;
        e[ne++] = (key3){{v[0], v[1], -1}};
        e[ne++] = (key3){{v[1], v[2], -1}};
        e[ne++] = (key3){{v[0], v[2], -1}};
    }
    qsort(e, ne, sizeof *e, cmp_key3);
    for (size_t i = 0, r; i < ne; i += r)
        out->shared_edges += (r = run_at(e, ne, i)) >= 3;
    for (int v = 0; v < m->nv; v++)
        out->isolated_vertices += !used[v];
    free(t);
    free(e);
    free(used);
    return MSC_OK;
}

int msc_mesh_oddities_describe(const msc_mesh_oddities *o,
                               char text[][MSC_WARNING_MAX])
{
    int n = 0;
    if (o->shared_edges > 0)
        snprintf(text[n++], MSC_WARNING_MAX, "%d edge%s shared by 3 or more "
                 "triangles (non-manifold): kept, geodesics run along %s as "
                 "along any edge; maps there are less reliable",
                 o->shared_edges, o->shared_edges == 1 ? " is" : "s are",
                 o->shared_edges == 1 ? "it" : "them");
    if (o->isolated_vertices > 0)
        snprintf(text[n++], MSC_WARNING_MAX, "%d %s in no triangle: %s "
                 "no part in the correspondence, and per-vertex maps send %s "
                 "to the image of the first extremity (mask %s out)",
                 o->isolated_vertices,
                 o->isolated_vertices == 1 ? "vertex is" : "vertices are",
                 o->isolated_vertices == 1 ? "it takes" : "they take",
                 o->isolated_vertices == 1 ? "it" : "each",
                 o->isolated_vertices == 1 ? "it" : "them");
    if (o->duplicate_faces > 0)
        snprintf(text[n++], MSC_WARNING_MAX, "%d triangle%s the 3 vertices of "
                 "an earlier one: kept, so that part of the surface counts "
                 "twice in its area; remove the copies if they are not meant",
                 o->duplicate_faces, o->duplicate_faces == 1 ? " repeats" : "s repeat");
    return n;
}
