/* The whole computation for one collection, in process: stage 1 (profiles,
 * parallel across shapes), stage 2 (pair graphs, parallel across pairs),
 * stage 3 (path). The daemon runs the same stage functions with its cache
 * in between; this is the reference it must agree with. */
#ifndef MSC_PIPELINE_H
#define MSC_PIPELINE_H

#include "error.h"
#include "geodesic.h"
#include "dense.h"
#include "fold_judge.h"
#include "mesh.h"
#include "path.h"
#include "profile.h"
#include "progress.h"
#include "result.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How closely to follow the paper.
 *  refined  (default) dense maps matched with an orientation term and
 *           refined with their own matches as anchors, orientation-
 *           reversing candidates dropped, the output synchronized.
 *  paper    the paper as written: Sec. 4.2 matching, dp with composed
 *           pricing, composed output, N-hat 50. */
typedef enum msc_variant {
    MSC_VARIANT_REFINED = 0,
    MSC_VARIANT_PAPER = 1
} msc_variant;

const char *msc_variant_name(msc_variant v);
int msc_variant_parse(const char *name, msc_variant *out); /* 0 ok, -1 unknown */
/* The method when none is given: sync for refined, dp for paper. */
msc_method msc_variant_default_method(msc_variant v);
/* The dense matchings the variant tries (core/graph/dense_settings.c): refined
 * runs stages 2 and 3 once per orientation weight and keeps the result of
 * least D; paper has one, the matching of Sec. 4.2 (NULL). s out of
 * 0..count-1 gives NULL. */
int msc_variant_dense_count(msc_variant v);
const msc_dense_opts *msc_variant_dense_opts(msc_variant v, int s);

typedef struct msc_params {
    int n_ext;                    /* N, default MSC_DEFAULT_EXTREMITIES */
    int n_samples;                /* N-hat, default MSC_DEFAULT_SAMPLES */
    int keep;                     /* R, default MSC_DEFAULT_KEEP */
    msc_method method;            /* default msc_variant_default_method */
    msc_geodesic_method geodesic; /* default fmm */
    msc_variant variant;          /* default refined */
} msc_params;

/* The defaults of msc_params_default, the one place they are stated (mscd
 * takes them for what a request leaves unset and announces them in its
 * hello; msc-client's help prints them). N-hat 50: the accuracy per second
 * of docs/results.md. */
#define MSC_DEFAULT_EXTREMITIES 6
#define MSC_DEFAULT_SAMPLES 50
#define MSC_DEFAULT_KEEP 16

/* The ranges msc_params_check enforces beyond those of profile.h (N, N-hat),
 * for anyone who checks parameters before they get here (msc-client). */
#define MSC_MIN_KEEP 1
/* Stage 3 keeps R paths and prices each append at O(M R^2 N-hat^2) work. */
#define MSC_MAX_KEEP 256
/* exhaustive visits up to R^(M-1) paths; branch and bound cuts most, but
 * beyond this the worst case is out of reach. */
#define MSC_MAX_EXHAUSTIVE_SHAPES 10
/* Every pairwise dense map is kept in the result: npairs * n_samples ints. */
#define MSC_MAX_RESULT_ENTRIES ((long long)1 << 27)

void msc_params_default(msc_params *p);
/* Checks ranges; the message names the bad parameter and its allowed range. */
int msc_params_check(const msc_params *p, int M, msc_err *err);

typedef struct msc_timing {
    double profile_s, graph_s, path_s;
} msc_timing;

/* Stage 1 for all shapes, in parallel: profiles must hold M. On failure the
 * message names the shape and nothing is left allocated. */
int msc_profile_all(const msc_mesh *meshes, int M,
                    const msc_profile_params *params, int nthreads,
                    const msc_progress *prog, msc_profile *profiles,
                    msc_err *err);

/* Stage 2 for all consecutive pairs: G must hold M-1 graphs; opt as in
 * msc_graph_pair. */
int msc_graph_all(const msc_profile *const *P, int M, int keep,
                  const msc_dense_opts *opt, int nthreads,
                  const msc_progress *prog, msc_pair_graph *G, msc_err *err);

/* 1 if the parameters pick each pair's map with the fold judge
 * (fold_judge.h) when the meshes are at hand: the refined variant with
 * method sync. */
int msc_params_judged(const msc_params *p);

/* The judge shapes of M meshes and their profiles (with fields), on
 * nthreads threads: J (M entries) filled and *usable 1, or, when some mesh
 * cannot be judged (it is not orientable), J left empty and *usable 0:
 * then no pair is judged. Frees what it made on failure. */
int msc_judge_all(const msc_mesh *meshes, const msc_profile *const *P, int M,
                  int nthreads, msc_judge_shape *J, int *usable, msc_err *err);
/* msc_judge_shape_free of J[0..M-1]; J may be NULL. */
void msc_judge_free_all(msc_judge_shape *J, int M);

/* Stages 2 and 3 on M profiles, as params say (checked first): the pair
 * graphs and the path, or the pairwise maps and their synchronization;
 * judge: M judge shapes (msc_judge_all) or NULL, used when
 * msc_params_judged; timing (may be NULL) gets graph_s and path_s. The
 * daemon calls this after its own stage 1, so both compute the same
 * thing. */
int msc_match(const msc_profile *const *P, int M, const msc_params *params,
              const msc_judge_shape *judge, int nthreads,
              const msc_progress *prog, msc_result *out, msc_timing *timing,
              msc_err *err);

/* ---- Stages 2 and 3 in pieces, for a caller that spreads stage 2 over
 * processes (mscd's cluster). msc_match is exactly msc_match_pairs, then
 * msc_match_graphs over all the pairs, then msc_match_finish; the pairs
 * may be cut into blocks computed anywhere, in any order, on any number of
 * threads (graphs travel as msc_pair_graphs_serialize images): the result
 * is the same bytes. ---- */

/* The pairs of stage 2, k[i] < l[i], in the order stage 3 reads them: the
 * M-1 consecutive pairs (m, m+1) for the path methods; for sync every pair
 * up to MSC_SYNC_ALL_PAIRS_UP_TO (16) shapes, beyond that the chain and
 * each shape's nearest shapes by a descriptor of its profile. Checks
 * params. *k, *l malloc'ed, *n entries. */
int msc_match_pairs(const msc_profile *const *P, int M,
                    const msc_params *params, int **k, int **l, int *n,
                    msc_err *err);
/* 1 if msc_match_pairs reads the profiles for these parameters (sync over
 * more than 16 shapes); 0 if M alone decides (P is then not read). */
int msc_match_pairs_read_profiles(int M, const msc_params *params);
/* The most pairs msc_match_pairs can give for M shapes (exact when it does
 * not read the profiles). It always gives at least the M-1 of the chain. */
int msc_match_pairs_bound(int M, const msc_params *params);
/* Stage 2 for n pairs (k[i], l[i]), on nthreads threads: G[i] (n of them)
 * the pair's graph as stage 3 reads it, all kept candidates for the path
 * methods, the MSC_JUDGE_CANDIDATES distinct ones of least D for sync (the
 * least-D first). Only the profiles of the pairs
 * are read. On failure G holds nothing. */
int msc_match_graphs(const msc_profile *const *P, const msc_params *params,
                     const int *k, const int *l, int n, int nthreads,
                     const msc_progress *prog, msc_pair_graph *G,
                     msc_err *err);
/* Stage 3 from the graphs of all npairs pairs of msc_match_pairs, in its
 * order: the path (and in the refined variant the refined, synchronized
 * maps), or sync (judge as in msc_match); *out filled and scored. Checks params and that the
 * pairs are what stage 3 reads. */
int msc_match_finish(const msc_profile *const *P, int M,
                     const msc_params *params, const int *k, const int *l,
                     int npairs, const msc_pair_graph *G,
                     const msc_judge_shape *judge, int nthreads,
                     const msc_progress *prog, msc_result *out, msc_err *err);

/* The whole method (Eq. 1 minimized as params say): stage 1 on meshes (M
 * validated meshes, msc_mesh_read), then msc_match. profiles: room for M,
 * filled (keep_fields selects whether distance fields are kept; the metrics
 * need them), each owned by the caller (msc_profile_free), as is out
 * (msc_result_free); out's maps hold sample indices, profiles[k].samples
 * their vertex ids. nthreads: worker threads (below 1: one); the result is
 * the same for any number. timing may be NULL. On error the message names
 * the failing shape and nothing is left allocated. */
int msc_correspond(const msc_mesh *meshes, int M, const msc_params *params,
                   int keep_fields, int nthreads, const msc_progress *prog,
                   msc_profile *profiles, msc_result *out, msc_timing *timing,
                   msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
