/*
 * job.h - the job: every input of one robust-design run, as a plain struct.
 *
 * server/jobspec fills it from JSON (defaults first, then the user's fields)
 * and validates it; core/ only reads it. qc_job_defaults() gives the paper's
 * case (NUMERICS.md section 6). The struct owns its two variable-size arrays
 * (road.lines, road.profile.z); release them with qc_job_clear().
 *
 * Design variables are always in the order QC_CSS, QC_KSS, QC_CS1, QC_KS1;
 * the uncertain vector is (ms, mc, kp1, css, kss, cs1, ks1), QC_X_*.
 */
#ifndef QC_JOB_H
#define QC_JOB_H

#include <stddef.h>
#include <stdint.h>

#include "qc_limits.h"

enum { QC_CSS = 0, QC_KSS = 1, QC_CS1 = 2, QC_KS1 = 3, QC_NDESIGN = 4 };
enum {
    QC_X_MS = 0,
    QC_X_MC = 1,
    QC_X_KP1 = 2,
    QC_X_CSS = 3,
    QC_X_KSS = 4,
    QC_X_CS1 = 5,
    QC_X_KS1 = 6,
    QC_NX = 7
};

typedef enum qc_problem {
    QC_PROBLEM_SUSPENSION = 0,
    QC_PROBLEM_ZDT1 = 1,
    QC_PROBLEM_ZDT2 = 2,
    QC_PROBLEM_ZDT3 = 3,
    QC_PROBLEM_ZDT4 = 4,
    QC_PROBLEM_ZDT6 = 6
} qc_problem;

typedef enum qc_amplitude {
    QC_AMPLITUDE_PAPER = 0, /* A_i = sqrt(Gd * dn): eq. 2 as printed */
    QC_AMPLITUDE_ISO = 1    /* A_i = sqrt(2 Gd * dn): variance = PSD integral */
} qc_amplitude;

typedef enum qc_ws_reference {
    QC_WS_UNLOADED = 0,   /* working space counts the static deflection (ms+mc)g/ks1 */
    QC_WS_EQUILIBRIUM = 1 /* travel about static equilibrium */
} qc_ws_reference;

typedef enum qc_weighting {
    QC_WEIGHTING_FILTER = 0, /* ISO 2631-1 Annex A filter, bilinear at fs = 1/dt */
    QC_WEIGHTING_BANDS = 1   /* paper eq. 4: one-third-octave bands, Table 3 factors */
} qc_weighting;

/* How one design is evaluated (issue 11): the paper's time-domain Newmark
 * simulation on the job's road(s), or the stationary random-vibration
 * response computed line by line from the road's spectrum. */
typedef enum qc_evaluation {
    QC_EVALUATION_TIME = 0,    /* Newmark on road.realisations road(s) (the paper) */
    QC_EVALUATION_SPECTRAL = 1 /* closed-form stationary response, peak-factor ws_max */
} qc_evaluation;

/* Moment estimate of a robust evaluation; every method simulates the same
 * 15 points: the mean, then mu + h_i e_i, mu - h_i e_i for each variable
 * (uq.h, qc_uq_offsets gives the h_i of each method). */
typedef enum qc_uq_method {
    QC_UQ_TAYLOR = 0,       /* first-order Taylor, h_i = step |mu_i| (the paper) */
    QC_UQ_TAYLOR_SIGMA = 1, /* central differences over h_i = k sigma_i */
    QC_UQ_UNSCENTED = 2     /* unscented transform, h_i = sqrt(n + kappa) sigma_i */
} qc_uq_method;

typedef enum qc_sampling {
    QC_SAMPLING_LHS = 0,   /* Latin hypercube */
    QC_SAMPLING_RANDOM = 1 /* plain independent draws */
} qc_sampling;

/* Which roads the Monte Carlo samples (validation and verification) run on. */
typedef enum qc_mc_roads {
    QC_ROADS_JOB = 0,  /* every sample on the job's road, the one the optimizers saw */
    QC_ROADS_FRESH = 1 /* each sample on a road from a pool of realisations never used
                          by the optimizers (core/roadpool.h) */
} qc_mc_roads;

typedef struct qc_road_line {
    double n;         /* spatial frequency, cycle/m */
    double amplitude; /* m */
    double phase;     /* rad */
} qc_road_line;

typedef struct qc_road_spec {
    double duration; /* T, s */
    uint64_t seed;   /* phases of the synthesised road */
    qc_amplitude amplitude;
    int realisations; /* K road realisations (time domain); 1 = the paper's one road */
    char road_class;  /* 'A'..'H'; sets psd.gd_n0 unless psd.gd_n0_set */
    double speed;     /* m/s */
    struct {
        double gd_n0; /* m^3, class value when !gd_n0_set */
        int gd_n0_set;
        double n0, w1, w2, n_min, n_max;
        int lines;
    } psd;
    qc_road_line *lines; /* explicit lines (owned), or NULL */
    size_t nlines;
    struct {
        double dx;
        double *z; /* owned, or NULL */
        size_t n;
    } profile;
} qc_road_spec;

typedef struct qc_normal_spec {
    double mean, std;
} qc_normal_spec;

/* The multi-objective optimizer of the robust phase (robust.algorithm;
 * core/mo.h runs whichever is chosen). Numbers are appended, never reused. */
typedef enum qc_algorithm {
    QC_ALG_MOQPSO = 0,  /* the paper's MOQPSO (core/moqpso.c, variant 0): what {} runs */
    QC_ALG_MOQPSO2 = 1, /* the improved MOQPSO (core/moqpso.c, variant 2) */
    QC_ALG_NSGA2 = 2    /* NSGA-II (Deb et al. 2002, core/nsga2.c) */
} qc_algorithm;

/* The robust optimizer's settings. particles is the swarm or the population
 * size whatever the algorithm; budget is always in simulations; beta_min ..
 * cluster_tol and archive are read by MOQPSO only. */
typedef struct qc_moqpso_spec {
    int particles;
    long budget; /* simulations */
    double beta_min, beta_max;
    double guide_perc, guide_prox, extreme_guide;
    double mutation;
    double cluster_tol;
    int archive;
    qc_algorithm algorithm; /* default QC_ALG_MOQPSO (0), so a zeroed spec is the paper's */
} qc_moqpso_spec;

typedef struct qc_pso_spec {
    int particles;
    long budget; /* simulations */
    double inertia, c1, c2;
    double turbulence, turbulence_decay;
    double tol;
    int tol_window; /* iterations over which the relative change must stay < tol */
    int stall;      /* iterations without pbest improvement that trigger turbulence */
} qc_pso_spec;

/* One chance constraint of "constraints" (core/constraints.h): P(output <=
 * max) >= reliability; output is a qc_output. */
typedef struct qc_constraint {
    int output;
    double max;
    double reliability;
} qc_constraint;

/* One objective of the robust phase ("robust.objectives", core/objectives.h):
 * a statistic of an output over the uncertain parameters; output is a
 * qc_output (constraints.h). Numbers are appended, never reused. */
typedef enum qc_stat { QC_STAT_MEAN = 0, QC_STAT_STD = 1, QC_STAT_VARIANCE = 2 } qc_stat;

typedef struct qc_objective {
    int output;
    qc_stat stat;
} qc_objective;

/* "preset" (server/doc/preset.h): which one the document named, a record
 * only (the fields it expanded into are the job's). */
enum { QC_PRESET_NONE = 0, QC_PRESET_PAPER = 1, QC_PRESET_RECOMMENDED = 2 };

typedef struct qc_job {
    char name[QC_MAX_NAME + 1];
    int preset; /* QC_PRESET_*; rendering only, not in the job's hash */
    qc_problem problem;
    int dimensions; /* benchmark problems: decision variables (0 = standard) */

    double bounds_lo[QC_NDESIGN], bounds_hi[QC_NDESIGN];
    double cv;                     /* design-variable coefficient of variation */
    double design_std[QC_NDESIGN]; /* absolute sigma overriding cv; 0 = use cv */
    double ws_crit;                /* m */
    double reliability;            /* required P(ws_max <= ws_crit) */
    /* "constraints" (ncons 0: the paper's single ws_max constraint above;
     * else these, and ws_crit/reliability only describe a ws_max entry). */
    int ncons;
    qc_constraint cons[QC_MAX_CONSTRAINTS];
    qc_ws_reference ws_reference;
    qc_weighting weighting;
    qc_evaluation evaluation;
    uint64_t seed; /* optimizers and Monte Carlo */

    qc_road_spec road;

    struct {
        double dt;  /* s */
        double m1;  /* kg */
        double cp1; /* N s/m */
        double g;   /* m/s^2, for the static deflection */
    } model;

    qc_normal_spec ms, mc, kp1; /* uncertain parameters */
    double taylor_step;         /* relative central-difference step (also uq.step) */
    struct {
        qc_uq_method method;
        double k;     /* taylor_sigma: offsets k sigma_i */
        double kappa; /* unscented: offsets sqrt(QC_NX + kappa) sigma_i */
    } uq;

    double nominal[QC_NDESIGN]; /* reference design */

    qc_moqpso_spec robust;
    qc_pso_spec deterministic;

    struct {
        long samples;
        qc_sampling sampling;
        int bins;
        qc_mc_roads roads;
        int road_pool; /* realisations in the fresh-road pool */
    } monte_carlo;

    /* Verification of design A before it is chosen (robust.verify): the
     * `candidates` best-utility feasible front designs each get a
     * `samples`-sample Monte Carlo, and A is the best one that keeps its
     * target; when none does, up to `rounds` - 1 more rounds verify the next
     * `candidates` front designs (at most QC_MAX_CANDIDATES in all).
     * candidates = 0: off (the paper's case). */
    struct {
        int candidates;
        long samples;
        int rounds;
    } verify;

    /* The robust phase's two objectives; the default is the paper's
     * (aw mean, aw variance). */
    qc_objective objectives[2];

    double utility_weights[2];
    /* How design A is chosen from the front: 0 = the paper's UF = w1 f1 + w2 f2
     * on the raw objectives (as printed; reproduces Table 2), 1 = each
     * objective first scaled to [0, 1] over the front. */
    int utility_normalise;

    /* The daily exposure of the designs' ISO 2631-1 Annex B reading, h
     * (rendering only: not in the job's hash). */
    double exposure_hours;

    /* Extra outputs of the result document (rendering only, opt-in so that
     * the paper's document keeps its bytes). */
    struct {
        int response;     /* frequency responses and modes of the three designs */
        int second_order; /* second-order means in every moment block */
        int ride;         /* the ride figures (ride.h) of the three designs (docs/ride.md) */
    } outputs;
} qc_job;

/* Fill *job with the paper's case (every default of ARCHITECTURE.md). */
void qc_job_defaults(qc_job *job);

/* Release the arrays the job owns and leave it as qc_job_defaults() made it
 * without them. Safe on a job that owns nothing. */
void qc_job_clear(qc_job *job);

/* Deep copy: *dst receives its own arrays. Returns QC_OK or QC_ENOMEM (then
 * *dst owns nothing). */
int qc_job_copy(qc_job *dst, const qc_job *src);

/* Number of time steps N = round(T/dt); the record has N+1 samples. */
long qc_job_steps(const qc_job *job);

/* ISO 8608 geometric-mean Gd(n0) of a class 'A'..'H' (m^3), or 0 for another
 * letter. */
double qc_road_class_gd(char road_class);

/* Hash of every input field, so that a checkpoint is never resumed under
 * another job (core/pipeline.c). */
uint64_t qc_job_hash(const qc_job *job);

/* Number of decision variables of the job's problem (4 for the suspension). */
int qc_job_nvars(const qc_job *job);

#endif
