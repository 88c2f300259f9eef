/* Why a job did not finish, as a code a pipeline can act on (msc.proto's
 * JobError, JobStatus.error_code), and whether submitting the same
 * collection again can help (JobStatus.retryable). The store keeps the
 * code; retryable is derived from it here, one table for every answer. */
#ifndef MSCD_JOB_ERROR_H
#define MSCD_JOB_ERROR_H

/* The values of Msc__JobError. */
enum mscd_job_error {
    JOB_ERROR_NONE = 0,           /* not failed, or failed before schema 5 */
    JOB_ERROR_INVALID_MESH = 1,
    JOB_ERROR_INVALID_PARAMS = 2,
    JOB_ERROR_LIMIT = 3,
    JOB_ERROR_CANCELLED = 4,
    JOB_ERROR_INTERNAL = 5,
    JOB_ERROR_STORE = 6,
    JOB_ERROR_RESOURCES = 7
};

/* Where in a job a failure happened: the same status means different
 * things before, in and after the per-shape stage. */
enum mscd_job_phase {
    JOB_PHASE_LOAD,     /* reading the job from the database */
    JOB_PHASE_PROFILE,  /* stage 1: each shape's mesh and profile */
    JOB_PHASE_MATCH,    /* stages 2-3 over the profiles */
    JOB_PHASE_SAVE      /* writing the result */
};

/* The code for a core status (enum msc_status, not MSC_OK) in a phase. */
int job_error_classify(int status, int phase);

/* "invalid_mesh" for JOB_ERROR_INVALID_MESH, for logs. */
const char *job_error_name(int code);

/* 1 when resubmitting can succeed (cancelled; a stored mesh lost, which the
 * client's next submit uploads again; out of memory, which may be gone by
 * then), 0 when the same collection and parameters fail again: its mesh,
 * its parameters, a limit, or an internal failure of the computation,
 * which is deterministic. */
int job_error_retryable(int code);

#endif
