/*
 * test_bvh.c - the BVH reader and writer (bvh.h), the Euler decomposition
 * behind the writer (amcik_rot_decompose) and the start offsets of the
 * skeleton model.
 *
 * FK of a BVH clip is checked against an independent evaluation of the
 * file written here (joint = parent + R_parent * OFFSET, position channels
 * replacing the OFFSET, rotations composed in listed order); AMC -> BVH ->
 * AMC against FK of the source on every frame of the bundled sample and of
 * every real clip (skipped, visibly, without ../shared/mocap); and the
 * malformed corpus tests/data/bad-bvh against its EXPECTED messages.
 */
#include "helpers.h"

#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/bigmem.h"
#include "amcik/bvh.h"
#include "amcik/clip.h"
#include "amcik/fk.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int setup(void **state)
{
    (void)state;
    const char *top = getenv("AMCIK_TOP");
    if (top && *top && chdir(top) != 0)
        return -1;
    return 0;
}

static const char *const orders[6] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

static double mat_diff(const double A[9], const double B[9])
{
    double d = 0;
    for (int k = 0; k < 9; k++)
        d = fmax(d, fabs(A[k] - B[k]));
    return d;
}

static void test_decompose(void **state)
{
    (void)state;
    uint64_t seed = 42;
    for (int o = 0; o < 6; o++) {
        int axes[3];
        assert_int_equal(amcik_rot_order(orders[o], axes), 0);
        for (int trial = 0; trial < 2000; trial++) {
            double a[3], R[9], back[9], got[3], prev[3] = {0, 0, 0};
            for (int c = 0; c < 3; c++)
                a[c] = amcik_test_uniform(&seed, -AMCIK_PI, AMCIK_PI);
            if (trial % 10 == 0)
                a[axes[1]] = (trial % 20 ? 0.5 : -0.5) * AMCIK_PI;   /* gimbal lock */
            amcik_rot_euler(axes, a, R);
            amcik_rot_decompose(R, axes, prev, got);
            amcik_rot_euler(axes, got, back);
            assert_true(mat_diff(R, back) < 1e-12);
        }
        /* A turn about every axis in small steps: continuous, no 360 flips,
         * and back where it started after two full turns. */
        double prev[3] = {0, 0, 0};
        for (int step = 1; step <= 720; step++) {
            double t = step * AMCIK_PI / 180, a[3], R[9], got[3];
            a[axes[0]] = t;
            a[axes[1]] = 0.3 * sin(t);
            a[axes[2]] = -0.7 * t;
            amcik_rot_euler(axes, a, R);
            amcik_rot_decompose(R, axes, prev, got);
            for (int c = 0; c < 3; c++)
                assert_near(got[c], a[c], 1e-9);
            memcpy(prev, got, sizeof prev);
        }
    }
}

/* An independent BVH evaluator for the files written below: joints in
 * file order with parents, OFFSETs and channel lists. */
typedef struct ref_joint {
    int parent;
    double offset[3], end[3];
    int has_end, n_ch;
    int ch[6];   /* 0..2 position, 3..5 rotation x y z */
} ref_joint;

static void ref_rot(int axis, double deg, double R[9])
{
    amcik_rot_axis(axis, deg * AMCIK_PI / 180, R);
}

/* World positions of every joint (pos) and End Site (endpos) for one frame
 * of values in file order. */
static void ref_fk(const ref_joint *j, int n, const double *v, double (*pos)[3], double (*endpos)[3])
{
    double (*R)[9] = malloc((size_t)n * sizeof *R);
    int k = 0;
    for (int i = 0; i < n; i++) {
        double local[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3];
        memcpy(t, j[i].offset, sizeof t);
        int has_pos = 0;
        for (int c = 0; c < j[i].n_ch; c++)
            has_pos |= j[i].ch[c] < 3;
        if (has_pos)
            t[0] = t[1] = t[2] = 0;
        for (int c = 0; c < j[i].n_ch; c++, k++) {
            if (j[i].ch[c] < 3) {
                t[j[i].ch[c]] = v[k];
            } else {
                double E[9];
                ref_rot(j[i].ch[c] - 3, v[k], E);
                amcik_mat3_mul(local, E, local);
            }
        }
        if (j[i].parent < 0) {
            memcpy(pos[i], t, sizeof t);
            memcpy(R[i], local, sizeof local);
        } else {
            double w[3];
            amcik_mat3_vec(R[j[i].parent], t, w);
            for (int c = 0; c < 3; c++)
                pos[i][c] = pos[j[i].parent][c] + w[c];
            amcik_mat3_mul(R[j[i].parent], local, R[i]);
        }
        if (j[i].has_end) {
            double w[3];
            amcik_mat3_vec(R[i], j[i].end, w);
            for (int c = 0; c < 3; c++)
                endpos[i][c] = pos[i][c] + w[c];
        }
    }
    free(R);
}

static const char *const ch_names[6] = {"Xposition", "Yposition", "Zposition",
                                        "Xrotation", "Yrotation", "Zrotation"};

/* Writes the joints as a BVH text (children follow their parents in file
 * order; a joint's subtree is contiguous). */
static char *ref_write(const ref_joint *j, int n, const double *values, long frames, size_t *len)
{
    char *buf = NULL;
    FILE *fp = open_memstream(&buf, len);
    fputs("HIERARCHY\n", fp);
    int nv = 0;
    int *depth = calloc((size_t)n, sizeof *depth);
    for (int i = 0; i < n; i++) {
        depth[i] = j[i].parent < 0 ? 0 : depth[j[i].parent] + 1;
        fprintf(fp, "%*s%s J%d\n%*s{\n%*sOFFSET %.17g %.17g %.17g\n%*sCHANNELS %d", depth[i], "",
                i ? "JOINT" : "ROOT", i, depth[i], "", depth[i] + 1, "", j[i].offset[0], j[i].offset[1],
                j[i].offset[2], depth[i] + 1, "", j[i].n_ch);
        for (int c = 0; c < j[i].n_ch; c++)
            fprintf(fp, " %s", ch_names[j[i].ch[c]]);
        fputs("\n", fp);
        nv += j[i].n_ch;
        if (j[i].has_end)
            fprintf(fp, "%*sEnd Site\n%*s{\n%*sOFFSET %.17g %.17g %.17g\n%*s}\n", depth[i] + 1, "",
                    depth[i] + 1, "", depth[i] + 2, "", j[i].end[0], j[i].end[1], j[i].end[2],
                    depth[i] + 1, "");
        int next_depth = i + 1 < n ? depth[j[i + 1].parent] + 1 : 0;
        for (int d = depth[i]; d >= next_depth; d--)
            fprintf(fp, "%*s}\n", d, "");
    }
    fprintf(fp, "MOTION\nFrames: %ld\nFrame Time: 0.04\n", frames);
    for (long f = 0; f < frames; f++)
        for (int k = 0; k < nv; k++)
            fprintf(fp, "%.17g%s", values[f * nv + k], k + 1 < nv ? " " : "\n");
    fclose(fp);
    free(depth);
    return buf;
}

static void test_fk_matches_bvh(void **state)
{
    (void)state;
    /* Branches with different offsets, six channels below the root, a
     * joint without channels, a childless joint without End Site, every
     * rotation order, a missing rotation channel. */
    ref_joint j[] = {
        {-1, {1, 2, 3}, {0}, 0, 6, {0, 1, 2, 4, 3, 5}},
        {0, {0, 5, 0}, {0}, 0, 3, {3, 4, 5}},
        {1, {0, 4, 0.25}, {0, 2, 0}, 1, 3, {5, 4, 3}},
        {1, {2.5, 3.5, -0.5}, {0}, 0, 6, {5, 3, 4, 0, 1, 2}},
        {3, {4, 0, 0}, {1.5, 0, 0}, 1, 3, {3, 5, 4}},
        {1, {-2, 3, 0.5}, {0}, 0, 0, {0}},
        {5, {-1, 0, 0}, {-1, 0, 0}, 1, 2, {4, 3}},
        {0, {3, -1, 0}, {0, -8, 0.5}, 1, 3, {4, 5, 3}},
        {0, {-3, -1, 0.5}, {0}, 0, 3, {5, 4, 3}},
    };
    const int n = (int)(sizeof j / sizeof j[0]);
    int nv = 0;
    for (int i = 0; i < n; i++)
        nv += j[i].n_ch;
    enum { FRAMES = 40 };
    double *values = malloc(FRAMES * (size_t)nv * sizeof *values);
    uint64_t seed = 7;
    for (int k = 0; k < FRAMES * nv; k++)
        values[k] = amcik_test_uniform(&seed, -200, 200);
    size_t len;
    char *text = ref_write(j, n, values, FRAMES, &len);
    char *copy = malloc(len + 1);
    memcpy(copy, text, len + 1);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_bvh_parse(&sk, &m, copy, len, "ref.bvh", NULL, NULL, &err), AMCIK_OK);
    assert_int_equal(sk.n_bones, n);
    assert_int_equal(m.n_frames, FRAMES);
    assert_near(amcik_motion_frame_rate(&m), 25.0, 0);
    amcik_pose pose;
    assert_int_equal(amcik_pose_init(&pose, &sk, &err), AMCIK_OK);
    double (*pos)[3] = malloc((size_t)n * sizeof *pos), (*endpos)[3] = malloc((size_t)n * sizeof *endpos);
    double worst = 0;
    for (long f = 0; f < FRAMES; f++) {
        ref_fk(j, n, values + f * nv, pos, endpos);
        amcik_fk(&sk, amcik_motion_frame(&m, f), amcik_motion_angle_scale(&m), &pose);
        for (int i = 0; i < n; i++) {
            for (int c = 0; c < 3; c++) {
                worst = fmax(worst, fabs(pose.start[3 * i + c] - pos[i][c]));
                if (j[i].has_end)
                    worst = fmax(worst, fabs(pose.end[3 * i + c] - endpos[i][c]));
            }
        }
    }
    print_message("BVH FK against the independent evaluation: worst %.3g\n", worst);
    assert_true(worst < 1e-9);

    /* Written back unchanged: byte for byte. */
    char *out = NULL;
    size_t outlen;
    FILE *fp = open_memstream(&out, &outlen);
    assert_int_equal(amcik_bvh_write(&m, &sk, fp, NULL, &err), AMCIK_OK);
    fclose(fp);
    assert_int_equal(outlen, len);
    assert_memory_equal(out, text, len);
    free(out);

    /* ASF spelling (offset bones): the same FK at every bone by name. */
    amcik_skeleton ask;
    int *map;
    assert_int_equal(amcik_skeleton_acclaim(&ask, &map, &sk, &err), AMCIK_OK);
    assert_true(ask.n_bones > sk.n_bones);
    amcik_pose apose;
    assert_int_equal(amcik_pose_init(&apose, &ask, &err), AMCIK_OK);
    double *chan = malloc((size_t)ask.n_channels * sizeof *chan);
    worst = 0;
    for (long f = 0; f < FRAMES; f++) {
        const double *src = amcik_motion_frame(&m, f);
        for (int c = 0; c < ask.n_channels; c++)
            chan[c] = src[map[c]];
        amcik_fk(&sk, src, amcik_motion_angle_scale(&m), &pose);
        amcik_fk(&ask, chan, amcik_motion_angle_scale(&m), &apose);
        for (int i = 0; i < n; i++) {
            int a = i ? amcik_skeleton_find_bone(&ask, sk.bones[i].name) : 0;
            assert_true(a >= 0);
            for (int c = 0; c < 3; c++) {
                worst = fmax(worst, fabs(pose.start[3 * i + c] - apose.start[3 * a + c]));
                worst = fmax(worst, fabs(pose.end[3 * i + c] - apose.end[3 * a + c]));
            }
        }
    }
    assert_true(worst < 1e-9);
    assert_string_equal(ask.bones[0].name, "root");
    assert_true(amcik_skeleton_find_bone(&ask, "J5_offset") > 0);
    free(chan);
    free(map);
    amcik_pose_release(&apose);
    amcik_skeleton_release(&ask);
    free(pos);
    free(endpos);
    free(values);
    free(text);
    amcik_pose_release(&pose);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* Positions of every bone's start and end, frame by frame, by name. */
static double compare_clips(const amcik_skeleton *a, const amcik_motion *ma, const amcik_skeleton *b,
                            const amcik_motion *mb)
{
    amcik_pose pa, pb;
    amcik_error err;
    assert_int_equal(ma->n_frames, mb->n_frames);
    assert_int_equal(amcik_pose_init(&pa, a, &err), AMCIK_OK);
    assert_int_equal(amcik_pose_init(&pb, b, &err), AMCIK_OK);
    int *map = malloc((size_t)a->n_bones * sizeof *map);
    for (int i = 0; i < a->n_bones; i++) {
        map[i] = i ? amcik_skeleton_find_bone(b, a->bones[i].name) : 0;
        assert_true(map[i] >= 0);
    }
    double worst = 0;
    for (long f = 0; f < ma->n_frames; f++) {
        amcik_fk(a, amcik_motion_frame(ma, f), amcik_motion_angle_scale(ma), &pa);
        amcik_fk(b, amcik_motion_frame(mb, f), amcik_motion_angle_scale(mb), &pb);
        for (int i = 0; i < a->n_bones; i++)
            for (int c = 0; c < 3; c++) {
                worst = fmax(worst, fabs(pa.start[3 * i + c] - pb.start[3 * map[i] + c]));
                worst = fmax(worst, fabs(pa.end[3 * i + c] - pb.end[3 * map[i] + c]));
            }
    }
    free(map);
    amcik_pose_release(&pa);
    amcik_pose_release(&pb);
    return worst;
}

static char *write_to_memory(int bvh, const amcik_motion *m, const amcik_skeleton *sk,
                             const amcik_bvh_options *o, int prec, size_t *len)
{
    char *buf = NULL;
    amcik_error err;
    FILE *fp = open_memstream(&buf, len);
    int rc = bvh ? amcik_bvh_write(m, sk, fp, o, &err) : amcik_amc_write(m, sk, fp, prec, &err);
    fclose(fp);
    assert_int_equal(rc, AMCIK_OK);
    return buf;
}

/* ASF/AMC -> BVH -> (ASF with offset bones)/AMC, FK compared on every frame
 * at both steps; returns the worst difference. */
static double round_trip(const char *asf, const char *amc, const char *order)
{
    amcik_skeleton sk, bsk, ask, rsk;
    amcik_motion m, bm, am, rm;
    amcik_error err;
    assert_int_equal(amcik_clip_load(&sk, &m, asf, amc, NULL, NULL, NULL, &err), AMCIK_OK);
    amcik_bvh_options o = {order, 17, 0, 0};
    size_t len;
    char *bvh = write_to_memory(1, &m, &sk, &o, 0, &len);
    assert_int_equal(amcik_bvh_parse(&bsk, &bm, bvh, len, "mem.bvh", NULL, NULL, &err), AMCIK_OK);
    double worst = compare_clips(&sk, &m, &bsk, &bm);
    /* Back to Acclaim, through text both ways. */
    int *map;
    assert_int_equal(amcik_skeleton_acclaim(&ask, &map, &bsk, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_create(&am, &ask, bm.n_frames, 1, 0, NULL, &err), AMCIK_OK);
    for (long f = 0; f < bm.n_frames; f++)
        for (int c = 0; c < ask.n_channels; c++)
            amcik_motion_frame(&am, f)[c] = amcik_motion_frame(&bm, f)[map[c]];
    size_t alen, mlen;
    char *asf_text = NULL;
    FILE *fp = open_memstream(&asf_text, &alen);
    assert_int_equal(amcik_asf_write(&ask, fp, &err), AMCIK_OK);
    fclose(fp);
    char *amc_text = write_to_memory(0, &am, &ask, NULL, 17, &mlen);
    assert_int_equal(amcik_asf_parse(&rsk, asf_text, alen, "mem.asf", NULL, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_parse(&rm, &rsk, amc_text, mlen, "mem.amc", &err), AMCIK_OK);
    worst = fmax(worst, compare_clips(&sk, &m, &rsk, &rm));
    free(asf_text);
    free(map);
    amcik_motion_release(&rm);
    amcik_skeleton_release(&rsk);
    amcik_motion_release(&am);
    amcik_skeleton_release(&ask);
    amcik_motion_release(&bm);
    amcik_skeleton_release(&bsk);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return worst;
}

static void test_round_trip_sample(void **state)
{
    (void)state;
    for (int o = 0; o < 6; o++) {
        double w = round_trip("motions/sample.asf", "motions/walk.amc", orders[o]);
        assert_true(w < 1e-9);
    }
    assert_true(round_trip("tests/data/tiny.asf", "tests/data/tiny.amc", "XYZ") < 1e-9);
}

static void test_round_trip_real(void **state)
{
    (void)state;
    const char *base = amcik_test_shared("cmu");
    if (!base)
        skip();
    static const char *const clips[][2] = {
        {"subject-a/skeleton.asf", "walk"},       {"subject-a/skeleton.asf", "running"},
        {"subject-a/skeleton.asf", "jump"},       {"subject-a/skeleton.asf", "shoot"},
        {"subject-a/skeleton.asf", "gymnastics"}, {"subject-a/skeleton.asf", "acrobatics"},
        {"subject-a/skeleton.asf", "IK"},         {"subject-131/131.asf", "131_01"},
        {"subject-131/131.asf", "131_02"},        {"subject-131/131.asf", "131_03"},
        {"subject-131/131.asf", "131_04"},        {"subject-md/md.asf", "md_walk"},
        {"subject-md/md.asf", "md_03"},           {"subject-walk/walk.asf", "walk_03"},
    };
    double worst = 0;
    for (size_t i = 0; i < sizeof clips / sizeof clips[0]; i++) {
        char asf[600], amc[600];
        snprintf(asf, sizeof asf, "%s/%s", base, clips[i][0]);
        snprintf(amc, sizeof amc, "%s/%.*s/%s.amc", base, (int)(strchr(clips[i][0], '/') - clips[i][0]),
                 clips[i][0], clips[i][1]);
        double w = round_trip(asf, amc, NULL);
        worst = fmax(worst, w);
        if (w >= 1e-9)
            print_error("%s: worst %.3g\n", amc, w);
    }
    print_message("AMC -> BVH -> AMC on 14 real clips: worst FK difference %.3g\n", worst);
    assert_true(worst < 1e-9);
}

/* A frame count spelled otherwise ("00", "007") is the same count: the
 * file is written back byte for byte (a fuzz finding: "Frames:\f00" was
 * re-spelled "0"); a count that says something else is re-spelled. */
static void test_count_spellings(void **state)
{
    (void)state;
    static const char *const texts[] = {
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
        "MOTION\nFrames:\f00\nFrame Time: 0.0333333\n",
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
        "MOTION\nFrames: 002\nFrame Time: 0.0333333\n1 2 3\n4 5 6\n",
    };
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        size_t len = strlen(texts[i]), outlen;
        char *text = malloc(len + 1);
        memcpy(text, texts[i], len + 1);
        amcik_skeleton sk;
        amcik_motion m;
        amcik_error err;
        assert_int_equal(amcik_bvh_parse(&sk, &m, text, len, "c.bvh", NULL, NULL, &err), AMCIK_OK);
        char *out = write_to_memory(1, &m, &sk, NULL, 0, &outlen);
        assert_int_equal(outlen, len);
        assert_memory_equal(out, texts[i], len);
        free(out);
        if (m.n_frames == 2) {
            /* One frame kept: "1" in place of "002", the rest as it was. */
            m.n_frames = 1;
            out = write_to_memory(1, &m, &sk, NULL, 0, &outlen);
            const char *want = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Zrotation "
                               "Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n"
                               "1 2 3\n";
            assert_int_equal(outlen, strlen(want));
            assert_memory_equal(out, want, outlen);
            free(out);
            m.n_frames = 2;
        }
        amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
}

static void test_exact_edit(void **state)
{
    (void)state;
    size_t len;
    char *orig = amcik_test_slurp("tests/data/bvh/branches.bvh", &len);
    char *text = malloc(len + 1);
    memcpy(text, orig, len + 1);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_bvh_parse(&sk, &m, text, len, "b.bvh", NULL, NULL, &err), AMCIK_OK);
    size_t outlen;
    char *out = write_to_memory(1, &m, &sk, NULL, 0, &outlen);
    assert_int_equal(outlen, len);
    assert_memory_equal(out, orig, len);
    free(out);
    /* One bone of frame 3 changed: only its values change on that line. */
    int b = amcik_skeleton_find_bone(&sk, "LeftHand");
    double v[3] = {1.5, -2.25, 3};
    amcik_motion_set_bone(&m, &sk, 2, b, v);
    out = write_to_memory(1, &m, &sk, NULL, 0, &outlen);
    const char *l0 = orig + m.frame_off[2], *l1 = orig + m.frame_off[3];
    assert_memory_equal(out, orig, m.frame_off[2]);
    size_t tail = len - m.frame_off[3];
    assert_memory_equal(out + outlen - tail, l1, tail);
    /* The new line reads back as the old one with the bone's values replaced. */
    char *line = malloc(outlen);
    size_t nl = outlen - tail - m.frame_off[2];
    memcpy(line, out + m.frame_off[2], nl);
    line[nl] = '\0';
    assert_non_null(strstr(line, "\r\n"));
    int tokens = 0;
    char *save, *old = strndup(l0, (size_t)(l1 - l0));
    char *ts = strtok_r(line, " \t\r\n", &save);
    char *save2, *os = strtok_r(old, " \t\r\n", &save2);
    int changed = 0;
    while (ts && os) {
        changed += strcmp(ts, os) != 0;
        tokens++;
        ts = strtok_r(NULL, " \t\r\n", &save);
        os = strtok_r(NULL, " \t\r\n", &save2);
    }
    assert_int_equal(tokens, sk.n_channels);
    assert_int_equal(changed, 3);
    free(old);
    free(line);
    free(out);
    /* Derived: the same FK, another order, every value written. */
    amcik_bvh_options o = {"YZX", 17, 0, 0};
    out = write_to_memory(1, &m, &sk, &o, 0, &outlen);
    amcik_skeleton sk2;
    amcik_motion m2;
    assert_int_equal(amcik_bvh_parse(&sk2, &m2, out, outlen, "d.bvh", NULL, NULL, &err), AMCIK_OK);
    assert_true(compare_clips(&sk, &m, &sk2, &m2) < 1e-9);
    assert_non_null(strstr(m2.header, "CHANNELS 3 Yrotation Zrotation Xrotation"));
    amcik_motion_release(&m2);
    amcik_skeleton_release(&sk2);
    /* Units: every length scaled. */
    o = (amcik_bvh_options){NULL, 17, 2.54, 0};
    out = write_to_memory(1, &m, &sk, &o, 0, &outlen);
    assert_int_equal(amcik_bvh_parse(&sk2, &m2, out, outlen, "s.bvh", NULL, NULL, &err), AMCIK_OK);
    amcik_pose p1, p2;
    amcik_pose_init(&p1, &sk, &err);
    amcik_pose_init(&p2, &sk2, &err);
    amcik_fk(&sk, amcik_motion_frame(&m, 3), amcik_motion_angle_scale(&m), &p1);
    amcik_fk(&sk2, amcik_motion_frame(&m2, 3), amcik_motion_angle_scale(&m2), &p2);
    for (int i = 0; i < sk.n_bones; i++)
        for (int c = 0; c < 3; c++)
            assert_near(p2.end[3 * i + c], 2.54 * p1.end[3 * i + c], 1e-9);
    amcik_pose_release(&p1);
    amcik_pose_release(&p2);
    amcik_motion_release(&m2);
    amcik_skeleton_release(&sk2);
    free(orig);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* Every value re-formatted (amcik_motion_touch_all, then a precision):
 * each line is its tokens re-spelled with its blanks and ending as they
 * were, whether the line is one row of single blanks (the writer's
 * shortcut) or spaced otherwise: leading blanks, tabs, double blanks, a
 * trailing blank, a CR inside, CRLF, a blank line after it. */
static void test_reformat_all(void **state)
{
    (void)state;
    size_t len;
    char *orig = amcik_test_slurp("tests/data/bvh/orders.bvh", &len);
    const char *mo = strstr(orig, "Frame Time:");
    assert_non_null(mo);
    const char *body = strchr(mo, '\n') + 1;
    static const char *const seps[8] = {" ", " ", "  ", "\t", " ", " \r ", " ", " "};
    static const char *const heads[8] = {"", "", "", "  ", "", "", "\t", ""};
    static const char *const tails[8] = {"\n", "\r\n", "\n", "\n", " \n", "\n", "\n", "\n \n\n"};
    size_t cap = 4 * len + 4096, n = (size_t)(body - orig);
    char *text = malloc(cap);
    memcpy(text, orig, n);
    int line = 0;
    for (const char *s = body; *s; line++) {
        const char *nl = strchr(s, '\n');
        const char *le = nl ? nl : s + strlen(s);
        n += (size_t)sprintf(text + n, "%s", heads[line % 8]);
        for (const char *t = s; t < le;) {
            const char *te = t;
            while (te < le && *te != ' ')
                te++;
            memcpy(text + n, t, (size_t)(te - t));
            n += (size_t)(te - t);
            t = te < le ? te + 1 : le;
            if (t < le)
                n += (size_t)sprintf(text + n, "%s", seps[(line + (int)(t - s)) % 8 == 5 ? 5 : line % 8]);
        }
        n += (size_t)sprintf(text + n, "%s", tails[line % 8]);
        s = nl ? nl + 1 : le;
    }
    text[n] = '\0';
    for (int p = 3; p <= 17; p += 3) {
        char *copy = strdup(text);
        amcik_skeleton sk;
        amcik_motion m;
        amcik_error err;
        assert_int_equal(amcik_bvh_parse(&sk, &m, copy, n, "o.bvh", NULL, NULL, &err), AMCIK_OK);
        amcik_motion_touch_all(&m, &sk);
        amcik_bvh_options o = {NULL, p, 0, 0};
        size_t outlen;
        char *out = write_to_memory(1, &m, &sk, &o, 0, &outlen);
        /* the expected bytes: every token of the frames re-spelled */
        char *want = malloc(cap + (size_t)m.n_frames * (size_t)m.n_channels * AMCIK_NUM_BUF);
        size_t wl = (size_t)(strstr(text, "Frame Time:") - text);
        wl += (size_t)(strchr(text + wl, '\n') + 1 - (text + wl));
        memcpy(want, text, wl);
        for (const char *t = text + wl; *t;) {
            if ((unsigned char)*t <= ' ') {
                want[wl++] = *t++;
                continue;
            }
            char *te;
            double v = strtod(t, &te);
            wl += amcik_format_g(want + wl, v, p);
            t = te;
        }
        assert_int_equal(outlen, wl);
        assert_memory_equal(out, want, wl);
        free(want);
        free(out);
        amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
    free(text);
    free(orig);
}

static void test_bad_corpus(void **state)
{
    (void)state;
    FILE *fp = fopen("tests/data/bad-bvh/EXPECTED", "r");
    assert_non_null(fp);
    char line[2048];
    int rows = 0, bad = 0;
    char (*names)[128] = calloc(256, sizeof *names);
    while (fgets(line, sizeof line, fp)) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '#' || !line[0])
            continue;
        char *tab = strchr(line, '\t');
        assert_non_null(tab);
        *tab = '\0';
        if (rows < 256)
            snprintf(names[rows], sizeof names[rows], "%.127s", line);
        rows++;
        char path[512], got[1024];
        snprintf(path, sizeof path, "tests/data/bad-bvh/%.400s", line);
        amcik_skeleton sk;
        amcik_motion m;
        amcik_error err;
        amcik_error_clear(&err);
        int rc = amcik_bvh_load(&sk, &m, path, NULL, NULL, &err);
        amcik_error_format(&err, got, sizeof got);
        if (rc != AMCIK_E_DATA || strcmp(got, tab + 1) != 0 || err.line < 1 || err.column < 1) {
            print_error("%s: status %d\n   got: %s\n  want: %s\n", line, rc, got, tab + 1);
            bad++;
        }
        assert_null(sk.bones);
        assert_null(m.text);
    }
    fclose(fp);
    bad += amcik_test_unlisted("tests/data/bad-bvh", names, rows);
    free(names);
    print_message("%d malformed BVH files checked\n", rows);
    assert_int_equal(bad, 0);
    assert_true(rows >= 25);
}

/* Every prefix and many one-byte changes of the fixture: a clean status,
 * never a crash (ASan), and exact write-back of whatever reads. */
static void test_mutations(void **state)
{
    (void)state;
    static const char subst[] = {'\0', ' ', '\t', '\n', '\r', 'x', '{', '}', '-', '9', '.', 'e'};
    size_t len;
    char *orig = amcik_test_slurp("tests/data/bvh/branches.bvh", &len);
    long ok = 0, refused = 0;
    for (size_t pos = 0; pos <= len; pos++) {
        for (size_t s = 0; s <= sizeof subst; s++) {
            size_t n = len;
            char *text = malloc(len + 1);
            memcpy(text, orig, len + 1);
            if (s == sizeof subst) {
                n = pos;
                text[n] = '\0';
            } else if (pos < len) {
                text[pos] = subst[s];
            } else {
                free(text);
                continue;
            }
            char *copy = malloc(n + 1);
            memcpy(copy, text, n + 1);
            amcik_skeleton sk;
            amcik_motion m;
            amcik_error err;
            int rc = amcik_bvh_parse(&sk, &m, text, n, "t.bvh", NULL, NULL, &err);
            assert_true(rc == AMCIK_OK || rc == AMCIK_E_DATA);
            if (rc == AMCIK_OK) {
                size_t outlen;
                char *out = write_to_memory(1, &m, &sk, NULL, 0, &outlen);
                assert_int_equal(outlen, n);
                assert_memory_equal(out, copy, n);
                free(out);
                ok++;
            } else {
                assert_true(err.line >= 1 && err.column >= 1);
                refused++;
            }
            free(copy);
            amcik_motion_release(&m);
            amcik_skeleton_release(&sk);
        }
    }
    print_message("BVH mutations: %ld read, %ld refused\n", ok, refused);
    free(orig);
}

static void test_clip_load(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    int format;
    assert_int_equal(amcik_clip_load(&sk, &m, NULL, "tests/data/bvh/branches.bvh", &format, NULL, NULL,
                                     &err),
                     AMCIK_OK);
    assert_int_equal(format, AMCIK_FORMAT_BVH);
    assert_string_equal(sk.bones[0].name, "Hips");
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    assert_int_equal(amcik_clip_load(&sk, &m, "motions/sample.asf", "tests/data/bvh/branches.bvh",
                                     &format, NULL, NULL, &err),
                     AMCIK_E_ARG);
    assert_int_equal(amcik_clip_load(&sk, &m, NULL, "motions/walk.amc", &format, NULL, NULL, &err),
                     AMCIK_E_ARG);
    assert_int_equal(amcik_clip_load(&sk, &m, "motions/sample.asf", "motions/walk.amc", &format, NULL,
                                     NULL, &err),
                     AMCIK_OK);
    assert_int_equal(format, AMCIK_FORMAT_AMC);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    assert_int_equal(amcik_format_of_path("a/b.BVH"), AMCIK_FORMAT_BVH);
    assert_int_equal(amcik_format_of_path("a.b/c"), AMCIK_FORMAT_NONE);
}

/* branches.bvh (CRLF lines) with its first frame n times, in
 * amcik_big_alloc() memory (*map its size). */
static char *big_bvh(long n, size_t *len, size_t *map)
{
    size_t flen;
    char *f = amcik_test_slurp("tests/data/bvh/branches.bvh", &flen);
    const char *motion = strstr(f, "MOTION\r\n"), *first = strstr(f, "Frame Time: 0.0333333\r\n");
    assert_non_null(motion);
    assert_non_null(first);
    first += strlen("Frame Time: 0.0333333\r\n");
    size_t head = (size_t)(motion - f), line = strcspn(first, "\n") + 1;
    *map = head + 64 + (size_t)n * line;
    char *t = amcik_big_alloc(*map);
    assert_non_null(t);
    memcpy(t, f, head);
    size_t k = head + (size_t)sprintf(t + head, "MOTION\r\nFrames: %ld\r\nFrame Time: 0.0333333\r\n", n);
    for (long i = 0; i < n; i++, k += line)
        memcpy(t + k, first, line);
    *len = k;
    free(f);
    return t;
}

/* A BVH text in huge pages is the motion's to release, with its map (ASan
 * or glibc stops a free() of it), read or refused; a clip loaded from a
 * file of 1 MiB or more is read into huge pages. */
static void test_big_text(void **state)
{
    (void)state;
    const long n = 20000;
    size_t len, map;
    char *text = big_bvh(n, &len, &map);
    assert_true(map >= AMCIK_BIG_MIN);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_bvh_parse_text(&sk, &m, text, len, map, "big.bvh", NULL, &err), AMCIK_OK);
    assert_int_equal(m.n_frames, n);
    assert_ptr_equal(m.text, text);
    assert_int_equal(m.text_map, map);
    assert_true(m.values_map >= AMCIK_BIG_MIN);
    const double *v0 = m.values, *vn = m.values + (size_t)(n - 1) * (size_t)m.n_channels;
    double sum = 0;
    for (int c = 0; c < m.n_channels; c++)
        sum += fabs(v0[c]);
    assert_near(sum, 10 + 20 + 30 + 2.5 + 3.5 + 0.5, 1e-12);   /* the first frame's numbers */
    assert_memory_equal(v0, vn, (size_t)m.n_channels * sizeof *v0);
    char path[] = "/tmp/amcik-big-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    assert_int_equal(fwrite(text, 1, len, fp), len);
    assert_int_equal(fclose(fp), 0);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    int format;
    assert_int_equal(amcik_clip_load(&sk, &m, NULL, path, &format, NULL, NULL, &err), AMCIK_OK);
    assert_int_equal(format, AMCIK_FORMAT_BVH);
    assert_int_equal(m.n_frames, n);
    assert_true(m.text_map >= AMCIK_BIG_MIN);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    /* Refused before reading, and after: the text is released either way. */
    text = big_bvh(n, &len, &map);
    assert_int_equal(amcik_clip_parse_text(&sk, &m, "motions/sample.asf", text, len, map, "big.bvh",
                                           &format, NULL, &err),
                     AMCIK_E_ARG);
    text = big_bvh(n, &len, &map);
    *strrchr(text, ' ') = 'x';   /* "0x0": the last frame's last number */
    assert_int_equal(amcik_clip_parse_text(&sk, &m, NULL, text, len, map, "big.bvh", &format, NULL,
                                           &err),
                     AMCIK_E_DATA);
    assert_int_equal(err.line, 74 + n);
    assert_int_equal(err.column, 73);
    assert_string_equal(err.msg, "expected a number in frame 20000, found '0x0'");
    assert_null(m.text);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_decompose),
        cmocka_unit_test(test_fk_matches_bvh),
        cmocka_unit_test(test_round_trip_sample),
        cmocka_unit_test(test_round_trip_real),
        cmocka_unit_test(test_exact_edit),
        cmocka_unit_test(test_reformat_all),
        cmocka_unit_test(test_count_spellings),
        cmocka_unit_test(test_bad_corpus),
        cmocka_unit_test(test_mutations),
        cmocka_unit_test(test_clip_load),
        cmocka_unit_test(test_big_text),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
