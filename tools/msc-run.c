/* msc-run: the reference the daemon is tested against. Runs the core
 * pipeline in process (msc_correspond, no cache, no network) on mesh files
 * and writes the Result mscd would store for the same files and parameters,
 * packed by the daemon's own code (server/requests/pbconv.c), as JSON through the
 * client library's writer (what `msc-client fetch` prints) or as the packed
 * protobuf. Only job, timing and cache fields can differ from a daemon's
 * result. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "datadir/blobs.h"
#include "msc/msc.h"
#include "msc_client.h"
#include "msc/parallel.h"
#include "requests/pbconv.h"
#include "requests/shape_warnings.h"
#include "sha256.h"

static const char USAGE[] =
    "usage: msc-run [options] -o FILE MESH...\n"
    "Computes the correspondence of the MESH files in process (core\n"
    "msc_correspond) and writes the Result as mscd would store it.\n"
    "  --extremities N  --samples N  --keep R\n"
    "  --method sync|dp|sequential|exhaustive  --variant refined|paper\n"
    "  --geodesic fmm|dijkstra   (defaults: libmsc's msc_params_default; --method\n"
    "                   defaults by variant: sync refined, dp paper)\n"
    "  --workers N      threads (default: cores; the result does not depend on it)\n"
    "  --job-id ID      job id written into the result (default msc-run)\n"
    "  --format json|pb JSON as msc-client fetch writes it (default), or the\n"
    "                   packed Msc__Result\n"
    "  -o FILE          output file ('-' for stdout)\n";

typedef struct run_opts {
    msc_params params;
    int workers;
    const char *job_id, *out, *format;
    char **files;
    int M;
} run_opts;

static int parse_int(const char *s, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < 0 || v > 1000000)
        return -1;
    *out = (int)v;
    return 0;
}

static int parse_args(int argc, char **argv, run_opts *o)
{
    msc_params_default(&o->params);
    o->workers = msc_ncpus();
    o->job_id = "msc-run";
    o->format = "json";
    int i = 1, method_given = 0;
    for (; i < argc && argv[i][0] == '-' && argv[i][1]; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = !v;
        if (!bad && !strcmp(a, "--extremities"))
            bad = parse_int(v, &o->params.n_ext);
        else if (!bad && !strcmp(a, "--samples"))
            bad = parse_int(v, &o->params.n_samples);
        else if (!bad && !strcmp(a, "--variant"))
            bad = msc_variant_parse(v, &o->params.variant);
        else if (!bad && !strcmp(a, "--keep"))
            bad = parse_int(v, &o->params.keep);
        else if (!bad && !strcmp(a, "--workers"))
            bad = parse_int(v, &o->workers) || o->workers < 1;
        else if (!bad && !strcmp(a, "--method")) {
            bad = msc_method_parse(v, &o->params.method);
            method_given = 1;
        }
        else if (!bad && !strcmp(a, "--geodesic"))
            bad = msc_geodesic_parse(v, &o->params.geodesic);
        else if (!bad && !strcmp(a, "--job-id"))
            o->job_id = v;
        else if (!bad && !strcmp(a, "--format"))
            bad = strcmp(v, "json") && strcmp(v, "pb");
        else if (!bad && (!strcmp(a, "-o") || !strcmp(a, "--output")))
            o->out = v;
        else
            bad = 1;
        if (bad) {
            fprintf(stderr, "msc-run: bad option %s %s\n%s", a, v ? v : "",
                    USAGE);
            return -1;
        }
        if (!strcmp(a, "--format"))
            o->format = v;
        i++;
    }
    if (!method_given)
        o->params.method = msc_variant_default_method(o->params.variant);
    o->files = argv + i;
    o->M = argc - i;
    if (!o->out || o->M < 2) {
        fputs(USAGE, stderr);
        return -1;
    }
    return 0;
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Reads every mesh as the daemon would, names and digests included. */
static int load(const run_opts *o, msc_mesh *meshes, const char **names,
                unsigned char *digests)
{
    for (int i = 0; i < o->M; i++) {
        size_t len;
        unsigned char *buf;
        msc_err err;
        if (blobs_read(o->files[i], (size_t)1 << 32, &buf, &len, NULL, &err)) {
            fprintf(stderr, "msc-run: %s\n", err.msg);
            return -1;
        }
        msc_sha256_buf(buf, len, digests + 32 * (size_t)i);
        names[i] = base_name(o->files[i]);
        msc_read_options opt = {0};
        int rc = msc_mesh_read(buf, len, msc_format_from_name(names[i]), &opt,
                               &meshes[i], &err);
        free(buf);
        if (rc) {
            fprintf(stderr, "msc-run: %s: %s\n", o->files[i], err.msg);
            return -1;
        }
    }
    return 0;
}

static int write_output(const run_opts *o, const unsigned char *buf,
                        size_t len)
{
    FILE *f = strcmp(o->out, "-") ? fopen(o->out, "wb") : stdout;
    if (!f) {
        fprintf(stderr, "msc-run: %s: %s\n", o->out, strerror(errno));
        return -1;
    }
    int rc = 0;
    if (!strcmp(o->format, "pb")) {
        rc = fwrite(buf, 1, len, f) == len ? 0 : -1;
    } else {
        Msc__Result *r = msc__result__unpack(NULL, len, buf);
        msc_client_err cerr;
        if (!r || msc_result_write_json(f, r, &cerr)) {
            fprintf(stderr, "msc-run: %s\n", r ? cerr.msg : "unpack failed");
            rc = -1;
        }
        if (r)
            msc__result__free_unpacked(r, NULL);
    }
    if (f != stdout && fclose(f))
        rc = -1;
    return rc;
}

int main(int argc, char **argv)
{
    run_opts o = {0};
    if (parse_args(argc, argv, &o))
        return 2;
    int M = o.M, rc = 1;
    msc_mesh *meshes = calloc((size_t)M, sizeof *meshes);
    msc_profile *prof = calloc((size_t)M, sizeof *prof);
    const msc_profile **P = calloc((size_t)M, sizeof *P);
    const char **names = calloc((size_t)M, sizeof *names);
    const unsigned char **sha = calloc((size_t)M, sizeof *sha);
    unsigned char *digests = malloc(32 * (size_t)M);
    store_shape *shapes = calloc((size_t)M, sizeof *shapes);
    shape_warnings *warn = calloc((size_t)M, sizeof *warn);
    msc_result res = {0};
    msc_timing t = {0};
    msc_err err;
    if (!meshes || !prof || !P || !names || !sha || !digests || !shapes ||
        !warn || load(&o, meshes, names, digests))
        goto out;
    /* the warnings mscd's result would carry (its checker counts the
     * oddities of each upload) */
    for (int i = 0; i < M; i++) {
        msc_sha256_hex(digests + 32 * (size_t)i, shapes[i].sha256);
        snprintf(shapes[i].name, sizeof shapes[i].name, "%s", names[i]);
        shapes[i].odd_known = 1;
        if (msc_mesh_oddities_find(&meshes[i], &shapes[i].odd, &err)) {
            fprintf(stderr, "msc-run: %s: %s\n", o.files[i], err.msg);
            goto out;
        }
    }
    for (int i = 0; i < M; i++)
        shape_warnings_of(shapes, M, i, &warn[i]);
    if (msc_correspond(meshes, M, &o.params, 0, o.workers, NULL, prof, &res,
                       &t, &err)) {
        fprintf(stderr, "msc-run: %s\n", err.msg);
        goto out;
    }
    for (int i = 0; i < M; i++) {
        P[i] = &prof[i];
        sha[i] = digests + 32 * (size_t)i;
    }
    pbconv_job pj = {.id = o.job_id, .params = o.params, .M = M,
                     .names = names, .sha256 = sha, .P = P, .warnings = warn,
                     .result = &res,
                     .timing = t, .profiles_computed = M};
    unsigned char *buf;
    size_t len;
    if (pbconv_result_pack(&pj, &buf, &len, &err)) {
        fprintf(stderr, "msc-run: %s\n", err.msg);
    } else {
        rc = write_output(&o, buf, len) ? 1 : 0;
        free(buf);
    }
    for (int i = 0; i < M; i++)
        msc_profile_free(&prof[i]);
    msc_result_free(&res);
out:
    for (int i = 0; meshes && i < M; i++)
        msc_mesh_free(&meshes[i]);
    free(meshes);
    free(prof);
    free(P);
    free(names);
    free(sha);
    free(digests);
    free(shapes);
    free(warn);
    return rc;
}
