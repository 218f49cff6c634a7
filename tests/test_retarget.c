/*
 * test_retarget.c - retargeting (retarget.h) with known answers on a small
 * biped (tests/data/retarget/biped.asf) walking a synthetic gait built by
 * analytic two-link IK, so that every planted foot position is known:
 *   - the hip height and root scale of the fixture, by hand;
 *   - skeleton matching: a map, and topologies that do not match; by body
 *     part (map: auto) onto a Mixamo rig, an order turned round by an
 *     entry refused at the entry, a follow effector without counterpart;
 *   - the naive copy: channels by kind across dof orders and angle units;
 *   - retargeting onto the same skeleton changes nothing beyond the solver
 *     tolerance (planted feet, follow targets met from the start);
 *   - a foot that skates in the source is planted in the result, at the
 *     mean of where it was;
 *   - a target with legs 20% shorter: the feet land at the scaled planted
 *     points, no skate, no penetration;
 *   - the script's own constraints apply on top, through the map;
 *   - the same bytes for any thread count; the summary and contacts CSV;
 * and the real CMU pairs of the issue, asserting its thresholds (skipped,
 * visibly, without ../shared/mocap).
 */
#include "helpers.h"
#include "written.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/fk.h"
#include "amcik/num.h"
#include "amcik/retarget.h"
#include "amcik/script.h"
#include "amcik/solve.h"
#include "amcik/stats.h"
#include "amcik/contacts.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define FRAMES 240
#define STEP 6.0        /* a stride: the root moves STEP per 60 frames */
#define ANKLE_Y 0.5746957711   /* 2 * 0.3 / sqrt(1.09): the toe end on y = 0 with the foot flat */

static void load(amcik_skeleton *sk, const char *name)
{
    amcik_error err;
    char path[4096];
    snprintf(path, sizeof path, "%s", amcik_test_data(name));
    if (amcik_asf_load(sk, path, NULL, NULL, &err) != AMCIK_OK) {
        print_error("%s: %s\n", path, err.msg);
        fail();
    }
}

static int bone(const amcik_skeleton *sk, const char *name)
{
    int b = amcik_skeleton_find_bone(sk, name);
    assert_true(b >= 0);
    return b;
}

/* Sagittal two-link IK (rotations about x): the femur and tibia angles, in
 * degrees, putting the ankle at (dy, dz) from the hip; the knee forward. */
static void leg_ik(double dy, double dz, double L1, double L2, double *a_deg, double *b_deg)
{
    double d = sqrt(dy * dy + dz * dz);
    double cb = (d * d - L1 * L1 - L2 * L2) / (2 * L1 * L2);
    cb = cb > 1 ? 1 : (cb < -1 ? -1 : cb);
    double b = acos(cb), psi = atan2(-dz, -dy);
    double a = psi - atan2(L2 * sin(b), L1 + L2 * cos(b));
    *a_deg = a * 180 / PI;
    *b_deg = b * 180 / PI;
}

/* The ankle of one leg at frame f: planted for 30 frames, swinging for 30;
 * phase 0 or 30; while planted the ankle drifts forward by skate a frame. */
static void ankle_at(long f, int phase, double skate, double z_hip0, double v, double *y, double *z)
{
    long g = f + phase;
    long cycle = g / 60, t = g % 60;
    /* Planted at Z_k from g = 60k to 60k + 29, Z_k = (cycle) * STEP + offsets. */
    double z0 = z_hip0 - phase * v + cycle * STEP;   /* the hip is above it mid-stance */
    if (t < 30) {
        *y = ANKLE_Y;
        *z = z0 + 1.5 + skate * (double)t;
        return;
    }
    double s = (double)(t - 29) / 31.0;
    double from = z0 + 1.5 + skate * 29.0, to = z0 + STEP + 1.5;
    *y = ANKLE_Y + 1.5 * sin(PI * s);
    *z = from + s * (to - from);
}

/* A synthetic walk on the biped: the root moves forward at v per frame, the
 * legs alternate 30 planted and 30 swinging frames with the feet flat, the
 * arms swing.  skate > 0 makes each planted ankle drift forward. */
static void make_walk(const amcik_skeleton *sk, amcik_motion *m, double skate)
{
    amcik_error err;
    assert_int_equal(amcik_motion_create(m, sk, FRAMES, 1, 0, NULL, &err), AMCIK_OK);
    double v = STEP / 60.0, root_y = 12.5 + 1 / sqrt(2.0) + ANKLE_Y;
    const char *side[2][4] = {{"lfemur", "ltibia", "lfoot", "lhumerus"},
                              {"rfemur", "rtibia", "rfoot", "rhumerus"}};
    for (long f = 0; f < FRAMES; f++) {
        double *ch = amcik_motion_frame(m, f);
        const amcik_bone *root = &sk->bones[0];
        double z_root = v * (double)f;
        ch[root->chan_offset + 0] = 0;
        ch[root->chan_offset + 1] = root_y;
        ch[root->chan_offset + 2] = z_root;
        for (int s = 0; s < 2; s++) {
            double y, z, a, b;
            ankle_at(f, s ? 30 : 0, skate, 0, v, &y, &z);
            double hip_y = root_y - 1 / sqrt(2.0);
            leg_ik(y - hip_y, z - z_root, 7, 7, &a, &b);
            ch[sk->bones[bone(sk, side[s][0])].chan_offset] = a;   /* femur rx */
            ch[sk->bones[bone(sk, side[s][1])].chan_offset] = b;   /* tibia rx */
            ch[sk->bones[bone(sk, side[s][2])].chan_offset] = -(a + b);   /* foot flat */
            const amcik_bone *hum = &sk->bones[bone(sk, side[s][3])];
            ch[hum->chan_offset + 2] = (s ? 1 : -1) * (60 + 15 * sin(2 * PI * (double)f / 60.0));
            ch[hum->chan_offset + 0] = 20 * sin(2 * PI * (double)f / 60.0 + s * PI);
        }
        int rad = bone(sk, "lradius"), rrad = bone(sk, "rradius");
        ch[sk->bones[rad].chan_offset] = 30;
        ch[sk->bones[rrad].chan_offset] = 30;
    }
}

/* End of bone b in every frame. */
static void ends(const amcik_skeleton *sk, const amcik_motion *m, int b, double *out)
{
    amcik_pose pose;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&pose, sk, &err), AMCIK_OK);
    for (long f = 0; f < m->n_frames; f++) {
        amcik_fk(sk, amcik_motion_frame(m, f), m->angle_rad ? 1 : PI / 180, &pose);
        memcpy(out + 3 * f, pose.end + 3 * b, 3 * sizeof(double));
    }
    amcik_pose_release(&pose);
}

typedef struct run {
    amcik_retargeting rt;
    amcik_motion out;
    amcik_solve_report rep;
    amcik_retarget_metrics m;
} run;

static void retarget(run *r, const amcik_skeleton *src_sk, const amcik_motion *src,
                     const amcik_skeleton *dst_sk, const amcik_script *sc, int threads)
{
    amcik_error err;
    amcik_retarget_options o;
    amcik_retarget_options_default(&o);
    o.source_motion = "synthetic.amc";
    o.source_skeleton = "biped.asf";
    o.target_skeleton = "target.asf";
    o.producer = "amcik test";
    amcik_solve_options so = {.threads = threads};
    if (amcik_retarget_prepare(&r->rt, src_sk, src, dst_sk, sc, &o, &err) != AMCIK_OK ||
        amcik_retarget_solve(&r->rt, &so, &r->out, &r->rep, &err) != AMCIK_OK ||
        amcik_retarget_evaluate(&r->rt, &r->out, &r->rep, &r->m, &err) != AMCIK_OK) {
        print_error("retarget: %s\n", err.msg);
        fail();
    }
}

/* Skate (horizontal drift summed over each contact) and penetration (the
 * deepest point below its floor) of motion m's feet, by FK of m. */
static void feet_figures(const amcik_retargeting *rt, const amcik_motion *m, double *skate,
                         double *pen)
{
    amcik_pose pose;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&pose, rt->dst_sk, &err), AMCIK_OK);
    int nt = rt->n_feet;
    double *p = malloc((size_t)(m->n_frames * (nt > 0 ? nt : 1)) * 3 * sizeof *p);
    for (long f = 0; f < m->n_frames; f++) {
        amcik_fk(rt->dst_sk, amcik_motion_frame(m, f), amcik_motion_angle_scale(m), &pose);
        for (int j = 0; j < nt; j++)
            memcpy(p + 3 * (f * nt + j), pose.end + 3 * rt->feet_dst[j], 3 * sizeof *p);
    }
    *skate = *pen = 0;
    for (int k = 0; k < rt->contacts.n; k++) {
        const amcik_contact *c = &rt->contacts.c[k];
        for (long f = c->first + 1; f <= c->last; f++) {
            const double *a = p + 3 * ((f - 1) * nt + c->foot), *b = p + 3 * (f * nt + c->foot);
            *skate += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[2] - a[2]) * (b[2] - a[2]));
        }
    }
    for (long f = 0; f < m->n_frames; f++)
        for (int j = 0; j < nt; j++)
            *pen = fmax(*pen, rt->floor[j] - p[3 * (f * nt + j) + 1]);
    free(p);
    amcik_pose_release(&pose);
}

/* The retarget's figures from the written bytes: the rows (written.h), and
 * skate, penetration and reach of the file read back, for the result and
 * for the naive copy as it would be written. */
static written_check metrics_recheck(const run *r)
{
    const amcik_skeleton *sk = r->rt.dst_sk;
    written_check wc = written_recheck(sk, &r->rt.plan, &r->rt.naive, &r->out, &r->rep, AMCIK_AMC_PRECISION);
    const amcik_motion *ms[2] = {&r->out, &r->rt.naive};
    const double want_skate[2] = {r->m.skate_total_result, r->m.skate_total_naive};
    const double want_pen[2] = {r->m.penetration_max_result, r->m.penetration_max_naive};
    for (int k = 0; k < 2; k++) {
        size_t len;
        char *bytes = written_bytes(ms[k], sk, AMCIK_AMC_PRECISION, &len);
        amcik_motion back;
        written_read(&back, sk, bytes, len);
        double skate, pen;
        feet_figures(&r->rt, &back, &skate, &pen);
        if (fabs(skate - want_skate[k]) > 1e-12 * (1 + skate) || fabs(pen - want_pen[k]) > 1e-12) {
            print_error("%s: skate %.9g and penetration %.9g reported, %.9g and %.9g in the file\n",
                        k ? "naive" : "result", want_skate[k], want_pen[k], skate, pen);
            fail();
        }
        if (k == 0) {
            /* Reach: the rows' errors of the file (written_recheck matched them
             * to the rows), counted within the tolerance per effector. */
            amcik_pose pose;
            amcik_error err;
            assert_int_equal(amcik_pose_init(&pose, sk, &err), AMCIK_OK);
            long *within = calloc((size_t)r->m.n_reach + 1, sizeof *within);
            for (long i = 0; i < r->rep.n_rows; i++) {
                const amcik_solve_row *row = &r->rep.rows[i];
                int e = row->eff - r->rt.eff_follow;
                if (e < 0 || e >= r->m.n_reach)
                    continue;
                long f = amcik_motion_find_frame(&back, row->frame);
                amcik_fk(sk, amcik_motion_frame(&back, f), amcik_motion_angle_scale(&back), &pose);
                double p[3];
                written_effector(&r->rt.plan, row->eff, &pose, p);
                within[e] += written_dist(row->target, p) <= AMCIK_RETARGET_REACH_TOL;
            }
            for (int e = 0; e < r->m.n_reach; e++)
                assert_int_equal(within[e], r->m.reach[e].within);
            free(within);
            amcik_pose_release(&pose);
        }
        amcik_motion_release(&back);
        free(bytes);
    }
    return wc;
}

static void run_release(run *r)
{
    amcik_retarget_metrics_release(&r->m);
    amcik_solve_report_release(&r->rep);
    amcik_motion_release(&r->out);
    amcik_retarget_release(&r->rt);
}

/* ---- Known answers ------------------------------------------------------- */

static void test_hip_height(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load(&sk, "retarget/biped.asf");
    int feet[2] = {bone(&sk, "ltoes"), bone(&sk, "rtoes")};
    double want = 1 / sqrt(2.0) + 14 + 0.6 / sqrt(1.09);
    assert_near(amcik_hip_height(&sk, feet, 2), want, 1e-12);
    assert_near(amcik_hip_height(&sk, NULL, 0), want, 1e-12);   /* the toes are lowest */
    /* Legs 20% shorter: femur, tibia, foot, toes; the hip joint stays. */
    unsigned char leg[64] = {0};
    amcik_skeleton_legs(&sk, leg);
    assert_true(leg[bone(&sk, "lfemur")] && leg[bone(&sk, "rtoes")]);
    assert_false(leg[bone(&sk, "lhipjoint")] || leg[bone(&sk, "lowerback")] || leg[0]);
    double factor[64];
    for (int b = 0; b < sk.n_bones; b++)
        factor[b] = leg[b] ? 0.8 : 1.0;
    amcik_error err;
    assert_int_equal(amcik_skeleton_scale(&sk, factor, &err), AMCIK_OK);
    assert_near(amcik_hip_height(&sk, feet, 2), 1 / sqrt(2.0) + 0.8 * (14 + 0.6 / sqrt(1.09)), 1e-12);
    factor[3] = 0;
    assert_int_equal(amcik_skeleton_scale(&sk, factor, &err), AMCIK_E_ARG);
    amcik_skeleton_release(&sk);
}

static void test_match(void **state)
{
    (void)state;
    amcik_skeleton a, b;
    amcik_error err;
    int map[64];
    load(&a, "retarget/biped.asf");
    load(&b, "retarget/biped-reparented.asf");
    assert_int_equal(amcik_retarget_match(&a, &b, NULL, "biped-reparented.asf", map, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "the skeletons differ: bone 'head' hangs from 'thorax' in the "
                                 "source, but target bone 'head' hangs from 'lowerback'");
    assert_string_equal(err.path, "biped-reparented.asf");
    amcik_skeleton_release(&b);
    load(&b, "retarget/biped-noarm.asf");
    assert_int_equal(amcik_retarget_match(&a, &b, NULL, "t.asf", map, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "source bone 'rhand' is not in the target skeleton (did you mean "
                                 "'lhand'? map it under retarget: map)");
    assert_int_equal(amcik_retarget_match(&b, &a, NULL, "t.asf", map, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "the skeletons differ: target bone 'rhand' has no source bone");
    amcik_skeleton_release(&b);
    /* Renamed feet: an error naming the bone, then a map that fixes it. */
    load(&b, "retarget/biped-renamed.asf");
    assert_int_equal(amcik_retarget_match(&a, &b, NULL, "r.asf", map, &err), AMCIK_E_DATA);
    assert_non_null(strstr(err.msg, "'lfoot' is not in the target skeleton"));
    amcik_script sc;
    const char *text = "version: 1\nretarget:\n  map: {lfoot: lankle, ltoes: ltoe, rtoes: rtoe}\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &a, &err), AMCIK_OK);
    assert_int_equal(amcik_retarget_match(&a, &b, &sc.retarget, "r.asf", map, &err), AMCIK_OK);
    assert_int_equal(map[bone(&a, "lfoot")], bone(&b, "lankle"));
    assert_int_equal(map[bone(&a, "rtoes")], bone(&b, "rtoe"));
    assert_int_equal(map[bone(&a, "head")], bone(&b, "head"));
    amcik_script_release(&sc);
    /* A map onto a bone the target lacks. */
    text = "version: 1\nretarget:\n  map: {lfoot: nosuch}\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &a, &err), AMCIK_OK);
    assert_int_equal(amcik_retarget_match(&a, &b, &sc.retarget, "r.asf", map, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "retarget map sends bone 'lfoot' to 'nosuch', which is not in the "
                                 "target skeleton 'r.asf'");
    assert_string_equal(err.path, "m.yaml");   /* at the map entry */
    assert_int_equal(err.line, 3);
    assert_int_equal(err.column, 16);
    amcik_script_release(&sc);
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&a);
}

/* The naive copy takes each channel by kind: a target whose bones list their
 * dofs in another order and whose angles are radians gets the same pose. */
static void test_naive_copy_by_kind(void **state)
{
    (void)state;
    amcik_test_bone s1[] = {{"lfemur", 0, {0, -1, 0}, 7, {0, 0, 0}, NULL, "rx ry rz"},
                            {"lfoot", 1, {0, 0, 1}, 2, {0, 0, 0}, NULL, "rx rz"}};
    amcik_test_bone s2[] = {{"lfemur", 0, {0, -1, 0}, 3.5, {0, 0, 0}, NULL, "rz rx ry"},
                            {"lfoot", 1, {0, 0, 1}, 1, {0, 0, 0}, NULL, "rz ry rx"}};
    amcik_skeleton a, b;
    amcik_test_build(&a, s1, 2, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    amcik_test_build(&b, s2, 2, "rz ty tx tz ry rx", NULL, NULL, NULL, 1);
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_motion_create(&m, &a, 3, 1, 0, NULL, &err), AMCIK_OK);
    for (long f = 0; f < 3; f++) {
        double *c = amcik_motion_frame(&m, f);
        for (int k = 0; k < a.n_channels; k++)
            c[k] = 10.0 * (double)(k + 1) + (double)f;
    }
    amcik_script sc;
    const char *text = "version: 1\nretarget:\n  follow: [lfoot]\n  contacts: {feet: [lfoot]}\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "t.yaml", &a, &err), AMCIK_OK);
    amcik_retargeting rt;
    assert_int_equal(amcik_retarget_prepare(&rt, &a, &m, &b, &sc, NULL, &err), AMCIK_OK);
    double s = rt.root_scale;
    assert_near(s, 0.5, 1e-15);   /* hip heights 7 and 3.5 */
    for (long f = 0; f < 3; f++) {
        const double *in = amcik_motion_frame(&m, f), *out = amcik_motion_frame(&rt.naive, f);
        /* a's root: tx ty tz rx ry rz at 0..5; b's root: rz ty tx tz ry rx. */
        double r = PI / 180;
        assert_near(out[0], in[5] * r, 1e-12);
        assert_near(out[1], in[1] * s, 1e-12);
        assert_near(out[2], in[0] * s, 1e-12);
        assert_near(out[3], in[2] * s, 1e-12);
        assert_near(out[4], in[4] * r, 1e-12);
        assert_near(out[5], in[3] * r, 1e-12);
        /* lfemur: a rx ry rz at 6..8, b rz rx ry at 6..8. */
        assert_near(out[6], in[8] * r, 1e-12);
        assert_near(out[7], in[6] * r, 1e-12);
        assert_near(out[8], in[7] * r, 1e-12);
        /* lfoot: a rx rz at 9..10, b rz ry rx: ry absent in a, 0. */
        assert_near(out[9], in[10] * r, 1e-12);
        assert_near(out[10], 0, 0);
        assert_near(out[11], in[9] * r, 1e-12);
        assert_int_equal(rt.naive.frame_number[f], m.frame_number[f]);
    }
    assert_true(rt.naive.angle_rad);
    assert_non_null(strstr(rt.naive.header, "# root scale: 0.5"));
    assert_non_null(strstr(rt.naive.header, ":RADIANS"));
    amcik_retarget_release(&rt);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&a);
}

/* Onto the same skeleton, with planted feet in the source: nothing changes
 * beyond the solver's tolerance. */
static void test_identity(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load(&sk, "retarget/biped.asf");
    amcik_motion src;
    make_walk(&sk, &src, 0);
    amcik_script sc;
    amcik_script_init(&sc);
    run r;
    retarget(&r, &sk, &src, &sk, &sc, 2);
    assert_near(r.rt.root_scale, 1.0, 0);
    assert_true(r.rt.contacts.n >= 6);   /* 4 planted phases per foot, minus the clip's edges */
    /* Unchanged as written: every value the source's at 6 digits, give or
     * take what the solver moved below the tolerance. */
    double worst = 0;
    long same = 0, n_values = (long)FRAMES * sk.n_channels;
    for (long i = 0; i < n_values; i++) {
        worst = fmax(worst, fabs(r.out.values[i] - amcik_round_g(src.values[i], 6)));
        same += r.out.values[i] == amcik_round_g(src.values[i], 6);
    }
    assert_true(worst < 1e-6);
    assert_true(same >= n_values * 9 / 10);
    /* Every effector already where it should be: the solver's tolerance. */
    for (long k = 0; k < r.rep.n_rows; k++)
        assert_true(r.rep.rows[k].error_after <= 1e-4);
    /* The figures are the written file's: the source rounded to 6 digits
     * moves the planted feet by a few 1e-5 a frame, in the naive copy as in
     * the result, which keeps it. */
    assert_near(r.m.skate_total_result, r.m.skate_total_naive, 1e-9);
    assert_true(r.m.skate_total_result < 5e-3);
    assert_near(r.m.penetration_max_result, 0, 1e-4);
    assert_near(r.m.max_extra_jump_deg, 0, 1e-6);
    assert_near(r.m.within_min, 1, 0);
    assert_near(r.rt.root_shift_max, 0, 0);
    assert_near(r.rt.lift_max, 0, 0);
    metrics_recheck(&r);
    run_release(&r);
    amcik_motion_release(&src);
    amcik_skeleton_release(&sk);
}

/* A source foot that skates 0.02 a frame while planted: onto itself, the
 * result holds each contact's planted point still, at its mean. */
static void test_planted_foot(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load(&sk, "retarget/biped.asf");
    amcik_motion src;
    make_walk(&sk, &src, 0.02);
    amcik_script sc;
    amcik_script_init(&sc);
    run r;
    retarget(&r, &sk, &src, &sk, &sc, 1);
    int toes[2] = {bone(&sk, "ltoes"), bone(&sk, "rtoes")};
    double *ps = malloc(3 * FRAMES * sizeof *ps), *po = malloc(3 * FRAMES * sizeof *po);
    assert_true(r.rt.contacts.n >= 6);
    for (int k = 0; k < r.rt.contacts.n; k++) {
        const amcik_contact *c = &r.rt.contacts.c[k];
        ends(&sk, &src, toes[c->foot], ps);
        ends(&sk, &r.out, toes[c->foot], po);
        /* The source drifts 0.02 a frame; the result stays on the mean. */
        assert_near(ps[3 * c->last + 2] - ps[3 * c->first + 2], 0.02 * (double)(c->last - c->first), 1e-6);
        for (long f = c->first; f <= c->last; f++)
            for (int d = 0; d < 3; d++)
                assert_near(po[3 * f + d], c->mean[d], 1e-3);
    }
    assert_true(r.m.skate_total_naive > 1.0);
    assert_true(r.m.skate_total_result < 1e-3 * r.m.skate_total_naive);
    metrics_recheck(&r);
    assert_true(r.m.skate_cut > 0.999);
    assert_true(r.m.within_min >= 0.99);
    assert_true(r.m.max_extra_jump_deg <= 5);
    free(ps);
    free(po);
    run_release(&r);
    amcik_motion_release(&src);
    amcik_skeleton_release(&sk);
}

/* A target whose legs are 20% shorter: the root scale is the hip ratio, the
 * feet land where the scaled source planted them, and stay. */
static void test_short_legs(void **state)
{
    (void)state;
    amcik_skeleton sk, shortl;
    load(&sk, "retarget/biped.asf");
    load(&shortl, "retarget/biped.asf");
    unsigned char leg[64] = {0};
    double factor[64];
    amcik_skeleton_legs(&shortl, leg);
    for (int b = 0; b < shortl.n_bones; b++)
        factor[b] = leg[b] ? 0.8 : 1.0;
    amcik_error err;
    assert_int_equal(amcik_skeleton_scale(&shortl, factor, &err), AMCIK_OK);
    amcik_motion src;
    make_walk(&sk, &src, 0);
    amcik_script sc;
    amcik_script_init(&sc);
    run r;
    retarget(&r, &sk, &src, &shortl, &sc, 2);
    double h = 14 + 0.6 / sqrt(1.09), j = 1 / sqrt(2.0), s = (j + 0.8 * h) / (j + h);
    assert_near(r.rt.root_scale, s, 1e-12);
    /* Follow targets scale by the limbs' lengths: the legs' 0.8, the arms' 1. */
    for (int i = 0; i < r.rt.n_follow; i++) {
        int is_leg = strstr(shortl.bones[r.rt.follow[i]].name, "foot") != NULL;
        assert_near(r.rt.follow_scale[i], is_leg ? 0.8 : 1.0, 1e-12);
    }
    int toes[2] = {bone(&sk, "ltoes"), bone(&sk, "rtoes")};
    double *ps = malloc(3 * FRAMES * sizeof *ps), *po = malloc(3 * FRAMES * sizeof *po);
    for (int k = 0; k < r.rt.contacts.n; k++) {
        const amcik_contact *c = &r.rt.contacts.c[k];
        ends(&sk, &src, toes[c->foot], ps);
        ends(&shortl, &r.out, toes[c->foot], po);
        for (long f = c->first; f <= c->last; f++)
            for (int d = 0; d < 3; d++)
                assert_near(po[3 * f + d], s * ps[3 * f + d], 1e-3);
    }
    /* The naive toe is s R + J + 0.8 L where the source's R + J + L stays put
     * (R the root, J the hip joint, L the leg to the toe): it drifts by
     * (s - 0.8) times the root's path, v = STEP / 60 a frame. */
    double want = 0;
    for (int k = 0; k < r.rt.contacts.n; k++)
        want += (s - 0.8) * (STEP / 60.0) * (double)(r.rt.contacts.c[k].last - r.rt.contacts.c[k].first);
    /* Give or take the naive copy's rounding to 6 digits, as written. */
    assert_near(r.m.skate_total_naive, want, 2e-4);
    assert_true(r.m.skate_cut >= 0.99);
    assert_true(r.m.penetration_max_result <= 1e-3);
    assert_true(r.m.within_min >= 0.99);
    assert_true(r.m.max_extra_jump_deg <= 5);
    metrics_recheck(&r);
    /* The output is the target's AMC and says where it came from. */
    assert_int_equal(r.out.n_channels, shortl.n_channels);
    assert_non_null(strstr(r.out.header, "# source motion: synthetic.amc"));
    assert_non_null(strstr(r.out.header, "# target skeleton: target.asf"));
    free(ps);
    free(po);
    run_release(&r);
    amcik_motion_release(&src);
    amcik_skeleton_release(&shortl);
    amcik_skeleton_release(&sk);
}

/* The script's constraints apply on the target, through the map: the head
 * moved forward and down by an offset (computed on the naive copy) on a
 * target whose foot bones are renamed.  Down too: the biped's spine stands
 * straight, so a head moved forward alone would leave the spine's reach
 * (and end unreachable, at the closest reach). */
static void test_script_on_top(void **state)
{
    (void)state;
    amcik_skeleton sk, ren;
    load(&sk, "retarget/biped.asf");
    load(&ren, "retarget/biped-renamed.asf");
    amcik_motion src;
    make_walk(&sk, &src, 0);
    const char *text =
        "version: 1\n"
        "constraints:\n"
        "  - {name: head-fwd, effector: head, chain: lowerback, offset: [0, -0.2, 0.5]}\n"
        "retarget:\n"
        "  map: {lfoot: lankle, ltoes: ltoe, rtoes: rtoe}\n"
        "  follow: [lfoot, rfoot]\n";
    amcik_script sc;
    amcik_error err;
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "s.yaml", &sk, &err), AMCIK_OK);
    run r;
    retarget(&r, &sk, &src, &ren, &sc, 1);
    int e = r.rt.eff_script;
    assert_string_equal(r.rt.plan.eff[e].name, "head-fwd");
    assert_int_equal(r.rt.plan.eff[e].bone, bone(&ren, "head"));
    assert_string_equal(r.rt.plan.eff[r.rt.eff_pin].name, "pin-ltoe");
    assert_string_equal(r.rt.plan.eff[r.rt.eff_follow].name, "follow-lankle");
    double *pn = malloc(3 * FRAMES * sizeof *pn), *po = malloc(3 * FRAMES * sizeof *po);
    ends(&ren, &r.rt.naive, bone(&ren, "head"), pn);
    ends(&ren, &r.out, bone(&ren, "head"), po);
    for (long f = 0; f < FRAMES; f++) {
        assert_near(po[3 * f + 1] - pn[3 * f + 1], -0.2, 1e-3);
        assert_near(po[3 * f + 2] - pn[3 * f + 2], 0.5, 1e-3);
    }
    for (long i = 0; i < r.rep.n_rows; i++)
        if (r.rep.rows[i].eff == e)
            assert_int_equal(r.rep.rows[i].status, AMCIK_IK_CONVERGED);
    free(pn);
    free(po);
    run_release(&r);
    amcik_script_release(&sc);
    amcik_motion_release(&src);
    amcik_skeleton_release(&ren);
    amcik_skeleton_release(&sk);
}

/* The same output and rows for 1 and 4 threads; the summary and CSV. */
static void test_threads_and_reports(void **state)
{
    (void)state;
    amcik_skeleton sk, big;
    load(&sk, "retarget/biped.asf");
    load(&big, "retarget/biped.asf");
    double factor[64];
    for (int b = 0; b < big.n_bones; b++)
        factor[b] = 1.15;
    amcik_error err;
    assert_int_equal(amcik_skeleton_scale(&big, factor, &err), AMCIK_OK);
    amcik_motion src;
    make_walk(&sk, &src, 0.01);
    amcik_script sc;
    amcik_script_init(&sc);
    run r1, r4;
    retarget(&r1, &sk, &src, &big, &sc, 1);
    retarget(&r4, &sk, &src, &big, &sc, 4);
    assert_near(r1.rt.root_scale, 1.15, 1e-12);
    assert_memory_equal(r1.out.values, r4.out.values, (size_t)FRAMES * big.n_channels * sizeof(double));
    assert_int_equal(r1.rep.n_rows, r4.rep.n_rows);
    assert_memory_equal(r1.rep.rows, r4.rep.rows, (size_t)r1.rep.n_rows * sizeof *r1.rep.rows);
    size_t l1, l4;
    char *b1 = written_bytes(&r1.out, &big, 0, &l1), *b4 = written_bytes(&r4.out, &big, 0, &l4);
    assert_int_equal(l1, l4);
    assert_memory_equal(b1, b4, l1);
    free(b1);
    free(b4);
    metrics_recheck(&r1);
    char *json = NULL;
    assert_int_equal(amcik_retarget_summary_json(&r1.rt, &r1.m, &json, &err), AMCIK_OK);
    assert_true(strncmp(json, "\"retarget\": {", 13) == 0);
    const char *keys[] = {"\"root_scale\": 1.15", "\"skate\": {\"naive\": ", "\"penetration\": ",
                          "\"within_tolerance_min\": ", "\"max_extra_jump_deg\": ",
                          "\"feet\": [", "\"foot\": \"ltoes\"", "\"skate_cut\": ",
                          "\"effectors\": [", "\"name\": \"follow-lhand\"", "\"limb_scale\": 1.15",
                          "\"contacts\": [",
                          "\"pin\": ["};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        if (!strstr(json, keys[k])) {
            print_error("summary lacks %s:\n%s\n", keys[k], json);
            fail();
        }
    /* The summary document with the retarget member parses as one object:
     * balanced braces and brackets outside strings. */
    amcik_constraint_summary *sum = calloc((size_t)r1.rt.plan.n_eff, sizeof *sum);
    assert_int_equal(amcik_stats_summarize(&r1.rt.plan, &r1.rep, sum, &err), AMCIK_OK);
    char *doc = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&doc, &len);
    assert_int_equal(amcik_stats_write_json(fp, &big, &r1.rt.plan, &r1.rep, sum, json, &err), AMCIK_OK);
    fclose(fp);
    int depth = 0, in_str = 0;
    for (const char *c = doc; *c; c++) {
        if (*c == '"' && (c == doc || c[-1] != '\\'))
            in_str = !in_str;
        if (in_str)
            continue;
        depth += (*c == '{' || *c == '[') - (*c == '}' || *c == ']');
        assert_true(depth >= 0);
    }
    assert_int_equal(depth, 0);
    free(doc);
    free(sum);
    free(json);
    char *csv = NULL;
    fp = open_memstream(&csv, &len);
    assert_int_equal(amcik_retarget_write_contacts_csv(fp, &r1.rt, &r1.m, &err), AMCIK_OK);
    fclose(fp);
    assert_true(strncmp(csv, "foot,first,last,frames,pin_x,pin_y,pin_z,skate_naive,skate_result\nltoes,", 72) == 0);
    free(csv);
    /* A retarget is solved once. */
    amcik_motion again;
    amcik_solve_report rep;
    amcik_solve_options so = {.threads = 1};
    assert_int_equal(amcik_retarget_solve(&r1.rt, &so, &again, &rep, &err), AMCIK_E_ARG);
    run_release(&r1);
    run_release(&r4);
    amcik_motion_release(&src);
    amcik_skeleton_release(&big);
    amcik_skeleton_release(&sk);
}

/* ---- The real clips ------------------------------------------------------ */

typedef struct pair {
    const char *src_asf, *src_amc, *dst_asf;
} pair;

static void test_real_pairs(void **state)
{
    (void)state;
    if (!amcik_test_shared("cmu")) {
        print_message("skipped: ../shared/mocap is absent\n");
        skip();
    }
    static const pair pairs[] = {
        {"subject-a/skeleton.asf", "subject-a/walk.amc", "subject-md/md.asf"},
        {"subject-a/skeleton.asf", "subject-a/running.amc", "subject-md/md.asf"},
        {"subject-a/skeleton.asf", "subject-a/jump.amc", "subject-md/md.asf"},
        {"subject-a/skeleton.asf", "subject-a/walk.amc", "subject-131/131.asf"},
        {"subject-a/skeleton.asf", "subject-a/running.amc", "subject-131/131.asf"},
        {"subject-a/skeleton.asf", "subject-a/jump.amc", "subject-131/131.asf"},
        {"subject-131/131.asf", "subject-131/131_01.amc", "subject-a/skeleton.asf"},
        {"subject-131/131.asf", "subject-131/131_02.amc", "subject-a/skeleton.asf"},
        {"subject-131/131.asf", "subject-131/131_03.amc", "subject-a/skeleton.asf"},
        {"subject-131/131.asf", "subject-131/131_04.amc", "subject-a/skeleton.asf"},
    };
    int bad = 0;
    long more_digits = 0, solved = 0;
    double worst_achieved = 0, worst_converged = 0;
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        char a[4096], m[4096], b[4096], name[128];
        snprintf(a, sizeof a, "%s", amcik_test_shared("cmu/"));
        strcat(a, pairs[i].src_asf);
        snprintf(m, sizeof m, "%s", amcik_test_shared("cmu/"));
        strcat(m, pairs[i].src_amc);
        snprintf(b, sizeof b, "%s", amcik_test_shared("cmu/"));
        strcat(b, pairs[i].dst_asf);
        amcik_skeleton ska, skb;
        amcik_motion src;
        amcik_error err;
        assert_int_equal(amcik_asf_load(&ska, a, NULL, NULL, &err), AMCIK_OK);
        assert_int_equal(amcik_asf_load(&skb, b, NULL, NULL, &err), AMCIK_OK);
        assert_int_equal(amcik_amc_load(&src, &ska, m, &err), AMCIK_OK);
        amcik_script sc;
        amcik_script_init(&sc);
        run r;
        retarget(&r, &ska, &src, &skb, &sc, 4);
        written_check wc = metrics_recheck(&r);
        worst_achieved = fmax(worst_achieved, wc.worst_achieved);
        worst_converged = fmax(worst_converged, wc.worst_converged);
        more_digits += r.rep.frames_more_digits;
        solved += r.rep.frames_solved;
        double worst_reach = 1;
        for (int e = 0; e < r.m.n_reach; e++)
            if (r.m.reach[e].frames > 0)
                worst_reach = fmin(worst_reach, (double)r.m.reach[e].within / (double)r.m.reach[e].frames);
        snprintf(name, sizeof name, "%s -> %s", strrchr(pairs[i].src_amc, '/') + 1,
                 strrchr(pairs[i].dst_asf, '/') + 1);
        int ok = r.m.skate_cut >= 0.9 && r.m.penetration_max_result <= 0.05 &&
                 worst_reach >= 0.99 && r.m.max_extra_jump_deg <= 5;
        print_message("%-28s %2d contacts  skate %7.3f -> %.5f (cut %.2f%%)  penetration %.3f -> %.4f  "
                      "within 1e-3 >= %.2f%%  extra jump %.2f deg%s\n",
                      name, r.rt.contacts.n, r.m.skate_total_naive, r.m.skate_total_result,
                      100 * r.m.skate_cut, r.m.penetration_max_naive, r.m.penetration_max_result,
                      100 * worst_reach, r.m.max_extra_jump_deg, ok ? "" : "  <-- FAILS");
        bad += !ok;
        run_release(&r);
        amcik_motion_release(&src);
        amcik_skeleton_release(&skb);
        amcik_skeleton_release(&ska);
    }
    print_message("the written files: achieved off FK(written) by at most %.3g, converged rows at most "
                  "%.4g from target; %ld of %ld solved frames (%.2f%%) needed more than 6 digits\n",
                  worst_achieved, worst_converged, more_digits, solved,
                  100.0 * (double)more_digits / (double)solved);
    assert_int_equal(bad, 0);
}

/* The two passes report progress as one count of frames: done never goes
 * back, the total grows at most once (when pass 1 has found the lifts and
 * shifts), and the last call has done == total. */
typedef struct progress_log {
    long calls, last_done, last_total, first_total;
    int monotone;
} progress_log;

static void log_progress(void *ctx, long done, long total)
{
    progress_log *p = ctx;
    if (p->calls++ == 0)
        p->first_total = total;
    p->monotone &= done >= p->last_done && done <= total && total >= p->last_total;
    p->last_done = done;
    p->last_total = total;
}

static void test_progress(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load(&sk, "retarget/biped.asf");
    amcik_motion src;
    make_walk(&sk, &src, 0.02);
    amcik_script sc;
    amcik_script_init(&sc);
    amcik_retargeting rt;
    amcik_motion out;
    amcik_solve_report rep;
    amcik_error err;
    progress_log log = {0, 0, 0, 0, 1};
    amcik_solve_options so = {.threads = 2, .progress = log_progress, .progress_ctx = &log};
    assert_int_equal(amcik_retarget_prepare(&rt, &sk, &src, &sk, &sc, NULL, &err), AMCIK_OK);
    long pinned = rt.frames_pass2;
    assert_int_equal(amcik_retarget_solve(&rt, &so, &out, &rep, &err), AMCIK_OK);
    assert_true(log.monotone);
    assert_int_equal(log.first_total, FRAMES + pinned);
    assert_int_equal(log.last_total, FRAMES + rt.frames_pass2);
    assert_int_equal(log.last_done, log.last_total);
    amcik_solve_report_release(&rep);
    amcik_motion_release(&out);
    amcik_retarget_release(&rt);
    amcik_motion_release(&src);
    amcik_skeleton_release(&sk);
}

/* Scaling that would carry a length past DBL_MAX is refused, the skeleton
 * left as it was (amcik asf --scale 1e308 would write "length inf"). */
static void test_scale_refused(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load(&sk, "retarget/biped.asf");
    double factor[64], len1 = sk.bones[1].length;
    amcik_error err;
    for (int b = 0; b < sk.n_bones; b++)
        factor[b] = 1e308;
    assert_int_equal(amcik_skeleton_scale(&sk, factor, &err), AMCIK_E_ARG);
    assert_non_null(strstr(err.msg, "gives a length past the largest double"));
    assert_near(sk.bones[1].length, len1, 0);
    /* Each length fits, their sum does not: the rest pose would not. */
    for (int b = 0; b < sk.n_bones; b++)
        factor[b] = 1e307 / sk.bones[b > 0 ? b : 1].length;
    assert_int_equal(amcik_skeleton_scale(&sk, factor, &err), AMCIK_E_ARG);
    assert_non_null(strstr(err.msg, "rest pose"));
    assert_near(sk.bones[1].length, len1, 0);
    amcik_skeleton_release(&sk);
}

/* map: auto: the bones by body part onto a Mixamo rig of another
 * topology; an explicit entry that turns the order round is refused at
 * the entry; a default follow effector the target lacks is refused by
 * name. */
static void test_match_auto(void **state)
{
    (void)state;
    amcik_skeleton a, mx;
    amcik_motion mm;
    amcik_error err;
    load(&a, "../../motions/sample.asf");
    assert_int_equal(amcik_bvh_load(&mx, &mm, amcik_test_data("bvh/mixamo.bvh"), NULL, NULL, &err),
                     AMCIK_OK);
    int map[64];
    amcik_script sc;
    const char *text = "version: 1\nretarget:\n  map: auto\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &a, &err), AMCIK_OK);
    assert_int_equal(sc.retarget.map_mode, AMCIK_MAP_AUTO);
    assert_int_equal(amcik_retarget_match(&a, &mx, &sc.retarget, "mixamo.bvh", map, &err), AMCIK_OK);
    assert_int_equal(map[0], 0);
    assert_int_equal(map[bone(&a, "lfemur")], bone(&mx, "mixamorig:LeftUpLeg"));
    assert_int_equal(map[bone(&a, "thorax")], bone(&mx, "mixamorig:Spine2"));
    assert_int_equal(map[bone(&a, "lhipjoint")], -1);
    amcik_script_release(&sc);
    /* By names the same pair is refused, with the way out. */
    assert_int_equal(amcik_retarget_match(&a, &mx, NULL, "mixamo.bvh", map, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "source bone 'lhipjoint' is not in the target skeleton (map it "
                                 "under retarget: map, or match the bones by body part with map: "
                                 "auto)");
    text = "version: 1\nretarget:\n  map: [auto, {lowerback: 'mixamorig:Spine2'}]\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &a, &err), AMCIK_OK);
    assert_int_equal(amcik_retarget_match(&a, &mx, &sc.retarget, "mixamo.bvh", map, &err),
                     AMCIK_E_DATA);
    assert_string_equal(err.msg, "retarget map sends 'lowerback' to 'mixamorig:Spine2' and "
                                 "'upperback' to 'mixamorig:Spine', which is above it in the "
                                 "target skeleton 'mixamo.bvh'");
    assert_string_equal(err.path, "m.yaml");
    assert_int_equal(err.line, 3);
    assert_int_equal(err.column, 27);
    amcik_script_release(&sc);
    /* Two names in one map, and a name amcik does not know. */
    text = "version: 1\nretarget:\n  map: [auto, names]\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &a, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "'map' names two matchings (the first on line 3)");
    text = "version: 1\nretarget:\n  map: mixamo\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &a, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "'map' must be auto, names or a mapping of source bone to target "
                                 "bone, found 'mixamo'");
    amcik_motion_release(&mm);
    amcik_skeleton_release(&mx);
    /* A target without a right hand: the default follow effector 'rhand' has none. */
    amcik_skeleton b;
    load(&b, "retarget/biped.asf");
    amcik_skeleton_release(&a);
    load(&a, "retarget/biped-noarm.asf");
    amcik_motion m;
    assert_int_equal(amcik_motion_create(&m, &b, 2, 1, 0, NULL, &err), AMCIK_OK);
    text = "version: 1\nretarget:\n  map: auto\n";
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "m.yaml", &b, &err), AMCIK_OK);
    amcik_retargeting rt;
    amcik_retarget_options o;
    amcik_retarget_options_default(&o);
    o.target_skeleton = "noarm.asf";
    assert_int_equal(amcik_retarget_prepare(&rt, &b, &m, &a, &sc, &o, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "follow effector 'rhand' (right hand) has no counterpart in the "
                                 "target skeleton 'noarm.asf' (map it under retarget: map, or leave "
                                 "it out of follow)");
    assert_string_equal(err.path, "m.yaml");
    assert_int_equal(err.line, 2);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hip_height),          cmocka_unit_test(test_match),
        cmocka_unit_test(test_naive_copy_by_kind),  cmocka_unit_test(test_identity),
        cmocka_unit_test(test_planted_foot),        cmocka_unit_test(test_short_legs),
        cmocka_unit_test(test_script_on_top),       cmocka_unit_test(test_threads_and_reports),
        cmocka_unit_test(test_progress),           cmocka_unit_test(test_scale_refused),
        cmocka_unit_test(test_real_pairs),         cmocka_unit_test(test_match_auto),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
