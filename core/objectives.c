/*
 * objectives.c - the robust phase's two objectives (see objectives.h).
 */
#include "objectives.h"

#include <stdio.h>
#include <string.h>

#include "constraints.h"

static const char *const stat_names[] = {"mean", "std", "variance"};

int qc_obj_is_default(const qc_job *job)
{
    return job->objectives[0].output == QC_OUT_AW && job->objectives[0].stat == QC_STAT_MEAN &&
           job->objectives[1].output == QC_OUT_AW && job->objectives[1].stat == QC_STAT_VARIANCE;
}

int qc_ride_needed(const qc_job *job)
{
    if (qc_cons_needs_ride(job))
        return 1;
    for (int o = 0; o < 2; o++)
        if (qc_output_ride(job->objectives[o].output) >= 0)
            return 1;
    return 0;
}

const char *qc_stat_name(int s)
{
    return s >= 0 && s < 3 ? stat_names[s] : NULL;
}

int qc_stat_by_name(const char *s)
{
    for (int i = 0; s && i < 3; i++)
        if (strcmp(s, stat_names[i]) == 0)
            return i;
    return -1;
}

char *qc_obj_name(const qc_objective *o, char *buf, size_t len)
{
    const char *out = qc_output_name(o->output), *st = qc_stat_name((int)o->stat);
    snprintf(buf, len, "%s_%s", out ? out : "?", st ? st : "?");
    return buf;
}

char *qc_obj_unit(const qc_objective *o, char *buf, size_t len)
{
    const char *u = qc_output_unit(o->output);
    if (o->stat == QC_STAT_VARIANCE && *u)
        snprintf(buf, len, "(%s)^2", u);
    else
        snprintf(buf, len, "%s", u);
    return buf;
}

void qc_obj_values(const qc_job *job, const qc_ensemble *e, const double mu[QC_NX],
                   const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first,
                   const qc_moments *m, double f[2])
{
    for (int o = 0; o < 2; o++) {
        double mean, std;
        qc_cons_output_moments(job, e, mu, sd, n, ride, first, m, job->objectives[o].output, &mean,
                               &std);
        switch (job->objectives[o].stat) {
        case QC_STAT_MEAN:
            f[o] = mean;
            break;
        case QC_STAT_STD:
            f[o] = std;
            break;
        default:
            f[o] = std * std;
            break;
        }
    }
}
