/* Triangle meshes read from memory buffers (PLY ascii/binary, ASCII OFF, OBJ).
 *
 * Vertices are kept in the file's own order: index i of xyz is vertex i of
 * the file, whatever OpenMesh did internally (it duplicates non-manifold
 * vertices; those are mapped back). Polygons are fan-triangulated. */
#ifndef MSC_MESH_H
#define MSC_MESH_H

#include <stddef.h>

#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MSC_DEFAULT_MAX_VERTICES 2000000

typedef struct msc_mesh {
    int nv;       /* vertices, in file order */
    int nf;       /* triangles */
    double *xyz;  /* nv*3 coordinates */
    int *tri;     /* nf*3 vertex indices, 0-based, each < nv */
} msc_mesh;

typedef enum msc_format {
    MSC_FORMAT_AUTO = 0, /* sniff from the buffer's first bytes */
    MSC_FORMAT_PLY,
    MSC_FORMAT_OFF,
    MSC_FORMAT_OBJ,
    MSC_FORMAT_STL       /* ASCII or binary; vertices: the distinct corner
                            positions, in order of first appearance */
} msc_format;

typedef struct msc_read_options {
    int max_vertices;           /* 0 means MSC_DEFAULT_MAX_VERTICES */
    int keep_largest_component; /* drop triangles outside the largest component
                                   instead of failing; vertex ids are unchanged */
} msc_read_options;

/* Format from a file name's extension (".ply", ".off", ".obj", ".stl", any case);
 * MSC_FORMAT_AUTO if unknown. */
msc_format msc_format_from_name(const char *name);
/* "auto", "ply", "off", "obj", "stl": a static string ("unknown" for others). */
const char *msc_format_name(msc_format f);

/* C check of a PLY header before any parser sees it: end_header present,
 * element counts numeric and bounded by what len bytes can hold, property only
 * after an element, known types. buf: the file's first len bytes (the whole
 * file, or at least its header). */
int msc_ply_header_check(const void *buf, size_t len, msc_err *err);

/* A mesh from the bytes of a file: buf, len bytes of PLY (ascii or binary),
 * ASCII OFF or OBJ; fmt MSC_FORMAT_AUTO tells them apart by their first
 * bytes, another format is taken as given. Every byte is checked in C before
 * OpenMesh parses it, then the mesh is validated (msc_mesh_validate); opt may
 * be NULL (defaults). out: nv vertices in the file's order and nf triangles
 * (polygons fan-triangulated), owned by the caller (msc_mesh_free). On
 * failure *out is empty and err says what is wrong and where. Safe to call
 * from several threads (OpenMesh itself runs under a lock). */
int msc_mesh_read(const void *buf, size_t len, msc_format fmt,
                  const msc_read_options *opt, msc_mesh *out, msc_err *err);

/* Checks a mesh in memory: vertices and faces present, finite coordinates,
 * indices in range, vertex limit, one connected component (or keeps the
 * largest one when opt->keep_largest_component). Vertices referenced by no
 * triangle are allowed and ignored by later stages. */
int msc_mesh_validate(msc_mesh *m, const msc_read_options *opt, msc_err *err);

/* Number of connected components over triangles (unreferenced vertices are
 * not counted); comp (nv ints, may be NULL) gets each vertex's component id,
 * -1 for unreferenced vertices. */
int msc_mesh_components(const msc_mesh *m, int *comp);

/* Surface area, the sum of the nf triangles' areas, in mesh units squared. */
double msc_mesh_area(const msc_mesh *m);
/* Mean length of the triangles' edges (each edge once per triangle it is
 * on), in mesh units; 0 without triangles. */
double msc_mesh_mean_edge(const msc_mesh *m);

/* Frees xyz and tri and zeroes *m; harmless on a zeroed mesh or NULL. */
void msc_mesh_free(msc_mesh *m);

#ifdef __cplusplus
}
#endif

#endif
