/* The file helpers both ends share (common/file_read.c, common/file_replace.c,
 * common/file_output.c): whole-file reads of regular files and streams with
 * their limits, atomic replacement that leaves the old file and no
 * temporary behind when a step fails, and a user's output path, which
 * replaces regular files only and writes devices and FIFOs in place. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "dir_entries.h"
#include "file_output.h"
#include "file_read.h"
#include "file_replace.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

static char dir[64];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/test_file_io.XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd);
}

static void put(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}


static void test_read_regular_and_limits(void **state)
{
    (void)state;
    char p[128];
    snprintf(p, sizeof p, "%s/a", dir);
    put(p, "hello\n");
    uint8_t *b;
    size_t n;
    assert_int_equal(msc_read_file(p, 6, 0, &b, &n), MSC_READ_OK);
    assert_int_equal(n, 6);
    assert_string_equal((char *)b, "hello\n"); /* NUL past the end */
    free(b);
    assert_int_equal(msc_read_file(p, 5, 0, &b, &n), MSC_READ_TOO_LARGE);
    assert_null(b);
    assert_int_equal(n, 6);
    put(p, "");
    assert_int_equal(msc_read_file(p, 0, 0, &b, &n), MSC_READ_OK);
    assert_int_equal(n, 0);
    free(b);
    unlink(p);
    assert_int_equal(msc_read_file(p, 10, 0, &b, &n), MSC_READ_OPEN);
    assert_int_equal(errno, ENOENT);
    assert_int_equal(msc_read_file(dir, 10, 0, &b, &n), MSC_READ_NOT_REGULAR);
    assert_int_equal(msc_read_file(dir, 10, MSC_READ_STREAMS, &b, &n),
                     MSC_READ_IO);
    assert_int_equal(errno, EISDIR);
}

typedef struct feed {
    const char *fifo;
    size_t n;
} feed;

static void *feed_fifo(void *arg)
{
    feed *f = arg;
    int fd = open(f->fifo, O_WRONLY); /* waits for the reader */
    if (fd < 0)
        return NULL;
    char chunk[1000];
    memset(chunk, 'x', sizeof chunk);
    for (size_t done = 0; done < f->n;) {
        size_t k = f->n - done < sizeof chunk ? f->n - done : sizeof chunk;
        if (write(fd, chunk, k) != (ssize_t)k)
            break; /* EPIPE: the reader stopped at its limit */
        done += k;
    }
    close(fd);
    return NULL;
}

/* A FIFO fed n bytes by a thread, as a shell's <(...) would be. */
static msc_read_status read_fifo(size_t n, size_t max_len, int flags,
                                 uint8_t **b, size_t *len)
{
    char p[128];
    snprintf(p, sizeof p, "%s/fifo", dir);
    assert_int_equal(mkfifo(p, 0600), 0);
    feed f = {p, n};
    pthread_t t;
    assert_int_equal(pthread_create(&t, NULL, feed_fifo, &f), 0);
    msc_read_status rc = msc_read_file(p, max_len, flags, b, len);
    /* msc_read_file opened it even when it refused it, so the writer's open
     * returned; what it writes past a closed reader fails with EPIPE */
    pthread_join(t, NULL);
    unlink(p);
    return rc;
}

static void test_read_streams(void **state)
{
    (void)state;
    uint8_t *b;
    size_t n;
    /* across several doublings of the buffer, and exactly one buffer */
    size_t sizes[] = {0, 1, 65535, 65536, 300000};
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        assert_int_equal(read_fifo(sizes[i], SIZE_MAX - 1, MSC_READ_STREAMS,
                                   &b, &n), MSC_READ_OK);
        assert_int_equal(n, sizes[i]);
        assert_int_equal(b[n], 0);
        assert_true(n == 0 || (b[0] == 'x' && b[n - 1] == 'x'));
        free(b);
    }
    assert_int_equal(read_fifo(200000, 100000, MSC_READ_STREAMS, &b, &n),
                     MSC_READ_TOO_LARGE);
    assert_null(b);
    assert_int_equal(read_fifo(10, 100, 0, &b, &n), MSC_READ_NOT_REGULAR);
}

static int fill_text(FILE *f, void *ctx)
{
    return fputs(ctx, f) < 0;
}

static int fill_fails(FILE *f, void *ctx)
{
    (void)ctx;
    fputs("half", f);
    return 1;
}

static int fill_refuses(FILE *f, void *ctx)
{
    (void)f;
    (void)ctx;
    return 1;
}

static void test_replace(void **state)
{
    (void)state;
    char p[128], sub[128];
    snprintf(p, sizeof p, "%s/out", dir);
    msc_replace_err e;
    assert_int_equal(msc_replace_buf(p, NULL, 0, "one\n", 4, &e), MSC_REPLACE_OK);
    struct stat st;
    assert_int_equal(stat(p, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600); /* mode 0: private */
    assert_int_equal(msc_replace_file(p, NULL, 0644, fill_text, "two\n", &e),
                     MSC_REPLACE_OK);
    assert_int_equal(stat(p, &st), 0);
    mode_t mask = umask(0);
    umask(mask);
    assert_int_equal(st.st_mode & 0777, 0644 & ~mask);
    /* a failing fill: the old file stays, no temporary remains */
    assert_int_equal(msc_replace_file(p, NULL, 0, fill_fails, NULL, &e),
                     MSC_REPLACE_FILL);
    uint8_t *b;
    size_t n;
    assert_int_equal(msc_read_file(p, 100, 0, &b, &n), MSC_READ_OK);
    assert_string_equal((char *)b, "two\n");
    free(b);
    assert_int_equal(dir_entries(dir), 1);
    /* the temporary in another directory, then renamed over p */
    snprintf(sub, sizeof sub, "%s/tmp", dir);
    assert_int_equal(mkdir(sub, 0700), 0);
    assert_int_equal(msc_replace_buf(p, sub, 0, "three\n", 6, &e), MSC_REPLACE_OK);
    assert_int_equal(msc_read_file(p, 100, 0, &b, &n), MSC_READ_OK);
    assert_string_equal((char *)b, "three\n");
    free(b);
    assert_int_equal(rmdir(sub), 0); /* empty: no temporary left there */
    /* no such directory: the temporary cannot be made, and says where */
    assert_int_equal(msc_replace_buf("/nonexistent-dir/f", NULL, 0, "x", 1, &e),
                     MSC_REPLACE_TEMP);
    assert_int_equal(e.errnum, ENOENT);
    assert_non_null(strstr(e.where, "/nonexistent-dir/f.tmp."));
    unlink(p);
}

static char *read_text(const char *p)
{
    uint8_t *b;
    size_t n;
    assert_int_equal(msc_read_file(p, 1000, 0, &b, &n), MSC_READ_OK);
    return (char *)b;
}

/* Writes text through the symlink link (made to point to to), which must
 * stay a link, and checks that target (the file it names) holds it. */
static void write_through_link(const char *link, const char *to,
                               const char *target, const char *text)
{
    msc_replace_err e;
    struct stat st;
    unlink(link);
    assert_int_equal(symlink(to, link), 0);
    assert_int_equal(msc_write_output(link, fill_text, (void *)text, &e),
                     MSC_REPLACE_OK);
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    char *t = read_text(target);
    assert_string_equal(t, text);
    free(t);
}

static void test_output_paths(void **state)
{
    (void)state;
    char p[128], link[128], fifo[128], dev[128];
    msc_replace_err e;
    struct stat st;
    /* a regular file: replaced (a new inode), umask's mode */
    snprintf(p, sizeof p, "%s/out", dir);
    assert_int_equal(msc_write_output(p, fill_text, "one\n", &e), MSC_REPLACE_OK);
    assert_int_equal(stat(p, &st), 0);
    ino_t first = st.st_ino;
    assert_int_equal(msc_write_output(p, fill_text, "two\n", &e), MSC_REPLACE_OK);
    assert_int_equal(stat(p, &st), 0);
    assert_true(st.st_ino != first);
    char *t = read_text(p);
    assert_string_equal(t, "two\n");
    free(t);
    /* through a symlink (relative, in another directory): the target is
     * replaced, the link stays */
    char sub[128];
    snprintf(sub, sizeof sub, "%s/sub", dir);
    assert_int_equal(mkdir(sub, 0700), 0);
    snprintf(link, sizeof link, "%s/sub/link", dir);
    write_through_link(link, "../out", p, "three\n");
    /* a dangling one: its target is made */
    char made[128];
    snprintf(made, sizeof made, "%s/made", dir);
    write_through_link(link, "../made", made, "four\n");
    /* a loop is an error that names the path */
    unlink(link);
    assert_int_equal(symlink("link", link), 0);
    assert_int_equal(msc_write_output(link, fill_text, "x", &e), MSC_REPLACE_NAME);
    assert_int_equal(e.errnum, ELOOP);
    assert_string_equal(e.where, link);
    unlink(link);
    /* a FIFO: written in place, still a FIFO, its reader gets it all */
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    pid_t reader = fork();
    assert_true(reader >= 0);
    if (reader == 0) {
        char got[16] = {0};
        int fd = open(fifo, O_RDONLY);
        ssize_t n = read(fd, got, sizeof got - 1);
        _exit(n == 5 && !strcmp(got, "fifo\n") ? 0 : 1);
    }
    assert_int_equal(msc_write_output(fifo, fill_text, "fifo\n", &e), MSC_REPLACE_OK);
    int status;
    assert_int_equal(waitpid(reader, &status, 0), reader);
    assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    assert_int_equal(lstat(fifo, &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
    /* a character device (a null device of our own; needs root) */
    snprintf(dev, sizeof dev, "%s/null", dir);
    if (mknod(dev, S_IFCHR | 0666, makedev(1, 3)) == 0) {
        assert_int_equal(msc_write_output(dev, fill_text, "gone\n", &e), MSC_REPLACE_OK);
        assert_int_equal(lstat(dev, &st), 0);
        assert_true(S_ISCHR(st.st_mode));
        assert_int_equal(major(st.st_rdev), 1);
        assert_int_equal(minor(st.st_rdev), 3);
        /* through a symlink too */
        assert_int_equal(symlink("null", link), 0);
        assert_int_equal(msc_write_output(link, fill_text, "gone\n", &e), MSC_REPLACE_OK);
        assert_int_equal(lstat(dev, &st), 0);
        assert_true(S_ISCHR(st.st_mode));
        unlink(link);
        unlink(dev);
    } else {
        assert_true(geteuid() != 0); /* root can make one: then it is tested */
    }
    /* a directory: refused, untouched */
    assert_int_equal(msc_write_output(sub, fill_text, "x", &e), MSC_REPLACE_WRITE);
    assert_int_equal(e.errnum, EISDIR);
    assert_string_equal(e.where, sub);
    /* a failing fill in place says so */
    assert_int_equal(msc_write_output("-", fill_refuses, NULL, &e), MSC_REPLACE_FILL);
    assert_string_equal(e.where, "standard output");
    unlink(fifo);
    unlink(made);
    unlink(p);
    rmdir(sub);
}

int main(void)
{
    signal(SIGPIPE, SIG_IGN); /* a writer past the reader's limit gets EPIPE */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_read_regular_and_limits),
        cmocka_unit_test(test_read_streams),
        cmocka_unit_test(test_replace),
        cmocka_unit_test(test_output_paths),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
