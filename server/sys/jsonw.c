/*
 * jsonw.c - the project's one JSON writer (every document qcar and qcard
 * emit: results, job resources, problem documents, stored specs).
 */
#include "jsonw.h"
#include "sbuf.h"

#include <math.h>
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

int qcd_json_format_real(double x, char out[40])
{
    int len = 0;
    for (int prec = 15; prec <= 17; prec++) {
        len = snprintf(out, 40, "%.*g", prec, x);
        if (strtod(out, NULL) == x)
            break;
    }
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
