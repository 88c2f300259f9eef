/* Little-endian fields and the FNV-1a checksum of the byte images core
 * writes (profile.c, graph_image.c), whatever the host's byte order.
 * FNV-1a maps each byte through a bijection of its state, so any change of
 * a single byte is always caught; the checksum guards against torn or
 * corrupted files, not against an adversary. Internal to the library. */
#ifndef MSC_IMAGE_BYTES_H
#define MSC_IMAGE_BYTES_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

static inline uint64_t msc_fnv1a(const unsigned char *b, size_t n)
{
    uint64_t h = 14695981039346656037ull;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

static inline unsigned char *msc_put_u32(unsigned char *o, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        o[i] = (unsigned char)(v >> (8 * i));
    return o + 4;
}

static inline unsigned char *msc_put_u64(unsigned char *o, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        o[i] = (unsigned char)(v >> (8 * i));
    return o + 8;
}

/* The double's bits, so NAN and -0 survive the trip. */
static inline unsigned char *msc_put_f64(unsigned char *o, double d)
{
    uint64_t v;
    memcpy(&v, &d, sizeof v);
    return msc_put_u64(o, v);
}

static inline uint32_t msc_get_u32(const unsigned char *b)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++)
        v |= (uint32_t)b[i] << (8 * i);
    return v;
}

static inline uint64_t msc_get_u64(const unsigned char *b)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v |= (uint64_t)b[i] << (8 * i);
    return v;
}

static inline double msc_get_f64(const unsigned char *b)
{
    uint64_t v = msc_get_u64(b);
    double d;
    memcpy(&d, &v, sizeof d);
    return d;
}

#endif
