/*
 * anatomy.h - what a bone is, from its name, and how stiff it is by
 * default: the anatomical defaults of the solver's per-bone stiffness
 * (solver: stiffness in amcik-script(5)).
 *
 * Natural joint use: a hand that lifts is moved from the shoulder and the
 * elbow first, the wrist and the fingers last; a foot that plants bends the
 * hip and the knee before the toes.  The weighted least-norm step of ik.c
 * gives each channel a share of a correction in proportion to its weight,
 * 1 - stiffness (Blender's IK stiffness; the per-DOF weights of
 * HumanIK-style solvers), so the defaults make the distal and the small
 * joints stiffer than the large proximal ones.
 *
 * Names are matched case-insensitively by the words they contain, in this
 * order (the first match decides), which covers CMU's and HDM05's ASF
 * skeletons (lhumerus, rwrist, ltoes, lowerneck, ...) and BVH skeletons
 * named the Mixamo way (LeftArm, LeftHand, LeftHandIndex1, LeftToeBase,
 * Spine1, Neck, mixamorig:Head):
 *   finger, thumb, index, middle, ring, pinky   fingers    0.9
 *   toe                                         toes       0.8
 *   wrist                                       wrist      0.7
 *   hand                                        hand       0.7
 *   neck                                        neck       0.6
 *   head                                        head       0.6
 *   clavicle, shoulder, collar                  clavicle   0.3
 *   spine, back, thorax, chest, abdomen, torso  spine      0.3
 *   foot, ankle                                 foot       0.3
 *   anything else (humerus, radius, femur, tibia, LeftArm, LeftForeArm,
 *   LeftUpLeg, LeftLeg, the root, ...)           free       0
 */
#ifndef AMCIK_ANATOMY_H
#define AMCIK_ANATOMY_H

typedef enum amcik_bone_role {
    AMCIK_ROLE_FREE, AMCIK_ROLE_FINGERS, AMCIK_ROLE_TOES, AMCIK_ROLE_WRIST, AMCIK_ROLE_HAND,
    AMCIK_ROLE_NECK, AMCIK_ROLE_HEAD, AMCIK_ROLE_CLAVICLE, AMCIK_ROLE_SPINE, AMCIK_ROLE_FOOT
} amcik_bone_role;

/* The role of a bone of this name (the table above). */
amcik_bone_role amcik_bone_role_of(const char *name);

/* "fingers", "toes", ..., "free". */
const char *amcik_bone_role_name(amcik_bone_role role);

/* The default stiffness of a role, in [0, 1). */
double amcik_role_stiffness(amcik_bone_role role);

#endif
