/*
 * stats.h - what a solve reports: the per-frame statistics table (CSV), the
 * per-constraint summary, and the summary document (JSON).
 *
 * The CSV header is an interface, exactly:
 *   frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,
 *   error_before,error_after,iterations,status,at_limits,max_delta_deg
 * (one line), numbers with 10 significant digits, RFC 4180 quoting of the
 * constraint names; columns are only ever appended after these:
 *   orientation_error_before_deg,orientation_error_after_deg
 * (the angle between the effector bone's orientation and its target, in
 * the source and in the written pose; empty for a constraint without
 * orientation).  Everything but wall_seconds and frames_per_second in
 * the JSON is deterministic.  Every figure describes the written motion
 * (solve.h); a figure that is not finite is written null in the JSON and
 * as an empty field in the CSV, which cannot happen for finite input.
 */
#ifndef AMCIK_STATS_H
#define AMCIK_STATS_H

#include <stdio.h>
#include "amcik/solve.h"

typedef struct amcik_constraint_summary {
    char name[AMCIK_NAME_MAX];
    long frames;               /* rows of this constraint */
    long converged, unreachable, max_iterations, singular;   /* by the status of the part of
                                                                the solve this constraint was in */
    double error_mean, error_rms, error_p95, error_max;      /* error_after */
    double rot_error_mean_deg, rot_error_max_deg;   /* orientation error after, degrees (0 without) */
    double iterations_mean;
    int iterations_max;
    long worst_frame;          /* AMC frame number of error_max, 0 when no rows */
} amcik_constraint_summary;

/* Fills out[i] for every plan effector i. */
int amcik_stats_summarize(const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_constraint_summary *out, amcik_error *err);

/* The same figures from rows given a few at a time (stream.h): every row
 * of the run, in the report's order, through amcik_stats_acc_rows(), then
 * amcik_stats_acc_finish() fills out[] and releases the accumulator.
 * Memory: 8 bytes a row (the 95th percentile needs every error). */
typedef struct amcik_stats_acc {
    int n_eff;
    amcik_constraint_summary *sum;   /* the caller's n_eff summaries, filled as rows come */
    double **errs;                   /* n_eff: each constraint's error_after so far */
    long *cap;
    double *mean, *iters;
} amcik_stats_acc;
int amcik_stats_acc_init(amcik_stats_acc *a, const amcik_plan *plan, amcik_constraint_summary *out,
                         amcik_error *err);
int amcik_stats_acc_rows(amcik_stats_acc *a, const amcik_solve_row *rows, long n_rows,
                         amcik_error *err);
void amcik_stats_acc_finish(amcik_stats_acc *a);
void amcik_stats_acc_release(amcik_stats_acc *a);   /* without finishing (an error) */

int amcik_stats_write_csv(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_error *err);
/* Its header line, and rows (amcik_stats_write_csv is the header and
 * every row of rep, then the check of fp). */
void amcik_stats_write_csv_header(FILE *fp);
void amcik_stats_write_csv_rows(FILE *fp, const amcik_plan *plan, const amcik_solve_row *rows,
                                long n_rows);

/* The summary JSON; extra, when not NULL, is inserted as further members of
 * the top-level object (text such as "\"retarget\": {...}"). */
int amcik_stats_write_json(FILE *fp, const amcik_skeleton *sk, const amcik_plan *plan,
                           const amcik_solve_report *rep, const amcik_constraint_summary *sum,
                           const char *extra, amcik_error *err);

/* The short human table: per constraint its frames by every status
 * (converged, unreachable, max_iterations, singular) and its errors. */
void amcik_stats_write_table(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                             const amcik_constraint_summary *sum);

/* The solved frames that did not converge: their number, returned, and
 * their statuses into buf, those that occur in the table's order ("3
 * unreachable, 1 max_iterations"; "" when every solved frame converged). */
long amcik_stats_unsolved(char *buf, size_t size, const amcik_solve_report *rep);

/* Writes s as a JSON string literal, escaped. */
void amcik_json_string(FILE *fp, const char *s);

/* Writes x as a JSON number with digits significant digits ("%.*g"), or
 * null when it is not finite (JSON has no infinity or NaN). */
void amcik_json_number(FILE *fp, double x, int digits);

/* Writes s as one CSV field (RFC 4180): as it is, or in double quotes with
 * its quotes doubled when it holds a comma, a quote, a CR or an LF. */
void amcik_csv_field(FILE *fp, const char *s);

/* Writes x with 10 significant digits, or nothing (an empty field) when it
 * is not finite. */
void amcik_csv_number(FILE *fp, double x);

#endif
