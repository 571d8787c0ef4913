/*
 * qcar_main.c - the command-line face of the pipeline:
 *
 *   qcar validate JOB.json            normalised job, or the errors (exit 2)
 *   qcar eval JOB.json [--design css=..,kss=..,cs1=..,ks1=..] [--taylor] [--mc N]
 *   qcar run JOB.json [--threads N] [--quiet]
 *   qcar bench [--json] [--threads N] [--quick]
 *
 * JOB.json may be "-" for standard input. The result documents are rendered
 * by server/result.c, the same code the daemon uses, so a job gives the same
 * bytes from `qcar run` and from the API (cost aside).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench.h"
#include "jobspec.h"
#include "model.h"
#include "evaluate.h"
#include "pipeline.h"
#include "pool.h"
#include "jsonw.h"
#include "result.h"
#include "uq.h"

#define MAX_JOB_BYTES (64u << 20)

static void usage(FILE *f)
{
    fputs("usage: qcar validate JOB.json\n"
          "       qcar eval JOB.json [--design css=V,kss=V,cs1=V,ks1=V] [--taylor] [--mc N]"
          " [--threads N]\n"
          "       qcar run JOB.json [--threads N] [--quiet]\n"
          "       qcar bench [--json] [--threads N] [--quick]\n"
          "JOB.json may be - for standard input.\n",
          f);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static char *read_all(const char *path, size_t *len)
{
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "qcar: %s: %s\n", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (n == cap) {
            if (cap >= MAX_JOB_BYTES) {
                fprintf(stderr, "qcar: %s: larger than %u bytes\n", path, MAX_JOB_BYTES);
                free(buf);
                buf = NULL;
                break;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t r = fread(buf + n, 1, cap - n, f);
        n += r;
        if (r == 0)
            break;
    }
    if (f != stdin)
        fclose(f);
    *len = n;
    return buf;
}

static void print_json(const json_t *v)
{
    char *s = qcd_json_dump(v);
    if (s) {
        fputs(s, stdout);
        free(s);
    }
}

/* Read and validate a job; on failure print the errors and return 2. */
static int load_job(const char *path, qc_job *job)
{
    size_t len;
    char *text = read_all(path, &len);
    if (!text)
        return 1;
    qc_spec_errors errs;
    int rc = qc_jobspec_parse(text, len, job, &errs);
    free(text);
    if (rc != 0) {
        for (size_t i = 0; i < errs.n; i++)
            fprintf(stderr, "qcar: %s: %s\n", errs.e[i].path[0] ? errs.e[i].path : "(document)",
                    errs.e[i].message);
        json_t *doc = json_pack("{s:o}", "errors", qc_spec_errors_json(&errs));
        print_json(doc);
        json_decref(doc);
        return 2;
    }
    return 0;
}

static int parse_threads(const char *s, int *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (*end || v < 1 || v > 256) {
        fprintf(stderr, "qcar: --threads must be 1..256\n");
        return -1;
    }
    *out = (int)v;
    return 0;
}

static int cmd_validate(int argc, char **argv)
{
    if (argc != 1) {
        usage(stderr);
        return 1;
    }
    qc_job job;
    int rc = load_job(argv[0], &job);
    if (rc)
        return rc;
    json_t *doc = qc_jobspec_to_json(&job);
    print_json(doc);
    json_decref(doc);
    qc_job_clear(&job);
    return 0;
}

static int parse_design(const char *s, double d[QC_NDESIGN])
{
    static const char *names[QC_NDESIGN] = {"css", "kss", "cs1", "ks1"};
    char *copy = strdup(s), *save = NULL;
    int seen = 0;
    for (char *tok = strtok_r(copy, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '=');
        int which = -1;
        if (eq) {
            *eq = 0;
            for (int i = 0; i < QC_NDESIGN; i++)
                if (strcmp(tok, names[i]) == 0)
                    which = i;
        }
        char *end = NULL;
        double v = eq ? strtod(eq + 1, &end) : NAN;
        if (which < 0 || !end || *end || !isfinite(v) || !(v > 0)) {
            fprintf(stderr,
                    "qcar: --design: '%s' is not NAME=VALUE with NAME one of css, kss, "
                    "cs1, ks1 and VALUE > 0\n",
                    tok);
            free(copy);
            return -1;
        }
        d[which] = v;
        seen |= 1 << which;
    }
    free(copy);
    (void)seen; /* names not given keep the job's nominal value */
    return 0;
}

static int cmd_eval(int argc, char **argv)
{
    const char *path = NULL, *design = NULL;
    int taylor = 0, threads = 1;
    long mc = 0;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--taylor") == 0) {
            taylor = 1;
        } else if (strcmp(argv[i], "--design") == 0 && i + 1 < argc) {
            design = argv[++i];
        } else if (strcmp(argv[i], "--mc") == 0 && i + 1 < argc) {
            char *end;
            mc = strtol(argv[++i], &end, 10);
            if (*end || mc < 2 || mc > QC_MAX_MC_SAMPLES) {
                fprintf(stderr, "qcar: --mc must be 2..%d\n", QC_MAX_MC_SAMPLES);
                return 1;
            }
        } else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
            if (parse_threads(argv[++i], &threads))
                return 1;
        } else if (!path) {
            path = argv[i];
        } else {
            usage(stderr);
            return 1;
        }
    }
    if (!path) {
        usage(stderr);
        return 1;
    }
    qc_job job;
    int rc = load_job(path, &job);
    if (rc)
        return rc;
    if (job.problem != QC_PROBLEM_SUSPENSION) {
        fprintf(stderr, "qcar: eval needs the suspension problem\n");
        qc_job_clear(&job);
        return 2;
    }
    double d[QC_NDESIGN];
    memcpy(d, job.nominal, sizeof d);
    if (design && parse_design(design, d)) {
        qc_job_clear(&job);
        return 1;
    }
    qc_pool *pool = threads > 1 ? qc_pool_create(threads) : NULL;
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_design_result res;
    qc_error err;
    rc = qc_evaluate_design(&job, &ex, d, taylor, mc, &res, &err);
    qc_pool_free(pool);
    if (rc != QC_OK) {
        fprintf(stderr, "qcar: %s%s%s\n", err.path, err.path[0] ? ": " : "", err.message);
        qc_job_clear(&job);
        return 2;
    }
    json_t *doc = qc_eval_to_json(&job, &res, taylor, mc);
    print_json(doc);
    json_decref(doc);
    qc_job_clear(&job);
    return 0;
}

static void progress_line(const qc_progress *g, int tty, double t0)
{
    if (tty) {
        int w = 30, fill = (int)(g->fraction * w + 0.5);
        fprintf(stderr, "\r%-13s [", qc_phase_name(g->phase));
        for (int i = 0; i < w; i++)
            fputc(i < fill ? '#' : '.', stderr);
        fprintf(stderr, "] %5.1f%% %ld/%ld sims %.1fs", 100 * g->fraction, g->simulations,
                g->budget, now_s() - t0);
        fflush(stderr);
    } else {
        fprintf(stderr, "progress phase=%s fraction=%.3f simulations=%ld budget=%ld\n",
                qc_phase_name(g->phase), g->fraction, g->simulations, g->budget);
    }
}

static int cmd_run(int argc, char **argv)
{
    const char *path = NULL;
    int threads = qc_pool_default_threads(), quiet = 0;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--quiet") == 0) {
            quiet = 1;
        } else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
            if (parse_threads(argv[++i], &threads))
                return 1;
        } else if (!path) {
            path = argv[i];
        } else {
            usage(stderr);
            return 1;
        }
    }
    if (!path) {
        usage(stderr);
        return 1;
    }
    qc_job job;
    int rc = load_job(path, &job);
    if (rc)
        return rc;
    qc_pool *pool = qc_pool_create(threads);
    if (!pool) {
        fprintf(stderr, "qcar: cannot start %d threads\n", threads);
        qc_job_clear(&job);
        return 1;
    }
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    double t0 = now_s(), last = 0;
    rc = qc_pipeline_create(&job, &ex, &p, &err);
    int tty = isatty(2);
    while (rc == QC_OK) {
        rc = qc_pipeline_step(p, &err);
        double t = now_s();
        if (!quiet && (t - last >= (tty ? 0.1 : 2.0) || rc != QC_CONTINUE)) {
            qc_progress g = qc_pipeline_progress(p);
            progress_line(&g, tty, t0);
            last = t;
        }
        if (rc == QC_CONTINUE)
            rc = QC_OK;
        else
            break;
    }
    if (!quiet && tty)
        fputc('\n', stderr);
    if (rc != QC_OK) {
        fprintf(stderr, "qcar: %s%s%s (%s)\n", err.path, err.path[0] ? ": " : "", err.message,
                qc_strerror(rc));
        qc_pipeline_free(p);
        qc_pool_free(pool);
        qc_job_clear(&job);
        return 2;
    }
    const qc_result *res = qc_pipeline_result(p);
    qc_cost cost = {
        .simulations = res->simulations, .wall_seconds = now_s() - t0, .threads = threads};
    json_t *doc = qc_result_to_json(&job, res, &cost);
    print_json(doc);
    /* The verdict goes to standard error as well, --quiet or not: the run
     * succeeded (exit 0), but a design is not what it claims. */
    json_t *warns = json_object_get(doc, "warnings");
    for (size_t i = 0; i < json_array_size(warns); i++) {
        json_t *w = json_array_get(warns, i);
        fprintf(stderr, "qcar: warning: %s: %s\n",
                json_string_value(json_object_get(w, "code")),
                json_string_value(json_object_get(w, "message")));
    }
    if (json_is_false(json_object_get(doc, "feasible")))
        fprintf(stderr, "qcar: the result says feasible: false\n");
    json_decref(doc);
    qc_pipeline_free(p);
    qc_pool_free(pool);
    qc_job_clear(&job);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 1;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "validate") == 0)
        return cmd_validate(argc - 2, argv + 2);
    if (strcmp(cmd, "eval") == 0)
        return cmd_eval(argc - 2, argv + 2);
    if (strcmp(cmd, "run") == 0)
        return cmd_run(argc - 2, argv + 2);
    if (strcmp(cmd, "bench") == 0)
        return qc_bench_main(argc - 2, argv + 2);
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("qcar %s\n", QCAR_VERSION);
        return 0;
    }
    usage(stderr);
    return 1;
}
