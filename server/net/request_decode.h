/* The boundary between a request frame and the handlers: the frame is
 * unpacked as an msc.Request, and every string field in it, in every
 * message it nests, is checked on the wire against the protocol's text
 * rule (UTF-8, no NUL; text_rules.h). Handlers get only requests that
 * passed, so a new request type or field is covered without a new check. */
#ifndef MSCD_REQUEST_DECODE_H
#define MSCD_REQUEST_DECODE_H

#include <stddef.h>
#include <stdint.h>

#include "msc.pb-c.h"

enum request_decode_status {
    REQUEST_OK = 0,
    REQUEST_MALFORMED = 1,  /* not an msc.Request */
    REQUEST_BAD_STRING = 2  /* a string field breaks the text rule */
};

/* Unpacks buf[0..len). On REQUEST_OK *out is the request (free it with
 * msc__request__free_unpacked); otherwise *out is NULL and, for
 * REQUEST_BAD_STRING, why says which field and where, e.g. "status.job_id
 * holds a NUL byte at byte 7 of 9". */
int request_decode(const uint8_t *buf, size_t len, Msc__Request **out,
                   char *why, size_t whylen);

/* The wire check alone, for any message type: REQUEST_OK when every string
 * field of the serialized message buf[0..len) of type desc keeps the rule,
 * REQUEST_BAD_STRING with why filled as above, REQUEST_MALFORMED when the
 * bytes are not protobuf wire format (or nest over 32 messages deep). */
int request_strings_check(const ProtobufCMessageDescriptor *desc,
                          const uint8_t *buf, size_t len, char *why,
                          size_t whylen);

#endif
