/*
 * log.h - the daemon's log: one line per event on stderr,
 * "2025-01-31T12:00:00.123Z level message", filtered by --log-level.
 * Thread-safe (one write() per line, so lines never interleave).
 */
#ifndef QCD_LOG_H
#define QCD_LOG_H

enum { QCD_LOG_ERROR = 0, QCD_LOG_WARN = 1, QCD_LOG_INFO = 2, QCD_LOG_DEBUG = 3 };

/* "error", "warn", "info", "debug" -> level, -1 if unknown. */
int qcd_log_parse_level(const char *s);
void qcd_log_set_level(int level);
int qcd_log_enabled(int level);

void qcd_log(int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
