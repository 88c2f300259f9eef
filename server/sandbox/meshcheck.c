/* Contained mesh validation: a child process per upload (see meshcheck.h). */
#include "sandbox/meshcheck.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define CHILD_MEMORY ((rlim_t)4 << 30)
#define VERDICT_MAX 1024
/* Parsing speed assumed when granting a large file more time. */
#define BYTES_PER_MS (8u << 10)

struct meshcheck {
    char exe[PATH_MAX];
    int null_fd; /* /dev/null, the children's stderr */
    int base_timeout_ms;
    int slots; /* checks that may still start */
    pthread_mutex_t mu;
    pthread_cond_t cv;
};

int meshcheck_new(const char *exe, int max_parallel, int base_timeout_ms,
                  meshcheck **out, msc_err *err)
{
    meshcheck *mc = calloc(1, sizeof *mc);
    if (!mc)
        return msc_fail(err, MSC_ENOMEM, "no memory for the mesh checker");
    /* opened once here, so that a missing /dev/null is reported as such at
     * start, not as a failure to spawn the checker at each upload */
    mc->null_fd = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (mc->null_fd < 0) {
        int e = errno;
        free(mc);
        return msc_fail(err, MSC_EINTERNAL, "the mesh checker needs /dev/null "
                        "for its children's stderr: cannot open /dev/null: "
                        "%s", strerror(e));
    }
    snprintf(mc->exe, sizeof mc->exe, "%s", exe);
    mc->base_timeout_ms = base_timeout_ms;
    mc->slots = max_parallel < 1 ? 1 : max_parallel;
    pthread_mutex_init(&mc->mu, NULL);
    pthread_cond_init(&mc->cv, NULL);
    *out = mc;
    return MSC_OK;
}

void meshcheck_free(meshcheck *mc)
{
    if (!mc)
        return;
    close(mc->null_fd);
    pthread_mutex_destroy(&mc->mu);
    pthread_cond_destroy(&mc->cv);
    free(mc);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* Starts the child with in[0] as its stdin, out[1] as its stdout and
 * /dev/null as its stderr (OpenMesh chatters there). */
static int spawn_child(const meshcheck *mc, msc_format fmt, int max_vertices,
                       int timeout_ms, const int in[2], const int out[2],
                       pid_t *pid)
{
    char fmt_s[16], maxv_s[16], cpu_s[16];
    snprintf(fmt_s, sizeof fmt_s, "%d", (int)fmt);
    snprintf(maxv_s, sizeof maxv_s, "%d", max_vertices);
    snprintf(cpu_s, sizeof cpu_s, "%d", timeout_ms / 1000 + 1);
    char *argv[] = {(char *)mc->exe, "--check-mesh", fmt_s, maxv_s, cpu_s,
                    NULL};
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    posix_spawn_file_actions_adddup2(&fa, mc->null_fd, 2);
    posix_spawnattr_init(&at);
    sigset_t none, dfl;
    sigemptyset(&none);
    sigemptyset(&dfl);
    sigaddset(&dfl, SIGPIPE);
    posix_spawnattr_setsigmask(&at, &none);
    posix_spawnattr_setsigdefault(&at, &dfl);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK |
                             POSIX_SPAWN_SETSIGDEF);
    int rc = posix_spawn(pid, mc->exe, &fa, &at, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    return rc;
}

/* Feeds the bytes and collects the verdict until both are done or the
 * deadline passes. Returns 0, or -1 on timeout. */
static int exchange(int wfd, int rfd, const unsigned char *data, size_t len,
                    char *verdict, size_t vcap, double deadline)
{
    size_t sent = 0, got = 0;
    int writing = 1;
    if (len == 0) {
        close(wfd);
        writing = 0;
    }
    for (;;) {
        struct pollfd p[2] = {{.fd = rfd, .events = POLLIN},
                              {.fd = writing ? wfd : -1, .events = POLLOUT}};
        int left = (int)(deadline - now_ms());
        if (left <= 0)
            break;
        int pr = poll(p, 2, left);
        if (pr < 0 && errno == EINTR)
            continue;
        if (pr <= 0)
            break;
        if (writing && (p[1].revents & (POLLOUT | POLLERR | POLLHUP))) {
            ssize_t w = write(wfd, data + sent, len - sent);
            if (w > 0)
                sent += (size_t)w;
            if ((w < 0 && errno != EAGAIN && errno != EINTR) || sent == len) {
                close(wfd); /* EOF tells the child the file is complete */
                writing = 0;
            }
        }
        if (p[0].revents & (POLLIN | POLLHUP | POLLERR)) {
            ssize_t r = read(rfd, verdict + got, vcap - 1 - got);
            if (r < 0 && (errno == EINTR || errno == EAGAIN))
                continue;
            if (r <= 0 || (got += (size_t)r) == vcap - 1) {
                verdict[got] = 0;
                if (writing)
                    close(wfd);
                return 0;
            }
        }
    }
    verdict[got] = 0;
    if (writing)
        close(wfd);
    return -1;
}

/* The child's one line. Its counts are checked too: the child parsed
 * hostile bytes, and what it says is stored in the database. */
static int parse_verdict(const char *v, int max_vertices, int *nv, int *nf,
                         msc_mesh_oddities *o, msc_err *err)
{
    int code, off = 0;
    if (sscanf(v, "OK %d %d %d %d %d", nv, nf, &o->shared_edges,
               &o->isolated_vertices, &o->duplicate_faces) == 5) {
        int limit = max_vertices > 0 ? max_vertices : MSC_DEFAULT_MAX_VERTICES;
        if (*nv >= 3 && *nv <= limit && *nf >= 1 && o->shared_edges >= 0 &&
            o->shared_edges <= 3 * *nf && o->isolated_vertices >= 0 &&
            o->isolated_vertices < *nv && o->duplicate_faces >= 0 &&
            o->duplicate_faces < *nf)
            return MSC_OK;
        return msc_fail(err, MSC_EINTERNAL, "the mesh checker reported %d "
                        "vertices, %d faces, %d shared edges, %d isolated "
                        "vertices and %d duplicate faces (a mesh has 3..%d "
                        "vertices, at least one face, and fewer oddities "
                        "than elements)", *nv, *nf, o->shared_edges,
                        o->isolated_vertices, o->duplicate_faces, limit);
    }
    if (sscanf(v, "ERR %d %n", &code, &off) == 1 && off > 0) {
        char msg[VERDICT_MAX];
        snprintf(msg, sizeof msg, "%s", v + off);
        msg[strcspn(msg, "\n")] = 0;
        /* A parse that runs out of the child's memory is over a limit. */
        code = code == MSC_ELIMIT || code == MSC_ENOMEM ? MSC_ELIMIT
                                                         : MSC_EINPUT;
        return msc_fail(err, code, "%s", msg);
    }
    return msc_fail(err, MSC_EINTERNAL, "the mesh checker ended without a "
                    "verdict");
}

static int run_child(meshcheck *mc, const void *data, size_t len,
                     msc_format fmt, int max_vertices, int *nv, int *nf,
                     msc_mesh_oddities *odd, msc_err *err)
{
    int in[2], out[2];
    if (pipe2(in, O_CLOEXEC))
        return msc_fail(err, MSC_EINTERNAL, "pipe: %s", strerror(errno));
    if (pipe2(out, O_CLOEXEC)) {
        close(in[0]);
        close(in[1]);
        return msc_fail(err, MSC_EINTERNAL, "pipe: %s", strerror(errno));
    }
    int timeout_ms = mc->base_timeout_ms + (int)(len / BYTES_PER_MS);
    pid_t pid;
    int rc, src = spawn_child(mc, fmt, max_vertices, timeout_ms, in, out,
                              &pid);
    close(in[0]);
    close(out[1]);
    if (src) {
        close(in[1]);
        close(out[0]);
        return msc_fail(err, MSC_EINTERNAL, "cannot start the mesh checker "
                        "%s: %s", mc->exe, strerror(src));
    }
    fcntl(in[1], F_SETFL, O_NONBLOCK);
    char verdict[VERDICT_MAX];
    int timed_out = exchange(in[1], out[0], data, len, verdict,
                             sizeof verdict, now_ms() + timeout_ms);
    close(out[0]);
    if (timed_out)
        kill(pid, SIGKILL);
    int status;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    if (timed_out)
        return msc_fail(err, MSC_EINPUT, "the mesh parser did not finish "
                        "within %d s on this file (a header it cannot parse, "
                        "or counts that do not fit the data)",
                        timeout_ms / 1000);
    if (WIFSIGNALED(status))
        return msc_fail(err, MSC_EINPUT, "the mesh parser crashed on this "
                        "file (signal %d: %s); check its header and counts",
                        WTERMSIG(status), strsignal(WTERMSIG(status)));
    rc = parse_verdict(verdict, max_vertices, nv, nf, odd, err);
    if (rc == MSC_EINTERNAL && WIFEXITED(status))
        msc_err_prefix(err, "exit status %d", WEXITSTATUS(status));
    return rc;
}

int meshcheck_run(meshcheck *mc, const void *data, size_t len, msc_format fmt,
                  int max_vertices, int *nv, int *nf, msc_mesh_oddities *odd,
                  msc_err *err)
{
    pthread_mutex_lock(&mc->mu);
    while (mc->slots == 0)
        pthread_cond_wait(&mc->cv, &mc->mu);
    mc->slots--;
    pthread_mutex_unlock(&mc->mu);

    int rc = run_child(mc, data, len, fmt, max_vertices, nv, nf, odd, err);

    pthread_mutex_lock(&mc->mu);
    mc->slots++;
    pthread_cond_signal(&mc->cv);
    pthread_mutex_unlock(&mc->mu);
    return rc;
}

/* The child: no threads, no daemon state; only stdin, stdout, the parser. */

static unsigned char *read_stdin(size_t *len)
{
    size_t cap = 1 << 16, n = 0;
    unsigned char *b = malloc(cap);
    while (b) {
        if (n == cap) {
            unsigned char *nb = cap < ((size_t)1 << 33) ? realloc(b, 2 * cap)
                                                        : NULL;
            if (!nb) {
                free(b);
                return NULL;
            }
            b = nb;
            cap *= 2;
        }
        ssize_t r = read(0, b + n, cap - n);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0) {
            free(b);
            return NULL;
        }
        if (r == 0)
            break;
        n += (size_t)r;
    }
    *len = n;
    return b;
}

static void limit(int resource, rlim_t v)
{
    struct rlimit rl = {.rlim_cur = v, .rlim_max = v};
    setrlimit(resource, &rl);
}

/* A mesh most of whose vertices are on no triangle (o: its oddities) is
 * refused: later stages ignore them, but every answer about the mesh (its
 * geometry, a vertex map from it) would carry them, as large as the file
 * for a surface of a few triangles. Stray points beside a surface are kept. */
static int mostly_surface(const msc_mesh *m, const msc_mesh_oddities *o,
                          msc_err *err)
{
    int on = m->nv - o->isolated_vertices;
    if (o->isolated_vertices > on)
        return msc_fail(err, MSC_EINPUT, "%d of the %d vertices are on no "
                        "triangle; a mesh must be mostly surface: remove the "
                        "unused vertices", o->isolated_vertices, m->nv);
    return MSC_OK;
}

int meshcheck_child_main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "mscd --check-mesh FORMAT MAX_VERTICES CPU_SECONDS: "
                "internal mode of mscd, run by the daemon itself\n");
        return 2;
    }
    limit(RLIMIT_CORE, 0);
#ifndef __SANITIZE_ADDRESS__ /* AddressSanitizer's shadow is far larger */
    limit(RLIMIT_AS, CHILD_MEMORY);
#endif
    limit(RLIMIT_CPU, (rlim_t)atoi(argv[4]));
    msc_read_options opt = {.max_vertices = atoi(argv[3])};
    msc_format fmt = (msc_format)atoi(argv[2]);
    size_t len = 0;
    unsigned char *buf = read_stdin(&len);
    msc_err err = {0};
    msc_mesh m = {0};
    msc_mesh_oddities odd;
    int rc;
    if (!buf) {
        rc = msc_fail(&err, MSC_ENOMEM, "cannot read the file (too large)");
    } else {
        int ply = fmt == MSC_FORMAT_PLY ||
                  (fmt == MSC_FORMAT_AUTO && len >= 3 && !memcmp(buf, "ply", 3));
        rc = ply ? msc_ply_header_check(buf, len, &err) : MSC_OK;
        if (!rc)
            rc = msc_mesh_read(buf, len, fmt, &opt, &m, &err);
        if (!rc)
            rc = msc_mesh_oddities_find(&m, &odd, &err);
        if (!rc)
            rc = mostly_surface(&m, &odd, &err);
    }
    if (rc) {
        err.msg[strcspn(err.msg, "\n")] = 0; /* the verdict is one line */
        printf("ERR %d %s\n", rc, err.msg);
    } else {
        printf("OK %d %d %d %d %d\n", m.nv, m.nf, odd.shared_edges,
               odd.isolated_vertices, odd.duplicate_faces);
    }
    msc_mesh_free(&m);
    free(buf);
    return fflush(stdout) ? 1 : 0;
}
