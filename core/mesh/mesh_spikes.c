/* Detection of shot-noise spikes from each vertex's one-ring (mesh_spikes.h):
 * the distance from the vertex to the centroid of its ring, against the
 * mean length of the ring's edges (the triangles' edges opposite the
 * vertex). Both come from one pass over the triangles. */
#include "mesh/mesh_spikes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int msc_mesh_spikes(const msc_mesh *m, unsigned char *spike, msc_err *err)
{
    if (!m || !spike || m->nv < 1)
        return msc_fail(err, MSC_EINPUT, "spikes: empty mesh");
    /* per vertex: sum of ring positions (x, y, z), ring count, sum of rim
     * edge lengths */
    double *acc = calloc((size_t)m->nv * 5, sizeof *acc);
    if (!acc)
        return msc_fail(err, MSC_ENOMEM, "spikes: no memory for %d vertices",
                        m->nv);
    for (int f = 0; f < m->nf; f++) {
        const int *t = m->tri + (size_t)f * 3;
        for (int c = 0; c < 3; c++) {
            int v = t[c], a = t[(c + 1) % 3], b = t[(c + 2) % 3];
            const double *pa = m->xyz + 3 * (size_t)a, *pb = m->xyz + 3 * (size_t)b;
            double *s = acc + (size_t)v * 5;
            for (int k = 0; k < 3; k++)
                s[k] += pa[k] + pb[k];
            s[3] += 2;
            s[4] += sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) +
                         (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                         (pa[2] - pb[2]) * (pa[2] - pb[2]));
        }
    }
    for (int v = 0; v < m->nv; v++) {
        const double *s = acc + (size_t)v * 5, *p = m->xyz + 3 * (size_t)v;
        spike[v] = 0;
        if (s[3] == 0)
            continue;
        double rim = s[4] / (s[3] / 2), d2 = 0;
        for (int k = 0; k < 3; k++) {
            double d = p[k] - s[k] / s[3];
            d2 += d * d;
        }
        spike[v] = rim > 0 && sqrt(d2) > MSC_SPIKE_RATIO * rim;
    }
    free(acc);
    return MSC_OK;
}
