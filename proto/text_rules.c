/* UTF-8, name and job-id checks of the protocol's text rules (text_rules.h). One
 * implementation for both ends, so what msc-client lets through is what
 * mscd accepts. */
#include "text_rules.h"

#include <string.h>

int msc_utf8_seq_len(const unsigned char *s, size_t avail)
{
    if (avail == 0)
        return 0;
    int n = s[0] < 0x80 ? 1 : (s[0] & 0xe0) == 0xc0 ? 2
          : (s[0] & 0xf0) == 0xe0 ? 3 : (s[0] & 0xf8) == 0xf0 ? 4 : 0;
    if (n == 0 || (size_t)n > avail)
        return 0;
    for (int i = 1; i < n; i++)
        if ((s[i] & 0xc0) != 0x80)
            return 0;
    /* overlong forms, UTF-16 surrogates, beyond U+10FFFF */
    if ((n == 2 && s[0] < 0xc2) || (s[0] == 0xe0 && s[1] < 0xa0) ||
        (s[0] == 0xed && s[1] >= 0xa0) || (s[0] == 0xf0 && s[1] < 0x90) ||
        (s[0] == 0xf4 && s[1] >= 0x90) || s[0] > 0xf4)
        return 0;
    return n;
}

size_t msc_text_first_bad(const unsigned char *s, size_t len, int *nul)
{
    size_t i = 0;
    if (nul)
        *nul = 0;
    while (i < len) {
        if (s[i] == 0) {
            if (nul)
                *nul = 1;
            return i;
        }
        int k = msc_utf8_seq_len(s + i, len - i);
        if (!k)
            return i;
        i += (size_t)k;
    }
    return len;
}

int msc_name_ok(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n > MSC_NAME_MAX_BYTES)
        return 0;
    for (size_t i = 0; i < n;) {
        const unsigned char *p = (const unsigned char *)s + i;
        int k = msc_utf8_seq_len(p, n - i);
        if (!k || (k == 1 && (*p < 0x20 || *p == 0x7f)))
            return 0;
        i += (size_t)k;
    }
    return 1;
}

int msc_job_id_ok(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n > MSC_JOB_ID_MAX_BYTES)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
              (c >= '0' && c <= '9') || c == '_' || c == '-'))
            return 0;
    }
    return 1;
}
