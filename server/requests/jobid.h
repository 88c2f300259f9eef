/* New job ids: "j" and 26 base32 characters from 130 bits of getrandom(),
 * so an id says nothing about other jobs and cannot be guessed. */
#ifndef MSCD_JOBID_H
#define MSCD_JOBID_H

#include "msc/error.h"
#include "db/store.h"

#define JOBID_LEN 27 /* "j" + 26 characters */

/* Writes a fresh id (JOBID_LEN characters and a NUL) into id. Fails only
 * when the kernel gives no randomness. */
int jobid_new(char id[MSCD_JOB_ID_MAX], msc_err *err);

#endif
