/* Mesh file formats: their names, the format a file name's extension gives,
 * and the format a buffer's first bytes look like (files are told apart by
 * their bytes, not their names). */
#include "meshio/mesh_read.h"

#include <string.h>
#include <strings.h>

msc_format msc_format_from_name(const char *name)
{
    if (!name)
        return MSC_FORMAT_AUTO;
    const char *dot = strrchr(name, '.');
    if (!dot || strchr(dot, '/'))
        return MSC_FORMAT_AUTO;
    if (strcasecmp(dot, ".ply") == 0)
        return MSC_FORMAT_PLY;
    if (strcasecmp(dot, ".off") == 0)
        return MSC_FORMAT_OFF;
    if (strcasecmp(dot, ".obj") == 0)
        return MSC_FORMAT_OBJ;
    if (strcasecmp(dot, ".stl") == 0)
        return MSC_FORMAT_STL;
    return MSC_FORMAT_AUTO;
}

const char *msc_format_name(msc_format f)
{
    switch (f) {
    case MSC_FORMAT_AUTO: return "auto";
    case MSC_FORMAT_PLY: return "ply";
    case MSC_FORMAT_OFF: return "off";
    case MSC_FORMAT_OBJ: return "obj";
    case MSC_FORMAT_STL: return "stl";
    }
    return "unknown";
}

static int is_obj_keyword(const char *w, size_t n)
{
    static const char *const kw[] = {"v", "vt", "vn", "vp", "f", "o", "g", "s",
                                     "usemtl", "mtllib"};
    for (size_t i = 0; i < sizeof kw / sizeof kw[0]; i++)
        if (strlen(kw[i]) == n && memcmp(kw[i], w, n) == 0)
            return 1;
    return 0;
}

msc_format msc__format_sniff(const char *buf, size_t len)
{
    msc_text t = {buf, buf + len, 0};
    const char *s, *e, *tok;
    size_t n;
    /* first: a binary STL's 80-byte header is free text ("solid ..." too),
     * and its length is a test no text file passes by chance */
    if (msc__stl_is_binary(buf, len))
        return MSC_FORMAT_STL;
    if (!buf || !msc__text_nonblank(&t, &s, &e))
        return MSC_FORMAT_AUTO;
    msc__text_token(&s, e, &tok, &n);
    if (n == 3 && memcmp(tok, "ply", 3) == 0)
        return MSC_FORMAT_PLY;
    if (msc__off_keyword(tok, n))
        return MSC_FORMAT_OFF;
    if (tok[0] == '#' || is_obj_keyword(tok, n))
        return MSC_FORMAT_OBJ;
    if (n == 5 && strncasecmp(tok, "solid", 5) == 0)
        return MSC_FORMAT_STL;
    return MSC_FORMAT_AUTO;
}
