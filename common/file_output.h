/* Writing a path a user named for output (msc-client's -o): "-" is
 * standard output; a path that names something other than a regular file
 * (a device such as /dev/null, a FIFO), directly or through symbolic links,
 * is opened and written in place, never replaced; a regular file, or one
 * that does not exist yet, is replaced atomically (file_replace.h), and
 * through a symbolic link it is the link's target that is replaced, so the
 * link stays a link. Replacing anything but a regular file would destroy
 * it: as root, a rename over /dev/null makes it a plain file. */
#ifndef MSC_FILE_OUTPUT_H
#define MSC_FILE_OUTPUT_H

#include "file_replace.h"

/* Writes what fill writes to path as above. A file replaced or made gets
 * 0666 less the umask, as a new file would. Errors as msc_replace_file's,
 * but where names the file written (after links) for MSC_REPLACE_FILL,
 * MSC_REPLACE_WRITE and MSC_REPLACE_NAME (a name or link chain too long,
 * or links that loop: then the path as given). Returns 0 or the step. */
msc_replace_step msc_write_output(const char *path, msc_replace_fill_fn fill,
                                  void *ctx, msc_replace_err *e);

#endif
