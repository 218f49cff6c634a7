/*
 * cmd_cat.c - `amcik cat -s SKEL.asf -m MOTION.amc [-o OUT.amc]`, `amcik cat
 * -m CLIP.bvh [-o OUT.bvh]`: the identity pipeline.  The motion is read,
 * validated against the skeleton and written back in its own format;
 * unchanged, the output is the input byte for byte.
 */
#include "cli.h"

#include <string.h>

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
    if (!motion)
        return cli_usage_error(&cli_cmd_cat, "needs -m MOTION (an AMC motion with -s SKEL.asf, or a "
                                             "BVH clip)");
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
    rc = cli_clip_inputs(&cli_cmd_cat, &set, skel, motion);
    if (!rc)
        rc = cli_output(&cli_cmd_cat, &set, "-o", out_path, &out);
    int format = 0;
    if (!rc)
        rc = cli_load_clip(&sk, &m, skel, motion, allow_truncated, &format);
    int named = amcik_format_of_path(out_path);
    if (!rc && strcmp(out_path, "-") != 0 &&
        (named == AMCIK_FORMAT_AMC || named == AMCIK_FORMAT_BVH) && named != format)
        rc = cli_usage_error(&cli_cmd_cat, "-o '%s': cat writes the clip in its own format (%s); "
                             "amcik convert changes it", out_path,
                             format == AMCIK_FORMAT_BVH ? "BVH" : "AMC");
    if (!rc) {
        /* With --precision every line is re-formatted: a normaliser. */
        if (precision > 0)
            amcik_motion_touch_all(&m, &sk);
        if (amcik_clip_write(&m, &sk, out, (int)precision, &err) != AMCIK_OK)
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
    "       amcik cat -m CLIP.bvh [-o OUT.bvh] [--precision N] [-q]\n"
    "\n"
    "Reads the motion, checks it against the skeleton and writes it back in its\n"
    "own format.  The motion is written byte for byte as it was read; with\n"
    "--precision every value is re-formatted with N significant digits instead\n"
    "(a normaliser; a BVH keeps its hierarchy as written).\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton (AMC motions only)\n"
    "  -m, --motion FILE     the AMC motion or BVH clip ('-' for stdin)\n"
    "  -o, --output FILE     where to write (default '-', stdout)\n"
    "      --precision N     re-format every value with N significant digits (1-17; more\n"
    "                        where N would round it past the largest double)\n"
    "  -q, --quiet           no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
