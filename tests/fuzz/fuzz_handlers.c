/* libFuzzer harness for mscd's request handling without a socket: the
 * input is what one connection sends (frames: u32 big-endian length, then
 * an msc.Request), each answered by conn_answer (decoding, the hello rules,
 * the handlers) against a server on a temporary data directory, and every
 * Response must pack. The server is the daemon's parts minus the network:
 * store, profile cache, garbage collector, and uploads checked by build/mscd
 * --check-mesh next to this binary (a contained child, as in mscd). The
 * scheduler is stopped at once, so submitted jobs stay queued: running the
 * pipeline is not the handlers' business. State persists across inputs
 * (uploads, jobs), as it does across a daemon's connections. */
#include <ftw.h>
#include <libgen.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "datadir/blobs.h"
#include "net/conn.h"
#include "daemon/log.h"
#include "daemon/mscd.h"

#define MAX_REQUESTS 16

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static mscd_server srv;
/* In memory when there is /dev/shm: the store syncs every change to disk. */
static char data_dir[64];

static int remove_entry(const char *path, const struct stat *st, int flag,
                        struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static void remove_data_dir(void)
{
    nftw(data_dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

static void fail(const char *what, const msc_err *err)
{
    fprintf(stderr, "fuzz_handlers: %s: %s\n", what, err->msg);
    exit(1);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    char self[PATH_MAX], mscd[PATH_MAX + 8];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0)
        abort();
    self[n] = '\0';
    snprintf(mscd, sizeof mscd, "%s/../mscd", dirname(self));
    if (access(mscd, X_OK)) {
        fprintf(stderr, "fuzz_handlers: %s missing (make builds it)\n", mscd);
        exit(1);
    }
    snprintf(data_dir, sizeof data_dir, "%s/fuzz_handlers.XXXXXX",
             access("/dev/shm", W_OK) ? "/tmp" : "/dev/shm");
    if (!mkdtemp(data_dir))
        abort();
    atexit(remove_data_dir);

    msc_err err = {0};
    mscd_config *cfg = &srv.cfg;
    mscd_config_default(cfg);
    snprintf(cfg->data_dir, sizeof cfg->data_dir, "%s", data_dir);
    cfg->workers = 1;
    cfg->max_vertices = 5000;
    cfg->max_shapes = 16;
    cfg->max_connections = 4;
    char db[PATH_MAX + 16];
    snprintf(db, sizeof db, "%s/mscd.db", data_dir);
    int lock_fd;
    if (blobs_init(data_dir, &lock_fd, &err))
        fail("data dir", &err);
    if (store_open(db, &srv.st, &err))
        fail("store", &err);
    if (cache_open(data_dir, &srv.ca, &err))
        fail("cache", &err);
    if (meshcheck_new(mscd, 1, 10000, &srv.mc, &err))
        fail("meshcheck", &err);
    if (conn_init(&srv, &err))
        fail("connections", &err);
    mscd_server_contexts(&srv);
    if (gc_start(&srv.gc_env, &srv.gc, &err))
        fail("collector", &err);
    scheduler_config sc = {.st = srv.st, .ca = srv.ca, .data_dir = data_dir,
                           .workers = 1, .max_vertices = cfg->max_vertices};
    if (scheduler_start(&sc, &srv.sch, &err))
        fail("scheduler", &err);
    scheduler_stop(srv.sch);
    srv.started_at = mscd_now();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int hello_done = 0;
    char owner[MSCD_OWNER_MAX] = "";
    for (int k = 0; k < MAX_REQUESTS && size >= 4; k++) {
        uint32_t len = (uint32_t)data[0] << 24 | (uint32_t)data[1] << 16 |
                       (uint32_t)data[2] << 8 | data[3];
        data += 4;
        size -= 4;
        if (len > size)
            len = (uint32_t)size; /* a cut frame: what arrived of it */
        Msc__Response *resp = malloc(sizeof *resp);
        msc__response__init(resp);
        size_t held = 0;
        int close_after = conn_answer(&srv, "fuzz", owner, sizeof owner, data, len,
                                      &hello_done, resp, &held);
        size_t n = msc__response__get_packed_size(resp);
        uint8_t *out = malloc(n ? n : 1);
        if (msc__response__pack(resp, out) != n)
            abort();
        free(out);
        msc__response__free_unpacked(resp, NULL);
        budget_release(&srv.answers, held);
        data += len;
        size -= len;
        if (close_after)
            break;
    }
    return 0;
}
