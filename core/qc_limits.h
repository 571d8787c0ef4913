/*
 * qc_limits.h - every documented input limit, in one place.
 *
 * The job-spec validator refuses values past these (it never clamps), and the
 * core functions check them again so that a caller that bypasses validation
 * still gets QC_ELIMIT instead of an unbounded allocation. docs/operations.md ("Limits and
 * hardening") and schema/job.schema.json state the same numbers.
 */
#ifndef QC_LIMITS_H
#define QC_LIMITS_H

#define QC_MAX_STEPS        200000   /* time steps per simulation, round(T/dt) */
#define QC_MAX_LINES        20000    /* spectral lines of a road */
#define QC_MAX_PROFILE      200000   /* points of a sampled road profile */
#define QC_MAX_PARTICLES    1000     /* particles of either optimizer */
#define QC_MAX_BUDGET       20000000 /* simulations per optimizer */
#define QC_MAX_MC_SAMPLES   1000000  /* Monte Carlo samples per design */
#define QC_MAX_BINS         1000     /* histogram bins */
#define QC_MAX_ARCHIVE      1000     /* MOQPSO archive cap */
#define QC_MAX_DIMENSIONS   100      /* decision variables of a benchmark problem */
#define QC_MAX_NAME         200      /* bytes of a job name */
#define QC_MAX_REALISATIONS 64       /* road realisations of a time-domain job */
/* Road ensemble size: realisations x (steps + 1) samples kept in memory
 * (4 arrays of doubles each, about 128 MiB at the cap), and realisations x
 * lines x steps line-steps of synthesis (about 20 s at the cap). */
#define QC_MAX_ROAD_SAMPLES 4000000
#define QC_MAX_ROAD_WORK    2.0e10
#define QC_MAX_CANDIDATES   100 /* robust.verify.candidates */
#define QC_MAX_CONSTRAINTS  8   /* entries of "constraints" (constraints.h) */
#define QC_MAX_SCENARIOS    16  /* entries of "scenarios" (scenario.h) */
#define QC_MAX_SCEN_NAME    40  /* characters of a scenario's name */
#define QC_MIN_ROAD_POOL    16  /* monte_carlo.road_pool */
#define QC_MAX_ROAD_POOL    4096
/* Memory of one fresh-road pool: road_pool x round(duration/dt) x 16 bytes
 * (two doubles per step: the Newmark input sums S and D). 256 roads of 5 s
 * at dt = 1e-3 take 20.5 MB; the cap allows 256 roads up to 32768 steps. */
#define QC_MAX_POOL_BYTES (128.0 * 1024 * 1024)
/* Synthesis work of one pool: road_pool x lines x steps line-steps
 * (about 1.4 ns each on one core: 2e10 is about 30 s). */
#define QC_MAX_POOL_LINE_STEPS 2.0e10
/* Every standard-normal draw of the Monte Carlo samples is censored to
 * [-QC_SAMPLE_Z_MAX, QC_SAMPLE_Z_MAX]. With every relative deviation at most
 * 0.2 (cv, uncertain.*.std; checked by the job spec) a sample is then at
 * least (1 - 0.2 x 4.99) = 0.002 of its mean: always positive, at any sample
 * count. P(|Z| > 4.99) = 6.0e-7: the bound binds only in the outermost strata
 * of a Latin hypercube of more than ~10^5 samples (the paper's case, 10^4
 * samples, reaches 4.95 and is not changed by it). */
#define QC_SAMPLE_Z_MAX 4.99
#define QC_MAX_REL_STD  0.2
/* The same reach for the points of every uq method (uq.step, uq.k,
 * uq.kappa; qc_uq_reach): no point lies more than 0.998 of a variable's mean
 * below it, so each stays >= 0.002 x its mean, as every sample does. */
#define QC_MAX_POINT_REACH (QC_MAX_REL_STD * QC_SAMPLE_Z_MAX)
/* Whole-job work, in time steps simulated: (robust.budget + deterministic.budget
 * + 3 x (monte_carlo.samples + 15 K)) x round(duration/dt), K = road.realisations;
 * for zdt problems the steps factor is 1, for evaluation "spectral" the road's
 * lines. server/doc/jobspec.c refuses a job past it. */
#define QC_MAX_WORK_PER_SIMS 1.0e11
/* Road samples of all the scenarios' ensembles together (sum over the
 * time-domain scenarios of realisations x (steps + 1)): each scenario keeps
 * its own roads in memory, so 16 scenarios at the one-job cap would hold
 * 16 x QC_MAX_ROAD_SAMPLES. server/doc/scenario.c refuses a job past it. */
#define QC_MAX_SCEN_ROAD_SAMPLES (4.0 * QC_MAX_ROAD_SAMPLES)

#endif
