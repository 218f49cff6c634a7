/*
 * cmd_cat.c - `amcik cat -s SKEL.asf -m MOTION.amc [-o OUT.amc]`: the
 * identity pipeline.  The motion is read, validated against the skeleton and
 * written back; unchanged, the output is the input byte for byte.
 */
#include "cli.h"

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL, *out_path = "-", *prec = NULL;
    int allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},
        {"motion", 'm', &motion, NULL},
        {"output", 'o', &out_path, NULL},
        {"precision", 0, &prec, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_cat, argc, argv, opts, 5, pos, 0, &n_pos);
    if (rc)
        return rc;
    if (!skel || !motion)
        return cli_usage_error(&cli_cmd_cat, "needs -s SKEL.asf and -m MOTION.amc");
    long precision = 0;
    if (prec && (rc = cli_int(&cli_cmd_cat, "--precision", prec, 1, 17, &precision)))
        return rc;
    amcik_skeleton sk;
    amcik_motion m;
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&m);
    cli_outputs_begin(&set);
    rc = cli_input(&cli_cmd_cat, &set, "-s", skel);
    if (!rc)
        rc = cli_input(&cli_cmd_cat, &set, "-m", motion);
    if (!rc)
        rc = cli_output(&cli_cmd_cat, &set, "-o", out_path, &out);
    if (!rc)
        rc = cli_load_skeleton(&sk, skel);
    if (!rc)
        rc = cli_load_motion(&m, &sk, motion, allow_truncated);
    if (!rc) {
        /* With --precision every line is re-formatted: a normaliser. */
        if (precision > 0)
            amcik_motion_touch_all(&m, &sk);
        if (amcik_amc_write(&m, &sk, out, (int)precision, &err) != AMCIK_OK)
            rc = cli_write_failed(&set, &err);
    }
    rc = cli_outputs_end(&set, rc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_cat = {
    "cat", run, "read a motion and write it back (the identity pipeline)",
    "Usage: amcik cat -s SKEL.asf -m MOTION.amc [-o OUT.amc] [--precision N] [-q]\n"
    "\n"
    "Reads the motion, checks it against the skeleton and writes it back.  The\n"
    "motion is written byte for byte as it was read; with --precision every bone\n"
    "line is re-formatted with N significant digits instead (a normaliser).\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton\n"
    "  -m, --motion FILE     the AMC motion ('-' for stdin)\n"
    "  -o, --output FILE     where to write (default '-', stdout)\n"
    "      --precision N     re-format every value with N significant digits (1-17; more\n"
    "                        where N would round it past the largest double)\n"
    "  -q, --quiet           no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
