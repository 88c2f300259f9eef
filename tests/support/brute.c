/* Test helpers: reference answers by enumerating all permutations. */
#include "brute.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph/distortion.h"

int msc_brute_next_perm(int *p, int n)
{
    int i = n - 2;
    while (i >= 0 && p[i] > p[i + 1])
        i--;
    if (i < 0)
        return 0;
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
    return 1;
}

double msc_brute_assignment_min(const double *c, int n)
{
    int p[10];
    for (int i = 0; i < n; i++)
        p[i] = i;
    double best = INFINITY;
    do {
        double t = 0;
        for (int i = 0; i < n; i++)
            t += c[i * n + p[i]];
        if (t < best)
            best = t;
    } while (msc_brute_next_perm(p, n));
    return best;
}

/* By d_iso, then lexicographically by the first *pn entries of perm: a
 * total order on distinct maps. */
static int map_cmp(const void *px, const void *py, void *pn)
{
    const msc_ext_map *x = px, *y = py;
    int n = *(const int *)pn;
    if (x->d_iso != y->d_iso)
        return x->d_iso < y->d_iso ? -1 : 1;
    for (int i = 0; i < n; i++)
        if (x->perm[i] != y->perm[i])
            return x->perm[i] < y->perm[i] ? -1 : 1;
    return 0;
}

int msc_brute_enumerate(const double *ga, int lda, const double *gb, int ldb,
                        int n, int R, msc_ext_map *out, int *nout,
                        msc_err *err)
{
    if (n < 1 || n > MSC_MAX_EXT || R < 1 || lda < n || ldb < n)
        return msc_fail(err, MSC_EINPUT, "brute enumeration: n %d, R %d, "
                        "strides %d, %d", n, R, lda, ldb);
    size_t cap = 2 * (size_t)R + 4096, count = 0;
    msc_ext_map *buf = malloc(cap * sizeof *buf);
    if (!buf)
        return msc_fail(err, MSC_ENOMEM, "brute enumeration: no memory");
    int ident[MSC_MAX_EXT], perm[MSC_MAX_EXT];
    for (int i = 0; i < n; i++)
        ident[i] = perm[i] = i;
    msc_ext_map m, cut; /* cut: the R-th best once R are known */
    int have_cut = 0;
    memset(&m, 0, sizeof m);
    do {
        memcpy(m.perm, perm, (size_t)n * sizeof *perm);
        m.d_iso = msc_diso(ga, lda, gb, ldb, ident, perm, n);
        if (have_cut && map_cmp(&m, &cut, &n) >= 0)
            continue;
        if (count == cap) { /* keep the R best so far */
            qsort_r(buf, count, sizeof *buf, map_cmp, &n);
            count = (size_t)R;
            cut = buf[R - 1];
            have_cut = 1;
            if (map_cmp(&m, &cut, &n) >= 0)
                continue;
        }
        buf[count++] = m;
    } while (msc_brute_next_perm(perm, n));
    qsort_r(buf, count, sizeof *buf, map_cmp, &n);
    if (count > (size_t)R)
        count = (size_t)R;
    memcpy(out, buf, count * sizeof *buf);
    *nout = (int)count;
    free(buf);
    return MSC_OK;
}
