/* mscd's token file (server/net/auth.c): named and bare tokens, comments,
 * refusals naming the line, and the match of a hello's token. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "net/auth.h"

static char path[] = "/tmp/test_auth.XXXXXX";

static void write_file(const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    fclose(f);
}

static auth_tokens *load_ok(const char *text)
{
    write_file(text, strlen(text));
    auth_tokens *t = NULL;
    msc_err err;
    int rc = auth_load(path, &t, &err);
    if (rc)
        fail_msg("refused: %s", err.msg);
    return t;
}

/* The file is refused with a message holding want (e.g. ":3: "). */
static void load_refused(const char *text, size_t len, const char *want)
{
    write_file(text, len);
    auth_tokens *t = (auth_tokens *)path; /* must become NULL */
    msc_err err;
    assert_int_equal(auth_load(path, &t, &err), MSC_EINPUT);
    assert_null(t);
    if (!strstr(err.msg, want))
        fail_msg("'%s' does not say '%s'", err.msg, want);
}

static void test_named_and_bare(void **state)
{
    (void)state;
    auth_tokens *t = load_ok("# lab tokens\n"
                             "\n"
                             "alice   s3cret-a\n"
                             "\tbob\tb0b-token  \r\n"
                             "   # indented comment\n"
                             "bare-token-of-old\n"
                             "carol.x_y-z c\xc3\xa9");  /* no final newline */
    assert_int_equal(auth_count(t), 4);
    assert_string_equal(auth_match(t, "s3cret-a"), "alice");
    assert_string_equal(auth_match(t, "b0b-token"), "bob");
    assert_string_equal(auth_match(t, "bare-token-of-old"), AUTH_DEFAULT_NAME);
    assert_string_equal(auth_match(t, "c\xc3\xa9"), "carol.x_y-z");
    assert_null(auth_match(t, "alice"));          /* a name is no token */
    assert_null(auth_match(t, "s3cret-a "));
    assert_null(auth_match(t, "s3cret-"));
    assert_null(auth_match(t, ""));
    assert_null(auth_match(t, NULL));
    auth_free(t);
    /* the old format: the whole file one token with its newline */
    t = load_ok("s3cret-token\n");
    assert_string_equal(auth_match(t, "s3cret-token"), "default");
    auth_free(t);
}

static void test_refusals_name_the_line(void **state)
{
    (void)state;
    const char dup_name[] = "alice a1\n# c\nalice a2\n";
    load_refused(dup_name, sizeof dup_name - 1, ":3: the name 'alice' is "
                 "taken already (line 1)");
    const char dup_token[] = "alice same\nbob same\n";
    load_refused(dup_token, sizeof dup_token - 1, ":2: the same token as "
                 "line 1");
    const char two_bare[] = "one\ntwo\n";
    load_refused(two_bare, sizeof two_bare - 1, ":2: the name 'default'");
    const char three[] = "alice my secret\n";
    load_refused(three, sizeof three - 1, ":1: expected NAME TOKEN");
    const char bad_name[] = "ok t1\nal/ice t2\n";
    load_refused(bad_name, sizeof bad_name - 1, ":2: the name must be");
    const char nul[] = "alice a\0b\n";
    load_refused(nul, sizeof nul - 1, ":1: a NUL byte");
    const char latin1[] = "alice caf\xe9\n";
    load_refused(latin1, sizeof latin1 - 1, ":1: the token is not UTF-8");
    const char ctl[] = "alice a\x01z\n";
    load_refused(ctl, sizeof ctl - 1, ":1: the token holds a control");
    const char empty[] = "# nothing\n\n";
    load_refused(empty, sizeof empty - 1, "holds no token");
    load_refused("", 0, "holds no token");

    char *big = malloc(9000);
    assert_non_null(big);
    memset(big, 'k', 4096); /* the longest token */
    memcpy(big + 4096, "\n", 2);
    auth_tokens *t = load_ok(big);
    auth_free(t);
    memcpy(big, "x ", 2); /* a name and a 4094-byte token */
    t = load_ok(big);
    auth_free(t);
    memset(big, 'k', 4097);
    memcpy(big + 4097, "\n", 2);
    load_refused(big, 4098, ":1: the token must be 1..4096 bytes");
    memset(big, 'k', 9000);
    load_refused(big, 9000, ":1: the line is too long");
    free(big);
    msc_err err;
    assert_int_equal(auth_load("/nonexistent/tokens", &t, &err), MSC_EINPUT);
}

int main(void)
{
    int fd = mkstemp(path);
    if (fd < 0)
        return 1;
    close(fd);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_named_and_bare),
        cmocka_unit_test(test_refusals_name_the_line),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    unlink(path);
    return rc;
}
