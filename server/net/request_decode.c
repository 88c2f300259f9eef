/* Request frames in, checked requests out (request_decode.h). protobuf-c
 * copies a string field's bytes as they are and adds a NUL, so a NUL
 * inside arrives as a shorter C string ("j000001\0x" reads as "j000001")
 * and its wire length is gone after unpacking. The check therefore walks
 * the frame itself, guided by the schema's descriptors: every
 * length-delimited field is looked up, strings are checked over their wire
 * length, nested messages are walked in turn, unknown fields skipped.
 * Cost: one pass over the frame, next to the unpack's one; mesh bytes are
 * a bytes field and only skipped. */
#include "net/request_decode.h"

#include <stdio.h>
#include <string.h>

#include "text_rules.h"

/* Deeper than any message of msc.proto; a bound so the walk's recursion
 * cannot be driven by the peer. */
#define MAX_DEPTH 32
/* Repeated fields are named with their index ("submit.names[1]") for the
 * first this many fields of a message; later ones without it. */
#define COUNTED_FIELDS 64

typedef struct walker {
    char path[256]; /* the field being looked at, "submit.names[1]" */
    char *why;
    size_t whylen;
} walker;

/* A varint of at most 10 bytes from p[0..n): 0 with *v and *used, or -1. */
static int read_varint(const uint8_t *p, size_t n, uint64_t *v, size_t *used)
{
    uint64_t x = 0;
    for (size_t i = 0; i < n && i < 10; i++) {
        x |= (uint64_t)(p[i] & 0x7f) << (7 * i);
        if (!(p[i] & 0x80)) {
            *v = x;
            *used = i + 1;
            return 0;
        }
    }
    return -1;
}

/* Appends ".name" or ".name[index]" to w->path; returns the old length. */
static size_t path_push(walker *w, const ProtobufCFieldDescriptor *f,
                        int counted, unsigned index)
{
    size_t old = strlen(w->path), room = sizeof w->path - old;
    const char *dot = old ? "." : "";
    if (f->label == PROTOBUF_C_LABEL_REPEATED && counted)
        snprintf(w->path + old, room, "%s%s[%u]", dot, f->name, index);
    else
        snprintf(w->path + old, room, "%s%s", dot, f->name);
    return old;
}

static int check_string(walker *w, const uint8_t *s, size_t n)
{
    int nul;
    size_t bad = msc_text_first_bad(s, n, &nul);
    if (bad == n)
        return REQUEST_OK;
    snprintf(w->why, w->whylen, "%s %s at offset %zu of its %zu bytes; "
             "strings in requests must be UTF-8 text without NUL bytes",
             w->path, nul ? "holds a NUL byte" : "is not valid UTF-8", bad,
             n);
    return REQUEST_BAD_STRING;
}

static int walk(walker *w, const ProtobufCMessageDescriptor *desc,
                const uint8_t *p, size_t n, int depth)
{
    unsigned seen[COUNTED_FIELDS] = {0};
    size_t i = 0;
    while (i < n) {
        uint64_t key, len;
        size_t used;
        if (read_varint(p + i, n - i, &key, &used))
            return REQUEST_MALFORMED;
        i += used;
        /* Field 0 does not exist; protobuf-c keeps it as an unknown field
         * (and packs it again as one it refuses), other implementations
         * refuse the message: refuse it here too (found by fuzzing). */
        if (key >> 3 == 0)
            return REQUEST_MALFORMED;
        switch (key & 7) {
        case 0: /* varint */
            if (read_varint(p + i, n - i, &len, &used))
                return REQUEST_MALFORMED;
            i += used;
            continue;
        case 1: /* 64-bit */
            if (n - i < 8)
                return REQUEST_MALFORMED;
            i += 8;
            continue;
        case 5: /* 32-bit */
            if (n - i < 4)
                return REQUEST_MALFORMED;
            i += 4;
            continue;
        case 2: /* length-delimited: below */
            break;
        default: /* groups (unused by msc.proto) and invalid types */
            return REQUEST_MALFORMED;
        }
        if (read_varint(p + i, n - i, &len, &used) || len > n - i - used)
            return REQUEST_MALFORMED;
        i += used;
        const ProtobufCFieldDescriptor *f =
            key >> 3 <= UINT32_MAX
                ? protobuf_c_message_descriptor_get_field(desc,
                                                          (unsigned)(key >> 3))
                : NULL;
        if (f && (f->type == PROTOBUF_C_TYPE_STRING ||
                  f->type == PROTOBUF_C_TYPE_MESSAGE)) {
            size_t k = (size_t)(f - desc->fields);
            int counted = k < COUNTED_FIELDS;
            size_t old = path_push(w, f, counted, counted ? seen[k]++ : 0);
            int rc;
            if (f->type == PROTOBUF_C_TYPE_STRING)
                rc = check_string(w, p + i, (size_t)len);
            else if (depth >= MAX_DEPTH)
                rc = REQUEST_MALFORMED;
            else
                rc = walk(w, f->descriptor, p + i, (size_t)len, depth + 1);
            if (rc)
                return rc;
            w->path[old] = '\0';
        }
        i += (size_t)len;
    }
    return REQUEST_OK;
}

int request_strings_check(const ProtobufCMessageDescriptor *desc,
                          const uint8_t *buf, size_t len, char *why,
                          size_t whylen)
{
    walker w = {.why = why, .whylen = whylen};
    if (whylen)
        why[0] = '\0';
    return walk(&w, desc, buf, len, 0);
}

int request_decode(const uint8_t *buf, size_t len, Msc__Request **out,
                   char *why, size_t whylen)
{
    *out = msc__request__unpack(NULL, len, buf);
    if (!*out)
        return REQUEST_MALFORMED;
    int rc = request_strings_check(&msc__request__descriptor, buf, len, why,
                                   whylen);
    if (rc) {
        msc__request__free_unpacked(*out, NULL);
        *out = NULL;
    }
    return rc;
}
