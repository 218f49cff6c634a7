/*
 * cmd_check.c - `amcik check -s SKEL.asf -c SCRIPT.yaml [-m MOTION.amc]`,
 * `amcik check -m CLIP.bvh -c SCRIPT.yaml`: validates a constraint script
 * (and, with a motion, its frame ranges) without solving, so that a batch
 * can be checked before it is run.
 */
#include "cli.h"
#include "amcik/script.h"

#include <stdio.h>

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL, *script = NULL;
    int allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},
        {"motion", 'm', &motion, NULL},
        {"script", 'c', &script, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_check, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 0,
                       &n_pos);
    if (rc)
        return rc;
    if ((!skel && !motion) || !script)
        return cli_usage_error(&cli_cmd_check, "needs -s SKEL.asf (or -m CLIP.bvh) and -c "
                                               "SCRIPT.yaml");
    amcik_skeleton sk;
    amcik_motion m;
    amcik_script sc;
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&m);
    amcik_script_init(&sc);
    cli_outputs_begin(&set);
    rc = cli_input(&cli_cmd_check, &set, "-s", skel);
    if (!rc)
        rc = cli_input(&cli_cmd_check, &set, "-c", script);
    if (!rc)
        rc = cli_input(&cli_cmd_check, &set, "-m", motion);
    if (!rc && !cli_quiet)
        rc = cli_output(&cli_cmd_check, &set, "stdout", "-", &out);
    if (!rc && !motion)
        rc = cli_load_skeleton(&sk, skel);
    if (!rc && motion)
        rc = cli_load_clip(&sk, &m, skel, motion, allow_truncated, NULL);
    if (!rc && amcik_script_load(&sc, script, &sk, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc && motion && amcik_script_check_motion(&sc, &m, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc && out)
        fprintf(out, "%s: ok, %d constraint%s%s\n", script, sc.n_constraints,
                sc.n_constraints == 1 ? "" : "s", motion ? ", frames within the motion" : "");
    rc = cli_outputs_end(&set, rc);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_check = {
    "check", run, "validate a constraint script without solving",
    "Usage: amcik check -s SKEL.asf -c SCRIPT.yaml [-m MOTION.amc] [--quiet]\n"
    "       amcik check -m CLIP.bvh -c SCRIPT.yaml [--quiet]\n"
    "\n"
    "Validates the script against the skeleton (keys, types, bones, chains,\n"
    "targets) and, with a motion, that its frame ranges and keys lie inside the\n"
    "motion.  Prints 'SCRIPT: ok, N constraints' and exits 0, or reports the first\n"
    "problem as FILE:LINE:COL and exits 3.\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton\n"
    "  -c, --script FILE     the YAML constraint script\n"
    "  -m, --motion FILE     also check frame ranges against this motion (a BVH clip\n"
    "                        brings its skeleton: no -s)\n"
    "  -q, --quiet           print nothing on success, no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
