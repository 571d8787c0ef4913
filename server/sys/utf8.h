/*
 * utf8.h - UTF-8 validation shared by the job-spec layer and the daemon.
 */
#ifndef QC_UTF8_H
#define QC_UTF8_H

#include <stddef.h>

/* Length (1-4) of the valid UTF-8 sequence at s, which has n >= 1 bytes left,
 * or 0 when it is not one: overlong forms, surrogates and code points past
 * U+10FFFF are refused, as RFC 3629 says. */
size_t qc_utf8_seq(const unsigned char *s, size_t n);

#endif
