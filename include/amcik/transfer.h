/*
 * transfer.h - a pose of one skeleton given to another, bone by bone: the
 * naive copy of a retarget (retarget.h), before IK meets the targets.
 *
 * Two rules, chosen per pair of matched bones:
 *  - Channels by kind: the target bone's channel of each kind (rx, ry, tx,
 *    ...) takes the source bone's channel of that kind, whatever its place
 *    in the dof list, angles converted between units, root translations
 *    times the root scale, 0 for a kind the source lacks.  This is the
 *    copy between skeletons of one convention, whose bones share their
 *    axis frames (the CMU subjects), and it is what a pair gets when its
 *    axis frames C are the same and rotations are not asked for.
 *  - World rotations: the target bone is turned so that it points where
 *    its source bone points, G'_t = G_s * A_t, G the rest-to-pose world
 *    rotation of conventions.md (G_b = G_p * C_b * M_b * C_b^-1) and A_t
 *    the shortest rotation taking t's rest-pose direction to s's (the
 *    identity for the root and for bones of no length); then t's own
 *    rotation M_t = C_t^-1 * G'_p^-1 * G'_t * C_t, G'_p its parent's as the
 *    transfer posed it, is written into t's rotation channels nearest the
 *    previous frame's (amcik_fk_channel_angles: continuous angles, and the
 *    nearest rotation the channels reach where they are fewer than three).
 *    A target bone with no source bone keeps its rest pose under its
 *    parent (rotation channels 0), so it moves with the parent as one
 *    piece; a source bone with no target bone reaches the target through
 *    its descendants' world rotations.  Translation channels copy by kind.
 *    This is right across conventions, axis frames, rotation orders and
 *    rest poses (an A-pose rig from a T-pose clip), and it is what every
 *    pair gets when rotations are asked for (a BVH rig, a match by body
 *    part), and any pair whose axis frames differ.
 *
 * Use: amcik_transfer_init() once, amcik_transfer_frame() per frame, in
 * frame order (each frame's angles continue the previous frame's);
 * nothing is allocated per frame.  An amcik_transfer borrows the two
 * skeletons.
 */
#ifndef AMCIK_TRANSFER_H
#define AMCIK_TRANSFER_H

#include "amcik/fk.h"
#include "amcik/skeleton.h"

typedef struct amcik_transfer {
    const amcik_skeleton *src, *dst;   /* borrowed */
    int *of;                  /* dst->n_bones: the source bone of each target bone, -1 none */
    unsigned char *by_kind;   /* dst->n_bones: the bone's channels copy by kind */
    int *from;                /* dst->n_channels: the source channel a channel copies, -1 none */
    double *mult;             /* dst->n_channels: its factor (angle units, root scale) */
    double *align;            /* dst->n_bones * 9: A_t */
    double *G;                /* dst->n_bones * 9: the target's world rotations, per frame */
    double src_angle, dst_angle;   /* angle scales of the two motions (to radians) */
    int any_rotation;         /* some pair uses world rotations (the source is posed) */
    amcik_pose pose;          /* the source's, per frame */
} amcik_transfer;

/* Prepares the transfer from src (motions in radians when src_angle_rad)
 * to dst (likewise): map gives the target bone of every source bone (-1
 * for none; no target bone twice), root_scale multiplies the root's
 * translation channels, rotations asks for world rotations on every pair
 * (else only on pairs whose axis frames differ).  t is initialised by the
 * call and released on failure (AMCIK_E_NOMEM, AMCIK_E_ARG for a map that
 * sends two bones to one). */
int amcik_transfer_init(amcik_transfer *t, const amcik_skeleton *src, int src_angle_rad,
                        const amcik_skeleton *dst, int dst_angle_rad, const int *map,
                        double root_scale, int rotations, amcik_error *err);

/* The target's channels for the source frame src_chan into dst_chan
 * (dst->n_channels values), prev the target's previous frame (NULL for
 * the first: angles nearest 0). */
void amcik_transfer_frame(amcik_transfer *t, const double *src_chan, const double *prev,
                          double *dst_chan);

void amcik_transfer_release(amcik_transfer *t);   /* accepts NULL; idempotent */

#endif
