/* Composition, check and rank of index maps (perm.h). */
#include "util/perm.h"

#include <string.h>

void msc_perm_compose(const int *step, const int *from, int n, int *out)
{
    for (int i = 0; i < n; i++)
        out[i] = step[from[i]];
}

int msc_perm_first_bad(const int *map, int n, unsigned char *seen)
{
    memset(seen, 0, (size_t)n);
    for (int i = 0; i < n; i++) {
        if (map[i] < 0 || map[i] >= n || seen[map[i]])
            return i;
        seen[map[i]] = 1;
    }
    return n;
}

int msc_perm_rank(const int *perm, int n)
{
    int r = 0;
    for (int i = 0; i < n; i++) {
        int smaller = 0;
        for (int j = i + 1; j < n; j++)
            smaller += perm[j] < perm[i];
        r = r * (n - i) + smaller;
    }
    return r;
}
