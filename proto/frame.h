/* Framing shared by mscd and msc-client: a 4-byte big-endian length, then
 * that many bytes holding one protobuf message (proto/msc.proto). */
#ifndef MSC_FRAME_H
#define MSC_FRAME_H

#include <stddef.h>
#include <stdint.h>
#include <sys/uio.h>

#include "msc.pb-c.h"

/* The wire's constants (proto/msc.proto, enum Wire, their one place). */
#define MSC_PROTOCOL_VERSION ((int)MSC__WIRE__WIRE_PROTOCOL_VERSION)
#define MSC_DEFAULT_PORT ((int)MSC__WIRE__WIRE_DEFAULT_PORT)
#define MSC_DEFAULT_MAX_FRAME ((uint32_t)MSC__WIRE__WIRE_DEFAULT_MAX_FRAME)

enum msc_frame_status {
    MSC_FRAME_OK = 0,
    MSC_FRAME_EOF = 1,       /* peer closed cleanly before a new frame */
    MSC_FRAME_IO = 2,        /* read/write error or close inside a frame */
    MSC_FRAME_TOO_LARGE = 3, /* announced length over the maximum */
    MSC_FRAME_TIMEOUT = 4,   /* nothing arrived within the timeout */
    MSC_FRAME_NOMEM = 5
};

/* Reads one frame. *buf is malloc'ed (caller frees), *len its size. A length
 * over max_len is refused before anything is allocated (*len gets the
 * announced length). timeout_ms bounds each wait for bytes; < 0 waits forever. */
int msc_frame_read(int fd, uint32_t max_len, int timeout_ms, uint8_t **buf,
                   uint32_t *len);

/* Writes one frame; retries short writes and EINTR. On a socket it never
 * raises SIGPIPE (a pipe, as tests use, may). */
int msc_frame_write(int fd, const uint8_t *buf, uint32_t len);

/* What both frame writers (this one and mscd's, server/net/outframe.c, which
 * adds a deadline) share: the header and body as two iovecs (hdr is the
 * caller's 4 bytes), and the step past a send that took done bytes of the
 * *nv iovecs at *v. */
void msc_frame_iov(uint8_t hdr[4], const uint8_t *buf, uint32_t len,
                   struct iovec iov[2]);
void msc_iov_advance(struct iovec **v, int *nv, size_t done);

const char *msc_frame_strerror(int status);

#endif
