/*
 * qc_limits.h - every documented input limit, in one place.
 *
 * The job-spec validator refuses values past these (it never clamps), and the
 * core functions check them again so that a caller that bypasses validation
 * still gets QC_ELIMIT instead of an unbounded allocation. The README and
 * schema/job.schema.json state the same numbers.
 */
#ifndef QC_LIMITS_H
#define QC_LIMITS_H

#define QC_MAX_STEPS      200000   /* time steps per simulation, round(T/dt) */
#define QC_MAX_LINES      20000    /* spectral lines of a road */
#define QC_MAX_PROFILE    200000   /* points of a sampled road profile */
#define QC_MAX_PARTICLES  1000     /* particles of either optimizer */
#define QC_MAX_BUDGET     20000000 /* simulations per optimizer */
#define QC_MAX_MC_SAMPLES 1000000  /* Monte Carlo samples per design */
#define QC_MAX_BINS       1000     /* histogram bins */
#define QC_MAX_ARCHIVE    1000     /* MOQPSO archive cap */
#define QC_MAX_DIMENSIONS 100      /* decision variables of a benchmark problem */
#define QC_MAX_NAME       200      /* bytes of a job name */
#define QC_MAX_REALISATIONS 64     /* road realisations of a time-domain job */
/* Road ensemble size: realisations x (steps + 1) samples kept in memory
 * (4 arrays of doubles each, about 128 MiB at the cap), and realisations x
 * lines x steps line-steps of synthesis (about 20 s at the cap). */
#define QC_MAX_ROAD_SAMPLES 4000000
#define QC_MAX_ROAD_WORK    2.0e10
/* Whole-job work, in time steps simulated: (robust.budget + deterministic.budget
 * + 3 x (monte_carlo.samples + 15 K)) x round(duration/dt), K = road.realisations;
 * for zdt problems the steps factor is 1, for evaluation "spectral" the road's
 * lines. server/doc/jobspec.c refuses a job past it. */
#define QC_MAX_WORK_PER_SIMS 1.0e11

#endif
