/* Benchmark of stage 2's parts: pruned vs brute-force map enumeration at
 * N = 6 and 9, and dense map / pair graph time at N-hat = 50 and 200.
 * Inputs are point-set profiles (tests/support/fake_profile.h). Prints times;
 * asserts nothing about them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "brute.h"
#include "graph/enumerate.h"
#include "fake_profile.h"
#include "msc/dense.h"
#include "msc/graph.h"

enum { R = 16, REPS = 8 };

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* A near-isometric pair: b is a relabelled copy of a with noise. Points are
 * mirrored across x = 0.5 when symmetric, so maps that swap mirror images
 * are near-optimal too (the symmetric flips of real shapes). */
static void make_pair(unsigned long long *rng, int ne, int ns, int symmetric,
                      double noise, msc_profile *a, msc_profile *b)
{
    double *pts = malloc((size_t)ns * 3 * sizeof *pts);
    msc_fake_points(rng, ns, pts);
    if (symmetric)
        for (int i = 1; i < ns; i += 2) {
            pts[3 * i] = 1.0 - pts[3 * (i - 1)];
            pts[3 * i + 1] = pts[3 * (i - 1) + 1];
            pts[3 * i + 2] = pts[3 * (i - 1) + 2];
        }
    msc_fake_profile(pts, ne, ns, a);
    int *q = malloc((size_t)ns * sizeof *q);
    msc_fake_shuffle(rng, ne, q);
    for (int i = ne; i < ns; i++)
        q[i] = i;
    msc_fake_profile_permuted(a, q, noise, rng, b);
    free(q);
    free(pts);
}

static void bench_enumeration(int n, const char *label, int symmetric,
                              double noise, int random_matrix)
{
    unsigned long long rng = 2024 + (unsigned long long)n;
    double t_top = 0, t_brute = 0;
    int reps = n >= 9 ? 4 : REPS * 50;
    for (int r = 0; r < reps; r++) {
        msc_profile a, b;
        make_pair(&rng, n, n, symmetric, noise, &a, &b);
        if (random_matrix)
            for (int i = 0; i < n; i++)
                for (int j = i + 1; j < n; j++)
                    b.geo[i * n + j] = b.geo[j * n + i] = msc_fake_uniform(&rng);
        msc_ext_map x[R], y[R];
        int nx, ny;
        msc_err err;
        double t0 = now();
        msc_enumerate_top(a.geo, n, b.geo, n, n, R, x, &nx, &err);
        double t1 = now();
        msc_brute_enumerate(a.geo, n, b.geo, n, n, R, y, &ny, &err);
        double t2 = now();
        t_top += t1 - t0;
        t_brute += t2 - t1;
        if (nx != ny || memcmp(x, y, sizeof x) != 0)
            printf("  MISMATCH between pruned and brute force\n");
        msc_fake_profile_free(&a);
        msc_fake_profile_free(&b);
    }
    printf("  N = %d %-28s pruned %9.3f ms   brute %9.3f ms   (x%.1f)\n", n,
           label, 1e3 * t_top / reps, 1e3 * t_brute / reps, t_brute / t_top);
}

static void bench_dense(int ne, int ns)
{
    unsigned long long rng = 7 + (unsigned long long)ns;
    msc_profile a, b;
    make_pair(&rng, ne, ns, 1, 1e-3, &a, &b);
    msc_ext_map maps[R];
    int nm;
    msc_err err;
    msc_enumerate_top(a.geo, ns, b.geo, ns, ne, R, maps, &nm, &err);
    int *dense = malloc((size_t)ns * sizeof *dense);
    double D, t0 = now();
    for (int r = 0; r < REPS; r++)
        for (int m = 0; m < nm; m++)
            msc_dense_map(&a, &b, maps[m].perm, dense, &D, &err);
    double t_dense = (now() - t0) / (REPS * nm);
    msc_pair_graph g;
    t0 = now();
    for (int r = 0; r < REPS; r++) {
        msc_graph_pair(&a, &b, R, NULL, &g, &err);
        msc_pair_graph_free(&g);
    }
    double t_graph = (now() - t0) / REPS;
    printf("  N = %d, N-hat = %4d: dense map %8.3f ms   pair graph (R = %d) "
           "%8.3f ms   x 70 pairs %7.3f s\n", ne, ns, 1e3 * t_dense, R,
           1e3 * t_graph, 70 * t_graph);
    free(dense);
    msc_fake_profile_free(&a);
    msc_fake_profile_free(&b);
}

int main(void)
{
    printf("map enumeration, top R = %d (single thread, per pair):\n", R);
    for (int n = 6; n <= 9; n += 3) {
        bench_enumeration(n, "near-isometric", 0, 1e-3, 0);
        bench_enumeration(n, "near-isometric, symmetric", 1, 1e-2, 0);
        bench_enumeration(n, "random (worst case)", 0, 0, 1);
    }
    printf("dense evaluation (single thread):\n");
    bench_dense(6, 50);
    bench_dense(6, 200);
    bench_dense(9, 50);
    bench_dense(9, 200);
    return 0;
}
