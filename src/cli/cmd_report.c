/*
 * cmd_report.c - `amcik report`: one self-contained HTML page that shows a
 * clip, and with --compare, --stats and --summary what a solve did to it:
 * a 3D player, the pictures of report.h inline, the contacts and the
 * summary as tables.  The page fetches nothing; see report.h and
 * src/report/player.js.
 */
#include "report_inputs.h"

#include <string.h>

static int run(int argc, char **argv)
{
    cli_report_args a = {0};
    const char *out_path = "-";
    const cli_opt opts[] = {
        CLI_REPORT_OPTIONS(a),
        {"output", 'o', &out_path, NULL},
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_report, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos,
                       0, &n_pos);
    if (rc)
        return rc;
    const cli_cmd *cmd = &cli_cmd_report;
    amcik_outset set;
    FILE *out = NULL;
    cli_outputs_begin(&set);
    rc = cli_report_inputs(cmd, &set, &a);
    if (!rc)
        rc = cli_output(cmd, &set, "-o", out_path, &out);
    cli_report_data d;
    cli_report_init(&d);
    if (!rc)
        rc = cli_report_load(cmd, &a, &d);
    amcik_error err;
    amcik_error_clear(&err);
    if (!rc && amcik_report_write_html(out, &d.report, &err) != AMCIK_OK)
        rc = cli_write_failed(&set, &err);
    rc = cli_outputs_end(&set, rc);
    cli_report_release(&d);
    return rc;
}

const cli_cmd cli_cmd_report = {
    "report", run, "an HTML report of a clip or a solve: 3D player and plots",
    "Usage: amcik report -s SKEL.asf -m MOTION.amc [-o REPORT.html]\n"
    "                    [--compare OUT.amc [--to TARGET.asf]] [--stats STATS.csv]\n"
    "                    [--summary SUMMARY.json] [--feet LIST] [-c SCRIPT.yaml] ...\n"
    "       amcik report -m CLIP.bvh [--compare OUT.bvh] ...\n"
    "\n"
    "Writes one HTML file that opens from disk in any current browser and fetches\n"
    "nothing: a 3D stick-figure player of the clip (play, pause, scrub, speed,\n"
    "orbit, floor grid), the source and with --compare the result in two colours,\n"
    "feet in contact marked (found as amcik contacts finds them), the frames a\n"
    "constraint holds a foot ringed, effectors and their targets from --stats;\n"
    "the plots of amcik plot inline, with one cursor for the player and every\n"
    "plot (click a plot to go to its frame); the contacts and --summary as tables.\n"
    "The URL hash #frame=N&view=front|side|top|orbit opens it at a frame; see\n"
    "amcik(1), REPORT.\n"
    "\n"
    CLI_REPORT_USAGE
    "  -o, --output FILE     where to write (default '-', stdout)\n",
};
