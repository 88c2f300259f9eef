/* Reading a text file line by line with a bound: the token file and the
 * config file, which an administrator writes but mscd must not trust to be
 * well formed (a NUL byte or an over-long line is refused with its line
 * number, never cut in two or read past). */
#ifndef MSCD_LINE_READ_H
#define MSCD_LINE_READ_H

#include <stddef.h>
#include <stdio.h>

enum {
    LINE_END = 0,   /* end of the file: buf is empty */
    LINE_OK = 1,    /* a line in buf, without its newline, NUL-terminated */
    LINE_NUL = -1,  /* the line holds a NUL byte */
    LINE_LONG = -2, /* the line is longer than cap bytes */
};

/* One line of f into buf, which has room for cap + 1 bytes. The last line
 * needs no newline. */
int line_read(FILE *f, char *buf, size_t cap);

#endif
