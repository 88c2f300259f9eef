/* Per-vertex maps of finished jobs (msc/vertex_map.h), computed on the
 * first request for a pair and kept beside the job's result as
 * DATA/vertexmaps/JOB-FROM-TO.kB.v5.u32 (B the --vertex-basis it was made
 * with, a number or "auto": the basis of a pair follows from it and the
 * shapes' sizes, msc_vmap_basis): one little-endian uint32 per vertex of shape FROM, its image on
 * shape TO, in a kept frame (kept.h: magic, SHA-256). A kept file is
 * checked (length, digest, every entry in range) before it is served; a
 * bad one is recomputed. */
#ifndef MSCD_VERTEXMAPS_H
#define MSCD_VERTEXMAPS_H

/* The kept maps' version, in their names (JOB-FROM-TO.kB.vN.u32): maps of
 * another version are never served (vertexmaps.c says what each changed). */
#define VERTEXMAPS_VERSION 5

#include <stddef.h>
#include <stdint.h>

#include "msc.pb-c.h"
#include "datadir/cache.h"
#include "db/store.h"
#include "msc/error.h"

/* What per-vertex maps need of the daemon (its options and profile cache;
 * they outlive every call). */
typedef struct vmap_env {
    const char *data_dir;
    int vertex_basis; /* --vertex-basis; 0: by each shape's size */
    int max_vertices; /* for reading stored meshes */
    cache *ca;
} vmap_env;

/* The map from shape `from` to shape `to` of the finished job j whose
 * stored result is r and shapes (M, from the store) are shapes; the caller
 * has checked from != to, both < M. *out: r->shapes[from]->vertices
 * entries, malloc'ed. *cached: 1 if it came from the kept file. Cost of a
 * computation: both meshes parsed, their sample fields and spectra read
 * back (or computed and kept when missing: N-hat fast-marching sources
 * and a sparse eigensolve each), then O(V_from) local searches and the
 * ZoomOut refinement. */
int vertexmaps_get(const vmap_env *env, const store_job *j,
                   const store_shape *shapes, int M, const Msc__Result *r,
                   int from, int to, uint32_t **out, int *cached,
                   msc_err *err);

/* A kept file, if it is whole (nv_from entries) and every entry names a
 * vertex of `to` (below nv_to): 1 and *out malloc'ed, else 0. */
int vertexmaps_read_file(const char *path, uint32_t nv_from, uint32_t nv_to,
                         uint32_t **out);

/* The name's B for the daemon's --vertex-basis basis (0: auto). */
void vertexmaps_basis_tag(int basis, char *out, size_t len);

/* Splits a kept file's name JOB-FROM-TO.kB.v5.u32: 0 if B is basis's (the
 * daemon's --vertex-basis); 1 for another B, or JOB-FROM-TO.u32 or
 * JOB-FROM-TO.vN.u32, a map of an older mscd's method (never served); -1
 * if it is neither. */
int vertexmaps_parse_name(const char *name, int basis,
                          char job[MSCD_JOB_ID_MAX], int *from, int *to);

/* Removes every kept map of job (DATA/vertexmaps/JOB-*, either version); returns how
 * many. */
int vertexmaps_drop(const vmap_env *env, const char *job);

#endif
