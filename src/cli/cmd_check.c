/*
 * cmd_check.c - `amcik check -s SKEL.asf -c SCRIPT.yaml [-m MOTION.amc]`,
 * `amcik check -m CLIP.bvh -c SCRIPT.yaml`: validates a constraint script
 * (and, with a motion, its frame ranges) without solving, so that a batch
 * can be checked before it is run.
 */
#include "cli.h"
#include "amcik/contacts.h"
#include "amcik/script.h"

#include <stdio.h>

/* What the script leaves to the skeleton and the motion, said: the bones a
 * chain shortcut resolved to, the frames frames: contacts found. */
static void resolved(FILE *out, const amcik_script *sc, const amcik_skeleton *sk, int motion)
{
    static const char *const names[] = {"", "leg", "arm", "spine"};
    for (int i = 0; i < sc->n_constraints; i++) {
        const amcik_constraint *c = &sc->constraints[i];
        if (c->shortcut != AMCIK_CHAIN_BONES)
            fprintf(out, "  %s: chain '%s' resolves to %s..%s\n", c->name, names[c->shortcut],
                    sk->bones[c->chain[0]].name, sk->bones[c->effector].name);
        if (!c->frames_contacts || !motion)
            continue;
        fprintf(out, "  %s: 'frames: contacts' finds %d contact%s%s", c->name, c->frames.n,
                c->frames.n == 1 ? "" : "s", c->frames.n ? ": " : "");
        for (int k = 0; k < c->frames.n; k++) {
            const amcik_frame_range *r = &c->frames.ranges[k];
            if (r->first == r->last)
                fprintf(out, "%s%ld", k ? ", " : "", r->first);
            else
                fprintf(out, "%s%ld-%ld", k ? ", " : "", r->first, r->last);
        }
        fputc('\n', out);
    }
}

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
    if (!rc && motion && (amcik_script_check_motion(&sc, &m, &err) != AMCIK_OK ||
                          amcik_script_resolve_contacts(&sc, &sk, &m, cli_warn, NULL, &err) !=
                              AMCIK_OK))
        rc = cli_report(&err);
    if (!rc && out) {
        fprintf(out, "%s: ok, %d constraint%s%s\n", script, sc.n_constraints,
                sc.n_constraints == 1 ? "" : "s", motion ? ", frames within the motion" : "");
        resolved(out, &sc, &sk, motion != NULL);
    }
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
    "problem as FILE:LINE:COL and exits 3.  Then, per constraint, the bones a chain\n"
    "shortcut (leg, arm, spine) resolves to and, with a motion, the contacts that\n"
    "'frames: contacts' finds.\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton\n"
    "  -c, --script FILE     the YAML constraint script\n"
    "  -m, --motion FILE     also check frame ranges against this motion (a BVH clip\n"
    "                        brings its skeleton: no -s)\n"
    "  -q, --quiet           print nothing on success, no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
