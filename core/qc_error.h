/*
 * qc_error.h - status codes and the error value shared by every core module.
 *
 * Every fallible core function returns an int status (QC_OK = 0) and, when the
 * caller passes a non-NULL qc_error, fills it with the code, a human-readable
 * message and, for input errors, the JSON pointer of the offending field.
 * Codes are appended only, never renumbered.
 */
#ifndef QC_ERROR_H
#define QC_ERROR_H

#include <stddef.h>

enum {
    QC_OK = 0,          /* success */
    QC_CONTINUE = 1,    /* an iterative object is not finished: call step again */
    QC_EINVAL = -1,     /* an argument breaks a documented rule */
    QC_ENOMEM = -2,     /* an allocation failed */
    QC_ECANCELLED = -3, /* the caller's cancel callback asked to stop */
    QC_ELIMIT = -4,     /* a documented limit (steps, samples, budget) is exceeded */
    QC_ENUMERIC = -5,   /* the computation produced NaN/Inf or a singular system */
    QC_EFORMAT = -6,    /* a serialised buffer (checkpoint) is malformed or mismatched */
    QC_EINFEASIBLE = -7 /* no design satisfies the constraint */
};

#define QC_ERROR_MSG_SIZE  256
#define QC_ERROR_PATH_SIZE 128

typedef struct qc_error {
    int code;
    char path[QC_ERROR_PATH_SIZE];   /* JSON pointer of the field at fault, or "" */
    char message[QC_ERROR_MSG_SIZE]; /* what rule was broken, in plain words */
} qc_error;

/* Static text for a status code; never NULL. */
const char *qc_strerror(int code);

/* Fill err (if non-NULL) with code, path (may be NULL) and a printf-style
 * message; returns code so that `return qc_fail(err, ...)` reads naturally. */
int qc_fail(qc_error *err, int code, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#endif
