/* Error reporting for libmsc: filling and prefixing msc_err messages. */
#include "msc/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int msc_fail(msc_err *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->code = code;
    }
    return code;
}

void msc_err_prefix(msc_err *err, const char *fmt, ...)
{
    if (!err)
        return;
    char head[256], old[sizeof err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    snprintf(err->msg, sizeof err->msg, "%.200s: %.300s", head, old);
}

const char *msc_status_name(int code)
{
    switch (code) {
    case MSC_OK: return "ok";
    case MSC_EINPUT: return "invalid input";
    case MSC_ENOMEM: return "out of memory";
    case MSC_ELIMIT: return "limit exceeded";
    case MSC_ECANCELLED: return "cancelled";
    default: return "internal error";
    }
}
