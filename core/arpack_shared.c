/* The ARPACK lock, workspace and BLAS threading (arpack_shared.h). */
#include "arpack_shared.h"

#include "lanczos.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static pthread_mutex_t arpack_lock = PTHREAD_MUTEX_INITIALIZER;

void msc_arpack_lock(void)
{
    pthread_mutex_lock(&arpack_lock);
}

void msc_arpack_unlock(void)
{
    pthread_mutex_unlock(&arpack_lock);
}

void msc_blas_single_thread(void)
{
    void (*set)(int);
    /* dlsym returns an object pointer; POSIX promises it converts. */
    *(void **)&set = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    if (set)
        set(1);
}

int msc_arpack_work_alloc(msc_arpack_work *w, int n, int ncv,
                          const char *who, msc_err *err)
{
    memset(w, 0, sizeof *w);
    w->n = n;
    w->ncv = ncv;
    w->lworkl = ncv * (ncv + 8);
    w->v = malloc((size_t)n * ncv * sizeof *w->v);
    w->workd = malloc(3 * (size_t)n * sizeof *w->workd);
    w->resid = malloc((size_t)n * sizeof *w->resid);
    w->workl = malloc((size_t)w->lworkl * sizeof *w->workl);
    w->select = malloc((size_t)ncv * sizeof *w->select);
    if (!w->v || !w->workd || !w->resid || !w->workl || !w->select)
        return msc_fail(err, MSC_ENOMEM, "%s: out of memory for the Lanczos "
                        "basis (%d x %d doubles)", who, n, ncv);
    msc_lanczos_start_vector(w->resid, n);
    return MSC_OK;
}

void msc_arpack_work_free(msc_arpack_work *w)
{
    free(w->v);
    free(w->workd);
    free(w->resid);
    free(w->workl);
    free(w->select);
    memset(w, 0, sizeof *w);
}
