/*
 * qctest.h - a small GSL-style test harness: checks with explicit tolerances,
 * a label per check, and a summary line that sets the exit code.
 * Include it from exactly one translation unit per test program.
 */
#ifndef QCTEST_H
#define QCTEST_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

static int qct_passed, qct_failed, qct_verbose = -1;

__attribute__((unused, format(printf, 2, 0))) static void qct_report(int ok, const char *fmt,
                                                                     va_list ap)
{
    if (qct_verbose < 0)
        qct_verbose = getenv("QCTEST_VERBOSE") != NULL;
    if (ok)
        qct_passed++;
    else
        qct_failed++;
    if (!ok || qct_verbose) {
        printf("%s: ", ok ? "PASS" : "FAIL");
        vprintf(fmt, ap);
        printf("\n");
    }
}

/* check(cond, label...) */
__attribute__((unused, format(printf, 2, 3))) static void check(int cond, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    qct_report(cond, fmt, ap);
    va_end(ap);
}

/* |got - want| <= tol * |want|, labelled with both values. */
__attribute__((unused)) static void check_rel(double got, double want, double tol,
                                              const char *label)
{
    int ok = isfinite(got) && fabs(got - want) <= tol * fabs(want);
    char buf[512];
    snprintf(buf, sizeof buf, "%s: got %.12g want %.12g (rel %.3g, tol %.3g)", label, got, want,
             want != 0 ? fabs(got - want) / fabs(want) : fabs(got - want), tol);
    check(ok, "%s", buf);
}

__attribute__((unused)) static void check_abs(double got, double want, double tol,
                                              const char *label)
{
    int ok = isfinite(got) && fabs(got - want) <= tol;
    check(ok, "%s: got %.12g want %.12g (abs %.3g, tol %.3g)", label, got, want, fabs(got - want),
          tol);
}

__attribute__((unused)) static int check_summary(const char *suite)
{
    printf("%s: %d passed, %d failed\n", suite, qct_passed, qct_failed);
    return qct_failed ? 1 : (qct_passed ? 0 : 1);
}

#endif
