/* OpenBLAS's own threading turned off at run time (blas_single_thread.h). */
#include "msc/blas_single_thread.h"

#include <dlfcn.h>

void msc_blas_single_thread(void)
{
    void (*set)(int);
    /* dlsym returns an object pointer; POSIX promises it converts. */
    *(void **)&set = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    if (set)
        set(1);
}

int msc_blas_is_single_thread(void)
{
    int (*get)(void);
    *(void **)&get = dlsym(RTLD_DEFAULT, "openblas_get_num_threads");
    return !get || get() <= 1;
}
