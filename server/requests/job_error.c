/* Job failure codes (see job_error.h). */
#include "requests/job_error.h"

#include "msc/error.h"

int job_error_classify(int status, int phase)
{
    switch (status) {
    case MSC_ECANCELLED: return JOB_ERROR_CANCELLED;
    case MSC_ENOMEM: return JOB_ERROR_RESOURCES;
    case MSC_ELIMIT: return JOB_ERROR_LIMIT;
    case MSC_EINPUT:
        /* Meshes were checked at upload and parameters at submit: what is
         * still refused in stage 1 is a shape's mesh for these parameters
         * (too few vertices for N-hat, ...), later the parameters for the
         * collection. Reading the job, its records are the store's. */
        return phase == JOB_PHASE_PROFILE ? JOB_ERROR_INVALID_MESH
             : phase == JOB_PHASE_MATCH ? JOB_ERROR_INVALID_PARAMS
             : JOB_ERROR_STORE;
    default:
        /* In stage 1 an unexpected failure is reading a stored mesh (gone,
         * damaged) or writing its profile; the result is a stored file
         * too. Stages 2-3 only compute. */
        return phase == JOB_PHASE_MATCH ? JOB_ERROR_INTERNAL
                                        : JOB_ERROR_STORE;
    }
}

const char *job_error_name(int code)
{
    switch (code) {
    case JOB_ERROR_NONE: return "none";
    case JOB_ERROR_INVALID_MESH: return "invalid_mesh";
    case JOB_ERROR_INVALID_PARAMS: return "invalid_params";
    case JOB_ERROR_LIMIT: return "limit";
    case JOB_ERROR_CANCELLED: return "cancelled";
    case JOB_ERROR_INTERNAL: return "internal";
    case JOB_ERROR_STORE: return "store";
    case JOB_ERROR_RESOURCES: return "resources";
    default: return "unknown";
    }
}

int job_error_retryable(int code)
{
    switch (code) {
    case JOB_ERROR_CANCELLED:
    case JOB_ERROR_STORE:
    case JOB_ERROR_RESOURCES:
        return 1;
    default:
        return 0;
    }
}
