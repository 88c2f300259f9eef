/* The warnings of a collection's shapes (shape_warnings.h). */
#include "requests/shape_warnings.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void shape_warnings_of(const store_shape *shapes, int M, int i,
                       shape_warnings *out)
{
    out->n = shapes[i].odd_known
                 ? msc_mesh_oddities_describe(&shapes[i].odd, out->text)
                 : 0;
    for (int j = 0; j < i && j < M; j++)
        if (!strcmp(shapes[j].sha256, shapes[i].sha256)) {
            snprintf(out->text[out->n++], MSC_WARNING_MAX, "the same file as "
                     "shape %d (%.100s): the two are matched like any other "
                     "pair", j, shapes[j].name);
            break;
        }
}

int shape_warnings_append(const shape_warnings *w, const char *prefix,
                          char ***list, size_t *n)
{
    if (w->n == 0)
        return 0;
    char **all = realloc(*list, (*n + (size_t)w->n) * sizeof *all);
    if (!all)
        return -1;
    *list = all;
    for (int t = 0; t < w->n; t++) {
        size_t len = strlen(prefix) + strlen(w->text[t]) + 1;
        if (!(all[*n] = malloc(len)))
            return -1;
        snprintf(all[(*n)++], len, "%s%s", prefix, w->text[t]);
    }
    return 0;
}
