/* Per-connection threads. A connection can only hurt itself: a frame over
 * the limit, a frame that does not parse or a silent peer ends that
 * connection (or that request), nothing else. Blocking writes are bounded
 * by SO_SNDTIMEO, so a client that stops reading cannot pin a thread. */
#include "conn.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "frame.h"
#include "handlers.h"
#include "log.h"
#include "request_decode.h"

/* Connections over the limit still get an answer, up to this many more;
 * their first frame (a hello) is read only up to a small size, so they
 * cannot make the server hold large frames. */
#define OVERFLOW_SLOTS 16
#define OVERFLOW_TIMEOUT_MS 2000
#define OVERFLOW_MAX_FRAME 4096

typedef struct conn {
    mscd_server *srv;
    int fd;
    int slot;
    int over_limit;
    char peer[64];
} conn;

int conn_init(mscd_server *srv, msc_err *err)
{
    srv->conn_cap = srv->cfg.max_connections + OVERFLOW_SLOTS;
    srv->conn_fds = malloc((size_t)srv->conn_cap * sizeof *srv->conn_fds);
    if (!srv->conn_fds)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d connections",
                        srv->conn_cap);
    for (int i = 0; i < srv->conn_cap; i++)
        srv->conn_fds[i] = -1;
    srv->nconn = 0;
    pthread_mutex_init(&srv->conn_mu, NULL);
    pthread_cond_init(&srv->conn_cv, NULL);
    return MSC_OK;
}

void conn_fini(mscd_server *srv)
{
    free(srv->conn_fds);
    srv->conn_fds = NULL;
    pthread_mutex_destroy(&srv->conn_mu);
    pthread_cond_destroy(&srv->conn_cv);
}

/* Sends resp; NULL or an unpackable size sends a fixed INTERNAL error. */
static int send_response(int fd, const Msc__Response *resp)
{
    size_t n = resp ? msc__response__get_packed_size(resp) : 0;
    uint8_t *buf = n && n <= UINT32_MAX ? malloc(n) : NULL;
    if (!buf) {
        Msc__Error e = MSC__ERROR__INIT;
        e.code = MSC__ERROR_CODE__INTERNAL;
        e.message = "the server ran out of memory for this answer";
        Msc__Response r = MSC__RESPONSE__INIT;
        r.error = &e;
        uint8_t small[256];
        return msc_frame_write(fd, small,
                               (uint32_t)msc__response__pack(&r, small));
    }
    msc__response__pack(resp, buf);
    int rc = msc_frame_write(fd, buf, (uint32_t)n);
    free(buf);
    return rc;
}

static int send_error(int fd, Msc__ErrorCode code, const char *msg)
{
    Msc__Error e = MSC__ERROR__INIT;
    e.code = code;
    e.message = (char *)msg;
    Msc__Response r = MSC__RESPONSE__INIT;
    r.error = &e;
    return send_response(fd, &r);
}

/* Builds the answer to one frame. Returns 1 when the connection must be
 * closed after it. */
static int answer(conn *c, const uint8_t *buf, uint32_t len, int *hello_done,
                  Msc__Response *resp)
{
    mscd_server *srv = c->srv;
    Msc__ErrorCode first_code = srv->token ? MSC__ERROR_CODE__UNAUTHENTICATED
                                           : MSC__ERROR_CODE__BAD_REQUEST;
    Msc__Request *req;
    char why[512];
    int close_after = 0;
    int rc = request_decode(buf, len, &req, why, sizeof why);
    if (rc == REQUEST_BAD_STRING) {
        /* said plainly even before hello: it names a field, nothing more */
        handlers_error(resp, MSC__ERROR_CODE__BAD_REQUEST, "%s", why);
        close_after = !*hello_done;
    } else if (rc) {
        handlers_error(resp, *hello_done ? MSC__ERROR_CODE__BAD_REQUEST
                                         : first_code,
                       "the %u-byte frame is not an msc.Request of protocol "
                       "version %d (proto/msc.proto)", len,
                       MSC_PROTOCOL_VERSION);
        close_after = !*hello_done;
    } else if (req->body_case == MSC__REQUEST__BODY_HELLO) {
        if (*hello_done) {
            handlers_error(resp, MSC__ERROR_CODE__BAD_REQUEST, "second hello "
                           "on this connection; the first one holds");
        } else {
            close_after = handle_hello(srv, req->hello, resp, c->peer);
            *hello_done = !close_after;
        }
    } else if (!*hello_done) {
        handlers_error(resp, first_code, "the first request on a connection "
                       "must be hello%s", srv->token ? " with the token" : "");
        close_after = 1;
    } else {
        handlers_dispatch(srv, req, resp, c->peer);
    }
    if (req)
        msc__request__free_unpacked(req, NULL);
    return close_after;
}

static void serve(conn *c)
{
    mscd_server *srv = c->srv;
    int idle_ms = srv->cfg.idle_timeout_s * 1000, hello_done = 0;
    for (;;) {
        uint8_t *buf;
        uint32_t len;
        int rc = msc_frame_read(c->fd, srv->cfg.max_frame, idle_ms, &buf,
                                &len);
        if (rc == MSC_FRAME_TOO_LARGE) {
            char msg[256];
            snprintf(msg, sizeof msg, "request frame of %u bytes is over "
                     "this server's limit of %u bytes (mscd --max-frame); "
                     "send a smaller mesh or raise the limit", len,
                     srv->cfg.max_frame);
            mscd_log(NULL, "%s: %s; closing", c->peer, msg);
            send_error(c->fd, MSC__ERROR_CODE__LIMIT_EXCEEDED, msg);
            return;
        }
        if (rc == MSC_FRAME_TIMEOUT)
            mscd_log(NULL, "%s: idle for %d s; closing", c->peer,
                     srv->cfg.idle_timeout_s);
        else if (rc == MSC_FRAME_IO || rc == MSC_FRAME_NOMEM)
            mscd_log(NULL, "%s: %s; closing", c->peer, msc_frame_strerror(rc));
        if (rc)
            return;
        Msc__Response *resp = malloc(sizeof *resp);
        int close_after = 1;
        if (resp) {
            msc__response__init(resp);
            close_after = answer(c, buf, len, &hello_done, resp);
        }
        free(buf);
        rc = send_response(c->fd, resp);
        if (resp)
            msc__response__free_unpacked(resp, NULL);
        if (rc || close_after)
            return;
    }
}

/* Over the limit: answer the hello (or whatever comes first) and go. */
static void refuse_busy(conn *c)
{
    uint8_t *buf;
    uint32_t len;
    int rc = msc_frame_read(c->fd, OVERFLOW_MAX_FRAME, OVERFLOW_TIMEOUT_MS,
                            &buf, &len);
    free(buf);
    if (rc == MSC_FRAME_OK || rc == MSC_FRAME_TOO_LARGE) {
        char msg[160];
        snprintf(msg, sizeof msg, "the server has its maximum of %d "
                 "connections open; retry in a moment",
                 c->srv->cfg.max_connections);
        send_error(c->fd, MSC__ERROR_CODE__LIMIT_EXCEEDED, msg);
    }
}

static void unregister(conn *c)
{
    mscd_server *srv = c->srv;
    pthread_mutex_lock(&srv->conn_mu);
    srv->conn_fds[c->slot] = -1;
    srv->nconn--;
    pthread_cond_broadcast(&srv->conn_cv);
    pthread_mutex_unlock(&srv->conn_mu);
}

static void *conn_main(void *arg)
{
    conn *c = arg;
    if (c->over_limit)
        refuse_busy(c);
    else
        serve(c);
    unregister(c);
    close(c->fd);
    free(c);
    return NULL;
}

void conn_start(mscd_server *srv, int fd, const char *peer)
{
    conn *c = calloc(1, sizeof *c);
    if (!c) {
        close(fd);
        return;
    }
    c->srv = srv;
    c->fd = fd;
    snprintf(c->peer, sizeof c->peer, "%s", peer);
    c->slot = -1;
    pthread_mutex_lock(&srv->conn_mu);
    for (int i = 0; i < srv->conn_cap && c->slot < 0; i++)
        if (srv->conn_fds[i] < 0)
            c->slot = i;
    if (c->slot >= 0) {
        c->over_limit = srv->nconn >= srv->cfg.max_connections;
        srv->conn_fds[c->slot] = fd;
        srv->nconn++;
    }
    pthread_mutex_unlock(&srv->conn_mu);
    if (c->slot < 0) {
        mscd_log(NULL, "%s: refused: far over the connection limit", peer);
        close(fd);
        free(c);
        return;
    }
    if (c->over_limit)
        mscd_log(NULL, "%s: over the limit of %d connections; refusing",
                 peer, srv->cfg.max_connections);
    struct timeval tv = {.tv_sec = srv->cfg.idle_timeout_s};
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    /* A frame goes out as two writes (length, body); without this Nagle
     * holds the body back for the peer's delayed ACK, ~40 ms a response. */
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    pthread_attr_t at;
    pthread_t t;
    pthread_attr_init(&at);
    pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED);
    if (pthread_create(&t, &at, conn_main, c)) {
        mscd_log(NULL, "%s: cannot start a thread; closing", peer);
        unregister(c);
        close(fd);
        free(c);
    }
    pthread_attr_destroy(&at);
}

int conn_close_all(mscd_server *srv, int wait_s)
{
    struct timespec deadline;
    clock_gettime(CLOCK_REALTIME, &deadline);
    deadline.tv_sec += wait_s;
    pthread_mutex_lock(&srv->conn_mu);
    for (int i = 0; i < srv->conn_cap; i++)
        if (srv->conn_fds[i] >= 0)
            shutdown(srv->conn_fds[i], SHUT_RDWR);
    while (srv->nconn > 0 &&
           pthread_cond_timedwait(&srv->conn_cv, &srv->conn_mu, &deadline) !=
               ETIMEDOUT)
        ;
    int left = srv->nconn;
    pthread_mutex_unlock(&srv->conn_mu);
    return left;
}
