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

/* "METHOD_" for the enum Method, "JOB_STATE_" for JobState: the prefix
 * msc.proto gives each value (its enum's name in upper snake case). */
static void enum_prefix(const ProtobufCEnumDescriptor *desc, char *buf, size_t buflen)
{
    const char *s = desc->short_name;
    size_t k = 0;
    for (size_t i = 0; s[i] && k + 3 < buflen; i++) {
        if (i > 0 && isupper((unsigned char)s[i]))
            buf[k++] = '_';
        buf[k++] = (char)toupper((unsigned char)s[i]);
    }
    buf[k++] = '_';
    buf[k] = '\0';
}

const char *msc_client_enum_name(const ProtobufCEnumDescriptor *desc, int value,
                                 const char *strip, char *buf, size_t buflen)
{
    (void)strip;
    const ProtobufCEnumValue *v = protobuf_c_enum_descriptor_get_value(desc, value);
    if (!v || buflen == 0)
        return NULL;
    char prefix[64];
    enum_prefix(desc, prefix, sizeof prefix);
    const char *name = v->name;
    size_t sl = strlen(prefix);
    if (strncmp(name, prefix, sl) == 0)
        name += sl;
    size_t i = 0;
    for (; name[i] && i + 1 < buflen; i++)
        buf[i] = (char)tolower((unsigned char)name[i]);
    buf[i] = '\0';
    return buf;
}

int msc_client_enum_value(const ProtobufCEnumDescriptor *desc, const char *name,
                          int *out)
{
    char full[128];
    enum_prefix(desc, full, sizeof full);
    size_t k = strlen(full), n = strlen(name);
    if (n == 0 || k + n >= sizeof full)
        return -1;
    for (size_t i = 0; i <= n; i++)
        full[k + i] = (char)toupper((unsigned char)name[i]);
    const ProtobufCEnumValue *v = protobuf_c_enum_descriptor_get_value_by_name(desc, full);
    if (!v)
        return -1;
    *out = v->value;
    return 0;
}
