/* The listening socket and the accept loop. */
#ifndef MSCD_LISTENER_H
#define MSCD_LISTENER_H

#include <stddef.h>

#include "msc/error.h"
#include "daemon/mscd.h"

/* Binds and listens on addr ("HOST:PORT", "[IPV6]:PORT"; port 0 picks a
 * free one). A non-loopback address is refused (MSC_EINPUT) unless
 * have_token. bound gets the address actually bound, as "HOST:PORT". */
int listener_open(const char *addr, int have_token, int *fd, char *bound,
                  size_t boundlen, msc_err *err);

/* Accepts connections and hands them to conn_start until wake_fd becomes
 * readable (the signal handler writes to it). */
void listener_run(mscd_server *srv, int fd, int wake_fd);

#endif
