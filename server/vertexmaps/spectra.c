/* Kept Laplace-Beltrami spectra of stored meshes (spectra.h), in the frame
 * and with the in-flight claims of kept.h. */
#include "vertexmaps/spectra.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "datadir/kept.h"

/* Bumped when the spectrum computed for a mesh changes (core/vertexmap/spectrum.c),
 * so that old files are not read for new ones (the collector drops them). */
#define SPECTRA_VERSION 2
#define HEADER 8 /* u32 nv, u32 k, after the magic */

/* What spectra_get asks kept_get for. */
typedef struct want {
    const char *sha256;
    const msc_mesh *m;
    int k;
    msc_spectrum *out;
} want;

void spectra_name(const char *sha256, int k, char *out, size_t len)
{
    snprintf(out, len, "%s-k%d-v%d.lbs", sha256, k, SPECTRA_VERSION);
}

static size_t body_size(size_t nv, size_t k)
{
    return HEADER + 4 * (k + nv + nv * k);
}

static size_t body_len(const void *ctx)
{
    const want *w = ctx;
    return body_size((size_t)w->m->nv, (size_t)w->k);
}

/* Rounds every value to float, as the file keeps them. */
static void round_to_float(msc_spectrum *s)
{
    for (int i = 0; i < s->k; i++)
        s->lambda[i] = (float)s->lambda[i];
    for (int v = 0; v < s->nv; v++)
        s->mass[v] = (float)s->mass[v];
    for (size_t i = 0; i < (size_t)s->nv * s->k; i++)
        s->phi[i] = (float)s->phi[i];
}

/* The sizes of a body of len bytes, checked against it. */
static int parse(const unsigned char *body, size_t len, uint32_t *nv,
                 uint32_t *k, msc_err *err)
{
    if (len < HEADER)
        return msc_fail(err, MSC_EINPUT, "spectrum of %zu bytes has no "
                        "sizes", len);
    *nv = msc_get_u32(body);
    *k = msc_get_u32(body + 4);
    if (*nv == 0 || *k == 0 || *nv > INT_MAX / *k ||
        body_size(*nv, *k) != len)
        return msc_fail(err, MSC_EINPUT, "spectrum of %u vertices x %u "
                        "eigenfunctions cannot be %zu bytes", *nv, *k,
                        len + KEPT_FRAME);
    const unsigned char *p = body + HEADER;
    for (size_t i = 0; i < *k + *nv + (size_t)*nv * *k; i++, p += 4)
        if (!isfinite(kept_get_f32(p)))
            return msc_fail(err, MSC_EINPUT, "spectrum value %zu is not "
                            "finite", i);
    return MSC_OK;
}

static int load(void *ctx, const unsigned char *body)
{
    want *w = ctx;
    msc_spectrum *out = w->out;
    int nv = w->m->nv, k = w->k;
    uint32_t fnv, fk;
    msc_err err;
    if (parse(body, body_len(w), &fnv, &fk, &err) || fnv != (uint32_t)nv ||
        fk != (uint32_t)k)
        return 0;
    out->nv = nv;
    out->k = k;
    out->lambda = malloc((size_t)k * sizeof *out->lambda);
    out->mass = malloc((size_t)nv * sizeof *out->mass);
    out->phi = malloc((size_t)nv * k * sizeof *out->phi);
    if (!out->lambda || !out->mass || !out->phi) {
        msc_spectrum_free(out);
        return 0;
    }
    const unsigned char *p = body + HEADER;
    for (int i = 0; i < k; i++, p += 4)
        out->lambda[i] = kept_get_f32(p);
    for (int v = 0; v < nv; v++, p += 4)
        out->mass[v] = kept_get_f32(p);
    for (size_t i = 0; i < (size_t)nv * k; i++, p += 4)
        out->phi[i] = kept_get_f32(p);
    return 1;
}

static int compute(void *ctx, msc_err *err)
{
    want *w = ctx;
    int rc = msc_spectrum_compute(w->m, w->k, w->out, err);
    if (!rc)
        round_to_float(w->out);
    return rc;
}

static void describe(const void *ctx, char *out, size_t len)
{
    const want *w = ctx;
    snprintf(out, len, "spectrum of %.12s (%d vertices, %d eigenfunctions)",
             w->sha256, w->m->nv, w->k);
}

static void store(const void *ctx, unsigned char *body)
{
    const msc_spectrum *s = ((const want *)ctx)->out;
    unsigned char *p = msc_put_u32(body, (uint32_t)s->nv);
    p = msc_put_u32(p, (uint32_t)s->k);
    for (int i = 0; i < s->k; i++)
        p = kept_put_f32(p, (float)s->lambda[i]);
    for (int v = 0; v < s->nv; v++)
        p = kept_put_f32(p, (float)s->mass[v]);
    for (size_t i = 0; i < (size_t)s->nv * s->k; i++)
        p = kept_put_f32(p, (float)s->phi[i]);
}

static const kept_ops OPS = {"MSCSPEC1", body_len, load, compute, describe,
                             store};

int spectra_get(const char *data_dir, const char *sha256, const msc_mesh *m,
                int k, msc_spectrum *out, msc_err *err)
{
    char name[SPECTRA_NAME_MAX];
    memset(out, 0, sizeof *out);
    spectra_name(sha256, k, name, sizeof name);
    want w = {sha256, m, k, out};
    return kept_get(data_dir, SPECTRA_AREA, name, &OPS, &w, err);
}

int spectra_kept(const char *data_dir, const char *sha256, int nv, int k)
{
    char name[SPECTRA_NAME_MAX];
    spectra_name(sha256, k, name, sizeof name);
    return kept_present(data_dir, SPECTRA_AREA, name,
                        body_size((size_t)nv, (size_t)k));
}

int spectra_verify(const char *path, msc_err *err)
{
    unsigned char *buf;
    size_t len;
    uint32_t nv, k;
    int rc = kept_read_file(path, OPS.magic, "spectrum", &buf, &len, err);
    if (rc)
        return -1;
    rc = parse(buf + KEPT_MAGIC_LEN, len, &nv, &k, err);
    free(buf);
    return rc ? -1 : 0;
}
