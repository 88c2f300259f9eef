/* libmsc: multiple shape correspondence by dynamic programming
 * [Sahillioglu & Yemez, "Multiple Shape Correspondence by Dynamic
 * Programming"]. Buffers in, structs out; no sockets, no files, no SQL.
 *
 * The public API, installed as <msc/msc.h>: the headers of core/include/msc/,
 * every one of which is included here (make install copies the folder;
 * tests/test_install.sh checks that it is exactly this list). The headers in
 * core/ itself and its subfolders are the library's internals. */
#ifndef MSC_H
#define MSC_H

#include "msc_version.h" /* MSC_VERSION_*, msc_version() */
#include "error.h"       /* msc_err, status codes */
#include "progress.h"    /* progress callback, cancellation */
#include "mesh.h"        /* msc_mesh_read: meshes from buffers */
#include "mesh_orient.h" /* consistent outward winding of a mesh */
#include "mesh_oddities.h" /* what is odd about a mesh, and what it means */
#include "geodesic.h"    /* geodesic distances (fmm, dijkstra) */
#include "profile.h"     /* stage 1: per-shape samples and distances */
#include "dense.h"       /* dense matching of two shapes' samples */
#include "orientation.h" /* the orientation score behind flip_suspect */
#include "graph.h"       /* stage 2: candidate maps per consecutive pair */
#include "path.h"        /* stage 3: methods dp, sequential, exhaustive */
#include "result.h"      /* msc_result: the consistent pairwise maps */
#include "pipeline.h"    /* msc_correspond: all stages, parameters */
#include "metrics.h"     /* ground-truth error of a result */
#include "spectrum.h"    /* Laplace-Beltrami eigenbasis of a mesh */
#include "vertex_map.h"  /* a pair's map extended to every vertex */
#include "fold_judge.h"  /* candidates judged by their per-vertex maps */
#include "parallel.h"    /* the deterministic parallel-for of every stage */
#include "blas_single_thread.h" /* BLAS kept to one thread per caller */

#endif
