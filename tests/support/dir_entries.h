/* How many files a test left in a directory (temporaries, spool files):
 * one counter for every test that checks a directory is empty. */
#ifndef MSC_TEST_DIR_ENTRIES_H
#define MSC_TEST_DIR_ENTRIES_H

/* Entries of dir whose names do not start with '.'; -1 if dir cannot be
 * read. */
int dir_entries(const char *dir);

#endif
