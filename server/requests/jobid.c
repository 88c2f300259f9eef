/* Random job ids (jobid.h). The alphabet is RFC 4648 base32 in lower case:
 * letters and digits only, so every id keeps the protocol's job-id rule
 * (msc_job_id_ok) and is a safe file name (results, vertex maps). */
#include "requests/jobid.h"

#include <errno.h>
#include <string.h>
#include <sys/random.h>

#include "text_rules.h"

#define RANDOM_BYTES 17 /* 136 bits; 26 characters take 130 of them */

_Static_assert(JOBID_LEN < MSCD_JOB_ID_MAX, "a job id fits store_job.id");
_Static_assert(JOBID_LEN <= MSC_JOB_ID_MAX_BYTES, "a job id keeps the rule");

static int fill_random(unsigned char *buf, size_t n)
{
    size_t got = 0;
    while (got < n) {
        ssize_t r = getrandom(buf + got, n - got, 0);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            return -1;
        got += (size_t)r;
    }
    return 0;
}

int jobid_new(char id[MSCD_JOB_ID_MAX], msc_err *err)
{
    static const char b32[] = "abcdefghijklmnopqrstuvwxyz234567";
    unsigned char r[RANDOM_BYTES];
    if (fill_random(r, sizeof r))
        return msc_fail(err, MSC_EINTERNAL, "getrandom: %s", strerror(errno));
    id[0] = 'j';
    /* 5 bits per character, read from the bytes in order */
    for (int i = 0; i < JOBID_LEN - 1; i++) {
        int bit = 5 * i, byte = bit / 8, shift = bit % 8;
        unsigned v = (unsigned)r[byte] << 8 |
                     (byte + 1 < RANDOM_BYTES ? r[byte + 1] : 0);
        id[1 + i] = b32[(v >> (11 - shift)) & 31];
    }
    id[JOBID_LEN] = '\0';
    return MSC_OK;
}
