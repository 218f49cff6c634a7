/*
 * cmd_info.c - `amcik info SKEL.asf [MOTION.amc]`: what a skeleton holds
 * (bones, dofs, the hierarchy as a tree, limits) and, with a motion, its
 * frames and the channels whose values leave the ASF limits.
 */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void print_limits(const amcik_bone *b)
{
    if (!b->has_limits)
        return;
    printf("  limits");
    for (int k = 0; k < b->n_dof; k++)
        printf(" (%g %g)", b->limits[k][0], b->limits[k][1]);
}

/* Deeper bones are indented as this depth and say their own: a chain of
 * thousands of bones would otherwise print gigabytes of spaces. */
#define TREE_INDENT_MAX 32

/* One line per bone, depth first from the root, without recursion (the
 * tree may be as deep as it has bones). */
static void print_tree(const amcik_skeleton *sk)
{
    int b = 0, depth = 0;
    while (b >= 0) {
        const amcik_bone *bone = &sk->bones[b];
        if (depth <= TREE_INDENT_MAX)
            printf("%*s%s", 2 * depth + 2, "", bone->name);
        else
            printf("%*s[depth %d] %s", 2 * TREE_INDENT_MAX + 2, "", depth, bone->name);
        if (bone->n_dof) {
            printf("  dof");
            for (int k = 0; k < bone->n_dof; k++)
                printf(" %s", amcik_channel_name(bone->dof[k]));
        }
        print_limits(bone);
        if (b > 0)
            printf("  length %g", bone->length);
        printf("\n");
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

static void print_skeleton(const amcik_skeleton *sk, const char *path)
{
    printf("skeleton: %s\n", path);
    if (sk->name)
        printf("name: %s\n", sk->name);
    if (sk->version)
        printf("version: %s\n", sk->version);
    printf("units: mass %g, length %g, angle %s\n", sk->mass, sk->length_unit,
           sk->angle_rad ? "rad" : "deg");
    printf("bones: %d (with the root), channels: %d\n", sk->n_bones, sk->n_channels);
    printf("hierarchy:\n");
    print_tree(sk);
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

static void print_motion(const amcik_skeleton *sk, const amcik_motion *m, const char *path)
{
    printf("motion: %s\n", path);
    printf("frames: %ld", m->n_frames);
    if (m->n_frames > 0)
        printf(" (%ld to %ld)", m->frame_number[0], m->frame_number[m->n_frames - 1]);
    printf(", angles in %s\n", m->angle_rad ? "radians" : "degrees");
    if (m->frame_rate > 0)
        printf("frame rate: %g per second (:SAMPLES-PER-SECOND)\n", m->frame_rate);
    else
        printf("frame rate: %g per second (none given: CMU's)\n", amcik_motion_frame_rate(m));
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
                printf("outside the ASF limits:\n");
            printf("  %s %s: %ld frames outside (%g %g), worst %g at frame %ld\n", bone->name,
                   amcik_channel_name(bone->dof[k]), count, lo, hi, worst, worst_frame);
        }
    }
    if (!shown)
        printf("outside the ASF limits: none\n");
}

static int run(int argc, char **argv)
{
    const char *pos[2];
    int n_pos, allow_truncated = 0;
    const cli_opt opts[] = {CLI_OPT_ALLOW_TRUNCATED(&allow_truncated)};
    int rc = cli_parse(&cli_cmd_info, argc, argv, opts, 1, pos, 2, &n_pos);
    if (rc)
        return rc;
    if (n_pos < 1)
        return cli_usage_error(&cli_cmd_info, "missing the skeleton file");
    amcik_skeleton sk;
    amcik_motion m;
    amcik_skeleton_init(&sk);
    amcik_motion_init(&m);
    rc = cli_load_skeleton(&sk, pos[0]);
    if (!rc && n_pos > 1)
        rc = cli_load_motion(&m, &sk, pos[1], allow_truncated);
    if (!rc) {
        print_skeleton(&sk, pos[0]);
        if (n_pos > 1)
            print_motion(&sk, &m, pos[1]);
    }
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_info = {
    "info", run, "describe a skeleton and, optionally, a motion",
    "Usage: amcik info SKEL.asf [MOTION.amc] [--allow-truncated]\n"
    "\n"
    "Prints the skeleton's bones, dofs, hierarchy (as an indented tree) and\n"
    "limits.  With a motion: its frame count, first and last frame numbers,\n"
    "frame rate and every channel whose values leave the ASF limits (how many\n"
    "frames, the worst value and its frame).\n"
    "\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
