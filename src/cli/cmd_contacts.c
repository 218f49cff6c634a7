/*
 * cmd_contacts.c - `amcik contacts`: the foot contacts a retarget would pin
 * (contacts.c), printed alone so that the thresholds can be tuned before a
 * batch: CSV (foot,first,last,frames,x,y,z,skate), JSON with the
 * thresholds used, or YAML whose lists are ready `frames:` values of a
 * script (what `frames: contacts` finds, written out for editing).
 * Thresholds come from the defaults (auto), or from a script with -c (its
 * retarget: contacts: section, else its top-level contacts:), and then
 * from the flags.
 */
#include "cli.h"
#include "amcik/anatomy.h"
#include "amcik/contacts.h"
#include "amcik/retarget.h"
#include "amcik/script.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A threshold flag: "auto" or a number (positive unless any_sign). */
static int threshold(const char *opt, const char *text, int any_sign, int *is_auto, double *v)
{
    if (strcmp(text, "auto") == 0) {
        *is_auto = 1;
        return 0;
    }
    int rc = cli_double(&cli_cmd_contacts, opt, text, v);
    if (rc)
        return rc;
    if (!any_sign && !(*v > 0))
        return cli_usage_error(&cli_cmd_contacts, "option '%s' needs 'auto' or a number > 0, not '%s'",
                               opt, text);
    *is_auto = 0;
    return 0;
}

/* YAML: one line per foot, its contacts as a frames: value. */
static int write_yaml(FILE *fp, const amcik_contacts *cs, const amcik_skeleton *sk,
                      const int *feet, const long *frame_number, amcik_error *err)
{
    fputs("# amcik contacts: the frames where each foot is planted, as frames: values\n", fp);
    for (int i = 0; i < cs->n_feet; i++)
        fprintf(fp, "# %s: floor %.10g, height %.10g, speed %.10g per frame\n",
                sk->bones[feet[i]].name, cs->feet[i].floor + 0.0, cs->feet[i].height,
                cs->feet[i].speed);
    for (int i = 0; i < cs->n_feet; i++) {
        long n = 0;
        for (int k = 0; k < cs->n; k++)
            n += cs->c[k].foot == i;
        fprintf(fp, "%s: ", sk->bones[feet[i]].name);
        amcik_contacts_write_frames(fp, cs, i, frame_number);
        fputs(n ? "\n" : "   # no contact found\n", fp);
    }
    if (ferror(fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the contacts");
    return AMCIK_OK;
}

/* The bones of a comma-separated list into feet (at most n_max), none the root. */
static int parse_feet(const amcik_skeleton *sk, const char *list, int *feet, int n_max, int *n)
{
    int rc = cli_bone_list(&cli_cmd_contacts, "--feet", sk, list, feet, n_max, n);
    for (int i = 0; i < *n && !rc; i++)
        if (feet[i] == 0)
            rc = cli_usage_error(&cli_cmd_contacts, "--feet: 'root' is not a bone below the root");
    return rc;
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL, *script = NULL, *out_path = "-", *feet_list = NULL;
    const char *format = "csv", *floor_t = NULL, *height_t = NULL, *speed_t = NULL, *min_t = NULL;
    int allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},   {"motion", 'm', &motion, NULL},
        {"script", 'c', &script, NULL},   {"output", 'o', &out_path, NULL},
        {"feet", 0, &feet_list, NULL},    {"format", 0, &format, NULL},
        {"floor", 0, &floor_t, NULL},     {"height", 0, &height_t, NULL},
        {"speed", 0, &speed_t, NULL},     {"min-frames", 0, &min_t, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_contacts, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]),
                       pos, 0, &n_pos);
    if (rc)
        return rc;
    if (!motion)
        return cli_usage_error(&cli_cmd_contacts, "needs -m MOTION (an AMC motion with -s "
                                                  "SKEL.asf, or a BVH clip)");
    int json = strcmp(format, "json") == 0, yaml = strcmp(format, "yaml") == 0;
    if (!json && !yaml && strcmp(format, "csv") != 0)
        return cli_usage_error(&cli_cmd_contacts, "--format must be csv, json or yaml, not '%s'",
                               format);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_script sc;
    amcik_contacts cs;
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&m);
    amcik_script_init(&sc);
    amcik_contacts_init(&cs);
    int *feet = NULL, n_feet = 0;
    amcik_contact_params cp;
    amcik_contact_params_default(&cp);
    rc = cli_clip_inputs(&cli_cmd_contacts, &set, skel, motion);
    if (!rc)
        rc = cli_input(&cli_cmd_contacts, &set, "-c", script);
    if (!rc)
        rc = cli_output(&cli_cmd_contacts, &set, "-o", out_path, &out);
    if (!rc)
        rc = cli_load_clip(&sk, &m, skel, motion, allow_truncated, NULL);
    if (!rc && script && amcik_script_load(&sc, script, &sk, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc) {
        feet = malloc((size_t)sk.n_bones * sizeof *feet);
        if (!feet)
            rc = cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    }
    if (!rc) {
        if (sc.retarget.present)
            amcik_contact_params_from_thresholds(&cp, &sc.retarget.contacts);
        else
            amcik_contact_params_from_thresholds(&cp, &sc.contacts);
        if (feet_list) {
            rc = parse_feet(&sk, feet_list, feet, sk.n_bones, &n_feet);
        } else if (sc.retarget.present) {
            memcpy(feet, sc.retarget.feet, (size_t)sc.retarget.n_feet * sizeof *feet);
            n_feet = sc.retarget.n_feet;
        } else {
            n_feet = amcik_anatomy_feet(&sk, feet, sk.n_bones < 2 ? sk.n_bones : 2);
        }
    }
    if (!rc && n_feet == 0)
        rc = cli_usage_error(&cli_cmd_contacts, "no feet: the skeleton has no toes or feet by any "
                                                "name amcik knows (ltoes, LeftToeBase, ...); name "
                                                "the bones with --feet");
    long min_frames = cp.min_frames;
    if (!rc && floor_t)
        rc = threshold("--floor", floor_t, 1, &cp.floor_auto, &cp.floor);
    if (!rc && height_t)
        rc = threshold("--height", height_t, 0, &cp.height_auto, &cp.height);
    if (!rc && speed_t)
        rc = threshold("--speed", speed_t, 0, &cp.speed_auto, &cp.speed);
    if (!rc && min_t && !(rc = cli_int(&cli_cmd_contacts, "--min-frames", min_t, 1, 1000000, &min_frames)))
        cp.min_frames = (int)min_frames;
    if (!rc) {
        cp.body = amcik_hip_height(&sk, feet, n_feet);
        if (amcik_contacts_detect(&cs, &sk, &m, feet, n_feet, &cp, &err) != AMCIK_OK)
            rc = cli_report(&err);
    }
    if (!rc && (json   ? amcik_contacts_write_json(out, &cs, &sk, feet, m.frame_number, &err)
                : yaml ? write_yaml(out, &cs, &sk, feet, m.frame_number, &err)
                       : amcik_contacts_write_csv(out, &cs, &sk, feet, m.frame_number, &err)) !=
                   AMCIK_OK)
        rc = cli_write_failed(&set, &err);
    rc = cli_outputs_end(&set, rc);
    free(feet);
    amcik_contacts_release(&cs);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_contacts = {
    "contacts", run, "foot contacts of a motion, as a retarget pins them",
    "Usage: amcik contacts -s SKEL.asf -m MOTION.amc [--feet ltoes,rtoes]\n"
    "       amcik contacts -m CLIP.bvh [--feet LeftToeBase,RightToeBase] ...\n"
    "                      [--floor auto|H] [--height auto|H] [--speed auto|V]\n"
    "                      [--min-frames N] [-c SCRIPT.yaml] [--format csv|json|yaml]\n"
    "                      [-o OUT]\n"
    "                      [-q]\n"
    "\n"
    "Finds the frames where each foot point (the end of a --feet bone) is planted:\n"
    "within --height of the floor and slower than --speed (length units per\n"
    "frame), a single frame in the hysteresis band (1.5 times the thresholds)\n"
    "tolerated, at least --min-frames long.  'auto' takes a threshold from the\n"
    "clip itself: speed = max(sqrt(P10 * P90), P90 / 10) of the point's speed,\n"
    "floor = the lowest over the feet of P5 of a point's heights on its slow\n"
    "frames, height = max((P95 of its heights - floor) / 2, hip height / 20).\n"
    "-c takes the thresholds and feet of a script's retarget: contacts: section\n"
    "(else the thresholds of its top-level contacts:); flags override it.  These\n"
    "are the contacts `amcik solve --to` pins and `frames: contacts` selects.\n"
    "\n"
    "CSV: foot,first,last,frames,x,y,z,skate - one row per contact, first and last\n"
    "AMC frame numbers, x y z the mean planted point, skate its horizontal drift\n"
    "summed over the contact.  JSON adds the thresholds used per foot.  YAML gives\n"
    "each foot's contacts as a ready frames: value (ltoes: [\"1-41\", \"104-173\"]).\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton (AMC motions only)\n"
    "  -m, --motion FILE     the AMC motion or BVH clip ('-' for stdin)\n"
    "      --feet LIST       foot point bones (default: the toes, else the feet, by\n"
    "                        name: ltoes,rtoes on CMU's, LeftToeBase,... on BVH rigs)\n"
    "      --floor auto|H    floor height (default auto)\n"
    "      --height auto|H   how close to the floor counts (default auto)\n"
    "      --speed auto|V    how slow counts, units per frame (default auto)\n"
    "      --min-frames N    the fewest frames of a contact (default 4)\n"
    "  -c, --script FILE     start from this script's retarget: contacts: section\n"
    "      --format FMT      csv (default), json or yaml\n"
    "  -o, --output FILE     where to write (default '-', stdout)\n"
    "  -q, --quiet           no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
