/* Tests of the in-process pipeline (core/pipeline.c): parameter defaults and
 * checks, stage 2 across pairs against msc_graph_pair, and msc_correspond end
 * to end on a small synthetic collection of humanoids (ground truth: the
 * identity), identical for 1 and 2 threads. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fake_profile.h"
#include "sync/method_sync.h"
#include "msc/metrics.h"
#include "msc/pipeline.h"
#include "synth/synth.h"

static void test_defaults(void **state)
{
    (void)state;
    msc_params p;
    msc_params_default(&p);
    assert_int_equal(p.n_ext, 6);
    assert_int_equal(p.n_samples, 50);
    assert_int_equal(p.keep, 16);
    assert_int_equal(p.method, MSC_METHOD_SYNC);
    assert_int_equal(p.variant, MSC_VARIANT_REFINED);
    assert_int_equal(p.geodesic, MSC_GEODESIC_FMM);
    msc_err err = {0};
    assert_int_equal(msc_params_check(&p, 71, &err), MSC_OK);
}

static void expect_bad(const msc_params *p, int M, const char *needle)
{
    msc_err err = {0};
    assert_int_not_equal(msc_params_check(p, M, &err), MSC_OK);
    if (!strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", err.msg, needle);
}

static void test_check(void **state)
{
    (void)state;
    msc_params d, p;
    msc_params_default(&d);
    p = d, p.n_ext = 1;
    expect_bad(&p, 4, "n_ext (N) = 1: must be in 2..10");
    p = d, p.n_ext = 11;
    expect_bad(&p, 4, "n_ext (N) = 11");
    p = d, p.n_samples = 5;
    expect_bad(&p, 4, "n_samples (N-hat) = 5: must be in n_ext (6)..2000");
    p = d, p.n_samples = 2001;
    expect_bad(&p, 4, "n_samples (N-hat) = 2001");
    p = d, p.keep = 0;
    expect_bad(&p, 4, "keep (R) = 0");
    p = d, p.method = (msc_method)9;
    expect_bad(&p, 4, "unknown method 9");
    p = d, p.geodesic = (msc_geodesic_method)9;
    expect_bad(&p, 4, "unknown geodesic method 9");
    expect_bad(&d, 1, "1 shapes: a collection needs 2..");
    p = d, p.n_samples = 2000;
    expect_bad(&p, 500, "pairwise dense maps");
    p = d, p.method = MSC_METHOD_EXHAUSTIVE;
    msc_err err = {0};
    assert_int_equal(msc_params_check(&p, 10, &err), MSC_OK);
    expect_bad(&p, 11, "limited to M <= 10");
}

/* Stage 2 across pairs is msc_graph_pair on each consecutive pair, whatever
 * the number of threads; progress counts the pairs. */
typedef struct counter {
    int calls, last_done, last_total, stage;
} counter;

static int count_progress(void *ctx, int stage, int done, int total)
{
    counter *c = ctx;
    c->calls++;
    c->last_done = done;
    c->last_total = total;
    c->stage = stage;
    return 0;
}

/* ctx: one counter per stage, indexed by msc_stage. */
static int count_stages(void *ctx, int stage, int done, int total)
{
    counter *c = ctx;
    assert_in_range(stage, MSC_STAGE_PROFILE, MSC_STAGE_PATH);
    return count_progress(&c[stage], stage, done, total);
}

static void assert_same_graph(const msc_pair_graph *a, const msc_pair_graph *b)
{
    assert_int_equal(a->n, b->n);
    for (int i = 0; i < a->n; i++) {
        assert_memory_equal(&a->c[i].map, &b->c[i].map, sizeof a->c[i].map);
        assert_memory_equal(&a->c[i].D, &b->c[i].D, sizeof(double));
        assert_memory_equal(a->c[i].dense, b->c[i].dense,
                            (size_t)a->n_samples * sizeof(int));
    }
}

static void test_graph_all(void **state)
{
    (void)state;
    enum { NS = 5, NE = 4, S = 24 };
    unsigned long long rng = 7;
    double pts[3 * S];
    msc_fake_points(&rng, S, pts);
    msc_profile prof[NS];
    const msc_profile *P[NS];
    assert_int_equal(msc_fake_profile(pts, NE, S, &prof[0]), 0);
    for (int k = 1; k < NS; k++) {
        int q[S];
        for (int i = 0; i < S; i++)
            q[i] = i;
        msc_fake_shuffle(&rng, S - NE, q + NE);
        for (int i = NE; i < S; i++)
            q[i] += NE;
        assert_int_equal(msc_fake_profile_permuted(&prof[0], q, 0.02, &rng,
                                                   &prof[k]), 0);
    }
    for (int k = 0; k < NS; k++)
        P[k] = &prof[k];
    msc_pair_graph want[NS - 1], got[NS - 1];
    msc_err err = {0};
    for (int i = 0; i + 1 < NS; i++)
        assert_int_equal(msc_graph_pair(P[i], P[i + 1], 5, NULL, &want[i], &err),
                         MSC_OK);
    for (int nt = 1; nt <= 2; nt++) {
        counter c = {0};
        msc_progress prog = {count_progress, &c};
        assert_int_equal(msc_graph_all(P, NS, 5, NULL, nt, &prog, got, &err), MSC_OK);
        assert_int_equal(c.calls, NS - 1);
        assert_int_equal(c.last_done, NS - 1);
        assert_int_equal(c.stage, MSC_STAGE_GRAPH);
        for (int i = 0; i + 1 < NS; i++) {
            assert_same_graph(&want[i], &got[i]);
            msc_pair_graph_free(&got[i]);
        }
    }
    /* a failing pair is named, and nothing is left allocated */
    prof[3].n_samples = 3;
    assert_int_not_equal(msc_graph_all(P, NS, 5, NULL, 2, NULL, got, &err), MSC_OK);
    assert_non_null(strstr(err.msg, "shapes 2 and 3"));
    for (int i = 0; i + 1 < NS; i++)
        assert_null(got[i].c);
    prof[3].n_samples = S;
    for (int i = 0; i + 1 < NS; i++)
        msc_pair_graph_free(&want[i]);
    for (int k = 0; k < NS; k++)
        msc_fake_profile_free(&prof[k]);
}

/* A clean humanoid collection: 4 poses of 2500 vertices, same connectivity. */
#define NSHAPES 4

typedef struct run {
    msc_profile prof[NSHAPES];
    const msc_profile *P[NSHAPES];
    msc_result r;
    msc_timing t;
} run;

static msc_synth_collection collection(void)
{
    msc_synth_params sp;
    msc_synth_params_default(&sp);
    sp.n_shapes = NSHAPES;
    sp.target_vertices = 2500;
    msc_synth_collection c;
    msc_err err = {0};
    if (msc_synth_generate(&sp, &c, &err))
        fail_msg("synth: %s", err.msg);
    return c;
}

static void correspond(const msc_synth_collection *c, int nthreads,
                       const msc_progress *prog, run *out)
{
    msc_mesh meshes[NSHAPES];
    for (int k = 0; k < NSHAPES; k++)
        meshes[k] = c->shape[k].mesh; /* borrowed, not owned */
    msc_params p;
    msc_params_default(&p);
    msc_err err = {0};
    if (msc_correspond(meshes, NSHAPES, &p, 1, nthreads, prog, out->prof,
                       &out->r, &out->t, &err))
        fail_msg("correspond: %s", err.msg);
    for (int k = 0; k < NSHAPES; k++)
        out->P[k] = &out->prof[k];
}

static void free_run(run *r)
{
    for (int k = 0; k < NSHAPES; k++)
        msc_profile_free(&r->prof[k]);
    msc_result_free(&r->r);
}

static void assert_same_bytes(const run *a, const run *b)
{
    const msc_result *x = &a->r, *y = &b->r;
    int np = msc_npairs(NSHAPES);
    assert_int_equal(x->M, y->M);
    assert_true((x->choice == NULL) == (y->choice == NULL));
    if (x->choice)
        assert_memory_equal(x->choice, y->choice, (NSHAPES - 1) * sizeof(int));
    assert_memory_equal(x->ext, y->ext, (size_t)np * x->n_ext * sizeof(int));
    assert_memory_equal(x->dense, y->dense,
                        (size_t)np * x->n_samples * sizeof(int));
    assert_memory_equal(x->pair_D, y->pair_D, (size_t)np * sizeof(double));
    assert_memory_equal(&x->D, &y->D, sizeof(double));
    assert_memory_equal(&x->D_tilde, &y->D_tilde, sizeof(double));
    for (int k = 0; k < NSHAPES; k++) {
        unsigned char *ba, *bb;
        size_t la, lb;
        msc_err err = {0};
        assert_int_equal(msc_profile_serialize(a->P[k], &ba, &la, &err), 0);
        assert_int_equal(msc_profile_serialize(b->P[k], &bb, &lb, &err), 0);
        assert_int_equal(la, lb);
        assert_memory_equal(ba, bb, la);
        free(ba);
        free(bb);
    }
}

/* Every pairwise dense map is a bijection, and composing k->l with l->m
 * gives k->m. */
static void assert_consistent_bijections(const msc_result *r)
{
    int n = r->n_samples;
    for (int k = 0; k < r->M; k++)
        for (int l = k + 1; l < r->M; l++) {
            const int *kl = r->dense + (size_t)msc_pair_index(r->M, k, l) * n;
            int *seen = calloc((size_t)n, sizeof *seen);
            for (int a = 0; a < n; a++) {
                assert_in_range(kl[a], 0, n - 1);
                assert_int_equal(seen[kl[a]]++, 0);
            }
            free(seen);
            for (int m = l + 1; m < r->M; m++) {
                const int *lm = r->dense + (size_t)msc_pair_index(r->M, l, m) * n;
                const int *km = r->dense + (size_t)msc_pair_index(r->M, k, m) * n;
                for (int a = 0; a < n; a++)
                    assert_int_equal(km[a], lm[kl[a]]);
            }
        }
}

/* The humanoid's rest pose (shape 0) is symmetric about x = 0, so a map can
 * be a near-perfect isometry and still send left to right: the symmetric
 * flip the paper names as the method's main failure (Sec. 7), which D_grd
 * counts as a large error. mirrored[p] is pair p's D_grd against the mirror
 * image of the ground truth: the template vertex nearest to (-x, y, z). */
static void mirror_dgrd(const msc_synth_collection *c, const msc_result *r,
                        const msc_profile *const *P, double *mirrored)
{
    const msc_mesh *rest = &c->shape[0].mesh;
    int nv = rest->nv, *mirror = malloc((size_t)nv * sizeof *mirror);
    for (int v = 0; v < nv; v++) {
        const double *x = rest->xyz + 3 * v;
        double best = INFINITY;
        for (int w = 0; w < nv; w++) {
            const double *y = rest->xyz + 3 * w;
            double d = (x[0] + y[0]) * (x[0] + y[0]) +
                       (x[1] - y[1]) * (x[1] - y[1]) +
                       (x[2] - y[2]) * (x[2] - y[2]);
            if (d < best) {
                best = d;
                mirror[v] = w;
            }
        }
    }
    int n = r->n_samples, p = 0;
    for (int k = 0; k < r->M; k++)
        for (int l = k + 1; l < r->M; l++, p++) {
            double sum = 0;
            for (int a = 0; a < n; a++) {
                int b = r->dense[(size_t)p * n + a];
                int t = mirror[P[k]->samples[a]];
                sum += P[l]->fields[(size_t)b * P[l]->nv + t];
            }
            mirrored[p] = sum / n;
        }
    free(mirror);
}

static void test_end_to_end(void **state)
{
    (void)state;
    msc_synth_collection c = collection();
    assert_true(c.same_connectivity);
    counter prog_count[4] = {{0}};
    msc_progress prog = {count_stages, prog_count};
    run one, two;
    correspond(&c, 1, &prog, &one);
    correspond(&c, 2, NULL, &two);
    assert_same_bytes(&one, &two);
    assert_int_equal(prog_count[MSC_STAGE_PROFILE].last_done, NSHAPES);
    /* the default method maps every pair directly */
    assert_int_equal(prog_count[MSC_STAGE_GRAPH].last_done,
                     msc_npairs(NSHAPES));

    const msc_result *r = &one.r;
    assert_int_equal(r->M, NSHAPES);
    assert_int_equal(r->n_samples, 50);
    assert_consistent_bijections(r);
    enum { NP = NSHAPES * (NSHAPES - 1) / 2 };
    double d, da, pair[NP], mirrored[NP];
    msc_err err = {0};
    assert_int_equal(msc_metric_dgrd(r, one.P, NULL, &d, &da, pair, &err),
                     MSC_OK);
    mirror_dgrd(&c, r, one.P, mirrored);
    int flips = 0;
    for (int p = 0; p < NP; p++) {
        printf("pair %d: D_grd %.4f, against the mirror image %.4f\n", p,
               pair[p], mirrored[p]);
        flips += mirrored[p] < pair[p];
        /* a dense sample's spacing is about 0.1 of the max geodesic here:
         * a correct map lands within about half of it (a mirrored one near
         * 0.3), and the default method must not return the mirror image */
        assert_true(pair[p] < 0.07);
        assert_true(pair[p] < mirrored[p]);
        assert_false(r->flip_suspect[p]);
    }
    printf("4 humanoids of %d vertices: D %.4f, D-tilde %.4f, D_grd %.4f "
           "(area-normalized %.4f), %d of %d maps left-right flipped; "
           "stages %.3f / %.3f / %.3f s\n",
           one.prof[0].nv, r->D, r->D_tilde, d, da, flips, NP,
           one.t.profile_s, one.t.graph_s, one.t.path_s);
    assert_true(one.t.profile_s > 0 && one.t.graph_s > 0 && one.t.path_s >= 0);
    free_run(&one);
    free_run(&two);
    msc_synth_free(&c);
}

/* Stage 2 through images: the pairs cut in blocks of `block`, computed
 * last block first on one thread, each written with
 * msc_pair_graphs_serialize and read back, then stage 3. */
static void match_in_pieces(const run *ref, const msc_params *p, int block,
                            msc_result *out)
{
    int *k, *l, n;
    msc_err err = {0};
    assert_int_equal(msc_match_pairs(ref->P, NSHAPES, p, &k, &l, &n, &err), 0);
    assert_int_equal(n, p->method == MSC_METHOD_SYNC ? msc_npairs(NSHAPES)
                                                     : NSHAPES - 1);
    assert_int_equal(msc_match_pairs_bound(NSHAPES, p), n);
    assert_int_equal(msc_match_pairs_read_profiles(NSHAPES, p), 0);
    msc_pair_graph *G = calloc((size_t)n, sizeof *G);
    for (int lo = (n - 1) / block * block; lo >= 0; lo -= block) {
        int m = n - lo < block ? n - lo : block;
        msc_pair_graph g[NSHAPES * NSHAPES];
        unsigned char *buf;
        size_t len;
        assert_int_equal(msc_match_graphs(ref->P, p, k + lo, l + lo, m, 1,
                                          NULL, g, &err), 0);
        assert_int_equal(msc_pair_graphs_serialize(k + lo, l + lo, g, m, &buf,
                                                   &len, &err), 0);
        for (int i = 0; i < m; i++)
            msc_pair_graph_free(&g[i]);
        int *rk, *rl, rn;
        msc_pair_graph *rg;
        assert_int_equal(msc_pair_graphs_deserialize(buf, len, &rk, &rl, &rg,
                                                     &rn, &err), 0);
        assert_int_equal(rn, m);
        assert_memory_equal(rk, k + lo, (size_t)m * sizeof *rk);
        assert_memory_equal(rl, l + lo, (size_t)m * sizeof *rl);
        memcpy(G + lo, rg, (size_t)m * sizeof *G);
        /* one flipped bit anywhere is refused */
        buf[len / 2] ^= 4;
        free(rk);
        free(rl);
        free(rg);
        assert_int_not_equal(msc_pair_graphs_deserialize(buf, len, &rk, &rl,
                                                         &rg, &rn, &err), 0);
        assert_non_null(strstr(err.msg, "checksum"));
        free(buf);
    }
    assert_int_equal(msc_match_finish(ref->P, NSHAPES, p, k, l, n, G, NULL, 2, NULL,
                                      out, &err), 0);
    msc_pair_graphs_free(G, n);
    free(k);
    free(l);
}

/* msc_match and its pieces give the same bytes, whatever the blocks. */
static void test_pieces(void **state)
{
    (void)state;
    msc_synth_collection c = collection();
    run ref;
    correspond(&c, 2, NULL, &ref);
    msc_method methods[] = {MSC_METHOD_SYNC, MSC_METHOD_DP};
    for (int v = 0; v < 2; v++) {
        msc_params p;
        msc_params_default(&p);
        p.method = methods[v];
        run whole = ref, pieces = ref;
        msc_err err = {0};
        assert_int_equal(msc_match(ref.P, NSHAPES, &p, NULL, 2, NULL, &whole.r,
                                   NULL, &err), 0);
        for (int block = 1; block <= 4; block += 3) {
            match_in_pieces(&ref, &p, block, &pieces.r);
            assert_same_bytes(&whole, &pieces);
            msc_result_free(&pieces.r);
        }
        msc_result_free(&whole.r);
    }
    /* a block image of the pairs alone reads back with empty graphs */
    int k[2] = {0, 3}, l[2] = {1, 7}, *rk, *rl, rn;
    unsigned char *buf;
    size_t len;
    msc_pair_graph *rg;
    msc_err err = {0};
    assert_int_equal(msc_pair_graphs_serialize(k, l, NULL, 2, &buf, &len,
                                               &err), 0);
    assert_int_equal(msc_pair_graphs_deserialize(buf, len, &rk, &rl, &rg, &rn,
                                                 &err), 0);
    assert_int_equal(rn, 2);
    assert_int_equal(rk[1], 3);
    assert_int_equal(rl[1], 7);
    assert_int_equal(rg[1].n, 0);
    free(rk);
    free(rl);
    msc_pair_graphs_free(rg, 2);
    assert_int_not_equal(msc_pair_graphs_deserialize(buf, len - 1, &rk, &rl,
                                                     &rg, &rn, &err), 0);
    free(buf);
    free_run(&ref);
    msc_synth_free(&c);
}

/* The refined variant matches each pair once per orientation weight and
 * keeps the synchronized result of least D: the same bytes as sync run on
 * each weight's candidates alone (judged by the same fold judge), the
 * least-D one taken. The judge is used whenever the meshes are at hand. */
static void test_setting_choice(void **state)
{
    (void)state;
    msc_synth_collection c = collection();
    run ref;
    correspond(&c, 2, NULL, &ref);
    msc_params p;
    msc_params_default(&p);
    int ns = msc_variant_dense_count(p.variant);
    assert_int_equal(ns, 2);
    assert_int_equal(msc_variant_dense_count(MSC_VARIANT_PAPER), 1);
    assert_null(msc_variant_dense_opts(MSC_VARIANT_PAPER, 0));
    assert_null(msc_variant_dense_opts(p.variant, ns));
    int *k, *l, n;
    msc_err err = {0};
    assert_int_equal(msc_match_pairs(ref.P, NSHAPES, &p, &k, &l, &n, &err), 0);
    msc_pair_graph *G = calloc((size_t)n, sizeof *G);
    assert_int_equal(msc_match_graphs(ref.P, &p, k, l, n, 2, NULL, G, &err),
                     0);
    msc_mesh meshes[NSHAPES];
    for (int i = 0; i < NSHAPES; i++)
        meshes[i] = c.shape[i].mesh;
    msc_judge_shape J[NSHAPES];
    int usable = 0;
    assert_int_equal(msc_judge_all(meshes, ref.P, NSHAPES, 2, J, &usable,
                                   &err), 0);
    assert_int_equal(usable, 1);
    run each[2] = {ref, ref};
    for (int s = 0; s < ns; s++) {
        msc_pair_graph view[NSHAPES * NSHAPES];
        msc_candidate cand[NSHAPES * NSHAPES][MSC_JUDGE_CANDIDATES];
        for (int i = 0; i < n; i++) {
            /* sync keeps each weight's leading candidates, least D first,
             * in weight order */
            view[i] = G[i];
            view[i].c = cand[i];
            view[i].n = 0;
            for (int j = 0; j < G[i].n; j++) {
                assert_true(j == 0 || G[i].c[j].setting >= G[i].c[j - 1].setting);
                if (G[i].c[j].setting == s) {
                    assert_true(view[i].n < MSC_JUDGE_CANDIDATES);
                    cand[i][view[i].n++] = G[i].c[j];
                }
            }
            assert_true(view[i].n >= 1);
            for (int j = 1; j < view[i].n; j++)
                assert_true(cand[i][j].D >= cand[i][j - 1].D);
        }
        assert_int_equal(msc_sync_from_graphs(ref.P, NSHAPES, k, l, n, view,
                                              msc_variant_dense_opts(p.variant,
                                                                     s),
                                              J, 2, NULL, &each[s].r, &err),
                         0);
        printf("orientation weight %g: D %.5f\n",
               msc_variant_dense_opts(p.variant, s)->orient_weight,
               each[s].r.D);
    }
    /* all settings at once are the graphs of each alone, to the bit */
    const msc_dense_opts *opts[2] = {msc_variant_dense_opts(p.variant, 0),
                                     msc_variant_dense_opts(p.variant, 1)};
    msc_pair_graph both[2], alone;
    assert_int_equal(msc_graph_pair_settings(ref.P[0], ref.P[2], p.keep, opts,
                                             2, both, &err), 0);
    for (int s = 0; s < ns; s++) {
        assert_int_equal(msc_graph_pair(ref.P[0], ref.P[2], p.keep, opts[s],
                                        &alone, &err), 0);
        assert_same_graph(&both[s], &alone);
        for (int i = 0; i < alone.n; i++)
            assert_memory_equal(&both[s].c[i].orient, &alone.c[i].orient,
                                sizeof(double));
        msc_pair_graph_free(&alone);
        msc_pair_graph_free(&both[s]);
    }
    assert_int_equal(msc_graph_pair_settings(ref.P[0], ref.P[2], p.keep, opts,
                                             0, both, &err), MSC_EINPUT);
    /* the two weights give different maps here, so the choice is seen */
    assert_true(each[0].r.D != each[1].r.D);
    int sj = each[1].r.D < each[0].r.D;
    assert_same_bytes(&ref, &each[sj]);
    /* and the result says which weight it came from */
    assert_true(ref.r.orient_weight ==
                msc_variant_dense_opts(p.variant, sj)->orient_weight);
    for (int s = 0; s < ns; s++)
        msc_result_free(&each[s].r);
    msc_judge_free_all(J, NSHAPES);
    msc_pair_graphs_free(G, n);
    free(k);
    free(l);
    free_run(&ref);
    msc_synth_free(&c);
}

static int cancel_at_first(void *ctx, int stage, int done, int total)
{
    (void)ctx, (void)stage, (void)done, (void)total;
    return 1;
}

/* A shape that cannot be profiled is named in the message; on any failure,
 * cancellation included, nothing is left allocated. */
static void test_failures(void **state)
{
    (void)state;
    msc_synth_collection c = collection();
    msc_mesh meshes[3] = {c.shape[0].mesh, c.shape[1].mesh, c.shape[2].mesh};
    static double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static int tri[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    meshes[1] = (msc_mesh){.nv = 4, .nf = 4, .xyz = xyz, .tri = tri};
    msc_params p;
    msc_params_default(&p);
    msc_profile prof[3];
    msc_result r;
    msc_err err = {0};
    assert_int_equal(msc_correspond(meshes, 3, &p, 0, 2, NULL, prof, &r, NULL,
                                    &err), MSC_EINPUT);
    assert_non_null(strstr(err.msg, "shape 1: n_samples (N-hat) = 50"));
    for (int k = 0; k < 3; k++)
        assert_null(prof[k].samples);
    assert_null(r.dense);

    meshes[1] = c.shape[1].mesh;
    msc_progress stop = {cancel_at_first, NULL};
    assert_int_equal(msc_correspond(meshes, 3, &p, 0, 1, &stop, prof, &r, NULL,
                                    &err), MSC_ECANCELLED);
    for (int k = 0; k < 3; k++)
        assert_null(prof[k].samples);
    assert_null(r.dense);
    msc_synth_free(&c);
}

/* The universe form (result_universe.c): every method's result, refined
 * sync, refined dp and the paper's dp, gives each shape's map into shape
 * 0's extremities and samples, and the pairs rebuilt from those are the
 * stored ones, byte for byte; a result whose maps are not consistent (one
 * entry changed) is refused, and so is a universe map that is no
 * bijection. */
static void test_universe_round_trip(void **state)
{
    (void)state;
    msc_synth_collection c = collection();
    msc_mesh meshes[NSHAPES];
    for (int k = 0; k < NSHAPES; k++)
        meshes[k] = c.shape[k].mesh;
    struct { msc_variant v; msc_method m; } kinds[] = {
        {MSC_VARIANT_REFINED, MSC_METHOD_SYNC},
        {MSC_VARIANT_REFINED, MSC_METHOD_DP},
        {MSC_VARIANT_PAPER, MSC_METHOD_DP}};
    for (size_t t = 0; t < sizeof kinds / sizeof kinds[0]; t++) {
        msc_params p;
        msc_params_default(&p);
        p.variant = kinds[t].v;
        p.method = kinds[t].m;
        msc_profile prof[NSHAPES];
        msc_result r, back;
        msc_err err = {0};
        if (msc_correspond(meshes, NSHAPES, &p, 0, 2, NULL, prof, &r, NULL,
                           &err))
            fail_msg("correspond: %s", err.msg);
        int ne = r.n_ext, ns = r.n_samples, np = msc_npairs(NSHAPES);
        int *eu = malloc((size_t)NSHAPES * ne * sizeof *eu);
        int *du = malloc((size_t)NSHAPES * ns * sizeof *du);
        assert_non_null(eu);
        assert_non_null(du);
        assert_int_equal(msc_result_universe(&r, eu, du, &err), MSC_OK);
        for (int i = 0; i < ns; i++)
            assert_int_equal(du[i], i); /* shape 0 is the universe */
        assert_int_equal(msc_result_alloc(&back, NSHAPES, ne, ns, 0, &err),
                         MSC_OK);
        assert_int_equal(msc_result_pairs_from_universe(&back, eu, du, &err),
                         MSC_OK);
        assert_memory_equal(back.ext, r.ext, (size_t)np * ne * sizeof(int));
        assert_memory_equal(back.dense, r.dense, (size_t)np * ns * sizeof(int));
        /* pair (1, 2) no longer 1 -> 0 -> 2 */
        int *e = r.dense + (size_t)msc_pair_index(NSHAPES, 1, 2) * ns;
        int keep = e[0];
        e[0] = e[1];
        e[1] = keep;
        assert_int_equal(msc_result_universe(&r, eu, du, &err), MSC_EINPUT);
        assert_non_null(strstr(err.msg, "not consistent"));
        du[ns] = du[ns + 1]; /* shape 1's map into the universe: no bijection */
        assert_int_equal(msc_result_pairs_from_universe(&back, eu, du, &err),
                         MSC_EINPUT);
        free(eu);
        free(du);
        msc_result_free(&r);
        msc_result_free(&back);
        for (int k = 0; k < NSHAPES; k++)
            msc_profile_free(&prof[k]);
    }
    msc_synth_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_check),
        cmocka_unit_test(test_graph_all),
        cmocka_unit_test(test_end_to_end),
        cmocka_unit_test(test_pieces),
        cmocka_unit_test(test_setting_choice),
        cmocka_unit_test(test_universe_round_trip),
        cmocka_unit_test(test_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
