/*
 * log.c - leveled, line-atomic logging to stderr. The level is the only state
 * (an atomic int set at start); each line is formatted into a local buffer
 * and written with a single write(2).
 */
#include "log.h"
#include "qcd_util.h"

#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static atomic_int log_level = QCD_LOG_INFO;
static const char *const names[] = {"error", "warn", "info", "debug"};

int qcd_log_parse_level(const char *s)
{
    for (int i = 0; s && i < 4; i++)
        if (strcmp(s, names[i]) == 0)
            return i;
    if (s && strcmp(s, "warning") == 0)
        return QCD_LOG_WARN;
    return -1;
}

void qcd_log_set_level(int level)
{
    atomic_store(&log_level, level);
}

int qcd_log_enabled(int level)
{
    return level <= atomic_load(&log_level);
}

void qcd_log(int level, const char *fmt, ...)
{
    if (!qcd_log_enabled(level))
        return;
    char line[1024];
    char ts[32];
    qcd_rfc3339(qcd_now_ms(), ts);
    int n = snprintf(line, sizeof line, "%s %-5s ", ts,
                     names[level < 0   ? 0
                           : level > 3 ? 3
                                       : level]);
    va_list ap;
    va_start(ap, fmt);
    int m = vsnprintf(line + n, sizeof line - (size_t)n - 1, fmt, ap);
    va_end(ap);
    size_t len = (size_t)n + (m < 0 ? 0 : (size_t)m);
    if (len > sizeof line - 2)
        len = sizeof line - 2;
    line[len++] = '\n';
    ssize_t w = write(STDERR_FILENO, line, len);
    (void)w;
}
