/*
 * sbuf.c - growable text buffer (sbuf.h).
 */
#include "sbuf.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Room for n more bytes and the NUL. */
static int reserve(qcd_sbuf *b, size_t n)
{
    if (b->failed)
        return -1;
    if (b->n + n + 1 <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->n + n + 1)
        cap *= 2;
    char *t = realloc(b->s, cap);
    if (!t) {
        b->failed = 1;
        return -1;
    }
    b->s = t;
    b->cap = cap;
    return 0;
}

void qcd_sbuf_put(qcd_sbuf *b, const char *p, size_t n)
{
    if (reserve(b, n) != 0)
        return;
    memcpy(b->s + b->n, p, n);
    b->n += n;
    b->s[b->n] = '\0';
}

void qcd_sbuf_printf(qcd_sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0) {
        b->failed = 1;
        return;
    }
    if (reserve(b, (size_t)n) != 0)
        return;
    va_start(ap, fmt);
    vsnprintf(b->s + b->n, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->n += (size_t)n;
}

char *qcd_sbuf_take(qcd_sbuf *b, size_t *len)
{
    char *s = b->s;
    if (b->failed) {
        free(s);
        s = NULL;
    } else if (!s) {
        s = calloc(1, 1);
    }
    if (len)
        *len = s ? b->n : 0;
    memset(b, 0, sizeof *b);
    return s;
}
