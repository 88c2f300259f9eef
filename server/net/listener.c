/* Binding, the loopback rule, and the accept loop. */
#include "net/listener.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "net/conn.h"
#include "daemon/log.h"

static int split_addr(const char *addr, char *host, size_t hn, char *port,
                      size_t pn)
{
    const char *colon;
    if (addr[0] == '[') {
        const char *end = strchr(addr, ']');
        if (!end || end[1] != ':' || (size_t)(end - addr - 1) >= hn)
            return -1;
        snprintf(host, hn, "%.*s", (int)(end - addr - 1), addr + 1);
        colon = end + 1;
    } else {
        colon = strrchr(addr, ':');
        if (!colon || (size_t)(colon - addr) >= hn || colon == addr)
            return -1;
        snprintf(host, hn, "%.*s", (int)(colon - addr), addr);
    }
    if (!colon[1] || strlen(colon + 1) >= pn)
        return -1;
    snprintf(port, pn, "%s", colon + 1);
    return 0;
}

static int is_loopback(const struct sockaddr *sa)
{
    if (sa->sa_family == AF_INET) {
        const struct sockaddr_in *in = (const struct sockaddr_in *)sa;
        return (ntohl(in->sin_addr.s_addr) >> 24) == 127;
    }
    if (sa->sa_family == AF_INET6) {
        const struct in6_addr *a = &((const struct sockaddr_in6 *)sa)->sin6_addr;
        if (IN6_IS_ADDR_LOOPBACK(a))
            return 1;
        return IN6_IS_ADDR_V4MAPPED(a) && a->s6_addr[12] == 127;
    }
    return 0;
}

static void format_addr(const struct sockaddr *sa, char *out, size_t n)
{
    char host[INET6_ADDRSTRLEN] = "?";
    int port = 0;
    if (sa->sa_family == AF_INET) {
        const struct sockaddr_in *in = (const struct sockaddr_in *)sa;
        inet_ntop(AF_INET, &in->sin_addr, host, sizeof host);
        port = ntohs(in->sin_port);
        snprintf(out, n, "%s:%d", host, port);
    } else if (sa->sa_family == AF_INET6) {
        const struct sockaddr_in6 *in = (const struct sockaddr_in6 *)sa;
        inet_ntop(AF_INET6, &in->sin6_addr, host, sizeof host);
        port = ntohs(in->sin6_port);
        snprintf(out, n, "[%s]:%d", host, port);
    } else {
        snprintf(out, n, "?");
    }
}

int listener_open(const char *addr, int have_token, int *fd, char *bound,
                  size_t boundlen, msc_err *err)
{
    char host[256], port[32];
    *fd = -1;
    if (split_addr(addr, host, sizeof host, port, sizeof port))
        return msc_fail(err, MSC_EINPUT, "--listen %s: expected HOST:PORT "
                        "(e.g. 127.0.0.1:7341, [::1]:7341)", addr);
    struct addrinfo hints = {.ai_family = AF_UNSPEC,
                             .ai_socktype = SOCK_STREAM,
                             .ai_flags = AI_PASSIVE | AI_NUMERICSERV};
    struct addrinfo *ai;
    int gai = getaddrinfo(host, port, &hints, &ai);
    if (gai)
        return msc_fail(err, MSC_EINPUT, "--listen %s: %s", addr,
                        gai_strerror(gai));
    int rc = MSC_OK;
    if (!have_token && !is_loopback(ai->ai_addr)) {
        rc = msc_fail(err, MSC_EINPUT, "--listen %s is not a loopback "
                      "address: anyone who can reach it could use the "
                      "server. Give --token-file FILE (clients then need the "
                      "same token) or listen on 127.0.0.1", addr);
        freeaddrinfo(ai);
        return rc;
    }
    int s = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC,
                   ai->ai_protocol);
    int one = 1;
    if (s < 0) {
        rc = msc_fail(err, MSC_EINTERNAL, "socket: %s", strerror(errno));
    } else {
        setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (bind(s, ai->ai_addr, ai->ai_addrlen) || listen(s, 128))
            rc = msc_fail(err, MSC_EINTERNAL, "cannot listen on %s: %s",
                          addr, strerror(errno));
    }
    freeaddrinfo(ai);
    struct sockaddr_storage ss;
    socklen_t sl = sizeof ss;
    if (!rc && getsockname(s, (struct sockaddr *)&ss, &sl))
        rc = msc_fail(err, MSC_EINTERNAL, "getsockname: %s", strerror(errno));
    if (rc) {
        if (s >= 0)
            close(s);
        return rc;
    }
    format_addr((struct sockaddr *)&ss, bound, boundlen);
    *fd = s;
    return MSC_OK;
}

void listener_run(mscd_server *srv, int fd, int wake_fd)
{
    for (;;) {
        struct pollfd p[2] = {{.fd = fd, .events = POLLIN},
                              {.fd = wake_fd, .events = POLLIN}};
        if (poll(p, 2, -1) < 0) {
            if (errno == EINTR)
                continue;
            mscd_log(NULL, "poll: %s; stopping", strerror(errno));
            return;
        }
        if (p[1].revents)
            return;
        if (!(p[0].revents & POLLIN))
            continue;
        struct sockaddr_storage ss;
        socklen_t sl = sizeof ss;
        int c = accept4(fd, (struct sockaddr *)&ss, &sl, SOCK_CLOEXEC);
        if (c < 0) {
            if (errno == EMFILE || errno == ENFILE || errno == ENOMEM) {
                mscd_log(NULL, "accept: %s; pausing", strerror(errno));
                poll(NULL, 0, 100); /* let connections close */
            }
            continue;
        }
        char peer[64];
        format_addr((struct sockaddr *)&ss, peer, sizeof peer);
        conn_start(srv, c, peer);
    }
}
