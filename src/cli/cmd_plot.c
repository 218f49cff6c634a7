/*
 * cmd_plot.c - `amcik plot`: the pictures of `amcik report` as standalone
 * files for papers and regression reviews, one per picture, named by
 * report.h (feet-height, feet-speed, errors, iterations, channels, sheet)
 * in the folder -o, as SVG or, with --format png, PNG drawn by cairo.
 * All the files of a run are committed together, or none.
 */
#include "report_inputs.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int run(int argc, char **argv)
{
    cli_report_args a = {0};
    const char *dir = NULL, *format = "svg", *scale_t = NULL;
    const cli_opt opts[] = {
        CLI_REPORT_OPTIONS(a),
        {"output", 'o', &dir, NULL},
        {"format", 0, &format, NULL},
        {"scale", 0, &scale_t, NULL},
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_plot, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 0,
                       &n_pos);
    if (rc)
        return rc;
    int png = strcmp(format, "png") == 0;
    if (!png && strcmp(format, "svg") != 0)
        return cli_usage_error(&cli_cmd_plot, "--format must be svg or png, not '%s'", format);
    if (!dir)
        return cli_usage_error(&cli_cmd_plot, "needs -o DIR, the folder for the pictures");
    if (strcmp(dir, "-") == 0)
        return cli_usage_error(&cli_cmd_plot, "-o takes a folder, not '-'");
    long scale = 2;
    if (scale_t && (rc = cli_int(&cli_cmd_plot, "--scale", scale_t, 1, 8, &scale)))
        return rc;
    if (scale_t && !png)
        return cli_usage_error(&cli_cmd_plot, "--scale is for --format png");
    const cli_cmd *cmd = &cli_cmd_plot;
    amcik_outset set;
    cli_outputs_begin(&set);
    rc = cli_report_inputs(cmd, &set, &a);
    cli_report_data d;
    cli_report_init(&d);
    if (!rc)
        rc = cli_report_load(cmd, &a, &d);
    struct stat st;
    int made = 0;   /* the folder is this run's: removed again when the run fails */
    if (!rc && stat(dir, &st) != 0) {
        if (errno != ENOENT || !(made = mkdir(dir, 0777) == 0)) {
            fprintf(stderr, "amcik: %s: cannot make the folder: %s\n", dir, strerror(errno));
            rc = EXIT_IO;
        }
    } else if (!rc && !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "amcik: %s: not a folder\n", dir);
        rc = EXIT_IO;
    }
    /* The pictures depend on what was loaded; they are one set, committed
     * only when every picture was drawn. */
    FILE *out[AMCIK_PIC_COUNT] = {0};
    char path[AMCIK_PIC_COUNT][4096];
    for (int p = 0; p < AMCIK_PIC_COUNT && !rc; p++) {
        if (!amcik_report_has(&d.report, p))
            continue;
        snprintf(path[p], sizeof path[p], "%s/%s.%s", dir, amcik_picture_name(p), png ? "png" : "svg");
        rc = cli_output(cmd, &set, amcik_picture_name(p), path[p], &out[p]);
    }
    amcik_error err;
    amcik_error_clear(&err);
    for (int p = 0; p < AMCIK_PIC_COUNT && !rc; p++)
        if (out[p] && amcik_report_draw(&d.report, p, png ? AMCIK_CANVAS_PNG : AMCIK_CANVAS_SVG,
                                        out[p], 1, (double)scale, &err) != AMCIK_OK)
            rc = cli_write_failed(&set, &err);
    rc = cli_outputs_end(&set, rc);
    if (rc && made)
        rmdir(dir);
    for (int p = 0; p < AMCIK_PIC_COUNT && !rc && !cli_quiet; p++)
        if (out[p])
            printf("%s\n", path[p]);
    cli_report_release(&d);
    return rc;
}

const cli_cmd cli_cmd_plot = {
    "plot", run, "the report's plots and a contact sheet as SVG or PNG files",
    "Usage: amcik plot -s SKEL.asf -m MOTION.amc -o DIR [--format svg|png]\n"
    "                  [--scale N] [--compare OUT.amc [--to TARGET.asf]]\n"
    "                  [--stats STATS.csv] ...\n"
    "       amcik plot -m CLIP.bvh -o DIR [--compare OUT.bvh] ...\n"
    "\n"
    "Writes one picture per file into DIR (made if missing), each only when its\n"
    "input is given, and prints the paths written:\n"
    "  feet-height    per foot, the foot point's height; contacts shaded\n"
    "  feet-speed     per foot, its horizontal speed (units per frame)\n"
    "  errors         per constraint, error before and after (needs --stats)\n"
    "  iterations     per constraint, iterations (needs --stats)\n"
    "  channels       the channels moved: source, result, limits (needs --compare)\n"
    "  sheet          the contact sheet: frames side by side, side and front view\n"
    "with the extension .svg, or .png with --format png (cairo).  The same\n"
    "inputs and options as amcik report.\n"
    "\n"
    CLI_REPORT_USAGE
    "  -o, --output DIR      the folder of the pictures\n"
    "      --format FMT      svg (default) or png\n"
    "      --scale N         PNG pixels per picture pixel, 1 to 8 (default 2)\n",
};
