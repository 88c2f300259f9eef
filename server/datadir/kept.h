/* Arrays derived from a stored mesh and kept under DATA/<area>/ab/<name>
 * (its spectrum, spectra.h; its profile's sample distance fields,
 * fields.h): their file frame (also that of kept vertex maps, vertexmaps.h), and the in-flight claims that make a second
 * thread wanting one wait for the first instead of computing it again (the
 * warmer and a fetch often want the same shape at the same moment).
 *
 * Frame: an 8-byte magic, a little-endian body, then the SHA-256 of all
 * that comes before it. */
#ifndef MSCD_KEPT_H
#define MSCD_KEPT_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "image_bytes.h"
#include "msc/error.h"
#include "sha256.h"

#define KEPT_NAME_MAX 160
#define KEPT_MAGIC_LEN 8
#define KEPT_FRAME (KEPT_MAGIC_LEN + MSC_SHA256_LEN)

/* How one kind reads, computes and writes its array, held in ctx. */
typedef struct kept_ops {
    const char *magic; /* KEPT_MAGIC_LEN characters */
    /* The body's length for the array ctx asks for (known before it is
     * computed: a kept file of another length is not read). */
    size_t (*body_len)(const void *ctx);
    /* 1 if body (body_len bytes, in a whole frame) is the array ctx asks
     * for, now filled into ctx; 0 (ctx left empty) if not. */
    int (*load)(void *ctx, const unsigned char *body);
    /* The array computed into ctx, rounded as its file keeps it, so that
     * what is computed and what is read back are the same bits. */
    int (*compute)(void *ctx, msc_err *err);
    /* What ctx asks for, in the log line of a computation. */
    void (*describe)(const void *ctx, char *out, size_t len);
    /* Writes the array in ctx as body (body_len bytes). */
    void (*store)(const void *ctx, unsigned char *body);
} kept_ops;

/* The array of DATA/area/ab/name into ctx: read back if kept and whole,
 * else computed (logged: "<description> computed in S s") and kept (a
 * failure to keep it is logged, not returned); while another thread
 * computes the same name, waits for it. */
int kept_get(const char *data_dir, const char *area, const char *name,
             const kept_ops *ops, void *ctx, msc_err *err);

/* The array in ctx (ops->store writes it) kept as DATA/area/ab/name,
 * unless a whole-sized file is there already: for an array computed
 * anyway by other work, so that no later get computes it again. */
int kept_put(const char *data_dir, const char *area, const char *name,
             const kept_ops *ops, const void *ctx, msc_err *err);

/* 1 if DATA/area/ab/name exists with a body of body_len bytes (not read:
 * a cheap look). */
int kept_present(const char *data_dir, const char *area, const char *name,
                 size_t body_len);

/* 1 if buf (a whole file, len bytes) has the frame of magic: the magic
 * first, the SHA-256 of the rest last. */
int kept_frame_ok(const unsigned char *buf, size_t len, const char *magic);
/* buf (len bytes, the body at buf + KEPT_MAGIC_LEN already written) framed
 * (magic, digest) and written atomically to path under data_dir. */
int kept_write_frame(const char *data_dir, const char *path,
                     const char *magic, unsigned char *buf, size_t len,
                     msc_err *err);

/* The whole file at path read (mscd --check) and its frame checked (magic,
 * digest): *buf malloc'ed, its body at *buf + KEPT_MAGIC_LEN, *body_len
 * bytes long. what names the kind in messages ("spectrum"). */
int kept_read_file(const char *path, const char *magic, const char *what,
                   unsigned char **buf, size_t *body_len, msc_err *err);

static inline unsigned char *kept_put_f32(unsigned char *b, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    return msc_put_u32(b, u);
}

static inline float kept_get_f32(const unsigned char *b)
{
    uint32_t u = msc_get_u32(b);
    float f;
    memcpy(&f, &u, 4);
    return f;
}

#endif
