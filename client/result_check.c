/* Checks a fetched Result before any index in it is followed: a result is
 * data from the network, so every count and index is bounded here once and
 * the writers can then trust it. */
#include "msc_client.h"

#include "sha256.h"
#include "text_rules.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* 1 if a (n entries) is a permutation of 0..n-1. seen: n bytes of scratch. */
static int is_permutation(const uint32_t *a, size_t n, unsigned char *seen)
{
    memset(seen, 0, n);
    for (size_t i = 0; i < n; i++) {
        if (a[i] >= n || seen[a[i]])
            return 0;
        seen[a[i]] = 1;
    }
    return 1;
}

static int below(const uint32_t *a, size_t n, uint32_t limit)
{
    for (size_t i = 0; i < n; i++)
        if (a[i] >= limit)
            return 0;
    return 1;
}

static int check_shapes(const Msc__Result *r, size_t N, size_t NH,
                        msc_client_err *err)
{
    for (size_t m = 0; m < r->n_shapes; m++) {
        const Msc__Shape *s = r->shapes[m];
        /* msc.proto has no required fields; these are what a Result is */
        if (!s->has_index || !s->name || !s->has_sha256 || !s->has_vertices ||
            !s->has_faces)
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "shape %zu lacks its index, name, SHA-256 or "
                                   "counts", m);
        if (s->index != m)
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "shape %zu has index %u", m, s->index);
        if (s->sha256.len != MSC_SHA256_LEN)
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "shape %zu: SHA-256 of %zu bytes", m, s->sha256.len);
        if (s->n_extremities != N || s->n_samples != NH)
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "shape %zu has %zu extremities and %zu samples, "
                                   "the job asked for %zu and %zu", m,
                                   s->n_extremities, s->n_samples, N, NH);
        if (!below(s->extremities, N, s->vertices) ||
            !below(s->samples, NH, s->vertices))
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "shape %zu: a vertex id beyond its %u vertices",
                                   m, s->vertices);
    }
    return MSC_CLIENT_OK;
}

static int check_maps(const Msc__Result *r, size_t N, size_t NH,
                      unsigned char *seen, msc_client_err *err)
{
    size_t M = r->n_shapes;
    for (size_t m = 0; m < r->n_path; m++) {
        const Msc__Permutation *p = r->path[m];
        if (p->n_perm != N || !is_permutation(p->perm, N, seen))
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "path map %zu is not a permutation of the %zu "
                                   "extremities", m, N);
    }
    size_t p = 0;
    for (size_t k = 0; k < M; k++)
        for (size_t l = k + 1; l < M; l++, p++) {
            const Msc__PairMap *pm = r->pairs[p];
            if (!pm->has_from || !pm->has_to || !pm->has_distortion)
                return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                       "pair %zu lacks its shapes or distortion", p);
            if (pm->from != k || pm->to != l)
                return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                       "pair %zu is (%u, %u), expected (%zu, %zu)",
                                       p, pm->from, pm->to, k, l);
            if (pm->n_extremities != N || !is_permutation(pm->extremities, N, seen) ||
                pm->n_samples != NH || !is_permutation(pm->samples, NH, seen))
                return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                       "the map from shape %zu to %zu is not a "
                                       "bijection of %zu extremities and %zu samples",
                                       k, l, N, NH);
            if (!isfinite(pm->distortion) ||
                (pm->has_orientation && !(pm->orientation >= 0 && pm->orientation <= 1)))
                return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                       "the map from shape %zu to %zu has a "
                                       "non-finite distortion or an orientation outside [0, 1]", k, l);
        }
    return MSC_CLIENT_OK;
}

/* One kind of universe map (extremities or samples) of every shape,
 * n entries each, against the pair maps: each a bijection, shape 0's the
 * identity, every pair what the universe says. */
static int check_universe_kind(const Msc__Result *r, int samples, size_t n,
                               unsigned char *seen, msc_client_err *err)
{
    const char *what = samples ? "samples" : "extremities";
    size_t M = r->n_shapes, p = 0;
    for (size_t m = 0; m < M; m++) {
        const Msc__Shape *s = r->shapes[m];
        const uint32_t *u = samples ? s->universe_samples : s->universe_extremities;
        size_t nu = samples ? s->n_universe_samples : s->n_universe_extremities;
        if (nu != n || !is_permutation(u, n, seen))
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "shape %zu: its %s in the universe are not a "
                                   "bijection of %zu", m, what, n);
        for (size_t i = 0; m == 0 && i < n; i++)
            if (u[i] != i)
                return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                       "shape 0's %s are not the universe", what);
    }
    for (size_t k = 0; k < M; k++)
        for (size_t l = k + 1; l < M; l++, p++) {
            const Msc__PairMap *pm = r->pairs[p];
            const Msc__Shape *a = r->shapes[k], *b = r->shapes[l];
            const uint32_t *map = samples ? pm->samples : pm->extremities;
            const uint32_t *ua = samples ? a->universe_samples : a->universe_extremities;
            const uint32_t *ub = samples ? b->universe_samples : b->universe_extremities;
            for (size_t i = 0; i < n; i++)
                if (ub[map[i]] != ua[i])
                    return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                           "the map from shape %zu to %zu is not "
                                           "what the universe says (%s)", k, l, what);
        }
    return MSC_CLIENT_OK;
}

/* The universe form, where the result has it (a result of an older mscd
 * has none): all shapes or none. Pair maps checked already. */
static int check_universe(const Msc__Result *r, size_t N, size_t NH,
                          unsigned char *seen, msc_client_err *err)
{
    size_t M = r->n_shapes, with = 0;
    for (size_t m = 0; m < M; m++)
        with += r->shapes[m]->n_universe_samples || r->shapes[m]->n_universe_extremities;
    if (!with)
        return MSC_CLIENT_OK;
    int rc = check_universe_kind(r, 0, N, seen, err);
    return rc ? rc : check_universe_kind(r, 1, NH, seen, err);
}

int msc_result_check(const Msc__Result *r, msc_client_err *err)
{
    char b[32];
    const Msc__Params *pa = r->params;
    if (!msc_job_id_ok(r->job_id))
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "malformed job id");
    if (!pa || !r->timing || !r->has_distortion || !r->has_distortion_path ||
        !r->has_profiles_hit || !r->has_profiles_computed ||
        !r->timing->has_profile_s || !r->timing->has_graph_s ||
        !r->timing->has_path_s)
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "a result without its parameters, distortion, timing "
                               "or cache counts");
    if (!msc_client_enum_name(&msc__method__descriptor, pa->method, NULL, b, sizeof b) ||
        !msc_client_enum_name(&msc__geodesic__descriptor, pa->geodesic, NULL, b, sizeof b) ||
        !msc_client_enum_name(&msc__variant__descriptor, pa->variant, NULL, b, sizeof b))
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "unknown method, geodesic or variant");
    size_t M = r->n_shapes, N = pa->extremities, NH = pa->samples;
    if (M < 2)
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "%zu shapes; a result has at least 2", M);
    if (N < 1 || N > NH)
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%zu extremities and %zu samples (need 1 <= N <= N-hat)",
                               N, NH);
    if (r->n_path != M - 1 || r->n_pairs != M * (M - 1) / 2)
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "%zu path maps and %zu pair maps for %zu shapes "
                               "(expected %zu and %zu)", r->n_path, r->n_pairs, M,
                               M - 1, M * (M - 1) / 2);
    const Msc__Timing *t = r->timing;
    if (!isfinite(r->distortion) || !isfinite(r->distortion_path) ||
        !isfinite(t->profile_s) || !isfinite(t->graph_s) || !isfinite(t->path_s))
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "a non-finite distortion or timing");
    if (r->has_orientation_weight &&
        !(r->orientation_weight >= 0 && r->orientation_weight <= 1))
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "orientation weight %g is not in "
                               "[0, 1]", r->orientation_weight);
    int rc = check_shapes(r, N, NH, err);
    if (rc)
        return rc;
    unsigned char *seen = malloc(NH);
    if (!seen)
        return msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
    rc = check_maps(r, N, NH, seen, err);
    if (!rc)
        rc = check_universe(r, N, NH, seen, err);
    free(seen);
    return rc;
}
