/* Length-prefixed framing over a stream socket, with per-read timeouts so a
 * silent peer cannot hold a reader forever. */
#include "frame.h"

#include <errno.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

/* Reads exactly n bytes. Returns MSC_FRAME_EOF only when the peer closed
 * before the first byte and eof_ok is set. */
static int read_full(int fd, uint8_t *p, size_t n, int timeout_ms, int eof_ok)
{
    size_t got = 0;
    while (got < n) {
        struct pollfd pfd = {.fd = fd, .events = POLLIN};
        int pr = poll(&pfd, 1, timeout_ms);
        if (pr < 0 && errno == EINTR)
            continue;
        if (pr < 0)
            return MSC_FRAME_IO;
        if (pr == 0)
            return MSC_FRAME_TIMEOUT;
        ssize_t r = read(fd, p + got, n - got);
        if (r < 0 && (errno == EINTR || errno == EAGAIN))
            continue;
        if (r < 0)
            return MSC_FRAME_IO;
        if (r == 0)
            return (got == 0 && eof_ok) ? MSC_FRAME_EOF : MSC_FRAME_IO;
        got += (size_t)r;
    }
    return MSC_FRAME_OK;
}

int msc_frame_read(int fd, uint32_t max_len, int timeout_ms, uint8_t **buf,
                   uint32_t *len)
{
    uint8_t hdr[4];
    *buf = NULL;
    *len = 0;
    int rc = read_full(fd, hdr, 4, timeout_ms, 1);
    if (rc)
        return rc;
    uint32_t n = (uint32_t)hdr[0] << 24 | (uint32_t)hdr[1] << 16 |
                 (uint32_t)hdr[2] << 8 | hdr[3];
    *len = n;
    if (n > max_len)
        return MSC_FRAME_TOO_LARGE;
    uint8_t *b = malloc(n ? n : 1);
    if (!b)
        return MSC_FRAME_NOMEM;
    rc = read_full(fd, b, n, timeout_ms, 0);
    if (rc) {
        free(b);
        return rc == MSC_FRAME_EOF ? MSC_FRAME_IO : rc;
    }
    *buf = b;
    return MSC_FRAME_OK;
}

/* Header and body leave in one writev, so a peer without TCP_NODELAY does
 * not wait on Nagle's algorithm between them. */
void msc_frame_iov(uint8_t hdr[4], const uint8_t *buf, uint32_t len,
                   struct iovec iov[2])
{
    hdr[0] = (uint8_t)(len >> 24);
    hdr[1] = (uint8_t)(len >> 16);
    hdr[2] = (uint8_t)(len >> 8);
    hdr[3] = (uint8_t)len;
    iov[0] = (struct iovec){.iov_base = hdr, .iov_len = 4};
    iov[1] = (struct iovec){.iov_base = (void *)buf, .iov_len = len};
}

void msc_iov_advance(struct iovec **v, int *nv, size_t done)
{
    while (*nv > 0 && done >= (*v)->iov_len) {
        done -= (*v)->iov_len;
        (*v)++;
        (*nv)--;
    }
    if (*nv > 0) {
        (*v)->iov_base = (uint8_t *)(*v)->iov_base + done;
        (*v)->iov_len -= done;
    }
}

int msc_frame_write(int fd, const uint8_t *buf, uint32_t len)
{
    uint8_t hdr[4];
    struct iovec iov[2];
    msc_frame_iov(hdr, buf, len, iov);
    struct iovec *v = iov;
    int nv = 2;
    while (nv > 0) {
        struct msghdr mh = {.msg_iov = v, .msg_iovlen = (size_t)nv};
        ssize_t w = sendmsg(fd, &mh, MSG_NOSIGNAL);
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0 && errno == ENOTSOCK)
            w = writev(fd, v, nv); /* pipes and files, in tests */
        if (w <= 0)
            return MSC_FRAME_IO;
        msc_iov_advance(&v, &nv, (size_t)w);
    }
    return MSC_FRAME_OK;
}

const char *msc_frame_strerror(int status)
{
    switch (status) {
    case MSC_FRAME_OK: return "ok";
    case MSC_FRAME_EOF: return "connection closed";
    case MSC_FRAME_IO: return "connection broken in the middle of a frame";
    case MSC_FRAME_TOO_LARGE: return "frame longer than the allowed maximum";
    case MSC_FRAME_TIMEOUT: return "timed out waiting for data";
    case MSC_FRAME_NOMEM: return "out of memory for the frame";
    default: return "unknown framing error";
    }
}
