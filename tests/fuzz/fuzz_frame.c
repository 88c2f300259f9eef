/* libFuzzer harness for the two frame readers: proto/frame.c (the client's)
 * and server/net/inframe.c (mscd's, with deadlines, a memory budget and spool
 * files). The input is a byte stream from a peer that then closes; both
 * readers read it frame by frame from a pipe and must agree on every
 * frame's status, length and bytes, and the budget must be whole again
 * afterwards. Frames over 64 bytes, or over what the small budget has left,
 * take inframe's spool path. */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "frame.h"
#include "net/inframe.h"
#include "daemon/log.h"

#define MAX_LEN 4096
#define MAX_INPUT 60000 /* under a pipe's 64 KiB, so writing never blocks */

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char spool_dir[] = "/tmp/fuzz_frame.XXXXXX";

static void remove_spool_dir(void)
{
    rmdir(spool_dir);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    if (!mkdtemp(spool_dir))
        abort();
    atexit(remove_spool_dir);
    return 0;
}

/* A pipe holding the input, its write end closed. */
static int feed(const uint8_t *data, size_t size)
{
    int p[2];
    if (pipe(p))
        abort();
    if (size && write(p[1], data, size) != (ssize_t)size)
        abort();
    close(p[1]);
    return p[0];
}

/* The two readers' statuses for the same stream event. */
static int same_status(int frame, int in)
{
    switch (frame) {
    case MSC_FRAME_OK: return in == INFRAME_OK;
    case MSC_FRAME_EOF: return in == INFRAME_EOF;
    case MSC_FRAME_IO: return in == INFRAME_IO;
    case MSC_FRAME_TOO_LARGE: return in == INFRAME_TOO_LARGE;
    default: return 0; /* no timeouts or allocation failures here */
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > MAX_INPUT)
        return 0;
    budget bud;
    budget_init(&bud, 256);
    int a = feed(data, size), b = feed(data, size);
    for (;;) {
        uint8_t *buf;
        uint32_t len;
        int fs = msc_frame_read(a, MAX_LEN, 1000, &buf, &len);
        double now = mscd_mono();
        inframe_rules r = {.max_len = MAX_LEN, .first_byte_by = now + 10,
                           .cap = HUGE_VAL, .base_s = 10, .min_rate = 1e6,
                           .memory_max = 64, .bud = &bud, .spool_dir = spool_dir};
        inframe f;
        int is = inframe_read(b, &r, &f);
        if (!same_status(fs, is) || len != f.len)
            abort();
        if (fs == MSC_FRAME_OK && memcmp(buf, f.buf, len))
            abort();
        free(buf);
        if (is == INFRAME_OK)
            inframe_free(&f, &bud);
        if (fs != MSC_FRAME_OK)
            break;
    }
    if (budget_used(&bud) != 0)
        abort();
    budget_fini(&bud);
    close(a);
    close(b);
    return 0;
}
