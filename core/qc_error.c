/*
 * qc_error.c - status strings and the error filler. No global state: the
 * strings are constant and the message goes to the caller's struct.
 */
#include "qc_error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *qc_strerror(int code)
{
    switch (code) {
    case QC_OK:
        return "ok";
    case QC_CONTINUE:
        return "not finished";
    case QC_EINVAL:
        return "invalid argument";
    case QC_ENOMEM:
        return "out of memory";
    case QC_ECANCELLED:
        return "cancelled";
    case QC_ELIMIT:
        return "limit exceeded";
    case QC_ENUMERIC:
        return "numerical failure";
    case QC_EFORMAT:
        return "malformed or mismatched buffer";
    case QC_EINFEASIBLE:
        return "no feasible design";
    default:
        return "unknown error";
    }
}

int qc_fail(qc_error *err, int code, const char *path, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        snprintf(err->path, sizeof err->path, "%s", path ? path : "");
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return code;
}
