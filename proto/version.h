/* The msc release as mscd and msc-client announce it (their --version,
 * hello's `server` and the client's hello `client`): libmsc's, defined once
 * in msc/msc_version.h. */
#ifndef MSC_VERSION_H
#define MSC_VERSION_H

#include "msc/msc_version.h"

#endif
