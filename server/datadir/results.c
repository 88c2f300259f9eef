/* Loading a stored result (results.h). */
#include "datadir/results.h"

#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "datadir/blobs.h"

int results_load(const char *data_dir, const char *id, const char *sha256,
                 Msc__Result **out, int *missing, msc_err *err)
{
    *out = NULL;
    char path[PATH_MAX];
    unsigned char *buf = NULL;
    size_t len = 0;
    int rc = blobs_result_path(data_dir, id, path, sizeof path, err);
    if (!rc)
        rc = blobs_read(path, UINT32_MAX, &buf, &len, missing, err);
    if (rc)
        return rc;
    unsigned char want[MSC_SHA256_LEN], got[MSC_SHA256_LEN];
    if (!msc_sha256_unhex(sha256, want)) {
        msc_sha256_buf(buf, len, got);
        if (memcmp(want, got, MSC_SHA256_LEN)) {
            free(buf);
            return msc_fail(err, MSC_EINPUT, "its bytes are not the ones "
                            "stored when the job finished (SHA-256 differs)");
        }
    }
    Msc__Result *r = msc__result__unpack(NULL, len, buf);
    free(buf);
    if (!r)
        return msc_fail(err, MSC_EINPUT, "not an msc.Result");
    if (!r->job_id || strcmp(r->job_id, id)) {
        msc__result__free_unpacked(r, NULL);
        return msc_fail(err, MSC_EINPUT, "it is the result of another job");
    }
    *out = r;
    return MSC_OK;
}
