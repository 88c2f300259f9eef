/* Kept per-mesh arrays: their frame and in-flight claims (kept.h). */
#include "datadir/kept.h"

#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "datadir/blobs.h"
#include "daemon/log.h"

/* Names being computed: a second request for one waits for the first. */
#define IN_FLIGHT_MAX 16
static pthread_mutex_t flight_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t flight_cv = PTHREAD_COND_INITIALIZER;
static char in_flight[IN_FLIGHT_MAX][KEPT_NAME_MAX];

static int flight_find(const char *name)
{
    for (int i = 0; i < IN_FLIGHT_MAX; i++)
        if (!strcmp(in_flight[i], name))
            return i;
    return -1;
}

/* Waits while name is being computed elsewhere, then claims it; returns
 * the slot, or -1 when every slot is taken (compute without a claim). */
static int flight_claim(const char *name)
{
    pthread_mutex_lock(&flight_mu);
    while (flight_find(name) >= 0)
        pthread_cond_wait(&flight_cv, &flight_mu);
    int slot = flight_find("");
    if (slot >= 0)
        snprintf(in_flight[slot], sizeof in_flight[slot], "%s", name);
    pthread_mutex_unlock(&flight_mu);
    return slot;
}

static void flight_release(int slot)
{
    if (slot < 0)
        return;
    pthread_mutex_lock(&flight_mu);
    in_flight[slot][0] = 0;
    pthread_cond_broadcast(&flight_cv);
    pthread_mutex_unlock(&flight_mu);
}

int kept_frame_ok(const unsigned char *buf, size_t len, const char *magic)
{
    unsigned char digest[MSC_SHA256_LEN];
    if (len < KEPT_FRAME || memcmp(buf, magic, KEPT_MAGIC_LEN))
        return 0;
    msc_sha256_buf(buf, len - MSC_SHA256_LEN, digest);
    return !memcmp(digest, buf + len - MSC_SHA256_LEN, MSC_SHA256_LEN);
}

/* The kept file, if it is whole and holds the array ctx asks for. */
static int read_kept(const char *path, const kept_ops *ops, void *ctx)
{
    unsigned char *buf;
    size_t len, want = KEPT_FRAME + ops->body_len(ctx);
    msc_err err;
    if (blobs_read(path, want, &buf, &len, NULL, &err))
        return 0;
    int ok = len == want && kept_frame_ok(buf, len, ops->magic) &&
             ops->load(ctx, buf + KEPT_MAGIC_LEN);
    free(buf);
    return ok;
}

int kept_write_frame(const char *data_dir, const char *path,
                     const char *magic, unsigned char *buf, size_t len,
                     msc_err *err)
{
    memcpy(buf, magic, KEPT_MAGIC_LEN);
    msc_sha256_buf(buf, len - MSC_SHA256_LEN, buf + len - MSC_SHA256_LEN);
    return blobs_write(data_dir, path, buf, len, err);
}

static int write_kept(const char *data_dir, const char *path,
                      const kept_ops *ops, const void *ctx, msc_err *err)
{
    size_t len = KEPT_FRAME + ops->body_len(ctx);
    unsigned char *buf = malloc(len);
    if (!buf)
        return msc_fail(err, MSC_ENOMEM, "no memory for a %zu-byte file",
                        len);
    ops->store(ctx, buf + KEPT_MAGIC_LEN);
    int rc = kept_write_frame(data_dir, path, ops->magic, buf, len, err);
    free(buf);
    return rc;
}

int kept_get(const char *data_dir, const char *area, const char *name,
             const kept_ops *ops, void *ctx, msc_err *err)
{
    char path[PATH_MAX];
    int rc = blobs_path(data_dir, area, name, 1, path, sizeof path, err);
    if (rc)
        return rc;
    if (read_kept(path, ops, ctx))
        return MSC_OK;
    int slot = flight_claim(name);
    if (read_kept(path, ops, ctx)) { /* computed while we waited */
        flight_release(slot);
        return MSC_OK;
    }
    double t0 = mscd_mono();
    rc = ops->compute(ctx, err);
    if (!rc) {
        char what[160];
        msc_err werr;
        ops->describe(ctx, what, sizeof what);
        mscd_log(NULL, "%s computed in %.2f s", what, mscd_mono() - t0);
        if (write_kept(data_dir, path, ops, ctx, &werr))
            mscd_log(NULL, "%s/%s not kept: %s", area, name, werr.msg);
    }
    flight_release(slot);
    return rc;
}

int kept_put(const char *data_dir, const char *area, const char *name,
             const kept_ops *ops, const void *ctx, msc_err *err)
{
    char path[PATH_MAX];
    if (kept_present(data_dir, area, name, ops->body_len(ctx)))
        return MSC_OK;
    int rc = blobs_path(data_dir, area, name, 1, path, sizeof path, err);
    return rc ? rc : write_kept(data_dir, path, ops, ctx, err);
}

int kept_present(const char *data_dir, const char *area, const char *name,
                 size_t body_len)
{
    char path[PATH_MAX];
    struct stat st;
    msc_err err;
    return !blobs_path(data_dir, area, name, 1, path, sizeof path, &err) &&
           stat(path, &st) == 0 &&
           (size_t)st.st_size == KEPT_FRAME + body_len;
}

int kept_read_file(const char *path, const char *magic, const char *what,
                   unsigned char **buf, size_t *body_len, msc_err *err)
{
    size_t len;
    int rc = blobs_read(path, (size_t)1 << 34, buf, &len, NULL, err);
    if (rc)
        return rc;
    if (len < KEPT_FRAME || memcmp(*buf, magic, KEPT_MAGIC_LEN))
        rc = msc_fail(err, MSC_EINPUT, "not a %s file (%zu bytes, no %.8s "
                      "header)", what, len, magic);
    else if (!kept_frame_ok(*buf, len, magic))
        rc = msc_fail(err, MSC_EINPUT, "%s digest mismatch (the file is "
                      "damaged)", what);
    if (rc) {
        free(*buf);
        *buf = NULL;
        return rc;
    }
    *body_len = len - KEPT_FRAME;
    return MSC_OK;
}
