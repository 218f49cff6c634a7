/*
 * test_edit.c - clip editing: the quaternion helpers (rot.h), the channel
 * inverse (amcik_fk_channel_angles), assembling and trimming (clipedit.h),
 * resampling (resample.h), mirroring (mirror.h), joining (concat.h) and
 * amcik_skeleton_same.
 *
 * Exact values where the maths gives them (a linear path and a constant
 * turn are reproduced exactly by the resampler; a signed-permutation mirror
 * is value for value), bytes where the writers promise them, and on every
 * real clip (skipped, visibly, without ../shared/mocap) the figures the
 * issue asks for: 120 -> 60 -> 120 exact at the kept instants, the 120 ->
 * 30 -> 120 bound, Euler steps, mirror twice and the mirrored toe path, and
 * a clip split and joined again with a blend.
 */
#include "helpers.h"

#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/clipedit.h"
#include "amcik/concat.h"
#include "amcik/fk.h"
#include "amcik/mirror.h"
#include "amcik/num.h"
#include "amcik/resample.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DEG (180.0 / AMCIK_PI)

static int setup(void **state)
{
    (void)state;
    const char *top = getenv("AMCIK_TOP");
    if (top && *top && chdir(top) != 0)
        return -1;
    return 0;
}

static const char *const real_clips[][2] = {
    {"subject-a/skeleton.asf", "subject-a/walk"},       {"subject-a/skeleton.asf", "subject-a/running"},
    {"subject-a/skeleton.asf", "subject-a/jump"},       {"subject-a/skeleton.asf", "subject-a/shoot"},
    {"subject-a/skeleton.asf", "subject-a/gymnastics"}, {"subject-a/skeleton.asf", "subject-a/acrobatics"},
    {"subject-131/131.asf", "subject-131/131_01"},      {"subject-131/131.asf", "subject-131/131_02"},
    {"subject-131/131.asf", "subject-131/131_03"},      {"subject-131/131.asf", "subject-131/131_04"},
    {"subject-md/md.asf", "subject-md/md_walk"},        {"subject-md/md.asf", "subject-md/md_03"},
    {"subject-walk/walk.asf", "subject-walk/walk_03"},
};
#define N_REAL (sizeof real_clips / sizeof real_clips[0])

static void load(const char *asf, const char *amc, amcik_skeleton *sk, amcik_motion *m)
{
    amcik_error err;
    if (amcik_asf_load(sk, asf, NULL, NULL, &err) != AMCIK_OK)
        fail_msg("%s: %s", asf, err.msg);
    if (amcik_amc_load(m, sk, amc, &err) != AMCIK_OK)
        fail_msg("%s: %s", amc, err.msg);
}

static void load_real(size_t i, const char *base, amcik_skeleton *sk, amcik_motion *m)
{
    char asf[600], amc[600];
    snprintf(asf, sizeof asf, "%s/%s", base, real_clips[i][0]);
    snprintf(amc, sizeof amc, "%s/%s.amc", base, real_clips[i][1]);
    load(asf, amc, sk, m);
}

static amcik_motion parse_amc(const amcik_skeleton *sk, const char *text)
{
    amcik_motion m;
    amcik_error err;
    char *copy = strdup(text);
    if (amcik_amc_parse(&m, sk, copy, strlen(text), "t.amc", &err) != AMCIK_OK)
        fail_msg("parse: %s", err.msg);
    return m;
}

static char *amc_bytes(const amcik_motion *m, const amcik_skeleton *sk, int prec)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&buf, &len);
    amcik_error err;
    assert_int_equal(amcik_amc_write(m, sk, fp, prec, &err), AMCIK_OK);
    fclose(fp);
    return buf;
}

/* Largest distance between the bone ends of frame f of a and frame g of b. */
static double fk_gap(const amcik_skeleton *sk, const amcik_motion *a, long f, const amcik_motion *b,
                     long g, amcik_pose *p, amcik_pose *q)
{
    amcik_fk(sk, amcik_motion_frame(a, f), amcik_motion_angle_scale(a), p);
    amcik_fk(sk, amcik_motion_frame(b, g), amcik_motion_angle_scale(b), q);
    double d = 0;
    for (int k = 0; k < 3 * sk->n_bones; k++)
        d = fmax(d, fabs(p->end[k] - q->end[k]));
    return d;
}

static double wrap360(double d)
{
    d = fmod(d, 360.0);
    return d > 180 ? d - 360 : d < -180 ? d + 360 : d;
}

/* ---- rot.h quaternions ------------------------------------------------ */

static void test_quat(void **state)
{
    (void)state;
    double R[9], q[4], back[9];
    amcik_rot_axis(0, AMCIK_PI / 2, R);
    amcik_quat_from_mat3(R, q);
    assert_near(q[0], sqrt(0.5), 2.3e-16);
    assert_near(q[1], sqrt(0.5), 2.3e-16);
    assert_near(q[2], 0, 2.3e-16);
    assert_near(q[3], 0, 2.3e-16);
    /* A half turn about z: w = 0, the z branch of Shepperd's method. */
    amcik_rot_axis(2, AMCIK_PI, R);
    amcik_quat_from_mat3(R, q);
    assert_near(fabs(q[3]), 1, 2.3e-16);
    assert_near(q[0], 0, 2.3e-16);
    /* exp and log invert each other; products compose like matrices. */
    double w[3] = {0.3, -1.1, 0.7}, e[4], lw[3];
    amcik_quat_exp(w, e);
    amcik_quat_log(e, lw);
    for (int i = 0; i < 3; i++)
        assert_near(lw[i], w[i], 1e-15);
    double v[3] = {1e-9, 2e-9, -3e-9};
    amcik_quat_exp(v, e);
    amcik_quat_log(e, lw);
    for (int i = 0; i < 3; i++)
        assert_near(lw[i], v[i], 1e-24);
    uint64_t seed = 7;
    for (int t = 0; t < 500; t++) {
        double a[3], b[3], A[9], B[9], AB[9], qa[4], qb[4], qab[4];
        int xyz[3] = {0, 1, 2};
        for (int i = 0; i < 3; i++) {
            a[i] = amcik_test_uniform(&seed, -AMCIK_PI, AMCIK_PI);
            b[i] = amcik_test_uniform(&seed, -AMCIK_PI, AMCIK_PI);
        }
        amcik_rot_euler(xyz, a, A);
        amcik_rot_euler(xyz, b, B);
        amcik_mat3_mul(A, B, AB);
        amcik_quat_from_mat3(A, qa);
        amcik_quat_from_mat3(B, qb);
        amcik_quat_mul(qa, qb, qab);
        amcik_quat_to_mat3(qab, back);
        for (int k = 0; k < 9; k++)
            assert_near(back[k], AB[k], 1e-14);
        assert_near(amcik_quat_angle(qa, qb), amcik_mat3_angle(A, B), 1e-12);
    }
    /* slerp halfway between I and a quarter turn about y is an eighth turn. */
    double I4[4] = {1, 0, 0, 0}, h[4];
    amcik_rot_axis(1, AMCIK_PI / 2, R);
    amcik_quat_from_mat3(R, q);
    amcik_quat_slerp(I4, q, 0.5, h);
    assert_near(h[0], cos(AMCIK_PI / 8), 2.3e-16);
    assert_near(h[2], sin(AMCIK_PI / 8), 2.3e-16);
    /* The shortest way round: -q is the same rotation. */
    double nq[4] = {-q[0], -q[1], -q[2], -q[3]};
    amcik_quat_slerp(I4, nq, 0.5, h);
    assert_near(fabs(h[0]), cos(AMCIK_PI / 8), 2.3e-16);
    assert_near(amcik_quat_angle(I4, nq), AMCIK_PI / 2, 1e-15);
}

/* ---- fk.h amcik_fk_channel_angles -------------------------------------- */

static void bone_with(amcik_bone *b, const char *dofs)
{
    memset(b, 0, sizeof *b);
    for (const char *p = dofs; *p; p += 3) {
        b->dof[b->n_dof++] = (unsigned char)(AMCIK_CH_RX + (p[1] - 'x'));
        if (!p[2])
            break;
    }
}

static void rot_of(const amcik_bone *b, const double *v, double M[9])
{
    amcik_bone copy = *b;
    copy.chan_offset = 0;
    amcik_fk_channel_rotation(&copy, v, AMCIK_PI / 180, M);
}

static void test_channel_angles(void **state)
{
    (void)state;
    uint64_t seed = 99;
    static const char *const three[] = {"rx ry rz", "rz rx ry", "ry rz rx", "rx rz ry", "rz ry rx", "ry rx rz"};
    for (int o = 0; o < 6; o++) {
        amcik_bone b;
        bone_with(&b, three[o]);
        for (int t = 0; t < 300; t++) {
            double v[3], M[9], got[3], G[9];
            for (int i = 0; i < 3; i++)
                v[i] = amcik_test_uniform(&seed, -170, 170);
            rot_of(&b, v, M);
            double prev[3] = {v[0] + 3, v[1] - 2, v[2] + 1};
            amcik_fk_channel_angles(&b, M, AMCIK_PI / 180, prev, got);
            rot_of(&b, got, G);
            assert_true(amcik_mat3_angle(M, G) < 1e-12);
            if (fabs(v[1]) < 80)   /* away from gimbal lock the branch is prev's */
                for (int i = 0; i < 3; i++)
                    assert_near(got[i], v[i], 1e-9);
        }
    }
    /* One channel: the angle exactly, shifted by turns towards prev. */
    amcik_bone one;
    bone_with(&one, "ry");
    double v1[1] = {37.5}, M[9], got[3], prev[1] = {720};
    rot_of(&one, v1, M);
    amcik_fk_channel_angles(&one, M, AMCIK_PI / 180, prev, got);
    assert_near(got[0], 757.5, 1e-9);
    /* Two channels: a rotation they reach comes back exactly; another is
     * projected to the nearest reachable rotation (checked on a grid). */
    amcik_bone two;
    bone_with(&two, "rx rz");
    double v2[2] = {-20, 35}, p2[2] = {0, 0};
    rot_of(&two, v2, M);
    amcik_fk_channel_angles(&two, M, AMCIK_PI / 180, p2, got);
    assert_near(got[0], -20, 1e-9);
    assert_near(got[1], 35, 1e-9);
    double v3[3] = {-20, 12, 35}, X[9];
    amcik_bone full;
    bone_with(&full, "rx ry rz");
    rot_of(&full, v3, X);
    amcik_fk_channel_angles(&two, X, AMCIK_PI / 180, p2, got);
    double G[9];
    rot_of(&two, got, G);
    double best = amcik_mat3_angle(X, G);
    for (double a = got[0] - 2; a <= got[0] + 2; a += 0.05)
        for (double c = got[1] - 2; c <= got[1] + 2; c += 0.05) {
            double w[2] = {a, c};
            rot_of(&two, w, G);
            assert_true(amcik_mat3_angle(X, G) >= best - 1e-12);
        }
    assert_true(best > 0.1 * AMCIK_PI / 180);
}

/* ---- clipedit.h ------------------------------------------------------- */

static void test_trim_bytes(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, t;
    amcik_error err;
    load("tests/data/tiny.asf", "tests/data/tiny.amc", &sk, &m);
    size_t len;
    char *src = amcik_test_slurp("tests/data/tiny.amc", &len);
    amcik_frameset fs;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "2-3", NULL, 0, 0, &err), AMCIK_OK);
    /* Kept numbers: the header and the frames' bytes, nothing else. */
    assert_int_equal(amcik_motion_trim(&t, &sk, &m, &fs, 1, &err), AMCIK_OK);
    char *out = amc_bytes(&t, &sk, 0);
    const char *f2 = strstr(src, "\n2\n") + 1;
    size_t head = (size_t)(strstr(src, "\n1\n") + 1 - src);
    assert_int_equal(strlen(out), head + (size_t)(src + len - f2));
    assert_memory_equal(out, src, head);
    assert_string_equal(out + head, f2);
    free(out);
    amcik_motion_release(&t);
    /* Renumbered: only the number lines change. */
    assert_int_equal(amcik_motion_trim(&t, &sk, &m, &fs, 0, &err), AMCIK_OK);
    assert_int_equal(t.frame_number[0], 1);
    assert_int_equal(t.frame_number[1], 2);
    out = amc_bytes(&t, &sk, 0);
    char *want = malloc(len + 1);
    snprintf(want, len + 1, "%.*s1\n%.*s", (int)head, src, (int)(len - (size_t)(f2 - src) - 2), f2 + 2);
    char *three = strstr(want + head, "\n3\n");
    assert_non_null(three);
    three[1] = '2';
    assert_string_equal(out, want);
    /* The trimmed motion reads back with the same values. */
    amcik_motion back = parse_amc(&sk, out);
    assert_int_equal(back.n_frames, 2);
    assert_memory_equal(back.values, amcik_motion_frame(&m, 1), 2 * (size_t)sk.n_channels * sizeof(double));
    amcik_motion_release(&back);
    free(want);
    free(out);
    amcik_motion_release(&t);
    /* Selections outside the clip and of no frame. */
    amcik_frameset_release(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "1,3-5", NULL, 0, 0, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_trim(&t, &sk, &m, &fs, 0, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "frames 3-5 are outside the motion (frames 1-3)");
    amcik_frameset_release(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "0", NULL, 0, 0, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_trim(&t, &sk, &m, &fs, 0, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "frame 0 is outside the motion (frames 1-3)");
    amcik_frameset_release(&fs);
    free(src);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_trim_crlf_and_numbers(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, t;
    amcik_error err;
    load("tests/data/tiny.asf", "tests/data/tiny.amc", &sk, &m);
    amcik_motion_release(&m);
    /* CRLF, a comment after the number, the last frame without a newline
     * moved before another, and numbers of other lengths. */
    const char *text = ":FULLY-SPECIFIED\r\n:DEGREES\r\n8 \t\r\n# eight\r\nroot 1 2 3 4 5 6\r\n"
                       "leg 1 2 3\r\nfoot 1 2\r\n9\r\nroot 0 0 0 0 0 0\r\nleg 0 0 0\r\nfoot 0 0";
    m = parse_amc(&sk, text);
    amcik_frame_source src[3] = {{&m, 1}, {&m, 0}, {NULL, 0}};
    long numbers[3] = {10, 1000, 1001};
    assert_int_equal(amcik_motion_assemble(&t, &sk, &m, 0, src, numbers, 3, &err), AMCIK_OK);
    char *out = amc_bytes(&t, &sk, 0);
    assert_string_equal(out, ":FULLY-SPECIFIED\r\n:DEGREES\r\n10\r\nroot 0 0 0 0 0 0\r\nleg 0 0 0\r\n"
                             "foot 0 0\r\n1000 \t\r\n# eight\r\nroot 1 2 3 4 5 6\r\nleg 1 2 3\r\nfoot 1 2\r\n"
                             "1001\r\nroot 0 0 0 0 0 0\r\nleg 0 0 0\r\nfoot 0 0\r\n");
    free(out);
    amcik_motion_release(&t);
    /* Numbers must increase. */
    long bad[2] = {5, 5};
    assert_int_equal(amcik_motion_assemble(&t, &sk, &m, 0, src, bad, 2, &err), AMCIK_E_ARG);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* ---- resample.h ------------------------------------------------------- */

/* Linear translations and turns at constant rates about fixed axes: the
 * Catmull-Rom curve and its quaternion form reproduce both exactly. */
static void test_resample_exact(void **state)
{
    (void)state;
    static const amcik_test_bone spec[] = {
        {"leg", 0, {0, -1, 0}, 4, {0, 0, 20}, "XYZ", "rx"},
        {"arm", 0, {1, 0, 0}, 3, {10, 0, 0}, "XYZ", "rx ry rz"},
    };
    amcik_skeleton sk;
    amcik_test_build(&sk, spec, 2, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    amcik_motion m, r;
    amcik_error err;
    const long n = 13;
    assert_int_equal(amcik_motion_create(&m, &sk, n, 1, 0, NULL, &err), AMCIK_OK);
    /* The arm turns 4 degrees a frame about a fixed oblique axis. */
    const double axis[3] = {0.48, 0.6, 0.64};
    const int xyz[3] = {0, 1, 2};
    for (long f = 0; f < n; f++) {
        double *v = amcik_motion_frame(&m, f);
        v[0] = 1.5 * (double)f;
        v[1] = 10 - 0.25 * (double)f;
        v[2] = 3;
        v[3] = 0;
        v[4] = 0;
        v[5] = 30;
        v[6] = -40 + 6 * (double)f;
        double w[3], q[4], R[9], a[3], prev[3] = {0, 0, 0};
        for (int c = 0; c < 3; c++)
            w[c] = axis[c] * 4.0 * (double)f / DEG;
        amcik_quat_exp(w, q);
        amcik_quat_to_mat3(q, R);
        amcik_rot_decompose(R, xyz, prev, a);
        for (int c = 0; c < 3; c++)
            v[7 + c] = a[c] * DEG;
    }
    amcik_resample_report rep;
    assert_int_equal(amcik_resample(&r, &sk, &m, 120, 50, 17, &rep, &err), AMCIK_OK);
    assert_int_equal(rep.n_frames, 6);   /* 12 steps of 1/120 s: 0.1 s, 5 steps at 50 */
    assert_int_equal(rep.n_copied, 2);   /* 0 s and 0.1 s: source frames 0 and 12 */
    assert_int_equal(rep.residual_bone, 1);
    assert_true(rep.max_residual_deg < 1e-12);
    for (long k = 0; k < rep.n_frames; k++) {
        double s = (double)k * 120.0 / 50.0;   /* source frame position */
        const double *v = amcik_motion_frame(&r, k);
        assert_int_equal(r.frame_number[k], 1 + k);
        assert_near(v[0], 1.5 * s, 1e-12);
        assert_near(v[1], 10 - 0.25 * s, 1e-12);
        assert_near(v[6], -40 + 6 * s, 1e-12);
        double w[3], q[4], R[9], G[9];
        for (int c = 0; c < 3; c++)
            w[c] = axis[c] * 4.0 * s / DEG;
        amcik_quat_exp(w, q);
        amcik_quat_to_mat3(q, R);
        amcik_rot_euler(xyz, (double[3]){v[7] / DEG, v[8] / DEG, v[9] / DEG}, G);
        assert_true(amcik_mat3_angle(R, G) < 1e-12);
    }
    amcik_motion_release(&r);
    /* At an integer ratio every kept frame is the source's. */
    assert_int_equal(amcik_resample(&r, &sk, &m, 120, 40, 6, &rep, &err), AMCIK_OK);
    assert_int_equal(rep.n_frames, 5);
    assert_int_equal(rep.n_copied, 5);
    for (long k = 0; k < 5; k++)
        assert_memory_equal(amcik_motion_frame(&r, k), amcik_motion_frame(&m, 3 * k),
                            (size_t)sk.n_channels * sizeof(double));
    amcik_motion_release(&r);
    /* 29.97 is compared in hundredths: 120 -> 29.97 -> 120 is not exact,
     * but the count is floor(12 * 29.97 / 120) + 1. */
    assert_int_equal(amcik_resample(&r, &sk, &m, 120, 29.97, 6, &rep, &err), AMCIK_OK);
    assert_int_equal(rep.n_frames, 3);
    amcik_motion_release(&r);
    assert_int_equal(amcik_resample(&r, &sk, &m, 120, 0, 6, &rep, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "frame rates must be greater than 0 and at most 1e+06");
    assert_int_equal(amcik_resample(&r, &sk, &m, -1, 30, 6, &rep, &err), AMCIK_E_ARG);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_resample_header(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, r;
    amcik_error err;
    load("tests/data/tiny.asf", "tests/data/tiny.amc", &sk, &m);
    assert_int_equal(amcik_resample(&r, &sk, &m, 120, 60, 6, NULL, &err), AMCIK_OK);
    char *out = amc_bytes(&r, &sk, 6);
    /* Frames 1 and 3 kept byte for byte, the keyword after the last one. */
    assert_string_equal(out, "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n:SAMPLES-PER-SECOND 60\n"
                             "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot -6.12195e-015 5\n"
                             "2\nroot -0 0.25 1e2 -4 5.5 6\nleg 12 22.5 32\nfoot 9 10\n");
    amcik_motion back = parse_amc(&sk, out);
    assert_true(back.frame_rate == 60);
    amcik_motion_release(&back);
    free(out);
    /* An existing keyword is rewritten in place. */
    amcik_motion r2;
    assert_int_equal(amcik_resample(&r2, &sk, &r, 60, 120, 6, NULL, &err), AMCIK_OK);
    out = amc_bytes(&r2, &sk, 6);
    assert_non_null(strstr(out, ":DEGREES\n:SAMPLES-PER-SECOND 120\n1\nroot 1 2 3 4 5 6\n"));
    assert_null(strstr(out, ":SAMPLES-PER-SECOND 60"));
    assert_int_equal(r2.n_frames, 3);
    free(out);
    amcik_motion_release(&r2);
    amcik_motion_release(&r);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* Largest Euler step of dst beyond the source's own over the frames it
 * spans, per bone: a bone's largest channel step (modulo 360) against the
 * sum over the spanned source steps of the bone's largest channel step.
 * Per bone, since near gimbal lock a short turn moves the first and last
 * angles far: where the source's own steps do that, the frames between do
 * it too. */
static double euler_excess(const amcik_skeleton *sk, const amcik_motion *src, const amcik_motion *dst,
                           double ratio)
{
    double worst = 0;
    for (long k = 1; k < dst->n_frames; k++) {
        long j0 = (long)floor((double)(k - 1) * ratio + 1e-9);
        long j1 = (long)ceil((double)k * ratio - 1e-9);
        if (j1 >= src->n_frames)
            j1 = src->n_frames - 1;
        for (int b = 0; b < sk->n_bones; b++) {
            const amcik_bone *bone = &sk->bones[b];
            double own = 0, step = 0;
            for (long j = j0; j < j1; j++) {
                double s = 0;
                for (int d = 0; d < bone->n_dof; d++) {
                    int c = bone->chan_offset + d;
                    if (bone->dof[d] >= AMCIK_CH_RX && bone->dof[d] <= AMCIK_CH_RZ)
                        s = fmax(s, fabs(wrap360(amcik_motion_frame(src, j + 1)[c] - amcik_motion_frame(src, j)[c])));
                }
                own += s;
            }
            for (int d = 0; d < bone->n_dof; d++) {
                int c = bone->chan_offset + d;
                if (bone->dof[d] >= AMCIK_CH_RX && bone->dof[d] <= AMCIK_CH_RZ)
                    step = fmax(step, fabs(wrap360(amcik_motion_frame(dst, k)[c] - amcik_motion_frame(dst, k - 1)[c])));
            }
            worst = fmax(worst, step - own);
        }
    }
    return worst;
}

static void test_resample_real(void **state)
{
    (void)state;
    const char *base = amcik_test_shared("cmu");
    if (!base)
        skip();
    double exact = 0, bound = 0, rms_sum = 0, excess = 0;
    long rms_n = 0;
    const char *worst_clip = "";
    for (size_t i = 0; i < N_REAL; i++) {
        amcik_skeleton sk;
        amcik_motion m, h, back, q, q4;
        amcik_error err;
        amcik_pose p1, p2;
        load_real(i, base, &sk, &m);
        amcik_pose_init(&p1, &sk, &err);
        amcik_pose_init(&p2, &sk, &err);
        /* 120 -> 60 -> 120: every other frame exactly. */
        assert_int_equal(amcik_resample(&h, &sk, &m, 120, 60, 17, NULL, &err), AMCIK_OK);
        assert_int_equal(amcik_resample(&back, &sk, &h, 60, 120, 17, NULL, &err), AMCIK_OK);
        assert_int_equal(back.n_frames, (m.n_frames - 1) / 2 * 2 + 1);
        for (long f = 0; f < back.n_frames; f += 2)
            exact = fmax(exact, fk_gap(&sk, &m, f, &back, f, &p1, &p2));
        excess = fmax(excess, euler_excess(&sk, &m, &h, 2.0));
        excess = fmax(excess, euler_excess(&sk, &h, &back, 0.5));
        /* 120 -> 30 -> 120: the frames between, against the source. */
        assert_int_equal(amcik_resample(&q, &sk, &m, 120, 30, 17, NULL, &err), AMCIK_OK);
        assert_int_equal(amcik_resample(&q4, &sk, &q, 30, 120, 17, NULL, &err), AMCIK_OK);
        excess = fmax(excess, euler_excess(&sk, &q, &q4, 0.25));
        for (long f = 0; f < q4.n_frames; f++) {
            double g = fk_gap(&sk, &m, f, &q4, f, &p1, &p2);
            if (f % 4 == 0) {
                exact = fmax(exact, g);
                continue;
            }
            if (g > bound) {
                bound = g;
                worst_clip = real_clips[i][1];
            }
            for (int k = 0; k < 3 * sk.n_bones; k++) {
                double d = p1.end[k] - p2.end[k];
                rms_sum += d * d;
                rms_n++;
            }
        }
        amcik_pose_release(&p1);
        amcik_pose_release(&p2);
        amcik_motion_release(&q4);
        amcik_motion_release(&q);
        amcik_motion_release(&back);
        amcik_motion_release(&h);
        amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
    print_message("resample on %zu real clips: kept instants off by %.3g; 120 -> 30 -> 120 worst "
                  "joint error %.4g units (%s), RMS %.4g; Euler steps at most %.3g deg beyond the "
                  "source's\n",
                  N_REAL, exact, bound, worst_clip, sqrt(rms_sum / (double)rms_n), excess);
    assert_true(exact <= 1e-9);
    assert_true(bound <= 1.75);   /* measured 1.68 (gymnastics' thumb); the body far less */
    assert_true(excess <= 5.0);
}

/* ---- mirror.h --------------------------------------------------------- */

/* A CMU-style skeleton made symmetric about x = 0: every right bone takes
 * its left partner's length, mirrored direction, axis (a, -b, -c) and
 * mirrored limits; centre bones lie in the plane with symmetric limits. */
static void symmetrise(amcik_skeleton *sk)
{
    for (int i = 1; i < sk->n_bones; i++) {
        amcik_bone *b = &sk->bones[i];
        char other[AMCIK_NAME_MAX + 1];
        snprintf(other, sizeof other, "%c%s", b->name[0] == 'r' ? 'l' : 'r', b->name + 1);
        int l = amcik_skeleton_find_bone(sk, other);
        int side = (b->name[0] == 'l' || b->name[0] == 'r') && l >= 0;
        if (side && b->name[0] == 'r') {
            const amcik_bone *L = &sk->bones[l];
            assert_string_equal(b->axis_order, "XYZ");
            b->length = L->length;
            b->direction[0] = -L->direction[0];
            b->direction[1] = L->direction[1];
            b->direction[2] = L->direction[2];
            b->axis[0] = L->axis[0];
            b->axis[1] = -L->axis[1];
            b->axis[2] = -L->axis[2];
            for (int k = 0; k < b->n_dof; k++) {
                int flip = b->dof[k] == AMCIK_CH_RY || b->dof[k] == AMCIK_CH_RZ;
                b->limits[k][0] = flip ? -L->limits[k][1] : L->limits[k][0];
                b->limits[k][1] = flip ? -L->limits[k][0] : L->limits[k][1];
            }
        } else if (!side) {
            b->direction[0] = 0;
            b->axis[1] = b->axis[2] = 0;
            for (int k = 0; k < b->n_dof; k++)
                if (b->dof[k] == AMCIK_CH_RY || b->dof[k] == AMCIK_CH_RZ) {
                    double h = fmax(fabs(b->limits[k][0]), fabs(b->limits[k][1]));
                    b->limits[k][0] = -h;
                    b->limits[k][1] = h;
                }
        }
    }
    amcik_error err;
    assert_int_equal(amcik_skeleton_finish(sk, "sym", &err), AMCIK_OK);
}

static int plan_for(const amcik_skeleton *sk, amcik_mirror *mp, int asymmetric, amcik_error *err)
{
    int *partner = malloc((size_t)sk->n_bones * sizeof *partner);
    for (int b = 0; b < sk->n_bones; b++)
        partner[b] = -1;
    amcik_mirror_find_pairs(sk, partner);
    int rc = amcik_mirror_plan(mp, sk, partner, asymmetric, err);
    free(partner);
    return rc;
}

/* Mirror twice gives the input; the mirrored walk's toe of one side is the
 * source's other toe reflected; the plan finds x = 0. */
static void check_mirror(const amcik_skeleton *sk, const amcik_motion *m, double *twice, double *toes)
{
    amcik_mirror mp;
    amcik_motion a, b;
    amcik_error err;
    amcik_pose p1, p2;
    assert_int_equal(plan_for(sk, &mp, 0, &err), AMCIK_OK);
    assert_true(mp.normal[0] == 1 || mp.normal[0] == -1);
    assert_true(mp.tilt_deg == 0);
    assert_int_equal(amcik_mirror_motion(&a, sk, &mp, m, 17, &err), AMCIK_OK);
    assert_int_equal(amcik_mirror_motion(&b, sk, &mp, &a, 17, &err), AMCIK_OK);
    amcik_pose_init(&p1, sk, &err);
    amcik_pose_init(&p2, sk, &err);
    int lt = amcik_skeleton_find_bone(sk, "ltoes"), rt = amcik_skeleton_find_bone(sk, "rtoes");
    assert_true(lt > 0 && rt > 0);
    for (long f = 0; f < m->n_frames; f++) {
        *twice = fmax(*twice, fk_gap(sk, m, f, &b, f, &p1, &p2));
        amcik_fk(sk, amcik_motion_frame(m, f), amcik_motion_angle_scale(m), &p1);
        amcik_fk(sk, amcik_motion_frame(&a, f), amcik_motion_angle_scale(&a), &p2);
        double r[3];
        amcik_mat3_vec(mp.S, p1.end + 3 * rt, r);
        for (int c = 0; c < 3; c++)
            *toes = fmax(*toes, fabs(p2.end[3 * lt + c] - r[c]));
    }
    amcik_pose_release(&p1);
    amcik_pose_release(&p2);
    amcik_motion_release(&a);
    amcik_motion_release(&b);
    amcik_mirror_release(&mp);
}

static void test_mirror_sample(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m;
    amcik_mirror mp;
    amcik_error err;
    load("motions/sample.asf", "motions/walk.amc", &sk, &m);
    /* The sample copies CMU's limits, which do not mirror. */
    assert_int_equal(plan_for(&sk, &mp, 0, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "skeleton is not symmetric: the limits of 'lhumerus' rx (-60 90) and "
                                 "'rhumerus' rx (-90 60) are not mirror images: mirrored, 'lhumerus' "
                                 "rx is (-60 90)");
    assert_int_equal(plan_for(&sk, &mp, 1, &err), AMCIK_OK);
    assert_int_equal(mp.n_pairs, 12);
    assert_int_equal(mp.length_bone, -1);
    assert_true(mp.limit_diff == 180);   /* lwrist ry (-180 0) on both sides */
    assert_string_equal(sk.bones[mp.limit_bone].name, "lwrist");
    /* Channel map: lfemur rx ry rz from rfemur rx -ry -rz; root tx -tx. */
    int lf = amcik_skeleton_find_bone(&sk, "lfemur"), rf = amcik_skeleton_find_bone(&sk, "rfemur");
    int c = sk.bones[lf].chan_offset;
    assert_int_equal(mp.src_chan[c], sk.bones[rf].chan_offset);
    assert_int_equal(mp.sign[c], 1);
    assert_int_equal(mp.src_chan[c + 1], sk.bones[rf].chan_offset + 1);
    assert_int_equal(mp.sign[c + 1], -1);
    assert_int_equal(mp.sign[c + 2], -1);
    assert_int_equal(mp.sign[0], -1);   /* root tx */
    assert_int_equal(mp.sign[1], 1);
    assert_int_equal(mp.sign[3], 1);    /* root rx */
    assert_int_equal(mp.sign[4], -1);
    /* Value for value: a mirrored line is its partner's with signs. */
    amcik_motion a;
    assert_int_equal(amcik_mirror_motion(&a, &sk, &mp, &m, 6, &err), AMCIK_OK);
    const double *src = amcik_motion_frame(&m, 10), *got = amcik_motion_frame(&a, 10);
    assert_true(got[c] == src[sk.bones[rf].chan_offset]);
    assert_true(got[c + 1] == -src[sk.bones[rf].chan_offset + 1]);
    amcik_mirror_release(&mp);
    amcik_motion_release(&a);
    /* Made symmetric: twice and the toes to 1e-9 (exactly, in fact). */
    symmetrise(&sk);
    double twice = 0, toes = 0;
    check_mirror(&sk, &m, &twice, &toes);
    assert_true(twice <= 1e-9);
    assert_true(toes <= 1e-9);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_mirror_real(void **state)
{
    (void)state;
    const char *base = amcik_test_shared("cmu");
    if (!base)
        skip();
    double twice = 0, toes = 0, twice_asym = 0;
    for (size_t i = 0; i < N_REAL; i++) {
        amcik_skeleton sk;
        amcik_motion m, a, b;
        amcik_mirror mp;
        amcik_error err;
        amcik_pose p1, p2;
        load_real(i, base, &sk, &m);
        /* Every CMU subject is asymmetric: refused, then accepted as asked. */
        assert_int_equal(plan_for(&sk, &mp, 0, &err), AMCIK_E_DATA);
        assert_non_null(strstr(err.msg, "skeleton is not symmetric: 'lhipjoint' and 'rhipjoint' differ in length by "));
        assert_int_equal(plan_for(&sk, &mp, 1, &err), AMCIK_OK);
        assert_true(mp.normal[0] == 1 || mp.normal[0] == -1);
        assert_int_equal(amcik_mirror_motion(&a, &sk, &mp, &m, 17, &err), AMCIK_OK);
        assert_int_equal(amcik_mirror_motion(&b, &sk, &mp, &a, 17, &err), AMCIK_OK);
        amcik_pose_init(&p1, &sk, &err);
        amcik_pose_init(&p2, &sk, &err);
        for (long f = 0; f < m.n_frames; f++)
            twice_asym = fmax(twice_asym, fk_gap(&sk, &m, f, &b, f, &p1, &p2));
        amcik_pose_release(&p1);
        amcik_pose_release(&p2);
        amcik_motion_release(&a);
        amcik_motion_release(&b);
        amcik_mirror_release(&mp);
        symmetrise(&sk);
        check_mirror(&sk, &m, &twice, &toes);
        amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
    print_message("mirror on %zu real clips: twice off by %.3g (%.3g on the asymmetric skeletons); "
                  "on the symmetrised skeletons the mirrored ltoes path is the reflected rtoes path "
                  "to %.3g\n",
                  N_REAL, twice, twice_asym, toes);
    assert_true(twice <= 1e-9);
    assert_true(twice_asym <= 1e-9);
    assert_true(toes <= 1e-9);
}

/* A BVH-like skeleton (C = I) symmetric about an oblique plane, normal
 * (cos 30, 0, sin 30): no signed permutation, so every bone is mirrored by
 * decomposition. */
static void test_mirror_oblique(void **state)
{
    (void)state;
    const double n[3] = {cos(AMCIK_PI / 6), 0, sin(AMCIK_PI / 6)};
    const double t[3] = {-n[2], 0, n[0]};   /* in the plane, level */
    double dl[3], dr[3], ul[3], ur[3];
    for (int c = 0; c < 3; c++) {
        dl[c] = 0.6 * n[c] - 0.8 * (c == 1);
        dr[c] = -0.6 * n[c] - 0.8 * (c == 1);
        ul[c] = 0.3 * n[c] + 0.5 * t[c] - 0.2 * (c == 1);
        ur[c] = -0.3 * n[c] + 0.5 * t[c] - 0.2 * (c == 1);
    }
    amcik_test_bone spec[] = {
        {"spine", 0, {0, 1, 0}, 3, {0, 0, 0}, "XYZ", "rz rx ry"},
        {"LeftLeg", 0, {dl[0], dl[1], dl[2]}, 4, {0, 0, 0}, "XYZ", "rz rx ry"},
        {"RightLeg", 0, {dr[0], dr[1], dr[2]}, 4, {0, 0, 0}, "XYZ", "rz rx ry"},
        {"LeftFoot", 2, {ul[0], ul[1], ul[2]}, 1.5, {0, 0, 0}, "XYZ", "rz rx ry"},
        {"RightFoot", 3, {ur[0], ur[1], ur[2]}, 1.5, {0, 0, 0}, "XYZ", "rz rx ry"},
    };
    amcik_skeleton sk;
    amcik_test_build(&sk, spec, 5, "tx ty tz rz rx ry", NULL, NULL, NULL, 0);
    amcik_motion m, a, b;
    amcik_error err;
    assert_int_equal(amcik_motion_create(&m, &sk, 40, 1, 0, NULL, &err), AMCIK_OK);
    uint64_t seed = 5;
    for (long f = 0; f < m.n_frames; f++)
        for (int c = 0; c < sk.n_channels; c++)
            amcik_motion_frame(&m, f)[c] = (c < 3 ? 10 : 1) * sin(0.1 * (double)f + c) * 40 +
                                           amcik_test_uniform(&seed, -1, 1);
    amcik_mirror mp;
    assert_int_equal(plan_for(&sk, &mp, 0, &err), AMCIK_OK);
    assert_int_equal(mp.n_pairs, 2);
    for (int c = 0; c < 3; c++)
        assert_near(mp.normal[c], n[c], 1e-12);
    for (int bo = 0; bo < sk.n_bones; bo++)
        assert_int_equal(mp.decompose[bo], 1);
    assert_int_equal(amcik_mirror_motion(&a, &sk, &mp, &m, 17, &err), AMCIK_OK);
    assert_int_equal(amcik_mirror_motion(&b, &sk, &mp, &a, 17, &err), AMCIK_OK);
    amcik_pose p1, p2;
    amcik_pose_init(&p1, &sk, &err);
    amcik_pose_init(&p2, &sk, &err);
    double twice = 0, refl = 0;
    for (long f = 0; f < m.n_frames; f++) {
        twice = fmax(twice, fk_gap(&sk, &m, f, &b, f, &p1, &p2));
        amcik_fk(&sk, amcik_motion_frame(&m, f), amcik_motion_angle_scale(&m), &p1);
        amcik_fk(&sk, amcik_motion_frame(&a, f), amcik_motion_angle_scale(&a), &p2);
        for (int bo = 0; bo < sk.n_bones; bo++) {
            double x[3];
            amcik_mat3_vec(mp.S, p1.end + 3 * bo, x);
            for (int c = 0; c < 3; c++)
                refl = fmax(refl, fabs(x[c] - p2.end[3 * mp.partner[bo] + c]));
        }
    }
    assert_true(twice <= 1e-9);
    assert_true(refl <= 1e-9);
    amcik_pose_release(&p1);
    amcik_pose_release(&p2);
    amcik_motion_release(&a);
    amcik_motion_release(&b);
    amcik_mirror_release(&mp);
    /* A one-channel joint cannot follow an oblique plane. */
    amcik_skeleton_release(&sk);
    spec[3].dof = "rx";
    spec[4].dof = "rx";
    amcik_test_build(&sk, spec, 5, "tx ty tz rz rx ry", NULL, NULL, NULL, 0);
    assert_int_equal(plan_for(&sk, &mp, 0, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "skeleton is not symmetric: the axis frames of 'LeftFoot' and "
                                 "'RightFoot' are 30 deg from mirror images");
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_mirror_errors(void **state)
{
    (void)state;
    static const amcik_test_bone base[] = {
        {"lleg", 0, {1, -1, 0}, 4, {0, 0, 20}, "XYZ", "rx ry rz"},
        {"rleg", 0, {-1, -1, 0}, 4, {0, 0, -20}, "XYZ", "rx ry rz"},
        {"lfoot", 1, {0, 0, 1}, 2, {0, 0, 0}, "XYZ", "rx rz"},
        {"rfoot", 2, {0, 0, 1}, 2, {0, 0, 0}, "XYZ", "rx rz"},
        {"neck", 0, {0, 1, 0}, 1, {0, 0, 0}, "XYZ", "rx ry rz"},
    };
    static const struct { int bone; const char *what; const char *msg; } cases[] = {
        {-1, "", NULL},
        {3, "length", "skeleton is not symmetric: 'lfoot' and 'rfoot' differ in length by 0.5 (2 and 2.5)"},
        {3, "direction", "skeleton is not symmetric: the directions of 'lfoot' and 'rfoot' are 45 deg from mirror images"},
        {3, "dof", "skeleton is not symmetric: the channels of 'lfoot' (dof rx rz) do not mirror onto those of 'rfoot' (dof rz rx)"},
        {3, "axis", "skeleton is not symmetric: the axis frames of 'lfoot' and 'rfoot' are 10 deg from mirror images"},
        {1, "3-dof axis", NULL},
        {4, "centre", "skeleton is not symmetric: 'neck' has no partner and points 11.3 deg out of the sagittal plane"},
        {3, "parent", "skeleton is not symmetric: 'lfoot' and 'rfoot' hang from 'lleg' and 'neck', which are not mirror images"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        amcik_test_bone spec[5];
        memcpy(spec, base, sizeof spec);
        const char *w = cases[i].what;
        if (strcmp(w, "length") == 0)
            spec[3].length = 2.5;
        else if (strcmp(w, "direction") == 0)
            spec[3].dir[0] = 1;
        else if (strcmp(w, "dof") == 0)
            spec[3].dof = "rz rx";
        else if (strcmp(w, "axis") == 0)
            spec[3].axis[0] = 10;
        else if (strcmp(w, "3-dof axis") == 0)
            spec[1].axis[2] = -10;   /* three rotation channels: decomposed instead */
        else if (strcmp(w, "centre") == 0)
            spec[4].dir[0] = 0.2;
        else if (strcmp(w, "parent") == 0)
            spec[3].parent = 5;
        amcik_skeleton sk;
        amcik_test_build(&sk, spec, 5, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
        amcik_mirror mp;
        amcik_error err;
        amcik_error_clear(&err);
        int rc = plan_for(&sk, &mp, 0, &err);
        if (!cases[i].msg) {
            assert_int_equal(rc, AMCIK_OK);
            assert_int_equal(mp.n_pairs, 2);
            assert_int_equal(mp.partner[5], 5);
            assert_int_equal(mp.decompose[1], cases[i].bone == 1);
            assert_int_equal(mp.decompose[2], cases[i].bone == 1);
            assert_int_equal(mp.decompose[3], 0);
            amcik_mirror_release(&mp);
        } else {
            assert_int_equal(rc, AMCIK_E_DATA);
            assert_string_equal(err.msg, cases[i].msg);
        }
        if (strcmp(w, "length") == 0) {
            assert_int_equal(plan_for(&sk, &mp, 1, &err), AMCIK_OK);
            assert_near(mp.length_diff, 0.2, 1e-15);
            assert_int_equal(mp.length_bone, 3);
            amcik_mirror_release(&mp);
        }
        amcik_skeleton_release(&sk);
    }
    /* Names: l/r prefixes, Left/Right, suffixes; unmatched names are centre bones. */
    static const amcik_test_bone names[] = {
        {"LeftArm", 0, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", ""},
        {"RightArm", 0, {-1, 0, 0}, 1, {0, 0, 0}, "XYZ", ""},
        {"hand.L", 1, {1, 0, 0}, 1, {0, 0, 0}, "XYZ", ""},
        {"hand.R", 2, {-1, 0, 0}, 1, {0, 0, 0}, "XYZ", ""},
        {"lowerback", 0, {0, 1, 0}, 1, {0, 0, 0}, "XYZ", ""},
        {"foot_l", 0, {1, -1, 0}, 1, {0, 0, 0}, "XYZ", ""},
        {"foot_r", 0, {-1, -1, 0}, 1, {0, 0, 0}, "XYZ", ""},
    };
    amcik_skeleton sk;
    amcik_test_build(&sk, names, 7, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    int partner[8];
    for (int b = 0; b < 8; b++)
        partner[b] = -1;
    assert_int_equal(amcik_mirror_find_pairs(&sk, partner), 3);
    const int want[8] = {0, 2, 1, 4, 3, 5, 7, 6};
    assert_memory_equal(partner, want, sizeof want);
    amcik_skeleton_release(&sk);
}

/* ---- concat.h --------------------------------------------------------- */

static void trim(const amcik_skeleton *sk, const amcik_motion *m, const char *sel, amcik_motion *out)
{
    amcik_frameset fs;
    amcik_error err;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, sel, NULL, 0, 0, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_trim(out, sk, m, &fs, 0, &err), AMCIK_OK);
    amcik_frameset_release(&fs);
}

/* The root of m turned by angle about y through the origin and moved by d. */
static void turn_clip(const amcik_skeleton *sk, amcik_motion *m, double angle, const double d[3])
{
    const amcik_bone *root = &sk->bones[0];
    double R[9], prev[AMCIK_MAX_DOF];
    amcik_rot_axis(1, angle, R);
    const double scale = amcik_motion_angle_scale(m);
    for (long f = 0; f < m->n_frames; f++) {
        double *v = amcik_motion_frame(m, f) + root->chan_offset, M[9], G[9], x[3] = {v[0], v[1], v[2]};
        memcpy(prev, v, sizeof prev);
        amcik_fk_channel_rotation(root, amcik_motion_frame(m, f), scale, M);
        amcik_mat3_mul(R, M, G);   /* C_root = I in CMU */
        amcik_mat3_vec(R, x, x);
        double out[AMCIK_MAX_DOF];
        memcpy(out, v, sizeof out);
        amcik_fk_channel_angles(root, G, scale, prev, out);
        for (int c = 0; c < 3; c++)
            out[c] = x[c] + d[c];
        amcik_motion_set_bone(m, sk, f, 0, out);
    }
}

static void check_concat(const char *asf, const char *amc, double *rejoin, double *moved,
                         double *step_excess)
{
    amcik_skeleton sk;
    amcik_motion m, a, b, j, bt, jt;
    amcik_error err;
    amcik_pose p1, p2;
    load(asf, amc, &sk, &m);
    amcik_pose_init(&p1, &sk, &err);
    amcik_pose_init(&p2, &sk, &err);
    long n = m.n_frames, cut = n / 2;
    char sa[64], sb[64];
    /* Split with an overlap of 10 and joined with a blend of 10: the clip. */
    snprintf(sa, sizeof sa, "1-%ld", cut + 10);
    snprintf(sb, sizeof sb, "%ld-%ld", cut + 1, n);
    trim(&sk, &m, sa, &a);
    trim(&sk, &m, sb, &b);
    amcik_concat_options co = {10, 1, 17};
    amcik_concat_report rep;
    assert_int_equal(amcik_concat(&j, &sk, &a, &b, &co, &rep, &err), AMCIK_OK);
    assert_int_equal(j.n_frames, n);
    assert_int_equal(j.frame_number[n - 1], n);
    assert_true(fabs(rep.turn_deg) < 1e-9);
    for (long f = 0; f < n; f++)
        *rejoin = fmax(*rejoin, fk_gap(&sk, &m, f, &j, f, &p1, &p2));
    /* The second part turned 90 degrees and moved away comes back. */
    amcik_motion_copy(&bt, &b, &err);
    turn_clip(&sk, &bt, AMCIK_PI / 2, (double[3]){40, 0, -25});   /* level: heights are kept */
    assert_int_equal(amcik_concat(&jt, &sk, &a, &bt, &co, &rep, &err), AMCIK_OK);
    assert_near(rep.turn_deg, -90, 1e-9);
    for (long f = 0; f < n; f++)
        *rejoin = fmax(*rejoin, fk_gap(&sk, &m, f, &jt, f, &p1, &p2));
    /* Unchanged relative to its root: every line but the root's is b's. */
    for (long f = cut + 10; f < n; f++)
        for (int bo = 1; bo < sk.n_bones; bo++) {
            const amcik_bone *bone = &sk.bones[bo];
            if (bone->n_dof)
                assert_memory_equal(amcik_motion_frame(&jt, f) + bone->chan_offset,
                                    amcik_motion_frame(&bt, f - cut) + bone->chan_offset,
                                    (size_t)bone->n_dof * sizeof(double));
        }
    amcik_motion_release(&j);
    amcik_motion_release(&jt);
    /* No blend: b's first frame takes a's last frame's floor place and
     * heading; steps at the join no larger than the clip's own. */
    amcik_motion_release(&a);
    snprintf(sa, sizeof sa, "1-%ld", cut);
    trim(&sk, &m, sa, &a);
    co.blend = 0;
    assert_int_equal(amcik_concat(&j, &sk, &a, &bt, &co, &rep, &err), AMCIK_OK);
    assert_int_equal(j.n_frames, cut + (n - cut));
    double own = 0;
    for (long f = 1; f < n; f++)
        own = fmax(own, fk_gap(&sk, &m, f - 1, &m, f, &p1, &p2));
    double join = fk_gap(&sk, &j, cut - 1, &j, cut, &p1, &p2);
    *step_excess = fmax(*step_excess, join - own);
    amcik_fk(&sk, amcik_motion_frame(&j, cut - 1), amcik_motion_angle_scale(&j), &p1);
    amcik_fk(&sk, amcik_motion_frame(&j, cut), amcik_motion_angle_scale(&j), &p2);
    assert_near(p1.end[0], p2.end[0], 1e-9);
    assert_near(p1.end[2], p2.end[2], 1e-9);
    /* After the join the clip moves rigidly: distances between root
     * positions and heights are b's. */
    for (long f = cut + 1; f < n; f++) {
        const double *x0 = amcik_motion_frame(&j, cut), *x1 = amcik_motion_frame(&j, f);
        const double *y0 = amcik_motion_frame(&bt, 0), *y1 = amcik_motion_frame(&bt, f - cut);
        double dj = hypot(x1[0] - x0[0], x1[2] - x0[2]), db = hypot(y1[0] - y0[0], y1[2] - y0[2]);
        *moved = fmax(*moved, fmax(fabs(dj - db), fabs(x1[1] - y1[1])));
    }
    amcik_motion_release(&j);
    amcik_motion_release(&bt);
    amcik_motion_release(&a);
    amcik_motion_release(&b);
    amcik_pose_release(&p1);
    amcik_pose_release(&p2);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_concat_sample(void **state)
{
    (void)state;
    double rejoin = 0, moved = 0, excess = 0;
    check_concat("motions/sample.asf", "motions/walk.amc", &rejoin, &moved, &excess);
    assert_true(rejoin <= 1e-9);
    assert_true(moved <= 1e-9);
    assert_true(excess <= 1e-9);
}

static void test_concat_real(void **state)
{
    (void)state;
    const char *base = amcik_test_shared("cmu");
    if (!base)
        skip();
    double rejoin = 0, moved = 0, excess = 0;
    for (size_t i = 0; i < N_REAL; i++) {
        char asf[600], amc[600];
        snprintf(asf, sizeof asf, "%s/%s", base, real_clips[i][0]);
        snprintf(amc, sizeof amc, "%s/%s.amc", base, real_clips[i][1]);
        check_concat(asf, amc, &rejoin, &moved, &excess);
    }
    print_message("concat on %zu real clips: split and joined with a blend of 10 (also turned "
                  "90 deg and moved) off by %.3g; the moved part rigid to %.3g; the join's step "
                  "%.3g beyond the clip's largest\n",
                  N_REAL, rejoin, moved, excess);
    assert_true(rejoin <= 1e-9);
    assert_true(moved <= 1e-9);
    assert_true(excess <= 1e-9);
}

static void test_concat_errors(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, j;
    amcik_error err;
    load("tests/data/tiny.asf", "tests/data/tiny.amc", &sk, &m);
    amcik_concat_options co = {4, 1, 6};
    assert_int_equal(amcik_concat(&j, &sk, &m, &m, &co, NULL, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "a blend of 4 frames is longer than the clips (3 and 3 frames)");
    co.blend = 3;
    assert_int_equal(amcik_concat(&j, &sk, &m, &m, &co, NULL, &err), AMCIK_OK);
    assert_int_equal(j.n_frames, 3);
    amcik_motion_release(&j);
    co.blend = 0;
    assert_int_equal(amcik_concat(&j, &sk, &m, &m, &co, NULL, &err), AMCIK_OK);
    assert_int_equal(j.n_frames, 6);
    assert_int_equal(j.frame_number[5], 6);
    /* Lines below the root are copied: the second copy's foot line of frame 1
     * keeps its '-6.12195e-015'. */
    char *out = amc_bytes(&j, &sk, 6);
    assert_non_null(strstr(out, "\n4\n"));
    assert_non_null(strstr(strstr(out, "\n4\n"), "foot -6.12195e-015 5\n"));
    free(out);
    amcik_motion_release(&j);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    static const amcik_test_bone spec[] = {{"leg", 0, {0, -1, 0}, 4, {0, 0, 0}, "XYZ", "rx"}};
    amcik_test_build(&sk, spec, 1, "ty rx ry rz", NULL, NULL, NULL, 0);
    assert_int_equal(amcik_motion_create(&m, &sk, 2, 1, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_concat(&j, &sk, &m, &m, &co, NULL, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "the root needs translation and rotation channels about all three "
                                 "axes to move the second clip");
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_skeleton_same(void **state)
{
    (void)state;
    amcik_skeleton a, b;
    amcik_motion m;
    load("motions/sample.asf", "motions/walk.amc", &a, &m);
    amcik_motion_release(&m);
    amcik_error err;
    assert_int_equal(amcik_skeleton_copy(&b, &a, &err), AMCIK_OK);
    char why[256] = "";
    assert_int_equal(amcik_skeleton_same(&a, &b, 1e-9, why, sizeof why), 1);
    b.bones[2].length = 7.5;
    assert_int_equal(amcik_skeleton_same(&a, &b, 1e-9, why, sizeof why), 0);
    assert_string_equal(why, "bone 'lfemur' has length 7.4 in the first and 7.5 in the second");
    b.bones[2].length = 7.4;
    b.bones[2].dof[0] = AMCIK_CH_RY;
    assert_int_equal(amcik_skeleton_same(&a, &b, 1e-9, why, sizeof why), 0);
    assert_string_equal(why, "bone 'lfemur' has another dof list");
    amcik_skeleton_release(&a);
    amcik_skeleton_release(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quat),
        cmocka_unit_test(test_channel_angles),
        cmocka_unit_test(test_trim_bytes),
        cmocka_unit_test(test_trim_crlf_and_numbers),
        cmocka_unit_test(test_resample_exact),
        cmocka_unit_test(test_resample_header),
        cmocka_unit_test(test_resample_real),
        cmocka_unit_test(test_mirror_sample),
        cmocka_unit_test(test_mirror_real),
        cmocka_unit_test(test_mirror_oblique),
        cmocka_unit_test(test_mirror_errors),
        cmocka_unit_test(test_concat_sample),
        cmocka_unit_test(test_concat_real),
        cmocka_unit_test(test_concat_errors),
        cmocka_unit_test(test_skeleton_same),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
