/* A small, valid, hand-built Msc__Result for the protocol and output tests:
 * M = 3 shapes, N = 2 extremities, N-hat = 3 samples. All storage is in the
 * struct (nothing to free), so tests can point its fields anywhere to build
 * malformed variants. The values, with the maps as indices:
 *
 *   shape 0: 10 vertices, 16 faces, extremities {4, 7},  samples {4, 7, 1}
 *   shape 1: 12 vertices, 20 faces, extremities {0, 11}, samples {0, 11, 5}
 *   shape 2:  8 vertices, 12 faces, extremities {3, 2},  samples {3, 2, 6}
 *   path: 0->1 {1, 0}, 1->2 {0, 1}
 *   pair (0,1): extremities {1, 0}, samples {1, 0, 2}, D 0.125
 *   pair (0,2): extremities {1, 0}, samples {2, 0, 1}, D 0.1
 *   pair (1,2): extremities {0, 1}, samples {0, 2, 1}, D 1/3
 *   D = 0.25, D-tilde = 0.2 (arbitrary: clients do not recompute them)
 *   timing 1.5, 0.25, 0.0625 s; 1 profile hit, 2 computed
 *   job "job-7", name "walk", params N=2 N-hat=3 R=4 sequential dijkstra
 *   sha256 of shape m: 32 bytes all equal to 0x10 * (m + 1) */
#ifndef MSC_RESULT_FIXTURE_H
#define MSC_RESULT_FIXTURE_H

#include "msc.pb-c.h"

typedef struct result_fixture {
    Msc__Result r;
    Msc__Params params;
    Msc__Timing timing;
    Msc__Shape shape[3];
    Msc__Shape *shape_ptr[3];
    Msc__Permutation path[2];
    Msc__Permutation *path_ptr[2];
    Msc__PairMap pair[3];
    Msc__PairMap *pair_ptr[3];
    uint32_t ext[3][2], samples[3][3], perm[2][2], pair_ext[3][2], pair_samples[3][3];
    uint32_t uni_ext[3][2], uni_samples[3][3];
    uint8_t sha[3][32];
} result_fixture;

/* Fills f; f->r is then the result described above, without the universe
 * form (as an older mscd stored it). */
void result_fixture_init(result_fixture *f);
/* Adds the universe form to f's shapes: extremities {0, 1}, {1, 0},
 * {1, 0}; samples {0, 1, 2}, {1, 0, 2}, {1, 2, 0}. */
void result_fixture_add_universe(result_fixture *f);

#endif
