/* A job's shapes as binary PLY files with per-vertex colours (`msc-client
 * fetch --format ply`), so that corresponding points share a colour in any
 * mesh viewer (MeshLab opens them):
 *
 *   ply / format binary_little_endian 1.0
 *   element vertex V: float x, y, z; uchar red, green, blue
 *   element face F: list uchar int vertex_indices
 *
 * Vertices stay in the uploaded file's order, so a file's vertex v is the
 * upload's vertex v. Shape 0 is coloured by position (each coordinate over
 * its bounding box is one of red, green, blue), and every other shape takes
 * the colour of its vertices' images on shape 0. */
#include "msc_client.h"

#include <math.h>
#include <string.h>

void msc_ply_colours(const Msc__GeometryResponse *g, uint8_t *rgb)
{
    size_t nv = g->n_xyz / 3;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t v = 0; v < nv; v++)
        for (int k = 0; k < 3; k++) {
            double x = g->xyz[3 * v + k];
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
        }
    for (size_t v = 0; v < nv; v++)
        for (int k = 0; k < 3; k++) {
            double span = hi[k] - lo[k];
            double t = span > 0 ? (g->xyz[3 * v + k] - lo[k]) / span : 0.5;
            rgb[3 * v + k] = (uint8_t)lrint(30 + 225 * t);
        }
}

static void put_le32(uint8_t *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (uint8_t)(v >> (8 * i));
}

int msc_ply_write(FILE *f, const Msc__GeometryResponse *g, const uint8_t *rgb,
                  msc_client_err *err)
{
    size_t nv = g->n_xyz / 3, nf = g->n_triangles / 3;
    int bad = fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment written by msc-client\n"
                         "element vertex %zu\nproperty float x\nproperty float y\n"
                         "property float z\nproperty uchar red\nproperty uchar green\n"
                         "property uchar blue\nelement face %zu\n"
                         "property list uchar int vertex_indices\nend_header\n",
                      nv, nf) < 0;
    uint8_t rec[15];
    for (size_t v = 0; !bad && v < nv; v++) {
        for (int k = 0; k < 3; k++) {
            float x = (float)g->xyz[3 * v + k];
            uint32_t u;
            memcpy(&u, &x, sizeof u);
            put_le32(rec + 4 * k, u);
        }
        memcpy(rec + 12, rgb + 3 * v, 3);
        bad = fwrite(rec, 1, 15, f) != 15;
    }
    for (size_t t = 0; !bad && t < nf; t++) {
        rec[0] = 3;
        for (int k = 0; k < 3; k++)
            put_le32(rec + 1 + 4 * k, g->triangles[3 * t + k]);
        bad = fwrite(rec, 1, 13, f) != 13;
    }
    if (bad)
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "cannot write the PLY output");
    return MSC_CLIENT_OK;
}
