/*
 * buf.h - a growable byte buffer and a bounds-checked reader, for checkpoints.
 *
 * Values are written in the machine's native byte order: a checkpoint is read
 * back by the same build on the same kind of machine (the daemon stores it
 * next to the job). Doubles are stored bit-exact. Writers never fail midway:
 * an allocation failure sets `failed` and later puts are ignored, so callers
 * check once at the end. Readers likewise set `failed` on any short read.
 */
#ifndef QC_BUF_H
#define QC_BUF_H

#include <stddef.h>
#include <stdint.h>

typedef struct qc_buf {
    unsigned char *data; /* owned; release with qc_buf_free or take with qc_buf_take */
    size_t len, cap;
    int failed;
} qc_buf;

typedef struct qc_reader {
    const unsigned char *data; /* borrowed */
    size_t len, pos;
    int failed;
} qc_reader;

void qc_buf_init(qc_buf *b);
void qc_buf_free(qc_buf *b);
void qc_buf_put(qc_buf *b, const void *p, size_t n);
void qc_buf_put_u64(qc_buf *b, uint64_t v);
void qc_buf_put_i64(qc_buf *b, int64_t v);
void qc_buf_put_f64(qc_buf *b, double v);
void qc_buf_put_f64s(qc_buf *b, const double *v, size_t n);
/* Hand the bytes to the caller (free() them); the buffer is left empty. */
unsigned char *qc_buf_take(qc_buf *b, size_t *len);

void qc_reader_init(qc_reader *r, const void *data, size_t len);
void qc_reader_get(qc_reader *r, void *p, size_t n);
uint64_t qc_reader_u64(qc_reader *r);
int64_t qc_reader_i64(qc_reader *r);
double qc_reader_f64(qc_reader *r);
void qc_reader_f64s(qc_reader *r, double *v, size_t n);

/* 64-bit FNV-1a of n bytes: a cheap, stable fingerprint (checkpoint job
 * hashes, result ETags), not a cryptographic hash. */
uint64_t qc_hash64(const void *data, size_t n);

#endif
