/* The token file and the constant-time match of a hello's token (auth.h).
 * The file is the administrator's, not the network's, but it is still read
 * with bounded lines: a wrong file (a mesh, /dev/zero) is refused by line
 * number instead of filling memory. */
#include "net/auth.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "net/line_read.h"
#include "daemon/log.h"
#include "sha256.h"
#include "text_rules.h"

/* Whitespace a line may have besides its two fields (indentation, the gap,
 * an editor's trailing blanks, a CR). */
#define LINE_SLACK 64
#define LINE_CAP (AUTH_NAME_MAX + MSCD_TOKEN_MAX + LINE_SLACK)

typedef struct auth_entry {
    char name[AUTH_NAME_MAX + 1];
    uint8_t digest[MSC_SHA256_LEN];
    int line; /* where it was, for the duplicate messages */
} auth_entry;

struct auth_tokens {
    auth_entry *e;
    int n, cap;
};

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

static int name_ok(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || n > AUTH_NAME_MAX)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
              (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-'))
            return 0;
    }
    return 1;
}

/* A token is what a hello can carry (UTF-8 without NUL, request_decode.h)
 * and what a client's token file can hold (no whitespace inside, which the
 * line's format could not tell from the gap, and no control characters). */
static const char *token_problem(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || n > MSCD_TOKEN_MAX)
        return "the token must be 1..4096 bytes";
    if (msc_text_first_bad((const unsigned char *)s, n, NULL) != n)
        return "the token is not UTF-8 text";
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)s[i] < 0x20 || s[i] == 0x7f)
            return "the token holds a control character";
    return NULL;
}

/* Splits the line in place into its fields: *nf of them (at most 3 are
 * counted), the first two in f[0], f[1]. */
static void split(char *line, char *f[2], int *nf)
{
    *nf = 0;
    char *p = line;
    while (*p && *nf < 3) {
        while (is_blank(*p))
            p++;
        if (!*p)
            break;
        if (*nf < 2)
            f[*nf] = p;
        (*nf)++;
        while (*p && !is_blank(*p))
            p++;
        if (*p)
            *p++ = '\0';
    }
}

static int add(auth_tokens *t, const char *name, const char *token, int line,
               const char *path, msc_err *err)
{
    uint8_t d[MSC_SHA256_LEN];
    msc_sha256_buf(token, strlen(token), d);
    for (int i = 0; i < t->n; i++) {
        if (!strcmp(t->e[i].name, name))
            return msc_fail(err, MSC_EINPUT, "token file %s:%d: the name "
                            "'%s' is taken already (line %d); every line "
                            "needs its own NAME (a bare token is '%s')",
                            path, line, name, t->e[i].line,
                            AUTH_DEFAULT_NAME);
        if (!memcmp(t->e[i].digest, d, sizeof d))
            return msc_fail(err, MSC_EINPUT, "token file %s:%d: the same "
                            "token as line %d; every name needs its own "
                            "token", path, line, t->e[i].line);
    }
    if (t->n == t->cap) {
        int cap = t->cap ? 2 * t->cap : 8;
        auth_entry *e = realloc(t->e, (size_t)cap * sizeof *e);
        if (!e)
            return msc_fail(err, MSC_ENOMEM, "no memory for the tokens");
        t->e = e;
        t->cap = cap;
    }
    auth_entry *e = &t->e[t->n++];
    snprintf(e->name, sizeof e->name, "%s", name);
    memcpy(e->digest, d, sizeof d);
    e->line = line;
    return MSC_OK;
}

/* One line of the file: nothing for a blank line or a comment. */
static int parse_line(auth_tokens *t, char *line, int lineno,
                      const char *path, msc_err *err)
{
    char *f[2] = {NULL, NULL};
    int nf;
    split(line, f, &nf);
    if (nf == 0 || f[0][0] == '#')
        return MSC_OK;
    if (nf > 2)
        return msc_fail(err, MSC_EINPUT, "token file %s:%d: expected NAME "
                        "TOKEN or a bare TOKEN, found more than two words",
                        path, lineno);
    const char *name = nf == 2 ? f[0] : AUTH_DEFAULT_NAME;
    const char *token = nf == 2 ? f[1] : f[0];
    if (!name_ok(name))
        return msc_fail(err, MSC_EINPUT, "token file %s:%d: the name must be "
                        "1..%d letters, digits, '.', '_' or '-'", path, lineno,
                        AUTH_NAME_MAX);
    const char *why = token_problem(token);
    if (why)
        return msc_fail(err, MSC_EINPUT, "token file %s:%d: %s", path, lineno,
                        why);
    return add(t, name, token, lineno, path, err);
}

int auth_load(const char *path, auth_tokens **out, msc_err *err)
{
    *out = NULL;
    FILE *f = fopen(path, "r");
    if (!f)
        return msc_fail(err, MSC_EINPUT, "token file %s: %s", path,
                        strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && (st.st_mode & 077))
        mscd_log(NULL, "warning: token file %s is readable by other users; "
                 "chmod 600 it", path);
    auth_tokens *t = calloc(1, sizeof *t);
    char *line = malloc(LINE_CAP + 1);
    int rc = !t || !line ? msc_fail(err, MSC_ENOMEM, "no memory for the "
                                    "tokens") : MSC_OK;
    int lineno = 0, r = 1;
    while (!rc && r > 0) {
        lineno++;
        r = line_read(f, line, LINE_CAP);
        if (r == LINE_NUL)
            rc = msc_fail(err, MSC_EINPUT, "token file %s:%d: a NUL byte",
                          path, lineno);
        else if (r == LINE_LONG)
            rc = msc_fail(err, MSC_EINPUT, "token file %s:%d: the line is too "
                          "long (a token is 1..%d bytes)", path, lineno,
                          MSCD_TOKEN_MAX);
        else if (r > 0)
            rc = parse_line(t, line, lineno, path, err);
    }
    if (!rc && ferror(f))
        rc = msc_fail(err, MSC_EINPUT, "token file %s: read error", path);
    if (!rc && t->n == 0)
        rc = msc_fail(err, MSC_EINPUT, "token file %s holds no token (one "
                      "per line: NAME TOKEN, or a bare TOKEN)", path);
    fclose(f);
    if (line)
        explicit_bzero(line, LINE_CAP + 1); /* a token was in it */
    free(line);
    if (rc) {
        auth_free(t);
        return rc;
    }
    *out = t;
    return MSC_OK;
}

void auth_free(auth_tokens *t)
{
    if (!t)
        return;
    free(t->e);
    free(t);
}

int auth_count(const auth_tokens *t)
{
    return t ? t->n : 0;
}

const char *auth_match(const auth_tokens *t, const char *given)
{
    uint8_t d[MSC_SHA256_LEN];
    const char *g = given ? given : "";
    msc_sha256_buf(g, strlen(g), d);
    /* hit: the matching entry, or t->n; picked by masks, not branches.
     * Tokens are distinct, so at most one entry matches. */
    size_t hit = (size_t)t->n;
    for (size_t i = 0; i < (size_t)t->n; i++) {
        unsigned diff = 0;
        for (int k = 0; k < MSC_SHA256_LEN; k++)
            diff |= (unsigned)(t->e[i].digest[k] ^ d[k]);
        /* diff is 0..255: diff - 1 wraps, setting bit 8, only for 0 */
        size_t mask = (size_t)0 - (size_t)(((diff - 1u) >> 8) & 1u);
        hit = (hit & ~mask) | (i & mask);
    }
    if (!given || hit == (size_t)t->n)
        return NULL;
    return t->e[hit].name;
}
