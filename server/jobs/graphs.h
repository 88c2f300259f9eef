/* A cluster job's stage 2 between workers: each graph task writes its
 * block of pair graphs (msc_pair_graphs_serialize) to the shared data
 * directory, and the path task reads them all. Files are named by job:
 *   DATA/graphs/JOB-B.graph   block B's graphs, with the pairs they join
 *   DATA/graphs/JOB.pairs     the job's pairs (written only where they
 *                             depend on the profiles: sync beyond 16
 *                             shapes), so each graph task need not read
 *                             every profile to know its own pairs
 * Written atomically (a rename) but not synced: they are scratch, and one
 * torn by a power cut fails its checksum and is computed again. A block
 * computed twice (a lease that ran out) is the same bytes, so concurrent
 * writers are harmless. They
 * last while the job runs: its path task removes them, the collector
 * removes those of jobs that ended otherwise. */
#ifndef MSCD_GRAPHS_H
#define MSCD_GRAPHS_H

#include <stddef.h>

#include "msc/error.h"
#include "msc/graph.h"

#define GRAPHS_AREA "graphs"

/* DATA/graphs/JOB-B.graph (b >= 0) or DATA/graphs/JOB.pairs (b < 0). */
int graphs_path(const char *data_dir, const char *job, int b, char *out,
                size_t n, msc_err *err);

/* Writes n pairs (k[i], l[i]) with their graphs G (NULL: the pairs alone)
 * as file b of job (b < 0: the pairs file). */
int graphs_write(const char *data_dir, const char *job, int b, const int *k,
                 const int *l, const msc_pair_graph *G, int n, msc_err *err);

/* Reads file b of job: 1 if it is whole and holds exactly the n pairs
 * (k[i], l[i]) (their graphs into G, n entries, when G is not NULL), 0 if
 * it is missing, damaged or holds other pairs (*why says which). */
int graphs_read(const char *data_dir, const char *job, int b, const int *k,
                const int *l, int n, msc_pair_graph *G, char *why,
                size_t why_len);

/* Reads the pairs file of job into *k, *l (malloc'ed), *n: 1 if present
 * and whole, else 0. */
int graphs_read_pairs(const char *data_dir, const char *job, int **k,
                      int **l, int *n);

/* Removes job's files: blocks 0..nb-1 and its pairs file. */
void graphs_remove(const char *data_dir, const char *job, int nb);

/* The job a file of DATA/graphs belongs to (id of at most idn - 1
 * characters): 0, or -1 for a name these functions do not make. */
int graphs_parse_name(const char *name, char *id, size_t idn);

#endif
