/* correspond: the first libmsc example. Reads the meshes named on the command
 * line, maps every pair with the default method in process (msc_correspond:
 * refined variant, method sync) and prints a summary: the collection's D
 * (Eq. 1) and, per pair, its D_iso and the sizes of its maps, with the
 * vertex ids of its first sample's match, read from the result alone.
 *
 * It uses only the installed library: built in make test from a staged
 * `make install` with `pkg-config --cflags --libs --static msc` and nothing
 * else (tests/test_install.sh). libmsc reads no files, so the file is read
 * here and handed over as a buffer. */
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include <msc/msc.h>

/* The whole file in a malloc'ed buffer; NULL (and a message) on failure. */
static void *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return NULL;
    }
    size_t cap = 1 << 16, n = 0, got;
    char *buf = malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            char *bigger = realloc(buf, cap *= 2);
            if (!bigger)
                free(buf);
            buf = bigger;
        }
    }
    if (!buf || ferror(f)) {
        fprintf(stderr, "%s: cannot read\n", path);
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = n;
    return buf;
}

int main(int argc, char **argv)
{
    int M = argc - 1;
    if (M < 2) {
        fprintf(stderr, "usage: correspond MESH MESH...\n");
        return 2;
    }
    msc_mesh *meshes = calloc((size_t)M, sizeof *meshes);
    msc_profile *profiles = calloc((size_t)M, sizeof *profiles);
    msc_result r = {0};
    int *vk = NULL, *vl = NULL;
    msc_err err;
    int rc = 1, nread = 0;
    if (!meshes || !profiles)
        goto out;
    for (; nread < M; nread++) {
        size_t len;
        void *buf = read_file(argv[1 + nread], &len);
        if (!buf)
            goto out;
        int bad = msc_mesh_read(buf, len, MSC_FORMAT_AUTO, NULL,
                                &meshes[nread], &err);
        free(buf);
        if (bad) {
            fprintf(stderr, "%s: %s\n", argv[1 + nread], err.msg);
            goto out;
        }
    }

    msc_params params;
    msc_params_default(&params);
    /* Any thread count gives the same result; use every core. */
    int nthreads = (int)sysconf(_SC_NPROCESSORS_ONLN);
    if (msc_correspond(meshes, M, &params, 0, nthreads < 1 ? 1 : nthreads,
                       NULL, profiles, &r, NULL, &err)) {
        fprintf(stderr, "correspond: %s (%s)\n", err.msg,
                msc_status_name(err.code));
        goto out;
    }

    /* The result names its samples' vertices: the profiles can go now. */
    for (int i = 0; i < M; i++)
        msc_profile_free(&profiles[i]);
    vk = malloc((size_t)r.n_samples * sizeof *vk);
    vl = malloc((size_t)r.n_samples * sizeof *vl);
    if (!vk || !vl) {
        fprintf(stderr, "correspond: out of memory\n");
        goto out;
    }
    printf("libmsc %s, method %s: %d shapes, D %.6f\n", msc_version(),
           msc_method_name(params.method), M, r.D);
    for (int k = 0; k < M; k++)
        for (int l = k + 1; l < M; l++) {
            int p = msc_pair_index(M, k, l);
            msc_result_vertex_pairs(&r, k, l, vk, vl, &err);
            printf("pair %d %d: D %.6f, %d extremities, %d samples, "
                   "vertex %d -> vertex %d\n",
                   k, l, r.pair_D[p], r.n_ext, r.n_samples, vk[0], vl[0]);
        }
    rc = 0;
out:
    free(vk);
    free(vl);
    msc_result_free(&r);
    for (int i = 0; i < M && profiles; i++)
        msc_profile_free(&profiles[i]);
    for (int i = 0; i < nread; i++)
        msc_mesh_free(&meshes[i]);
    free(profiles);
    free(meshes);
    return rc;
}
