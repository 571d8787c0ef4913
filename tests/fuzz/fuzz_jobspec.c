/*
 * fuzz_jobspec.c - libFuzzer target: the job-document parser and validator
 * (qc_jobspec_parse) and the normalised rendering (qc_jobspec_to_json).
 *
 * Oracles, beyond the sanitizers (ASan, UBSan, LeakSanitizer):
 * - every error has a path and a message that are valid UTF-8 (they go into
 *   problem+json answers, and jansson refuses anything else), at most
 *   QC_JOBSPEC_MAX_ERRORS of them;
 * - a document that parses renders to a document that parses again, and
 *   renders to the same bytes (the round trip jobspec.h promises);
 * - parsing the same JSON through qc_jobspec_from_json agrees with
 *   qc_jobspec_parse whenever jansson accepts the text without duplicates.
 * A broken oracle calls abort(), which libFuzzer reports as a crash.
 *
 * Built with -fsanitize=fuzzer (QCAR_SANITIZER=fuzzer) it is a fuzzer; in
 * every other build it links tests/fuzz/driver.c and replays the regression
 * inputs of tests/fuzz/regress/jobspec under ctest.
 */
#include "jobspec.h"

#include <jansson.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_jobspec: oracle failed: %s\n", what);
        abort();
    }
}

static void check_errors(const qc_spec_errors *e)
{
    check(e->n <= QC_JOBSPEC_MAX_ERRORS, "error count within the cap");
    json_t *j = qc_spec_errors_json(e);
    check(j != NULL && json_array_size(j) == e->n, "errors render to JSON");
    for (size_t i = 0; i < e->n; i++) {
        json_t *x = json_array_get(j, i);
        check(json_is_string(json_object_get(x, "path")), "error path is valid UTF-8");
        check(json_is_string(json_object_get(x, "message")), "error message is valid UTF-8");
        check(e->e[i].message[0] != '\0', "error message is not empty");
    }
    json_decref(j);
}

static char *render(const qc_job *job)
{
    json_t *j = qc_jobspec_to_json(job);
    check(j != NULL, "qc_jobspec_to_json");
    char *t = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(j);
    check(t != NULL, "json_dumps of the normalised job");
    return t;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > (1u << 20)) /* the daemon's body cap */
        return 0;
    static qc_spec_errors errs, errs2;
    qc_job job, job2;
    int rc = qc_jobspec_parse((const char *)data, size, &job, &errs);
    if (rc != 0) {
        check(errs.n > 0, "a refused document names at least one error");
        check_errors(&errs);
    } else {
        char *t1 = render(&job);
        check(qc_jobspec_parse(t1, strlen(t1), &job2, &errs2) == 0,
              "the normalised document parses");
        char *t2 = render(&job2);
        if (strcmp(t1, t2) != 0) {
            fprintf(stderr, "first:  %s\nsecond: %s\n", t1, t2);
            check(0, "rendering is stable (parse(render(job)) renders the same bytes)");
        }
        free(t1);
        free(t2);
        qc_job_clear(&job2);
        qc_job_clear(&job);
    }
    /* The already-parsed path (POST /api/v1/evaluate's "job", submit). */
    json_error_t jerr;
    json_t *doc = json_loadb((const char *)data, size, JSON_REJECT_DUPLICATES, &jerr);
    if (doc) {
        int rc2 = qc_jobspec_from_json(doc, &job2, &errs2);
        if (rc2 != 0)
            check_errors(&errs2);
        else
            qc_job_clear(&job2);
        check((rc2 == 0) == (rc == 0), "qc_jobspec_from_json agrees with qc_jobspec_parse");
        json_decref(doc);
    }
    return 0;
}
