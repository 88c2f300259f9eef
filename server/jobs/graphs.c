/* A cluster job's stage-2 blocks in the shared data directory (graphs.h). */
#include "jobs/graphs.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "datadir/blobs.h"

/* A block of MSC_MAX_KEEP candidates per pair is far below this. */
#define MAX_GRAPHS_BYTES ((size_t)1 << 30)

int graphs_path(const char *data_dir, const char *job, int b, char *out,
                size_t n, msc_err *err)
{
    char name[160];
    if (b >= 0)
        snprintf(name, sizeof name, "%s-%d.graph", job, b);
    else
        snprintf(name, sizeof name, "%s.pairs", job);
    return blobs_path(data_dir, GRAPHS_AREA, name, 0, out, n, err);
}

/* Temporary in DATA/tmp, then rename: atomic, but not synced. A block is
 * scratch between two tasks of one job: after a power cut a torn file
 * fails its checksum and the path task computes the block itself, so the
 * two fsyncs of blobs_write (8 ms here, for a task of about 100 ms) would
 * buy nothing. */
static int write_scratch(const char *data_dir, const char *path,
                         const unsigned char *buf, size_t len, msc_err *err)
{
    char tmp[PATH_MAX];
    if (snprintf(tmp, sizeof tmp, "%s/tmp/graph.XXXXXX", data_dir) >=
        (int)sizeof tmp)
        return msc_fail(err, MSC_EINPUT, "path too long under %s", data_dir);
    int fd = mkstemp(tmp);
    if (fd < 0)
        return msc_fail(err, MSC_EINTERNAL, "cannot create a temporary file "
                        "%s: %s", tmp, strerror(errno));
    size_t done = 0;
    while (done < len) {
        ssize_t w = write(fd, buf + done, len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            break;
        done += (size_t)w;
    }
    int saved = errno;
    if (close(fd) || done < len || rename(tmp, path)) {
        saved = done < len ? saved : errno;
        unlink(tmp);
        return msc_fail(err, MSC_EINTERNAL, "cannot write %s: %s", path,
                        strerror(saved));
    }
    return MSC_OK;
}

int graphs_write(const char *data_dir, const char *job, int b, const int *k,
                 const int *l, const msc_pair_graph *G, int n, msc_err *err)
{
    char path[PATH_MAX];
    unsigned char *buf = NULL;
    size_t len = 0;
    int rc = graphs_path(data_dir, job, b, path, sizeof path, err);
    if (!rc)
        rc = msc_pair_graphs_serialize(k, l, G, n, &buf, &len, err);
    if (!rc)
        rc = write_scratch(data_dir, path, buf, len, err);
    free(buf);
    return rc;
}

/* The file's pairs and graphs, whatever they are. */
static int read_file(const char *data_dir, const char *job, int b, int **k,
                     int **l, msc_pair_graph **G, int *n, char *why,
                     size_t why_len)
{
    char path[PATH_MAX];
    unsigned char *buf = NULL;
    size_t len = 0;
    int missing = 0;
    msc_err err = {0};
    int rc = graphs_path(data_dir, job, b, path, sizeof path, &err);
    if (!rc)
        rc = blobs_read(path, MAX_GRAPHS_BYTES, &buf, &len, &missing, &err);
    if (!rc)
        rc = msc_pair_graphs_deserialize(buf, len, k, l, G, n, &err);
    free(buf);
    if (rc && why)
        snprintf(why, why_len, "%s", missing ? "missing" : err.msg);
    return rc ? 0 : 1;
}

int graphs_read(const char *data_dir, const char *job, int b, const int *k,
                const int *l, int n, msc_pair_graph *G, char *why,
                size_t why_len)
{
    int *fk, *fl, fn;
    msc_pair_graph *fg;
    if (!read_file(data_dir, job, b, &fk, &fl, &fg, &fn, why, why_len))
        return 0;
    int ok = fn == n;
    for (int i = 0; ok && i < n; i++)
        ok = fk[i] == k[i] && fl[i] == l[i] && fg[i].n > 0;
    if (!ok && why)
        snprintf(why, why_len, "holds other pairs than the job's block %d",
                 b);
    if (ok && G) {
        memcpy(G, fg, (size_t)n * sizeof *G); /* the graphs are G's now */
        free(fg);
    } else {
        msc_pair_graphs_free(fg, fn);
    }
    free(fk);
    free(fl);
    return ok;
}

int graphs_read_pairs(const char *data_dir, const char *job, int **k,
                      int **l, int *n)
{
    msc_pair_graph *g;
    if (!read_file(data_dir, job, -1, k, l, &g, n, NULL, 0))
        return 0;
    msc_pair_graphs_free(g, *n);
    return 1;
}

void graphs_remove(const char *data_dir, const char *job, int nb)
{
    char path[PATH_MAX];
    msc_err err;
    for (int b = -1; b < nb; b++)
        if (!graphs_path(data_dir, job, b, path, sizeof path, &err))
            unlink(path);
}

int graphs_parse_name(const char *name, char *id, size_t idn)
{
    const char *end = strrchr(name, '.');
    if (!end || (strcmp(end, ".graph") && strcmp(end, ".pairs")))
        return -1;
    if (!strcmp(end, ".graph")) {
        const char *d = end;
        while (d > name && d[-1] >= '0' && d[-1] <= '9')
            d--;
        if (d == end || d == name || d[-1] != '-')
            return -1;
        end = d - 1;
    }
    size_t n = (size_t)(end - name);
    if (n == 0 || n >= idn)
        return -1;
    memcpy(id, name, n);
    id[n] = 0;
    return 0;
}
