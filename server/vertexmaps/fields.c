/* Kept sample distance fields of stored meshes' profiles (fields.h), in
 * the frame and with the in-flight claims of kept.h. */
#include "vertexmaps/fields.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "datadir/kept.h"
#include "daemon/log.h"

/* Bumped when the file's layout changes; a change of the fields computed
 * for the same parameters bumps MSC_ALGO_VERSION, also in the name. */
#define FIELDS_VERSION 1
#define HEADER 24 /* u32 n_ext, geodesic, nv, n_samples; f64 max_geodesic */

typedef struct head {
    uint32_t n_ext, geodesic, nv, n;
    double max_geodesic;
} head;

/* What fields_get asks kept_get for. */
typedef struct want {
    const char *sha256;
    const msc_mesh *m;
    msc_profile *p;
} want;

void fields_name(const char *sha256, int n_ext, int n_samples, int geodesic,
                 char *out, size_t len)
{
    snprintf(out, len, "%s-n%d-s%d-%s-a%d-v%d.f32", sha256, n_ext, n_samples,
             msc_geodesic_name((msc_geodesic_method)geodesic),
             MSC_ALGO_VERSION, FIELDS_VERSION);
}

static size_t body_size(size_t nv, size_t n)
{
    return HEADER + 4 * n + 4 * n * nv;
}

static size_t body_len(const void *ctx)
{
    const msc_profile *p = ((const want *)ctx)->p;
    return body_size((size_t)p->nv, (size_t)p->n_samples);
}

/* The header of a body of len bytes, checked against len, and its values:
 * sample ids in range, distances >= 0 (INFINITY allowed, NaN not). */
static int parse(const unsigned char *body, size_t len, head *h,
                 msc_err *err)
{
    if (len < HEADER)
        return msc_fail(err, MSC_EINPUT, "fields file of %zu bytes has no "
                        "header", len + KEPT_FRAME);
    h->n_ext = msc_get_u32(body);
    h->geodesic = msc_get_u32(body + 4);
    h->nv = msc_get_u32(body + 8);
    h->n = msc_get_u32(body + 12);
    h->max_geodesic = msc_get_f64(body + 16);
    if (h->nv == 0 || h->n == 0 || h->n > MSC_MAX_SAMPLES ||
        body_size(h->nv, h->n) != len)
        return msc_fail(err, MSC_EINPUT, "fields of %u samples x %u vertices "
                        "cannot be %zu bytes", h->n, h->nv, len + KEPT_FRAME);
    if (h->n_ext < MSC_MIN_EXT || h->n_ext > h->n ||
        (h->geodesic != MSC_GEODESIC_FMM &&
         h->geodesic != MSC_GEODESIC_DIJKSTRA) ||
        !(isfinite(h->max_geodesic) && h->max_geodesic > 0))
        return msc_fail(err, MSC_EINPUT, "fields header out of range (N %u, "
                        "geodesic method %u, normalizer %g)", h->n_ext,
                        h->geodesic, h->max_geodesic);
    const unsigned char *p = body + HEADER;
    for (uint32_t i = 0; i < h->n; i++, p += 4)
        if (msc_get_u32(p) >= h->nv)
            return msc_fail(err, MSC_EINPUT, "fields sample %u is vertex %u "
                            "of %u", i, msc_get_u32(p), h->nv);
    for (size_t i = 0; i < (size_t)h->n * h->nv; i++, p += 4)
        if (!(kept_get_f32(p) >= 0))
            return msc_fail(err, MSC_EINPUT, "fields distance %zu is "
                            "negative or not a number", i);
    return MSC_OK;
}

static int load(void *ctx, const unsigned char *body)
{
    msc_profile *p = ((want *)ctx)->p;
    head h;
    msc_err err;
    if (parse(body, body_len(ctx), &h, &err) ||
        h.n_ext != (uint32_t)p->n_ext || h.geodesic != (uint32_t)p->geodesic ||
        h.nv != (uint32_t)p->nv || h.n != (uint32_t)p->n_samples ||
        h.max_geodesic != p->max_geodesic)
        return 0;
    const unsigned char *b = body + HEADER;
    for (int i = 0; i < p->n_samples; i++, b += 4)
        if (msc_get_u32(b) != (uint32_t)p->samples[i])
            return 0; /* another sampling's: never used for this one */
    size_t n = (size_t)p->n_samples * p->nv;
    if (!(p->fields = malloc(n * sizeof *p->fields)))
        return 0;
    for (size_t i = 0; i < n; i++, b += 4)
        p->fields[i] = kept_get_f32(b);
    return 1;
}

static int compute(void *ctx, msc_err *err)
{
    want *w = ctx;
    return msc_profile_add_fields(w->m, w->p, err);
}

static void describe(const void *ctx, char *out, size_t len)
{
    const want *w = ctx;
    snprintf(out, len, "sample fields of %.12s (%d vertices, %d samples)",
             w->sha256, w->p->nv, w->p->n_samples);
}

static void store(const void *ctx, unsigned char *body)
{
    const msc_profile *p = ((const want *)ctx)->p;
    unsigned char *b = msc_put_u32(body, (uint32_t)p->n_ext);
    b = msc_put_u32(b, (uint32_t)p->geodesic);
    b = msc_put_u32(b, (uint32_t)p->nv);
    b = msc_put_u32(b, (uint32_t)p->n_samples);
    b = msc_put_f64(b, p->max_geodesic);
    for (int i = 0; i < p->n_samples; i++)
        b = msc_put_u32(b, (uint32_t)p->samples[i]);
    for (size_t i = 0; i < (size_t)p->n_samples * p->nv; i++)
        b = kept_put_f32(b, p->fields[i]);
}

static const kept_ops OPS = {"MSCFLDS1", body_len, load, compute, describe,
                             store};

int fields_get(const char *data_dir, const char *sha256, const msc_mesh *m,
               msc_profile *p, msc_err *err)
{
    char name[FIELDS_NAME_MAX];
    if (p->fields || p->nv != m->nv)
        return msc_fail(err, MSC_EINPUT, "profile fields: the profile is not "
                        "this mesh's, or already has its fields");
    fields_name(sha256, p->n_ext, p->n_samples, p->geodesic, name,
                sizeof name);
    want w = {sha256, m, p};
    return kept_get(data_dir, FIELDS_AREA, name, &OPS, &w, err);
}

void fields_keep(const char *data_dir, const char *job, const char *sha256,
                 const msc_profile *p)
{
    char name[FIELDS_NAME_MAX];
    fields_name(sha256, p->n_ext, p->n_samples, p->geodesic, name,
                sizeof name);
    want w = {sha256, NULL, (msc_profile *)p};
    msc_err err;
    int rc = p->fields ? kept_put(data_dir, FIELDS_AREA, name, &OPS, &w, &err)
                       : msc_fail(&err, MSC_EINTERNAL, "the profile has none");
    if (rc)
        mscd_log(job, "sample fields of %.12s not kept: %s", sha256, err.msg);
}

int fields_kept(const char *data_dir, const char *sha256,
                const msc_profile_params *pp, int nv)
{
    char name[FIELDS_NAME_MAX];
    fields_name(sha256, pp->n_ext, pp->n_samples, pp->geodesic, name,
                sizeof name);
    return kept_present(data_dir, FIELDS_AREA, name,
                        body_size((size_t)nv, (size_t)pp->n_samples));
}

int fields_verify(const char *name, const char *path, int *stale,
                  msc_err *err)
{
    char sha[MSC_SHA256_HEX_LEN + 1], tail[32], want_name[FIELDS_NAME_MAX];
    unsigned char digest[MSC_SHA256_LEN], *buf;
    size_t len, nl = strlen(name);
    *stale = 0;
    snprintf(sha, sizeof sha, "%s", name);
    snprintf(tail, sizeof tail, "-a%d-v%d.f32", MSC_ALGO_VERSION,
             FIELDS_VERSION);
    if (nl <= MSC_SHA256_HEX_LEN || name[MSC_SHA256_HEX_LEN] != '-' ||
        msc_sha256_unhex(sha, digest)) {
        msc_fail(err, MSC_EINPUT, "not a fields file name");
        return -1;
    }
    if (nl < strlen(tail) || strcmp(name + nl - strlen(tail), tail)) {
        *stale = 1; /* another version's: never read, only collected */
        return 0;
    }
    if (kept_read_file(path, OPS.magic, "fields", &buf, &len, err))
        return -1;
    head h;
    int rc = parse(buf + KEPT_MAGIC_LEN, len, &h, err);
    free(buf);
    if (rc)
        return -1;
    fields_name(sha, (int)h.n_ext, (int)h.n, (int)h.geodesic, want_name,
                sizeof want_name);
    if (strcmp(want_name, name)) {
        msc_fail(err, MSC_EINPUT, "holds the fields %s, not the ones its "
                 "name says", want_name);
        return -1;
    }
    return 0;
}
