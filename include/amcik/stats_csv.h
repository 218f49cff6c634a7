/*
 * stats_csv.h - the statistics CSV of `amcik solve --stats` read back, for
 * the report and the plots (what they show is what the file says).
 *
 * The grammar (RFC 4180 fields; a file amcik wrote, or one edited by a
 * spreadsheet that quotes fields):
 *   file   ::= header EOL (row EOL)* row?
 *   header ::= frame,constraint,target_x,target_y,target_z,achieved_x,
 *              achieved_y,achieved_z,error_before,error_after,iterations,
 *              status,at_limits,max_delta_deg           (the normative 14)
 *              [,orientation_error_before_deg,orientation_error_after_deg]
 *                                                       (appended since; one line)
 *   row    ::= as many fields as the header, separated by ','
 *   field  ::= '"' ([^"] | '""')* '"' | [^",\r\n]*
 *   EOL    ::= '\n' | '\r\n'
 * frame: an AMC frame number 0..AMCIK_FRAME_MAX; rows in frame order, a
 * constraint at most once per frame.  constraint: a non-empty name shorter
 * than AMCIK_NAME_MAX bytes.  target_*, achieved_*: NUM (num.h).
 * error_before, error_after, max_delta_deg: NUM >= 0; the orientation
 * errors (degrees): NUM >= 0, or empty for a constraint without one.  iterations,
 * at_limits: decimal integers >= 0.  status: converged, unreachable,
 * max_iterations or singular.  Every violation is AMCIK_E_DATA at the
 * field's FILE:LINE:COL (column of the field's first byte).
 */
#ifndef AMCIK_STATS_CSV_H
#define AMCIK_STATS_CSV_H

#include "amcik/solve.h"

typedef struct amcik_stats_table {
    int n_names;
    char (*names)[AMCIK_NAME_MAX];   /* constraints in the solve's plan order, as the rows'
                                        order within frames gives it (first appearance
                                        where they do not tell) */
    long n_rows;
    amcik_solve_row *rows;           /* eff indexes names; file order */
    long *line;                      /* n_rows: the row's line in the file */
    char path[256];
} amcik_stats_table;

void amcik_stats_table_init(amcik_stats_table *t);
void amcik_stats_table_release(amcik_stats_table *t);   /* accepts NULL; idempotent */

/* Parses len bytes of text (need not be NUL-terminated).  t is initialised
 * by the call and released on failure. */
int amcik_stats_csv_parse(amcik_stats_table *t, const char *text, size_t len, const char *path,
                          amcik_error *err);
/* Reads path ("-" for stdin) and parses it. */
int amcik_stats_csv_load(amcik_stats_table *t, const char *path, amcik_error *err);

/* Index of constraint name, or -1. */
int amcik_stats_table_find(const amcik_stats_table *t, const char *name);

#endif
