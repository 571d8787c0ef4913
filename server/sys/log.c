/*
 * log.c - leveled, line-atomic logging to stderr. The level is the only state
 * (an atomic int set at start); each line is formatted into a local buffer,
 * its control characters escaped, and written with a single write(2).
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
    char line[2048];
    char ts[32];
    qcd_rfc3339(qcd_now_ms(), ts);
    int n = snprintf(line, sizeof line, "%s %-5s ", ts,
                     names[level < 0   ? 0
                           : level > 3 ? 3
                                       : level]);
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    int m = vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    size_t mlen = m < 0 ? 0 : (size_t)m < sizeof msg ? (size_t)m : sizeof msg - 1;
    /* Messages quote what clients send (paths, names): a control character
     * becomes \xNN, so one message is one line and no client can forge the
     * next. */
    static const char hex[] = "0123456789abcdef";
    size_t len = (size_t)n;
    for (size_t i = 0; i < mlen && len + 5 < sizeof line; i++) {
        unsigned char c = (unsigned char)msg[i];
        if (c < 0x20 || c == 0x7f) {
            line[len++] = '\\';
            line[len++] = 'x';
            line[len++] = hex[c >> 4];
            line[len++] = hex[c & 15];
        } else {
            line[len++] = (char)c;
        }
    }
    line[len++] = '\n';
    ssize_t w = write(STDERR_FILENO, line, len);
    (void)w;
}

int qcd_log_limit_pass(qcd_log_limit *l, long period_ms, long *skipped)
{
    long long now = (long long)qcd_now_ms(), next = atomic_load(&l->next_ms);
    if (now < next || !atomic_compare_exchange_strong(&l->next_ms, &next, now + period_ms)) {
        atomic_fetch_add(&l->skipped, 1);
        return 0;
    }
    *skipped = atomic_exchange(&l->skipped, 0);
    return 1;
}
