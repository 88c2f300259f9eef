/* Whole-file reads for both ends: mscd reads its blobs, profiles and results,
 * msc-client the meshes it uploads and the values it transfers. One reader,
 * so "what is a readable file, and how large may it be" has one answer. It
 * reports by status and errno, not by message, because the two ends word
 * their errors differently (msc_err, msc_client_err). */
#ifndef MSC_FILE_READ_H
#define MSC_FILE_READ_H

#include <stddef.h>
#include <stdint.h>

typedef enum msc_read_status {
    MSC_READ_OK = 0,
    MSC_READ_OPEN,        /* open or fstat failed; errno says why (ENOENT: missing) */
    MSC_READ_NOT_REGULAR, /* a directory, device or pipe, and streams not allowed */
    MSC_READ_TOO_LARGE,   /* over max_len; *len gets the size (so far) */
    MSC_READ_NOMEM,       /* *len gets the size that did not fit */
    MSC_READ_IO,          /* read failed; errno says why */
    MSC_READ_SHRANK       /* a regular file ended before its fstat size */
} msc_read_status;

/* Lets msc_read_file take what is not a regular file (a pipe, /dev/stdin,
 * a shell's <(...)), read until its end. */
#define MSC_READ_STREAMS 1

/* Reads the whole file at path, of at most max_len bytes, into *buf
 * (malloc'ed, caller frees; one byte past *len is a NUL, so text can be
 * used as a string) and *len. A regular file is sized by fstat before
 * anything is allocated, so a file over max_len costs nothing. On failure
 * *buf is NULL and nothing is held. errno is kept for MSC_READ_OPEN and
 * MSC_READ_IO. */
msc_read_status msc_read_file(const char *path, size_t max_len, int flags,
                              uint8_t **buf, size_t *len);

#endif
