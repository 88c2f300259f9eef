/* Per-shape profile: what stages 2 and 3 need of one shape (Sec. 3, 4.1).
 *
 * Computed once per (mesh, n_ext, n_samples, geodesic method, algorithm
 * version) and cached by the daemon through the versioned, checksummed
 * serialization below. */
#ifndef MSC_PROFILE_H
#define MSC_PROFILE_H

#include <stddef.h>

#include "error.h"
#include "geodesic.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bump whenever profile contents for the same inputs would change. */
#define MSC_ALGO_VERSION 3
#define MSC_MIN_EXT 2
#define MSC_MAX_EXT 10
#define MSC_MAX_SAMPLES 2000

typedef struct msc_profile_params {
    int n_ext;                    /* N, extremities (MSC_MIN_EXT..MSC_MAX_EXT) */
    int n_samples;                /* N-hat, dense samples (n_ext..MSC_MAX_SAMPLES) */
    msc_geodesic_method geodesic;
    int keep_fields;              /* also keep each sample's distance field
                                     (needed by msc_metric_dgrd) */
} msc_profile_params;

typedef struct msc_profile {
    int nv, nf;              /* of the mesh it was computed from */
    int n_ext, n_samples;
    msc_geodesic_method geodesic;
    int *samples;            /* n_samples vertex ids in file order; the dense
                                samples continue the extremities' farthest-point
                                sampling, so samples[0..n_ext) are the extremities */
    double *geo;             /* n_samples*n_samples, row-major: geodesic distance
                                between samples i and j / max_geodesic */
    double max_geodesic;     /* mesh units; the normalizer of Sec. 4.1 */
    double area;             /* surface area, mesh units squared */
    float *fields;           /* NULL, or n_samples*nv: distance from sample i to
                                every vertex / max_geodesic (INFINITY if apart) */
    int oriented;            /* 1 if the mesh could be wound consistently
                                (msc_mesh_orient): grad is then meaningful */
    float *grad;             /* n_samples*n_samples*2: at sample s, the unit
                                tangent gradient of sample j's distance field
                                at [(s*n_samples + j)*2] (orientation.h);
                                NULL in profiles made without it */
} msc_profile;

/* Sec. 3: start at the vertex of maximum average geodesic distance, farthest-
 * point sampling to n_ext extremities, continued to n_samples dense samples;
 * geodesic matrix among them, normalized by the maximum geodesic distance
 * (Sec. 4.1); the mesh wound consistently outward and the gradient
 * directions of the sample fields at the samples (orientation.h). m: a
 * validated mesh (msc_mesh_read); p: the parameters, checked. out: filled,
 * owned by the caller (msc_profile_free); left empty on failure. About
 * n_samples + 16 single-source geodesic fields, O(n_samples nv log nv). */
int msc_profile_compute(const msc_mesh *m, const msc_profile_params *p,
                        msc_profile *out, msc_err *err);

/* The distance fields of a profile made without them (keep_fields 0, e.g.
 * from a cache): one fast-marching source per sample on m, the mesh p was
 * computed from, normalized by p->max_geodesic; the same fields
 * msc_profile_compute keeps, at a sixth less work (no start search). */
int msc_profile_add_fields(const msc_mesh *m, msc_profile *p, msc_err *err);

/* Frees a profile's arrays and zeroes it; harmless on a zeroed one or NULL. */
void msc_profile_free(msc_profile *p);

/* Versioned (MSC_ALGO_VERSION), checksummed byte image of p, little-endian
 * whatever the host: *buf (malloc'ed, the caller frees it) of *len bytes. */
int msc_profile_serialize(const msc_profile *p, unsigned char **buf,
                          size_t *len, msc_err *err);
/* The profile of a byte image (buf, len bytes) into out, owned by the
 * caller (msc_profile_free). Refuses a wrong magic, version or checksum,
 * and any count inconsistent with len. */
int msc_profile_deserialize(const unsigned char *buf, size_t len,
                            msc_profile *out, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
