/* Bounded line reading for mscd's own text files (line_read.h). */
#include "net/line_read.h"

int line_read(FILE *f, char *buf, size_t cap)
{
    size_t n = 0;
    int c, any = 0;
    while ((c = getc(f)) != EOF) {
        any = 1;
        if (c == '\n')
            break;
        if (c == 0)
            return LINE_NUL;
        if (n == cap)
            return LINE_LONG;
        buf[n++] = (char)c;
    }
    buf[n] = '\0';
    return any ? LINE_OK : LINE_END;
}
