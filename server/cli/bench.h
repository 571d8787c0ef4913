/*
 * bench.h - `qcar bench`: throughput figures of the simulation kernel and
 * the wall time of the paper's case. Prints figures; judges nothing.
 */
#ifndef QC_BENCH_H
#define QC_BENCH_H

int qc_bench_main(int argc, char **argv);

#endif
