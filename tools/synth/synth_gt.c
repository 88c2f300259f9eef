/* The ground-truth text file of synthetic collections (format in synth.h):
 * writing it, and parsing it without trusting any count or index in it. */
#include "synth/synth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GT_MAGIC "msc-gt 1"

int msc_synth_gt_format(const int *to_ref, int nv, const int *from_ref, int nref,
                        char **buf, size_t *len, msc_err *err)
{
    /* 11 digits and a newline per entry at most, plus the header. */
    size_t cap = 64 + 12 * ((size_t)nv + (size_t)nref), n = 0;
    char *s = malloc(cap);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "ground truth: out of memory");
    n += (size_t)snprintf(s, cap, GT_MAGIC " %d %d\n", nv, nref);
    for (int v = 0; v < nv; v++)
        n += (size_t)snprintf(s + n, cap - n, "%d\n", to_ref[v]);
    for (int r = 0; r < nref; r++)
        n += (size_t)snprintf(s + n, cap - n, "%d\n", from_ref[r]);
    *buf = s;
    *len = n;
    return MSC_OK;
}

typedef struct cursor {
    const char *p, *end;
} cursor;

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/* Next whitespace-separated token as a decimal integer in [0, bound);
 * -1 if missing, -2 if not digits, -3 if out of range. */
static int next_int(cursor *c, long long bound, int *out)
{
    while (c->p < c->end && is_space(*c->p))
        c->p++;
    if (c->p == c->end)
        return -1;
    long long x = 0;
    const char *start = c->p;
    while (c->p < c->end && !is_space(*c->p)) {
        if (*c->p < '0' || *c->p > '9')
            return -2;
        if (x < bound)
            x = 10 * x + (*c->p - '0');
        c->p++;
    }
    if (c->p - start > 12 || x >= bound)
        return -3;
    *out = (int)x;
    return 0;
}

static int read_array(cursor *c, int n, long long bound, const char *what, int *out,
                      msc_err *err)
{
    for (int i = 0; i < n; i++) {
        int rc = next_int(c, bound, &out[i]);
        if (rc == -1)
            return msc_fail(err, MSC_EINPUT, "ground truth: file ends at %s[%d] of %d", what, i, n);
        if (rc == -2)
            return msc_fail(err, MSC_EINPUT, "ground truth: %s[%d] is not a decimal integer", what, i);
        if (rc == -3)
            return msc_fail(err, MSC_EINPUT, "ground truth: %s[%d] is not an index below %lld",
                            what, i, bound);
    }
    return MSC_OK;
}

int msc_synth_gt_parse(const char *buf, size_t len, int **to_ref, int *nv,
                       int **from_ref, int *nref, msc_err *err)
{
    size_t ml = strlen(GT_MAGIC);
    if (len < ml + 1 || memcmp(buf, GT_MAGIC, ml) != 0 || (buf[ml] != ' ' && buf[ml] != '\t'))
        return msc_fail(err, MSC_EINPUT, "ground truth: does not start with \"" GT_MAGIC " NV NREF\"");
    cursor c = {buf + ml, buf + len};
    /* Each entry takes two bytes at least, which bounds both counts. */
    long long most = (long long)(len / 2) + 1;
    int n, m;
    if (next_int(&c, most, &n) || next_int(&c, most, &m) || n < 1 || m < 1)
        return msc_fail(err, MSC_EINPUT,
                        "ground truth: header needs two positive counts that the file can hold");
    if ((long long)n + m > (long long)(c.end - c.p) / 2 + 1)
        return msc_fail(err, MSC_EINPUT,
                        "ground truth: header announces %d + %d entries, more than %zu bytes hold",
                        n, m, len);
    int *to = malloc((size_t)n * sizeof *to), *from = malloc((size_t)m * sizeof *from);
    if (!to || !from) {
        free(to);
        free(from);
        return msc_fail(err, MSC_ENOMEM, "ground truth: out of memory");
    }
    int rc = read_array(&c, n, m, "to_ref", to, err);
    if (!rc)
        rc = read_array(&c, m, n, "from_ref", from, err);
    while (!rc && c.p < c.end && is_space(*c.p))
        c.p++;
    if (!rc && c.p != c.end)
        rc = msc_fail(err, MSC_EINPUT, "ground truth: text after the %d + %d entries", n, m);
    if (rc) {
        free(to);
        free(from);
        return rc;
    }
    *to_ref = to;
    *from_ref = from;
    *nv = n;
    *nref = m;
    return MSC_OK;
}
