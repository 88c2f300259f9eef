/* The stage-1 profile cache (read-through: cache_obtain computes a miss). */
#include "datadir/cache.h"

#include <dirent.h>
#include <limits.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "datadir/blobs.h"
#include "daemon/log.h"

/* A profile image is n_samples^2 doubles plus small arrays; MSC_MAX_SAMPLES
 * bounds it well below this (fields are never cached). */
#define MAX_PROFILE_BYTES ((size_t)256 << 20)
#define MAX_MESH_BYTES ((size_t)4 << 30)

struct cache {
    char data_dir[PATH_MAX];
    atomic_uint_fast64_t hits, misses;
};

int cache_open(const char *data_dir, cache **out, msc_err *err)
{
    cache *c = calloc(1, sizeof *c);
    if (!c)
        return msc_fail(err, MSC_ENOMEM, "no memory for the cache");
    snprintf(c->data_dir, sizeof c->data_dir, "%s", data_dir);
    *out = c;
    return MSC_OK;
}

void cache_close(cache *c)
{
    free(c);
}

void cache_profile_name(const char *sha256, int n_ext, int n_samples,
                        int geodesic, char *out, size_t n)
{
    snprintf(out, n, "%s-n%d-s%d-%s-v%d.prof", sha256, n_ext, n_samples,
             msc_geodesic_name((msc_geodesic_method)geodesic),
             MSC_ALGO_VERSION);
}

static int profile_path(const cache *c, const char *sha256,
                        const msc_profile_params *p, char *out, size_t n,
                        msc_err *err)
{
    char key[CACHE_PROFILE_NAME_MAX];
    cache_profile_name(sha256, p->n_ext, p->n_samples, p->geodesic, key,
                       sizeof key);
    return blobs_path(c->data_dir, "profiles", key, 1, out, n, err);
}

int cache_verify_file(const char *name, const char *path, int *stale,
                      msc_err *err)
{
    *stale = 0;
    char sha[MSC_SHA256_HEX_LEN + 1], want[CACHE_PROFILE_NAME_MAX];
    unsigned char digest[MSC_SHA256_LEN];
    snprintf(sha, sizeof sha, "%s", name);
    if (strlen(name) <= MSC_SHA256_HEX_LEN || name[MSC_SHA256_HEX_LEN] != '-' ||
        msc_sha256_unhex(sha, digest))
        return msc_fail(err, MSC_EINPUT, "not a profile file name");
    char tail[32];
    snprintf(tail, sizeof tail, "-v%d.prof", MSC_ALGO_VERSION);
    size_t nl = strlen(name), tl = strlen(tail);
    if (nl < tl || strcmp(name + nl - tl, tail)) {
        *stale = 1; /* an older algorithm's: never read, only collected */
        return MSC_OK;
    }
    unsigned char *buf;
    size_t len;
    int rc = blobs_read(path, MAX_PROFILE_BYTES, &buf, &len, NULL, err);
    if (rc)
        return rc;
    msc_profile prof;
    rc = msc_profile_deserialize(buf, len, &prof, err);
    free(buf);
    if (rc)
        return rc;
    cache_profile_name(sha, prof.n_ext, prof.n_samples, prof.geodesic, want,
                       sizeof want);
    msc_profile_free(&prof);
    if (strcmp(want, name))
        return msc_fail(err, MSC_EINPUT, "holds the profile %s, not the one "
                        "its name says", want);
    return MSC_OK;
}

int cache_get(cache *c, const char *job, const char *sha256,
              const msc_profile_params *p, msc_profile *out)
{
    char path[PATH_MAX];
    unsigned char *buf;
    size_t len;
    int missing;
    msc_err err;
    memset(out, 0, sizeof *out);
    if (profile_path(c, sha256, p, path, sizeof path, &err) ||
        blobs_read(path, MAX_PROFILE_BYTES, &buf, &len, &missing, &err)) {
        c->misses++;
        return 0;
    }
    int rc = msc_profile_deserialize(buf, len, out, &err);
    free(buf);
    if (!rc && (out->n_ext != p->n_ext || out->n_samples != p->n_samples ||
                out->geodesic != p->geodesic))
        rc = msc_fail(&err, MSC_EINPUT, "made for other parameters");
    if (rc) {
        msc_profile_free(out);
        memset(out, 0, sizeof *out);
        mscd_log(job, "cache: dropping unusable profile %s: %s", path,
                 err.msg);
        unlink(path);
        c->misses++;
        return 0;
    }
    c->hits++;
    return 1;
}

int cache_put(cache *c, const char *sha256, const msc_profile_params *p,
              const msc_profile *prof, msc_err *err)
{
    char path[PATH_MAX];
    unsigned char *buf;
    size_t len;
    msc_profile bare = *prof; /* fields are kept apart (fields.h) */
    bare.fields = NULL;
    int rc = profile_path(c, sha256, p, path, sizeof path, err);
    if (rc || (rc = msc_profile_serialize(&bare, &buf, &len, err)))
        return rc;
    rc = blobs_write(c->data_dir, path, buf, len, err);
    free(buf);
    return rc;
}

int cache_load_mesh(cache *c, const char *sha256, msc_format fmt,
                    int max_vertices, msc_mesh *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    char path[PATH_MAX];
    unsigned char *buf;
    size_t len;
    int missing = 0;
    int rc = blobs_path(c->data_dir, "blobs", sha256, 1, path, sizeof path,
                        err);
    if (!rc)
        rc = blobs_read(path, MAX_MESH_BYTES, &buf, &len, &missing, err);
    if (rc && missing)
        return msc_fail(err, MSC_EINTERNAL, "the stored copy of mesh %s is "
                        "missing (%s); submit the collection again to upload "
                        "it anew", sha256, path);
    if (rc)
        return rc;
    /* Blobs are written atomically, but disks rot: a blob that no longer
     * matches its name is removed, so that the next submit uploads it
     * again, and never computed on. */
    unsigned char digest[MSC_SHA256_LEN];
    char hex[MSC_SHA256_HEX_LEN + 1];
    msc_sha256_buf(buf, len, digest);
    msc_sha256_hex(digest, hex);
    if (strcmp(hex, sha256)) {
        free(buf);
        unlink(path);
        return msc_fail(err, MSC_EINTERNAL, "the stored copy of mesh %.12s "
                        "was damaged on disk and has been removed; submit "
                        "the collection again to upload it anew", sha256);
    }
    msc_read_options opt = {.max_vertices = max_vertices};
    rc = msc_mesh_read(buf, len, fmt, &opt, out, err);
    free(buf);
    return rc;
}

static int compute(cache *c, const char *sha256, msc_format fmt,
                   int max_vertices, const msc_profile_params *p,
                   msc_profile *out, msc_err *err)
{
    msc_mesh m;
    int rc = cache_load_mesh(c, sha256, fmt, max_vertices, &m, err);
    if (!rc)
        rc = msc_profile_compute(&m, p, out, err);
    msc_mesh_free(&m);
    return rc;
}

int cache_obtain(cache *c, const char *job, const char *sha256,
                 msc_format fmt, int max_vertices,
                 const msc_profile_params *p, msc_profile *out, int *hit,
                 msc_err *err)
{
    *hit = cache_get(c, job, sha256, p, out);
    if (*hit)
        return MSC_OK;
    int rc = compute(c, sha256, fmt, max_vertices, p, out, err);
    if (rc)
        return rc;
    msc_err perr;
    if (cache_put(c, sha256, p, out, &perr))
        mscd_log(job, "cache: cannot store profile of %.12s: %s (the job "
                 "goes on; it will be recomputed next time)", sha256,
                 perr.msg);
    return MSC_OK;
}

static unsigned count_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    unsigned n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += e->d_name[0] != '.';
    closedir(d);
    return n;
}

void cache_stats(cache *c, uint64_t *hits, uint64_t *misses, unsigned *files)
{
    *hits = c->hits;
    *misses = c->misses;
    *files = 0;
    char dir[PATH_MAX + 16];
    snprintf(dir, sizeof dir, "%s/profiles", c->data_dir);
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char sub[PATH_MAX + 300];
        snprintf(sub, sizeof sub, "%s/%s", dir, e->d_name);
        *files += count_files(sub);
    }
    closedir(d);
}
