/*
 * fuzz_route.c - libFuzzer target: the URL side of the API without the HTTP
 * layer. Input: "METHOD\nPATH[?QUERY]". The path is percent-decoded as
 * libmicrohttpd does before it calls the handler; the query is split into
 * name=value pairs (first value of a name wins, as MHD's lookup does).
 *
 * Exercised: qcd_api_match (routing, method check, which token a request
 * needs), qcd_api_route (the metrics label), qcd_api_list_query (status,
 * limit and the base64url cursor of GET /api/v1/jobs) and
 * qcd_static_path_safe (the lexical traversal guard of static files).
 *
 * Oracles: the id is NUL-terminated and at most 32 bytes; a routed path
 * names its allowed methods; qcd_api_route agrees with qcd_api_match; a
 * query either parses into in-range values or yields errors whose path and
 * message are valid UTF-8; a path the static guard accepts has no "." or
 * ".." segment, no empty segment and no backslash.
 */
#include "api.h"
#include "static.h"

#include <jansson.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_route: oracle failed: %s\n", what);
        abort();
    }
}

static int hex(int c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

/* In place, like MHD_http_unescape: %XX decoded, anything else kept. */
static void unescape(char *s)
{
    char *o = s;
    for (char *p = s; *p;) {
        int h, l;
        if (p[0] == '%' && (h = hex((unsigned char)p[1])) >= 0 &&
            (l = hex((unsigned char)p[2])) >= 0) {
            *o++ = (char)(h * 16 + l);
            p += 3;
        } else {
            *o++ = *p++;
        }
    }
    *o = '\0';
}

static void check_safe_path(const char *p)
{
    if (!qcd_static_path_safe(p))
        return;
    check(p[0] == '/', "a safe path starts with /");
    check(strstr(p, "//") == NULL && strchr(p, '\\') == NULL, "no empty segment or backslash");
    for (const char *s = p + 1; *s;) {
        const char *e = strchr(s, '/');
        size_t n = e ? (size_t)(e - s) : strlen(s);
        check(!(n > 0 && s[0] == '.'), "no dot segment or hidden file");
        for (size_t i = 0; i < n; i++)
            check((unsigned char)s[i] >= 0x20 && s[i] != 0x7f, "no control bytes");
        if (!e)
            break;
        s = e + 1;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 70000) /* MHD's per-connection memory bounds a real URL */
        return 0;
    char *buf = malloc(size + 1);
    if (!buf)
        return 0;
    memcpy(buf, data, size);
    buf[size] = '\0'; /* MHD hands out NUL-terminated strings: an embedded NUL ends them */
    char *nl = strchr(buf, '\n');
    const char *method = "GET";
    char *url = buf;
    if (nl) {
        *nl = '\0';
        method = buf;
        url = nl + 1;
    }
    char *query = strchr(url, '?');
    if (query)
        *query++ = '\0';
    unescape(url);

    qcd_match m;
    qcd_api_match(method, url, &m);
    check(strlen(m.id) <= 32, "the id fits");
    check(!m.id_ok || strlen(m.id) == 32, "a valid id has 32 digits");
    if (m.route != QCD_ROUTE_STATIC && m.route != QCD_ROUTE_OTHER)
        check(m.allow != NULL, "a routed path names its methods");
    else
        check(!m.method_ok && !m.write, "an unrouted path takes no method here");
    check(!m.write || m.method_ok, "only an allowed method writes");
    check((qcd_route)qcd_api_route(url) == m.route || m.route == QCD_ROUTE_OTHER ||
              (qcd_route)qcd_api_route(url) == QCD_ROUTE_OTHER,
          "qcd_api_route agrees with qcd_api_match");
    check_safe_path(url);

    /* The query of GET /api/v1/jobs. */
    const char *status = NULL, *limit = NULL, *cursor = NULL, *unknown = NULL;
    for (char *p = query; p && *p;) {
        char *amp = strchr(p, '&');
        if (amp)
            *amp = '\0';
        char *eq = strchr(p, '=');
        if (eq)
            *eq++ = '\0';
        unescape(p);
        if (eq)
            unescape(eq);
        const char **slot = strcmp(p, "status") == 0   ? &status
                            : strcmp(p, "limit") == 0  ? &limit
                            : strcmp(p, "cursor") == 0 ? &cursor
                                                       : NULL;
        if (slot && !*slot && eq)
            *slot = eq;
        else if (!slot && !unknown)
            unknown = p;
        p = amp ? amp + 1 : NULL;
    }
    json_t *errors = json_array();
    qcd_list_query q;
    int rc = qcd_api_list_query(status, limit, cursor, unknown, &q, errors);
    check((rc == 0) == (json_array_size(errors) == 0), "errors iff refused");
    check(q.limit >= 1 && q.limit <= QCD_LIST_MAX, "limit in range");
    check(q.status >= -1 && q.status < 5, "status in range");
    check(!q.has_cursor || strlen(q.after_id) == 32, "a cursor carries a whole id");
    for (size_t i = 0; i < json_array_size(errors); i++) {
        json_t *e = json_array_get(errors, i);
        check(json_is_string(json_object_get(e, "path")), "error path is valid UTF-8");
        check(json_is_string(json_object_get(e, "message")), "error message is valid UTF-8");
    }
    json_decref(errors);
    free(buf);
    return 0;
}
