/*
 * fk.h - forward kinematics of one frame.
 *
 * Follows ../shared/mocap/conventions.md exactly:
 *   root:  G_root = C_root * M_root * C_root^-1, end = translation + position
 *   bone:  G_b = G_p * C_b * M_b * C_b^-1
 *          start = end of p,  end = start + G_b * (length_b * unit(direction_b))
 * computed in the equivalent local-frame form F_b = G_b * C_b =
 * F_p * (C_p^-1 * C_b) * M_b, end = start + F_b * (C_b^-1 * unit(dir) * length).
 *
 * Translation channels of a bone other than the root (rare; no CMU file has
 * them) displace the bone's end by F_b * (tx, ty, tz) in its own posed frame,
 * and an `l` channel adds to its length:
 *   end = start + F_b * (t + C_b^-1 * unit(direction_b) * (length_b + l)).
 *
 * A bone with a start offset (skeleton.h: BVH joints, never ASF bones)
 * starts at end_p + G_p * (offset + t), t its start translations (BVH
 * position channels) if it has them, instead of at end_p.
 *
 * The pose arrays belong to the caller; amcik_fk() allocates nothing.
 */
#ifndef AMCIK_FK_H
#define AMCIK_FK_H

#include "amcik/skeleton.h"

typedef struct amcik_pose {
    int n_bones;
    double *F;       /* n_bones * 9: local frames F_b = G_b * C_b, row-major */
    double *G;       /* n_bones * 9: global rotations G_b, row-major; may be set to NULL
                        after init to skip computing them (amcik_pose_release frees the block
                        through F) */
    double *start;   /* n_bones * 3 */
    double *end;     /* n_bones * 3; the root's end is the root position */
} amcik_pose;

int amcik_pose_init(amcik_pose *pose, const amcik_skeleton *sk, amcik_error *err);
void amcik_pose_release(amcik_pose *pose);

/* Poses every bone for the channel vector chan (sk->n_channels values in the
 * file's angle unit; angle_scale turns them into radians). */
void amcik_fk(const amcik_skeleton *sk, const double *chan, double angle_scale,
              amcik_pose *pose);

/* Poses bone b alone, its parent already posed in pose.  When axes is not
 * NULL, axes[k] receives the world axis of the bone's dof k: for a rotation
 * channel the axis rotated by every channel applied after it, for a root
 * translation channel its world axis, for a start translation the parent's
 * rest-pose world axis, zero for the others (IK uses these for its Jacobian
 * columns). */
void amcik_fk_bone(const amcik_skeleton *sk, int b, const double *chan, double angle_scale,
                   amcik_pose *pose, double (*axes)[3]);

/* amcik_fk_bone() without G_b: F_b, start, end (and axes) only, for the
 * bones whose global rotation the caller never reads (the plan and the IK
 * read it only at effector bones; it costs a 3x3 product a bone).  G_b is
 * left as it was; amcik_fk_bone_global() computes it later from F_b, to
 * the bits amcik_fk_bone() gives it. */
void amcik_fk_bone_local(const amcik_skeleton *sk, int b, const double *chan, double angle_scale,
                         amcik_pose *pose, double (*axes)[3]);
void amcik_fk_bone_global(const amcik_skeleton *sk, int b, amcik_pose *pose);

/* The rotation M of bone b built from its channels (radians after scaling),
 * row-major; translation and length channels are ignored. */
void amcik_fk_channel_rotation(const amcik_bone *bone, const double *chan,
                               double angle_scale, double M[9]);

/* The same from the bone's own n_dof values v (a frame's values from
 * bone->chan_offset on), as amcik_fk_channel_angles() takes them. */
void amcik_fk_bone_rotation(const amcik_bone *bone, const double *v, double angle_scale,
                            double M[9]);

/* The inverse: bone's rotation channel values for the rotation M (in C-frame
 * terms, as amcik_fk_channel_rotation builds it), written into v (the
 * bone's n_dof values, in the file's unit: radians / angle_scale); the
 * bone's other channels in v are left alone.  prev (n_dof values, may alias
 * v) picks the solution: with three rotation channels the Euler angles
 * nearest prev's (amcik_rot_decompose); with one or two, the angles of the
 * rotation the channels reach that is nearest M (the largest trace of
 * M^T * R, found by exact alternating maximisation from the Euler angles
 * nearest prev's), each shifted by whole turns to lie nearest prev's.  How
 * far M is from what the channels reach is amcik_mat3_angle(M, rotation of
 * v). */
void amcik_fk_channel_angles(const amcik_bone *bone, const double M[9], double angle_scale,
                             const double *prev, double *v);

#endif
