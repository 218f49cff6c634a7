/*
 * anatomy.h - what a bone is, from its name: the body part it moves and its
 * side, across the naming conventions of motion-capture skeletons.
 *
 * Defaults that depend on the body (the feet whose contacts are found, the
 * effectors a retarget follows, the chains `leg`, `arm` and `spine`, the
 * joints that are stiff, the left/right pairs of a mirror, the names of one
 * convention matched to another's) all come from here, so every command
 * reads a skeleton the same way whatever its convention.
 *
 * Natural joint use (solver: stiffness in amcik-script(5)): a hand that
 * lifts is moved from the shoulder and the elbow first, the wrist and the
 * fingers last; a foot that plants bends the hip and the knee before the
 * toes.  ik.c's weighted least-norm step gives each channel a share of a
 * correction in proportion to its weight, 1 - stiffness (Blender's IK
 * stiffness; the per-DOF weights of HumanIK-style solvers), and the default
 * stiffness of a part makes the distal and small joints stiffer than the
 * large proximal ones:
 *   fingers, thumb 0.9; toes 0.8; wrist, hand 0.7; neck, head 0.6;
 *   clavicle, spine, chest, foot 0.3; every other part (pelvis, hip, thigh,
 *   shin, upper arm, forearm) and unknown names 0.
 *
 * The parts and their spellings:
 *
 *   part      CMU / HDM05 (ASF)   BVH: CMU conversions, Mixamo, LAFAN1,
 *                                 MotionBuilder, 3ds Max Biped, Blender
 *   pelvis    root                Hips, Pelvis
 *   hip       lhipjoint           LHipJoint              (a fixed offset)
 *   thigh     lfemur              LeftUpLeg, LeftThigh, L_Thigh, thigh.L, LeftHip
 *   shin      ltibia              LeftLeg, LeftShin, LeftCalf, LeftKnee
 *   foot      lfoot               LeftFoot, LeftAnkle
 *   toes      ltoes               LeftToeBase, LeftToe, Toe0
 *   spine     lowerback, upperback  LowerBack, Spine, Spine1, Spine2
 *   chest     thorax              Chest, UpperChest
 *   neck      lowerneck, upperneck  Neck, Neck1
 *   head      head                Head
 *   clavicle  lclavicle           LeftShoulder, LeftCollar, L_Clavicle
 *   upperarm  lhumerus            LeftArm, LeftUpperArm
 *   forearm   lradius             LeftForeArm, LeftLowerArm, LeftElbow
 *   wrist     lwrist              LeftWrist
 *   hand      lhand               LeftHand
 *   fingers   lfingers            LeftFingerBase, LeftHandIndex1, Finger0..
 *   thumb     lthumb              LThumb, LeftHandThumb1
 *
 * A name is read as: an optional namespace ("mixamorig:") and Biped prefix
 * ("Bip01") dropped; the rest split into words at '_', ' ', '.', '-' and
 * lower-to-upper case changes; a side word (left/l, right/r) anywhere, or a
 * single l/r glued in front of a known part (CMU's lfemur, but not
 * lowerback); trailing digits are a chain index (Spine1); the other words,
 * joined, name the part.  Joint-style names (LeftHip, LeftKnee, LeftElbow)
 * name the bone their joint rotates.  Mixamo's LeftShoulder is the clavicle
 * and its LeftArm the upper arm, as in MotionBuilder/HumanIK.
 */
#ifndef AMCIK_ANATOMY_H
#define AMCIK_ANATOMY_H

#include "amcik/skeleton.h"

typedef enum amcik_part {
    AMCIK_PART_NONE = 0,   /* not a body part amcik knows */
    AMCIK_PART_PELVIS, AMCIK_PART_HIP, AMCIK_PART_THIGH, AMCIK_PART_SHIN, AMCIK_PART_FOOT,
    AMCIK_PART_TOES, AMCIK_PART_SPINE, AMCIK_PART_CHEST, AMCIK_PART_NECK, AMCIK_PART_HEAD,
    AMCIK_PART_CLAVICLE, AMCIK_PART_UPPERARM, AMCIK_PART_FOREARM, AMCIK_PART_WRIST,
    AMCIK_PART_HAND, AMCIK_PART_FINGERS, AMCIK_PART_THUMB,
    AMCIK_PART_COUNT
} amcik_part;

typedef enum amcik_side { AMCIK_SIDE_CENTER = 0, AMCIK_SIDE_LEFT, AMCIK_SIDE_RIGHT } amcik_side;

typedef struct amcik_bone_part {
    amcik_part part;
    amcik_side side;
    int end;          /* an end marker (Mixamo's HeadTop_End, LeftToe_End) */
} amcik_bone_part;

/* "thigh", "upperarm", ...; "none" for AMCIK_PART_NONE. */
const char *amcik_part_name(amcik_part p);

/* The part and side of a bone called name (see above); part NONE when the
 * name says nothing known. */
amcik_bone_part amcik_anatomy_classify(const char *name);

/* The part of every bone of sk into parts (n_bones entries).  The root is
 * the pelvis whatever its name; a part the names leave unknown stays NONE. */
void amcik_anatomy_parts(const amcik_skeleton *sk, amcik_bone_part *parts);

/* The bone of part p on side s nearest the root (the first of a chain of
 * several, e.g. CMU's lowerback among the spine bones), or -1.  parts from
 * amcik_anatomy_parts(). */
int amcik_anatomy_find(const amcik_skeleton *sk, const amcik_bone_part *parts, amcik_part p,
                       amcik_side s);

/* The bone on the other side that mirrors bone b: the bone named as b with
 * its side word swapped in its own case (lfemur <-> rfemur, LeftArm <->
 * RightArm, thigh.L <-> thigh.R, "Bip01 L Calf" <-> "Bip01 R Calf").  b
 * itself for a bone on the centre line; -1 when a sided bone has none. */
int amcik_anatomy_counterpart(const amcik_skeleton *sk, const amcik_bone_part *parts, int b);

/* The default stiffness of a part, in [0, 1) (the table above). */
double amcik_part_stiffness(amcik_part p);

/* The default stiffness of a bone of this name: its part's. */
double amcik_anatomy_stiffness(const char *name);

/* The contact points of the feet by default: the toes of each side (left
 * first), else the feet.  Writes up to max bone indices into feet and
 * returns how many. */
int amcik_anatomy_feet(const amcik_skeleton *sk, int *feet, int max);

/* The effectors a retarget follows by default: the feet, then the hands,
 * left before right (lfoot rfoot lhand rhand on CMU's), each the bone of
 * its part and side nearest the root; those the skeleton has.  Writes up
 * to max bone indices into bones and returns how many. */
int amcik_anatomy_follow(const amcik_skeleton *sk, int *bones, int max);

/* Matches the bones of src to those of dst by body part and side, for a
 * retarget between naming conventions (retarget: map: auto): map holds
 * src->n_bones entries, on entry the target bone of every source bone
 * already matched (an explicit map) and -1 for the others; on return the
 * root goes to the root, and the bones of each part and side are matched
 * chain against chain (anatomy.c: the shorter chain spread over the
 * longer, first to first and last to last; spine and chest one chain),
 * a bone of no known part to the target bone of its name; a bone with no
 * counterpart stays -1, and no target bone is taken twice.  End markers
 * (HeadTop_End) are left out.  Both skeletons must be finished (topo).
 * Fails only with AMCIK_E_NOMEM. */
int amcik_anatomy_match(const amcik_skeleton *src, const amcik_skeleton *dst, int *map,
                        amcik_error *err);

#endif
