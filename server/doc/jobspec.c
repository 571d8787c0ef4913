/*
 * jobspec.c - the job document (JSON) <-> qc_job.
 *
 * What it does. qc_jobspec_parse() turns the text of a job document into a
 * validated qc_job; qc_jobspec_to_json() turns a qc_job back into the
 * normalised document (every field, defaults filled in, plus "conventions").
 * The two are inverse: parsing the normalised document gives the same job,
 * and rendering that job gives the same bytes.
 *
 * Design. Every object of the document is described once, by a table of
 * field descriptors (key, kind, offset of the member, range, unit). The same
 * table drives parsing (type and range checks, "unknown field"), rendering
 * (fields in table order, which is the documented order) and the wording of
 * range errors, so the three cannot drift apart. A few fields whose shape is
 * not a plain scalar (bounds pairs, road lines and profile, utility weights,
 * the name, nullable dimensions) have their own small parse/emit functions.
 * Rules that tie several fields together (lo < hi, budgets against particles,
 * time steps, profile length, the work cap) run after the whole document has
 * been read, and only on fields that were themselves valid, so one mistake
 * does not cascade into several reports. They are reported at the field the
 * user gave when only one of the two was given.
 *
 * Errors are collected, never fatal: each carries the JSON pointer (RFC 6901)
 * of the field and the rule it breaks, up to QC_JOBSPEC_MAX_ERRORS; the rest
 * are counted in `dropped`. Syntax errors come from jansson with its line and
 * column at path "". For a duplicate key and for a number that does not fit
 * a double or an integer (1e400, 2^64), jansson stops parsing; we then recover
 * the pointer of the offending key or value by re-reading the text up to the
 * byte jansson stopped at (pointer_at), so those errors name their field too.
 *
 * Opt-in fields (monte_carlo.roads and road_pool, robust.verify) are
 * rendered only when they differ from their defaults (a field descriptor's
 * `present`), so that a job that does not use them, the paper's case above
 * all, keeps the normalised document (and the result bytes) it had before
 * they existed. Parsing an absent field gives its default, so the round
 * trip stays exact.
 *
 * Normalisation decided here (so that the round trip is exact):
 *   - road.psd.gd_n0: when absent it is the class value; gd_n0_set is 1 only
 *     when the given value differs from the class value (a given value equal
 *     to it is indistinguishable from the default, and the normalised
 *     document always carries the effective value);
 *   - dimensions: for the zdt problems an absent value becomes the standard
 *     one (30 or 10), so the job always carries the effective value; for the
 *     suspension it is 0 and renders as null.
 *
 * Thread-safety: no global mutable state; every function may run on several
 * threads at once (jansson's own note on json_object_seed applies).
 */
#include "consdoc.h"
#include "objdoc.h"
#include "preset.h"
#include "jobspec.h"
#include "jsonw.h"
#include "ridedoc.h"
#include "roadpool.h"
#include "spectral.h"
#include "utf8.h"
#include "verify.h"
#include "uq.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NELEM(a) (sizeof(a) / sizeof((a)[0]))
_Static_assert(sizeof(qc_problem) == sizeof(int) && sizeof(qc_amplitude) == sizeof(int) &&
                   sizeof(qc_ws_reference) == sizeof(int) && sizeof(qc_weighting) == sizeof(int) &&
                   sizeof(qc_sampling) == sizeof(int) && sizeof(qc_mc_roads) == sizeof(int) &&
                   sizeof(qc_algorithm) == sizeof(int),
               "enums are stored as int");

#define MAX_SEED    9007199254740991LL /* 2^53 - 1: exact in a double, so in JSON */
#define TAYLOR_SIMS 15                 /* simulations per robust evaluation: 1 + 2 x 7 */

/* ------------------------------------------------------------------------ */
/* UTF-8 and JSON pointers                                                   */

/* Copy src into dst (size dstsz >= 1) as valid UTF-8: cut on a character
 * boundary when too long, and replace invalid bytes by '?'. */
static void utf8_copy(char *dst, size_t dstsz, const char *src)
{
    const unsigned char *s = (const unsigned char *)src;
    size_t n = strlen(src), o = 0;
    for (size_t i = 0; i < n;) {
        size_t k = qc_utf8_seq(s + i, n - i);
        if (k == 0) {
            if (o + 1 >= dstsz)
                break;
            dst[o++] = '?';
            i++;
            continue;
        }
        if (o + k >= dstsz)
            break;
        memcpy(dst + o, s + i, k);
        o += k;
        i += k;
    }
    dst[o] = '\0';
}

/* Append the escaped pointer token of key (n bytes) to buf (RFC 6901:
 * '~' -> "~0", '/' -> "~1"); silently truncated at bufsz - 1. */
static void ptr_append(char *buf, size_t bufsz, size_t *len, const char *key, size_t n)
{
    if (*len + 1 < bufsz)
        buf[(*len)++] = '/';
    for (size_t i = 0; i < n; i++) {
        char e[2] = {key[i], 0};
        size_t k = 1;
        if (key[i] == '~')
            e[0] = '~', e[1] = '0', k = 2;
        else if (key[i] == '/')
            e[0] = '~', e[1] = '1', k = 2;
        if (*len + k >= bufsz)
            break;
        memcpy(buf + *len, e, k);
        *len += k;
    }
    buf[*len] = '\0';
}

/* The JSON pointer of the key or value that ends at byte `pos` of text, a
 * prefix jansson has already read without a syntax error (so strings are
 * closed and brackets balanced up to there). Used for the two errors jansson
 * reports right after a token: a duplicate key and a number out of range.
 * Nesting deeper than the frames kept gives "" (line and column still say
 * where). */
static void pointer_at(const char *text, size_t pos, char *out, size_t outsz)
{
    enum { MAXF = 32 };
    struct {
        int obj, want_key;
        size_t key_off, key_len; /* raw key token, quotes included */
        size_t index;
    } st[MAXF];
    int depth = 0, deep = 0;
    size_t len = 0;
    out[0] = '\0';
    for (size_t i = 0; i < pos;) {
        char ch = text[i];
        if (ch == '"') {
            size_t start = i++;
            while (i < pos && text[i] != '"')
                i += text[i] == '\\' ? 2 : 1;
            i++;
            if (!deep && depth > 0 && st[depth - 1].obj && st[depth - 1].want_key) {
                st[depth - 1].key_off = start;
                st[depth - 1].key_len = (i > pos ? pos : i) - start;
                st[depth - 1].want_key = 0;
            }
            continue;
        }
        if (ch == '{' || ch == '[') {
            if (deep || depth == MAXF) {
                deep++;
            } else {
                st[depth].obj = ch == '{';
                st[depth].want_key = ch == '{';
                st[depth].key_off = st[depth].key_len = 0;
                st[depth].index = 0;
                depth++;
            }
        } else if (ch == '}' || ch == ']') {
            if (deep)
                deep--;
            else if (depth > 0)
                depth--;
        } else if (ch == ',' && !deep && depth > 0) {
            if (st[depth - 1].obj)
                st[depth - 1].want_key = 1;
            else
                st[depth - 1].index++;
        }
        i++;
    }
    if (deep)
        return;
    for (int d = 0; d < depth; d++) {
        if (st[d].obj) {
            if (st[d].key_len < 2)
                break;
            json_t *k = json_loadb(text + st[d].key_off, st[d].key_len, JSON_DECODE_ANY, NULL);
            if (!json_is_string(k)) {
                json_decref(k);
                break;
            }
            ptr_append(out, outsz, &len, json_string_value(k), json_string_length(k));
            json_decref(k);
        } else {
            char num[32];
            int n = snprintf(num, sizeof num, "%zu", st[d].index);
            ptr_append(out, outsz, &len, num, (size_t)n);
        }
    }
}

/* ------------------------------------------------------------------------ */
/* Error collection                                                          */

typedef struct vctx {
    qc_spec_errors *errs;
    const json_t *doc; /* the whole document (borrowed), for "was it given?" */
    qc_job *job;
    char path[512]; /* pointer of the value being read */
    size_t len;
    double uq_step; /* uq.step as given, checked against taylor.step at the end */
    int uq_step_given;
} vctx;

static void errs_vadd(qc_spec_errors *errs, const char *path, const char *fmt, va_list ap)
    __attribute__((format(printf, 3, 0)));
static void errs_vadd(qc_spec_errors *errs, const char *path, const char *fmt, va_list ap)
{
    if (errs->n >= QC_JOBSPEC_MAX_ERRORS) {
        errs->dropped++;
        return;
    }
    qc_spec_error *e = &errs->e[errs->n++];
    char msg[sizeof e->message];
    vsnprintf(msg, sizeof msg, fmt, ap);
    utf8_copy(e->message, sizeof e->message, msg);
    utf8_copy(e->path, sizeof e->path, path);
    /* A cut escape ("~" alone at the end) is not a pointer: drop it. */
    size_t n = strlen(e->path);
    if (n > 0 && e->path[n - 1] == '~' && strlen(path) > n)
        e->path[n - 1] = '\0';
}

static void errs_add(qc_spec_errors *errs, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void errs_add(qc_spec_errors *errs, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    errs_vadd(errs, path, fmt, ap);
    va_end(ap);
}

void qc_spec_errors_add(qc_spec_errors *errs, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    errs_vadd(errs, path, fmt, ap);
    va_end(ap);
}

/* An error at the current path. */
static void err(vctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void err(vctx *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    errs_vadd(c->errs, c->path, fmt, ap);
    va_end(ap);
}

/* An error at an explicit path. */
static void err_at(vctx *c, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void err_at(vctx *c, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    errs_vadd(c->errs, path, fmt, ap);
    va_end(ap);
}

static size_t push_key(vctx *c, const char *key)
{
    size_t old = c->len;
    ptr_append(c->path, sizeof c->path, &c->len, key, strlen(key));
    return old;
}

static size_t push_index(vctx *c, size_t i)
{
    char num[32];
    int n = snprintf(num, sizeof num, "%zu", i);
    size_t old = c->len;
    ptr_append(c->path, sizeof c->path, &c->len, num, (size_t)n);
    return old;
}

static void pop(vctx *c, size_t old)
{
    c->len = old;
    c->path[old] = '\0';
}

/* 1 when an error was recorded at path or below it. When errors were dropped
 * we cannot tell, so every field counts as bad and the cross-field rules are
 * skipped (the document is rejected anyway). */
static int bad(const vctx *c, const char *path)
{
    if (c->errs->dropped)
        return 1;
    size_t n = strlen(path);
    for (size_t i = 0; i < c->errs->n; i++) {
        const char *p = c->errs->e[i].path;
        if (strncmp(p, path, n) == 0 && (p[n] == '\0' || p[n] == '/'))
            return 1;
    }
    return 0;
}

/* The value at a pointer made of plain keys ("/road/psd/n_min"), or NULL. */
static const json_t *given(const vctx *c, const char *path)
{
    const json_t *v = c->doc;
    char key[64];
    while (v && *path == '/') {
        path++;
        size_t n = strcspn(path, "/");
        if (n >= sizeof key)
            return NULL;
        memcpy(key, path, n);
        key[n] = '\0';
        v = json_is_object(v) ? json_object_get(v, key) : NULL;
        path += n;
    }
    return v;
}

/* The path to blame for a rule between a and b: b when only b was given. */
static const char *blame(const vctx *c, const char *a, const char *b)
{
    return !given(c, a) && given(c, b) ? b : a;
}

/* A number for a message: integral values without exponent, else %.10g. */
static const char *num(char *buf, size_t n, double x)
{
    if (x == floor(x) && fabs(x) < 1e15)
        snprintf(buf, n, "%.0f", x);
    else
        snprintf(buf, n, "%.10g", x);
    return buf;
}
#define NUM(x) num((char[40]){0}, 40, (x))

/* ------------------------------------------------------------------------ */
/* Field descriptors                                                         */

typedef enum fkind {
    K_REAL,   /* double, range [lo, hi] (open ends by lo_open/hi_open) */
    K_INT,    /* int, JSON integer in [ilo, ihi] */
    K_LONG,   /* long, JSON integer in [ilo, ihi] */
    K_U64,    /* uint64_t, JSON integer in [ilo, ihi] */
    K_ENUM,   /* int-sized enum: names[value] */
    K_FIXED,  /* a string with one allowed value names[0], not stored */
    K_BOOL,   /* int, JSON true/false */
    K_OBJ,    /* nested object described by sub, at off */
    K_CUSTOM, /* parse/emit functions */
} fkind;

typedef struct odesc odesc;

typedef void (*parse_fn)(vctx *c, const json_t *v, void *base);
typedef json_t *(*emit_fn)(const void *base, const qc_job *job);

typedef struct fdesc {
    const char *key;
    fkind kind;
    size_t off; /* of the member, from the object's base */
    double lo, hi;
    int lo_open, hi_open;
    long long ilo, ihi;
    const char *unit;
    const char *const *names;
    size_t nnames;
    const odesc *sub;
    parse_fn parse;
    emit_fn emit;
    int required;
    /* Rendered only when this returns 0 (fields added after the paper's
     * document was fixed: a job that leaves them at their defaults renders
     * exactly as before). base is the field's object. */
    int (*omit)(const void *base);
    int (*present)(const qc_job *job); /* rendered only when this says so (NULL: always) */
} fdesc;

struct odesc {
    const fdesc *f;
    size_t n;
};

#define OD(t)                                                                                      \
    {                                                                                              \
        t, NELEM(t)                                                                                \
    }
#define REAL(k, T, m, lo_, lopen, hi_, hopen, unit_)                                               \
    {                                                                                              \
        .key = k, .kind = K_REAL, .off = offsetof(T, m), .lo = lo_, .lo_open = lopen, .hi = hi_,   \
        .hi_open = hopen, .unit = unit_                                                            \
    }
#define REQREAL(k, T, m, lo_, lopen, hi_, hopen, unit_)                                            \
    {                                                                                              \
        .key = k, .kind = K_REAL, .off = offsetof(T, m), .lo = lo_, .lo_open = lopen, .hi = hi_,   \
        .hi_open = hopen, .unit = unit_, .required = 1                                             \
    }
#define REALAT(k, off_, lo_, hi_, unit_)                                                           \
    {                                                                                              \
        .key = k, .kind = K_REAL, .off = off_, .lo = lo_, .hi = hi_, .unit = unit_                 \
    }
#define INTF(kind_, k, T, m, lo_, hi_)                                                             \
    {                                                                                              \
        .key = k, .kind = kind_, .off = offsetof(T, m), .ilo = lo_, .ihi = hi_                     \
    }
#define ENUMF(k, T, m, names_)                                                                     \
    {                                                                                              \
        .key = k, .kind = K_ENUM, .off = offsetof(T, m), .names = names_, .nnames = NELEM(names_)  \
    }
#define FIXED(k, names_)                                                                           \
    {                                                                                              \
        .key = k, .kind = K_FIXED, .names = names_, .nnames = 1                                    \
    }
#define OBJ(k, off_, sub_)                                                                         \
    {                                                                                              \
        .key = k, .kind = K_OBJ, .off = off_, .sub = sub_                                          \
    }
#define CUSTOM(k, off_, p, e, req)                                                                 \
    {                                                                                              \
        .key = k, .kind = K_CUSTOM, .off = off_, .parse = p, .emit = e, .required = req            \
    }

#define BOOLF(k, T, m)                                                                             \
    {                                                                                              \
        .key = k, .kind = K_BOOL, .off = offsetof(T, m)                                            \
    }

#define INF INFINITY

static const char *const problem_names[] = {"suspension", "zdt1", "zdt2", "zdt3",
                                            "zdt4",       NULL,   "zdt6"};
static const char *const amplitude_names[] = {"paper", "iso"};
static const char *const ws_reference_names[] = {"unloaded", "equilibrium"};
static const char *const weighting_names[] = {"filter", "bands"};
static const char *const sampling_names[] = {"lhs", "random"};
static const char *const evaluation_names[] = {"time", "spectral"};
static const char *const uq_names[] = {"taylor", "taylor_sigma", "unscented"};
static const char *const utility_names[] = {"none", "front"};
static const char *const roads_names[] = {"job", "fresh"};
/* robust.algorithm, indexed by qc_algorithm (core/job.h). */
static const char *const algorithm_names[] = {"moqpso", "moqpso2", "nsga2"};
static const char *const pso_names[] = {"pso"};
static const char *const design_names[QC_NDESIGN] = {"css", "kss", "cs1", "ks1"};

/* The physical range of each design variable (bounds and nominal values). */
static const struct {
    double lo, hi;
    const char *unit;
} design_range[QC_NDESIGN] = {
    {1, 1e6, "N s/m"},
    {10, 1e8, "N/m"},
    {1, 1e6, "N s/m"},
    {10, 1e8, "N/m"},
};

/* Custom parsers and emitters, defined below the tables. */
static void parse_name(vctx *c, const json_t *v, void *base);
static json_t *emit_name(const void *base, const qc_job *job);
static void parse_dimensions(vctx *c, const json_t *v, void *base);
static json_t *emit_dimensions(const void *base, const qc_job *job);
static void parse_bounds(vctx *c, const json_t *v, void *base);
static json_t *emit_bounds(const void *base, const qc_job *job);
static void parse_road_class(vctx *c, const json_t *v, void *base);
static json_t *emit_road_class(const void *base, const qc_job *job);
static void parse_lines(vctx *c, const json_t *v, void *base);
static json_t *emit_lines(const void *base, const qc_job *job);
static void parse_profile(vctx *c, const json_t *v, void *base);
static json_t *emit_profile(const void *base, const qc_job *job);
static void parse_z(vctx *c, const json_t *v, void *base);
static void parse_weights(vctx *c, const json_t *v, void *base);
static json_t *emit_weights(const void *base, const qc_job *job);
static void parse_conventions(vctx *c, const json_t *v, void *base);
static json_t *emit_conventions(const void *base, const qc_job *job);
static void parse_uq_step(vctx *c, const json_t *v, void *base);
static json_t *emit_uq_step(const void *base, const qc_job *job);

/* Defaults of the later fields: omitted from the rendering when in force. */
static int omit_evaluation(const void *base)
{
    return ((const qc_job *)base)->evaluation == QC_EVALUATION_TIME;
}

static int omit_realisations(const void *base)
{
    return ((const qc_road_spec *)base)->realisations == 1;
}

static int omit_uq(const void *base)
{
    const qc_job *j = base;
    qc_job d;
    qc_job_defaults(&d);
    /* uq.step is taylor.step, rendered there already. */
    return j->uq.method == d.uq.method && j->uq.k == d.uq.k && j->uq.kappa == d.uq.kappa;
}

static int omit_outputs(const void *base)
{
    const qc_job *j = base;
    return !j->outputs.response && !j->outputs.second_order && !j->outputs.ride;
}

static void parse_verify(vctx *c, const json_t *v, void *base);
static json_t *emit_verify(const void *base, const qc_job *job);
static json_t *emit_obj(const odesc *d, const void *base, const qc_job *job);

/* Opt-in fields: rendered only away from their defaults. */
static int roads_present(const qc_job *j)
{
    return j->monte_carlo.roads != QC_ROADS_JOB;
}
static int pool_present(const qc_job *j)
{
    return j->monte_carlo.roads != QC_ROADS_JOB || j->monte_carlo.road_pool != 256;
}
static int verify_present(const qc_job *j)
{
    return j->verify.candidates > 0;
}

#define DOFF(i) ((i) * sizeof(double))

static const fdesc nominal_f[] = {
    REALAT("css", DOFF(QC_CSS), 1, 1e6, "N s/m"),
    REALAT("kss", DOFF(QC_KSS), 10, 1e8, "N/m"),
    REALAT("cs1", DOFF(QC_CS1), 1, 1e6, "N s/m"),
    REALAT("ks1", DOFF(QC_KS1), 10, 1e8, "N/m"),
};
static const odesc nominal_d = OD(nominal_f);

static const fdesc psd_f[] = {
    REAL("gd_n0", qc_road_spec, psd.gd_n0, 0, 1, 1, 0, "m^3"),
    REAL("n0", qc_road_spec, psd.n0, 0, 1, 10, 0, "cycle/m"),
    REAL("w1", qc_road_spec, psd.w1, 0, 0, 5, 0, NULL),
    REAL("w2", qc_road_spec, psd.w2, 0, 0, 5, 0, NULL),
    REAL("n_min", qc_road_spec, psd.n_min, 0, 1, 100, 1, "cycle/m"),
    REAL("n_max", qc_road_spec, psd.n_max, 0, 1, 100, 0, "cycle/m"),
    INTF(K_INT, "lines", qc_road_spec, psd.lines, 1, QC_MAX_LINES),
};
static const odesc psd_d = OD(psd_f);

static const fdesc line_f[] = {
    REQREAL("n", qc_road_line, n, 0, 1, INF, 0, "cycle/m"),
    REQREAL("amplitude", qc_road_line, amplitude, 0, 0, INF, 0, "m"),
    REQREAL("phase", qc_road_line, phase, -INF, 0, INF, 0, "rad"),
};
static const odesc line_d = OD(line_f);

static const fdesc profile_f[] = {
    {.key = "dx",
     .kind = K_REAL,
     .off = offsetof(qc_road_spec, profile.dx),
     .lo = 0,
     .lo_open = 1,
     .hi = INF,
     .unit = "m",
     .required = 1},
    CUSTOM("z", 0, parse_z, NULL, 1),
};
static const odesc profile_d = OD(profile_f);

static const fdesc road_f[] = {
    REAL("duration", qc_road_spec, duration, 0, 1, 600, 0, "s"),
    INTF(K_U64, "seed", qc_road_spec, seed, 0, MAX_SEED),
    {.key = "realisations",
     .kind = K_INT,
     .off = offsetof(qc_road_spec, realisations),
     .ilo = 1,
     .ihi = QC_MAX_REALISATIONS,
     .omit = omit_realisations},
    ENUMF("amplitude", qc_road_spec, amplitude, amplitude_names),
    OBJ("psd", 0, &psd_d),
    CUSTOM("lines", 0, parse_lines, emit_lines, 0),
    CUSTOM("profile", 0, parse_profile, emit_profile, 0),
};
static const odesc road_d = OD(road_f);

#define MODEL(k, m, lo_, lopen, hi_, unit_) REAL(k, qc_job, model.m, lo_, lopen, hi_, 0, unit_)
static const fdesc model_f[] = {
    MODEL("dt", dt, 1e-5, 0, 1e-2, "s"),
    MODEL("m1", m1, 0, 1, 1e5, "kg"),
    MODEL("cp1", cp1, 0, 0, 1e6, "N s/m"),
    MODEL("g", g, 0, 1, 100, "m/s^2"),
};
static const odesc model_d = OD(model_f);

static const fdesc ms_f[] = {
    REAL("mean", qc_normal_spec, mean, 0, 1, 1e6, 0, "kg"),
    REAL("std", qc_normal_spec, std, 0, 0, INF, 0, "kg"),
};
static const fdesc mc_f[] = {
    REAL("mean", qc_normal_spec, mean, 0, 1, 1e5, 0, "kg"),
    REAL("std", qc_normal_spec, std, 0, 0, INF, 0, "kg"),
};
static const fdesc kp1_f[] = {
    REAL("mean", qc_normal_spec, mean, 0, 1, 1e9, 0, "N/m"),
    REAL("std", qc_normal_spec, std, 0, 0, INF, 0, "N/m"),
};
static const odesc ms_d = OD(ms_f), mc_d = OD(mc_f), kp1_d = OD(kp1_f);

static const fdesc dstd_damping_f[] = {REALAT("std", 0, 0, 1e7, "N s/m")};
static const fdesc dstd_stiffness_f[] = {REALAT("std", 0, 0, 1e7, "N/m")};
static const odesc dstd_damping_d = OD(dstd_damping_f), dstd_stiffness_d = OD(dstd_stiffness_f);

static const fdesc uncertain_f[] = {
    OBJ("ms", offsetof(qc_job, ms), &ms_d),
    OBJ("mc", offsetof(qc_job, mc), &mc_d),
    OBJ("kp1", offsetof(qc_job, kp1), &kp1_d),
    OBJ("css", offsetof(qc_job, design_std) + DOFF(QC_CSS), &dstd_damping_d),
    OBJ("kss", offsetof(qc_job, design_std) + DOFF(QC_KSS), &dstd_stiffness_d),
    OBJ("cs1", offsetof(qc_job, design_std) + DOFF(QC_CS1), &dstd_damping_d),
    OBJ("ks1", offsetof(qc_job, design_std) + DOFF(QC_KS1), &dstd_stiffness_d),
};
static const odesc uncertain_d = OD(uncertain_f);

static const fdesc taylor_f[] = {REAL("step", qc_job, taylor_step, 0, 1, 0.1, 0, "relative")};
static const odesc taylor_d = OD(taylor_f);

static const fdesc uq_f[] = {
    ENUMF("method", qc_job, uq.method, uq_names),
    CUSTOM("step", 0, parse_uq_step, emit_uq_step, 0),
    REAL("k", qc_job, uq.k, 0, 1, 4, 0, "sigma"),
    REAL("kappa", qc_job, uq.kappa, -6, 0, 100, 0, NULL),
};
static const odesc uq_d = OD(uq_f);

static const fdesc outputs_f[] = {BOOLF("response", qc_job, outputs.response),
                                  BOOLF("second_order", qc_job, outputs.second_order),
                                  {.key = "ride",
                                   .kind = K_BOOL,
                                   .off = offsetof(qc_job, outputs.ride),
                                   .present = qc_ride_present}};
static const odesc outputs_d = OD(outputs_f);

#define RB(k, m, lo_, lopen, hi_) REAL(k, qc_moqpso_spec, m, lo_, lopen, hi_, 0, NULL)
static const fdesc robust_f[] = {
    ENUMF("algorithm", qc_moqpso_spec, algorithm, algorithm_names),
    INTF(K_INT, "particles", qc_moqpso_spec, particles, 2, QC_MAX_PARTICLES),
    INTF(K_LONG, "budget", qc_moqpso_spec, budget, 1, QC_MAX_BUDGET),
    RB("beta_min", beta_min, 0, 1, 3),
    RB("beta_max", beta_max, 0, 1, 3),
    RB("guide_perc", guide_perc, 0, 1, 1),
    RB("guide_prox", guide_prox, 0, 0, 1),
    RB("extreme_guide", extreme_guide, 0, 0, 1),
    RB("mutation", mutation, 0, 0, 1),
    RB("cluster_tol", cluster_tol, 0, 0, 0.5),
    INTF(K_INT, "archive", qc_moqpso_spec, archive, 2, QC_MAX_ARCHIVE),
    {.key = "verify",
     .kind = K_CUSTOM,
     .parse = parse_verify,
     .emit = emit_verify,
     .present = verify_present},
    {.key = "objectives", .kind = K_CUSTOM, .emit = qcd_obj_emit, .present = qcd_obj_present},
};
static const odesc robust_d = OD(robust_f);

static const fdesc verify_f[] = {
    INTF(K_INT, "candidates", qc_job, verify.candidates, 1, QC_MAX_CANDIDATES),
    INTF(K_LONG, "samples", qc_job, verify.samples, 2, QC_MAX_MC_SAMPLES),
    INTF(K_INT, "rounds", qc_job, verify.rounds, 1, QC_MAX_CANDIDATES),
};
static const odesc verify_d = OD(verify_f);

#define DB(k, m, lo_, lopen, hi_, hopen) REAL(k, qc_pso_spec, m, lo_, lopen, hi_, hopen, NULL)
static const fdesc deterministic_f[] = {
    FIXED("algorithm", pso_names),
    INTF(K_INT, "particles", qc_pso_spec, particles, 2, QC_MAX_PARTICLES),
    INTF(K_LONG, "budget", qc_pso_spec, budget, 1, QC_MAX_BUDGET),
    DB("inertia", inertia, 0, 0, 1.5, 0),
    DB("c1", c1, 0, 0, 5, 0),
    DB("c2", c2, 0, 0, 5, 0),
    DB("turbulence", turbulence, 0, 0, 10, 0),
    DB("turbulence_decay", turbulence_decay, 0, 1, 1, 0),
    DB("tol", tol, 0, 0, 1, 1),
    INTF(K_INT, "tol_window", qc_pso_spec, tol_window, 1, 100000),
    INTF(K_INT, "stall", qc_pso_spec, stall, 1, 100000),
};
static const odesc deterministic_d = OD(deterministic_f);

static const fdesc mc_run_f[] = {
    INTF(K_LONG, "samples", qc_job, monte_carlo.samples, 2, QC_MAX_MC_SAMPLES),
    ENUMF("sampling", qc_job, monte_carlo.sampling, sampling_names),
    INTF(K_INT, "bins", qc_job, monte_carlo.bins, 1, QC_MAX_BINS),
    {.key = "roads",
     .kind = K_ENUM,
     .off = offsetof(qc_job, monte_carlo.roads),
     .names = roads_names,
     .nnames = NELEM(roads_names),
     .present = roads_present},
    {.key = "road_pool",
     .kind = K_INT,
     .off = offsetof(qc_job, monte_carlo.road_pool),
     .ilo = QC_MIN_ROAD_POOL,
     .ihi = QC_MAX_ROAD_POOL,
     .present = pool_present},
};
static const odesc mc_run_d = OD(mc_run_f);

/* The job document, in the documented output order. */
static const fdesc job_f[] = {
    CUSTOM("name", 0, parse_name, emit_name, 0),
    {.key = "preset", .kind = K_CUSTOM, .emit = qcd_preset_emit, .present = qcd_preset_present},
    ENUMF("problem", qc_job, problem, problem_names),
    CUSTOM("dimensions", 0, parse_dimensions, emit_dimensions, 0),
    CUSTOM("bounds", 0, parse_bounds, emit_bounds, 0),
    OBJ("nominal", offsetof(qc_job, nominal), &nominal_d),
    REAL("cv", qc_job, cv, 0, 0, 0.2, 0, NULL),
    CUSTOM("road_class", 0, parse_road_class, emit_road_class, 0),
    REAL("speed", qc_job, road.speed, 0, 1, 100, 0, "m/s"),
    REAL("ws_crit", qc_job, ws_crit, 0, 1, 2, 0, "m"),
    REAL("reliability", qc_job, reliability, 0.5, 0, 0.999999, 0, NULL),
    ENUMF("ws_reference", qc_job, ws_reference, ws_reference_names),
    ENUMF("weighting", qc_job, weighting, weighting_names),
    {.key = "evaluation",
     .kind = K_ENUM,
     .off = offsetof(qc_job, evaluation),
     .names = evaluation_names,
     .nnames = NELEM(evaluation_names),
     .omit = omit_evaluation},
    INTF(K_U64, "seed", qc_job, seed, 0, MAX_SEED),
    OBJ("road", offsetof(qc_job, road), &road_d),
    OBJ("model", 0, &model_d),
    OBJ("uncertain", 0, &uncertain_d),
    OBJ("taylor", 0, &taylor_d),
    {.key = "uq", .kind = K_OBJ, .off = 0, .sub = &uq_d, .omit = omit_uq},
    OBJ("robust", offsetof(qc_job, robust), &robust_d),
    OBJ("deterministic", offsetof(qc_job, deterministic), &deterministic_d),
    OBJ("monte_carlo", 0, &mc_run_d),
    CUSTOM("utility_weights", 0, parse_weights, emit_weights, 0),
    ENUMF("utility_normalisation", qc_job, utility_normalise, utility_names),
    {.key = "outputs", .kind = K_OBJ, .off = 0, .sub = &outputs_d, .omit = omit_outputs},
    {.key = "exposure_hours", .kind = K_REAL, .off = offsetof(qc_job, exposure_hours), .lo = 0,
     .lo_open = 1, .hi = 24, .unit = "h", .present = qc_ride_hours_present},
    {.key = "constraints", .kind = K_CUSTOM, .emit = qcd_cons_emit, .present = qcd_cons_present},
    CUSTOM("conventions", 0, parse_conventions, emit_conventions, 0),
};
static const odesc job_d = OD(job_f);

/* ------------------------------------------------------------------------ */
/* Generic parsing                                                           */

static void range_text(char *buf, size_t n, double lo, int lo_open, double hi, int hi_open,
                       const char *unit)
{
    char a[48] = "", b[48] = "", u[48] = "";
    if (unit)
        snprintf(u, sizeof u, " (%s)", unit);
    if (isfinite(lo))
        snprintf(a, sizeof a, "%s %s", lo_open ? ">" : ">=", NUM(lo));
    if (isfinite(hi))
        snprintf(b, sizeof b, "%s %s", hi_open ? "<" : "<=", NUM(hi));
    if (*a && *b)
        snprintf(buf, n, "must be %s and %s%s", a, b, u);
    else if (*a || *b)
        snprintf(buf, n, "must be %s%s", *a ? a : b, u);
    else
        snprintf(buf, n, "must be a finite number%s", u);
}

static int in_range(double x, double lo, int lo_open, double hi, int hi_open)
{
    if (!isfinite(x))
        return 0;
    if (lo_open ? !(x > lo) : !(x >= lo))
        return 0;
    if (hi_open ? !(x < hi) : !(x <= hi))
        return 0;
    return 1;
}

/* Read a number in a range; 1 and *out on success, else an error at c->path. */
static int get_real(vctx *c, const json_t *v, double lo, int lo_open, double hi, int hi_open,
                    const char *unit, double *out)
{
    if (!json_is_number(v)) {
        err(c, "must be a number");
        return 0;
    }
    double x = json_number_value(v);
    if (!in_range(x, lo, lo_open, hi, hi_open)) {
        char msg[200];
        range_text(msg, sizeof msg, lo, lo_open, hi, hi_open, unit);
        err(c, "%s", msg);
        return 0;
    }
    *out = x;
    return 1;
}

static int get_int(vctx *c, const json_t *v, long long lo, long long hi, long long *out)
{
    if (!json_is_integer(v)) {
        err(c, "must be an integer");
        return 0;
    }
    long long x = json_integer_value(v);
    if (x < lo || x > hi) {
        err(c, "must be >= %lld and <= %lld", lo, hi);
        return 0;
    }
    *out = x;
    return 1;
}

static void enum_error(vctx *c, const char *const *names, size_t n)
{
    char msg[200];
    size_t len = 0, shown = 0;
    for (size_t i = 0; i < n; i++)
        shown += names[i] != NULL;
    len = (size_t)snprintf(msg, sizeof msg, "%s", shown == 1 ? "must be " : "must be one of ");
    for (size_t i = 0, k = 0; i < n && len < sizeof msg; i++) {
        if (!names[i])
            continue;
        len += (size_t)snprintf(msg + len, sizeof msg - len, "%s\"%s\"", k++ ? ", " : "", names[i]);
    }
    err(c, "%s", msg);
}

static int get_enum(vctx *c, const json_t *v, const char *const *names, size_t n, int *out)
{
    if (json_is_string(v)) {
        for (size_t i = 0; i < n; i++) {
            if (names[i] && strcmp(json_string_value(v), names[i]) == 0 &&
                strlen(names[i]) == json_string_length(v)) {
                *out = (int)i;
                return 1;
            }
        }
    }
    enum_error(c, names, n);
    return 0;
}

static void parse_obj(vctx *c, const json_t *v, const odesc *d, void *base);

static void parse_field(vctx *c, const json_t *v, const fdesc *f, void *base)
{
    char *p = (char *)base + f->off;
    long long i;
    double x;
    int e;
    switch (f->kind) {
    case K_REAL:
        if (get_real(c, v, f->lo, f->lo_open, f->hi, f->hi_open, f->unit, &x))
            memcpy(p, &x, sizeof x);
        break;
    case K_INT:
        if (get_int(c, v, f->ilo, f->ihi, &i)) {
            int k = (int)i;
            memcpy(p, &k, sizeof k);
        }
        break;
    case K_LONG:
        if (get_int(c, v, f->ilo, f->ihi, &i)) {
            long k = (long)i;
            memcpy(p, &k, sizeof k);
        }
        break;
    case K_U64:
        if (get_int(c, v, f->ilo, f->ihi, &i)) {
            uint64_t k = (uint64_t)i;
            memcpy(p, &k, sizeof k);
        }
        break;
    case K_ENUM:
        if (get_enum(c, v, f->names, f->nnames, &e))
            memcpy(p, &e, sizeof e);
        break;
    case K_FIXED:
        get_enum(c, v, f->names, f->nnames, &e);
        break;
    case K_BOOL:
        if (!json_is_boolean(v)) {
            err(c, "must be true or false");
        } else {
            int k = json_is_true(v);
            memcpy(p, &k, sizeof k);
        }
        break;
    case K_OBJ:
        parse_obj(c, v, f->sub, p);
        break;
    case K_CUSTOM: /* parse NULL: read after the document (constraints, consdoc.h) */
        f->parse ? f->parse(c, v, base) : (void)0;
        break;
    }
}

static void parse_obj(vctx *c, const json_t *v, const odesc *d, void *base)
{
    if (!json_is_object(v)) {
        err(c, "must be an object");
        return;
    }
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)v, key, val)
    {
        const fdesc *f = NULL;
        for (size_t i = 0; i < d->n && !f; i++)
            if (strcmp(d->f[i].key, key) == 0)
                f = &d->f[i];
        size_t old = push_key(c, key);
        if (f)
            parse_field(c, val, f, base);
        else
            err(c, "unknown field");
        pop(c, old);
    }
    for (size_t i = 0; i < d->n; i++) {
        if (d->f[i].required && !json_object_get(v, d->f[i].key)) {
            size_t old = push_key(c, d->f[i].key);
            err(c, "required");
            pop(c, old);
        }
    }
}

/* ------------------------------------------------------------------------ */
/* Custom fields                                                             */

static void parse_name(vctx *c, const json_t *v, void *base)
{
    qc_job *j = base;
    if (!json_is_string(v)) {
        err(c, "must be a string");
        return;
    }
    size_t n = json_string_length(v);
    if (n > QC_MAX_NAME) {
        err(c, "must be at most %d bytes (UTF-8), got %zu", QC_MAX_NAME, n);
        return;
    }
    /* Text from qc_jobspec_parse is valid UTF-8 without NUL (jansson checks);
     * a json_t built in memory need not be. */
    const unsigned char *u = (const unsigned char *)json_string_value(v);
    for (size_t i = 0, k; i < n; i += k) {
        k = u[i] ? qc_utf8_seq(u + i, n - i) : 0;
        if (k == 0) {
            err(c, "must be valid UTF-8 without NUL characters");
            return;
        }
    }
    memcpy(j->name, json_string_value(v), n);
    j->name[n] = '\0';
}

static json_t *emit_name(const void *base, const qc_job *job)
{
    (void)base;
    return json_string(job->name);
}

static void parse_dimensions(vctx *c, const json_t *v, void *base)
{
    qc_job *j = base;
    long long i;
    if (json_is_null(v))
        return;
    if (get_int(c, v, 2, QC_MAX_DIMENSIONS, &i))
        j->dimensions = (int)i;
}

static json_t *emit_dimensions(const void *base, const qc_job *job)
{
    (void)base;
    if (job->problem == QC_PROBLEM_SUSPENSION)
        return json_null();
    return json_integer(qc_job_nvars(job));
}

/* [lo, hi] of numbers in range at the current path; 1 on success. */
static int get_pair(vctx *c, const json_t *v, double lo, double hi, const char *unit, double *a,
                    double *b, const char *what)
{
    if (!json_is_array(v) || json_array_size(v) != 2) {
        err(c, "must be an array of 2 numbers [%s]", what);
        return 0;
    }
    double x[2];
    int ok = 1;
    for (size_t i = 0; i < 2; i++) {
        size_t old = push_index(c, i);
        ok &= get_real(c, json_array_get(v, i), lo, 0, hi, 0, unit, &x[i]);
        pop(c, old);
    }
    if (ok) {
        *a = x[0];
        *b = x[1];
    }
    return ok;
}

static void parse_bounds(vctx *c, const json_t *v, void *base)
{
    qc_job *j = base;
    if (!json_is_object(v)) {
        err(c, "must be an object");
        return;
    }
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)v, key, val)
    {
        int k = -1;
        for (int i = 0; i < QC_NDESIGN && k < 0; i++)
            if (strcmp(key, design_names[i]) == 0)
                k = i;
        size_t old = push_key(c, key);
        double lo, hi;
        if (k < 0)
            err(c, "unknown field");
        else if (get_pair(c, val, design_range[k].lo, design_range[k].hi, design_range[k].unit, &lo,
                          &hi, "lower, upper")) {
            if (!(lo < hi)) {
                err(c, "lower bound must be < upper bound (got [%s, %s])", NUM(lo), NUM(hi));
            } else {
                j->bounds_lo[k] = lo;
                j->bounds_hi[k] = hi;
            }
        }
        pop(c, old);
    }
}

static json_t *pair_json(double a, double b);

static json_t *emit_bounds(const void *base, const qc_job *job)
{
    (void)base;
    json_t *o = json_object();
    for (int i = 0; i < QC_NDESIGN && o; i++) {
        if (json_object_set_new(o, design_names[i],
                                pair_json(job->bounds_lo[i], job->bounds_hi[i]))) {
            json_decref(o);
            o = NULL;
        }
    }
    return o;
}

static void parse_road_class(vctx *c, const json_t *v, void *base)
{
    static const char *const names[] = {"A", "B", "C", "D", "E", "F", "G", "H"};
    qc_job *j = base;
    int e;
    if (get_enum(c, v, names, NELEM(names), &e))
        j->road.road_class = (char)('A' + e);
}

static json_t *emit_road_class(const void *base, const qc_job *job)
{
    (void)base;
    char s[2] = {job->road.road_class, 0};
    return json_string(s);
}

static void parse_lines(vctx *c, const json_t *v, void *base)
{
    qc_road_spec *r = base;
    if (json_is_null(v))
        return;
    size_t n = json_array_size(v);
    if (!json_is_array(v) || n < 1 || n > QC_MAX_LINES) {
        err(c, "must be null or an array of 1 to %d lines {n, amplitude, phase}", QC_MAX_LINES);
        return;
    }
    qc_road_line *lines = calloc(n, sizeof *lines);
    if (!lines) {
        err(c, "out of memory");
        return;
    }
    for (size_t i = 0; i < n; i++) {
        size_t old = push_index(c, i);
        parse_obj(c, json_array_get(v, i), &line_d, &lines[i]);
        pop(c, old);
    }
    free(r->lines);
    r->lines = lines;
    r->nlines = n;
}

static json_t *emit_lines(const void *base, const qc_job *job)
{
    const qc_road_spec *r = base;
    (void)job;
    if (!r->lines)
        return json_null();
    json_t *a = json_array();
    for (size_t i = 0; i < r->nlines && a; i++) {
        json_t *o = json_pack("{s:f,s:f,s:f}", "n", r->lines[i].n, "amplitude",
                              r->lines[i].amplitude, "phase", r->lines[i].phase);
        if (json_array_append_new(a, o)) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

static void parse_z(vctx *c, const json_t *v, void *base)
{
    qc_road_spec *r = base;
    size_t n = json_array_size(v);
    if (!json_is_array(v) || n < 2 || n > QC_MAX_PROFILE) {
        err(c, "must be an array of 2 to %d numbers (m)", QC_MAX_PROFILE);
        return;
    }
    double *z = malloc(n * sizeof *z);
    if (!z) {
        err(c, "out of memory");
        return;
    }
    for (size_t i = 0; i < n; i++) {
        size_t old = push_index(c, i);
        if (!get_real(c, json_array_get(v, i), -INF, 0, INF, 0, "m", &z[i]))
            z[i] = 0;
        pop(c, old);
    }
    free(r->profile.z);
    r->profile.z = z;
    r->profile.n = n;
}

static void parse_profile(vctx *c, const json_t *v, void *base)
{
    if (json_is_null(v))
        return;
    parse_obj(c, v, &profile_d, base);
}

static json_t *emit_profile(const void *base, const qc_job *job)
{
    const qc_road_spec *r = base;
    (void)job;
    if (!r->profile.z)
        return json_null();
    json_t *z = json_array();
    for (size_t i = 0; i < r->profile.n && z; i++) {
        if (json_array_append_new(z, json_real(r->profile.z[i]))) {
            json_decref(z);
            z = NULL;
        }
    }
    if (!z)
        return NULL;
    return json_pack("{s:f,s:o}", "dx", r->profile.dx, "z", z);
}

static void parse_weights(vctx *c, const json_t *v, void *base)
{
    qc_job *j = base;
    double a, b;
    if (get_pair(c, v, 0, 1e6, NULL, &a, &b, "w1, w2")) {
        if (a == 0 && b == 0) {
            err(c, "the two weights must not both be 0");
        } else {
            j->utility_weights[0] = a;
            j->utility_weights[1] = b;
        }
    }
}

static json_t *emit_weights(const void *base, const qc_job *job)
{
    (void)base;
    return pair_json(job->utility_weights[0], job->utility_weights[1]);
}

/* uq.step is the new name of taylor.step: one value, rendered in both
 * places (taylor.step keeps the paper's document as it was). */
static void parse_uq_step(vctx *c, const json_t *v, void *base)
{
    (void)base;
    double x;
    if (get_real(c, v, 0, 1, 0.1, 0, "relative", &x)) {
        c->uq_step = x;
        c->uq_step_given = 1;
    }
}

static json_t *emit_uq_step(const void *base, const qc_job *job)
{
    (void)base;
    return json_real(job->taylor_step);
}

static void parse_conventions(vctx *c, const json_t *v, void *base)
{
    (void)base;
    /* Output only: accepted so that a normalised document can be resubmitted,
     * and ignored (the conventions follow from the other fields). */
    if (!json_is_object(v))
        err(c, "must be an object (it is ignored on input)");
}

static json_t *emit_conventions(const void *base, const qc_job *job)
{
    (void)base;
    return qc_jobspec_conventions(job);
}

/* robust.verify: an object turns verification on, its fields over the
 * defaults (8 candidates, 5000 samples, 1 round); absent, it is off. */
static void parse_verify(vctx *c, const json_t *v, void *base)
{
    (void)base;
    if (!json_is_object(v)) {
        err(c, "must be an object {candidates, samples} (leave it out for no verification)");
        return;
    }
    qc_job *j = c->job;
    j->verify.candidates = 8;
    parse_obj(c, v, &verify_d, j);
}

static json_t *emit_verify(const void *base, const qc_job *job)
{
    (void)base;
    return emit_obj(&verify_d, job, job);
}

/* ------------------------------------------------------------------------ */
/* Rules between fields                                                      */

static void check_normal(vctx *c, const char *name, const qc_normal_spec *s, const char *unit)
{
    char pm[64], ps[64], po[64];
    snprintf(po, sizeof po, "/uncertain/%s", name);
    snprintf(pm, sizeof pm, "/uncertain/%s/mean", name);
    snprintf(ps, sizeof ps, "/uncertain/%s/std", name);
    if (bad(c, po))
        return;
    /* 0.2 (QC_MAX_REL_STD): samples are censored at QC_SAMPLE_Z_MAX = 4.99
     * sigma, so every sampled value stays >= 0.002 x mean > 0, at any sample
     * count. 1e-12: a std written as exactly 0.2 x mean must pass despite
     * rounding. */
    if (s->std <= QC_MAX_REL_STD * s->mean * (1 + 1e-12))
        return;
    const char *at = blame(c, ps, pm);
    if (at == pm)
        err_at(c, at, "must be >= std / 0.2 = %s (%s), std is %s", NUM(s->std / 0.2), unit,
               NUM(s->std));
    else
        err_at(c, at, "must be <= 0.2 x mean = %s (%s), mean is %s", NUM(0.2 * s->mean), unit,
               NUM(s->mean));
}

/* uncertain.<design var>.std, an absolute sigma, must keep every sample of
 * the variable positive wherever the design may be: at most 0.2 x the lowest
 * value it can take (the lower bound, or the nominal value when lower), the
 * limit cv has (samples are censored at 4.99 sigma: QC_SAMPLE_Z_MAX). A std
 * past it would let the optimizers spend their budget and the Monte Carlo
 * then fail on a negative stiffness. */
static void check_design_std(vctx *c, const qc_job *j, int zdt)
{
    static const char *const units[QC_NDESIGN] = {"N s/m", "N/m", "N s/m", "N/m"};
    if (zdt)
        return;
    for (int i = 0; i < QC_NDESIGN; i++) {
        char ps[64], pb[64], pn[64];
        snprintf(ps, sizeof ps, "/uncertain/%s/std", design_names[i]);
        snprintf(pb, sizeof pb, "/bounds/%s", design_names[i]);
        snprintf(pn, sizeof pn, "/nominal/%s", design_names[i]);
        double sd = j->design_std[i];
        if (!(sd > 0) || bad(c, ps) || bad(c, pb) || bad(c, pn))
            continue;
        double low = fmin(j->bounds_lo[i], j->nominal[i]);
        if (sd <= QC_MAX_REL_STD * low * (1 + 1e-12))
            continue;
        err_at(c, ps,
               "must be <= 0.2 x %s = %s (%s) so that every Monte Carlo sample of %s stays "
               "positive (samples reach 4.99 sigma); std is %s",
               j->nominal[i] < j->bounds_lo[i] ? "the nominal value" : "the lower bound",
               NUM(QC_MAX_REL_STD * low), units[i], design_names[i], NUM(sd));
    }
}

/* uq.step, uq.k, uq.kappa: the method's points must stay in the physical
 * range as the Monte Carlo's samples do (QC_MAX_POINT_REACH): past it a
 * point's mass or stiffness is zero or negative and its moments are
 * nonsense or not finite (issue 26). */
static void check_uq_reach(vctx *c, const qc_job *j, int zdt)
{
    static const char *const xn[QC_NX] = {"ms", "mc", "kp1", "css", "kss", "cs1", "ks1"};
    int m = (int)j->uq.method, i;
    if (zdt || bad(c, "/uq") || bad(c, "/taylor") || bad(c, "/cv") || bad(c, "/uncertain") ||
        bad(c, "/bounds") || bad(c, "/nominal"))
        return;
    double reach = qc_uq_reach(j, &i), f = QC_MAX_POINT_REACH / reach;
    if (!(reach > QC_MAX_POINT_REACH * (1 + 1e-12)))
        return;
    if (m == QC_UQ_TAYLOR) {
        err_at(c, "/uq/step", "must be <= %s: every Taylor point must stay >= 0.002 x its mean",
               NUM(QC_MAX_POINT_REACH));
        return;
    }
    /* h_i = t sigma_i: t = k, or sqrt(n + kappa); the reach scales with t. */
    double t = m == QC_UQ_TAYLOR_SIGMA ? j->uq.k : sqrt(QC_NX + j->uq.kappa), tmax = t * f;
    err_at(c, m == QC_UQ_TAYLOR_SIGMA ? "/uq/k" : "/uq/kappa",
           "must be <= %s here: the points lie %s sigma from the mean and %s has sigma/mean %s "
           "at its lowest, so a point falls to %s x its mean; points must stay >= 0.002 x the "
           "mean, as Monte Carlo samples (4.99 sigma) do",
           NUM(m == QC_UQ_TAYLOR_SIGMA ? tmax : tmax * tmax - QC_NX), NUM(t), xn[i], NUM(reach / t),
           NUM(1 - reach));
}

/* monte_carlo.roads = "fresh": a road with a spectrum, and a pool that fits
 * the memory and synthesis limits (qc_limits.h). */
static void check_validation(vctx *c, const qc_job *j, int zdt, int steps_ok)
{
    if (zdt || j->monte_carlo.roads != QC_ROADS_FRESH || bad(c, "/monte_carlo"))
        return;
    if (j->road.profile.z) {
        err_at(c, "/monte_carlo/roads",
               "\"fresh\" needs a synthesised road or road.lines: a sampled road.profile has "
               "no spectrum to draw new realisations from");
        return;
    }
    if (!steps_ok || bad(c, "/road"))
        return;
    int pool = j->monte_carlo.road_pool;
    double bytes = qc_roadpool_bytes(j, pool);
    double lines = j->road.lines ? (double)j->road.nlines : (double)j->road.psd.lines;
    double lsteps = (double)pool * lines * (double)(qc_job_steps(j) + 1);
    const char *at = blame(c, "/monte_carlo/road_pool", "/model/dt");
    if (bytes > QC_MAX_POOL_BYTES) {
        long most = (long)(QC_MAX_POOL_BYTES / (bytes / pool));
        err_at(c, at,
               "a pool of %d fresh roads of %ld time steps takes %.1f MB, past the limit of "
               "%.0f MB: at most %ld roads for this road (or a shorter road, a larger dt)",
               pool, qc_job_steps(j), bytes / 1e6, QC_MAX_POOL_BYTES / 1e6, most);
    } else if (lsteps > QC_MAX_POOL_LINE_STEPS) {
        err_at(c, at,
               "synthesising %d fresh roads of %.0f lines and %ld time steps is %.3g "
               "line-steps, past the limit of %.3g",
               pool, lines, qc_job_steps(j), lsteps, QC_MAX_POOL_LINE_STEPS);
    }
}

static void finish(vctx *c, qc_job *j)
{
    int zdt = j->problem != QC_PROBLEM_SUSPENSION;
    const json_t *dims = given(c, "/dimensions");

    if (dims && !json_is_null(dims) && !bad(c, "/problem") && !bad(c, "/dimensions") && !zdt)
        err_at(c, "/dimensions", "only allowed for the zdt problems (problem is \"suspension\")");
    if (zdt && j->dimensions == 0)
        j->dimensions = qc_job_nvars(j);

    /* gd_n0: the class value unless given (and then "set" only if it differs). */
    double gd_class = qc_road_class_gd(j->road.road_class);
    if (!given(c, "/road/psd/gd_n0"))
        j->road.psd.gd_n0 = gd_class;
    j->road.psd.gd_n0_set = j->road.psd.gd_n0 != gd_class;

    if (!bad(c, "/road/psd/n_min") && !bad(c, "/road/psd/n_max") &&
        !(j->road.psd.n_max > j->road.psd.n_min)) {
        const char *at = blame(c, "/road/psd/n_max", "/road/psd/n_min");
        if (at[strlen(at) - 1] == 'x')
            err_at(c, at, "must be > n_min (%s cycle/m)", NUM(j->road.psd.n_min));
        else
            err_at(c, at, "must be < n_max (%s cycle/m)", NUM(j->road.psd.n_max));
    }

    const json_t *lines = given(c, "/road/lines"), *profile = given(c, "/road/profile");
    if (lines && !json_is_null(lines) && profile && !json_is_null(profile))
        err_at(c, "/road/profile",
               "cannot be given together with road.lines (use one or the other)");

    long steps = 0;
    int steps_ok = 0;
    if (!bad(c, "/road/duration") && !bad(c, "/model/dt")) {
        steps = qc_job_steps(j);
        if (steps < 1 || steps > QC_MAX_STEPS)
            err_at(c, "/model/dt",
                   "road.duration / model.dt = %s / %s gives %ld time steps; must be 1 to %d",
                   NUM(j->road.duration), NUM(j->model.dt), steps, QC_MAX_STEPS);
        else
            steps_ok = 1;
    }

    if (j->road.profile.z && steps_ok && !bad(c, "/road/profile") && !bad(c, "/speed")) {
        /* The last sample is at t = N dt, which may pass T by up to dt/2. */
        double t = fmax(j->road.duration, (double)steps * j->model.dt);
        double need = j->road.speed * t, dx = j->road.profile.dx;
        double have = (double)(j->road.profile.n - 1) * dx;
        if (have < need) {
            double k = ceil(need / dx) + 1;
            if ((k - 1) * dx < need)
                k += 1;
            err_at(c, "/road/profile/z",
                   "the profile is %s m long ((points - 1) x dx) but the road is speed x duration "
                   "= %s m: it needs at least %s points at dx = %s m",
                   NUM(have), NUM(need), NUM(k), NUM(dx));
        }
    }

    /* uq.step and taylor.step are one value under two names. */
    if (c->uq_step_given) {
        const json_t *ts = given(c, "/taylor/step");
        if (ts && !bad(c, "/taylor/step") && j->taylor_step != c->uq_step)
            err_at(c, "/uq/step",
                   "must equal taylor.step (%s): uq.step is the new name of taylor.step, give "
                   "one or the same value in both",
                   NUM(j->taylor_step));
        else
            j->taylor_step = c->uq_step;
    }

    /* The road ensemble and the spectral evaluation. */
    int K = j->road.realisations;
    int explicit_road = j->road.lines != NULL || j->road.profile.z != NULL;
    if (!zdt && !bad(c, "/road/realisations") && K > 1) {
        if (j->evaluation == QC_EVALUATION_SPECTRAL && !bad(c, "/evaluation"))
            err_at(c, "/road/realisations",
                   "must be 1 with evaluation \"spectral\" (the stationary response has no road "
                   "realisation)");
        else if (explicit_road)
            err_at(c, "/road/realisations",
                   "must be 1 with road.lines or road.profile (an explicit road has one "
                   "realisation)");
        else if (steps_ok && !bad(c, "/road/psd/lines")) {
            double samples = (double)K * (double)(steps + 1);
            double work = (double)K * (double)j->road.psd.lines * (double)steps;
            if (samples > QC_MAX_ROAD_SAMPLES)
                err_at(c, "/road/realisations",
                       "realisations x (time steps + 1) = %d x %ld = %.4g road samples exceed "
                       "the cap of %.4g (shorten road.duration or use fewer realisations)",
                       K, steps + 1, samples, (double)QC_MAX_ROAD_SAMPLES);
            else if (work > QC_MAX_ROAD_WORK)
                err_at(c, "/road/realisations",
                       "realisations x road.psd.lines x time steps = %.4g line-steps of road "
                       "synthesis exceed the cap of %.4g",
                       work, (double)QC_MAX_ROAD_WORK);
        }
    }
    if (!zdt && j->evaluation == QC_EVALUATION_SPECTRAL && j->road.profile.z &&
        !bad(c, "/evaluation"))
        err_at(c, "/evaluation",
               "\"spectral\" needs the road's spectral lines: a road.profile has none (use "
               "\"time\", or give road.lines)");
    /* Simulations one evaluation of one point costs: K roads. */
    long cost = zdt || bad(c, "/road/realisations") || j->evaluation == QC_EVALUATION_SPECTRAL
                    ? 1
                    : (long)K;

    check_normal(c, "ms", &j->ms, "kg");
    check_normal(c, "mc", &j->mc, "kg");
    check_normal(c, "kp1", &j->kp1, "N/m");
    check_design_std(c, j, zdt);
    check_uq_reach(c, j, zdt);
    check_validation(c, j, zdt, steps_ok);

    if (!bad(c, "/problem") && !bad(c, "/robust/particles") && !bad(c, "/robust/budget")) {
        long per = zdt ? 1 : TAYLOR_SIMS * cost;
        long min = 2L * j->robust.particles * per;
        if (j->robust.budget < min) {
            const char *at = blame(c, "/robust/budget", "/robust/particles");
            if (zdt)
                err_at(c, at,
                       "robust.budget must be >= %ld: 2 swarm evaluations of %d particles "
                       "(budget is %ld)",
                       min, j->robust.particles, j->robust.budget);
            else if (cost > 1)
                err_at(c, at,
                       "robust.budget must be >= %ld: 2 swarm evaluations of %d particles x %d "
                       "simulations x %ld road realisations (budget is %ld)",
                       min, j->robust.particles, TAYLOR_SIMS, cost, j->robust.budget);
            else
                err_at(c, at,
                       "robust.budget must be >= %ld: 2 swarm evaluations of %d particles x %d "
                       "simulations (budget is %ld)",
                       min, j->robust.particles, TAYLOR_SIMS, j->robust.budget);
        }
    }
    if (!bad(c, "/robust/beta_min") && !bad(c, "/robust/beta_max") &&
        j->robust.beta_min > j->robust.beta_max) {
        const char *at = blame(c, "/robust/beta_min", "/robust/beta_max");
        if (strstr(at, "min"))
            err_at(c, at, "must be <= beta_max (%s)", NUM(j->robust.beta_max));
        else
            err_at(c, at, "must be >= beta_min (%s)", NUM(j->robust.beta_min));
    }
    if (!bad(c, "/robust/guide_prox") && !bad(c, "/robust/extreme_guide") &&
        j->robust.guide_prox + j->robust.extreme_guide > 1 + 1e-12) {
        const char *at = blame(c, "/robust/extreme_guide", "/robust/guide_prox");
        err_at(c, at, "guide_prox + extreme_guide must be <= 1 (got %s + %s)",
               NUM(j->robust.guide_prox), NUM(j->robust.extreme_guide));
    }
    if (!bad(c, "/deterministic/particles") && !bad(c, "/deterministic/budget")) {
        long min = 2L * j->deterministic.particles * (zdt ? 1 : cost);
        if (j->deterministic.budget < min && cost > 1 && !zdt)
            err_at(c, blame(c, "/deterministic/budget", "/deterministic/particles"),
                   "deterministic.budget must be >= %ld: 2 swarm evaluations of %d particles "
                   "x %ld road realisations (budget is %ld)",
                   min, j->deterministic.particles, cost, j->deterministic.budget);
        else if (j->deterministic.budget < min)
            err_at(c, blame(c, "/deterministic/budget", "/deterministic/particles"),
                   "deterministic.budget must be >= %ld: 2 swarm evaluations of %d particles "
                   "(budget is %ld)",
                   min, j->deterministic.particles, j->deterministic.budget);
    }

    if (!bad(c, "/problem") && !bad(c, "/robust/budget") && !bad(c, "/deterministic/budget") &&
        !bad(c, "/monte_carlo/samples") && !bad(c, "/robust/verify") && (zdt || steps_ok)) {
        double verify = zdt ? 0.0 : (double)qc_verify_planned(j);
        double sims = (double)j->robust.budget + (double)j->deterministic.budget +
                      3.0 * ((double)j->monte_carlo.samples + (double)(TAYLOR_SIMS * cost)) +
                      verify;
        /* A spectral evaluation costs its road's lines instead of time steps. */
        int spectral = !zdt && j->evaluation == QC_EVALUATION_SPECTRAL;
        long unit = zdt        ? 1L
                    : spectral ? (long)(j->road.lines ? j->road.nlines : (size_t)j->road.psd.lines)
                               : steps;
        double work = sims * (double)unit;
        if (work > QC_MAX_WORK_PER_SIMS)
            err_at(c, "",
                   "total work (robust.budget + deterministic.budget + 3 x (monte_carlo.samples "
                   "+ %ld) + robust.verify min(candidates x rounds, 100) x samples) x %s = %s x "
                   "%ld = %.4g exceeds the cap of %.4g",
                   TAYLOR_SIMS * cost, spectral ? "road lines" : "time steps", NUM(sims), unit,
                   work, (double)QC_MAX_WORK_PER_SIMS);
    }
}

/* ------------------------------------------------------------------------ */
/* Entry points: parse                                                       */

int qc_jobspec_from_json(const json_t *doc, qc_job *job, qc_spec_errors *errs)
{
    qc_spec_errors local;
    if (!errs)
        errs = &local;
    errs->n = 0;
    errs->dropped = 0;

    qc_job j;
    qc_job_defaults(&j);
    json_t *expanded = qcd_preset_expand(doc, &j.preset, errs);
    doc = expanded ? expanded : doc;
    vctx c = {.errs = errs, .doc = doc, .job = &j};
    c.path[0] = '\0';

    if (!json_is_object(doc)) {
        err(&c, "the job document must be a JSON object");
    } else {
        parse_obj(&c, doc, &job_d, &j);
        finish(&c, &j);
        qc_consdoc_parse(doc, &j, errs);
        qc_objdoc_parse(doc, &j, errs);
    }
    json_decref(expanded);
    if (errs->n || errs->dropped) {
        qc_job_clear(&j);
        qc_job_defaults(job);
        return -1;
    }
    *job = j;
    return 0;
}

int qc_jobspec_parse(const char *text, size_t len, qc_job *job, qc_spec_errors *errs)
{
    qc_spec_errors local;
    if (!errs)
        errs = &local;
    if (!text) {
        text = "";
        len = 0;
    }
    json_error_t je;
    json_t *doc = json_loadb(text, len, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &je);
    if (!doc) {
        errs->n = 0;
        errs->dropped = 0;
        char path[128] = "";
        enum json_error_code code = json_error_code(&je);
        if (code == json_error_duplicate_key || code == json_error_numeric_overflow) {
            size_t pos = je.position > 0 && (size_t)je.position <= len ? (size_t)je.position : 0;
            pointer_at(text, pos, path, sizeof path);
        }
        if (code == json_error_duplicate_key)
            errs_add(errs, path, "%s (line %d, column %d)", je.text, je.line, je.column);
        else if (code == json_error_numeric_overflow)
            errs_add(errs, path, "number out of range: %s (line %d, column %d)", je.text, je.line,
                     je.column);
        else
            errs_add(errs, "", "invalid JSON: %s (line %d, column %d)", je.text, je.line,
                     je.column);
        qc_job_defaults(job);
        return -1;
    }
    int rc = qc_jobspec_from_json(doc, job, errs);
    json_decref(doc);
    return rc;
}

json_t *qc_spec_errors_json(const qc_spec_errors *errs)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < errs->n; i++) {
        if (json_array_append_new(a, json_pack("{s:s,s:s}", "path", errs->e[i].path, "message",
                                               errs->e[i].message))) {
            json_decref(a);
            a = NULL;
        }
    }
    if (a && errs->dropped) {
        char msg[96];
        snprintf(msg, sizeof msg, "%zu more errors not listed", errs->dropped);
        if (json_array_append_new(a, json_pack("{s:s,s:s}", "path", "", "message", msg))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

/* ------------------------------------------------------------------------ */
/* Entry points: render                                                      */

static json_t *pair_json(double a, double b)
{
    json_t *x = qcd_json_real(a), *y = qcd_json_real(b);
    if (!x || !y) {
        json_decref(x);
        json_decref(y);
        return NULL;
    }
    return json_pack("[o,o]", x, y);
}

static json_t *emit_obj(const odesc *d, const void *base, const qc_job *job)
{
    json_t *o = json_object();
    for (size_t i = 0; o && i < d->n; i++) {
        const fdesc *f = &d->f[i];
        if (f->present && !f->present(job))
            continue;
        const char *p = (const char *)base + f->off;
        json_t *v = NULL;
        if (f->omit && f->omit(base))
            continue;
        double x;
        int k;
        long l;
        uint64_t u;
        switch (f->kind) {
        case K_REAL:
            memcpy(&x, p, sizeof x);
            v = qcd_json_real(x);
            break;
        case K_INT:
            memcpy(&k, p, sizeof k);
            v = json_integer(k);
            break;
        case K_LONG:
            memcpy(&l, p, sizeof l);
            v = json_integer(l);
            break;
        case K_U64:
            memcpy(&u, p, sizeof u);
            v = json_integer((json_int_t)u);
            break;
        case K_ENUM:
            memcpy(&k, p, sizeof k);
            v = k >= 0 && (size_t)k < f->nnames && f->names[k] ? json_string(f->names[k])
                                                               : json_null();
            break;
        case K_FIXED:
            v = json_string(f->names[0]);
            break;
        case K_BOOL:
            memcpy(&k, p, sizeof k);
            v = json_boolean(k);
            break;
        case K_OBJ:
            v = emit_obj(f->sub, p, job);
            break;
        case K_CUSTOM:
            v = f->emit ? f->emit(base, job) : json_null();
            break;
        }
        if (json_object_set_new(o, f->key, v)) {
            json_decref(o);
            o = NULL;
        }
    }
    return o;
}

json_t *qc_jobspec_to_json(const qc_job *job)
{
    return emit_obj(&job_d, job, job);
}

/* ------------------------------------------------------------------------ */
/* Conventions                                                               */

/* o[key] = {"value": value, "note": printf(fmt, ...)}; steals value.
 * Returns 0, or -1 when something could not be built. */
static int conv(json_t *o, const char *key, json_t *value, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static int conv(json_t *o, const char *key, json_t *value, const char *fmt, ...)
{
    char note[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(note, sizeof note, fmt, ap);
    va_end(ap);
    if (!value)
        return -1;
    json_t *entry = json_pack("{s:o,s:s}", "value", value, "note", note);
    if (!entry)
        return -1;
    return json_object_set_new(o, key, entry) ? -1 : 0;
}

json_t *qc_jobspec_conventions(const qc_job *j)
{
    json_t *o = json_object();
    if (!o)
        return NULL;
    int zdt = j->problem != QC_PROBLEM_SUSPENSION;
    const char *pname = (unsigned)j->problem < NELEM(problem_names) && problem_names[j->problem]
                            ? problem_names[j->problem]
                            : "?";
    char unused[160] = "";
    if (zdt)
        snprintf(unused, sizeof unused,
                 " Not used by this job: problem \"%s\" is a benchmark without the car model.",
                 pname);
    int explicit_road = j->road.lines != NULL || j->road.profile.z != NULL;
    int rc = 0;

    if (j->road.amplitude == QC_AMPLITUDE_PAPER)
        rc |= conv(o, "amplitude", json_string("paper"),
                   "A_i = sqrt(Gd(n_i) dn): the paper's eq. 2 as printed, which gives the road "
                   "half the variance of the ISO 8608 PSD; this is the reading that reproduces "
                   "the paper's results.%s%s",
                   explicit_road ? " Not used: the road is given explicitly." : "", unused);
    else
        rc |= conv(o, "amplitude", json_string("iso"),
                   "A_i = sqrt(2 Gd(n_i) dn): the variance of the synthesised profile equals the "
                   "integral of the ISO 8608 PSD.%s%s",
                   explicit_road ? " Not used: the road is given explicitly." : "", unused);

    double s = (j->ms.mean + j->mc.mean) * j->model.g / j->nominal[QC_KS1];
    if (j->ws_reference == QC_WS_UNLOADED)
        rc |= conv(o, "ws_reference", json_string("unloaded"),
                   "ws_max counts the static spring deflection (ms + mc) g / ks1 (%.4g m at the "
                   "nominal design): ws is the spring's change of length from unloaded. Without "
                   "it the paper's working-space values are out of reach.%s",
                   s, unused);
    else
        rc |= conv(o, "ws_reference", json_string("equilibrium"),
                   "ws_max is the suspension travel about static equilibrium (the static "
                   "deflection, %.4g m at the nominal design, is not counted).%s",
                   s, unused);

    int ks1_default = j->bounds_lo[QC_KS1] == 10000 && j->bounds_hi[QC_KS1] == 40000;
    rc |= conv(o, "ks1_bounds", pair_json(j->bounds_lo[QC_KS1], j->bounds_hi[QC_KS1]),
               "The paper prints 10000 < ks1 < 20000, which leaves no feasible design (the static "
               "deflection alone is >= 0.395 m there, and the nominal 30000 lies outside it); the "
               "default is widened to 10000-40000 N/m.%s%s",
               ks1_default ? "" : " This job gives its own bounds.", unused);

    json_t *dv = json_object();
    int over = 0;
    for (int i = 0; dv && i < QC_NDESIGN; i++) {
        over |= j->design_std[i] > 0;
        if (json_object_set_new(dv, design_names[i],
                                j->design_std[i] > 0 ? json_real(j->design_std[i]) : json_null()))
            rc = -1;
    }
    rc |= conv(o, "design_std", json_pack("{s:f,s:o}", "cv", j->cv, "std", dv),
               "Each design variable is normal with mean = its value and sigma = cv x value "
               "(cv = %.4g, so sigma(ks1) = %.4g N/m at the nominal design; Table 1's 600 "
               "disagrees with its own text)%s.%s",
               j->cv, j->cv * j->nominal[QC_KS1],
               over ? "; a non-null std here is an absolute sigma that overrides it" : "", unused);

    if (j->road.profile.z)
        rc |= conv(o, "road", json_string("profile"),
                   "A sampled profile (road.profile: %zu points, dx = %.6g m), linearly "
                   "interpolated, xi_dot by central differences; shared by every simulation "
                   "of the job.%s",
                   j->road.profile.n, j->road.profile.dx, unused);
    else if (j->road.lines)
        rc |= conv(o, "road", json_string("lines"),
                   "Explicit spectral lines (road.lines: %zu lines), z(x) = sum A_i sin(2 pi n_i "
                   "x + phi_i); shared by every simulation of the job.%s",
                   j->road.nlines, unused);
    else if (j->evaluation == QC_EVALUATION_SPECTRAL && !zdt)
        rc |= conv(o, "road", json_string("synthesised"),
                   "The ISO 8608 class %c spectrum as %d lines on [%.6g, %.6g] cycle/m; the "
                   "spectral evaluation uses their frequencies and amplitudes only, so no phase "
                   "and no road seed (road.seed = %llu is not used) enters the result.",
                   j->road.road_class, j->road.psd.lines, j->road.psd.n_min, j->road.psd.n_max,
                   (unsigned long long)j->road.seed);
    else if (j->road.realisations > 1 && !zdt)
        rc |= conv(o, "road", json_string("synthesised"),
                   "%d fixed road realisations per job (road.realisations): ISO 8608 class %c, "
                   "%d lines on [%.6g, %.6g] cycle/m; the first has the phases of road.seed = "
                   "%llu, road k >= 1 those of the k-th output of a generator seeded with "
                   "road.seed ^ \"ROADSEED\". Every design of the job is simulated on all %d "
                   "roads (a point costs %d simulations). Robust moments: the uq method on each "
                   "road, combined by the law of total variance (mean of the per-road means; "
                   "mean of the per-road variances + the sample variance, K - 1, of the per-road "
                   "means). Deterministic PSO: a_w and ws_max averaged over the roads, the "
                   "constraint on that mean. Monte Carlo: sample i on road i mod %d.",
                   j->road.realisations, j->road.road_class, j->road.psd.lines, j->road.psd.n_min,
                   j->road.psd.n_max, (unsigned long long)j->road.seed, j->road.realisations,
                   j->road.realisations, j->road.realisations);
    else if (j->monte_carlo.roads == QC_ROADS_FRESH)
        rc |= conv(o, "road", json_string("synthesised"),
                   "One fixed road realisation for the optimizers: ISO 8608 class %c, %d lines "
                   "on [%.6g, %.6g] cycle/m, phases from road.seed = %llu, shared by every "
                   "robust and deterministic evaluation; the Monte Carlo samples run on fresh "
                   "roads instead (monte_carlo_roads).%s",
                   j->road.road_class, j->road.psd.lines, j->road.psd.n_min, j->road.psd.n_max,
                   (unsigned long long)j->road.seed, unused);
    else
        rc |= conv(o, "road", json_string("synthesised"),
                   "One fixed road realisation per job: ISO 8608 class %c, %d lines on [%.6g, "
                   "%.6g] cycle/m, phases from road.seed = %llu, shared by every simulation "
                   "(optimizers, Taylor, Monte Carlo), as the paper's reported variation of a_w "
                   "requires.%s",
                   j->road.road_class, j->road.psd.lines, j->road.psd.n_min, j->road.psd.n_max,
                   (unsigned long long)j->road.seed, unused);
    /* Opt-in conventions: only for the jobs that use them (the paper's case
     * keeps its document). */
    if (!zdt && j->monte_carlo.roads == QC_ROADS_FRESH)
        rc |= conv(o, "monte_carlo_roads",
                   json_pack("{s:s,s:i}", "roads", "fresh", "pool", j->monte_carlo.road_pool),
                   "Each Monte Carlo sample runs on a fresh road: a pool of %d realisations of "
                   "the job's road spectrum (new phases; seeds from the job seed's fresh-road "
                   "stream, none equal to road.seed), never seen by the optimizers; samples go "
                   "in blocks of 16, block b on realisation b mod %d, the same for the three "
                   "designs (common random numbers). The failure probability then includes the "
                   "road's variation: it is the design's reliability on the next road, not on "
                   "the one it was optimised on.",
                   j->monte_carlo.road_pool, j->monte_carlo.road_pool);
    if (!zdt && j->verify.candidates > 0)
        rc |= conv(o, "verification",
                   json_pack("{s:i,s:I,s:i}", "candidates", j->verify.candidates, "samples",
                             (json_int_t)j->verify.samples, "rounds", j->verify.rounds),
                   "Design A is verified before it is chosen: the %d feasible front designs with "
                   "the best utility each get a %ld-sample Monte Carlo (its own Latin "
                   "hypercube%s), and A is the best-utility one whose Monte Carlo failure "
                   "probability is at most 1 - reliability = %.4g%s; if none is, A is the one "
                   "with the lowest (and the result warns). The validation then runs on "
                   "samples%s of its own.",
                   j->verify.candidates, j->verify.samples,
                   j->monte_carlo.roads == QC_ROADS_FRESH ? " and its own pool of fresh roads"
                                                          : ", on the job's road",
                   1.0 - j->reliability,
                   j->verify.rounds > 1 ? "; when none is, the next designs by utility are "
                                          "verified the same way, a round at a time, up to "
                                          "rounds rounds (100 designs at most)"
                                        : "",
                   j->monte_carlo.roads == QC_ROADS_FRESH ? " and fresh roads" : "");

    if (j->weighting == QC_WEIGHTING_FILTER && j->evaluation == QC_EVALUATION_SPECTRAL && !zdt)
        rc |= conv(o, "weighting", json_string("filter"),
                   "ISO 2631-1 Annex A Wk filter; the spectral evaluation uses its analogue "
                   "magnitude at each line frequency (see evaluation).");
    else if (j->weighting == QC_WEIGHTING_FILTER)
        rc |= conv(o, "weighting", json_string("filter"),
                   "ISO 2631-1 Annex A Wk filter, each section digitised by the bilinear "
                   "transform at fs = 1/dt = %.6g Hz without pre-warping, run from zero state; "
                   "a_w = RMS over all N + 1 samples.%s",
                   1.0 / j->model.dt, unused);
    else
        rc |= conv(o, "weighting", json_string("bands"),
                   "The paper's eq. 4 over the one-third-octave bands 0.5-80 Hz with the ISO "
                   "2631-1 Table 3 Wk factors, band RMS from the record's spectrum.%s",
                   unused);

    if (j->evaluation == QC_EVALUATION_SPECTRAL && !zdt) {
        double gap = 0, fgap = 0, awgap = 0;
        qc_spectral_wk_gap(j, &gap, &fgap, &awgap, NULL);
        char wk[400];
        if (j->weighting == QC_WEIGHTING_FILTER)
            snprintf(wk, sizeof wk,
                     "the analogue Annex A W_k (not the filter digitised at dt: on this road's "
                     "lines the two differ by at most %.3g %% (at %.3g Hz), which moves a_w of "
                     "the nominal design by %+.3g %%)",
                     100 * gap, fgap, 100 * awgap);
        else
            snprintf(wk, sizeof wk,
                     "the Table 3 factor of the line's one-third-octave band (0 outside "
                     "0.5-80 Hz), the spectral form of eq. 4");
        rc |= conv(o, "evaluation", json_string("spectral"),
                   "Stationary random-vibration response, line by line: (K - w^2 M + j w C) Z = "
                   "[kp1 + j w cp1, 0, 0] at w = 2 pi n_i v; a_w = sqrt(sum_i (A_i^2/2) |W(f_i)|^2 "
                   "|w^2 Z_c|^2) with %s. ws_max over T = %.6g s: sigma, up-crossing rate and "
                   "bandwidth delta of ws = Z_s - Z_1 from its spectral moments, each one-sided "
                   "largest excursion by Der Kiureghian's bandwidth-corrected Davenport peak "
                   "factor, taken as Gumbel and combined with the static offset of ws_reference; "
                   "E[ws_max] is the working space and its road-to-road std is added to the "
                   "parameters' spread in the reliability constraint. The stationary response "
                   "leaves out the start-up transient of the time-domain simulation (which "
                   "starts at rest), by design. The Monte Carlo draws each sample's ws_max from "
                   "that road-to-road distribution.",
                   wk, j->road.duration);
        /* Davenport's asymptotics need nu_e T >= e excursions: say so when
         * the road is shorter than that at the nominal design (issue 26). */
        double tf = 0;
        if (qc_spectral_floor_duration(j, j->nominal, &tf, NULL) == QC_OK &&
            j->road.duration < tf) {
            json_t *v = json_pack("{s:o, s:o}", "duration", json_real(j->road.duration),
                                  "floor_duration", json_real(tf));
            rc |= conv(o, "peak_floor", v,
                       "road.duration = %.6g s is below the %.4g s (e / nu_e at the nominal "
                       "design) that the peak-factor model resolves: ws_max counts max(nu_e T, "
                       "e) independent excursions, so the spectral ws_max (and its std) here are "
                       "those of a %.4g s road and do not change with a shorter one. Use "
                       "evaluation \"time\" for shorter roads.",
                       j->road.duration, tf, tf);
        }
    }

    if (j->uq.method == QC_UQ_TAYLOR || zdt) {
        rc |= conv(o, "taylor", json_string("first-order"),
                   "First-order Taylor moments: E[g] = g(mu), Var[g] = sum sigma_i^2 (dg/dx_i)^2, "
                   "derivatives by central differences with h_i = %.6g x |mu_i|: 1 + 2 x 7 = %d "
                   "simulations per robust evaluation.%s",
                   j->taylor_step, TAYLOR_SIMS, unused);
    } else {
        rc |= conv(o, "taylor", json_string("first-order"),
                   "Not used: this job's moments come from uq.method = \"%s\" (see uq); "
                   "taylor.step (= uq.step = %.6g) applies to the \"taylor\" method only.",
                   uq_names[j->uq.method], j->taylor_step);
        double lam = sqrt(QC_NX + j->uq.kappa);
        if (j->uq.method == QC_UQ_TAYLOR_SIGMA)
            rc |= conv(o, "uq", json_string("taylor_sigma"),
                       "Statistical linearisation: central differences over h_i = k sigma_i "
                       "(k = %.6g), E[g] = g(mu), Var[g] = sum_i ((g_i+ - g_i-) sigma_i / "
                       "(2 h_i))^2: the secant over the actual spread, insensitive to kinks "
                       "smaller than sigma. The same 1 + 2 x 7 = %d points as Taylor; the "
                       "second differences give the second-order means aw_mean_2nd, "
                       "ws_mean_2nd.",
                       j->uq.k, TAYLOR_SIMS);
        else
            rc |= conv(o, "uq", json_string("unscented"),
                       "Unscented transform with the 2n + 1 = %d symmetric sigma points mu and "
                       "mu +- lambda sigma_i e_i, lambda = sqrt(n + kappa) = %.6g (kappa = "
                       "%.6g). Mean with the weights W0 = kappa / (n + kappa), W_i = 1 / (2 (n "
                       "+ kappa)): E[g] = g(mu) + sum_i b_i / lambda^2, b_i = (g_i+ + g_i-) / 2 - "
                       "g(mu). Variance summed axis by axis, each axis' three points with the "
                       "1-D weights 1 - 1/lambda^2 and 1/(2 lambda^2): Var = sum_i [a_i^2 / "
                       "lambda^2 + b_i^2 (lambda^2 - 1) / lambda^4], a_i = (g_i+ - g_i-) / 2; "
                       "never negative, exact for a separable quadratic of normal inputs at "
                       "kappa = 3 - n.",
                       TAYLOR_SIMS, lam, j->uq.kappa);
    }

    double z = qc_normal_ppf(j->reliability);
    rc |= conv(o, "constraint",
               json_pack("{s:o,s:o}", "reliability", qcd_json_real(j->reliability), "z_R",
                         qcd_json_real(z)),
               "Normal approximation: a design is feasible when mu_ws + z_R sigma_ws <= ws_crit "
               "(%.6g m), z_R = Phi^-1(reliability) = %.6g; violation = max(0, mu_ws + z_R "
               "sigma_ws - ws_crit).%s",
               j->ws_crit, z, j->ncons ? QCD_CONS_NOTE : unused);

    if (zdt)
        rc |= conv(o, "budgets",
                   json_pack("{s:I,s:I}", "robust", (json_int_t)j->robust.budget, "deterministic",
                             (json_int_t)j->deterministic.budget),
                   "Budgets count benchmark evaluations (one per particle and iteration); only "
                   "the robust (MOQPSO) budget is used.");
    else
        rc |=
            conv(o, "budgets",
                 json_pack("{s:I,s:I}", "robust", (json_int_t)j->robust.budget, "deterministic",
                           (json_int_t)j->deterministic.budget),
                 "Budgets count model simulations (the paper's function calls); a robust "
                 "evaluation costs %d, so robust.budget = %ld allows %ld robust evaluations.%s",
                 TAYLOR_SIMS * (j->evaluation == QC_EVALUATION_SPECTRAL ? 1 : j->road.realisations),
                 j->robust.budget,
                 j->robust.budget /
                     (TAYLOR_SIMS *
                      (j->evaluation == QC_EVALUATION_SPECTRAL ? 1 : j->road.realisations)),
                 j->evaluation == QC_EVALUATION_SPECTRAL
                     ? " A spectral evaluation of one point counts as one simulation."
                 : j->road.realisations > 1 ? " Each point is simulated on every road: 15 x K."
                                            : "");

    double phi = j->deterministic.c1 + j->deterministic.c2;
    double chi = phi > 4 ? 2.0 / fabs(2.0 - phi - sqrt(phi * phi - 4.0 * phi)) : 1.0;
    rc |=
        conv(o, "pso", json_pack("{s:o,s:o}", "phi", qcd_json_real(phi), "chi", qcd_json_real(chi)),
             "Clerc-Kennedy constriction: v <- chi (w v + c1 r1 (pbest - x) + c2 r2 (gbest - "
             "x)), chi = 2 / |2 - phi - sqrt(phi^2 - 4 phi)| for phi = c1 + c2 > 4 (1 "
             "otherwise); here chi = %.6g. Without it the paper's coefficients diverge.%s",
             chi, unused);

    if (j->robust.algorithm == QC_ALG_NSGA2)
        rc |= conv(o, "optimizer_reading", json_string("ours"),
                   "robust.algorithm = nsga2: NSGA-II (Deb et al. 2002) with Deb's constrained "
                   "tournament, SBX (eta 20, p 0.9) and polynomial mutation (eta 20, p 1/n for n "
                   "variables), "
                   "population robust.particles; the front is the non-dominated part of the final "
                   "population. The MOQPSO settings (beta_min .. archive) are not used.");
    else
        rc |= conv(o, "optimizer_reading", json_string("ours"),
                   "The MOQPSO guide rules (guide_perc, guide_prox, extreme_guide, mutation, "
                   "cluster_tol, archive) are our reading of the paper's parameter names: the "
                   "original MOQPSO rules are not public.%s",
                   j->robust.algorithm == QC_ALG_MOQPSO2
                       ? " robust.algorithm = moqpso2: the improved MOQPSO variant (core/moqpso.c)."
                       : "");
    rc |= conv(o, "utility", json_string(j->utility_normalise ? "front" : "none"),
               j->utility_normalise
                   ? "Design A = argmin(w1 f1n + w2 f2n) over the feasible front, each objective "
                     "first scaled to [0, 1] over the front."
                   : "Design A = argmin(w1 f1 + w2 f2) over the feasible front on the raw "
                     "objectives (f1 = mean a_w, f2 = Var a_w): the paper's UF as printed. "
                     "Since Var a_w is ~1e-4 of mean a_w, A is the front's lowest-mean "
                     "feasible design, on the reliability constraint, which reproduces the "
                     "paper's Pf(A) ~ 10 %%; \"front\" scales the objectives first.");

    if (rc) {
        json_decref(o);
        return NULL;
    }
    return o;
}
