/* Test helper: a synthetic collection through stages 1 and 2. */
#include "synth_stages.h"

#include <stdlib.h>
#include <string.h>

#include "msc/pipeline.h"
#include "msc/parallel.h"

typedef struct profile_job {
    synth_stages *s;
    msc_profile_params pp;
} profile_job;

static int profile_one(void *ctx, int k, msc_err *err)
{
    profile_job *j = ctx;
    int rc = msc_profile_compute(&j->s->c.shape[k].mesh, &j->pp,
                                 &j->s->prof[k], err);
    if (rc)
        msc_err_prefix(err, "profile of shape %d", k);
    return rc;
}

int synth_stages_run(const msc_synth_params *p, int n_samples, int R,
                     int nthreads, synth_stages *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    int rc = msc_synth_generate(p, &out->c, err);
    if (rc)
        return rc;
    int M = out->M = p->n_shapes;
    out->prof = calloc((size_t)M, sizeof *out->prof);
    out->P = calloc((size_t)M, sizeof *out->P);
    out->G = calloc((size_t)(M > 1 ? M - 1 : 1), sizeof *out->G);
    if (!out->prof || !out->P || !out->G) {
        synth_stages_free(out);
        return msc_fail(err, MSC_ENOMEM, "synth stages: out of memory");
    }
    for (int k = 0; k < M; k++)
        out->P[k] = &out->prof[k];
    profile_job job = {.s = out,
                       .pp = {.n_ext = out->c.n_tips, .n_samples = n_samples,
                              .geodesic = MSC_GEODESIC_FMM, .keep_fields = 1}};
    rc = msc_parallel_for(M, nthreads, profile_one, &job, MSC_STAGE_PROFILE,
                          NULL, err);
    if (!rc)
        rc = msc_graph_all(out->P, M, R, NULL, nthreads, NULL, out->G, err);
    if (rc) {
        synth_stages_free(out);
        return rc;
    }
    out->gt = out->c.same_connectivity ? NULL : out->c.gt;
    return MSC_OK;
}

void synth_stages_free(synth_stages *s)
{
    if (s->G)
        for (int m = 0; m < s->M - 1; m++)
            msc_pair_graph_free(&s->G[m]);
    if (s->prof)
        for (int k = 0; k < s->M; k++)
            msc_profile_free(&s->prof[k]);
    free(s->G);
    free(s->prof);
    free(s->P);
    msc_synth_free(&s->c);
    memset(s, 0, sizeof *s);
}
