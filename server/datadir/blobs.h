/* Files under the data directory: content-addressed mesh blobs, cached
 * profiles and job results, all written atomically (temporary file in
 * DATA/tmp, fsync, rename, fsync of the directory), so a reader sees either
 * the old file, no file, or the whole new one, even after kill -9 or a
 * power cut.
 *
 * Layout:  DATA/blobs/ab/ab12...   mesh files by SHA-256 (hex)
 *          DATA/profiles/ab/KEY    cached stage-1 profiles (cache.c)
 *          DATA/results/JOB.pb     packed Msc__Result of a DONE job
 *          DATA/vertexmaps/JOB-K-L.kB.vN.u32  kept per-vertex maps: basis
 *                                  B, format version N (vertexmaps.h)
 *          DATA/spectra/ab/KEY     meshes' kept spectra (spectra.c)
 *          DATA/fields/ab/KEY      profiles' kept sample fields (fields.c)
 *          DATA/graphs/JOB-B.graph  a cluster job's stage-2 blocks (graphs.c)
 *          DATA/tmp/               temporaries, emptied at start */
#ifndef MSCD_BLOBS_H
#define MSCD_BLOBS_H

#include <stddef.h>
#include <sys/stat.h>

#include "msc/error.h"
#include "sha256.h"

/* Creates the data directory (and its parents), takes DATA/lock (flock, so
 * two daemons never share a data directory; the kernel drops it when the
 * process dies, even by kill -9), creates the areas and removes the
 * temporaries a killed daemon left in DATA/tmp. The lock comes first, so a
 * second daemon started by mistake fails without touching the first one's
 * files. *lock_fd stays open for the daemon's lifetime. */
int blobs_init(const char *data_dir, int *lock_fd, msc_err *err);

/* blobs_init for a data directory several daemons share (a cluster on one
 * database): no lock, and only temporaries over a day old are removed
 * (younger ones may be another daemon's writes in progress). */
int blobs_init_shared(const char *data_dir, msc_err *err);

/* Only takes DATA/lock (which must be in an existing directory), for tools
 * that work on a stopped daemon's directory (mscd --check): fails, naming
 * the directory, while a daemon holds it. */
int blobs_lock(const char *data_dir, int *lock_fd, msc_err *err);

/* DATA/area/name, or DATA/area/<first two chars of name>/name when shard is
 * set. name must be 1..200 characters of [A-Za-z0-9._-] not starting with
 * '.', so no path built here can leave the data directory. */
int blobs_path(const char *data_dir, const char *area, const char *name,
               int shard, char *out, size_t outlen, msc_err *err);

/* DATA/results/JOB.pb, where a finished job's packed Result is kept (the
 * scheduler writes it; fetch, vertex maps and delete read or remove it). */
int blobs_result_path(const char *data_dir, const char *job, char *out,
                      size_t outlen, msc_err *err);

/* Atomically replaces path (which blobs_path built) with len bytes; creates
 * its shard directory. Refuses a path outside data_dir or with a component
 * starting with '.'. On failure path is untouched and no temporary
 * remains. */
int blobs_write(const char *data_dir, const char *path, const void *data,
                size_t len, msc_err *err);

/* The atomic replace under blobs_write, for any file (mscd's ready file
 * too): a temporary in tmp_dir (on path's file system; NULL: path's own
 * directory), write, fsync, rename over path, fsync of path's directory. */
int blobs_replace(const char *path, const char *tmp_dir, const void *data,
                  size_t len, msc_err *err);

/* Reads a whole file of at most max_len bytes; *buf is malloc'ed. A missing
 * file is MSC_EINPUT with errno ENOENT kept in *missing (may be NULL). */
int blobs_read(const char *path, size_t max_len, unsigned char **buf,
               size_t *len, int *missing, msc_err *err);

int blobs_exists(const char *path);

/* st_mtim in nanoseconds: what a blob's verification is remembered by. */
long long blobs_mtime_ns(const struct stat *st);

typedef enum blob_state { BLOB_OK, BLOB_MISSING, BLOB_DAMAGED } blob_state;

/* Is the content-addressed file at path whole? Its size must be `size`
 * (when size >= 0); its SHA-256 must be digest, hashed only when its mtime
 * is not known_mtime_ns (the one recorded when it was last verified; 0:
 * never, so always hash), since rehashing a 100 MB mesh per request would
 * cost more than the request. *mtime_ns: the file's mtime, to record after
 * a hash that matched. why: what is wrong, for a damaged or missing file. */
blob_state blobs_verify(const char *path,
                        const unsigned char digest[MSC_SHA256_LEN],
                        long long size, long long known_mtime_ns,
                        long long *mtime_ns, char *why, size_t whylen);

/* Calls fn for every regular file of DATA/area (one shard level deep when
 * shard is set), in directory order; name is the file's name, path its
 * full path. A nonzero return from fn stops the walk and is returned.
 * Files whose names start with '.' are skipped. Cost: one readdir and one
 * stat per file. */
typedef int (*blobs_walk_fn)(void *ctx, const char *name, const char *path,
                             const struct stat *st);
int blobs_walk(const char *data_dir, const char *area, int shard,
               blobs_walk_fn fn, void *ctx);

#endif
