/* Test helper: msc_profile structs from point sets and relabelled copies. */
#include "fake_profile.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double msc_fake_uniform(unsigned long long *state)
{
    /* splitmix64: fixed sequence for a seed, on every platform */
    unsigned long long z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

void msc_fake_points(unsigned long long *state, int n, double *pts)
{
    for (int i = 0; i < 3 * n; i++)
        pts[i] = msc_fake_uniform(state);
}

void msc_fake_shuffle(unsigned long long *state, int n, int *p)
{
    for (int i = 0; i < n; i++)
        p[i] = i;
    for (int i = n - 1; i > 0; i--) {
        int j = (int)(msc_fake_uniform(state) * (i + 1));
        int t = p[i];
        p[i] = p[j];
        p[j] = t;
    }
}

static int alloc_profile(int ne, int ns, msc_profile *out)
{
    memset(out, 0, sizeof *out);
    out->samples = malloc((size_t)ns * sizeof *out->samples);
    out->geo = malloc((size_t)ns * ns * sizeof *out->geo);
    if (!out->samples || !out->geo) {
        msc_fake_profile_free(out);
        return -1;
    }
    out->nv = ns;
    out->n_ext = ne;
    out->n_samples = ns;
    out->geodesic = MSC_GEODESIC_DIJKSTRA;
    out->max_geodesic = 1.0;
    out->area = 1.0;
    for (int i = 0; i < ns; i++)
        out->samples[i] = i;
    return 0;
}

int msc_fake_profile(const double *pts, int ne, int ns, msc_profile *out)
{
    if (alloc_profile(ne, ns, out))
        return -1;
    double max = 0.0;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < ns; j++) {
            double dx = pts[3 * i] - pts[3 * j];
            double dy = pts[3 * i + 1] - pts[3 * j + 1];
            double dz = pts[3 * i + 2] - pts[3 * j + 2];
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            out->geo[(size_t)i * ns + j] = d;
            if (d > max)
                max = d;
        }
    if (max > 0.0)
        for (size_t k = 0; k < (size_t)ns * ns; k++)
            out->geo[k] /= max;
    out->max_geodesic = max;
    return 0;
}

int msc_fake_profile_permuted(const msc_profile *src, const int *q,
                              double noise, unsigned long long *state,
                              msc_profile *out)
{
    const int ns = src->n_samples;
    if (alloc_profile(src->n_ext, ns, out))
        return -1;
    for (int j = 0; j < ns; j++) {
        out->geo[(size_t)j * ns + j] = 0.0;
        for (int k = j + 1; k < ns; k++) {
            double e = noise > 0.0 ? noise * (2.0 * msc_fake_uniform(state) - 1.0)
                                   : 0.0;
            double d = src->geo[(size_t)q[j] * ns + q[k]] + e;
            out->geo[(size_t)j * ns + k] = d;
            out->geo[(size_t)k * ns + j] = d;
        }
    }
    return 0;
}

void msc_fake_profile_free(msc_profile *p)
{
    free(p->samples);
    free(p->geo);
    free(p->fields);
    memset(p, 0, sizeof *p);
}
