/* Contained validation of uploaded meshes. OpenMesh loops forever or
 * crashes on some hostile headers (the guards in core/meshio/ply_header.c and the
 * scanners name the cases found), so every upload is
 * parsed in a separate process: the daemon's own executable re-run in a
 * hidden `--check-mesh FORMAT MAX_VERTICES` mode, the bytes on its stdin,
 * one line of verdict on its stdout, under a time limit (killed when over)
 * and memory, CPU and core-dump rlimits. The child is started with
 * posix_spawn (exec at once), never a bare fork() of the multithreaded
 * daemon, whose other threads may hold locks the child would need. */
#ifndef MSCD_MESHCHECK_H
#define MSCD_MESHCHECK_H

#include <stddef.h>

#include "msc/error.h"
#include "msc/mesh.h"
#include "msc/mesh_oddities.h"

typedef struct meshcheck meshcheck;

/* exe: the executable that understands --check-mesh ("/proc/self/exe" for
 * mscd itself). At most max_parallel checks run at once; the others wait.
 * base_timeout_ms: the limit for a small file (larger files get more).
 * Opens /dev/null for the children's stderr and keeps it: MSC_EINTERNAL,
 * naming /dev/null, if it cannot. */
int meshcheck_new(const char *exe, int max_parallel, int base_timeout_ms,
                  meshcheck **out, msc_err *err);
void meshcheck_free(meshcheck *mc);

/* Parses and validates (msc_mesh_read: header, counts, finite coordinates,
 * indices, one component, max_vertices) len bytes in a child process.
 * On success *nv, *nf are the file's vertex and triangle counts and *odd
 * its oddities (msc_mesh_oddities_find). Failures:
 * MSC_EINPUT / MSC_ELIMIT with the parser's reason, or a message saying the
 * parser crashed or timed out; MSC_EINTERNAL if no child could be run. */
int meshcheck_run(meshcheck *mc, const void *data, size_t len, msc_format fmt,
                  int max_vertices, int *nv, int *nf, msc_mesh_oddities *odd,
                  msc_err *err);

/* The child's side: main() calls it for argv[1] == "--check-mesh". Returns
 * the exit status. */
int meshcheck_child_main(int argc, char **argv);

#endif
