/* Writing an msc_mesh as PLY (binary little endian or ascii), to memory or
 * to a file: the synthetic collections' output format. */
#ifndef MSC_PLY_WRITE_H
#define MSC_PLY_WRITE_H

#include <stddef.h>

#include "msc/error.h"
#include "msc/mesh.h"

typedef enum msc_ply_write_encoding {
    MSC_PLY_WRITE_BINARY_LE = 0, /* "format binary_little_endian 1.0", whatever the host */
    MSC_PLY_WRITE_ASCII = 1
} msc_ply_write_encoding;

/* The file: header ("element vertex nv" with float x, y, z; "element face nf"
 * with "list uchar int vertex_indices"), then the vertices and triangles in
 * m's order. Coordinates are stored as float32; the ascii encoding prints
 * those same float values (9 significant digits), so both encodings read
 * back to identical meshes. comment (may be NULL, one line, no newline)
 * becomes a "comment" header line. *buf is malloc'ed, *len bytes. Fails with
 * MSC_EINPUT on a negative count, an index out of range or a comment with a
 * newline, MSC_ENOMEM if out of memory. */
int msc_ply_write_buffer(const msc_mesh *m, msc_ply_write_encoding enc, const char *comment,
                         char **buf, size_t *len, msc_err *err);

/* The same into path (created or truncated); MSC_EINPUT naming the path if it
 * cannot be written. */
int msc_ply_write_file(const msc_mesh *m, msc_ply_write_encoding enc, const char *comment,
                       const char *path, msc_err *err);

#endif
