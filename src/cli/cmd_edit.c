/*
 * cmd_edit.c - `amcik edit`: cut, resample, mirror and join clips, each
 * operation a flag, applied in the order given.
 *
 *   amcik edit -s SKEL.asf -m MOTION.amc -o OUT.amc [--frames SEL] [--fps N]
 *              [--mirror] [--concat OTHER.amc [--blend N]] ...
 *   amcik edit -m CLIP.bvh -o OUT.bvh ...
 *
 * The operations are the library's (clipedit.h, resample.h, mirror.h,
 * concat.h); each takes the previous one's result, so a chain is the same
 * as a pipeline of single edits at the same precision.  The output is AMC
 * or BVH as -o's extension or --format says, else the input's format.
 */
#include "cli.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/clip.h"
#include "amcik/clipedit.h"
#include "amcik/concat.h"
#include "amcik/mirror.h"
#include "amcik/num.h"
#include "amcik/resample.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum op_kind { OP_FRAMES, OP_FPS, OP_MIRROR, OP_CONCAT };

#define MAX_OPS 64
#define MAX_CONCAT 8

typedef struct op {
    int kind;
    const char *arg;          /* --frames SEL, --fps N, --concat FILE */
    const char *skeleton;     /* --concat-skeleton FILE after --concat */
    long blend;               /* --blend N after --concat */
    int has_blend;
    double fps;
} op;

typedef struct plan {
    op ops[MAX_OPS];
    int n_ops, n_concat;
} plan;

static const cli_cmd *const cmd = &cli_cmd_edit;

/* The option names of the steps, as cli_parse saw them. */
static int on_option(void *ctx, const cli_opt *o, const char *value)
{
    plan *p = ctx;
    const char *name = o->long_name;
    int kind = strcmp(name, "frames") == 0 ? OP_FRAMES
             : strcmp(name, "fps") == 0    ? OP_FPS
             : strcmp(name, "mirror") == 0 ? OP_MIRROR
             : strcmp(name, "concat") == 0 ? OP_CONCAT
                                           : -1;
    if (kind >= 0) {
        if (p->n_ops >= MAX_OPS)
            return cli_usage_error(cmd, "at most %d operations", MAX_OPS);
        if (kind == OP_CONCAT && ++p->n_concat > MAX_CONCAT)
            return cli_usage_error(cmd, "at most %d --concat", MAX_CONCAT);
        op *x = &p->ops[p->n_ops++];
        memset(x, 0, sizeof *x);
        x->kind = kind;
        x->arg = value;
        if (kind == OP_FPS) {
            char *end;
            double v = strtod(value, &end);
            if (end == value || *end || !(v > 0) || !(v <= AMCIK_RATE_MAX))
                return cli_usage_error(cmd, "--fps needs a number of frames per second greater "
                                       "than 0 and at most %g, not '%s'", AMCIK_RATE_MAX, value);
            x->fps = v;
        }
        return 0;
    }
    int blend = strcmp(name, "blend") == 0, skel = strcmp(name, "concat-skeleton") == 0;
    if (!blend && !skel)
        return 0;
    op *last = p->n_ops ? &p->ops[p->n_ops - 1] : NULL;
    if (!last || last->kind != OP_CONCAT)
        return cli_usage_error(cmd, "--%s applies to the --concat before it", name);
    if (skel) {
        if (last->skeleton)
            return cli_usage_error(cmd, "--concat-skeleton is given twice for --concat '%s'", last->arg);
        last->skeleton = value;
        return 0;
    }
    if (last->has_blend)
        return cli_usage_error(cmd, "--blend is given twice for --concat '%s'", last->arg);
    char *end;
    long n = strtol(value, &end, 10);
    if (end == value || *end || n < 0 || n > AMCIK_FRAME_MAX)
        return cli_usage_error(cmd, "--blend needs a number of frames from 0 to %ld, not '%s'",
                               AMCIK_FRAME_MAX, value);
    last->blend = n;
    last->has_blend = 1;
    return 0;
}

/* Pairs from --map: "a=b,c=d" inline, else a file of "a b" or "a=b" lines
 * ('#' comments, blank lines).  Names must be bones; a bone in two pairs is
 * an error. */
static int add_pair(const amcik_skeleton *sk, int *partner, const char *a, const char *b,
                    const char *where)
{
    int i = amcik_skeleton_find_bone(sk, a), j = amcik_skeleton_find_bone(sk, b);
    const char *bad = i < 0 ? a : j < 0 ? b : NULL;
    if (bad) {
        const char *near = amcik_nearest_name(bad, sk->bones[0].name, (size_t)sk->n_bones,
                                              sizeof sk->bones[0]);
        if (near)
            return cli_usage_error(cmd, "--map: %sno bone '%s' (did you mean '%s'?)", where, bad, near);
        return cli_usage_error(cmd, "--map: %sno bone '%s' in the skeleton", where, bad);
    }
    if (i == j)
        return cli_usage_error(cmd, "--map: %s'%s' cannot be its own partner", where, a);
    if (partner[i] != -1 || partner[j] != -1)
        return cli_usage_error(cmd, "--map: %s'%s' is paired twice", where,
                               partner[i] != -1 ? a : b);
    if (i == 0 || j == 0)
        return cli_usage_error(cmd, "--map: %sthe root is its own mirror image", where);
    partner[i] = j;
    partner[j] = i;
    return 0;
}

static int parse_map(const amcik_skeleton *sk, const char *spec, int *partner)
{
    int inline_list = strchr(spec, '=') != NULL;
    char *text = NULL;
    size_t len = 0;
    if (inline_list) {
        text = strdup(spec);
        len = strlen(spec);
        if (!text)
            return cli_usage_error(cmd, "out of memory");
    } else {
        amcik_error err;
        amcik_error_clear(&err);
        if (amcik_read_file(spec, &text, &len, &err) != AMCIK_OK)
            return cli_report(&err);
    }
    int rc = 0;
    long line = 1;
    for (char *item = text; item && !rc; line++) {
        char *next = strchr(item, inline_list ? ',' : '\n');
        if (next)
            *next++ = '\0';
        char where[300] = "";
        if (!inline_list) {
            snprintf(where, sizeof where, "%.255s:%ld: ", spec, line);
            char *hash = strchr(item, '#');
            if (hash)
                *hash = '\0';
        }
        char a[AMCIK_NAME_MAX + 1], b[AMCIK_NAME_MAX + 1], extra[2];
        for (char *c = item; *c; c++)
            if (*c == '=' || *c == '\r' || *c == '\t')
                *c = ' ';
        int n = sscanf(item, "%64s %64s %1s", a, b, extra);
        if (n <= 0 && !inline_list) {
            item = next;
            continue;
        }
        if (n != 2)
            rc = cli_usage_error(cmd, "--map: %sexpected a pair 'left=right', found '%s'", where, item);
        else
            rc = add_pair(sk, partner, a, b, where);
        item = next;
    }
    free(text);
    return rc;
}

static void plane_text(const amcik_mirror *mp, const amcik_skeleton *sk, char *buf, size_t size)
{
    for (int k = 0; k < 3; k++)
        if (fabs(mp->normal[k]) == 1.0) {
            snprintf(buf, size, "the plane %c = %.6g", "xyz"[k], sk->root_position[k]);
            return;
        }
    snprintf(buf, size, "the plane through (%.6g, %.6g, %.6g) with normal (%.6g, %.6g, %.6g)",
             sk->root_position[0], sk->root_position[1], sk->root_position[2], mp->normal[0],
             mp->normal[1], mp->normal[2]);
}

static void mirror_summary(const amcik_mirror *mp, const amcik_skeleton *sk)
{
    char plane[160];
    plane_text(mp, sk, plane, sizeof plane);
    fprintf(stderr, "amcik edit: --mirror: %d pair%s swapped across %s", mp->n_pairs,
            mp->n_pairs == 1 ? "" : "s", plane);
    const char *sep = "; asymmetry accepted: ";
    if (mp->tilt_deg > 0) {
        fprintf(stderr, "%sthe pairs point %.3g deg off that normal", sep, mp->tilt_deg);
        sep = ", ";
    }
    if (mp->length_bone >= 0) {
        int b = mp->length_bone;
        fprintf(stderr, "%slengths %.3g%% ('%s'/'%s')", sep, 100 * mp->length_diff, sk->bones[b].name,
                sk->bones[mp->partner[b]].name);
        sep = ", ";
    }
    if (mp->direction_bone >= 0) {
        int b = mp->direction_bone;
        if (mp->partner[b] == b)
            fprintf(stderr, "%sdirections %.3g deg ('%s')", sep, mp->direction_deg, sk->bones[b].name);
        else
            fprintf(stderr, "%sdirections %.3g deg ('%s'/'%s')", sep, mp->direction_deg,
                    sk->bones[b].name, sk->bones[mp->partner[b]].name);
        sep = ", ";
    }
    if (mp->offset_bone >= 0) {
        int b = mp->offset_bone;
        fprintf(stderr, "%soffsets %.3g ('%s'/'%s')", sep, mp->offset_diff, sk->bones[b].name,
                sk->bones[mp->partner[b]].name);
        sep = ", ";
    }
    if (mp->limit_bone >= 0) {
        int b = mp->limit_bone;
        if (mp->partner[b] == b)
            fprintf(stderr, "%slimits %.3g ('%s')", sep, mp->limit_diff, sk->bones[b].name);
        else
            fprintf(stderr, "%slimits %.3g ('%s'/'%s')", sep, mp->limit_diff, sk->bones[b].name,
                    sk->bones[mp->partner[b]].name);
    }
    fputc('\n', stderr);
}

/* A --concat clip, on the same skeleton as the first. */
static int load_other(const op *x, const amcik_skeleton *sk, int format, const char *motion,
                      int allow_truncated, amcik_skeleton *osk, amcik_motion *om)
{
    amcik_amc_read_options ro = {cli_warn, NULL, allow_truncated, NULL, 0};
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(osk);
    amcik_motion_init(om);
    char *text;
    size_t len;
    if (amcik_read_file(x->arg, &text, &len, &err) != AMCIK_OK)
        return cli_report(&err);
    int bvh = amcik_text_is_bvh(text, len) || amcik_format_of_path(x->arg) == AMCIK_FORMAT_BVH;
    if (bvh && x->skeleton) {
        free(text);
        return cli_usage_error(cmd, "--concat-skeleton: '%s' is a BVH clip, which carries its skeleton",
                               x->arg);
    }
    int rc;
    if (bvh) {
        rc = amcik_bvh_parse_with(osk, om, text, len, x->arg, &ro, &err);
    } else if (x->skeleton) {
        rc = amcik_asf_load(osk, x->skeleton, cli_warn, NULL, &err);
        if (rc)
            free(text);
        else
            rc = amcik_amc_parse_with(om, osk, text, len, x->arg, &ro, &err);
    } else if (format == AMCIK_FORMAT_BVH) {
        free(text);
        return cli_usage_error(cmd, "--concat '%s': an AMC motion needs --concat-skeleton (the first "
                               "clip is BVH)", x->arg);
    } else {
        rc = amcik_amc_parse_with(om, sk, text, len, x->arg, &ro, &err);
    }
    if (rc) {
        rc = cli_report(&err);
        if (strncmp(err.msg, "file ends inside frame ", 23) == 0)
            fprintf(stderr, "amcik: hint: --allow-truncated reads the complete frames before it\n");
        return rc;
    }
    char why[256];
    if ((bvh || x->skeleton) && !amcik_skeleton_same(sk, osk, 1e-9, why, sizeof why)) {
        amcik_fail(&err, AMCIK_E_DATA, x->skeleton ? x->skeleton : x->arg, 0, 0,
                   "'%s' is on another skeleton than '%s': %s", x->arg, motion, why);
        return cli_report(&err);
    }
    return 0;
}

static int parse_up(const char *text, int *up)
{
    if (text[0] && !text[1] && text[0] >= 'x' && text[0] <= 'z') {
        *up = text[0] - 'x';
        return 0;
    }
    return cli_usage_error(cmd, "--up must be x, y or z, not '%s'", text);
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL, *out_path = "-", *prec_text = NULL, *format = NULL;
    const char *from_fps = NULL, *map = NULL, *up_text = "y", *dummy = NULL;
    int keep_numbers = 0, mirror_flag = 0, asymmetric = 0, allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},    {"motion", 'm', &motion, NULL},
        {"output", 'o', &out_path, NULL},  {"precision", 0, &prec_text, NULL},
        {"format", 0, &format, NULL},      {"frames", 0, &dummy, NULL},
        {"keep-numbers", 0, NULL, &keep_numbers}, {"fps", 0, &dummy, NULL},
        {"from-fps", 0, &from_fps, NULL},  {"mirror", 0, NULL, &mirror_flag},
        {"map", 0, &map, NULL},            {"asymmetric", 0, NULL, &asymmetric},
        {"concat", 0, &dummy, NULL},       {"blend", 0, &dummy, NULL},
        {"concat-skeleton", 0, &dummy, NULL}, {"up", 0, &up_text, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    plan p;
    memset(&p, 0, sizeof p);
    const char *pos[1];
    int n_pos;
    int rc = cli_parse_each(cmd, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 0,
                            &n_pos, on_option, &p);
    if (rc)
        return rc;
    if (!motion)
        return cli_usage_error(cmd, "needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH clip)");
    if (p.n_ops == 0)
        return cli_usage_error(cmd, "nothing to do: give --frames, --fps, --mirror or --concat");
    int has_frames = 0, has_fps = 0, has_mirror = 0;
    for (int i = 0; i < p.n_ops; i++) {
        has_frames |= p.ops[i].kind == OP_FRAMES;
        has_fps |= p.ops[i].kind == OP_FPS;
        has_mirror |= p.ops[i].kind == OP_MIRROR;
    }
    if (keep_numbers && !has_frames)
        return cli_usage_error(cmd, "--keep-numbers applies to --frames");
    if ((map || asymmetric) && !has_mirror)
        return cli_usage_error(cmd, "%s applies to --mirror", map ? "--map" : "--asymmetric");
    double from_rate = 0;
    if (from_fps) {
        char *end;
        from_rate = strtod(from_fps, &end);
        if (end == from_fps || *end || !(from_rate > 0) || !(from_rate <= AMCIK_RATE_MAX))
            return cli_usage_error(cmd, "--from-fps needs a number of frames per second greater "
                                   "than 0 and at most %g, not '%s'", AMCIK_RATE_MAX, from_fps);
        if (!has_fps)
            return cli_usage_error(cmd, "--from-fps applies to --fps");
    }
    int up = 1;
    if ((rc = parse_up(up_text, &up)))
        return rc;
    long precision = AMCIK_AMC_PRECISION;
    if (prec_text && (rc = cli_int(cmd, "--precision", prec_text, 1, 17, &precision)))
        return rc;
    int out_format = 0;
    if (format) {
        if (strcmp(format, "bvh") && strcmp(format, "amc"))
            return cli_usage_error(cmd, "--format must be bvh or amc, not '%s'", format);
        out_format = strcmp(format, "bvh") == 0 ? AMCIK_FORMAT_BVH : AMCIK_FORMAT_AMC;
    } else {
        int f = amcik_format_of_path(out_path);
        if (f == AMCIK_FORMAT_AMC || f == AMCIK_FORMAT_BVH)
            out_format = f;
    }
    amcik_frameset fsets[MAX_OPS];
    for (int i = 0; i < p.n_ops; i++)
        amcik_frameset_init(&fsets[i]);
    for (int i = 0; i < p.n_ops && !rc; i++)
        if (p.ops[i].kind == OP_FRAMES)
            rc = cli_frames(cmd, &fsets[i], p.ops[i].arg);

    amcik_skeleton sk;
    amcik_motion cur, next;
    amcik_mirror mp;
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    int *partner = NULL;
    int mirror_ready = 0;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&cur);
    amcik_motion_init(&next);
    amcik_mirror_init(&mp);
    cli_outputs_begin(&set);
    if (!rc)
        rc = cli_input(cmd, &set, "-s", skel);
    if (!rc)
        rc = cli_input(cmd, &set, "-m", motion);
    if (!rc && map && !strchr(map, '='))
        rc = cli_input(cmd, &set, "--map", map);
    for (int i = 0; i < p.n_ops && !rc; i++)
        if (p.ops[i].kind == OP_CONCAT) {
            rc = cli_input(cmd, &set, "--concat", p.ops[i].arg);
            if (!rc && p.ops[i].skeleton)
                rc = cli_input(cmd, &set, "--concat-skeleton", p.ops[i].skeleton);
        }
    if (!rc)
        rc = cli_output(cmd, &set, "-o", out_path, &out);
    int in_format = 0;
    if (!rc)
        rc = cli_load_clip(&sk, &cur, skel, motion, allow_truncated, &in_format);
    if (!rc && !out_format)
        out_format = in_format;
    if (!rc && in_format == AMCIK_FORMAT_BVH && out_format == AMCIK_FORMAT_AMC)
        rc = cli_usage_error(cmd, "an AMC output of a BVH clip needs an ASF skeleton written with it: "
                             "write BVH, then use amcik convert --skeleton-out");
    if (!rc && keep_numbers && out_format == AMCIK_FORMAT_BVH)
        rc = cli_usage_error(cmd, "--keep-numbers has no effect on BVH output, whose frames carry no "
                             "numbers");
    double stated = cur.frame_rate;   /* what the file states (the readers check it), or 0 */
    if (!rc && from_fps && stated > 0 && stated != from_rate)
        rc = cli_usage_error(cmd, "--from-fps %s contradicts the clip's own rate of %g frames per "
                             "second", from_fps, stated);
    double rate = stated > 0 ? stated : from_fps ? from_rate : AMCIK_DEFAULT_FRAME_RATE;

    for (int i = 0; i < p.n_ops && !rc; i++) {
        const op *x = &p.ops[i];
        if (x->kind == OP_FRAMES) {
            rc = cli_frames_inside(cmd, &fsets[i], &cur);
            if (!rc && amcik_motion_trim(&next, &sk, &cur, &fsets[i], keep_numbers, &err) != AMCIK_OK)
                rc = err.code == AMCIK_E_ARG ? cli_usage_error(cmd, "--frames: %s", err.msg)
                                             : cli_report(&err);
            if (!rc && !cli_quiet)
                fprintf(stderr, "amcik edit: --frames %s: kept %ld of %ld frames, numbered %ld-%ld\n",
                        x->arg, next.n_frames, cur.n_frames, next.frame_number[0],
                        next.frame_number[next.n_frames - 1]);
        } else if (x->kind == OP_FPS) {
            amcik_resample_report rep;
            if (amcik_resample(&next, &sk, &cur, rate, x->fps, (int)precision, &rep, &err) != AMCIK_OK)
                rc = err.code == AMCIK_E_ARG ? cli_usage_error(cmd, "--fps %s: %s", x->arg, err.msg)
                                             : cli_report(&err);
            if (!rc && !cli_quiet) {
                fprintf(stderr, "amcik edit: --fps %s: %ld frames at %g fps -> %ld at %g fps (%ld at "
                        "source instants, %ld interpolated)", x->arg, cur.n_frames, rate,
                        rep.n_frames, x->fps, rep.n_copied, rep.n_frames - rep.n_copied);
                if (rep.residual_bone >= 0 && rep.n_frames > rep.n_copied)
                    fprintf(stderr, "; largest residual of the bones with fewer than three rotation "
                            "channels %.3g deg ('%s', frame %ld)", rep.max_residual_deg,
                            sk.bones[rep.residual_bone].name, rep.residual_frame);
                fputc('\n', stderr);
            }
            rate = x->fps;
        } else if (x->kind == OP_MIRROR) {
            if (!mirror_ready) {
                partner = malloc((size_t)sk.n_bones * sizeof *partner);
                if (!partner) {
                    amcik_fail(&err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
                    rc = cli_report(&err);
                    break;
                }
                for (int b = 0; b < sk.n_bones; b++)
                    partner[b] = -1;
                if (map)
                    rc = parse_map(&sk, map, partner);
                if (!rc) {
                    amcik_mirror_find_pairs(&sk, partner);
                    if (amcik_mirror_plan(&mp, &sk, partner, asymmetric, &err) != AMCIK_OK) {
                        if (err.code == AMCIK_E_DATA && !err.path[0])
                            snprintf(err.path, sizeof err.path, "%s", skel ? skel : motion);
                        rc = cli_report(&err);
                    }
                }
                mirror_ready = !rc;
                if (!rc && !cli_quiet)
                    mirror_summary(&mp, &sk);
            }
            if (!rc && amcik_mirror_motion(&next, &sk, &mp, &cur, (int)precision, &err) != AMCIK_OK)
                rc = cli_report(&err);
        } else {
            amcik_skeleton osk;
            amcik_motion om;
            rc = load_other(x, &sk, in_format, motion, allow_truncated, &osk, &om);
            double orate = rc ? 0 : om.frame_rate;
            if (!rc && orate > 0 && orate != rate)
                rc = cli_usage_error(cmd, "--concat '%s' is at %g frames per second and the clip at "
                                     "%g: resample one of them first", x->arg, orate, rate);
            amcik_concat_options co = {x->blend, up, (int)precision};
            amcik_concat_report rep;
            if (!rc && amcik_concat(&next, &sk, &cur, &om, &co, &rep, &err) != AMCIK_OK) {
                if (err.code == AMCIK_E_ARG) {
                    rc = cli_usage_error(cmd, "--concat '%s': %s", x->arg, err.msg);
                } else {
                    snprintf(err.path, sizeof err.path, "%s", x->arg);
                    rc = cli_report(&err);
                }
            }
            if (!rc && !cli_quiet) {
                fprintf(stderr, "amcik edit: --concat %s: %ld + %ld frames", x->arg, cur.n_frames,
                        om.n_frames);
                if (x->blend)
                    fprintf(stderr, ", %ld blended", x->blend);
                if (om.n_frames > x->blend)
                    fprintf(stderr, " -> %ld; its frame %ld turned %.6g deg about %c, its root moved "
                            "by (%.6g, %.6g, %.6g)", rep.n_frames, x->blend + 1, rep.turn_deg + 0.0,
                            "xyz"[up], rep.shift[0] + 0.0, rep.shift[1] + 0.0, rep.shift[2] + 0.0);
                else
                    fprintf(stderr, " -> %ld; it turned %.6g deg about %c", rep.n_frames,
                            rep.turn_deg + 0.0, "xyz"[up]);
                if (rep.residual_bone >= 0)
                    fprintf(stderr, "; largest residual of the blended bones with fewer than three "
                            "rotation channels %.3g deg ('%s', frame %ld)", rep.max_residual_deg,
                            sk.bones[rep.residual_bone].name, rep.residual_frame);
                fputc('\n', stderr);
            }
            amcik_motion_release(&om);
            amcik_skeleton_release(&osk);
        }
        if (!rc) {
            amcik_motion_release(&cur);
            cur = next;
            amcik_motion_init(&next);
        }
    }
    if (!rc) {
        if (out_format == AMCIK_FORMAT_BVH) {
            /* Frame Time from the rate worked out above (an AMC header's
             * :SAMPLES-PER-SECOND included). */
            cur.frame_rate = rate;
            amcik_bvh_options bo = {0};
            bo.precision = (int)precision;
            if (amcik_bvh_write(&cur, &sk, out, &bo, &err) != AMCIK_OK)
                rc = cli_write_failed(&set, &err);
        } else if (amcik_amc_write(&cur, &sk, out, (int)precision, &err) != AMCIK_OK) {
            rc = cli_write_failed(&set, &err);
        }
    }
    rc = cli_outputs_end(&set, rc);
    for (int i = 0; i < p.n_ops; i++)
        amcik_frameset_release(&fsets[i]);
    free(partner);
    amcik_mirror_release(&mp);
    amcik_motion_release(&next);
    amcik_motion_release(&cur);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_edit = {
    "edit", run, "cut, resample, mirror and join clips",
    "Usage: amcik edit -s SKEL.asf -m MOTION.amc -o OUT.amc OPERATION... [options]\n"
    "       amcik edit -m CLIP.bvh -o OUT.bvh OPERATION... [options]\n"
    "\n"
    "Applies the operations in the order given, each to the result of the one\n"
    "before.  Lines an operation leaves alone are written byte for byte; the\n"
    "others with --precision digits.  A summary of each operation goes to stderr.\n"
    "\n"
    "Operations:\n"
    "      --frames SEL        keep the selected frames (e.g. 1-100,200), numbered from 1\n"
    "      --fps N             resample to N frames per second: source instants copied,\n"
    "                          the frames between by Catmull-Rom (translations) and its\n"
    "                          quaternion form (rotations), Euler branches continuous\n"
    "      --mirror            swap left and right across the sagittal plane\n"
    "      --concat FILE       append a clip of the same skeleton, moved on the floor to\n"
    "                          start where the clip ends (heading and position)\n"
    "\n"
    "Options:\n"
    "  -s, --skeleton FILE     the ASF skeleton (AMC input only)\n"
    "  -m, --motion FILE       the AMC motion or BVH clip ('-' for stdin)\n"
    "  -o, --output FILE       where to write (default '-', stdout)\n"
    "      --format F          amc or bvh (default: -o's extension, else the input's)\n"
    "      --precision N       significant digits of re-formatted values (1-17, default 6)\n"
    "      --keep-numbers      --frames keeps the frame numbers\n"
    "      --from-fps N        the clip's rate when its file states none (default 120);\n"
    "                          :SAMPLES-PER-SECOND and BVH Frame Time take precedence\n"
    "      --map L=R,...|FILE  mirror pairs besides those found by name (l/r prefix,\n"
    "                          Left/Right, _l/_r, .L/.R)\n"
    "      --asymmetric        mirror a skeleton whose sides differ in lengths,\n"
    "                          directions or limits (CMU subjects)\n"
    "      --blend N           cross-fade N frames into the --concat before it\n"
    "      --concat-skeleton F the ASF of the --concat before it (checked to be the same)\n"
    "      --up AXIS           the vertical axis for --concat: x, y (default) or z\n"
    "  -q, --quiet             no summary, no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
