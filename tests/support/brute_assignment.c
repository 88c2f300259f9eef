/* Test helper: minimum-cost assignment by enumerating all permutations. */
#include "brute_assignment.h"

#include <math.h>

double msc_brute_assignment_min(const double *c, int n)
{
    int p[10];
    for (int i = 0; i < n; i++)
        p[i] = i;
    double best = INFINITY;
    for (;;) {
        double t = 0;
        for (int i = 0; i < n; i++)
            t += c[i * n + p[i]];
        if (t < best)
            best = t;
        /* next permutation in lexicographic order */
        int i = n - 2;
        while (i >= 0 && p[i] > p[i + 1])
            i--;
        if (i < 0)
            return best;
        int j = n - 1;
        while (p[j] < p[i])
            j--;
        int tmp = p[i];
        p[i] = p[j];
        p[j] = tmp;
        for (int l = i + 1, r = n - 1; l < r; l++, r--) {
            tmp = p[l];
            p[l] = p[r];
            p[r] = tmp;
        }
    }
}
