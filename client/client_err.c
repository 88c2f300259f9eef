/* Client error messages and the text helpers that keep what the network
 * sends safe to show a user. */
#include "msc_client.h"

#include <ctype.h>
#include <stdarg.h>
#include <string.h>

int msc_client_fail(msc_client_err *err, int status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->status = status;
        err->server_code = 0;
    }
    return status;
}

void msc_client_err_prefix(msc_client_err *err, const char *fmt, ...)
{
    if (!err)
        return;
    char prefix[256], old[sizeof err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    snprintf(err->msg, sizeof err->msg, "%.200s: %.300s", prefix, old);
}

/* Replaces C0 controls, DEL and the UTF-8 encodings of C1 controls (0xC2
 * 0x80..0x9F, which some terminals obey); other UTF-8 is kept so file names
 * in messages stay readable. */
void msc_client_sanitize(const char *s, char *out, size_t outlen)
{
    if (outlen == 0)
        return;
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)(s ? s : "");
         *p && o + 1 < outlen; p++) {
        if (p[0] == 0xC2 && p[1] >= 0x80 && p[1] <= 0x9F) {
            out[o++] = '?';
            p++;
        } else if (*p < 0x20 || *p == 0x7F) {
            out[o++] = '?';
        } else {
            out[o++] = (char)*p;
        }
    }
    out[o] = '\0';
}

const char *msc_client_enum_name(const ProtobufCEnumDescriptor *desc, int value,
                                 const char *strip, char *buf, size_t buflen)
{
    const ProtobufCEnumValue *v = protobuf_c_enum_descriptor_get_value(desc, value);
    if (!v || buflen == 0)
        return NULL;
    const char *name = v->name;
    size_t sl = strip ? strlen(strip) : 0;
    if (sl && strncmp(name, strip, sl) == 0)
        name += sl;
    size_t i = 0;
    for (; name[i] && i + 1 < buflen; i++)
        buf[i] = (char)tolower((unsigned char)name[i]);
    buf[i] = '\0';
    return buf;
}
