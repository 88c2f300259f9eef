/* mscd --check: verifies a stopped daemon's data directory against the
 * digests and the database, and with --repair drops what is damaged. */
#ifndef MSCD_CHECK_H
#define MSCD_CHECK_H

/* Checks data_dir (which must exist and hold mscd.db; refused while a
 * daemon holds its lock) or, when database is not "", data_dir against that
 * shared PostgreSQL database (stop the cluster's daemons first: nothing
 * locks a shared directory), printing one line per problem on stdout and a
 * summary. Returns the exit status: 0 nothing wrong, 1 problems found
 * (repaired or not), 2 the check could not run. basis: the daemon's
 * --vertex-basis (spectra and vertex maps of another are notes: never
 * read, collected). */
int check_main(const char *data_dir, const char *database, int basis,
               int repair);

#endif
