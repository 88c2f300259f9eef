/* Client connections: one thread per connection reading Request frames and
 * answering each with one Response (proto/README.md), hello first. */
#ifndef MSCD_CONN_H
#define MSCD_CONN_H

#include <stdint.h>

#include "msc.pb-c.h"
#include "daemon/mscd.h"

/* Prepares srv's connection registry for cfg.max_connections. */
int conn_init(mscd_server *srv, msc_err *err);
void conn_fini(mscd_server *srv);

/* Serves an accepted socket on a new thread (takes ownership of fd). Over
 * the connection limit the hello is answered with LIMIT_EXCEEDED; far over
 * it the socket is closed at once. */
void conn_start(mscd_server *srv, int fd, const char *peer);

/* Shuts every open connection's socket down (their threads then end after
 * the request they are in) and waits up to wait_s for them. Returns how many
 * are still open. */
int conn_close_all(mscd_server *srv, int wait_s);

/* Builds the answer to one request frame of a connection whose hello state
 * is *hello_done (updated) and whose token name is owner (owner_len bytes;
 * set by its hello): decoding, the hello rules, then the handlers.
 * *held: the bytes of srv->answers the answer holds (handlers_dispatch),
 * to be released once it is sent. Returns 1 when the connection must be
 * closed after it. Exposed for
 * tests/fuzz/fuzz_handlers.c, which feeds it frames without a socket. */
int conn_answer(mscd_server *srv, const char *peer, char *owner,
                size_t owner_len, const uint8_t *buf, uint32_t len,
                int *hello_done, Msc__Response *resp, size_t *held);

#endif
