/* SHA-256 (nettle) and its hex form: the content addresses under which mscd
 * stores meshes and by which msc-client names them (proto/README.md,
 * "Uploads"), and the digests mscd keeps of tokens. One implementation for
 * both ends, so a digest the client computes is the name the server files
 * the bytes under. */
#ifndef MSC_SHA256_H
#define MSC_SHA256_H

#include <stddef.h>
#include <stdint.h>

#define MSC_SHA256_LEN 32
#define MSC_SHA256_HEX_LEN 64

/* digest: MSC_SHA256_LEN bytes out. */
void msc_sha256_buf(const void *data, size_t len, uint8_t *digest);

/* Streams the file at path in 64 KiB pieces (a mesh may be larger than is
 * worth holding twice); *size (may be NULL) gets its length. Returns 0, or
 * -1 with errno set when the file cannot be opened or read (ENOENT: it is
 * missing; EISDIR: a directory). */
int msc_sha256_file(const char *path, uint8_t *digest, long long *size);

/* hex: MSC_SHA256_HEX_LEN + 1 chars out, lowercase, NUL-terminated. */
void msc_sha256_hex(const uint8_t *digest, char *hex);

/* 0 if hex is exactly MSC_SHA256_HEX_LEN lowercase hex digits (digest
 * filled), else -1: an upper-case digit is refused, so one digest has one
 * name on disk. */
int msc_sha256_unhex(const char *hex, uint8_t *digest);

#endif
