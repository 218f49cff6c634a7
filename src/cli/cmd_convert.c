/*
 * cmd_convert.c - `amcik convert`: a clip from ASF/AMC to BVH and back.
 *
 *   amcik convert -s SKEL.asf -m MOTION.amc -o OUT.bvh [--order ZXY] [--units m]
 *   amcik convert -m IN.bvh -o OUT.amc --skeleton-out OUT.asf
 *
 * The output format comes from --format or the output's extension.  The
 * mapping between the formats is bvh.h's; a skeleton that needs start
 * offsets (a BVH joint whose children sit at different places) is written
 * to ASF with extra dof-less bones (amcik_skeleton_acclaim).
 */
#include "cli.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/clip.h"
#include "amcik/rot.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The BVH clip's motion on its ASF-expressible skeleton; the header's
 * "#!OML:ASF" line names the skeleton written as prov says. */
static int to_acclaim(const amcik_skeleton *sk, const amcik_motion *m, const char *asf_path,
                      amcik_provenance prov, amcik_skeleton *ask, amcik_motion *am,
                      amcik_error *err)
{
    int *map = NULL;
    int rc = amcik_skeleton_acclaim(ask, &map, sk, err);
    if (rc)
        return rc;
    char header[4096 + 128], base[4096];
    amcik_provenance_name(base, sizeof base, asf_path, prov);
    char rate[64];
    snprintf(rate, sizeof rate, "%.17g", amcik_motion_frame_rate(m));
    snprintf(header, sizeof header, "%s%.4000s%s:FULLY-SPECIFIED\n:DEGREES\n:SAMPLES-PER-SECOND %s\n",
             base[0] ? "#!OML:ASF " : "", base, base[0] ? "\n" : "", rate);
    rc = amcik_motion_create(am, ask, m->n_frames, m->n_frames ? m->frame_number[0] : 1,
                             m->angle_rad, header, err);
    if (!rc) {
        am->frame_rate = m->frame_rate;
        for (long f = 0; f < m->n_frames; f++) {
            const double *src = amcik_motion_frame(m, f);
            double *dst = amcik_motion_frame(am, f);
            for (int c = 0; c < ask->n_channels; c++)
                dst[c] = src[map[c]];
            am->frame_number[f] = m->frame_number[f];
        }
    }
    free(map);
    return rc;
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *motion = NULL, *out_path = "-", *format = NULL, *order = NULL;
    const char *prec_text = NULL, *units = NULL, *skel_out = NULL, *prov_text = NULL;
    int allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},   {"motion", 'm', &motion, NULL},
        {"output", 'o', &out_path, NULL}, {"format", 0, &format, NULL},
        {"order", 0, &order, NULL},       {"precision", 0, &prec_text, NULL},
        {"units", 0, &units, NULL},       {"skeleton-out", 0, &skel_out, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
        {"provenance", 0, &prov_text, NULL},
    };
    const cli_cmd *cmd = &cli_cmd_convert;
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(cmd, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 0, &n_pos);
    if (rc)
        return rc;
    if (!motion)
        return cli_usage_error(cmd, "needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH clip)");
    amcik_provenance prov = AMCIK_PROVENANCE_NAME;
    if (prov_text && (rc = cli_provenance(cmd, prov_text, &prov)))
        return rc;
    int to_bvh;
    if (format) {
        if (strcmp(format, "bvh") && strcmp(format, "amc"))
            return cli_usage_error(cmd, "--format must be bvh or amc, not '%s'", format);
        to_bvh = strcmp(format, "bvh") == 0;
    } else {
        int f = amcik_format_of_path(out_path);
        if (f != AMCIK_FORMAT_BVH && f != AMCIK_FORMAT_AMC)
            return cli_usage_error(cmd, "cannot tell the output format of '%s': name it .bvh or .amc, "
                                   "or give --format bvh|amc", out_path);
        to_bvh = f == AMCIK_FORMAT_BVH;
    }
    char order_up[4] = {0};
    if (order) {
        int axes[3];
        if (amcik_rot_order(order, axes) != 0)
            return cli_usage_error(cmd, "--order must be one of XYZ, XZY, YXZ, YZX, ZXY, ZYX, not '%s'",
                                   order);
        for (int i = 0; i < 3; i++)
            order_up[i] = "XYZ"[axes[i]];
    }
    if (units && strcmp(units, "file") && strcmp(units, "m") && strcmp(units, "cm"))
        return cli_usage_error(cmd, "--units must be file, m or cm, not '%s'", units);
    if (!to_bvh && (order || units))
        return cli_usage_error(cmd, "%s applies to BVH output only", order ? "--order" : "--units");
    if (to_bvh && skel_out)
        return cli_usage_error(cmd, "--skeleton-out applies to AMC output only (a BVH file holds its "
                               "skeleton)");
    long precision = 0;
    if (prec_text && (rc = cli_int(cmd, "--precision", prec_text, 1, 17, &precision)))
        return rc;

    amcik_skeleton sk, ask;
    amcik_motion m, am;
    amcik_outset set;
    FILE *out = NULL, *sout = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_skeleton_init(&ask);
    amcik_motion_init(&m);
    amcik_motion_init(&am);
    rc = cli_clip_inputs(cmd, &set, skel, motion);
    if (!rc)
        rc = cli_output(cmd, &set, "-o", out_path, &out);
    if (!rc && skel_out)
        rc = cli_output(cmd, &set, "--skeleton-out", skel_out, &sout);
    int in_format = 0;
    if (!rc)
        rc = cli_load_clip(&sk, &m, skel, motion, allow_truncated, &in_format);
    int from_bvh = in_format == AMCIK_FORMAT_BVH;
    if (!rc && from_bvh && !to_bvh && !skel_out)
        rc = cli_usage_error(cmd, "a BVH clip written as AMC needs --skeleton-out OUT.asf for its skeleton");
    if (!rc && from_bvh && units && strcmp(units, "file") != 0)
        rc = cli_usage_error(cmd, "--units %s needs the ASF's length unit; a BVH file does not say its own",
                             units);
    if (!rc && to_bvh) {
        amcik_bvh_options bo = {0};
        bo.order = order ? order_up : NULL;
        bo.precision = (int)precision;
        if (units && strcmp(units, "m") == 0)
            bo.scale = 0.0254 / sk.length_unit;
        else if (units && strcmp(units, "cm") == 0)
            bo.scale = 2.54 / sk.length_unit;
        if (precision > 0)
            amcik_motion_touch_all(&m, &sk);   /* a BVH source re-formatted whole */
        if (amcik_bvh_write(&m, &sk, out, &bo, &err) != AMCIK_OK)
            rc = cli_write_failed(&set, &err);
    } else if (!rc && from_bvh) {
        if (to_acclaim(&sk, &m, skel_out, prov, &ask, &am, &err) != AMCIK_OK)
            rc = cli_report(&err);
        else if (amcik_amc_write(&am, &ask, out, (int)precision, &err) != AMCIK_OK ||
                 amcik_asf_write(&ask, sout, &err) != AMCIK_OK)
            rc = cli_write_failed(&set, &err);
    } else if (!rc) {
        if (precision > 0)
            amcik_motion_touch_all(&m, &sk);
        if (amcik_amc_write(&m, &sk, out, (int)precision, &err) != AMCIK_OK ||
            (skel_out && amcik_asf_write(&sk, sout, &err) != AMCIK_OK))
            rc = cli_write_failed(&set, &err);
    }
    rc = cli_outputs_end(&set, rc);
    amcik_motion_release(&am);
    amcik_skeleton_release(&ask);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_convert = {
    "convert", run, "convert a clip between ASF/AMC and BVH",
    "Usage: amcik convert -s SKEL.asf -m MOTION.amc -o OUT.bvh [--order ZXY] [--units file|m|cm]\n"
    "       amcik convert -m IN.bvh -o OUT.amc --skeleton-out OUT.asf [--provenance P]\n"
    "       amcik convert -m IN.bvh -o OUT.bvh [--order XYZ] [--precision N]\n"
    "\n"
    "Writes the clip in the other format; its forward kinematics stay the same.\n"
    "Every ASF bone becomes a BVH joint of the same name at the bone's start, its\n"
    "rotation the bone's (BVH's zero pose is the ASF rest pose); leaves get an End\n"
    "Site; angles are continuous from frame to frame.  A BVH clip goes back to\n"
    "Acclaim with its skeleton in --skeleton-out (the root named 'root'; a joint\n"
    "whose siblings sit elsewhere gets a dof-less NAME_offset parent bone).  A BVH\n"
    "clip converted to BVH with no option is copied byte for byte.\n"
    "\n"
    "  -s, --skeleton FILE     the ASF skeleton (AMC input only)\n"
    "  -m, --motion FILE       the AMC motion or BVH clip ('-' for stdin)\n"
    "  -o, --output FILE       where to write (default '-', stdout, with --format)\n"
    "      --format F          bvh or amc (default: from the output's extension)\n"
    "      --order XYZ         BVH rotation channel order, any of the six (default ZXY)\n"
    "      --precision N       significant digits of written values (1-17, default 6)\n"
    "      --units U           BVH lengths in file units (default), m or cm (from the\n"
    "                          ASF's :units length: metres = value * 0.0254 / L)\n"
    "      --skeleton-out FILE the ASF skeleton of an AMC output\n"
    "      --provenance P      how the AMC output's '#!OML:ASF' line names that\n"
    "                          skeleton: name (default), full (absolute path) or none\n"
    "  -q, --quiet             no warnings\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
