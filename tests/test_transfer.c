/*
 * test_transfer.c - a pose given from one skeleton to another (transfer.h):
 *   - from an ASF skeleton to its own BVH conversion (other axis frames and
 *     rotation orders, the same bones): every bone where the source has it;
 *   - from CMU's skeleton to a Mixamo rig matched by body part: every
 *     matched bone with three rotation channels points where its source
 *     bone points, an unmatched one keeps its rest pose under its parent,
 *     and the angles are continuous from frame to frame;
 *   - where the axis frames agree and rotations are not asked for, channels
 *     by kind, bit for bit.
 */
#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/anatomy.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/fk.h"
#include "amcik/rot.h"
#include "amcik/transfer.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void load_sample(amcik_skeleton *sk, amcik_motion *m)
{
    amcik_error err;
    assert_int_equal(amcik_asf_load(sk, amcik_test_data("../../motions/sample.asf"), NULL, NULL, &err),
                     AMCIK_OK);
    assert_int_equal(amcik_amc_load(m, sk, amcik_test_data("../../motions/walk.amc"), &err), AMCIK_OK);
}

/* The sample written as BVH (ZXY, all digits) and read back. */
static void sample_bvh(const amcik_skeleton *sk, const amcik_motion *m, amcik_skeleton *bsk,
                       amcik_motion *bm)
{
    char *text = NULL;
    size_t len = 0;
    amcik_error err;
    FILE *fp = open_memstream(&text, &len);
    amcik_bvh_options o = {.precision = 17};
    assert_int_equal(amcik_bvh_write(m, sk, fp, &o, &err), AMCIK_OK);
    fclose(fp);
    assert_int_equal(amcik_bvh_parse(bsk, bm, text, len, "sample.bvh", NULL, NULL, &err), AMCIK_OK);
}

static int *name_map(const amcik_skeleton *a, const amcik_skeleton *b)
{
    int *map = malloc((size_t)a->n_bones * sizeof *map);
    for (int i = 0; i < a->n_bones; i++)
        map[i] = amcik_skeleton_find_bone(b, a->bones[i].name);
    return map;
}

static void test_asf_to_its_bvh(void **state)
{
    (void)state;
    amcik_skeleton sk, bsk;
    amcik_motion m, bm;
    amcik_error err;
    load_sample(&sk, &m);
    sample_bvh(&sk, &m, &bsk, &bm);
    int *map = name_map(&sk, &bsk);
    amcik_transfer t;
    assert_int_equal(amcik_transfer_init(&t, &sk, m.angle_rad, &bsk, 0, map, 1.0, 1, &err), AMCIK_OK);
    amcik_pose ps, pd;
    assert_int_equal(amcik_pose_init(&ps, &sk, &err), AMCIK_OK);
    assert_int_equal(amcik_pose_init(&pd, &bsk, &err), AMCIK_OK);
    double *out = malloc((size_t)m.n_frames * (size_t)bsk.n_channels * sizeof *out), worst = 0;
    for (long f = 0; f < m.n_frames; f++) {
        double *o = out + (size_t)f * (size_t)bsk.n_channels;
        amcik_transfer_frame(&t, amcik_motion_frame(&m, f), f ? o - bsk.n_channels : NULL, o);
        amcik_fk(&sk, amcik_motion_frame(&m, f), amcik_motion_angle_scale(&m), &ps);
        amcik_fk(&bsk, o, AMCIK_PI / 180, &pd);
        for (int b = 0; b < sk.n_bones; b++)
            for (int k = 0; k < 3; k++) {
                double d = fabs(ps.end[3 * b + k] - pd.end[3 * map[b] + k]);
                worst = d > worst ? d : worst;
            }
    }
    printf("ASF to its BVH: worst joint %.3g over %ld frames\n", worst, m.n_frames);
    assert_true(worst < 1e-9);
    free(out);
    amcik_pose_release(&ps);
    amcik_pose_release(&pd);
    amcik_transfer_release(&t);
    free(map);
    amcik_motion_release(&bm);
    amcik_skeleton_release(&bsk);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static int rotation_dofs(const amcik_bone *b)
{
    int n = 0;
    for (int k = 0; k < b->n_dof; k++)
        n += b->dof[k] >= AMCIK_CH_RX && b->dof[k] <= AMCIK_CH_RZ;
    return n;
}

static void test_cmu_to_mixamo(void **state)
{
    (void)state;
    amcik_skeleton sk, mx;
    amcik_motion m, mm;
    amcik_error err;
    load_sample(&sk, &m);
    assert_int_equal(amcik_bvh_load(&mx, &mm, amcik_test_data("bvh/mixamo.bvh"), NULL, NULL, &err),
                     AMCIK_OK);
    int *map = malloc((size_t)sk.n_bones * sizeof *map), *of = malloc((size_t)mx.n_bones * sizeof *of);
    for (int b = 0; b < sk.n_bones; b++)
        map[b] = -1;
    assert_int_equal(amcik_anatomy_match(&sk, &mx, map, &err), AMCIK_OK);
    for (int d = 0; d < mx.n_bones; d++)
        of[d] = -1;
    for (int b = 0; b < sk.n_bones; b++)
        if (map[b] >= 0)
            of[map[b]] = b;
    amcik_transfer t;
    assert_int_equal(amcik_transfer_init(&t, &sk, m.angle_rad, &mx, 0, map, 5.5, 1, &err), AMCIK_OK);
    amcik_pose ps, pd;
    assert_int_equal(amcik_pose_init(&ps, &sk, &err), AMCIK_OK);
    assert_int_equal(amcik_pose_init(&pd, &mx, &err), AMCIK_OK);
    size_t nc = (size_t)mx.n_channels;
    double *prev = calloc(nc, sizeof *prev), *cur = malloc(nc * sizeof *cur);
    double worst_dir = 0, worst_rest = 0, worst_step = 0;
    int checked = 0, rest = 0;
    for (long f = 0; f < m.n_frames; f++) {
        amcik_transfer_frame(&t, amcik_motion_frame(&m, f), f ? prev : NULL, cur);
        amcik_fk(&sk, amcik_motion_frame(&m, f), amcik_motion_angle_scale(&m), &ps);
        amcik_fk(&mx, cur, AMCIK_PI / 180, &pd);
        for (int d = 1; d < mx.n_bones; d++) {
            const amcik_bone *bd = &mx.bones[d];
            int s = of[d];
            if (s < 0) {
                /* No source bone: its rest pose under its parent. */
                worst_rest = fmax(worst_rest, amcik_mat3_angle(pd.G + 9 * d, pd.G + 9 * bd->parent));
                rest += f == 0;
                continue;
            }
            if (rotation_dofs(bd) < 3 || bd->length == 0 || sk.bones[s].length == 0)
                continue;
            double a[3], b[3];
            amcik_mat3_vec(pd.G + 9 * d, bd->unit_dir, a);
            amcik_mat3_vec(ps.G + 9 * s, sk.bones[s].unit_dir, b);
            for (int k = 0; k < 3; k++)
                worst_dir = fmax(worst_dir, fabs(a[k] - b[k]));
            checked += f == 0;
        }
        for (size_t c = 0; f > 0 && c < nc; c++)
            worst_step = fmax(worst_step, fabs(cur[c] - prev[c]));
        memcpy(prev, cur, nc * sizeof *cur);
    }
    printf("CMU to Mixamo: %d matched bones point as their sources (worst %.3g), %d unmatched keep "
           "their rest (worst %.3g rad), largest step %.3g deg\n",
           checked, worst_dir, rest, worst_rest, worst_step);
    assert_int_equal(checked, 25);
    assert_true(worst_dir < 1e-12);
    assert_true(rest > 0 && worst_rest < 1e-12);
    /* Continuous: the largest frame-to-frame step is the clip's, no turn. */
    assert_true(worst_step < 20);
    /* The root's translation is the source's, scaled. */
    const double *last = amcik_motion_frame(&m, m.n_frames - 1);
    assert_true(fabs(cur[0] - 5.5 * last[0]) < 1e-12);
    free(prev);
    free(cur);
    amcik_pose_release(&ps);
    amcik_pose_release(&pd);
    amcik_transfer_release(&t);
    free(map);
    free(of);
    amcik_motion_release(&mm);
    amcik_skeleton_release(&mx);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* Axis frames that agree, rotations not asked for: channels by kind, bit
 * for bit; asked for, the rotation is the same but comes through FK. */
static void test_by_kind(void **state)
{
    (void)state;
    amcik_test_bone s1[] = {{"lfemur", 0, {0, -1, 0}, 7, {0, 0, 20}, NULL, "rx ry rz"}};
    amcik_test_bone s2[] = {{"lfemur", 0, {0.2, -1, 0}, 3, {0, 0, 20}, NULL, "rz rx ry"}};
    amcik_skeleton a, b;
    amcik_error err;
    amcik_test_build(&a, s1, 1, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    amcik_test_build(&b, s2, 1, "rz ty tx tz ry rx", NULL, NULL, NULL, 0);
    int map[2] = {0, 1};
    amcik_transfer t;
    assert_int_equal(amcik_transfer_init(&t, &a, 0, &b, 0, map, 0.5, 0, &err), AMCIK_OK);
    double in[9] = {1.5, 2.25, -3, 10.1, -20.3, 30.7, 0.1, 0.2, 0.3}, out[9];
    amcik_transfer_frame(&t, in, NULL, out);
    assert_true(out[0] == in[5] && out[1] == in[1] * 0.5 && out[2] == in[0] * 0.5);
    assert_true(out[3] == in[2] * 0.5 && out[4] == in[4] && out[5] == in[3]);
    assert_true(out[6] == in[8] && out[7] == in[6] && out[8] == in[7]);
    amcik_transfer_release(&t);
    /* Two source bones onto one target bone are refused. */
    int bad[2] = {1, 1};
    assert_int_equal(amcik_transfer_init(&t, &a, 0, &b, 0, bad, 1, 0, &err), AMCIK_E_ARG);
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_asf_to_its_bvh),
        cmocka_unit_test(test_cmu_to_mixamo),
        cmocka_unit_test(test_by_kind),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
