/* Content-addressed files under the data directory: their names, the
 * areas, the lock, verification and walks. The atomic write and the
 * whole-file read are common/file_replace.c and common/file_read.c, shared
 * with msc-client; here they get the data directory's rules and mscd's
 * messages. */
#include "datadir/blobs.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "file_read.h"
#include "file_replace.h"

static const char *const AREAS[] = {"blobs", "profiles", "results",
                                    "vertexmaps", "spectra", "fields",
                                    "graphs", "tmp"};

static int mkdir_p(const char *path, msc_err *err)
{
    char tmp[PATH_MAX];
    if (snprintf(tmp, sizeof tmp, "%s", path) >= (int)sizeof tmp)
        return msc_fail(err, MSC_EINPUT, "path too long: %s", path);
    for (char *p = tmp + 1; ; p++) {
        if (*p == '/' || *p == 0) {
            char c = *p;
            *p = 0;
            if (mkdir(tmp, 0700) && errno != EEXIST)
                return msc_fail(err, MSC_EINPUT, "cannot create directory "
                                "%s: %s", tmp, strerror(errno));
            *p = c;
            if (!c)
                break;
        }
    }
    return MSC_OK;
}

static int lock_dir(const char *data_dir, int *fd, msc_err *err)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/lock", data_dir);
    *fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (*fd < 0)
        return msc_fail(err, MSC_EINPUT, "cannot open %s: %s", path,
                        strerror(errno));
    if (flock(*fd, LOCK_EX | LOCK_NB)) {
        close(*fd);
        *fd = -1;
        return msc_fail(err, MSC_EINPUT, "%s is in use by another mscd; "
                        "stop it or give another --data-dir", data_dir);
    }
    return MSC_OK;
}

int blobs_lock(const char *data_dir, int *lock_fd, msc_err *err)
{
    struct stat st;
    *lock_fd = -1;
    if (stat(data_dir, &st) || !S_ISDIR(st.st_mode))
        return msc_fail(err, MSC_EINPUT, "%s is not a directory", data_dir);
    return lock_dir(data_dir, lock_fd, err);
}

/* Creates the areas and empties DATA/tmp of temporaries older than
 * min_age seconds (0: all). */
static int init_areas(const char *data_dir, double min_age, msc_err *err)
{
    char path[PATH_MAX];
    int rc = MSC_OK;
    for (size_t i = 0; !rc && i < sizeof AREAS / sizeof *AREAS; i++) {
        snprintf(path, sizeof path, "%s/%s", data_dir, AREAS[i]);
        rc = mkdir_p(path, err);
    }
    if (rc)
        return rc;
    snprintf(path, sizeof path, "%s/tmp", data_dir);
    DIR *d = opendir(path);
    if (!d)
        return msc_fail(err, MSC_EINPUT, "cannot read %s: %s", path,
                        strerror(errno));
    time_t now = time(NULL);
    struct dirent *e;
    struct stat st;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.' &&
            (min_age <= 0 ||
             (!fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) &&
              difftime(now, st.st_mtime) > min_age)))
            unlinkat(dirfd(d), e->d_name, 0);
    closedir(d);
    return MSC_OK;
}

int blobs_init(const char *data_dir, int *lock_fd, msc_err *err)
{
    *lock_fd = -1;
    int rc = mkdir_p(data_dir, err);
    if (!rc)
        rc = lock_dir(data_dir, lock_fd, err);
    if (!rc)
        rc = init_areas(data_dir, 0, err);
    if (rc) {
        if (*lock_fd >= 0)
            close(*lock_fd);
        *lock_fd = -1;
    }
    return rc;
}

int blobs_init_shared(const char *data_dir, msc_err *err)
{
    int rc = mkdir_p(data_dir, err);
    return rc ? rc : init_areas(data_dir, 86400, err);
}

static int name_ok(const char *name)
{
    size_t n = strlen(name);
    if (n < 1 || n > 200 || name[0] == '.')
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = name[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
              (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-'))
            return 0;
    }
    return 1;
}

int blobs_path(const char *data_dir, const char *area, const char *name,
               int shard, char *out, size_t outlen, msc_err *err)
{
    if (!name_ok(name) || (shard && strlen(name) < 3))
        return msc_fail(err, MSC_EINTERNAL, "refusing file name '%s' in %s",
                        name, area);
    int n = shard ? snprintf(out, outlen, "%s/%s/%.2s/%s", data_dir, area,
                             name, name)
                  : snprintf(out, outlen, "%s/%s/%s", data_dir, area, name);
    if (n < 0 || (size_t)n >= outlen)
        return msc_fail(err, MSC_EINPUT, "path too long under %s", data_dir);
    return MSC_OK;
}

int blobs_replace(const char *path, const char *tmp_dir, const void *data,
                  size_t len, msc_err *err)
{
    /* mode 0: the data directory's files stay 0600, and the umask is not
     * read (that would race with the other threads' file creation). */
    msc_replace_err e;
    switch (msc_replace_buf(path, tmp_dir, 0, data, len, &e)) {
    case MSC_REPLACE_OK:
        return MSC_OK;
    case MSC_REPLACE_NAME:
        return msc_fail(err, MSC_EINPUT, "path too long: %s", path);
    case MSC_REPLACE_TEMP:
        return msc_fail(err, MSC_EINTERNAL, "cannot create a temporary file "
                        "%s: %s", e.where, strerror(e.errnum));
    case MSC_REPLACE_SYNC_DIR:
        return msc_fail(err, MSC_EINTERNAL, "cannot sync directory %s: %s",
                        e.where, strerror(e.errnum));
    default:
        return msc_fail(err, MSC_EINTERNAL, "cannot write %s: %s", path,
                        strerror(e.errnum));
    }
}

int blobs_write(const char *data_dir, const char *path, const void *data,
                size_t len, msc_err *err)
{
    size_t dl = strlen(data_dir);
    if (strncmp(path, data_dir, dl) || path[dl] != '/' ||
        strstr(path + dl, "/."))
        return msc_fail(err, MSC_EINTERNAL, "refusing to write %s outside "
                        "the data directory %s", path, data_dir);
    char dir[PATH_MAX], tmp_dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    *strrchr(dir, '/') = 0;
    if (mkdir(dir, 0700) == 0) {
        /* A new shard directory must itself survive a power cut. */
        char parent[PATH_MAX];
        snprintf(parent, sizeof parent, "%s", dir);
        *strrchr(parent, '/') = 0;
        msc_fsync_dir(parent);
    } else if (errno != EEXIST) {
        return msc_fail(err, MSC_EINTERNAL, "cannot create %s: %s", dir,
                        strerror(errno));
    }
    if (snprintf(tmp_dir, sizeof tmp_dir, "%s/tmp", data_dir) >=
        (int)sizeof tmp_dir)
        return msc_fail(err, MSC_EINPUT, "path too long under %s", data_dir);
    return blobs_replace(path, tmp_dir, data, len, err);
}

int blobs_read(const char *path, size_t max_len, unsigned char **buf,
               size_t *len, int *missing, msc_err *err)
{
    if (missing)
        *missing = 0;
    switch (msc_read_file(path, max_len, 0, buf, len)) {
    case MSC_READ_OK:
        return MSC_OK;
    case MSC_READ_OPEN:
        if (missing)
            *missing = errno == ENOENT;
        return msc_fail(err, MSC_EINPUT, "cannot open %s: %s", path,
                        strerror(errno));
    case MSC_READ_NOT_REGULAR:
    case MSC_READ_TOO_LARGE:
        *len = 0;
        return msc_fail(err, MSC_EINPUT, "%s is not a regular file of at "
                        "most %zu bytes", path, max_len);
    case MSC_READ_NOMEM: {
        size_t n = *len;
        *len = 0;
        return msc_fail(err, MSC_ENOMEM, "no memory to read %s (%zu bytes)",
                        path, n);
    }
    default:
        return msc_fail(err, MSC_EINPUT, "short read of %s", path);
    }
}

int blobs_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int blobs_result_path(const char *data_dir, const char *job, char *out,
                      size_t outlen, msc_err *err)
{
    /* blobs_path refuses a name over 200 characters */
    char file[216];
    if (snprintf(file, sizeof file, "%s.pb", job) >= (int)sizeof file)
        return msc_fail(err, MSC_EINPUT, "job id '%.32s...' is too long for "
                        "a file name", job);
    return blobs_path(data_dir, "results", file, 0, out, outlen, err);
}

long long blobs_mtime_ns(const struct stat *st)
{
    return (long long)st->st_mtim.tv_sec * 1000000000LL + st->st_mtim.tv_nsec;
}

blob_state blobs_verify(const char *path,
                        const unsigned char digest[MSC_SHA256_LEN],
                        long long size, long long known_mtime_ns,
                        long long *mtime_ns, char *why, size_t whylen)
{
    struct stat st;
    *mtime_ns = 0;
    snprintf(why, whylen, "ok");
    if (stat(path, &st)) {
        snprintf(why, whylen, "%s", errno == ENOENT ? "the file is missing"
                                                    : strerror(errno));
        return BLOB_MISSING;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(why, whylen, "not a regular file");
        return BLOB_DAMAGED;
    }
    if (size >= 0 && (long long)st.st_size != size) {
        snprintf(why, whylen, "%lld bytes on disk, %lld when stored",
                 (long long)st.st_size, size);
        return BLOB_DAMAGED;
    }
    *mtime_ns = blobs_mtime_ns(&st);
    if (known_mtime_ns && *mtime_ns == known_mtime_ns)
        return BLOB_OK;
    unsigned char got[MSC_SHA256_LEN];
    if (msc_sha256_file(path, got, NULL)) {
        int missing = errno == ENOENT;
        snprintf(why, whylen, "cannot read %s: %s", path, strerror(errno));
        return missing ? BLOB_MISSING : BLOB_DAMAGED;
    }
    if (memcmp(got, digest, MSC_SHA256_LEN)) {
        char hex[MSC_SHA256_HEX_LEN + 1];
        msc_sha256_hex(got, hex);
        snprintf(why, whylen, "its bytes hash to %.16s..., not to its name",
                 hex);
        return BLOB_DAMAGED;
    }
    return BLOB_OK;
}

/* One directory of blobs_walk: dir is DATA/area or one of its shards. */
static int walk_dir(const char *dir, int depth, blobs_walk_fn fn, void *ctx)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0; /* an area not made yet holds nothing */
    struct dirent *e;
    int rc = 0;
    while (!rc && (e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char path[PATH_MAX];
        struct stat st;
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >=
                (int)sizeof path ||
            lstat(path, &st))
            continue;
        if (depth > 0 && S_ISDIR(st.st_mode))
            rc = walk_dir(path, depth - 1, fn, ctx);
        else if (S_ISREG(st.st_mode))
            rc = fn(ctx, e->d_name, path, &st);
    }
    closedir(d);
    return rc;
}

int blobs_walk(const char *data_dir, const char *area, int shard,
               blobs_walk_fn fn, void *ctx)
{
    char dir[PATH_MAX];
    if (snprintf(dir, sizeof dir, "%s/%s", data_dir, area) >= (int)sizeof dir)
        return 0;
    return walk_dir(dir, shard ? 1 : 0, fn, ctx);
}
