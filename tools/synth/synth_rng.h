/* The synthetic generator's own pseudo-random numbers (splitmix64), so that a
 * seed gives the same collection on every platform and libc. */
#ifndef MSC_SYNTH_RNG_H
#define MSC_SYNTH_RNG_H

#include <stdint.h>

static inline uint64_t synth_rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static inline double synth_rng_uniform(uint64_t *s)
{
    return (double)(synth_rng_next(s) >> 11) * 0x1.0p-53;
}

/* Uniform in [lo, hi). */
static inline double synth_rng_range(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * synth_rng_uniform(s);
}

/* Uniform integer in [0, n), n > 0 (the modulo bias is below 2^-32 here). */
static inline int synth_rng_int(uint64_t *s, int n)
{
    return (int)(synth_rng_next(s) % (uint64_t)n);
}

/* An independent stream for (seed, a, b): poses, noise and retriangulation
 * of shape k each get their own, so that one option never shifts another's
 * random numbers and shape k is the same whatever the collection size. */
static inline uint64_t synth_rng_stream(uint64_t seed, uint64_t a, uint64_t b)
{
    uint64_t s = seed ^ (a * 0xd1b54a32d192ed03ULL) ^ (b * 0x8cb92ba72f3d8dd7ULL);
    synth_rng_next(&s);
    return synth_rng_next(&s);
}

#endif
