/*
 * cmd_diff.c - `amcik diff A.amc B.amc [-s SKEL.asf] [--tol 1e-6]
 * [--positions]`: regression diffs of motions, channel by channel and, with
 * --positions, bone end positions by FK.  Exit 0 within the tolerance, 1
 * beyond it, 3 on bad input.
 *
 * Without -s the channel layout is taken from A's first frame (every bone line
 * and its value count), so two AMC files can be compared with no skeleton;
 * channels are then named by their position in the line.
 */
#include "cli.h"
#include "amcik/fk.h"
#include "amcik/io.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHOW_FRAMES 10

static int is_frame_line(const char *p, const char *end)
{
    while (p < end && (*p == ' ' || *p == '\t'))
        p++;
    if (p == end || !isdigit((unsigned char)*p))
        return 0;
    while (p < end && isdigit((unsigned char)*p))
        p++;
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
        p++;
    return p == end;
}

/* A skeleton whose bones are the lines of the first frame: every bone a child
 * of the root, with as many channels as values. */
static int infer_layout(amcik_skeleton *sk, const char *text, size_t len, const char *path)
{
    const char *p = text, *end = text + len;
    int in_frame = 0, n = 1;
    amcik_bone bones[256];
    memset(bones, 0, sizeof bones);
    strcpy(bones[0].name, "root");
    bones[0].parent = -1;
    strcpy(bones[0].axis_order, "XYZ");
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end;
        if (*p != '#' && *p != ':' && le > p) {
            if (is_frame_line(p, le)) {
                if (in_frame)
                    break;
                in_frame = 1;
            } else if (in_frame) {
                char name[AMCIK_NAME_MAX];
                int k = 0, vals = 0;
                const char *q = p;
                while (q < le && !isspace((unsigned char)*q) && k < AMCIK_NAME_MAX - 1)
                    name[k++] = *q++;
                name[k] = '\0';
                while (q < le) {
                    while (q < le && isspace((unsigned char)*q))
                        q++;
                    if (q < le)
                        vals++;
                    while (q < le && !isspace((unsigned char)*q))
                        q++;
                }
                amcik_bone *b = strcmp(name, "root") == 0 ? &bones[0] : (n < 256 ? &bones[n++] : NULL);
                if (!b || vals > AMCIK_MAX_DOF) {
                    amcik_error err;
                    amcik_fail(&err, AMCIK_E_DATA, path, 0, 0,
                               "cannot take the channel layout from bone '%s' (give -s SKEL.asf)", name);
                    return cli_report(&err);
                }
                if (b != &bones[0]) {
                    strcpy(b->name, name);
                    b->parent = 0;
                    b->direction[0] = 1;
                    strcpy(b->axis_order, "XYZ");
                }
                b->n_dof = vals;
                for (int d = 0; d < vals; d++) {
                    b->dof[d] = (unsigned char)(AMCIK_CH_RX + d % 3);
                    b->limits[d][0] = -HUGE_VAL;
                    b->limits[d][1] = HUGE_VAL;
                }
            }
        }
        p = le + 1;
    }
    amcik_skeleton_init(sk);
    sk->bones = malloc((size_t)n * sizeof *sk->bones);
    if (!sk->bones) {
        amcik_error err;
        amcik_fail(&err, AMCIK_E_NOMEM, path, 0, 0, "out of memory");
        return cli_report(&err);
    }
    memcpy(sk->bones, bones, (size_t)n * sizeof *sk->bones);
    sk->n_bones = n;
    amcik_error err;
    if (amcik_skeleton_finish(sk, path, &err) != AMCIK_OK)
        return cli_report(&err);
    return 0;
}

static void channel_label(const amcik_skeleton *sk, int inferred, int c, char *buf, size_t n)
{
    for (int b = 0; b < sk->n_bones; b++) {
        const amcik_bone *bn = &sk->bones[b];
        if (c < bn->chan_offset || c >= bn->chan_offset + bn->n_dof)
            continue;
        int k = c - bn->chan_offset;
        if (inferred)
            snprintf(buf, n, "%s #%d", bn->name, k + 1);
        else
            snprintf(buf, n, "%s %s", bn->name, amcik_channel_name(bn->dof[k]));
        return;
    }
    snprintf(buf, n, "channel %d", c);
}

typedef struct diff_result {
    long values, frames;                 /* differing values, and frames holding one */
    double worst;
    long worst_frame;
    int worst_chan;
    double worst_pos;
    long worst_pos_frame;
    int worst_pos_bone;
    long pos_diffs;
} diff_result;

/* The differing frames are shown on fp (NULL with -q). */
static void compare_channels(FILE *fp, const amcik_skeleton *sk, int inferred, const amcik_motion *a,
                             const amcik_motion *b, double tol, diff_result *r)
{
    for (long f = 0; f < a->n_frames; f++) {
        const double *va = amcik_motion_frame(a, f), *vb = amcik_motion_frame(b, f);
        long here = 0;
        double fw = 0;
        int fc = 0;
        for (int c = 0; c < sk->n_channels; c++) {
            double d = fabs(va[c] - vb[c]);
            if (!(d <= tol)) {
                here++;
                if (d > fw) {
                    fw = d;
                    fc = c;
                }
            }
            if (d > r->worst) {
                r->worst = d;
                r->worst_frame = a->frame_number[f];
                r->worst_chan = c;
            }
        }
        if (!here)
            continue;
        if (fp && r->frames < SHOW_FRAMES) {
            char label[AMCIK_NAME_MAX + 16];
            channel_label(sk, inferred, fc, label, sizeof label);
            fprintf(fp, "frame %ld: %ld value%s differ; largest %s: %.10g vs %.10g (%.3g)\n",
                   a->frame_number[f], here, here == 1 ? "" : "s", label, va[fc], vb[fc], fw);
        }
        r->values += here;
        r->frames++;
    }
}

static int compare_positions(const amcik_skeleton *sk, const amcik_motion *a,
                             const amcik_motion *b, double tol, diff_result *r)
{
    amcik_pose pa, pb;
    amcik_error err;
    if (amcik_pose_init(&pa, sk, &err) != AMCIK_OK)
        return cli_report(&err);
    if (amcik_pose_init(&pb, sk, &err) != AMCIK_OK) {
        amcik_pose_release(&pa);
        return cli_report(&err);
    }
    double sa = amcik_motion_angle_scale(a);
    double sb = amcik_motion_angle_scale(b);
    for (long f = 0; f < a->n_frames; f++) {
        amcik_fk(sk, amcik_motion_frame(a, f), sa, &pa);
        amcik_fk(sk, amcik_motion_frame(b, f), sb, &pb);
        for (int bn = 0; bn < sk->n_bones; bn++) {
            double d2 = 0;
            for (int c = 0; c < 3; c++) {
                double d = pa.end[3 * bn + c] - pb.end[3 * bn + c];
                d2 += d * d;
            }
            double d = sqrt(d2);
            if (!(d <= tol))
                r->pos_diffs++;
            if (d > r->worst_pos) {
                r->worst_pos = d;
                r->worst_pos_frame = a->frame_number[f];
                r->worst_pos_bone = bn;
            }
        }
    }
    amcik_pose_release(&pa);
    amcik_pose_release(&pb);
    return 0;
}

static int report(FILE *fp, const amcik_skeleton *sk, int inferred, const amcik_motion *a,
                  double tol, int positions, const diff_result *r)
{
    int rc = r->values || r->pos_diffs ? EXIT_DIFFERENT : EXIT_OK;
    if (!fp)
        return rc;
    char label[AMCIK_NAME_MAX + 16];
    channel_label(sk, inferred, r->worst_chan, label, sizeof label);
    if (r->values)
        fprintf(fp, "%ld value%s differ in %ld of %ld frames (tolerance %g); largest difference %.6g "
               "at frame %ld, %s\n",
               r->values, r->values == 1 ? "" : "s", r->frames, a->n_frames, tol, r->worst,
               r->worst_frame, label);
    else
        fprintf(fp, "motions agree within %g on every channel of %ld frames (largest difference %.3g)\n",
               tol, a->n_frames, r->worst);
    if (positions && r->worst_pos > 0)
        fprintf(fp, "positions: %ld bone position%s differ by more than %g; largest %.6g at frame %ld, %s\n",
               r->pos_diffs, r->pos_diffs == 1 ? "" : "s", tol, r->worst_pos, r->worst_pos_frame,
               sk->bones[r->worst_pos_bone].name);
    else if (positions)
        fprintf(fp, "positions: every bone position is the same in both motions\n");
    return rc;
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *tol_text = NULL;
    int positions = 0, allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},
        {"tol", 0, &tol_text, NULL},
        {"positions", 0, NULL, &positions},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    const char *pos[2];
    int n_pos;
    int rc = cli_parse(&cli_cmd_diff, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 2,
                       &n_pos);
    if (rc)
        return rc;
    if (n_pos != 2)
        return cli_usage_error(&cli_cmd_diff, "needs two motions, A.amc and B.amc");
    if (positions && !skel)
        return cli_usage_error(&cli_cmd_diff, "--positions needs -s SKEL.asf");
    double tol = 1e-6;
    if (tol_text && (rc = cli_double(&cli_cmd_diff, "--tol", tol_text, &tol)))
        return rc;
    if (tol < 0)
        return cli_usage_error(&cli_cmd_diff, "--tol must not be negative");
    amcik_skeleton sk;
    amcik_motion a, b;
    amcik_outset set;
    FILE *out = NULL;
    amcik_skeleton_init(&sk);
    amcik_motion_init(&a);
    amcik_motion_init(&b);
    char *ta = NULL, *tb = NULL;
    size_t la = 0, lb = 0;
    amcik_error err;
    amcik_error_clear(&err);
    cli_outputs_begin(&set);
    rc = cli_input(&cli_cmd_diff, &set, "A", pos[0]);
    if (!rc)
        rc = cli_input(&cli_cmd_diff, &set, "B", pos[1]);
    if (!rc)
        rc = cli_input(&cli_cmd_diff, &set, "-s", skel);
    if (!rc && !cli_quiet)
        rc = cli_output(&cli_cmd_diff, &set, "stdout", "-", &out);
    if (!rc && (amcik_read_file(pos[0], &ta, &la, &err) != AMCIK_OK ||
                amcik_read_file(pos[1], &tb, &lb, &err) != AMCIK_OK))
        rc = cli_report(&err);
    if (!rc)
        rc = skel ? cli_load_skeleton(&sk, skel) : infer_layout(&sk, ta, la, pos[0]);
    if (!rc) {
        rc = cli_parse_motion(&a, &sk, ta, la, pos[0], allow_truncated);
        int rb = cli_parse_motion(&b, &sk, tb, lb, pos[1], allow_truncated);
        rc = rc ? rc : rb;
        ta = tb = NULL;
    }
    free(ta);
    free(tb);
    if (!rc) {
        diff_result r = {0};
        int same_frames = a.n_frames == b.n_frames &&
                          memcmp(a.frame_number, b.frame_number, (size_t)a.n_frames * sizeof(long)) == 0;
        if (!same_frames) {
            if (out)
                fprintf(out, "frames differ: %s has %ld, %s has %ld\n", pos[0], a.n_frames, pos[1],
                        b.n_frames);
            rc = EXIT_DIFFERENT;
        } else if (a.angle_rad != b.angle_rad) {
            if (out)
                fprintf(out, "angle units differ: %s is in %s, %s in %s\n", pos[0],
                        a.angle_rad ? "radians" : "degrees", pos[1],
                        b.angle_rad ? "radians" : "degrees");
            rc = EXIT_DIFFERENT;
        } else {
            compare_channels(out, &sk, skel == NULL, &a, &b, tol, &r);
            if (positions)
                rc = compare_positions(&sk, &a, &b, tol, &r);
            if (!rc)
                rc = report(out, &sk, skel == NULL, &a, tol, positions, &r);
        }
    }
    /* 1 (the motions differ) is a result, and the report of it an output. */
    int differ = rc == EXIT_DIFFERENT;
    rc = cli_outputs_end(&set, differ ? 0 : rc);
    if (!rc && differ)
        rc = EXIT_DIFFERENT;
    amcik_motion_release(&a);
    amcik_motion_release(&b);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_diff = {
    "diff", run, "compare two motions channel by channel (regression diffs)",
    "Usage: amcik diff A.amc B.amc [-s SKEL.asf] [--tol 1e-6] [--positions] [-q]\n"
    "\n"
    "Compares two motions channel by channel, prints the first differing frames\n"
    "and a summary (how many values differ, the largest difference and where).\n"
    "Exits 0 when every value is within the tolerance, 1 beyond it, 3 on bad\n"
    "input.  Without -s the channel layout comes from A's first frame.  With -q\n"
    "nothing is printed: the exit status tells.\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton (needed for --positions)\n"
    "      --tol X           absolute tolerance (default 1e-6)\n"
    "      --positions       also compare bone end positions by FK\n"
    "  -q, --quiet           print nothing (and no warnings); only the exit status\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
