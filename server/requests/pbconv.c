/* Core structs <-> protobuf messages. The Result is built on the stack and
 * in a few arrays owned here, packed, and freed: nothing escapes but the
 * packed bytes. */
#include "requests/pbconv.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The wire enums mirror the core's by value: the conversions below are
 * casts, so every value must agree, or a job runs another method than the
 * one asked for. */
_Static_assert((int)MSC__METHOD__METHOD_DP == (int)MSC_METHOD_DP &&
               (int)MSC__METHOD__METHOD_SEQUENTIAL == (int)MSC_METHOD_SEQUENTIAL &&
               (int)MSC__METHOD__METHOD_EXHAUSTIVE == (int)MSC_METHOD_EXHAUSTIVE &&
               (int)MSC__METHOD__METHOD_SYNC == (int)MSC_METHOD_SYNC,
               "Method mirrors msc_method");
_Static_assert((int)MSC__VARIANT__VARIANT_PAPER == (int)MSC_VARIANT_PAPER &&
               (int)MSC__VARIANT__VARIANT_REFINED == (int)MSC_VARIANT_REFINED,
               "Variant mirrors msc_variant");
_Static_assert((int)MSC__GEODESIC__GEODESIC_FMM == (int)MSC_GEODESIC_FMM &&
               (int)MSC__GEODESIC__GEODESIC_DIJKSTRA == (int)MSC_GEODESIC_DIJKSTRA,
               "Geodesic mirrors msc_geodesic_method");

static int clamp_int(uint32_t v)
{
    return v > INT_MAX ? INT_MAX : (int)v;
}

void pbconv_params_to_core(const Msc__Params *in, msc_params *out)
{
    msc_params_default(out);
    if (!in)
        return;
    if (in->has_variant)
        out->variant = (msc_variant)in->variant;
    if (in->has_extremities)
        out->n_ext = clamp_int(in->extremities);
    if (in->has_samples)
        out->n_samples = clamp_int(in->samples);
    if (in->has_keep)
        out->keep = clamp_int(in->keep);
    out->method = in->has_method ? (msc_method)in->method
                                 : msc_variant_default_method(out->variant);
    if (in->has_geodesic)
        out->geodesic = (msc_geodesic_method)in->geodesic;
}

Msc__Params *pbconv_params_from_core(const msc_params *p)
{
    Msc__Params *m = malloc(sizeof *m);
    if (!m)
        return NULL;
    msc__params__init(m);
    m->has_extremities = m->has_samples = m->has_keep = 1;
    m->has_method = m->has_geodesic = m->has_variant = 1;
    m->variant = (Msc__Variant)p->variant;
    m->extremities = (uint32_t)p->n_ext;
    m->samples = (uint32_t)p->n_samples;
    m->keep = (uint32_t)p->keep;
    m->method = (Msc__Method)p->method;
    m->geodesic = (Msc__Geodesic)p->geodesic;
    return m;
}

/* The arrays behind one packed Result. */
typedef struct result_parts {
    Msc__Shape *shapes;
    Msc__Shape **shape_ptrs;
    Msc__Permutation *path;
    Msc__Permutation **path_ptrs;
    Msc__PairMap *pairs;
    Msc__PairMap **pair_ptrs;
    uint32_t *ids; /* every index array above points into this one */
    char **warn_ptrs; /* M * SHAPE_WARNINGS_MAX: into the job's warnings */
} result_parts;

static void parts_free(result_parts *r)
{
    free(r->shapes);
    free(r->shape_ptrs);
    free(r->path);
    free(r->path_ptrs);
    free(r->pairs);
    free(r->pair_ptrs);
    free(r->ids);
    free(r->warn_ptrs);
}

static uint32_t *copy_ids(uint32_t *dst, const int *src, int n)
{
    for (int i = 0; i < n; i++)
        dst[i] = (uint32_t)src[i];
    return dst + n;
}

static int parts_alloc(result_parts *r, int M, int N, int NH)
{
    size_t npairs = (size_t)msc_npairs(M);
    size_t nids = (size_t)M * (size_t)NH + (size_t)(M - 1) * (size_t)N +
                  npairs * (size_t)(N + NH) + (size_t)M * (size_t)(N + NH);
    r->shapes = calloc((size_t)M, sizeof *r->shapes);
    r->shape_ptrs = calloc((size_t)M, sizeof *r->shape_ptrs);
    r->path = calloc((size_t)M - 1, sizeof *r->path);
    r->path_ptrs = calloc((size_t)M - 1, sizeof *r->path_ptrs);
    r->pairs = calloc(npairs, sizeof *r->pairs);
    r->pair_ptrs = calloc(npairs, sizeof *r->pair_ptrs);
    r->ids = malloc(nids * sizeof *r->ids);
    r->warn_ptrs = calloc((size_t)M * SHAPE_WARNINGS_MAX, sizeof *r->warn_ptrs);
    return r->shapes && r->shape_ptrs && r->path && r->path_ptrs &&
           r->pairs && r->pair_ptrs && r->ids && r->warn_ptrs;
}

/* Fills parts from the job; the shapes' sample lists hold the extremities
 * as their first N entries, so both fields share one array. eu, du: each
 * shape's extremities and samples in the universe (msc_result_universe). */
static void parts_fill(result_parts *r, const pbconv_job *j, const int *eu,
                       const int *du)
{
    const msc_result *res = j->result;
    int M = j->M, N = res->n_ext, NH = res->n_samples;
    uint32_t *ids = r->ids;
    for (int m = 0; m < M; m++) {
        Msc__Shape *s = &r->shapes[m];
        msc__shape__init(s);
        s->has_index = 1;
        s->index = (uint32_t)m;
        s->name = (char *)j->names[m];
        s->sha256.data = (uint8_t *)j->sha256[m];
        s->sha256.len = 32;
        s->has_sha256 = 1;
        s->has_vertices = s->has_faces = 1;
        s->vertices = (uint32_t)j->P[m]->nv;
        s->faces = (uint32_t)j->P[m]->nf;
        s->samples = ids;
        s->n_samples = (size_t)NH;
        s->extremities = ids;
        s->n_extremities = (size_t)N;
        s->has_oriented = 1;
        s->oriented = j->P[m]->oriented != 0;
        ids = copy_ids(ids, j->P[m]->samples, NH);
        s->universe_extremities = ids;
        s->n_universe_extremities = (size_t)N;
        ids = copy_ids(ids, eu + (size_t)m * N, N);
        s->universe_samples = ids;
        s->n_universe_samples = (size_t)NH;
        ids = copy_ids(ids, du + (size_t)m * NH, NH);
        const shape_warnings *w = j->warnings ? &j->warnings[m] : NULL;
        s->warnings = r->warn_ptrs + (size_t)m * SHAPE_WARNINGS_MAX;
        s->n_warnings = w ? (size_t)w->n : 0;
        for (size_t t = 0; t < s->n_warnings; t++)
            s->warnings[t] = (char *)w->text[t];
        r->shape_ptrs[m] = s;
    }
    for (int m = 0; m + 1 < M; m++) {
        Msc__Permutation *p = &r->path[m];
        msc__permutation__init(p);
        p->perm = ids;
        p->n_perm = (size_t)N;
        ids = copy_ids(ids, res->ext + (size_t)msc_pair_index(M, m, m + 1) * N,
                       N);
        r->path_ptrs[m] = p;
    }
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++) {
            int pi = msc_pair_index(M, k, l);
            Msc__PairMap *pm = &r->pairs[pi];
            msc__pair_map__init(pm);
            pm->has_from = pm->has_to = pm->has_distortion = 1;
            pm->from = (uint32_t)k;
            pm->to = (uint32_t)l;
            pm->extremities = ids;
            pm->n_extremities = (size_t)N;
            ids = copy_ids(ids, res->ext + (size_t)pi * N, N);
            pm->samples = ids;
            pm->n_samples = (size_t)NH;
            ids = copy_ids(ids, res->dense + (size_t)pi * NH, NH);
            pm->distortion = res->pair_D[pi];
            pm->has_orientation = !isnan(res->pair_orient[pi]);
            pm->orientation = pm->has_orientation ? res->pair_orient[pi] : 0;
            pm->has_flip_suspect = 1;
            pm->flip_suspect = res->flip_suspect[pi] != 0;
            r->pair_ptrs[pi] = pm;
        }
}

int pbconv_result_pack(const pbconv_job *j, unsigned char **buf, size_t *len,
                       msc_err *err)
{
    *buf = NULL;
    *len = 0;
    const msc_result *res = j->result;
    if (j->M < 2 || res->M != j->M || res->n_ext != j->params.n_ext ||
        res->n_samples != j->params.n_samples)
        return msc_fail(err, MSC_EINTERNAL, "result of %d shapes, N=%d, "
                        "N-hat=%d does not match the job (%d shapes, N=%d, "
                        "N-hat=%d)", res->M, res->n_ext, res->n_samples, j->M,
                        j->params.n_ext, j->params.n_samples);
    result_parts parts = {0};
    int *eu = malloc((size_t)j->M * (size_t)(res->n_ext + res->n_samples) *
                     sizeof *eu);
    if (!eu || !parts_alloc(&parts, j->M, res->n_ext, res->n_samples)) {
        free(eu);
        parts_free(&parts);
        return msc_fail(err, MSC_ENOMEM, "no memory to pack the result of "
                        "%d shapes", j->M);
    }
    int *du = eu + (size_t)j->M * res->n_ext;
    int urc = msc_result_universe(res, eu, du, err);
    if (urc) {
        free(eu);
        parts_free(&parts);
        return urc;
    }
    parts_fill(&parts, j, eu, du);
    free(eu);

    Msc__Params *params = pbconv_params_from_core(&j->params);
    Msc__Timing timing = MSC__TIMING__INIT;
    timing.has_profile_s = timing.has_graph_s = timing.has_path_s = 1;
    timing.profile_s = j->timing.profile_s;
    timing.graph_s = j->timing.graph_s;
    timing.path_s = j->timing.path_s;
    Msc__Result r = MSC__RESULT__INIT;
    r.job_id = (char *)j->id;
    r.name = j->name && *j->name ? (char *)j->name : NULL;
    r.params = params;
    r.n_shapes = (size_t)j->M;
    r.shapes = parts.shape_ptrs;
    r.n_path = (size_t)j->M - 1;
    r.path = parts.path_ptrs;
    r.n_pairs = (size_t)msc_npairs(j->M);
    r.pairs = parts.pair_ptrs;
    r.has_distortion = r.has_distortion_path = 1;
    r.has_profiles_hit = r.has_profiles_computed = 1;
    r.distortion = res->D;
    r.distortion_path = res->D_tilde;
    r.has_orientation_weight = 1;
    r.orientation_weight = res->orient_weight;
    r.timing = &timing;
    r.profiles_hit = (uint32_t)j->profiles_hit;
    r.profiles_computed = (uint32_t)j->profiles_computed;

    int rc = MSC_OK;
    size_t n = params ? msc__result__get_packed_size(&r) : 0;
    unsigned char *b = n ? malloc(n) : NULL;
    if (!b)
        rc = msc_fail(err, MSC_ENOMEM, "no memory to pack the result");
    else
        msc__result__pack(&r, b);
    free(params);
    parts_free(&parts);
    if (rc)
        return rc;
    *buf = b;
    *len = n;
    return MSC_OK;
}
