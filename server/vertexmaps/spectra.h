/* The Laplace-Beltrami spectra of stored meshes (msc/spectrum.h), kept as
 * DATA/spectra/ab/<mesh sha256>-k<K>-v<version>.lbs so that each shape's
 * eigenbasis, the costliest part of a first vertex map, is computed once
 * for every vertex map it takes part in, in any job.
 *
 * File (little-endian): "MSCSPEC1", u32 nv, u32 k, k float eigenvalues,
 * nv float masses, nv*k float eigenfunction values (row-major by vertex),
 * then the SHA-256 of everything before it. The values are rounded to float
 * when computed too, so a map is the same bits whether its spectra were
 * just computed or read back. */
#ifndef MSCD_SPECTRA_H
#define MSCD_SPECTRA_H

#include <stddef.h>

#include "msc/error.h"
#include "msc/mesh.h"
#include "msc/spectrum.h"

#define SPECTRA_AREA "spectra"
#define SPECTRA_NAME_MAX 96

/* The file name of mesh sha256's spectrum of k eigenfunctions. */
void spectra_name(const char *sha256, int k, char *out, size_t len);

/* The spectrum of mesh m (whose digest is sha256) with k eigenfunctions:
 * read back if kept and whole, else computed and kept (a failure to keep
 * it is logged, not returned); while another thread computes the same one,
 * waits for it. out is owned by the caller. */
int spectra_get(const char *data_dir, const char *sha256, const msc_mesh *m,
                int k, msc_spectrum *out, msc_err *err);

/* 1 if a spectrum of the right size is kept (not read: a cheap look). */
int spectra_kept(const char *data_dir, const char *sha256, int nv, int k);

/* 0 if the file at path is a whole spectrum (digest, sizes, finite
 * values), else -1 with what is wrong in err (mscd --check). */
int spectra_verify(const char *path, msc_err *err);

#endif
