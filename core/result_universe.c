/* The universe form of a result (result.h): since a result's maps are
 * consistent, each shape's map into one universe, shape 0's extremities
 * and samples, describes them all; any pair is then two lookups. */
#include "msc/result.h"

#include <stdlib.h>
#include <string.h>

/* One kind of map (extremities: n = n_ext, maps = r->ext; or samples). */
typedef struct map_kind {
    const char *what;
    int n;
    int *maps; /* npairs * n */
} map_kind;

/* inv (n) the inverse of the bijection u (n); 0 if u is none. */
static int invert(const int *u, int n, int *inv)
{
    for (int i = 0; i < n; i++)
        inv[i] = -1;
    for (int i = 0; i < n; i++) {
        if (u[i] < 0 || u[i] >= n || inv[u[i]] >= 0)
            return 0;
        inv[u[i]] = i;
    }
    return 1;
}

static int universe_of(const msc_result *r, const map_kind *m, int *u,
                       int *inv, msc_err *err)
{
    int M = r->M, n = m->n;
    for (int i = 0; i < n; i++)
        u[i] = i;
    for (int k = 1; k < M; k++) {
        /* pair (0, k) takes universe point t to m->maps[..][t] of shape k */
        const int *zk = m->maps + (size_t)msc_pair_index(M, 0, k) * n;
        if (!invert(zk, n, u + (size_t)k * n))
            return msc_fail(err, MSC_EINPUT, "result: the %s map of shapes "
                            "0 and %d is not a bijection", m->what, k);
    }
    for (int k = 1; k < M; k++) {
        invert(u + (size_t)k * n, n, inv);
        for (int l = k + 1; l < M; l++) {
            const int *kl = m->maps + (size_t)msc_pair_index(M, k, l) * n;
            const int *ul = u + (size_t)l * n;
            for (int s = 0; s < n; s++)
                if (ul[kl[s]] != u[(size_t)k * n + s])
                    return msc_fail(err, MSC_EINPUT, "result: the %s maps "
                                    "are not consistent: %d -> %d differs "
                                    "from %d -> 0 -> %d", m->what, k, l, k,
                                    l);
        }
    }
    return MSC_OK;
}

int msc_result_universe(const msc_result *r, int *ext_u, int *dense_u,
                        msc_err *err)
{
    int big = r->n_ext > r->n_samples ? r->n_ext : r->n_samples;
    int *inv = malloc((size_t)(big > 0 ? big : 1) * sizeof *inv);
    if (!inv)
        return msc_fail(err, MSC_ENOMEM, "result: out of memory");
    map_kind e = {"extremity", r->n_ext, r->ext};
    map_kind d = {"sample", r->n_samples, r->dense};
    int rc = universe_of(r, &e, ext_u, inv, err);
    if (!rc)
        rc = universe_of(r, &d, dense_u, inv, err);
    free(inv);
    return rc;
}

static int pairs_of(msc_result *r, const map_kind *m, const int *u, int *inv,
                    msc_err *err)
{
    int M = r->M, n = m->n;
    for (int l = 0; l < M; l++)
        if (!invert(u + (size_t)l * n, n, inv + (size_t)l * n))
            return msc_fail(err, MSC_EINPUT, "result: shape %d's %s map "
                            "into the universe is not a bijection", l,
                            m->what);
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++) {
            int *kl = m->maps + (size_t)msc_pair_index(M, k, l) * n;
            for (int s = 0; s < n; s++)
                kl[s] = inv[(size_t)l * n + u[(size_t)k * n + s]];
        }
    return MSC_OK;
}

int msc_result_pairs_from_universe(msc_result *r, const int *ext_u,
                                   const int *dense_u, msc_err *err)
{
    int big = r->n_ext > r->n_samples ? r->n_ext : r->n_samples;
    int *inv = malloc((size_t)r->M * (big > 0 ? big : 1) * sizeof *inv);
    if (!inv)
        return msc_fail(err, MSC_ENOMEM, "result: out of memory for %d "
                        "shapes", r->M);
    map_kind e = {"extremity", r->n_ext, r->ext};
    map_kind d = {"sample", r->n_samples, r->dense};
    int rc = pairs_of(r, &e, ext_u, inv, err);
    if (!rc)
        rc = pairs_of(r, &d, dense_u, inv, err);
    free(inv);
    return rc;
}
