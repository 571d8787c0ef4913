/*
 * log.h - the daemon's log: one line per event on stderr,
 * "2025-01-31T12:00:00.123Z level message", filtered by --log-level.
 * Thread-safe (one write() per line, so lines never interleave). Control
 * characters in the message (a %0A decoded from a URL, say) are written as
 * \xNN, so a logged string can never start a line of its own.
 */
#ifndef QCD_LOG_H
#define QCD_LOG_H

enum { QCD_LOG_ERROR = 0, QCD_LOG_WARN = 1, QCD_LOG_INFO = 2, QCD_LOG_DEBUG = 3 };

/* "error", "warn", "info", "debug" -> level, -1 if unknown. */
int qcd_log_parse_level(const char *s);
void qcd_log_set_level(int level);
int qcd_log_enabled(int level);

/* A rate limit for a kind of line that a client can cause at will (a
 * refused connection, a slow request closed): static storage, zeroed. */
typedef struct qcd_log_limit {
    _Atomic long long next_ms; /* qcd_now_ms() before which the kind stays quiet */
    _Atomic long skipped;      /* lines not logged since the last one */
} qcd_log_limit;

/* 1 when a line of this kind may be logged now (then at most one per
 * period_ms), with *skipped = how many were held back since the last one;
 * 0 when it must be dropped (counted). */
int qcd_log_limit_pass(qcd_log_limit *l, long period_ms, long *skipped);

void qcd_log(int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
