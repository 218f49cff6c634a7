/*
 * report_inputs.h - what `amcik report` and `amcik plot` share, and the
 * hook of `amcik solve --report` (report_inputs.c).
 */
#ifndef AMCIK_CLI_REPORT_INPUTS_H
#define AMCIK_CLI_REPORT_INPUTS_H

#include "cli.h"
#include "amcik/report.h"
#include "amcik/retarget.h"
#include "amcik/script.h"
#include "amcik/stats.h"

/* The option values of report and plot (NULL when not given). */
typedef struct cli_report_args {
    const char *skel, *motion, *compare, *to, *stats, *summary, *script, *feet;
    const char *floor, *height, *speed, *min_frames, *channels, *sheet_frames, *title;
    int allow_truncated;
} cli_report_args;

/* The option table entries for cli_report_args, spliced into a command's. */
#define CLI_REPORT_OPTIONS(a)                                                              \
    {"skeleton", 's', &(a).skel, NULL}, {"motion", 'm', &(a).motion, NULL},                \
    {"compare", 0, &(a).compare, NULL}, {"to", 0, &(a).to, NULL},                          \
    {"stats", 0, &(a).stats, NULL}, {"summary", 0, &(a).summary, NULL},                    \
    {"script", 'c', &(a).script, NULL}, {"feet", 0, &(a).feet, NULL},                      \
    {"floor", 0, &(a).floor, NULL}, {"height", 0, &(a).height, NULL},                      \
    {"speed", 0, &(a).speed, NULL}, {"min-frames", 0, &(a).min_frames, NULL},              \
    {"channels", 0, &(a).channels, NULL}, {"sheet-frames", 0, &(a).sheet_frames, NULL},    \
    {"title", 0, &(a).title, NULL}, CLI_OPT_ALLOW_TRUNCATED(&(a).allow_truncated)

/* The usage lines of those options. */
#define CLI_REPORT_USAGE                                                                      \
    "  -s, --skeleton FILE   the source ASF skeleton (AMC motions only)\n"                   \
    "  -m, --motion FILE     the source AMC motion or BVH clip ('-' for stdin)\n"            \
    "      --compare FILE    the result of a solve or retarget of it (AMC or BVH)\n"      \
    "      --to FILE         an AMC result's skeleton when it is another (ASF, or the\n"  \
    "                        BVH rig it was retargeted onto)\n"                          \
    "      --stats FILE      the statistics CSV of the solve (amcik solve --stats)\n"         \
    "      --summary FILE    the summary JSON of the solve (amcik solve --summary)\n"         \
    "  -c, --script FILE     the feet and contact thresholds of its retarget: section\n"    \
    "      --feet LIST       foot point bones (default: the toes, else the feet, by\n"   \
    "                        name: ltoes,rtoes on CMU's, LeftToeBase,... on BVH rigs)\n"  \
    "      --floor, --height, --speed, --min-frames\n"                                        \
    "                        contact thresholds, as amcik contacts (default auto)\n"          \
    "      --channels N|all  moved channels plotted, largest change first (default 8)\n"      \
    "      --sheet-frames N  frames of the contact sheet (default 8)\n"                       \
    "      --title TEXT      the title (default: 'amcik report: MOTION')\n"                   \
    "  -q, --quiet           no notes on stderr\n"                                            \
    CLI_HELP_ALLOW_TRUNCATED

typedef struct cli_report_data {
    amcik_skeleton sk, res_sk;
    amcik_motion m, res;
    amcik_stats_table stats;
    amcik_json summary;
    amcik_script sc;
    int *feet, n_feet;
    amcik_report_input in;
    amcik_report report;      /* prepared */
} cli_report_data;

void cli_report_init(cli_report_data *d);
void cli_report_release(cli_report_data *d);

/* Checks the options, loads every file and prepares d->report; returns
 * 0 or the exit status (the error already reported).  d is initialised
 * by the call; release it in any case. */
int cli_report_load(const cli_cmd *cmd, const cli_report_args *a, cli_report_data *d);

/* Declares every input path of a (given ones) to the run's output set, so
 * that no output may overwrite one and '-' is read once; 0 or the exit
 * status. */
int cli_report_inputs(const cli_cmd *cmd, amcik_outset *set, const cli_report_args *a);

/* What a solve knows when its outputs are written. */
typedef struct cli_solve_run {
    const char *skel, *motion, *script, *to;          /* input paths; script, to may be NULL */
    const char *out, *stats, *summary;                /* output paths, NULL when not asked */
    const amcik_skeleton *sk;                         /* the source */
    const amcik_motion *src;
    const amcik_skeleton *res_sk;                     /* the skeleton solved on */
    const amcik_motion *result;
    int precision;                                    /* as given to amcik_amc_write() */
    const amcik_plan *plan;
    const amcik_solve_report *rep;
    const amcik_constraint_summary *sum;
    const char *extra;                                /* the summary's extra members, or NULL */
    const amcik_retargeting *rt;                      /* NULL unless a retarget */
} cli_solve_run;

/* amcik solve --report PATH: the report of the run, from its outputs as
 * written (in memory), into fp, an output of the run's set (committed with
 * the others, or not at all); returns 0 or the exit status. */
int cli_solve_report(FILE *fp, amcik_outset *set, const cli_solve_run *run);

#endif
