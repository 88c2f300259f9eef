/* Dijkstra on mesh edges: shortest paths along triangle edges. It overestimates
 * geodesics (paths zig-zag along edges; a few percent on typical meshes) but
 * is exact on the edge graph, which makes it a baseline and a reference. */
#include "profile/geodesic_impl.h"

void geo_dijkstra_run(msc_geodesic *g, const int *src, int nsrc, double *dist)
{
    geo_march_begin(g, src, nsrc, dist);
    while (g->heap.n > 0) {
        int x = geo_heap_pop(&g->heap);
        g->done[x] = 1;
        for (int i = g->ve_off[x]; i < g->ve_off[x + 1]; i++) {
            int y = g->ve_dst[i];
            double d = dist[x] + g->ve_len[i];
            if (!g->done[y] && d < dist[y]) {
                dist[y] = d;
                geo_heap_set(&g->heap, y, d);
            }
        }
    }
}
