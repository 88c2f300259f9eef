/* A multiple correspondence: the chosen path of maps over M shapes and every
 * pairwise map it induces by composition (Sec. 5.1). All three methods
 * (dp, sequential, exhaustive) produce one. */
#ifndef MSC_RESULT_H
#define MSC_RESULT_H

#include "error.h"
#include "graph.h"
#include "profile.h"

typedef struct msc_result {
    int M, n_ext, n_samples;
    int *choice;    /* M-1: index into the candidates of pair graph m (m -> m+1) */
    int *ext;       /* npairs*n_ext: for pair p = (k, l), k < l, extremity i of
                       shape k -> extremity ext[p*n_ext + i] of shape l */
    int *dense;     /* npairs*n_samples: likewise for dense samples */
    double *pair_D; /* npairs: D(psi_kl) = D_iso of the composed dense map */
    double D;       /* Eq. 1: mean of pair_D */
    double D_tilde; /* Eq. 9: mean D over the M-1 maps of the path */
} msc_result;

/* Number of pairs k < l among M shapes, and the index of pair (k, l) in the
 * arrays above: pairs ordered (0,1), (0,2), ..., (0,M-1), (1,2), ... */
int msc_npairs(int M);
int msc_pair_index(int M, int k, int l);

/* Fills out from a path (choice, M-1 entries): composes the chosen maps into
 * all M(M-1)/2 pairwise maps and prices each with D_iso of its dense map. */
int msc_result_from_path(const msc_profile *const *P,
                         const msc_pair_graph *G, int M, const int *choice,
                         msc_result *out, msc_err *err);

void msc_result_free(msc_result *r);

#endif
