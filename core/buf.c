/* buf.c - see buf.h. */
#include "buf.h"

#include <stdlib.h>
#include <stdint.h>
#include <string.h>

void qc_buf_init(qc_buf *b)
{
    b->data = NULL;
    b->len = b->cap = 0;
    b->failed = 0;
}

void qc_buf_free(qc_buf *b)
{
    free(b->data);
    qc_buf_init(b);
}

void qc_buf_put(qc_buf *b, const void *p, size_t n)
{
    if (b->failed || n == 0)
        return;
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (cap < b->len + n)
            cap *= 2;
        unsigned char *d = realloc(b->data, cap);
        if (!d) {
            b->failed = 1;
            return;
        }
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->len, p, n);
    b->len += n;
}

void qc_buf_put_u64(qc_buf *b, uint64_t v)
{
    qc_buf_put(b, &v, sizeof v);
}

void qc_buf_put_i64(qc_buf *b, int64_t v)
{
    qc_buf_put(b, &v, sizeof v);
}

void qc_buf_put_f64(qc_buf *b, double v)
{
    qc_buf_put(b, &v, sizeof v);
}

void qc_buf_put_f64s(qc_buf *b, const double *v, size_t n)
{
    qc_buf_put(b, v, n * sizeof *v);
}

unsigned char *qc_buf_take(qc_buf *b, size_t *len)
{
    unsigned char *d = b->data;
    if (len)
        *len = b->len;
    qc_buf_init(b);
    return d;
}

void qc_reader_init(qc_reader *r, const void *data, size_t len)
{
    r->data = data;
    r->len = len;
    r->pos = 0;
    r->failed = 0;
}

void qc_reader_get(qc_reader *r, void *p, size_t n)
{
    if (r->failed || n > r->len - r->pos) {
        r->failed = 1;
        memset(p, 0, n);
        return;
    }
    memcpy(p, r->data + r->pos, n);
    r->pos += n;
}

uint64_t qc_reader_u64(qc_reader *r)
{
    uint64_t v;
    qc_reader_get(r, &v, sizeof v);
    return v;
}

int64_t qc_reader_i64(qc_reader *r)
{
    int64_t v;
    qc_reader_get(r, &v, sizeof v);
    return v;
}

double qc_reader_f64(qc_reader *r)
{
    double v;
    qc_reader_get(r, &v, sizeof v);
    return v;
}

void qc_reader_f64s(qc_reader *r, double *v, size_t n)
{
    if (n > (SIZE_MAX / sizeof *v)) {
        r->failed = 1;
        return;
    }
    qc_reader_get(r, v, n * sizeof *v);
}

uint64_t qc_hash64(const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h = UINT64_C(0xcbf29ce484222325);
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= UINT64_C(0x100000001b3);
    }
    return h;
}
