/* libFuzzer harness for the PLY header guard (core/meshio/ply_header.c): any input
 * is parsed; one that passes must come back the same from the canonical
 * header OpenMesh is shown instead (msc__ply_header_write) followed by the
 * same body: same encoding, element kinds and counts, property roles and
 * types, list count sizes in binary files. A difference means OpenMesh
 * would read the body with another layout than the guards checked. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "meshio/mesh_read.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int same_property(const msc_ply_header *h, const msc_ply_property *a,
                         const msc_ply_property *b)
{
    if (a->type != b->type || a->role != b->role || !a->count_type != !b->count_type)
        return 0;
    /* Ascii counts are plain tokens; in binary their width is the layout. */
    return h->encoding == MSC_PLY_ASCII || !a->count_type ||
           msc__ply_type_size(a->count_type) == msc__ply_type_size(b->count_type);
}

static void check_rewrite(const char *buf, size_t len, const msc_ply_header *h)
{
    char *text;
    size_t n;
    msc_err err;
    if (msc__ply_header_write(h, &text, &n, &err))
        abort();
    size_t body = len - h->body;
    char *again = malloc(n + body + 1);
    memcpy(again, text, n);
    memcpy(again + n, buf + h->body, body);
    msc_ply_header g;
    if (msc__ply_header_parse(again, n + body, &g, &err))
        abort(); /* the guards refuse their own header */
    int last = h->face >= 0 ? h->face : h->nelem - 1;
    if (g.encoding != h->encoding || g.nelem != last + 1 || g.vertex != h->vertex ||
        g.face != h->face || g.body != n)
        abort();
    for (int e = 0; e <= last; e++) {
        const msc_ply_element *a = &h->elem[e], *b = &g.elem[e];
        if (a->kind != b->kind || a->count != b->count || a->nprop != b->nprop)
            abort();
        for (int i = 0; i < a->nprop; i++)
            if (!same_property(h, &a->prop[i], &b->prop[i]))
                abort();
    }
    free(again);
    free(text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    msc_ply_header h;
    msc_err err;
    int rc = msc__ply_header_parse((const char *)data, size, &h, &err);
    if (rc != msc_ply_header_check(data, size, &err))
        abort();
    if (rc == MSC_OK)
        check_rewrite((const char *)data, size, &h);
    else if (rc != MSC_EINPUT || !err.msg[0])
        abort(); /* hostile bytes are an input error with a reason */
    return 0;
}
