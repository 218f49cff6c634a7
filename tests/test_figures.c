/*
 * test_figures.c - the numbers behind the pictures (figures.h) equal FK
 * and the statistics exactly: foot heights and speeds against amcik_fk()
 * on the bundled walk, contacts against amcik_contacts_detect(), the
 * statistics laid over the frames against the rows read, the held frames,
 * and the moved channels of an edited copy (units, limits, order).
 */
#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/figures.h"
#include "amcik/fk.h"
#include "amcik/stats_csv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *top_path(const char *rel)
{
    static char buf[4096];
    const char *t = getenv("AMCIK_TOP");
    snprintf(buf, sizeof buf, "%s/%s", t && *t ? t : ".", rel);
    return buf;
}

static void load_walk(amcik_skeleton *sk, amcik_motion *m)
{
    amcik_error err;
    assert_int_equal(amcik_asf_load(sk, top_path("motions/sample.asf"), NULL, NULL, &err), AMCIK_OK);
    amcik_motion_init(m);
    assert_int_equal(amcik_amc_load(m, sk, top_path("motions/walk.amc"), &err), AMCIK_OK);
}

static void test_feet_equal_fk(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    load_walk(&sk, &m);
    int feet[2] = {amcik_skeleton_find_bone(&sk, "ltoes"), amcik_skeleton_find_bone(&sk, "rtoes")};
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    amcik_feet_figure f;
    assert_int_equal(amcik_figure_feet(&f, &sk, &m, feet, 2, &p, &err), AMCIK_OK);
    assert_int_equal(f.n_frames, m.n_frames);
    amcik_pose pose, prev, next;
    assert_int_equal(amcik_pose_init(&pose, &sk, &err), AMCIK_OK);
    assert_int_equal(amcik_pose_init(&prev, &sk, &err), AMCIK_OK);
    assert_int_equal(amcik_pose_init(&next, &sk, &err), AMCIK_OK);
    double ang = amcik_motion_angle_scale(&m);
    for (long fr = 0; fr < m.n_frames; fr++) {
        long a = fr > 0 ? fr - 1 : fr, b = fr + 1 < m.n_frames ? fr + 1 : fr;
        amcik_fk(&sk, amcik_motion_frame(&m, fr), ang, &pose);
        amcik_fk(&sk, amcik_motion_frame(&m, a), ang, &prev);
        amcik_fk(&sk, amcik_motion_frame(&m, b), ang, &next);
        for (int i = 0; i < 2; i++) {
            const double *e = pose.end + 3 * feet[i];
            const double *pa = prev.end + 3 * feet[i], *pb = next.end + 3 * feet[i];
            double dx = pb[0] - pa[0], dz = pb[2] - pa[2];
            assert_true(f.height[fr * 2 + i] == e[1]);
            assert_true(f.speed[fr * 2 + i] == sqrt(dx * dx + dz * dz) / (double)(b - a));
            for (int k = 0; k < 3; k++)
                assert_true(f.pos[3 * (fr * 2 + i) + k] == e[k]);
        }
    }
    amcik_contacts c;
    assert_int_equal(amcik_contacts_detect(&c, &sk, &m, feet, 2, &p, &err), AMCIK_OK);
    assert_int_equal(f.contacts.n, c.n);
    assert_true(c.n > 0);
    for (int i = 0; i < c.n; i++) {
        assert_int_equal(f.contacts.c[i].first, c.c[i].first);
        assert_int_equal(f.contacts.c[i].last, c.c[i].last);
        assert_int_equal(f.contacts.c[i].foot, c.c[i].foot);
    }
    assert_memory_equal(f.contacts.in_contact, c.in_contact, (size_t)(m.n_frames * 2));
    amcik_contacts_release(&c);
    amcik_pose_release(&pose);
    amcik_pose_release(&prev);
    amcik_pose_release(&next);
    amcik_feet_figure_release(&f);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static const char csv[] =
    "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,"
    "error_before,error_after,iterations,status,at_limits,max_delta_deg\n"
    "1,pin,1,2,3,1.5,2.5,3.5,0.25,0.125,7,converged,0,1.5\n"
    "1,\"reach, high\",4,5,6,4,5,6.0625,2,0.0625,12,unreachable,2,3\n"
    "3,pin,-1,-2,-3,-1,-2,-3,1e-3,0,1,converged,0,0\n";

static void test_errors_equal_rows(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("tiny.asf"), NULL, NULL, &err), AMCIK_OK);
    amcik_motion_init(&m);
    assert_int_equal(amcik_amc_load(&m, &sk, amcik_test_data("tiny.amc"), &err), AMCIK_OK);
    amcik_stats_table t;
    assert_int_equal(amcik_stats_csv_parse(&t, csv, sizeof csv - 1, "s.csv", &err), AMCIK_OK);
    amcik_error_figure e;
    assert_int_equal(amcik_figure_errors(&e, &t, &m, "tiny.amc", &err), AMCIK_OK);
    assert_int_equal(e.n, 2);
    assert_int_equal(e.n_frames, 3);
    /* pin: frames 1 and 3 (indices 0, 2); none on frame 2. */
    assert_true(e.before[0] == 0.25 && e.after[0] == 0.125 && e.iterations[0] == 7);
    assert_true(isnan(e.before[1]) && isnan(e.after[1]) && isnan(e.iterations[1]));
    assert_true(isnan(e.target[3]) && isnan(e.achieved[5]));
    assert_true(e.before[2] == 1e-3 && e.after[2] == 0 && e.iterations[2] == 1);
    assert_true(e.target[6] == -1 && e.target[7] == -2 && e.target[8] == -3);
    /* "reach, high": frame 1 only. */
    assert_true(e.before[3] == 2 && e.after[3] == 0.0625 && e.iterations[3] == 12);
    assert_true(e.achieved[9] == 4 && e.achieved[10] == 5 && e.achieved[11] == 6.0625);
    assert_true(isnan(e.after[4]) && isnan(e.after[5]));
    amcik_error_figure_release(&e);

    /* A row on a frame the motion lacks, at its line. */
    static const char bad[] = "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,"
                              "error_before,error_after,iterations,status,at_limits,max_delta_deg\n"
                              "2,pin,1,2,3,1,2,3,0,0,1,converged,0,0\n"
                              "7,pin,1,2,3,1,2,3,0,0,1,converged,0,0\n";
    amcik_stats_table_release(&t);
    assert_int_equal(amcik_stats_csv_parse(&t, bad, sizeof bad - 1, "b.csv", &err), AMCIK_OK);
    assert_int_equal(amcik_figure_errors(&e, &t, &m, "tiny.amc", &err), AMCIK_E_DATA);
    assert_string_equal(err.path, "b.csv");
    assert_int_equal(err.line, 3);
    assert_string_equal(err.msg, "frame 7 is not a frame of 'tiny.amc'");
    amcik_stats_table_release(&t);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_held(void **state)
{
    (void)state;
    /* Two feet over 3 frames; constraint 0 achieves foot 1's point on
     * frame 0 exactly and foot 0's on frame 2 within the tolerance;
     * frame 1's row is 2 tolerances away. */
    double pos[3 * 2 * 3] = {0, 0, 0, 5, 0, 0,   0, 1, 0, 5, 1, 0,   0, 2, 0, 5, 2, 0};
    amcik_feet_figure f;
    amcik_feet_figure_init(&f);
    f.n_feet = 2;
    f.n_frames = 3;
    f.pos = pos;
    double body = 10, tol = AMCIK_HELD_TOL * body;
    double ach[9] = {5, 0, 0, 0, 1 + 2 * tol, 0, 0.5 * tol, 2, 0};
    double after[3] = {0, 0, 0};
    amcik_error_figure e;
    amcik_error_figure_init(&e);
    e.n = 1;
    e.n_frames = 3;
    e.achieved = ach;
    e.after = after;
    unsigned char held[6];
    amcik_figure_held(held, &e, &f, body);
    unsigned char want[6] = {0, 1, 0, 0, 1, 0};
    assert_memory_equal(held, want, 6);
    ach[0] = NAN;   /* inactive */
    amcik_figure_held(held, &e, &f, body);
    assert_int_equal(held[1], 0);
}

static void test_channels_moved(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, r;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("tiny.asf"), NULL, NULL, &err), AMCIK_OK);
    amcik_motion_init(&m);
    assert_int_equal(amcik_amc_load(&m, &sk, amcik_test_data("tiny.amc"), &err), AMCIK_OK);
    assert_int_equal(amcik_motion_copy(&r, &m, &err), AMCIK_OK);
    int leg = amcik_skeleton_find_bone(&sk, "leg"), foot = amcik_skeleton_find_bone(&sk, "foot");
    int leg_ry = sk.bones[leg].chan_offset + 1, foot_rz = sk.bones[foot].chan_offset + 1;
    amcik_motion_frame(&r, 1)[leg_ry] += 5;
    amcik_motion_frame(&r, 2)[foot_rz] -= 1;
    amcik_channels_figure c;
    assert_int_equal(amcik_figure_channels(&c, &sk, &m, &sk, &r, 0, &err), AMCIK_OK);
    assert_int_equal(c.n, 2);
    assert_string_equal(c.c[0].name, "leg ry");
    assert_true(c.c[0].max_delta == 5);
    assert_true(c.c[0].lo == -70 && c.c[0].hi == 70);
    assert_string_equal(c.c[1].name, "foot rz");
    assert_true(c.c[1].max_delta == 1);
    for (long f = 0; f < 3; f++) {
        assert_true(c.src[f] == amcik_motion_frame(&m, f)[leg_ry]);
        assert_true(c.res[f] == amcik_motion_frame(&r, f)[leg_ry]);
        assert_true(c.src[3 + f] == amcik_motion_frame(&m, f)[foot_rz]);
        assert_true(c.res[3 + f] == amcik_motion_frame(&r, f)[foot_rz]);
    }
    amcik_channels_figure_release(&c);
    /* At most one: the largest. */
    assert_int_equal(amcik_figure_channels(&c, &sk, &m, &sk, &r, 1, &err), AMCIK_OK);
    assert_int_equal(c.n, 1);
    assert_string_equal(c.c[0].name, "leg ry");
    amcik_channels_figure_release(&c);
    /* Unchanged: none. */
    assert_int_equal(amcik_figure_channels(&c, &sk, &m, &sk, &m, 0, &err), AMCIK_OK);
    assert_int_equal(c.n, 0);
    amcik_channels_figure_release(&c);
    amcik_motion_release(&r);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_feet_equal_fk),
        cmocka_unit_test(test_errors_equal_rows),
        cmocka_unit_test(test_held),
        cmocka_unit_test(test_channels_moved),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
