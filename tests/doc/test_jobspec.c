/*
 * test_jobspec.c - the job document parser/renderer (server/doc/jobspec.c).
 *
 * What is checked:
 *   - {} gives exactly qc_job_defaults (field by field);
 *   - every error class with its exact JSON pointer: wrong type, out of range,
 *     unknown field at several depths, inverted bounds, time steps, budgets and
 *     samples over their limits, cross-field rules, 1e400 and 2^64, duplicate
 *     keys, malformed and truncated JSON, a non-object document, lines and
 *     profile together, a short profile, dimensions on the suspension; several
 *     errors at once; the error cap;
 *   - round trip: to_json -> parse -> the same job and the same bytes;
 *   - the golden fixtures under tests/fixtures/jobs/;
 *   - the opt-in fields (monte_carlo.roads, road_pool, robust.verify): parsed,
 *     rendered only away from their defaults (so {} renders as before), and
 *     their rules (fresh roads need a spectrum, the pool's memory limit, the
 *     design-variable std against the design's range);
 *   - schema/job.schema.json: its defaults equal qc_jobspec_to_json({}), its
 *     properties are exactly the rendered keys (opt-in properties, marked
 *     "$comment": "opt-in ...", may be absent), every property is described,
 *     and for every scalar field the schema and the parser agree on values at
 *     and just past each bound (with a short, explained list of fields where
 *     a rule between fields makes the parser stricter than JSON Schema can be).
 */
#include "constraints.h"
#include "jobspec.h"
#include "jsonw.h"
#include "result.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "minischema.h"
#include "qctest.h"

#ifndef QCAR_SOURCE_DIR
#define QCAR_SOURCE_DIR "."
#endif

/* ------------------------------------------------------------------------ */
/* Helpers                                                                   */

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    for (;;) {
        if (n + 4096 > cap) {
            cap *= 2;
            buf = realloc(buf, cap);
        }
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0)
            break;
    }
    fclose(f);
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* Field-by-field comparison of two jobs; one check per field. */
static int job_eq(const qc_job *a, const qc_job *b, const char *label)
{
    int bad = 0;
#define EQ(f)                                                                                      \
    do {                                                                                           \
        int ok_ = a->f == b->f;                                                                    \
        bad += !ok_;                                                                               \
        if (!ok_)                                                                                  \
            check(0, "%s: field %s differs", label, #f);                                           \
    } while (0)
    bad += strcmp(a->name, b->name) != 0;
    EQ(problem);
    EQ(dimensions);
    for (int i = 0; i < QC_NDESIGN; i++) {
        EQ(bounds_lo[i]);
        EQ(bounds_hi[i]);
        EQ(design_std[i]);
        EQ(nominal[i]);
    }
    EQ(cv);
    EQ(ws_crit);
    EQ(reliability);
    EQ(ws_reference);
    EQ(weighting);
    EQ(seed);
    EQ(road.duration);
    EQ(road.seed);
    EQ(road.amplitude);
    EQ(road.road_class);
    EQ(road.speed);
    EQ(road.psd.gd_n0);
    EQ(road.psd.gd_n0_set);
    EQ(road.psd.n0);
    EQ(road.psd.w1);
    EQ(road.psd.w2);
    EQ(road.psd.n_min);
    EQ(road.psd.n_max);
    EQ(road.psd.lines);
    EQ(road.nlines);
    bad += (a->road.lines == NULL) != (b->road.lines == NULL);
    for (size_t i = 0; a->road.lines && b->road.lines && i < a->road.nlines; i++) {
        EQ(road.lines[i].n);
        EQ(road.lines[i].amplitude);
        EQ(road.lines[i].phase);
    }
    EQ(road.profile.dx);
    EQ(road.profile.n);
    bad += (a->road.profile.z == NULL) != (b->road.profile.z == NULL);
    for (size_t i = 0; a->road.profile.z && b->road.profile.z && i < a->road.profile.n; i++)
        EQ(road.profile.z[i]);
    EQ(model.dt);
    EQ(model.m1);
    EQ(model.cp1);
    EQ(model.g);
    EQ(ms.mean);
    EQ(ms.std);
    EQ(mc.mean);
    EQ(mc.std);
    EQ(kp1.mean);
    EQ(kp1.std);
    EQ(taylor_step);
    EQ(robust.particles);
    EQ(robust.budget);
    EQ(robust.beta_min);
    EQ(robust.beta_max);
    EQ(robust.guide_perc);
    EQ(robust.guide_prox);
    EQ(robust.extreme_guide);
    EQ(robust.mutation);
    EQ(robust.cluster_tol);
    EQ(robust.archive);
    EQ(deterministic.particles);
    EQ(deterministic.budget);
    EQ(deterministic.inertia);
    EQ(deterministic.c1);
    EQ(deterministic.c2);
    EQ(deterministic.turbulence);
    EQ(deterministic.turbulence_decay);
    EQ(deterministic.tol);
    EQ(deterministic.tol_window);
    EQ(deterministic.stall);
    EQ(monte_carlo.samples);
    EQ(monte_carlo.sampling);
    EQ(monte_carlo.bins);
    EQ(monte_carlo.roads);
    EQ(monte_carlo.road_pool);
    EQ(verify.candidates);
    EQ(verify.samples);
    EQ(utility_weights[0]);
    EQ(utility_weights[1]);
    EQ(ncons);
    for (int c_ = 0; c_ < a->ncons && c_ < QC_MAX_CONSTRAINTS; c_++) {
        EQ(cons[c_].output);
        EQ(cons[c_].max);
        EQ(cons[c_].reliability);
    }
#undef EQ
    check(bad == 0, "%s: jobs equal (%d fields differ)", label, bad);
    return bad == 0;
}

static int parse(const char *doc, qc_job *job, qc_spec_errors *errs)
{
    return qc_jobspec_parse(doc, strlen(doc), job, errs);
}

static void print_errors(const qc_spec_errors *e)
{
    for (size_t i = 0; i < e->n; i++)
        printf("      got [%s] %s\n", e->e[i].path, e->e[i].message);
}

/* Expectations are "path" or "path<TAB>message substring", one per error.
 * The errors must match them one to one (any order). */
static int errors_match(const qc_spec_errors *e, const char *const *exp, size_t nexp)
{
    if (e->n != nexp || e->dropped)
        return 0;
    int used[QC_JOBSPEC_MAX_ERRORS] = {0};
    for (size_t k = 0; k < nexp; k++) {
        const char *tab = strchr(exp[k], '\t');
        size_t plen = tab ? (size_t)(tab - exp[k]) : strlen(exp[k]);
        int found = 0;
        for (size_t i = 0; i < e->n && !found; i++) {
            if (used[i] || strlen(e->e[i].path) != plen || strncmp(e->e[i].path, exp[k], plen))
                continue;
            if (tab && !strstr(e->e[i].message, tab + 1))
                continue;
            used[i] = found = 1;
        }
        if (!found)
            return 0;
    }
    return 1;
}

/* The document must be rejected with exactly these errors. */
static void expect_errors(const char *label, const char *doc, const char *const *exp, size_t nexp)
{
    qc_job j;
    qc_spec_errors e;
    int rc = parse(doc, &j, &e);
    int ok = rc == -1 && errors_match(&e, exp, nexp);
    check(ok, "%s: rejected with the expected %zu error(s)", label, nexp);
    if (!ok) {
        printf("      doc: %.300s\n", doc);
        for (size_t k = 0; k < nexp; k++)
            printf("      want [%s]\n", exp[k]);
        print_errors(&e);
    }
    check(j.road.lines == NULL && j.road.profile.z == NULL, "%s: failed parse owns nothing", label);
}

#define EXPECT(label, doc, ...)                                                                    \
    do {                                                                                           \
        const char *const exp_[] = {__VA_ARGS__};                                                  \
        expect_errors(label, doc, exp_, sizeof exp_ / sizeof exp_[0]);                             \
    } while (0)

static void expect_ok(const char *label, const char *doc, qc_job *out)
{
    qc_job j;
    qc_spec_errors e;
    int rc = parse(doc, &j, &e);
    check(rc == 0 && e.n == 0, "%s: accepted", label);
    if (rc != 0) {
        printf("      doc: %.300s\n", doc);
        print_errors(&e);
    }
    if (out)
        *out = j;
    else
        qc_job_clear(&j);
}

static char *dump(const qc_job *j)
{
    json_t *v = qc_jobspec_to_json(j);
    char *s = qcd_json_dump(v);
    json_decref(v);
    return s;
}

/* to_json -> text -> parse gives the same job, and rendering it again gives
 * the same bytes. */
static void round_trip(const char *label, const qc_job *j)
{
    char *s1 = dump(j);
    check(s1 != NULL, "%s: rendered", label);
    if (!s1)
        return;
    qc_job k;
    qc_spec_errors e;
    int rc = parse(s1, &k, &e);
    check(rc == 0, "%s: normalised document parses back", label);
    if (rc) {
        print_errors(&e);
        free(s1);
        return;
    }
    job_eq(j, &k, label);
    char *s2 = dump(&k);
    check(s2 && strcmp(s1, s2) == 0, "%s: same bytes after the round trip", label);
    free(s1);
    free(s2);
    qc_job_clear(&k);
}

/* ------------------------------------------------------------------------ */
/* Defaults                                                                  */

static void test_defaults(void)
{
    qc_job d, j;
    qc_job_defaults(&d);
    expect_ok("{}", "{}", &j);
    job_eq(&d, &j, "{} = qc_job_defaults");
    check(j.road.psd.gd_n0_set == 0, "{}: gd_n0 not set");
    check(j.road.lines == NULL && j.road.profile.z == NULL, "{}: no explicit road");
    qc_job_clear(&j);

    expect_ok("whitespace around {}", " \n\t{ }\r\n", &j);
    job_eq(&d, &j, "whitespace {} = defaults");

    /* Parsing without an error struct is allowed. */
    check(qc_jobspec_parse("{}", 2, &j, NULL) == 0, "parse with errs = NULL");
    check(qc_jobspec_parse("{", 1, &j, NULL) == -1, "failing parse with errs = NULL");

    /* The rendered defaults. */
    json_t *v = qc_jobspec_to_json(&d);
    check(v != NULL, "defaults render");
    const char *order[] = {"name",
                           "problem",
                           "dimensions",
                           "bounds",
                           "nominal",
                           "cv",
                           "road_class",
                           "speed",
                           "ws_crit",
                           "reliability",
                           "ws_reference",
                           "weighting",
                           "seed",
                           "road",
                           "model",
                           "uncertain",
                           "taylor",
                           "robust",
                           "deterministic",
                           "monte_carlo",
                           "utility_weights",
                           "utility_normalisation",
                           "conventions"};
    size_t i = 0;
    int order_ok = json_object_size(v) == sizeof order / sizeof order[0];
    for (void *it = json_object_iter(v); it && order_ok; it = json_object_iter_next(v, it), i++)
        order_ok = strcmp(json_object_iter_key(it), order[i]) == 0;
    check(order_ok, "top-level keys in the documented order");
    check(json_is_null(json_object_get(v, "dimensions")), "suspension: dimensions is null");
    json_t *road = json_object_get(v, "road");
    check(json_is_null(json_object_get(road, "lines")) &&
              json_is_null(json_object_get(road, "profile")),
          "lines and profile render as null");
    check_rel(json_real_value(json_object_get(json_object_get(road, "psd"), "gd_n0")), 256e-6,
              1e-15, "gd_n0 renders the class C value");
    check(json_is_real(json_object_get(v, "speed")) && json_is_integer(json_object_get(v, "seed")),
          "reals render as reals, integers as integers");
    json_t *conv = json_object_get(v, "conventions");
    const char *ckeys[] = {"amplitude",         "ws_reference", "ks1_bounds", "design_std", "road",
                           "weighting",         "taylor",       "constraint", "budgets",    "pso",
                           "optimizer_reading", "utility"};
    int conv_ok = json_object_size(conv) == sizeof ckeys / sizeof ckeys[0];
    i = 0;
    for (void *it = json_object_iter(conv); it && conv_ok; it = json_object_iter_next(conv, it)) {
        json_t *c = json_object_iter_value(it);
        conv_ok = strcmp(json_object_iter_key(it), ckeys[i++]) == 0 && json_object_size(c) == 2 &&
                  json_object_get(c, "value") &&
                  json_string_length(json_object_get(c, "note")) > 20;
    }
    check(conv_ok, "conventions: the 12 keys in order, each {value, note}");
    json_t *zr =
        json_object_get(json_object_get(json_object_get(conv, "constraint"), "value"), "z_R");
    check_rel(json_real_value(zr), 1.2815515655446004, 1e-13, "conventions: z_R for 0.90");
    json_t *chi = json_object_get(json_object_get(json_object_get(conv, "pso"), "value"), "chi");
    check_rel(json_real_value(chi), 0.868225531212, 1e-9, "conventions: Clerc chi for 4.02");
    json_t *ks1 = json_object_get(json_object_get(conv, "ks1_bounds"), "value");
    check(json_real_value(json_array_get(ks1, 0)) == 10000 &&
              json_real_value(json_array_get(ks1, 1)) == 40000,
          "conventions: ks1 bounds in force");
    check(strcmp(json_string_value(json_object_get(json_object_get(conv, "amplitude"), "value")),
                 "paper") == 0,
          "conventions: amplitude paper");
    json_decref(v);

    /* Rendering is deterministic. */
    char *a = dump(&d), *b = dump(&d);
    check(a && b && strcmp(a, b) == 0, "defaults render to the same bytes twice");
    check(a && a[strlen(a) - 1] == '\n' && strchr(a, '\n') == a + strlen(a) - 1,
          "dump is one line ending with a newline");
    free(a);
    free(b);
}

/* ------------------------------------------------------------------------ */
/* Error classes                                                             */

static void test_types(void)
{
    EXPECT("number as string", "{\"cv\": \"0.04\"}", "/cv\tmust be a number");
    EXPECT("bool as number", "{\"speed\": true}", "/speed\tmust be a number");
    EXPECT("null as number", "{\"model\": {\"dt\": null}}", "/model/dt\tmust be a number");
    EXPECT("name as number", "{\"name\": 5}", "/name\tmust be a string");
    EXPECT("problem as number", "{\"problem\": 1}", "/problem\tmust be one of");
    EXPECT("real for an integer", "{\"robust\": {\"particles\": 40.0}}",
           "/robust/particles\tmust be an integer");
    EXPECT("fraction for an integer", "{\"seed\": 1.5}", "/seed\tmust be an integer");
    EXPECT("exponent for an integer", "{\"monte_carlo\": {\"samples\": 1e3}}",
           "/monte_carlo/samples\tmust be an integer");
    EXPECT("string for an integer", "{\"road\": {\"seed\": \"1\"}}",
           "/road/seed\tmust be an integer");
    EXPECT("object expected", "{\"road\": []}", "/road\tmust be an object");
    EXPECT("object expected deeper", "{\"road\": {\"psd\": 3}}", "/road/psd\tmust be an object");
    EXPECT("bounds not an object", "{\"bounds\": [1, 2]}", "/bounds\tmust be an object");
    EXPECT("pair not an array", "{\"bounds\": {\"css\": 1000}}", "/bounds/css\tarray of 2");
    EXPECT("pair of 3", "{\"bounds\": {\"css\": [1, 2, 3]}}", "/bounds/css\tarray of 2");
    EXPECT("pair element type", "{\"bounds\": {\"kss\": [\"a\", 60000]}}",
           "/bounds/kss/0\tmust be a number");
    EXPECT("weights of 1", "{\"utility_weights\": [1]}", "/utility_weights\tarray of 2");
    EXPECT("lines not an array", "{\"road\": {\"lines\": {}}}", "/road/lines\tmust be null or");
    EXPECT("line not an object", "{\"road\": {\"lines\": [3]}}",
           "/road/lines/0\tmust be an object");
    EXPECT("profile not an object", "{\"road\": {\"profile\": [1, 2]}}",
           "/road/profile\tmust be an object");
    EXPECT("profile z element", "{\"road\": {\"profile\": {\"dx\": 1, \"z\": [0, \"x\"]}}}",
           "/road/profile/z/1\tmust be a number");
    EXPECT("enum wrong case", "{\"road_class\": \"c\"}", "/road_class\tmust be one of \"A\"");
    EXPECT("enum unknown", "{\"ws_reference\": \"static\"}",
           "/ws_reference\tmust be one of \"unloaded\", \"equilibrium\"");
    EXPECT("weighting", "{\"weighting\": \"iso\"}", "/weighting\tmust be one of");
    EXPECT("sampling", "{\"monte_carlo\": {\"sampling\": \"sobol\"}}",
           "/monte_carlo/sampling\tmust be one of \"lhs\", \"random\"");
    EXPECT("amplitude", "{\"road\": {\"amplitude\": \"ISO\"}}", "/road/amplitude\tmust be one of");
    EXPECT("robust algorithm", "{\"robust\": {\"algorithm\": \"nsga3\"}}",
           "/robust/algorithm\tmust be one of \"moqpso\", \"moqpso2\", \"nsga2\"");
    EXPECT("robust algorithm type", "{\"robust\": {\"algorithm\": 2}}",
           "/robust/algorithm\tmust be one of");
    EXPECT("only pso", "{\"deterministic\": {\"algorithm\": \"de\"}}",
           "/deterministic/algorithm\tmust be \"pso\"");
    EXPECT("zdt5 is not offered", "{\"problem\": \"zdt5\"}", "/problem");
    EXPECT("conventions not an object", "{\"conventions\": 1}", "/conventions\tmust be an object");
}

static void test_ranges(void)
{
    EXPECT("speed 0", "{\"speed\": 0}", "/speed\tmust be > 0 and <= 100 (m/s)");
    EXPECT("speed over", "{\"speed\": 100.0001}", "/speed\tmust be > 0 and <= 100 (m/s)");
    EXPECT("cv", "{\"cv\": 0.6}", "/cv\tmust be >= 0 and <= 0.2");
    EXPECT("cv negative", "{\"cv\": -0.01}", "/cv");
    EXPECT("reliability", "{\"reliability\": 0.4}", "/reliability\tmust be >= 0.5 and <= 0.999999");
    EXPECT("reliability 1", "{\"reliability\": 1}", "/reliability");
    EXPECT("ws_crit", "{\"ws_crit\": 2.5}", "/ws_crit\t(m)");
    EXPECT("dt", "{\"model\": {\"dt\": 0.02}}", "/model/dt\tmust be >= 1e-05 and <= 0.01 (s)");
    EXPECT("m1 0", "{\"model\": {\"m1\": 0}}", "/model/m1\tmust be > 0");
    EXPECT("g", "{\"model\": {\"g\": -9.81}}", "/model/g");
    EXPECT("duration", "{\"road\": {\"duration\": 601}}", "/road/duration\t<= 600 (s)");
    EXPECT("gd_n0", "{\"road\": {\"psd\": {\"gd_n0\": 0}}}", "/road/psd/gd_n0\tmust be > 0");
    EXPECT("w1", "{\"road\": {\"psd\": {\"w1\": 6}}}", "/road/psd/w1\t<= 5");
    EXPECT("psd lines", "{\"road\": {\"psd\": {\"lines\": 20001}}}",
           "/road/psd/lines\tmust be >= 1 and <= 20000");
    EXPECT("seed negative", "{\"seed\": -1}", "/seed\tmust be >= 0 and <= 9007199254740991");
    EXPECT("seed 2^53", "{\"road\": {\"seed\": 9007199254740992}}", "/road/seed");
    EXPECT("particles 1", "{\"robust\": {\"particles\": 1}}",
           "/robust/particles\t>= 2 and <= 1000");
    EXPECT("particles over", "{\"deterministic\": {\"particles\": 1001}}",
           "/deterministic/particles");
    EXPECT("budget 0", "{\"robust\": {\"budget\": 0}}", "/robust/budget\tmust be >= 1");
    EXPECT("budget over the limit", "{\"robust\": {\"budget\": 20000001}}",
           "/robust/budget\t<= 20000000");
    EXPECT("deterministic budget over", "{\"deterministic\": {\"budget\": 30000000}}",
           "/deterministic/budget\t<= 20000000");
    EXPECT("samples 1", "{\"monte_carlo\": {\"samples\": 1}}", "/monte_carlo/samples\t>= 2");
    EXPECT("samples over the limit", "{\"monte_carlo\": {\"samples\": 1000001}}",
           "/monte_carlo/samples\t<= 1000000");
    EXPECT("bins 0", "{\"monte_carlo\": {\"bins\": 0}}", "/monte_carlo/bins");
    EXPECT("archive over", "{\"robust\": {\"archive\": 1001}}", "/robust/archive");
    EXPECT("tol 1", "{\"deterministic\": {\"tol\": 1}}",
           "/deterministic/tol\tmust be >= 0 and < 1");
    EXPECT("decay 0", "{\"deterministic\": {\"turbulence_decay\": 0}}",
           "/deterministic/turbulence_decay\tmust be > 0 and <= 1");
    EXPECT("beta 0", "{\"robust\": {\"beta_min\": 0}}", "/robust/beta_min\tmust be > 0");
    EXPECT("cluster_tol", "{\"robust\": {\"cluster_tol\": 0.6}}", "/robust/cluster_tol");
    EXPECT("taylor step", "{\"taylor\": {\"step\": 0.2}}", "/taylor/step\tmust be > 0 and <= 0.1");
    EXPECT("bounds element range", "{\"bounds\": {\"cs1\": [0.5, 2000]}}",
           "/bounds/cs1/0\tmust be >= 1 and <= 1000000 (N s/m)");
    EXPECT("bounds stiffness range", "{\"bounds\": {\"ks1\": [10000, 2e8]}}",
           "/bounds/ks1/1\t(N/m)");
    EXPECT("nominal range", "{\"nominal\": {\"kss\": 5}}", "/nominal/kss\tmust be >= 10");
    EXPECT("mean 0", "{\"uncertain\": {\"mc\": {\"mean\": 0, \"std\": 0}}}",
           "/uncertain/mc/mean\tmust be > 0");
    EXPECT("std negative", "{\"uncertain\": {\"kp1\": {\"std\": -1}}}", "/uncertain/kp1/std");
    EXPECT("design std over", "{\"uncertain\": {\"ks1\": {\"std\": 2e7}}}",
           "/uncertain/ks1/std\tmust be >= 0 and <= 10000000");
    EXPECT("weights range", "{\"utility_weights\": [-1, 1]}", "/utility_weights/0");
    EXPECT("weights zero", "{\"utility_weights\": [0, 0.0]}",
           "/utility_weights\tmust not both be 0");
    EXPECT("line n 0", "{\"road\": {\"lines\": [{\"n\": 0, \"amplitude\": 0.01, \"phase\": 0}]}}",
           "/road/lines/0/n\tmust be > 0");
    EXPECT("line amplitude",
           "{\"road\": {\"lines\": [{\"n\": 1, \"amplitude\": -1, \"phase\": 0}]}}",
           "/road/lines/0/amplitude\tmust be >= 0");
    EXPECT("line missing phase", "{\"road\": {\"lines\": [{\"n\": 1, \"amplitude\": 0}]}}",
           "/road/lines/0/phase\trequired");
    EXPECT("lines empty", "{\"road\": {\"lines\": []}}", "/road/lines\t1 to 20000");
    EXPECT("profile dx 0", "{\"road\": {\"profile\": {\"dx\": 0, \"z\": [0, 0]}}}",
           "/road/profile/dx\tmust be > 0");
    EXPECT("profile missing z", "{\"road\": {\"profile\": {\"dx\": 1}}}",
           "/road/profile/z\trequired");
    EXPECT("profile of 1 point", "{\"road\": {\"profile\": {\"dx\": 1, \"z\": [0]}}}",
           "/road/profile/z\t2 to 200000");
    EXPECT("dimensions 1", "{\"problem\": \"zdt1\", \"dimensions\": 1}", "/dimensions\t>= 2");
    EXPECT("dimensions 101", "{\"problem\": \"zdt2\", \"dimensions\": 101}", "/dimensions\t<= 100");

    /* name: bytes, not characters. */
    char doc[1024];
    char name[300];
    memset(name, 'a', 200);
    name[200] = 0;
    snprintf(doc, sizeof doc, "{\"name\": \"%s\"}", name);
    qc_job j;
    expect_ok("name of 200 bytes", doc, &j);
    check(strlen(j.name) == 200, "name of 200 bytes kept");
    snprintf(doc, sizeof doc, "{\"name\": \"%sa\"}", name);
    EXPECT("name of 201 bytes", doc, "/name\tat most 200 bytes");
    name[0] = 0;
    for (int i = 0; i < 100; i++)
        strcat(name, "\xc3\xa9"); /* 100 x e-acute = 200 bytes */
    snprintf(doc, sizeof doc, "{\"name\": \"%s\"}", name);
    expect_ok("name of 100 two-byte characters", doc, &j);
    snprintf(doc, sizeof doc, "{\"name\": \"%s\\u00e9\"}", name);
    EXPECT("name of 101 two-byte characters", doc, "/name\tat most 200 bytes");
}

static void test_unknown_fields(void)
{
    EXPECT("top level", "{\"sped\": 20}", "/sped\tunknown field");
    EXPECT("road", "{\"road\": {\"speed\": 20}}", "/road/speed\tunknown field");
    EXPECT("psd", "{\"road\": {\"psd\": {\"n_mid\": 1}}}", "/road/psd/n_mid\tunknown field");
    EXPECT("line",
           "{\"road\": {\"lines\": [{\"n\": 1, \"amplitude\": 0, \"phase\": 0, \"x\": 1}]}}",
           "/road/lines/0/x\tunknown field");
    EXPECT("profile", "{\"road\": {\"profile\": {\"dx\": 1, \"z\": [0, 0], \"unit\": \"m\"}}}",
           "/road/profile/unit\tunknown field");
    EXPECT("uncertain", "{\"uncertain\": {\"ms\": {\"variance\": 1}}}",
           "/uncertain/ms/variance\tunknown field");
    EXPECT("design std", "{\"uncertain\": {\"css\": {\"mean\": 1}}}",
           "/uncertain/css/mean\tunknown field");
    EXPECT("uncertain m1", "{\"uncertain\": {\"m1\": {}}}", "/uncertain/m1\tunknown field");
    EXPECT("bounds", "{\"bounds\": {\"xss\": [1, 2]}}", "/bounds/xss\tunknown field");
    EXPECT("nominal", "{\"nominal\": {\"ks2\": 1}}", "/nominal/ks2\tunknown field");
    EXPECT("robust", "{\"robust\": {\"iterations\": 1}}", "/robust/iterations\tunknown field");
    EXPECT("model", "{\"model\": {\"ms\": 730}}", "/model/ms\tunknown field");
    EXPECT("escaped pointer", "{\"a/b~c\": 1}", "/a~1b~0c\tunknown field");
    EXPECT("empty key", "{\"\": 1}", "/\tunknown field");

    /* A long unknown key: the pointer is cut on a character boundary. */
    char doc[1024] = "{\"";
    for (int i = 0; i < 150; i++)
        strcat(doc, "\xc3\xa9");
    strcat(doc, "\": 1}");
    qc_job j;
    qc_spec_errors e;
    check(parse(doc, &j, &e) == -1 && e.n == 1, "long unknown key rejected");
    json_t *s = json_string(e.e[0].path);
    check(s != NULL && strlen(e.e[0].path) < sizeof e.e[0].path && e.e[0].path[0] == '/',
          "long key: pointer is valid UTF-8 and fits (%zu bytes)", strlen(e.e[0].path));
    json_decref(s);
}

/* The evaluation modes and uq methods (issues 11 and 12). */
/* Issue 26: a spectral road shorter than the peak-factor model resolves
 * (e / nu_e at the nominal design) is said in the conventions; a longer one,
 * or the time domain, says nothing. */
static void test_peak_floor(void)
{
    static const char *const docs[] = {
        "{\"evaluation\": \"spectral\", \"road\": {\"duration\": 0.5}}",
        "{\"evaluation\": \"spectral\"}",
        "{\"road\": {\"duration\": 0.5}}",
    };
    for (int k = 0; k < 3; k++) {
        qc_job j;
        expect_ok("peak floor", docs[k], &j);
        json_t *v = qc_jobspec_conventions(&j);
        json_t *pf = json_object_get(v, "peak_floor");
        if (k == 0) {
            double tf =
                json_real_value(json_object_get(json_object_get(pf, "value"), "floor_duration"));
            check(pf && tf > 0.5 && tf < 5, "spectral, 0.5 s: the floor is said (%g s)", tf);
        } else {
            check(pf == NULL, "%s: no peak_floor", docs[k]);
        }
        json_decref(v);
        qc_job_clear(&j);
    }
}

static void test_evaluation_rules(void)
{
    EXPECT("realisations with spectral",
           "{\"evaluation\": \"spectral\", \"road\": {\"realisations\": 2}}",
           "/road/realisations\tmust be 1 with evaluation \"spectral\"");
    EXPECT("realisations with lines",
           "{\"road\": {\"realisations\": 2, \"lines\": [{\"n\": 0.1, \"amplitude\": 0.01, "
           "\"phase\": 0}]}}",
           "/road/realisations\tmust be 1 with road.lines or road.profile");
    EXPECT("spectral with a profile",
           "{\"evaluation\": \"spectral\", \"speed\": 1, \"road\": {\"duration\": 1, "
           "\"profile\": {\"dx\": 0.5, \"z\": [0, 0, 0]}}}",
           "/evaluation\t\"spectral\" needs the road's spectral lines");
    EXPECT("realisations in memory", "{\"road\": {\"realisations\": 64, \"duration\": 100}}",
           "/road/realisations\t6.4e+06 road samples exceed the cap of 4e+06");
    EXPECT("realisations in synthesis",
           "{\"road\": {\"realisations\": 39, \"duration\": 100, \"psd\": {\"lines\": 6000}}}",
           "/road/realisations\tline-steps of road synthesis exceed the cap of 2e+10");
    EXPECT("robust budget x realisations",
           "{\"road\": {\"realisations\": 16}, \"robust\": "
           "{\"budget\": 19199}}",
           "/robust/budget\tmust be >= 19200: 2 swarm evaluations of 40 particles x 15 "
           "simulations x 16 road realisations");
    EXPECT("deterministic budget x realisations",
           "{\"road\": {\"realisations\": 16}, \"deterministic\": {\"budget\": 3199}}",
           "/deterministic/budget\tmust be >= 3200: 2 swarm evaluations of 100 particles x 16 "
           "road realisations");
    EXPECT("uq.step against taylor.step",
           "{\"taylor\": {\"step\": 0.002}, \"uq\": {\"step\": 0.003}}",
           "/uq/step\tmust equal taylor.step (0.002)");
    EXPECT("bad method", "{\"uq\": {\"method\": \"sobol\"}}",
           "/uq/method\tmust be one of \"taylor\", \"taylor_sigma\", \"unscented\"");
    EXPECT("k range", "{\"uq\": {\"k\": 0}}", "/uq/k\tmust be > 0 and <= 4");
    EXPECT("kappa range", "{\"uq\": {\"kappa\": -6.5}}", "/uq/kappa\tmust be >= -6 and <= 100");
    /* Issue 26: the points of the uq method stay in the physical range, as
     * the Monte Carlo's samples do; the message gives the largest kappa,
     * true at its edge (expect_ok below). */
    EXPECT("unscented points past the physical range (cv)",
           "{\"cv\": 0.2, \"uq\": {\"method\": \"unscented\", \"kappa\": 100}}",
           "/uq/kappa\tmust be <= 17.9001 here: the points lie 10.34408043 sigma");
    EXPECT("unscented points past the physical range (an absolute std)",
           "{\"uncertain\": {\"ms\": {\"std\": 146}}, \"uq\": {\"method\": \"unscented\", "
           "\"kappa\": 18}}",
           "/uq/kappa\tmust be <= 17.9001 here: the points lie 5 sigma from the mean and ms");
    EXPECT("boolean output", "{\"outputs\": {\"response\": 1}}",
           "/outputs/response\tmust be true or false");
    EXPECT("unknown output", "{\"outputs\": {\"plots\": true}}", "/outputs/plots\tunknown field");
    EXPECT("realisations range", "{\"road\": {\"realisations\": 65}}",
           "/road/realisations\tmust be >= 1 and <= 64");
    qc_job j;
    expect_ok("uq.step alone is taylor.step", "{\"uq\": {\"step\": 0.004}}", &j);
    check(j.taylor_step == 0.004, "uq.step sets taylor.step (%g)", j.taylor_step);
    qc_job_clear(&j);
    expect_ok("unscented at the edge of the physical range",
              "{\"cv\": 0.2, \"uq\": {\"method\": \"unscented\", \"kappa\": 17.9001}}", &j);
    qc_job_clear(&j);
    expect_ok("taylor_sigma at its largest k and deviation",
              "{\"cv\": 0.2, \"uq\": {\"method\": \"taylor_sigma\", \"k\": 4}}", &j);
    qc_job_clear(&j);
    expect_ok("both names, one value", "{\"taylor\": {\"step\": 0.002}, \"uq\": {\"step\": 0.002}}",
              &j);
    qc_job_clear(&j);
    expect_ok("the whole set",
              "{\"evaluation\": \"spectral\", \"uq\": {\"method\": "
              "\"taylor_sigma\", \"k\": 1.5}, \"outputs\": {\"response\": true, "
              "\"second_order\": true}}",
              &j);
    check(j.evaluation == QC_EVALUATION_SPECTRAL && j.uq.method == QC_UQ_TAYLOR_SIGMA &&
              j.uq.k == 1.5 && j.outputs.response && j.outputs.second_order,
          "every new field lands in the job");
    round_trip("spectral, taylor_sigma, outputs", &j);
    qc_job_clear(&j);
    expect_ok("16 roads", "{\"road\": {\"realisations\": 16}}", &j);
    check(j.road.realisations == 16, "realisations lands in the job");
    round_trip("16 roads", &j);
    qc_job_clear(&j);
}

static void test_cross_rules(void)
{
    EXPECT("inverted bounds", "{\"bounds\": {\"ks1\": [40000, 10000]}}",
           "/bounds/ks1\tlower bound must be < upper bound");
    EXPECT("equal bounds", "{\"bounds\": {\"css\": [2000, 2000]}}",
           "/bounds/css\tlower bound must be < upper bound");
    EXPECT("too many time steps", "{\"model\": {\"dt\": 1e-5}}",
           "/model/dt\t500000 time steps; must be 1 to 200000");
    EXPECT("too many steps via duration", "{\"road\": {\"duration\": 600}}",
           "/model/dt\t600000 time steps");
    EXPECT("no time step", "{\"road\": {\"duration\": 0.0004}}", "/model/dt\tgives 0 time steps");
    EXPECT("dimensions on the suspension", "{\"dimensions\": 10}",
           "/dimensions\tonly allowed for the zdt problems");
    EXPECT("dimensions with explicit suspension",
           "{\"problem\": \"suspension\", \"dimensions\": 4}", "/dimensions\tonly allowed");
    EXPECT("lines and profile",
           "{\"speed\": 1, \"road\": {\"duration\": 1, \"lines\": [{\"n\": 1, \"amplitude\": 0.01, "
           "\"phase\": 0}], \"profile\": {\"dx\": 0.5, \"z\": [0, 0, 0]}}}",
           "/road/profile\tcannot be given together with road.lines");
    EXPECT("short profile", "{\"road\": {\"profile\": {\"dx\": 0.5, \"z\": [0, 0.01, 0]}}}",
           "/road/profile/z\tneeds at least 201 points");
    EXPECT("robust budget below the minimum", "{\"robust\": {\"budget\": 1199}}",
           "/robust/budget\tmust be >= 1200");
    EXPECT("robust particles push the minimum",
           "{\"robust\": {\"particles\": 1000, \"budget\": 29999}}", "/robust/budget\t>= 30000");
    EXPECT("particles alone blamed",
           "{\"problem\": \"zdt1\", \"robust\": {\"particles\": 1000, "
           "\"budget\": 1000}}",
           "/robust/budget\t>= 2000: 2 swarm evaluations of 1000 particles");
    EXPECT("deterministic budget", "{\"deterministic\": {\"budget\": 199}}",
           "/deterministic/budget\tmust be >= 200");
    EXPECT("beta order", "{\"robust\": {\"beta_min\": 1.5}}",
           "/robust/beta_min\t<= beta_max (1.3)");
    EXPECT("beta order, max given", "{\"robust\": {\"beta_max\": 0.2}}",
           "/robust/beta_max\t>= beta_min (0.3)");
    EXPECT("guides", "{\"robust\": {\"guide_prox\": 0.5, \"extreme_guide\": 0.6}}",
           "/robust/extreme_guide\tguide_prox + extreme_guide must be <= 1");
    EXPECT("guides, prox given", "{\"robust\": {\"guide_prox\": 0.8}}", "/robust/guide_prox\t<= 1");
    EXPECT("std over 0.2 mean", "{\"uncertain\": {\"ms\": {\"mean\": 730, \"std\": 300}}}",
           "/uncertain/ms/std\tmust be <= 0.2 x mean = 146");
    EXPECT("mean makes the default std too big", "{\"uncertain\": {\"ms\": {\"mean\": 100}}}",
           "/uncertain/ms/mean\tstd is 37.5");
    EXPECT("n_max below n_min", "{\"road\": {\"psd\": {\"n_max\": 0.01}}}",
           "/road/psd/n_max\tmust be > n_min (0.011");
    EXPECT("n_min above n_max", "{\"road\": {\"psd\": {\"n_min\": 3}}}",
           "/road/psd/n_min\tmust be < n_max (2.83");
    EXPECT("work cap",
           "{\"robust\": {\"budget\": 20000000}, \"deterministic\": {\"budget\": 20000000}}",
           "\texceeds the cap of 1e+11");
    EXPECT("design std past 0.2 x the lower bound", "{\"uncertain\": {\"ks1\": {\"std\": 20000}}}",
           "/uncertain/ks1/std\tmust be <= 0.2 x the lower bound = 2000 (N/m)");
    EXPECT("design std against a nominal below the bounds",
           "{\"nominal\": {\"css\": 500}, \"uncertain\": {\"css\": {\"std\": 150}}}",
           "/uncertain/css/std\tmust be <= 0.2 x the nominal value = 100 (N s/m)");
    EXPECT("design std, lower bound moved",
           "{\"bounds\": {\"kss\": [5000, 150000]}, "
           "\"uncertain\": {\"kss\": {\"std\": 4000}}}",
           "/uncertain/kss/std\t= 1000 (N/m)");
    EXPECT("fresh roads on a profile",
           "{\"monte_carlo\": {\"roads\": \"fresh\"}, \"road\": {\"profile\": {\"dx\": 50, "
           "\"z\": [0, 0.01, 0]}}}",
           "/monte_carlo/roads\tneeds a synthesised road or road.lines");
    EXPECT("fresh-road pool past its memory",
           "{\"monte_carlo\": {\"roads\": \"fresh\", \"road_pool\": 4096}, \"road\": "
           "{\"duration\": 10}}",
           "/monte_carlo/road_pool\tat most 838 roads for this road");
    EXPECT("fresh-road pool past its memory, dt given",
           "{\"monte_carlo\": {\"roads\": \"fresh\"}, \"model\": {\"dt\": 1e-4}}",
           "/model/dt\ttakes 204.8 MB");
    EXPECT("verify candidates", "{\"robust\": {\"verify\": {\"candidates\": 0}}}",
           "/robust/verify/candidates\tmust be >= 1 and <= 100");
    EXPECT("verify samples", "{\"robust\": {\"verify\": {\"samples\": 1}}}",
           "/robust/verify/samples\tmust be >= 2 and <= 1000000");
    EXPECT("verify not an object", "{\"robust\": {\"verify\": true}}",
           "/robust/verify\tmust be an object");
    EXPECT("verify unknown field", "{\"robust\": {\"verify\": {\"n\": 3}}}",
           "/robust/verify/n\tunknown field");
    EXPECT("roads enum", "{\"monte_carlo\": {\"roads\": \"new\"}}",
           "/monte_carlo/roads\tmust be one of \"job\", \"fresh\"");
    EXPECT("verification counts in the work cap",
           "{\"robust\": {\"budget\": 19999749, \"verify\": {\"candidates\": 1, \"samples\": 2}}, "
           "\"deterministic\": {\"budget\": 200}, \"monte_carlo\": {\"samples\": 2}}",
           "\t= 20000002 x 5000");

    qc_job j;
    /* Exactly at the limits. */
    expect_ok("std = 0.2 mean", "{\"uncertain\": {\"ms\": {\"mean\": 730, \"std\": 146}}}", NULL);
    expect_ok("design std = 0.2 x lower bound", "{\"uncertain\": {\"ks1\": {\"std\": 2000}}}",
              NULL);
    expect_ok("cv = 0.2", "{\"cv\": 0.2}", NULL);
    /* 838 roads x 10000 steps x 16 bytes = 134.08 MB <= 128 MiB = 134.2 MB. */
    expect_ok("pool at its memory limit",
              "{\"monte_carlo\": {\"roads\": \"fresh\", \"road_pool\": 838}, \"road\": "
              "{\"duration\": 10}}",
              NULL);
    EXPECT("pool just past its memory limit",
           "{\"monte_carlo\": {\"roads\": \"fresh\", \"road_pool\": 839}, \"road\": "
           "{\"duration\": 10}}",
           "/monte_carlo/road_pool\tat most 838 roads");
    expect_ok("fresh roads on explicit lines",
              "{\"monte_carlo\": {\"roads\": \"fresh\"}, \"road\": {\"lines\": [{\"n\": 0.5, "
              "\"amplitude\": 0.01, \"phase\": 0}]}}",
              &j);
    qc_job_clear(&j);
    expect_ok("guides sum to 1", "{\"robust\": {\"guide_prox\": 0.7, \"extreme_guide\": 0.3}}",
              NULL);
    expect_ok("beta equal", "{\"robust\": {\"beta_min\": 1.3}}", NULL);
    expect_ok("robust budget at the minimum", "{\"robust\": {\"budget\": 1200}}", NULL);
    expect_ok("zdt budget at the minimum", "{\"problem\": \"zdt1\", \"robust\": {\"budget\": 80}}",
              NULL);
    EXPECT("zdt budget below", "{\"problem\": \"zdt1\", \"robust\": {\"budget\": 79}}",
           "/robust/budget\t>= 80");
    expect_ok("200000 steps", "{\"road\": {\"duration\": 200}}", NULL);
    /* 20 m/s x 5 s = 100 m = (3 - 1) x 50 m. */
    expect_ok("profile just long enough",
              "{\"road\": {\"profile\": {\"dx\": 50, \"z\": [0, 0.01, 0]}}}", &j);
    check(j.road.profile.n == 3 && j.road.profile.z && j.road.profile.z[1] == 0.01, "profile kept");
    qc_job_clear(&j);
    /* The work cap exactly: (19999749 + 200 + 3 x (2 + 15)) x 5000 = 1e11. */
    expect_ok("work at the cap",
              "{\"robust\": {\"budget\": 19999749}, \"deterministic\": {\"budget\": 200}, "
              "\"monte_carlo\": {\"samples\": 2}}",
              NULL);
    EXPECT("work past the cap",
           "{\"robust\": {\"budget\": 19999750}, \"deterministic\": {\"budget\": 200}, "
           "\"monte_carlo\": {\"samples\": 2}}",
           "\t= 20000001 x 5000");
    expect_ok("zdt ignores the time steps",
              "{\"problem\": \"zdt1\", \"robust\": {\"budget\": 20000000}, "
              "\"deterministic\": {\"budget\": 20000000}, \"model\": {\"dt\": 1e-4}}",
              NULL);

    /* A broken field does not also trip the rules it takes part in. */
    EXPECT("no cascade from a bad budget", "{\"robust\": {\"budget\": \"many\"}}",
           "/robust/budget\tmust be an integer");
    EXPECT("no cascade from a bad dt", "{\"model\": {\"dt\": 1}}", "/model/dt\tmust be >= 1e-05");
    EXPECT("no cascade from a bad pair element", "{\"bounds\": {\"ks1\": [40000, \"x\"]}}",
           "/bounds/ks1/1\tmust be a number");
}

static void test_syntax(void)
{
    EXPECT("malformed", "{\"speed\": 20,}", "\tinvalid JSON");
    EXPECT("truncated", "{\"road\": {\"duration\": 5", "\tline 1, column");
    EXPECT("empty text", "", "\tinvalid JSON");
    EXPECT("only spaces", "   ", "\tinvalid JSON");
    EXPECT("bare word", "nul", "\tinvalid JSON");
    EXPECT("trailing garbage", "{} x", "\tinvalid JSON");
    EXPECT("NaN token", "{\"speed\": NaN}", "\tinvalid JSON");
    EXPECT("Infinity token", "{\"speed\": Infinity}", "\tinvalid JSON");
    EXPECT("line and column", "{\n  \"speed\": 20\n  \"cv\": 0.1\n}", "\tline 3");
    EXPECT("array top level", "[]", "\tmust be a JSON object");
    EXPECT("number top level", "1", "\tmust be a JSON object");
    EXPECT("string top level", "\"{}\"", "\tmust be a JSON object");
    EXPECT("null top level", "null", "\tmust be a JSON object");
    EXPECT("NUL in a string", "{\"name\": \"a\\u0000b\"}", "\tinvalid JSON");
    EXPECT("invalid UTF-8", "{\"name\": \"\xff\"}", "\tinvalid JSON");
    EXPECT("lone surrogate", "{\"name\": \"\\ud800\"}", "\tinvalid JSON");

    /* Numbers that do not fit: the pointer of the value is recovered. */
    EXPECT("1e400", "{\"road\": {\"duration\": 1e400}}", "/road/duration\tnumber out of range");
    EXPECT("-1e400", "{\"speed\": -1e400}", "/speed\treal number overflow");
    EXPECT("2^64", "{\"seed\": 18446744073709551616}", "/seed\ttoo big integer");
    EXPECT("1e400 in an array", "{\"road\": {\"profile\": {\"dx\": 1, \"z\": [0, 1, 1e400]}}}",
           "/road/profile/z/2\tnumber out of range");
    EXPECT("1e400 in a pair", "{\"bounds\": {\"css\": [1000, 1e999]}}", "/bounds/css/1");
    EXPECT("1e400 at top level of an array", "[1e400]", "/0");
    qc_job j;
    expect_ok("1e-400 underflows to 0 (then range-checked)", "{\"cv\": 1e-400}", &j);
    check(j.cv == 0, "1e-400 reads as 0");
    EXPECT("1e-400 where 0 is refused", "{\"speed\": 1e-400}", "/speed\tmust be > 0");

    /* Duplicate keys: the pointer of the repeated key. */
    EXPECT("duplicate top", "{\"cv\": 0.1, \"cv\": 0.2}", "/cv\tduplicate");
    EXPECT("duplicate nested", "{\"road\": {\"psd\": {\"n0\": 0.1, \"n0\": 0.2}}}",
           "/road/psd/n0\tduplicate");
    EXPECT("duplicate in an array item",
           "{\"road\": {\"lines\": [{\"n\": 1, \"amplitude\": 0, \"phase\": 0}, {\"n\": 1, "
           "\"n\": 2}]}}",
           "/road/lines/1/n\tduplicate");
    EXPECT("duplicate after an escaped key", "{\"a\\u002fb\": 1, \"a/b\": 2}", "/a~1b\tduplicate");
    EXPECT("duplicate reports the position", "{\n\"cv\": 0.1,\n\"cv\": 0.2}",
           "/cv\t(line 3, column");
    EXPECT("duplicate after strings with brackets",
           "{\"name\": \"{[,\\\"]}\", \"road\": {\"seed\": 1, \"seed\": 2}}",
           "/road/seed\tduplicate");

    /* Deep nesting: jansson's depth cap, no crash; moderate depth is a type
     * error at the first wrong level. */
    size_t n = 5000;
    char *deep = malloc(2 * n + 1);
    memset(deep, '[', n);
    memset(deep + n, ']', n);
    deep[2 * n] = 0;
    EXPECT("5000 nested arrays", deep, "\tinvalid JSON");
    free(deep);
    char doc[1024] = "{\"road\": {\"lines\": [";
    for (int i = 0; i < 100; i++)
        strcat(doc, "[");
    for (int i = 0; i < 100; i++)
        strcat(doc, "]");
    strcat(doc, "]}}");
    EXPECT("100 nested arrays in a field", doc, "/road/lines/0\tmust be an object");

    /* Every prefix of a real document is rejected at "" (truncated JSON). */
    qc_job d;
    qc_job_defaults(&d);
    char *full = dump(&d);
    size_t len = strlen(full), bad = 0;
    for (size_t k = 0; k + 1 < len; k++) { /* the last byte is the newline */
        qc_spec_errors e;
        int rc = qc_jobspec_parse(full, k, &j, &e);
        if (rc != -1 || e.n != 1 || e.e[0].path[0] != '\0')
            bad++;
    }
    check(bad == 0, "every truncation of the normalised document is rejected at \"\" (%zu bad)",
          bad);
    free(full);

    /* A document built in memory may hold what text cannot. */
    qc_spec_errors e;
    json_t *mem = json_pack("{s:o}", "name", json_stringn_nocheck("a\xff", 2));
    check(qc_jobspec_from_json(mem, &j, &e) == -1 && e.n == 1 && !strcmp(e.e[0].path, "/name") &&
              strstr(e.e[0].message, "UTF-8"),
          "from_json: invalid UTF-8 name rejected");
    json_decref(mem);
    mem = json_pack("{s:o}", "name", json_stringn_nocheck("a\0b", 3));
    check(qc_jobspec_from_json(mem, &j, &e) == -1 && e.n == 1 && !strcmp(e.e[0].path, "/name"),
          "from_json: NUL in name rejected");
    json_decref(mem);

    /* NULL document value. */
    check(qc_jobspec_from_json(NULL, &j, &e) == -1 && e.n == 1 && e.e[0].path[0] == 0,
          "from_json(NULL) rejected");
}

static void test_many_errors(void)
{
    EXPECT("five errors at once",
           "{\"speed\": -1, \"cv\": \"x\", \"road\": {\"psd\": {\"lines\": 0}, \"colour\": 1}, "
           "\"bounds\": {\"ks1\": [2, 1]}, \"robust\": {\"particles\": 1.5}}",
           "/speed", "/cv", "/road/psd/lines", "/road/colour", "/bounds/ks1/0", "/bounds/ks1/1",
           "/robust/particles");
    EXPECT("errors at all depths and a rule",
           "{\"nominal\": {\"css\": 0}, \"uncertain\": {\"ms\": {\"std\": 1e9}}, "
           "\"model\": {\"dt\": 1e-5}, \"zz\": 0}",
           "/nominal/css", "/uncertain/ms/std", "/model/dt", "/zz");

    /* The cap: 100 unknown fields give 64 errors and 36 dropped. */
    char doc[4096] = "{";
    for (int i = 0; i < 100; i++) {
        char k[32];
        snprintf(k, sizeof k, "%s\"f%d\": %d", i ? ", " : "", i, i);
        strcat(doc, k);
    }
    strcat(doc, "}");
    qc_job j;
    qc_spec_errors e;
    check(parse(doc, &j, &e) == -1 && e.n == QC_JOBSPEC_MAX_ERRORS && e.dropped == 36,
          "error cap: %zu recorded, %zu dropped", e.n, e.dropped);
    check(strcmp(e.e[0].path, "/f0") == 0 && strcmp(e.e[63].path, "/f63") == 0,
          "errors kept in document order");
    json_t *a = qc_spec_errors_json(&e);
    check(json_array_size(a) == 65, "errors JSON lists the 64 and a summary line");
    json_t *last = json_array_get(a, 64);
    check(strstr(json_string_value(json_object_get(last, "message")), "36 more") != NULL,
          "summary says how many were dropped");
    json_t *first = json_array_get(a, 0);
    check(json_object_size(first) == 2 &&
              strcmp(json_string_value(json_object_get(first, "path")), "/f0") == 0 &&
              strcmp(json_string_value(json_object_get(first, "message")), "unknown field") == 0,
          "errors JSON items are {path, message}");
    json_decref(a);
}

/* ------------------------------------------------------------------------ */
/* Semantics of particular fields                                            */

static void test_fields(void)
{
    qc_job j;
    expect_ok("road class E", "{\"road_class\": \"E\"}", &j);
    check(j.road.road_class == 'E' && j.road.psd.gd_n0 == qc_road_class_gd('E') &&
              !j.road.psd.gd_n0_set,
          "road class sets gd_n0 to its class value");
    round_trip("road class E", &j);
    expect_ok("gd_n0 given", "{\"road\": {\"psd\": {\"gd_n0\": 0.001}}}", &j);
    check(j.road.psd.gd_n0 == 0.001 && j.road.psd.gd_n0_set, "gd_n0 given: set");
    round_trip("gd_n0 given", &j);
    expect_ok("gd_n0 equal to the class value", "{\"road\": {\"psd\": {\"gd_n0\": 0.000256}}}", &j);
    check(j.road.psd.gd_n0 == qc_road_class_gd('C') && !j.road.psd.gd_n0_set,
          "gd_n0 equal to the class value is the default");

    expect_ok("zdt1", "{\"problem\": \"zdt1\"}", &j);
    check(j.problem == QC_PROBLEM_ZDT1 && j.dimensions == 30, "zdt1: standard 30 dimensions");
    json_t *v = qc_jobspec_to_json(&j);
    check(json_integer_value(json_object_get(v, "dimensions")) == 30, "zdt1 renders dimensions 30");
    const char *note = json_string_value(json_object_get(
        json_object_get(json_object_get(v, "conventions"), "ws_reference"), "note"));
    check(note && strstr(note, "Not used by this job"), "zdt: car conventions say they are unused");
    json_decref(v);
    round_trip("zdt1", &j);
    expect_ok("zdt4", "{\"problem\": \"zdt4\"}", &j);
    check(j.dimensions == 10, "zdt4: standard 10 dimensions");
    expect_ok("zdt6 with 5", "{\"problem\": \"zdt6\", \"dimensions\": 5}", &j);
    check(j.problem == QC_PROBLEM_ZDT6 && j.dimensions == 5 && qc_job_nvars(&j) == 5, "zdt6 x 5");
    round_trip("zdt6 x 5", &j);
    /* robust.algorithm: each name parses to its qc_algorithm, renders back
     * by name and round-trips; {} keeps "moqpso". */
    const char *const algs[] = {"moqpso", "moqpso2", "nsga2"};
    for (int a = 0; a < 3; a++) {
        char doc[96];
        snprintf(doc, sizeof doc, "{\"problem\": \"zdt2\", \"robust\": {\"algorithm\": \"%s\"}}",
                 algs[a]);
        expect_ok(algs[a], doc, &j);
        check((int)j.robust.algorithm == a, "robust.algorithm %s is %d", algs[a], a);
        json_t *w = qc_jobspec_to_json(&j);
        const char *got =
            json_string_value(json_object_get(json_object_get(w, "robust"), "algorithm"));
        check(got && strcmp(got, algs[a]) == 0, "robust.algorithm %s renders by name", algs[a]);
        json_decref(w);
        round_trip(algs[a], &j);
    }
    expect_ok("{} algorithm", "{}", &j);
    check(j.robust.algorithm == QC_ALG_MOQPSO, "{}: robust.algorithm is moqpso");
    expect_ok("dimensions null", "{\"dimensions\": null}", &j);
    check(j.dimensions == 0, "dimensions null on the suspension");

    expect_ok("lines",
              "{\"road\": {\"lines\": [{\"n\": 0.5, \"amplitude\": 0.01, \"phase\": 1.5}, "
              "{\"phase\": -3, \"amplitude\": 0, \"n\": 2}]}}",
              &j);
    check(j.road.nlines == 2 && j.road.lines[1].n == 2 && j.road.lines[1].phase == -3 &&
              j.road.lines[0].amplitude == 0.01,
          "lines kept in order");
    v = qc_jobspec_to_json(&j);
    const char *rv = json_string_value(
        json_object_get(json_object_get(json_object_get(v, "conventions"), "road"), "value"));
    check(rv && strcmp(rv, "lines") == 0, "conventions: road = lines");
    json_decref(v);
    round_trip("lines", &j);
    qc_job_clear(&j);

    expect_ok("design std overrides", "{\"uncertain\": {\"ks1\": {\"std\": 600}}}", &j);
    check(j.design_std[QC_KS1] == 600 && j.design_std[QC_CSS] == 0, "design std maps by variable");
    v = qc_jobspec_conventions(&j);
    json_t *std = json_object_get(
        json_object_get(json_object_get(json_object_get(v, "design_std"), "value"), "std"), "ks1");
    check(json_real_value(std) == 600, "conventions show the override");
    json_decref(v);

    expect_ok("integer for a real", "{\"speed\": 25, \"cv\": 0}", &j);
    check(j.road.speed == 25 && j.cv == 0, "integers are accepted for real fields");
    expect_ok("conventions ignored", "{\"conventions\": {\"anything\": [1, 2]}}", &j);
    expect_ok("every enum",
              "{\"problem\": \"suspension\", \"ws_reference\": \"equilibrium\", \"weighting\": "
              "\"bands\", \"road\": {\"amplitude\": \"iso\"}, \"monte_carlo\": {\"sampling\": "
              "\"random\"}, \"road_class\": \"H\"}",
              &j);
    check(j.ws_reference == QC_WS_EQUILIBRIUM && j.weighting == QC_WEIGHTING_BANDS &&
              j.road.amplitude == QC_AMPLITUDE_ISO &&
              j.monte_carlo.sampling == QC_SAMPLING_RANDOM && j.road.road_class == 'H',
          "enums map to their values");
    round_trip("every enum", &j);
    expect_ok("max seed", "{\"seed\": 9007199254740991, \"road\": {\"seed\": 0}}", &j);
    check(j.seed == 9007199254740991ULL && j.road.seed == 0, "seeds up to 2^53 - 1");
    round_trip("max seed", &j);

    /* Opt-in fields: absent by default, and rendered only when used. */
    qc_job_defaults(&j);
    v = qc_jobspec_to_json(&j);
    json_t *mc = json_object_get(v, "monte_carlo"), *rb = json_object_get(v, "robust");
    json_t *conv = json_object_get(v, "conventions");
    check(!json_object_get(mc, "roads") && !json_object_get(mc, "road_pool") &&
              !json_object_get(rb, "verify") && !json_object_get(conv, "monte_carlo_roads") &&
              !json_object_get(conv, "verification"),
          "defaults: no opt-in field or convention is rendered");
    json_decref(v);
    expect_ok("verify with defaults", "{\"robust\": {\"verify\": {}}}", &j);
    check(j.verify.candidates == 8 && j.verify.samples == 5000, "verify {}: 8 x 5000");
    round_trip("verify with defaults", &j);
    expect_ok("verify and fresh roads",
              "{\"robust\": {\"verify\": {\"candidates\": 3, \"samples\": 700}}, \"monte_carlo\": "
              "{\"roads\": \"fresh\", \"road_pool\": 300}}",
              &j);
    check(j.verify.candidates == 3 && j.verify.samples == 700 &&
              j.monte_carlo.roads == QC_ROADS_FRESH && j.monte_carlo.road_pool == 300,
          "verify and fresh roads read");
    round_trip("verify and fresh roads", &j);
    v = qc_jobspec_to_json(&j);
    mc = json_object_get(v, "monte_carlo");
    conv = json_object_get(v, "conventions");
    check(json_integer_value(json_object_get(
              json_object_get(json_object_get(v, "robust"), "verify"), "samples")) == 700 &&
              !strcmp(json_string_value(json_object_get(mc, "roads")), "fresh") &&
              json_integer_value(json_object_get(mc, "road_pool")) == 300 &&
              json_object_get(conv, "monte_carlo_roads") && json_object_get(conv, "verification"),
          "verify and fresh roads rendered, with their conventions");
    json_decref(v);
    expect_ok("a pool size alone", "{\"monte_carlo\": {\"road_pool\": 512}}", &j);
    check(j.monte_carlo.roads == QC_ROADS_JOB && j.monte_carlo.road_pool == 512,
          "road_pool without fresh roads is kept (and unused)");
    round_trip("a pool size alone", &j);
}

/* ------------------------------------------------------------------------ */
/* Round trips                                                               */

static void test_round_trips(void)
{
    qc_job j;
    qc_job_defaults(&j);
    round_trip("defaults", &j);

    /* Every field away from its default. */
    const char *full =
        "{\"name\": \"all fields \\u00e9\", \"bounds\": {\"css\": [1100, 3900], \"kss\": [51000, "
        "149000], \"cs1\": [510, 1990], \"ks1\": [11000, 39000]}, \"nominal\": {\"css\": 2400, "
        "\"kss\": 99000, \"cs1\": 1240, \"ks1\": 29000}, \"cv\": 0.05, \"road_class\": \"D\", "
        "\"speed\": 15.5, \"ws_crit\": 0.31, \"reliability\": 0.95, \"ws_reference\": "
        "\"equilibrium\", \"weighting\": \"bands\", \"seed\": 7, \"road\": {\"duration\": 4.5, "
        "\"seed\": 9, \"amplitude\": \"iso\", \"psd\": {\"gd_n0\": 0.0002, \"n0\": 0.2, \"w1\": "
        "1.9, \"w2\": 2.1, \"n_min\": 0.02, \"n_max\": 3.1, \"lines\": 500}}, \"model\": {\"dt\": "
        "0.0005, \"m1\": 70.1, \"cp1\": 10, \"g\": 9.80665}, \"uncertain\": {\"ms\": {\"mean\": "
        "700, \"std\": 30}, \"mc\": {\"mean\": 80, \"std\": 5}, \"kp1\": {\"mean\": 180000, "
        "\"std\": 1000}, \"css\": {\"std\": 1}, \"kss\": {\"std\": 2}, \"cs1\": {\"std\": 3}, "
        "\"ks1\": {\"std\": 600}}, \"taylor\": {\"step\": 0.002}, \"robust\": {\"particles\": 30, "
        "\"budget\": 90000, \"beta_min\": 0.4, \"beta_max\": 1.2, \"guide_perc\": 0.2, "
        "\"guide_prox\": 0.25, \"extreme_guide\": 0.35, \"mutation\": 0.1, \"cluster_tol\": "
        "1e-5, \"archive\": 80}, \"deterministic\": {\"particles\": 50, \"budget\": 100000, "
        "\"inertia\": 0.8, \"c1\": 1.5, \"c2\": 1.7, \"turbulence\": 0.5, \"turbulence_decay\": "
        "0.98, \"tol\": 0.0001, \"tol_window\": 30, \"stall\": 7}, \"monte_carlo\": "
        "{\"samples\": 5000, \"sampling\": \"random\", \"bins\": 30}, \"utility_weights\": [0.3, "
        "0.7]}";
    expect_ok("all fields", full, &j);
    check(j.robust.particles == 30 && j.deterministic.stall == 7 && j.model.g == 9.80665 &&
              j.design_std[QC_KS1] == 600 && j.road.psd.lines == 500,
          "all fields: values read");
    round_trip("all fields", &j);
    json_t *v = qc_jobspec_conventions(&j);
    json_t *pso = json_object_get(json_object_get(v, "pso"), "value");
    check(json_real_value(json_object_get(pso, "chi")) == 1.0, "phi <= 4: chi = 1");
    json_decref(v);
    qc_job_clear(&j);

    /* A profile. */
    char *doc = malloc(64 * 1024);
    strcpy(doc, "{\"speed\": 10, \"road\": {\"duration\": 2, \"profile\": {\"dx\": 0.1, \"z\": [");
    for (int i = 0; i < 201; i++) {
        char x[40];
        snprintf(x, sizeof x, "%s%.17g", i ? ", " : "", 0.01 * sin(0.1 * i));
        strcat(doc, x);
    }
    strcat(doc, "]}}}");
    expect_ok("profile", doc, &j);
    check(j.road.profile.n == 201 && j.road.profile.dx == 0.1, "profile read");
    round_trip("profile", &j);
    qc_job_clear(&j);
    free(doc);

    /* A hand-built job (not from the parser) with non-trivial doubles. */
    qc_job_defaults(&j);
    j.cv = 0.1 + 0.05; /* 0.15000000000000002 */
    j.road.speed = 1.0 / 3.0;
    j.model.dt = 5e-3 / 3;
    j.road.duration = 1.0; /* 600 steps */
    j.nominal[QC_KS1] = 31415.926535897932;
    round_trip("awkward doubles", &j);
}

/* ------------------------------------------------------------------------ */
/* Fixtures                                                                  */

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Sorted *.json names of a directory; returns the count. */
static size_t list_json(const char *dir, char ***out)
{
    DIR *d = opendir(dir);
    size_t n = 0, cap = 16;
    char **names = malloc(cap * sizeof *names);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json"))
            continue;
        if (n == cap)
            names = realloc(names, (cap *= 2) * sizeof *names);
        names[n++] = strdup(e->d_name);
    }
    if (d)
        closedir(d);
    qsort(names, n, sizeof *names, cmp_str);
    *out = names;
    return n;
}

static void test_fixtures(ms_ctx *ms, json_t *schema)
{
    char path[1024];
    char **names;
    const char *base = QCAR_SOURCE_DIR "/tests/fixtures/jobs";

    snprintf(path, sizeof path, "%s/valid", base);
    size_t n = list_json(path, &names);
    check(n >= 5, "at least 5 valid fixtures (%zu)", n);
    for (size_t i = 0; i < n; i++) {
        size_t len;
        snprintf(path, sizeof path, "%s/valid/%s", base, names[i]);
        char *text = read_file(path, &len);
        qc_job j;
        qc_spec_errors e;
        int rc = text ? qc_jobspec_parse(text, len, &j, &e) : -1;
        check(rc == 0, "fixture valid/%s parses", names[i]);
        if (rc == 0) {
            round_trip(names[i], &j);
            json_t *v = qc_jobspec_to_json(&j);
            check(ms_validate(ms, schema, schema, v), "valid/%s normalised fits the schema %s",
                  names[i], ms->where);
            json_decref(v);
            qc_job_clear(&j);
        } else if (text) {
            print_errors(&e);
        }
        json_t *raw = text ? json_loadb(text, len, 0, NULL) : NULL;
        check(raw && ms_validate(ms, schema, schema, raw), "valid/%s fits the schema %s", names[i],
              ms->where);
        json_decref(raw);
        free(text);
        free(names[i]);
    }
    free(names);

    snprintf(path, sizeof path, "%s/invalid", base);
    n = list_json(path, &names);
    check(n >= 10, "at least 10 invalid fixtures (%zu)", n);
    for (size_t i = 0; i < n; i++) {
        size_t len, elen;
        snprintf(path, sizeof path, "%s/invalid/%s", base, names[i]);
        char *text = read_file(path, &len);
        snprintf(path + strlen(path) - 5, 16, ".expect");
        char *exp = read_file(path, &elen);
        check(text && exp, "invalid/%s has its .expect", names[i]);
        if (!text || !exp) {
            free(text);
            free(exp);
            continue;
        }
        const char *lines[QC_JOBSPEC_MAX_ERRORS];
        size_t nl = 0;
        for (char *p = exp; *p && nl < QC_JOBSPEC_MAX_ERRORS;) {
            char *end = strchr(p, '\n');
            if (end)
                *end = 0;
            lines[nl++] = p;
            if (!end)
                break;
            p = end + 1;
        }
        qc_job j;
        qc_spec_errors e;
        int rc = qc_jobspec_parse(text, len, &j, &e);
        int ok = rc == -1 && errors_match(&e, lines, nl);
        check(ok, "fixture invalid/%s gives its %zu expected error(s)", names[i], nl);
        if (!ok) {
            for (size_t k = 0; k < nl; k++)
                printf("      want [%s]\n", lines[k]);
            print_errors(&e);
        }
        free(text);
        free(exp);
        free(names[i]);
    }
    free(names);
}

/* ------------------------------------------------------------------------ */
/* The schema                                                                */

/* Walk the schema beside the rendered defaults: same keys, defaults equal,
 * every property described. */
static void schema_vs_defaults(json_t *s, json_t *v, const char *path, int *nchecked)
{
    json_t *props = json_object_get(s, "properties");
    if (!props) {
        /* A nullable object (anyOf [null, object]) has its properties there. */
        json_t *any = json_object_get(s, "anyOf");
        for (size_t i = 0; i < json_array_size(any) && !props; i++)
            props = json_object_get(json_array_get(any, i), "properties");
        if (!props || json_is_null(v))
            return;
    }
    if (!json_is_object(v)) {
        check(0, "schema %s: the rendered value is not an object", path);
        return;
    }
    /* Fields added after the paper's document was fixed are left out of the
     * rendering while they hold their defaults (x-omitted-when-default, or
     * "$comment": "opt-in ..."); test_omitted checks that their schema
     * defaults are the parser's. */
    size_t omitted = 0;
    const char *k;
    json_t *p;
    json_object_foreach(props, k, p)
    {
        const char *cm = json_string_value(json_object_get(p, "$comment"));
        int optin = json_is_true(json_object_get(p, "x-omitted-when-default")) ||
                    (cm && !strncmp(cm, "opt-in", 6));
        if (optin && !json_object_get(v, k))
            omitted++;
    }
    check(json_object_size(props) == json_object_size(v) + omitted,
          "schema %s: %zu properties, rendered %zu keys (+ %zu omitted at their defaults)",
          path[0] ? path : "(root)", json_object_size(props), json_object_size(v), omitted);
    void *vi = json_object_iter(v);
    json_object_foreach(props, k, p)
    {
        char sub[256];
        ms_join(sub, sizeof sub, path, "/", k);
        json_t *val = json_object_get(v, k);
        const char *cm = json_string_value(json_object_get(p, "$comment"));
        int xo = json_is_true(json_object_get(p, "x-omitted-when-default"));
        if (!val && (xo || (cm && !strncmp(cm, "opt-in", 6)))) {
            const char *desc = json_string_value(json_object_get(p, "description"));
            check(desc && (xo ? strstr(desc, "Omitted from the normalised document") != NULL
                              : strlen(desc) > 5),
                  "schema property %s says when it is omitted", sub);
            continue;
        }
        check(val != NULL, "schema property %s is rendered", sub);
        check(vi && strcmp(json_object_iter_key(vi), k) == 0,
              "schema property %s is in the rendered order", sub);
        vi = vi ? json_object_iter_next(v, vi) : NULL;
        const char *desc = json_string_value(json_object_get(p, "description"));
        check(desc && strlen(desc) > 5, "schema property %s has a description", sub);
        json_t *def = json_object_get(p, "default");
        if (def && val) {
            (*nchecked)++;
            check(ms_num_equal(def, val), "schema default of %s equals the rendered default", sub);
            const char *type = json_string_value(json_object_get(p, "type"));
            if (type && !strcmp(type, "integer"))
                check(json_is_integer(def) && json_is_integer(val), "%s: integer default", sub);
        }
        if (!def && strcmp(k, "conventions") && !json_object_get(p, "properties") &&
            !(val && json_is_null(val)))
            check(0, "schema property %s has no default", sub);
        if (val && strcmp(k, "conventions"))
            schema_vs_defaults(p, val, sub, nchecked);
    }
}

/* The value the schema gives an omitted field: its default, or for an
 * object the object of its properties' defaults. New reference. */
static json_t *schema_default(json_t *p)
{
    json_t *def = json_object_get(p, "default");
    if (def)
        return json_copy(def);
    json_t *props = json_object_get(p, "properties");
    if (!props)
        return NULL;
    json_t *o = json_object();
    const char *k;
    json_t *q;
    json_object_foreach(props, k, q)
    {
        json_t *d = schema_default(q);
        if (d)
            json_object_set_new(o, k, d);
    }
    return o;
}

/* Every x-omitted-when-default field: the job with its schema default given
 * renders exactly as {} (so the schema's default is the parser's), and a
 * non-default value makes it appear. */
static void test_omitted(json_t *s, const char *path, int *n)
{
    json_t *props = json_object_get(s, "properties");
    const char *k;
    json_t *p;
    qc_job d;
    qc_job_defaults(&d);
    json_t *dj = qc_jobspec_to_json(&d);
    char *want = json_dumps(dj, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(dj);
    json_object_foreach(props, k, p)
    {
        char sub[256];
        ms_join(sub, sizeof sub, path, "/", k);
        if (json_is_true(json_object_get(p, "x-omitted-when-default"))) {
            json_t *def = schema_default(p);
            /* Build the document {"a": {"b": default}} along the path. */
            json_t *doc = def;
            char buf[256];
            snprintf(buf, sizeof buf, "%s", sub);
            for (char *slash = strrchr(buf, '/'); slash; slash = strrchr(buf, '/')) {
                json_t *o = json_object();
                json_object_set_new(o, slash + 1, doc);
                doc = o;
                *slash = '\0';
            }
            char *text = json_dumps(doc, JSON_COMPACT | JSON_REAL_PRECISION(17));
            qc_job j;
            int ok = parse(text, &j, NULL) == 0;
            json_t *r = ok ? qc_jobspec_to_json(&j) : NULL;
            char *got = r ? json_dumps(r, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
            check(ok && got && !strcmp(got, want),
                  "%s at its schema default %s renders exactly as {}", sub, text);
            (*n)++;
            free(got);
            json_decref(r);
            free(text);
            json_decref(doc);
            qc_job_clear(&j);
        } else if (json_object_get(p, "properties")) {
            test_omitted(p, sub, n);
        }
    }
    free(want);
}

/* Build {"k0": {"k1": ... leaf}} (leaf stolen). */
static json_t *nest(const char *const *keys, int n, json_t *leaf)
{
    for (int i = n - 1; i >= 0; i--) {
        json_t *o = json_object();
        json_object_set_new(o, keys[i], leaf);
        leaf = o;
    }
    return leaf;
}

/* Fields where a rule between fields makes the parser refuse a value that
 * the schema (which cannot compare fields) accepts, alone with the defaults:
 * side "lo" is a value at or just inside the lower bound, "hi" the upper. */
static const struct {
    const char *path, *side, *why;
} schema_exceptions[] = {
    {"/model/dt", "lo", "1e-5 s gives 500000 time steps"},
    {"/road/psd/n_min", "hi", "must be < n_max (2.83)"},
    {"/road/psd/n_max", "lo", "must be > n_min (0.011)"},
    {"/robust/budget", "lo", "must be >= particles x 30"},
    {"/deterministic/budget", "lo", "must be >= 2 x particles"},
    {"/robust/beta_min", "hi", "must be <= beta_max (1.3)"},
    {"/robust/beta_max", "lo", "must be >= beta_min (0.3)"},
    {"/robust/guide_prox", "hi", "guide_prox + extreme_guide <= 1"},
    {"/robust/extreme_guide", "hi", "guide_prox + extreme_guide <= 1"},
    {"/uncertain/ms/mean", "lo", "the default std must stay <= 0.2 x mean"},
    {"/uncertain/mc/mean", "lo", "the default std must stay <= 0.2 x mean"},
    {"/uncertain/kp1/mean", "lo", "the default std must stay <= 0.2 x mean"},
    {"/uncertain/css/std", "hi", "must be <= 0.2 x the design's lower bound"},
    {"/uncertain/kss/std", "hi", "must be <= 0.2 x the design's lower bound"},
    {"/uncertain/cs1/std", "hi", "must be <= 0.2 x the design's lower bound"},
    {"/uncertain/ks1/std", "hi", "must be <= 0.2 x the design's lower bound"},
};

static int is_exception(const char *path, const char *side)
{
    for (size_t i = 0; i < sizeof schema_exceptions / sizeof schema_exceptions[0]; i++)
        if (!strcmp(schema_exceptions[i].path, path) && !strcmp(schema_exceptions[i].side, side))
            return 1;
    return 0;
}

typedef struct bstats {
    int cases, agree, exceptions;
} bstats;

/* One generated document: the schema and the parser must agree on whether
 * the value at path is acceptable. */
static void bound_case(ms_ctx *ms, json_t *schema, const char *const *keys, int n, json_t *leaf,
                       const char *side, bstats *st)
{
    char path[256] = "";
    for (int i = 0; i < n; i++) {
        strcat(path, "/");
        strcat(path, keys[i]);
    }
    char *leaftext = json_dumps(leaf, JSON_ENCODE_ANY | JSON_REAL_PRECISION(17));
    json_t *doc = nest(keys, n, leaf);
    int schema_ok = ms_validate(ms, schema, schema, doc);
    char *text = json_dumps(doc, JSON_COMPACT | JSON_REAL_PRECISION(17));
    qc_job j;
    qc_spec_errors e;
    qc_jobspec_parse(text, strlen(text), &j, &e);
    qc_job_clear(&j);
    int parser_ok = 1;
    size_t pl = strlen(path);
    for (size_t i = 0; i < e.n; i++)
        if (!strncmp(e.e[i].path, path, pl) && (e.e[i].path[pl] == 0 || e.e[i].path[pl] == '/'))
            parser_ok = 0;
    st->cases++;
    /* QCTEST_SCHEMA_LOG=FILE: write "verdict<TAB>document" lines, to replay the
     * same documents through another validator (ajv) and compare. */
    const char *log = getenv("QCTEST_SCHEMA_LOG");
    FILE *lf = log ? fopen(log, "a") : NULL;
    if (lf) {
        fprintf(lf, "%d\t%s\n", schema_ok, text);
        fclose(lf);
    }
    if (schema_ok && !parser_ok && is_exception(path, side)) {
        st->exceptions++;
    } else {
        st->agree += schema_ok == parser_ok;
        check(schema_ok == parser_ok, "schema and parser agree on %s = %s (schema %s, parser %s)",
              path, leaftext, schema_ok ? "accepts" : "refuses", parser_ok ? "accepts" : "refuses");
        if (schema_ok != parser_ok) {
            print_errors(&e);
            if (!schema_ok)
                printf("      schema: %s\n", ms->where);
        }
    }
    free(text);
    free(leaftext);
    json_decref(doc);
}

static void schema_bounds(ms_ctx *ms, json_t *schema, json_t *s, const char **keys, int n,
                          bstats *st)
{
    json_t *props = json_object_get(s, "properties");
    const char *type = json_string_value(json_object_get(s, "type"));
    if (props && type && !strcmp(type, "object")) {
        if (n > 0) { /* an unknown field one level down */
            keys[n] = "no_such_field";
            bound_case(ms, schema, keys, n + 1, json_integer(1), "x", st);
        }
        const char *k;
        json_t *p;
        json_object_foreach(props, k, p)
        {
            /* dimensions depends on the problem; tested by hand. */
            if (n == 0 && !strcmp(k, "dimensions"))
                continue;
            keys[n] = k;
            schema_bounds(ms, schema, p, keys, n + 1, st);
        }
        return;
    }
    if (!type)
        return; /* nullable (lines, profile) and unions: tested by hand */
    if (!strcmp(type, "string")) {
        json_t *en = json_object_get(s, "enum");
        for (size_t i = 0; i < json_array_size(en); i++)
            bound_case(ms, schema, keys, n, json_copy(json_array_get(en, i)), "enum", st);
        if (en)
            bound_case(ms, schema, keys, n, json_string("no-such-value"), "enum", st);
        bound_case(ms, schema, keys, n, json_integer(3), "type", st);
        return;
    }
    int integer = !strcmp(type, "integer");
    if (!integer && strcmp(type, "number"))
        return; /* arrays (pairs): tested by hand */
    bound_case(ms, schema, keys, n, json_string("1"), "type", st);
    json_t *b;
    if ((b = json_object_get(s, "minimum"))) {
        double m = json_number_value(b);
        double d = integer ? 1 : fmax(fabs(m) * 1e-9, 1e-12);
        bound_case(ms, schema, keys, n, integer ? json_integer((json_int_t)m) : json_real(m), "lo",
                   st);
        bound_case(ms, schema, keys, n,
                   integer ? json_integer((json_int_t)m - 1) : json_real(m - d), "lo-out", st);
        if (integer)
            bound_case(ms, schema, keys, n, json_real(m + 0.5), "frac", st);
    }
    if ((b = json_object_get(s, "exclusiveMinimum"))) {
        double m = json_number_value(b);
        double d = fmax(fabs(m) * 1e-9, 1e-12);
        bound_case(ms, schema, keys, n, json_real(m), "lo-out", st);
        bound_case(ms, schema, keys, n, json_real(m + d), "lo", st);
        bound_case(ms, schema, keys, n, json_real(m - d), "lo-out", st);
    }
    if ((b = json_object_get(s, "maximum"))) {
        double m = json_number_value(b);
        double d = integer ? 1 : fmax(fabs(m) * 1e-9, 1e-12);
        bound_case(ms, schema, keys, n, integer ? json_integer((json_int_t)m) : json_real(m), "hi",
                   st);
        bound_case(ms, schema, keys, n,
                   integer ? json_integer((json_int_t)m + 1) : json_real(m + d), "hi-out", st);
    }
    if ((b = json_object_get(s, "exclusiveMaximum"))) {
        double m = json_number_value(b);
        double d = fmax(fabs(m) * 1e-9, 1e-12);
        bound_case(ms, schema, keys, n, json_real(m), "hi-out", st);
        bound_case(ms, schema, keys, n, json_real(m - d), "hi", st);
    }
}

static void test_schema(ms_ctx *ms, json_t *schema)
{
    qc_job d;
    qc_job_defaults(&d);
    json_t *v = qc_jobspec_to_json(&d);
    check(ms_validate(ms, schema, schema, v), "normalised defaults fit job.schema.json %s",
          ms->where);
    int nd = 0;
    schema_vs_defaults(schema, v, "", &nd);
    check(nd >= 70, "schema defaults compared: %d", nd);
    json_decref(v);

    int nomit = 0;
    test_omitted(schema, "", &nomit);
    check(nomit == 4, "omitted-when-default fields checked: %d", nomit);
    const char *shown[][2] = {
        {"{\"evaluation\": \"spectral\"}", "\"evaluation\":\"spectral\""},
        {"{\"road\": {\"realisations\": 3}}", "\"realisations\":3"},
        {"{\"uq\": {\"method\": \"unscented\"}}",
         "\"uq\":{\"method\":\"unscented\",\"step\":0.001,\"k\":1.0,\"kappa\":-4.0}"},
        {"{\"uq\": {\"k\": 2}}", "\"uq\":{\"method\":\"taylor\",\"step\":0.001,\"k\":2.0"},
        {"{\"outputs\": {\"response\": true}}",
         "\"outputs\":{\"response\":true,\"second_order\":false}"},
    };
    for (size_t i = 0; i < sizeof shown / sizeof shown[0]; i++) {
        qc_job j;
        int ok = parse(shown[i][0], &j, NULL) == 0;
        json_t *r = ok ? qc_jobspec_to_json(&j) : NULL;
        char *got = r ? json_dumps(r, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
        check(got && strstr(got, shown[i][1]), "%s renders %s", shown[i][0], shown[i][1]);
        check(r && ms_validate(ms, schema, schema, r), "%s normalised fits the schema %s",
              shown[i][0], ms->where);
        free(got);
        json_decref(r);
        qc_job_clear(&j);
    }

    json_t *empty = json_object();
    check(ms_validate(ms, schema, schema, empty), "{} fits the schema");
    json_decref(empty);

    bstats st = {0, 0, 0};
    const char *keys[8];
    schema_bounds(ms, schema, schema, keys, 0, &st);
    check(st.cases > 300, "schema bound cases: %d (%d agree, %d explained exceptions)", st.cases,
          st.agree, st.exceptions);
    check(st.exceptions == (int)(sizeof schema_exceptions / sizeof schema_exceptions[0]),
          "every listed exception was exercised (%d)", st.exceptions);

    /* What the hand-written parts of the schema say, the parser does too. */
    const char *cases[][2] = {
        {"{\"dimensions\": 5}", "0"},
        {"{\"dimensions\": null}", "1"},
        {"{\"problem\": \"zdt3\", \"dimensions\": 5}", "1"},
        {"{\"problem\": \"zdt3\", \"dimensions\": 101}", "0"},
        {"{\"utility_weights\": [0, 0]}", "0"},
        {"{\"utility_weights\": [0, 1]}", "1"},
        {"{\"utility_weights\": [1, 2, 3]}", "0"},
        {"{\"bounds\": {\"css\": [0, 5]}}", "0"},
        {"{\"bounds\": {\"kss\": [10, 100000000]}}", "1"},
        {"{\"road\": {\"lines\": []}}", "0"},
        {"{\"road\": {\"lines\": [{\"n\": 1, \"amplitude\": 0}]}}", "0"},
        {"{\"road\": {\"profile\": {\"dx\": 1}}}", "0"},
        {"{\"road\": {\"lines\": null, \"profile\": null}}", "1"},
        {"{\"speed\": 1, \"road\": {\"duration\": 1, \"lines\": [{\"n\": 1, \"amplitude\": 0, "
         "\"phase\": 0}], \"profile\": {\"dx\": 1, \"z\": [0, 0]}}}",
         "0"},
        {"{\"name\": 3}", "0"},
        {"{\"conventions\": {}}", "1"},
        {"{\"conventions\": []}", "0"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        json_t *doc = json_loads(cases[i][0], 0, NULL);
        int want = cases[i][1][0] == '1';
        int sok = ms_validate(ms, schema, schema, doc);
        qc_job j;
        int pok = parse(cases[i][0], &j, NULL) == 0;
        qc_job_clear(&j);
        check(sok == want && pok == want, "schema (%d) and parser (%d) on %s", sok, pok,
              cases[i][0]);
        json_decref(doc);
    }
}

/* ------------------------------------------------------------------------ */
/* "constraints" (issue 20 section 2)                                        */

static void test_constraints(void)
{
    qc_job j;
    expect_ok("two constraints",
              "{\"constraints\": [{\"output\": \"ws_max\", \"max\": 0.25, \"reliability\": 0.95}, "
              "{\"output\": \"dtl\", \"max\": 0.08}]}",
              &j);
    check(j.ncons == 2 && j.cons[0].output == QC_OUT_WS_MAX && j.cons[0].max == 0.25 &&
              j.cons[0].reliability == 0.95 && j.cons[1].output == QC_OUT_DTL &&
              j.cons[1].max == 0.08 && j.cons[1].reliability == 0.9,
          "constraints parsed, reliability defaults to 0.9");
    check(j.ws_crit == 0.25 && j.reliability == 0.95,
          "ws_crit and reliability follow the first ws_max entry");
    round_trip("constraints", &j);
    char *s = dump(&j);
    check(s && strstr(s, "\"constraints\":[{\"output\":\"ws_max\",\"max\":0.25,"
                         "\"reliability\":0.95},{\"output\":\"dtl\",\"max\":0.08,"
                         "\"reliability\":0.9}]") != NULL,
          "constraints rendered in the normalised job");
    free(s);
    json_t *cv = qc_jobspec_conventions(&j);
    const char *note =
        json_string_value(json_object_get(json_object_get(cv, "constraint"), "note"));
    check(note && strstr(note, "This job has \"constraints\""),
          "the conventions' constraint note speaks of the list");
    json_decref(cv);
    qc_job_clear(&j);

    qc_job d;
    qc_job_defaults(&d);
    s = dump(&d);
    check(s && !strstr(s, "constraints") && !strstr(s, "This job has"),
          "a job without constraints renders no constraints key and the paper's note");
    free(s);

    expect_ok(
        "every output",
        "{\"road\": {\"duration\": 2}, \"constraints\": [{\"output\": \"ws_max\", \"max\": 1}, "
        "{\"output\": \"dtl\", \"max\": 1}, {\"output\": \"dtl_max\", \"max\": 1}, "
        "{\"output\": \"liftoff\", \"max\": 1}, {\"output\": \"aw\", \"max\": 1}, "
        "{\"output\": \"vdv\", \"max\": 1}, {\"output\": \"mtvv\", \"max\": 1}, "
        "{\"output\": \"crest\", \"max\": 9}]}",
        &j);
    check(j.ncons == 8 && j.cons[7].output == QC_OUT_CREST, "eight constraints, in order");
    round_trip("eight constraints", &j);
    qc_job_clear(&j);
    expect_ok("without a ws_max entry, the pair keeps its defaults",
              "{\"ws_crit\": 0.3, \"constraints\": [{\"output\": \"dtl\", \"max\": 0.1}]}", &j);
    check(j.ws_crit == 0.3 && j.reliability == 0.9, "defaults kept");
    qc_job_clear(&j);
    expect_ok("a consistent pair",
              "{\"ws_crit\": 0.28, \"reliability\": 0.95, \"constraints\": [{\"output\": "
              "\"ws_max\", \"max\": 0.28, \"reliability\": 0.95}]}",
              NULL);

    EXPECT("empty list", "{\"constraints\": []}", "/constraints\tmust be a list of 1 to 8");
    EXPECT("not a list", "{\"constraints\": {\"output\": \"dtl\"}}",
           "/constraints\tmust be a list");
    EXPECT("nine",
           "{\"constraints\": [{\"output\":\"dtl\",\"max\":1},{\"output\":\"dtl\",\"max\":1},"
           "{\"output\":\"dtl\",\"max\":1},{\"output\":\"dtl\",\"max\":1},{\"output\":\"dtl\","
           "\"max\":1},{\"output\":\"dtl\",\"max\":1},{\"output\":\"dtl\",\"max\":1},"
           "{\"output\":\"dtl\",\"max\":1},{\"output\":\"dtl\",\"max\":1}]}",
           "/constraints\tmust be a list of 1 to 8");
    EXPECT("unknown output", "{\"constraints\": [{\"output\": \"comfort\", \"max\": 1}]}",
           "/constraints/0/output\tmust be one of");
    EXPECT("missing fields", "{\"constraints\": [{\"reliability\": 0.9}]}",
           "/constraints/0/output\tis required", "/constraints/0/max\tis required");
    EXPECT("bad max and reliability",
           "{\"constraints\": [{\"output\": \"dtl\", \"max\": 1}, {\"output\": \"liftoff\", "
           "\"max\": 2, \"reliability\": 0.3}]}",
           "/constraints/1/max\tmust be > 0 and <= 1",
           "/constraints/1/reliability\tmust be >= 0.5");
    EXPECT("negative max", "{\"constraints\": [{\"output\": \"aw\", \"max\": -1}]}",
           "/constraints/0/max\tmust be > 0");
    EXPECT("unknown key", "{\"constraints\": [{\"output\": \"aw\", \"max\": 1, \"min\": 0}]}",
           "/constraints/0/min\tunknown field");
    EXPECT("not an object", "{\"constraints\": [3]}", "/constraints/0\tmust be an object");
    EXPECT("spectral mtvv",
           "{\"evaluation\": \"spectral\", \"constraints\": [{\"output\": \"mtvv\", \"max\": 1}]}",
           "/constraints/0/output\tno spectral form");
    EXPECT("mtvv on a short road",
           "{\"road\": {\"duration\": 0.5}, \"constraints\": [{\"output\": \"mtvv\", \"max\": 1}]}",
           "/constraints/0/output\tmtvv needs road.duration >= 1 s");
    EXPECT("zdt", "{\"problem\": \"zdt1\", \"constraints\": [{\"output\": \"aw\", \"max\": 1}]}",
           "/constraints\tonly for the suspension problem");
    EXPECT("inconsistent ws_crit",
           "{\"ws_crit\": 0.25, \"constraints\": [{\"output\": \"ws_max\", \"max\": 0.3}]}",
           "/ws_crit\tmust equal /constraints/0/max (0.3) when both are given");
    EXPECT("inconsistent reliability",
           "{\"reliability\": 0.95, \"constraints\": [{\"output\": \"dtl\", \"max\": 0.1}, "
           "{\"output\": \"ws_max\", \"max\": 0.3}]}",
           "/reliability\tmust equal /constraints/1/reliability (0.9)");
    EXPECT("ws_crit beside a list without ws_max",
           "{\"ws_crit\": 0.2, \"constraints\": [{\"output\": \"dtl\", \"max\": 0.1}]}",
           "/ws_crit\tconstrains nothing beside /constraints");
}

int main(void)
{
    test_defaults();
    test_constraints();
    test_types();
    test_ranges();
    test_unknown_fields();
    test_cross_rules();
    test_evaluation_rules();
    test_peak_floor();
    test_syntax();
    test_many_errors();
    test_fields();
    test_round_trips();

    ms_ctx ms = {.ndocs = 0};
    json_t *schema = ms_load(QCAR_SOURCE_DIR "/schema/job.schema.json");
    check(schema != NULL, "schema/job.schema.json loads");
    if (schema) {
        ms_add(&ms, schema);
        test_schema(&ms, schema);
        test_fixtures(&ms, schema);
    }
    json_decref(schema);
    return check_summary("test_jobspec");
}
