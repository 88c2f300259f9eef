/* Vertex adjacency of a mesh (mesh_adjacency.h). */
#include "mesh/mesh_adjacency.h"

#include <stdlib.h>
#include <string.h>

static int cmp_int(const void *x, const void *y)
{
    int a = *(const int *)x, b = *(const int *)y;
    return (a > b) - (a < b);
}

int msc_adjacency_build(const msc_mesh *m, msc_adjacency *g, msc_err *err)
{
    g->nv = m->nv;
    g->start = calloc((size_t)m->nv + 1, sizeof *g->start);
    g->nbr = malloc((size_t)m->nf * 6 * sizeof *g->nbr + 1);
    int *fill = malloc((size_t)m->nv * sizeof *fill + 1);
    if (!g->start || !g->nbr || !fill) {
        free(fill);
        msc_adjacency_free(g);
        return msc_fail(err, MSC_ENOMEM, "out of memory for the vertex graph "
                        "of %d vertices", m->nv);
    }
    for (size_t c = 0; c < (size_t)m->nf * 3; c++)
        g->start[m->tri[c] + 1] += 2;
    for (int v = 0; v < m->nv; v++)
        g->start[v + 1] += g->start[v];
    memcpy(fill, g->start, (size_t)m->nv * sizeof *fill);
    for (int f = 0; f < m->nf; f++)
        for (int c = 0; c < 3; c++) {
            int v = m->tri[3 * f + c];
            g->nbr[fill[v]++] = m->tri[3 * f + (c + 1) % 3];
            g->nbr[fill[v]++] = m->tri[3 * f + (c + 2) % 3];
        }
    /* sort and compact each list in place */
    int w = 0;
    for (int v = 0; v < m->nv; v++) {
        int b = g->start[v], e = g->start[v + 1];
        qsort(g->nbr + b, (size_t)(e - b), sizeof *g->nbr, cmp_int);
        g->start[v] = w;
        for (int i = b; i < e; i++)
            if (i == b || g->nbr[i] != g->nbr[i - 1])
                g->nbr[w++] = g->nbr[i];
    }
    g->start[m->nv] = w;
    free(fill);
    return MSC_OK;
}

void msc_adjacency_free(msc_adjacency *g)
{
    free(g->start);
    free(g->nbr);
    g->start = g->nbr = NULL;
}
