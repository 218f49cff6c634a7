/*
 * stats.h - what a solve reports: the per-frame statistics table (CSV), the
 * per-constraint summary, and the summary document (JSON).
 *
 * The CSV header is an interface, exactly:
 *   frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,
 *   error_before,error_after,iterations,status,at_limits,max_delta_deg
 * (one line), numbers with 10 significant digits.  Everything but
 * wall_seconds and frames_per_second in the JSON is deterministic.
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
    double iterations_mean;
    int iterations_max;
    long worst_frame;          /* AMC frame number of error_max, 0 when no rows */
} amcik_constraint_summary;

/* Fills out[i] for every plan effector i. */
int amcik_stats_summarize(const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_constraint_summary *out, amcik_error *err);

int amcik_stats_write_csv(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_error *err);

/* The summary JSON; extra, when not NULL, is inserted as further members of
 * the top-level object (text such as "\"retarget\": {...}"). */
int amcik_stats_write_json(FILE *fp, const amcik_skeleton *sk, const amcik_plan *plan,
                           const amcik_solve_report *rep, const amcik_constraint_summary *sum,
                           const char *extra, amcik_error *err);

/* The short human table. */
void amcik_stats_write_table(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                             const amcik_constraint_summary *sum);

/* Writes s as a JSON string literal, escaped. */
void amcik_json_string(FILE *fp, const char *s);

#endif
