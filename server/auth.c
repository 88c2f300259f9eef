/* Token loading and constant-time comparison. */
#include "auth.h"

#include <errno.h>
#include <nettle/sha2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "log.h"

/* Trailing whitespace a token file may have past the token (an editor's
 * newline, a CRLF). */
#define TRAILING_MAX 64

int auth_load_token(const char *path, char **token, msc_err *err)
{
    *token = NULL;
    FILE *f = fopen(path, "r");
    if (!f)
        return msc_fail(err, MSC_EINPUT, "token file %s: %s", path,
                        strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && (st.st_mode & 077))
        mscd_log(NULL, "warning: token file %s is readable by other users; "
                 "chmod 600 it", path);
    /* Room for the longest token, trailing whitespace and one byte more,
     * so a longer file is seen as such rather than cut short. */
    size_t cap = MSCD_TOKEN_MAX + TRAILING_MAX + 1;
    char *buf = malloc(cap + 1);
    size_t n = buf ? fread(buf, 1, cap, f) : 0;
    int whole = n < cap && !ferror(f);
    fclose(f);
    if (!buf)
        return msc_fail(err, MSC_ENOMEM, "no memory for the token");
    while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r' ||
                     buf[n - 1] == ' ' || buf[n - 1] == '\t'))
        n--;
    buf[n] = 0;
    if (!whole || n == 0 || n > MSCD_TOKEN_MAX || strlen(buf) != n) {
        free(buf);
        return msc_fail(err, MSC_EINPUT, "token file %s: the token must be "
                        "1..%d bytes of text (trailing whitespace is not "
                        "part of it)", path, MSCD_TOKEN_MAX);
    }
    *token = buf;
    return MSC_OK;
}

static void digest(const char *s, uint8_t out[SHA256_DIGEST_SIZE])
{
    struct sha256_ctx c;
    sha256_init(&c);
    sha256_update(&c, strlen(s), (const uint8_t *)s);
    sha256_digest(&c, SHA256_DIGEST_SIZE, out);
}

int auth_token_equal(const char *expected, const char *given)
{
    uint8_t a[SHA256_DIGEST_SIZE], b[SHA256_DIGEST_SIZE];
    digest(expected, a);
    digest(given ? given : "", b);
    unsigned diff = given ? 0 : 1;
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        diff |= (unsigned)(a[i] ^ b[i]);
    return diff == 0;
}
