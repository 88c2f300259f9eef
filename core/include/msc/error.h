/* Error reporting for libmsc: a status code plus a message a user can act on. */
#ifndef MSC_ERROR_H
#define MSC_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

enum msc_status {
    MSC_OK = 0,
    MSC_EINPUT = 1,     /* the input (mesh, parameters, buffer) is invalid */
    MSC_ENOMEM = 2,     /* allocation failed */
    MSC_ELIMIT = 3,     /* a configured limit was exceeded */
    MSC_ECANCELLED = 4, /* a progress callback asked to stop */
    MSC_EINTERNAL = 5   /* a bug or an unexpected library failure */
};

typedef struct msc_err {
    int code;
    char msg[512];
} msc_err;

/* Sets err (if non-NULL) and returns code, so callers can `return msc_fail(...)`. */
int msc_fail(msc_err *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefixes the message already in err with "prefix: " (e.g. the file name). */
void msc_err_prefix(msc_err *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* A status code in words ("invalid input", "out of memory", ...): a static
 * string, "internal error" for codes not listed above. */
const char *msc_status_name(int code);

#ifdef __cplusplus
}
#endif

#endif
