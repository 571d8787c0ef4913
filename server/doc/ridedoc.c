/*
 * ridedoc.c - the ride figures as JSON (see ridedoc.h). Non-finite numbers
 * render as null, as everywhere in the documents.
 */
#include "ridedoc.h"

#include <math.h>
#include <stdio.h>

#include "jsonw.h"
#include "uq.h"

int qc_ride_hours_present(const qc_job *job)
{
    return job->exposure_hours != QC_RIDEDOC_HOURS;
}

int qc_ride_present(const qc_job *job)
{
    return job->outputs.ride;
}

static int set(json_t *o, const char *key, json_t *v)
{
    return v ? json_object_set_new(o, key, v) : -1;
}

int qc_ridedoc_figures(json_t *obj, const qc_ride_result *r, double aw, double hours)
{
    int bad = 0;
    for (int i = 0; i < QC_RIDE_N; i++)
        bad |= set(obj, qc_ride_name(i), qcd_json_real(r->at_mean.v[i]));
    bad |= set(obj, "static_load", qcd_json_real(r->fs));
    json_t *iso = json_object(), *comfort = json_array(), *health = json_object();
    if (!iso || !comfort || !health) {
        json_decref(iso);
        json_decref(comfort);
        json_decref(health);
        return -1;
    }
    const char *labels[2];
    int n = qc_ride_comfort(aw, labels);
    for (int i = 0; i < n; i++)
        bad |= json_array_append_new(comfort, json_string(labels[i]));
    double lo, hi;
    const char *reading = qc_ride_health(aw, hours, &lo, &hi);
    json_t *zone = json_array();
    bad |= zone == NULL;
    if (zone) {
        bad |= json_array_append_new(zone, qcd_json_real(lo));
        bad |= json_array_append_new(zone, qcd_json_real(hi));
    }
    bad |= set(health, "exposure_hours", qcd_json_real(hours));
    bad |= set(health, "zone", zone);
    bad |= set(health, "reading", reading ? json_string(reading) : json_null());
    bad |= set(iso, "comfort", comfort);
    bad |= set(iso, "health", health);
    bad |= set(obj, "iso2631", iso);
    return bad ? -1 : 0;
}

int qc_ridedoc_moments(json_t *obj, const qc_ride *mean, const qc_ride *std)
{
    int bad = 0;
    for (int i = 0; i < QC_RIDE_N; i++) {
        char key[32];
        snprintf(key, sizeof key, "%s_mean", qc_ride_name(i));
        bad |= set(obj, key, qcd_json_real(mean->v[i]));
        snprintf(key, sizeof key, "%s_std", qc_ride_name(i));
        bad |= set(obj, key, qcd_json_real(std->v[i]));
    }
    return bad ? -1 : 0;
}

int qc_ridedoc_shares(json_t *obj, const double imp[QC_RIDE_N][QC_NX])
{
    static const char *const xk[QC_NX] = {"ms", "mc", "kp1", "css", "kss", "cs1", "ks1"};
    int bad = 0;
    for (int f = 0; f < QC_RIDE_N; f++) {
        json_t *o = json_object();
        if (!o)
            return -1;
        for (int i = 0; i < QC_NX; i++)
            bad |= set(o, xk[i], qcd_json_real(imp[f][i]));
        bad |= set(obj, qc_ride_name(f), o);
    }
    return bad ? -1 : 0;
}

static json_t *longs(const long *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++)
        if (json_array_append_new(a, json_integer(v[i]))) {
            json_decref(a);
            return NULL;
        }
    return a;
}

static json_t *reals(const double *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++)
        if (json_array_append_new(a, qcd_json_real(v[i]))) {
            json_decref(a);
            return NULL;
        }
    return a;
}

int qc_ridedoc_histograms(json_t *obj, const qc_ride_result *r)
{
    int bad = 0;
    for (int f = 0; f < QC_RIDE_N; f++) {
        if (!r->edges[f] || !r->hist[f] || r->bins < 1) {
            bad |= set(obj, qc_ride_name(f), json_null());
            continue;
        }
        json_t *h = json_object();
        if (!h)
            return -1;
        bad |= set(h, "edges", reals(r->edges[f], (size_t)r->bins + 1));
        bad |= set(h, "counts", longs(r->hist[f], (size_t)r->bins));
        bad |= set(obj, qc_ride_name(f), h);
    }
    return bad ? -1 : 0;
}

int qc_ridedoc_tyre_curve(json_t *response, const qc_job *job, const double design[QC_NDESIGN])
{
    const json_t *f = json_object_get(response, "f");
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(job, design, mu, sd);
    double fs = qc_ride_static_load(job->model.m1, job->model.g, mu);
    json_t *a = json_array();
    if (!a || !json_is_array(f)) {
        json_decref(a);
        return -1;
    }
    for (size_t k = 0; k < json_array_size(f); k++) {
        double re, im, v = NAN;
        if (qc_ride_tyre_transfer(mu, job->model.m1, job->model.cp1,
                                  json_real_value(json_array_get(f, k)), &re, &im) == 0)
            v = hypot(re, im) / fs;
        if (json_array_append_new(a, qcd_json_real(v))) {
            json_decref(a);
            return -1;
        }
    }
    return set(response, "tyre", a);
}
