/* The pricing kernel of stage 3: D_iso of composed dense maps as one
 * contiguous L1 loop over "pulled back", packed geodesic matrices. This loop
 * is the whole cost of the DP (O(M^2 R^2 N-hat^2)) and of the exhaustive
 * search, so everything that can be gathered is gathered before it. */
#include "path_impl.h"

#include <math.h>

static int is_symmetric(const double *g, int n)
{
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (g[(size_t)i * n + j] != g[(size_t)j * n + i])
                return 0;
    return 1;
}

void msc_pack_init(msc_pack *pk, const msc_profile *const *P, int M)
{
    int n = P[0]->n_samples;
    pk->n = n;
    pk->sym = 1;
    for (int m = 0; m < M && pk->sym; m++)
        pk->sym = is_symmetric(P[m]->geo, n);
    size_t pairs = (size_t)n * (n - 1);
    /* Eq. 2 averages over ordered pairs: n(n-1) of them. */
    pk->len = pk->sym ? pairs / 2 : pairs;
    pk->scale = (pk->sym ? 2.0 : 1.0) / (double)pairs;
}

void msc_pack_pullback(const msc_pack *pk, const double *g, const int *map,
                       double *out)
{
    int n = pk->n;
    size_t o = 0;
    for (int s = 0; s < n; s++) {
        const double *row = g + (size_t)map[s] * n;
        for (int t = pk->sym ? s + 1 : 0; t < n; t++)
            if (t != s)
                out[o++] = row[map[t]];
    }
}

double msc_pack_l1(const msc_pack *pk, const double *a, const double *b)
{
    /* Eight independent sums: the compiler pairs them into four SIMD
     * accumulators, enough to hide the latency of the adds. The order is
     * fixed, so the value does not depend on the caller or thread. */
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0, s7 = 0;
    size_t i = 0, n = pk->len;
    for (; i + 8 <= n; i += 8) {
        s0 += fabs(a[i] - b[i]);
        s1 += fabs(a[i + 1] - b[i + 1]);
        s2 += fabs(a[i + 2] - b[i + 2]);
        s3 += fabs(a[i + 3] - b[i + 3]);
        s4 += fabs(a[i + 4] - b[i + 4]);
        s5 += fabs(a[i + 5] - b[i + 5]);
        s6 += fabs(a[i + 6] - b[i + 6]);
        s7 += fabs(a[i + 7] - b[i + 7]);
    }
    for (; i < n; i++)
        s0 += fabs(a[i] - b[i]);
    return ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7));
}

/* Position of the pair (s, t), s != t, in the packed order. */
static size_t pack_index(const msc_pack *pk, int s, int t)
{
    size_t n = (size_t)pk->n;
    if (!pk->sym)
        return (size_t)s * (n - 1) + (size_t)t - (t > s);
    if (s > t) {
        int u = s;
        s = t;
        t = u;
    }
    return (size_t)s * (2 * n - s - 1) / 2 + (size_t)(t - s - 1);
}

void msc_pack_entry_map(const msc_pack *pk, const int *inv, int *emap)
{
    int n = pk->n;
    size_t o = 0;
    for (int s = 0; s < n; s++)
        for (int t = pk->sym ? s + 1 : 0; t < n; t++)
            if (t != s)
                emap[o++] = (int)pack_index(pk, inv[s], inv[t]);
}

void msc_pack_gather(const msc_pack *pk, const double *src, const int *emap,
                     double *out)
{
    for (size_t e = 0; e < pk->len; e++)
        out[e] = src[emap[e]];
}

void msc_perm_invert(const int *map, int n, int *inv)
{
    for (int i = 0; i < n; i++)
        inv[map[i]] = i;
}
