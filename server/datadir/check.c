/* mscd --check (check.h). Every mesh blob is hashed against its name and
 * its size checked against the database; every cached profile must
 * deserialize (its image is checksummed) and hold what its name says;
 * every result must match the digest recorded when its job finished and
 * be that job's; every kept vertex map must have one entry per vertex of
 * its source shape, each a vertex of its target (the counts from the
 * database); every kept spectrum and set of sample fields must match its
 * digest and hold what its name says. Reads every byte of the store:
 * minutes for a large one.
 *
 * --repair removes each damaged file, so the store heals the way it does
 * online: a mesh is reported missing and uploaded again by the next
 * submit (queued jobs that need it fail, saying so), a profile or vertex
 * map is recomputed when next needed, a job whose result is damaged is
 * queued again and recomputed at the next start. Files nothing refers to
 * are notes, not problems (the collector removes them); --repair removes
 * them too. */
#include "datadir/check.h"

#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "datadir/blobs.h"
#include "datadir/cache.h"
#include "vertexmaps/fields.h"
#include "jobs/graphs.h"
#include "daemon/log.h"
#include "datadir/results.h"
#include "db/store.h"
#include "vertexmaps/spectra.h"
#include "msc/vertex_map.h"
#include "vertexmaps/vertexmaps.h"

typedef struct checker {
    const char *dir;
    store *st;
    int repair;
    int basis; /* --vertex-basis (0: auto): the spectra and maps read */
    int problems, notes;
    int meshes, profiles, results, maps, spectra, fields; /* whole */
    store_job_ref *jobs; /* by id */
    int njobs;
    store_mesh *rows;    /* by sha256 */
    int nrows;
} checker;

static const char *rel(const checker *c, const char *path)
{
    size_t n = strlen(c->dir);
    return strncmp(path, c->dir, n) == 0 && path[n] == '/' ? path + n + 1
                                                           : path;
}

static void say(const char *kind, const char *what, const char *fmt,
                va_list ap)
{
    printf("%s: %s: ", kind, what);
    vprintf(fmt, ap);
    putchar('\n');
}

static void problem(checker *c, const char *what, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void problem(checker *c, const char *what, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say("problem", what, fmt, ap);
    va_end(ap);
    c->problems++;
}

static void note(checker *c, const char *what, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void note(checker *c, const char *what, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say("note", what, fmt, ap);
    va_end(ap);
    c->notes++;
}

/* Removes a file under --repair, saying what happens next. */
static void drop_file(const checker *c, const char *path, const char *then)
{
    if (!c->repair)
        return;
    if (unlink(path) == 0)
        printf("  repaired: %s removed; %s\n", rel(c, path), then);
    else
        printf("  not repaired: cannot remove %s\n", rel(c, path));
}

static int cmp_ref(const void *key, const void *elem)
{
    return strcmp(key, ((const store_job_ref *)elem)->id);
}

static int cmp_row(const void *key, const void *elem)
{
    return strcmp(key, ((const store_mesh *)elem)->sha256);
}

static store_job_ref *find_job(const checker *c, const char *id)
{
    return bsearch(id, c->jobs, (size_t)c->njobs, sizeof *c->jobs, cmp_ref);
}

/* The file sits where blobs_path would put its name. */
static int well_placed(const checker *c, const char *area, int shard,
                       const char *name, const char *path)
{
    char want[PATH_MAX];
    msc_err err;
    return !blobs_path(c->dir, area, name, shard, want, sizeof want, &err) &&
           !strcmp(want, path);
}

/* ---- meshes: every row against its blob ---- */

static void repair_mesh(checker *c, const store_mesh *m, int active,
                        int final)
{
    msc_err err;
    int changed = 0;
    if (active) {
        char why[512];
        snprintf(why, sizeof why, "mesh %.12s (%s) was damaged on disk and "
                 "dropped by mscd --check --repair; submit the collection "
                 "again to upload it anew", m->sha256, m->name);
        if (!store_fail_jobs_needing(c->st, m->sha256, why, mscd_now(),
                                     &changed, &err))
            printf("  repaired: %d queued job(s) over it marked failed\n",
                   changed);
    }
    int rc = active + final == 0
                 ? store_drop_unused_mesh(c->st, m->sha256, 1e300, &changed,
                                          &err)
                 : store_mesh_dropped(c->st, m->sha256, &err);
    if (rc)
        printf("  not repaired: %s\n", err.msg);
    else
        printf("  repaired: mesh %.12s %s; the next submit of it uploads it "
               "again\n", m->sha256, active + final == 0
                                         ? "forgotten (no job uses it)"
                                         : "marked as not stored");
}

static void check_mesh(checker *c, const store_mesh *m)
{
    char path[PATH_MAX], why[256];
    unsigned char digest[MSC_SHA256_LEN];
    long long mtime;
    msc_err err;
    if (msc_sha256_unhex(m->sha256, digest) ||
        blobs_path(c->dir, "blobs", m->sha256, 1, path, sizeof path, &err)) {
        problem(c, "mscd.db", "a mesh row has the malformed digest '%s'",
                m->sha256);
        return;
    }
    /* known mtime 0: always hashed */
    blob_state b = blobs_verify(path, digest, m->bytes, 0, &mtime, why,
                                sizeof why);
    if (b == BLOB_OK) {
        c->meshes++;
        return;
    }
    int active = 0, final = 0;
    if (store_mesh_users(c->st, m->sha256, &active, &final, &err)) {
        problem(c, "mscd.db", "%s", err.msg);
        return;
    }
    if (b == BLOB_MISSING && m->bytes < 0 && !active) {
        note(c, rel(c, path), "mesh %s was dropped by an earlier --repair; "
             "the next submit of it uploads it again", m->name);
        return;
    }
    char used[96] = "";
    if (active)
        snprintf(used, sizeof used, "; %d queued job(s) need it", active);
    else if (final)
        snprintf(used, sizeof used, "; %d finished job(s) refer to it",
                 final);
    problem(c, rel(c, path), "mesh %s: %s%s", m->name, why, used);
    if (!c->repair)
        return;
    if (b == BLOB_DAMAGED)
        drop_file(c, path, "its digest will be reported missing");
    repair_mesh(c, m, active, final);
}

static int check_blob_file(void *ctx, const char *name, const char *path,
                           const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    unsigned char digest[MSC_SHA256_LEN];
    if (msc_sha256_unhex(name, digest) || !well_placed(c, "blobs", 1, name, path)) {
        problem(c, rel(c, path), "not a mesh blob (its name is not its "
                "SHA-256, or it is in the wrong directory)");
        drop_file(c, path, "nothing referred to it");
    } else if (!bsearch(name, c->rows, (size_t)c->nrows, sizeof *c->rows,
                        cmp_row)) {
        note(c, rel(c, path), "a mesh the database does not know (an upload "
             "interrupted before it was recorded); the collector removes "
             "it");
        drop_file(c, path, "nothing referred to it");
    }
    return 0;
}

/* ---- profiles ---- */

static int check_profile(void *ctx, const char *name, const char *path,
                         const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    int stale = 0;
    msc_err err;
    if (!well_placed(c, "profiles", 1, name, path)) {
        problem(c, rel(c, path), "not a cached profile (bad name or "
                "directory)");
        drop_file(c, path, "nothing referred to it");
    } else if (cache_verify_file(name, path, &stale, &err)) {
        problem(c, rel(c, path), "cached profile: %s", err.msg);
        drop_file(c, path, "the next job that needs it recomputes it");
    } else if (stale) {
        note(c, rel(c, path), "a profile of another algorithm version, "
             "never used; the collector removes it");
        drop_file(c, path, "it was never used");
    } else {
        c->profiles++;
    }
    return 0;
}

/* ---- a cluster's stage-2 blocks (graphs.h) ---- */

/* Transient: a damaged block is computed again by its job's path task,
 * and the collector removes those of jobs no longer running, so what is
 * found here is a note, never a problem. */
static int check_graph_file(void *ctx, const char *name, const char *path,
                            const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    char id[MSCD_JOB_ID_MAX];
    const store_job_ref *j = graphs_parse_name(name, id, sizeof id)
                                 ? NULL : find_job(c, id);
    if (!j || j->state >= JOB_DONE) {
        note(c, rel(c, path), "stage-2 graphs of a job that is not running; "
             "the collector removes them");
        drop_file(c, path, "nothing reads it");
    }
    return 0;
}

/* ---- spectra and sample fields, kept per mesh ---- */

/* The row of the mesh whose digest begins name; NULL, a note that what
 * (at path) is of a mesh no longer stored, and --repair drops it, if it
 * is not stored. */
static const store_mesh *of_stored_mesh(checker *c, const char *name,
                                        const char *path, const char *what)
{
    char sha[MSC_SHA256_HEX_LEN + 1];
    snprintf(sha, sizeof sha, "%s", name);
    const store_mesh *m =
        bsearch(sha, c->rows, (size_t)c->nrows, sizeof *c->rows, cmp_row);
    if (m)
        return m;
    note(c, rel(c, path), "%s of a mesh no longer stored", what);
    drop_file(c, path, "nothing can use it");
    return NULL;
}

static int check_spectrum(void *ctx, const char *name, const char *path,
                          const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    char sha[MSC_SHA256_HEX_LEN + 1], want[SPECTRA_NAME_MAX];
    msc_err err;
    /* the name to read depends on the mesh's size (msc_vmap_basis) */
    const store_mesh *m = of_stored_mesh(c, name, path, "the spectrum");
    if (!m)
        return 0;
    snprintf(sha, sizeof sha, "%s", name);
    int basis = msc_vmap_basis(c->basis, m->vertices);
    spectra_name(sha, basis, want, sizeof want);
    if (strcmp(name, want) || !well_placed(c, SPECTRA_AREA, 1, name, path)) {
        note(c, rel(c, path), "not a spectrum this daemon reads (another "
             "version, or another --vertex-basis: it reads %d "
             "eigenfunctions of this mesh's %d vertices); the collector "
             "removes it", basis, m->vertices);
        drop_file(c, path, "it is never read");
    } else if (spectra_verify(path, &err)) {
        problem(c, rel(c, path), "%s", err.msg);
        drop_file(c, path, "the next vertex map that needs it recomputes "
                  "it");
    } else {
        c->spectra++;
    }
    return 0;
}

static int check_fields(void *ctx, const char *name, const char *path,
                        const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    int stale = 0;
    msc_err err;
    if (!well_placed(c, FIELDS_AREA, 1, name, path)) {
        problem(c, rel(c, path), "not kept sample fields (bad name or "
                "directory)");
        drop_file(c, path, "nothing refers to it");
    } else if (!of_stored_mesh(c, name, path, "sample fields")) {
        return 0;
    } else if (fields_verify(name, path, &stale, &err)) {
        problem(c, rel(c, path), "%s", err.msg);
        drop_file(c, path, "the next vertex map that needs them recomputes "
                  "them");
    } else if (stale) {
        note(c, rel(c, path), "sample fields of another version, never "
             "read; the collector removes them");
        drop_file(c, path, "they are never read");
    } else {
        c->fields++;
    }
    return 0;
}

/* ---- results ---- */

static void requeue(checker *c, const char *id)
{
    msc_err err;
    int changed = 0;
    if (!c->repair)
        return;
    char job[MSCD_JOB_ID_MAX];
    snprintf(job, sizeof job, "%s", id);
    /* Its kept vertex maps go to the collector while it is queued; they
     * are recomputed on request (the same maps: results are
     * deterministic). */
    if (store_requeue_done(c->st, job, &changed, &err))
        printf("  not repaired: %s\n", err.msg);
    else if (changed)
        printf("  repaired: job %s queued again; the next start of mscd "
               "recomputes it (its maps are the same)\n", job);
    store_job_ref *j = find_job(c, job);
    if (changed && j)
        j->state = JOB_QUEUED; /* the meshes' check must see it queued */
}

static int check_result(void *ctx, const char *name, const char *path,
                        const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    char id[MSCD_JOB_ID_MAX];
    size_t n = strlen(name);
    if (n < 4 || n - 3 >= sizeof id || strcmp(name + n - 3, ".pb")) {
        problem(c, rel(c, path), "not a result file");
        drop_file(c, path, "nothing referred to it");
        return 0;
    }
    memcpy(id, name, n - 3);
    id[n - 3] = 0;
    const store_job_ref *j = find_job(c, id);
    if (!j || j->state != JOB_DONE) {
        note(c, rel(c, path), "job %s is %s; its result file is left over",
             id, !j ? "not in the database" : "not done");
        drop_file(c, path, "nothing referred to it");
        return 0;
    }
    Msc__Result *r = NULL;
    msc_err err;
    if (results_load(c->dir, id, j->result_sha256, &r, NULL, &err)) {
        problem(c, rel(c, path), "result of job %s: %s", id, err.msg);
        drop_file(c, path, "the job is recomputed");
        requeue(c, id);
        return 0;
    }
    msc__result__free_unpacked(r, NULL);
    c->results++;
    return 0;
}

/* A DONE job must have its result. */
static void check_done_jobs(checker *c)
{
    for (int i = 0; i < c->njobs; i++) {
        char path[PATH_MAX];
        msc_err err;
        if (c->jobs[i].state != JOB_DONE ||
            blobs_result_path(c->dir, c->jobs[i].id, path, sizeof path,
                              &err) ||
            blobs_exists(path))
            continue;
        problem(c, rel(c, path), "job %s is done but its result file is "
                "missing", c->jobs[i].id);
        requeue(c, c->jobs[i].id);
    }
}

/* ---- vertex maps ---- */

static int check_vertex_map(void *ctx, const char *name, const char *path,
                            const struct stat *st)
{
    (void)st;
    checker *c = ctx;
    char id[MSCD_JOB_ID_MAX];
    int from, to, M = 0;
    int kind = vertexmaps_parse_name(name, c->basis, id, &from, &to);
    if (kind < 0) {
        problem(c, rel(c, path), "not a kept vertex map");
        drop_file(c, path, "nothing referred to it");
        return 0;
    }
    if (kind == 1) {
        char tag[16];
        vertexmaps_basis_tag(c->basis, tag, sizeof tag);
        note(c, rel(c, path), "vertex map of an older mscd's method or of "
             "another --vertex-basis than %s; never served, the daemon "
             "collects it", tag);
        drop_file(c, path, "nothing refers to it");
        return 0;
    }
    const store_job_ref *j = find_job(c, id);
    if (!j || j->state != JOB_DONE) {
        note(c, rel(c, path), "job %s is %s; its vertex map is left over",
             id, !j ? "not in the database" : "not done");
        drop_file(c, path, "nothing referred to it");
        return 0;
    }
    store_shape *shapes = NULL;
    msc_err err;
    uint32_t *map = NULL;
    if (store_job_shapes(c->st, id, &shapes, &M, &err)) {
        problem(c, "mscd.db", "%s", err.msg);
    } else if (from >= M || to >= M || from == to) {
        problem(c, rel(c, path), "vertex map %d->%d, but job %s has shapes "
                "0..%d", from, to, id, M - 1);
        drop_file(c, path, "nothing can use it");
    } else if (!vertexmaps_read_file(path, (uint32_t)shapes[from].vertices,
                                     (uint32_t)shapes[to].vertices, &map)) {
        problem(c, rel(c, path), "vertex map %d->%d of job %s: damaged "
                "(its digest does not match, or it is not %d entries each "
                "below %d)", from, to, id, shapes[from].vertices,
                shapes[to].vertices);
        drop_file(c, path, "its next request recomputes it");
    } else {
        c->maps++;
    }
    free(map);
    free(shapes);
    return 0;
}

static int count_tmp(void *ctx, const char *name, const char *path,
                     const struct stat *st)
{
    (void)name;
    (void)path;
    (void)st;
    (*(int *)ctx)++;
    return 0;
}

static int run(checker *c)
{
    msc_err err;
    char ok[256];
    if (store_quick_check(c->st, ok, sizeof ok, &err))
        problem(c, "mscd.db", "%s", err.msg);
    else if (strcmp(ok, "ok"))
        problem(c, "mscd.db", "SQLite quick_check: %s", ok);
    if (store_job_refs(c->st, &c->jobs, &c->njobs, &err) ||
        store_all_meshes(c->st, &c->rows, &c->nrows, &err)) {
        problem(c, "mscd.db", "%s", err.msg);
        return 1;
    }
    /* Results first: a job queued again for a damaged result needs its
     * meshes, and the meshes' repair must know it (it fails such a job
     * when a mesh is lost too). */
    blobs_walk(c->dir, "results", 0, check_result, c);
    check_done_jobs(c);
    for (int i = 0; i < c->nrows; i++)
        check_mesh(c, &c->rows[i]);
    blobs_walk(c->dir, "blobs", 1, check_blob_file, c);
    blobs_walk(c->dir, "profiles", 1, check_profile, c);
    blobs_walk(c->dir, "vertexmaps", 0, check_vertex_map, c);
    blobs_walk(c->dir, SPECTRA_AREA, 1, check_spectrum, c);
    blobs_walk(c->dir, FIELDS_AREA, 1, check_fields, c);
    blobs_walk(c->dir, GRAPHS_AREA, 0, check_graph_file, c);
    int tmp = 0;
    blobs_walk(c->dir, "tmp", 0, count_tmp, &tmp);
    if (tmp)
        note(c, "tmp", "%d temporary file(s) of interrupted writes; mscd "
             "removes them when it starts", tmp);
    return 0;
}

int check_main(const char *data_dir, const char *database, int basis,
               int repair)
{
    char db[PATH_MAX];
    int lock_fd = -1;
    msc_err err;
    if (!database[0] &&
        (snprintf(db, sizeof db, "%s/mscd.db", data_dir) >= (int)sizeof db ||
         !blobs_exists(db))) {
        fprintf(stderr, "mscd --check: %s is not an mscd data directory (no "
                "mscd.db)\n", data_dir);
        return 2;
    }
    if (!database[0] && blobs_lock(data_dir, &lock_fd, &err)) {
        fprintf(stderr, "mscd --check: %s (--check works on a stopped "
                "daemon's directory)\n", err.msg);
        return 2;
    }
    checker c = {.dir = data_dir, .repair = repair, .basis = basis};
    if (database[0] ? store_open_pg(database, &c.st, &err)
                    : store_open(db, &c.st, &err)) {
        fprintf(stderr, "mscd --check: %s\n", err.msg);
        if (lock_fd >= 0)
            close(lock_fd);
        return 2;
    }
    run(&c);
    printf("mscd --check %s: %d meshes, %d profiles, %d results, %d vertex "
           "maps, %d spectra, %d sample fields whole; %d problem(s)%s, %d "
           "note(s)\n", data_dir, c.meshes, c.profiles, c.results, c.maps,
           c.spectra, c.fields, c.problems,
           c.problems && repair ? " (repaired: run --check again to confirm)"
                                : "", c.notes);
    free(c.jobs);
    free(c.rows);
    store_close(c.st);
    if (lock_fd >= 0)
        close(lock_fd);
    return c.problems ? 1 : 0;
}
