/* Triangle mesh basics: connected components, area and mean edge length,
 * freeing. Reading a mesh from a buffer is core/meshio/. */
#include "msc/mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void msc_mesh_free(msc_mesh *m)
{
    if (!m)
        return;
    free(m->xyz);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

static int find_root(int *parent, int v)
{
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}

static void unite(int *parent, int a, int b)
{
    a = find_root(parent, a);
    b = find_root(parent, b);
    /* The smaller root wins, so the result does not depend on the order. */
    if (a < b)
        parent[b] = a;
    else
        parent[a] = b;
}

static int tri_in_range(const msc_mesh *m, int f)
{
    for (int a = 0; a < 3; a++)
        if (m->tri[3 * f + a] < 0 || m->tri[3 * f + a] >= m->nv)
            return 0;
    return 1;
}

int msc_mesh_components(const msc_mesh *m, int *comp)
{
    if (m->nv <= 0)
        return 0;
    int *parent = malloc((size_t)m->nv * sizeof *parent);
    int *id = comp ? comp : malloc((size_t)m->nv * sizeof *id);
    if (!parent || !id) {
        free(parent);
        if (!comp)
            free(id);
        return -1;
    }
    for (int v = 0; v < m->nv; v++) {
        parent[v] = v;
        id[v] = -2; /* not yet seen in a triangle */
    }
    for (int f = 0; f < m->nf; f++) {
        if (!tri_in_range(m, f))
            continue;
        const int *t = &m->tri[3 * f];
        unite(parent, t[0], t[1]);
        unite(parent, t[0], t[2]);
        id[t[0]] = id[t[1]] = id[t[2]] = -1;
    }
    /* A root is its component's smallest vertex (unite keeps the smaller),
     * so in vertex order each component is met first at its root: numbering
     * roots as met numbers components by their smallest vertex. */
    int nc = 0;
    for (int v = 0; v < m->nv; v++) {
        if (id[v] == -2) {
            id[v] = -1;
            continue;
        }
        int r = find_root(parent, v);
        if (r == v)
            id[v] = nc++;
        else
            id[v] = id[r];
    }
    free(parent);
    if (!comp)
        free(id);
    return nc;
}

double msc_mesh_area(const msc_mesh *m)
{
    double area = 0;
    for (int f = 0; f < m->nf; f++) {
        const double *a = &m->xyz[3 * m->tri[3 * f]];
        const double *b = &m->xyz[3 * m->tri[3 * f + 1]];
        const double *c = &m->xyz[3 * m->tri[3 * f + 2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double x = u[1] * w[2] - u[2] * w[1];
        double y = u[2] * w[0] - u[0] * w[2];
        double z = u[0] * w[1] - u[1] * w[0];
        area += 0.5 * sqrt(x * x + y * y + z * z);
    }
    return area;
}

/* Mean over the three edges of every triangle: an interior edge counts
 * twice, so on a closed surface this is the mean over distinct edges, at
 * no cost of an edge table. */
double msc_mesh_mean_edge(const msc_mesh *m)
{
    double sum = 0;
    if (m->nf <= 0)
        return 0;
    for (int f = 0; f < m->nf; f++)
        for (int k = 0; k < 3; k++) {
            const double *a = &m->xyz[3 * m->tri[3 * f + k]];
            const double *b = &m->xyz[3 * m->tri[3 * f + (k + 1) % 3]];
            double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
            sum += sqrt(dx * dx + dy * dy + dz * dz);
        }
    return sum / (3.0 * m->nf);
}
