/*
 * jsonw.h - the one JSON writer: jansson values to text, shortest round-trip
 * reals. Everything the project emits as JSON goes through qcd_json_dump.
 */
#ifndef QCD_JSONW_H
#define QCD_JSONW_H

#include <jansson.h>

/* Serialise compactly, every real with the shortest text that reads back to
 * the same double (and ".0" when integral), non-finite reals as null, keys in
 * insertion order (not sorted), any value allowed at the top, and a final
 * "\n". The same value always gives the same bytes. Caller frees with free();
 * NULL for a NULL value or when out of memory. */
char *qcd_json_dump(const json_t *v);

/* The same, with flags: QCD_JSON_PRETTY indents by two spaces per level
 * (qcar --pretty); the values' texts are the same as compact. */
#define QCD_JSON_PRETTY 1
char *qcd_json_dumpf(const json_t *v, int flags);

/* The writer's text of a finite real x (shortest round-trip, ".0" when
 * integral) into out; returns its length. */
int qcd_json_format_real(double x, char out[40]);

/* The same text the plain way (snprintf %.15g, %.16g, %.17g, the first
 * that strtod reads back to x): the reference of qcd_json_format_real's
 * integer fast path (tests/doc/test_jsonw.c). */
int qcd_json_format_real_slow(double x, char out[40]);

/* A real, or null when not finite (jansson refuses NaN and Inf reals). New
 * reference. */
json_t *qcd_json_real(double x);

/* [a, b] of two qcd_json_real; NULL when out of memory. New reference. */
json_t *qcd_json_pair(double a, double b);

#endif
