/* mscd: the msc daemon. Parses options, opens the data directory, starts
 * the scheduler and serves connections until SIGTERM or SIGINT, then stops
 * in order: no new connections, the running job checkpointed (back to
 * QUEUED), connections closed, database closed, exit 0. */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <malloc.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "net/auth.h"
#include "msc/blas_single_thread.h"
#include "datadir/blobs.h"
#include "datadir/check.h"
#include "net/conn.h"
#include "net/listener.h"
#include "daemon/log.h"
#include "daemon/mscd.h"
#include "msc/parallel.h"

#define MESHCHECK_TIMEOUT_MS 10000
#define SHUTDOWN_WAIT_S 20
/* Allocations from this size on get mappings of their own (mallopt). */
#define MMAP_FROM (256 * 1024)

static const char USAGE_HEAD[] =
    "usage: mscd --data-dir DIR [options]\n"
    "\n"
    "The msc daemon: takes collections of meshes over TCP (proto/README.md),\n"
    "computes their multiple shape correspondence, keeps results and a\n"
    "profile cache in DIR. Clients: msc-client.\n"
    "\n";

/* after the options of the table (config.c) */
static const char USAGE_TAIL[] =
    "  --config F             read `key = value` lines with the option names\n"
    "                         above (without dashes); the command line wins\n"
    "  --print-config         print a config file with every option at its\n"
    "                         default (as deploy/mscd.conf.example), and exit\n"
    "  --print-options        print the options as a Markdown table, and exit\n"
    "  --help                 this text\n"
    "  --version              print 'mscd VERSION' and exit\n"
    "\n"
    "  mscd --check --data-dir DIR [--database CONNINFO] [--vertex-basis K|auto]\n"
    "       [--repair]\n"
    "                         verify a stopped daemon's DIR: every mesh,\n"
    "                         profile, result and vertex map against its\n"
    "                         digest and the database; one line per problem;\n"
    "                         exit 1 if any, 0 if none. --repair drops what is\n"
    "                         damaged: meshes are uploaded again by the next\n"
    "                         submit, profiles and vertex maps recomputed,\n"
    "                         jobs with a damaged result queued again.\n"
    "\n"
    "Signals: SIGTERM or SIGINT stop accepting, put the running job back in\n"
    "the queue (it resumes from its cached profiles at the next start) and\n"
    "exit 0. After a crash or kill -9, queued and running jobs resume at the\n"
    "next start. Logs: one line per event on stderr: UTC time, the job id (or\n"
    "'-'), what happened.\n"
    "Exit status: 0 after a clean stop, 1 on a runtime failure, 2 on a usage\n"
    "or configuration error (also --check on a directory a daemon holds).\n";

static int wake_pipe[2] = {-1, -1};

static void on_signal(int sig)
{
    (void)sig;
    int saved = errno;
    if (write(wake_pipe[1], "x", 1) < 0) {
        /* the pipe is full: a stop is already pending */
    }
    errno = saved;
}

/* Option name without dashes, and its value (from "--k v" or "--k=v").
 * Returns the number of argv entries used, 0 on a bad option. */
static int option_at(int argc, char **argv, int i, char *key, size_t kn,
                     const char **value)
{
    const char *a = argv[i];
    if (strncmp(a, "--", 2) || !a[2])
        return 0;
    const char *eq = strchr(a, '=');
    size_t n = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
    if (n >= kn)
        return 0;
    memcpy(key, a + 2, n);
    key[n] = 0;
    if (eq) {
        *value = eq + 1;
        return 1;
    }
    if (i + 1 >= argc)
        return 0;
    *value = argv[i + 1];
    return 2;
}

/* Removes the options that take no value (--check, --repair) from argv,
 * setting their flags; returns the new argc. */
static int take_flags(int argc, char **argv, int *check, int *repair)
{
    int k = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--check"))
            *check = 1;
        else if (!strcmp(argv[i], "--repair"))
            *repair = 1;
        else
            argv[k++] = argv[i];
    }
    argv[k] = NULL;
    return k;
}

/* The config file first, then every other option over it. Returns 0, 1 for
 * --help, 2 for --version, 3 for --print-config, 4 for --print-options, -1
 * on an error (printed). */
static int parse_args(int argc, char **argv, mscd_config *cfg)
{
    mscd_config_default(cfg);
    msc_err err;
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 1; i < argc;) {
            char key[64];
            const char *value = NULL;
            if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h"))
                return 1;
            if (!strcmp(argv[i], "--version"))
                return 2;
            if (!strcmp(argv[i], "--print-config"))
                return 3;
            if (!strcmp(argv[i], "--print-options"))
                return 4;
            int used = option_at(argc, argv, i, key, sizeof key, &value);
            if (!used) {
                fprintf(stderr, "mscd: bad argument '%s' (options take a "
                        "value: --name VALUE); mscd --help lists them\n",
                        argv[i]);
                return -1;
            }
            int is_config = !strcmp(key, "config");
            int rc = MSC_OK;
            if (pass == 0 && is_config)
                rc = mscd_config_load(cfg, value, &err);
            else if (pass == 1 && !is_config)
                rc = mscd_config_set(cfg, key, value, &err);
            if (rc) {
                fprintf(stderr, "mscd: %s\n", err.msg);
                return -1;
            }
            i += used;
        }
    }
    if (!cfg->data_dir[0]) {
        fprintf(stderr, "mscd: --data-dir DIR is required (where jobs, "
                "meshes and the profile cache are kept)\n");
        return -1;
    }
    if (!cfg->workers)
        cfg->workers = msc_ncpus();
    return 0;
}

/* Atomically, so a test or supervisor polling for it never reads half an
 * address. */
static int write_ready_file(const char *path, const char *bound, msc_err *err)
{
    char line[320];
    int n = snprintf(line, sizeof line, "%s\n", bound);
    int rc = blobs_replace(path, NULL, line, (size_t)n, err);
    if (rc)
        msc_err_prefix(err, "ready file");
    return rc;
}

static int install_signals(msc_err *err)
{
    if (pipe2(wake_pipe, O_CLOEXEC | O_NONBLOCK))
        return msc_fail(err, MSC_EINTERNAL, "pipe: %s", strerror(errno));
    struct sigaction sa = {.sa_handler = on_signal};
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    return MSC_OK;
}

/* After each job: results grow the store, and the budget may be spent; a
 * done job's shapes may soon want per-vertex maps. */
static void job_ended(void *ctx, const char *job)
{
    mscd_server *srv = ctx;
    gc_wake(srv->gc);
    spectra_warmer_add(srv->warm, job);
}

/* Opens everything under the data directory and starts the scheduler. A
 * data directory is one daemon's (locked), unless the database is shared
 * (--database): then the cluster's daemons share the directory too. */
static int open_server(mscd_server *srv, msc_err *err)
{
    const mscd_config *cfg = &srv->cfg;
    char db[PATH_MAX + 16];
    int lock_fd; /* held until exit */
    int rc;
    if (cfg->database[0]) {
        rc = blobs_init_shared(cfg->data_dir, err);
        if (!rc)
            rc = store_open_pg(cfg->database, &srv->st, err);
    } else {
        rc = blobs_init(cfg->data_dir, &lock_fd, err);
        snprintf(db, sizeof db, "%s/mscd.db", cfg->data_dir);
        if (!rc && (rc = store_open(db, &srv->st, err)))
            msc_err_prefix(err, "database %s", db);
    }
    store_job *requeued = NULL;
    int n = 0;
    if (!rc)
        rc = store_requeue_interrupted(srv->st, &requeued, &n, err);
    for (int i = 0; i < n; i++)
        mscd_log(requeued[i].id, "interrupted in stage %d (%d/%d) by an "
                 "unclean stop; queued again, it resumes from its cached "
                 "profiles", requeued[i].stage, requeued[i].done,
                 requeued[i].total);
    free(requeued);
    if (!rc)
        rc = cache_open(cfg->data_dir, &srv->ca, err);
    if (!rc)
        rc = meshcheck_new("/proc/self/exe", msc_ncpus(), MESHCHECK_TIMEOUT_MS,
                           &srv->mc, err);
    if (!rc)
        rc = conn_init(srv, err);
    mscd_server_contexts(srv);
    if (!rc)
        rc = gc_start(&srv->gc_env, &srv->gc, err);
    if (!rc)
        rc = spectra_warmer_start(&srv->vmaps, srv->st, &srv->warm, err);
    scheduler_config sc = {.st = srv->st, .ca = srv->ca,
                           .data_dir = cfg->data_dir, .workers = cfg->workers,
                           .max_vertices = cfg->max_vertices,
                           .lease_s = cfg->lease_s,
                           .worker_name = cfg->worker_name,
                           .job_ended = job_ended, .job_ended_ctx = srv};
    if (!rc)
        rc = scheduler_start(&sc, &srv->sch, err);
    if (!rc)
        spectra_warmer_defer_to(srv->warm, srv->sch);
    return rc;
}

static void stop_server(mscd_server *srv)
{
    atomic_store(&srv->stopping, 1);
    scheduler_stop(srv->sch);
    int left = conn_close_all(srv, SHUTDOWN_WAIT_S);
    if (left) {
        /* Their threads still use the store and the scheduler: leave them.
         * SQLite's WAL makes an exit without close as safe as a crash. */
        mscd_log(NULL, "%d connection(s) still busy after %d s; exiting "
                 "anyway", left, SHUTDOWN_WAIT_S);
        return;
    }
    spectra_warmer_free(srv->warm); /* it asks the (stopped) scheduler */
    scheduler_free(srv->sch);
    gc_free(srv->gc);
    conn_fini(srv);
    store_close(srv->st);
    cache_close(srv->ca);
    meshcheck_free(srv->mc);
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "--check-mesh"))
        return meshcheck_child_main(argc, argv);

    /* Large answers and frames in their own mappings, given back to the
     * system when freed: with the threshold left to adapt, a burst of them
     * stays resident after the connections are gone. */
    mallopt(M_MMAP_THRESHOLD, MMAP_FROM);
    static mscd_server srv; /* large (paths); static keeps it off the stack */
    int check = 0, repair = 0;
    argc = take_flags(argc, argv, &check, &repair);
    if (repair && !check) {
        fprintf(stderr, "mscd: --repair goes with --check (mscd --check "
                "--repair --data-dir DIR)\n");
        return 2;
    }
    int pr = parse_args(argc, argv, &srv.cfg);
    if (!pr && check)
        return check_main(srv.cfg.data_dir, srv.cfg.database,
                          srv.cfg.vertex_basis, repair);
    if (pr == 2)
        printf("mscd %s\n", MSCD_VERSION);
    if (pr == 1) {
        fputs(USAGE_HEAD, stdout);
        mscd_config_print_help(stdout);
        fputs(USAGE_TAIL, stdout);
    }
    if (pr == 3)
        mscd_config_print_file(stdout);
    if (pr == 4)
        mscd_config_print_markdown(stdout);
    if (pr)
        return pr > 0 ? 0 : 2;
    mscd_config *cfg = &srv.cfg;
    msc_err err = {0};
    msc_blas_single_thread(); /* mscd's workers are the parallelism */
    if (cfg->token_file[0] &&
        auth_load(cfg->token_file, &srv.tokens, &err)) {
        fprintf(stderr, "mscd: %s\n", err.msg);
        return 2;
    }
    int lfd;
    char bound[300];
    int rc = listener_open(cfg->listen, srv.tokens != NULL, &lfd, bound,
                           sizeof bound, &err);
    if (rc) {
        fprintf(stderr, "mscd: %s\n", err.msg);
        return rc == MSC_EINPUT ? 2 : 1;
    }
    if ((rc = install_signals(&err)) || (rc = open_server(&srv, &err))) {
        fprintf(stderr, "mscd: %s\n", err.msg);
        return 1;
    }
    srv.started_at = mscd_now();
    if (cfg->ready_file[0] && write_ready_file(cfg->ready_file, bound, &err)) {
        fprintf(stderr, "mscd: %s\n", err.msg);
        stop_server(&srv);
        return 1;
    }
    char access[64];
    if (srv.tokens)
        snprintf(access, sizeof access, "token required (%d names)",
                 auth_count(srv.tokens));
    else
        snprintf(access, sizeof access, "no token (everybody is %s)",
                 AUTH_DEFAULT_NAME);
    mscd_log(NULL, "mscd %s listening on %s; data %s; %d workers; %s; max %u-byte frames, %d vertices, %d shapes, %d connections, "
             "%d s idle, %d s to hello, frames within %d s + n / %u B/s, "
             "%llu bytes of frames in memory", MSCD_VERSION, bound,
             cfg->data_dir, cfg->workers,
             access, cfg->max_frame,
             cfg->max_vertices, cfg->max_shapes, cfg->max_connections,
             cfg->idle_timeout_s, cfg->hello_timeout_s, cfg->frame_timeout_s,
             cfg->frame_min_rate, (unsigned long long)cfg->frame_memory);

    listener_run(&srv, lfd, wake_pipe[0]);

    mscd_log(NULL, "stopping: no new connections");
    close(lfd);
    if (cfg->ready_file[0])
        unlink(cfg->ready_file);
    stop_server(&srv);
    auth_free(srv.tokens);
    mscd_log(NULL, "stopped");
    return 0;
}
