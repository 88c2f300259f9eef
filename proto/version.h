/* The msc release: the one version string of mscd and msc-client (their
 * --version, hello's `server` and the client's hello `client`). */
#ifndef MSC_VERSION_H
#define MSC_VERSION_H

#define MSC_VERSION "0.1.0"

#endif
