/*
 * minischema.h - a JSON Schema 2020-12 validator for the subset of keywords
 * that schema/{job,result}.schema.json use, so the C tests can check documents against
 * the schemas without node/ajv. It refuses any keyword it does not know (so a
 * schema edit that needs more is noticed, not silently ignored).
 *
 * Keywords: $ref (local "#/..." pointers and other documents by the last
 * segment of their $id), type, enum, const, properties, required,
 * additionalProperties, items, prefixItems, minItems, maxItems, maxLength,
 * minimum, maximum, exclusiveMinimum, exclusiveMaximum, anyOf, allOf, not,
 * if/then/else, boolean schemas; annotations (and x-* keywords) are ignored.
 * "integer" means a JSON integer token (as the service reads it), which is
 * stricter than the specification's "number with a zero fraction".
 *
 * Test-only: include from one translation unit. Not thread-safe.
 */
#ifndef MINISCHEMA_H
#define MINISCHEMA_H

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MS_MAX_DOCS 4

typedef struct ms_ctx {
    json_t *docs[MS_MAX_DOCS]; /* borrowed schema documents */
    int ndocs;
    char where[512]; /* first failure: instance pointer and reason */
} ms_ctx;

static void ms_add(ms_ctx *c, json_t *schema)
{
    if (c->ndocs < MS_MAX_DOCS)
        c->docs[c->ndocs++] = schema;
}

/* dst = a sep b, cut to fit n bytes (n >= 1). */
static void ms_join(char *dst, size_t n, const char *a, const char *sep, const char *b)
{
    const char *parts[3] = {a, sep, b};
    size_t len = 0;
    for (int i = 0; i < 3; i++) {
        size_t k = strlen(parts[i]);
        if (k > n - 1 - len)
            k = n - 1 - len;
        memcpy(dst + len, parts[i], k);
        len += k;
    }
    dst[len] = '\0';
}

static int ms_fail(ms_ctx *c, const char *path, const char *why)
{
    if (!c->where[0])
        ms_join(c->where, sizeof c->where, path[0] ? path : "(root)", ": ", why);
    return 0;
}

static int ms_num_equal(const json_t *a, const json_t *b)
{
    if (json_is_number(a) && json_is_number(b))
        return json_number_value(a) == json_number_value(b);
    if (json_typeof(a) != json_typeof(b))
        return 0;
    if (json_is_array(a)) {
        if (json_array_size(a) != json_array_size(b))
            return 0;
        for (size_t i = 0; i < json_array_size(a); i++)
            if (!ms_num_equal(json_array_get(a, i), json_array_get(b, i)))
                return 0;
        return 1;
    }
    if (json_is_object(a)) {
        const char *k;
        json_t *v;
        if (json_object_size(a) != json_object_size(b))
            return 0;
        json_object_foreach((json_t *)a, k, v)
        {
            json_t *w = json_object_get(b, k);
            if (!w || !ms_num_equal(v, w))
                return 0;
        }
        return 1;
    }
    return json_equal(a, b);
}

static int ms_type_is(const json_t *v, const char *t)
{
    if (!strcmp(t, "object"))
        return json_is_object(v);
    if (!strcmp(t, "array"))
        return json_is_array(v);
    if (!strcmp(t, "string"))
        return json_is_string(v);
    if (!strcmp(t, "number"))
        return json_is_number(v);
    if (!strcmp(t, "integer"))
        return json_is_integer(v);
    if (!strcmp(t, "boolean"))
        return json_is_boolean(v);
    if (!strcmp(t, "null"))
        return json_is_null(v);
    return 0;
}

/* Resolve a $ref from the document root `root`: returns the schema and sets
 * *newroot to the document it lives in. */
static json_t *ms_resolve(ms_ctx *c, json_t *root, const char *ref, json_t **newroot)
{
    const char *hash = strchr(ref, '#');
    json_t *doc = root;
    if (ref[0] != '#') {
        size_t n = hash ? (size_t)(hash - ref) : strlen(ref);
        doc = NULL;
        for (int i = 0; i < c->ndocs && !doc; i++) {
            const char *id = json_string_value(json_object_get(c->docs[i], "$id"));
            if (!id)
                continue;
            const char *last = strrchr(id, '/');
            last = last ? last + 1 : id;
            if (strlen(last) == n && !strncmp(last, ref, n))
                doc = c->docs[i];
        }
        if (!doc)
            return NULL;
    }
    *newroot = doc;
    json_t *s = doc;
    const char *p = hash ? hash + 1 : "";
    char key[128];
    while (s && *p == '/') {
        p++;
        size_t n = strcspn(p, "/");
        if (n >= sizeof key)
            return NULL;
        memcpy(key, p, n);
        key[n] = 0;
        s = json_is_object(s) ? json_object_get(s, key) : json_array_get(s, (size_t)atoi(key));
        p += n;
    }
    return s;
}

static int ms_valid(ms_ctx *c, json_t *root, json_t *schema, const json_t *v, const char *path);

static size_t ms_utf8_chars(const char *s)
{
    size_t n = 0;
    for (; *s; s++)
        n += ((unsigned char)*s & 0xC0) != 0x80;
    return n;
}

static int ms_valid(ms_ctx *c, json_t *root, json_t *schema, const json_t *v, const char *path)
{
    if (json_is_true(schema))
        return 1;
    if (json_is_false(schema))
        return ms_fail(c, path, "schema false");
    if (!json_is_object(schema))
        return ms_fail(c, path, "schema is not an object");
    const char *kw;
    json_t *s;
    char sub[512];
    json_object_foreach(schema, kw, s)
    {
        if (!strcmp(kw, "description") || !strcmp(kw, "default") || !strcmp(kw, "title") ||
            !strcmp(kw, "$schema") || !strcmp(kw, "$id") || !strcmp(kw, "$defs") ||
            !strcmp(kw, "$comment") || !strcmp(kw, "then") || !strcmp(kw, "else") ||
            !strncmp(kw, "x-", 2)) /* x-*: our annotations */
            continue;
        if (!strcmp(kw, "$ref")) {
            json_t *nr = root;
            json_t *t = ms_resolve(c, root, json_string_value(s), &nr);
            if (!t)
                return ms_fail(c, path, "unresolved $ref");
            if (!ms_valid(c, nr, t, v, path))
                return 0;
        } else if (!strcmp(kw, "type")) {
            int ok = 0;
            if (json_is_string(s))
                ok = ms_type_is(v, json_string_value(s));
            for (size_t i = 0; json_is_array(s) && i < json_array_size(s); i++)
                ok |= ms_type_is(v, json_string_value(json_array_get(s, i)));
            if (!ok)
                return ms_fail(c, path, "wrong type");
        } else if (!strcmp(kw, "enum")) {
            int ok = 0;
            for (size_t i = 0; i < json_array_size(s); i++)
                ok |= ms_num_equal(v, json_array_get(s, i));
            if (!ok)
                return ms_fail(c, path, "not in enum");
        } else if (!strcmp(kw, "const")) {
            if (!ms_num_equal(v, s))
                return ms_fail(c, path, "not the const");
        } else if (!strcmp(kw, "properties") || !strcmp(kw, "additionalProperties")) {
            if (!json_is_object(v))
                continue;
            json_t *props = json_object_get(schema, "properties");
            json_t *addl = json_object_get(schema, "additionalProperties");
            const char *k;
            json_t *x;
            json_object_foreach((json_t *)v, k, x)
            {
                json_t *ps = props ? json_object_get(props, k) : NULL;
                ms_join(sub, sizeof sub, path, "/", k);
                if (ps && !strcmp(kw, "properties")) {
                    if (!ms_valid(c, root, ps, x, sub))
                        return 0;
                } else if (!ps && addl && !strcmp(kw, "additionalProperties")) {
                    if (!ms_valid(c, root, addl, x, sub))
                        return ms_fail(c, sub, "additional property");
                }
            }
        } else if (!strcmp(kw, "required")) {
            if (!json_is_object(v))
                continue;
            for (size_t i = 0; i < json_array_size(s); i++) {
                const char *k = json_string_value(json_array_get(s, i));
                if (!json_object_get(v, k)) {
                    ms_join(sub, sizeof sub, path, "/", k);
                    return ms_fail(c, sub, "required");
                }
            }
        } else if (!strcmp(kw, "items") || !strcmp(kw, "prefixItems")) {
            if (!json_is_array(v))
                continue;
            json_t *pre = json_object_get(schema, "prefixItems");
            size_t np = pre ? json_array_size(pre) : 0;
            for (size_t i = 0; i < json_array_size(v); i++) {
                char idx[24];
                snprintf(idx, sizeof idx, "%zu", i);
                ms_join(sub, sizeof sub, path, "/", idx);
                json_t *is = NULL;
                if (!strcmp(kw, "prefixItems") && i < np)
                    is = json_array_get(pre, i);
                else if (!strcmp(kw, "items") && i >= np)
                    is = s;
                if (is && !ms_valid(c, root, is, json_array_get(v, i), sub))
                    return 0;
            }
        } else if (!strcmp(kw, "minItems")) {
            if (json_is_array(v) && json_array_size(v) < (size_t)json_integer_value(s))
                return ms_fail(c, path, "too few items");
        } else if (!strcmp(kw, "maxItems")) {
            if (json_is_array(v) && json_array_size(v) > (size_t)json_integer_value(s))
                return ms_fail(c, path, "too many items");
        } else if (!strcmp(kw, "maxLength")) {
            if (json_is_string(v) &&
                ms_utf8_chars(json_string_value(v)) > (size_t)json_integer_value(s))
                return ms_fail(c, path, "too long");
        } else if (!strcmp(kw, "minimum") || !strcmp(kw, "maximum") ||
                   !strcmp(kw, "exclusiveMinimum") || !strcmp(kw, "exclusiveMaximum")) {
            if (!json_is_number(v))
                continue;
            double x = json_number_value(v), b = json_number_value(s);
            int ok = !strcmp(kw, "minimum")            ? x >= b
                     : !strcmp(kw, "maximum")          ? x <= b
                     : !strcmp(kw, "exclusiveMinimum") ? x > b
                                                       : x < b;
            if (!ok)
                return ms_fail(c, path, kw);
        } else if (!strcmp(kw, "anyOf")) {
            int ok = 0;
            char keep[sizeof c->where];
            memcpy(keep, c->where, sizeof keep);
            for (size_t i = 0; i < json_array_size(s) && !ok; i++) {
                c->where[0] = 0;
                ok = ms_valid(c, root, json_array_get(s, i), v, path);
            }
            memcpy(c->where, keep, sizeof keep);
            if (!ok)
                return ms_fail(c, path, "no anyOf branch matches");
        } else if (!strcmp(kw, "allOf")) {
            for (size_t i = 0; i < json_array_size(s); i++)
                if (!ms_valid(c, root, json_array_get(s, i), v, path))
                    return 0;
        } else if (!strcmp(kw, "not")) {
            char keep[sizeof c->where];
            memcpy(keep, c->where, sizeof keep);
            int ok = ms_valid(c, root, s, v, path);
            memcpy(c->where, keep, sizeof keep);
            if (ok)
                return ms_fail(c, path, "matches a \"not\" schema");
        } else if (!strcmp(kw, "if")) {
            char keep[sizeof c->where];
            memcpy(keep, c->where, sizeof keep);
            int cond = ms_valid(c, root, s, v, path);
            memcpy(c->where, keep, sizeof keep);
            json_t *branch = json_object_get(schema, cond ? "then" : "else");
            if (branch && !ms_valid(c, root, branch, v, path))
                return 0;
        } else {
            ms_join(sub, sizeof sub, "unsupported keyword", " ", kw);
            return ms_fail(c, path, sub);
        }
    }
    return 1;
}

/* Validate v against schema (whose document is root). On failure c->where
 * says where and why. */
static int ms_validate(ms_ctx *c, json_t *root, json_t *schema, const json_t *v)
{
    c->where[0] = 0;
    return ms_valid(c, root, schema, v, "");
}

/* Load a schema file; NULL (and a message) on failure. New reference. */
static json_t *ms_load(const char *file)
{
    json_error_t e;
    json_t *s = json_load_file(file, JSON_REJECT_DUPLICATES, &e);
    if (!s)
        fprintf(stderr, "%s:%d:%d: %s\n", file, e.line, e.column, e.text);
    return s;
}

#endif
