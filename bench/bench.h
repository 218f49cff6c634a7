/*
 * bench.h - the parts of the benchmark program (make bench).  Each prints its
 * own figures; timings are medians of several runs because this machine's
 * speed drifts.  Inputs come from ../shared/mocap when present, else from the
 * bundled sample in motions/.
 */
#ifndef AMCIK_BENCH_H
#define AMCIK_BENCH_H

#include <stdio.h>

/* Monotonic seconds. */
double bench_now(void);
/* Median and 95th percentile of n samples (sorted in place). */
double bench_median(double *v, int n);
double bench_p95(double *v, int n);
/* Path of a data file: ../shared/mocap/cmu/REAL if it exists, else motions/SAMPLE. */
const char *bench_data(const char *real, const char *sample, char *buf, size_t size);

/* A row of the table of floors printed at the end: the figure, its floor,
 * the measured median, the anchor timed in the same run (or why there is
 * none); met is 1 when the floor holds, 0 when not, -1 when it cannot be
 * told (no anchor). */
void bench_table_add(const char *figure, const char *floor, const char *measured,
                     const char *anchor, int met);

/* The retarget bench's 8-effector script (offsets, pins over the clip's
 * contacts, floors) for clip m on sk into buf; 0, or -1 when it does not
 * fit or the skeleton has no toes. */
struct amcik_skeleton;
struct amcik_motion;
int bench_retarget_script(const struct amcik_skeleton *sk, const struct amcik_motion *m, char *buf,
                          size_t size);
/* Peak RSS (KiB) of a child process run to its end, -1 on failure
 * (bench_io.c). */
long bench_child_rss(char *const argv[]);

void amcik_bench_io_memory(void);     /* peak RSS of amcik cat (first: see bench_io.c) */
void amcik_bench_solve_memory(void);  /* peak RSS of amcik solve */
void amcik_bench_io(void);      /* AMC parse, FK, AMC write, peak RSS */
void amcik_bench_svd(void);     /* SVD per shape */
void amcik_bench_ik(void);      /* IK tasks (a) and (b) */
void amcik_bench_solve(void);   /* amcik solve throughput and memory */
void amcik_bench_retarget(void);   /* a retarget against a solve of as many effectors */
void amcik_bench_matrix(void);     /* every real clip onto every other real skeleton */
void amcik_bench_bvh(void);        /* BVH parse and write beside AMC's */
void amcik_bench_report(void);     /* the HTML report of the largest clip: time and bytes */
void amcik_bench_edit(void);       /* resample, mirror and concat, output frames per second */

#endif
