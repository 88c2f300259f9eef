/* Per-connection threads. A connection can only hurt itself: a frame over
 * the limit, a frame that does not parse or a silent peer ends that
 * connection (or that request), nothing else. What a peer may cost is
 * bounded in time and memory (README: "Limits and deadlines"): the hello
 * must be whole within --hello-timeout of the accept, and be at most
 * MSCD_PRE_HELLO_MAX_FRAME bytes; every frame has a deadline that grows with its
 * size (inframe.c); frames held in memory draw on one budget shared by all
 * connections, and large ones are spooled to DATA/tmp as they arrive.
 * Answers have the same kind of deadline (outframe.c), so a client that
 * stops reading cannot pin a thread either.
 *
 * A thread per connection costs about 70 KB resident while it waits (60 KB
 * of it OpenBLAS's static thread-local storage, which every thread of the
 * process gets), so 2048 idle connections hold about 140 MB. An event loop
 * would save that, but would have to hand every request to a worker pool
 * anyway, since handlers block on SQLite and the mesh checker; threads
 * keep the handlers as they are. */
#include "net/conn.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "frame.h"
#include "requests/handlers.h"
#include "net/inframe.h"
#include "net/outframe.h"
#include "daemon/log.h"
#include "net/request_decode.h"

/* Connections over the limit still get an answer, up to this many more;
 * their first frame (a hello) is read only up to a small size and for a
 * short time, so they cannot make the server hold large frames. */
#define OVERFLOW_SLOTS 16
#define OVERFLOW_TIMEOUT_S 2.0
#define OVERFLOW_MAX_FRAME 4096

/* Before the hello nobody is known: a hello with a 4096-byte token is far
 * below this. */

/* Frames up to this size are read into memory (when the budget allows);
 * larger ones, meshes mostly, go through a spool file. */
#define MEMORY_MAX_FRAME (1u << 20)

/* A slot's connection: before its hello, past it, or closed to make room
 * (an evicted one stays in its slot until its thread is gone). At the
 * connection limit a new connection takes the place of the oldest that has
 * not said hello yet, so sockets that never authenticate cannot keep the
 * clients that do from connecting: a client says hello at once, so it is
 * never the oldest for long. */
enum { SLOT_PRE_HELLO, SLOT_GREETED, SLOT_EVICTED };

/* File descriptors kept for the database, blobs, the mesh checkers' pipes
 * and the listener, beyond one per connection. */
#define FD_RESERVE 128

typedef struct conn {
    mscd_server *srv;
    int fd;
    int slot;
    int over_limit;
    double accepted; /* mscd_mono() at accept: the hello deadline runs from it */
    char peer[64];
    char owner[MSCD_OWNER_MAX]; /* the hello's token name; "" before it */
} conn;

/* Raises the soft open-file limit to the hard one: each connection is a
 * socket, and one more file while it spools a large frame. Says so when
 * even the hard limit is short of what --max-connections needs. */
static void raise_fd_limit(int max_connections)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl))
        return;
    rlim_t soft = rl.rlim_cur;
    if (rl.rlim_cur < rl.rlim_max) {
        struct rlimit up = {.rlim_cur = rl.rlim_max, .rlim_max = rl.rlim_max};
        if (setrlimit(RLIMIT_NOFILE, &up) == 0)
            soft = rl.rlim_max;
    }
    rlim_t need = (rlim_t)max_connections + OVERFLOW_SLOTS + FD_RESERVE;
    if (soft < need)
        mscd_log(NULL, "the open-file limit is %llu (hard limit %llu); %d "
                 "connections need about %llu: raise it (ulimit -n, or "
                 "LimitNOFILE= in the systemd unit), or lower "
                 "--max-connections", (unsigned long long)soft,
                 (unsigned long long)rl.rlim_max, max_connections,
                 (unsigned long long)need);
}

static void free_slots(mscd_server *srv)
{
    free(srv->conn_fds);
    free(srv->conn_state);
    free(srv->conn_since);
    srv->conn_fds = NULL;
    srv->conn_state = NULL;
    srv->conn_since = NULL;
}

int conn_init(mscd_server *srv, msc_err *err)
{
    srv->conn_cap = srv->cfg.max_connections + OVERFLOW_SLOTS;
    srv->conn_fds = malloc((size_t)srv->conn_cap * sizeof *srv->conn_fds);
    srv->conn_state = calloc((size_t)srv->conn_cap, 1);
    srv->conn_since = calloc((size_t)srv->conn_cap, sizeof *srv->conn_since);
    if (!srv->conn_fds || !srv->conn_state || !srv->conn_since) {
        free_slots(srv);
        return msc_fail(err, MSC_ENOMEM, "no memory for %d connections",
                        srv->conn_cap);
    }
    for (int i = 0; i < srv->conn_cap; i++)
        srv->conn_fds[i] = -1;
    srv->nconn = 0;
    if (snprintf(srv->spool_dir, sizeof srv->spool_dir, "%s/tmp",
                 srv->cfg.data_dir) >= (int)sizeof srv->spool_dir) {
        free_slots(srv);
        return msc_fail(err, MSC_EINPUT, "--data-dir is too long");
    }
    pthread_mutex_init(&srv->conn_mu, NULL);
    pthread_cond_init(&srv->conn_cv, NULL);
    budget_init(&srv->frames, (size_t)srv->cfg.frame_memory);
    budget_init(&srv->answers, (size_t)srv->cfg.answer_memory);
    raise_fd_limit(srv->cfg.max_connections);
    return MSC_OK;
}

void conn_fini(mscd_server *srv)
{
    free_slots(srv);
    pthread_mutex_destroy(&srv->conn_mu);
    pthread_cond_destroy(&srv->conn_cv);
    budget_fini(&srv->frames);
    budget_fini(&srv->answers);
}

/* One answer frame, within the same kind of deadline as a request: a peer
 * that does not read its answers is closed, whatever the trickle. */
static int send_frame(conn *c, const uint8_t *buf, uint32_t n)
{
    const mscd_config *cfg = &c->srv->cfg;
    double allowed = cfg->frame_timeout_s + (double)n / cfg->frame_min_rate;
    int rc = outframe_write(c->fd, buf, n, mscd_mono() + allowed);
    if (rc == OUTFRAME_LATE)
        mscd_log(NULL, "%s: a %u-byte answer was not read within %.0f s "
                 "(--frame-timeout %d + size / --frame-min-rate %u); "
                 "closing", c->peer, n, allowed, cfg->frame_timeout_s,
                 cfg->frame_min_rate);
    return rc;
}

/* Sends resp; NULL or an unpackable size sends a fixed INTERNAL error. */
static int send_response(conn *c, const Msc__Response *resp)
{
    size_t n = resp ? msc__response__get_packed_size(resp) : 0;
    uint8_t *buf = n && n <= UINT32_MAX ? malloc(n) : NULL;
    if (!buf) {
        Msc__Error e = MSC__ERROR__INIT;
        e.has_code = 1;
        e.code = MSC__ERROR_CODE__ERROR_CODE_INTERNAL;
        e.message = "the server ran out of memory for this answer";
        Msc__Response r = MSC__RESPONSE__INIT;
        r.error = &e;
        uint8_t small[256];
        return send_frame(c, small, (uint32_t)msc__response__pack(&r, small));
    }
    msc__response__pack(resp, buf);
    int rc = send_frame(c, buf, (uint32_t)n);
    free(buf);
    return rc;
}

static int send_error(conn *c, Msc__ErrorCode code, const char *msg)
{
    Msc__Error e = MSC__ERROR__INIT;
    e.has_code = 1;
    e.code = code;
    e.message = (char *)msg;
    Msc__Response r = MSC__RESPONSE__INIT;
    r.error = &e;
    return send_response(c, &r);
}

int conn_answer(mscd_server *srv, const char *peer, char *owner,
                size_t owner_len, const uint8_t *buf, uint32_t len,
                int *hello_done, Msc__Response *resp, size_t *held)
{
    Msc__ErrorCode first_code = srv->tokens ? MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED
                                           : MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST;
    Msc__Request *req;
    char why[512];
    int close_after = 0;
    int rc = request_decode(buf, len, &req, why, sizeof why);
    if (rc == REQUEST_BAD_STRING) {
        /* said plainly even before hello: it names a field, nothing more */
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "%s", why);
        close_after = !*hello_done;
    } else if (rc) {
        handlers_error(resp, *hello_done ? MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST
                                         : first_code,
                       "the %u-byte frame is not an msc.Request of protocol "
                       "version %d (proto/msc.proto)", len,
                       MSC_PROTOCOL_VERSION);
        close_after = !*hello_done;
    } else if (req->body_case == MSC__REQUEST__BODY_HELLO) {
        if (*hello_done) {
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "second hello "
                           "on this connection; the first one holds");
        } else {
            close_after = handle_hello(srv, req->hello, resp, peer, owner,
                                       owner_len);
            *hello_done = !close_after;
        }
    } else if (!*hello_done) {
        handlers_error(resp, first_code, "the first request on a connection "
                       "must be hello%s", srv->tokens ? " with a token" : "");
        close_after = 1;
    } else {
        handlers_dispatch(srv, req, resp, peer, owner, held);
    }
    if (req)
        msc__request__free_unpacked(req, NULL);
    return close_after;
}

/* The rules for the next frame: before the hello, small and within the
 * hello deadline; after it, up to --max-frame, after at most --idle-timeout
 * of silence. */
static void next_rules(const conn *c, int hello_done, inframe_rules *r)
{
    mscd_server *srv = c->srv;
    const mscd_config *cfg = &srv->cfg;
    r->max_len = cfg->max_frame;
    r->cap = HUGE_VAL;
    if (!hello_done) {
        if (r->max_len > MSCD_PRE_HELLO_MAX_FRAME)
            r->max_len = MSCD_PRE_HELLO_MAX_FRAME;
        r->cap = c->accepted + cfg->hello_timeout_s;
    }
    r->first_byte_by = mscd_mono() + cfg->idle_timeout_s;
    r->base_s = cfg->frame_timeout_s;
    r->min_rate = cfg->frame_min_rate;
    r->memory_max = MEMORY_MAX_FRAME;
    r->bud = &srv->frames;
    r->spool_dir = srv->spool_dir;
}

/* Says why a frame read ended the connection: in the log, and to the peer
 * when the framing still allows an answer. */
static void report_read_failure(conn *c, int rc, const inframe *f,
                                const inframe_rules *r, int hello_done)
{
    mscd_server *srv = c->srv;
    const mscd_config *cfg = &srv->cfg;
    char msg[PATH_MAX + 400];
    switch (rc) {
    case INFRAME_EOF:
        return;
    case INFRAME_TOO_LARGE:
        if (!hello_done && f->len <= cfg->max_frame)
            snprintf(msg, sizeof msg, "a %u-byte frame before hello; frames "
                     "before hello are limited to %u bytes", f->len,
                     r->max_len);
        else
            snprintf(msg, sizeof msg, "request frame of %u bytes is over "
                     "this server's limit of %u bytes (mscd --max-frame); "
                     "send a smaller mesh or raise the limit", f->len,
                     cfg->max_frame);
        mscd_log(NULL, "%s: %s; closing", c->peer, msg);
        send_error(c, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED, msg);
        return;
    case INFRAME_IDLE:
        mscd_log(NULL, "%s: idle for %d s; closing", c->peer,
                 cfg->idle_timeout_s);
        return;
    case INFRAME_LATE:
        if (!hello_done)
            mscd_log(NULL, "%s: no hello within %d s (mscd --hello-timeout); "
                     "closing", c->peer, cfg->hello_timeout_s);
        else
            mscd_log(NULL, "%s: a %u-byte frame was not whole within %.0f s "
                     "of its first byte (--frame-timeout %d + size / "
                     "--frame-min-rate %u); closing", c->peer, f->len,
                     r->base_s + f->len / r->min_rate, cfg->frame_timeout_s,
                     cfg->frame_min_rate);
        return;
    case INFRAME_SPOOL:
        snprintf(msg, sizeof msg, "cannot keep a %u-byte request in %s: %s",
                 f->len, srv->spool_dir, strerror(f->spool_errno));
        mscd_log(NULL, "%s: %s; closing", c->peer, msg);
        send_error(c, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, msg);
        return;
    default:
        mscd_log(NULL, "%s: %s; closing", c->peer, inframe_strerror(rc));
        return;
    }
}

/* A slot's state, unless it was evicted meanwhile. */
static void set_state(conn *c, int state)
{
    mscd_server *srv = c->srv;
    pthread_mutex_lock(&srv->conn_mu);
    if (srv->conn_state[c->slot] != SLOT_EVICTED)
        srv->conn_state[c->slot] = (unsigned char)state;
    pthread_mutex_unlock(&srv->conn_mu);
}

static void serve(conn *c)
{
    mscd_server *srv = c->srv;
    int hello_done = 0;
    for (;;) {
        inframe_rules r;
        inframe f;
        next_rules(c, hello_done, &r);
        int rc = inframe_read(c->fd, &r, &f);
        if (rc) {
            report_read_failure(c, rc, &f, &r, hello_done);
            return;
        }
        Msc__Response *resp = malloc(sizeof *resp);
        int close_after = 1;
        size_t held = 0;
        if (resp) {
            msc__response__init(resp);
            int before = hello_done;
            close_after = conn_answer(c->srv, c->peer, c->owner,
                                      sizeof c->owner, f.buf, f.len,
                                      &hello_done, resp, &held);
            if (hello_done && !before)
                set_state(c, SLOT_GREETED);
        }
        /* The request and its decoded copy are gone: give the budget back
         * before a possibly slow send. */
        inframe_free(&f, &srv->frames);
        rc = send_response(c, resp);
        if (resp)
            msc__response__free_unpacked(resp, NULL);
        budget_release(&srv->answers, held); /* sent, or never will be */
        if (rc || close_after)
            return;
    }
}

/* Over the limit: answer the hello (or whatever comes first) and go. */
static void refuse_busy(conn *c)
{
    double now = mscd_mono();
    inframe_rules r = {.max_len = OVERFLOW_MAX_FRAME,
                       .first_byte_by = now + OVERFLOW_TIMEOUT_S,
                       .cap = now + OVERFLOW_TIMEOUT_S,
                       .base_s = OVERFLOW_TIMEOUT_S,
                       .min_rate = 1,
                       .memory_max = OVERFLOW_MAX_FRAME,
                       .bud = NULL, /* at most 16 x 4 KiB */
                       .spool_dir = c->srv->spool_dir};
    inframe f;
    int rc = inframe_read(c->fd, &r, &f);
    inframe_free(&f, NULL);
    if (rc == INFRAME_OK || rc == INFRAME_TOO_LARGE) {
        char msg[160];
        snprintf(msg, sizeof msg, "the server has its maximum of %d "
                 "connections open; retry in a moment",
                 c->srv->cfg.max_connections);
        send_error(c, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED, msg);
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

/* Under conn_mu: connections closed to make room, still in their slots. */
static int evicting(const mscd_server *srv)
{
    int n = 0;
    for (int i = 0; i < srv->conn_cap; i++)
        n += srv->conn_fds[i] >= 0 && srv->conn_state[i] == SLOT_EVICTED;
    return n;
}

/* Under conn_mu: the slot of the oldest connection yet to say hello, or -1. */
static int oldest_pre_hello(const mscd_server *srv)
{
    int best = -1;
    for (int i = 0; i < srv->conn_cap; i++)
        if (srv->conn_fds[i] >= 0 && srv->conn_state[i] == SLOT_PRE_HELLO &&
            (best < 0 || srv->conn_since[i] < srv->conn_since[best]))
            best = i;
    return best;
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
    c->accepted = mscd_mono();
    snprintf(c->peer, sizeof c->peer, "%s", peer);
    c->slot = -1;
    pthread_mutex_lock(&srv->conn_mu);
    for (int i = 0; i < srv->conn_cap && c->slot < 0; i++)
        if (srv->conn_fds[i] < 0)
            c->slot = i;
    int evicted = -1;
    if (c->slot >= 0) {
        /* the slots of connections closed to make room are free soon: only
         * at the limit are they counted out */
        c->over_limit = srv->nconn >= srv->cfg.max_connections &&
                        srv->nconn - evicting(srv) >= srv->cfg.max_connections;
        if (c->over_limit && (evicted = oldest_pre_hello(srv)) >= 0) {
            /* its thread sees the shutdown and frees the slot */
            shutdown(srv->conn_fds[evicted], SHUT_RDWR);
            srv->conn_state[evicted] = SLOT_EVICTED;
            srv->conn_evicted++;
            c->over_limit = 0;
        }
        srv->conn_fds[c->slot] = fd;
        srv->conn_state[c->slot] = SLOT_PRE_HELLO;
        srv->conn_since[c->slot] = c->accepted;
        srv->nconn++;
    }
    pthread_mutex_unlock(&srv->conn_mu);
    if (evicted >= 0)
        mscd_log(NULL, "%s: at the limit of %d connections; the oldest "
                 "connection that had not said hello was closed to make "
                 "room", peer, srv->cfg.max_connections);
    if (c->slot < 0) {
        mscd_log(NULL, "%s: refused: far over the connection limit", peer);
        close(fd);
        free(c);
        return;
    }
    if (c->over_limit)
        mscd_log(NULL, "%s: over the limit of %d connections; refusing",
                 peer, srv->cfg.max_connections);
    /* A frame goes out in one sendmsg (outframe.c), but a large one or a
     * slow reader splits it into several sends, and Nagle would hold each
     * tail back for the peer's delayed ACK, ~40 ms a response. */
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
    budget_close(&srv->frames); /* frames waiting to be read back give up */
    budget_close(&srv->answers); /* and answers waiting for room */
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
