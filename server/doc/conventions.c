/*
 * conventions.c - the job's "conventions" block (jobspec.h,
 * qc_jobspec_conventions): every reading of the paper the job's settings
 * make, with its value and a note that says why, so that a result carries
 * its own interpretation (ARCHITECTURE.md; docs/guide.md, "The paper's
 * case"). Kept apart from the parser in jobspec.c: this is prose about the
 * numbers, not the document's rules.
 */
#include "consdoc.h"
#include "objectives.h"
#include "jobspec.h"
#include "jsonw.h"
#include "roadpool.h"
#include "spectral.h"
#include "uq.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define TAYLOR_SIMS QC_TAYLOR_POINTS /* simulations per robust evaluation: 1 + 2 x 7 */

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
    const char *pname = qc_jobspec_problem_name(j->problem);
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
    rc |= conv(o, "ks1_bounds", qcd_json_pair(j->bounds_lo[QC_KS1], j->bounds_hi[QC_KS1]),
               "The paper prints 10000 < ks1 < 20000, which leaves no feasible design (the static "
               "deflection alone is >= 0.395 m there, and the nominal 30000 lies outside it); the "
               "default is widened to 10000-40000 N/m.%s%s",
               ks1_default ? "" : " This job gives its own bounds.", unused);

    json_t *dv = json_object();
    int over = 0;
    for (int i = 0; dv && i < QC_NDESIGN; i++) {
        over |= j->design_std[i] > 0;
        if (json_object_set_new(dv, qc_jobspec_design_name(i),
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
        if (j->ride_spread || j->outputs.ride || qc_ride_needed(j))
            rc |=
                conv(o, "ride_spread", json_string(j->ride_spread ? "record" : "stationary"), "%s",
                     j->ride_spread
                         ? "Spectral ride figures of one road.duration record: dtl is the "
                           "stationary RMS of F_d / F_s, and the RMS over one T-second road "
                           "scatters about it with the variance of the mean square over T of "
                           "the lines with random phases (the sinc^2 difference-frequency "
                           "kernel, docs/ride.md), added to the parameters' spread of dtl "
                           "and, through liftoff = Phi(-1 / dtl), of liftoff; the Monte Carlo "
                           "draws each sample's dtl from it (lognormal, independent of the "
                           "ws_max draw)."
                         : "Spectral ride figures are their stationary values, with the "
                           "parameters' spread only: the RMS over one T-second road scatters "
                           "about dtl by about 8 % of it at the paper's 5 s, which a fresh-road "
                           "validation sees; \"ride_spread\": \"record\" adds that spread "
                           "(docs/ride.md).");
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
                   qc_jobspec_uq_name(j->uq.method), j->taylor_step);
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
