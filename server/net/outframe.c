/* Response frames against a deadline: non-blocking sends, and between them
 * a poll bounded by what is left of the frame's time (a per-send timeout
 * would let a peer reading a byte at a time stretch it without end). */
#include "net/outframe.h"

#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include "frame.h"
#include "daemon/log.h"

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
    uint8_t hdr[4];
    struct iovec iov[2];
    msc_frame_iov(hdr, buf, len, iov);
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
        msc_iov_advance(&v, &nv, (size_t)w);
    }
    return OUTFRAME_OK;
}
