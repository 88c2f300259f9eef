/* Small helpers shared by the benchmarks: settings from the environment and
 * a monotonic clock. */
#ifndef MSC_BENCH_ENV_H
#define MSC_BENCH_ENV_H

/* The positive integer in environment variable name, else fallback. */
int bench_env_int(const char *name, int fallback);

/* Seconds on CLOCK_MONOTONIC. */
double bench_now_s(void);

#endif
