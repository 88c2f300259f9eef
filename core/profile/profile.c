/* Profile ownership and its byte image, the form the daemon caches on disk.
 *
 * Layout, all little-endian whatever the host:
 *   "MSCP"  u32 format  u32 MSC_ALGO_VERSION
 *   u32 n_ext  u32 n_samples  u32 geodesic  u32 nv  u32 nf  u32 has_fields
 *   u32 oriented  f64 max_geodesic  f64 area
 *   u32 samples[n_samples]  f64 geo[n_samples^2]  f32 grad[2 n_samples^2]
 *   f32 fields[n_samples*nv]                       (only if has_fields)
 *   u64 FNV-1a of every byte before it
 * FNV-1a maps each byte through a bijection of its state, so any change of
 * a single byte is always caught; the checksum guards against torn or
 * corrupted cache files, not against an adversary. (FNV-1a and the field
 * helpers: image_bytes.h.) */
#include "msc/profile.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "image_bytes.h"

#define FORMAT_VERSION 2
#define HEADER_LEN (4 + 4 * 9 + 8 * 2)
#define CHECKSUM_LEN 8

void msc_profile_free(msc_profile *p)
{
    if (!p)
        return;
    free(p->samples);
    free(p->geo);
    free(p->fields);
    free(p->grad);
    memset(p, 0, sizeof *p);
}

static unsigned char *put_f32s(unsigned char *o, const float *f, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint32_t v;
        memcpy(&v, &f[i], sizeof v);
        o = msc_put_u32(o, v);
    }
    return o;
}

/* Bytes of the image for these counts, 0 if it would not fit in size_t. */
static size_t image_len(uint64_t n_samples, uint64_t nv, int has_fields)
{
    uint64_t n = HEADER_LEN + CHECKSUM_LEN + 4 * n_samples +
                 8 * n_samples * n_samples + 8 * n_samples * n_samples;
    if (has_fields) {
        uint64_t f = n_samples * nv; /* both < 2^32: no overflow */
        if (f > (UINT64_MAX - n) / 4)
            return 0;
        n += 4 * f;
    }
    return n > SIZE_MAX ? 0 : (size_t)n;
}

int msc_profile_serialize(const msc_profile *p, unsigned char **buf,
                          size_t *len, msc_err *err)
{
    *buf = NULL;
    *len = 0;
    if (!p || p->n_samples < 1 || p->n_samples > MSC_MAX_SAMPLES ||
        p->nv < 1 || !p->samples || !p->geo)
        return msc_fail(err, MSC_EINPUT, "profile serialize: empty profile "
                        "or n_samples out of range");
    int n = p->n_samples;
    size_t total = image_len((uint64_t)n, (uint64_t)p->nv, p->fields != NULL);
    unsigned char *o = total ? malloc(total) : NULL;
    if (!o)
        return msc_fail(err, MSC_ENOMEM, "profile serialize: no memory for "
                        "a %zu-byte image", total);
    unsigned char *w = o;
    memcpy(w, "MSCP", 4);
    w += 4;
    w = msc_put_u32(w, FORMAT_VERSION);
    w = msc_put_u32(w, MSC_ALGO_VERSION);
    w = msc_put_u32(w, (uint32_t)p->n_ext);
    w = msc_put_u32(w, (uint32_t)n);
    w = msc_put_u32(w, (uint32_t)p->geodesic);
    w = msc_put_u32(w, (uint32_t)p->nv);
    w = msc_put_u32(w, (uint32_t)p->nf);
    w = msc_put_u32(w, p->fields != NULL);
    w = msc_put_u32(w, p->oriented && p->grad);
    w = msc_put_f64(w, p->max_geodesic);
    w = msc_put_f64(w, p->area);
    for (int i = 0; i < n; i++)
        w = msc_put_u32(w, (uint32_t)p->samples[i]);
    for (size_t i = 0; i < (size_t)n * n; i++)
        w = msc_put_f64(w, p->geo[i]);
    /* A profile made without gradients is stored with all of them undefined
     * (zero), which the orientation check reads as "no sign". */
    if (p->grad)
        w = put_f32s(w, p->grad, (size_t)n * n * 2);
    else
        for (size_t i = 0; i < (size_t)n * n * 2; i++)
            w = msc_put_u32(w, 0);
    if (p->fields)
        w = put_f32s(w, p->fields, (size_t)n * p->nv);
    msc_put_u64(w, msc_fnv1a(o, (size_t)(w - o)));
    *buf = o;
    *len = total;
    return MSC_OK;
}

/* The header fields, checked against each other and against len. */
static int read_header(const unsigned char *b, size_t len, msc_profile *out,
                       int *has_fields, msc_err *err)
{
    if (len < HEADER_LEN + CHECKSUM_LEN)
        return msc_fail(err, MSC_EINPUT, "profile image: %zu bytes, shorter "
                        "than its %d-byte header", len,
                        HEADER_LEN + CHECKSUM_LEN);
    if (memcmp(b, "MSCP", 4))
        return msc_fail(err, MSC_EINPUT, "profile image: bad magic (not an "
                        "msc profile)");
    uint32_t fmt = msc_get_u32(b + 4), algo = msc_get_u32(b + 8);
    if (fmt != FORMAT_VERSION)
        return msc_fail(err, MSC_EINPUT, "profile image: format version %u, "
                        "this build reads %d", fmt, FORMAT_VERSION);
    if (algo != MSC_ALGO_VERSION)
        return msc_fail(err, MSC_EINPUT, "profile image: algorithm version "
                        "%u, this build is %d; recompute the profile", algo,
                        MSC_ALGO_VERSION);
    uint32_t n_ext = msc_get_u32(b + 12), n = msc_get_u32(b + 16);
    uint32_t geod = msc_get_u32(b + 20), nv = msc_get_u32(b + 24), nf = msc_get_u32(b + 28);
    uint32_t hf = msc_get_u32(b + 32), oriented = msc_get_u32(b + 36);
    if (n_ext < MSC_MIN_EXT || n_ext > MSC_MAX_EXT)
        return msc_fail(err, MSC_EINPUT, "profile image: n_ext %u not in "
                        "%d..%d", n_ext, MSC_MIN_EXT, MSC_MAX_EXT);
    if (n < n_ext || n > MSC_MAX_SAMPLES)
        return msc_fail(err, MSC_EINPUT, "profile image: n_samples %u not in "
                        "n_ext (%u)..%d", n, n_ext, MSC_MAX_SAMPLES);
    if (geod != MSC_GEODESIC_FMM && geod != MSC_GEODESIC_DIJKSTRA)
        return msc_fail(err, MSC_EINPUT, "profile image: unknown geodesic "
                        "method %u", geod);
    if (nv < n || nv > INT32_MAX || nf < 1 || nf > INT32_MAX)
        return msc_fail(err, MSC_EINPUT, "profile image: mesh of %u vertices "
                        "and %u triangles cannot hold %u samples", nv, nf, n);
    if (hf > 1 || oriented > 1)
        return msc_fail(err, MSC_EINPUT, "profile image: fields flag %u or "
                        "oriented flag %u not 0 or 1", hf, oriented);
    size_t want = image_len(n, nv, (int)hf);
    if (want != len)
        return msc_fail(err, MSC_EINPUT, "profile image: %zu bytes, but its "
                        "counts (%u samples, %u vertices%s) need %zu", len, n,
                        nv, hf ? ", with fields" : "", want);
    out->n_ext = (int)n_ext;
    out->n_samples = (int)n;
    out->geodesic = (msc_geodesic_method)geod;
    out->nv = (int)nv;
    out->nf = (int)nf;
    out->oriented = (int)oriented;
    out->max_geodesic = msc_get_f64(b + 40);
    out->area = msc_get_f64(b + 48);
    *has_fields = (int)hf;
    if (!(isfinite(out->max_geodesic) && out->max_geodesic > 0) ||
        !(isfinite(out->area) && out->area > 0))
        return msc_fail(err, MSC_EINPUT, "profile image: max geodesic %g or "
                        "area %g not positive and finite", out->max_geodesic,
                        out->area);
    return MSC_OK;
}

static const unsigned char *get_f32s(const unsigned char *r, float *f,
                                     size_t n)
{
    for (size_t i = 0; i < n; i++, r += 4) {
        uint32_t v = msc_get_u32(r);
        memcpy(&f[i], &v, sizeof v);
    }
    return r;
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Samples in range and distinct; geo finite, non-negative, symmetric, with a
 * zero diagonal; fields non-negative (INFINITY allowed: unused vertices). */
static int check_contents(const msc_profile *p, msc_err *err)
{
    int n = p->n_samples;
    int *sorted = malloc((size_t)n * sizeof *sorted);
    if (!sorted)
        return msc_fail(err, MSC_ENOMEM, "profile image: no memory");
    memcpy(sorted, p->samples, (size_t)n * sizeof *sorted);
    qsort(sorted, (size_t)n, sizeof *sorted, cmp_int);
    int dup = 0;
    for (int i = 1; i < n; i++)
        dup |= sorted[i] == sorted[i - 1];
    free(sorted);
    if (dup)
        return msc_fail(err, MSC_EINPUT, "profile image: a vertex is sampled "
                        "twice");
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double g = p->geo[(size_t)i * n + j];
            if (!isfinite(g) || g < 0 || (i == j && g != 0) ||
                g != p->geo[(size_t)j * n + i])
                return msc_fail(err, MSC_EINPUT, "profile image: geodesic "
                                "matrix entry (%d, %d) = %g is not a "
                                "distance", i, j, g);
        }
    for (size_t i = 0; i < (size_t)n * n * 2; i++)
        if (!(fabsf(p->grad[i]) <= 1.0f + 1e-5f))
            return msc_fail(err, MSC_EINPUT, "profile image: gradient entry "
                            "%zu is not a unit-vector component", i);
    if (p->fields)
        for (size_t i = 0; i < (size_t)n * p->nv; i++)
            if (!(p->fields[i] >= 0))
                return msc_fail(err, MSC_EINPUT, "profile image: distance "
                                "field entry %zu is negative or NaN", i);
    return MSC_OK;
}

static int read_arrays(const unsigned char *b, msc_profile *out,
                       int has_fields, msc_err *err)
{
    int n = out->n_samples;
    size_t nf = has_fields ? (size_t)n * out->nv : 0;
    out->samples = malloc((size_t)n * sizeof *out->samples);
    out->geo = malloc((size_t)n * n * sizeof *out->geo);
    out->grad = malloc((size_t)n * n * 2 * sizeof *out->grad);
    out->fields = has_fields ? malloc(nf * sizeof *out->fields) : NULL;
    if (!out->samples || !out->geo || !out->grad ||
        (has_fields && !out->fields))
        return msc_fail(err, MSC_ENOMEM, "profile image: no memory for %d "
                        "samples", n);
    const unsigned char *r = b + HEADER_LEN;
    for (int i = 0; i < n; i++, r += 4) {
        uint32_t s = msc_get_u32(r);
        if (s >= (uint32_t)out->nv)
            return msc_fail(err, MSC_EINPUT, "profile image: sample %d is "
                            "vertex %u of a %d-vertex mesh", i, s, out->nv);
        out->samples[i] = (int)s;
    }
    for (size_t i = 0; i < (size_t)n * n; i++, r += 8)
        out->geo[i] = msc_get_f64(r);
    r = get_f32s(r, out->grad, (size_t)n * n * 2);
    get_f32s(r, out->fields, nf);
    return check_contents(out, err);
}

int msc_profile_deserialize(const unsigned char *buf, size_t len,
                            msc_profile *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    if (!buf)
        return msc_fail(err, MSC_EINPUT, "profile image: no buffer");
    int has_fields = 0;
    int rc = read_header(buf, len, out, &has_fields, err);
    if (!rc && msc_get_u64(buf + len - CHECKSUM_LEN) != msc_fnv1a(buf, len - CHECKSUM_LEN))
        rc = msc_fail(err, MSC_EINPUT, "profile image: checksum mismatch "
                      "(corrupted or truncated)");
    if (!rc)
        rc = read_arrays(buf, out, has_fields, err);
    if (rc)
        msc_profile_free(out);
    return rc;
}
