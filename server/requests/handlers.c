/* Request handlers. Every string of a request arrives UTF-8 without NUL
 * bytes (checked on the wire, request_decode.h), so strlen and printing are
 * safe here. Everything else from the network is checked here before use:
 * digest lengths, names (msc_name_ok: no control characters), counts
 * against the limits, parameters with msc_params_check, enum values; mesh
 * bytes by the contained checker (meshcheck.h), never the client's word,
 * and their digest recomputed here. */
#include "requests/handlers.h"
#include "vertexmaps/vertexmaps.h"

#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "msc/mesh_orient.h"
#include "net/auth.h"
#include "datadir/blobs.h"
#include "frame.h"
#include "daemon/log.h"
#include "requests/pbconv.h"
#include "requests/shape_warnings.h"
#include "datadir/results.h"
#include "text_rules.h"

#define LIST_DEFAULT 100
#define LIST_MAX 1000

void handlers_error(Msc__Response *resp, Msc__ErrorCode code,
                    const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    Msc__Error *e = malloc(sizeof *e);
    if (!e)
        return;
    msc__error__init(e);
    e->has_code = 1;
    e->code = code;
    e->message = strdup(msg);
    resp->error = e;
}

_Static_assert(AUTH_NAME_MAX < MSCD_OWNER_MAX, "a token name fits a job's "
               "owner");

static Msc__ErrorCode code_for(int status, Msc__ErrorCode input_code)
{
    switch (status) {
    case MSC_EINPUT: return input_code;
    case MSC_ELIMIT: return MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED;
    default: return MSC__ERROR_CODE__ERROR_CODE_INTERNAL;
    }
}

static Msc__Range *range_new(uint32_t min, uint32_t max)
{
    Msc__Range *r = malloc(sizeof *r);
    if (!r)
        return NULL;
    msc__range__init(r);
    r->has_min = r->has_max = 1;
    r->min = min;
    r->max = max;
    return r;
}

/* What this server takes, from the constants it checks requests against
 * (msc/profile.h and msc/pipeline.h for parameters, its options for the
 * rest), so a client can check before sending. 0 if out of memory. */
static int announce_limits(const mscd_server *srv, Msc__HelloResponse *h)
{
    const mscd_config *c = &srv->cfg;
    h->has_max_frame = h->has_max_vertices = h->has_max_shapes = 1;
    h->max_frame = c->max_frame;
    h->max_vertices = (uint32_t)c->max_vertices;
    h->max_shapes = (uint32_t)c->max_shapes;
    /* N-hat is at least N, so at least N's minimum */
    h->extremities = range_new(MSC_MIN_EXT, MSC_MAX_EXT);
    h->samples = range_new(MSC_MIN_EXT, MSC_MAX_SAMPLES);
    h->keep = range_new(MSC_MIN_KEEP, MSC_MAX_KEEP);
    h->has_max_exhaustive_shapes = h->has_max_result_entries = 1;
    h->max_exhaustive_shapes = MSC_MAX_EXHAUSTIVE_SHAPES;
    h->max_result_entries = (uint64_t)MSC_MAX_RESULT_ENTRIES;
    h->has_max_hello_frame = h->has_hello_timeout_s = 1;
    h->has_idle_timeout_s = h->has_frame_timeout_s = h->has_frame_min_rate = 1;
    h->max_hello_frame = MSCD_PRE_HELLO_MAX_FRAME;
    h->hello_timeout_s = (uint32_t)c->hello_timeout_s;
    h->idle_timeout_s = (uint32_t)c->idle_timeout_s;
    h->frame_timeout_s = (uint32_t)c->frame_timeout_s;
    h->frame_min_rate = c->frame_min_rate;
    h->has_max_status_wait_ms = 1;
    h->max_status_wait_ms = MSCD_MAX_STATUS_WAIT_MS;
    msc_params d;
    msc_params_default(&d);
    h->defaults = pbconv_params_from_core(&d);
    return h->extremities && h->samples && h->keep && h->defaults;
}

int handle_hello(mscd_server *srv, const Msc__HelloRequest *req,
                 Msc__Response *resp, const char *peer, char *owner,
                 size_t n)
{
    if (!req->has_protocol_version ||
        req->protocol_version != MSC_PROTOCOL_VERSION) {
        /* Said so that the person running an old client knows what to do;
         * every version so far decodes this Error the same way. */
        if (req->has_protocol_version &&
            req->protocol_version < MSC_PROTOCOL_VERSION)
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_UNSUPPORTED_VERSION,
                           "this client speaks protocol version %u, mscd %s "
                           "speaks version %d: upgrade the client "
                           "(msc-client, or the Python package msc, of mscd "
                           "%s)", req->protocol_version, MSCD_VERSION,
                           MSC_PROTOCOL_VERSION, MSCD_VERSION);
        else
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_UNSUPPORTED_VERSION,
                           "protocol version %u is not spoken here; mscd %s "
                           "speaks version %d", req->protocol_version,
                           MSCD_VERSION, MSC_PROTOCOL_VERSION);
        return 1;
    }
    const char *name = srv->tokens ? auth_match(srv->tokens, req->token)
                                   : AUTH_DEFAULT_NAME;
    if (!name) {
        mscd_log(NULL, "%s: refused: %s token", peer,
                 req->token ? "wrong" : "no");
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED,
                       "%s: this server requires one of the tokens of its "
                       "--token-file; pass a file holding yours with "
                       "msc-client --token-file (or MSC_TOKEN_FILE)",
                       req->token ? "wrong token" : "no token given");
        return 1;
    }
    Msc__HelloResponse *h = malloc(sizeof *h);
    if (!h) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return 1;
    }
    msc__hello_response__init(h);
    h->has_protocol_version = 1;
    h->protocol_version = MSC_PROTOCOL_VERSION;
    h->server = strdup("mscd " MSCD_VERSION);
    if (!h->server || !announce_limits(srv, h)) {
        msc__hello_response__free_unpacked(h, NULL); /* what was set */
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL,
                       "out of memory");
        return 1;
    }
    resp->body_case = MSC__RESPONSE__BODY_HELLO;
    resp->hello = h;
    snprintf(owner, n, "%s", name);
    return 0;
}

static void handle_ping(Msc__Response *resp)
{
    Msc__PingResponse *p = malloc(sizeof *p);
    if (!p) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    msc__ping_response__init(p);
    resp->body_case = MSC__RESPONSE__BODY_PING;
    resp->ping = p;
}

/* A mesh counts as stored (for owner; NULL: for anyone) when its row exists
 * and its blob is whole: the
 * recorded size, and the digest when the file changed since it was last
 * verified (blobs_verify). A damaged copy counts as missing, so the client
 * uploads it again and put_mesh replaces it; nothing is removed here, a
 * re-upload may be writing the same path. */
static int mesh_stored(mscd_server *srv, const char *hex, const char *owner,
                       store_mesh *m, int *found, msc_err *err)
{
    char path[PATH_MAX], why[256];
    unsigned char digest[MSC_SHA256_LEN];
    long long mtime;
    int rc = owner ? store_get_owned_mesh(srv->st, hex, owner, m, found, err)
                   : store_get_mesh(srv->st, hex, m, found, err);
    if (rc || !*found)
        return rc;
    if (blobs_path(srv->cfg.data_dir, "blobs", hex, 1, path, sizeof path,
                   err) || msc_sha256_unhex(hex, digest)) {
        *found = 0;
        return MSC_OK;
    }
    blob_state b = blobs_verify(path, digest, m->bytes, m->mtime_ns, &mtime,
                                why, sizeof why);
    if (b != BLOB_OK) {
        if (b == BLOB_DAMAGED || m->bytes >= 0)
            mscd_log(NULL, "mesh %.12s (%s): the stored copy is %s: %s; "
                     "reported missing, so that it is uploaded again", hex,
                     m->name, b == BLOB_DAMAGED ? "damaged" : "gone", why);
        *found = 0;
        return MSC_OK;
    }
    msc_err werr;
    if (mtime != m->mtime_ns &&
        store_mesh_verified(srv->st, hex, mtime, &werr))
        mscd_log(NULL, "mesh %.12s: verification not recorded: %s", hex,
                 werr.msg);
    return MSC_OK;
}

/* The client was told these meshes are stored: keep them out of the
 * collector's reach for its grace period, until its submit comes. */
static void touch_found(mscd_server *srv, const store_mesh *meshes,
                        const unsigned char *found, size_t n)
{
    const char **hex = malloc((n ? n : 1) * sizeof *hex);
    int k = 0;
    for (size_t i = 0; hex && i < n; i++)
        if (found[i])
            hex[k++] = meshes[i].sha256;
    msc_err err;
    if (hex && store_touch_meshes(srv->st, hex, k, mscd_now(), &err))
        mscd_log(NULL, "meshes not marked as used: %s", err.msg);
    free(hex);
}

/* Checks n digests from the network and looks each up as owner may use
 * it (uploaded by owner: a digest alone gives no one a mesh): found[i],
 * and meshes[i] for the stored ones. On failure resp carries the error. */
static int lookup_digests(mscd_server *srv, const char *owner,
                          const ProtobufCBinaryData *d, size_t n,
                          unsigned char *found, store_mesh *meshes,
                          Msc__Response *resp)
{
    for (size_t i = 0; i < n; i++) {
        char hex[MSC_SHA256_HEX_LEN + 1];
        int f;
        msc_err err;
        if (d[i].len != MSC_SHA256_LEN) {
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST,
                           "sha256[%zu] is %zu bytes; a SHA-256 digest is "
                           "32 raw bytes (not hex)", i, d[i].len);
            return -1;
        }
        msc_sha256_hex(d[i].data, hex);
        memset(&meshes[i], 0, sizeof meshes[i]);
        if (mesh_stored(srv, hex, owner, &meshes[i], &f, &err)) {
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
            return -1;
        }
        found[i] = (unsigned char)f;
        if (!f)
            snprintf(meshes[i].sha256, sizeof meshes[i].sha256, "%s", hex);
    }
    return 0;
}

static void handle_missing(mscd_server *srv, const Msc__MissingRequest *req,
                           Msc__Response *resp, const char *owner)
{
    size_t n = req->n_sha256, k = 0;
    /* A question is about one collection; more digests would only make the
     * server do database lookups for a client. */
    if (n > (size_t)srv->cfg.max_shapes) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED, "missing: %zu "
                       "digests; this server takes at most %d per request, "
                       "as many as shapes per job (mscd --max-shapes); split "
                       "the collection", n, srv->cfg.max_shapes);
        return;
    }
    unsigned char *found = malloc(n ? n : 1);
    store_mesh *meshes = malloc((n ? n : 1) * sizeof *meshes);
    Msc__MissingResponse *m = malloc(sizeof *m);
    ProtobufCBinaryData *lack = calloc(n ? n : 1, sizeof *lack);
    int rc = !found || !meshes || !m || !lack ? -1 : 0;
    if (rc)
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
    else
        rc = lookup_digests(srv, owner, req->sha256, n, found, meshes, resp);
    if (!rc)
        touch_found(srv, meshes, found, n);
    for (size_t i = 0; !rc && i < n; i++) {
        if (found[i])
            continue;
        if (!(lack[k].data = malloc(MSC_SHA256_LEN))) {
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
            rc = -1;
            break;
        }
        memcpy(lack[k].data, req->sha256[i].data, MSC_SHA256_LEN);
        lack[k++].len = MSC_SHA256_LEN;
    }
    free(found);
    free(meshes);
    if (rc) {
        for (size_t j = 0; j < k; j++)
            free(lack[j].data);
        free(lack);
        free(m);
        return;
    }
    msc__missing_response__init(m);
    m->n_sha256 = k;
    m->sha256 = lack;
    resp->body_case = MSC__RESPONSE__BODY_MISSING;
    resp->missing = m;
}

static void put_mesh_reply(Msc__Response *resp, const unsigned char *digest,
                           const store_mesh *sm)
{
    Msc__PutMeshResponse *p = malloc(sizeof *p);
    uint8_t *d = malloc(MSC_SHA256_LEN);
    store_shape one = {.odd = sm->odd, .odd_known = sm->odd_known};
    shape_warnings w;
    shape_warnings_of(&one, 1, 0, &w);
    if (p)
        msc__put_mesh_response__init(p);
    if (!p || !d || shape_warnings_append(&w, "", &p->warnings, &p->n_warnings)) {
        if (p)
            msc__put_mesh_response__free_unpacked(p, NULL);
        free(d);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    memcpy(d, digest, MSC_SHA256_LEN);
    p->sha256.data = d;
    p->sha256.len = MSC_SHA256_LEN;
    p->has_sha256 = p->has_vertices = p->has_faces = 1;
    p->vertices = (uint32_t)sm->vertices;
    p->faces = (uint32_t)sm->faces;
    resp->body_case = MSC__RESPONSE__BODY_PUT_MESH;
    resp->put_mesh = p;
}

static void handle_put_mesh(mscd_server *srv, const Msc__PutMeshRequest *req,
                            Msc__Response *resp, const char *peer,
                            const char *owner)
{
    if (atomic_load(&srv->stopping)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_SHUTTING_DOWN, "the server is "
                       "stopping; upload again once it is back");
        return;
    }
    if (!msc_name_ok(req->name)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "mesh name: must "
                       "be 1..%d bytes of UTF-8 text without control "
                       "characters", MSC_NAME_MAX_BYTES);
        return;
    }
    const char *name = req->name;
    if (req->format > MSC__MESH_FORMAT__MESH_FORMAT_STL) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "%s: unknown "
                       "format %d (PLY, OFF, OBJ, STL or FORMAT_AUTO)", name,
                       (int)req->format);
        return;
    }
    if (req->data.len == 0) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH, "%s: the file is "
                       "empty", name);
        return;
    }
    unsigned char digest[MSC_SHA256_LEN];
    char hex[MSC_SHA256_HEX_LEN + 1];
    msc_sha256_buf(req->data.data, req->data.len, digest);
    msc_sha256_hex(digest, hex);
    store_mesh sm = {0};
    int found;
    msc_err err = {0};
    /* stored whole already (by anyone: the bytes are the same): checked
     * then, so only recorded as this owner's too */
    if (mesh_stored(srv, hex, NULL, &sm, &found, &err) ||
        (found && store_add_upload(srv->st, hex, owner, req->name, &err))) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
        return;
    }
    if (found) {
        unsigned char yes = 1;
        touch_found(srv, &sm, &yes, 1);
        put_mesh_reply(resp, digest, &sm);
        return;
    }
    /* The wire enum and msc_format share their values (AUTO 0, PLY 1, ...).
     * AUTO stays AUTO: the reader tells the format by the bytes, never by
     * the name's extension, which may say otherwise (a PLY named x.obj). */
    msc_format fmt = (msc_format)req->format;
    int nv = 0, nf = 0;
    int rc = meshcheck_run(srv->mc, req->data.data, req->data.len, fmt,
                           srv->cfg.max_vertices, &nv, &nf, &sm.odd, &err);
    if (rc) {
        mscd_log(NULL, "%s: mesh %s refused: %s", peer, name, err.msg);
        const char *advice =
            rc == MSC_ELIMIT ? "; simplify the mesh, or raise mscd's limit"
            : rc == MSC_EINPUT ? "; fix or re-export the file and upload it "
                                 "again"
            : "";
        handlers_error(resp, code_for(rc, MSC__ERROR_CODE__ERROR_CODE_INVALID_MESH),
                       "%s: %s%s", name, err.msg, advice);
        return;
    }
    char path[PATH_MAX];
    snprintf(sm.sha256, sizeof sm.sha256, "%s", hex);
    snprintf(sm.name, sizeof sm.name, "%s", name);
    sm.format = (int)fmt;
    sm.vertices = nv;
    sm.faces = nf;
    sm.odd_known = 1;
    sm.bytes = (long long)req->data.len;
    sm.used_at = mscd_now();
    struct stat st;
    rc = blobs_path(srv->cfg.data_dir, "blobs", hex, 1, path, sizeof path,
                    &err);
    /* Written over a damaged copy, if any: the rename replaces it whole. */
    gc_uploads_lock(srv->gc);
    if (!rc)
        rc = blobs_write(srv->cfg.data_dir, path, req->data.data,
                         req->data.len, &err);
    if (!rc && stat(path, &st))
        rc = msc_fail(&err, MSC_EINTERNAL, "cannot stat %s after writing "
                      "it", path);
    if (!rc) {
        sm.mtime_ns = blobs_mtime_ns(&st); /* hashed just now: verified */
        rc = store_put_mesh(srv->st, &sm, owner, &err);
    }
    gc_uploads_unlock(srv->gc);
    if (rc) {
        mscd_log(NULL, "%s: cannot store mesh %s: %s", peer, name, err.msg);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s: cannot store "
                       "the mesh: %s", name, err.msg);
        return;
    }
    mscd_log(NULL, "%s: stored mesh %s (%.12s, %d vertices, %d triangles, %zu "
             "bytes)", peer, name, hex, nv, nf, req->data.len);
    put_mesh_reply(resp, digest, &sm);
}

/* The shapes of a submit, checked against the store: all digests stored,
 * names well formed. */
static int submit_shapes(mscd_server *srv, const Msc__SubmitRequest *req,
                         const char *owner, store_shape *shapes,
                         Msc__Response *resp)
{
    size_t M = req->n_sha256, missing = 0, first = 0;
    unsigned char *found = malloc(M);
    store_mesh *meshes = malloc(M * sizeof *meshes);
    int rc = !found || !meshes ? -1 : 0;
    if (rc)
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
    else
        rc = lookup_digests(srv, owner, req->sha256, M, found, meshes, resp);
    for (size_t i = 0; !rc && i < M; i++) {
        if (!found[i] && !missing++)
            first = i;
        if (req->n_names && !msc_name_ok(req->names[i])) {
            handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "names[%zu]: "
                           "must be 1..%d bytes of UTF-8 text without "
                           "control characters", i, MSC_NAME_MAX_BYTES);
            rc = -1;
        }
        snprintf(shapes[i].sha256, sizeof shapes[i].sha256, "%s",
                 meshes[i].sha256);
        snprintf(shapes[i].name, sizeof shapes[i].name, "%s",
                 req->n_names ? req->names[i] : meshes[i].name);
        shapes[i].odd = meshes[i].odd;
        shapes[i].odd_known = meshes[i].odd_known;
    }
    if (!rc && missing) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_NOT_FOUND, "%zu of the %zu "
                       "meshes are not stored on this server (the first is "
                       "shape %zu, sha256 %s); upload them with put_mesh "
                       "before submitting", missing, M, first,
                       meshes[first].sha256);
        rc = -1;
    }
    free(found);
    free(meshes);
    return rc;
}

/* Every shape's warnings, "shape K (NAME): ...", into s->warnings. */
static int submit_warnings(const store_shape *shapes, int M,
                           Msc__SubmitResponse *s)
{
    for (int i = 0; i < M; i++) {
        shape_warnings w;
        shape_warnings_of(shapes, M, i, &w);
        char prefix[MSCD_NAME_MAX + 32];
        snprintf(prefix, sizeof prefix, "shape %d (%s): ", i, shapes[i].name);
        if (shape_warnings_append(&w, prefix, &s->warnings, &s->n_warnings))
            return -1;
    }
    return 0;
}

static void handle_submit(mscd_server *srv, const Msc__SubmitRequest *req,
                          Msc__Response *resp, const char *peer,
                          const char *owner)
{
    size_t M = req->n_sha256;
    if (atomic_load(&srv->stopping)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_SHUTTING_DOWN, "the server is "
                       "stopping; submit again once it is back");
        return;
    }
    if (M < 2) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "a job needs at "
                       "least 2 meshes; got %zu", M);
        return;
    }
    if (M > (size_t)srv->cfg.max_shapes) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED, "%zu shapes: "
                       "this server takes at most %d per job (mscd "
                       "--max-shapes); split the collection", M,
                       srv->cfg.max_shapes);
        return;
    }
    if (req->n_names && req->n_names != M) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "%zu names for "
                       "%zu meshes: give none or one per mesh", req->n_names,
                       M);
        return;
    }
    if (req->name && !msc_name_ok(req->name)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "job name: must "
                       "be 1..%d bytes of UTF-8 text without control "
                       "characters", MSC_NAME_MAX_BYTES);
        return;
    }
    msc_params p;
    msc_err err = {0};
    pbconv_params_to_core(req->params, &p);
    int rc = msc_params_check(&p, (int)M, &err);
    if (rc) {
        handlers_error(resp, code_for(rc, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST),
                       "parameters: %s", err.msg);
        return;
    }
    store_shape *shapes = calloc(M, sizeof *shapes);
    if (!shapes) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    char id[MSCD_JOB_ID_MAX];
    Msc__SubmitResponse *s = NULL;
    if (submit_shapes(srv, req, owner, shapes, resp))
        goto out;
    if (store_create_job(srv->st, owner, req->name, &p, shapes, (int)M,
                         mscd_now(), id, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
        goto out;
    }
    mscd_log(id, "%s (%s): queued %s%s%s: %zu shapes, N=%d N-hat=%d R=%d, %s, %s",
             peer, owner, req->name ? "'" : "",
             req->name ? req->name : "unnamed job",
             req->name ? "'" : "", M, p.n_ext, p.n_samples, p.keep,
             msc_method_name(p.method), msc_geodesic_name(p.geodesic));
    scheduler_notify(srv->sch);
    s = malloc(sizeof *s);
    if (!s) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        goto out;
    }
    msc__submit_response__init(s);
    s->job_id = strdup(id);
    if (!s->job_id || submit_warnings(shapes, (int)M, s)) {
        msc__submit_response__free_unpacked(s, NULL);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory "
                       "answering the submit of job %s (it is queued)", id);
        goto out;
    }
    resp->body_case = MSC__RESPONSE__BODY_SUBMIT;
    resp->submit = s;
out:
    free(shapes);
}

/* An upload's format comes in as a cast to msc_format. */
_Static_assert((int)MSC__MESH_FORMAT__MESH_FORMAT_AUTO == (int)MSC_FORMAT_AUTO &&
               (int)MSC__MESH_FORMAT__MESH_FORMAT_PLY == (int)MSC_FORMAT_PLY &&
               (int)MSC__MESH_FORMAT__MESH_FORMAT_OFF == (int)MSC_FORMAT_OFF &&
               (int)MSC__MESH_FORMAT__MESH_FORMAT_OBJ == (int)MSC_FORMAT_OBJ &&
               (int)MSC__MESH_FORMAT__MESH_FORMAT_STL == (int)MSC_FORMAT_STL,
               "MeshFormat mirrors msc_format");

/* A stored job's state, stage and error code go out as casts: the store's
 * enums are the wire's values. */
_Static_assert((int)MSC__JOB_STATE__JOB_STATE_QUEUED == JOB_QUEUED &&
               (int)MSC__JOB_STATE__JOB_STATE_RUNNING == JOB_RUNNING &&
               (int)MSC__JOB_STATE__JOB_STATE_DONE == JOB_DONE &&
               (int)MSC__JOB_STATE__JOB_STATE_FAILED == JOB_FAILED &&
               (int)MSC__JOB_STATE__JOB_STATE_CANCELLED == JOB_CANCELLED,
               "JobState mirrors mscd_job_state");
_Static_assert((int)MSC__STAGE__STAGE_NONE == 0 &&
               (int)MSC__STAGE__STAGE_PROFILE == MSC_STAGE_PROFILE &&
               (int)MSC__STAGE__STAGE_GRAPH == MSC_STAGE_GRAPH &&
               (int)MSC__STAGE__STAGE_PATH == MSC_STAGE_PATH,
               "Stage mirrors msc_stage (0: none yet)");
_Static_assert((int)MSC__JOB_ERROR__JOB_ERROR_NONE == JOB_ERROR_NONE &&
               (int)MSC__JOB_ERROR__JOB_ERROR_INVALID_MESH == JOB_ERROR_INVALID_MESH &&
               (int)MSC__JOB_ERROR__JOB_ERROR_INVALID_PARAMS == JOB_ERROR_INVALID_PARAMS &&
               (int)MSC__JOB_ERROR__JOB_ERROR_LIMIT == JOB_ERROR_LIMIT &&
               (int)MSC__JOB_ERROR__JOB_ERROR_CANCELLED == JOB_ERROR_CANCELLED &&
               (int)MSC__JOB_ERROR__JOB_ERROR_INTERNAL == JOB_ERROR_INTERNAL &&
               (int)MSC__JOB_ERROR__JOB_ERROR_STORE == JOB_ERROR_STORE &&
               (int)MSC__JOB_ERROR__JOB_ERROR_RESOURCES == JOB_ERROR_RESOURCES,
               "JobError mirrors mscd_job_error");

static Msc__JobStatus *job_status(const store_job *j)
{
    Msc__JobStatus *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    msc__job_status__init(s);
    s->job_id = strdup(j->id);
    s->name = j->name[0] ? strdup(j->name) : NULL;
    s->has_state = 1;
    s->state = (Msc__JobState)j->state;
    s->has_stage = s->has_done = s->has_total = s->has_shapes = 1;
    s->stage = (Msc__Stage)j->stage;
    s->done = (uint32_t)j->done;
    s->total = (uint32_t)j->total;
    /* The text says why a job failed; a cancelled one says so by its
     * state (its stored text, "cancelled while running", is for fetch). */
    s->error = j->state == JOB_FAILED && j->error[0] ? strdup(j->error)
                                                     : NULL;
    if ((j->state == JOB_FAILED || j->state == JOB_CANCELLED) &&
        j->error_code != JOB_ERROR_NONE) {
        s->has_error_code = s->has_retryable = 1;
        s->error_code = (Msc__JobError)j->error_code;
        s->retryable = job_error_retryable(j->error_code) != 0;
    }
    s->shapes = (uint32_t)j->shapes;
    s->params = pbconv_params_from_core(&j->params);
    s->has_submitted_at = 1;
    s->submitted_at = j->submitted;
    s->has_started_at = j->started > 0;
    s->started_at = j->started;
    s->has_finished_at = j->finished > 0;
    s->finished_at = j->finished;
    s->has_profiles_hit = s->has_profiles_computed = j->state == JOB_DONE;
    s->profiles_hit = (uint32_t)j->profiles_hit;
    s->profiles_computed = (uint32_t)j->profiles_computed;
    return s;
}

/* Looks up a job of owner; on failure resp carries the error. Another
 * name's job gets the very answer of a job that does not exist, so nobody
 * learns which ids are taken. */
static int find_job(mscd_server *srv, const char *owner, const char *id,
                    store_job *j, Msc__Response *resp)
{
    int found = 0;
    msc_err err;
    if (!msc_job_id_ok(id)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "job id: must be "
                       "1..%d letters, digits, '_' or '-'",
                       MSC_JOB_ID_MAX_BYTES);
        return -1;
    }
    if (store_get_job(srv->st, id, j, &found, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
        return -1;
    }
    if (!found || strcmp(j->owner, owner)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_NOT_FOUND, "no job '%s' on this "
                       "server; `msc-client list` shows the jobs it knows",
                       id);
        return -1;
    }
    return 0;
}

/* 1 while job j is as the long poll q last saw it. */
static int as_seen(const store_job *j, const Msc__StatusRequest *q)
{
    return (int)j->state == (int)q->seen_state &&
           (int)j->stage == (int)q->seen_stage &&
           (uint32_t)j->done == q->seen_done;
}

/* A status (q: its request, the long poll's fields) or, cancel set, a
 * cancel of job id. A long poll reads the job again every
 * MSCD_STATUS_POLL_MS until it is no longer as the client saw it, the wait
 * is over or the daemon stops. */
static void handle_status(mscd_server *srv, const char *owner,
                          const char *id, const Msc__StatusRequest *q,
                          Msc__Response *resp, int cancel)
{
    store_job j;
    msc_err err;
    if (find_job(srv, owner, id, &j, resp))
        return;
    if (q && q->has_wait_ms && q->wait_ms > 0 && q->has_seen_state &&
        q->has_seen_stage && q->has_seen_done) {
        uint32_t ms = q->wait_ms < MSCD_MAX_STATUS_WAIT_MS
                          ? q->wait_ms : MSCD_MAX_STATUS_WAIT_MS;
        double until = mscd_mono() + ms / 1e3;
        while (as_seen(&j, q) && mscd_mono() < until &&
               !atomic_load(&srv->stopping)) {
            struct timespec ts = {0, MSCD_STATUS_POLL_MS * 1000000L};
            nanosleep(&ts, NULL);
            if (find_job(srv, owner, id, &j, resp))
                return;
        }
    }
    if (cancel && (j.state == JOB_QUEUED || j.state == JOB_RUNNING)) {
        if (scheduler_cancel(srv->sch, id, &err) ||
            find_job(srv, owner, id, &j, resp)) {
            if (!resp->error)
                handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
            return;
        }
    }
    Msc__JobStatus *st = job_status(&j);
    void *wrap = cancel ? malloc(sizeof(Msc__CancelResponse))
                        : malloc(sizeof(Msc__StatusResponse));
    if (!st || !wrap) {
        if (st)
            msc__job_status__free_unpacked(st, NULL);
        free(wrap);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    if (cancel) {
        msc__cancel_response__init(wrap);
        resp->cancel = wrap;
        resp->cancel->job = st;
        resp->body_case = MSC__RESPONSE__BODY_CANCEL;
    } else {
        msc__status_response__init(wrap);
        resp->status = wrap;
        resp->status->job = st;
        resp->body_case = MSC__RESPONSE__BODY_STATUS;
    }
}

static void handle_list(mscd_server *srv, const char *owner,
                        const Msc__ListRequest *req, Msc__Response *resp)
{
    /* 0 asks for the server's choice, the .proto default */
    int limit = req->limit == 0 ? LIST_DEFAULT
              : req->limit > LIST_MAX ? LIST_MAX : (int)req->limit;
    store_job *jobs = NULL;
    int n = 0;
    msc_err err;
    if (store_list_jobs(srv->st, owner, limit, &jobs, &n, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
        return;
    }
    Msc__ListResponse *l = malloc(sizeof *l);
    Msc__JobStatus **a = calloc(n ? (size_t)n : 1, sizeof *a);
    if (!l || !a) {
        free(l);
        free(a);
        free(jobs);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    msc__list_response__init(l);
    size_t k = 0;
    for (int i = 0; i < n; i++)
        if ((a[k] = job_status(&jobs[i])))
            k++;
    free(jobs);
    l->jobs = a;
    l->n_jobs = k;
    resp->body_case = MSC__RESPONSE__BODY_LIST;
    resp->list = l;
}

static int count_connections(mscd_server *srv, unsigned long long *evicted)
{
    pthread_mutex_lock(&srv->conn_mu);
    int n = srv->nconn;
    *evicted = srv->conn_evicted;
    pthread_mutex_unlock(&srv->conn_mu);
    return n;
}

/* A cluster's per-worker counts; left out (and logged) if unreadable:
 * the rest of the answer is still worth having. Freed with the response
 * (protobuf-c's free_unpacked frees what malloc gave). */
static void add_worker_stats(mscd_server *srv, Msc__StatsResponse *s)
{
    store_worker_stat *ws = NULL;
    int n = 0;
    msc_err err;
    if (store_worker_stats(srv->st, &ws, &n, &err)) {
        mscd_log(NULL, "stats: %s", err.msg);
        return;
    }
    s->worker_stats = calloc((size_t)(n ? n : 1), sizeof *s->worker_stats);
    for (int i = 0; s->worker_stats && i < n; i++) {
        Msc__WorkerStats *w = malloc(sizeof *w);
        if (w)
            msc__worker_stats__init(w);
        if (!w || !(w->name = strdup(ws[i].worker))) {
            free(w);
            break;
        }
        w->has_profile_tasks = w->has_profile_hits = w->has_match_tasks = 1;
        w->has_busy_s = w->has_last_at = w->has_graph_tasks = 1;
        w->graph_tasks = (uint32_t)ws[i].graph_tasks;
        w->profile_tasks = (uint32_t)ws[i].profile_tasks;
        w->profile_hits = (uint32_t)ws[i].profile_hits;
        w->match_tasks = (uint32_t)ws[i].match_tasks;
        w->busy_s = ws[i].busy_s;
        w->last_at = ws[i].last_at;
        s->worker_stats[s->n_worker_stats++] = w;
    }
    free(ws);
}

static void handle_stats(mscd_server *srv, Msc__Response *resp)
{
    store_counts c;
    msc_err err;
    if (store_count(srv->st, &c, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
        return;
    }
    Msc__StatsResponse *s = malloc(sizeof *s);
    if (!s) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    msc__stats_response__init(s);
    uint64_t hits, misses;
    unsigned files;
    cache_stats(srv->ca, &hits, &misses, &files);
    s->server = strdup("mscd " MSCD_VERSION);
    s->has_uptime_s = s->has_workers = s->has_jobs_queued = 1;
    s->has_jobs_running = s->has_jobs_done = s->has_jobs_failed = 1;
    s->has_meshes = s->has_profiles_cached = s->has_cache_hits = 1;
    s->has_cache_misses = s->has_connections = 1;
    s->uptime_s = mscd_now() - srv->started_at;
    s->workers = (uint32_t)srv->cfg.workers;
    s->jobs_queued = (uint32_t)c.jobs[JOB_QUEUED];
    s->jobs_running = (uint32_t)c.jobs[JOB_RUNNING];
    s->jobs_done = (uint32_t)c.jobs[JOB_DONE];
    s->jobs_failed = (uint32_t)(c.jobs[JOB_FAILED] + c.jobs[JOB_CANCELLED]);
    s->meshes = (uint32_t)c.meshes;
    s->profiles_cached = files;
    s->cache_hits = hits;
    s->cache_misses = misses;
    unsigned long long evicted;
    s->connections = (uint32_t)count_connections(srv, &evicted);
    s->has_connections_evicted = 1;
    s->connections_evicted = evicted;
    gc_usage u;
    gc_usage_scan(srv->cfg.data_dir, &u);
    s->has_bytes_meshes = s->has_bytes_profiles = 1;
    s->has_bytes_results = s->has_bytes_vertex_maps = 1;
    s->has_bytes_spectra = s->has_bytes_fields = 1;
    s->bytes_meshes = (uint64_t)u.bytes[GC_MESHES];
    s->bytes_profiles = (uint64_t)u.bytes[GC_PROFILES];
    s->bytes_results = (uint64_t)u.bytes[GC_RESULTS];
    s->bytes_vertex_maps = (uint64_t)u.bytes[GC_VERTEX_MAPS];
    s->bytes_spectra = (uint64_t)u.bytes[GC_SPECTRA];
    s->bytes_fields = (uint64_t)u.bytes[GC_FIELDS];
    if (store_is_shared(srv->st))
        add_worker_stats(srv, s);
    resp->body_case = MSC__RESPONSE__BODY_STATS;
    resp->stats = s;
}

/* Takes n bytes of the answers' memory (--answer-memory) for this request,
 * waiting up to MSCD_ANSWER_WAIT_S for room; *held counts them, and the
 * connection gives them back once the answer is sent. 0, or -1 with resp
 * a busy refusal. */
static int hold_answer(mscd_server *srv, size_t n, size_t *held,
                       const char *what, Msc__Response *resp)
{
    if (budget_wait_for(&srv->answers, n, MSCD_ANSWER_WAIT_S)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_LIMIT_EXCEEDED, "%s: the "
                       "server is busy sending other answers (%zu bytes held, "
                       "mscd --answer-memory %llu); retry in a moment", what,
                       budget_used(&srv->answers),
                       (unsigned long long)srv->cfg.answer_memory);
        return -1;
    }
    *held += n;
    return 0;
}

/* The stored result of job id, once it is done, with room held for it in
 * the answers' memory: as unpacked, and again as a frame. NULL with resp's
 * error set when the job is unknown, not finished, its result unreadable,
 * or there is no room. */
static Msc__Result *done_result(mscd_server *srv, const char *owner,
                                const char *id, store_job *j, size_t *held,
                                Msc__Response *resp)
{
    if (find_job(srv, owner, id, j, resp))
        return NULL;
    if (j->state == JOB_QUEUED || j->state == JOB_RUNNING) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_NOT_READY, "job %s is %s; wait "
                       "for it (msc-client wait %s)", j->id,
                       j->state == JOB_QUEUED ? "queued" : "running", j->id);
        return NULL;
    }
    if (j->state != JOB_DONE) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_JOB_FAILED, "job %s %s: %s",
                       j->id, j->state == JOB_FAILED ? "failed"
                                                     : "was cancelled",
                       j->error[0] ? j->error : "no reason recorded");
        return NULL;
    }
    msc_err err;
    Msc__Result *r = NULL;
    if (results_load(srv->cfg.data_dir, j->id, j->result_sha256, &r, NULL,
                     &err)) {
        mscd_log(j->id, "stored result unreadable: %s", err.msg);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "the stored result of "
                       "job %s is unreadable; submit the collection again "
                       "(its profiles are cached), or stop mscd and run "
                       "mscd --check --repair to recompute it", j->id);
    }
    if (r && hold_answer(srv, 3 * msc__result__get_packed_size(r), held,
                         "the result", resp)) {
        msc__result__free_unpacked(r, NULL);
        r = NULL;
    }
    return r;
}

static void handle_fetch(mscd_server *srv, const char *owner, const char *id,
                         size_t *held, Msc__Response *resp)
{
    store_job j;
    Msc__Result *r = done_result(srv, owner, id, &j, held, resp);
    if (!r)
        return;
    Msc__FetchResponse *f = malloc(sizeof *f);
    if (!f) {
        msc__result__free_unpacked(r, NULL);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    msc__fetch_response__init(f);
    f->result = r;
    resp->body_case = MSC__RESPONSE__BODY_FETCH;
    resp->fetch = f;
}

/* The stored result was written by this daemon, but it is a file: its
 * shape and pair counts are checked before they index anything. */
static int result_fits(const Msc__Result *r, int M, int ns)
{
    if ((int)r->n_shapes != M || (int)r->n_pairs != msc_npairs(M))
        return 0;
    for (int k = 0; k < M; k++)
        if (!r->shapes[k] || (int)r->shapes[k]->n_samples != ns)
            return 0;
    for (size_t p = 0; p < r->n_pairs; p++) {
        if (!r->pairs[p] || (int)r->pairs[p]->n_samples != ns)
            return 0;
        for (int i = 0; i < ns; i++)
            if (r->pairs[p]->samples[i] >= (uint32_t)ns)
                return 0;
    }
    return 1;
}

static void handle_vertex_map(mscd_server *srv, const char *owner,
                              const Msc__VertexMapRequest *req, size_t *held,
                              Msc__Response *resp)
{
    store_job j;
    Msc__Result *r = done_result(srv, owner, req->job_id, &j, held, resp);
    if (!r)
        return;
    store_shape *shapes = NULL;
    int M = 0;
    msc_err err;
    if (store_job_shapes(srv->st, j.id, &shapes, &M, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
    } else if (!result_fits(r, M, j.params.n_samples)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "the stored result of "
                       "job %s does not match the job; submit the collection "
                       "again", j.id);
    } else if (req->from >= (uint32_t)M || req->to >= (uint32_t)M ||
               req->from == req->to) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "vertex map %u -> "
                       "%u: job %s has shapes 0..%d; give two different ones",
                       req->from, req->to, j.id, M - 1);
    } else if (hold_answer(srv, (size_t)r->shapes[req->from]->vertices * 12, held,
                           "vertex map", resp)) {
        /* refused as busy */
    } else {
        uint32_t *map = NULL;
        int cached = 0;
        Msc__VertexMapResponse *v = malloc(sizeof *v);
        int rc = v ? vertexmaps_get(&srv->vmaps, &j, shapes, M, r, (int)req->from,
                                    (int)req->to, &map, &cached, &err)
                   : msc_fail(&err, MSC_ENOMEM, "out of memory");
        if (rc) {
            free(v);
            handlers_error(resp, code_for(rc, MSC__ERROR_CODE__ERROR_CODE_INTERNAL),
                           "vertex map %u -> %u of job %s: %s", req->from,
                           req->to, j.id, err.msg);
        } else {
            msc__vertex_map_response__init(v);
            v->vertices = map;
            v->n_vertices = r->shapes[req->from]->vertices;
            v->has_cached = 1;
            v->cached = cached != 0;
            resp->body_case = MSC__RESPONSE__BODY_VERTEX_MAP;
            resp->vertex_map = v;
        }
    }
    free(shapes);
    msc__result__free_unpacked(r, NULL);
}

/* g->reversed from the outward winding of m (msc_mesh_orient); left unset
 * when m cannot be wound consistently, or out of memory (it is optional). */
static void set_reversed(const msc_mesh *m, Msc__GeometryResponse *g)
{
    int *wound = malloc((size_t)m->nf * 3 * sizeof *wound + 1);
    uint8_t *rev = malloc((size_t)m->nf + 1);
    int orientable = 0;
    msc_err err;
    if (wound && rev && !msc_mesh_orient(m, wound, &orientable, &err) &&
        orientable) {
        for (int f = 0; f < m->nf; f++) /* a reversal swaps the last two */
            rev[f] = wound[3 * (size_t)f + 1] != m->tri[3 * (size_t)f + 1];
        g->has_reversed = 1;
        g->reversed.data = rev;
        g->reversed.len = (size_t)m->nf;
        rev = NULL; /* now the response's */
    }
    free(wound);
    free(rev);
}

static void handle_geometry(mscd_server *srv, const char *owner,
                            const Msc__GeometryRequest *req, size_t *held,
                            Msc__Response *resp)
{
    store_job j;
    Msc__Result *r = done_result(srv, owner, req->job_id, &j, held, resp);
    if (!r)
        return;
    /* the mesh as read, the answer's copy of it and its frame: about 48
     * bytes per vertex and per triangle */
    size_t need = req->shape < r->n_shapes
                      ? 48 * ((size_t)r->shapes[req->shape]->vertices +
                              r->shapes[req->shape]->faces)
                      : 0;
    msc__result__free_unpacked(r, NULL);
    if (hold_answer(srv, need, held, "geometry", resp))
        return;
    store_shape *shapes = NULL;
    int M = 0;
    msc_err err;
    msc_mesh m = {0};
    Msc__GeometryResponse *g = NULL;
    if (store_job_shapes(srv->st, j.id, &shapes, &M, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
    } else if (req->shape >= (uint32_t)M) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "geometry: job %s "
                       "has shapes 0..%d, not %u", j.id, M - 1, req->shape);
    } else if (cache_load_mesh(srv->ca, shapes[req->shape].sha256,
                               (msc_format)shapes[req->shape].format,
                               srv->cfg.max_vertices, &m, &err)) {
        handlers_error(resp, code_for(MSC_EINTERNAL, MSC__ERROR_CODE__ERROR_CODE_INTERNAL),
                       "geometry of shape %u (%s): %s", req->shape,
                       shapes[req->shape].name, err.msg);
    } else if (!(g = malloc(sizeof *g)) ||
               !(g->triangles = malloc((size_t)m.nf * 3 * sizeof *g->triangles))) {
        free(g);
        g = NULL;
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
    } else {
        uint32_t *tri = g->triangles;
        msc__geometry_response__init(g);
        set_reversed(&m, g);
        g->xyz = m.xyz;
        g->n_xyz = (size_t)m.nv * 3;
        m.xyz = NULL; /* now the response's */
        g->triangles = tri;
        g->n_triangles = (size_t)m.nf * 3;
        for (size_t i = 0; i < g->n_triangles; i++)
            tri[i] = (uint32_t)m.tri[i];
        resp->body_case = MSC__RESPONSE__BODY_GEOMETRY;
        resp->geometry = g;
    }
    msc_mesh_free(&m);
    free(shapes);
}

static void handle_delete(mscd_server *srv, const char *owner,
                          const char *id, Msc__Response *resp)
{
    store_job j;
    if (find_job(srv, owner, id, &j, resp))
        return;
    if (j.state == JOB_QUEUED || j.state == JOB_RUNNING) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "job %s is %s; "
                       "cancel it first (msc-client cancel %s)", j.id,
                       j.state == JOB_QUEUED ? "queued" : "running", j.id);
        return;
    }
    msc_err err;
    int changed = 0, maps = 0;
    if (gc_delete_job(&srv->gc_env, j.id, &changed, &maps, &err)) {
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "%s", err.msg);
        return;
    }
    if (!changed) { /* it started in between */
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "job %s is no "
                       "longer finished; cancel it first", j.id);
        return;
    }
    mscd_log(j.id, "deleted, with its result and %d kept vertex maps", maps);
    gc_wake(srv->gc); /* its meshes and profiles may be unused now */
    Msc__DeleteResponse *d = malloc(sizeof *d);
    char *copy = strdup(j.id);
    if (!d || !copy) {
        free(d);
        free(copy);
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_INTERNAL, "out of memory");
        return;
    }
    msc__delete_response__init(d);
    d->job_id = copy;
    resp->body_case = MSC__RESPONSE__BODY_DELETE;
    resp->delete_ = d;
}

void handlers_dispatch(mscd_server *srv, const Msc__Request *req,
                       Msc__Response *resp, const char *peer,
                       const char *owner, size_t *held)
{
    switch (req->body_case) {
    case MSC__REQUEST__BODY_PING: handle_ping(resp); break;
    case MSC__REQUEST__BODY_MISSING:
        handle_missing(srv, req->missing, resp, owner);
        break;
    case MSC__REQUEST__BODY_PUT_MESH:
        handle_put_mesh(srv, req->put_mesh, resp, peer, owner);
        break;
    case MSC__REQUEST__BODY_SUBMIT:
        handle_submit(srv, req->submit, resp, peer, owner);
        break;
    case MSC__REQUEST__BODY_STATUS:
        handle_status(srv, owner, req->status->job_id, req->status, resp, 0);
        break;
    case MSC__REQUEST__BODY_CANCEL:
        handle_status(srv, owner, req->cancel->job_id, NULL, resp, 1);
        break;
    case MSC__REQUEST__BODY_LIST:
        handle_list(srv, owner, req->list, resp);
        break;
    case MSC__REQUEST__BODY_STATS: handle_stats(srv, resp); break;
    case MSC__REQUEST__BODY_FETCH:
        handle_fetch(srv, owner, req->fetch->job_id, held, resp);
        break;
    case MSC__REQUEST__BODY_VERTEX_MAP:
        handle_vertex_map(srv, owner, req->vertex_map, held, resp);
        break;
    case MSC__REQUEST__BODY_GEOMETRY:
        handle_geometry(srv, owner, req->geometry, held, resp);
        break;
    case MSC__REQUEST__BODY_DELETE:
        handle_delete(srv, owner, req->delete_->job_id, resp);
        break;
    default:
        handlers_error(resp, MSC__ERROR_CODE__ERROR_CODE_BAD_REQUEST, "request without "
                       "a body this server knows (mscd %s, protocol %d)",
                       MSCD_VERSION, MSC_PROTOCOL_VERSION);
    }
}
