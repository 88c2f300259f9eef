/* Small helpers shared by the benchmarks: settings from the environment and
 * a monotonic clock. */
#include "bench_env.h"

#include <stdlib.h>
#include <time.h>

int bench_env_int(const char *name, int fallback)
{
    const char *v = getenv(name);
    return v && atoi(v) > 0 ? atoi(v) : fallback;
}

double bench_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
