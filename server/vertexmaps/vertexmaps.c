/* The kept per-vertex maps of finished jobs (vertexmaps.h). */
#include "vertexmaps/vertexmaps.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "datadir/blobs.h"
#include "datadir/kept.h"
#include "daemon/log.h"
#include "text_rules.h"
#include "msc/parallel.h"
#include "msc/result.h"
#include "vertexmaps/fields.h"
#include "vertexmaps/spectra.h"
#include "msc/vertex_map.h"

/* The maps' method version and --vertex-basis are in the name: maps an
 * older mscd kept (made by an older method: JOB-FROM-TO.u32,
 * JOB-FROM-TO.vN.u32) or one with another --vertex-basis made are not
 * served, and the collector drops them. Version 4: auto's cap went from
 * 120 to 160 (msc_vmap_basis), so a v3 map of auto may be of another
 * basis. Version 5: the entries in a kept frame (kept.h: a magic, the
 * SHA-256 of the file last), so a flipped bit is found, not served. */
#define MAP_EXT ".u32"
#define MAP_MAGIC "MSCVMAP5"

static int map_path(const vmap_env *env, const char *job, int from, int to,
                    char *path, size_t len, msc_err *err)
{
    char name[MSCD_JOB_ID_MAX + 48], tag[16];
    vertexmaps_basis_tag(env->vertex_basis, tag, sizeof tag);
    snprintf(name, sizeof name, "%s-%d-%d.k%s.v%d%s", job, from, to, tag,
             VERTEXMAPS_VERSION, MAP_EXT);
    return blobs_path(env->data_dir, "vertexmaps", name, 0, path, len,
                      err);
}

int vertexmaps_read_file(const char *path, uint32_t nv_from, uint32_t nv_to,
                         uint32_t **out)
{
    *out = NULL;
    unsigned char *buf;
    size_t len, want = KEPT_FRAME + (size_t)nv_from * 4;
    msc_err err;
    if (blobs_read(path, want, &buf, &len, NULL, &err))
        return 0;
    if (len != want || !kept_frame_ok(buf, len, MAP_MAGIC)) {
        free(buf);
        return 0;
    }
    uint32_t *m = malloc((size_t)nv_from * sizeof *m + 1);
    for (uint32_t v = 0; m && v < nv_from; v++) {
        const unsigned char *b = buf + KEPT_MAGIC_LEN + 4 * (size_t)v;
        m[v] = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
               (uint32_t)b[3] << 24;
        if (m[v] >= nv_to) {
            free(m);
            m = NULL;
        }
    }
    free(buf);
    *out = m;
    return m != NULL;
}

static int write_kept(const vmap_env *env, const char *path,
                      const uint32_t *m, uint32_t n, msc_err *err)
{
    size_t len = KEPT_FRAME + (size_t)n * 4;
    unsigned char *buf = malloc(len);
    if (!buf)
        return msc_fail(err, MSC_ENOMEM, "no memory for a %u-vertex map", n);
    for (uint32_t v = 0; v < n; v++)
        msc_put_u32(buf + KEPT_MAGIC_LEN + 4 * (size_t)v, m[v]);
    int rc = kept_write_frame(env->data_dir, path, MAP_MAGIC, buf, len, err);
    free(buf);
    return rc;
}

/* Mesh and profile (with distance fields, kept per mesh: fields.h) of
 * shape k, its samples checked against the result's: they are
 * deterministic, so a difference means the stored result came from
 * another build. */
static int load_shape(const vmap_env *env, const store_job *j,
                      const store_shape *sh, const Msc__Shape *rs,
                      msc_mesh *m, msc_profile *p, msc_err *err)
{
    msc_profile_params pp = {.n_ext = j->params.n_ext,
                             .n_samples = j->params.n_samples,
                             .geodesic = j->params.geodesic,
                             .keep_fields = 1};
    int rc = cache_load_mesh(env->ca, sh->sha256, (msc_format)sh->format,
                             env->max_vertices, m, err);
    if (rc)
        return rc;
    /* The job's profile is normally cached, without its fields. */
    pp.keep_fields = 0;
    if (cache_get(env->ca, j->id, sh->sha256, &pp, p)) {
        rc = fields_get(env->data_dir, sh->sha256, m, p, err);
    } else {
        pp.keep_fields = 1;
        rc = msc_profile_compute(m, &pp, p, err);
        if (!rc)
            fields_keep(env->data_dir, j->id, sh->sha256, p);
    }
    if (rc)
        return rc;
    if ((uint32_t)m->nv != rs->vertices ||
        rs->n_samples != (size_t)p->n_samples)
        return msc_fail(err, MSC_EINTERNAL, "shape %s: the stored result does "
                        "not match its mesh", sh->name);
    for (int i = 0; i < p->n_samples; i++)
        if (rs->samples[i] != (uint32_t)p->samples[i])
            return msc_fail(err, MSC_EINTERNAL, "shape %s: the stored result's "
                            "samples differ from this build's; submit the "
                            "collection again", sh->name);
    return MSC_OK;
}

/* Both shapes of a pair, each with its spectrum, loaded on two threads:
 * their sample fields and spectra, when not kept, are most of a map's
 * cost. */
typedef struct load_job {
    const vmap_env *env;
    const store_job *j;
    const store_shape *sh[2];
    const Msc__Shape *rs[2];
    msc_mesh *m[2];
    msc_profile *p[2];
    msc_spectrum *s[2];
} load_job;

static int load_one(void *ctx, int i, msc_err *err)
{
    load_job *lj = ctx;
    int rc = load_shape(lj->env, lj->j, lj->sh[i], lj->rs[i], lj->m[i],
                        lj->p[i], err);
    return rc ? rc
              : spectra_get(lj->env->data_dir, lj->sh[i]->sha256, lj->m[i],
                            msc_vmap_basis(lj->env->vertex_basis,
                                           lj->m[i]->nv),
                            lj->s[i], err);
}

/* The result's sample map from -> to (either order), as indices. */
static void sample_map(const Msc__Result *r, int M, int from, int to,
                       int *dense)
{
    int k = from < to ? from : to, l = from < to ? to : from;
    const Msc__PairMap *pm = r->pairs[msc_pair_index(M, k, l)];
    for (size_t i = 0; i < pm->n_samples; i++) {
        if (from < to)
            dense[i] = (int)pm->samples[i];
        else
            dense[pm->samples[i]] = (int)i;
    }
}

static int compute(const vmap_env *env, const store_job *j,
                   const store_shape *shapes, int M, const Msc__Result *r,
                   int from, int to, uint32_t *out, msc_err *err)
{
    msc_mesh ma = {0}, mb = {0};
    msc_profile pa = {0}, pb = {0};
    msc_spectrum sa = {0}, sb = {0};
    int ns = j->params.n_samples;
    int *dense = malloc((size_t)ns * sizeof *dense);
    int *vm = malloc((size_t)r->shapes[from]->vertices * sizeof *vm + 1);
    int rc = dense && vm ? MSC_OK
                         : msc_fail(err, MSC_ENOMEM, "no memory for a vertex "
                                    "map");
    load_job lj = {.env = env, .j = j, .sh = {&shapes[from], &shapes[to]},
                   .rs = {r->shapes[from], r->shapes[to]}, .m = {&ma, &mb},
                   .p = {&pa, &pb}, .s = {&sa, &sb}};
    if (!rc)
        rc = msc_parallel_for(2, 2, load_one, &lj, 0, NULL, err);
    if (!rc) {
        sample_map(r, M, from, to, dense);
        rc = msc_vertex_map(&ma, &pa, &mb, &pb, dense, &sa, &sb, 2, vm, err);
    }
    msc_spectrum_free(&sa);
    msc_spectrum_free(&sb);
    for (int v = 0; !rc && v < ma.nv; v++)
        out[v] = (uint32_t)vm[v];
    msc_mesh_free(&ma);
    msc_mesh_free(&mb);
    msc_profile_free(&pa);
    msc_profile_free(&pb);
    free(dense);
    free(vm);
    return rc;
}

int vertexmaps_get(const vmap_env *env, const store_job *j,
                   const store_shape *shapes, int M, const Msc__Result *r,
                   int from, int to, uint32_t **out, int *cached,
                   msc_err *err)
{
    *out = NULL;
    *cached = 0;
    uint32_t nv_from = r->shapes[from]->vertices, nv_to = r->shapes[to]->vertices;
    char path[PATH_MAX];
    int rc = map_path(env, j->id, from, to, path, sizeof path, err);
    if (rc)
        return rc;
    if (vertexmaps_read_file(path, nv_from, nv_to, out)) {
        *cached = 1;
        return MSC_OK;
    }
    uint32_t *m = malloc((size_t)nv_from * sizeof *m + 1);
    if (!m)
        return msc_fail(err, MSC_ENOMEM, "no memory for a %u-vertex map",
                        nv_from);
    double t0 = mscd_mono();
    rc = compute(env, j, shapes, M, r, from, to, m, err);
    if (rc) {
        free(m);
        return rc;
    }
    msc_err werr;
    if (write_kept(env, path, m, nv_from, &werr))
        mscd_log(j->id, "vertex map %d->%d not kept: %s", from, to, werr.msg);
    mscd_log(j->id, "vertex map %d->%d computed in %.2f s", from, to,
             mscd_mono() - t0);
    *out = m;
    return MSC_OK;
}

int vertexmaps_drop(const vmap_env *env, const char *job)
{
    char dir[PATH_MAX + 16];
    snprintf(dir, sizeof dir, "%s/vertexmaps", env->data_dir);
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        /* by the parsed name, not a prefix: job "a" must not take "a-b"'s */
        char of[MSCD_JOB_ID_MAX];
        int from, to;
        if (vertexmaps_parse_name(e->d_name, env->vertex_basis, of, &from,
                                  &to) < 0 ||
            strcmp(of, job))
            continue;
        char path[PATH_MAX];
        msc_err err;
        if (!blobs_path(env->data_dir, "vertexmaps", e->d_name, 0, path,
                        sizeof path, &err) && unlink(path) == 0)
            n++;
    }
    closedir(d);
    return n;
}

/* The number of a ".<tag>N" that ends name[0..*n), then cut off; -1 (and
 * *n kept) if it does not end so. */
static long cut_tag(const char *name, size_t *n, char tag)
{
    size_t v = *n;
    while (v > 0 && *n - v < 7 && name[v - 1] >= '0' && name[v - 1] <= '9')
        v--;
    if (v == *n || v < 2 || name[v - 1] != tag || name[v - 2] != '.')
        return -1;
    long x = 0;
    for (size_t i = v; i < *n; i++)
        x = 10 * x + (name[i] - '0');
    *n = v - 2;
    return x;
}

void vertexmaps_basis_tag(int basis, char *out, size_t len)
{
    if (basis > 0)
        snprintf(out, len, "%d", basis);
    else
        snprintf(out, len, "auto");
}

/* 1 if a ".k<tag>" (letters and digits) ending name[0..*n) is ".k" want,
 * 0 if it is another, either cut off; -1 (and *n kept) if there is none. */
static int cut_basis(const char *name, size_t *n, const char *want)
{
    size_t v = *n;
    while (v > 0 && *n - v < 8 &&
           ((name[v - 1] >= '0' && name[v - 1] <= '9') ||
            (name[v - 1] >= 'a' && name[v - 1] <= 'z')))
        v--;
    if (v < 1 || name[v - 1] != '.' || v == *n || name[v] != 'k')
        return -1;
    size_t len = *n - v - 1;
    int same = strlen(want) == len && !memcmp(name + v + 1, want, len);
    *n = v - 1;
    return same;
}

int vertexmaps_parse_name(const char *name, int basis,
                          char job[MSCD_JOB_ID_MAX], int *from, int *to)
{
    /* JOB-FROM-TO.kB.vV.u32, where JOB may itself hold '-': the last two */
    size_t n = strlen(name), ext = strlen(MAP_EXT);
    if (n <= ext || strcmp(name + n - ext, MAP_EXT))
        return -1;
    n -= ext;
    char tag[16];
    vertexmaps_basis_tag(basis, tag, sizeof tag);
    long version = cut_tag(name, &n, 'v');
    int same_basis = cut_basis(name, &n, tag) == 1;
    int old = version != VERTEXMAPS_VERSION || !same_basis;
    char tmp[256];
    if (n < 5 || n >= sizeof tmp)
        return -1;
    memcpy(tmp, name, n);
    tmp[n] = 0;
    char *d2 = strrchr(tmp, '-');
    if (!d2 || d2 == tmp)
        return -1;
    *d2 = 0;
    char *d1 = strrchr(tmp, '-');
    if (!d1 || d1 == tmp || (size_t)(d1 - tmp) >= MSCD_JOB_ID_MAX)
        return -1;
    *d1 = 0;
    if (!msc_job_id_ok(tmp)) /* a stray file, not a job's */
        return -1;
    char *end;
    long a = strtol(d1 + 1, &end, 10);
    if (end == d1 + 1 || *end || a < 0 || a > 1000000)
        return -1;
    long b = strtol(d2 + 1, &end, 10);
    if (end == d2 + 1 || *end || b < 0 || b > 1000000)
        return -1;
    memcpy(job, tmp, strlen(tmp) + 1); /* shorter than MSCD_JOB_ID_MAX */
    *from = (int)a;
    *to = (int)b;
    return old;
}
