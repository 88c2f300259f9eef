/* Scripted fake mscd for the protocol tests (see fake_mscd.h). One thread,
 * one connection, no locking: the test reads the recorded requests only
 * after fake_mscd_stop has joined the thread. */
#include "fake_mscd.h"

#include "frame.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define FAKE_MAX_STEPS 64
#define FAKE_TIMEOUT_MS 10000 /* never reached by a passing test */

typedef struct step {
    uint8_t *bytes;
    size_t len;
    int close_after;
    uint32_t max_len; /* frame limit when reading the request; 0: default */
    int silent;       /* wait for the client to close */
} step;

struct fake_mscd {
    step steps[FAKE_MAX_STEPS];
    size_t nsteps;
    Msc__Request *requests[FAKE_MAX_STEPS];
    size_t nrequests;
    int listen_fd, fd;
    pthread_t thread;
    int running;
};

fake_mscd *fake_mscd_new(void)
{
    fake_mscd *f = calloc(1, sizeof *f);
    if (!f)
        abort();
    f->listen_fd = f->fd = -1;
    return f;
}

uint8_t *fake_mscd_frame(const Msc__Response *r, size_t *len)
{
    size_t n = msc__response__get_packed_size(r);
    uint8_t *b = malloc(n + 4);
    if (!b)
        abort();
    b[0] = (uint8_t)(n >> 24);
    b[1] = (uint8_t)(n >> 16);
    b[2] = (uint8_t)(n >> 8);
    b[3] = (uint8_t)n;
    msc__response__pack(r, b + 4);
    *len = n + 4;
    return b;
}

static step *add_step(fake_mscd *f)
{
    if (f->nsteps == FAKE_MAX_STEPS)
        abort();
    return &f->steps[f->nsteps++];
}

void fake_mscd_reply(fake_mscd *f, const Msc__Response *r)
{
    step *s = add_step(f);
    s->bytes = fake_mscd_frame(r, &s->len);
}

void fake_mscd_raw(fake_mscd *f, const void *bytes, size_t len, int close_after)
{
    step *s = add_step(f);
    s->bytes = malloc(len ? len : 1);
    if (!s->bytes)
        abort();
    if (len)
        memcpy(s->bytes, bytes, len);
    s->len = len;
    s->close_after = close_after;
}

void fake_mscd_body(fake_mscd *f, const char *what, const ProtobufCMessage *body)
{
    const ProtobufCFieldDescriptor *d =
        protobuf_c_message_descriptor_get_field_by_name(&msc__response__descriptor, what);
    if (!d)
        abort();
    Msc__Response r = MSC__RESPONSE__INIT;
    r.body_case = (Msc__Response__BodyCase)d->id;
    /* every member of the union is a pointer to a message (see call() in
     * client/msc_client.c) */
    memcpy((char *)&r + d->offset, &body, sizeof body);
    fake_mscd_reply(f, &r);
}

void fake_mscd_refuse_frame(fake_mscd *f, const Msc__Response *r)
{
    fake_mscd_reply(f, r);
    f->steps[f->nsteps - 1].close_after = 1;
    f->steps[f->nsteps - 1].max_len = 1;
}

void fake_mscd_error(fake_mscd *f, Msc__ErrorCode code, const char *message)
{
    Msc__Error e = MSC__ERROR__INIT;
    e.has_code = 1;
    e.code = code;
    e.message = (char *)message;
    Msc__Response r = MSC__RESPONSE__INIT;
    r.error = &e;
    fake_mscd_reply(f, &r);
}

void fake_mscd_hello(fake_mscd *f, uint32_t version, uint32_t max_frame)
{
    Msc__HelloResponse h = MSC__HELLO_RESPONSE__INIT;
    h.has_protocol_version = 1;
    h.protocol_version = version;
    h.server = (char *)"mscd 0.1";
    h.has_max_frame = max_frame > 0;
    h.max_frame = max_frame;
    fake_mscd_body(f, "hello", &h.base);
}

void fake_mscd_ping(fake_mscd *f)
{
    Msc__PingResponse p = MSC__PING_RESPONSE__INIT;
    fake_mscd_body(f, "ping", &p.base);
}

void fake_mscd_missing_raw(fake_mscd *f, ProtobufCBinaryData *d, size_t n)
{
    Msc__MissingResponse m = MSC__MISSING_RESPONSE__INIT;
    m.n_sha256 = n;
    m.sha256 = d;
    fake_mscd_body(f, "missing", &m.base);
}

void fake_mscd_missing(fake_mscd *f, const uint8_t *digests, size_t n)
{
    ProtobufCBinaryData d[FAKE_MAX_STEPS];
    if (n > FAKE_MAX_STEPS)
        abort();
    for (size_t i = 0; i < n; i++) {
        d[i].len = 32;
        d[i].data = (uint8_t *)digests + 32 * i;
    }
    fake_mscd_missing_raw(f, d, n);
}

void fake_mscd_put(fake_mscd *f, const uint8_t *sha, size_t shalen, uint32_t vertices,
                   uint32_t faces)
{
    Msc__PutMeshResponse p = MSC__PUT_MESH_RESPONSE__INIT;
    p.has_sha256 = p.has_vertices = p.has_faces = 1;
    p.sha256.len = shalen;
    p.sha256.data = (uint8_t *)sha;
    p.vertices = vertices;
    p.faces = faces;
    fake_mscd_body(f, "put_mesh", &p.base);
}

void fake_mscd_submit(fake_mscd *f, const char *job_id)
{
    Msc__SubmitResponse s = MSC__SUBMIT_RESPONSE__INIT;
    s.job_id = (char *)job_id;
    fake_mscd_body(f, "submit", &s.base);
}

void fake_mscd_status(fake_mscd *f, Msc__JobStatus *job)
{
    Msc__StatusResponse s = MSC__STATUS_RESPONSE__INIT;
    s.job = job;
    fake_mscd_body(f, "status", &s.base);
}

void fake_mscd_fetch(fake_mscd *f, Msc__Result *result)
{
    Msc__FetchResponse fr = MSC__FETCH_RESPONSE__INIT;
    fr.result = result;
    fake_mscd_body(f, "fetch", &fr.base);
}

void fake_mscd_list(fake_mscd *f, Msc__JobStatus **jobs, size_t n)
{
    Msc__ListResponse l = MSC__LIST_RESPONSE__INIT;
    l.n_jobs = n;
    l.jobs = jobs;
    fake_mscd_body(f, "list", &l.base);
}

void fake_mscd_silence(fake_mscd *f)
{
    fake_mscd_raw(f, NULL, 0, 1);
    f->steps[f->nsteps - 1].silent = 1;
}

static void *serve(void *arg)
{
    fake_mscd *f = arg;
    if (f->listen_fd >= 0) {
        f->fd = accept(f->listen_fd, NULL, NULL);
        if (f->fd < 0)
            return NULL;
    }
    for (size_t i = 0; i < f->nsteps; i++) {
        const step *s = &f->steps[i];
        uint8_t *buf;
        uint32_t len;
        int rc = msc_frame_read(f->fd, s->max_len ? s->max_len : MSC_DEFAULT_MAX_FRAME,
                                FAKE_TIMEOUT_MS, &buf, &len);
        if (rc != MSC_FRAME_OK && rc != MSC_FRAME_TOO_LARGE)
            break;
        f->requests[f->nrequests++] = rc ? NULL : msc__request__unpack(NULL, len, buf);
        free(buf);
        size_t off = 0;
        while (off < s->len) {
            ssize_t w = send(f->fd, s->bytes + off, s->len - off, MSG_NOSIGNAL);
            if (w <= 0)
                break;
            off += (size_t)w;
        }
        if (s->silent) {
            char c;
            while (read(f->fd, &c, 1) > 0)
                ;
        }
        if (s->close_after)
            break;
    }
    close(f->fd);
    f->fd = -1;
    return NULL;
}

static void start(fake_mscd *f)
{
    if (pthread_create(&f->thread, NULL, serve, f))
        abort();
    f->running = 1;
}

int fake_mscd_start_pair(fake_mscd *f)
{
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv))
        abort();
    f->fd = sv[0];
    start(f);
    return sv[1];
}

void fake_mscd_start_tcp(fake_mscd *f, char *addr, size_t addrlen)
{
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t sl = sizeof sa;
    f->listen_fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (f->listen_fd < 0 || bind(f->listen_fd, (struct sockaddr *)&sa, sizeof sa) ||
        listen(f->listen_fd, 4) ||
        getsockname(f->listen_fd, (struct sockaddr *)&sa, &sl))
        abort();
    snprintf(addr, addrlen, "127.0.0.1:%u", ntohs(sa.sin_port));
    start(f);
}

void fake_mscd_refused_addr(char *addr, size_t addrlen)
{
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t sl = sizeof sa;
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || bind(fd, (struct sockaddr *)&sa, sizeof sa) ||
        getsockname(fd, (struct sockaddr *)&sa, &sl))
        abort();
    close(fd);
    snprintf(addr, addrlen, "127.0.0.1:%u", ntohs(sa.sin_port));
}

void fake_mscd_stop(fake_mscd *f)
{
    if (f->running)
        pthread_join(f->thread, NULL);
    f->running = 0;
    if (f->listen_fd >= 0)
        close(f->listen_fd);
    f->listen_fd = -1;
}

size_t fake_mscd_nrequests(const fake_mscd *f)
{
    return f->nrequests;
}

const Msc__Request *fake_mscd_request(const fake_mscd *f, size_t i)
{
    return i < f->nrequests ? f->requests[i] : NULL;
}

void fake_mscd_free(fake_mscd *f)
{
    if (!f)
        return;
    fake_mscd_stop(f);
    for (size_t i = 0; i < f->nsteps; i++)
        free(f->steps[i].bytes);
    for (size_t i = 0; i < f->nrequests; i++)
        msc__request__free_unpacked(f->requests[i], NULL);
    free(f);
}
