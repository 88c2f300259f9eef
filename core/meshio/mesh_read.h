/* Internal to mesh reading (not part of the public API): the C guards that
 * check a buffer before OpenMesh sees it, and the "plan" they hand to the
 * OpenMesh wrapper in mesh_read.cpp.
 *
 * OpenMesh 9's readers loop forever, allocate without bound, open files named
 * by the data (OBJ mtllib) or silently drop and shift data on hostile input,
 * so every byte OpenMesh reads has first been walked by a scanner here that
 * parses exactly what OpenMesh will parse. The scanners also fingerprint the
 * faces; the wrapper fingerprints what OpenMesh hands it and refuses any
 * disagreement. */
#ifndef MSC_MESH_READ_H
#define MSC_MESH_READ_H

#include <stddef.h>
#include <stdint.h>

#include "msc/error.h"
#include "msc/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MSC_PLY_MAX_HEADER (1 << 20) /* bytes searched for end_header */
#define MSC_PLY_MAX_ELEMENTS 16
#define MSC_PLY_MAX_PROPERTIES 64    /* per element */
#define MSC_MAX_POLYGON 1024         /* vertices in one face */

/* ---- PLY header (ply_header.c) ---- */

enum msc_ply_encoding { MSC_PLY_ASCII, MSC_PLY_BINARY_LE, MSC_PLY_BINARY_BE };

/* Scalar types; 0 means none. Sizes in msc__ply_type_size. */
enum msc_ply_type {
    MSC_PLY_CHAR = 1, MSC_PLY_UCHAR, MSC_PLY_SHORT, MSC_PLY_USHORT,
    MSC_PLY_INT, MSC_PLY_UINT, MSC_PLY_FLOAT, MSC_PLY_DOUBLE
};

/* What the reader does with a property; everything else is skipped. */
enum msc_ply_role { MSC_PLY_SKIP, MSC_PLY_X, MSC_PLY_Y, MSC_PLY_Z, MSC_PLY_INDICES };
enum msc_ply_kind { MSC_PLY_OTHER, MSC_PLY_VERTEX, MSC_PLY_FACE };

typedef struct msc_ply_property {
    unsigned char type;       /* scalar type, or a list's item type */
    unsigned char count_type; /* a list's count type; 0 for scalars */
    unsigned char role;
} msc_ply_property;

typedef struct msc_ply_element {
    int kind;
    long count;
    long line; /* header line that declared it */
    int nprop;
    msc_ply_property prop[MSC_PLY_MAX_PROPERTIES];
} msc_ply_element;

typedef struct msc_ply_header {
    int encoding;
    size_t body;  /* offset of the first byte after the end_header line */
    long lines;   /* lines up to and including end_header */
    int nelem;
    int vertex, face; /* indices into elem, -1 if absent */
    msc_ply_element elem[MSC_PLY_MAX_ELEMENTS];
} msc_ply_header;

int msc__ply_type_size(int type);
/* The checks of msc_ply_header_check, keeping what was parsed. */
int msc__ply_header_parse(const char *buf, size_t len, msc_ply_header *h,
                          msc_err *err);
/* The header OpenMesh is shown instead of the file's: no comments, canonical
 * type names, skipped properties renamed so that OpenMesh only interprets
 * x, y, z and vertex_indices. *text is malloc'ed. */
int msc__ply_header_write(const msc_ply_header *h, char **text, size_t *n,
                          msc_err *err);

/* ---- plans (mesh_plan.c; filled by ply_scan.c, off_scan.c, obj_scan.c,
 * stl_scan.c) ---- */

typedef struct msc_span {
    const char *p;
    size_t n;
} msc_span;

typedef struct msc_read_plan {
    msc_format fmt;
    msc_span *seg;    /* the bytes OpenMesh reads, in order (malloc'ed) */
    int nseg, segcap;
    char *text;       /* owned bytes a segment may point into */
    long nv;          /* vertices in the file */
    long npoly;       /* faces OpenMesh will hand over, one call each */
    long ntri;        /* upper bound on triangles after fan triangulation */
    uint64_t hash;    /* msc__hash_step over each face's count and indices */
} msc_read_plan;

/* Each fills *plan (free with msc__plan_free, also after a failure) and
 * fails with a message naming the problem and where it is. */
int msc__plan_ply(const char *buf, size_t len, int max_vertices,
                  msc_read_plan *plan, msc_err *err);
int msc__plan_off(const char *buf, size_t len, int max_vertices,
                  msc_read_plan *plan, msc_err *err);
int msc__plan_obj(const char *buf, size_t len, int max_vertices,
                  msc_read_plan *plan, msc_err *err);
/* OpenMesh is shown binary STL whatever the file is (stl_scan.c). */
int msc__plan_stl(const char *buf, size_t len, int max_vertices,
                  msc_read_plan *plan, msc_err *err);
/* 1 if the buffer is binary STL: 80 bytes, a count n, then n triangles of
 * 50 bytes, nothing more (OpenMesh's own test). */
int msc__stl_is_binary(const char *buf, size_t len);

/* Length of the OFF keyword ([ST][C][N]OFF) that starts a token, or 0. */
size_t msc__off_keyword(const char *w, size_t n);

void msc__plan_init(msc_read_plan *plan, msc_format fmt);
void msc__plan_free(msc_read_plan *plan);
/* Appends bytes for OpenMesh to read (empty ones are skipped). */
int msc__plan_segment(msc_read_plan *plan, const char *p, size_t n, msc_err *err);
/* Appends one face as OpenMesh will hand it over: k indices. */
void msc__plan_face(msc_read_plan *plan, long k, const long *idx);
/* Final checks once every face is in: the triangle count fits an int. */
int msc__plan_finish(msc_read_plan *plan, msc_err *err);
/* A face's vertex count: 0..MSC_MAX_POLYGON. */
int msc__check_face_size(long long k, long face, msc_err *err);

#define MSC_HASH_SEED 1469598103934665603ULL

/* Fingerprint step over a face's count or index (not a secure hash: it only
 * detects the guards and OpenMesh parsing the data differently). */
static inline uint64_t msc__hash_step(uint64_t h, int64_t v)
{
    h = (h ^ (uint64_t)v) * 1099511628211ULL;
    return h ^ (h >> 29);
}

/* ---- text scanning shared by ascii PLY, OFF, OBJ and STL (text_scan.c) ---- */

typedef struct msc_text {
    const char *p, *end;
    long line; /* number of the line last returned (0 before the first) */
} msc_text;

/* Next line [*s, *e) without its '\n'; 0 at the end of the data. */
int msc__text_line(msc_text *t, const char **s, const char **e);
/* Next line holding a token; 0 at the end of the data. */
int msc__text_nonblank(msc_text *t, const char **s, const char **e);
/* Next whitespace-separated token of [*s, e); 0 if none is left. */
int msc__text_token(const char **s, const char *e, const char **tok, size_t *n);
/* Printable copy of a token for messages (cut to fit, '?' for odd bytes). */
void msc__text_show(char *dst, size_t cap, const char *tok, size_t n);

enum { MSC_NUM_OK, MSC_NUM_BAD, MSC_NUM_NONFINITE };
/* A token as C++ `stream >> float` reads it: the whole token must be a
 * decimal number whose value is finite in single precision. */
int msc__parse_float(const char *tok, size_t n, float *v);
/* [+-]digits; the value saturates at +-2^40 so callers can range-check. */
int msc__parse_int(const char *tok, size_t n, long long *v);

/* Token checks that fail with "line L: ..." messages. */
int msc__text_coord(const char *tok, size_t n, long line, long vertex, msc_err *err);
int msc__text_int(const char *tok, size_t n, long line, long long *v, msc_err *err);
int msc__text_face_size(const char *tok, size_t n, long line, long face, long *k,
                        msc_err *err);
/* A 0-based vertex index, < nv. */
int msc__text_index(const char *tok, size_t n, long line, long face, long nv,
                    long *idx, msc_err *err);

/* ---- shared messages (mesh_validate.c) and sniffing (format.c) ---- */

int msc__fail_no_vertices(msc_err *err);
int msc__fail_no_faces(msc_err *err, long nv);
int msc__fail_too_many_vertices(msc_err *err, long nv, int max_vertices);
int msc__fail_bad_index(msc_err *err, long face, long long idx, long nv);
/* opt->max_vertices, or the default for 0 or no options. */
int msc__max_vertices(const msc_read_options *opt);

/* The format the buffer's first bytes look like, or MSC_FORMAT_AUTO. */
msc_format msc__format_sniff(const char *buf, size_t len);

/* ---- the OpenMesh wrapper (mesh_read.cpp) ---- */

/* Reads the plan's segments with OpenMesh under a process-wide lock, checks
 * OpenMesh saw what the plan expects, fan-triangulates into *out. */
int msc__openmesh_read(const msc_read_plan *plan, msc_mesh *out, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
