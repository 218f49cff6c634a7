/*
 * test_fk.c - forward kinematics against poses computed by hand (single
 * bones, non-XYZ axis orders, dof orders, radians, root presets), the
 * invariants (bone lengths, zero pose = rest pose), and an independent
 * implementation of conventions.md on every frame of the real clips.
 */
#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/fk.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static void pose_of(const amcik_skeleton *sk, const double *chan, amcik_pose *pose)
{
    amcik_error err;
    assert_int_equal(amcik_pose_init(pose, sk, &err), AMCIK_OK);
    amcik_fk(sk, chan, amcik_skeleton_angle_scale(sk), pose);
}

static void assert_vec(const double *v, double x, double y, double z)
{
    assert_near(v[0], x, 1e-12);
    assert_near(v[1], y, 1e-12);
    assert_near(v[2], z, 1e-12);
}

static void test_single_bone_rz(void **state)
{
    (void)state;
    amcik_test_bone s[] = {{"b1", 0, {1, 0, 0}, 2, {0, 0, 0}, "XYZ", "rz"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 1, NULL, NULL, NULL, NULL, 0);
    double chan[1] = {90};
    amcik_pose pose;
    pose_of(&sk, chan, &pose);
    assert_vec(pose.end + 3, 0, 2, 0);
    assert_vec(pose.start + 3, 0, 0, 0);
    amcik_pose_release(&pose);
    amcik_skeleton_release(&sk);
}

/* axis (0 0 90) XYZ makes C = Rz(90), so rx turns about C e_x = e_y;
 * axis (90 0 90) ZYX makes C = Rx(90) Rz(90), C e_x = e_z; XYZ gives
 * C = Rz(90) Rx(90), C e_x = e_y. */
static void test_axis_orders(void **state)
{
    (void)state;
    struct { double axis[3]; const char *order; double end[3]; } cases[] = {
        {{0, 0, 90}, "XYZ", {0, 0, -1}},
        {{90, 0, 90}, "ZYX", {0, 1, 0}},
        {{90, 0, 90}, "XYZ", {0, 0, -1}},
        {{0, 0, 0}, "YZX", {1, 0, 0}},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        amcik_test_bone s[] = {{"b1", 0, {1, 0, 0}, 1, {0}, cases[c].order, "rx"}};
        memcpy(s[0].axis, cases[c].axis, sizeof s[0].axis);
        amcik_skeleton sk;
        amcik_test_build(&sk, s, 1, NULL, NULL, NULL, NULL, 0);
        double chan[1] = {90};
        amcik_pose pose;
        pose_of(&sk, chan, &pose);
        assert_vec(pose.end + 3, cases[c].end[0], cases[c].end[1], cases[c].end[2]);
        amcik_pose_release(&pose);
        amcik_skeleton_release(&sk);
    }
}

/* "rx rz": M = Rz Rx, (1,0,0) -> (0,1,0); "rz rx": M = Rx Rz -> (0,0,1). */
static void test_dof_order(void **state)
{
    (void)state;
    const char *dofs[] = {"rx rz", "rz rx"};
    double ends[][3] = {{0, 1, 0}, {0, 0, 1}};
    for (int c = 0; c < 2; c++) {
        amcik_test_bone s[] = {{"b1", 0, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", dofs[c]}};
        amcik_skeleton sk;
        amcik_test_build(&sk, s, 1, NULL, NULL, NULL, NULL, 0);
        double chan[2] = {90, 90};
        amcik_pose pose;
        pose_of(&sk, chan, &pose);
        assert_vec(pose.end + 3, ends[c][0], ends[c][1], ends[c][2]);
        amcik_pose_release(&pose);
        amcik_skeleton_release(&sk);
    }
}

static void test_radians(void **state)
{
    (void)state;
    amcik_test_bone s[] = {{"b1", 0, {0, 3, 0}, 3, {0, 0, PI / 2}, "XYZ", "rx"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 1, NULL, NULL, NULL, NULL, 1);
    /* C = Rz(pi/2): rx turns about e_y; (0,3,0) is on that axis and stays. */
    double chan[1] = {PI / 2};
    amcik_pose pose;
    pose_of(&sk, chan, &pose);
    assert_vec(pose.end + 3, 0, 3, 0);
    amcik_pose_release(&pose);
    amcik_skeleton_release(&sk);
    amcik_test_bone s2[] = {{"b1", 0, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", "ry"}};
    amcik_test_build(&sk, s2, 1, NULL, NULL, NULL, NULL, 1);
    chan[0] = PI / 2;
    pose_of(&sk, chan, &pose);
    assert_vec(pose.end + 3, 0, 0, -1);
    amcik_pose_release(&pose);
    amcik_skeleton_release(&sk);
}

/* Root with orientation (0 0 90) XYZ and position (1 2 3): G_root = C Rx C^-1
 * is a turn about e_y; root end = translation + position. */
static void test_root_presets(void **state)
{
    (void)state;
    amcik_test_bone s[] = {{"b1", 0, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", NULL}};
    double orient[3] = {0, 0, 90}, pos[3] = {1, 2, 3};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 1, "tx ty tz rx ry rz", orient, "XYZ", pos, 0);
    double chan[6] = {10, 0, 0, 90, 0, 0};
    amcik_pose pose;
    pose_of(&sk, chan, &pose);
    assert_vec(pose.end, 11, 2, 3);
    assert_vec(pose.end + 3, 11, 2, 2);
    amcik_pose_release(&pose);
    amcik_skeleton_release(&sk);
}

/* A grandchild composes both rotations: b1 rz 90 turns b2's rest (1,0,0). */
static void test_chain(void **state)
{
    (void)state;
    amcik_test_bone s[] = {{"b1", 0, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", "rz"},
                     {"b2", 1, {1, 0, 0}, 2, {0, 0, 0}, "XYZ", "ry"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 2, NULL, NULL, NULL, NULL, 0);
    double chan[2] = {90, 90};
    amcik_pose pose;
    pose_of(&sk, chan, &pose);
    /* G_b2 = Rz(90) Ry(90): (1,0,0) -> Ry -> (0,0,-1) -> Rz -> (0,0,-1). */
    assert_vec(pose.end + 3, 0, 1, 0);
    assert_vec(pose.end + 6, 0, 1, -2);
    amcik_pose_release(&pose);
    amcik_skeleton_release(&sk);
}

/* ---- an independent implementation of conventions.md ---- */

static void m_mul(const double A[3][3], const double B[3][3], double C[3][3])
{
    double T[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            T[i][j] = 0;
            for (int k = 0; k < 3; k++)
                T[i][j] += A[i][k] * B[k][j];
        }
    memcpy(C, T, sizeof T);
}

static void m_elem(int axis, double a, double R[3][3])
{
    double c = cos(a), s = sin(a);
    double X[3][3] = {{1, 0, 0}, {0, c, -s}, {0, s, c}};
    double Y[3][3] = {{c, 0, s}, {0, 1, 0}, {-s, 0, c}};
    double Z[3][3] = {{c, -s, 0}, {s, c, 0}, {0, 0, 1}};
    memcpy(R, axis == 0 ? X : axis == 1 ? Y : Z, sizeof X);
}

/* The product of elementary rotations, first listed applied first. */
static void m_sequence(const int *axes, const double *angles, int n, double R[3][3])
{
    double I[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    memcpy(R, I, sizeof I);
    for (int k = 0; k < n; k++) {
        double E[3][3];
        m_elem(axes[k], angles[k], E);
        m_mul(E, R, R);
    }
}

static void reference_fk(const amcik_skeleton *sk, const double *chan, double scale,
                         double (*G)[3][3], double (*end)[3])
{
    int done[64] = {0};
    for (int pass = 0; pass < sk->n_bones; pass++)
        for (int b = 0; b < sk->n_bones; b++) {
            const amcik_bone *bone = &sk->bones[b];
            if (done[b] || (bone->parent >= 0 && !done[bone->parent]))
                continue;
            int axes[3];
            for (int k = 0; k < 3; k++)
                axes[k] = bone->axis_order[k] - 'X';
            double ang[3];
            for (int k = 0; k < 3; k++)
                ang[k] = bone->axis[axes[k]] * scale;
            double C[3][3], Ct[3][3], M[3][3];
            m_sequence(axes, ang, 3, C);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    Ct[i][j] = C[j][i];
            int maxes[7], n = 0;
            double mang[7], t[3] = {0, 0, 0};
            for (int k = 0; k < bone->n_dof; k++) {
                double v = chan[bone->chan_offset + k];
                if (bone->dof[k] >= AMCIK_CH_RX && bone->dof[k] <= AMCIK_CH_RZ) {
                    maxes[n] = bone->dof[k] - AMCIK_CH_RX;
                    mang[n++] = v * scale;
                } else if (bone->dof[k] <= AMCIK_CH_TZ) {
                    t[bone->dof[k]] = v;
                }
            }
            m_sequence(maxes, mang, n, M);
            double L[3][3];
            m_mul(C, M, L);
            m_mul(L, Ct, L);
            if (bone->parent < 0) {
                memcpy(G[b], L, sizeof L);
                for (int c = 0; c < 3; c++)
                    end[b][c] = t[c] + sk->root_position[c];
            } else {
                m_mul(G[bone->parent], L, G[b]);
                double nrm = sqrt(bone->direction[0] * bone->direction[0] +
                                  bone->direction[1] * bone->direction[1] +
                                  bone->direction[2] * bone->direction[2]);
                for (int c = 0; c < 3; c++) {
                    double v = 0;
                    for (int k = 0; k < 3; k++)
                        v += G[b][c][k] * bone->direction[k] / nrm * bone->length;
                    end[b][c] = end[bone->parent][c] + v;
                }
            }
            done[b] = 1;
        }
}

static void compare_with_reference(const amcik_skeleton *sk, const double *chan, double scale,
                                   amcik_pose *pose, double tol)
{
    double G[64][3][3], end[64][3];
    assert_true(sk->n_bones <= 64);
    reference_fk(sk, chan, scale, G, end);
    amcik_fk(sk, chan, scale, pose);
    for (int b = 0; b < sk->n_bones; b++)
        for (int c = 0; c < 3; c++) {
            assert_near(pose->end[3 * b + c], end[b][c], tol);
            for (int k = 0; k < 3; k++)
                assert_near(pose->G[9 * b + 3 * c + k], G[b][c][k], tol);
        }
}

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double uniform(double lo, double hi)
{
    return amcik_test_uniform(&rng, lo, hi);
}

/* Random poses of a hand-built skeleton with every axis order, dof order
 * and the root presets: reference, lengths, and zero pose = rest pose. */
static void test_random_against_reference(void **state)
{
    (void)state;
    const char *orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
    const char *dofs[] = {"rx ry rz", "rz ry rx", "ry rx", "rz", "rx rz ry", "ry"};
    amcik_test_bone s[6];
    for (int i = 0; i < 6; i++) {
        s[i] = (amcik_test_bone){"b", i, {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)},
                           uniform(0.5, 3), {uniform(-90, 90), uniform(-90, 90), uniform(-90, 90)},
                           orders[i], dofs[i]};
    }
    const char *names[] = {"b1", "b2", "b3", "b4", "b5", "b6"};
    for (int i = 0; i < 6; i++)
        s[i].name = names[i];
    s[3].parent = 1;   /* a branch */
    double orient[3] = {10, -20, 30}, pos[3] = {0.5, -1, 2};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 6, "tx ty tz rz rx ry", orient, "ZXY", pos, 0);
    amcik_pose pose;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&pose, &sk, &err), AMCIK_OK);
    double chan[32];
    for (int trial = 0; trial < 200; trial++) {
        for (int c = 0; c < sk.n_channels; c++)
            chan[c] = trial == 0 ? 0 : uniform(-180, 180);
        compare_with_reference(&sk, chan, PI / 180, &pose, 1e-12);
        for (int b = 1; b < sk.n_bones; b++) {
            double d2 = 0;
            for (int c = 0; c < 3; c++) {
                double d = pose.end[3 * b + c] - pose.start[3 * b + c];
                d2 += d * d;
            }
            assert_near(sqrt(d2), sk.bones[b].length, 1e-9);
        }
        if (trial == 0)
            for (int b = 1; b < sk.n_bones; b++)
                for (int c = 0; c < 3; c++)
                    assert_near(pose.end[3 * b + c] - pose.start[3 * b + c],
                                sk.bones[b].unit_dir[c] * sk.bones[b].length, 1e-12);
    }
    amcik_pose_release(&pose);
    amcik_skeleton_release(&sk);
}

/* amcik_fk_bone_local() gives amcik_fk()'s F, start and end and the axes of
 * amcik_fk_bone(), bit for bit, and leaves G alone; amcik_fk_bone_global()
 * then gives amcik_fk()'s G. */
static void test_local_then_global(void **state)
{
    (void)state;
    const char *orders[] = {"XYZ", "ZYX", "YXZ", "XZY"};
    const char *dofs[] = {"rx ry rz", "rz rx", "ry", "rz ry rx"};
    amcik_test_bone s[4];
    const char *names[] = {"b1", "b2", "b3", "b4"};
    for (int i = 0; i < 4; i++)
        s[i] = (amcik_test_bone){names[i], i, {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)},
                                 uniform(0.5, 3), {uniform(-90, 90), uniform(-90, 90), uniform(-90, 90)},
                                 orders[i], dofs[i]};
    s[3].parent = 1;
    double orient[3] = {-15, 25, 5}, pos[3] = {1, 0.5, -2};
    amcik_skeleton sk;
    amcik_test_build(&sk, s, 4, "tx ty tz rz rx ry", orient, "ZXY", pos, 0);
    amcik_pose whole, part;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&whole, &sk, &err), AMCIK_OK);
    assert_int_equal(amcik_pose_init(&part, &sk, &err), AMCIK_OK);
    size_t nb = (size_t)sk.n_bones;
    double chan[32];
    for (int trial = 0; trial < 50; trial++) {
        for (int c = 0; c < sk.n_channels; c++)
            chan[c] = uniform(-180, 180);
        amcik_fk(&sk, chan, PI / 180, &whole);
        for (size_t k = 0; k < 9 * nb; k++)
            part.G[k] = NAN;
        for (int k = 0; k < sk.n_bones; k++) {
            int b = sk.topo[k];
            double ax_full[AMCIK_MAX_DOF][3], ax_local[AMCIK_MAX_DOF][3];
            amcik_fk_bone(&sk, b, chan, PI / 180, &whole, ax_full);   /* the same pose again */
            amcik_fk_bone_local(&sk, b, chan, PI / 180, &part, ax_local);
            assert_memory_equal(ax_full, ax_local, (size_t)sk.bones[b].n_dof * sizeof ax_full[0]);
            assert_true(isnan(part.G[9 * b]));
        }
        assert_memory_equal(part.F, whole.F, 9 * nb * sizeof(double));
        assert_memory_equal(part.start, whole.start, 3 * nb * sizeof(double));
        assert_memory_equal(part.end, whole.end, 3 * nb * sizeof(double));
        for (int b = 0; b < sk.n_bones; b++)
            amcik_fk_bone_global(&sk, b, &part);
        assert_memory_equal(part.G, whole.G, 9 * nb * sizeof(double));
    }
    amcik_pose_release(&part);
    amcik_pose_release(&whole);
    amcik_skeleton_release(&sk);
}

/* Every frame of every real clip: the reference to 1e-9 and bone lengths. */
static void test_real_clips(void **state)
{
    (void)state;
    const char *base = amcik_test_shared("cmu");
    if (!base) {
        print_message("real-data tier skipped: ../shared/mocap is absent\n");
        skip();
    }
    static const char *const subjects[][2] = {
        {"subject-a", "skeleton.asf"}, {"subject-131", "131.asf"},
        {"subject-md", "md.asf"},      {"subject-walk", "walk.asf"}};
    char dir[4096], path[4096 + 512];
    snprintf(dir, sizeof dir, "%s", base);
    long frames = 0;
    for (size_t s = 0; s < 4; s++) {
        amcik_skeleton sk;
        amcik_error err;
        snprintf(path, sizeof path, "%s/%s/%s", dir, subjects[s][0], subjects[s][1]);
        assert_int_equal(amcik_asf_load(&sk, path, NULL, NULL, &err), AMCIK_OK);
        amcik_pose pose;
        assert_int_equal(amcik_pose_init(&pose, &sk, &err), AMCIK_OK);
        char sub[4096 + 64];
        snprintf(sub, sizeof sub, "%s/%s", dir, subjects[s][0]);
        DIR *d = opendir(sub);
        assert_non_null(d);
        struct dirent *de;
        while ((de = readdir(d))) {
            size_t len = strlen(de->d_name);
            if (len < 4 || strcmp(de->d_name + len - 4, ".amc") != 0)
                continue;
            snprintf(path, sizeof path, "%s/%s", sub, de->d_name);
            amcik_motion m;
            assert_int_equal(amcik_amc_load(&m, &sk, path, &err), AMCIK_OK);
            double scale = m.angle_rad ? 1.0 : PI / 180;
            for (long f = 0; f < m.n_frames; f++) {
                compare_with_reference(&sk, amcik_motion_frame(&m, f), scale, &pose, 1e-9);
                for (int b = 1; b < sk.n_bones; b++) {
                    double d2 = 0;
                    for (int c = 0; c < 3; c++) {
                        double dd = pose.end[3 * b + c] - pose.start[3 * b + c];
                        d2 += dd * dd;
                    }
                    assert_near(sqrt(d2), sk.bones[b].length, 1e-9);
                }
            }
            frames += m.n_frames;
            amcik_motion_release(&m);
        }
        closedir(d);
        amcik_pose_release(&pose);
        amcik_skeleton_release(&sk);
    }
    print_message("FK checked on %ld real frames\n", frames);
    assert_true(frames >= 9000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_bone_rz),
        cmocka_unit_test(test_axis_orders),
        cmocka_unit_test(test_dof_order),
        cmocka_unit_test(test_radians),
        cmocka_unit_test(test_root_presets),
        cmocka_unit_test(test_chain),
        cmocka_unit_test(test_random_against_reference),
        cmocka_unit_test(test_local_then_global),
        cmocka_unit_test(test_real_clips),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
