/* Lines, tokens and numbers of the text mesh formats, read exactly as
 * OpenMesh's C++ streams read them, so the guards accept only what OpenMesh
 * will parse the same way. */
#include "meshio/mesh_read.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* The C locale's isspace without '\n', which ends lines. */
static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

int msc__text_line(msc_text *t, const char **s, const char **e)
{
    if (t->p >= t->end)
        return 0;
    const char *nl = memchr(t->p, '\n', (size_t)(t->end - t->p));
    *s = t->p;
    *e = nl ? nl : t->end;
    t->p = nl ? nl + 1 : t->end;
    t->line++;
    return 1;
}

int msc__text_nonblank(msc_text *t, const char **s, const char **e)
{
    while (msc__text_line(t, s, e)) {
        const char *p = *s;
        while (p < *e && is_blank(*p))
            p++;
        if (p < *e)
            return 1;
    }
    return 0;
}

int msc__text_token(const char **s, const char *e, const char **tok, size_t *n)
{
    const char *p = *s;
    while (p < e && is_blank(*p))
        p++;
    if (p == e) {
        *s = p;
        return 0;
    }
    *tok = p;
    while (p < e && !is_blank(*p))
        p++;
    *n = (size_t)(p - *tok);
    *s = p;
    return 1;
}

void msc__text_show(char *dst, size_t cap, const char *tok, size_t n)
{
    size_t k = n < cap - 1 ? n : cap - 1;
    for (size_t i = 0; i < k; i++)
        dst[i] = tok[i] > 0x20 && tok[i] < 0x7f ? tok[i] : '?';
    dst[k] = 0;
    if (k < n && k >= 3)
        memcpy(dst + k - 3, "...", 3);
}

/* "nan", "inf", "infinity" in any case, after an optional sign: numbers to
 * strtof, not to C++ streams, and non-finite either way. */
static int is_nonfinite_word(const char *p, size_t n)
{
    if (n && (*p == '+' || *p == '-'))
        p++, n--;
    return (n == 3 && (strncasecmp(p, "nan", 3) == 0 || strncasecmp(p, "inf", 3) == 0)) ||
           (n == 8 && strncasecmp(p, "infinity", 8) == 0);
}

/* [+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?, all of it. */
static int is_decimal(const char *p, size_t n)
{
    size_t i = 0, mantissa = 0;
    if (i < n && (p[i] == '+' || p[i] == '-'))
        i++;
    while (i < n && is_digit(p[i]))
        i++, mantissa++;
    if (i < n && p[i] == '.') {
        i++;
        while (i < n && is_digit(p[i]))
            i++, mantissa++;
    }
    if (!mantissa)
        return 0;
    if (i < n && (p[i] == 'e' || p[i] == 'E')) {
        size_t exp = 0;
        i++;
        if (i < n && (p[i] == '+' || p[i] == '-'))
            i++;
        while (i < n && is_digit(p[i]))
            i++, exp++;
        if (!exp)
            return 0;
    }
    return i == n;
}

int msc__parse_float(const char *tok, size_t n, float *v)
{
    char tmp[256];
    if (is_nonfinite_word(tok, n))
        return MSC_NUM_NONFINITE;
    if (!is_decimal(tok, n) || n >= sizeof tmp)
        return MSC_NUM_BAD;
    memcpy(tmp, tok, n);
    tmp[n] = 0;
    /* strtof is what libstdc++'s num_get calls; it overflows to +-HUGE_VALF
     * exactly when `stream >> float` fails. (Both follow the C locale, which
     * libmsc never changes.) */
    *v = strtof(tmp, NULL);
    return isinf(*v) ? MSC_NUM_NONFINITE : MSC_NUM_OK;
}

int msc__parse_int(const char *tok, size_t n, long long *v)
{
    const long long cap = 1LL << 40;
    size_t i = 0;
    int neg = 0;
    long long x = 0;
    if (n && (tok[0] == '+' || tok[0] == '-'))
        neg = tok[0] == '-', i++;
    if (i == n)
        return MSC_NUM_BAD;
    for (; i < n; i++) {
        if (!is_digit(tok[i]))
            return MSC_NUM_BAD;
        if (x < cap)
            x = x * 10 + (tok[i] - '0');
    }
    if (x > cap)
        x = cap;
    *v = neg ? -x : x;
    return MSC_NUM_OK;
}

int msc__text_coord(const char *tok, size_t n, long line, long vertex, msc_err *err)
{
    char shown[40];
    float v;
    int r = msc__parse_float(tok, n, &v);
    if (r == MSC_NUM_OK)
        return MSC_OK;
    msc__text_show(shown, sizeof shown, tok, n);
    if (r == MSC_NUM_NONFINITE)
        return msc_fail(err, MSC_EINPUT, "line %ld: vertex %ld has a non-finite coordinate "
                        "(%s); coordinates must be finite single-precision numbers",
                        line, vertex, shown);
    return msc_fail(err, MSC_EINPUT, "line %ld: vertex %ld: expected a coordinate, found '%s'",
                    line, vertex, shown);
}

int msc__text_int(const char *tok, size_t n, long line, long long *v, msc_err *err)
{
    char shown[40];
    if (msc__parse_int(tok, n, v) == MSC_NUM_OK)
        return MSC_OK;
    msc__text_show(shown, sizeof shown, tok, n);
    return msc_fail(err, MSC_EINPUT, "line %ld: expected an integer, found '%s'", line, shown);
}

int msc__text_face_size(const char *tok, size_t n, long line, long face, long *k,
                        msc_err *err)
{
    long long v;
    int rc = msc__text_int(tok, n, line, &v, err);
    if (!rc && (rc = msc__check_face_size(v, face, err)))
        msc_err_prefix(err, "line %ld", line);
    *k = (long)v;
    return rc;
}

int msc__text_index(const char *tok, size_t n, long line, long face, long nv, long *idx,
                    msc_err *err)
{
    long long v;
    int rc = msc__text_int(tok, n, line, &v, err);
    if (!rc && (v < 0 || v >= nv)) {
        rc = msc__fail_bad_index(err, face, v, nv);
        msc_err_prefix(err, "line %ld", line);
    }
    *idx = (long)v;
    return rc;
}
