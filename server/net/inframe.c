/* Frame reading with deadlines. Each wait for bytes is bounded by what is
 * left of the frame's whole deadline (not a fresh timeout per read), so a
 * peer trickling one byte every few seconds is cut off as surely as a
 * silent one. Frames over memory_max, or any frame while the memory budget
 * is spent, go to an unlinked file in the spool directory as they arrive:
 * a stalled 250 MiB upload then costs disk, not resident memory, and is
 * read back (drawing on the budget, waiting for it if need be) only once
 * it is whole. */
#include "net/inframe.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "daemon/log.h"

#define SPOOL_CHUNK 65536 /* bytes moved from the socket to the file at once */

/* Reads 1..n bytes before deadline. Returns the count, 0 at EOF, -1 on an
 * error, -2 when the deadline passed. */
static ssize_t read_some(int fd, uint8_t *p, size_t n, double deadline)
{
    for (;;) {
        double left = deadline - mscd_mono();
        if (left <= 0)
            return -2;
        int ms = left > 1e6 ? 1000000000 : (int)(left * 1000.0) + 1;
        struct pollfd pfd = {.fd = fd, .events = POLLIN};
        int pr = poll(&pfd, 1, ms);
        if (pr < 0 && errno != EINTR)
            return -1;
        if (pr <= 0)
            continue; /* EINTR or timeout: the loop checks the deadline */
        ssize_t r = read(fd, p, n);
        if (r < 0 && (errno == EINTR || errno == EAGAIN))
            continue;
        return r;
    }
}

/* Fills n bytes. eof_status is what a close before the first byte means. */
static int read_full(int fd, uint8_t *p, size_t n, double deadline,
                     int eof_status, int late_status)
{
    for (size_t got = 0; got < n;) {
        ssize_t r = read_some(fd, p + got, n - got, deadline);
        if (r == -2)
            return late_status;
        if (r < 0)
            return INFRAME_IO;
        if (r == 0)
            return got == 0 ? eof_status : INFRAME_IO;
        got += (size_t)r;
    }
    return INFRAME_OK;
}

static int write_all(int fd, const uint8_t *p, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static int pread_all(int fd, uint8_t *p, size_t n)
{
    for (size_t got = 0; got < n;) {
        ssize_t r = pread(fd, p + got, n - got, (off_t)got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            return -1;
        got += (size_t)r;
    }
    return 0;
}

/* An anonymous file in dir: unlinked at once, so nothing is left behind
 * whatever happens to the connection or the daemon. */
static int spool_open(const char *dir)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/spool.XXXXXX", dir) >=
        (int)sizeof path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    int fd = mkostemp(path, O_CLOEXEC);
    if (fd >= 0)
        unlink(path);
    return fd;
}

/* The body of n bytes through a spool file; the budget share is taken once
 * it is whole. */
static int read_spooled(int fd, const inframe_rules *r, uint32_t n,
                        double deadline, inframe *f)
{
    int sfd = spool_open(r->spool_dir);
    if (sfd < 0) {
        f->spool_errno = errno;
        return INFRAME_SPOOL;
    }
    uint8_t chunk[SPOOL_CHUNK];
    int rc = INFRAME_OK;
    for (uint32_t got = 0; !rc && got < n;) {
        size_t want = n - got < sizeof chunk ? n - got : sizeof chunk;
        ssize_t k = read_some(fd, chunk, want, deadline);
        if (k == -2)
            rc = INFRAME_LATE;
        else if (k <= 0)
            rc = INFRAME_IO;
        else if (write_all(sfd, chunk, (size_t)k)) {
            f->spool_errno = errno;
            rc = INFRAME_SPOOL;
        } else
            got += (uint32_t)k;
    }
    size_t need = 2 * (size_t)n;
    if (!rc && r->bud && budget_wait(r->bud, need))
        rc = INFRAME_CLOSED;
    if (!rc) {
        f->held = r->bud ? need : 0;
        f->buf = malloc(n ? n : 1);
        if (!f->buf)
            rc = INFRAME_NOMEM;
        else if (pread_all(sfd, f->buf, n)) {
            f->spool_errno = errno;
            rc = INFRAME_SPOOL;
        }
    }
    close(sfd);
    return rc;
}

int inframe_read(int fd, const inframe_rules *r, inframe *f)
{
    memset(f, 0, sizeof *f);
    uint8_t hdr[4];
    double by = fmin(r->first_byte_by, r->cap);
    int rc = read_full(fd, hdr, 1, by, INFRAME_EOF,
                       by < r->first_byte_by ? INFRAME_LATE : INFRAME_IDLE);
    if (rc)
        return rc;
    double t0 = mscd_mono();
    rc = read_full(fd, hdr + 1, 3, fmin(t0 + r->base_s, r->cap), INFRAME_IO,
                   INFRAME_LATE);
    if (rc)
        return rc;
    uint32_t n = (uint32_t)hdr[0] << 24 | (uint32_t)hdr[1] << 16 |
                 (uint32_t)hdr[2] << 8 | hdr[3];
    f->len = n;
    if (n > r->max_len)
        return INFRAME_TOO_LARGE;
    double deadline = fmin(t0 + r->base_s + (double)n / r->min_rate, r->cap);
    size_t need = r->bud ? 2 * (size_t)n : 0;
    if (n > r->memory_max || (r->bud && !budget_try(r->bud, need))) {
        f->spooled = 1;
        rc = read_spooled(fd, r, n, deadline, f);
    } else {
        f->held = need;
        f->buf = malloc(n ? n : 1);
        rc = f->buf ? read_full(fd, f->buf, n, deadline, INFRAME_IO,
                                INFRAME_LATE)
                    : INFRAME_NOMEM;
    }
    if (rc)
        inframe_free(f, r->bud);
    return rc;
}

void inframe_free(inframe *f, budget *bud)
{
    free(f->buf);
    f->buf = NULL;
    if (bud && f->held)
        budget_release(bud, f->held);
    f->held = 0;
}

const char *inframe_strerror(int status)
{
    switch (status) {
    case INFRAME_OK: return "ok";
    case INFRAME_EOF: return "connection closed";
    case INFRAME_IO: return "connection broken in the middle of a frame";
    case INFRAME_TOO_LARGE: return "frame longer than the allowed maximum";
    case INFRAME_IDLE: return "nothing arrived within the idle timeout";
    case INFRAME_LATE: return "frame not complete within its deadline";
    case INFRAME_SPOOL: return "cannot spool the frame to disk";
    case INFRAME_NOMEM: return "out of memory for the frame";
    case INFRAME_CLOSED: return "the server is stopping";
    default: return "unknown framing error";
    }
}
