/*
 * jsonw.c - the project's one JSON writer (every document qcar and qcard
 * emit: results, job resources, problem documents, stored specs).
 */
#include "jsonw.h"
#include "sbuf.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Our own compact writer rather than json_dumps: jansson prints every real
 * with a fixed precision (17 digits turn 0.3 into 0.29999999999999999),
 * while a reader wants the shortest text that reads back to the same double.
 * Reals are written with the fewest significant digits (15, 16 or 17) that
 * round-trip exactly, and keep a ".0" when integral so that they stay reals.
 * Keys keep jansson's insertion order, so equal values give equal bytes. */

typedef qcd_sbuf sbuf;
#define sb_put qcd_sbuf_put

static void sb_str(sbuf *b, const char *p, size_t n)
{
    static const char hex[] = "0123456789abcdef";
    sb_put(b, "\"", 1);
    size_t run = 0;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)p[i];
        if (c >= 0x20 && c != '"' && c != '\\')
            continue;
        sb_put(b, p + run, i - run);
        run = i + 1;
        char esc[7] = {'\\', 0};
        switch (c) {
        case '"':
            sb_put(b, "\\\"", 2);
            break;
        case '\\':
            sb_put(b, "\\\\", 2);
            break;
        case '\n':
            sb_put(b, "\\n", 2);
            break;
        case '\r':
            sb_put(b, "\\r", 2);
            break;
        case '\t':
            sb_put(b, "\\t", 2);
            break;
        default:
            esc[1] = 'u';
            esc[2] = '0';
            esc[3] = '0';
            esc[4] = hex[c >> 4];
            esc[5] = hex[c & 15];
            sb_put(b, esc, 6);
        }
    }
    sb_put(b, p + run, n - run);
    sb_put(b, "\"", 1);
}

/* The fast path of qcd_json_format_real: exactly the text of the loop below
 * (%.15g, %.16g or %.17g, the first that reads back to x), computed in
 * 128-bit integers for 0 and 1e-3 <= |x| < 1e15, where every number qcar prints
 * usually lies (printf and strtod go through multi-precision arithmetic and
 * cost a few microseconds a number, which a batch of points pays ~10 times a
 * row). x = m 2^-s exactly (m < 2^53, s > 0); its p-digit decimal is
 * q 10^-k with q = round(m 10^k / 2^s). Whenever the exact answer needs more
 * care than this (a tie in the rounding, a carry into one more digit, a
 * power of two, whose lower neighbour is nearer) it returns -1 and the
 * caller takes the slow path. tests/doc/test_jsonw.c compares both paths
 * on millions of numbers. */
typedef unsigned __int128 u128;

static int fast_real(double x, char out[40])
{
    double a = fabs(x);
    if (a == 0) { /* %.15g: "0" or "-0" */
        int len = signbit(x) ? 2 : 1;
        memcpy(out, signbit(x) ? "-0" : "0", (size_t)len + 1);
        return len;
    }
    if (!(a >= 1e-3 && a < 1e15))
        return -1;
    int e2;
    double f = frexp(a, &e2); /* a = f 2^e2, f in [0.5, 1) */
    uint64_t m = (uint64_t)ldexp(f, 53);
    int s = 53 - e2; /* a = m 2^-s, s in [4, 63] here */
    if (m == (UINT64_C(1) << 52) || s <= 0 || s > 100)
        return -1;
    int x10 = (int)floor(log10(a)); /* may be off by one: checked below */
    static const uint64_t p10[20] = {1,
                                     10,
                                     100,
                                     1000,
                                     10000,
                                     100000,
                                     1000000,
                                     10000000,
                                     100000000,
                                     1000000000,
                                     10000000000,
                                     100000000000,
                                     1000000000000,
                                     10000000000000,
                                     100000000000000,
                                     1000000000000000,
                                     10000000000000000,
                                     100000000000000000,
                                     1000000000000000000,
                                     10000000000000000000u};
    for (int p = 15; p <= 17; p++) {
        int k = p - 1 - x10; /* q has p digits when x10 is right */
        if (k < 0 || k > 19)
            return -1;
        u128 num = (u128)m * p10[k];
        u128 q = num >> s, r = num & (((u128)1 << s) - 1), half = (u128)1 << (s - 1);
        if (r == half)
            return -1; /* a tie: glibc's rounding rule decides */
        if (r > half)
            q++;
        if (q < p10[p - 1] || q >= p10[p])
            return -1; /* x10 off by one, or a carry into p + 1 digits */
        /* Reads back to x when |q 10^-k - m 2^-s| < 2^-s / 2, that is
         * 2 |q 2^s - m 10^k| < 10^k (equality: a tie, slow path). */
        u128 qs = q << s, d = qs > num ? qs - num : num - qs;
        if (2 * d == p10[k])
            return -1;
        if (2 * d > p10[k])
            continue;
        /* %.{p}g of q 10^-k: fixed notation (-4 <= x10 < p), trailing zeros
         * (and a bare point) dropped. */
        char dig[20];
        uint64_t q64 = (uint64_t)q; /* < 10^17 */
        for (int i = p - 1; i >= 0; i--) {
            dig[i] = (char)('0' + (int)(q64 % 10));
            q64 /= 10;
        }
        int nd = p;
        while (nd > 1 && dig[nd - 1] == '0')
            nd--;
        int len = 0;
        if (x < 0)
            out[len++] = '-';
        if (x10 >= 0) {
            for (int i = 0; i <= x10; i++)
                out[len++] = i < nd ? dig[i] : '0';
            if (nd > x10 + 1) {
                out[len++] = '.';
                for (int i = x10 + 1; i < nd; i++)
                    out[len++] = dig[i];
            }
        } else {
            out[len++] = '0';
            out[len++] = '.';
            for (int i = 0; i < -x10 - 1; i++)
                out[len++] = '0';
            for (int i = 0; i < nd; i++)
                out[len++] = dig[i];
        }
        out[len] = 0;
        return len;
    }
    return -1;
}

/* The reference: what fast_real must equal. 17 digits always read back. */
int qcd_json_format_real_slow(double x, char out[40])
{
    int len = 0;
    for (int prec = 15; prec <= 17; prec++) {
        len = snprintf(out, 40, "%.*g", prec, x);
        if (prec == 17 || strtod(out, NULL) == x)
            break;
    }
    if (!strpbrk(out, ".eEn")) {
        memcpy(out + len, ".0", 3);
        len += 2;
    }
    return len;
}

int qcd_json_format_real(double x, char out[40])
{
    int len = fast_real(x, out);
    if (len < 0)
        return qcd_json_format_real_slow(x, out);
    if (!strpbrk(out, ".eEn")) {
        memcpy(out + len, ".0", 3);
        len += 2;
    }
    return len;
}

static void sb_real(sbuf *b, double x)
{
    char t[40];
    if (!isfinite(x)) {
        sb_put(b, "null", 4);
        return;
    }
    sb_put(b, t, (size_t)qcd_json_format_real(x, t));
}

/* Newline and two spaces per level, when pretty. */
static void sb_indent(sbuf *b, int pretty, int depth)
{
    if (!pretty)
        return;
    sb_put(b, "\n", 1);
    for (int i = 0; i < depth; i++)
        sb_put(b, "  ", 2);
}

static void sb_value(sbuf *b, const json_t *v, int pretty, int depth)
{
    char t[32];
    switch (json_typeof(v)) {
    case JSON_OBJECT: {
        sb_put(b, "{", 1);
        int first = 1;
        for (void *it = json_object_iter((json_t *)v); it;
             it = json_object_iter_next((json_t *)v, it)) {
            if (!first)
                sb_put(b, ",", 1);
            first = 0;
            sb_indent(b, pretty, depth + 1);
            const char *k = json_object_iter_key(it);
            sb_str(b, k, strlen(k));
            sb_put(b, pretty ? ": " : ":", pretty ? 2 : 1);
            sb_value(b, json_object_iter_value(it), pretty, depth + 1);
        }
        if (!first)
            sb_indent(b, pretty, depth);
        sb_put(b, "}", 1);
        break;
    }
    case JSON_ARRAY:
        sb_put(b, "[", 1);
        for (size_t i = 0; i < json_array_size(v); i++) {
            if (i)
                sb_put(b, ",", 1);
            sb_indent(b, pretty, depth + 1);
            sb_value(b, json_array_get(v, i), pretty, depth + 1);
        }
        if (json_array_size(v))
            sb_indent(b, pretty, depth);
        sb_put(b, "]", 1);
        break;
    case JSON_STRING:
        sb_str(b, json_string_value(v), json_string_length(v));
        break;
    case JSON_INTEGER:
        sb_put(b, t, (size_t)snprintf(t, sizeof t, "%" JSON_INTEGER_FORMAT, json_integer_value(v)));
        break;
    case JSON_REAL:
        sb_real(b, json_real_value(v));
        break;
    case JSON_TRUE:
        sb_put(b, "true", 4);
        break;
    case JSON_FALSE:
        sb_put(b, "false", 5);
        break;
    case JSON_NULL:
        sb_put(b, "null", 4);
        break;
    }
}

char *qcd_json_dump(const json_t *v)
{
    return qcd_json_dumpf(v, 0);
}

char *qcd_json_dumpf(const json_t *v, int flags)
{
    if (!v)
        return NULL;
    sbuf b = {0};
    sb_value(&b, v, (flags & QCD_JSON_PRETTY) != 0, 0);
    sb_put(&b, "\n", 1);
    return qcd_sbuf_take(&b, NULL);
}

json_t *qcd_json_real(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}

json_t *qcd_json_pair(double a, double b)
{
    json_t *x = qcd_json_real(a), *y = qcd_json_real(b);
    if (!x || !y) {
        json_decref(x);
        json_decref(y);
        return NULL;
    }
    return json_pack("[o,o]", x, y);
}
