/*
 * cmd_info.c - `amcik info SKEL.asf [MOTION.amc]` (or -s, -m), `amcik info
 * CLIP.bvh`: what a skeleton holds (bones, dofs, the hierarchy as a tree,
 * limits) and, with a motion, its frames and the channels whose values
 * leave the ASF limits.  A BVH clip is both: its hierarchy and its frames.
 */
#include "cli.h"
#include "amcik/asf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void print_limits(FILE *fp, const amcik_bone *b)
{
    if (!b->has_limits)
        return;
    fprintf(fp, "  limits");
    for (int k = 0; k < b->n_dof; k++)
        fprintf(fp, " (%g %g)", b->limits[k][0], b->limits[k][1]);
}

/* Deeper bones are indented as this depth and say their own: a chain of
 * thousands of bones would otherwise print gigabytes of spaces. */
#define TREE_INDENT_MAX 32

/* One line per bone, depth first from the root, without recursion (the
 * tree may be as deep as it has bones). */
static void print_tree(FILE *fp, const amcik_skeleton *sk)
{
    int b = 0, depth = 0;
    while (b >= 0) {
        const amcik_bone *bone = &sk->bones[b];
        if (depth <= TREE_INDENT_MAX)
            fprintf(fp, "%*s%s", 2 * depth + 2, "", bone->name);
        else
            fprintf(fp, "%*s[depth %d] %s", 2 * TREE_INDENT_MAX + 2, "", depth, bone->name);
        if (bone->n_dof) {
            fprintf(fp, "  dof");
            for (int k = 0; k < bone->n_dof; k++)
                fprintf(fp, " %s", amcik_channel_name(bone->dof[k]));
        }
        print_limits(fp, bone);
        if (b > 0)
            fprintf(fp, "  length %g", bone->length);
        fprintf(fp, "\n");
        if (bone->first_child >= 0) {
            b = bone->first_child;
            depth++;
            continue;
        }
        while (b >= 0 && sk->bones[b].next_sibling < 0) {
            b = sk->bones[b].parent;
            depth--;
        }
        if (b >= 0)
            b = sk->bones[b].next_sibling;
    }
}

static void print_skeleton(FILE *fp, const amcik_skeleton *sk, const char *path, int bvh)
{
    fprintf(fp, "skeleton: %s%s\n", path, bvh ? " (BVH hierarchy)" : "");
    if (sk->name)
        fprintf(fp, "name: %s\n", sk->name);
    if (sk->version)
        fprintf(fp, "version: %s\n", sk->version);
    if (bvh)
        fprintf(fp, "units: length as the file's (BVH does not say), angle deg\n");
    else
        fprintf(fp, "units: mass %g, length %g, angle %s\n", sk->mass, sk->length_unit,
                sk->angle_rad ? "rad" : "deg");
    fprintf(fp, "bones: %d (with the root), channels: %d\n", sk->n_bones, sk->n_channels);
    fprintf(fp, "hierarchy:\n");
    print_tree(fp, sk);
}

/* Limits of the channel in the motion's angle unit. */
static void channel_limits(const amcik_skeleton *sk, const amcik_motion *m, const amcik_bone *b,
                           int k, double *lo, double *hi)
{
    double f = 1.0;
    if (b->dof[k] >= AMCIK_CH_RX && b->dof[k] <= AMCIK_CH_RZ && sk->angle_rad != m->angle_rad)
        f = m->angle_rad ? (3.14159265358979323846 / 180.0) : (180.0 / 3.14159265358979323846);
    *lo = b->limits[k][0] * f;
    *hi = b->limits[k][1] * f;
}

static void print_motion(FILE *fp, const amcik_skeleton *sk, const amcik_motion *m, const char *path)
{
    fprintf(fp, "motion: %s\n", path);
    fprintf(fp, "frames: %ld", m->n_frames);
    if (m->n_frames > 0)
        fprintf(fp, " (%ld to %ld)", m->frame_number[0], m->frame_number[m->n_frames - 1]);
    fprintf(fp, ", angles in %s\n", m->angle_rad ? "radians" : "degrees");
    if (m->format == AMCIK_MOTION_BVH) {
        fprintf(fp, "frame rate: %g per second (Frame Time)\n", amcik_motion_frame_rate(m));
        fprintf(fp, "limits: none (BVH has none)\n");
        return;
    }
    if (m->frame_rate > 0)
        fprintf(fp, "frame rate: %g per second (:SAMPLES-PER-SECOND)\n", m->frame_rate);
    else
        fprintf(fp, "frame rate: %g per second (none given: CMU's)\n", amcik_motion_frame_rate(m));
    int shown = 0;
    for (int b = 0; b < sk->n_bones; b++) {
        const amcik_bone *bone = &sk->bones[b];
        if (!bone->has_limits)
            continue;
        for (int k = 0; k < bone->n_dof; k++) {
            double lo, hi, worst = 0, worst_out = 0;
            long count = 0, worst_frame = 0;
            channel_limits(sk, m, bone, k, &lo, &hi);
            for (long f = 0; f < m->n_frames; f++) {
                double v = amcik_motion_frame(m, f)[bone->chan_offset + k];
                double out = v < lo ? lo - v : (v > hi ? v - hi : 0);
                if (out > 0) {
                    count++;
                    if (out > worst_out) {
                        worst_out = out;
                        worst = v;
                        worst_frame = m->frame_number[f];
                    }
                }
            }
            if (!count)
                continue;
            if (!shown++)
                fprintf(fp, "outside the ASF limits:\n");
            fprintf(fp, "  %s %s: %ld frames outside (%g %g), worst %g at frame %ld\n", bone->name,
                   amcik_channel_name(bone->dof[k]), count, lo, hi, worst, worst_frame);
        }
    }
    if (!shown)
        fprintf(fp, "outside the ASF limits: none\n");
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL;
    const char *pos[2];
    int n_pos, allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},
        {"motion", 'm', &motion, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    int rc = cli_parse(&cli_cmd_info, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 2,
                       &n_pos);
    if (rc)
        return rc;
    /* Positionals fill what the options left open: the skeleton, then the motion. */
    for (int i = 0; i < n_pos; i++) {
        if (!skel)
            skel = pos[i];
        else if (!motion)
            motion = pos[i];
        else
            return cli_usage_error(&cli_cmd_info, "unexpected argument '%s' (the skeleton and "
                                                  "the motion are given already)", pos[i]);
    }
    if (!skel && (!motion || amcik_format_of_path(motion) == AMCIK_FORMAT_AMC))
        return cli_usage_error(&cli_cmd_info, "missing the skeleton file");
    amcik_skeleton sk;
    amcik_motion m;
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&m);
    rc = cli_clip_inputs(&cli_cmd_info, &set, skel, motion);
    if (!rc)
        rc = cli_output(&cli_cmd_info, &set, "stdout", "-", &out);
    int format = AMCIK_FORMAT_AMC;
    if (!rc && motion) {
        rc = cli_load_clip(&sk, &m, skel, motion, allow_truncated, &format);
    } else if (!rc) {
        /* One file: an ASF skeleton, or a BVH clip (hierarchy and frames). */
        char *text;
        size_t len, map;
        if (amcik_read_file_big(skel, &text, &len, &map, &err) != AMCIK_OK) {
            rc = cli_report(&err);
        } else if (amcik_text_is_bvh(text, len) || amcik_format_of_path(skel) == AMCIK_FORMAT_BVH) {
            motion = skel;
            rc = cli_parse_clip(&sk, &m, NULL, text, len, map, motion, allow_truncated, &format);
        } else {
            if (amcik_asf_parse(&sk, text, len, skel, cli_warn, NULL, &err) != AMCIK_OK)
                rc = cli_report(&err);
            amcik_read_free(text, map);
        }
    }
    if (!rc) {
        int bvh = format == AMCIK_FORMAT_BVH;
        print_skeleton(out, &sk, bvh ? motion : skel, bvh);
        if (motion)
            print_motion(out, &sk, &m, motion);
    }
    rc = cli_outputs_end(&set, rc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_info = {
    "info", run, "describe a skeleton and, optionally, a motion",
    "Usage: amcik info SKEL.asf [MOTION.amc] [--allow-truncated]\n"
    "       amcik info -s SKEL.asf [-m MOTION.amc] [--allow-truncated]\n"
    "       amcik info CLIP.bvh (or -m CLIP.bvh) [--allow-truncated]\n"
    "\n"
    "Prints the skeleton's bones, dofs, hierarchy (as an indented tree) and\n"
    "limits.  With a motion: its frame count, first and last frame numbers,\n"
    "frame rate and every channel whose values leave the ASF limits (how many\n"
    "frames, the worst value and its frame).  A BVH clip is both: its hierarchy\n"
    "as the skeleton, its frames as the motion.\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton (or the first argument)\n"
    "  -m, --motion FILE     the AMC motion or BVH clip (or the second argument; '-'\n"
    "                        for stdin)\n"
    "  -q, --quiet           no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
