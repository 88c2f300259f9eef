/* The ARPACK lock and start vector (arpack_shared.h). */
#include "arpack_shared.h"

#include <pthread.h>
#include <stdint.h>

static pthread_mutex_t arpack_lock = PTHREAD_MUTEX_INITIALIZER;

void msc_arpack_lock(void)
{
    pthread_mutex_lock(&arpack_lock);
}

void msc_arpack_unlock(void)
{
    pthread_mutex_unlock(&arpack_lock);
}

void msc_arpack_start_vector(double *v, int N)
{
    uint64_t s = 0x9e3779b97f4a7c15u;
    for (int i = 0; i < N; i++) {
        uint64_t z = (s += 0x9e3779b97f4a7c15u);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
        z ^= z >> 31;
        v[i] = (double)(z >> 11) * 0x1.0p-53 - 0.5;
    }
}
