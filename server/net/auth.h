/* Who may connect, and under which name: the token file of mscd
 * --token-file, one token per line, "NAME TOKEN" or a bare TOKEN (named
 * AUTH_DEFAULT_NAME). A hello's token is matched against all of them in
 * constant time; its name then owns the jobs that connection submits. */
#ifndef MSCD_AUTH_H
#define MSCD_AUTH_H

#include "msc/error.h"

#define MSCD_TOKEN_MAX 4096
#define AUTH_NAME_MAX 64 /* 1..64 characters of [A-Za-z0-9._-] */
/* A bare token's name, and everybody's on a server without a token file:
 * the owner of every job a store had before names existed. */
#define AUTH_DEFAULT_NAME "default"

typedef struct auth_tokens auth_tokens;

/* Reads the token file: blank lines and lines starting with '#' are
 * skipped, every other line is "NAME TOKEN" or "TOKEN" (spaces or tabs
 * between, trailing whitespace and a CR are not part of the token). Refuses
 * (MSC_EINPUT, naming the line) a malformed line, a duplicate name or
 * token, and a file without any token. Only the tokens' digests are kept.
 * *out is the caller's (auth_free). */
int auth_load(const char *path, auth_tokens **out, msc_err *err);
void auth_free(auth_tokens *t);

/* How many tokens t holds. */
int auth_count(const auth_tokens *t);

/* The name whose token equals given, or NULL (given may be NULL: no token
 * sent). given is hashed once and its digest compared with every token's,
 * each without early exit, so the time taken says nothing about which
 * token matched, nor about any token's length. The name is t's. */
const char *auth_match(const auth_tokens *t, const char *given);

#endif
