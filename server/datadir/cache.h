/* The stage-1 profile cache: one file per (mesh SHA-256, N, N-hat, geodesic
 * method, MSC_ALGO_VERSION) under DATA/profiles, in the versioned,
 * checksummed image of msc_profile_serialize. A file that fails to
 * deserialize, or describes other parameters, is deleted and recomputed,
 * never used. Reused across jobs and restarts; thread-safe. */
#ifndef MSCD_CACHE_H
#define MSCD_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include "msc/error.h"
#include "msc/mesh.h"
#include "msc/profile.h"

typedef struct cache cache;

#define CACHE_PROFILE_NAME_MAX 160

/* The file name (under DATA/profiles/<2 hex>/) of the profile of mesh
 * sha256 for these parameters and this build's MSC_ALGO_VERSION. */
void cache_profile_name(const char *sha256, int n_ext, int n_samples,
                        int geodesic, char *out, size_t n);

/* Checks the cached profile file `name` at path (mscd --check): it must
 * deserialize (the image is checksummed) and hold what its name says.
 * *stale = 1 (and MSC_OK) for another MSC_ALGO_VERSION's file, which is
 * never read. */
int cache_verify_file(const char *name, const char *path, int *stale,
                      msc_err *err);

int cache_open(const char *data_dir, cache **out, msc_err *err);
void cache_close(cache *c);

/* 1 and *out filled on a hit, 0 on a miss (absent or unusable file). job:
 * the job the lookup is for, named in the log line of a dropped file (may
 * be NULL). */
int cache_get(cache *c, const char *job, const char *sha256,
              const msc_profile_params *p, msc_profile *out);
int cache_put(cache *c, const char *sha256, const msc_profile_params *p,
              const msc_profile *prof, msc_err *err);

/* Stage 1 for one shape through the cache: a hit, or read the mesh blob
 * (format fmt), msc_mesh_read with max_vertices, msc_profile_compute, and
 * cache_put at once, so a killed daemon loses at most the profiles being
 * computed. *hit says which. */
int cache_obtain(cache *c, const char *job, const char *sha256,
                 msc_format fmt, int max_vertices,
                 const msc_profile_params *p, msc_profile *out, int *hit,
                 msc_err *err);

/* The stored mesh blob of sha256, checked against its digest (a damaged
 * blob is removed, and the message says to upload it again) and parsed. */
int cache_load_mesh(cache *c, const char *sha256, msc_format fmt,
                    int max_vertices, msc_mesh *out, msc_err *err);

/* Lookups since start, and profile files on disk (a directory scan: O(files),
 * fine for a stats request). */
void cache_stats(cache *c, uint64_t *hits, uint64_t *misses,
                 unsigned *files);

#endif
