/* The atomic replace of both ends (file_replace.h): temporary, write, fsync,
 * rename, fsync of the directory. */
#include "file_replace.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static msc_replace_step fail(msc_replace_err *e, msc_replace_step step,
                             int errnum)
{
    e->step = step;
    e->errnum = errnum;
    return step;
}

int msc_fsync_dir(const char *dir)
{
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    int rc = fsync(fd);
    int saved = errno;
    close(fd);
    errno = saved;
    return rc;
}

msc_replace_step msc_replace_file(const char *path, const char *tmp_dir,
                                  mode_t mode, msc_replace_fill_fn fill,
                                  void *ctx, msc_replace_err *e)
{
    e->step = MSC_REPLACE_OK;
    e->errnum = 0;
    e->where[0] = 0;
    char dir[sizeof e->where];
    if (snprintf(dir, sizeof dir, "%s", path) >= (int)sizeof dir)
        return fail(e, MSC_REPLACE_NAME, ENAMETOOLONG);
    char *slash = strrchr(dir, '/');
    const char *base = slash ? path + (slash - dir) + 1 : path;
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == dir)
        dir[1] = 0; /* "/f" is in "/" */
    else
        *slash = 0;
    /* Named after the file, so a temporary a crash leaves says what it was. */
    char *tmp = e->where;
    if (snprintf(tmp, sizeof e->where, "%s/%s.tmp.XXXXXX",
                 tmp_dir ? tmp_dir : dir, base) >= (int)sizeof e->where)
        return fail(e, MSC_REPLACE_NAME, ENAMETOOLONG);
    int fd = mkostemp(tmp, O_CLOEXEC);
    if (fd < 0)
        return fail(e, MSC_REPLACE_TEMP, errno);
    if (mode) {
        mode_t mask = umask(0);
        umask(mask);
        fchmod(fd, mode & ~mask);
    }
    FILE *f = fdopen(fd, "w");
    msc_replace_step step = MSC_REPLACE_OK;
    int errnum = 0;
    if (!f) {
        step = MSC_REPLACE_WRITE;
        errnum = errno;
        close(fd);
    } else {
        if (fill(f, ctx)) {
            step = MSC_REPLACE_FILL;
            errnum = errno;
        } else if (fflush(f) || fsync(fd)) {
            step = MSC_REPLACE_WRITE;
            errnum = errno;
        }
        if (fclose(f) && !step) {
            step = MSC_REPLACE_WRITE;
            errnum = errno;
        }
    }
    if (!step && rename(tmp, path)) {
        step = MSC_REPLACE_WRITE;
        errnum = errno;
    }
    if (step) {
        unlink(tmp);
        return fail(e, step, errnum);
    }
    if (msc_fsync_dir(dir)) {
        int saved = errno;
        snprintf(e->where, sizeof e->where, "%s", dir);
        return fail(e, MSC_REPLACE_SYNC_DIR, saved);
    }
    return MSC_REPLACE_OK;
}

typedef struct buf_fill {
    const void *data;
    size_t len;
} buf_fill;

static int write_buf(FILE *f, void *ctx)
{
    const buf_fill *b = ctx;
    return fwrite(b->data, 1, b->len, f) != b->len;
}

msc_replace_step msc_replace_buf(const char *path, const char *tmp_dir,
                                 mode_t mode, const void *data, size_t len,
                                 msc_replace_err *e)
{
    buf_fill b = {data, len};
    msc_replace_step step = msc_replace_file(path, tmp_dir, mode, write_buf,
                                             &b, e);
    /* fwrite failing is a write failure, not a caller's reason */
    if (step == MSC_REPLACE_FILL)
        e->step = step = MSC_REPLACE_WRITE;
    return step;
}
