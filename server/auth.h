/* The shared-secret token a client must present in its hello when mscd
 * runs with --token-file. */
#ifndef MSCD_AUTH_H
#define MSCD_AUTH_H

#include "error.h"

#define MSCD_TOKEN_MAX 4096

/* Reads the token file; trailing newline and whitespace are not part of the
 * token. Refuses an empty or oversized token. *token is malloc'ed. */
int auth_load_token(const char *path, char **token, msc_err *err);

/* 1 if given equals expected. Both are hashed first and the digests compared
 * without early exit, so the time taken says nothing about the token, not
 * even its length. given may be NULL (no token sent). */
int auth_token_equal(const char *expected, const char *given);

#endif
