/* One function per request type of proto/msc.proto. Each fills a Response
 * whose every part is malloc'ed, so the caller frees it all with
 * msc__response__free_unpacked(resp, NULL). */
#ifndef MSCD_HANDLERS_H
#define MSCD_HANDLERS_H

#include "msc.pb-c.h"
#include "daemon/mscd.h"

/* Sets resp->error (message formatted like printf). */
void handlers_error(Msc__Response *resp, Msc__ErrorCode code,
                    const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* The hello: protocol version, then the token when the server has one.
 * On success owner (of size n) gets the token's name, AUTH_DEFAULT_NAME on
 * a server without tokens. Returns 1 when the connection must be closed
 * after the answer. */
int handle_hello(mscd_server *srv, const Msc__HelloRequest *req,
                 Msc__Response *resp, const char *peer, char *owner,
                 size_t n);

/* Every request but hello (conn.c handles the hello state), on behalf of
 * owner: the jobs of other names are answered as if they did not exist.
 * *held grows by the bytes the answer took of srv->answers (results,
 * vertex maps and geometry), for the caller to release once it is sent. */
void handlers_dispatch(mscd_server *srv, const Msc__Request *req,
                       Msc__Response *resp, const char *peer,
                       const char *owner, size_t *held);

#endif
