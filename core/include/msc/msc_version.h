/* The msc release number, kept here and nowhere else: libmsc's
 * msc_version(), the Version of the installed msc.pc (the Makefile reads the
 * three numbers below) and, through proto/version.h, the --version and hello
 * of mscd and msc-client. */
#ifndef MSC_MSC_VERSION_H
#define MSC_MSC_VERSION_H

#define MSC_VERSION_MAJOR 0
#define MSC_VERSION_MINOR 1
#define MSC_VERSION_PATCH 0

/* "MAJOR.MINOR.PATCH" as one string literal, so it can be pasted into
 * others ("msc-client " MSC_VERSION). */
#define MSC_VERSION_STR_(x) #x
#define MSC_VERSION_STR(x) MSC_VERSION_STR_(x)
#define MSC_VERSION                                                        \
    MSC_VERSION_STR(MSC_VERSION_MAJOR) "." MSC_VERSION_STR(MSC_VERSION_MINOR) \
    "." MSC_VERSION_STR(MSC_VERSION_PATCH)

/* The version as one number for #if tests (0.1.0 is 100). */
#define MSC_VERSION_NUMBER \
    (MSC_VERSION_MAJOR * 10000 + MSC_VERSION_MINOR * 100 + MSC_VERSION_PATCH)

#ifdef __cplusplus
extern "C" {
#endif

/* MSC_VERSION of the library linked, which may differ from the header's when
 * a program is linked against another build. */
const char *msc_version(void);

#ifdef __cplusplus
}
#endif

#endif
