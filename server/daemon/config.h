/* mscd's settings: defaults, the `key = value` config file (--config) and
 * the command-line options, which share one set of names. */
#ifndef MSCD_CONFIG_H
#define MSCD_CONFIG_H

#include <limits.h>
#include <stdint.h>
#include <stdio.h>

#include "msc/error.h"

#define MSCD_DEFAULT_LISTEN "127.0.0.1:7341" /* MSC_DEFAULT_PORT: test_frame checks */
#define MSCD_DEFAULT_MAX_SHAPES 1000
#define MSCD_DEFAULT_MAX_CONNECTIONS 2048
#define MSCD_DEFAULT_IDLE_TIMEOUT_S 300
/* Nothing younger than this is collected: a mesh uploaded (or confirmed by
 * `missing`) for a submit that has not come yet, a job just finished and
 * not yet fetched. An hour covers uploading a large collection. */
#define MSCD_DEFAULT_GC_GRACE_S 3600
#define MSCD_DEFAULT_HELLO_TIMEOUT_S 10
#define MSCD_DEFAULT_FRAME_TIMEOUT_S 10
#define MSCD_DEFAULT_FRAME_MIN_RATE (256u * 1024u)     /* bytes/s */
#define MSCD_DEFAULT_FRAME_MEMORY (1024ull << 20)      /* bytes */
#define MSCD_DEFAULT_ANSWER_MEMORY (512ull << 20)      /* bytes */
/* How long an answer waits for room under --answer-memory before it is
 * refused as busy (LIMIT_EXCEEDED): enough for the answers ahead of it to
 * go to clients that read them. */
#define MSCD_ANSWER_WAIT_S 10
/* Frames before the hello: an unauthenticated peer gets no more (fixed,
 * announced in the hello). */
#define MSCD_PRE_HELLO_MAX_FRAME 65536u
/* The longest a status request may be held (StatusRequest.wait_ms, a long
 * poll), and how often the job is looked at meanwhile: the store is where
 * a change shows, whichever daemon of a cluster made it. */
#define MSCD_MAX_STATUS_WAIT_MS 5000u
#define MSCD_STATUS_POLL_MS 20
/* A cluster worker's hold on a task: renewed every third of it, so a
 * worker killed mid-task holds it up at most this long. */
#define MSCD_DEFAULT_LEASE_S 30

typedef struct mscd_config {
    char listen[256];          /* HOST:PORT */
    char data_dir[PATH_MAX];   /* required */
    char token_file[PATH_MAX]; /* "" : no token */
    char ready_file[PATH_MAX]; /* "" : none */
    int workers;               /* 0: one per core */
    uint32_t max_frame;        /* bytes per frame */
    int max_vertices;          /* per mesh */
    int max_shapes;            /* per job */
    int vertex_basis;          /* eigenfunctions per shape, vertex maps;
                                  0: by its size (msc_vmap_basis) */
    int max_connections;
    int idle_timeout_s;        /* silence allowed between frames */
    int hello_timeout_s;       /* from accept to the hello, whole */
    int frame_timeout_s;       /* a frame of n bytes must be whole within */
    uint32_t frame_min_rate;   /*   frame_timeout_s + n / frame_min_rate s */
    uint64_t frame_memory;     /* bytes all frames in memory may hold */
    uint64_t answer_memory;    /* bytes all answers being built and sent
                                  may hold */
    int keep_days;             /* 0: finished jobs are kept until deleted */
    long long max_store_bytes; /* 0: no limit */
    int gc_grace_s;
    /* "" : SQLite in data_dir; else a libpq connection string or URI, the
     * database several daemons share (data_dir then shared too). */
    char database[1024];
    int lease_s;               /* cluster: task lease */
    char worker_name[96];      /* cluster: "" : HOST:PID */
} mscd_config;

void mscd_config_default(mscd_config *c);

/* Sets one option by its name without the dashes ("max-frame"). The message
 * names the option and its allowed values. */
int mscd_config_set(mscd_config *c, const char *key, const char *value,
                    msc_err *err);

/* The options part of --help; a config file with every option, commented
 * out at its default (mscd --print-config, deploy/mscd.conf.example); the
 * options as a Markdown table (mscd --print-config markdown, in
 * docs/operations.md). */
void mscd_config_print_help(FILE *f);
void mscd_config_print_file(FILE *f);
void mscd_config_print_markdown(FILE *f);

/* Reads `key = value` lines; '#' starts a comment, blank lines are skipped.
 * The message names the file and line. */
int mscd_config_load(mscd_config *c, const char *path, msc_err *err);

#endif
