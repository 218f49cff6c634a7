/*
 * test_anatomy.c - bone roles from names (anatomy.h): CMU's and HDM05's
 * ASF names, Mixamo-like BVH names with and without their prefix, the
 * order that decides (fingers before hand, toes before foot), and the
 * default stiffness of each role.
 */
#include "helpers.h"
#include "amcik/anatomy.h"

#include <string.h>

static void test_roles(void **state)
{
    (void)state;
    static const struct { const char *name; amcik_bone_role role; } rows[] = {
        {"root", AMCIK_ROLE_FREE},         {"lhipjoint", AMCIK_ROLE_FREE},
        {"lfemur", AMCIK_ROLE_FREE},       {"ltibia", AMCIK_ROLE_FREE},
        {"lfoot", AMCIK_ROLE_FOOT},        {"ltoes", AMCIK_ROLE_TOES},
        {"lowerback", AMCIK_ROLE_SPINE},   {"upperback", AMCIK_ROLE_SPINE},
        {"thorax", AMCIK_ROLE_SPINE},      {"lowerneck", AMCIK_ROLE_NECK},
        {"upperneck", AMCIK_ROLE_NECK},    {"head", AMCIK_ROLE_HEAD},
        {"lclavicle", AMCIK_ROLE_CLAVICLE}, {"lhumerus", AMCIK_ROLE_FREE},
        {"lradius", AMCIK_ROLE_FREE},      {"rwrist", AMCIK_ROLE_WRIST},
        {"rhand", AMCIK_ROLE_HAND},        {"rfingers", AMCIK_ROLE_FINGERS},
        {"rthumb", AMCIK_ROLE_FINGERS},
        {"Hips", AMCIK_ROLE_FREE},         {"Spine1", AMCIK_ROLE_SPINE},
        {"Neck", AMCIK_ROLE_NECK},         {"mixamorig:Head", AMCIK_ROLE_HEAD},
        {"LeftShoulder", AMCIK_ROLE_CLAVICLE}, {"LeftArm", AMCIK_ROLE_FREE},
        {"LeftForeArm", AMCIK_ROLE_FREE},  {"LeftHand", AMCIK_ROLE_HAND},
        {"LeftHandIndex1", AMCIK_ROLE_FINGERS}, {"RightHandThumb2", AMCIK_ROLE_FINGERS},
        {"LeftUpLeg", AMCIK_ROLE_FREE},    {"LeftLeg", AMCIK_ROLE_FREE},
        {"LeftFoot", AMCIK_ROLE_FOOT},     {"LeftToeBase", AMCIK_ROLE_TOES},
        {"RightToe_End", AMCIK_ROLE_TOES}, {"LEFTANKLE", AMCIK_ROLE_FOOT},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        amcik_bone_role r = amcik_bone_role_of(rows[i].name);
        if (r != rows[i].role)
            print_error("%s: %s, expected %s\n", rows[i].name, amcik_bone_role_name(r),
                        amcik_bone_role_name(rows[i].role));
        assert_int_equal(r, rows[i].role);
    }
}

static void test_stiffness(void **state)
{
    (void)state;
    assert_near(amcik_role_stiffness(AMCIK_ROLE_FREE), 0, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_FINGERS), 0.9, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_TOES), 0.8, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_WRIST), 0.7, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_HAND), 0.7, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_NECK), 0.6, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_HEAD), 0.6, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_CLAVICLE), 0.3, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_SPINE), 0.3, 0);
    assert_near(amcik_role_stiffness(AMCIK_ROLE_FOOT), 0.3, 0);
    assert_string_equal(amcik_bone_role_name(AMCIK_ROLE_CLAVICLE), "clavicle");
    /* A name longer than the matcher's buffer is matched on its start. */
    char longname[300];
    memset(longname, 'x', sizeof longname);
    memcpy(longname, "wrist", 5);
    longname[sizeof longname - 1] = '\0';
    assert_int_equal(amcik_bone_role_of(longname), AMCIK_ROLE_WRIST);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roles),
        cmocka_unit_test(test_stiffness),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
