/*
 * sbuf.h - a growable, NUL-terminated text buffer (the JSON writer, the CSV
 * front, the metrics text). A failed allocation marks it failed: later
 * appends do nothing and qcd_sbuf_take returns NULL, so callers check once
 * at the end.
 */
#ifndef QCD_SBUF_H
#define QCD_SBUF_H

#include <stddef.h>

typedef struct qcd_sbuf {
    char *s;
    size_t n, cap;
    int failed;
} qcd_sbuf; /* zero-initialise: qcd_sbuf b = {0}; */

void qcd_sbuf_put(qcd_sbuf *b, const char *p, size_t n);
void qcd_sbuf_printf(qcd_sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The text (malloc'd, caller frees; its length in *len when len != NULL), or
 * NULL after a failure (the buffer is then freed). Leaves b empty. */
char *qcd_sbuf_take(qcd_sbuf *b, size_t *len);

#endif
