/* A multiple correspondence: the chosen path of maps over M shapes and every
 * pairwise map it induces by composition (Sec. 5.1), with the prices of
 * Eqs. 1, 3 and 9. All three methods (dp, sequential, exhaustive) produce
 * one. */
#ifndef MSC_RESULT_H
#define MSC_RESULT_H

#include "error.h"
#include "graph.h"
#include "profile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The maps in ext and dense are consistent (k -> l -> m equals k -> m):
 * sample indices, which samples names as vertex ids, so a result needs no
 * profile alive to be read (msc_result_vertex_pairs).
 *
 * compositions of the path's consecutive maps, or maps through one
 * synchronized universe (sync.h).
 *
 * pair_D is D_iso (Eq. 2, over the N-hat samples) of exactly the dense map
 * stored for the pair, so D, their mean, is the distortion of what is
 * returned. (Stage 3 may have chosen the path by other prices, e.g. Eq. 3's
 * fresh matching of each composed extremity map; those stay internal.) */
typedef struct msc_result {
    int M, n_ext, n_samples;
    int *choice;    /* M-1: index into the candidates of pair graph m (m -> m+1);
                       NULL when no path was chosen (method sync) */
    int *ext;       /* npairs*n_ext: for pair p = (k, l), k < l, extremity i of
                       shape k -> extremity ext[p*n_ext + i] of shape l */
    int *dense;     /* npairs*n_samples: likewise for dense samples */
    int *samples;   /* M*n_samples: sample i of shape m is vertex
                       samples[m*n_samples + i] of its mesh, in file order
                       (the first n_ext are the extremities) */
    double *pair_D; /* npairs: D_iso of the pair's dense map */
    double *pair_orient;        /* npairs: msc_orientation_score of the dense
                                   map; NAN where the check is off */
    unsigned char *flip_suspect; /* npairs: 1 if pair_orient is below
                                   MSC_ORIENT_FLIP_BELOW */
    double D;       /* Eq. 1: mean of pair_D */
    double D_tilde; /* Eq. 9: mean of pair_D over the M-1 pairs (m, m+1) */
    double orient_weight; /* the orientation weight of the dense matching
                             this result came from, chosen by least D
                             (dense_settings.h); 0 for the paper variant */
} msc_result;

/* Number of pairs k < l among M shapes, and the index of pair (k, l) in the
 * arrays above: pairs ordered (0,1), (0,2), ..., (0,M-1), (1,2), ... */
int msc_npairs(int M);
int msc_pair_index(int M, int k, int l);

/* Fills out from a path (choice, M-1 entries, choice[m] an index into
 * G[m].c): composes the chosen maps into all M(M-1)/2 pairwise maps (Sec.
 * 5.1) and scores them (msc_result_score). P: M profiles; G: M-1 pair
 * graphs, G[m] between shapes m and m+1. out: owned by the caller
 * (msc_result_free). */
int msc_result_from_path(const msc_profile *const *P,
                         const msc_pair_graph *G, int M, const int *choice,
                         msc_result *out, msc_err *err);

/* Allocates out for M shapes (choice too if with_choice), zeroed: the arrays
 * of msc_result at their sizes above. */
int msc_result_alloc(msc_result *out, int M, int n_ext, int n_samples,
                     int with_choice, msc_err *err);

/* samples (copied from P), pair_D (Eq. 2 of each pair's dense map),
 * pair_orient, flip_suspect, D (Eq. 1) and D_tilde (Eq. 9) from the maps in
 * out; P: M profiles. O(M^2 N-hat^2). */
void msc_result_score(const msc_profile *const *P, msc_result *out);

/* Pair (k, l)'s map as vertex ids, either order (k != l, both < M):
 * vk[i] on shape k corresponds to vl[i] on shape l, i < n_samples, with vk
 * in shape k's sample order. vk, vl: n_samples ints each, the caller's.
 * MSC_EINPUT for shapes out of range. */
int msc_result_vertex_pairs(const msc_result *r, int k, int l, int *vk,
                            int *vl, msc_err *err);

/* ---- The universe form. The maps being consistent, each shape's map into
 * one universe, shape 0's extremities and samples, describes them all: M
 * (n_ext + n_samples) numbers instead of npairs (n_ext + n_samples). ---- */

/* ext_u[m*n_ext + i]: the extremity of shape 0 that extremity i of shape m
 * corresponds to (shape 0's is the identity); dense_u[m*n_samples + i]
 * likewise for samples. Both the caller's, M*n_ext and M*n_samples ints.
 * MSC_EINPUT, naming the first pair that differs, if r's maps are not
 * consistent (no result of libmsc's methods). O(npairs (n_ext +
 * n_samples)). */
int msc_result_universe(const msc_result *r, int *ext_u, int *dense_u,
                        msc_err *err);

/* r->ext and r->dense of every pair from universe maps as
 * msc_result_universe gives them (or any universe: each shape's maps must
 * be bijections onto it, else MSC_EINPUT): pair (k, l) takes extremity i
 * of k to the extremity of l at the same universe point. r: allocated
 * (msc_result_alloc); the scores are left as they are (msc_result_score).
 * The round trip gives back r's maps exactly. */
int msc_result_pairs_from_universe(msc_result *r, const int *ext_u,
                                   const int *dense_u, msc_err *err);

/* Frees the arrays and zeroes r; harmless on a zeroed result or NULL. */
void msc_result_free(msc_result *r);

#ifdef __cplusplus
}
#endif

#endif
