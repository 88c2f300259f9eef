/* A user's output path (file_output.h): standard output, in place for
 * devices and FIFOs, the atomic replace for regular files. */
#include "file_output.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_LINKS 40 /* as the kernel's own bound on a path's symlinks */

static msc_replace_step fail(msc_replace_err *e, msc_replace_step step,
                             int errnum)
{
    e->step = step;
    e->errnum = errnum;
    return step;
}

/* out = the name path finally refers to after following symbolic links
 * (the last one may dangle: then the name it points to). 0, or -1 with
 * errno set. */
static int follow_links(const char *path, char *out, size_t n)
{
    if (snprintf(out, n, "%s", path) >= (int)n) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (int hops = 0; hops < MAX_LINKS; hops++) {
        char to[PATH_MAX];
        ssize_t len = readlink(out, to, sizeof to - 1);
        if (len < 0)
            return errno == EINVAL || errno == ENOENT ? 0 : -1;
        to[len] = 0;
        char next[PATH_MAX];
        const char *slash = strrchr(out, '/');
        int w;
        if (to[0] == '/' || !slash)
            w = snprintf(next, sizeof next, "%s", to);
        else
            w = snprintf(next, sizeof next, "%.*s/%s",
                         (int)(slash - out), out, to);
        if (w >= (int)sizeof next || w >= (int)n) {
            errno = ENAMETOOLONG;
            return -1;
        }
        memcpy(out, next, (size_t)w + 1);
    }
    errno = ELOOP;
    return -1;
}

static msc_replace_step write_in_place(FILE *f, const char *name,
                                       msc_replace_fill_fn fill, void *ctx,
                                       msc_replace_err *e)
{
    snprintf(e->where, sizeof e->where, "%s", name);
    if (fill(f, ctx))
        return fail(e, MSC_REPLACE_FILL, errno);
    if (fflush(f))
        return fail(e, MSC_REPLACE_WRITE, errno);
    return MSC_REPLACE_OK;
}

msc_replace_step msc_write_output(const char *path, msc_replace_fill_fn fill,
                                  void *ctx, msc_replace_err *e)
{
    e->step = MSC_REPLACE_OK;
    e->errnum = 0;
    e->where[0] = 0;
    if (!strcmp(path, "-"))
        return write_in_place(stdout, "standard output", fill, ctx, e);
    char name[PATH_MAX];
    if (follow_links(path, name, sizeof name)) {
        snprintf(e->where, sizeof e->where, "%s", path);
        return fail(e, MSC_REPLACE_NAME, errno);
    }
    struct stat st;
    int exists = stat(name, &st) == 0;
    if (!exists && errno != ENOENT) {
        snprintf(e->where, sizeof e->where, "%s", name);
        return fail(e, MSC_REPLACE_WRITE, errno);
    }
    if (exists && !S_ISREG(st.st_mode)) {
        /* no O_CREAT, no O_TRUNC: it is there and is not ours to reshape */
        int fd = open(name, O_WRONLY | O_CLOEXEC | O_NOCTTY);
        FILE *f = fd < 0 ? NULL : fdopen(fd, "w");
        if (!f) {
            int saved = errno;
            if (fd >= 0)
                close(fd);
            snprintf(e->where, sizeof e->where, "%s", name);
            return fail(e, MSC_REPLACE_WRITE, saved);
        }
        msc_replace_step step = write_in_place(f, name, fill, ctx, e);
        if (fclose(f) && !step)
            return fail(e, MSC_REPLACE_WRITE, errno);
        return step;
    }
    msc_replace_step step = msc_replace_file(name, NULL, 0666, fill, ctx, e);
    if (step == MSC_REPLACE_FILL || step == MSC_REPLACE_WRITE ||
        step == MSC_REPLACE_NAME)
        snprintf(e->where, sizeof e->where, "%s", name); /* not the temporary */
    return step;
}
