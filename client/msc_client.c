/* The client end of the msc protocol (proto/README.md): connecting with a
 * timeout, hello, and one function per request. Each sends one Request
 * frame, reads one Response frame and checks it before anything in it is
 * used; after a protocol failure the stream position is unknown, so the
 * connection refuses further calls instead of misreading later frames. */
#include "msc_client.h"

#include "file_read.h"
#include "frame.h"
#include "sha256.h"
#include "text_rules.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

struct msc_client {
    int fd;
    int broken;         /* set after a protocol failure */
    int timeout_ms;
    uint32_t max_frame; /* the server's limit on requests, from hello */
    uint32_t max_status_wait_ms; /* from hello; 0: no long polls */
    char label[280];    /* the peer, for messages */
};

/* Grace period for reading the server's explanation after a failed send
 * (it refuses an oversized frame with LIMIT_EXCEEDED and closes). */
#define EXPLAIN_TIMEOUT_MS 1000

/* ---- connecting ---- */

/* "HOST:PORT", "HOST", "[V6]:PORT", or a bare IPv6 address. */
static int split_addr(const char *addr, char *host, size_t hostlen, char *port,
                      size_t portlen)
{
    const char *h = addr, *p = NULL;
    size_t hl;
    if (addr[0] == '[') {
        const char *close = strchr(addr, ']');
        if (!close || (close[1] && close[1] != ':'))
            return -1;
        h = addr + 1;
        hl = (size_t)(close - h);
        p = close[1] ? close + 2 : NULL;
    } else {
        const char *colon = strchr(addr, ':');
        if (colon && !strchr(colon + 1, ':')) {
            hl = (size_t)(colon - addr);
            p = colon + 1;
        } else {
            hl = strlen(addr);
        }
    }
    if (hl == 0 || hl >= hostlen)
        return -1;
    memcpy(host, h, hl);
    host[hl] = '\0';
    if (!p) {
        snprintf(port, portlen, "%d", MSC_DEFAULT_PORT);
        return 0;
    }
    size_t pl = strlen(p);
    if (pl == 0 || pl > 5 || pl >= portlen || strspn(p, "0123456789") != pl)
        return -1;
    long v = strtol(p, NULL, 10);
    if (v < 1 || v > 65535)
        return -1;
    memcpy(port, p, pl + 1);
    return 0;
}

/* strerror with a lowercase first letter, to read well after a colon. */
static const char *reason(int e, char *buf, size_t len)
{
    snprintf(buf, len, "%s", strerror(e));
    buf[0] = (char)tolower((unsigned char)buf[0]);
    return buf;
}

/* Returns a connected blocking socket, or -1 with errno set. */
static int connect_one(const struct addrinfo *ai, int timeout_ms)
{
    int fd = socket(ai->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK,
                    ai->ai_protocol);
    if (fd < 0)
        return -1;
    int e = 0;
    if (connect(fd, ai->ai_addr, ai->ai_addrlen) < 0) {
        e = errno;
        if (e == EINPROGRESS) {
            struct pollfd pfd = {.fd = fd, .events = POLLOUT};
            int pr;
            do
                pr = poll(&pfd, 1, timeout_ms);
            while (pr < 0 && errno == EINTR);
            socklen_t sl = sizeof e;
            if (pr == 0)
                e = ETIMEDOUT;
            else if (pr < 0 || getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &sl) < 0)
                e = errno;
        }
    }
    if (e == 0 && fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) < 0)
        e = errno;
    if (e) {
        close(fd);
        errno = e;
        return -1;
    }
    return fd;
}

int msc_client_connect(const char *addr, int timeout_ms, msc_client **out,
                       msc_client_err *err)
{
    *out = NULL;
    if (!addr)
        addr = MSC_CLIENT_DEFAULT_SERVER;
    char host[256], port[8], why[128];
    if (split_addr(addr, host, sizeof host, port, sizeof port))
        return msc_client_fail(err, MSC_CLIENT_EINPUT,
                               "bad server address '%.200s': expected HOST:PORT "
                               "with a port from 1 to 65535", addr);
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM,
                             .ai_flags = AI_NUMERICSERV};
    struct addrinfo *res = NULL;
    int gr = getaddrinfo(host, port, &hints, &res);
    if (gr)
        return msc_client_fail(err, MSC_CLIENT_ECONNECT,
                               "cannot resolve '%s': %s (set --server or MSC_SERVER)",
                               host, gr == EAI_SYSTEM ? reason(errno, why, sizeof why)
                                                      : gai_strerror(gr));
    int fd = -1, e = 0;
    for (const struct addrinfo *ai = res; ai && fd < 0; ai = ai->ai_next) {
        fd = connect_one(ai, timeout_ms);
        if (fd < 0)
            e = errno;
    }
    freeaddrinfo(res);
    if (fd < 0)
        return msc_client_fail(err, MSC_CLIENT_ECONNECT,
                               "cannot connect to %s: %s (is mscd running? set "
                               "--server or MSC_SERVER)", addr,
                               reason(e, why, sizeof why));
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    *out = msc_client_from_fd(fd, addr);
    if (!*out)
        return msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
    return MSC_CLIENT_OK;
}

msc_client *msc_client_from_fd(int fd, const char *label)
{
    msc_client *c = calloc(1, sizeof *c);
    if (!c) {
        close(fd);
        return NULL;
    }
    c->fd = fd;
    c->max_frame = MSC_DEFAULT_MAX_FRAME;
    snprintf(c->label, sizeof c->label, "%s", label ? label : "mscd");
    msc_client_set_timeout(c, MSC_CLIENT_IO_TIMEOUT_MS);
    return c;
}

void msc_client_set_timeout(msc_client *c, int io_timeout_ms)
{
    c->timeout_ms = io_timeout_ms;
    /* Sends block when the server stops reading: bound them too (ignored
     * when fd is not a socket). */
    struct timeval tv = {0};
    if (io_timeout_ms > 0) {
        tv.tv_sec = io_timeout_ms / 1000;
        tv.tv_usec = (io_timeout_ms % 1000) * 1000;
    }
    setsockopt(c->fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

void msc_client_close(msc_client *c)
{
    if (!c)
        return;
    close(c->fd);
    free(c);
}

/* ---- one request, one response ---- */

/* The peer, judged by the 4 bytes where an answer's length should be, when
 * they announce more than any mscd answer: 4 bytes of text (any, as a
 * length, is over 500 MB) are another server's greeting or reply, e.g.
 * "HTTP/1.1 400" or python's "<!DOCTYPE". NULL when they are not text. */
static const char *peer_said(uint32_t len, char *buf, size_t buflen)
{
    char b[5] = {(char)(len >> 24), (char)(len >> 16), (char)(len >> 8), (char)len, 0};
    for (int i = 0; i < 4; i++)
        if (!isprint((unsigned char)b[i]) && !isspace((unsigned char)b[i]))
            return NULL;
    if (strcmp(b, "HTTP") == 0 || b[0] == '<')
        return "it answered like HTTP";
    for (int i = 0; i < 4; i++)
        if (isspace((unsigned char)b[i]))
            b[i] = ' ';
    snprintf(buf, buflen, "it answered with text starting '%s'", b);
    return buf;
}

static int frame_fail(msc_client *c, int rc, uint32_t len, const char *what,
                      msc_client_err *err)
{
    c->broken = 1;
    switch (rc) {
    case MSC_FRAME_EOF:
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%s closed the connection without answering the "
                               "%s request", c->label, what);
    case MSC_FRAME_TIMEOUT:
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%s did not answer the %s request within %d s",
                               c->label, what, c->timeout_ms / 1000);
    case MSC_FRAME_TOO_LARGE: {
        char text[64];
        const char *said = peer_said(len, text, sizeof text);
        if (said)
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "%s is not an mscd (%s); check --server or "
                                   "MSC_SERVER", c->label, said);
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%s announced a %u-byte answer to the %s request, "
                               "over the client's limit of %u bytes (is it an "
                               "mscd?)", c->label, len, what, MSC_DEFAULT_MAX_FRAME);
    }
    case MSC_FRAME_NOMEM:
        return msc_client_fail(err, MSC_CLIENT_ENOMEM,
                               "out of memory for a %u-byte answer from %s", len,
                               c->label);
    default:
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "the connection to %s broke while reading the "
                               "answer to the %s request", c->label, what);
    }
}

static int server_fail(msc_client *c, const Msc__Error *e, msc_client_err *err)
{
    char code[40], text[sizeof err->msg];
    if (!msc_client_enum_name(&msc__error_code__descriptor, e->code, NULL, code,
                              sizeof code))
        snprintf(code, sizeof code, "error %d", (int)e->code);
    msc_client_sanitize(e->message, text, sizeof text);
    /* The server closes after these (proto/README.md, "Hello first"). */
    if (e->code == MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED ||
        e->code == MSC__ERROR_CODE__ERROR_CODE_UNSUPPORTED_VERSION)
        c->broken = 1;
    msc_client_fail(err, MSC_CLIENT_ESERVER, "%s", text[0] ? text : code);
    if (err)
        err->server_code = e->code;
    return MSC_CLIENT_ESERVER;
}

static int read_response(msc_client *c, int timeout_ms, const char *what,
                         Msc__Response **out, msc_client_err *err)
{
    uint8_t *buf;
    uint32_t len;
    int rc = msc_frame_read(c->fd, MSC_DEFAULT_MAX_FRAME, timeout_ms, &buf, &len);
    if (rc)
        return frame_fail(c, rc, len, what, err);
    *out = msc__response__unpack(NULL, len, buf);
    free(buf);
    if (!*out) {
        c->broken = 1;
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%s answered the %s request with %u bytes that are "
                               "not an msc Response (is it an mscd of protocol %d?)",
                               c->label, what, len, MSC_PROTOCOL_VERSION);
    }
    return MSC_CLIENT_OK;
}

/* The member `what` of the body oneof of msc.Request or msc.Response. The
 * two oneofs name their members alike (hello, ping, missing, ...), so one
 * name says both what to send and what must come back. */
static const ProtobufCFieldDescriptor *body_field(const ProtobufCMessageDescriptor *d,
                                                  const char *what)
{
    const ProtobufCFieldDescriptor *f =
        protobuf_c_message_descriptor_get_field_by_name(d, what);
    return f && (f->flags & PROTOBUF_C_FIELD_FLAG_ONEOF) ? f : NULL;
}

/* Sends the Request whose body is `body`, the message of member `what`
 * (e.g. "put_mesh" and an Msc__PutMeshRequest), and reads the answer,
 * which must carry the Response member of the same name; what also names
 * the request in messages. *out is the caller's to free. */
static int call(msc_client *c, const char *what, const ProtobufCMessage *body,
                Msc__Response **out, msc_client_err *err)
{
    *out = NULL;
    if (c->broken)
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "the connection to %s is unusable after an "
                               "earlier error; connect again", c->label);
    const ProtobufCFieldDescriptor *q = body_field(&msc__request__descriptor, what),
                                   *a = body_field(&msc__response__descriptor, what);
    if (!q || !a)
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "no request '%s' in "
                               "protocol %d", what, MSC_PROTOCOL_VERSION);
    Msc__Request req = MSC__REQUEST__INIT;
    req.body_case = (Msc__Request__BodyCase)q->id;
    /* The union's members are all pointers to messages, and a message
     * begins with its ProtobufCMessage (C11 6.7.2.1p15, 6.2.5p28). */
    memcpy((char *)&req + q->offset, &body, sizeof body);
    size_t n = msc__request__get_packed_size(&req);
    if (n > c->max_frame)
        return msc_client_fail(err, MSC_CLIENT_EINPUT,
                               "the %s request would be %zu bytes, over the "
                               "frame limit of %s (%u bytes)", what, n, c->label,
                               c->max_frame);
    uint8_t *buf = malloc(n ? n : 1);
    if (!buf)
        return msc_client_fail(err, MSC_CLIENT_ENOMEM,
                               "out of memory for a %zu-byte %s request", n, what);
    msc__request__pack(&req, buf);
    int rc = msc_frame_write(c->fd, buf, (uint32_t)n);
    free(buf);
    Msc__Response *resp = NULL;
    if (rc) {
        /* The server may have refused the frame and said why before closing. */
        msc_client_err ignored;
        if (read_response(c, EXPLAIN_TIMEOUT_MS, what, &resp, &ignored) == 0 &&
            resp->error) {
            rc = server_fail(c, resp->error, err);
            msc__response__free_unpacked(resp, NULL);
            c->broken = 1;
            return rc;
        }
        msc__response__free_unpacked(resp, NULL);
        c->broken = 1;
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "lost the connection to %s while sending the %s "
                               "request", c->label, what);
    }
    rc = read_response(c, c->timeout_ms, what, &resp, err);
    if (rc)
        return rc;
    if (resp->error && !resp->error->has_code) {
        msc__response__free_unpacked(resp, NULL);
        c->broken = 1;
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%s answered the %s request with an error without "
                               "a code", c->label, what);
    }
    if (resp->error) {
        rc = server_fail(c, resp->error, err);
        msc__response__free_unpacked(resp, NULL);
        return rc;
    }
    if (resp->body_case != (Msc__Response__BodyCase)a->id) {
        msc__response__free_unpacked(resp, NULL);
        c->broken = 1;
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%s answered the %s request with a different kind "
                               "of response (a newer or different protocol?)",
                               c->label, what);
    }
    *out = resp;
    return MSC_CLIENT_OK;
}

static int bad_answer(msc_client *c, msc_client_err *err, const char *what,
                      const char *why)
{
    c->broken = 1;
    return msc_client_fail(err, MSC_CLIENT_EPROTO,
                           "%s sent an invalid answer to the %s request: %s",
                           c->label, what, why);
}

/* Checks what a JobStatus says before anyone shows or acts on it. want_id:
 * the job asked about, or NULL (list). */
static const char *job_status_problem(const Msc__JobStatus *js, const char *want_id)
{
    char b[32];
    if (!msc_job_id_ok(js->job_id))
        return "malformed job id";
    if (!js->has_state)
        return "no job state";
    if (want_id && strcmp(js->job_id, want_id) != 0)
        return "status of a different job";
    if (!msc_client_enum_name(&msc__job_state__descriptor, js->state, NULL, b, sizeof b))
        return "unknown job state";
    if (js->has_stage &&
        !msc_client_enum_name(&msc__stage__descriptor, js->stage, NULL, b, sizeof b))
        return "unknown stage";
    if (js->params &&
        (!msc_client_enum_name(&msc__method__descriptor, js->params->method, NULL, b, sizeof b) ||
         !msc_client_enum_name(&msc__geodesic__descriptor, js->params->geodesic, NULL, b, sizeof b) ||
         !msc_client_enum_name(&msc__variant__descriptor, js->params->variant, NULL, b, sizeof b)))
        return "unknown method, geodesic or variant";
    return NULL;
}

static int check_job_id_arg(const char *job_id, msc_client_err *err)
{
    if (msc_job_id_ok(job_id))
        return MSC_CLIENT_OK;
    char shown[64];
    msc_client_sanitize(job_id, shown, sizeof shown);
    return msc_client_fail(err, MSC_CLIENT_EINPUT,
                           "'%s' is not a job id (1 to %d letters, digits, "
                           "'_' or '-')", shown, MSC_JOB_ID_MAX_BYTES);
}

/* ---- the requests ---- */

int msc_client_hello(msc_client *c, const char *token, const char *client_name,
                     Msc__HelloResponse **out, msc_client_err *err)
{
    Msc__HelloRequest h = MSC__HELLO_REQUEST__INIT;
    h.has_protocol_version = 1;
    h.protocol_version = MSC_PROTOCOL_VERSION;
    h.token = (char *)token;
    h.client = (char *)client_name;
    Msc__Response *resp;
    int rc = call(c, "hello", &h.base, &resp, err);
    if (rc)
        return rc;
    Msc__HelloResponse *hr = resp->hello;
    if (!hr->has_protocol_version || !hr->server) {
        msc__response__free_unpacked(resp, NULL);
        return bad_answer(c, err, "hello", "no protocol version or server name");
    }
    if (hr->protocol_version != MSC_PROTOCOL_VERSION) {
        char why[96];
        snprintf(why, sizeof why, "it speaks protocol %u, this client %d",
                 hr->protocol_version, MSC_PROTOCOL_VERSION);
        msc__response__free_unpacked(resp, NULL);
        return bad_answer(c, err, "hello", why);
    }
    if (hr->has_max_frame && hr->max_frame > 0)
        c->max_frame = hr->max_frame;
    c->max_status_wait_ms =
        hr->has_max_status_wait_ms ? hr->max_status_wait_ms : 0;
    if (out) {
        *out = hr;
        resp->hello = NULL;
    }
    msc__response__free_unpacked(resp, NULL);
    return MSC_CLIENT_OK;
}

double msc_client_mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

int msc_client_ping(msc_client *c, double *rtt_ms, msc_client_err *err)
{
    Msc__PingRequest p = MSC__PING_REQUEST__INIT;
    Msc__Response *resp;
    double t0 = msc_client_mono_s();
    int rc = call(c, "ping", &p.base, &resp, err);
    if (rc)
        return rc;
    if (rtt_ms)
        *rtt_ms = (msc_client_mono_s() - t0) * 1e3;
    msc__response__free_unpacked(resp, NULL);
    return MSC_CLIENT_OK;
}

/* The digests as protobuf bytes fields pointing into digests (no copy). */
static ProtobufCBinaryData *digest_fields(const uint8_t *digests, size_t n)
{
    ProtobufCBinaryData *b = malloc((n ? n : 1) * sizeof *b);
    for (size_t i = 0; b && i < n; i++) {
        b[i].len = MSC_SHA256_LEN;
        b[i].data = (uint8_t *)digests + i * MSC_SHA256_LEN;
    }
    return b;
}

int msc_client_missing(msc_client *c, const uint8_t *digests, size_t n,
                       unsigned char *lacking, msc_client_err *err)
{
    Msc__MissingRequest m = MSC__MISSING_REQUEST__INIT;
    m.n_sha256 = n;
    m.sha256 = digest_fields(digests, n);
    if (!m.sha256)
        return msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
    Msc__Response *resp;
    int rc = call(c, "missing", &m.base, &resp, err);
    free(m.sha256);
    if (rc)
        return rc;
    const Msc__MissingResponse *mr = resp->missing;
    memset(lacking, 0, n);
    if (mr->n_sha256 > n)
        rc = bad_answer(c, err, "missing", "more digests than were asked about");
    /* O(n * answers) compares; collections are small next to their meshes. */
    for (size_t j = 0; !rc && j < mr->n_sha256; j++) {
        int found = 0;
        for (size_t i = 0; i < n && mr->sha256[j].len == MSC_SHA256_LEN; i++)
            if (memcmp(mr->sha256[j].data, digests + i * MSC_SHA256_LEN,
                       MSC_SHA256_LEN) == 0) {
                lacking[i] = 1;
                found = 1;
            }
        if (!found)
            rc = bad_answer(c, err, "missing", "a digest that was not asked about");
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

/* put_mesh; digest gets the SHA-256 of data, which the server must echo. */
static int put_mesh_digest(msc_client *c, const char *name, Msc__MeshFormat format,
                           const uint8_t *data, size_t len, uint8_t *digest,
                           Msc__PutMeshResponse **out, msc_client_err *err)
{
    if (len > UINT32_MAX)
        return msc_client_fail(err, MSC_CLIENT_EINPUT,
                               "%zu bytes is too large for one frame", len);
    msc_sha256_buf(data, len, digest);
    Msc__PutMeshRequest p = MSC__PUT_MESH_REQUEST__INIT;
    p.name = (char *)name;
    p.has_format = 1;
    p.format = format;
    p.has_data = 1;
    p.data.len = len;
    p.data.data = (uint8_t *)data;
    Msc__Response *resp;
    int rc = call(c, "put_mesh", &p.base, &resp, err);
    if (rc)
        return rc;
    const Msc__PutMeshResponse *pr = resp->put_mesh;
    if (!pr->has_vertices || !pr->has_faces)
        rc = bad_answer(c, err, "put_mesh", "no vertex or face count");
    else if (pr->sha256.len != MSC_SHA256_LEN ||
             memcmp(pr->sha256.data, digest, MSC_SHA256_LEN) != 0)
        rc = bad_answer(c, err, "put_mesh",
                        "it stored the mesh under a different SHA-256 than its bytes have");
    if (!rc && out) {
        *out = resp->put_mesh;
        resp->put_mesh = NULL;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_put_mesh(msc_client *c, const char *name, Msc__MeshFormat format,
                        const uint8_t *data, size_t len,
                        Msc__PutMeshResponse **out, msc_client_err *err)
{
    uint8_t digest[MSC_SHA256_LEN];
    return put_mesh_digest(c, name, format, data, len, digest, out, err);
}

/* Reads a whole regular file of at most one frame's worth; *data is
 * malloc'ed. */
static int read_file(const char *path, uint8_t **data, size_t *len,
                     msc_client_err *err)
{
    char why[128];
    switch (msc_read_file(path, UINT32_MAX, 0, data, len)) {
    case MSC_READ_OK:
        return MSC_CLIENT_OK;
    case MSC_READ_OPEN:
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "%s",
                               reason(errno, why, sizeof why));
    case MSC_READ_NOT_REGULAR:
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "not a regular file");
    case MSC_READ_TOO_LARGE:
        return msc_client_fail(err, MSC_CLIENT_EINPUT,
                               "%lld bytes is too large for one frame",
                               (long long)*len);
    case MSC_READ_NOMEM:
        return msc_client_fail(err, MSC_CLIENT_ENOMEM,
                               "out of memory for %zu bytes", *len);
    case MSC_READ_IO:
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "read error");
    default:
        return msc_client_fail(err, MSC_CLIENT_EINPUT,
                               "file shrank while being read");
    }
}

int msc_client_put_file(msc_client *c, const char *path, uint8_t *digest,
                        Msc__PutMeshResponse **out, msc_client_err *err)
{
    uint8_t *data, local[MSC_SHA256_LEN];
    size_t len = 0;
    int rc = read_file(path, &data, &len, err);
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    if (!rc) {
        /* AUTO: the server tells the format by the bytes; an extension
         * can be wrong (a PLY saved as x.obj). */
        rc = put_mesh_digest(c, base, MSC__MESH_FORMAT__MESH_FORMAT_AUTO, data,
                             len, digest ? digest : local, out, err);
        free(data);
    }
    if (rc && err && msc_client_err_is_file(err)) {
        /* The server names the file by the base name it was sent; the path
         * says more, so it takes that name's place. */
        size_t bl = strlen(base);
        if (rc == MSC_CLIENT_ESERVER && strncmp(err->msg, base, bl) == 0 &&
            strncmp(err->msg + bl, ": ", 2) == 0)
            memmove(err->msg, err->msg + bl + 2, strlen(err->msg + bl + 2) + 1);
        msc_client_err_prefix(err, "%s", path);
    }
    return rc;
}

int msc_client_err_is_connection(const msc_client_err *err)
{
    return err->status == MSC_CLIENT_ECONNECT ||
           err->status == MSC_CLIENT_EPROTO ||
           (err->status == MSC_CLIENT_ESERVER &&
            (err->server_code == MSC__ERROR_CODE__ERROR_CODE_SHUTTING_DOWN ||
             err->server_code == MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED));
}

int msc_client_err_is_file(const msc_client_err *err)
{
    return err->status == MSC_CLIENT_EINPUT ||
           (err->status == MSC_CLIENT_ESERVER &&
            (err->server_code == MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH ||
             err->server_code == MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED));
}

int msc_client_submit(msc_client *c, const uint8_t *digests, size_t n,
                      const char *const *names, const Msc__Params *params,
                      const char *job_name, Msc__SubmitResponse **out,
                      msc_client_err *err)
{
    *out = NULL;
    Msc__SubmitRequest s = MSC__SUBMIT_REQUEST__INIT;
    s.n_sha256 = n;
    s.sha256 = digest_fields(digests, n);
    if (!s.sha256)
        return msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
    s.n_names = names ? n : 0;
    s.names = (char **)names;
    s.params = (Msc__Params *)params;
    s.name = (char *)job_name;
    Msc__Response *resp;
    int rc = call(c, "submit", &s.base, &resp, err);
    free(s.sha256);
    if (rc)
        return rc;
    if (!msc_job_id_ok(resp->submit->job_id)) {
        rc = bad_answer(c, err, "submit", "malformed job id");
    } else {
        *out = resp->submit;
        resp->submit = NULL;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

/* status and cancel: a job id in, a checked JobStatus out. A status with
 * seen (what the caller last saw) is a long poll of up to wait_ms; NULL:
 * answered at once. */
static int job_call(msc_client *c, const char *job_id, int cancel,
                    const Msc__JobStatus *seen, uint32_t wait_ms,
                    Msc__JobStatus **out, msc_client_err *err)
{
    *out = NULL;
    int rc = check_job_id_arg(job_id, err);
    if (rc)
        return rc;
    Msc__StatusRequest sr = MSC__STATUS_REQUEST__INIT;
    Msc__CancelRequest cr = MSC__CANCEL_REQUEST__INIT;
    sr.job_id = cr.job_id = (char *)job_id;
    if (seen && wait_ms > 0) {
        sr.has_wait_ms = sr.has_seen_state = sr.has_seen_stage = 1;
        sr.has_seen_done = 1;
        sr.wait_ms = wait_ms;
        sr.seen_state = seen->state;
        sr.seen_stage = seen->stage;
        sr.seen_done = seen->done;
    }
    const char *what = cancel ? "cancel" : "status";
    Msc__Response *resp;
    rc = call(c, what, cancel ? &cr.base : &sr.base, &resp, err);
    if (rc)
        return rc;
    Msc__JobStatus **slot = cancel ? &resp->cancel->job : &resp->status->job;
    const char *why = *slot ? job_status_problem(*slot, job_id) : "no job status";
    if (why) {
        rc = bad_answer(c, err, what, why);
    } else {
        *out = *slot;
        *slot = NULL;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_status(msc_client *c, const char *job_id, Msc__JobStatus **out,
                      msc_client_err *err)
{
    return job_call(c, job_id, 0, NULL, 0, out, err);
}

int msc_client_status_change(msc_client *c, const char *job_id,
                             const Msc__JobStatus *seen, int wait_ms,
                             Msc__JobStatus **out, msc_client_err *err)
{
    uint32_t ms = wait_ms > 0 ? (uint32_t)wait_ms : 0;
    if (ms > c->max_status_wait_ms)
        ms = c->max_status_wait_ms;
    /* the answer must come within one wait for bytes */
    if (c->timeout_ms > 0 && ms > (uint32_t)c->timeout_ms / 2)
        ms = (uint32_t)c->timeout_ms / 2;
    return job_call(c, job_id, 0, seen, ms, out, err);
}

int msc_client_long_polls(const msc_client *c)
{
    return c->max_status_wait_ms > 0;
}

int msc_client_cancel(msc_client *c, const char *job_id, Msc__JobStatus **out,
                      msc_client_err *err)
{
    return job_call(c, job_id, 1, NULL, 0, out, err);
}

int msc_client_delete(msc_client *c, const char *job_id, msc_client_err *err)
{
    int rc = check_job_id_arg(job_id, err);
    if (rc)
        return rc;
    Msc__DeleteRequest q = MSC__DELETE_REQUEST__INIT;
    q.job_id = (char *)job_id;
    Msc__Response *resp;
    if ((rc = call(c, "delete", &q.base, &resp, err)))
        return rc;
    if (!resp->delete_->job_id || strcmp(resp->delete_->job_id, job_id) != 0)
        rc = bad_answer(c, err, "delete", "another job's id");
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_fetch(msc_client *c, const char *job_id, Msc__Result **out,
                     msc_client_err *err)
{
    *out = NULL;
    int rc = check_job_id_arg(job_id, err);
    if (rc)
        return rc;
    Msc__FetchRequest f = MSC__FETCH_REQUEST__INIT;
    f.job_id = (char *)job_id;
    Msc__Response *resp;
    rc = call(c, "fetch", &f.base, &resp, err);
    if (rc)
        return rc;
    Msc__Result *r = resp->fetch->result;
    msc_client_err why;
    if (!r || !r->job_id || strcmp(r->job_id, job_id) != 0)
        rc = bad_answer(c, err, "fetch", "the result of a different job");
    else if (msc_result_check(r, &why))
        rc = bad_answer(c, err, "fetch", why.msg);
    if (!rc) {
        *out = r;
        resp->fetch->result = NULL;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_vertex_map(msc_client *c, const char *job_id, uint32_t from,
                          uint32_t to, uint32_t nv_from, uint32_t nv_to,
                          uint32_t **out, int *cached, msc_client_err *err)
{
    *out = NULL;
    int rc = check_job_id_arg(job_id, err);
    if (rc)
        return rc;
    Msc__VertexMapRequest q = MSC__VERTEX_MAP_REQUEST__INIT;
    q.job_id = (char *)job_id;
    q.has_from = q.has_to = 1;
    q.from = from;
    q.to = to;
    Msc__Response *resp;
    if ((rc = call(c, "vertex_map", &q.base, &resp, err)))
        return rc;
    Msc__VertexMapResponse *v = resp->vertex_map;
    if (v->n_vertices != nv_from)
        rc = bad_answer(c, err, "vertex_map", "a map whose length is not the "
                        "vertex count of its shape");
    for (size_t i = 0; !rc && i < v->n_vertices; i++)
        if (v->vertices[i] >= nv_to)
            rc = bad_answer(c, err, "vertex_map", "a vertex id beyond its "
                            "shape's vertices");
    if (!rc) {
        *out = v->vertices;
        *cached = v->has_cached && v->cached;
        v->vertices = NULL;
        v->n_vertices = 0;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_geometry(msc_client *c, const char *job_id, uint32_t shape,
                        uint32_t nv, Msc__GeometryResponse **out,
                        msc_client_err *err)
{
    *out = NULL;
    int rc = check_job_id_arg(job_id, err);
    if (rc)
        return rc;
    Msc__GeometryRequest q = MSC__GEOMETRY_REQUEST__INIT;
    q.job_id = (char *)job_id;
    q.has_shape = 1;
    q.shape = shape;
    Msc__Response *resp;
    if ((rc = call(c, "geometry", &q.base, &resp, err)))
        return rc;
    Msc__GeometryResponse *g = resp->geometry;
    if (g->n_xyz != (size_t)nv * 3 || g->n_triangles % 3 != 0)
        rc = bad_answer(c, err, "geometry", "counts that do not fit the shape");
    for (size_t i = 0; !rc && i < g->n_xyz; i++)
        if (!isfinite(g->xyz[i]))
            rc = bad_answer(c, err, "geometry", "a non-finite coordinate");
    for (size_t i = 0; !rc && i < g->n_triangles; i++)
        if (g->triangles[i] >= nv)
            rc = bad_answer(c, err, "geometry", "a triangle beyond the vertices");
    if (!rc && g->has_reversed && g->reversed.len != g->n_triangles / 3)
        rc = bad_answer(c, err, "geometry", "a winding of another number of triangles");
    for (size_t i = 0; !rc && g->has_reversed && i < g->reversed.len; i++)
        if (g->reversed.data[i] > 1)
            rc = bad_answer(c, err, "geometry", "a winding flag other than 0 or 1");
    if (!rc) {
        *out = g;
        resp->geometry = NULL;
        resp->body_case = MSC__RESPONSE__BODY__NOT_SET;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_list(msc_client *c, unsigned limit, Msc__ListResponse **out,
                    msc_client_err *err)
{
    *out = NULL;
    Msc__ListRequest l = MSC__LIST_REQUEST__INIT;
    if (limit > 0) {
        l.has_limit = 1;
        l.limit = limit;
    }
    Msc__Response *resp;
    int rc = call(c, "list", &l.base, &resp, err);
    if (rc)
        return rc;
    for (size_t i = 0; !rc && i < resp->list->n_jobs; i++) {
        const char *why = job_status_problem(resp->list->jobs[i], NULL);
        if (why)
            rc = bad_answer(c, err, "list", why);
    }
    if (!rc) {
        *out = resp->list;
        resp->list = NULL;
    }
    msc__response__free_unpacked(resp, NULL);
    return rc;
}

int msc_client_stats(msc_client *c, Msc__StatsResponse **out, msc_client_err *err)
{
    *out = NULL;
    Msc__StatsRequest s = MSC__STATS_REQUEST__INIT;
    Msc__Response *resp;
    int rc = call(c, "stats", &s.base, &resp, err);
    if (rc)
        return rc;
    *out = resp->stats;
    resp->stats = NULL;
    msc__response__free_unpacked(resp, NULL);
    return MSC_CLIENT_OK;
}
