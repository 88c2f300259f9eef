/* libmsc: multiple shape correspondence by dynamic programming
 * [Sahillioglu & Yemez, "Multiple Shape Correspondence by Dynamic
 * Programming"]. Buffers in, structs out; no sockets, no files, no SQL. */
#ifndef MSC_H
#define MSC_H

#include "assignment.h"
#include "dense.h"
#include "distortion.h"
#include "enumerate.h"
#include "error.h"
#include "geodesic.h"
#include "graph.h"
#include "mesh_adjacency.h"
#include "mesh_orient.h"
#include "mesh_spikes.h"
#include "mesh.h"
#include "method_sync.h"
#include "metrics.h"
#include "orientation.h"
#include "parallel.h"
#include "path.h"
#include "pipeline.h"
#include "profile.h"
#include "progress.h"
#include "result.h"
#include "spectrum.h"
#include "sync.h"
#include "vertex_map.h"
#include "zoomout.h"

#endif
