/* mscd's settings: one table of options (OPTIONS), from which the
 * defaults, the parsing of the command line and the config file (both
 * through mscd_config_set, so they cannot drift apart), --help's options,
 * the example config file and the docs' options table are all made. */
#include "daemon/config.h"

#include <ctype.h>
#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "frame.h"
#include "net/line_read.h"
#include "msc/mesh.h"
#include "msc/vertex_map.h"

/* Room for any option and value (paths, connection strings) on one line. */
#define CONFIG_LINE_CAP 4096

typedef enum { OPT_TEXT, OPT_INT, OPT_UINT32, OPT_UINT64, OPT_LLONG } opt_type;

/* One option: the config file's key (the command line's with "--"), where
 * it lives in mscd_config, its range and default, and its help. */
typedef struct mscd_option {
    const char *name;
    const char *arg;       /* what --help calls the value */
    opt_type type;
    size_t offset, size;   /* the field: offsetof, sizeof */
    long long lo, hi;      /* numbers: the allowed range */
    long long dflt;        /* numbers: the default */
    const char *dflt_text; /* text: the default ("" none); numbers: what the
                              default means, shown instead of it (or NULL) */
    const char *zero_word; /* numbers: a word that stands for 0, or NULL */
    const char *help;      /* one paragraph, wrapped when printed */
} mscd_option;

#define FIELD(f) offsetof(mscd_config, f), sizeof(((mscd_config *)0)->f)

/* Every option of mscd, in --help's order: the one place their names,
 * ranges, defaults and help are stated. */
static const mscd_option OPTIONS[] = {
    {"listen", "HOST:PORT", OPT_TEXT, FIELD(listen), 0, 0, 0,
     MSCD_DEFAULT_LISTEN, NULL,
     "address to listen on; port 0 picks a free port; a non-loopback "
     "address needs --token-file"},
    {"data-dir", "DIR", OPT_TEXT, FIELD(data_dir), 0, 0, 0, "", NULL,
     "database, meshes, profile cache, results (required; created if "
     "missing; one daemon per DIR)"},
    {"database", "CONNINFO", OPT_TEXT, FIELD(database), 0, 0, 0, "", NULL,
     "keep jobs in PostgreSQL (a libpq connection string or postgresql:// "
     "URI) instead of DIR/mscd.db: several mscd on one database and one "
     "shared DIR run the jobs' tasks together (docs/cluster.md)"},
    {"lease", "S", OPT_INT, FIELD(lease_s), 1, 3600, MSCD_DEFAULT_LEASE_S,
     NULL, NULL,
     "cluster: a task's lease, renewed every S/3 s; a killed worker's task "
     "is taken over after it"},
    {"worker-name", "NAME", OPT_TEXT, FIELD(worker_name), 0, 0, 0, "", NULL,
     "cluster: this daemon's name in stats (default HOST:PID)"},
    {"workers", "N", OPT_INT, FIELD(workers), 1, 256, 0, "one per core",
     NULL, "threads per job stage"},
    {"token-file", "F", OPT_TEXT, FIELD(token_file), 0, 0, 0, "", NULL,
     "clients must send one of this file's tokens in their hello; a line "
     "per token, NAME TOKEN (a bare TOKEN is named default), # comments; a "
     "job is seen only by the name that submitted it"},
    {"ready-file", "F", OPT_TEXT, FIELD(ready_file), 0, 0, 0, "", NULL,
     "once accepting connections, write \"HOST:PORT\\n\" (the bound "
     "address) to F; removed at exit"},
    {"max-frame", "BYTES", OPT_UINT32, FIELD(max_frame), 1024, UINT32_MAX,
     MSC_DEFAULT_MAX_FRAME, NULL, NULL, "largest request frame"},
    {"max-vertices", "N", OPT_INT, FIELD(max_vertices), 3, INT_MAX,
     MSC_DEFAULT_MAX_VERTICES, NULL, NULL, "largest mesh accepted"},
    {"vertex-basis", "K|auto", OPT_INT, FIELD(vertex_basis),
     MSC_VMAP_SPECTRUM_MIN, MSC_VMAP_SPECTRUM_MAX, 0, "auto", "auto",
     "Laplace-Beltrami eigenfunctions per shape for the ZoomOut step of "
     "per-vertex maps; auto: 1200000 / vertices within 60..160 (160 up to "
     "7.5K vertices, 96 at 12.5K, 60 from 20K), about the cost of 60 at "
     "20K; a pair uses the smaller shape's"},
    {"max-shapes", "N", OPT_INT, FIELD(max_shapes), 2,
     MSCD_DEFAULT_MAX_SHAPES, MSCD_DEFAULT_MAX_SHAPES, NULL, NULL,
     "most shapes per job, and digests per missing request"},
    {"max-connections", "N", OPT_INT, FIELD(max_connections), 1, 100000,
     MSCD_DEFAULT_MAX_CONNECTIONS, NULL, NULL,
     "concurrent connections (the soft open-file limit is raised to the "
     "hard one)"},
    {"idle-timeout", "S", OPT_INT, FIELD(idle_timeout_s), 1, 86400,
     MSCD_DEFAULT_IDLE_TIMEOUT_S, NULL, NULL,
     "close a connection silent this long between frames"},
    {"hello-timeout", "S", OPT_INT, FIELD(hello_timeout_s), 1, 3600,
     MSCD_DEFAULT_HELLO_TIMEOUT_S, NULL, NULL,
     "close a connection whose hello is not whole this long after it was "
     "accepted; frames before the hello are at most 65536 bytes"},
    {"frame-timeout", "S", OPT_INT, FIELD(frame_timeout_s), 1, 86400,
     MSCD_DEFAULT_FRAME_TIMEOUT_S, NULL, NULL,
     "every frame must arrive whole within S + n / B seconds of its first "
     "byte (n: its length, B: --frame-min-rate), however it trickles"},
    {"frame-min-rate", "B", OPT_UINT32, FIELD(frame_min_rate), 1,
     UINT32_MAX, MSCD_DEFAULT_FRAME_MIN_RATE, NULL, NULL,
     "bytes per second a frame is allowed beyond --frame-timeout"},
    {"frame-memory", "BYTES", OPT_UINT64, FIELD(frame_memory), 1ll << 20,
     1ll << 50, MSCD_DEFAULT_FRAME_MEMORY, NULL, NULL,
     "memory all connections' frames may hold at once; frames over 1 MiB "
     "are spooled to DIR/tmp as they arrive"},
    {"answer-memory", "BYTES", OPT_UINT64, FIELD(answer_memory), 1ll << 20,
     1ll << 50, MSCD_DEFAULT_ANSWER_MEMORY, NULL, NULL,
     "memory all connections' results, vertex maps and geometry answers may "
     "hold at once while they are built and sent; one that does not fit "
     "waits up to 10 s for room, then is refused as busy (LIMIT_EXCEEDED)"},
    {"keep-days", "N", OPT_INT, FIELD(keep_days), 0, 36500, 0,
     "0: keep them until deleted", NULL,
     "delete finished jobs N days after they finished"},
    {"max-store-bytes", "B", OPT_LLONG, FIELD(max_store_bytes), 0,
     LLONG_MAX, 0, "0: no limit", NULL,
     "keep meshes, profiles, results and vertex maps under B bytes by "
     "deleting the oldest finished jobs"},
    {"gc-grace", "S", OPT_INT, FIELD(gc_grace_s), 0, 30 * 86400,
     MSCD_DEFAULT_GC_GRACE_S, NULL, NULL,
     "collect nothing younger than S seconds: fresh uploads awaiting their "
     "submit, jobs just finished"},
};
#define NOPTIONS (sizeof OPTIONS / sizeof OPTIONS[0])

static void put_number(const mscd_option *o, mscd_config *c, long long v)
{
    void *f = (char *)c + o->offset;
    switch (o->type) {
    case OPT_INT: *(int *)f = (int)v; break;
    case OPT_UINT32: *(uint32_t *)f = (uint32_t)v; break;
    case OPT_UINT64: *(uint64_t *)f = (uint64_t)v; break;
    case OPT_LLONG: *(long long *)f = v; break;
    case OPT_TEXT: break;
    }
}

void mscd_config_default(mscd_config *c)
{
    memset(c, 0, sizeof *c);
    for (size_t i = 0; i < NOPTIONS; i++) {
        const mscd_option *o = &OPTIONS[i];
        if (o->type == OPT_TEXT)
            snprintf((char *)c + o->offset, o->size, "%s", o->dflt_text);
        else
            put_number(o, c, o->dflt);
    }
}

static int set_int(long long *out, const mscd_option *o, const char *value,
                   msc_err *err)
{
    char *end;
    errno = 0;
    long long v = strtoll(value, &end, 10);
    if (o->zero_word && !strcmp(value, o->zero_word)) {
        *out = 0;
        return MSC_OK;
    }
    if (errno || end == value || *end || v < o->lo || v > o->hi)
        return msc_fail(err, MSC_EINPUT, "%s = '%s': must be %s%san integer "
                        "in %lld..%lld", o->name, value,
                        o->zero_word ? o->zero_word : "",
                        o->zero_word ? " or " : "", o->lo, o->hi);
    *out = v;
    return MSC_OK;
}

int mscd_config_set(mscd_config *c, const char *key, const char *value,
                    msc_err *err)
{
    for (size_t i = 0; i < NOPTIONS; i++) {
        const mscd_option *o = &OPTIONS[i];
        if (strcmp(key, o->name))
            continue;
        if (o->type == OPT_TEXT) {
            if (!*value || strlen(value) >= o->size)
                return msc_fail(err, MSC_EINPUT, "%s: the path must be "
                                "1..%zu characters", key, o->size - 1);
            memcpy((char *)c + o->offset, value, strlen(value) + 1);
            return MSC_OK;
        }
        long long v = 0;
        int rc = set_int(&v, o, value, err);
        if (!rc)
            put_number(o, c, v);
        return rc;
    }
    return msc_fail(err, MSC_EINPUT, "unknown option '%s' (mscd --help lists "
                    "them)", key);
}

/* What --help and the generated files say the default is ("" none). */
static void default_text(const mscd_option *o, char *out, size_t n)
{
    if (o->dflt_text)
        snprintf(out, n, "%s", o->dflt_text);
    else
        snprintf(out, n, "%lld", o->dflt);
}

/* The allowed values, as --help says them ("" for text). */
static void range_text(const mscd_option *o, char *out, size_t n)
{
    if (o->type == OPT_TEXT)
        out[0] = 0;
    else
        snprintf(out, n, "%s%s%lld..%lld", o->zero_word ? o->zero_word : "",
                 o->zero_word ? " or " : "", o->lo, o->hi);
}

/* text word-wrapped to width columns, every line after the first started
 * with lead (the first continues at column `at`). */
static void put_wrapped(FILE *f, const char *text, int at, const char *lead,
                        int width)
{
    int indent = (int)strlen(lead), col = at, first = 1;
    const char *p = text;
    while (*p) {
        const char *e = p;
        while (*e && *e != ' ')
            e++;
        int len = (int)(e - p);
        if (!first && col + 1 + len > width) {
            fprintf(f, "\n%s", lead);
            col = indent;
        } else if (!first) {
            fputc(' ', f);
            col++;
        }
        fwrite(p, 1, (size_t)len, f);
        col += len;
        first = 0;
        p = *e ? e + 1 : e;
    }
    fputc('\n', f);
}

void mscd_config_print_help(FILE *f)
{
    const char *lead = "                         "; /* 25 columns */
    for (size_t i = 0; i < NOPTIONS; i++) {
        const mscd_option *o = &OPTIONS[i];
        char head[64], dflt[64], range[64], text[1024];
        snprintf(head, sizeof head, "  --%s %s", o->name, o->arg);
        default_text(o, dflt, sizeof dflt);
        range_text(o, range, sizeof range);
        snprintf(text, sizeof text, "%s%s%s%s%s%s", o->help,
                 *range ? "; " : "", range, *dflt ? " (default " : "", dflt,
                 *dflt ? ")" : "");
        fprintf(f, "%-*s", (int)strlen(lead), head);
        put_wrapped(f, text, (int)strlen(lead), lead, 78);
    }
}

/* The value a config file line shows for o's default: one mscd_config_set
 * takes (else the placeholder). */
static void example_value(const mscd_option *o, char *out, size_t n)
{
    if (o->type == OPT_TEXT)
        snprintf(out, n, "%s", *o->dflt_text ? o->dflt_text : o->arg);
    else if (o->dflt == 0 && o->zero_word)
        snprintf(out, n, "%s", o->zero_word);
    else if (o->dflt >= o->lo && o->dflt <= o->hi)
        snprintf(out, n, "%lld", o->dflt);
    else
        snprintf(out, n, "%s", o->arg);
}

void mscd_config_print_file(FILE *f)
{
    fputs("# mscd configuration, as mscd --print-config writes it: one\n"
          "# \"key = value\" per line, the names of the command-line options\n"
          "# without the leading dashes; '#' starts a comment. Options given\n"
          "# on the command line override this file. Every option is here,\n"
          "# commented out at its default.\n", f);
    for (size_t i = 0; i < NOPTIONS; i++) {
        const mscd_option *o = &OPTIONS[i];
        char range[64], value[64];
        range_text(o, range, sizeof range);
        example_value(o, value, sizeof value);
        fputs("\n# ", f);
        put_wrapped(f, o->help, 2, "# ", 76);
        if (*range)
            fprintf(f, "# values: %s%s%s\n", range,
                    o->dflt_text ? "; default " : "",
                    o->dflt_text ? o->dflt_text : "");
        fprintf(f, "# %s = %s\n", o->name, value);
    }
}

void mscd_config_print_markdown(FILE *f)
{
    fputs("| option | values | default | what |\n|---|---|---|---|\n", f);
    for (size_t i = 0; i < NOPTIONS; i++) {
        const mscd_option *o = &OPTIONS[i];
        char dflt[64], range[64];
        default_text(o, dflt, sizeof dflt);
        range_text(o, range, sizeof range);
        fprintf(f, "| `--%s %s` | %s | %s | %s |\n", o->name, o->arg,
                *range ? range : "text", *dflt ? dflt : "none", o->help);
    }
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = 0;
    return s;
}

int mscd_config_load(mscd_config *c, const char *path, msc_err *err)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return msc_fail(err, MSC_EINPUT, "config file %s: %s", path,
                        strerror(errno));
    char line[CONFIG_LINE_CAP + 1];
    int lineno = 0, rc = MSC_OK, r;
    while (!rc && (r = line_read(f, line, CONFIG_LINE_CAP)) != LINE_END) {
        lineno++;
        if (r == LINE_NUL || r == LINE_LONG) {
            rc = r == LINE_NUL
                     ? msc_fail(err, MSC_EINPUT, "a NUL byte")
                     : msc_fail(err, MSC_EINPUT, "line longer than %d "
                                "characters", CONFIG_LINE_CAP);
            msc_err_prefix(err, "%s:%d", path, lineno);
            break;
        }
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        char *s = trim(line);
        if (!*s)
            continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            rc = msc_fail(err, MSC_EINPUT, "expected 'key = value', got '%s'",
                          s);
        } else {
            *eq = 0;
            char *key = trim(s), *value = trim(eq + 1);
            if (!strcmp(key, "config"))
                rc = msc_fail(err, MSC_EINPUT, "a config file cannot name "
                              "another config file");
            else
                rc = mscd_config_set(c, key, value, err);
        }
        if (rc)
            msc_err_prefix(err, "%s:%d", path, lineno);
    }
    fclose(f);
    return rc;
}
