/* Tests of permutation synchronization (core/sync/sync.c): exact on consistent
 * maps, recovery of the ground truth with 20% of the pairs corrupted, sparse
 * and disconnected pair graphs, consistency on every triple, the degenerate
 * top cluster of consistent maps, determinism (alone and on two threads at
 * once), guards; prints (does not assert) timings at M = 70. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fake_profile.h"
#include "sync/sync.h"

/* A collection: ground truth gt (M*n, sample i of k -> universe gt[k*n+i])
 * and pair maps, some of them possibly corrupted. */
typedef struct coll {
    int M, n, npairs;
    int *gt, *maps, *to_ref;
    msc_sync_pair *pairs;
} coll;

static void gt_map(const int *gt, int n, int k, int l, int *map)
{
    int *inv = malloc((size_t)n * sizeof *inv);
    assert_non_null(inv);
    for (int i = 0; i < n; i++)
        inv[gt[l * n + i]] = i;
    for (int i = 0; i < n; i++)
        map[i] = inv[gt[k * n + i]];
    free(inv);
}

/* edges: npairs (k, l) with k < l, or NULL for all of them. */
static void coll_make(coll *c, int M, int n, const int (*edges)[2], int npairs,
                      unsigned long long seed)
{
    unsigned long long rng = seed;
    c->M = M;
    c->n = n;
    c->npairs = edges ? npairs : M * (M - 1) / 2;
    c->gt = malloc((size_t)M * n * sizeof *c->gt);
    c->to_ref = malloc((size_t)M * n * sizeof *c->to_ref);
    c->maps = malloc((size_t)(c->npairs + 1) * n * sizeof *c->maps);
    c->pairs = malloc((size_t)(c->npairs + 1) * sizeof *c->pairs);
    assert_non_null(c->gt);
    assert_non_null(c->to_ref);
    assert_non_null(c->maps);
    assert_non_null(c->pairs);
    for (int k = 0; k < M; k++)
        msc_fake_shuffle(&rng, n, c->gt + k * n);
    for (int p = 0, k = 0, l = 1; p < c->npairs; p++) {
        if (edges) {
            k = edges[p][0];
            l = edges[p][1];
        }
        int *map = c->maps + (size_t)p * n;
        gt_map(c->gt, n, k, l, map);
        c->pairs[p] = (msc_sync_pair){k, l, map, 1.0};
        if (!edges && ++l == M) /* all pairs in order (0,1), (0,2), ... */
            l = ++k + 1;
    }
}

static void coll_free(coll *c)
{
    free(c->gt);
    free(c->to_ref);
    free(c->maps);
    free(c->pairs);
}

/* The pairs of a ring of M shapes, each paired with its D nearest on either
 * side, into ring (M * D rows); returns their number. */
static int ring_edges(int M, int D, int (*ring)[2])
{
    int ne = 0;
    for (int k = 0; k < M; k++)
        for (int d = 1; d <= D; d++) {
            int l = (k + d) % M;
            ring[ne][0] = k < l ? k : l;
            ring[ne][1] = k < l ? l : k;
            ne++;
        }
    return ne;
}

/* Replaces the map of every fifth pair (20%) by a random permutation. */
static void corrupt_random(coll *c, unsigned long long seed)
{
    unsigned long long rng = seed;
    for (int p = 0; p < c->npairs; p += 5)
        msc_fake_shuffle(&rng, c->n, c->maps + (size_t)p * c->n);
}

/* Applies t random transpositions to the map of every fifth pair. */
static void corrupt_swaps(coll *c, int t, unsigned long long seed)
{
    unsigned long long rng = seed;
    for (int p = 2; p < c->npairs; p += 5) {
        int *map = c->maps + (size_t)p * c->n;
        for (int s = 0; s < t; s++) {
            int a = (int)(msc_fake_uniform(&rng) * c->n);
            int b = (int)(msc_fake_uniform(&rng) * c->n);
            int x = map[a];
            map[a] = map[b];
            map[b] = x;
        }
    }
}

static void solve_ok(coll *c)
{
    msc_err err;
    int rc = msc_sync_solve(c->M, c->n, c->pairs, c->npairs, c->to_ref, &err);
    if (rc != MSC_OK)
        fail_msg("msc_sync_solve: %s", err.msg);
}

static void assert_rows_bijective(const coll *c)
{
    unsigned char *seen = malloc((size_t)c->n);
    assert_non_null(seen);
    for (int k = 0; k < c->M; k++) {
        memset(seen, 0, (size_t)c->n);
        for (int i = 0; i < c->n; i++) {
            int u = c->to_ref[k * c->n + i];
            assert_in_range(u, 0, c->n - 1);
            assert_false(seen[u]);
            seen[u] = 1;
        }
    }
    for (int i = 0; i < c->n; i++)
        assert_int_equal(c->to_ref[i], i); /* the universe is shape 0 */
    free(seen);
}

/* Entries (over all ordered k != l) where the synchronized map differs from
 * the ground truth. */
static long wrong_vs_truth(const coll *c)
{
    int *a = malloc((size_t)c->n * sizeof *a), *b = malloc((size_t)c->n * sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    long wrong = 0;
    for (int k = 0; k < c->M; k++)
        for (int l = 0; l < c->M; l++) {
            if (k == l)
                continue;
            msc_sync_map(c->to_ref, c->n, k, l, a);
            gt_map(c->gt, c->n, k, l, b);
            for (int i = 0; i < c->n; i++)
                wrong += a[i] != b[i];
        }
    free(a);
    free(b);
    return wrong;
}

static void assert_equals_pair_maps(const coll *c)
{
    int *a = malloc((size_t)c->n * sizeof *a);
    assert_non_null(a);
    for (int p = 0; p < c->npairs; p++) {
        msc_sync_map(c->to_ref, c->n, c->pairs[p].k, c->pairs[p].l, a);
        assert_memory_equal(a, c->pairs[p].map, (size_t)c->n * sizeof *a);
    }
    free(a);
}

static void test_consistent(void **state)
{
    (void)state;
    const int sizes[][2] = {{3, 2}, {3, 7}, {4, 30}, {8, 15}, {12, 40}};
    for (size_t s = 0; s < sizeof sizes / sizeof *sizes; s++) {
        coll c;
        coll_make(&c, sizes[s][0], sizes[s][1], NULL, 0, 100 + s);
        unsigned long long rng = 5;
        for (int p = 0; p < c.npairs; p++) /* any positive weights */
            c.pairs[p].w = 0.2 + msc_fake_uniform(&rng);
        solve_ok(&c);
        assert_rows_bijective(&c);
        assert_equals_pair_maps(&c);
        assert_int_equal(wrong_vs_truth(&c), 0);
        coll_free(&c);
    }
}

/* M = 1, n = 1 and M = 2 need no eigensolver; for M = 2 the answer is the
 * given map, and with several 0 -> 1 maps the one with the most weight. */
static void test_small_cases(void **state)
{
    (void)state;
    msc_err err;
    int r1[5] = {-1, -1, -1, -1, -1};
    assert_int_equal(msc_sync_solve(1, 5, NULL, 0, r1, &err), MSC_OK);
    for (int i = 0; i < 5; i++)
        assert_int_equal(r1[i], i);

    int one[1] = {0}, r3[3];
    msc_sync_pair chain1[2] = {{0, 1, one, 1}, {1, 2, one, 1}};
    assert_int_equal(msc_sync_solve(3, 1, chain1, 2, r3, &err), MSC_OK);
    for (int i = 0; i < 3; i++)
        assert_int_equal(r3[i], 0);

    coll c;
    coll_make(&c, 2, 9, NULL, 0, 7);
    solve_ok(&c);
    assert_rows_bijective(&c);
    assert_equals_pair_maps(&c);

    int other[9], r2[18], map[9];
    for (int i = 0; i < 9; i++)
        other[i] = c.maps[(i + 1) % 9];
    msc_sync_pair two[3] = {c.pairs[0], {0, 1, other, 0.7}, {0, 1, other, 0.7}};
    assert_int_equal(msc_sync_solve(2, 9, two, 3, r2, &err), MSC_OK);
    msc_sync_map(r2, 9, 0, 1, map);
    assert_memory_equal(map, other, sizeof map); /* 1.4 outvotes 1 */
    msc_sync_map(r2, 9, 1, 1, map);
    for (int i = 0; i < 9; i++)
        assert_int_equal(map[i], i);
    coll_free(&c);
}

/* With 20% of the pairs replaced by random permutations (or scrambled by
 * transpositions), the other 80% outvote them: the synchronized maps are
 * the ground truth exactly, on every pair. At M = 10, n = 20 this held for
 * 100 of 100 seeds with 20% random pairs, and for only about half with 33%. */
static void test_noisy(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 5; seed++) {
        coll c;
        coll_make(&c, 10, 20, NULL, 0, seed);
        corrupt_random(&c, 1000 + seed);
        solve_ok(&c);
        assert_rows_bijective(&c);
        assert_int_equal(wrong_vs_truth(&c), 0);
        coll_free(&c);

        coll_make(&c, 10, 20, NULL, 0, seed);
        corrupt_swaps(&c, 4, 2000 + seed);
        solve_ok(&c);
        assert_int_equal(wrong_vs_truth(&c), 0);
        coll_free(&c);
    }
    /* Larger: M = 30, n = 50, random 20% and 5 transpositions in 20%. */
    coll c;
    coll_make(&c, 30, 50, NULL, 0, 77);
    corrupt_random(&c, 78);
    corrupt_swaps(&c, 5, 79);
    solve_ok(&c);
    assert_int_equal(wrong_vs_truth(&c), 0);
    coll_free(&c);
}

/* A chain 0-1-...-(M-1) plus a few chords, consistent, is returned exactly,
 * and so is the bare chain (a tree: nothing to reconcile). */
static void test_sparse(void **state)
{
    (void)state;
    enum { M = 20, N = 12, EXTRA = 4 };
    int edges[M - 1 + EXTRA][2];
    for (int k = 0; k + 1 < M; k++) {
        edges[k][0] = k;
        edges[k][1] = k + 1;
    }
    const int chords[EXTRA][2] = {{0, 10}, {3, 17}, {5, 19}, {8, 12}};
    memcpy(edges[M - 1], chords, sizeof chords);
    coll c;
    coll_make(&c, M, N, (const int(*)[2])edges, M - 1 + EXTRA, 31);
    solve_ok(&c);
    assert_rows_bijective(&c);
    assert_equals_pair_maps(&c);
    assert_int_equal(wrong_vs_truth(&c), 0);
    coll_free(&c);

    coll_make(&c, M, N, (const int(*)[2])edges, M - 1, 32);
    solve_ok(&c);
    assert_equals_pair_maps(&c);
    coll_free(&c);

    /* Sparse and noisy: a ring where each shape meets its 4 nearest on
     * either side (120 of 435 pairs), 20% of them random, is still
     * recovered exactly (40 of 40 seeds tried; 39 of 40 with 3 a side). */
    enum { MR = 30, D = 4 };
    int ring[MR * D][2], ne = ring_edges(MR, D, ring);
    coll_make(&c, MR, 20, (const int(*)[2])ring, ne, 33);
    corrupt_random(&c, 34);
    solve_ok(&c);
    assert_int_equal(wrong_vs_truth(&c), 0);
    coll_free(&c);
}

static void test_disconnected(void **state)
{
    (void)state;
    const int edges[][2] = {{0, 1}, {1, 2}, {3, 4}, {2, 5}};
    coll c;
    coll_make(&c, 6, 5, edges, 4, 9);
    msc_err err;
    assert_int_equal(msc_sync_solve(6, 5, c.pairs, 4, c.to_ref, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "shape 3 is not connected"));
    /* no pairs at all for M = 2 */
    assert_int_equal(msc_sync_solve(2, 5, c.pairs, 0, c.to_ref, &err),
                     MSC_EINPUT);
    assert_non_null(strstr(err.msg, "shape 1 is not connected"));
    coll_free(&c);
}

/* map(k -> m) == map(l -> m) o map(k -> l) for every triple, on a noisy
 * input where the output is not simply the input. */
static void test_triples(void **state)
{
    (void)state;
    coll c;
    coll_make(&c, 9, 16, NULL, 0, 41);
    corrupt_random(&c, 42);
    for (int p = 1; p < c.npairs; p += 3) /* and heavier noise elsewhere */
        for (int s = 0; s < 3; s++) {
            int *map = c.maps + (size_t)p * c.n;
            int a = (p + s) % c.n, b = (p * 7 + 3 * s + 1) % c.n;
            int x = map[a];
            map[a] = map[b];
            map[b] = x;
        }
    solve_ok(&c);
    int km[16], kl[16], lm[16];
    for (int k = 0; k < c.M; k++)
        for (int l = 0; l < c.M; l++)
            for (int m = 0; m < c.M; m++) {
                msc_sync_map(c.to_ref, c.n, k, m, km);
                msc_sync_map(c.to_ref, c.n, k, l, kl);
                msc_sync_map(c.to_ref, c.n, l, m, lm);
                for (int i = 0; i < c.n; i++)
                    assert_int_equal(km[i], lm[kl[i]]);
            }
    coll_free(&c);
}

/* Consistent maps with all weights 1: the top eigenvalue of W has
 * multiplicity n exactly (M on the complete graph, the top eigenvalue of the
 * pair graph's adjacency + I otherwise), and synchronization needs the whole
 * eigenspace. n large against M, so that the cluster fills most of the
 * Lanczos basis (m = min(Mn, 2n + 20)); any copy missed would be replaced by
 * a lower eigenvector and break the exact recovery. */
static void test_degenerate_cluster(void **state)
{
    (void)state;
    const int sizes[][2] = {{3, 60}, {4, 90}, {6, 40}, {10, 100}};
    for (size_t s = 0; s < sizeof sizes / sizeof *sizes; s++) {
        coll c;
        coll_make(&c, sizes[s][0], sizes[s][1], NULL, 0, 300 + s);
        solve_ok(&c);
        assert_equals_pair_maps(&c);
        assert_int_equal(wrong_vs_truth(&c), 0);
        coll_free(&c);
    }
    /* A ring with each shape paired with its 2 nearest either side. */
    enum { MR = 25, D = 2 };
    int ring[MR * D][2], ne = ring_edges(MR, D, ring);
    coll c;
    coll_make(&c, MR, 60, (const int(*)[2])ring, ne, 310);
    solve_ok(&c);
    assert_equals_pair_maps(&c);
    assert_int_equal(wrong_vs_truth(&c), 0);
    coll_free(&c);
}

/* A noisy collection, its output not simply its input. */
static void deterministic_make(coll *c)
{
    coll_make(c, 15, 25, NULL, 0, 51);
    corrupt_random(c, 52);
    corrupt_swaps(c, 8, 53);
    for (int p = 0; p < c->npairs; p += 4)
        c->pairs[p].w = 0.5;
}

/* Two runs agree, also with another solve in between. */
static void test_deterministic(void **state)
{
    (void)state;
    coll a, b;
    deterministic_make(&a);
    solve_ok(&a);
    int *first = malloc((size_t)a.M * a.n * sizeof *first);
    assert_non_null(first);
    memcpy(first, a.to_ref, (size_t)a.M * a.n * sizeof *first);
    coll_make(&b, 6, 40, NULL, 0, 54); /* consistent: Lanczos breaks down */
    solve_ok(&b);
    memset(a.to_ref, 0, (size_t)a.M * a.n * sizeof *a.to_ref);
    solve_ok(&a);
    assert_memory_equal(first, a.to_ref, (size_t)a.M * a.n * sizeof *first);
    free(first);
    coll_free(&a);
    coll_free(&b);
}

static void *solve_thread(void *arg)
{
    coll *c = arg;
    msc_err err;
    return msc_sync_solve(c->M, c->n, c->pairs, c->npairs, c->to_ref, &err)
               == MSC_OK ? c : NULL;
}

/* Two solves on two threads at once give the bits of one alone (no state
 * shared between calls). */
static void test_threads(void **state)
{
    (void)state;
    coll alone, c[2];
    deterministic_make(&alone);
    solve_ok(&alone);
    pthread_t t[2];
    for (int i = 0; i < 2; i++) {
        deterministic_make(&c[i]);
        assert_int_equal(pthread_create(&t[i], NULL, solve_thread, &c[i]), 0);
    }
    for (int i = 0; i < 2; i++) {
        void *ok;
        assert_int_equal(pthread_join(t[i], &ok), 0);
        assert_non_null(ok);
        assert_memory_equal(alone.to_ref, c[i].to_ref,
                            (size_t)alone.M * alone.n * sizeof *alone.to_ref);
        coll_free(&c[i]);
    }
    coll_free(&alone);
}

static void expect_einput(const coll *c, const char *needle)
{
    msc_err err;
    assert_int_equal(msc_sync_solve(c->M, c->n, c->pairs, c->npairs,
                                    c->to_ref, &err), MSC_EINPUT);
    if (!strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
}

static void test_guards(void **state)
{
    (void)state;
    coll c;
    coll_make(&c, 4, 6, NULL, 0, 61);
    msc_err err;
    int *to_ref = c.to_ref;
    assert_int_equal(msc_sync_solve(0, 6, c.pairs, c.npairs, to_ref, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(-3, 6, c.pairs, c.npairs, to_ref, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(4, 0, c.pairs, c.npairs, to_ref, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(4, -1, c.pairs, c.npairs, to_ref, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(4, 6, c.pairs, -1, to_ref, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(4, 6, NULL, c.npairs, to_ref, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(4, 6, c.pairs, c.npairs, NULL, &err), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(4, 6, c.pairs, c.npairs, NULL, NULL), MSC_EINPUT);
    assert_int_equal(msc_sync_solve(70000, 70000, c.pairs, c.npairs, to_ref, &err),
                     MSC_ELIMIT);

    msc_sync_pair keep = c.pairs[2];
    const int bad[][2] = {{1, 1}, {2, 1}, {-1, 2}, {1, 4}};
    for (int t = 0; t < 4; t++) {
        c.pairs[2].k = bad[t][0];
        c.pairs[2].l = bad[t][1];
        expect_einput(&c, "pair 2 has shapes");
    }
    c.pairs[2] = keep;
    c.pairs[2].map = NULL;
    expect_einput(&c, "pair 2 (0 -> 3) has no map");
    c.pairs[2] = keep;
    const double weights[] = {0.0, -1.0, NAN, INFINITY};
    for (int t = 0; t < 4; t++) {
        c.pairs[2].w = weights[t];
        expect_einput(&c, "need a finite weight > 0");
    }
    c.pairs[2] = keep;

    int *map = c.maps + 2 * c.n, save = map[4];
    map[4] = map[1];
    expect_einput(&c, "pair 2 (0 -> 3) is not a bijection");
    map[4] = 6;
    expect_einput(&c, "maps sample 4 to 6, outside 0..5");
    map[4] = -1;
    expect_einput(&c, "maps sample 4 to -1");
    map[4] = save;
    solve_ok(&c); /* restored: fine again */
    assert_equals_pair_maps(&c);
    coll_free(&c);
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* Timings at M = 70 (printed, not asserted): all 2415 pairs, and a sparse
 * graph of about 420 pairs (each shape to its 6 successors mod M), 20% of
 * the pairs random. */
static void test_timing(void **state)
{
    (void)state;
    enum { M = 70, DEG = 6 };
    int (*ring)[2] = malloc(M * DEG * sizeof *ring);
    assert_non_null(ring);
    int ne = ring_edges(M, DEG, ring);
    const int ns[] = {50, 100};
    for (int s = 0; s < 2; s++)
        for (int sparse = 0; sparse < 2; sparse++) {
            coll c;
            coll_make(&c, M, ns[s], sparse ? (const int(*)[2])ring : NULL,
                      ne, 90 + s);
            corrupt_random(&c, 91 + s);
            double t0 = seconds();
            solve_ok(&c);
            double t = seconds() - t0;
            long wrong = wrong_vs_truth(&c);
            printf("sync: M = %d, n = %d, %d pairs (20%% random): %.3f s, "
                   "%ld of %ld map entries differ from the truth\n", M,
                   ns[s], c.npairs, t, wrong, (long)M * (M - 1) * ns[s]);
            coll_free(&c);
        }
    free(ring);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_consistent),
        cmocka_unit_test(test_small_cases),
        cmocka_unit_test(test_noisy),
        cmocka_unit_test(test_sparse),
        cmocka_unit_test(test_disconnected),
        cmocka_unit_test(test_triples),
        cmocka_unit_test(test_degenerate_cluster),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_guards),
        cmocka_unit_test(test_timing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
