/* Test meshes with analytic geodesics: geodesic spheres (uniform and warped)
 * and flat sheets (jittered grids, obtuse brick rows), built in memory. */
#include "synth/shapes.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "synth/synth_rng.h"

static int alloc_mesh(msc_mesh *m, int nv, int nf)
{
    m->nv = nv;
    m->nf = nf;
    m->xyz = malloc((size_t)nv * 3 * sizeof *m->xyz);
    m->tri = malloc((size_t)nf * 3 * sizeof *m->tri);
    if (m->xyz && m->tri)
        return 0;
    free(m->xyz);
    free(m->tri);
    m->xyz = NULL;
    m->tri = NULL;
    m->nv = m->nf = 0;
    return -1;
}

static const int ico_face[20][3] = {
    {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};

static void ico_vertex(int i, double p[3])
{
    const double t = (1.0 + sqrt(5.0)) / 2.0;
    static const signed char v[12][3] = {
        {-1, 1, 0}, {1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {0, -1, 1}, {0, 1, 1},
        {0, -1, -1}, {0, 1, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, -1},
        {-1, 0, 1}};
    /* the nonzero coordinate after the first zero is scaled by t */
    int z = v[i][0] == 0 ? 0 : v[i][1] == 0 ? 1 : 2;
    for (int k = 0; k < 3; k++)
        p[k] = v[i][k];
    p[(z + 2) % 3] *= t;
}

/* A point of a subdivided face is a combination of icosahedron vertices with
 * integer weights summing to freq; points shared by faces have the same
 * weights, so (vertex, weight) pairs sorted by vertex identify them. */
typedef struct face_point {
    uint64_t key;
    int slot; /* index in the per-face point list */
} face_point;

static int cmp_point(const void *a, const void *b)
{
    uint64_t x = ((const face_point *)a)->key, y = ((const face_point *)b)->key;
    return (x > y) - (x < y);
}

static uint64_t point_key(const int v[3], const int w[3])
{
    int idx[3] = {0, 1, 2}, rank[3];
    for (int i = 0; i < 3; i++) /* corners of weight 0 sort last */
        rank[i] = w[i] > 0 ? v[i] : 16 + v[i];
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (rank[idx[j]] < rank[idx[i]]) {
                int s = idx[i];
                idx[i] = idx[j];
                idx[j] = s;
            }
    uint64_t key = 0;
    for (int i = 0; i < 3; i++) {
        uint64_t vi = (uint64_t)v[idx[i]], wi = (uint64_t)w[idx[i]];
        uint64_t part = wi > 0 ? vi << 11 | wi : (uint64_t)0x7fff;
        key = key << 15 | part;
    }
    return key;
}

int shapes_icosphere(int freq, double r, msc_mesh *out)
{
    if (freq < 1 || freq > 2000)
        return -1;
    int per_face = (freq + 1) * (freq + 2) / 2;
    int npts = 20 * per_face;
    face_point *pt = malloc((size_t)npts * sizeof *pt);
    int *id = malloc((size_t)npts * sizeof *id);
    if (!pt || !id || alloc_mesh(out, 10 * freq * freq + 2, 20 * freq * freq)) {
        free(pt);
        free(id);
        return -1;
    }
    for (int f = 0; f < 20; f++) {
        int s = 0;
        for (int i = 0; i <= freq; i++)
            for (int j = 0; i + j <= freq; j++, s++) {
                int w[3] = {freq - i - j, i, j};
                pt[f * per_face + s].key = point_key(ico_face[f], w);
                pt[f * per_face + s].slot = f * per_face + s;
            }
    }
    qsort(pt, (size_t)npts, sizeof *pt, cmp_point);
    int nv = 0;
    for (int p = 0; p < npts; p++) {
        if (p > 0 && pt[p].key != pt[p - 1].key)
            nv++;
        id[pt[p].slot] = nv;
    }
    /* coordinates from each face's own weights: shared points get the same
     * vertex, and the projection makes any rounding difference irrelevant */
    for (int f = 0; f < 20; f++) {
        double c[3][3];
        for (int k = 0; k < 3; k++)
            ico_vertex(ico_face[f][k], c[k]);
        int s = 0;
        for (int i = 0; i <= freq; i++)
            for (int j = 0; i + j <= freq; j++, s++) {
                double w[3] = {freq - i - j, i, j}, p[3], n = 0.0;
                for (int k = 0; k < 3; k++) {
                    p[k] = w[0] * c[0][k] + w[1] * c[1][k] + w[2] * c[2][k];
                    n += p[k] * p[k];
                }
                double *x = out->xyz + 3 * id[f * per_face + s];
                for (int k = 0; k < 3; k++)
                    x[k] = r * p[k] / sqrt(n);
            }
    }
    int *t = out->tri;
    for (int f = 0; f < 20; f++) {
        const int *base = id + f * per_face;
        /* slot of (i, j): rows of decreasing length freq+1-i */
        for (int i = 0; i < freq; i++) {
            int row = i * (freq + 1) - i * (i - 1) / 2;
            int next = row + (freq + 1 - i);
            for (int j = 0; i + j < freq; j++) {
                *t++ = base[row + j];
                *t++ = base[next + j];
                *t++ = base[row + j + 1];
                if (i + j < freq - 1) {
                    *t++ = base[next + j];
                    *t++ = base[next + j + 1];
                    *t++ = base[row + j + 1];
                }
            }
        }
    }
    free(pt);
    free(id);
    return 0;
}

int shapes_warped_sphere(int freq, double r, unsigned long long seed,
                         msc_mesh *out)
{
    if (shapes_icosphere(freq, 1.0, out) != 0)
        return -1;
    uint64_t s = seed;
    const double pi = acos(-1.0);
    /* the icosahedron's edge is 1.05 on the unit sphere */
    double jit = 0.3 * 1.05 / freq;
    for (int v = 0; v < out->nv; v++) {
        double *p = out->xyz + 3 * v, n = 0.0;
        for (int k = 0; k < 3; k++)
            p[k] += jit * synth_rng_range(&s, -1.0, 1.0);
        for (int k = 0; k < 3; k++)
            n += p[k] * p[k];
        n = sqrt(n);
        double polar = acos(fmax(-1.0, fmin(1.0, p[2] / n)));
        double az = atan2(p[1], p[0]);
        double warped = pi * (polar / pi) * (polar / pi);
        p[0] = r * sin(warped) * cos(az);
        p[1] = r * sin(warped) * sin(az);
        p[2] = r * cos(warped);
    }
    return 0;
}

int shapes_grid(int n, double size, double jitter, unsigned long long seed,
                msc_mesh *out)
{
    if (n < 1 || n > 4000 || alloc_mesh(out, (n + 1) * (n + 1), 2 * n * n))
        return -1;
    uint64_t s = seed;
    double h = size / n;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            double *p = out->xyz + 3 * (i + j * (n + 1));
            double amp = i > 0 && i < n && j > 0 && j < n ? jitter * h : 0.0;
            p[0] = i * h + amp * synth_rng_range(&s, -1.0, 1.0);
            p[1] = j * h + amp * synth_rng_range(&s, -1.0, 1.0);
            p[2] = 0.0;
        }
    int *t = out->tri;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            int a = i + j * (n + 1), b = a + 1, c = a + n + 1, d = c + 1;
            const int cut_ad[6] = {a, b, d, a, d, c};
            const int cut_bc[6] = {a, b, c, b, d, c};
            int ad = (int)(synth_rng_next(&s) & 1);
            for (int k = 0; k < 6; k++)
                *t++ = ad ? cut_ad[k] : cut_bc[k];
        }
    return 0;
}

int shapes_brick_grid(int nx, int ny, double dx, double dy, msc_mesh *out)
{
    if (nx < 1 || ny < 1 || nx > 4000 || ny > 4000 ||
        alloc_mesh(out, (nx + 1) * (ny + 1), 2 * nx * ny))
        return -1;
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            double *p = out->xyz + 3 * (i + j * (nx + 1));
            p[0] = i * dx + (j % 2 ? 0.5 * dx : 0.0);
            p[1] = j * dy;
            p[2] = 0.0;
        }
    int *t = out->tri;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int a = i + j * (nx + 1), b = a + 1, c = a + nx + 1, d = c + 1;
            /* even rows: apexes c (up) and b (down); odd rows: a and d */
            const int even[6] = {a, b, c, b, d, c}, odd[6] = {a, d, c, a, b, d};
            for (int k = 0; k < 6; k++)
                *t++ = j % 2 ? odd[k] : even[k];
        }
    return 0;
}
