/* Unit tests of mscd's storage: atomic files and paths (server/datadir/blobs.c),
 * the database (server/db/store.c), the profile cache (server/datadir/cache.c), the
 * kept sample fields (server/vertexmaps/fields.c), result packing (server/requests/pbconv.c), and how the scheduler
 * (server/jobs/scheduler.c) leaves the store when it stops. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <math.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "dir_entries.h"
#include "datadir/blobs.h"
#include "datadir/cache.h"
#include "fake_profile.h"
#include "vertexmaps/fields.h"
#include "datadir/kept.h"
#include "requests/pbconv.h"
#include "synth/shapes.h"
#include "jobs/scheduler.h"
#include "db/store.h"
#include "requests/jobid.h"
#include "text_rules.h"
#include "vertexmaps/vertexmaps.h"

static char dir_template[] = "/tmp/test_store.XXXXXX";
static const char *data_dir;

/* Files in dir named like blobs_replace's temporaries (NAME.tmp.XXXXXX). */
static int count_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += strstr(e->d_name, ".tmp.") != NULL;
    closedir(d);
    return n;
}

static int tmp_entries(void)
{
    char p[512];
    snprintf(p, sizeof p, "%s/tmp", data_dir);
    return dir_entries(p);
}

/* p (512 bytes): the path of name in area, which must be accepted. */
static void data_path(const char *area, const char *name, int shard, char *p)
{
    msc_err err;
    assert_int_equal(blobs_path(data_dir, area, name, shard, p, 512, &err),
                     MSC_OK);
}

static unsigned char *pattern(size_t n, unsigned seed)
{
    unsigned char *b = malloc(n);
    for (size_t i = 0; i < n; i++)
        b[i] = (unsigned char)((i * 2654435761u + seed) >> 13);
    return b;
}

static void read_back(const char *path, const unsigned char *want, size_t n)
{
    unsigned char *got;
    size_t len;
    msc_err err;
    assert_int_equal(blobs_read(path, (size_t)1 << 30, &got, &len, NULL, &err),
                     MSC_OK);
    assert_int_equal(len, n);
    assert_memory_equal(got, want, n);
    free(got);
}

static void test_sha256_and_hex(void **state)
{
    (void)state;
    unsigned char d[32], back[32];
    char hex[65];
    msc_sha256_buf("abc", 3, d);
    msc_sha256_hex(d, hex);
    assert_string_equal(hex, "ba7816bf8f01cfea414140de5dae2223"
                             "b00361a396177a9cb410ff61f20015ad");
    assert_int_equal(msc_sha256_unhex(hex, back), 0);
    assert_memory_equal(d, back, 32);
    hex[5] = 'A';
    assert_int_equal(msc_sha256_unhex(hex, back), -1);
    assert_int_equal(msc_sha256_unhex("abcd", back), -1);
}

/* blobs_verify: whole, truncated, same size but other bytes (found by the
 * hash once the mtime changed; not before, by design: that is what
 * mscd --check is for), missing. */
static void test_blobs_verify(void **state)
{
    (void)state;
    const char body[] = "ply\nsome mesh bytes\n";
    unsigned char d[MSC_SHA256_LEN];
    char hex[MSC_SHA256_HEX_LEN + 1], p[512], why[256];
    msc_err err;
    msc_sha256_buf(body, sizeof body - 1, d);
    msc_sha256_hex(d, hex);
    assert_int_equal(blobs_path(data_dir, "blobs", hex, 1, p, sizeof p, &err), MSC_OK);
    assert_int_equal(blobs_write(data_dir, p, body, sizeof body - 1, &err), MSC_OK);
    long long size = (long long)sizeof body - 1, mt = 0, mt2 = 0;
    assert_int_equal(blobs_verify(p, d, size, 0, &mt, why, sizeof why), BLOB_OK);
    assert_true(mt != 0);
    assert_int_equal(blobs_verify(p, d, size + 1, mt, &mt2, why, sizeof why), BLOB_DAMAGED);
    assert_non_null(strstr(why, "bytes on disk"));
    /* other bytes of the same size, mtime kept: trusted (no rehash) */
    FILE *f = fopen(p, "r+");
    assert_non_null(f);
    fputc('X', f);
    fclose(f);
    struct timespec ts[2] = {{mt / 1000000000LL, mt % 1000000000LL},
                             {mt / 1000000000LL, mt % 1000000000LL}};
    assert_int_equal(utimensat(AT_FDCWD, p, ts, 0), 0);
    assert_int_equal(blobs_verify(p, d, size, mt, &mt2, why, sizeof why), BLOB_OK);
    /* unknown mtime (or a changed one): hashed, found */
    assert_int_equal(blobs_verify(p, d, size, 0, &mt2, why, sizeof why), BLOB_DAMAGED);
    assert_non_null(strstr(why, "hash"));
    unsigned char d2[MSC_SHA256_LEN];
    long long n2;
    assert_int_equal(msc_sha256_file(p, d2, &n2), 0);
    assert_int_equal(n2, size);
    assert_memory_not_equal(d, d2, MSC_SHA256_LEN);
    unlink(p);
    assert_int_equal(blobs_verify(p, d, size, mt, &mt2, why, sizeof why), BLOB_MISSING);
}

static void test_paths_stay_in_data_dir(void **state)
{
    (void)state;
    char p[512];
    msc_err err;
    assert_int_equal(blobs_path(data_dir, "blobs", "abcdef", 1, p, sizeof p,
                                &err), MSC_OK);
    char want[512];
    snprintf(want, sizeof want, "%s/blobs/ab/abcdef", data_dir);
    assert_string_equal(p, want);
    const char *bad[] = {"../etc", "a/b", ".hidden", "", "x y", "ab\n"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
        assert_int_not_equal(blobs_path(data_dir, "results", bad[i], 0, p,
                                        sizeof p, &err), MSC_OK);
    assert_int_not_equal(blobs_write(data_dir, "/tmp/outside-data-dir", "x",
                                     1, &err), MSC_OK);
    assert_int_equal(access("/tmp/outside-data-dir", F_OK), -1);
    /* under the data directory by its prefix, but not in fact */
    const char *sneaky[] = {"/results/../../escaped", "/./escaped",
                            "/results/.hidden"};
    for (size_t i = 0; i < sizeof sneaky / sizeof *sneaky; i++) {
        snprintf(p, sizeof p, "%s%s", data_dir, sneaky[i]);
        assert_int_not_equal(blobs_write(data_dir, p, "x", 1, &err), MSC_OK);
        assert_non_null(strstr(err.msg, "refusing"));
        assert_int_equal(access(p, F_OK), -1);
    }
    snprintf(p, sizeof p, "%s/../escaped", data_dir);
    assert_int_equal(access(p, F_OK), -1);
}

/* The atomic replace of a file anywhere (mscd's ready file). */
static void test_replace_any_file(void **state)
{
    (void)state;
    char p[512], tmp[512];
    msc_err err;
    snprintf(p, sizeof p, "%s/ready", data_dir);
    snprintf(tmp, sizeof tmp, "%s/tmp", data_dir);
    assert_int_equal(blobs_replace(p, tmp, "127.0.0.1:1\n", 12, &err), MSC_OK);
    assert_int_equal(blobs_replace(p, tmp, "[::1]:2\n", 8, &err), MSC_OK);
    read_back(p, (const unsigned char *)"[::1]:2\n", 8);
    assert_int_equal(tmp_entries(), 0);
    /* the temporary next to the file */
    assert_int_equal(blobs_replace(p, NULL, "x\n", 2, &err), MSC_OK);
    read_back(p, (const unsigned char *)"x\n", 2);
    assert_int_equal(count_temporaries(data_dir), 0);
    /* a directory that does not exist: an error naming the file */
    assert_int_not_equal(blobs_replace("/nonexistent-dir/ready", tmp, "x", 1,
                                       &err), MSC_OK);
    assert_non_null(strstr(err.msg, "/nonexistent-dir/ready"));
    assert_int_equal(tmp_entries(), 0);
    unlink(p);
}

static void test_atomic_write_replaces_whole_file(void **state)
{
    (void)state;
    char p[512];
    msc_err err;
    data_path("results", "j000077.pb", 0, p);
    size_t n1 = 1000, n2 = 3 << 20;
    unsigned char *a = pattern(n1, 1), *b = pattern(n2, 2);
    assert_int_equal(blobs_write(data_dir, p, a, n1, &err), MSC_OK);
    read_back(p, a, n1);
    assert_int_equal(blobs_write(data_dir, p, b, n2, &err), MSC_OK);
    read_back(p, b, n2);
    assert_int_equal(tmp_entries(), 0);
    free(a);
    free(b);
}

/* A write that fails half-way (the file size limit stands in for a full
 * disk) leaves the old file as it was and no temporary behind. */
static void test_failed_write_leaves_old_file(void **state)
{
    (void)state;
    char p[512];
    msc_err err;
    data_path("blobs", "feedface00", 1, p);
    size_t n_old = 4096, n_new = 1 << 20;
    unsigned char *old = pattern(n_old, 3), *big = pattern(n_new, 4);
    assert_int_equal(blobs_write(data_dir, p, old, n_old, &err), MSC_OK);

    struct rlimit saved, small;
    getrlimit(RLIMIT_FSIZE, &saved);
    small = saved;
    small.rlim_cur = 64 << 10;
    signal(SIGXFSZ, SIG_IGN);
    setrlimit(RLIMIT_FSIZE, &small);
    int rc = blobs_write(data_dir, p, big, n_new, &err);
    setrlimit(RLIMIT_FSIZE, &saved);
    signal(SIGXFSZ, SIG_DFL);

    assert_int_not_equal(rc, MSC_OK);
    assert_non_null(strstr(err.msg, "cannot write"));
    read_back(p, old, n_old);
    assert_int_equal(tmp_entries(), 0);
    free(old);
    free(big);
}

static void put_temporary(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/tmp/%s", data_dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs("half a file", f);
    fclose(f);
}

static void test_init_removes_leftover_temporaries(void **state)
{
    (void)state;
    put_temporary("w.half");
    assert_int_equal(tmp_entries(), 1);
    int fd;
    msc_err err;
    assert_int_equal(blobs_init(data_dir, &fd, &err), MSC_OK);
    assert_int_equal(tmp_entries(), 0);
    close(fd);
}

/* A second daemon on the same directory is refused before it touches
 * anything: the first one's temporaries (writes in flight) stay. */
static void test_lock_excludes_second_daemon(void **state)
{
    (void)state;
    int fd1, fd2;
    msc_err err;
    assert_int_equal(blobs_init(data_dir, &fd1, &err), MSC_OK);
    put_temporary("w.inflight");
    /* flock is per open file: a second open conflicts like a second process */
    assert_int_not_equal(blobs_init(data_dir, &fd2, &err), MSC_OK);
    assert_int_equal(fd2, -1);
    assert_non_null(strstr(err.msg, "in use by another mscd"));
    assert_int_equal(tmp_entries(), 1);
    close(fd1);
    assert_int_equal(blobs_init(data_dir, &fd2, &err), MSC_OK);
    assert_int_equal(tmp_entries(), 0);
    close(fd2);
}

/* ---- store ---- */

static store *open_db(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", data_dir, name);
    store *s;
    msc_err err;
    assert_int_equal(store_open(p, &s, &err), MSC_OK);
    return s;
}

static void fake_hex(int i, char *hex)
{
    unsigned char d[32];
    char txt[16];
    snprintf(txt, sizeof txt, "mesh%d", i);
    msc_sha256_buf(txt, strlen(txt), d);
    msc_sha256_hex(d, hex);
}

static void put_meshes(store *s, int n)
{
    msc_err err;
    for (int i = 0; i < n; i++) {
        store_mesh m = {.format = MSC_FORMAT_PLY, .vertices = 100 + i,
                        .faces = 196 + 2 * i, .bytes = 5000 + i};
        fake_hex(i, m.sha256);
        snprintf(m.name, sizeof m.name, "shape%d.ply", i);
        assert_int_equal(store_put_mesh(s, &m, "default", &err), MSC_OK);
    }
}

/* A job of owner over M of put_meshes' meshes. */
static void owned_job(store *s, const char *owner, const char *name, int M,
                      char *id)
{
    store_shape sh[8];
    msc_params p;
    msc_params_default(&p);
    p.n_samples = 40 + M;
    p.method = MSC_METHOD_SEQUENTIAL;
    for (int i = 0; i < M; i++) {
        memset(&sh[i], 0, sizeof sh[i]);
        fake_hex(M - 1 - i, sh[i].sha256);
        snprintf(sh[i].name, sizeof sh[i].name, "display%d", i);
    }
    msc_err err;
    assert_int_equal(store_create_job(s, owner, name, &p, sh, M, 1000.0 + M,
                                      id, &err), MSC_OK);
}

static void new_job(store *s, const char *name, int M, char *id)
{
    owned_job(s, "default", name, M, id);
}

/* A job id as this mscd makes them: "j" and 26 base32 characters. */
static void assert_random_id(const char *id)
{
    assert_int_equal(strlen(id), 27);
    assert_int_equal(id[0], 'j');
    assert_true(msc_job_id_ok(id));
    assert_int_equal(strspn(id + 1, "abcdefghijklmnopqrstuvwxyz234567"), 26);
}

static store_job get_job(store *s, const char *id)
{
    store_job j;
    int found;
    msc_err err;
    assert_int_equal(store_get_job(s, id, &j, &found, &err), MSC_OK);
    assert_true(found);
    return j;
}

static void test_store_meshes(void **state)
{
    (void)state;
    store *s = open_db("meshes.db");
    put_meshes(s, 2);
    store_mesh m;
    int found;
    msc_err err;
    char hex[65];
    fake_hex(1, hex);
    assert_int_equal(store_get_mesh(s, hex, &m, &found, &err), MSC_OK);
    assert_true(found);
    assert_string_equal(m.name, "shape1.ply");
    assert_int_equal(m.vertices, 101);
    assert_int_equal(m.faces, 198);
    assert_int_equal(m.bytes, 5001);
    /* a second upload of the same bytes under another name keeps the first */
    store_mesh again = m;
    snprintf(again.name, sizeof again.name, "renamed.ply");
    assert_int_equal(store_put_mesh(s, &again, "default", &err), MSC_OK);
    assert_int_equal(store_get_mesh(s, hex, &m, &found, &err), MSC_OK);
    assert_string_equal(m.name, "shape1.ply");
    fake_hex(9, hex);
    assert_int_equal(store_get_mesh(s, hex, &m, &found, &err), MSC_OK);
    assert_false(found);
    store_close(s);
}

static void test_store_reopen_keeps_jobs(void **state)
{
    (void)state;
    store *s = open_db("jobs.db");
    put_meshes(s, 3);
    char id1[MSCD_JOB_ID_MAX], id2[MSCD_JOB_ID_MAX], id3[MSCD_JOB_ID_MAX];
    char claimed[MSCD_JOB_ID_MAX];
    int found;
    msc_err err;
    new_job(s, "first", 3, id1);
    new_job(s, NULL, 2, id2);
    assert_random_id(id1);
    assert_random_id(id2);
    assert_string_not_equal(id1, id2);
    assert_int_equal(store_claim_next(s, 2000.0, claimed, &found, &err),
                     MSC_OK);
    assert_true(found);
    assert_string_equal(claimed, id1);
    assert_int_equal(store_set_progress(s, id1, MSC_STAGE_GRAPH, 1, 2, &err),
                     MSC_OK);
    store_close(s); /* as if killed while id1 was running */

    s = open_db("jobs.db");
    store_job j = get_job(s, id1);
    assert_int_equal(j.state, JOB_RUNNING);
    assert_int_equal(j.stage, MSC_STAGE_GRAPH);
    assert_int_equal(j.done, 1);
    int n;
    store_job *requeued;
    assert_int_equal(store_requeue_interrupted(s, &requeued, &n, &err),
                     MSC_OK);
    assert_int_equal(n, 1);
    assert_string_equal(requeued[0].id, id1); /* as it was left */
    assert_int_equal(requeued[0].stage, MSC_STAGE_GRAPH);
    assert_int_equal(requeued[0].done, 1);
    free(requeued);
    assert_int_equal(store_requeue_interrupted(s, &requeued, &n, &err),
                     MSC_OK);
    assert_int_equal(n, 0);
    free(requeued);
    j = get_job(s, id1);
    assert_int_equal(j.state, JOB_QUEUED);
    assert_string_equal(j.name, "first");
    assert_int_equal(j.shapes, 3);
    assert_int_equal(j.params.n_samples, 43);
    assert_int_equal(j.params.method, MSC_METHOD_SEQUENTIAL);
    assert_int_equal(j.params.variant, MSC_VARIANT_REFINED);
    assert_int_equal(j.params.n_ext, 6);
    assert_true(j.submitted == 1003.0);
    assert_string_equal(get_job(s, id2).name, "");

    store_shape *sh;
    int M;
    assert_int_equal(store_job_shapes(s, id1, &sh, &M, &err), MSC_OK);
    assert_int_equal(M, 3);
    for (int i = 0; i < 3; i++) {
        char hex[65];
        fake_hex(2 - i, hex);
        assert_string_equal(sh[i].sha256, hex);
        char name[32];
        snprintf(name, sizeof name, "display%d", i);
        assert_string_equal(sh[i].name, name);
        assert_int_equal(sh[i].vertices, 100 + 2 - i);
        assert_int_equal(sh[i].format, MSC_FORMAT_PLY);
    }
    free(sh);

    /* the queue keeps submission order after a reopen */
    new_job(s, "third", 2, id3);
    assert_random_id(id3);
    assert_int_equal(store_claim_next(s, 3000.0, claimed, &found, &err),
                     MSC_OK);
    assert_string_equal(claimed, id1);
    msc_timing t = {1.5, 2.5, 0.25};
    int changed;
    assert_int_equal(store_finish_job(s, id1, 2, 1, &t, NULL, 3100.0, &changed,
                                      &err), MSC_OK);
    assert_true(changed);
    store_close(s);

    s = open_db("jobs.db");
    j = get_job(s, id1);
    assert_int_equal(j.state, JOB_DONE);
    assert_int_equal(j.profiles_hit, 2);
    assert_int_equal(j.profiles_computed, 1);
    assert_true(j.timing.graph_s == 2.5);
    assert_true(j.started == 3000.0 && j.finished == 3100.0);
    store_job *list;
    assert_int_equal(store_list_jobs(s, "default", 10, &list, &n, &err), MSC_OK);
    assert_int_equal(n, 3);
    assert_string_equal(list[0].id, id3); /* newest first */
    assert_string_equal(list[2].id, id1);
    free(list);
    assert_int_equal(store_list_jobs(s, "default", 2, &list, &n, &err), MSC_OK);
    assert_int_equal(n, 2);
    assert_string_equal(list[1].id, id2);
    free(list);
    assert_int_equal(store_list_jobs(s, "default", 0, &list, &n, &err), MSC_OK);
    assert_int_equal(n, 0);
    free(list);
    store_counts c;
    assert_int_equal(store_count(s, &c, &err), MSC_OK);
    assert_int_equal(c.jobs[JOB_QUEUED], 2);
    assert_int_equal(c.jobs[JOB_DONE], 1);
    assert_int_equal(c.meshes, 3);
    store_close(s);
}

/* Every parameter, the variant included, comes back as it was stored:
 * from store_get_job, store_list_jobs and after a reopen. */
static void test_store_variant_round_trip(void **state)
{
    (void)state;
    store *s = open_db("variant.db");
    put_meshes(s, 2);
    store_shape sh[2];
    for (int i = 0; i < 2; i++) {
        memset(&sh[i], 0, sizeof sh[i]);
        fake_hex(i, sh[i].sha256);
        snprintf(sh[i].name, sizeof sh[i].name, "v%d", i);
    }
    msc_params p;
    msc_params_default(&p);
    p.variant = MSC_VARIANT_PAPER;
    p.method = MSC_METHOD_DP;
    p.n_samples = 50;
    p.geodesic = MSC_GEODESIC_DIJKSTRA;
    char paper[MSCD_JOB_ID_MAX], refined[MSCD_JOB_ID_MAX];
    msc_err err;
    assert_int_equal(store_create_job(s, "default", "paper", &p, sh, 2, 10.0, paper, &err), MSC_OK);
    msc_params q;
    msc_params_default(&q);
    assert_int_equal(store_create_job(s, "default", "refined", &q, sh, 2, 11.0, refined, &err), MSC_OK);
    for (int pass = 0; pass < 2; pass++) {
        store_job j = get_job(s, paper);
        assert_int_equal(j.params.variant, MSC_VARIANT_PAPER);
        assert_int_equal(j.params.method, MSC_METHOD_DP);
        assert_int_equal(j.params.n_samples, 50);
        assert_int_equal(j.params.n_ext, 6);
        assert_int_equal(j.params.keep, 16);
        assert_int_equal(j.params.geodesic, MSC_GEODESIC_DIJKSTRA);
        j = get_job(s, refined);
        assert_int_equal(j.params.variant, MSC_VARIANT_REFINED);
        assert_int_equal(j.params.method, MSC_METHOD_SYNC);
        assert_int_equal(j.params.n_samples, 50);
        store_job *list;
        int n;
        assert_int_equal(store_list_jobs(s, "default", 10, &list, &n, &err), MSC_OK);
        assert_int_equal(n, 2);
        assert_string_equal(list[0].id, refined);
        assert_int_equal(list[0].params.variant, MSC_VARIANT_REFINED);
        assert_int_equal(list[1].params.variant, MSC_VARIANT_PAPER);
        free(list);
        store_close(s);
        s = open_db("variant.db");
    }
    store_close(s);
}

static int user_version(const char *path)
{
    sqlite3 *db;
    assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    int v = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(db);
    return v;
}

static void exec_sql(const char *path, const char *sql)
{
    sqlite3 *db;
    assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
    char *msg = NULL;
    int rc = sqlite3_exec(db, sql, NULL, NULL, &msg);
    if (rc != SQLITE_OK)
        fail_msg("%s: %s", sql, msg ? msg : "?");
    sqlite3_close(db);
}

/* A database of schema version 1 (jobs without a variant column, as the
 * first mscd made it) is migrated to version 5: its jobs keep their
 * parameters and become variant paper, the closest to how they ran; new
 * jobs store their own variant; a cancelled job gets the code CANCELLED, a
 * job that failed keeps its text and no code (none is guessed). A version
 * newer than this mscd's is refused. */
static void test_store_migrates_schema_1(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/v1.db", data_dir);
    exec_sql(path,
             "CREATE TABLE meshes("
             " sha256 TEXT PRIMARY KEY, name TEXT NOT NULL, format INTEGER NOT NULL,"
             " vertices INTEGER NOT NULL, faces INTEGER NOT NULL,"
             " bytes INTEGER NOT NULL);"
             "CREATE TABLE jobs("
             " seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT UNIQUE, name TEXT,"
             " state INTEGER NOT NULL, n_ext INTEGER NOT NULL,"
             " n_samples INTEGER NOT NULL, keep INTEGER NOT NULL,"
             " method INTEGER NOT NULL, geodesic INTEGER NOT NULL,"
             " shapes INTEGER NOT NULL, stage INTEGER NOT NULL DEFAULT 0,"
             " done INTEGER NOT NULL DEFAULT 0, total INTEGER NOT NULL DEFAULT 0,"
             " error TEXT, submitted REAL NOT NULL, started REAL, finished REAL,"
             " profiles_hit INTEGER NOT NULL DEFAULT 0,"
             " profiles_computed INTEGER NOT NULL DEFAULT 0,"
             " t_profile REAL NOT NULL DEFAULT 0, t_graph REAL NOT NULL DEFAULT 0,"
             " t_path REAL NOT NULL DEFAULT 0);"
             "CREATE INDEX jobs_by_state ON jobs(state, seq);"
             "CREATE TABLE job_shapes("
             " job TEXT NOT NULL REFERENCES jobs(id),"
             " idx INTEGER NOT NULL,"
             " sha256 TEXT NOT NULL REFERENCES meshes(sha256),"
             " name TEXT NOT NULL, PRIMARY KEY(job, idx));"
             "INSERT INTO jobs(id, name, state, n_ext, n_samples, keep, method,"
             " geodesic, shapes, submitted) VALUES('j000001', 'old', 0, 5, 40, 8,"
             " 1, 1, 2, 123.0);"
             "INSERT INTO jobs(id, state, n_ext, n_samples, keep, method,"
             " geodesic, shapes, submitted, error) VALUES"
             " ('j000002', 4, 6, 50, 16, 0, 0, 2, 124.0, 'cancelled before it started'),"
             " ('j000003', 3, 6, 50, 16, 0, 0, 2, 125.0, 'shape 1 (a.ply): boom');"
             "PRAGMA user_version=1;");
    assert_int_equal(user_version(path), 1);

    store *s;
    msc_err err;
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    store_job j = get_job(s, "j000001");
    assert_string_equal(j.name, "old");
    assert_int_equal(j.state, JOB_QUEUED);
    assert_int_equal(j.params.n_ext, 5);
    assert_int_equal(j.params.n_samples, 40);
    assert_int_equal(j.params.keep, 8);
    assert_int_equal(j.params.method, MSC_METHOD_SEQUENTIAL);
    assert_int_equal(j.params.geodesic, MSC_GEODESIC_DIJKSTRA);
    assert_int_equal(j.params.variant, MSC_VARIANT_PAPER);
    assert_true(j.submitted == 123.0);
    assert_int_equal(j.error_code, JOB_ERROR_NONE);
    assert_int_equal(get_job(s, "j000002").error_code, JOB_ERROR_CANCELLED);
    j = get_job(s, "j000003");
    assert_int_equal(j.error_code, JOB_ERROR_NONE);
    assert_string_equal(j.error, "shape 1 (a.ply): boom");
    put_meshes(s, 2);
    char id[MSCD_JOB_ID_MAX];
    assert_string_equal(j.owner, "default");
    new_job(s, "new", 2, id);
    assert_random_id(id);
    assert_int_equal(get_job(s, id).params.variant, MSC_VARIANT_REFINED);
    store_close(s);
    assert_int_equal(user_version(path), 7);

    /* reopening a current database changes nothing */
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    assert_int_equal(get_job(s, "j000001").params.variant, MSC_VARIANT_PAPER);
    assert_int_equal(get_job(s, id).params.variant, MSC_VARIANT_REFINED);
    store_close(s);
    assert_int_equal(user_version(path), 7);

    exec_sql(path, "PRAGMA user_version=8;");
    s = (store *)&err; /* must become NULL */
    assert_int_not_equal(store_open(path, &s, &err), MSC_OK);
    assert_null(s);
    assert_non_null(strstr(err.msg, "has schema version 8; this mscd knows version 7"));
}

/* A store as it was before schema 7: the meshes without their oddities. */
#define WITHOUT_ODDITIES                                                       \
    "ALTER TABLE meshes DROP COLUMN shared_edges;"                             \
    "ALTER TABLE meshes DROP COLUMN isolated_vertices;"                        \
    "ALTER TABLE meshes DROP COLUMN duplicate_faces;"

/* A mesh's oddities (schema 7) are kept with it and reach the shapes of
 * its jobs; meshes of an older store have none recorded. */
static void test_store_mesh_oddities(void **state)
{
    (void)state;
    char path[512], h0[65], h1[65], id[MSCD_JOB_ID_MAX];
    snprintf(path, sizeof path, "%s/oddities.db", data_dir);
    store *s;
    msc_err err;
    store_mesh m;
    int found, M;
    fake_hex(0, h0);
    fake_hex(1, h1);
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    put_meshes(s, 2);
    store_mesh odd = {.format = MSC_FORMAT_PLY, .vertices = 100, .faces = 196,
                      .bytes = 5000, .odd = {2, 3, 1}, .odd_known = 1};
    snprintf(odd.sha256, sizeof odd.sha256, "%s", h1);
    snprintf(odd.name, sizeof odd.name, "shape1.ply");
    assert_int_equal(store_put_mesh(s, &odd, "default", &err), MSC_OK);
    assert_int_equal(store_get_mesh(s, h1, &m, &found, &err), MSC_OK);
    assert_true(found && m.odd_known);
    assert_int_equal(m.odd.shared_edges, 2);
    assert_int_equal(m.odd.isolated_vertices, 3);
    assert_int_equal(m.odd.duplicate_faces, 1);
    owned_job(s, "default", "odd", 2, id);
    store_shape *sh;
    assert_int_equal(store_job_shapes(s, id, &sh, &M, &err), MSC_OK);
    assert_int_equal(M, 2);
    assert_true(sh[0].odd_known && sh[1].odd_known);
    assert_int_equal(sh[0].odd.isolated_vertices, 3); /* owned_job: shape 0 is mesh 1 */
    assert_int_equal(sh[1].odd.isolated_vertices, 0);
    free(sh);
    store_close(s);

    /* as a store of schema 6 had it: the columns did not exist */
    exec_sql(path, WITHOUT_ODDITIES "PRAGMA user_version=6;");
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    assert_int_equal(user_version(path), 7);
    assert_int_equal(store_get_mesh(s, h1, &m, &found, &err), MSC_OK);
    assert_true(found);
    assert_false(m.odd_known);
    store_close(s);
}

/* Meshes belong to who uploaded them (schema 6): another name that knows
 * the digest finds nothing until it uploads the mesh itself, and then
 * under its own name for it. A store of schema 5 counts its meshes as
 * uploaded by the owners of the jobs that use them, under those jobs'
 * names, and a mesh no job uses as "default"'s. */
static void test_store_mesh_uploads(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/uploads.db", data_dir);
    store *s;
    msc_err err;
    store_mesh m;
    int found;
    char h0[65], h1[65], id[MSCD_JOB_ID_MAX];
    fake_hex(0, h0);
    fake_hex(1, h1);
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    put_meshes(s, 2); /* as "default" */
    assert_int_equal(store_get_owned_mesh(s, h0, "default", &m, &found, &err), MSC_OK);
    assert_true(found);
    assert_string_equal(m.name, "shape0.ply");
    assert_int_equal(store_get_owned_mesh(s, h0, "bob", &m, &found, &err), MSC_OK);
    assert_false(found);
    assert_int_equal(store_add_upload(s, h0, "bob", "mine.ply", &err), MSC_OK);
    assert_int_equal(store_add_upload(s, h0, "bob", "again.ply", &err), MSC_OK);
    assert_int_equal(store_get_owned_mesh(s, h0, "bob", &m, &found, &err), MSC_OK);
    assert_true(found);
    assert_string_equal(m.name, "mine.ply"); /* the first name stays */
    owned_job(s, "alice", "hers", 2, id);
    store_close(s);

    /* as a store of schema 5 had it: no uploads recorded, no oddities */
    exec_sql(path, "DROP TABLE mesh_uploads;" WITHOUT_ODDITIES "PRAGMA user_version=5;");
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    assert_int_equal(user_version(path), 7);
    assert_int_equal(store_get_owned_mesh(s, h1, "alice", &m, &found, &err), MSC_OK);
    assert_true(found);
    assert_string_equal(m.name, "display0"); /* the job's name for it */
    assert_int_equal(store_get_owned_mesh(s, h0, "bob", &m, &found, &err), MSC_OK);
    assert_false(found);
    store_close(s);
}

/* A store of schema version 3 (the last without owners), with a job of
 * each kind of id it could hold: after the migration both belong to
 * "default" and keep their ids; new jobs get random ids and their owner. */
static void test_store_migrates_schema_3(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/v3.db", data_dir);
    exec_sql(path,
             "CREATE TABLE meshes("
             " sha256 TEXT PRIMARY KEY, name TEXT NOT NULL, format INTEGER NOT NULL,"
             " vertices INTEGER NOT NULL, faces INTEGER NOT NULL,"
             " bytes INTEGER NOT NULL, mtime_ns INTEGER NOT NULL DEFAULT 0,"
             " used_at REAL NOT NULL DEFAULT 0);"
             "CREATE TABLE jobs("
             " seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT UNIQUE, name TEXT,"
             " state INTEGER NOT NULL, n_ext INTEGER NOT NULL,"
             " n_samples INTEGER NOT NULL, keep INTEGER NOT NULL,"
             " method INTEGER NOT NULL, geodesic INTEGER NOT NULL,"
             " shapes INTEGER NOT NULL, stage INTEGER NOT NULL DEFAULT 0,"
             " done INTEGER NOT NULL DEFAULT 0, total INTEGER NOT NULL DEFAULT 0,"
             " error TEXT, submitted REAL NOT NULL, started REAL, finished REAL,"
             " profiles_hit INTEGER NOT NULL DEFAULT 0,"
             " profiles_computed INTEGER NOT NULL DEFAULT 0,"
             " t_profile REAL NOT NULL DEFAULT 0, t_graph REAL NOT NULL DEFAULT 0,"
             " t_path REAL NOT NULL DEFAULT 0, variant INTEGER NOT NULL DEFAULT 0,"
             " result_sha256 TEXT);"
             "CREATE INDEX jobs_by_state ON jobs(state, seq);"
             "CREATE TABLE job_shapes("
             " job TEXT NOT NULL REFERENCES jobs(id),"
             " idx INTEGER NOT NULL,"
             " sha256 TEXT NOT NULL REFERENCES meshes(sha256),"
             " name TEXT NOT NULL, PRIMARY KEY(job, idx));"
             "CREATE INDEX job_shapes_by_mesh ON job_shapes(sha256);"
             "INSERT INTO jobs(id, name, state, n_ext, n_samples, keep, method,"
             " geodesic, shapes, submitted, finished, error) VALUES"
             " ('j000001', 'one', 4, 6, 50, 16, 0, 0, 2, 100.0, 101.0, 'x'),"
             " ('j000002', 'two', 3, 6, 50, 16, 0, 0, 2, 102.0, 103.0, 'y');"
             "PRAGMA user_version=3;");
    store *s;
    msc_err err;
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    assert_int_equal(user_version(path), 7);
    assert_string_equal(get_job(s, "j000001").owner, "default");
    assert_string_equal(get_job(s, "j000002").name, "two");
    put_meshes(s, 2);
    char mine[MSCD_JOB_ID_MAX];
    owned_job(s, "alice", "hers", 2, mine);
    assert_random_id(mine);
    assert_string_equal(get_job(s, mine).owner, "alice");
    store_job *list;
    int n;
    assert_int_equal(store_list_jobs(s, "default", 10, &list, &n, &err),
                     MSC_OK);
    assert_int_equal(n, 2);
    assert_string_equal(list[0].id, "j000002"); /* newest first */
    assert_string_equal(list[1].id, "j000001");
    free(list);
    assert_int_equal(store_list_jobs(s, "alice", 10, &list, &n, &err),
                     MSC_OK);
    assert_int_equal(n, 1);
    assert_string_equal(list[0].id, mine);
    free(list);
    assert_int_equal(store_list_jobs(s, "bob", 10, &list, &n, &err), MSC_OK);
    assert_int_equal(n, 0);
    free(list);
    /* the light listing of the collector and --check is in strcmp order,
     * old and new ids alike: they bsearch it */
    store_job_ref *refs;
    assert_int_equal(store_job_refs(s, &refs, &n, &err), MSC_OK);
    assert_int_equal(n, 3);
    for (int i = 1; i < n; i++)
        assert_true(strcmp(refs[i - 1].id, refs[i].id) < 0);
    free(refs);
    store_close(s);
    /* a second open finds the current version and changes nothing */
    assert_int_equal(store_open(path, &s, &err), MSC_OK);
    assert_string_equal(get_job(s, mine).owner, "alice");
    store_close(s);
}

static int cmp_ids(const void *a, const void *b)
{
    return strcmp(a, b);
}

/* Many fresh ids: all well formed and distinct, every character of the
 * alphabet seen in every position (each holds 5 random bits), safe as the
 * file names of a result and a vertex map, and parsed back from the
 * latter. */
static void test_job_ids_random(void **state)
{
    (void)state;
    enum { N = 20000 };
    char (*ids)[MSCD_JOB_ID_MAX] = malloc(N * sizeof *ids);
    assert_non_null(ids);
    unsigned seen[JOBID_LEN] = {0}; /* bit c: character c of the alphabet */
    const char *b32 = "abcdefghijklmnopqrstuvwxyz234567";
    msc_err err;
    for (int i = 0; i < N; i++) {
        assert_int_equal(jobid_new(ids[i], &err), MSC_OK);
        assert_random_id(ids[i]);
        for (int k = 1; k < JOBID_LEN; k++)
            seen[k] |= 1u << (strchr(b32, ids[i][k]) - b32);
    }
    for (int k = 1; k < JOBID_LEN; k++)
        assert_int_equal(seen[k], 0xffffffffu);
    qsort(ids, N, sizeof *ids, cmp_ids);
    for (int i = 1; i < N; i++)
        assert_string_not_equal(ids[i - 1], ids[i]);
    char path[PATH_MAX], name[128], job[MSCD_JOB_ID_MAX];
    assert_int_equal(blobs_result_path(data_dir, ids[0], path, sizeof path,
                                       &err), MSC_OK);
    snprintf(name, sizeof name, "%s-12-3.k60.v%d.u32", ids[0],
             VERTEXMAPS_VERSION);
    assert_int_equal(blobs_path(data_dir, "vertexmaps", name, 0, path,
                                sizeof path, &err), MSC_OK);
    int from, to;
    assert_int_equal(vertexmaps_parse_name(name, 60, job, &from, &to), 0);
    assert_string_equal(job, ids[0]);
    assert_int_equal(from, 12);
    assert_int_equal(to, 3);
    /* made with another --vertex-basis (1: never served, collected) */
    assert_int_equal(vertexmaps_parse_name(name, 120, job, &from, &to), 1);
    assert_string_equal(job, ids[0]);
    assert_int_equal(from, 12);
    assert_int_equal(vertexmaps_parse_name(name, 0, job, &from, &to), 1);
    /* by size (auto, 0) */
    char tag[16];
    vertexmaps_basis_tag(0, tag, sizeof tag);
    assert_string_equal(tag, "auto");
    vertexmaps_basis_tag(45, tag, sizeof tag);
    assert_string_equal(tag, "45");
    char cur[64];
    snprintf(cur, sizeof cur, "j000042-3-1.kauto.v%d.u32", VERTEXMAPS_VERSION);
    assert_int_equal(vertexmaps_parse_name(cur, 0, job, &from, &to), 0);
    assert_string_equal(job, "j000042");
    assert_int_equal(from, 3);
    assert_int_equal(to, 1);
    assert_int_equal(vertexmaps_parse_name(cur, 60, job, &from, &to), 1);
    snprintf(cur, sizeof cur, "j000042-3-1.kx.v%d.u32", VERTEXMAPS_VERSION);
    assert_int_equal(vertexmaps_parse_name(cur, 0, job, &from, &to), 1);
    /* an old store's sequential id and the older methods' names (1), and
     * what is no job's file */
    assert_int_equal(vertexmaps_parse_name("j000042-0-1.u32", 60, job, &from,
                                           &to), 1);
    assert_string_equal(job, "j000042");
    assert_int_equal(vertexmaps_parse_name("j000042-3-1.v2.u32", 60, job,
                                           &from, &to), 1);
    assert_string_equal(job, "j000042");
    assert_int_equal(from, 3);
    assert_int_equal(to, 1);
    assert_int_equal(vertexmaps_parse_name("j000042-3-1.k60.v2.u32", 60, job,
                                           &from, &to), 1);
    /* v3: auto capped the basis at 120 */
    assert_int_equal(vertexmaps_parse_name("j000042-3-1.kauto.v3.u32", 0,
                                           job, &from, &to), 1);
    /* v4: no checksum */
    assert_int_equal(vertexmaps_parse_name("j000042-3-1.k60.v4.u32", 60, job,
                                           &from, &to), 1);
    snprintf(cur, sizeof cur, "j000042-3-1.k60.v%d.u32", VERTEXMAPS_VERSION);
    assert_int_equal(vertexmaps_parse_name(cur, 60, job, &from, &to), 0);
    assert_int_equal(vertexmaps_parse_name("j.x-0-1.u32", 60, job, &from,
                                           &to), -1);
    assert_int_equal(vertexmaps_parse_name("j000042-0-1.k60.v3.bin", 60, job,
                                           &from, &to), -1);
    free(ids);
}

/* What the garbage collector and mscd --check ask of the store: unused
 * meshes (none a job refers to, not touched since the cutoff), their
 * guarded removal, finished jobs by age, the profiles jobs need, and a
 * re-upload that repairs a row. */
static void test_store_gc_queries(void **state)
{
    (void)state;
    store *s = open_db("gc.db");
    put_meshes(s, 3); /* used_at 0 */
    char id[MSCD_JOB_ID_MAX], claimed[MSCD_JOB_ID_MAX], h0[65], h2[65];
    fake_hex(0, h0);
    fake_hex(2, h2);
    new_job(s, "g", 2, id); /* meshes 1 and 0 */
    store_mesh *m = NULL;
    int n = 0, changed = 0, found = 0, active = 0, final = 0;
    msc_err err;
    assert_int_equal(store_unused_meshes(s, 10.0, &m, &n, &err), MSC_OK);
    assert_int_equal(n, 1);
    assert_string_equal(m[0].sha256, h2);
    free(m);
    /* touched (a `missing` hit): no longer collectable before 10 */
    const char *touch[] = {h2};
    assert_int_equal(store_touch_meshes(s, touch, 1, 50.0, &err), MSC_OK);
    assert_int_equal(store_unused_meshes(s, 10.0, &m, &n, &err), MSC_OK);
    assert_int_equal(n, 0);
    free(m);
    assert_int_equal(store_drop_unused_mesh(s, h2, 10.0, &changed, &err), MSC_OK);
    assert_false(changed);
    assert_int_equal(store_drop_unused_mesh(s, h0, 1e300, &changed, &err), MSC_OK);
    assert_false(changed); /* the job refers to it */
    assert_int_equal(store_mesh_users(s, h0, &active, &final, &err), MSC_OK);
    assert_int_equal(active, 1);
    assert_int_equal(final, 0);
    assert_int_equal(store_drop_unused_mesh(s, h2, 60.0, &changed, &err), MSC_OK);
    assert_true(changed);
    store_mesh got;
    assert_int_equal(store_get_mesh(s, h2, &got, &found, &err), MSC_OK);
    assert_false(found);

    /* finished jobs by age; profile keys of every job */
    store_job_ref *refs = NULL;
    assert_int_equal(store_finished_before(s, 1e300, 10, &refs, &n, &err), MSC_OK);
    assert_int_equal(n, 0); /* queued */
    free(refs);
    msc_timing t = {0};
    assert_int_equal(store_claim_next(s, 100.0, claimed, &found, &err), MSC_OK);
    assert_int_equal(store_finish_job(s, id, 0, 2, &t, h0, 500.0, &changed, &err), MSC_OK);
    assert_true(changed);
    assert_string_equal(get_job(s, id).result_sha256, h0);
    assert_int_equal(store_finished_before(s, 400.0, 10, &refs, &n, &err), MSC_OK);
    assert_int_equal(n, 0);
    free(refs);
    assert_int_equal(store_finished_before(s, 600.0, 10, &refs, &n, &err), MSC_OK);
    assert_int_equal(n, 1);
    assert_string_equal(refs[0].id, id);
    assert_true(refs[0].finished == 500.0);
    free(refs);
    store_profile_key *keys = NULL;
    assert_int_equal(store_profile_keys(s, &keys, &n, &err), MSC_OK);
    assert_int_equal(n, 2);
    assert_int_equal(keys[0].n_samples, 42);
    free(keys);

    /* a lost result: the job is queued again, its digest forgotten */
    assert_int_equal(store_requeue_done(s, id, &changed, &err), MSC_OK);
    assert_true(changed);
    store_job j = get_job(s, id);
    assert_int_equal(j.state, JOB_QUEUED);
    assert_string_equal(j.result_sha256, "");

    /* a dropped mesh, then re-uploaded: the new size and mtime, first name */
    assert_int_equal(store_mesh_dropped(s, h0, &err), MSC_OK);
    assert_int_equal(store_get_mesh(s, h0, &got, &found, &err), MSC_OK);
    assert_int_equal(got.bytes, -1);
    store_mesh again = got;
    again.bytes = 5000;
    again.mtime_ns = 77;
    again.used_at = 900.0;
    snprintf(again.name, sizeof again.name, "other.ply");
    assert_int_equal(store_put_mesh(s, &again, "default", &err), MSC_OK);
    assert_int_equal(store_get_mesh(s, h0, &got, &found, &err), MSC_OK);
    assert_int_equal(got.bytes, 5000);
    assert_int_equal(got.mtime_ns, 77);
    assert_string_equal(got.name, "shape0.ply");
    assert_int_equal(store_mesh_verified(s, h0, 88, &err), MSC_OK);
    assert_int_equal(store_get_mesh(s, h0, &got, &found, &err), MSC_OK);
    assert_int_equal(got.mtime_ns, 88);
    char ok[64];
    assert_int_equal(store_quick_check(s, ok, sizeof ok, &err), MSC_OK);
    assert_string_equal(ok, "ok");
    store_close(s);
}

/* Transitions only apply from the state they expect, so a cancel racing
 * the end of a job cannot be overwritten. */
static void test_store_state_guards(void **state)
{
    (void)state;
    store *s = open_db("guards.db");
    put_meshes(s, 2);
    char id[MSCD_JOB_ID_MAX], claimed[MSCD_JOB_ID_MAX];
    int found, changed;
    msc_err err;
    msc_timing t = {0};
    new_job(s, "g", 2, id);
    assert_int_equal(store_finish_job(s, id, 0, 2, &t, NULL, 1.0, &changed, &err),
                     MSC_OK);
    assert_false(changed); /* QUEUED, not RUNNING */
    assert_int_equal(store_claim_next(s, 2.0, claimed, &found, &err), MSC_OK);
    assert_int_equal(store_cancel_queued(s, id, 3.0, &changed, &err), MSC_OK);
    assert_false(changed); /* RUNNING, not QUEUED */
    assert_int_equal(store_fail_job(s, id, JOB_CANCELLED, JOB_ERROR_CANCELLED, "stop", 4.0,
                                    &changed, &err), MSC_OK);
    assert_true(changed);
    assert_int_equal(store_finish_job(s, id, 0, 2, &t, NULL, 5.0, &changed, &err),
                     MSC_OK);
    assert_false(changed);
    store_job j = get_job(s, id);
    assert_int_equal(j.state, JOB_CANCELLED);
    assert_string_equal(j.error, "stop");
    assert_int_equal(j.error_code, JOB_ERROR_CANCELLED);
    assert_int_equal(store_claim_next(s, 6.0, claimed, &found, &err), MSC_OK);
    assert_false(found);
    store_close(s);
}

/* At shutdown the scheduler stops before the connections are closed: a
 * connection still finishing a cancel or a submit must find it stopped but
 * not freed, and its calls must still act on the store. */
static void test_scheduler_stopped_then_freed(void **state)
{
    (void)state;
    store *s = open_db("sched.db");
    put_meshes(s, 2);
    cache *c;
    scheduler *sch;
    msc_err err;
    assert_int_equal(cache_open(data_dir, &c, &err), MSC_OK);
    scheduler_config sc = {.st = s, .ca = c, .data_dir = data_dir,
                           .workers = 1, .max_vertices = 1000};
    assert_int_equal(scheduler_start(&sc, &sch, &err), MSC_OK);
    scheduler_stop(sch);
    char id[MSCD_JOB_ID_MAX];
    new_job(s, "late", 2, id); /* a submit that passed the stopping check */
    scheduler_notify(sch);
    assert_int_equal(scheduler_cancel(sch, id, &err), MSC_OK);
    scheduler_stop(sch); /* twice is harmless */
    scheduler_free(sch);
    store_job j = get_job(s, id);
    assert_int_equal(j.state, JOB_CANCELLED);
    assert_string_equal(j.error, "cancelled before it started");
    assert_int_equal(j.error_code, JOB_ERROR_CANCELLED);
    cache_close(c);
    store_close(s);
}

/* ---- profile cache ---- */

/* An icosphere as ASCII OFF bytes, stored as a blob; hex gets its digest. */
static void store_sphere_blob(int freq, char *hex)
{
    msc_mesh m;
    assert_int_equal(shapes_icosphere(freq, 1.0, &m), 0);
    size_t cap = (size_t)(m.nv + m.nf) * 80 + 64, n = 0;
    char *buf = malloc(cap);
    n += (size_t)snprintf(buf + n, cap - n, "OFF\n%d %d 0\n", m.nv, m.nf);
    for (int i = 0; i < m.nv; i++)
        n += (size_t)snprintf(buf + n, cap - n, "%.17g %.17g %.17g\n",
                              m.xyz[3 * i], m.xyz[3 * i + 1], m.xyz[3 * i + 2]);
    for (int i = 0; i < m.nf; i++)
        n += (size_t)snprintf(buf + n, cap - n, "3 %d %d %d\n", m.tri[3 * i],
                              m.tri[3 * i + 1], m.tri[3 * i + 2]);
    msc_mesh_free(&m);
    unsigned char d[32];
    msc_sha256_buf(buf, n, d);
    msc_sha256_hex(d, hex);
    char p[512];
    msc_err err;
    data_path("blobs", hex, 1, p);
    assert_int_equal(blobs_write(data_dir, p, buf, n, &err), MSC_OK);
    free(buf);
}

static void assert_same_profile(const msc_profile *a, const msc_profile *b)
{
    assert_int_equal(a->nv, b->nv);
    assert_int_equal(a->nf, b->nf);
    assert_int_equal(a->n_samples, b->n_samples);
    assert_memory_equal(a->samples, b->samples,
                        (size_t)a->n_samples * sizeof *a->samples);
    assert_memory_equal(a->geo, b->geo, (size_t)a->n_samples * a->n_samples *
                                            sizeof *a->geo);
    assert_true(a->max_geodesic == b->max_geodesic);
}

static void profile_file(const char *hex, const msc_profile_params *p,
                         char *path, size_t n)
{
    char sub[512];
    snprintf(sub, sizeof sub, "%s/profiles/%.2s", data_dir, hex);
    DIR *d = opendir(sub);
    assert_non_null(d);
    struct dirent *e;
    char prefix[128];
    snprintf(prefix, sizeof prefix, "%s-n%d-s%d-", hex, p->n_ext, p->n_samples);
    path[0] = 0;
    while ((e = readdir(d)))
        if (!strncmp(e->d_name, prefix, strlen(prefix)))
            snprintf(path, n, "%s/%s", sub, e->d_name);
    closedir(d);
    assert_true(path[0]);
}

static void rewrite(const char *path, long keep, long flip)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    if (flip >= 0) {
        fseek(f, flip, SEEK_SET);
        int c = fgetc(f);
        fseek(f, flip, SEEK_SET);
        fputc(c ^ 0x20, f);
    }
    fclose(f);
    if (keep >= 0)
        assert_int_equal(truncate(path, keep), 0);
}

/* Stage 1 of an OFF blob, through the cache, for a job. */
static int obtain(cache *c, const char *hex, const msc_profile_params *pp,
                  msc_profile *out, int *hit, msc_err *err)
{
    return cache_obtain(c, "j000001", hex, MSC_FORMAT_OFF, 0, pp, out, hit,
                        err);
}

static void test_cache_hit_and_corruption(void **state)
{
    (void)state;
    char hex[65], path[1024];
    store_sphere_blob(4, hex); /* 162 vertices */
    cache *c;
    msc_err err;
    assert_int_equal(cache_open(data_dir, &c, &err), MSC_OK);
    msc_profile_params pp = {.n_ext = 4, .n_samples = 20,
                             .geodesic = MSC_GEODESIC_DIJKSTRA};
    msc_profile first, again;
    int hit;
    assert_int_equal(obtain(c, hex, &pp, &first, &hit, &err), MSC_OK);
    assert_false(hit);
    assert_int_equal(first.nv, 162);
    assert_int_equal(first.nf, 320);
    assert_int_equal(obtain(c, hex, &pp, &again, &hit, &err), MSC_OK);
    assert_true(hit);
    assert_same_profile(&first, &again);
    msc_profile_free(&again);

    /* other parameters are another entry */
    msc_profile_params pp2 = pp;
    pp2.n_samples = 21;
    assert_int_equal(cache_get(c, NULL, hex, &pp2, &again), 0);

    /* one flipped byte in the middle, or a truncated file: refused,
     * deleted, recomputed identically, then a hit again */
    profile_file(hex, &pp, path, sizeof path);
    long sizes[2][2] = {{-1, 300}, {100, -1}};
    for (int k = 0; k < 2; k++) {
        rewrite(path, sizes[k][0], sizes[k][1]);
        assert_int_equal(cache_get(c, NULL, hex, &pp, &again), 0);
        assert_int_equal(access(path, F_OK), -1);
        assert_int_equal(obtain(c, hex, &pp, &again, &hit, &err), MSC_OK);
        assert_false(hit);
        assert_same_profile(&first, &again);
        msc_profile_free(&again);
        assert_int_equal(cache_get(c, NULL, hex, &pp, &again), 1);
        msc_profile_free(&again);
    }

    /* a file of other parameters under this key is not used */
    char other[1024];
    assert_int_equal(obtain(c, hex, &pp2, &again, &hit, &err), MSC_OK);
    msc_profile_free(&again);
    profile_file(hex, &pp2, other, sizeof other);
    assert_int_equal(rename(other, path), 0);
    assert_int_equal(cache_get(c, NULL, hex, &pp, &again), 0);

    uint64_t hits, misses;
    unsigned files;
    cache_stats(c, &hits, &misses, &files);
    assert_int_equal(hits, 3);
    assert_true(misses >= 6);
    msc_profile_free(&first);
    cache_close(c);
}

static void test_cache_missing_mesh_fails(void **state)
{
    (void)state;
    cache *c;
    msc_err err;
    assert_int_equal(cache_open(data_dir, &c, &err), MSC_OK);
    msc_profile_params pp = {.n_ext = 4, .n_samples = 20};
    msc_profile p;
    int hit;
    char hex[65];
    fake_hex(42, hex);
    assert_int_not_equal(obtain(c, hex, &pp, &p, &hit, &err), MSC_OK);
    assert_non_null(strstr(err.msg, hex));
    assert_non_null(strstr(err.msg, "submit the collection again"));
    cache_close(c);
}

/* A blob whose bytes no longer match its digest is removed, not used. */
static void test_cache_damaged_blob(void **state)
{
    (void)state;
    char hex[65], p[512];
    store_sphere_blob(3, hex);
    msc_err err;
    data_path("blobs", hex, 1, p);
    rewrite(p, -1, 40); /* one flipped bit in a coordinate */
    cache *c;
    assert_int_equal(cache_open(data_dir, &c, &err), MSC_OK);
    msc_profile_params pp = {.n_ext = 4, .n_samples = 20};
    msc_profile prof;
    int hit;
    assert_int_not_equal(obtain(c, hex, &pp, &prof, &hit, &err), MSC_OK);
    assert_non_null(strstr(err.msg, "damaged"));
    assert_int_equal(access(p, F_OK), -1);
    cache_close(c);
}

/* ---- kept sample fields ---- */

static ino_t inode_of(const char *path)
{
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    return st.st_ino;
}

/* A fields file of body `body` (len bytes) at path, in a whole frame: it
 * passes the digest, so only the checks of its contents can refuse it. */
static void write_framed(const char *path, const unsigned char *body,
                         size_t len)
{
    unsigned char *buf = malloc(len + KEPT_FRAME);
    msc_err err;
    memcpy(buf, "MSCFLDS1", KEPT_MAGIC_LEN);
    memcpy(buf + KEPT_MAGIC_LEN, body, len);
    msc_sha256_buf(buf, KEPT_MAGIC_LEN + len, buf + KEPT_MAGIC_LEN + len);
    assert_int_equal(blobs_write(data_dir, path, buf, len + KEPT_FRAME, &err),
                     MSC_OK);
    free(buf);
}

/* p's fields through fields_get, which must give want's bits. */
static void get_fields(const msc_mesh *m, const char *hex, msc_profile *p,
                       const msc_profile *want)
{
    msc_err err;
    free(p->fields);
    p->fields = NULL;
    assert_int_equal(fields_get(data_dir, hex, m, p, &err), MSC_OK);
    assert_memory_equal(p->fields, want->fields, (size_t)want->n_samples *
                                                     want->nv * sizeof(float));
}

/* Kept fields read back are the bits computed; a file that lies about its
 * sizes, samples, normalizer or values, though whole, is not used but
 * computed again and rewritten; --check's verification names each. */
static void test_fields_kept_and_checked(void **state)
{
    (void)state;
    msc_mesh m;
    assert_int_equal(shapes_icosphere(4, 1.0, &m), 0); /* 162 vertices */
    msc_profile_params pp = {.n_ext = 4, .n_samples = 20,
                             .geodesic = MSC_GEODESIC_FMM, .keep_fields = 1};
    msc_profile ref, p;
    msc_err err;
    assert_int_equal(msc_profile_compute(&m, &pp, &ref, &err), MSC_OK);
    assert_int_equal(msc_profile_compute(&m, &pp, &p, &err), MSC_OK);
    char hex[65], name[FIELDS_NAME_MAX], path[512];
    fake_hex(7, hex);
    fields_name(hex, pp.n_ext, pp.n_samples, pp.geodesic, name, sizeof name);
    data_path(FIELDS_AREA, name, 1, path);
    assert_false(fields_kept(data_dir, hex, &pp, m.nv));
    get_fields(&m, hex, &p, &ref); /* computed and kept */
    assert_true(fields_kept(data_dir, hex, &pp, m.nv));
    int stale = 1;
    assert_int_equal(fields_verify(name, path, &stale, &err), 0);
    assert_false(stale);
    unsigned char *orig;
    size_t len;
    assert_int_equal(blobs_read(path, (size_t)1 << 24, &orig, &len, NULL,
                                &err), MSC_OK);
    ino_t ino = inode_of(path);
    get_fields(&m, hex, &p, &ref); /* read back: the file is not rewritten */
    assert_true(inode_of(path) == ino);

    /* body offsets: 8 nv, 12 n_samples, 16 max_geodesic, 24 samples, then
     * the fields */
    size_t body = len - KEPT_FRAME, at_fields = 24 + 4 * (size_t)pp.n_samples;
    struct { size_t off; unsigned char byte; size_t cut; const char *says; }
    lies[] = {
        {8, 0xA1, 0, "cannot be"},              /* nv */
        {12, 0x13, 0, "cannot be"},             /* n_samples */
        {23, 0xFF, 0, "normalizer"},            /* max_geodesic < 0 */
        {27, 0x7F, 0, "fields sample 0 is vertex"}, /* id out of range */
        {24, 0, 0, NULL},                       /* another sample id */
        {at_fields + 3, 0xFF, 0, "not a number"}, /* < 0 or NaN */
        {at_fields + 3, 0x80, 0, "negative"},   /* a tiny negative one */
        {0, 0, 4, "cannot be"},                 /* a shorter body */
    };
    for (size_t i = 0; i < sizeof lies / sizeof *lies; i++) {
        unsigned char *b = malloc(body);
        memcpy(b, orig + KEPT_MAGIC_LEN, body);
        if (!lies[i].cut)
            b[lies[i].off] = lies[i].off == 24 ? b[24] ^ 1 : lies[i].byte;
        write_framed(path, b, body - lies[i].cut);
        free(b);
        if (lies[i].says) {
            assert_int_equal(fields_verify(name, path, &stale, &err), -1);
            assert_non_null(strstr(err.msg, lies[i].says));
        }
        ino = inode_of(path);
        get_fields(&m, hex, &p, &ref);
        assert_true(inode_of(path) != ino); /* refused, computed again */
        unsigned char *now;
        size_t nlen;
        assert_int_equal(blobs_read(path, len, &now, &nlen, NULL, &err),
                         MSC_OK);
        assert_int_equal(nlen, len);
        assert_memory_equal(now, orig, len);
        free(now);
    }

    /* a flipped byte breaks the digest; another build's file is stale; a
     * file under another sampling's name holds what its name does not say */
    rewrite(path, -1, 1000);
    assert_int_equal(fields_verify(name, path, &stale, &err), -1);
    assert_non_null(strstr(err.msg, "fields digest mismatch"));
    char other[FIELDS_NAME_MAX];
    fields_name(hex, pp.n_ext, pp.n_samples + 1, pp.geodesic, other,
                sizeof other);
    assert_int_equal(fields_verify(other, path, &stale, &err), -1);
    write_framed(path, orig + KEPT_MAGIC_LEN, body);
    assert_int_equal(fields_verify(other, path, &stale, &err), -1);
    assert_non_null(strstr(err.msg, "not the ones its name says"));
    snprintf(other, sizeof other, "%s-n4-s20-fmm-a%d-v0.f32", hex,
             MSC_ALGO_VERSION);
    assert_int_equal(fields_verify(other, path, &stale, &err), 0);
    assert_true(stale);
    free(orig);
    msc_profile_free(&p);
    msc_profile_free(&ref);
    msc_mesh_free(&m);
}

/* ---- result packing ---- */

static void test_result_pack(void **state)
{
    (void)state;
    enum { M = 3, N = 3, NH = 5 };
    unsigned long long rng = 7;
    msc_profile prof[M];
    const msc_profile *P[M];
    for (int m = 0; m < M; m++) {
        double pts[3 * NH];
        msc_fake_points(&rng, NH, pts);
        assert_int_equal(msc_fake_profile(pts, N, NH, &prof[m]), 0);
        for (int i = 0; i < NH; i++)
            prof[m].samples[i] = 10 * m + (NH - 1 - i); /* distinct ids */
        prof[m].nv = 100 + m;
        prof[m].nf = 200 + m;
        prof[m].oriented = m != 1; /* shape 1 could not be wound */
        P[m] = &prof[m];
    }
    /* consistent, as every result is: (1, 2) is (0, 2) after (0, 1)'s
     * inverse */
    int ext[3 * N] = {0, 1, 2, 1, 2, 0, 1, 2, 0};
    int dense[3 * NH] = {1, 0, 3, 2, 4, 4, 3, 2, 1, 0, 3, 4, 1, 2, 0};
    double pair_D[3] = {0.1, 0.2, 0.3};
    /* pair (0,2): the check off (NAN); pair (1,2): a suspected flip */
    double pair_orient[3] = {0.875, NAN, 0.25};
    unsigned char flip_suspect[3] = {0, 0, 1};
    /* no path chosen, as method sync leaves it */
    msc_result r = {.M = M, .n_ext = N, .n_samples = NH, .choice = NULL,
                    .ext = ext, .dense = dense, .pair_D = pair_D,
                    .pair_orient = pair_orient, .flip_suspect = flip_suspect,
                    .D = 0.2, .D_tilde = 0.15};
    const char *names[M] = {"a.ply", "b.ply", "c.off"};
    unsigned char digests[M][32];
    const unsigned char *sha[M];
    for (int m = 0; m < M; m++) {
        msc_sha256_buf(names[m], strlen(names[m]), digests[m]);
        sha[m] = digests[m];
    }
    pbconv_job pj = {.id = "j000009", .name = "packed", .M = M,
                     .names = names, .sha256 = sha, .P = P, .result = &r,
                     .timing = {1, 2, 3}, .profiles_hit = 1,
                     .profiles_computed = 2};
    msc_params_default(&pj.params);
    pj.params.n_ext = N;
    pj.params.n_samples = NH;
    pj.params.variant = MSC_VARIANT_PAPER;
    pj.params.method = MSC_METHOD_DP;
    unsigned char *buf;
    size_t len;
    msc_err err;
    assert_int_equal(pbconv_result_pack(&pj, &buf, &len, &err), MSC_OK);
    Msc__Result *u = msc__result__unpack(NULL, len, buf);
    free(buf);
    assert_non_null(u);
    assert_string_equal(u->job_id, "j000009");
    assert_string_equal(u->name, "packed");
    assert_int_equal(u->params->extremities, N);
    assert_int_equal(u->params->samples, NH);
    assert_true(u->params->has_variant);
    assert_int_equal(u->params->variant, MSC__VARIANT__VARIANT_PAPER);
    assert_true(u->params->has_method);
    assert_int_equal(u->params->method, MSC__METHOD__METHOD_DP);
    assert_int_equal(u->n_shapes, M);
    for (int m = 0; m < M; m++) {
        Msc__Shape *s = u->shapes[m];
        assert_int_equal(s->index, m);
        assert_string_equal(s->name, names[m]);
        assert_memory_equal(s->sha256.data, digests[m], 32);
        assert_int_equal(s->vertices, 100 + m);
        assert_int_equal(s->faces, 200 + m);
        assert_int_equal(s->n_extremities, N);
        assert_int_equal(s->n_samples, NH);
        for (int i = 0; i < NH; i++)
            assert_int_equal(s->samples[i], 10 * m + NH - 1 - i);
        for (int i = 0; i < N; i++)
            assert_int_equal(s->extremities[i], s->samples[i]);
        assert_true(s->has_oriented);
        assert_int_equal(s->oriented, m != 1);
        /* the universe form: shape 0's, and the inverses of (0, m) */
        static const int ue[M][N] = {{0, 1, 2}, {0, 1, 2}, {2, 0, 1}};
        static const int us[M][NH] = {{0, 1, 2, 3, 4}, {1, 0, 3, 2, 4},
                                      {4, 3, 2, 1, 0}};
        assert_int_equal(s->n_universe_extremities, N);
        assert_int_equal(s->n_universe_samples, NH);
        for (int i = 0; i < N; i++)
            assert_int_equal(s->universe_extremities[i], ue[m][i]);
        for (int i = 0; i < NH; i++)
            assert_int_equal(s->universe_samples[i], us[m][i]);
    }
    /* pairs (0,1) (0,2) (1,2); the path is pairs (0,1) and (1,2) */
    assert_int_equal(u->n_pairs, 3);
    int from[3] = {0, 0, 1}, to[3] = {1, 2, 2};
    for (int p = 0; p < 3; p++) {
        assert_int_equal(u->pairs[p]->from, from[p]);
        assert_int_equal(u->pairs[p]->to, to[p]);
        for (int i = 0; i < N; i++)
            assert_int_equal(u->pairs[p]->extremities[i], ext[p * N + i]);
        for (int i = 0; i < NH; i++)
            assert_int_equal(u->pairs[p]->samples[i], dense[p * NH + i]);
        assert_true(u->pairs[p]->distortion == pair_D[p]);
        assert_true(u->pairs[p]->has_flip_suspect);
        assert_int_equal(u->pairs[p]->flip_suspect, flip_suspect[p]);
    }
    assert_true(u->pairs[0]->has_orientation && u->pairs[0]->orientation == 0.875);
    assert_false(u->pairs[1]->has_orientation); /* NAN: the check is off */
    assert_true(u->pairs[2]->has_orientation && u->pairs[2]->orientation == 0.25);
    assert_int_equal(u->n_path, 2);
    for (int i = 0; i < N; i++) {
        assert_int_equal(u->path[0]->perm[i], ext[0 * N + i]);
        assert_int_equal(u->path[1]->perm[i], ext[2 * N + i]);
    }
    assert_true(u->distortion == 0.2 && u->distortion_path == 0.15);
    assert_true(u->timing->graph_s == 2);
    assert_int_equal(u->profiles_hit, 1);
    assert_int_equal(u->profiles_computed, 2);
    msc__result__free_unpacked(u, NULL);
    /* maps that are not consistent are not stored */
    dense[2 * NH] = 4;
    dense[2 * NH + 4] = 3;
    assert_int_equal(pbconv_result_pack(&pj, &buf, &len, &err), MSC_EINPUT);
    for (int m = 0; m < M; m++)
        msc_fake_profile_free(&prof[m]);
}

static void test_params_conversion(void **state)
{
    (void)state;
    msc_params p;
    pbconv_params_to_core(NULL, &p);
    assert_int_equal(p.n_ext, 6);
    assert_int_equal(p.n_samples, 50);
    assert_int_equal(p.keep, 16);
    assert_int_equal(p.method, MSC_METHOD_SYNC);
    assert_int_equal(p.geodesic, MSC_GEODESIC_FMM);
    assert_int_equal(p.variant, MSC_VARIANT_REFINED);
    Msc__Params unset = MSC__PARAMS__INIT;
    /* values in fields that are not set are not read: libmsc's defaults */
    unset.extremities = 3;
    unset.samples = 7;
    unset.keep = 2;
    unset.geodesic = MSC__GEODESIC__GEODESIC_DIJKSTRA;
    unset.variant = MSC__VARIANT__VARIANT_PAPER;
    pbconv_params_to_core(&unset, &p);
    assert_int_equal(p.n_ext, 6);
    assert_int_equal(p.n_samples, 50);
    assert_int_equal(p.keep, 16);
    assert_int_equal(p.method, MSC_METHOD_SYNC);
    assert_int_equal(p.geodesic, MSC_GEODESIC_FMM);
    assert_int_equal(p.variant, MSC_VARIANT_REFINED);
    msc_err err;
    assert_int_equal(msc_params_check(&p, 3, &err), MSC_OK);
    unset.has_samples = 1;
    pbconv_params_to_core(&unset, &p);
    assert_int_equal(p.n_samples, 7);
    assert_int_equal(p.n_ext, 6);

    /* variant paper without a method: dp (sync is not the paper's); with
     * one: as given */
    Msc__Params paper = MSC__PARAMS__INIT;
    paper.has_variant = 1;
    paper.variant = MSC__VARIANT__VARIANT_PAPER;
    pbconv_params_to_core(&paper, &p);
    assert_int_equal(p.variant, MSC_VARIANT_PAPER);
    assert_int_equal(p.method, MSC_METHOD_DP);
    assert_int_equal(p.n_samples, 50);
    assert_int_equal(msc_params_check(&p, 3, &err), MSC_OK);
    paper.has_method = 1;
    paper.method = MSC__METHOD__METHOD_SEQUENTIAL;
    pbconv_params_to_core(&paper, &p);
    assert_int_equal(p.method, MSC_METHOD_SEQUENTIAL);
    assert_int_equal(p.n_samples, 50);
    paper.has_samples = 1;
    paper.samples = 33;
    pbconv_params_to_core(&paper, &p);
    assert_int_equal(p.n_samples, 33);
    assert_int_equal(p.variant, MSC_VARIANT_PAPER);
    Msc__Params refined = MSC__PARAMS__INIT;
    refined.has_variant = 1;
    refined.variant = MSC__VARIANT__VARIANT_REFINED;
    refined.has_samples = 1;
    refined.samples = 60;
    pbconv_params_to_core(&refined, &p);
    assert_int_equal(p.variant, MSC_VARIANT_REFINED);
    assert_int_equal(p.n_samples, 60);

    /* and back: every field set, the variant included, and to the core again
     * unchanged */
    p.variant = MSC_VARIANT_PAPER;
    p.method = MSC_METHOD_EXHAUSTIVE;
    p.n_samples = 50;
    Msc__Params *wire = pbconv_params_from_core(&p);
    assert_non_null(wire);
    assert_true(wire->has_variant);
    assert_int_equal(wire->variant, MSC__VARIANT__VARIANT_PAPER);
    assert_true(wire->has_method);
    assert_int_equal(wire->method, MSC__METHOD__METHOD_EXHAUSTIVE);
    msc_params again;
    pbconv_params_to_core(wire, &again);
    assert_int_equal(again.variant, p.variant);
    assert_int_equal(again.method, p.method);
    assert_int_equal(again.n_samples, p.n_samples);
    assert_int_equal(again.n_ext, p.n_ext);
    assert_int_equal(again.keep, p.keep);
    assert_int_equal(again.geodesic, p.geodesic);
    msc__params__free_unpacked(wire, NULL);
    Msc__Params huge = MSC__PARAMS__INIT;
    huge.has_samples = 1;
    huge.samples = 4000000000u;
    pbconv_params_to_core(&huge, &p);
    assert_int_not_equal(msc_params_check(&p, 3, &err), MSC_OK);
    assert_non_null(strstr(err.msg, "n_samples"));
    p.n_samples = 33;
    p.geodesic = MSC_GEODESIC_DIJKSTRA;
    Msc__Params *back = pbconv_params_from_core(&p);
    assert_int_equal(back->samples, 33);
    assert_int_equal(back->geodesic, MSC__GEODESIC__GEODESIC_DIJKSTRA);
    assert_true(back->has_samples && back->has_keep && back->has_method);
    msc__params__free_unpacked(back, NULL);
}

static int setup(void **state)
{
    (void)state;
    data_dir = mkdtemp(dir_template);
    msc_err err;
    int fd;
    if (!data_dir || blobs_init(data_dir, &fd, &err))
        return 1;
    close(fd); /* the tests take the lock themselves */
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", data_dir);
    return system(cmd) != 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sha256_and_hex),
        cmocka_unit_test(test_blobs_verify),
        cmocka_unit_test(test_paths_stay_in_data_dir),
        cmocka_unit_test(test_replace_any_file),
        cmocka_unit_test(test_atomic_write_replaces_whole_file),
        cmocka_unit_test(test_failed_write_leaves_old_file),
        cmocka_unit_test(test_init_removes_leftover_temporaries),
        cmocka_unit_test(test_lock_excludes_second_daemon),
        cmocka_unit_test(test_store_meshes),
        cmocka_unit_test(test_store_reopen_keeps_jobs),
        cmocka_unit_test(test_store_variant_round_trip),
        cmocka_unit_test(test_store_migrates_schema_1),
        cmocka_unit_test(test_store_migrates_schema_3),
        cmocka_unit_test(test_store_mesh_uploads),
        cmocka_unit_test(test_store_mesh_oddities),
        cmocka_unit_test(test_job_ids_random),
        cmocka_unit_test(test_store_state_guards),
        cmocka_unit_test(test_store_gc_queries),
        cmocka_unit_test(test_scheduler_stopped_then_freed),
        cmocka_unit_test(test_cache_hit_and_corruption),
        cmocka_unit_test(test_cache_missing_mesh_fails),
        cmocka_unit_test(test_cache_damaged_blob),
        cmocka_unit_test(test_fields_kept_and_checked),
        cmocka_unit_test(test_result_pack),
        cmocka_unit_test(test_params_conversion),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
