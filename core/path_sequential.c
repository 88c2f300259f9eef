/* The sequential baseline of Sec. 5: the minimum-D map of each consecutive
 * pair on its own, blind to the rest of the collection. O(M R). */
#include "path_impl.h"

void msc_path_sequential(const msc_pair_graph *G, int M, int *choice)
{
    for (int m = 0; m < M - 1; m++) {
        int best = 0;
        for (int j = 1; j < G[m].n; j++)
            if (G[m].c[j].D < G[m].c[best].D)
                best = j;
        choice[m] = best;
    }
}
