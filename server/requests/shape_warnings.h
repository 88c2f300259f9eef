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

/* Appends w's warnings, each prefixed by prefix, to the malloc'ed array
 * *list of *n malloc'ed strings (a protobuf repeated string, freed with its
 * message; NULL and 0 to start). 0, or -1 when out of memory (*list and *n
 * then hold what was appended before). */
int shape_warnings_append(const shape_warnings *w, const char *prefix,
                          char ***list, size_t *n);

#endif
