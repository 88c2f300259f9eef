/* The release of the library linked (msc_version.h): compiled into libmsc, so
 * a program can tell it apart from the headers it was built with. */
#include "msc/msc_version.h"

const char *msc_version(void)
{
    return MSC_VERSION;
}
