/*
 * test_anatomy.c - body parts and sides from bone names across the naming
 * conventions (anatomy.h), the default feet and follow effectors,
 * left/right counterparts, and the matching of two skeletons by body part
 * (CMU's against a Mixamo rig and a LAFAN1-style one, chains of other
 * lengths, explicit entries kept).
 */
#include "helpers.h"
#include "amcik/anatomy.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"

#include <stdio.h>
#include <stdlib.h>

#include <string.h>

typedef struct named {
    const char *name;
    amcik_part part;
    amcik_side side;
    int end;
} named;

static void check_names(const named *rows, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        amcik_bone_part bp = amcik_anatomy_classify(rows[i].name);
        if (bp.part != rows[i].part || bp.side != rows[i].side || bp.end != rows[i].end)
            fail_msg("'%s': got %s side %d end %d, want %s side %d end %d", rows[i].name,
                     amcik_part_name(bp.part), bp.side, bp.end, amcik_part_name(rows[i].part),
                     rows[i].side, rows[i].end);
    }
}

#define L AMCIK_SIDE_LEFT
#define R AMCIK_SIDE_RIGHT
#define C AMCIK_SIDE_CENTER

static void test_cmu_names(void **state)
{
    (void)state;
    static const named rows[] = {
        {"lhipjoint", AMCIK_PART_HIP, L, 0},     {"lfemur", AMCIK_PART_THIGH, L, 0},
        {"rtibia", AMCIK_PART_SHIN, R, 0},       {"lfoot", AMCIK_PART_FOOT, L, 0},
        {"rtoes", AMCIK_PART_TOES, R, 0},        {"lowerback", AMCIK_PART_SPINE, C, 0},
        {"upperback", AMCIK_PART_SPINE, C, 0},   {"thorax", AMCIK_PART_CHEST, C, 0},
        {"lowerneck", AMCIK_PART_NECK, C, 0},    {"upperneck", AMCIK_PART_NECK, C, 0},
        {"head", AMCIK_PART_HEAD, C, 0},         {"lclavicle", AMCIK_PART_CLAVICLE, L, 0},
        {"rhumerus", AMCIK_PART_UPPERARM, R, 0}, {"lradius", AMCIK_PART_FOREARM, L, 0},
        {"rwrist", AMCIK_PART_WRIST, R, 0},      {"lhand", AMCIK_PART_HAND, L, 0},
        {"rfingers", AMCIK_PART_FINGERS, R, 0},  {"lthumb", AMCIK_PART_THUMB, L, 0},
        {"root", AMCIK_PART_PELVIS, C, 0},       {"leg", AMCIK_PART_SHIN, C, 0},
        {"lung", AMCIK_PART_NONE, C, 0},         {"rope", AMCIK_PART_NONE, C, 0},
    };
    check_names(rows, sizeof rows / sizeof rows[0]);
}

static void test_bvh_names(void **state)
{
    (void)state;
    static const named rows[] = {
        /* CMU's BVH conversions */
        {"Hips", AMCIK_PART_PELVIS, C, 0},            {"LHipJoint", AMCIK_PART_HIP, L, 0},
        {"LeftUpLeg", AMCIK_PART_THIGH, L, 0},         {"RightLeg", AMCIK_PART_SHIN, R, 0},
        {"LeftToeBase", AMCIK_PART_TOES, L, 0},        {"LowerBack", AMCIK_PART_SPINE, C, 0},
        {"Spine1", AMCIK_PART_SPINE, C, 0},            {"Neck1", AMCIK_PART_NECK, C, 0},
        {"LeftShoulder", AMCIK_PART_CLAVICLE, L, 0},   {"RightArm", AMCIK_PART_UPPERARM, R, 0},
        {"LeftForeArm", AMCIK_PART_FOREARM, L, 0},     {"RightHand", AMCIK_PART_HAND, R, 0},
        {"LeftFingerBase", AMCIK_PART_FINGERS, L, 0},  {"LeftHandIndex1", AMCIK_PART_FINGERS, L, 0},
        {"LThumb", AMCIK_PART_THUMB, L, 0},            {"RThumb", AMCIK_PART_THUMB, R, 0},
        /* Mixamo */
        {"mixamorig:LeftUpLeg", AMCIK_PART_THIGH, L, 0}, {"mixamorig:Spine2", AMCIK_PART_SPINE, C, 0},
        {"mixamorig:HeadTop_End", AMCIK_PART_HEAD, C, 1},
        {"mixamorig:RightHandThumb3", AMCIK_PART_THUMB, R, 0},
        {"mixamorig:LeftToe_End", AMCIK_PART_TOES, L, 1},
        /* LAFAN1, MotionBuilder, Biped, Blender, joint-style */
        {"LeftToe", AMCIK_PART_TOES, L, 0},            {"Bip01_L_Thigh", AMCIK_PART_THIGH, L, 0},
        {"Bip01 R Calf", AMCIK_PART_SHIN, R, 0},       {"Bip01_Pelvis", AMCIK_PART_PELVIS, C, 0},
        {"Bip01_L_Toe0", AMCIK_PART_TOES, L, 0},       {"Bip01_R_UpperArm", AMCIK_PART_UPPERARM, R, 0},
        {"thigh.L", AMCIK_PART_THIGH, L, 0},           {"forearm_r", AMCIK_PART_FOREARM, R, 0},
        {"LeftHip", AMCIK_PART_THIGH, L, 0},           {"RightKnee", AMCIK_PART_SHIN, R, 0},
        {"LeftAnkle", AMCIK_PART_FOOT, L, 0},          {"RightElbow", AMCIK_PART_FOREARM, R, 0},
        {"LeftWrist", AMCIK_PART_WRIST, L, 0},         {"Chest", AMCIK_PART_CHEST, C, 0},
        {"L_Clavicle", AMCIK_PART_CLAVICLE, L, 0},     {"UpperChest", AMCIK_PART_CHEST, C, 0},
        {"End Site", AMCIK_PART_NONE, C, 1},
    };
    check_names(rows, sizeof rows / sizeof rows[0]);
}

static void test_skeleton(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("../../motions/sample.asf"), NULL, NULL, &err), AMCIK_OK);
    amcik_bone_part *parts = calloc((size_t)sk.n_bones, sizeof *parts);
    amcik_anatomy_parts(&sk, parts);
    assert_int_equal(parts[0].part, AMCIK_PART_PELVIS);
    int lt = amcik_skeleton_find_bone(&sk, "ltoes"), rt = amcik_skeleton_find_bone(&sk, "rtoes");
    int feet[4];
    assert_int_equal(amcik_anatomy_feet(&sk, feet, 4), 2);
    assert_int_equal(feet[0], lt);
    assert_int_equal(feet[1], rt);
    assert_int_equal(amcik_anatomy_find(&sk, parts, AMCIK_PART_SPINE, AMCIK_SIDE_CENTER),
                     amcik_skeleton_find_bone(&sk, "lowerback"));
    assert_int_equal(amcik_anatomy_find(&sk, parts, AMCIK_PART_CLAVICLE, AMCIK_SIDE_RIGHT),
                     amcik_skeleton_find_bone(&sk, "rclavicle"));
    /* Every sided bone of the sample has its mirror, and the mirror's mirror is itself. */
    for (int b = 0; b < sk.n_bones; b++) {
        int c = amcik_anatomy_counterpart(&sk, parts, b);
        assert_true(c >= 0);
        assert_int_equal(amcik_anatomy_counterpart(&sk, parts, c), b);
        if (parts[b].side != AMCIK_SIDE_CENTER)
            assert_int_not_equal(c, b);
    }
    assert_int_equal(amcik_anatomy_counterpart(&sk, parts, lt), rt);
    free(parts);
    amcik_skeleton_release(&sk);
}

static void test_counterpart_spellings(void **state)
{
    (void)state;
    static const char *const pairs[][2] = {
        {"LeftUpLeg", "RightUpLeg"}, {"mixamorig:LeftHand", "mixamorig:RightHand"},
        {"thigh.L", "thigh.R"},      {"Bip01_L_Calf", "Bip01_R_Calf"},
        {"LThumb", "RThumb"},        {"forearm_l", "forearm_r"},
        {"LEFTFOOT", "RIGHTFOOT"},   {"lhumerus", "rhumerus"},
    };
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        amcik_skeleton sk;
        amcik_skeleton_init(&sk);
        amcik_bone bones[3];
        memset(bones, 0, sizeof bones);
        snprintf(bones[0].name, sizeof bones[0].name, "root");
        snprintf(bones[1].name, sizeof bones[1].name, "%s", pairs[i][0]);
        snprintf(bones[2].name, sizeof bones[2].name, "%s", pairs[i][1]);
        sk.n_bones = 3;
        sk.bones = bones;
        amcik_bone_part parts[3];
        amcik_anatomy_parts(&sk, parts);
        if (amcik_anatomy_counterpart(&sk, parts, 1) != 2 || amcik_anatomy_counterpart(&sk, parts, 2) != 1)
            fail_msg("'%s' and '%s' are not each other's counterpart", pairs[i][0], pairs[i][1]);
    }
}

/* The default stiffness, by name, across conventions (the values of
 * anatomy.h): distal and small joints stiff, the large proximal ones free. */
static void test_stiffness(void **state)
{
    (void)state;
    static const struct { const char *name; double st; } rows[] = {
        {"root", 0},            {"lhipjoint", 0},        {"lfemur", 0},          {"ltibia", 0},
        {"lfoot", 0.3},         {"ltoes", 0.8},          {"lowerback", 0.3},     {"upperback", 0.3},
        {"thorax", 0.3},        {"lowerneck", 0.6},      {"upperneck", 0.6},     {"head", 0.6},
        {"lclavicle", 0.3},     {"lhumerus", 0},         {"lradius", 0},         {"rwrist", 0.7},
        {"rhand", 0.7},         {"rfingers", 0.9},       {"rthumb", 0.9},        {"Hips", 0},
        {"Spine1", 0.3},        {"Neck", 0.6},           {"mixamorig:Head", 0.6},
        {"LeftShoulder", 0.3},  {"LeftArm", 0},          {"LeftForeArm", 0},     {"LeftHand", 0.7},
        {"LeftHandIndex1", 0.9}, {"RightHandThumb2", 0.9}, {"LeftUpLeg", 0},      {"LeftLeg", 0},
        {"LeftFoot", 0.3},      {"LeftToeBase", 0.8},    {"RightToe_End", 0.8},  {"LEFTANKLE", 0.3},
        {"Torso", 0.3},         {"rope", 0},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        if (amcik_anatomy_stiffness(rows[i].name) != rows[i].st)
            fail_msg("'%s': stiffness %g, want %g", rows[i].name, amcik_anatomy_stiffness(rows[i].name),
                     rows[i].st);
    assert_true(amcik_part_stiffness(AMCIK_PART_NONE) == 0);
    assert_true(amcik_part_stiffness((amcik_part)99) == 0);
}

static void load_bvh(amcik_skeleton *sk, const char *name)
{
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_bvh_load(sk, &m, amcik_test_data(name), NULL, NULL, &err), AMCIK_OK);
    amcik_motion_release(&m);
}

/* Every pair (source name, target name or NULL for none) holds in map, and
 * no target bone is taken twice. */
static void check_map(const amcik_skeleton *a, const amcik_skeleton *b, const int *map,
                      const char *const (*pairs)[2], size_t n)
{
    for (size_t i = 0; i < n; i++) {
        int s = amcik_skeleton_find_bone(a, pairs[i][0]);
        assert_true(s >= 0);
        int want = pairs[i][1] ? amcik_skeleton_find_bone(b, pairs[i][1]) : -1;
        if (map[s] != want)
            fail_msg("'%s' goes to '%s', want '%s'", pairs[i][0],
                     map[s] >= 0 ? b->bones[map[s]].name : "(none)",
                     pairs[i][1] ? pairs[i][1] : "(none)");
    }
    for (int x = 0; x < a->n_bones; x++)
        for (int y = x + 1; y < a->n_bones; y++)
            if (map[x] >= 0 && map[x] == map[y])
                fail_msg("'%s' and '%s' both go to '%s'", a->bones[x].name, a->bones[y].name,
                         b->bones[map[x]].name);
}

static void test_follow_defaults(void **state)
{
    (void)state;
    amcik_skeleton sk, mx;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("../../motions/sample.asf"), NULL, NULL, &err), AMCIK_OK);
    load_bvh(&mx, "bvh/mixamo.bvh");
    int f[4];
    static const char *const cmu[] = {"lfoot", "rfoot", "lhand", "rhand"};
    static const char *const mix[] = {"mixamorig:LeftFoot", "mixamorig:RightFoot",
                                      "mixamorig:LeftHand", "mixamorig:RightHand"};
    assert_int_equal(amcik_anatomy_follow(&sk, f, 4), 4);
    for (int i = 0; i < 4; i++)
        assert_string_equal(sk.bones[f[i]].name, cmu[i]);
    assert_int_equal(amcik_anatomy_follow(&mx, f, 4), 4);
    for (int i = 0; i < 4; i++)
        assert_string_equal(mx.bones[f[i]].name, mix[i]);
    /* The toes, not the Toe_End markers. */
    assert_int_equal(amcik_anatomy_feet(&mx, f, 2), 2);
    assert_string_equal(mx.bones[f[0]].name, "mixamorig:LeftToeBase");
    assert_string_equal(mx.bones[f[1]].name, "mixamorig:RightToeBase");
    amcik_skeleton_release(&mx);
    amcik_skeleton_release(&sk);
}

static void test_match_cmu_mixamo(void **state)
{
    (void)state;
    amcik_skeleton cmu, mx;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&cmu, amcik_test_data("../../motions/sample.asf"), NULL, NULL, &err), AMCIK_OK);
    load_bvh(&mx, "bvh/mixamo.bvh");
    int *map = malloc((size_t)cmu.n_bones * sizeof *map);
    for (int b = 0; b < cmu.n_bones; b++)
        map[b] = -1;
    assert_int_equal(amcik_anatomy_match(&cmu, &mx, map, &err), AMCIK_OK);
    static const char *const pairs[][2] = {
        {"root", "mixamorig:Hips"},
        {"lhipjoint", NULL},                         {"rhipjoint", NULL},
        {"lfemur", "mixamorig:LeftUpLeg"},           {"rtibia", "mixamorig:RightLeg"},
        {"lfoot", "mixamorig:LeftFoot"},             {"rtoes", "mixamorig:RightToeBase"},
        /* the torso: three against three, CMU's chest Mixamo's last spine bone */
        {"lowerback", "mixamorig:Spine"},            {"upperback", "mixamorig:Spine1"},
        {"thorax", "mixamorig:Spine2"},
        /* the neck: two against one, the first takes it */
        {"lowerneck", "mixamorig:Neck"},             {"upperneck", NULL},
        {"head", "mixamorig:Head"},
        {"lclavicle", "mixamorig:LeftShoulder"},     {"rhumerus", "mixamorig:RightArm"},
        {"lradius", "mixamorig:LeftForeArm"},        {"lwrist", NULL},
        {"rhand", "mixamorig:RightHand"},            {"lfingers", "mixamorig:LeftHandIndex1"},
        {"rthumb", "mixamorig:RightHandThumb1"},
    };
    check_map(&cmu, &mx, map, pairs, sizeof pairs / sizeof pairs[0]);
    free(map);
    /* And back: the chains the other way, end markers left alone. */
    map = malloc((size_t)mx.n_bones * sizeof *map);
    for (int b = 0; b < mx.n_bones; b++)
        map[b] = -1;
    assert_int_equal(amcik_anatomy_match(&mx, &cmu, map, &err), AMCIK_OK);
    static const char *const back[][2] = {
        {"mixamorig:Hips", "root"},                  {"mixamorig:Spine2", "thorax"},
        {"mixamorig:Neck", "lowerneck"},             {"mixamorig:HeadTop_End", NULL},
        {"mixamorig:LeftToe_End", NULL},             {"mixamorig:LeftHandThumb1", "lthumb"},
        {"mixamorig:LeftHandThumb2", NULL},          {"mixamorig:RightHandIndex1", "rfingers"},
        {"mixamorig:RightHandIndex3", NULL},         {"mixamorig:LeftHand", "lhand"},
    };
    check_map(&mx, &cmu, map, back, sizeof back / sizeof back[0]);
    free(map);
    amcik_skeleton_release(&mx);
    amcik_skeleton_release(&cmu);
}

static void test_match_lafan_mixamo(void **state)
{
    (void)state;
    amcik_skeleton lf, mx;
    amcik_error err;
    load_bvh(&lf, "bvh/lafan.bvh");
    load_bvh(&mx, "bvh/mixamo.bvh");
    int map[64];
    for (int b = 0; b < lf.n_bones; b++)
        map[b] = -1;
    assert_int_equal(amcik_anatomy_match(&lf, &mx, map, &err), AMCIK_OK);
    static const char *const pairs[][2] = {
        {"Hips", "mixamorig:Hips"},         {"LeftToe", "mixamorig:LeftToeBase"},
        {"Spine", "mixamorig:Spine"},       {"Spine2", "mixamorig:Spine2"},
        {"RightShoulder", "mixamorig:RightShoulder"}, {"LeftHand", "mixamorig:LeftHand"},
    };
    check_map(&lf, &mx, map, pairs, sizeof pairs / sizeof pairs[0]);
    amcik_skeleton_release(&mx);
    amcik_skeleton_release(&lf);
}

/* Chains of other lengths: the shorter spread over the longer, first to
 * first and last to last; a chain of one takes the first; entries given
 * beforehand are kept and their targets not taken again. */
static void test_match_chains(void **state)
{
    (void)state;
    /* spine chains of 2 and 4 bones, and a neck of 1 against one of 3 */
    amcik_test_bone two[] = {{"lowerback", 0, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                             {"thorax", 1, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                             {"neck", 2, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                             {"head", 3, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"}};
    amcik_test_bone four[] = {{"Spine", 0, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Spine1", 1, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Spine2", 2, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Chest", 3, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Neck", 4, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Neck1", 5, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Neck2", 6, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"},
                              {"Head", 7, {0, 1, 0}, 1, {0, 0, 0}, NULL, "rx ry rz"}};
    amcik_skeleton a, b;
    amcik_error err;
    amcik_test_build(&a, two, 4, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    amcik_test_build(&b, four, 8, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    int map[16] = {-1, -1, -1, -1, -1};
    assert_int_equal(amcik_anatomy_match(&a, &b, map, &err), AMCIK_OK);
    static const char *const pairs[][2] = {{"root", "root"},   {"lowerback", "Spine"},
                                           {"thorax", "Chest"}, {"neck", "Neck"},
                                           {"head", "Head"}};
    check_map(&a, &b, map, pairs, 5);
    /* Four against two: 0 -> 0, 3 -> 1, the middle ones none. */
    int back[16];
    for (int i = 0; i < 9; i++)
        back[i] = -1;
    assert_int_equal(amcik_anatomy_match(&b, &a, back, &err), AMCIK_OK);
    static const char *const bp[][2] = {{"Spine", "lowerback"}, {"Spine1", NULL},
                                        {"Spine2", NULL},       {"Chest", "thorax"},
                                        {"Neck", "neck"},       {"Neck1", NULL}};
    check_map(&b, &a, back, bp, 6);
    /* An entry given beforehand stands, and its target is not taken twice. */
    for (int i = 0; i < 5; i++)
        map[i] = -1;
    map[3] = amcik_skeleton_find_bone(&b, "Neck2");
    assert_int_equal(amcik_anatomy_match(&a, &b, map, &err), AMCIK_OK);
    static const char *const kept[][2] = {{"neck", "Neck2"}, {"head", "Head"},
                                          {"lowerback", "Spine"}, {"thorax", "Chest"}};
    check_map(&a, &b, map, kept, 4);
    for (int i = 0; i < 5; i++)
        assert_int_not_equal(map[i], amcik_skeleton_find_bone(&b, "Neck"));
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cmu_names),
        cmocka_unit_test(test_bvh_names),
        cmocka_unit_test(test_skeleton),
        cmocka_unit_test(test_counterpart_spellings),
        cmocka_unit_test(test_stiffness),
        cmocka_unit_test(test_follow_defaults),
        cmocka_unit_test(test_match_cmu_mixamo),
        cmocka_unit_test(test_match_lafan_mixamo),
        cmocka_unit_test(test_match_chains),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
