/* Response frames against a deadline: non-blocking sends, and between them
 * a poll bounded by what is left of the frame's time (a per-send timeout
 * would let a peer reading a byte at a time stretch it without end). */
#include "outframe.h"

#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include "log.h"

/* Waits until fd can take more bytes. Returns 0, or OUTFRAME_LATE. */
static int wait_writable(int fd, double deadline)
{
    for (;;) {
        double left = deadline - mscd_mono();
        if (left <= 0)
            return OUTFRAME_LATE;
        int ms = left > 1e6 ? 1000000000 : (int)(left * 1000.0) + 1;
        struct pollfd pfd = {.fd = fd, .events = POLLOUT};
        int pr = poll(&pfd, 1, ms);
        if (pr > 0 || (pr < 0 && errno != EINTR))
            return 0; /* writable, or an error the next send reports */
    }
}

int outframe_write(int fd, const uint8_t *buf, uint32_t len, double deadline)
{
    uint8_t hdr[4] = {(uint8_t)(len >> 24), (uint8_t)(len >> 16),
                      (uint8_t)(len >> 8), (uint8_t)len};
    struct iovec iov[2] = {{.iov_base = hdr, .iov_len = 4},
                           {.iov_base = (void *)buf, .iov_len = len}};
    struct iovec *v = iov;
    int nv = 2;
    while (nv > 0) {
        struct msghdr mh = {.msg_iov = v, .msg_iovlen = (size_t)nv};
        ssize_t w = sendmsg(fd, &mh, MSG_DONTWAIT | MSG_NOSIGNAL);
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (wait_writable(fd, deadline))
                return OUTFRAME_LATE;
            continue;
        }
        if (w <= 0)
            return OUTFRAME_IO;
        size_t done = (size_t)w;
        while (nv > 0 && done >= v->iov_len) {
            done -= v->iov_len;
            v++;
            nv--;
        }
        if (nv > 0) {
            v->iov_base = (uint8_t *)v->iov_base + done;
            v->iov_len -= done;
        }
    }
    return OUTFRAME_OK;
}
