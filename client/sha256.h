/* SHA-256 digests of mesh files and buffers, the content addresses under
 * which mscd stores meshes (proto/README.md, "Uploads"). */
#ifndef MSC_SHA256_H
#define MSC_SHA256_H

#include <stddef.h>
#include <stdint.h>

#define MSC_SHA256_LEN 32
#define MSC_SHA256_HEX_LEN 64

/* digest: MSC_SHA256_LEN bytes out. */
void msc_sha256_buf(const void *data, size_t len, uint8_t *digest);

/* Streams the file at path. Returns 0, or -1 with errno set when the file
 * cannot be opened or read. */
int msc_sha256_file(const char *path, uint8_t *digest);

/* hex: MSC_SHA256_HEX_LEN + 1 chars out, lowercase, NUL-terminated. */
void msc_sha256_hex(const uint8_t *digest, char *hex);

#endif
