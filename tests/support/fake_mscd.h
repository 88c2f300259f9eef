/* A scripted stand-in for mscd in protocol tests: a thread that reads one
 * Request frame per step, records it, then sends the step's bytes (a
 * Response frame, raw garbage, nothing) and optionally closes. Tests build
 * the script, start it, make client calls, stop it, then inspect what the
 * client sent. */
#ifndef MSC_FAKE_MSCD_H
#define MSC_FAKE_MSCD_H

#include <stddef.h>
#include <stdint.h>

#include "msc.pb-c.h"

typedef struct fake_mscd fake_mscd;

fake_mscd *fake_mscd_new(void);

/* Step: answer the next request with r, framed. */
void fake_mscd_reply(fake_mscd *f, const Msc__Response *r);

/* Step: answer the next request with exactly these bytes (no framing added;
 * len 0 sends nothing), then close if close_after. */
void fake_mscd_raw(fake_mscd *f, const void *bytes, size_t len, int close_after);

/* Step: read only the next request's 4-byte header (as a server refusing an
 * oversized frame does), answer with r, close. */
void fake_mscd_refuse_frame(fake_mscd *f, const Msc__Response *r);

/* Step: read the next request, answer nothing, and wait until the client
 * gives up and closes. */
void fake_mscd_silence(fake_mscd *f);

/* Step: answer with a Response whose body is `body`, the message of the
 * oneof member `what` (e.g. "cancel" and an Msc__CancelResponse). */
void fake_mscd_body(fake_mscd *f, const char *what, const ProtobufCMessage *body);

/* Shorthands for fake_mscd_body (or an error). */
void fake_mscd_error(fake_mscd *f, Msc__ErrorCode code, const char *message);
void fake_mscd_hello(fake_mscd *f, uint32_t version, uint32_t max_frame);
void fake_mscd_ping(fake_mscd *f);
/* digests: n * 32 bytes, the ones the server "lacks". */
void fake_mscd_missing(fake_mscd *f, const uint8_t *digests, size_t n);
/* Any digests, of any length, to play a server that breaks the rules. */
void fake_mscd_missing_raw(fake_mscd *f, ProtobufCBinaryData *d, size_t n);
void fake_mscd_put(fake_mscd *f, const uint8_t *sha, size_t shalen, uint32_t vertices,
                   uint32_t faces);
void fake_mscd_submit(fake_mscd *f, const char *job_id);
void fake_mscd_status(fake_mscd *f, Msc__JobStatus *job);
void fake_mscd_fetch(fake_mscd *f, Msc__Result *result);
void fake_mscd_list(fake_mscd *f, Msc__JobStatus **jobs, size_t n);

/* Runs the script on one end of a socketpair; returns the client's end. */
int fake_mscd_start_pair(fake_mscd *f);

/* Runs the script on the first connection to a loopback listener; addr gets
 * "127.0.0.1:PORT". */
void fake_mscd_start_tcp(fake_mscd *f, char *addr, size_t addrlen);

/* "127.0.0.1:PORT" of a loopback port nobody listens on (free a moment
 * ago), for connection-refused tests. */
void fake_mscd_refused_addr(char *addr, size_t addrlen);

/* Waits for the script to end: after its last step the fake server closes
 * the connection; a step still waiting for a request ends when the client
 * closes. */
void fake_mscd_stop(fake_mscd *f);

/* The i-th request received (unpacked; NULL when it did not parse or never
 * came), and how many came. Valid until fake_mscd_free. */
size_t fake_mscd_nrequests(const fake_mscd *f);
const Msc__Request *fake_mscd_request(const fake_mscd *f, size_t i);

void fake_mscd_free(fake_mscd *f);

/* Packs r with the 4-byte big-endian length in front; *len gets the total. */
uint8_t *fake_mscd_frame(const Msc__Response *r, size_t *len);

#endif
