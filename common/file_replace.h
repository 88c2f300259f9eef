/* Atomic replacement of a file, for both ends: mscd's blobs, profiles,
 * results and ready file, msc-client's -o output. A temporary is written,
 * fsynced and renamed over the file, then the directory is fsynced, so a
 * reader sees the old file, no file, or the whole new one, even after
 * kill -9 or a power cut. It reports by step and errno, not by message,
 * because the two ends word their errors differently. */
#ifndef MSC_FILE_REPLACE_H
#define MSC_FILE_REPLACE_H

#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>

typedef enum msc_replace_step {
    MSC_REPLACE_OK = 0,
    MSC_REPLACE_NAME,     /* the path or temporary's name is too long */
    MSC_REPLACE_TEMP,     /* the temporary (in where) could not be made */
    MSC_REPLACE_FILL,     /* the caller's fill function failed */
    MSC_REPLACE_WRITE,    /* writing, syncing or renaming failed; path is untouched */
    MSC_REPLACE_SYNC_DIR  /* path is replaced, but its directory (where)
                           * could not be synced */
} msc_replace_step;

typedef struct msc_replace_err {
    msc_replace_step step;
    int errnum;      /* errno of the step that failed */
    char where[4096]; /* the temporary for _TEMP, the directory for _SYNC_DIR */
} msc_replace_err;

/* Writes the new contents to f; 0, or nonzero to give up (the caller keeps
 * its own reason). */
typedef int (*msc_replace_fill_fn)(FILE *f, void *ctx);

/* Replaces path with what fill writes. The temporary is tmp_dir/BASE.tmp.XXXXXX
 * (tmp_dir NULL: path's own directory; it must be on path's file system).
 * mode 0 keeps the temporary's 0600 (private data); otherwise the file gets
 * mode & ~umask as a new file would, which reads the umask: not for a
 * multi-threaded caller. On failure no temporary remains; path is untouched
 * unless the step is MSC_REPLACE_SYNC_DIR. Returns 0 or the step. */
msc_replace_step msc_replace_file(const char *path, const char *tmp_dir,
                                  mode_t mode, msc_replace_fill_fn fill,
                                  void *ctx, msc_replace_err *e);

/* msc_replace_file writing len bytes of data. */
msc_replace_step msc_replace_buf(const char *path, const char *tmp_dir,
                                 mode_t mode, const void *data, size_t len,
                                 msc_replace_err *e);

/* fsync of a directory, so an entry made in it (a rename, a new
 * subdirectory) survives a power cut. 0, or -1 with errno set. */
int msc_fsync_dir(const char *dir);

#endif
