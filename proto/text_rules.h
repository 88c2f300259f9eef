/* The protocol's rules for text (proto/README.md, "Strings"): every string
 * field is well-formed UTF-8 without NUL bytes, and names (of meshes,
 * shapes, jobs) are also 1..MSC_NAME_MAX_BYTES bytes without control
 * characters. mscd refuses what breaks them; msc-client checks its own
 * arguments with the same functions before it sends anything. */
#ifndef MSC_TEXT_RULES_H
#define MSC_TEXT_RULES_H

#include <stddef.h>

#define MSC_NAME_MAX_BYTES 255

/* Job ids: 1..MSC_JOB_ID_MAX_BYTES characters of [A-Za-z0-9_-]. mscd makes
 * "j" and 26 random base32 characters (older stores: "j000042"); the rule
 * is wider so ids stay opaque, and narrow enough that an id is a safe file
 * name as it is (blobs.c: no '/', no leading '.'), in a shell, in a URL. */
#define MSC_JOB_ID_MAX_BYTES 64

/* Length (1..4) of the well-formed UTF-8 sequence starting at s, of which
 * at most avail bytes may be read, or 0 when there is none (RFC 3629: no
 * overlong forms, surrogates or code points past U+10FFFF). */
int msc_utf8_seq_len(const unsigned char *s, size_t avail);

/* Offset of the first byte of s[0..len) that is a NUL or starts no
 * well-formed UTF-8 sequence; len when the whole string keeps the rule.
 * *nul (may be NULL) says which of the two it was. */
size_t msc_text_first_bad(const unsigned char *s, size_t len, int *nul);

/* 1 when s is a name: 1..MSC_NAME_MAX_BYTES bytes of UTF-8 text without
 * control characters (C0, DEL). */
int msc_name_ok(const char *s);

/* 1 when s is a well-formed job id (above). The one rule for both ends:
 * msc-client refuses to send, mscd to look up, anything else. */
int msc_job_id_ok(const char *s);

#endif
