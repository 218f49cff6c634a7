/*
 * cmd_fk.c - `amcik fk`: the global position of every selected bone's end,
 * every selected frame, as CSV (frame,bone,x,y,z) or JSON.  Bones come in ASF
 * order with the root first (its end is the root position); positions are
 * in the file's length units unless --units asks for metres or centimetres
 * (conventions.md: metres = value * 0.0254 / L for ":units length L").
 */
#include "cli.h"
#include "amcik/fk.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Marks the bones named in the comma-separated list. */
static int select_bones(const amcik_skeleton *sk, const char *list, unsigned char *sel)
{
    int *bones = malloc((size_t)sk->n_bones * sizeof *bones), n = 0;
    if (!bones) {
        fprintf(stderr, "amcik: out of memory\n");
        return EXIT_IO;
    }
    int rc = cli_bone_list(&cli_cmd_fk, "--bones", sk, list, bones, sk->n_bones, &n);
    for (int i = 0; i < n && !rc; i++)
        sel[bones[i]] = 1;
    free(bones);
    return rc;
}

static void write_csv(FILE *fp, const amcik_skeleton *sk, const amcik_motion *m,
                      const amcik_frameset *fs, const unsigned char *sel, double scale, int prec,
                      amcik_pose *pose)
{
    double ang = amcik_motion_angle_scale(m);
    fputs("frame,bone,x,y,z\n", fp);
    for (long f = 0; f < m->n_frames; f++) {
        if (!amcik_frameset_contains(fs, m->frame_number[f]))
            continue;
        amcik_fk(sk, amcik_motion_frame(m, f), ang, pose);
        for (int b = 0; b < sk->n_bones; b++) {
            if (!sel[b])
                continue;
            const double *e = pose->end + 3 * b;
            fprintf(fp, "%ld,%s,%.*g,%.*g,%.*g\n", m->frame_number[f], sk->bones[b].name, prec,
                    e[0] * scale + 0.0, prec, e[1] * scale + 0.0, prec, e[2] * scale + 0.0);
        }
    }
}

static void write_json(FILE *fp, const amcik_skeleton *sk, const amcik_motion *m,
                       const amcik_frameset *fs, const unsigned char *sel, double scale, int prec,
                       const char *units, amcik_pose *pose)
{
    double ang = amcik_motion_angle_scale(m);
    fprintf(fp, "{\"units\": \"%s\", \"bones\": [", units);
    int first = 1;
    for (int b = 0; b < sk->n_bones; b++)
        if (sel[b]) {
            fprintf(fp, "%s\"%s\"", first ? "" : ", ", sk->bones[b].name);
            first = 0;
        }
    fputs("], \"frames\": [", fp);
    int first_frame = 1;
    for (long f = 0; f < m->n_frames; f++) {
        if (!amcik_frameset_contains(fs, m->frame_number[f]))
            continue;
        amcik_fk(sk, amcik_motion_frame(m, f), ang, pose);
        fprintf(fp, "%s\n  {\"frame\": %ld, \"positions\": [", first_frame ? "" : ",",
                m->frame_number[f]);
        first_frame = 0;
        first = 1;
        for (int b = 0; b < sk->n_bones; b++) {
            if (!sel[b])
                continue;
            const double *e = pose->end + 3 * b;
            fprintf(fp, "%s[%.*g, %.*g, %.*g]", first ? "" : ", ", prec, e[0] * scale + 0.0, prec,
                    e[1] * scale + 0.0, prec, e[2] * scale + 0.0);
            first = 0;
        }
        fputs("]}", fp);
    }
    fputs("\n]}\n", fp);
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL, *out_path = "-", *bones = NULL, *frames = NULL;
    const char *format = "csv", *units = "file", *prec_text = NULL;
    int allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL}, {"motion", 'm', &motion, NULL},
        {"output", 'o', &out_path, NULL}, {"bones", 0, &bones, NULL},
        {"frames", 0, &frames, NULL},   {"format", 0, &format, NULL},
        {"units", 0, &units, NULL},     {"precision", 0, &prec_text, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_fk, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 0,
                       &n_pos);
    if (rc)
        return rc;
    if (!motion)
        return cli_usage_error(&cli_cmd_fk, "needs -m MOTION (an AMC motion with -s SKEL.asf, or a "
                                            "BVH clip)");
    int json = strcmp(format, "json") == 0;
    if (!json && strcmp(format, "csv") != 0)
        return cli_usage_error(&cli_cmd_fk, "--format must be csv or json, not '%s'", format);
    if (strcmp(units, "file") && strcmp(units, "m") && strcmp(units, "cm"))
        return cli_usage_error(&cli_cmd_fk, "--units must be file, m or cm, not '%s'", units);
    long prec = 10;
    if (prec_text && (rc = cli_int(&cli_cmd_fk, "--precision", prec_text, 1, 17, &prec)))
        return rc;
    amcik_frameset fs;
    amcik_frameset_init(&fs);
    fs.all = 1;
    if (frames) {
        fs.all = 0;
        if ((rc = cli_frames(&cli_cmd_fk, &fs, frames)))
            return rc;
    }
    amcik_skeleton sk;
    amcik_motion m;
    amcik_pose pose = {0};
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    unsigned char *sel = NULL;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&m);
    rc = cli_clip_inputs(&cli_cmd_fk, &set, skel, motion);
    if (!rc)
        rc = cli_output(&cli_cmd_fk, &set, "-o", out_path, &out);
    int clip_format = 0;
    if (!rc)
        rc = cli_load_clip(&sk, &m, skel, motion, allow_truncated, &clip_format);
    if (!rc) {
        sel = calloc((size_t)sk.n_bones, 1);
        if (!sel)
            amcik_fail(&err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        if (!sel || amcik_pose_init(&pose, &sk, &err) != AMCIK_OK)
            rc = cli_report(&err);
    }
    if (!rc && bones)
        rc = select_bones(&sk, bones, sel);
    else if (!rc)
        memset(sel, 1, (size_t)sk.n_bones);
    if (!rc && clip_format == AMCIK_FORMAT_BVH && strcmp(units, "file") != 0)
        rc = cli_usage_error(&cli_cmd_fk, "--units %s needs the ASF's length unit; a BVH file does "
                                          "not say its own", units);
    if (!rc)
        rc = cli_frames_inside(&cli_cmd_fk, &fs, &m);
    if (!rc) {
        double scale = strcmp(units, "m") == 0    ? 0.0254 / sk.length_unit
                       : strcmp(units, "cm") == 0 ? 2.54 / sk.length_unit
                                                  : 1.0;
        if (json)
            write_json(out, &sk, &m, &fs, sel, scale, (int)prec, units, &pose);
        else
            write_csv(out, &sk, &m, &fs, sel, scale, (int)prec, &pose);
    }
    rc = cli_outputs_end(&set, rc);
    free(sel);
    amcik_pose_release(&pose);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    amcik_frameset_release(&fs);
    return rc;
}

const cli_cmd cli_cmd_fk = {
    "fk", run, "global bone positions of every frame (forward kinematics)",
    "Usage: amcik fk -s SKEL.asf -m MOTION.amc [--bones a,b] [--frames 10-200]\n"
    "                [--format csv|json] [--units file|m|cm] [--precision N] [-o OUT] [-q]\n"
    "       amcik fk -m CLIP.bvh [options]\n"
    "\n"
    "Prints the global position of the end of every selected bone, every selected\n"
    "frame.  CSV header: frame,bone,x,y,z; one row per bone per frame, bones in\n"
    "ASF order with the root first (its end is the root position), frame the AMC\n"
    "frame number.  For a BVH clip the bones are its joints in file order, a\n"
    "joint's end its End Site or first child's joint, frames numbered from 1.\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton (AMC motions only)\n"
    "  -m, --motion FILE     the AMC motion or BVH clip ('-' for stdin)\n"
    "      --bones LIST      comma-separated bone names (default: all)\n"
    "      --frames SEL      frame numbers and ranges, e.g. 1,5,10-20 (default: all)\n"
    "      --format FMT      csv (default) or json\n"
    "      --units U         file (default), m or cm (from the ASF's :units length)\n"
    "      --precision N     significant digits (default 10; 17 round-trips doubles)\n"
    "  -o, --output FILE     where to write (default '-', stdout)\n"
    "  -q, --quiet           no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
