/* Isometric deviation of a correspondence (Eq. 2), over pairs given as index
 * lists into two normalized geodesic matrices. */
#include "graph/distortion.h"

#include <math.h>
#include <stddef.h>

/* Inner mean of Eq. 2 for pair i: over the other pairs only (Psi' = Psi minus
 * the pair itself), so an n-pair map divides by n - 1. */
static double pair_deviation(const double *ga, int lda, const double *gb,
                             int ldb, const int *pa, const int *pb, int n,
                             int i)
{
    const double *ra = ga + (size_t)pa[i] * lda;
    const double *rb = gb + (size_t)pb[i] * ldb;
    double s = 0.0;
    for (int j = 0; j < n; j++)
        if (j != i)
            s += fabs(ra[pa[j]] - rb[pb[j]]);
    return s / (n - 1);
}

double msc_diso(const double *ga, int lda, const double *gb, int ldb,
                const int *pa, const int *pb, int n)
{
    if (n < 2)
        return 0.0;
    double d = 0.0;
    for (int i = 0; i < n; i++)
        d += pair_deviation(ga, lda, gb, ldb, pa, pb, n, i);
    return d / n;
}

void msc_diso_individual(const double *ga, int lda, const double *gb, int ldb,
                         const int *pa, const int *pb, int n, double *out)
{
    for (int i = 0; i < n; i++)
        out[i] = n < 2 ? 0.0 : pair_deviation(ga, lda, gb, ldb, pa, pb, n, i);
}

double msc_diso_map(const double *ga, const double *gb, const int *map, int n)
{
    if (n < 2)
        return 0.0;
    double d = 0.0;
    for (int i = 0; i < n; i++) {
        const double *ra = ga + (size_t)i * n;
        const double *rb = gb + (size_t)map[i] * n;
        double s = 0.0;
        for (int j = 0; j < n; j++)
            if (j != i)
                s += fabs(ra[j] - rb[map[j]]);
        d += s / (n - 1);
    }
    return d / n;
}
