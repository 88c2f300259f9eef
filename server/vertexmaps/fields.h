/* The sample distance fields of stored meshes' profiles (msc_profile's
 * fields: each sample's geodesic distance to every vertex, what a
 * per-vertex map is extended by), kept as
 * DATA/fields/ab/<mesh sha256>-n<N>-s<N-hat>-<geodesic>-a<MSC_ALGO_VERSION>-v<version>.f32
 * so that a shape's N-hat fast-marching runs are done once for every
 * vertex map it takes part in, in any job with its sampling parameters
 * (the name holds what the profile's samples depend on). The job whose
 * stage 1 computes the profile keeps them (they are that work's own
 * output); the warmer or a fetch computes those missing.
 *
 * File (kept.h's frame, little-endian): "MSCFLDS1", u32 n_ext, u32
 * geodesic, u32 nv, u32 n_samples, f64 max_geodesic (the fields'
 * normalizer), n_samples u32 sample vertex ids, n_samples*nv float fields
 * (row-major by sample, +INFINITY where a sample does not reach), then
 * the SHA-256 of all before it. Profiles hold the fields as float, so a
 * file keeps exactly what was computed; it is read only into a profile of
 * the same samples and max_geodesic. */
#ifndef MSCD_FIELDS_H
#define MSCD_FIELDS_H

#include <stddef.h>

#include "msc/error.h"
#include "msc/mesh.h"
#include "msc/profile.h"

#define FIELDS_AREA "fields"
#define FIELDS_NAME_MAX 128

/* The file name of the fields of mesh sha256's profile with these
 * parameters, for this build. */
void fields_name(const char *sha256, int n_ext, int n_samples, int geodesic,
                 char *out, size_t len);

/* p->fields (p: mesh m's profile, made without them; sha256: m's digest)
 * read back if kept and whole, else computed (msc_profile_add_fields) and
 * kept (a failure to keep them is logged, not returned); while another
 * thread computes the same ones, waits for it. */
int fields_get(const char *data_dir, const char *sha256, const msc_mesh *m,
               msc_profile *p, msc_err *err);

/* p->fields (p: mesh sha256's profile, computed with its fields, as a
 * job's stage 1 does) kept, unless they are already; a failure is logged
 * (for job id), the fields are computed again when a map needs them. */
void fields_keep(const char *data_dir, const char *job, const char *sha256,
                 const msc_profile *p);

/* 1 if fields of the right size are kept for mesh sha256 (nv vertices)
 * with parameters pp (not read: a cheap look). */
int fields_kept(const char *data_dir, const char *sha256,
                const msc_profile_params *pp, int nv);

/* 0 if the file `name` at path is whole (digest, sizes, sample ids in
 * range, no negative or NaN distance) and holds what its name says, else
 * -1 with what is wrong in err (mscd --check). *stale = 1 (and 0) for a
 * file of another version, which is never read. */
int fields_verify(const char *name, const char *path, int *stale,
                  msc_err *err);

#endif
