/* The whole-file reader of both ends (file_read.h): sized by fstat for a
 * regular file, grown by doubling for a stream. */
#include "file_read.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

/* Reads up to want bytes at b; returns the count, or -1 with errno set.
 * Fewer than want only at the end of the file. */
static ssize_t read_upto(int fd, uint8_t *b, size_t want)
{
    size_t got = 0;
    while (got < want) {
        ssize_t r = read(fd, b + got, want - got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0)
            return -1;
        if (r == 0)
            break;
        got += (size_t)r;
    }
    return (ssize_t)got;
}

/* A regular file of n bytes (its fstat size). */
static msc_read_status read_sized(int fd, size_t n, uint8_t **buf, size_t *len)
{
    uint8_t *b = malloc(n + 1);
    if (!b) {
        *len = n;
        return MSC_READ_NOMEM;
    }
    ssize_t got = read_upto(fd, b, n);
    if (got < 0 || (size_t)got != n) {
        int saved = errno;
        free(b);
        errno = saved;
        return got < 0 ? MSC_READ_IO : MSC_READ_SHRANK;
    }
    b[n] = 0;
    *buf = b;
    *len = n;
    return MSC_READ_OK;
}

/* A pipe or device: its length is known only at its end. */
static msc_read_status read_stream(int fd, size_t max_len, uint8_t **buf,
                                   size_t *len)
{
    size_t cap = 0, n = 0;
    uint8_t *b = NULL;
    for (;;) {
        if (n + 1 >= cap) {
            size_t want = cap ? 2 * cap : 65536;
            uint8_t *t = realloc(b, want);
            if (!t) {
                free(b);
                *len = n;
                return MSC_READ_NOMEM;
            }
            b = t;
            cap = want;
        }
        size_t room = cap - 1 - n; /* one byte kept for the NUL */
        ssize_t got = read_upto(fd, b + n, room);
        if (got < 0) {
            int saved = errno;
            free(b);
            errno = saved;
            return MSC_READ_IO;
        }
        n += (size_t)got;
        if (n > max_len) {
            free(b);
            *len = n;
            return MSC_READ_TOO_LARGE;
        }
        if ((size_t)got < room)
            break; /* read_upto stops short only at the end */
    }
    b[n] = 0;
    *buf = b;
    *len = n;
    return MSC_READ_OK;
}

msc_read_status msc_read_file(const char *path, size_t max_len, int flags,
                              uint8_t **buf, size_t *len)
{
    *buf = NULL;
    *len = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return MSC_READ_OPEN;
    struct stat st;
    msc_read_status rc;
    if (fstat(fd, &st))
        rc = MSC_READ_OPEN;
    else if (!S_ISREG(st.st_mode))
        rc = flags & MSC_READ_STREAMS ? read_stream(fd, max_len, buf, len)
                                      : MSC_READ_NOT_REGULAR;
    else if ((unsigned long long)st.st_size > max_len) {
        *len = (size_t)st.st_size;
        rc = MSC_READ_TOO_LARGE;
    } else
        rc = read_sized(fd, (size_t)st.st_size, buf, len);
    int saved = errno;
    close(fd);
    errno = saved;
    return rc;
}
