/* A finished job's stored result, DATA/results/JOB.pb (the scheduler writes
 * it): loaded and verified against the digest recorded when the job
 * finished, by fetch and the other result requests and by mscd --check. */
#ifndef MSCD_RESULTS_H
#define MSCD_RESULTS_H

#include "msc.pb-c.h"
#include "msc/error.h"

/* Reads, checks and unpacks the result of job id: sha256 (hex; "" for
 * results stored before digests were recorded, then unchecked) must match
 * the file's bytes, which must be an msc.Result of this job. *missing = 1
 * when there is no file (may be NULL). The message says what is wrong. */
int results_load(const char *data_dir, const char *id, const char *sha256,
                 Msc__Result **out, int *missing, msc_err *err);

#endif
