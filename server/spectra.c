/* Kept Laplace-Beltrami spectra of stored meshes (spectra.h). */
#include "spectra.h"

#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "blobs.h"
#include "log.h"

/* Bumped when the spectrum computed for a mesh changes (core/spectrum.c),
 * so that old files are not read for new ones (the collector drops them). */
#define SPECTRA_VERSION 2
#define MAGIC "MSCSPEC1"
#define HEADER 16

/* Meshes whose spectrum is being computed: a second request for one waits
 * for the first instead of computing it again (the warmer and a fetch
 * often want the same shape at the same moment). */
#define IN_FLIGHT_MAX 16
static pthread_mutex_t flight_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t flight_cv = PTHREAD_COND_INITIALIZER;
static char in_flight[IN_FLIGHT_MAX][SPECTRA_NAME_MAX];

static int flight_find(const char *name)
{
    for (int i = 0; i < IN_FLIGHT_MAX; i++)
        if (!strcmp(in_flight[i], name))
            return i;
    return -1;
}

/* Waits while name is being computed elsewhere, then claims it; returns
 * the slot, or -1 when every slot is taken (compute without a claim). */
static int flight_claim(const char *name)
{
    pthread_mutex_lock(&flight_mu);
    while (flight_find(name) >= 0)
        pthread_cond_wait(&flight_cv, &flight_mu);
    int slot = flight_find("");
    if (slot >= 0)
        snprintf(in_flight[slot], sizeof in_flight[slot], "%s", name);
    pthread_mutex_unlock(&flight_mu);
    return slot;
}

static void flight_release(int slot)
{
    if (slot < 0)
        return;
    pthread_mutex_lock(&flight_mu);
    in_flight[slot][0] = 0;
    pthread_cond_broadcast(&flight_cv);
    pthread_mutex_unlock(&flight_mu);
}

void spectra_name(const char *sha256, int k, char *out, size_t len)
{
    snprintf(out, len, "%s-k%d-v%d.lbs", sha256, k, SPECTRA_VERSION);
}

static size_t file_size(size_t nv, size_t k)
{
    return HEADER + 4 * (k + nv + nv * k) + MSC_SHA256_LEN;
}

static void put_u32(unsigned char *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}

static uint32_t get_u32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
           (uint32_t)b[3] << 24;
}

static void put_float(unsigned char *b, double x)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, 4);
    put_u32(b, u);
}

static double get_float(const unsigned char *b)
{
    uint32_t u = get_u32(b);
    float f;
    memcpy(&f, &u, 4);
    return f;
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

/* The header and digest of buf (len bytes) checked; nv and k from it. */
static int parse(const unsigned char *buf, size_t len, uint32_t *nv,
                 uint32_t *k, msc_err *err)
{
    unsigned char digest[MSC_SHA256_LEN];
    if (len < HEADER + MSC_SHA256_LEN || memcmp(buf, MAGIC, 8))
        return msc_fail(err, MSC_EINPUT, "not a spectrum file (%zu bytes, no "
                        "%s header)", len, MAGIC);
    *nv = get_u32(buf + 8);
    *k = get_u32(buf + 12);
    if (*nv == 0 || *k == 0 || *nv > INT_MAX / *k ||
        file_size(*nv, *k) != len)
        return msc_fail(err, MSC_EINPUT, "spectrum of %u vertices x %u "
                        "eigenfunctions cannot be %zu bytes", *nv, *k, len);
    msc_sha256_buf(buf, len - MSC_SHA256_LEN, digest);
    if (memcmp(digest, buf + len - MSC_SHA256_LEN, MSC_SHA256_LEN))
        return msc_fail(err, MSC_EINPUT, "spectrum digest mismatch (the file "
                        "is damaged)");
    const unsigned char *p = buf + HEADER;
    for (size_t i = 0; i < *k + *nv + (size_t)*nv * *k; i++, p += 4)
        if (!isfinite(get_float(p)))
            return msc_fail(err, MSC_EINPUT, "spectrum value %zu is not "
                            "finite", i);
    return MSC_OK;
}

/* The kept file, if it is whole and of this mesh's size. */
static int read_kept(const char *path, const msc_mesh *m, int k,
                     msc_spectrum *out)
{
    unsigned char *buf;
    size_t len, want = file_size((size_t)m->nv, (size_t)k);
    uint32_t nv, kk;
    msc_err err;
    if (blobs_read(path, want, &buf, &len, NULL, &err))
        return 0;
    int ok = !parse(buf, len, &nv, &kk, &err) && nv == (uint32_t)m->nv &&
             kk == (uint32_t)k;
    if (ok) {
        out->nv = m->nv;
        out->k = k;
        out->lambda = malloc((size_t)k * sizeof *out->lambda);
        out->mass = malloc((size_t)m->nv * sizeof *out->mass);
        out->phi = malloc((size_t)m->nv * k * sizeof *out->phi);
        ok = out->lambda && out->mass && out->phi;
    }
    if (ok) {
        const unsigned char *p = buf + HEADER;
        for (int i = 0; i < k; i++, p += 4)
            out->lambda[i] = get_float(p);
        for (int v = 0; v < m->nv; v++, p += 4)
            out->mass[v] = get_float(p);
        for (size_t i = 0; i < (size_t)m->nv * k; i++, p += 4)
            out->phi[i] = get_float(p);
    } else {
        msc_spectrum_free(out);
    }
    free(buf);
    return ok;
}

static int write_kept(const char *data_dir, const char *path,
                      const msc_spectrum *s, msc_err *err)
{
    size_t len = file_size((size_t)s->nv, (size_t)s->k);
    unsigned char *buf = malloc(len);
    if (!buf)
        return msc_fail(err, MSC_ENOMEM, "no memory for a %zu-byte spectrum",
                        len);
    memcpy(buf, MAGIC, 8);
    put_u32(buf + 8, (uint32_t)s->nv);
    put_u32(buf + 12, (uint32_t)s->k);
    unsigned char *p = buf + HEADER;
    for (int i = 0; i < s->k; i++, p += 4)
        put_float(p, s->lambda[i]);
    for (int v = 0; v < s->nv; v++, p += 4)
        put_float(p, s->mass[v]);
    for (size_t i = 0; i < (size_t)s->nv * s->k; i++, p += 4)
        put_float(p, s->phi[i]);
    msc_sha256_buf(buf, len - MSC_SHA256_LEN, p);
    int rc = blobs_write(data_dir, path, buf, len, err);
    free(buf);
    return rc;
}

int spectra_get(const char *data_dir, const char *sha256, const msc_mesh *m,
                int k, msc_spectrum *out, msc_err *err)
{
    char name[SPECTRA_NAME_MAX], path[PATH_MAX];
    memset(out, 0, sizeof *out);
    spectra_name(sha256, k, name, sizeof name);
    int rc = blobs_path(data_dir, SPECTRA_AREA, name, 1, path, sizeof path,
                        err);
    if (rc)
        return rc;
    if (read_kept(path, m, k, out))
        return MSC_OK;
    int slot = flight_claim(name);
    if (read_kept(path, m, k, out)) { /* computed while we waited */
        flight_release(slot);
        return MSC_OK;
    }
    double t0 = mscd_mono();
    rc = msc_spectrum_compute(m, k, out, err);
    if (!rc) {
        round_to_float(out);
        msc_err werr;
        if (write_kept(data_dir, path, out, &werr))
            mscd_log(NULL, "spectrum of %.12s not kept: %s", sha256,
                     werr.msg);
        mscd_log(NULL, "spectrum of %.12s (%d vertices, %d eigenfunctions) "
                 "computed in %.2f s", sha256, m->nv, k, mscd_mono() - t0);
    }
    flight_release(slot);
    return rc;
}

int spectra_kept(const char *data_dir, const char *sha256, int nv, int k)
{
    char name[SPECTRA_NAME_MAX], path[PATH_MAX];
    struct stat st;
    msc_err err;
    spectra_name(sha256, k, name, sizeof name);
    return !blobs_path(data_dir, SPECTRA_AREA, name, 1, path, sizeof path,
                       &err) &&
           stat(path, &st) == 0 &&
           (size_t)st.st_size == file_size((size_t)nv, (size_t)k);
}

int spectra_verify(const char *path, msc_err *err)
{
    unsigned char *buf;
    size_t len;
    uint32_t nv, k;
    int rc = blobs_read(path, (size_t)1 << 34, &buf, &len, NULL, err);
    if (rc)
        return rc;
    rc = parse(buf, len, &nv, &k, err);
    free(buf);
    return rc ? -1 : 0;
}
