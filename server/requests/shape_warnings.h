/* What a user is told about odd input in a collection: each shape's mesh
 * oddities (counted at upload, msc/mesh_oddities.h) and a mesh that repeats
 * an earlier shape's. Said in the upload's and the submit's answers and
 * kept in the result. */
#ifndef MSCD_SHAPE_WARNINGS_H
#define MSCD_SHAPE_WARNINGS_H

#include <stddef.h>

#include "db/store.h"
#include "msc/mesh_oddities.h"

#define SHAPE_WARNINGS_MAX (MSC_ODDITY_KINDS + 1)

typedef struct shape_warnings {
    int n;
    char text[SHAPE_WARNINGS_MAX][MSC_WARNING_MAX];
} shape_warnings;

/* Shape i's warnings, of the M shapes of a collection. */
void shape_warnings_of(const store_shape *shapes, int M, int i,
                       shape_warnings *out);

/* The n warnings of odd as malloc'ed strings in a malloc'ed array (for a
 * protobuf repeated string, freed with its message), each prefixed by
 * prefix; *out NULL and 0 when there are none. -1 when out of memory. */
int shape_warnings_strings(const shape_warnings *w, const char *prefix,
                           char ***out, size_t *n);

#endif
