/* msc client library: one connection to mscd speaking the protocol of
 * proto/README.md, plus the checks and writers for fetched results. Used by
 * msc-client; a pipeline can link build/libmscclient.a build/libmscproto.a
 * (and -lprotobuf-c -lnettle -ljansson) and call it directly.
 *
 * Every fallible call returns an msc_client_status and fills err with a
 * message a user can act on. Messages from the server are copied with
 * control characters replaced, so they are safe to print. Everything that
 * arrives from the network is checked before it is returned: counts, lengths,
 * indices, enum values, job ids.
 *
 * Structures returned as Msc__* pointers are owned by the caller and freed
 * with the matching protobuf-c function, e.g. msc__job_status__free_unpacked
 * (p, NULL). */
#ifndef MSC_CLIENT_H
#define MSC_CLIENT_H

#include <stddef.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>

#include "msc.pb-c.h"

#define MSC_CLIENT_DEFAULT_SERVER "127.0.0.1:7341"
#define MSC_CLIENT_CONNECT_TIMEOUT_MS 5000
#define MSC_CLIENT_IO_TIMEOUT_MS 120000 /* per wait for bytes, not per call */

enum msc_client_status {
    MSC_CLIENT_OK = 0,
    MSC_CLIENT_ECONNECT = 1, /* cannot resolve or connect to the server */
    MSC_CLIENT_EPROTO = 2,   /* connection lost or timed out, or a response
                                that breaks the protocol; the connection is
                                unusable afterwards */
    MSC_CLIENT_ESERVER = 3,  /* the server answered with an error: see
                                server_code (an Msc__ErrorCode) */
    MSC_CLIENT_EJOB = 4,     /* msc_client_wait: the job FAILED or was CANCELLED */
    MSC_CLIENT_EINPUT = 5,   /* a local argument or file is unusable */
    MSC_CLIENT_ENOMEM = 6,
    MSC_CLIENT_ESTOPPED = 7  /* msc_client_wait_job: the caller's stop flag */
};

typedef struct msc_client_err {
    int status;
    int server_code; /* Msc__ErrorCode when status is MSC_CLIENT_ESERVER, else 0 */
    char msg[512];
} msc_client_err;

typedef struct msc_client msc_client;

/* Connects to addr ("HOST:PORT", "HOST", "[IPV6]:PORT"; NULL means
 * MSC_CLIENT_DEFAULT_SERVER) within timeout_ms. Does not say hello. */
int msc_client_connect(const char *addr, int timeout_ms, msc_client **out,
                       msc_client_err *err);

/* Wraps an already connected stream socket (takes ownership of fd); label
 * names the peer in messages. NULL when out of memory (fd is then closed). */
msc_client *msc_client_from_fd(int fd, const char *label);

/* Bounds each wait for bytes from the server (default MSC_CLIENT_IO_TIMEOUT_MS). */
void msc_client_set_timeout(msc_client *c, int io_timeout_ms);

void msc_client_close(msc_client *c);

/* Must be the first call on a connection. token may be NULL. out may be NULL;
 * else *out gets the server's HelloResponse (its limits). */
int msc_client_hello(msc_client *c, const char *token, const char *client_name,
                     Msc__HelloResponse **out, msc_client_err *err);

/* Seconds on the monotonic clock: the client's one clock for timeouts,
 * round trips and progress estimates. */
double msc_client_mono_s(void);

/* rtt_ms: the round trip of one ping, in milliseconds. */
int msc_client_ping(msc_client *c, double *rtt_ms, msc_client_err *err);

/* digests: n * 32 bytes. lacking: n flags out, 1 where the server lacks
 * digest i. */
int msc_client_missing(msc_client *c, const uint8_t *digests, size_t n,
                       unsigned char *lacking, msc_client_err *err);

/* Uploads one mesh file's bytes. Checks that the server stored them under
 * their own SHA-256. out may be NULL. */
int msc_client_put_mesh(msc_client *c, const char *name, Msc__MeshFormat format,
                        const uint8_t *data, size_t len,
                        Msc__PutMeshResponse **out, msc_client_err *err);

/* Reads the file at path and uploads it, named by its base name, format
 * MESH_FORMAT_AUTO (the server reads it from the bytes). digest (may be NULL): the SHA-256 of the bytes sent, 32
 * bytes out. Errors about the file itself (msc_client_err_is_file) are
 * prefixed with path, which replaces the base name the server's message
 * may start with. */
int msc_client_put_file(msc_client *c, const char *path, uint8_t *digest,
                        Msc__PutMeshResponse **out, msc_client_err *err);

/* 1 when err is about the connection rather than the request: it could
 * not be made or broke (MSC_CLIENT_ECONNECT, MSC_CLIENT_EPROTO), or the
 * server is stopping or full (SHUTTING_DOWN, LIMIT_EXCEEDED at hello).
 * Trying again later on a new connection may work. */
int msc_client_err_is_connection(const msc_client_err *err);

/* 1 when err (from msc_client_put_file) is about the mesh file itself: it
 * is unreadable or over the frame limit (MSC_CLIENT_EINPUT), or the server
 * refused it (INVALID_MESH, LIMIT_EXCEEDED). */
int msc_client_err_is_file(const msc_client_err *err);

/* A job over n stored meshes in collection order. digests: n * 32 bytes.
 * names: n display names or NULL. params, job_name: may be NULL (defaults,
 * no name). *out: the answer, its job_id checked, and the shapes' warnings
 * (odd input); free with msc__submit_response__free_unpacked(*out, NULL). */
int msc_client_submit(msc_client *c, const uint8_t *digests, size_t n,
                      const char *const *names, const Msc__Params *params,
                      const char *job_name, Msc__SubmitResponse **out,
                      msc_client_err *err);

int msc_client_status(msc_client *c, const char *job_id, Msc__JobStatus **out,
                      msc_client_err *err);

/* A long poll: the job's status once its state, stage or done differ from
 * seen's, or after wait_ms (bounded by the server's max_status_wait_ms and
 * half the I/O timeout), whichever is first. With a server that does not
 * hold statuses (msc_client_long_polls 0), the same as msc_client_status. */
int msc_client_status_change(msc_client *c, const char *job_id,
                             const Msc__JobStatus *seen, int wait_ms,
                             Msc__JobStatus **out, msc_client_err *err);

/* 1 if the server holds a status until it changes (said in its hello). */
int msc_client_long_polls(const msc_client *c);

/* Called after every poll with the latest status. */
typedef void (*msc_client_progress_fn)(void *ctx, const Msc__JobStatus *st);

/* Polls status every poll_ms (<= 0: 250 ms), or long-polls it with a
 * daemon that holds statuses (msc_client_long_polls), until the job is
 * final. Returns
 * MSC_CLIENT_OK when DONE, MSC_CLIENT_EJOB (message: the job's error) when
 * FAILED or CANCELLED. out (may be NULL) gets the final status either way.
 * (msc_client_wait_job with only poll_ms and fn set.) */
int msc_client_wait(msc_client *c, const char *job_id, int poll_ms,
                    msc_client_progress_fn fn, void *ctx,
                    Msc__JobStatus **out, msc_client_err *err);

/* How msc_client_wait_job waits (wait_job.c). Zero means "not used" for
 * every member; ctx goes to every callback. */
#define MSC_CLIENT_RECONNECT_S 180
typedef struct msc_client_wait_opts {
    int poll_ms;                     /* <= 0: 250 ms */
    msc_client_progress_fn progress; /* after every poll */
    /* A connection lost while waiting (the daemon restarted, or its host
     * went away: jobs survive a restart) is opened again with reconnect,
     * backing off from 0.25 s to 5 s, for up to reconnect_s seconds per
     * outage (<= 0: MSC_CLIENT_RECONNECT_S). NULL: a lost connection ends
     * the wait. reconnect returns an msc_client_status, *out connected and
     * greeted on success. */
    int (*reconnect)(void *ctx, msc_client **out, msc_client_err *err);
    int reconnect_s;
    /* What the reconnecting does, a sentence for a person. */
    void (*note)(void *ctx, const char *text);
    /* Checked between polls and backoff steps (within 50 ms): once a
     * signal handler sets it, the wait ends with MSC_CLIENT_ESTOPPED. */
    volatile sig_atomic_t *stop;
    void *ctx;
} msc_client_wait_opts;

/* Waits for job_id on *c as msc_client_wait does, and as o says: across
 * reconnects (*c is then the new connection, or NULL when reconnecting
 * failed) and until *o->stop. Returns as msc_client_wait, or
 * MSC_CLIENT_ESTOPPED, or the error that ended the wait (after a
 * reconnect budget spent: the last one, saying so). */
int msc_client_wait_job(msc_client **c, const char *job_id,
                        const msc_client_wait_opts *o, Msc__JobStatus **out,
                        msc_client_err *err);

/* The result of a DONE job, already checked by msc_result_check. */
int msc_client_fetch(msc_client *c, const char *job_id, Msc__Result **out,
                     msc_client_err *err);

/* The per-vertex map of a finished job from shape `from` to shape `to`
 * (either order): *out gets nv_from vertex ids of shape `to` (malloc'ed;
 * the caller knows the counts from the fetched Result and they are checked
 * here), *cached whether the daemon had it kept. */
int msc_client_vertex_map(msc_client *c, const char *job_id, uint32_t from,
                          uint32_t to, uint32_t nv_from, uint32_t nv_to,
                          uint32_t **out, int *cached, msc_client_err *err);

/* The geometry of shape `shape` of a finished job, which has nv vertices
 * (from the fetched Result; checked, as are the triangles' vertex ids).
 * Free *out with msc__geometry_response__free_unpacked(*out, NULL). */
int msc_client_geometry(msc_client *c, const char *job_id, uint32_t shape,
                        uint32_t nv, Msc__GeometryResponse **out,
                        msc_client_err *err);

/* Coloured PLY output (result_ply.c): colours by position, rgb 3 bytes per
 * vertex of g; and g with those colours as binary PLY. */
void msc_ply_colours(const Msc__GeometryResponse *g, uint8_t *rgb);
int msc_ply_write(FILE *f, const Msc__GeometryResponse *g, const uint8_t *rgb,
                  msc_client_err *err);

/* Registered meshes (result_registered.c): a shape brought to the
 * reference shape's connectivity through the per-vertex map from the
 * reference (docs/cli.md, "Registered meshes", defines every figure). */
typedef struct msc_registered {
    size_t nv, nf;       /* the reference's */
    float *xyz;          /* nv*3: vertex v at the image of reference vertex v */
    float *stretch;      /* nv: incident edge lengths over the reference's,
                            -1 for a vertex on no triangle */
    uint32_t *triangles; /* nf*3: the reference's, wound outward when known */
    uint8_t *folded;     /* nf: 0 kept, 1 folded, 2 collapsed; NULL when a
                            winding is unknown (a shape not orientable) */
    size_t n_folded, n_collapsed;
} msc_registered;

/* The default reference: the shape of least total distortion to all the
 * others (ties: the lower index). r must pass msc_result_check. */
uint32_t msc_registered_reference(const Msc__Result *r);
/* out for shape k (geometry gk) on the reference (geometry gref) through
 * map (gref's vertex count entries, vertices of gk; NULL: k is the
 * reference). MSC_CLIENT_EINPUT out of memory; free with
 * msc_registered_free. */
int msc_registered_build(const Msc__GeometryResponse *gref,
                         const Msc__GeometryResponse *gk, const uint32_t *map,
                         msc_registered *out, msc_client_err *err);
void msc_registered_free(msc_registered *r);
/* out as binary PLY: x, y, z, stretch per vertex; the triangles with a
 * uchar folded each when known. */
int msc_registered_write_ply(FILE *f, const msc_registered *out,
                             msc_client_err *err);

/* Deletes a finished, failed or cancelled job with its result and kept
 * maps (the server refuses a queued or running one: cancel it first). */
int msc_client_delete(msc_client *c, const char *job_id, msc_client_err *err);

int msc_client_cancel(msc_client *c, const char *job_id, Msc__JobStatus **out,
                      msc_client_err *err);

/* limit: newest jobs first; 0 lets the server pick (100). */
int msc_client_list(msc_client *c, unsigned limit, Msc__ListResponse **out,
                    msc_client_err *err);

int msc_client_stats(msc_client *c, Msc__StatsResponse **out,
                     msc_client_err *err);

/* Checks a Result against proto/README.md "Results": M >= 2 shapes with
 * index m; every shape N extremities and N-hat samples (params), vertex ids
 * below its vertex count; M-1 path permutations of 0..N-1; M(M-1)/2 pair
 * maps in order (0,1),(0,2),...,(M-2,M-1), permutations of 0..N-1 and
 * 0..N-hat-1; finite distortions and timings. */
int msc_result_check(const Msc__Result *r, msc_client_err *err);

/* The JSON document of proto/README.md (schema in result_json.c), one line
 * plus a newline. r must pass msc_result_check (checked again). */
int msc_result_write_json(FILE *f, const Msc__Result *r, msc_client_err *err);

/* The CSV of proto/README.md (format in result_csv.c). */
int msc_result_write_csv(FILE *f, const Msc__Result *r, msc_client_err *err);

/* Fills err (if non-NULL) and returns status, so callers can
 * `return msc_client_fail(...)`. server_code is set to 0. */
int msc_client_fail(msc_client_err *err, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefixes the message already in err with "prefix: " (e.g. the file name). */
void msc_client_err_prefix(msc_client_err *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Copies s into out (size outlen, always NUL-terminated, truncated if
 * needed) with control characters replaced by '?', so text from the network
 * cannot drive a terminal. */
void msc_client_sanitize(const char *s, char *out, size_t outlen);

/* Lowercase name of an enum value without its enum's prefix (msc.proto
 * prefixes every value with its enum's name: METHOD_DP is "dp",
 * STAGE_PROFILE "profile"). strip is ignored (kept for callers that named
 * the prefix). Returns buf, or NULL when value is not one of desc's. */
const char *msc_client_enum_name(const ProtobufCEnumDescriptor *desc, int value,
                                 const char *strip, char *buf, size_t buflen);

/* The value named `name` without its prefix, any case ("sync" for
 * METHOD_SYNC); -1 when desc has none. */
int msc_client_enum_value(const ProtobufCEnumDescriptor *desc, const char *name,
                          int *out);

/* The HTML viewer of `msc-client view` (view_html.c): one self-contained
 * page with every shape of a job in the colours of msc_ply_colours (shape
 * 0 by position, the others through their maps to shape 0), a click
 * marking a point's images on all other shapes (through shape 0), pairs
 * flagged flip_suspect listed and outlined. Shapes over max_triangles are
 * decimated by vertex clustering for display; ids shown are the upload's.
 * msc_view_new borrows r (it must pass msc_result_check) until
 * msc_view_free; max_triangles 0 means MSC_VIEW_MAX_TRIANGLES. NULL when
 * out of memory. */
#define MSC_VIEW_MAX_TRIANGLES 3000
typedef struct msc_view msc_view;
msc_view *msc_view_new(const Msc__Result *r, uint32_t max_triangles);
/* Adds shape m, shape 0 first: g its geometry (msc_client_geometry), to0
 * its per-vertex map to shape 0 (V_m ids) and from0 the map from shape 0
 * to it (V_0 ids), both NULL for m == 0. Counts and ids are checked. The
 * caller may free g and the maps afterwards. */
int msc_view_add_shape(msc_view *v, uint32_t m, const Msc__GeometryResponse *g,
                       const uint32_t *to0, const uint32_t *from0, msc_client_err *err);
/* How many vertices and triangles of added shape m the page shows. */
void msc_view_shown(const msc_view *v, uint32_t m, uint32_t *vertices, size_t *triangles);
/* The page, once every shape is added. */
int msc_view_write_html(FILE *f, const msc_view *v, msc_client_err *err);
void msc_view_free(msc_view *v);

#endif
