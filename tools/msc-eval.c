/* msc-eval: scores a fetched result (msc-client fetch --format json) against
 * the meshes it was computed from and, when present, their ground truth
 * (FILE.gt beside FILE.ply, as msc-synth writes; identity otherwise).
 * Prints D, D-tilde and D_grd (Eqs. 1, 9, 7), and checks the result's claims
 * about its own maps (distortions, consistency). The demo and the e2e test
 * use it. */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "datadir/blobs.h"
#include "graph/distortion.h"
#include "msc/msc.h"
#include "synth/synth.h"

/* Files are read whole, as the daemon reads an upload. */
#define MAX_FILE_BYTES ((size_t)1 << 32)

static const char usage[] =
    "usage: msc-eval --result RESULT.json MESH...\n"
    "\n"
    "Scores a result fetched with `msc-client fetch --format json` against the\n"
    "MESH files it was computed from, given in the same order as submitted.\n"
    "Ground truth: for MESH.ply, MESH.gt beside it (msc-synth's format) when\n"
    "every mesh has one; otherwise the identity (same connectivity).\n"
    "Recomputes each shape's profile with the result's parameters and checks\n"
    "that its samples are the result's (they are deterministic).\n"
    "\n"
    "Prints: D (Eq. 1), D-tilde (Eq. 9), D_grd (Eq. 7) normalized by maximum\n"
    "geodesic distance and by sqrt(area), timings and cache use; and checks\n"
    "that every pair's distortion is D_iso of its returned sample map (1e-9)\n"
    "and that the maps are consistent on every triple (exit 1 if not).\n"
    "Exit codes: 0 ok, 1 failure, 2 usage error.\n";

/* Ground truth of every mesh, or none: a partial set would mix conventions. */
typedef struct eval_gt {
    msc_ground_truth *gt; /* M entries or NULL for identity */
    int **arrays;         /* 2*M malloc'ed arrays */
} eval_gt;

/* MESH.ply -> MESH.gt */
static void gt_path(const char *mesh_path, char *out, size_t size)
{
    const char *dot = strrchr(mesh_path, '.');
    int stem = dot ? (int)(dot - mesh_path) : (int)strlen(mesh_path);
    snprintf(out, size, "%.*s.gt", stem, mesh_path);
}

static int load_ground_truth(char **mesh_paths, int M, eval_gt *out,
                             msc_err *err)
{
    out->gt = NULL;
    out->arrays = NULL;
    char path[4096];
    for (int k = 0; k < M; k++) {
        gt_path(mesh_paths[k], path, sizeof path);
        FILE *f = fopen(path, "rb");
        if (!f)
            return MSC_OK;
        fclose(f);
    }
    out->gt = calloc((size_t)M, sizeof *out->gt);
    out->arrays = calloc(2 * (size_t)M, sizeof *out->arrays);
    if (!out->gt || !out->arrays)
        return msc_fail(err, MSC_ENOMEM, "out of memory");
    for (int k = 0; k < M; k++) {
        gt_path(mesh_paths[k], path, sizeof path);
        size_t len;
        unsigned char *text;
        int rc = blobs_read(path, MAX_FILE_BYTES, &text, &len, NULL, err);
        if (rc)
            return rc;
        int nv, nref;
        rc = msc_synth_gt_parse((const char *)text, len, &out->arrays[2 * k], &nv,
                                &out->arrays[2 * k + 1], &nref, err);
        free(text);
        if (rc) {
            msc_err_prefix(err, "%s", path);
            return rc;
        }
        out->gt[k].to_ref = out->arrays[2 * k];
        out->gt[k].from_ref = out->arrays[2 * k + 1];
        out->gt[k].nref = nref;
    }
    return MSC_OK;
}

static void free_ground_truth(eval_gt *g, int M)
{
    if (g->arrays)
        for (int i = 0; i < 2 * M; i++)
            free(g->arrays[i]);
    free(g->arrays);
    free(g->gt);
}

static int json_uint(json_t *obj, const char *key, int lo, int hi, int *out)
{
    json_t *v = json_object_get(obj, key);
    if (!json_is_integer(v))
        return -1;
    json_int_t x = json_integer_value(v);
    if (x < lo || x > hi)
        return -1;
    *out = (int)x;
    return 0;
}

/* Index of vertex id v in a profile's samples, -1 if absent. */
static int sample_index(const msc_profile *p, int v)
{
    for (int i = 0; i < p->n_samples; i++)
        if (p->samples[i] == v)
            return i;
    return -1;
}

/* Fills r->dense and r->ext from the JSON pairs, as sample/extremity indices. */
static int result_from_json(json_t *root, const msc_profile *P, int M,
                            msc_result *r, msc_err *err)
{
    json_t *pairs = json_object_get(root, "pairs");
    int np = msc_npairs(M);
    if (!json_is_array(pairs) || (int)json_array_size(pairs) != np)
        return msc_fail(err, MSC_EINPUT, "result: \"pairs\" must list %d pairs", np);
    for (int p = 0; p < np; p++) {
        json_t *pr = json_array_get(pairs, (size_t)p);
        int k, l;
        if (json_uint(pr, "from", 0, M - 1, &k) || json_uint(pr, "to", 0, M - 1, &l) ||
            k >= l || msc_pair_index(M, k, l) != p)
            return msc_fail(err, MSC_EINPUT, "result: pair %d has bad from/to", p);
        const char *kinds[2] = {"extremities", "samples"};
        int counts[2] = {r->n_ext, r->n_samples};
        int *dst[2] = {r->ext + (size_t)p * r->n_ext, r->dense + (size_t)p * r->n_samples};
        for (int kind = 0; kind < 2; kind++) {
            json_t *arr = json_object_get(pr, kinds[kind]);
            if (!json_is_array(arr) || (int)json_array_size(arr) != counts[kind])
                return msc_fail(err, MSC_EINPUT, "result: pair %d->%d: \"%s\" must have %d entries",
                                k, l, kinds[kind], counts[kind]);
            for (int i = 0; i < counts[kind]; i++) {
                json_t *ab = json_array_get(arr, (size_t)i);
                json_t *a = json_array_get(ab, 0), *b = json_array_get(ab, 1);
                if (!json_is_integer(a) || !json_is_integer(b) ||
                    json_integer_value(a) != P[k].samples[i])
                    return msc_fail(err, MSC_EINPUT,
                                    "result: pair %d->%d: %s entry %d does not start at "
                                    "shape %d's sample %d", k, l, kinds[kind], i, k, i);
                int j = sample_index(&P[l], (int)json_integer_value(b));
                if (j < 0 || j >= counts[kind])
                    return msc_fail(err, MSC_EINPUT,
                                    "result: pair %d->%d: %s entry %d ends at a vertex "
                                    "that is not one of shape %d's", k, l, kinds[kind], i, l);
                dst[kind][i] = j;
            }
        }
        json_t *d = json_object_get(pr, "distortion");
        r->pair_D[p] = json_is_number(d) ? json_number_value(d) : 0;
    }
    json_t *dist = json_object_get(root, "distortion");
    r->D = json_number_value(json_object_get(dist, "overall"));
    r->D_tilde = json_number_value(json_object_get(dist, "path"));
    return MSC_OK;
}

/* What a result claims about its own maps, recomputed: every pair's
 * distortion is D_iso of its sample map (to 1e-9), overall D their mean,
 * and the sample maps agree on every triple (k -> l -> m equals k -> m).
 * Returns the number of violations; *worst gets the largest D error. */
static int check_claims(const msc_result *r, const msc_profile *const *P,
                        double *worst)
{
    int M = r->M, ns = r->n_samples, bad = 0;
    double sum = 0;
    *worst = 0;
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++) {
            int p = msc_pair_index(M, k, l);
            double d = msc_diso_map(P[k]->geo, P[l]->geo, r->dense + (size_t)p * ns, ns);
            double e = d > r->pair_D[p] ? d - r->pair_D[p] : r->pair_D[p] - d;
            *worst = e > *worst ? e : *worst;
            bad += e > 1e-9;
            sum += d;
            for (int m = l + 1; m < M; m++) {
                const int *kl = r->dense + (size_t)p * ns;
                const int *lm = r->dense + (size_t)msc_pair_index(M, l, m) * ns;
                const int *km = r->dense + (size_t)msc_pair_index(M, k, m) * ns;
                for (int i = 0; i < ns; i++)
                    bad += lm[kl[i]] != km[i];
            }
        }
    double mean = sum / msc_npairs(M);
    bad += (mean > r->D ? mean - r->D : r->D - mean) > 1e-9;
    return bad;
}

static int params_from_json(json_t *root, msc_profile_params *pp, msc_err *err)
{
    json_t *params = json_object_get(root, "params");
    const char *geo = json_string_value(json_object_get(params, "geodesic"));
    memset(pp, 0, sizeof *pp);
    if (json_uint(params, "extremities", 2, MSC_MAX_EXT, &pp->n_ext) ||
        json_uint(params, "samples", 2, MSC_MAX_SAMPLES, &pp->n_samples) || !geo ||
        msc_geodesic_parse(geo, &pp->geodesic))
        return msc_fail(err, MSC_EINPUT, "result: \"params\" lacks extremities, samples or geodesic");
    pp->keep_fields = 1;
    return MSC_OK;
}

static int evaluate(json_t *root, char **mesh_paths, int M, msc_err *err)
{
    json_t *shapes = json_object_get(root, "shapes");
    if (!json_is_array(shapes) || (int)json_array_size(shapes) != M)
        return msc_fail(err, MSC_EINPUT, "result has %d shapes but %d mesh files were given",
                        json_is_array(shapes) ? (int)json_array_size(shapes) : 0, M);
    msc_profile_params pp;
    int rc = params_from_json(root, &pp, err);
    if (rc)
        return rc;
    msc_profile *P = calloc((size_t)M, sizeof *P);
    const msc_profile **PP = calloc((size_t)M, sizeof *PP);
    msc_result r = {.M = M, .n_ext = pp.n_ext, .n_samples = pp.n_samples};
    int np = msc_npairs(M);
    r.ext = calloc((size_t)np * pp.n_ext, sizeof *r.ext);
    r.dense = calloc((size_t)np * pp.n_samples, sizeof *r.dense);
    r.pair_D = calloc((size_t)np, sizeof *r.pair_D);
    eval_gt gt = {0};
    if (!P || !PP || !r.ext || !r.dense || !r.pair_D) {
        rc = msc_fail(err, MSC_ENOMEM, "out of memory");
        goto done;
    }
    int vmin = 0, vmax = 0;
    for (int k = 0; k < M && !rc; k++) {
        size_t len;
        unsigned char *buf;
        if ((rc = blobs_read(mesh_paths[k], MAX_FILE_BYTES, &buf, &len, NULL, err)))
            break;
        msc_mesh m = {0};
        msc_read_options ro = {0};
        rc = msc_mesh_read(buf, len, msc_format_from_name(mesh_paths[k]), &ro, &m, err);
        free(buf);
        if (!rc)
            rc = msc_profile_compute(&m, &pp, &P[k], err);
        if (rc) {
            msc_err_prefix(err, "%s", mesh_paths[k]);
            msc_mesh_free(&m);
            break;
        }
        vmin = k ? (m.nv < vmin ? m.nv : vmin) : m.nv;
        vmax = m.nv > vmax ? m.nv : vmax;
        msc_mesh_free(&m);
        PP[k] = &P[k];
        json_t *samples = json_object_get(json_array_get(shapes, (size_t)k), "samples");
        for (int i = 0; i < pp.n_samples; i++)
            if (json_integer_value(json_array_get(samples, (size_t)i)) != P[k].samples[i]) {
                rc = msc_fail(err, MSC_EINPUT,
                              "%s: the result's samples differ from the ones computed here "
                              "(another msc version, or another file?)", mesh_paths[k]);
                break;
            }
    }
    if (!rc)
        rc = result_from_json(root, P, M, &r, err);
    if (!rc)
        rc = load_ground_truth(mesh_paths, M, &gt, err);
    double dgrd = 0, dgrd_area = 0;
    if (!rc)
        rc = msc_metric_dgrd(&r, PP, gt.gt, &dgrd, &dgrd_area, NULL, err);
    double worst = 0, floor_dgrd = 0;
    int violations = rc ? 0 : check_claims(&r, PP, &worst);
    if (!rc)
        rc = msc_metric_dgrd_floor(PP, M, gt.gt, &floor_dgrd, err);
    if (!rc) {
        json_t *t = json_object_get(root, "timing_s"), *c = json_object_get(root, "cache");
        printf("shapes:        %d (%d..%d vertices), N = %d, N-hat = %d\n", M, vmin, vmax,
               pp.n_ext, pp.n_samples);
        printf("D (Eq. 1):     %.5f\n", r.D);
        printf("D~ (Eq. 9):    %.5f\n", r.D_tilde);
        printf("D_grd (Eq. 7): %.5f of max geodesic, %.5f of sqrt(area)  [ground truth: %s]\n",
               dgrd, dgrd_area, gt.gt ? ".gt files" : "identity");
        printf("D_grd floor:   %.5f of max geodesic (the best bijection of these samples)\n",
               floor_dgrd);
        printf("timing:        profile %.3f s, graph %.3f s, path %.3f s\n",
               json_number_value(json_object_get(t, "profile")),
               json_number_value(json_object_get(t, "graph")),
               json_number_value(json_object_get(t, "path")));
        printf("cache:         %lld profiles hit, %lld computed\n",
               (long long)json_integer_value(json_object_get(c, "profiles_hit")),
               (long long)json_integer_value(json_object_get(c, "profiles_computed")));
        printf("claims:        %s (largest |distortion - recomputed D_iso| %.3g; %d "
               "violations of D or triple consistency)\n",
               violations ? "WRONG" : "ok", worst, violations);
        if (violations)
            rc = msc_fail(err, MSC_EINPUT, "the result's distortions or consistency do not "
                          "hold for its own maps");
    }
done:
    free_ground_truth(&gt, M);
    for (int k = 0; k < M; k++)
        msc_profile_free(&P[k]);
    free(P);
    free(PP);
    free(r.ext);
    free(r.dense);
    free(r.pair_D);
    return rc;
}

int main(int argc, char **argv)
{
    const char *result_path = NULL;
    int first = 1;
    for (; first < argc; first++) {
        if (!strcmp(argv[first], "--help") || !strcmp(argv[first], "-h")) {
            fputs(usage, stdout);
            return 0;
        } else if (!strcmp(argv[first], "--result") && first + 1 < argc) {
            result_path = argv[++first];
        } else if (argv[first][0] == '-') {
            fprintf(stderr, "msc-eval: unknown option %s\n%s", argv[first], usage);
            return 2;
        } else {
            break;
        }
    }
    int M = argc - first;
    if (!result_path || M < 2) {
        fputs(usage, stderr);
        return 2;
    }
    json_error_t jerr;
    json_t *root = json_load_file(result_path, 0, &jerr);
    if (!root) {
        fprintf(stderr, "msc-eval: %s: line %d: %s\n", result_path, jerr.line, jerr.text);
        return 1;
    }
    msc_err err = {0};
    int rc = evaluate(root, argv + first, M, &err);
    json_decref(root);
    if (rc) {
        fprintf(stderr, "msc-eval: %s\n", err.msg);
        return 1;
    }
    return 0;
}
