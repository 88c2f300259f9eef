/* Stage 2's output as bytes (graph.h): pair graphs with the shapes they
 * join, so that the graphs one process computed can be read by another
 * (a cluster's workers write them to the shared data directory, and the
 * worker of stage 3 reads them all).
 *
 * Layout, all little-endian whatever the host:
 *   "MSCG"  u32 format  u32 MSC_ALGO_VERSION  u32 count
 *   count times:  u32 k  u32 l  u32 n  u32 n_ext  u32 n_samples
 *     n times:    u32 perm[n_ext]  f64 d_iso  f64 D  f64 orient
 *                 u32 setting  u32 dense[n_samples]
 *   u64 FNV-1a of every byte before it (image_bytes.h)
 * Doubles are stored as their bits, so a graph read back is the graph
 * written, to the last bit, and stage 3 gives the same bytes from it. */
#include "msc/graph.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "image_bytes.h"

#define FORMAT_VERSION 2
#define HEADER_LEN 16
#define PAIR_LEN 20
#define CHECKSUM_LEN 8

static uint64_t candidate_len(uint64_t n_ext, uint64_t n_samples)
{
    return 4 * n_ext + 28 + 4 * n_samples;
}

void msc_pair_graphs_free(msc_pair_graph *G, int n)
{
    for (int i = 0; G && i < n; i++)
        msc_pair_graph_free(&G[i]);
    free(G);
}

int msc_pair_graphs_serialize(const int *k, const int *l,
                              const msc_pair_graph *G, int n,
                              unsigned char **buf, size_t *len, msc_err *err)
{
    *buf = NULL;
    *len = 0;
    if (n < 0 || (n > 0 && (!k || !l)))
        return msc_fail(err, MSC_EINPUT, "pair graphs image: %d pairs", n);
    uint64_t total = HEADER_LEN + CHECKSUM_LEN + (uint64_t)n * PAIR_LEN;
    for (int i = 0; G && i < n; i++)
        total += (uint64_t)G[i].n * candidate_len((uint64_t)G[i].n_ext,
                                                  (uint64_t)G[i].n_samples);
    unsigned char *o = total <= SIZE_MAX ? malloc((size_t)total) : NULL;
    if (!o)
        return msc_fail(err, MSC_ENOMEM, "pair graphs image: no memory for "
                        "%llu bytes", (unsigned long long)total);
    unsigned char *w = o;
    memcpy(w, "MSCG", 4);
    w = msc_put_u32(w + 4, FORMAT_VERSION);
    w = msc_put_u32(w, MSC_ALGO_VERSION);
    w = msc_put_u32(w, (uint32_t)n);
    for (int i = 0; i < n; i++) {
        const msc_pair_graph *g = G ? &G[i] : NULL;
        w = msc_put_u32(w, (uint32_t)k[i]);
        w = msc_put_u32(w, (uint32_t)l[i]);
        w = msc_put_u32(w, g ? (uint32_t)g->n : 0);
        w = msc_put_u32(w, g ? (uint32_t)g->n_ext : 0);
        w = msc_put_u32(w, g ? (uint32_t)g->n_samples : 0);
        for (int c = 0; g && c < g->n; c++) {
            const msc_candidate *cd = &g->c[c];
            for (int e = 0; e < g->n_ext; e++)
                w = msc_put_u32(w, (uint32_t)cd->map.perm[e]);
            w = msc_put_f64(w, cd->map.d_iso);
            w = msc_put_f64(w, cd->D);
            w = msc_put_f64(w, cd->orient);
            w = msc_put_u32(w, (uint32_t)cd->setting);
            for (int s = 0; s < g->n_samples; s++)
                w = msc_put_u32(w, (uint32_t)cd->dense[s]);
        }
    }
    msc_put_u64(w, msc_fnv1a(o, (size_t)(w - o)));
    *buf = o;
    *len = (size_t)total;
    return MSC_OK;
}

/* A candidate's maps must index the pair's shapes: perm a permutation of
 * the extremities, dense entries samples of b. */
static int read_candidate(const unsigned char *r, int ne, int ns,
                          msc_candidate *c, msc_err *err)
{
    unsigned seen = 0;
    for (int e = 0; e < ne; e++, r += 4) {
        uint32_t v = msc_get_u32(r);
        if (v >= (uint32_t)ne || (seen >> v & 1u))
            return msc_fail(err, MSC_EINPUT, "pair graphs image: an "
                            "extremity map is not a permutation of %d", ne);
        seen |= 1u << v;
        c->map.perm[e] = (int)v;
    }
    c->map.d_iso = msc_get_f64(r);
    c->D = msc_get_f64(r + 8);
    c->orient = msc_get_f64(r + 16);
    uint32_t setting = msc_get_u32(r + 24);
    if (setting >= MSC_MAX_DENSE_SETTINGS)
        return msc_fail(err, MSC_EINPUT, "pair graphs image: dense setting "
                        "%u of at most %d", setting, MSC_MAX_DENSE_SETTINGS);
    c->setting = (int)setting;
    r += 28;
    c->dense = malloc((size_t)ns * sizeof *c->dense);
    if (!c->dense)
        return msc_fail(err, MSC_ENOMEM, "pair graphs image: no memory");
    for (int s = 0; s < ns; s++, r += 4) {
        uint32_t v = msc_get_u32(r);
        if (v >= (uint32_t)ns)
            return msc_fail(err, MSC_EINPUT, "pair graphs image: a dense map "
                            "entry %u of %d samples", v, ns);
        c->dense[s] = (int)v;
    }
    return MSC_OK;
}

/* One pair's record at *r, with at most end - *r bytes left. */
static int read_pair(const unsigned char **r, const unsigned char *end,
                     int *k, int *l, msc_pair_graph *g, msc_err *err)
{
    const unsigned char *p = *r;
    if ((size_t)(end - p) < PAIR_LEN)
        return msc_fail(err, MSC_EINPUT, "pair graphs image: truncated");
    uint32_t a = msc_get_u32(p), b = msc_get_u32(p + 4);
    uint32_t n = msc_get_u32(p + 8), ne = msc_get_u32(p + 12);
    uint32_t ns = msc_get_u32(p + 16);
    p += PAIR_LEN;
    if (a >= b || b > INT32_MAX)
        return msc_fail(err, MSC_EINPUT, "pair graphs image: pair (%u, %u) "
                        "is not two shapes in order", a, b);
    *k = (int)a;
    *l = (int)b;
    if (n > 0 && (ne < MSC_MIN_EXT || ne > MSC_MAX_EXT || ns < ne ||
                  ns > MSC_MAX_SAMPLES))
        return msc_fail(err, MSC_EINPUT, "pair graphs image: %u extremities "
                        "and %u samples out of range", ne, ns);
    uint64_t need = (uint64_t)n * candidate_len(ne, ns);
    if (need > (uint64_t)(end - p))
        return msc_fail(err, MSC_EINPUT, "pair graphs image: %u candidates "
                        "do not fit in what is left", n);
    if (n > 0 && !(g->c = calloc(n, sizeof *g->c)))
        return msc_fail(err, MSC_ENOMEM, "pair graphs image: no memory");
    g->n_ext = (int)ne;
    g->n_samples = (int)ns;
    for (uint32_t c = 0; c < n; c++) {
        g->n = (int)c + 1; /* so a failure frees what exists */
        int rc = read_candidate(p, (int)ne, (int)ns, &g->c[c], err);
        if (rc)
            return rc;
        p += candidate_len(ne, ns);
    }
    *r = p;
    return MSC_OK;
}

int msc_pair_graphs_deserialize(const unsigned char *buf, size_t len,
                                int **k, int **l, msc_pair_graph **G, int *n,
                                msc_err *err)
{
    *k = *l = NULL;
    *G = NULL;
    *n = 0;
    if (!buf || len < HEADER_LEN + CHECKSUM_LEN)
        return msc_fail(err, MSC_EINPUT, "pair graphs image: %zu bytes, "
                        "shorter than its header", buf ? len : 0);
    if (memcmp(buf, "MSCG", 4))
        return msc_fail(err, MSC_EINPUT, "pair graphs image: bad magic");
    uint32_t fmt = msc_get_u32(buf + 4), algo = msc_get_u32(buf + 8);
    if (fmt != FORMAT_VERSION || algo != MSC_ALGO_VERSION)
        return msc_fail(err, MSC_EINPUT, "pair graphs image: format %u, "
                        "algorithm %u; this build reads %d, %d", fmt, algo,
                        FORMAT_VERSION, MSC_ALGO_VERSION);
    if (msc_get_u64(buf + len - CHECKSUM_LEN) !=
        msc_fnv1a(buf, len - CHECKSUM_LEN))
        return msc_fail(err, MSC_EINPUT, "pair graphs image: checksum "
                        "mismatch (corrupted or truncated)");
    uint32_t count = msc_get_u32(buf + 12);
    const unsigned char *r = buf + HEADER_LEN, *end = buf + len - CHECKSUM_LEN;
    if (count > (size_t)(end - r) / PAIR_LEN)
        return msc_fail(err, MSC_EINPUT, "pair graphs image: %u pairs do not "
                        "fit in %zu bytes", count, len);
    size_t c = count ? count : 1;
    int *kk = malloc(c * sizeof *kk), *ll = malloc(c * sizeof *ll);
    msc_pair_graph *gg = calloc(c, sizeof *gg);
    int rc = kk && ll && gg ? MSC_OK
                            : msc_fail(err, MSC_ENOMEM, "pair graphs image: "
                                       "no memory for %u pairs", count);
    for (uint32_t i = 0; !rc && i < count; i++)
        rc = read_pair(&r, end, &kk[i], &ll[i], &gg[i], err);
    if (!rc && r != end)
        rc = msc_fail(err, MSC_EINPUT, "pair graphs image: %zu bytes after "
                      "the last pair", (size_t)(end - r));
    if (rc) {
        free(kk);
        free(ll);
        msc_pair_graphs_free(gg, (int)count);
        return rc;
    }
    *k = kk;
    *l = ll;
    *G = gg;
    *n = (int)count;
    return MSC_OK;
}
