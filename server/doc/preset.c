/*
 * preset.c - the job presets (see preset.h).
 */
#include "preset.h"

#include <string.h>

/* Why these fields make the recommended setup (docs/trust.md has the
 * measurements): the spectral evaluation makes the design a property of
 * the road class, not of one road realisation (the same A for every
 * road.seed, and the paper's budgets buy the paper's iterations at 7.8x the
 * speed of a time-domain simulation); the unscented moments with
 * robust.verify keep Pf(A) at its target where first-order Taylor misses;
 * moqpso2 has the larger hypervolume on every ZDT problem; the Monte Carlo
 * on fresh time-domain roads validates on roads no optimizer saw. */
static const char *const recommended =
    "{\"evaluation\": \"spectral\", \"uq\": {\"method\": \"unscented\"},"
    " \"robust\": {\"algorithm\": \"moqpso2\", \"verify\": {}},"
    " \"monte_carlo\": {\"roads\": \"fresh\"}}";

static const char *const names[] = {NULL, "paper", "recommended"};

json_t *qcd_preset_fields(const char *name)
{
    if (name && strcmp(name, "paper") == 0)
        return json_object();
    if (name && strcmp(name, "recommended") == 0)
        return json_loads(recommended, 0, NULL);
    return NULL;
}

json_t *qcd_preset_expand(const json_t *doc, int *preset, qc_spec_errors *errs)
{
    *preset = QC_PRESET_NONE;
    const json_t *p = json_is_object(doc) ? json_object_get(doc, "preset") : NULL;
    if (!p)
        return NULL;
    const char *name = json_string_value(p);
    json_t *out = qcd_preset_fields(name);
    if (!out) {
        qc_spec_errors_add(errs, "/preset", "must be one of \"paper\", \"recommended\"");
        return NULL;
    }
    json_t *own = json_deep_copy(doc);
    if (!own || json_object_update_recursive(out, own)) {
        json_decref(own);
        json_decref(out);
        qc_spec_errors_add(errs, "/preset", "out of memory");
        return NULL;
    }
    json_decref(own);
    *preset = strcmp(name, "paper") == 0 ? QC_PRESET_PAPER : QC_PRESET_RECOMMENDED;
    return out;
}

int qcd_preset_present(const qc_job *job)
{
    return job->preset != QC_PRESET_NONE;
}

json_t *qcd_preset_emit(const void *base, const qc_job *job)
{
    (void)base;
    return json_string(names[job->preset == QC_PRESET_PAPER ? 1 : 2]);
}
