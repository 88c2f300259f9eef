/* mscd's settings. The config file and the command line go through the same
 * mscd_config_set, so they cannot drift apart. */
#include "daemon/config.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "frame.h"
#include "net/line_read.h"
#include "msc/mesh.h"
#include "msc/vertex_map.h"

/* Room for any option and value (paths, connection strings) on one line. */
#define CONFIG_LINE_CAP 4096

void mscd_config_default(mscd_config *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->listen, sizeof c->listen, "%s", MSCD_DEFAULT_LISTEN);
    c->max_frame = MSC_DEFAULT_MAX_FRAME;
    c->max_vertices = MSC_DEFAULT_MAX_VERTICES;
    c->max_shapes = MSCD_DEFAULT_MAX_SHAPES;
    c->max_connections = MSCD_DEFAULT_MAX_CONNECTIONS;
    c->idle_timeout_s = MSCD_DEFAULT_IDLE_TIMEOUT_S;
    c->gc_grace_s = MSCD_DEFAULT_GC_GRACE_S;
    c->hello_timeout_s = MSCD_DEFAULT_HELLO_TIMEOUT_S;
    c->frame_timeout_s = MSCD_DEFAULT_FRAME_TIMEOUT_S;
    c->frame_min_rate = MSCD_DEFAULT_FRAME_MIN_RATE;
    c->frame_memory = MSCD_DEFAULT_FRAME_MEMORY;
    c->lease_s = MSCD_DEFAULT_LEASE_S;
}

static int set_int(long long *out, const char *key, const char *value,
                   long long lo, long long hi, msc_err *err)
{
    char *end;
    errno = 0;
    long long v = strtoll(value, &end, 10);
    if (errno || end == value || *end || v < lo || v > hi)
        return msc_fail(err, MSC_EINPUT, "%s = '%s': must be an integer in "
                        "%lld..%lld", key, value, lo, hi);
    *out = v;
    return MSC_OK;
}

static int set_path(char *dst, size_t n, const char *key, const char *value,
                    msc_err *err)
{
    if (!*value || strlen(value) >= n)
        return msc_fail(err, MSC_EINPUT, "%s: the path must be 1..%zu "
                        "characters", key, n - 1);
    memcpy(dst, value, strlen(value) + 1);
    return MSC_OK;
}

int mscd_config_set(mscd_config *c, const char *key, const char *value,
                    msc_err *err)
{
    long long v = 0;
    int rc;
    if (!strcmp(key, "listen"))
        return set_path(c->listen, sizeof c->listen, key, value, err);
    if (!strcmp(key, "data-dir"))
        return set_path(c->data_dir, sizeof c->data_dir, key, value, err);
    if (!strcmp(key, "token-file"))
        return set_path(c->token_file, sizeof c->token_file, key, value, err);
    if (!strcmp(key, "ready-file"))
        return set_path(c->ready_file, sizeof c->ready_file, key, value, err);
    if (!strcmp(key, "database"))
        return set_path(c->database, sizeof c->database, key, value, err);
    if (!strcmp(key, "worker-name"))
        return set_path(c->worker_name, sizeof c->worker_name, key, value,
                        err);
    if (!strcmp(key, "lease")) {
        if (!(rc = set_int(&v, key, value, 1, 3600, err)))
            c->lease_s = (int)v;
        return rc;
    }
    if (!strcmp(key, "workers")) {
        if (!(rc = set_int(&v, key, value, 1, 256, err)))
            c->workers = (int)v;
        return rc;
    }
    if (!strcmp(key, "max-frame")) {
        if (!(rc = set_int(&v, key, value, 1024, UINT32_MAX, err)))
            c->max_frame = (uint32_t)v;
        return rc;
    }
    if (!strcmp(key, "max-vertices")) {
        if (!(rc = set_int(&v, key, value, 3, INT_MAX, err)))
            c->max_vertices = (int)v;
        return rc;
    }
    if (!strcmp(key, "vertex-basis")) {
        if (!strcmp(value, "auto")) {
            c->vertex_basis = 0;
            return MSC_OK;
        }
        if (set_int(&v, key, value, MSC_VMAP_SPECTRUM_MIN,
                    MSC_VMAP_SPECTRUM_MAX, err))
            return msc_fail(err, MSC_EINPUT, "%s = '%s': must be auto or an "
                            "integer in %d..%d", key, value,
                            MSC_VMAP_SPECTRUM_MIN, MSC_VMAP_SPECTRUM_MAX);
        c->vertex_basis = (int)v;
        return MSC_OK;
    }
    if (!strcmp(key, "max-shapes")) {
        if (!(rc = set_int(&v, key, value, 2, MSCD_DEFAULT_MAX_SHAPES, err)))
            c->max_shapes = (int)v;
        return rc;
    }
    if (!strcmp(key, "max-connections")) {
        if (!(rc = set_int(&v, key, value, 1, 100000, err)))
            c->max_connections = (int)v;
        return rc;
    }
    if (!strcmp(key, "idle-timeout")) {
        if (!(rc = set_int(&v, key, value, 1, 86400, err)))
            c->idle_timeout_s = (int)v;
        return rc;
    }
    if (!strcmp(key, "keep-days")) {
        if (!(rc = set_int(&v, key, value, 0, 36500, err)))
            c->keep_days = (int)v;
        return rc;
    }
    if (!strcmp(key, "max-store-bytes")) {
        if (!(rc = set_int(&v, key, value, 0, LLONG_MAX, err)))
            c->max_store_bytes = v;
        return rc;
    }
    if (!strcmp(key, "gc-grace")) {
        if (!(rc = set_int(&v, key, value, 0, 30 * 86400, err)))
            c->gc_grace_s = (int)v;
        return rc;
    }
    if (!strcmp(key, "hello-timeout")) {
        if (!(rc = set_int(&v, key, value, 1, 3600, err)))
            c->hello_timeout_s = (int)v;
        return rc;
    }
    if (!strcmp(key, "frame-timeout")) {
        if (!(rc = set_int(&v, key, value, 1, 86400, err)))
            c->frame_timeout_s = (int)v;
        return rc;
    }
    if (!strcmp(key, "frame-min-rate")) {
        if (!(rc = set_int(&v, key, value, 1, UINT32_MAX, err)))
            c->frame_min_rate = (uint32_t)v;
        return rc;
    }
    if (!strcmp(key, "frame-memory")) {
        if (!(rc = set_int(&v, key, value, 1ll << 20, 1ll << 50, err)))
            c->frame_memory = (uint64_t)v;
        return rc;
    }
    return msc_fail(err, MSC_EINPUT, "unknown option '%s' (mscd --help lists "
                    "them)", key);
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
