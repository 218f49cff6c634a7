/*
 * test_ik.c - the IK solver: the analytic Jacobian against central finite
 * differences (hand-built skeletons with every axis and dof order, root
 * channels, orientation rows; random poses of every real skeleton), and the
 * solver's behaviour: reachable targets converge, unreachable ones stretch
 * toward the target and say so, singular starts, joint limits (including the
 * source-outside-limits rule), orientation targets, shared spines, root
 * channels, determinism, warm-started frame sequences; and the weighted least-norm step: stiffness
 * weights, a joint turning over at its limit without a jump, targets
 * beyond the chain's reach recognised at once, the rate box.
 */
#include "helpers.h"
#include "amcik/asf.h"
#include "amcik/ik.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double uniform(double lo, double hi)
{
    return amcik_test_uniform(&rng, lo, hi);
}

static void movable_all(const amcik_skeleton *sk, unsigned char *mv, int with_root)
{
    for (int c = 0; c < sk->n_channels; c++)
        mv[c] = 1;
    if (!with_root)
        for (int k = 0; k < sk->bones[0].n_dof; k++)
            mv[sk->bones[0].chan_offset + k] = 0;
}

/* Central differences of every effector's position and of the angular
 * velocity (rotation vector of G(x+h) G(x-h)^T / 2h), per radian or unit. */
static void check_jacobian(amcik_ik_problem *p, const double *chan0, double tol_rel)
{
    const amcik_skeleton *sk = p->sk;
    int ld = 6 * p->n_eff;
    double *J = calloc((size_t)ld * (size_t)p->n_var, sizeof *J);
    double *chan = malloc((size_t)sk->n_channels * sizeof *chan);
    assert_non_null(J);
    assert_non_null(chan);
    int m = amcik_ik_jacobian(p, chan0, J, ld);
    amcik_pose pose;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&pose, sk, &err), AMCIK_OK);
    double scale = p->angle_scale;
    for (int j = 0; j < p->n_var; j++) {
        int rot = p->var_kind[j] >= AMCIK_CH_RX && p->var_kind[j] <= AMCIK_CH_RZ;
        double h = 1e-6, hv = rot ? h / scale : h;
        double plus[16][3], minus[16][3], Gp[16][9], Gm[16][9];
        for (int side = 0; side < 2; side++) {
            memcpy(chan, chan0, (size_t)sk->n_channels * sizeof *chan);
            chan[p->var_chan[j]] += side ? -hv : hv;
            for (int i = 0; i < p->n_eff; i++) {
                amcik_ik_effector_position(p, chan, i, side ? minus[i] : plus[i]);
                amcik_fk(sk, chan, scale, &pose);
                memcpy(side ? Gm[i] : Gp[i], pose.G + 9 * p->eff[i].bone, 9 * sizeof(double));
            }
        }
        int row = 0;
        double colmax = 0;
        for (int r = 0; r < m; r++)
            colmax = fmax(colmax, fabs(J[(size_t)j * ld + r]));
        for (int i = 0; i < p->n_eff; i++) {
            if (!p->eff[i].active)
                continue;
            double w = sqrt(p->eff[i].weight);
            for (int c = 0; c < 3; c++) {
                double fd = w * (plus[i][c] - minus[i][c]) / (2 * h);
                assert_near(J[(size_t)j * ld + row + c], fd, tol_rel * fmax(1.0, colmax));
            }
            row += 3;
            if (!p->eff[i].orientation)
                continue;
            double GmT[9], D[9], wv[3];
            amcik_mat3_transpose(Gm[i], GmT);
            amcik_mat3_mul(Gp[i], GmT, D);
            amcik_rot_log(D, wv);
            for (int c = 0; c < 3; c++)
                assert_near(J[(size_t)j * ld + row + c], w * wv[c] / (2 * h),
                            tol_rel * fmax(1.0, colmax));
            row += 3;
        }
    }
    amcik_pose_release(&pose);
    free(chan);
    free(J);
}

static amcik_ik_effector eff_of(int bone, int orientation, double weight)
{
    amcik_ik_effector e;
    memset(&e, 0, sizeof e);
    e.bone = bone;
    e.orientation = orientation;
    e.weight = weight;
    e.active = 1;
    return e;
}

static void test_jacobian_hand_built(void **state)
{
    (void)state;
    const char *orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
    const char *dofs[] = {"rx ry rz", "rz ry rx", "ry rx", "rz", "rx rz ry", "ry rz"};
    amcik_test_bone s[6];
    const char *names[] = {"b1", "b2", "b3", "b4", "b5", "b6"};
    for (int i = 0; i < 6; i++)
        s[i] = (amcik_test_bone){names[i], i, {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)},
                                 uniform(0.5, 3),
                                 {uniform(-90, 90), uniform(-90, 90), uniform(-90, 90)},
                                 orders[i], dofs[i]};
    s[4].parent = 2;
    double orient[3] = {10, -20, 30}, pos[3] = {0.5, -1, 2};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 6, "tx ty tz rz rx ry", orient, "ZXY", pos, 0);
    unsigned char mv[64];
    movable_all(&sk, mv, 1);
    amcik_ik_effector eff[3] = {eff_of(4, 1, 2.0), eff_of(6, 0, 1.0), eff_of(5, 1, 0.5)};
    eff[1].point[0] = 0.3;
    eff[1].point[2] = -0.2;
    amcik_ik_problem p;
    amcik_error err;
    assert_int_equal(amcik_ik_problem_init(&p, &sk, 3, eff, mv, 0, &err), AMCIK_OK);
    assert_int_equal(p.n_var, sk.n_channels);
    double chan[64];
    for (int t = 0; t < 50; t++) {
        for (int c = 0; c < sk.n_channels; c++)
            chan[c] = uniform(-170, 170);
        check_jacobian(&p, chan, 1e-6);
    }
    amcik_ik_problem_release(&p);
    amcik_skeleton_release(&sk);
}

static void test_jacobian_real_skeletons(void **state)
{
    (void)state;
    const char *asfs[] = {"cmu/subject-a/skeleton.asf", "cmu/subject-131/131.asf",
                          "cmu/subject-md/md.asf", "cmu/subject-walk/walk.asf"};
    if (!amcik_test_shared("cmu")) {
        print_message("real-data tier skipped: ../shared/mocap is absent\n");
        skip();
    }
    for (int s = 0; s < 4; s++) {
        amcik_skeleton sk;
        amcik_error err;
        assert_int_equal(amcik_asf_load(&sk, amcik_test_shared(asfs[s]), NULL, NULL, &err), AMCIK_OK);
        const char *effs[] = {"lfoot", "rtoes", "lhand", "rthumb", "head"};
        amcik_ik_effector eff[5];
        for (int i = 0; i < 5; i++) {
            int b = amcik_skeleton_find_bone(&sk, effs[i]);
            assert_true(b > 0);
            eff[i] = eff_of(b, i % 2, 1.0 + i);
        }
        unsigned char mv[128];
        movable_all(&sk, mv, 1);
        amcik_ik_problem p;
        assert_int_equal(amcik_ik_problem_init(&p, &sk, 5, eff, mv, 0, &err), AMCIK_OK);
        double chan[128];
        for (int t = 0; t < 20; t++) {
            for (int c = 0; c < sk.n_channels; c++)
                chan[c] = uniform(-120, 120);
            check_jacobian(&p, chan, 1e-6);
        }
        amcik_ik_problem_release(&p);
        amcik_skeleton_release(&sk);
    }
}

/* A planar arm: shoulder (rz ry) -> upper (len 3, rz) -> fore (len 2). */
static void arm(amcik_skeleton *sk, int limits)
{
    amcik_test_bone s[] = {{"upper", 0, {1, 0, 0}, 3, {0, 0, 0}, "XYZ", "rz ry"},
                           {"fore", 1, {1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rz"}};
    amcik_test_build(sk, s, 2, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    if (limits) {
        sk->bones[2].limits[0][0] = 0;
        sk->bones[2].limits[0][1] = 150;
        sk->bones[2].has_limits = 1;
    }
}

static void solve_arm(amcik_skeleton *sk, const double target[3], double *chan, int root,
                      const amcik_ik_options *o, amcik_ik_result *res, double achieved[3])
{
    unsigned char mv[16];
    movable_all(sk, mv, root);
    amcik_ik_effector e = eff_of(2, 0, 1.0);
    memcpy(e.target, target, sizeof e.target);
    amcik_ik_problem p;
    amcik_error err;
    assert_int_equal(amcik_ik_problem_init(&p, sk, 1, &e, mv, 0, &err), AMCIK_OK);
    const amcik_ik_result *r = amcik_ik_solve(&p, chan, chan, o);
    *res = *r;
    amcik_ik_effector_position(&p, chan, 0, achieved);
    res->eff_error_before = res->eff_error_after = res->eff_rot_error_after = NULL;
    for (int c = 0; c < sk->n_channels; c++)
        assert_true(isfinite(chan[c]));
    amcik_ik_problem_release(&p);
}

static void test_reachable_converges(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_lsq_method methods[] = {AMCIK_LSQ_PINV, AMCIK_LSQ_DLS, AMCIK_LSQ_SDLS};
    for (int mth = 0; mth < 3; mth++) {
        o.method = methods[mth];
        for (int t = 0; t < 50; t++) {
            amcik_skeleton sk;
            arm(&sk, 0);
            double chan[9] = {0, 0, 0, 0, 0, 0, uniform(-60, 60), uniform(-60, 60), uniform(10, 120)};
            double rad = uniform(1.5, 4.8), ang = uniform(-PI, PI), el = uniform(-1, 1);
            double target[3] = {rad * cos(ang) * cos(el), rad * sin(ang) * cos(el), rad * sin(el)};
            amcik_ik_result r;
            double got[3];
            double start[9];
            memcpy(start, chan, sizeof start);
            solve_arm(&sk, target, chan, 0, &o, &r, got);
            if (r.status != AMCIK_IK_CONVERGED)
                print_error("method %d start %g %g %g target %g %g %g: %s after %d, error %g\n", mth,
                            start[6], start[7], start[8], target[0], target[1], target[2],
                            amcik_ik_status_name(r.status), r.iterations, r.error_after);
            assert_int_equal(r.status, AMCIK_IK_CONVERGED);
            for (int c = 0; c < 3; c++)
                assert_near(got[c], target[c], 1e-4);
            assert_true(r.error_after <= 1e-4);
            amcik_skeleton_release(&sk);
        }
    }
}

static void test_unreachable_stretches(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_skeleton sk;
    arm(&sk, 0);
    double chan[9] = {0, 0, 0, 0, 0, 0, 30, 10, 60};
    double target[3] = {0, 8, 0};
    amcik_ik_result r;
    double got[3];
    solve_arm(&sk, target, chan, 0, &o, &r, got);
    assert_int_equal(r.status, AMCIK_IK_UNREACHABLE);
    /* Beyond the arm's span (5): recognised at once and solved toward the
     * closest reachable point, the arm straight toward the target, in a
     * few iterations rather than crawled to it (a straight arm is
     * singular): within 1% of the span. */
    assert_true(r.iterations <= AMCIK_IK_REACH_ITERATIONS);
    assert_near(got[0], 0, 0.05);
    assert_near(got[1], 5, 0.05);
    assert_near(got[2], 0, 0.05);
    assert_near(r.error_after, 3, 0.05);
    assert_true(r.error_before > r.error_after);
    amcik_skeleton_release(&sk);
}

static void test_singular_start(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_lsq_method methods[] = {AMCIK_LSQ_PINV, AMCIK_LSQ_DLS, AMCIK_LSQ_SDLS};
    for (int mth = 0; mth < 3; mth++) {
        o.method = methods[mth];
        amcik_skeleton sk;
        arm(&sk, 0);
        double chan[9] = {0};   /* straight: elbow at 0, the target needs it bent */
        double target[3] = {3, 1, 0};
        amcik_ik_result r;
        double got[3];
        solve_arm(&sk, target, chan, 0, &o, &r, got);
        assert_int_equal(r.status, AMCIK_IK_CONVERGED);
        assert_near(got[0], 3, 1e-4);
        assert_near(got[1], 1, 1e-4);
        amcik_skeleton_release(&sk);
    }
}

static void test_limits_never_violated(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    for (int t = 0; t < 200; t++) {
        amcik_skeleton sk;
        arm(&sk, 1);
        /* The source sometimes starts outside the limits (0, 150). */
        double src = t % 4 == 0 ? -20 : uniform(0, 150);
        double chan[9] = {0, 0, 0, 0, 0, 0, uniform(-60, 60), uniform(-60, 60), src};
        double target[3] = {uniform(-5, 5), uniform(-5, 5), uniform(-2, 2)};
        amcik_ik_result r;
        double got[3];
        solve_arm(&sk, target, chan, 0, &o, &r, got);
        double lo = fmin(0, src), hi = fmax(150, src);
        assert_true(chan[8] >= lo && chan[8] <= hi);
        amcik_skeleton_release(&sk);
    }
}

/* With the elbow limited to (0, 150) and a target that needs it negative,
 * the elbow ends held at 0 and counts as at a limit. */
static void test_limit_held(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_skeleton sk;
    arm(&sk, 1);
    double chan[9] = {0, 0, 0, 0, 0, 0, 0, 0, 20};
    double target[3] = {3 + 2 * cos(-0.5), 2 * sin(-0.5), 0};
    amcik_ik_result r;
    double got[3];
    solve_arm(&sk, target, chan, 0, &o, &r, got);
    assert_true(chan[8] >= 0);
    assert_int_equal(r.status, AMCIK_IK_CONVERGED);   /* the shoulder makes up for it */
    for (int c = 0; c < 3; c++)
        assert_near(got[c], target[c], 1e-4);
    amcik_skeleton_release(&sk);
    /* Switched off, the same solve may leave the interval. */
    o.joint_limits = 0;
    arm(&sk, 1);
    double chan2[9] = {0, 0, 0, 0, 0, 0, 0, 0, 1};
    double far[3] = {-1, -1, 0};
    solve_arm(&sk, far, chan2, 0, &o, &r, got);
    assert_int_equal(r.status, AMCIK_IK_CONVERGED);
    amcik_skeleton_release(&sk);
}

/* Solves the arm (limits when asked) for target from chan with weights w
 * (per channel, NULL all 1), start and near as amcik_ik_solve_near takes
 * them; chan gets the result. */
static amcik_ik_status solve_arm_near(amcik_skeleton *sk, const double target[3], double *chan,
                                      const double *weight, const double *start, const double *near,
                                      const amcik_ik_options *o, int *iterations)
{
    unsigned char mv[16];
    movable_all(sk, mv, 0);
    amcik_ik_effector e = eff_of(2, 0, 1.0);
    memcpy(e.target, target, sizeof e.target);
    amcik_ik_problem p;
    amcik_error err;
    assert_int_equal(amcik_ik_problem_init(&p, sk, 1, &e, mv, 0, &err), AMCIK_OK);
    if (weight)
        amcik_ik_set_weights(&p, weight);
    double src[9];
    memcpy(src, chan, sizeof src);
    const amcik_ik_result *r = amcik_ik_solve_near(&p, src, start, near, chan, o);
    amcik_ik_status st = r->status;
    if (iterations)
        *iterations = r->iterations;
    amcik_ik_problem_release(&p);
    return st;
}

/* Stiffness: a redundant planar arm (shoulder rz ry, elbow rz, wrist rz),
 * the same small target with the wrist free or stiff (weight 0.1): both
 * reach it, the stiff wrist moves less and the shoulder and elbow more. */
static void test_weights(void **state)
{
    (void)state;
    amcik_test_bone b[] = {{"upper", 0, {1, 0, 0}, 3, {0, 0, 0}, "XYZ", "rz ry"},
                           {"fore", 1, {1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rz"},
                           {"hand", 2, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", "rz"}};
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    double moved[2][4];
    for (int k = 0; k < 2; k++) {
        amcik_skeleton sk;
        amcik_test_build(&sk, b, 3, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
        unsigned char mv[16];
        movable_all(&sk, mv, 0);
        amcik_ik_effector e = eff_of(3, 0, 1.0);
        double src[10] = {0, 0, 0, 0, 0, 0, 20, 0, 40, 20}, out[10];
        e.target[0] = 3 * cos(20 * PI / 180) + 2 * cos(60 * PI / 180) + cos(80 * PI / 180) - 0.3;
        e.target[1] = 3 * sin(20 * PI / 180) + 2 * sin(60 * PI / 180) + sin(80 * PI / 180) + 0.2;
        amcik_ik_problem p;
        amcik_error err;
        assert_int_equal(amcik_ik_problem_init(&p, &sk, 1, &e, mv, 0, &err), AMCIK_OK);
        double w[10] = {1, 1, 1, 1, 1, 1, 1, 1, 1, k ? 0.1 : 1};
        amcik_ik_set_weights(&p, w);
        assert_near(p.var_weight[3], k ? 0.1 : 1, 0);
        assert_int_equal(amcik_ik_solve(&p, src, out, &o)->status, AMCIK_IK_CONVERGED);
        for (int c = 0; c < 4; c++)
            moved[k][c] = fabs(out[6 + c] - src[6 + c]);
        amcik_ik_problem_release(&p);
        amcik_skeleton_release(&sk);
    }
    assert_true(moved[1][3] < 0.5 * moved[0][3]);   /* the wrist */
    assert_true(moved[1][0] + moved[1][2] > moved[0][0] + moved[0][2]);   /* the shoulder and elbow */
}

/* A joint reaching its limit: the elbow, limited to (0, 150), swept toward
 * its bound by a target that asks it to straighten and then bend the other
 * way, each solve from the one before (as solve.c does): every step
 * converges, the elbow never crosses its bound, and the arm turns over
 * through the straight pose to the other elbow solution without a jump:
 * no channel steps more than 2 degrees while the target's angle steps 1. */
static void test_limit_turns_smoothly(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_skeleton sk;
    arm(&sk, 1);
    double chan[9] = {0, 0, 0, 0, 0, 0, 5, 0, 30}, prev[9];
    for (int t = 0; t <= 60; t++) {
        double want = (30.0 - t) * PI / 180, sh = 5 * PI / 180;
        double target[3] = {3 * cos(sh) + 2 * cos(sh + want), 3 * sin(sh) + 2 * sin(sh + want), 0};
        memcpy(prev, chan, sizeof prev);
        assert_int_equal(solve_arm_near(&sk, target, chan, NULL, prev, NULL, &o, NULL), AMCIK_IK_CONVERGED);
        assert_true(chan[8] >= 0);
        for (int c = 6; c < 9; c++)
            assert_true(t == 0 || fabs(chan[c] - prev[c]) < 2);
    }
    assert_near(chan[8], 30, 1e-3);   /* the other elbow: bent +30 where -30 was asked */
    amcik_skeleton_release(&sk);
}

/* Reach: just inside the span (5) the target converges; just beyond it is
 * known to be out of reach at once: unreachable within
 * AMCIK_IK_REACH_ITERATIONS, the hand on the line to the target. */
static void test_reach_recognised(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_skeleton sk;
    arm(&sk, 0);
    double chan[9] = {0, 0, 0, 0, 0, 0, 10, 0, 20};
    double in[3] = {0, 4.99, 0};
    int it;
    assert_int_equal(solve_arm_near(&sk, in, chan, NULL, NULL, NULL, &o, &it), AMCIK_IK_CONVERGED);
    double chan2[9] = {0, 0, 0, 0, 0, 0, 10, 0, 20};
    double out[3] = {0, 5.01, 0};
    assert_int_equal(solve_arm_near(&sk, out, chan2, NULL, NULL, NULL, &o, &it), AMCIK_IK_UNREACHABLE);
    assert_true(it <= AMCIK_IK_REACH_ITERATIONS);
    amcik_skeleton_release(&sk);
}

/* The rate box: with max_step 5 degrees around near[], a target that needs
 * 30 degrees of the shoulder stops 5 degrees on, unreachable; a NaN in
 * near[] frees that channel; max_step 0 frees them all. */
static void test_rate_box(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    o.max_step = 5 * PI / 180;
    double target[3] = {5 * cos(30 * PI / 180), 5 * sin(30 * PI / 180), 0};
    for (int k = 0; k < 3; k++) {
        amcik_skeleton sk;
        arm(&sk, 0);
        double chan[9] = {0, 0, 0, 0, 0, 0, 0, 0, 1};
        double near[9] = {0, 0, 0, 0, 0, 0, 0, 0, 1};
        if (k == 1)
            near[6] = near[7] = near[8] = NAN;
        if (k == 2)
            o.max_step = 0;
        amcik_ik_status st = solve_arm_near(&sk, target, chan, NULL, NULL, near, &o, NULL);
        if (k == 0) {
            assert_int_equal(st, AMCIK_IK_UNREACHABLE);
            for (int c = 6; c < 9; c++)
                assert_true(fabs(chan[c] - near[c]) <= 5 + 1e-9);
            assert_near(chan[6], 5, 1e-6);
        } else {
            assert_int_equal(st, AMCIK_IK_CONVERGED);
            assert_true(chan[6] > 25);
        }
        amcik_skeleton_release(&sk);
    }
}

static void test_orientation_target(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_test_bone s[] = {{"a", 0, {0, 1, 0}, 2, {0, 0, 0}, "XYZ", "rx ry rz"},
                           {"b", 1, {0, 1, 0}, 2, {0, 0, 0}, "XYZ", "rx ry rz"},
                           {"c", 2, {0, 1, 0}, 1, {0, 0, 0}, "XYZ", "rx ry rz"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 3, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    unsigned char mv[16];
    movable_all(&sk, mv, 0);
    amcik_ik_effector e = eff_of(3, 1, 1.0);
    amcik_ik_problem p;
    amcik_error err;
    assert_int_equal(amcik_ik_problem_init(&p, &sk, 1, &e, mv, 0, &err), AMCIK_OK);
    /* Target: the pose of another configuration. */
    double goal[15] = {0, 0, 0, 0, 0, 0, 20, -10, 30, 40, 5, -20, -30, 25, 10};
    amcik_pose pose;
    assert_int_equal(amcik_pose_init(&pose, &sk, &err), AMCIK_OK);
    amcik_fk(&sk, goal, PI / 180, &pose);
    memcpy(p.eff[0].target, pose.end + 9, 3 * sizeof(double));
    memcpy(p.eff[0].target_R, pose.G + 27, 9 * sizeof(double));
    double chan[15] = {0};
    const amcik_ik_result *r = amcik_ik_solve(&p, chan, chan, &o);
    assert_int_equal(r->status, AMCIK_IK_CONVERGED);
    assert_true(r->eff_error_after[0] <= 1e-4);
    assert_true(r->eff_rot_error_after[0] <= 1e-4);
    amcik_fk(&sk, chan, PI / 180, &pose);
    for (int k = 0; k < 9; k++)
        assert_near(pose.G[27 + k], p.eff[0].target_R[k], 1e-3);
    amcik_pose_release(&pose);
    amcik_ik_problem_release(&p);
    amcik_skeleton_release(&sk);
}

/* A spine with two arms: both hands reach together. */
/* A spine (bone 1) with two arms of two bones each, the forearms (3 and
 * 5) bending about z. */
static void two_arms(amcik_skeleton *sk)
{
    amcik_test_bone s[] = {{"spine", 0, {0, 1, 0}, 3, {0, 0, 0}, "XYZ", "rx ry rz"},
                           {"larm", 1, {1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rx ry rz"},
                           {"lfore", 2, {1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rz"},
                           {"rarm", 1, {-1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rx ry rz"},
                           {"rfore", 4, {-1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rz"}};
    amcik_test_build(sk, s, 5, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
}

/* two_arms() with every channel movable, an effector on each hand (bones 3
 * and 5) and the IK's default options. */
static void two_hands(amcik_skeleton *sk, unsigned char mv[32], amcik_ik_effector e[2],
                      amcik_ik_options *o)
{
    amcik_ik_options_default(o);
    two_arms(sk);
    movable_all(sk, mv, 0);
    e[0] = eff_of(3, 0, 1.0);
    e[1] = eff_of(5, 0, 1.0);
}

static void test_shared_spine(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_skeleton sk;
    unsigned char mv[32];
    amcik_ik_effector e[2];
    two_hands(&sk, mv, e, &o);
    amcik_ik_problem p;
    amcik_error err;
    assert_int_equal(amcik_ik_problem_init(&p, &sk, 2, e, mv, 0, &err), AMCIK_OK);
    /* Both hands forward and up: out of reach of the arms alone, needing the spine. */
    double tl[3] = {1.5, 5.5, 2.0}, tr[3] = {-1.5, 5.5, 2.0};
    memcpy(p.eff[0].target, tl, sizeof tl);
    memcpy(p.eff[1].target, tr, sizeof tr);
    double chan[32] = {0};
    chan[11] = 10;
    chan[15] = 10;
    const amcik_ik_result *r = amcik_ik_solve(&p, chan, chan, &o);
    assert_int_equal(r->status, AMCIK_IK_CONVERGED);
    assert_true(r->eff_error_after[0] <= 1e-4 && r->eff_error_after[1] <= 1e-4);
    assert_true(fabs(chan[6]) + fabs(chan[7]) + fabs(chan[8]) > 1.0);   /* the spine moved */
    amcik_ik_problem_release(&p);
    amcik_skeleton_release(&sk);
}

/* Out of the arm's reach, within reach once the root may translate. */
static void test_root_channels(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    amcik_skeleton sk;
    arm(&sk, 0);
    double chan[9] = {0, 0, 0, 0, 0, 0, 0, 0, 30};
    double target[3] = {7, 2, 1};
    amcik_ik_result r;
    double got[3];
    solve_arm(&sk, target, chan, 1, &o, &r, got);
    assert_int_equal(r.status, AMCIK_IK_CONVERGED);
    for (int c = 0; c < 3; c++)
        assert_near(got[c], target[c], 1e-4);
    amcik_skeleton_release(&sk);
}

/* amcik_ik_solve_next over a sequence of frames, two arms circling (each
 * its own part), the right one off at the first frame and every seventh:
 * the same statuses and iterations as amcik_ik_solve_near and the same
 * channels to rounding; and the same bits on a problem that solved
 * something else before the sequence began (from a cold first frame, as
 * solve.c starts a block): a part that sat out a frame starts cold, never
 * from a basis older than the call before. */
static void test_solve_next(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_skeleton sk;
    unsigned char mv[32];
    amcik_ik_effector e[2];
    two_hands(&sk, mv, e, &o);
    for (int k = 0; k < 3; k++)
        mv[sk.bones[1].chan_offset + k] = 0;
    amcik_ik_problem p[3];
    amcik_error err;
    for (int k = 0; k < 3; k++)
        assert_int_equal(amcik_ik_problem_init(&p[k], &sk, 2, e, mv, 0, &err), AMCIK_OK);
    assert_int_equal(p[0].n_comp, 2);
    double src[32] = {0}, prev[3][32], out[3][32];
    src[11] = 10;
    src[15] = 10;
    for (int k = 0; k < 3; k++)
        memcpy(prev[k], src, sizeof src);
    /* the other problem's history: a solve of targets elsewhere */
    double fl[3] = {1.0, 1.0, 3.0}, fr[3] = {-1.0, -1.0, 3.0};
    memcpy(p[2].eff[0].target, fl, sizeof fl);
    memcpy(p[2].eff[1].target, fr, sizeof fr);
    amcik_ik_solve_near(&p[2], src, NULL, NULL, out[2], &o);
    int converged = 0;
    for (int f = 0; f < 60; f++) {
        double t = 0.15 * f;
        double tl[3] = {2.0 + 0.5 * cos(t), 1.5 + 0.5 * sin(t), 1.0};
        double tr[3] = {-2.0 + 0.4 * sin(t), 1.0 + 0.4 * cos(t), 0.5};
        const amcik_ik_result *r[3];
        for (int k = 0; k < 3; k++) {
            memcpy(p[k].eff[0].target, tl, sizeof tl);
            memcpy(p[k].eff[1].target, tr, sizeof tr);
            p[k].eff[1].active = f % 7 != 0;
            r[k] = k == 0 || f == 0 ? amcik_ik_solve_near(&p[k], src, prev[k], NULL, out[k], &o)
                                    : amcik_ik_solve_next(&p[k], src, prev[k], NULL, out[k], &o);
            memcpy(prev[k], out[k], sizeof out[k]);
        }
        assert_int_equal(r[1]->status, r[0]->status);
        assert_int_equal(r[1]->iterations, r[0]->iterations);
        converged += r[1]->status == AMCIK_IK_CONVERGED;
        for (int c = 0; c < sk.n_channels; c++)
            assert_near(out[1][c], out[0][c], 1e-9);
        assert_memory_equal(out[2], out[1], (size_t)sk.n_channels * sizeof(double));
        assert_memory_equal(r[2]->eff_error_after, r[1]->eff_error_after, 2 * sizeof(double));
    }
    assert_int_equal(converged, 60);
    for (int k = 0; k < 3; k++)
        amcik_ik_problem_release(&p[k]);
    amcik_skeleton_release(&sk);
}

static void test_deterministic(void **state)
{
    (void)state;
    amcik_ik_options o;
    amcik_ik_options_default(&o);
    double a[9] = {0, 0, 0, 0, 0, 0, 10, 20, 30}, b[9];
    memcpy(b, a, sizeof a);
    double target[3] = {2, 3, 1};
    amcik_ik_result r;
    double got[3];
    amcik_skeleton sk;
    arm(&sk, 1);
    solve_arm(&sk, target, a, 0, &o, &r, got);
    solve_arm(&sk, target, b, 0, &o, &r, got);
    assert_memory_equal(a, b, sizeof a);
    amcik_skeleton_release(&sk);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_jacobian_hand_built),
        cmocka_unit_test(test_jacobian_real_skeletons),
        cmocka_unit_test(test_reachable_converges),
        cmocka_unit_test(test_unreachable_stretches),
        cmocka_unit_test(test_singular_start),
        cmocka_unit_test(test_limits_never_violated),
        cmocka_unit_test(test_limit_held),
        cmocka_unit_test(test_weights),
        cmocka_unit_test(test_limit_turns_smoothly),
        cmocka_unit_test(test_reach_recognised),
        cmocka_unit_test(test_rate_box),
        cmocka_unit_test(test_orientation_target),
        cmocka_unit_test(test_shared_spine),
        cmocka_unit_test(test_root_channels),
        cmocka_unit_test(test_solve_next),
        cmocka_unit_test(test_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
