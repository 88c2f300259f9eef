/* Stage 2, one consecutive pair: the vertices of the graph G of Sec. 5.1
 * between shapes a and b, pruned to R (Sec. 5.2), each with its dense map. */
#ifndef MSC_GRAPH_H
#define MSC_GRAPH_H

#include "dense.h"
#include "error.h"
#include "profile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One of the N! extremity maps a -> b, ranked by map enumeration (Sec. 5.2,
 * enumerate.h, internal to the library). */
typedef struct msc_ext_map {
    int perm[MSC_MAX_EXT]; /* extremity i of shape a -> extremity perm[i] of b */
    double d_iso;          /* Eq. 2 over the n extremity pairs */
} msc_ext_map;

typedef struct msc_candidate {
    msc_ext_map map; /* extremity map a -> b and its D_iso (Eq. 2) */
    double D;        /* Eq. 3: D_iso of the dense map */
    double orient;   /* msc_orientation_score of the dense map; NAN when the
                        check is off for the pair */
    int *dense;      /* n_samples: sample i of a -> sample dense[i] of b */
    int setting;     /* which of the variant's dense matchings gave it
                        (msc_variant_dense_opts); 0 from msc_graph_pair */
} msc_candidate;

/* The most dense matchings a graph's candidates may come from. */
#define MSC_MAX_DENSE_SETTINGS 8

typedef struct msc_pair_graph {
    int n;                 /* candidates kept: min(R, N!) */
    int n_ext, n_samples;
    msc_candidate *c;      /* n, in the order of map enumeration (by D_iso) */
} msc_pair_graph;

/* The top min(R, n_ext!) extremity maps a -> b by D_iso (msc_enumerate_top),
 * each with its dense map and D (msc_dense_match with opt; NULL = the
 * paper's msc_dense_map) and its orientation score. When opt is given and
 * the orientation check applies, candidates scoring below
 * MSC_ORIENT_FLIP_BELOW are dropped unless every candidate does (then all
 * stay: a graph is never empty). a and b must share n_ext and n_samples;
 * R >= 1. out is zeroed first and left zeroed on failure; release it with
 * msc_pair_graph_free (harmless on a zeroed graph). */
int msc_graph_pair(const msc_profile *a, const msc_profile *b, int R,
                   const msc_dense_opts *opt, msc_pair_graph *out,
                   msc_err *err);

/* msc_graph_pair for nset (1..MSC_MAX_DENSE_SETTINGS) settings opt[s]
 * (each may be NULL) at once, into out[0..nset-1]: the same graphs as
 * nset calls, with the extremity maps enumerated once and each
 * candidate's first matching sharing its costs across the settings
 * (msc_dense_first_matchings). On failure all of out is left zeroed. */
int msc_graph_pair_settings(const msc_profile *a, const msc_profile *b, int R,
                            const msc_dense_opts *const *opt, int nset,
                            msc_pair_graph *out, msc_err *err);

/* The index into g->c of the minimum-D candidate (Eq. 3; ties: the smallest
 * index): the sequential baseline's choice for the pair. */
int msc_graph_best(const msc_pair_graph *g);
/* Up to n candidates of g with distinct dense maps, by ascending D (ties:
 * the smaller index), into order (n ints); returns how many. order[0] is
 * msc_graph_best. O(n g->n n_samples). */
int msc_graph_leading(const msc_pair_graph *g, int n, int *order);
/* Frees the candidates' dense maps and zeroes g. */
void msc_pair_graph_free(msc_pair_graph *g);

/* Pair graphs as bytes, for one process to write and another to read
 * (graph_image.c): pair i joins shapes k[i] < l[i] by graph G[i]; G NULL
 * writes the pairs alone (graphs of no candidates). Versioned
 * (MSC_ALGO_VERSION) and checksummed; doubles kept to the bit, so what is
 * read back prices exactly as what was written. *buf is malloc'ed. */
int msc_pair_graphs_serialize(const int *k, const int *l,
                              const msc_pair_graph *G, int n,
                              unsigned char **buf, size_t *len, msc_err *err);
/* Refuses a wrong magic, version or checksum, counts inconsistent with len,
 * and maps that do not index their pair's extremities and samples. *k, *l
 * and *G (n entries each) are malloc'ed: free k and l, and G with
 * msc_pair_graphs_free. */
int msc_pair_graphs_deserialize(const unsigned char *buf, size_t len,
                                int **k, int **l, msc_pair_graph **G, int *n,
                                msc_err *err);
/* Frees n graphs and the array (either may be NULL / 0). */
void msc_pair_graphs_free(msc_pair_graph *G, int n);

#ifdef __cplusplus
}
#endif

#endif
