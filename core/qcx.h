/*
 * qcx.h - small helpers shared inside core/ (not part of its public API).
 */
#ifndef QCX_H
#define QCX_H

#define QCX_PI    3.14159265358979323846
#define QCX_SQRT2 1.41421356237309504880
#define QCX_E     2.71828182845904523536

#endif
