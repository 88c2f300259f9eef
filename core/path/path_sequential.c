/* The sequential baseline of Sec. 5: the minimum-D map of each consecutive
 * pair on its own, blind to the rest of the collection. O(M R). */
#include "path/path_impl.h"

void msc_path_sequential(const msc_pair_graph *G, int M, int *choice)
{
    for (int m = 0; m < M - 1; m++)
        choice[m] = msc_graph_best(&G[m]);
}
