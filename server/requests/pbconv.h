/* Conversions between core structs and the protobuf messages of
 * proto/msc.proto: parameters both ways, and a finished job's profiles and
 * msc_result packed as an Msc__Result (the bytes mscd stores in
 * DATA/results and msc-run writes for comparison). */
#ifndef MSCD_PBCONV_H
#define MSCD_PBCONV_H

#include <stddef.h>

#include "msc.pb-c.h"
#include "msc/pipeline.h"
#include "requests/shape_warnings.h"

/* in may be NULL (all defaults). Unset fields already hold the .proto
 * defaults after unpacking; values beyond int range become INT_MAX so that
 * msc_params_check refuses them by name. */
void pbconv_params_to_core(const Msc__Params *in, msc_params *out);
/* Every field set. Returns NULL when out of memory; free with
 * msc__params__free_unpacked(p, NULL). */
Msc__Params *pbconv_params_from_core(const msc_params *p);

typedef struct pbconv_job {
    const char *id;
    const char *name;                   /* NULL or "" : none */
    msc_params params;
    int M;
    const char *const *names;           /* M shape names */
    const unsigned char *const *sha256; /* M digests of 32 bytes */
    const msc_profile *const *P;        /* M profiles */
    const shape_warnings *warnings;     /* M, or NULL: none */
    const msc_result *result;
    msc_timing timing;
    int profiles_hit, profiles_computed;
} pbconv_job;

/* Packs the Result of proto/README.md "Results"; *buf is malloc'ed. */
int pbconv_result_pack(const pbconv_job *job, unsigned char **buf,
                       size_t *len, msc_err *err);

#endif
