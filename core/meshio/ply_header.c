/* PLY header check and the canonical header OpenMesh is shown instead.
 *
 * OpenMesh parses the header token by token and trusts it: no end_header
 * loops forever, a property before any element dereferences an empty vector,
 * unknown keywords are re-read word by word, and a comment just before
 * end_header makes it start the binary body one byte late. So the header is
 * parsed here line by line, strictly, and OpenMesh only ever sees a header
 * written by msc__ply_header_write. */
#include "meshio/mesh_read.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct {
    const char *name;
    int type;
} ply_types[] = {
    {"char", MSC_PLY_CHAR},     {"int8", MSC_PLY_CHAR},
    {"uchar", MSC_PLY_UCHAR},   {"uint8", MSC_PLY_UCHAR},
    {"short", MSC_PLY_SHORT},   {"int16", MSC_PLY_SHORT},
    {"ushort", MSC_PLY_USHORT}, {"uint16", MSC_PLY_USHORT},
    {"int", MSC_PLY_INT},       {"int32", MSC_PLY_INT},
    {"uint", MSC_PLY_UINT},     {"uint32", MSC_PLY_UINT},
    {"float", MSC_PLY_FLOAT},   {"float32", MSC_PLY_FLOAT},
    {"double", MSC_PLY_DOUBLE}, {"float64", MSC_PLY_DOUBLE},
};

/* Indexed by enum msc_ply_type. */
static const char *const canonical_name[] = {
    "", "char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
static const int type_size[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

int msc__ply_type_size(int type)
{
    return type_size[type];
}

static int is_integer_type(int type)
{
    return type >= MSC_PLY_CHAR && type <= MSC_PLY_UINT;
}

#define MAX_WORDS 8

/* One header line split into words; count is MAX_WORDS+1 if there are more. */
typedef struct words {
    int count;
    const char *w[MAX_WORDS];
    size_t n[MAX_WORDS];
} words;

static void split_words(const char *s, const char *e, words *out)
{
    const char *tok;
    size_t n;
    out->count = 0;
    while (msc__text_token(&s, e, &tok, &n)) {
        if (out->count == MAX_WORDS) {
            out->count++;
            return;
        }
        out->w[out->count] = tok;
        out->n[out->count] = n;
        out->count++;
    }
}

static int word_is(const words *ws, int i, const char *lit)
{
    return i < ws->count && i < MAX_WORDS && ws->n[i] == strlen(lit) &&
           memcmp(ws->w[i], lit, ws->n[i]) == 0;
}

static int lookup_type(const char *w, size_t n)
{
    for (size_t i = 0; i < sizeof ply_types / sizeof ply_types[0]; i++)
        if (strlen(ply_types[i].name) == n && memcmp(ply_types[i].name, w, n) == 0)
            return ply_types[i].type;
    return 0;
}

static int fail_word(msc_err *err, long line, const char *what, const words *ws, int i)
{
    char shown[48];
    msc__text_show(shown, sizeof shown, ws->w[i], ws->n[i]);
    return msc_fail(err, MSC_EINPUT, "PLY header line %ld: %s '%s'", line, what, shown);
}

static int parse_type(const words *ws, int i, long line, int *type, msc_err *err)
{
    *type = lookup_type(ws->w[i], ws->n[i]);
    if (!*type)
        return fail_word(err, line, "unknown property type (known: char uchar short "
                         "ushort int uint float double int8 uint8 int16 uint16 int32 "
                         "uint32 float32 float64)", ws, i);
    return MSC_OK;
}

static int parse_format(const words *ws, long line, msc_ply_header *h, msc_err *err)
{
    if (ws->count != 3)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: expected 'format "
                        "ascii|binary_little_endian|binary_big_endian 1.0'", line);
    if (word_is(ws, 1, "ascii"))
        h->encoding = MSC_PLY_ASCII;
    else if (word_is(ws, 1, "binary_little_endian"))
        h->encoding = MSC_PLY_BINARY_LE;
    else if (word_is(ws, 1, "binary_big_endian"))
        h->encoding = MSC_PLY_BINARY_BE;
    else
        return fail_word(err, line, "unknown format (expected ascii, "
                         "binary_little_endian or binary_big_endian):", ws, 1);
    if (!word_is(ws, 2, "1.0"))
        return fail_word(err, line, "unsupported PLY version (expected 1.0):", ws, 2);
    return MSC_OK;
}

static int parse_element(const words *ws, long line, msc_ply_header *h, msc_err *err)
{
    long long count;
    if (ws->count != 3)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: expected 'element NAME COUNT'", line);
    if (msc__parse_int(ws->w[2], ws->n[2], &count) != MSC_OK)
        return fail_word(err, line, "element count is not a number:", ws, 2);
    if (count < 0)
        return fail_word(err, line, "element count is negative:", ws, 2);
    if (count > 2147483647LL)
        return fail_word(err, line, "element count is too large (at most 2147483647):", ws, 2);
    if (h->nelem == MSC_PLY_MAX_ELEMENTS)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: more than %d elements",
                        line, MSC_PLY_MAX_ELEMENTS);
    msc_ply_element *el = &h->elem[h->nelem];
    memset(el, 0, sizeof *el);
    el->count = (long)count;
    el->line = line;
    if (word_is(ws, 1, "vertex")) {
        if (h->vertex >= 0)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: a second vertex element", line);
        el->kind = MSC_PLY_VERTEX;
        h->vertex = h->nelem;
    } else if (word_is(ws, 1, "face")) {
        if (h->face >= 0)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: a second face element", line);
        if (h->vertex < 0)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: element face comes "
                            "before element vertex; the reader needs the vertices first", line);
        el->kind = MSC_PLY_FACE;
        h->face = h->nelem;
    }
    h->nelem++;
    return MSC_OK;
}

/* Elements after the face element are never read (OpenMesh stops at the
 * faces), so their properties may be anything. */
static int property_role(const msc_ply_element *el, int after_face, const words *ws,
                         int list, long line, int *role, msc_err *err)
{
    int name = ws->count - 1;
    *role = MSC_PLY_SKIP;
    if (list && !after_face) {
        if (el->kind == MSC_PLY_FACE &&
            (word_is(ws, name, "vertex_indices") || word_is(ws, name, "vertex_index")))
            *role = MSC_PLY_INDICES;
        else
            return fail_word(err, line, "list property not supported (only face "
                             "vertex_indices may be a list):", ws, name);
    } else if (el->kind == MSC_PLY_VERTEX) {
        if (word_is(ws, name, "x"))
            *role = MSC_PLY_X;
        else if (word_is(ws, name, "y"))
            *role = MSC_PLY_Y;
        else if (word_is(ws, name, "z"))
            *role = MSC_PLY_Z;
    }
    for (int i = 0; *role != MSC_PLY_SKIP && i < el->nprop; i++)
        if (el->prop[i].role == *role)
            return fail_word(err, line, "property appears twice:", ws, name);
    return MSC_OK;
}

/* What OpenMesh 9's PLY reader can actually read: its binary reader takes
 * coordinates only as 4-byte floats and face lists only with 1- or 4-byte
 * integers (other types are neither converted nor skipped, so everything
 * after them is misread), and it drops face properties declared before
 * vertex_indices from its layout. */
static int check_readable(const msc_ply_header *h, const msc_ply_element *el, int role,
                          int count_type, int type, long line, const words *ws, msc_err *err)
{
    int binary = h->encoding != MSC_PLY_ASCII;
    if (role == MSC_PLY_INDICES) {
        if (!is_integer_type(count_type) || !is_integer_type(type))
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: vertex_indices needs integer "
                            "count and item types", line);
        if (binary && (type_size[count_type] == 2 || type_size[type] == 2))
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: binary vertex_indices with "
                            "16-bit types cannot be read (OpenMesh 9); use uchar/int", line);
        if (el->nprop > 0)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: vertex_indices must be the "
                            "first face property (OpenMesh 9 drops the ones before it)", line);
    }
    if (binary && role >= MSC_PLY_X && role <= MSC_PLY_Z && type != MSC_PLY_FLOAT)
        return fail_word(err, line, "binary vertex coordinates must be float (OpenMesh 9 "
                         "reads no other type), not", ws, 1);
    return MSC_OK;
}

static int parse_property(const words *ws, long line, msc_ply_header *h, msc_err *err)
{
    if (h->nelem == 0)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: 'property' before any "
                        "'element'", line);
    msc_ply_element *el = &h->elem[h->nelem - 1];
    int list = word_is(ws, 1, "list");
    if (ws->count != (list ? 5 : 3))
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: expected 'property TYPE NAME' "
                        "or 'property list COUNT_TYPE ITEM_TYPE NAME'", line);
    if (el->nprop == MSC_PLY_MAX_PROPERTIES)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: more than %d properties in "
                        "one element", line, MSC_PLY_MAX_PROPERTIES);
    msc_ply_property *p = &el->prop[el->nprop];
    int type, count_type = 0, role, rc;
    if (list && (rc = parse_type(ws, 2, line, &count_type, err)))
        return rc;
    if ((rc = parse_type(ws, list ? 3 : 1, line, &type, err)) ||
        (rc = property_role(el, h->face >= 0 && el->kind != MSC_PLY_FACE, ws, list, line,
                            &role, err)))
        return rc;
    if ((rc = check_readable(h, el, role, count_type, type, line, ws, err)))
        return rc;
    p->type = (unsigned char)type;
    p->count_type = (unsigned char)count_type;
    p->role = (unsigned char)role;
    el->nprop++;
    return MSC_OK;
}

/* Elements must be readable: coordinates and indices present, each record
 * non-empty, and all records able to fit in what follows the header. */
static int check_elements(const msc_ply_header *h, size_t body_len, msc_err *err)
{
    static const char *const axis[] = {"x", "y", "z"};
    uint64_t left = body_len;
    for (int e = 0; e < h->nelem; e++) {
        const msc_ply_element *el = &h->elem[e];
        int seen[5] = {0};
        uint64_t min_record = 0;
        if (el->nprop == 0)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: element has no "
                            "properties", el->line);
        for (int i = 0; i < el->nprop; i++) {
            const msc_ply_property *p = &el->prop[i];
            seen[p->role] = 1;
            if (h->encoding == MSC_PLY_ASCII)
                min_record += 2; /* one character and a separator */
            else
                min_record += (uint64_t)type_size[p->count_type ? p->count_type : p->type];
        }
        for (int a = 0; el->kind == MSC_PLY_VERTEX && a < 3; a++)
            if (!seen[MSC_PLY_X + a])
                return msc_fail(err, MSC_EINPUT, "PLY header line %ld: element vertex has "
                                "no property %s", el->line, axis[a]);
        if (el->kind == MSC_PLY_FACE && !seen[MSC_PLY_INDICES])
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: element face has no "
                            "'property list ... vertex_indices'", el->line);
        /* The last ascii record needs no trailing separator. */
        uint64_t room = left + (h->encoding == MSC_PLY_ASCII ? 1 : 0);
        uint64_t need = (uint64_t)el->count * min_record;
        if (need > room)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: the element declares %ld "
                            "entries but the %zu bytes after the header hold at most %llu "
                            "(truncated file or wrong count)", el->line, el->count, body_len,
                            (unsigned long long)(room / min_record));
        left = need > left ? 0 : left - need;
    }
    return MSC_OK;
}

static int parse_line(const words *ws, long line, int *have_format, msc_ply_header *h,
                      msc_err *err)
{
    if (ws->count == 0 || word_is(ws, 0, "comment") || word_is(ws, 0, "obj_info"))
        return MSC_OK;
    if (ws->count > MAX_WORDS)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: too many words", line);
    if (word_is(ws, 0, "format")) {
        if (*have_format || h->nelem)
            return msc_fail(err, MSC_EINPUT, "PLY header line %ld: 'format' must come once, "
                            "before the elements", line);
        *have_format = 1;
        return parse_format(ws, line, h, err);
    }
    if (!*have_format)
        return msc_fail(err, MSC_EINPUT, "PLY header line %ld: expected the 'format' line "
                        "before anything else", line);
    if (word_is(ws, 0, "element"))
        return parse_element(ws, line, h, err);
    if (word_is(ws, 0, "property"))
        return parse_property(ws, line, h, err);
    return fail_word(err, line, "unknown header keyword", ws, 0);
}

int msc__ply_header_parse(const char *buf, size_t len, msc_ply_header *h, msc_err *err)
{
    memset(h, 0, sizeof *h);
    h->vertex = h->face = -1;
    if (!buf)
        return msc_fail(err, MSC_EINPUT, "PLY: no data");
    size_t scan = len < MSC_PLY_MAX_HEADER ? len : MSC_PLY_MAX_HEADER;
    msc_text t = {buf, buf + scan, 0};
    const char *s, *e;
    words ws;
    int have_format = 0, rc;
    if (!msc__text_line(&t, &s, &e) || (split_words(s, e, &ws), ws.count != 1) ||
        !word_is(&ws, 0, "ply"))
        return msc_fail(err, MSC_EINPUT, "PLY header line 1: a PLY file starts with a "
                        "line 'ply'");
    for (;;) {
        /* A line cut by the scan limit is not a complete line. */
        if (!msc__text_line(&t, &s, &e) || (e == t.end && scan < len))
            return msc_fail(err, MSC_EINPUT, "PLY header: no end_header line %s; the header "
                            "is incomplete", scan < len ? "in the first 1 MiB" : "before "
                            "the end of the data");
        long line = t.line;
        split_words(s, e, &ws);
        if (word_is(&ws, 0, "end_header")) {
            if (ws.count != 1)
                return msc_fail(err, MSC_EINPUT, "PLY header line %ld: 'end_header' must "
                                "stand alone", line);
            if (!have_format)
                return msc_fail(err, MSC_EINPUT, "PLY header: no 'format' line");
            h->lines = line;
            break;
        }
        if ((rc = parse_line(&ws, line, &have_format, h, err)))
            return rc;
    }
    h->body = (size_t)(t.p - buf);
    return check_elements(h, len - h->body, err);
}

int msc_ply_header_check(const void *buf, size_t len, msc_err *err)
{
    msc_ply_header h;
    return msc__ply_header_parse(buf, len, &h, err);
}

int msc__ply_header_write(const msc_ply_header *h, char **text, size_t *n, msc_err *err)
{
    static const char *const encoding[] = {"ascii", "binary_little_endian",
                                           "binary_big_endian"};
    static const char *const element[] = {"other", "vertex", "face"};
    static const char *const role[] = {"", "x", "y", "z", "vertex_indices"};
    /* OpenMesh accepts only uint8, uint16, uchar and int as list counts (on
     * any other word its header parse goes astray and never ends), reads
     * binary 16-bit counts wrongly (rejected above) and ascii counts as
     * plain tokens: uchar for 1-byte counts, int for the rest. */
    size_t cap = 64 + (size_t)h->nelem * (40 + MSC_PLY_MAX_PROPERTIES * 48);
    char *out = malloc(cap);
    if (!out)
        return msc_fail(err, MSC_ENOMEM, "PLY: out of memory for the header");
    size_t k = (size_t)snprintf(out, cap, "ply\nformat %s 1.0\n", encoding[h->encoding]);
    /* Up to the face element: OpenMesh reads no further. */
    int last = h->face >= 0 ? h->face : h->nelem - 1;
    for (int e = 0; e <= last; e++) {
        const msc_ply_element *el = &h->elem[e];
        k += (size_t)snprintf(out + k, cap - k, "element %s %ld\n", element[el->kind], el->count);
        for (int i = 0; i < el->nprop; i++) {
            const msc_ply_property *p = &el->prop[i];
            char skip[16];
            snprintf(skip, sizeof skip, "p%d", i);
            const char *name = p->role == MSC_PLY_SKIP ? skip : role[p->role];
            if (p->count_type)
                k += (size_t)snprintf(out + k, cap - k, "property list %s %s %s\n",
                                      type_size[p->count_type] == 1 ? "uchar" : "int",
                                      canonical_name[p->type], name);
            else
                k += (size_t)snprintf(out + k, cap - k, "property %s %s\n",
                                      canonical_name[p->type], name);
        }
    }
    k += (size_t)snprintf(out + k, cap - k, "end_header\n");
    *text = out;
    *n = k;
    return MSC_OK;
}
