/* PLY output of meshes (ply_write.h). Bytes are laid out by hand, so the
 * binary file is little endian on any host. */
#include "synth/ply_write.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned char *put_u32(unsigned char *p, uint32_t x)
{
    p[0] = (unsigned char)x;
    p[1] = (unsigned char)(x >> 8);
    p[2] = (unsigned char)(x >> 16);
    p[3] = (unsigned char)(x >> 24);
    return p + 4;
}

static unsigned char *put_float(unsigned char *p, double x)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return put_u32(p, u);
}

static int check(const msc_mesh *m, const char *comment, msc_err *err)
{
    if (m->nv < 0 || m->nf < 0 || (m->nv > 0 && !m->xyz) || (m->nf > 0 && !m->tri))
        return msc_fail(err, MSC_EINPUT, "PLY writer: mesh with %d vertices and %d triangles is not valid",
                        m->nv, m->nf);
    for (size_t k = 0; k < 3 * (size_t)m->nf; k++)
        if (m->tri[k] < 0 || m->tri[k] >= m->nv)
            return msc_fail(err, MSC_EINPUT, "PLY writer: triangle %zu has vertex %d, not in [0, %d)",
                            k / 3, m->tri[k], m->nv);
    if (comment && strpbrk(comment, "\r\n"))
        return msc_fail(err, MSC_EINPUT, "PLY writer: the comment must be a single line");
    return MSC_OK;
}

int msc_ply_write_buffer(const msc_mesh *m, msc_ply_write_encoding enc, const char *comment,
                         char **buf, size_t *len, msc_err *err)
{
    int rc = check(m, comment, err);
    if (rc)
        return rc;
    char head[1024];
    int hl = snprintf(head, sizeof head,
                      "ply\nformat %s 1.0\n%s%.900s%s"
                      "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face %d\nproperty list uchar int vertex_indices\nend_header\n",
                      enc == MSC_PLY_WRITE_ASCII ? "ascii" : "binary_little_endian",
                      comment ? "comment " : "", comment ? comment : "", comment ? "\n" : "",
                      m->nv, m->nf);
    /* ascii: 3 x (16 chars, sign and exponent included) per vertex, "3" and
     * 3 x 11 digits per face, separators. */
    size_t body = enc == MSC_PLY_WRITE_ASCII ? 52 * (size_t)m->nv + 40 * (size_t)m->nf
                                       : 12 * (size_t)m->nv + 13 * (size_t)m->nf;
    char *out = malloc((size_t)hl + body + 1);
    if (!out)
        return msc_fail(err, MSC_ENOMEM, "PLY writer: out of memory for %d vertices", m->nv);
    memcpy(out, head, (size_t)hl);
    size_t n = (size_t)hl;
    if (enc == MSC_PLY_WRITE_ASCII) {
        for (int v = 0; v < m->nv; v++) {
            const double *x = m->xyz + 3 * (size_t)v;
            n += (size_t)sprintf(out + n, "%.9g %.9g %.9g\n", (double)(float)x[0],
                                 (double)(float)x[1], (double)(float)x[2]);
        }
        for (int t = 0; t < m->nf; t++) {
            const int *f = m->tri + 3 * (size_t)t;
            n += (size_t)sprintf(out + n, "3 %d %d %d\n", f[0], f[1], f[2]);
        }
    } else {
        unsigned char *p = (unsigned char *)out + n;
        for (size_t k = 0; k < 3 * (size_t)m->nv; k++)
            p = put_float(p, m->xyz[k]);
        for (int t = 0; t < m->nf; t++) {
            *p++ = 3;
            for (int i = 0; i < 3; i++)
                p = put_u32(p, (uint32_t)m->tri[3 * (size_t)t + i]);
        }
        n = (size_t)(p - (unsigned char *)out);
    }
    *buf = out;
    *len = n;
    return MSC_OK;
}

int msc_ply_write_file(const msc_mesh *m, msc_ply_write_encoding enc, const char *comment,
                       const char *path, msc_err *err)
{
    char *buf;
    size_t len;
    int rc = msc_ply_write_buffer(m, enc, comment, &buf, &len, err);
    if (rc)
        return rc;
    FILE *f = fopen(path, "wb");
    if (!f) {
        rc = msc_fail(err, MSC_EINPUT, "%s: cannot create: %s", path, strerror(errno));
    } else {
        int bad = fwrite(buf, 1, len, f) != len;
        bad |= fclose(f) != 0;
        if (bad)
            rc = msc_fail(err, MSC_EINPUT, "%s: write failed: %s", path, strerror(errno));
    }
    free(buf);
    return rc;
}
