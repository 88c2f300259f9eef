/* A fetched Result as the JSON document pipelines read (`msc-client fetch
 * --format json`). The schema is fixed:
 *
 * { "job": "ID", "name": "job name" or null,
 *   "params": {"extremities": N, "samples": NH, "keep": R,
 *              "method": "dp"|"sequential"|"exhaustive", "geodesic": "fmm"|"dijkstra"},
 *   "shapes": [ {"index": m, "name": "a.ply", "sha256": "64 lowercase hex digits",
 *                "vertices": V, "faces": F,
 *                "extremities": [N vertex ids], "samples": [NH vertex ids],
 *                "universe": {"extremities": [N], "samples": [NH]},
 *                "warnings": ["sentence", ...]}, ... M ],
 *   "path": [ [N extremity indices], ... M-1 ],
 *   "pairs": [ {"from": k, "to": l, "extremities": [[va, vb], ... N],
 *               "samples": [[va, vb], ... NH], "distortion": D_kl}, ... ],
 *   "distortion": {"overall": D, "path": D_tilde},
 *   "orientation_weight": lambda,      (results of older daemons: absent)
 *   "timing_s": {"profile": t1, "graph": t2, "path": t3},
 *   "cache": {"profiles_hit": h, "profiles_computed": c} }
 *
 * Keys appear in this order. Vertex ids are 0-based in each uploaded file's
 * own vertex order. path[m][i] = j: extremity i of shape m goes to extremity
 * j of shape m+1 (indices into shapes[].extremities). pairs holds every
 * k < l in the order (0,1), (0,2), ..., (M-2,M-1); in them va is a vertex of
 * shape `from` and vb its image on shape `to`, converted from the Result's
 * index maps through shapes[].extremities and shapes[].samples. A shape's
 * "universe" (results of older daemons: absent) gives its extremities and
 * samples as indices of shape 0's: pair (k, l) takes sample i of k to the
 * sample j of l with the same universe index. A shape's "warnings" (absent
 * when there are none) say what was odd about its mesh and what was done
 * about it (Shape.warnings in proto/msc.proto). Reals carry
 * 17 significant digits, so they read back as the same doubles. */
#include "msc_client.h"

#include "sha256.h"

#include <jansson.h>

/* jansson's *_set_new and *_append_new take ownership of the value and
 * fail on NULL, which is what a builder returns when out of memory or, for
 * strings, on text that is not UTF-8: every failure is counted in *bad. */
static void set(json_t *o, const char *key, json_t *v, int *bad)
{
    if (json_object_set_new(o, key, v))
        ++*bad;
}

static void append(json_t *a, json_t *v, int *bad)
{
    if (json_array_append_new(a, v))
        ++*bad;
}

static json_t *id_array(const uint32_t *a, size_t n, int *bad)
{
    json_t *arr = json_array();
    for (size_t i = 0; i < n; i++)
        append(arr, json_integer(a[i]), bad);
    return arr;
}

/* [[va, vb], ...]: from_ids[i] <-> to_ids[map[i]]. */
static json_t *pair_array(const uint32_t *from_ids, const uint32_t *to_ids,
                          const uint32_t *map, size_t n, int *bad)
{
    json_t *arr = json_array();
    for (size_t i = 0; i < n; i++)
        append(arr, json_pack("[II]", (json_int_t)from_ids[i], (json_int_t)to_ids[map[i]]),
               bad);
    return arr;
}

static json_t *shape_json(const Msc__Shape *s, int *bad)
{
    char hex[MSC_SHA256_HEX_LEN + 1];
    msc_sha256_hex(s->sha256.data, hex);
    json_t *o = json_object();
    set(o, "index", json_integer(s->index), bad);
    set(o, "name", json_string(s->name), bad);
    set(o, "sha256", json_string(hex), bad);
    set(o, "vertices", json_integer(s->vertices), bad);
    set(o, "faces", json_integer(s->faces), bad);
    set(o, "extremities", id_array(s->extremities, s->n_extremities, bad), bad);
    set(o, "samples", id_array(s->samples, s->n_samples, bad), bad);
    set(o, "oriented", json_boolean(!s->has_oriented || s->oriented), bad);
    if (s->n_universe_samples) {
        json_t *u = json_object();
        set(u, "extremities", id_array(s->universe_extremities,
                                       s->n_universe_extremities, bad), bad);
        set(u, "samples", id_array(s->universe_samples, s->n_universe_samples,
                                   bad), bad);
        set(o, "universe", u, bad);
    }
    if (s->n_warnings) {
        json_t *w = json_array();
        for (size_t i = 0; i < s->n_warnings; i++)
            append(w, json_string(s->warnings[i]), bad);
        set(o, "warnings", w, bad);
    }
    return o;
}

static json_t *pair_json(const Msc__Result *r, const Msc__PairMap *pm, int *bad)
{
    const Msc__Shape *a = r->shapes[pm->from], *b = r->shapes[pm->to];
    json_t *o = json_object();
    set(o, "from", json_integer(pm->from), bad);
    set(o, "to", json_integer(pm->to), bad);
    set(o, "extremities",
        pair_array(a->extremities, b->extremities, pm->extremities, pm->n_extremities, bad),
        bad);
    set(o, "samples", pair_array(a->samples, b->samples, pm->samples, pm->n_samples, bad),
        bad);
    set(o, "distortion", json_real(pm->distortion), bad);
    set(o, "orientation", pm->has_orientation ? json_real(pm->orientation) : json_null(),
        bad);
    set(o, "flip_suspect", json_boolean(pm->has_flip_suspect && pm->flip_suspect), bad);
    return o;
}

static json_t *result_json(const Msc__Result *r, int *bad)
{
    char method[32], geodesic[32], variant[32];
    const Msc__Params *pa = r->params;
    const Msc__Timing *t = r->timing;
    json_t *doc = json_object();
    set(doc, "job", json_string(r->job_id), bad);
    set(doc, "name", r->name ? json_string(r->name) : json_null(), bad);
    set(doc, "params",
        json_pack("{sI sI sI ss ss ss}", "extremities", (json_int_t)pa->extremities,
                  "samples", (json_int_t)pa->samples, "keep", (json_int_t)pa->keep,
                  "method", msc_client_enum_name(&msc__method__descriptor, pa->method,
                                                 NULL, method, sizeof method),
                  "geodesic", msc_client_enum_name(&msc__geodesic__descriptor, pa->geodesic,
                                                   NULL, geodesic, sizeof geodesic),
                  "variant", msc_client_enum_name(&msc__variant__descriptor, pa->variant,
                                                  NULL, variant, sizeof variant)),
        bad);
    json_t *shapes = json_array(), *path = json_array(), *pairs = json_array();
    for (size_t m = 0; m < r->n_shapes; m++)
        append(shapes, shape_json(r->shapes[m], bad), bad);
    for (size_t m = 0; m < r->n_path; m++)
        append(path, id_array(r->path[m]->perm, r->path[m]->n_perm, bad), bad);
    for (size_t p = 0; p < r->n_pairs; p++)
        append(pairs, pair_json(r, r->pairs[p], bad), bad);
    set(doc, "shapes", shapes, bad);
    set(doc, "path", path, bad);
    set(doc, "pairs", pairs, bad);
    set(doc, "distortion",
        json_pack("{sf sf}", "overall", r->distortion, "path", r->distortion_path), bad);
    if (r->has_orientation_weight)
        set(doc, "orientation_weight", json_real(r->orientation_weight), bad);
    set(doc, "timing_s",
        json_pack("{sf sf sf}", "profile", t->profile_s, "graph", t->graph_s, "path",
                  t->path_s),
        bad);
    set(doc, "cache",
        json_pack("{sI sI}", "profiles_hit", (json_int_t)r->profiles_hit,
                  "profiles_computed", (json_int_t)r->profiles_computed),
        bad);
    return doc;
}

int msc_result_write_json(FILE *f, const Msc__Result *r, msc_client_err *err)
{
    int rc = msc_result_check(r, err);
    if (rc)
        return rc;
    int bad = 0;
    json_t *doc = result_json(r, &bad);
    if (!doc || bad) {
        json_decref(doc);
        return msc_client_fail(err, MSC_CLIENT_EPROTO,
                               "cannot build the JSON of job %s: out of memory or a "
                               "name that is not UTF-8", r->job_id);
    }
    rc = json_dumpf(doc, f, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(doc);
    if (rc != 0 || fputc('\n', f) == EOF)
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "cannot write the JSON output");
    return MSC_CLIENT_OK;
}
