/* Framing (proto/frame.c): round trips, the length limit, truncation at
 * every point, clean close, timeouts, and writes to a closed peer. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "daemon/config.h"
#include "frame.h"
#include "msc_client.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

static void pair(int sv[2])
{
    assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
}

static void put_raw(int fd, const void *p, size_t n)
{
    assert_int_equal(write(fd, p, n), (ssize_t)n);
}

static void test_round_trip_and_header(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    const uint8_t msg[] = "hello, frame";
    assert_int_equal(msc_frame_write(sv[0], msg, sizeof msg), MSC_FRAME_OK);
    uint8_t hdr[4];
    assert_int_equal(read(sv[1], hdr, 4), 4);
    /* 13 bytes, big-endian */
    assert_int_equal(hdr[0], 0);
    assert_int_equal(hdr[1], 0);
    assert_int_equal(hdr[2], 0);
    assert_int_equal(hdr[3], sizeof msg);
    uint8_t body[sizeof msg];
    assert_int_equal(read(sv[1], body, sizeof body), (ssize_t)sizeof body);
    assert_memory_equal(body, msg, sizeof msg);

    assert_int_equal(msc_frame_write(sv[0], msg, sizeof msg), MSC_FRAME_OK);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(sv[1], 1024, 1000, &buf, &len), MSC_FRAME_OK);
    assert_int_equal(len, sizeof msg);
    assert_memory_equal(buf, msg, sizeof msg);
    free(buf);
    close(sv[0]);
    close(sv[1]);
}

static void test_length_is_big_endian(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    /* 0x00000102 = 258 bytes */
    uint8_t frame[4 + 258] = {0, 0, 1, 2};
    for (int i = 0; i < 258; i++)
        frame[4 + i] = (uint8_t)i;
    put_raw(sv[0], frame, sizeof frame);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(sv[1], 1024, 1000, &buf, &len), MSC_FRAME_OK);
    assert_int_equal(len, 258);
    assert_memory_equal(buf, frame + 4, 258);
    free(buf);
    close(sv[0]);
    close(sv[1]);
}

static void test_empty_frame(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    assert_int_equal(msc_frame_write(sv[0], NULL, 0), MSC_FRAME_OK);
    uint8_t *buf;
    uint32_t len = 99;
    assert_int_equal(msc_frame_read(sv[1], 16, 1000, &buf, &len), MSC_FRAME_OK);
    assert_int_equal(len, 0);
    assert_non_null(buf);
    free(buf);
    close(sv[0]);
    close(sv[1]);
}

/* A frame of exactly the maximum passes; one byte more is refused after
 * the header, leaving the body unread. */
static void test_limit_boundary(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    uint8_t body[101];
    memset(body, 7, sizeof body);
    assert_int_equal(msc_frame_write(sv[0], body, 100), MSC_FRAME_OK);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(sv[1], 100, 1000, &buf, &len), MSC_FRAME_OK);
    assert_int_equal(len, 100);
    free(buf);

    assert_int_equal(msc_frame_write(sv[0], body, 101), MSC_FRAME_OK);
    assert_int_equal(msc_frame_read(sv[1], 100, 1000, &buf, &len), MSC_FRAME_TOO_LARGE);
    assert_null(buf);
    assert_int_equal(len, 101);
    uint8_t rest[101];
    assert_int_equal(read(sv[1], rest, sizeof rest), 101);
    assert_memory_equal(rest, body, 101);
    close(sv[0]);
    close(sv[1]);
}

static void test_absurd_length_refused(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    const uint8_t hdr[4] = {0xff, 0xff, 0xff, 0xff};
    put_raw(sv[0], hdr, 4);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(sv[1], MSC_DEFAULT_MAX_FRAME, 1000, &buf, &len),
                     MSC_FRAME_TOO_LARGE);
    assert_null(buf);
    assert_int_equal(len, 0xffffffffu);
    close(sv[0]);
    close(sv[1]);
}

static void test_clean_eof(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    close(sv[0]);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(sv[1], 16, 1000, &buf, &len), MSC_FRAME_EOF);
    assert_null(buf);
    close(sv[1]);
}

/* Close after every possible prefix of a 4+5-byte frame: 0 bytes is a clean
 * EOF, anything else is a broken frame. */
static void test_truncated_everywhere(void **state)
{
    (void)state;
    const uint8_t frame[9] = {0, 0, 0, 5, 'a', 'b', 'c', 'd', 'e'};
    for (size_t cut = 0; cut < sizeof frame; cut++) {
        int sv[2];
        pair(sv);
        if (cut)
            put_raw(sv[0], frame, cut);
        close(sv[0]);
        uint8_t *buf;
        uint32_t len;
        int rc = msc_frame_read(sv[1], 16, 1000, &buf, &len);
        assert_int_equal(rc, cut == 0 ? MSC_FRAME_EOF : MSC_FRAME_IO);
        assert_null(buf);
        close(sv[1]);
    }
}

static void test_timeout(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(sv[1], 16, 20, &buf, &len), MSC_FRAME_TIMEOUT);
    /* a partial header, then silence */
    put_raw(sv[0], "\0\0", 2);
    assert_int_equal(msc_frame_read(sv[1], 16, 20, &buf, &len), MSC_FRAME_TIMEOUT);
    assert_null(buf);
    close(sv[0]);
    close(sv[1]);
}

/* Without MSG_NOSIGNAL this would kill the test with SIGPIPE. */
static void test_write_to_closed_peer(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    close(sv[1]);
    uint8_t body[64] = {0};
    assert_int_equal(msc_frame_write(sv[0], body, sizeof body), MSC_FRAME_IO);
    close(sv[0]);
}

static void test_pipe(void **state)
{
    (void)state;
    int p[2];
    assert_int_equal(pipe(p), 0);
    assert_int_equal(msc_frame_write(p[1], (const uint8_t *)"xyz", 3), MSC_FRAME_OK);
    close(p[1]);
    uint8_t *buf;
    uint32_t len;
    assert_int_equal(msc_frame_read(p[0], 16, 1000, &buf, &len), MSC_FRAME_OK);
    assert_int_equal(len, 3);
    assert_memory_equal(buf, "xyz", 3);
    free(buf);
    assert_int_equal(msc_frame_read(p[0], 16, 1000, &buf, &len), MSC_FRAME_EOF);
    close(p[0]);
}

typedef struct writer {
    int fd;
    const uint8_t *data;
    uint32_t len;
    int bytewise;
    int rc;
} writer;

static void *write_thread(void *arg)
{
    writer *w = arg;
    if (!w->bytewise) {
        w->rc = msc_frame_write(w->fd, w->data, w->len);
        return NULL;
    }
    uint8_t hdr[4] = {(uint8_t)(w->len >> 24), (uint8_t)(w->len >> 16),
                      (uint8_t)(w->len >> 8), (uint8_t)w->len};
    for (int i = 0; i < 4; i++)
        w->rc |= write(w->fd, hdr + i, 1) != 1;
    for (uint32_t i = 0; i < w->len; i++)
        w->rc |= write(w->fd, w->data + i, 1) != 1;
    return NULL;
}

/* Larger than any socket buffer (so reads and writes are partial), and one
 * byte per write. */
static void test_large_and_bytewise(void **state)
{
    (void)state;
    for (int bytewise = 0; bytewise < 2; bytewise++) {
        uint32_t n = bytewise ? 3000 : 4u << 20;
        uint8_t *data = malloc(n);
        assert_non_null(data);
        for (uint32_t i = 0; i < n; i++)
            data[i] = (uint8_t)(i * 2654435761u >> 13);
        int sv[2];
        pair(sv);
        writer w = {sv[0], data, n, bytewise, 0};
        pthread_t t;
        assert_int_equal(pthread_create(&t, NULL, write_thread, &w), 0);
        uint8_t *buf;
        uint32_t len;
        assert_int_equal(msc_frame_read(sv[1], n, 5000, &buf, &len), MSC_FRAME_OK);
        pthread_join(t, NULL);
        assert_int_equal(w.rc, 0);
        assert_int_equal(len, n);
        assert_memory_equal(buf, data, n);
        free(buf);
        free(data);
        close(sv[0]);
        close(sv[1]);
    }
}

static void test_strerror(void **state)
{
    (void)state;
    const int codes[] = {MSC_FRAME_OK, MSC_FRAME_EOF, MSC_FRAME_IO,
                         MSC_FRAME_TOO_LARGE, MSC_FRAME_TIMEOUT, MSC_FRAME_NOMEM};
    for (size_t i = 0; i < 6; i++) {
        assert_true(strlen(msc_frame_strerror(codes[i])) > 0);
        for (size_t j = 0; j < i; j++)
            assert_string_not_equal(msc_frame_strerror(codes[i]),
                                    msc_frame_strerror(codes[j]));
    }
    assert_string_equal(msc_frame_strerror(42), "unknown framing error");
}

/* The default addresses spelled as strings name the wire's port. */
static void test_default_addresses(void **state)
{
    (void)state;
    char want[32];
    snprintf(want, sizeof want, "127.0.0.1:%d", MSC_DEFAULT_PORT);
    assert_string_equal(MSCD_DEFAULT_LISTEN, want);
    assert_string_equal(MSC_CLIENT_DEFAULT_SERVER, want);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_addresses),
        cmocka_unit_test(test_round_trip_and_header),
        cmocka_unit_test(test_length_is_big_endian),
        cmocka_unit_test(test_empty_frame),
        cmocka_unit_test(test_limit_boundary),
        cmocka_unit_test(test_absurd_length_refused),
        cmocka_unit_test(test_clean_eof),
        cmocka_unit_test(test_truncated_everywhere),
        cmocka_unit_test(test_timeout),
        cmocka_unit_test(test_write_to_closed_peer),
        cmocka_unit_test(test_pipe),
        cmocka_unit_test(test_large_and_bytewise),
        cmocka_unit_test(test_strerror),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
