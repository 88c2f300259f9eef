/* Reading one request frame (u32 big-endian length + body, proto/README.md)
 * against deadlines, into memory or, for a large frame, through a spool
 * file, so that neither a slow peer nor a crowd of large uploads can hold
 * the daemon's memory or a connection for long. */
#ifndef MSCD_INFRAME_H
#define MSCD_INFRAME_H

#include <stddef.h>
#include <stdint.h>

#include "net/budget.h"

/* What one frame may take. Times are mscd_mono() seconds. */
typedef struct inframe_rules {
    uint32_t max_len;     /* a longer frame is refused from its header */
    double first_byte_by; /* the frame's first byte must arrive by then */
    double cap;           /* no byte is waited for past this (HUGE_VAL: none) */
    double base_s;        /* a frame of n bytes must be whole within */
    double min_rate;      /*   base_s + n / min_rate s of its first byte */
    uint32_t memory_max;  /* frames up to this long are read into memory
                             when the budget has room; others are spooled */
    budget *bud;          /* NULL: memory frames are not counted */
    const char *spool_dir; /* where spool files are made (DATA/tmp) */
} inframe_rules;

enum inframe_status {
    INFRAME_OK = 0,
    INFRAME_EOF,       /* closed cleanly between frames */
    INFRAME_IO,        /* read error, or closed inside a frame */
    INFRAME_TOO_LARGE, /* announced length over max_len (len is set) */
    INFRAME_IDLE,      /* no first byte by first_byte_by */
    INFRAME_LATE,      /* not whole by its deadline, or cap reached */
    INFRAME_SPOOL,     /* the spool file could not be made or written */
    INFRAME_NOMEM,
    INFRAME_CLOSED     /* the budget was closed (shutdown) */
};

/* One frame read. The budget share is held until inframe_free, so the
 * caller keeps it while it decodes and handles the frame. */
typedef struct inframe {
    uint8_t *buf;  /* malloc'ed, len bytes (never NULL after INFRAME_OK) */
    uint32_t len;  /* also set, to the announced length, on failures */
    size_t held;   /* bytes of rules->bud held */
    int spooled;   /* the frame went through a spool file */
    int spool_errno; /* for INFRAME_SPOOL */
} inframe;

/* Reads one frame from fd (a blocking socket). On anything but INFRAME_OK
 * nothing is held and the connection's framing is lost: close it. The two
 * bytes of budget per frame byte cover the frame and its decoded copy
 * (protobuf-c copies bytes fields). */
int inframe_read(int fd, const inframe_rules *r, inframe *f);

/* Frees the buffer and gives its budget share back. */
void inframe_free(inframe *f, budget *bud);

const char *inframe_strerror(int status);

#endif
