/* SHA-256 through nettle (sha256.h): buffers, files streamed so a large mesh
 * is never held in memory just to be hashed, and the lowercase hex names. */
#include "sha256.h"

#include <errno.h>
#include <fcntl.h>
#include <nettle/sha2.h>
#include <string.h>
#include <unistd.h>

_Static_assert(MSC_SHA256_LEN == SHA256_DIGEST_SIZE,
               "MSC_SHA256_LEN is nettle's digest size");

void msc_sha256_buf(const void *data, size_t len, uint8_t *digest)
{
    struct sha256_ctx ctx;
    sha256_init(&ctx);
    sha256_update(&ctx, len, data);
    sha256_digest(&ctx, SHA256_DIGEST_SIZE, digest);
}

int msc_sha256_file(const char *path, uint8_t *digest, long long *size)
{
    if (size)
        *size = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    struct sha256_ctx ctx;
    sha256_init(&ctx);
    uint8_t buf[1 << 16]; /* mscd's threads have 8 MiB stacks */
    long long n = 0;
    ssize_t r;
    while ((r = read(fd, buf, sizeof buf)) != 0) {
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0) {
            int saved = errno;
            close(fd);
            errno = saved;
            return -1;
        }
        sha256_update(&ctx, (size_t)r, buf);
        n += r;
    }
    close(fd);
    sha256_digest(&ctx, SHA256_DIGEST_SIZE, digest);
    if (size)
        *size = n;
    return 0;
}

void msc_sha256_hex(const uint8_t *digest, char *hex)
{
    static const char digits[] = "0123456789abcdef";
    for (int i = 0; i < MSC_SHA256_LEN; i++) {
        hex[2 * i] = digits[digest[i] >> 4];
        hex[2 * i + 1] = digits[digest[i] & 15];
    }
    hex[MSC_SHA256_HEX_LEN] = '\0';
}

static int nibble(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

int msc_sha256_unhex(const char *hex, uint8_t *digest)
{
    if (strlen(hex) != MSC_SHA256_HEX_LEN)
        return -1;
    for (int i = 0; i < MSC_SHA256_LEN; i++) {
        int hi = nibble(hex[2 * i]), lo = nibble(hex[2 * i + 1]);
        if (hi < 0 || lo < 0)
            return -1;
        digest[i] = (uint8_t)(hi << 4 | lo);
    }
    return 0;
}
