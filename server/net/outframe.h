/* Writing one response frame (u32 big-endian length + body) before a
 * deadline, so a peer that reads slowly or not at all cannot hold its
 * connection, and the answer's memory, past that deadline. */
#ifndef MSCD_OUTFRAME_H
#define MSCD_OUTFRAME_H

#include <stdint.h>

enum outframe_status {
    OUTFRAME_OK = 0,
    OUTFRAME_IO,  /* the peer is gone (reset, closed) */
    OUTFRAME_LATE /* not all sent by the deadline */
};

/* Sends the frame; deadline is in mscd_mono() seconds. fd is a blocking
 * socket; the sends themselves never block (MSG_DONTWAIT) and never raise
 * SIGPIPE. */
int outframe_write(int fd, const uint8_t *buf, uint32_t len, double deadline);

#endif
