/* msc-client: the command line over the client library, for lab pipelines.
 * Job ids and results go to stdout, everything else (progress, errors) to
 * stderr; exit codes say what kind of failure happened (see usage()).
 * submit checks its parameters against the library's own limits
 * (msc/profile.h, msc/pipeline.h: constants only, nothing of core is
 * called) so a bad one is refused before anything is uploaded. */
#include "msc_client.h"

#include "file_read.h"
#include "file_output.h"
#include "frame.h"
#include "msc/pipeline.h"
#include "sha256.h"
#include "text_rules.h"
#include "version.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <libgen.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define CLIENT_NAME "msc-client " MSC_VERSION
/* The text of a number macro, so help texts quote the limits themselves. */
#define TEXT_OF(x) #x
#define NUMBER_TEXT(x) TEXT_OF(x)

enum exit_code {
    EXIT_OK = 0,
    EXIT_FAILED = 1,  /* job failed or cancelled, or the server refused */
    EXIT_USAGE = 2,   /* bad command line */
    EXIT_CONNECT = 3, /* cannot connect, refused at hello, protocol error */
    EXIT_INPUT = 4,   /* a mesh file is unreadable or refused by the server */
    EXIT_INTERRUPTED = 130 /* Ctrl-C while waiting: the job runs on (128 + SIGINT) */
};

typedef struct globals {
    const char *server;     /* HOST:PORT */
    const char *token_file; /* NULL: no token */
} globals;

typedef struct command {
    const char *name;
    int (*run)(const globals *g, int argc, char **argv);
    const char *synopsis;
    const char *help;
} command;

static const command *find_command(const char *name);

static void usage(FILE *f)
{
    fprintf(f,
        "usage: msc-client [--server HOST:PORT] [--token-file F] COMMAND ...\n"
        "\n"
        "Submits mesh collections to mscd and fetches their correspondences.\n"
        "\n"
        "commands:\n"
        "  submit [options] MESH...   upload what the server lacks, start a job,\n"
        "                             print its id\n"
        "  status JOB                 state, progress, parameters of a job\n"
        "  wait JOB                   show progress until the job ends\n"
        "  fetch JOB [--format FORMAT] [--pair K,L] [-o FILE|DIR]\n"
        "                             write the result of a finished job, a\n"
        "                             per-vertex map, coloured or\n"
        "                             registered PLYs\n"
        "  transfer JOB --from K --to L --values FILE\n"
        "                             carry per-vertex values from K to L\n"
        "  view JOB -o view.html      a page showing the maps in colour\n"
        "  list                       the newest jobs\n"
        "  cancel JOB                 stop a queued or running job\n"
        "  delete JOB                 remove a finished job, its result and maps\n"
        "  ping                       check that the server answers\n"
        "  stats                      server counters\n"
        "'msc-client COMMAND --help' describes a command and its options.\n"
        "\n"
        "options:\n"
        "  --server HOST:PORT  the daemon (default: $MSC_SERVER, else %s)\n"
        "  --token-file F      file holding the server's token (default:\n"
        "                      $MSC_TOKEN_FILE, else no token)\n"
        "  --help              this text\n"
        "  --version           print 'msc-client VERSION'\n"
        "\n"
        "exit codes:\n"
        "  0  success\n"
        "  1  the job failed or was cancelled, the server refused the request,\n"
        "     or the output could not be written\n"
        "  2  usage error (bad command line, unreadable token file)\n"
        "  3  cannot connect, refused at hello (token, protocol version, the\n"
        "     server's connection limit), or a protocol error\n"
        "  4  a mesh file is unreadable, or the server refused it (invalid, or\n"
        "     over a limit such as --max-vertices); for transfer, the values\n"
        "     file is unreadable or has the wrong number of lines\n"
        "  130  interrupted (Ctrl-C) while waiting for a job, which keeps running\n",
        MSC_CLIENT_DEFAULT_SERVER);
}

static int usage_error(const char *cmd, const char *fmt, const char *arg)
{
    fprintf(stderr, "msc-client%s%s: ", cmd ? " " : "", cmd ? cmd : "");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\nTry 'msc-client %s%s--help'.\n", cmd ? cmd : "", cmd ? " " : "");
    return EXIT_USAGE;
}

static int exit_code(const msc_client_err *e)
{
    switch (e->status) {
    case MSC_CLIENT_OK:
        return EXIT_OK;
    case MSC_CLIENT_ECONNECT:
    case MSC_CLIENT_EPROTO:
        return EXIT_CONNECT;
    case MSC_CLIENT_EINPUT:
        return EXIT_INPUT;
    case MSC_CLIENT_ESERVER:
        if (e->server_code == MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED ||
            e->server_code == MSC__ERROR_CODE__ERROR_CODE_UNSUPPORTED_VERSION)
            return EXIT_CONNECT;
        return EXIT_FAILED;
    default:
        return EXIT_FAILED;
    }
}

static int report(const msc_client_err *e)
{
    fprintf(stderr, "msc-client: %s\n", e->msg);
    return exit_code(e);
}

/* ---- options ---- */

/* After getopt_long returned '?' (unknown option) or ':' (missing value). */
static int option_error(const char *cmd, int opt, char **argv)
{
    char shortopt[3] = {'-', (char)optopt, '\0'};
    const char *last = argv[optind - 1];
    /* optopt holds a long option's val too, so look at the word first. */
    const char *bad = strncmp(last, "--", 2) == 0 || !optopt ? last : shortopt;
    return usage_error(cmd, opt == ':' ? "option '%s' needs a value" : "unknown option '%s'",
                       bad);
}

/* Parses the options of command cmd from argv (argv[0] is the command).
 * longopts must end with {"help", ...,'h'} and a zero entry; handle is
 * called for every other option. Returns -1 to go on, else an exit code. */
typedef int (*option_fn)(void *ctx, int opt, const char *arg);

static int parse_options(const command *cmd, int argc, char **argv,
                         const char *shortopts, const struct option *longopts,
                         option_fn handle, void *ctx)
{
    opterr = 0;
    optind = 0; /* glibc: start over on a new argv */
    int opt;
    while ((opt = getopt_long(argc, argv, shortopts, longopts, NULL)) != -1) {
        if (opt == 'h') {
            printf("usage: msc-client [--server HOST:PORT] [--token-file F] %s\n\n%s",
                   cmd->synopsis, cmd->help);
            return EXIT_OK;
        }
        if (opt == '?' || opt == ':')
            return option_error(cmd->name, opt, argv);
        int rc = handle(ctx, opt, optarg);
        if (rc >= 0)
            return rc;
    }
    return -1;
}

static int no_options(void *ctx, int opt, const char *arg)
{
    (void)ctx, (void)opt, (void)arg;
    return EXIT_USAGE;
}

static const struct option help_only[] = {{"help", no_argument, NULL, 'h'}, {0}};

/* parse_options, then exactly one operand, a job id (*job). */
static int parse_job_arg(const command *cmd, int argc, char **argv, const char *shortopts,
                         const struct option *longopts, option_fn handle, void *ctx,
                         const char **job)
{
    int rc = parse_options(cmd, argc, argv, shortopts, longopts, handle, ctx);
    if (rc >= 0)
        return rc;
    if (argc - optind != 1)
        return usage_error(cmd->name, "%s", "expects exactly one JOB");
    *job = argv[optind];
    if (!msc_job_id_ok(*job))
        return usage_error(cmd->name, "'%s' is not a job id", *job);
    return -1;
}

static int parse_no_args(const command *cmd, int argc, char **argv)
{
    int rc = parse_options(cmd, argc, argv, ":h", help_only, no_options, NULL);
    if (rc >= 0)
        return rc;
    if (optind != argc)
        return usage_error(cmd->name, "unexpected argument '%s'", argv[optind]);
    return -1;
}

static int parse_u32(const char *s, uint32_t *out)
{
    if (!*s || strspn(s, "0123456789") != strlen(s) || strlen(s) > 10)
        return -1;
    unsigned long long v = strtoull(s, NULL, 10);
    if (v > UINT32_MAX)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

/* "dp" -> DP through the schema's own names, so the CLI accepts exactly
 * the values the protocol has. */
static int parse_enum(const ProtobufCEnumDescriptor *desc, const char *s, int *out)
{
    return msc_client_enum_value(desc, s, out);
}

/* ---- connecting ---- */

/* The longest token mscd takes (its MSCD_TOKEN_MAX), and how much trailing
 * whitespace a token file may have past it, as mscd reads it. */
#define TOKEN_MAX 4096
#define TOKEN_TRAILING_MAX 64
#define TOKEN_BUF (TOKEN_MAX + TOKEN_TRAILING_MAX + 2)

/* The token file's contents without trailing whitespace; token holds
 * TOKEN_BUF bytes. */
static int read_token(const char *path, char *token)
{
    uint8_t *buf;
    size_t n;
    /* streams too (a <(...) of a secret store); at most TOKEN_BUF - 2
     * bytes, so /dev/zero or a mesh given by mistake is not read whole */
    msc_read_status st = msc_read_file(path, TOKEN_BUF - 2, MSC_READ_STREAMS, &buf, &n);
    if (st == MSC_READ_OPEN) {
        fprintf(stderr, "msc-client: token file %s: %s\n", path, strerror(errno));
        return EXIT_USAGE;
    }
    int bad = st != MSC_READ_OK;
    if (bad)
        n = 0;
    else
        memcpy(token, buf, n);
    free(buf);
    while (n > 0 && strchr(" \t\r\n", token[n - 1]))
        n--;
    token[n] = '\0';
    if (bad || n > TOKEN_MAX) {
        fprintf(stderr, "msc-client: token file %s: unreadable, or the token is over %d "
                "bytes\n", path, TOKEN_MAX);
        return EXIT_USAGE;
    }
    /* mscd's tokens never hold whitespace (its file's lines are NAME TOKEN),
     * so such a file is mscd's or a copy of one of its lines. */
    if (strpbrk(token, " \t\r\n")) {
        fprintf(stderr, "msc-client: token file %s: holds more than one word; a client's "
                "token file holds its token alone (from a line NAME TOKEN of mscd's "
                "token file, only the TOKEN)\n", path);
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

/* Connects to server and says hello with token (may be NULL), printing
 * nothing; hello (may be NULL) gets the server's answer. */
static int connect_hello(const char *server, const char *token, msc_client **c,
                         Msc__HelloResponse **hello, msc_client_err *err)
{
    int rc = msc_client_connect(server, MSC_CLIENT_CONNECT_TIMEOUT_MS, c, err);
    if (!rc && (rc = msc_client_hello(*c, token, CLIENT_NAME, hello, err))) {
        msc_client_close(*c);
        *c = NULL;
    }
    return rc;
}

/* Connects and says hello; hello (may be NULL) gets the server's answer. */
static int open_client(const globals *g, msc_client **c, Msc__HelloResponse **hello)
{
    char token[TOKEN_BUF];
    if (g->token_file) {
        int rc = read_token(g->token_file, token);
        if (rc)
            return rc;
    }
    msc_client_err err;
    *c = NULL;
    if (connect_hello(g->server, g->token_file ? token : NULL, c, hello, &err)) {
        if (err.status == MSC_CLIENT_EINPUT)
            return usage_error(NULL, "%s", err.msg);
        if (err.status != MSC_CLIENT_ESERVER)
            return report(&err);
        fprintf(stderr, "msc-client: %s%s\n", err.msg,
                err.server_code == MSC__ERROR_CODE__ERROR_CODE_UNAUTHENTICATED
                    ? " (check --token-file or MSC_TOKEN_FILE)" : "");
        /* Any refusal at hello (token, version, a full server) is one of
         * connecting: a pipeline retries those, not the job. */
        return EXIT_CONNECT;
    }
    return EXIT_OK;
}

/* ---- progress ---- */

typedef struct progress {
    int tty;
    int shown; /* something was printed; on a tty, the line is open */
    int state, stage;
    uint32_t done, total;
    int tenth;            /* not a tty: the tenths of the stage last said */
    double stage_at;      /* when this stage was first seen, and ... */
    uint32_t stage_done;  /* ... how far it was then: the rate for the estimate */
} progress;

/* "running graph 3/5", "queued", "done" */
static void describe(const Msc__JobStatus *st, char *out, size_t len)
{
    char state[32], stage[32];
    msc_client_enum_name(&msc__job_state__descriptor, st->state, NULL, state, sizeof state);
    if (st->state == MSC__JOB_STATE__JOB_STATE_RUNNING && st->has_stage &&
        st->stage != MSC__STAGE__STAGE_NONE) {
        msc_client_enum_name(&msc__stage__descriptor, st->stage, "STAGE_", stage, sizeof stage);
        if (st->has_total && st->total > 0)
            snprintf(out, len, "%s %s %u/%u", state, stage, st->done, st->total);
        else
            snprintf(out, len, "%s %s", state, stage);
    } else {
        snprintf(out, len, "%s", state);
    }
}

/* A stage in words, long (for a log) or short (for a terminal's line). */
static const char *stage_words(int stage, int brief)
{
    switch (stage) {
    case MSC__STAGE__STAGE_PROFILE:
        return brief ? "1/3 profiles" : "stage 1 of 3, shape profiles (geodesics, samples)";
    case MSC__STAGE__STAGE_GRAPH:
        return brief ? "2/3 candidates" : "stage 2 of 3, candidate maps of each pair";
    case MSC__STAGE__STAGE_PATH:
        /* a step: one pair at one orientation weight (refined tries two) */
        return brief ? "3/3 matching" : "stage 3 of 3, matching and synchronization";
    }
    return NULL;
}

/* "running: stage 2 of 3, candidate maps of each pair: 15/45 steps, 33%"
 * (brief: "2/3 candidates 15/45 33%") and, given eta >= 0, ", about 12 s
 * left"; "queued", "done". */
static void describe_progress(const Msc__JobStatus *st, int brief, double eta,
                              char *out, size_t len)
{
    char state[32];
    const char *words = st->has_stage ? stage_words((int)st->stage, brief) : NULL;
    msc_client_enum_name(&msc__job_state__descriptor, st->state, NULL, state, sizeof state);
    if (st->state != MSC__JOB_STATE__JOB_STATE_RUNNING || !words) {
        snprintf(out, len, "%s", state);
        return;
    }
    if (!st->has_total || st->total == 0) {
        if (brief)
            snprintf(out, len, "%s", words);
        else
            snprintf(out, len, "%s: %s", state, words);
        return;
    }
    uint32_t done = st->done < st->total ? st->done : st->total;
    unsigned pct = (unsigned)((uint64_t)done * 100 / st->total);
    int n = brief ? snprintf(out, len, "%s %u/%u %u%%", words, done, st->total, pct)
                  : snprintf(out, len, "%s: %s: %u/%u steps, %u%%", state, words, done,
                             st->total, pct);
    if (eta >= 0 && n > 0 && (size_t)n < len)
        snprintf(out + n, len - (size_t)n, eta < 90 ? ", about %.0f s left"
                                                     : ", about %.0f min left",
                 eta < 90 ? ceil(eta) : ceil(eta / 60));
}

/* On a terminal one line, redrawn: a bar, the stage in words, a percentage
 * and, once a stage has moved for a second, an estimate of its time left.
 * Otherwise a plain line when the state or stage changes and at each tenth
 * of a stage, so a log stays short. */
static void show_progress(void *ctx, const Msc__JobStatus *st)
{
    progress *p = ctx;
    int stage = st->has_stage ? (int)st->stage : 0;
    uint32_t done = st->has_done ? st->done : 0, total = st->has_total ? st->total : 0;
    if (p->shown && p->state == (int)st->state && p->stage == stage &&
        p->done == done && p->total == total)
        return;
    /* a stage's count may start over (stage 3 counts once per orientation
     * weight): the estimate starts over with it */
    int moved = !p->shown || p->state != (int)st->state || p->stage != stage ||
                done < p->done;
    double now = msc_client_mono_s();
    if (moved) {
        p->stage_at = now;
        p->stage_done = done;
    }
    int tenth = total ? (int)((uint64_t)(done < total ? done : total) * 10 / total) : 0;
    int say = moved || tenth > p->tenth;
    p->state = (int)st->state;
    p->stage = stage;
    p->done = done;
    p->total = total;
    p->shown = 1;
    p->tenth = tenth;
    double eta = -1, spent = now - p->stage_at;
    if (p->tty && done > p->stage_done && done < total && spent >= 1)
        eta = spent / (done - p->stage_done) * (total - done);
    char text[200];
    describe_progress(st, p->tty, eta, text, sizeof text);
    if (!p->tty) {
        if (say)
            fprintf(stderr, "job %s: %s\n", st->job_id, text);
        return;
    }
    /* short enough for 80 columns: the id is on stdout or the command line */
    enum { WIDTH = 20 };
    char bar[WIDTH + 1];
    uint32_t shown = done < total ? done : total;
    size_t filled = st->state == MSC__JOB_STATE__JOB_STATE_DONE ? WIDTH
                    : total ? (size_t)((uint64_t)shown * WIDTH / total) : 0;
    for (size_t i = 0; i < WIDTH; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[WIDTH] = '\0';
    fprintf(stderr, "\r\033[K[%s] %s", bar, text);
    fflush(stderr);
}

/* Set by SIGINT while a job is waited for. */
static volatile sig_atomic_t interrupted;

static void on_sigint(int sig)
{
    (void)sig;
    interrupted = 1;
}

/* From here on Ctrl-C ends the wait, not the process, so the job id can be
 * said. A shell starts background commands with SIGINT ignored, so that a
 * Ctrl-C meant for the foreground leaves them be; that is kept. */
static void catch_sigint(void)
{
    struct sigaction old, sa = {.sa_handler = on_sigint};
    sigemptyset(&sa.sa_mask);
    if (sigaction(SIGINT, NULL, &old) == 0 && old.sa_handler != SIG_IGN)
        sigaction(SIGINT, &sa, NULL);
}

/* What a wait needs to get a lost connection back and to show progress. */
typedef struct waiting {
    const char *server;
    const char *token; /* NULL: none */
    progress p;
} waiting;

static void wait_progress(void *ctx, const Msc__JobStatus *st)
{
    show_progress(&((waiting *)ctx)->p, st);
}

static void wait_note(void *ctx, const char *text)
{
    progress *p = &((waiting *)ctx)->p;
    if (p->tty && p->shown)
        fputc('\n', stderr);
    p->shown = 0; /* the progress line starts again */
    fprintf(stderr, "msc-client: %s\n", text);
}

static int wait_reconnect(void *ctx, msc_client **c, msc_client_err *err)
{
    waiting *w = ctx;
    return connect_hello(w->server, w->token, c, NULL, err);
}

/* Waits for job on *c (replaced if the daemon restarts meanwhile). */
static int wait_job(const globals *g, msc_client **c, const char *job)
{
    char token[TOKEN_BUF];
    if (g->token_file) {
        int rc = read_token(g->token_file, token);
        if (rc)
            return rc;
    }
    waiting w = {.server = g->server, .token = g->token_file ? token : NULL,
                 .p = {.tty = isatty(STDERR_FILENO)}};
    msc_client_wait_opts o = {.progress = wait_progress, .reconnect = wait_reconnect,
                              .note = wait_note, .stop = &interrupted, .ctx = &w};
    msc_client_err err;
    catch_sigint();
    int rc = msc_client_wait_job(c, job, &o, NULL, &err);
    if (w.p.tty && w.p.shown)
        fputc('\n', stderr);
    if (rc == MSC_CLIENT_ESTOPPED) {
        fprintf(stderr, "msc-client: job %s keeps running; cancel it with: msc-client "
                "cancel %s\n", job, job);
        return EXIT_INTERRUPTED;
    }
    return rc ? report(&err) : EXIT_OK;
}

/* ---- commands ---- */

typedef struct submit_opts {
    const char *name;
    Msc__Params params;
    int wait;
} submit_opts;

/* A whole-number parameter of submit: sets *has and *value, or -1 goes on
 * and anything else is the exit code of a usage error. */
static int count_option(const char *name, const char *arg, protobuf_c_boolean *has,
                        uint32_t *value)
{
    if (parse_u32(arg, value)) {
        char why[512];
        snprintf(why, sizeof why, "--%s: '%s' is not a whole number", name, arg);
        return usage_error("submit", "%s", why);
    }
    *has = 1;
    return -1;
}

static int submit_option(void *ctx, int opt, const char *arg)
{
    submit_opts *o = ctx;
    Msc__Params *p = &o->params;
    int v;
    switch (opt) {
    case 'n':
        o->name = arg;
        return -1;
    case 'w':
        o->wait = 1;
        return -1;
    case 'e':
        return count_option("extremities", arg, &p->has_extremities, &p->extremities);
    case 's':
        return count_option("samples", arg, &p->has_samples, &p->samples);
    case 'k':
        return count_option("keep", arg, &p->has_keep, &p->keep);
    case 'm':
        if (parse_enum(&msc__method__descriptor, arg, &v))
            return usage_error("submit",
                               "--method: '%s' is not sync, dp, sequential or exhaustive", arg);
        p->has_method = 1;
        p->method = (Msc__Method)v;
        return -1;
    case 'V':
        if (parse_enum(&msc__variant__descriptor, arg, &v))
            return usage_error("submit", "--variant: '%s' is not refined or paper", arg);
        p->has_variant = 1;
        p->variant = (Msc__Variant)v;
        return -1;
    case 'g':
        if (parse_enum(&msc__geodesic__descriptor, arg, &v))
            return usage_error("submit", "--geodesic: '%s' is not fmm or dijkstra", arg);
        p->has_geodesic = 1;
        p->geodesic = (Msc__Geodesic)v;
        return -1;
    default:
        return EXIT_USAGE;
    }
}

/* The ranges a submit's parameters must keep: this build's (msc/profile.h,
 * msc/pipeline.h) until a server announces its own in its hello. */
typedef struct submit_limits {
    uint32_t ext_min, ext_max, samples_min, samples_max, keep_min, keep_max;
    uint32_t ext_default, samples_default, keep_default; /* for unset ones */
    uint32_t exhaustive_max;      /* shapes of an exhaustive job */
    unsigned long long entries_max; /* pairs * N-hat */
    uint32_t shapes_max;          /* 0: no limit known */
} submit_limits;

static submit_limits builtin_limits(void)
{
    return (submit_limits){.ext_min = MSC_MIN_EXT, .ext_max = MSC_MAX_EXT,
                           .samples_min = MSC_MIN_EXT, .samples_max = MSC_MAX_SAMPLES,
                           .keep_min = MSC_MIN_KEEP, .keep_max = MSC_MAX_KEEP,
                           .ext_default = MSC_DEFAULT_EXTREMITIES,
                           .samples_default = MSC_DEFAULT_SAMPLES,
                           .keep_default = MSC_DEFAULT_KEEP,
                           .exhaustive_max = MSC_MAX_EXHAUSTIVE_SHAPES,
                           .entries_max = (unsigned long long)MSC_MAX_RESULT_ENTRIES};
}

static void take_range(const Msc__Range *r, uint32_t *min, uint32_t *max)
{
    if (r && r->has_min)
        *min = r->min;
    if (r && r->has_max)
        *max = r->max;
}

/* The server's limits, as its hello announced them; what it left unset
 * stays as this build has it. */
static submit_limits server_limits(const Msc__HelloResponse *h)
{
    submit_limits l = builtin_limits();
    take_range(h->extremities, &l.ext_min, &l.ext_max);
    take_range(h->samples, &l.samples_min, &l.samples_max);
    take_range(h->keep, &l.keep_min, &l.keep_max);
    if (h->has_max_exhaustive_shapes)
        l.exhaustive_max = h->max_exhaustive_shapes;
    if (h->has_max_result_entries)
        l.entries_max = h->max_result_entries;
    if (h->has_max_shapes)
        l.shapes_max = h->max_shapes;
    if (h->defaults && h->defaults->has_extremities)
        l.ext_default = h->defaults->extremities;
    if (h->defaults && h->defaults->has_samples)
        l.samples_default = h->defaults->samples;
    if (h->defaults && h->defaults->has_keep)
        l.keep_default = h->defaults->keep;
    return l;
}

/* The parameters of a submit of n MESH files against l, named as on the
 * command line (an unset one is taken at l's default, as the server will);
 * why is "" when they pass. */
static void check_params(const submit_limits *l, const Msc__Params *given, size_t n,
                         char *why, size_t len)
{
    Msc__Params eff = *given, *p = &eff;
    if (!p->has_extremities)
        p->extremities = l->ext_default;
    if (!p->has_samples)
        p->samples = l->samples_default;
    if (!p->has_keep)
        p->keep = l->keep_default;
    size_t pairs = n * (n - 1) / 2;
    uint32_t samples_min = p->extremities > l->samples_min ? p->extremities : l->samples_min;
    why[0] = '\0';
    if (l->shapes_max && n > l->shapes_max)
        snprintf(why, len, "%zu MESH files: this server takes at most %u shapes per job "
                 "(mscd --max-shapes)", n, l->shapes_max);
    else if (p->extremities < l->ext_min || p->extremities > l->ext_max)
        snprintf(why, len, "--extremities %u: must be %u..%u", p->extremities,
                 l->ext_min, l->ext_max);
    else if (p->samples < samples_min || p->samples > l->samples_max)
        snprintf(why, len, "--samples %u: must be %u..%u (at least the %u "
                 "extremities)", p->samples, samples_min, l->samples_max, p->extremities);
    else if (p->keep < l->keep_min || p->keep > l->keep_max)
        snprintf(why, len, "--keep %u: must be %u..%u", p->keep, l->keep_min,
                 l->keep_max);
    else if (p->has_method && p->method == MSC__METHOD__METHOD_SYNC &&
             p->has_variant && p->variant == MSC__VARIANT__VARIANT_PAPER)
        snprintf(why, len, "--method sync does not go with --variant paper (the "
                 "paper's methods are dp, sequential and exhaustive)");
    else if (p->has_method && p->method == MSC__METHOD__METHOD_EXHAUSTIVE &&
             n > l->exhaustive_max)
        snprintf(why, len, "--method exhaustive takes at most %u MESH files, not "
                 "%zu; use dp for larger collections", l->exhaustive_max, n);
    else if ((unsigned long long)pairs * p->samples > l->entries_max)
        snprintf(why, len, "%zu MESH files with --samples %u: the %zu pairwise maps "
                 "would exceed %llu entries; use fewer samples or split the collection",
                 n, p->samples, pairs, l->entries_max);
}

/* Every submit parameter, before anything is read or sent, against this
 * build's limits (the server's are checked once its hello is in, still
 * before any upload). paths: the n MESH files, whose base names become
 * the shapes' names. Returns -1 to go on, else the exit code of a usage
 * error. */
static int check_submit(const submit_opts *o, char **paths, size_t n)
{
    const Msc__Params *p = &o->params;
    char why[600] = "";
    submit_limits builtin = builtin_limits();
    struct stat st;
    for (size_t i = 0; !why[0] && i < n; i++)
        if (stat(paths[i], &st) == 0 && S_ISDIR(st.st_mode))
            snprintf(why, sizeof why, "%.250s is a directory; give the mesh files in it "
                     "(e.g. %.250s/*.ply)", paths[i], paths[i]);
    if (!why[0] && n < 2)
        snprintf(why, sizeof why, "expects at least 2 MESH files (a collection), not %zu", n);
    else if (!why[0])
        check_params(&builtin, p, n, why, sizeof why);
    if (!why[0] && o->name && !msc_name_ok(o->name))
        snprintf(why, sizeof why, "--name: must be 1..%d bytes of UTF-8 text without "
                 "control characters", MSC_NAME_MAX_BYTES);
    for (size_t i = 0; !why[0] && i < n; i++) {
        const char *slash = strrchr(paths[i], '/');
        if (!msc_name_ok(slash ? slash + 1 : paths[i]))
            snprintf(why, sizeof why, "%.300s: a file name names its shape, so it must be "
                     "1..%d bytes of UTF-8 text without control characters; rename the "
                     "file", paths[i], MSC_NAME_MAX_BYTES);
    }
    return why[0] ? usage_error("submit", "%s", why) : -1;
}

/* The collection and parameters against the server's own limits (from
 * its hello), before anything is uploaded. */
static int check_server_limits(const Msc__HelloResponse *h, const Msc__Params *p,
                               size_t n)
{
    submit_limits l = server_limits(h);
    char why[600];
    check_params(&l, p, n, why, sizeof why);
    return why[0] ? usage_error("submit", "%s", why) : -1;
}

/* Hashes every file before any network use, so an unreadable file fails
 * fast. digests: n * 32 bytes out. */
static int hash_files(char **paths, size_t n, uint8_t *digests)
{
    for (size_t i = 0; i < n; i++) {
        struct stat st;
        if (stat(paths[i], &st) == 0 && !S_ISREG(st.st_mode)) {
            fprintf(stderr, "msc-client: %s: not a regular file\n", paths[i]);
            return EXIT_INPUT;
        }
        if (msc_sha256_file(paths[i], digests + i * MSC_SHA256_LEN, NULL)) {
            fprintf(stderr, "msc-client: %s: %s\n", paths[i], strerror(errno));
            return EXIT_INPUT;
        }
    }
    return EXIT_OK;
}

/* Uploads file i unless an earlier file with the same digest was uploaded. */
static int upload_lacking(msc_client *c, char **paths, size_t n,
                          const uint8_t *digests, const unsigned char *lacking)
{
    for (size_t i = 0; i < n; i++) {
        const uint8_t *d = digests + i * MSC_SHA256_LEN;
        int seen = 0;
        for (size_t j = 0; j < i && !seen; j++)
            seen = lacking[j] && memcmp(d, digests + j * MSC_SHA256_LEN, MSC_SHA256_LEN) == 0;
        if (!lacking[i] || seen)
            continue;
        uint8_t sent[MSC_SHA256_LEN];
        Msc__PutMeshResponse *pr;
        msc_client_err err;
        if (msc_client_put_file(c, paths[i], sent, &pr, &err)) {
            int rc = report(&err);
            return msc_client_err_is_file(&err) ? EXIT_INPUT : rc;
        }
        fprintf(stderr, "msc-client: uploaded %s: %u vertices, %u triangles\n", paths[i],
                pr->vertices, pr->faces);
        msc__put_mesh_response__free_unpacked(pr, NULL);
        if (memcmp(sent, d, MSC_SHA256_LEN) != 0) {
            fprintf(stderr, "msc-client: %s: changed while being uploaded; run the "
                            "command again\n", paths[i]);
            return EXIT_INPUT;
        }
    }
    return EXIT_OK;
}

static int cmd_submit(const globals *g, int argc, char **argv)
{
    static const struct option longopts[] = {
        {"name", required_argument, NULL, 'n'},
        {"extremities", required_argument, NULL, 'e'},
        {"samples", required_argument, NULL, 's'},
        {"keep", required_argument, NULL, 'k'},
        {"method", required_argument, NULL, 'm'},
        {"variant", required_argument, NULL, 'V'},
        {"geodesic", required_argument, NULL, 'g'},
        {"wait", no_argument, NULL, 'w'},
        {"help", no_argument, NULL, 'h'},
        {0}};
    submit_opts o = {.params = MSC__PARAMS__INIT};
    int rc = parse_options(find_command("submit"), argc, argv, ":h", longopts,
                           submit_option, &o);
    if (rc >= 0)
        return rc;
    size_t n = (size_t)(argc - optind);
    char **paths = argv + optind;
    if ((rc = check_submit(&o, paths, n)) >= 0)
        return rc;
    uint8_t *digests = malloc(n * MSC_SHA256_LEN);
    unsigned char *lacking = calloc(n, 1);
    const char **names = malloc(n * sizeof *names);
    msc_client *c = NULL;
    Msc__HelloResponse *hello = NULL;
    char *job = NULL;
    msc_client_err err;
    if (!digests || !lacking || !names) {
        fprintf(stderr, "msc-client: out of memory\n");
        rc = EXIT_FAILED;
        goto out;
    }
    if ((rc = hash_files(paths, n, digests)) || (rc = open_client(g, &c, &hello)))
        goto out;
    if ((rc = check_server_limits(hello, &o.params, n)) >= 0)
        goto out;
    if (msc_client_missing(c, digests, n, lacking, &err)) {
        rc = report(&err);
        goto out;
    }
    if ((rc = upload_lacking(c, paths, n, digests, lacking)))
        goto out;
    for (size_t i = 0; i < n; i++) {
        const char *slash = strrchr(paths[i], '/');
        names[i] = slash ? slash + 1 : paths[i];
    }
    Msc__SubmitResponse *sr;
    if (msc_client_submit(c, digests, n, names, &o.params, o.name, &sr, &err)) {
        rc = report(&err);
        goto out;
    }
    for (size_t i = 0; i < sr->n_warnings; i++) {
        char why[512];
        msc_client_sanitize(sr->warnings[i], why, sizeof why);
        fprintf(stderr, "msc-client: warning: %s\n", why);
    }
    job = strdup(sr->job_id);
    msc__submit_response__free_unpacked(sr, NULL);
    if (!job) {
        fprintf(stderr, "msc-client: out of memory\n");
        rc = EXIT_FAILED;
        goto out;
    }
    printf("%s\n", job);
    fflush(stdout);
    rc = o.wait ? wait_job(g, &c, job) : EXIT_OK;
out:
    free(job);
    msc_client_close(c);
    if (hello)
        msc__hello_response__free_unpacked(hello, NULL);
    free(digests);
    free(lacking);
    free(names);
    return rc;
}

/* "2024-05-01 12:00:00" in UTC, written to buf and returned, or "-" (not
 * buf: a table's placeholder) for a missing or absurd time. */
static const char *format_time(int has, double t, char *buf, size_t len)
{
    if (!has || !isfinite(t) || t < 0 || t > 1e11)
        return "-";
    time_t s = (time_t)t;
    struct tm tm;
    gmtime_r(&s, &tm);
    strftime(buf, len, "%Y-%m-%d %H:%M:%S", &tm);
    return buf;
}

static void print_status(const Msc__JobStatus *st)
{
    char text[96], name[256], buf[32], method[32], geodesic[32], variant[32];
    printf("job        %s\n", st->job_id);
    if (st->name) {
        msc_client_sanitize(st->name, name, sizeof name);
        printf("name       %s\n", name);
    }
    describe(st, text, sizeof text);
    printf("state      %s\n", text);
    if (st->has_shapes)
        printf("shapes     %u\n", st->shapes);
    if (st->params)
        printf("params     extremities=%u samples=%u keep=%u method=%s geodesic=%s "
               "variant=%s\n",
               st->params->extremities, st->params->samples, st->params->keep,
               msc_client_enum_name(&msc__method__descriptor, st->params->method, NULL,
                                    method, sizeof method),
               msc_client_enum_name(&msc__geodesic__descriptor, st->params->geodesic,
                                    NULL, geodesic, sizeof geodesic),
               msc_client_enum_name(&msc__variant__descriptor, st->params->variant, NULL,
                                    variant, sizeof variant));
    /* A time that does not apply (not started yet, still running) is left
     * out rather than shown as a placeholder. */
    const struct {
        const char *label;
        int has;
        double t;
    } times[] = {
        {"submitted", st->has_submitted_at, st->submitted_at},
        {"started", st->has_started_at, st->started_at},
        {"finished", st->has_finished_at, st->finished_at},
    };
    for (size_t i = 0; i < sizeof times / sizeof times[0]; i++)
        if (format_time(times[i].has, times[i].t, buf, sizeof buf) == buf)
            printf("%-10s %s UTC\n", times[i].label, buf);
    if (st->has_profiles_hit || st->has_profiles_computed)
        printf("profiles   %u from cache, %u computed\n", st->profiles_hit,
               st->profiles_computed);
    if (st->error) {
        char why[512];
        msc_client_sanitize(st->error, why, sizeof why);
        printf("error      %s\n", why);
    }
    char code[40];
    if (st->has_error_code &&
        msc_client_enum_name(&msc__job_error__descriptor, st->error_code, NULL, code,
                             sizeof code))
        printf("error_code %s\nretryable  %s\n", code,
               st->has_retryable && st->retryable ? "yes" : "no");
}

/* status, wait and cancel: one JOB, a connection, then act. */
static int job_command(const globals *g, int argc, char **argv, const char *name)
{
    const char *job;
    int rc = parse_job_arg(find_command(name), argc, argv, ":h", help_only, no_options,
                           NULL, &job);
    if (rc >= 0)
        return rc;
    msc_client *c;
    if ((rc = open_client(g, &c, NULL)))
        return rc;
    msc_client_err err;
    Msc__JobStatus *st = NULL;
    if (strcmp(name, "wait") == 0) {
        rc = wait_job(g, &c, job);
    } else if (strcmp(name, "status") == 0) {
        rc = msc_client_status(c, job, &st, &err) ? report(&err) : EXIT_OK;
        if (st)
            print_status(st);
    } else if (strcmp(name, "delete") == 0) {
        rc = msc_client_delete(c, job, &err) ? report(&err) : EXIT_OK;
        if (!rc)
            printf("%s deleted\n", job);
    } else {
        rc = msc_client_cancel(c, job, &st, &err) ? report(&err) : EXIT_OK;
        if (st) {
            char text[96];
            describe(st, text, sizeof text);
            printf("%s %s\n", st->job_id, text);
        }
    }
    msc__job_status__free_unpacked(st, NULL);
    msc_client_close(c);
    return rc;
}

static int cmd_status(const globals *g, int argc, char **argv)
{
    return job_command(g, argc, argv, "status");
}

static int cmd_wait(const globals *g, int argc, char **argv)
{
    return job_command(g, argc, argv, "wait");
}

static int cmd_cancel(const globals *g, int argc, char **argv)
{
    return job_command(g, argc, argv, "cancel");
}

static int cmd_delete(const globals *g, int argc, char **argv)
{
    return job_command(g, argc, argv, "delete");
}

enum fetch_format { FETCH_JSON, FETCH_CSV, FETCH_VERTICES, FETCH_PLY, FETCH_REGISTERED };

typedef struct fetch_opts {
    enum fetch_format format;
    const char *out, *pair, *reference;
} fetch_opts;

static int fetch_option(void *ctx, int opt, const char *arg)
{
    fetch_opts *o = ctx;
    if (opt == 'o') {
        o->out = arg;
        return -1;
    }
    if (opt == 'p') {
        o->pair = arg;
        return -1;
    }
    if (opt == 'r') {
        o->reference = arg;
        return -1;
    }
    if (!strcmp(arg, "json"))
        o->format = FETCH_JSON;
    else if (!strcmp(arg, "csv"))
        o->format = FETCH_CSV;
    else if (!strcmp(arg, "vertices"))
        o->format = FETCH_VERTICES;
    else if (!strcmp(arg, "ply"))
        o->format = FETCH_PLY;
    else if (!strcmp(arg, "registered"))
        o->format = FETCH_REGISTERED;
    else
        return usage_error("fetch", "--format: '%s' is not json, csv, vertices, ply or "
                           "registered", arg);
    return -1;
}

/* What an output file gets: the result as JSON or CSV, or a column of
 * numbers (a vertex map, transferred values). */
typedef struct output {
    const Msc__Result *result;
    int csv;
    const Msc__GeometryResponse *mesh; /* or a coloured PLY of it */
    const uint8_t *rgb;
    const msc_registered *registered; /* or a registered shape */
    const uint32_t *ids;   /* n vertex ids, one per line */
    const char *const *lines; /* or n lines as given */
    size_t n;
} output;

static int write_output(FILE *f, const output *o, msc_client_err *err)
{
    if (o->result)
        return o->csv ? msc_result_write_csv(f, o->result, err)
                      : msc_result_write_json(f, o->result, err);
    if (o->mesh)
        return msc_ply_write(f, o->mesh, o->rgb, err);
    if (o->registered)
        return msc_registered_write_ply(f, o->registered, err);
    for (size_t i = 0; i < o->n; i++)
        if ((o->ids ? fprintf(f, "%u\n", o->ids[i]) : fprintf(f, "%s\n", o->lines[i])) < 0)
            return msc_client_fail(err, MSC_CLIENT_EINPUT, "%s", strerror(errno));
    return MSC_CLIENT_OK;
}

typedef struct output_fill {
    const output *out;
    msc_client_err err;
} output_fill;

static int fill_output(FILE *f, void *ctx)
{
    output_fill *o = ctx;
    return write_output(f, o->out, &o->err);
}

/* To path as common/file_output.h says: "-" is standard output, a device
 * or FIFO is written in place, a regular file is replaced through a
 * temporary next to it, so a reader never sees a half-written result, even
 * after a crash. */
static int write_path(const char *path, const output *out)
{
    output_fill o = {.out = out};
    msc_replace_err e;
    switch (msc_write_output(path, fill_output, &o, &e)) {
    case MSC_REPLACE_OK:
        return EXIT_OK;
    case MSC_REPLACE_TEMP:
        fprintf(stderr, "msc-client: cannot create %s: %s\n", e.where, strerror(e.errnum));
        return EXIT_FAILED;
    case MSC_REPLACE_FILL:
        fprintf(stderr, "msc-client: cannot write %s: %s\n", e.where, o.err.msg);
        return EXIT_FAILED;
    case MSC_REPLACE_SYNC_DIR:
        fprintf(stderr, "msc-client: wrote %s, but cannot sync %s: %s\n", path, e.where,
                strerror(e.errnum));
        return EXIT_FAILED;
    default:
        fprintf(stderr, "msc-client: cannot write %s: %s\n", e.where, strerror(e.errnum));
        return EXIT_FAILED;
    }
}

/* out to path (-o) or, without one, standard output. */
static int emit(const char *path, const output *out)
{
    return write_path(path ? path : "-", out);
}

/* "K,L": two different shape indices of r. */
static int parse_pair(const char *cmd, const char *opt, const char *arg, const Msc__Result *r,
                      uint32_t *k, uint32_t *l)
{
    char a[16], b[16];
    const char *comma = arg ? strchr(arg, ',') : NULL;
    if (!comma || (size_t)(comma - arg) >= sizeof a || strlen(comma + 1) >= sizeof b)
        return usage_error(cmd, "--pair: '%s' is not K,L (two shape indices)", arg ? arg : "");
    memcpy(a, arg, (size_t)(comma - arg));
    a[comma - arg] = 0;
    strcpy(b, comma + 1);
    if (parse_u32(a, k) || parse_u32(b, l) || *k == *l || *k >= r->n_shapes ||
        *l >= r->n_shapes) {
        char why[64];
        snprintf(why, sizeof why, "%s '%.20s' needs two different shapes among 0..%zu", opt,
                 arg, r->n_shapes - 1);
        return usage_error(cmd, "%s", why);
    }
    return -1;
}

/* Connects and fetches the result of job: 0 with *c and *r set (the
 * caller closes and frees them), or an exit code with nothing left open. */
static int connect_and_fetch(const globals *g, const char *job, msc_client **c,
                             Msc__Result **r)
{
    int rc = open_client(g, c, NULL);
    if (rc)
        return rc;
    msc_client_err err;
    if (msc_client_fetch(*c, job, r, &err)) {
        msc_client_close(*c);
        return report(&err);
    }
    return 0;
}

/* The per-vertex map from -> to of job r, on connection c. The daemon
 * computes a map the first time (seconds on large meshes) and keeps it: on
 * a terminal that is said while it waits; a map computed is said after. */
static int fetch_vertex_map(msc_client *c, const Msc__Result *r, uint32_t from, uint32_t to,
                            uint32_t **map)
{
    msc_client_err err;
    int cached, tty = isatty(STDERR_FILENO);
    double t0 = msc_client_mono_s();
    if (tty)
        fprintf(stderr, "\r\033[Kmsc-client: per-vertex map %u -> %u: asking the daemon "
                "(computed the first time, kept after)", from, to);
    int rc = msc_client_vertex_map(c, r->job_id, from, to, r->shapes[from]->vertices,
                                   r->shapes[to]->vertices, map, &cached, &err);
    if (tty)
        fputs("\r\033[K", stderr);
    if (rc)
        return report(&err);
    if (!cached)
        fprintf(stderr, "msc-client: per-vertex map %u -> %u computed on the daemon in "
                "%.1f s (kept for next time)\n", from, to, msc_client_mono_s() - t0);
    return 0;
}

/* DIR/NNN-name.ply for shape m: the display name without its extension,
 * every character outside [A-Za-z0-9._-] replaced, so the file stays in
 * DIR whatever the name holds. */
static void ply_name(const char *dir, const Msc__Shape *sh, char *out, size_t len)
{
    char base[96];
    size_t n = 0;
    for (const char *p = sh->name; *p && n + 1 < sizeof base; p++)
        base[n++] = (isalnum((unsigned char)*p) || *p == '-' || *p == '_' || *p == '.') ? *p : '_';
    base[n] = 0;
    char *dot = strrchr(base, '.');
    if (dot && dot != base)
        *dot = 0;
    snprintf(out, len, "%s/%03u-%s.ply", dir, sh->index, base[0] && base[0] != '.' ? base : "shape");
}

/* Every shape of r as a coloured PLY in dir (created if missing). */
static int write_plys(msc_client *c, const Msc__Result *r, const char *dir)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "msc-client: cannot create %s: %s\n", dir, strerror(errno));
        return EXIT_FAILED;
    }
    msc_client_err err;
    uint8_t *rgb0 = NULL;
    int rc = 0;
    for (size_t m = 0; !rc && m < r->n_shapes; m++) {
        const Msc__Shape *sh = r->shapes[m];
        Msc__GeometryResponse *geo;
        if (msc_client_geometry(c, r->job_id, (uint32_t)m, sh->vertices, &geo, &err)) {
            rc = report(&err);
            break;
        }
        uint8_t *rgb = malloc((size_t)sh->vertices * 3 + 1);
        uint32_t *map = NULL;
        if (!rgb) {
            fprintf(stderr, "msc-client: out of memory\n");
            rc = EXIT_FAILED;
        } else if (m == 0) {
            msc_ply_colours(geo, rgb);
            rgb0 = rgb;
        } else if (!(rc = fetch_vertex_map(c, r, (uint32_t)m, 0, &map))) {
            for (uint32_t u = 0; u < sh->vertices; u++)
                memcpy(rgb + 3 * u, rgb0 + 3 * map[u], 3);
        }
        char path[PATH_MAX];
        ply_name(dir, sh, path, sizeof path);
        output out = {.mesh = geo, .rgb = rgb};
        if (!rc)
            rc = write_path(path, &out);
        if (!rc)
            fprintf(stderr, "msc-client: wrote %s\n", path);
        free(map);
        if (rgb != rgb0)
            free(rgb);
        msc__geometry_response__free_unpacked(geo, NULL);
    }
    free(rgb0);
    return rc;
}

static int cmp_float(const void *x, const void *y)
{
    float a = *(const float *)x, b = *(const float *)y;
    return (a > b) - (a < b);
}

/* One line on stderr: what reg says of how shape sh fits the reference. */
static void report_registered(const char *path, const msc_registered *reg)
{
    float *s = malloc(reg->nv * sizeof *s + 1);
    size_t n = 0;
    for (size_t v = 0; s && v < reg->nv; v++)
        if (reg->stretch[v] >= 0)
            s[n++] = reg->stretch[v];
    char folds[96] = "folds unknown (a mesh could not be wound consistently)";
    if (reg->folded)
        snprintf(folds, sizeof folds, "%zu folded, %zu collapsed", reg->n_folded,
                 reg->n_collapsed);
    if (s && n) {
        qsort(s, n, sizeof *s, cmp_float);
        fprintf(stderr, "msc-client: wrote %s: %zu reference triangles, %s; stretch median "
                "%.2f (5%%-95%%: %.2f-%.2f)\n", path, reg->nf, folds, s[n / 2], s[n / 20],
                s[n - 1 - n / 20]);
    } else {
        fprintf(stderr, "msc-client: wrote %s: %zu reference triangles, %s\n", path, reg->nf,
                folds);
    }
    free(s);
}

/* Every shape of r on the reference's connectivity, in dir (created if
 * missing): DIR/NNN-name.ply, the file name of each shape's own. */
static int write_registered(msc_client *c, const Msc__Result *r, uint32_t ref,
                            const char *dir)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "msc-client: cannot create %s: %s\n", dir, strerror(errno));
        return EXIT_FAILED;
    }
    msc_client_err err;
    Msc__GeometryResponse *gref;
    if (msc_client_geometry(c, r->job_id, ref, r->shapes[ref]->vertices, &gref, &err))
        return report(&err);
    fprintf(stderr, "msc-client: reference shape %u (%s)\n", ref, r->shapes[ref]->name);
    int rc = 0;
    for (size_t m = 0; !rc && m < r->n_shapes; m++) {
        const Msc__Shape *sh = r->shapes[m];
        Msc__GeometryResponse *geo = gref;
        uint32_t *map = NULL;
        if (m != ref && msc_client_geometry(c, r->job_id, (uint32_t)m, sh->vertices, &geo,
                                            &err)) {
            rc = report(&err);
            break;
        }
        if (m != ref)
            rc = fetch_vertex_map(c, r, ref, (uint32_t)m, &map);
        msc_registered reg = {0};
        if (!rc && msc_registered_build(gref, geo, map, &reg, &err))
            rc = report(&err);
        char path[PATH_MAX];
        ply_name(dir, sh, path, sizeof path);
        output out = {.registered = &reg};
        if (!rc && !(rc = write_path(path, &out)))
            report_registered(path, &reg);
        msc_registered_free(&reg);
        free(map);
        if (geo != gref)
            msc__geometry_response__free_unpacked(geo, NULL);
    }
    msc__geometry_response__free_unpacked(gref, NULL);
    return rc;
}

static int cmd_fetch(const globals *g, int argc, char **argv)
{
    static const struct option longopts[] = {
        {"format", required_argument, NULL, 'f'},
        {"output", required_argument, NULL, 'o'},
        {"pair", required_argument, NULL, 'p'},
        {"reference", required_argument, NULL, 'r'},
        {"help", no_argument, NULL, 'h'},
        {0}};
    fetch_opts o = {0};
    const char *job;
    int rc = parse_job_arg(find_command("fetch"), argc, argv, ":ho:", longopts, fetch_option,
                           &o, &job);
    if (rc >= 0)
        return rc;
    if ((o.format == FETCH_VERTICES) != (o.pair != NULL))
        return usage_error("fetch", "%s", o.pair ? "--pair goes with --format vertices"
                                                 : "--format vertices needs --pair K,L");
    if ((o.format == FETCH_PLY || o.format == FETCH_REGISTERED) && !o.out)
        return usage_error("fetch", "--format %s needs -o DIR (a file per shape)",
                           o.format == FETCH_PLY ? "ply" : "registered");
    if (o.reference && o.format != FETCH_REGISTERED)
        return usage_error("fetch", "%s", "--reference goes with --format registered");
    msc_client *c;
    Msc__Result *r;
    if ((rc = connect_and_fetch(g, job, &c, &r)))
        return rc;
    output out = {.result = r, .csv = o.format == FETCH_CSV};
    uint32_t k, l, *map = NULL;
    if (o.format == FETCH_VERTICES) {
        rc = parse_pair("fetch", "--pair", o.pair, r, &k, &l);
        if (rc < 0)
            rc = fetch_vertex_map(c, r, k, l, &map);
        out = (output){.ids = map, .n = map ? r->shapes[k]->vertices : 0};
    }
    if (o.format == FETCH_REGISTERED) {
        uint32_t ref = msc_registered_reference(r);
        if (o.reference && (parse_u32(o.reference, &ref) || ref >= r->n_shapes)) {
            char why[96];
            snprintf(why, sizeof why, "--reference '%.20s' is not a shape among 0..%zu",
                     o.reference, r->n_shapes - 1);
            rc = usage_error("fetch", "%s", why);
        } else {
            rc = write_registered(c, r, ref, o.out);
        }
        msc_client_close(c);
        msc__result__free_unpacked(r, NULL);
        return rc;
    }
    if (o.format == FETCH_PLY) {
        rc = write_plys(c, r, o.out);
        msc_client_close(c);
        msc__result__free_unpacked(r, NULL);
        return rc;
    }
    msc_client_close(c);
    if (rc <= 0)
        rc = emit(o.out, &out);
    free(map);
    msc__result__free_unpacked(r, NULL);
    return rc;
}

typedef struct transfer_opts {
    const char *from, *to, *values, *out;
} transfer_opts;

static int transfer_option(void *ctx, int opt, const char *arg)
{
    transfer_opts *o = ctx;
    if (opt == 'F')
        o->from = arg;
    else if (opt == 'T')
        o->to = arg;
    else if (opt == 'v')
        o->values = arg;
    else
        o->out = arg;
    return -1;
}

/* The lines of path (trailing newline and carriage return dropped), n of
 * them; *text owns the storage. */
static int read_lines(const char *path, char **text, char ***lines, size_t *n)
{
    uint8_t *buf;
    size_t len;
    /* streams too: --values may be a pipe or a shell's <(...) */
    switch (msc_read_file(path, SIZE_MAX - 1, MSC_READ_STREAMS, &buf, &len)) {
    case MSC_READ_OK:
        break;
    case MSC_READ_NOMEM:
        fprintf(stderr, "msc-client: out of memory reading %s\n", path);
        return EXIT_FAILED;
    case MSC_READ_OPEN:
    case MSC_READ_IO:
        fprintf(stderr, "msc-client: cannot open %s: %s\n", path, strerror(errno));
        return EXIT_INPUT;
    default:
        fprintf(stderr, "msc-client: cannot read %s: it changed while being read\n", path);
        return EXIT_INPUT;
    }
    *text = (char *)buf; /* NUL-terminated by msc_read_file */
    size_t count = 0;
    for (size_t i = 0; i < len; i++)
        count += (*text)[i] == '\n';
    count += len > 0 && (*text)[len - 1] != '\n';
    *lines = malloc((count ? count : 1) * sizeof **lines);
    if (!*lines) {
        free(*text);
        fprintf(stderr, "msc-client: out of memory reading %s\n", path);
        return EXIT_FAILED;
    }
    *n = 0;
    for (char *p = *text; *n < count; (*n)++) {
        char *e = strchr(p, '\n');
        if (e)
            *e = 0;
        size_t ll = strlen(p);
        if (ll && p[ll - 1] == '\r')
            p[ll - 1] = 0;
        (*lines)[*n] = p;
        p = e ? e + 1 : p + ll;
    }
    return 0;
}

static int cmd_transfer(const globals *g, int argc, char **argv)
{
    static const struct option longopts[] = {
        {"from", required_argument, NULL, 'F'},
        {"to", required_argument, NULL, 'T'},
        {"values", required_argument, NULL, 'v'},
        {"output", required_argument, NULL, 'o'},
        {"help", no_argument, NULL, 'h'},
        {0}};
    transfer_opts o = {0};
    const char *job;
    int rc = parse_job_arg(find_command("transfer"), argc, argv, ":ho:", longopts,
                           transfer_option, &o, &job);
    if (rc >= 0)
        return rc;
    if (!o.from || !o.to || !o.values)
        return usage_error("transfer", "%s", "needs --from K --to L --values FILE");
    char *text, **lines;
    size_t n;
    if ((rc = read_lines(o.values, &text, &lines, &n)))
        return rc;
    msc_client *c;
    Msc__Result *r = NULL;
    if ((rc = connect_and_fetch(g, job, &c, &r))) {
        free(lines);
        free(text);
        return rc;
    }
    rc = -1;
    uint32_t k = 0, l = 0, *map = NULL;
    char pair[48];
    snprintf(pair, sizeof pair, "%s,%s", o.from, o.to);
    if (rc < 0)
        rc = parse_pair("transfer", "--from,--to", pair, r, &k, &l);
    if (rc < 0 && n != r->shapes[k]->vertices) {
        fprintf(stderr, "msc-client: %s has %zu lines but shape %u (%s) has %u vertices; give "
                "one value per vertex, in the file's vertex order\n", o.values, n, k,
                r->shapes[k]->name, r->shapes[k]->vertices);
        rc = EXIT_INPUT;
    }
    /* every vertex u of L takes the value of its image on K */
    if (rc < 0)
        rc = fetch_vertex_map(c, r, l, k, &map);
    msc_client_close(c);
    const char **moved = NULL;
    if (rc <= 0 && map) {
        moved = malloc((size_t)r->shapes[l]->vertices * sizeof *moved + 1);
        for (uint32_t u = 0; moved && u < r->shapes[l]->vertices; u++)
            moved[u] = lines[map[u]];
        output out = {.lines = moved, .n = moved ? r->shapes[l]->vertices : 0};
        rc = moved ? emit(o.out, &out) : EXIT_FAILED;
    }
    free(moved);
    free(map);
    if (r)
        msc__result__free_unpacked(r, NULL);
    free(lines);
    free(text);
    return rc;
}

typedef struct view_opts {
    const char *out;
    uint32_t max_triangles;
} view_opts;

static int view_option(void *ctx, int opt, const char *arg)
{
    view_opts *o = ctx;
    if (opt == 'o') {
        o->out = arg;
        return -1;
    }
    if (parse_u32(arg, &o->max_triangles) || o->max_triangles < 100 ||
        o->max_triangles > 1000000)
        return usage_error("view", "--max-triangles: '%s' is not a count in 100..1000000", arg);
    return -1;
}

/* Shape m's geometry and its maps to and from shape 0, added to v. */
static int view_add(msc_client *c, const Msc__Result *r, msc_view *v, uint32_t m)
{
    msc_client_err err;
    Msc__GeometryResponse *geo;
    if (msc_client_geometry(c, r->job_id, m, r->shapes[m]->vertices, &geo, &err))
        return report(&err);
    uint32_t *to0 = NULL, *from0 = NULL;
    int rc = m ? fetch_vertex_map(c, r, m, 0, &to0) : 0;
    if (!rc && m)
        rc = fetch_vertex_map(c, r, 0, m, &from0);
    if (!rc && msc_view_add_shape(v, m, geo, to0, from0, &err))
        rc = report(&err);
    free(to0);
    free(from0);
    msc__geometry_response__free_unpacked(geo, NULL);
    return rc;
}

static int cmd_view(const globals *g, int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},
        {"max-triangles", required_argument, NULL, 't'},
        {"help", no_argument, NULL, 'h'},
        {0}};
    view_opts o = {0};
    const char *job;
    int rc = parse_job_arg(find_command("view"), argc, argv, ":ho:", longopts, view_option,
                           &o, &job);
    if (rc >= 0)
        return rc;
    msc_client *c;
    Msc__Result *r;
    if ((rc = connect_and_fetch(g, job, &c, &r)))
        return rc;
    msc_view *v = msc_view_new(r, o.max_triangles);
    if (!v) {
        fprintf(stderr, "msc-client: out of memory\n");
        rc = EXIT_FAILED;
    }
    for (uint32_t m = 0; !rc && m < r->n_shapes; m++)
        rc = view_add(c, r, v, m);
    msc_client_close(c);
    /* the page is built in memory, then written like any output (one block
     * of text, atomically with -o) */
    char *html = NULL;
    size_t len = 0, most = 0;
    FILE *mem = rc ? NULL : open_memstream(&html, &len);
    if (!rc && !mem) {
        fprintf(stderr, "msc-client: out of memory\n");
        rc = EXIT_FAILED;
    }
    if (mem) {
        msc_client_err err;
        int bad = msc_view_write_html(mem, v, &err);
        if (fclose(mem) != 0 && !bad)
            bad = msc_client_fail(&err, MSC_CLIENT_ENOMEM, "out of memory");
        rc = bad ? report(&err) : 0;
    }
    for (uint32_t m = 0; !rc && m < r->n_shapes; m++) {
        uint32_t nd;
        size_t nt;
        msc_view_shown(v, m, &nd, &nt);
        most = nt > most ? nt : most;
    }
    if (!rc) {
        const char *page = html;
        output out = {.lines = &page, .n = 1};
        rc = emit(o.out, &out);
    }
    if (!rc)
        fprintf(stderr, "msc-client: %s%s: job %s, %zu shapes, up to %zu triangles each, "
                "%.1f MB\n", o.out ? "wrote " : "", o.out ? o.out : "page on stdout",
                r->job_id, r->n_shapes, most, len / 1e6);
    free(html);
    msc_view_free(v);
    msc__result__free_unpacked(r, NULL);
    return rc;
}

/* Commands without arguments: parse, then connect. -1 means go on. */
static int start_plain(const globals *g, const char *name, int argc, char **argv,
                       msc_client **c, Msc__HelloResponse **hello)
{
    int rc = parse_no_args(find_command(name), argc, argv);
    if (rc >= 0)
        return rc;
    return (rc = open_client(g, c, hello)) ? rc : -1;
}

static int cmd_list(const globals *g, int argc, char **argv)
{
    msc_client *c;
    int rc = start_plain(g, "list", argc, argv, &c, NULL);
    if (rc >= 0)
        return rc;
    Msc__ListResponse *l;
    msc_client_err err;
    rc = msc_client_list(c, 0, &l, &err);
    msc_client_close(c);
    if (rc)
        return report(&err);
    printf("%-27s %-24s %6s  %-19s  %s\n", "JOB", "STATE", "SHAPES", "SUBMITTED (UTC)",
           "NAME");
    for (size_t i = 0; i < l->n_jobs; i++) {
        const Msc__JobStatus *st = l->jobs[i];
        char text[96], shapes[16] = "-", when[32], name[256];
        describe(st, text, sizeof text);
        if (st->has_shapes)
            snprintf(shapes, sizeof shapes, "%u", st->shapes);
        msc_client_sanitize(st->name ? st->name : "", name, sizeof name);
        printf("%-27s %-24s %6s  %-19s  %s\n", st->job_id, text, shapes,
               format_time(st->has_submitted_at, st->submitted_at, when, sizeof when),
               name);
    }
    msc__list_response__free_unpacked(l, NULL);
    return EXIT_OK;
}

static int cmd_ping(const globals *g, int argc, char **argv)
{
    msc_client *c;
    Msc__HelloResponse *h;
    int rc = start_plain(g, "ping", argc, argv, &c, &h);
    if (rc >= 0)
        return rc;
    double ms;
    msc_client_err err;
    rc = msc_client_ping(c, &ms, &err);
    msc_client_close(c);
    if (!rc) {
        char server[128];
        msc_client_sanitize(h->server, server, sizeof server);
        printf("ok %s (protocol %u) %.1f ms\n", server, h->protocol_version, ms);
    }
    msc__hello_response__free_unpacked(h, NULL);
    return rc ? report(&err) : EXIT_OK;
}

static int cmd_stats(const globals *g, int argc, char **argv)
{
    msc_client *c;
    int rc = start_plain(g, "stats", argc, argv, &c, NULL);
    if (rc >= 0)
        return rc;
    Msc__StatsResponse *s;
    msc_client_err err;
    rc = msc_client_stats(c, &s, &err);
    msc_client_close(c);
    if (rc)
        return report(&err);
    char server[128];
    msc_client_sanitize(s->server, server, sizeof server);
    printf("server             %s\n", server);
    if (s->has_uptime_s && isfinite(s->uptime_s))
        printf("uptime_s           %.1f\n", s->uptime_s);
    const struct {
        const char *name;
        int has;
        uint64_t value;
    } counts[] = {
        {"workers", s->has_workers, s->workers},
        {"jobs_queued", s->has_jobs_queued, s->jobs_queued},
        {"jobs_running", s->has_jobs_running, s->jobs_running},
        {"jobs_done", s->has_jobs_done, s->jobs_done},
        {"jobs_failed", s->has_jobs_failed, s->jobs_failed},
        {"meshes", s->has_meshes, s->meshes},
        {"profiles_cached", s->has_profiles_cached, s->profiles_cached},
        {"cache_hits", s->has_cache_hits, s->cache_hits},
        {"cache_misses", s->has_cache_misses, s->cache_misses},
        {"connections", s->has_connections, s->connections},
        {"connections_evicted", s->has_connections_evicted, s->connections_evicted},
        {"bytes_meshes", s->has_bytes_meshes, s->bytes_meshes},
        {"bytes_profiles", s->has_bytes_profiles, s->bytes_profiles},
        {"bytes_results", s->has_bytes_results, s->bytes_results},
        {"bytes_vertex_maps", s->has_bytes_vertex_maps, s->bytes_vertex_maps},
        {"bytes_spectra", s->has_bytes_spectra, s->bytes_spectra},
        {"bytes_fields", s->has_bytes_fields, s->bytes_fields},
    };
    for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++)
        if (counts[i].has)
            printf("%-18s %llu\n", counts[i].name, (unsigned long long)counts[i].value);
    if (s->has_bytes_meshes && s->has_bytes_profiles && s->has_bytes_results &&
        s->has_bytes_vertex_maps && s->has_bytes_spectra &&
        s->has_bytes_fields)
        printf("%-18s %llu\n", "bytes_total",
               (unsigned long long)(s->bytes_meshes + s->bytes_profiles +
                                    s->bytes_results + s->bytes_vertex_maps +
                                    s->bytes_spectra + s->bytes_fields));
    /* a cluster's workers: one line each, what it ran */
    for (size_t i = 0; i < s->n_worker_stats; i++) {
        const Msc__WorkerStats *w = s->worker_stats[i];
        char name[128];
        msc_client_sanitize(w->name, name, sizeof name);
        printf("worker             %s profile_tasks=%u profile_hits=%u "
               "graph_tasks=%u path_tasks=%u busy_s=%.1f\n", name,
               w->profile_tasks, w->profile_hits, w->graph_tasks,
               w->match_tasks,
               isfinite(w->busy_s) ? w->busy_s : 0.0);
    }
    msc__stats_response__free_unpacked(s, NULL);
    return EXIT_OK;
}

static const command commands[] = {
    {"submit", cmd_submit, "submit [options] MESH...",
     "Hashes each MESH file (SHA-256), asks the server which it lacks, uploads\n"
     "only those (PLY, OFF, OBJ or STL, told apart by their bytes), submits the\n"
     "collection in the order given, named by the files' base names, and\n"
     "prints the job id alone on stdout.\n"
     "\n"
     "options (unset ones take the server's defaults; every one is checked\n"
     "before anything is uploaded, exit 2 if it is out of range):\n"
     "  --name NAME          a name for the job\n"
     "  --extremities N      extremities per shape, N, "
     NUMBER_TEXT(MSC_MIN_EXT) ".." NUMBER_TEXT(MSC_MAX_EXT) " (default "
     NUMBER_TEXT(MSC_DEFAULT_EXTREMITIES) ")\n"
     "  --samples N          dense samples per shape, N-hat, N.." NUMBER_TEXT(MSC_MAX_SAMPLES)
     " (default " NUMBER_TEXT(MSC_DEFAULT_SAMPLES) ")\n"
     "  --keep R             extremity maps kept per pair, R, "
     NUMBER_TEXT(MSC_MIN_KEEP) ".." NUMBER_TEXT(MSC_MAX_KEEP) " (default "
     NUMBER_TEXT(MSC_DEFAULT_KEEP) ")\n"
     "  --method M           sync, dp, sequential or exhaustive (default sync;\n"
     "                       dp with --variant paper; exhaustive: at most\n"
     "                       " NUMBER_TEXT(MSC_MAX_EXHAUSTIVE_SHAPES) " shapes)\n"
     "  --variant V          refined (default: orientation-checked, refined,\n"
     "                       synchronized maps) or paper (the paper as written;\n"
     "                       with dp, sequential or exhaustive)\n"
     "  --geodesic G         fmm or dijkstra (default fmm)\n"
     "  --wait               then wait for the job, showing progress on stderr;\n"
     "                       exit 1 if it fails or is cancelled (see 'wait')\n"
     "\n"
     "Each upload is reported on stderr ('msc-client: uploaded FILE: V vertices,\n"
     "T triangles'). A mesh the server refuses is reported as\n"
     "'msc-client: FILE: reason' (exit 4). Odd but accepted input (an edge of 3\n"
     "triangles, a vertex in no triangle, a repeated triangle or file) is said\n"
     "after the upload, a line each: 'msc-client: warning: shape K (NAME): ...'.\n"},
    {"status", cmd_status, "status JOB",
     "Prints the job's state, progress, parameters, times (UTC), cache use\n"
     "and, for a failed or cancelled job, why: error (failed only),\n"
     "error_code and retryable (whether submitting it again can succeed);\n"
     "lines that do not apply yet (started, finished, cache use) are left\n"
     "out. Exits 0 whenever the server reported the job.\n"},
    {"wait", cmd_wait, "wait JOB",
     "Polls the job until it ends, showing its progress on stderr: on a\n"
     "terminal a bar, the stage in words, a percentage and the time left;\n"
     "otherwise a line when the stage changes and at each tenth of it.\n"
     "Exits 0 when it is done, 1 when\n"
     "it failed (the reason on stderr) or was cancelled.\n"
     "\n"
     "If the connection is lost (the daemon restarted: its jobs survive), it\n"
     "says so on stderr and reconnects, waiting 0.25 s, then twice as long\n"
     "each time up to 5 s, for up to " NUMBER_TEXT(MSC_CLIENT_RECONNECT_S) " s; then exit 3. Ctrl-C\n"
     "stops waiting, not the job: it prints 'job J keeps running; cancel it\n"
     "with: msc-client cancel J' and exits 130.\n"},
    {"fetch", cmd_fetch, "fetch JOB [--format json|csv] [-o FILE]\n"
     "       fetch JOB --format vertices --pair K,L [-o FILE]\n"
     "       fetch JOB --format ply -o DIR\n"
     "       fetch JOB --format registered [--reference K] -o DIR",
     "Writes the result of a finished job: its shapes, their extremities and\n"
     "samples, and the maps between every pair of shapes. Vertex ids are\n"
     "0-based in each uploaded file's own vertex order.\n"
     "\n"
     "options:\n"
     "  --format json|csv    the output format (default json; schema in\n"
     "                       proto/README.md)\n"
     "  --format vertices    the per-vertex map from shape K to shape L\n"
     "  --format ply         with -o DIR: DIR/NNN-name.ply for every shape, its\n"
     "                       geometry with per-vertex colours: shape 0 coloured\n"
     "                       by position, the others through their per-vertex\n"
     "                       maps, so corresponding points share a colour\n"
     "  --format registered  with -o DIR: DIR/NNN-name.ply for every shape on\n"
     "                       the reference shape's triangles (vertex v at the\n"
     "                       image of reference vertex v), with a stretch per\n"
     "                       vertex and a folded flag per triangle\n"
     "                       (docs/cli.md); a line per shape on stderr\n"
     "  --reference K        (with registered) the reference shape (default:\n"
     "                       the shape of least total distortion to the others)\n"
     "  --pair K,L           (with vertices) one line per vertex of shape K:\n"
     "                       the vertex of shape L it maps to. The daemon\n"
     "                       computes it on the first request and keeps it\n"
     "  -o, --output FILE    write FILE instead of stdout ('-': stdout). A\n"
     "                       regular file is replaced atomically (a temporary\n"
     "                       renamed over it; through a symlink, its target);\n"
     "                       a device or FIFO is written in place\n"},
    {"transfer", cmd_transfer, "transfer JOB --from K --to L --values FILE [-o FILE]",
     "Carries one value per vertex of shape K (FILE: one line per vertex, in\n"
     "the file's vertex order; a label, a number, any text) to every vertex\n"
     "of shape L through the per-vertex map: vertex u of L gets the line of\n"
     "the vertex of K that it maps to. Writes one line per vertex of L.\n"
     "Exit 4 if FILE cannot be read or has the wrong number of lines.\n"},
    {"view", cmd_view, "view JOB [-o FILE.html] [--max-triangles N]",
     "Writes one self-contained HTML page (inline script and data, nothing\n"
     "fetched when it opens; WebGL) showing every shape of a finished job side\n"
     "by side, coloured as by 'fetch --format ply': shape 0 by position, the\n"
     "others through their per-vertex maps to shape 0. Drag to rotate all\n"
     "shapes, the wheel zooms; a click on a point marks it and its images on\n"
     "every other shape (through shape 0: K->0->L). Pairs flagged flip_suspect\n"
     "are listed, and outlined in red when one of their shapes is clicked.\n"
     "Fetches each shape's geometry and its per-vertex maps to and from\n"
     "shape 0 (the daemon computes those it lacks).\n"
     "\n"
     "options:\n"
     "  --max-triangles N    show at most N triangles per shape (default 3000,\n"
     "                       100..1000000): larger shapes are decimated by\n"
     "                       vertex clustering; vertex ids stay the upload's\n"
     "  -o, --output FILE    write FILE instead of stdout, as fetch -o does\n"},
    {"list", cmd_list, "list",
     "Lists the newest jobs (up to 100): id, state, shapes, submission time,\n"
     "name.\n"},
    {"cancel", cmd_cancel, "cancel JOB",
     "Cancels a queued or running job and prints its resulting state. A job\n"
     "that already ended is left as it is.\n"},
    {"delete", cmd_delete, "delete JOB",
     "Removes a finished, failed or cancelled job from the server: its record,\n"
     "result and kept per-vertex maps (the meshes and their cached profiles\n"
     "stay for other jobs). A queued or running job is refused: cancel it\n"
     "first. Exit 1 if the server refuses.\n"},
    {"ping", cmd_ping, "ping",
     "Says hello and pings the server; prints e.g.\n"
     "'ok mscd 0.1.0 (protocol 2) 0.4 ms'.\n"},
    {"stats", cmd_stats, "stats",
     "Prints the server's counters: uptime, workers, jobs per state, meshes,\n"
     "cached profiles, cache hits and misses, connections.\n"},
};

static const command *find_command(const char *name)
{
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(commands[i].name, name) == 0)
            return &commands[i];
    return NULL;
}

static const char *env(const char *name)
{
    const char *v = getenv(name);
    return v && *v ? v : NULL;
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"server", required_argument, NULL, 's'},
        {"token-file", required_argument, NULL, 't'},
        {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'v'},
        {0}};
    globals g = {env("MSC_SERVER"), env("MSC_TOKEN_FILE")};
    if (!g.server)
        g.server = MSC_CLIENT_DEFAULT_SERVER;
    opterr = 0;
    int opt;
    /* '+': stop at the command; its options are its own. */
    while ((opt = getopt_long(argc, argv, "+:h", longopts, NULL)) != -1) {
        switch (opt) {
        case 's':
            g.server = optarg;
            break;
        case 't':
            g.token_file = optarg;
            break;
        case 'h':
            usage(stdout);
            return EXIT_OK;
        case 'v':
            printf("%s\n", CLIENT_NAME);
            return EXIT_OK;
        default:
            return option_error(NULL, opt, argv);
        }
    }
    if (optind >= argc)
        return usage_error(NULL, "%s", "no COMMAND given");
    const command *cmd = find_command(argv[optind]);
    if (!cmd)
        return usage_error(NULL, "unknown command '%s'", argv[optind]);
    return cmd->run(&g, argc - optind, argv + optind);
}
