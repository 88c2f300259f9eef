/* A multiple correspondence: the chosen path of maps over M shapes and every
 * pairwise map it induces by composition (Sec. 5.1), with the prices of
 * Eqs. 1, 3 and 9. All three methods (dp, sequential, exhaustive) produce
 * one. */
#ifndef MSC_RESULT_H
#define MSC_RESULT_H

#include "error.h"
#include "graph.h"
#include "profile.h"

/* The maps in ext and dense are compositions of the path's consecutive maps,
 * so they are perfectly consistent (k -> l -> m equals k -> m).
 *
 * pair_D is the paper's D(psi_kl) (Eq. 3): D_iso of the dense map that the
 * Sec. 4.2 matching (outlier cut, cost matrix, assignment) gives for the
 * composed EXTREMITY map ext of the pair. That dense map is not stored: the
 * one in dense (the composition of the path's dense maps) can differ from it,
 * because the dense samples of two shapes are not corresponding points and
 * every composition step displaces them a little. pair_D_composed prices the
 * stored dense map instead (D_iso of dense), which shows that drift. For a
 * consecutive pair (k, k+1) pair_D is the chosen candidate's D; so is
 * pair_D_composed when the pair graph comes from msc_graph_pair (whose D is
 * msc_dense_map's, of the candidate's own dense map). */
typedef struct msc_result {
    int M, n_ext, n_samples;
    int *choice;    /* M-1: index into the candidates of pair graph m (m -> m+1) */
    int *ext;       /* npairs*n_ext: for pair p = (k, l), k < l, extremity i of
                       shape k -> extremity ext[p*n_ext + i] of shape l */
    int *dense;     /* npairs*n_samples: likewise for dense samples */
    double *pair_D; /* npairs: D(psi_kl), Eq. 3 on the composed extremity map */
    double *pair_D_composed; /* npairs: D_iso of the dense map in dense; may be
                                NULL in results not made by this library */
    double D;       /* Eq. 1: mean of pair_D */
    double D_tilde; /* Eq. 9: mean of pair_D over the M-1 pairs of the path */
} msc_result;

/* Number of pairs k < l among M shapes, and the index of pair (k, l) in the
 * arrays above: pairs ordered (0,1), (0,2), ..., (0,M-1), (1,2), ... */
int msc_npairs(int M);
int msc_pair_index(int M, int k, int l);

/* Fills out from a path (choice, M-1 entries): composes the chosen maps into
 * all M(M-1)/2 pairwise maps and prices each pair (pair_D by a dense matching
 * of its composed extremity map, one O(N-hat^3) assignment per
 * non-consecutive pair; pair_D_composed by D_iso, O(N-hat^2)). */
int msc_result_from_path(const msc_profile *const *P,
                         const msc_pair_graph *G, int M, const int *choice,
                         msc_result *out, msc_err *err);

void msc_result_free(msc_result *r);

#endif
