/* Odd but readable input: what a mesh holds that the correspondence does
 * not expect of a surface, counted at upload so that a user hears of it,
 * with what is done about it. None of these stops a job. */
#ifndef MSC_MESH_ODDITIES_H
#define MSC_MESH_ODDITIES_H

#include <stddef.h>

#include "error.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct msc_mesh_oddities {
    int shared_edges;      /* edges of 3 or more triangles (non-manifold) */
    int isolated_vertices; /* vertices of no triangle */
    int duplicate_faces;   /* triangles over the 3 vertices of an earlier one */
} msc_mesh_oddities;

/* The kinds above, and the longest warning text (with its NUL). */
#define MSC_ODDITY_KINDS 3
#define MSC_WARNING_MAX 256

/* Counts m's oddities. O(nf log nf) time, O(nf) memory. */
int msc_mesh_oddities_find(const msc_mesh *m, msc_mesh_oddities *out,
                           msc_err *err);

/* One sentence per kind present (what was found, what is done about it)
 * into text[0..]; returns how many (0 .. MSC_ODDITY_KINDS). */
int msc_mesh_oddities_describe(const msc_mesh_oddities *o,
                               char text[][MSC_WARNING_MAX]);

#ifdef __cplusplus
}
#endif

#endif
