/* mscd's deadline framing (server/net/inframe.c, outframe.c) and its memory
 * budget (server/net/budget.c): frames in memory or spooled, the budget held
 * and given back, every deadline (idle, trickle, cap, answer not read), a
 * frame over the limit, closes at every point. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "dir_entries.h"
#include "net/budget.h"
#include "net/inframe.h"
#include "daemon/log.h"
#include "net/outframe.h"

#include <dirent.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

static char spool_dir[] = "/tmp/test_inframe.XXXXXX";

static void pair(int sv[2])
{
    assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
}

static void put_frame(int fd, const uint8_t *body, uint32_t n)
{
    uint8_t hdr[4] = {(uint8_t)(n >> 24), (uint8_t)(n >> 16),
                      (uint8_t)(n >> 8), (uint8_t)n};
    assert_int_equal(write(fd, hdr, 4), 4);
    for (uint32_t done = 0; done < n;) {
        ssize_t w = write(fd, body + done, n - done);
        assert_true(w > 0);
        done += (uint32_t)w;
    }
}

static int spool_files(void)
{
    int n = dir_entries(spool_dir);
    assert_true(n >= 0);
    return n;
}

/* Rules with generous times unless a test narrows them. */
static inframe_rules rules(budget *b, uint32_t memory_max)
{
    double now = mscd_mono();
    inframe_rules r = {.max_len = 1u << 24, .first_byte_by = now + 5,
                       .cap = HUGE_VAL, .base_s = 5, .min_rate = 1 << 20,
                       .memory_max = memory_max, .bud = b,
                       .spool_dir = spool_dir};
    return r;
}

typedef struct writer {
    int fd;
    const uint8_t *body;
    uint32_t n;
} writer;

/* Frames larger than a socket buffer need a reader while they are written. */
static void *write_frame(void *arg)
{
    writer *w = arg;
    put_frame(w->fd, w->body, w->n);
    return NULL;
}

static void test_budget_rules(void **state)
{
    (void)state;
    budget b;
    budget_init(&b, 100);
    assert_true(budget_try(&b, 60));
    assert_false(budget_try(&b, 41));
    assert_true(budget_try(&b, 40));
    assert_int_equal(budget_used(&b), 100);
    budget_release(&b, 100);
    /* larger than the whole budget: only when nothing else is held */
    assert_true(budget_try(&b, 500));
    assert_false(budget_try(&b, 1));
    budget_release(&b, 500);
    assert_int_equal(budget_wait(&b, 10), 0);
    budget_close(&b);
    assert_int_equal(budget_wait(&b, 10), -1);
    assert_false(budget_try(&b, 1));
    budget_fini(&b);
}

static void *release_later(void *arg)
{
    usleep(100 * 1000);
    budget_release(arg, 80);
    return NULL;
}

static void test_budget_wait_wakes(void **state)
{
    (void)state;
    budget b;
    budget_init(&b, 100);
    assert_true(budget_try(&b, 80));
    pthread_t t;
    pthread_create(&t, NULL, release_later, &b);
    assert_int_equal(budget_wait(&b, 50), 0); /* waits for the release */
    assert_int_equal(budget_used(&b), 50);
    pthread_join(t, NULL);
    budget_fini(&b);
}

static void test_small_frame_in_memory(void **state)
{
    (void)state;
    budget b;
    budget_init(&b, 1 << 20);
    int sv[2];
    pair(sv);
    const uint8_t msg[] = "a small request";
    put_frame(sv[0], msg, sizeof msg);
    inframe_rules r = rules(&b, 1024);
    inframe f;
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_OK);
    assert_int_equal(f.len, sizeof msg);
    assert_memory_equal(f.buf, msg, sizeof msg);
    assert_false(f.spooled);
    assert_int_equal(f.held, 2 * sizeof msg);
    assert_int_equal(budget_used(&b), 2 * sizeof msg);
    inframe_free(&f, &b);
    assert_int_equal(budget_used(&b), 0);
    /* an empty frame is a frame */
    put_frame(sv[0], msg, 0);
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_OK);
    assert_int_equal(f.len, 0);
    assert_non_null(f.buf);
    inframe_free(&f, &b);
    /* then a clean close between frames */
    close(sv[0]);
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_EOF);
    close(sv[1]);
    budget_fini(&b);
}

typedef struct releaser {
    budget *b;
    size_t n;
} releaser;

static void *release_soon(void *arg)
{
    releaser *r = arg;
    usleep(200 * 1000);
    budget_release(r->b, r->n);
    return NULL;
}

/* A frame of n bytes through the spool; held_before bytes of the budget
 * are held by someone else and given back 200 ms later. */
static void spooled_round_trip(uint32_t n, uint32_t memory_max, size_t limit,
                               size_t held_before)
{
    budget b;
    budget_init(&b, limit);
    pthread_t rt;
    releaser rel = {&b, held_before};
    if (held_before) {
        assert_true(budget_try(&b, held_before));
        pthread_create(&rt, NULL, release_soon, &rel);
    }
    uint8_t *body = malloc(n);
    for (uint32_t i = 0; i < n; i++)
        body[i] = (uint8_t)(i * 7 + 3);
    int sv[2];
    pair(sv);
    writer w = {sv[0], body, n};
    pthread_t t;
    pthread_create(&t, NULL, write_frame, &w);
    inframe_rules r = rules(&b, memory_max);
    inframe f;
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_OK);
    pthread_join(t, NULL);
    if (held_before)
        pthread_join(rt, NULL);
    assert_true(f.spooled);
    assert_int_equal(f.len, n);
    assert_memory_equal(f.buf, body, n);
    /* read back only once the other holder let go */
    assert_int_equal(budget_used(&b), 2 * (size_t)n);
    assert_int_equal(spool_files(), 0); /* unlinked from the start */
    inframe_free(&f, &b);
    assert_int_equal(budget_used(&b), 0);
    close(sv[0]);
    close(sv[1]);
    free(body);
    budget_fini(&b);
}

static void test_large_frame_spooled(void **state)
{
    (void)state;
    spooled_round_trip(3u << 20, 1u << 20, 64u << 20, 0);
}

static void test_spooled_when_budget_spent(void **state)
{
    (void)state;
    /* small enough for memory, but the budget is nearly spent */
    spooled_round_trip(4000, 1u << 20, 10000, 9000);
}

static void test_too_large_refused_from_header(void **state)
{
    (void)state;
    budget b;
    budget_init(&b, 1 << 20);
    int sv[2];
    pair(sv);
    uint8_t hdr[4] = {0x7f, 0xff, 0xff, 0xf0};
    assert_int_equal(write(sv[0], hdr, 4), 4);
    inframe_rules r = rules(&b, 1024);
    r.max_len = 65536;
    inframe f;
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_TOO_LARGE);
    assert_int_equal(f.len, 0x7ffffff0u);
    assert_null(f.buf);
    assert_int_equal(budget_used(&b), 0);
    close(sv[0]);
    close(sv[1]);
    budget_fini(&b);
}

static void test_closed_inside_a_frame(void **state)
{
    (void)state;
    budget b;
    budget_init(&b, 1 << 20);
    for (int spool = 0; spool < 2; spool++) {
        for (int cut = 1; cut <= 6; cut++) {
            int sv[2];
            pair(sv);
            uint8_t raw[6] = {0, 0, 0, 100, 'a', 'b'};
            assert_int_equal(write(sv[0], raw, (size_t)cut), cut);
            close(sv[0]);
            inframe_rules r = rules(&b, spool ? 10 : 1024);
            inframe f;
            assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_IO);
            close(sv[1]);
        }
    }
    assert_int_equal(budget_used(&b), 0);
    assert_int_equal(spool_files(), 0);
    budget_fini(&b);
}

static void test_idle_and_cap(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    inframe_rules r = rules(NULL, 1024);
    inframe f;
    double t0 = mscd_mono();
    r.first_byte_by = t0 + 0.2;
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_IDLE);
    double t = mscd_mono() - t0;
    assert_true(t >= 0.19 && t < 1.0);
    /* the cap (the hello deadline) comes first: LATE, not IDLE */
    t0 = mscd_mono();
    r.first_byte_by = t0 + 5;
    r.cap = t0 + 0.2;
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_LATE);
    t = mscd_mono() - t0;
    assert_true(t >= 0.19 && t < 1.0);
    close(sv[0]);
    close(sv[1]);
}

typedef struct trickler {
    int fd;
    int bytes;
    int every_ms;
} trickler;

static void *trickle(void *arg)
{
    trickler *k = arg;
    uint8_t raw[4 + 100] = {0, 0, 0, 100};
    for (int i = 0; i < k->bytes; i++) {
        if (write(k->fd, raw + i, 1) != 1)
            break;
        usleep((useconds_t)k->every_ms * 1000);
    }
    return NULL;
}

/* A byte every 50 ms keeps any per-read timeout happy; the frame's own
 * deadline (base 0.3 s + 100 / 1000 s) still ends it. */
static void trickled_frame_is_late(uint32_t memory_max)
{
    budget b;
    budget_init(&b, 1 << 20);
    int sv[2];
    pair(sv);
    trickler k = {sv[0], 60, 50};
    pthread_t t;
    pthread_create(&t, NULL, trickle, &k);
    inframe_rules r = rules(&b, memory_max);
    r.base_s = 0.3;
    r.min_rate = 1000;
    inframe f;
    double t0 = mscd_mono();
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_LATE);
    double el = mscd_mono() - t0;
    assert_true(el >= 0.39 && el < 1.5);
    assert_int_equal(f.len, 100);
    assert_int_equal(budget_used(&b), 0);
    close(sv[1]);
    pthread_join(t, NULL);
    close(sv[0]);
    budget_fini(&b);
}

static void test_trickle_hits_the_frame_deadline(void **state)
{
    (void)state;
    trickled_frame_is_late(1024); /* in memory */
    trickled_frame_is_late(10);   /* spooled */
    assert_int_equal(spool_files(), 0);
}

static void test_answer_not_read_is_late(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    uint32_t n = 8u << 20; /* far more than a socket buffer */
    uint8_t *body = calloc(1, n);
    double t0 = mscd_mono();
    assert_int_equal(outframe_write(sv[0], body, n, t0 + 0.3), OUTFRAME_LATE);
    double el = mscd_mono() - t0;
    assert_true(el >= 0.29 && el < 1.5);
    close(sv[1]);
    assert_int_equal(outframe_write(sv[0], body, 10, mscd_mono() + 1),
                     OUTFRAME_IO);
    close(sv[0]);
    free(body);
}

static void test_answer_round_trip(void **state)
{
    (void)state;
    int sv[2];
    pair(sv);
    budget b;
    budget_init(&b, 1 << 20);
    const uint8_t msg[] = "an answer";
    assert_int_equal(outframe_write(sv[0], msg, sizeof msg, mscd_mono() + 1),
                     OUTFRAME_OK);
    inframe_rules r = rules(&b, 1024);
    inframe f;
    assert_int_equal(inframe_read(sv[1], &r, &f), INFRAME_OK);
    assert_int_equal(f.len, sizeof msg);
    assert_memory_equal(f.buf, msg, sizeof msg);
    inframe_free(&f, &b);
    close(sv[0]);
    close(sv[1]);
    budget_fini(&b);
}

int main(void)
{
    signal(SIGPIPE, SIG_IGN); /* writers in threads outlive their readers */
    if (!mkdtemp(spool_dir)) {
        perror("mkdtemp");
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_budget_rules),
        cmocka_unit_test(test_budget_wait_wakes),
        cmocka_unit_test(test_small_frame_in_memory),
        cmocka_unit_test(test_large_frame_spooled),
        cmocka_unit_test(test_spooled_when_budget_spent),
        cmocka_unit_test(test_too_large_refused_from_header),
        cmocka_unit_test(test_closed_inside_a_frame),
        cmocka_unit_test(test_idle_and_cap),
        cmocka_unit_test(test_trickle_hits_the_frame_deadline),
        cmocka_unit_test(test_answer_not_read_is_late),
        cmocka_unit_test(test_answer_round_trip),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(spool_dir);
    return rc;
}
