/*
 * concat.h - joining two clips of one skeleton end to start.
 *
 * The second clip B is moved as a whole so that it starts where the first
 * clip A ends: turned about the vertical axis and slid along the floor,
 * never lifted, so that B's first frame has the floor position and the
 * heading of A's frame na - N (its last frame when N = 0), N the frames
 * blended.  Heading is the twist of the root's world rotation
 * C_root M_root C_root^-1 about the vertical (the swing-twist split of its
 * quaternion), so it is defined in every pose but a half turn about a level
 * axis.  The move is rigid: B's root path and orientation are rotated by
 * the same turn about the vertical through its first position and
 * translated on the floor, every other bone's channels are untouched, so
 * B's motion relative to its root is B's, bit for bit (its lines are
 * copied), and the root lines are re-decomposed in the root's own order,
 * nearest the previous frame.
 *
 * Blending: with N > 0 the last N frames of A and the first N of the moved
 * B are cross-faded into N frames, weight w_k = 3 s^2 - 2 s^3 for B, s =
 * (k + 1) / (N + 1): every rotation by slerp of the two quaternions (a bone
 * with one or two rotation channels projected back on them, the largest
 * residual reported, as resample.h does), translations and the root's
 * aligned positions linearly.  The smooth weight keeps the velocity from
 * jumping where the blend begins and ends.  The result has na + nb - N
 * frames: A's numbers for A's frames and the blend, then on by one.
 *
 * B's angles are converted to A's unit when they differ (:DEGREES against
 * :RADIANS).  Values written are rounded to precision digits and held so.
 */
#ifndef AMCIK_CONCAT_H
#define AMCIK_CONCAT_H

#include "amcik/amc.h"
#include "amcik/error.h"
#include "amcik/skeleton.h"

typedef struct amcik_concat_options {
    long blend;       /* N: frames cross-faded, 0 .. the shorter clip's length */
    int up;           /* the vertical axis: 0 x, 1 y (CMU and BVH), 2 z */
    int precision;    /* significant digits of re-formatted values, 1..17 */
} amcik_concat_options;

typedef struct amcik_concat_report {
    long n_frames;            /* frames written */
    /* The move as written: B's first frame after the blend (frame N), its
     * heading in the output minus its own (degrees, in (-180, 180]) and its
     * root position in the output minus its own (the turn worked out, and no
     * shift, when all of B is blended). */
    double turn_deg;
    double shift[3];
    double max_residual_deg;  /* blended bones with one or two rotation channels, as written */
    int residual_bone;        /* its bone, -1 when none */
    long residual_frame;      /* its frame number */
} amcik_concat_report;

/* dst (initialised by the call) is a followed by b moved as above.  Both
 * motions must be on sk.  AMCIK_E_ARG for a blend longer than either clip,
 * an empty clip, a bad axis or precision; AMCIK_E_DATA when the root lacks
 * the three translation and three rotation channels the move needs.  rep
 * may be NULL. */
int amcik_concat(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *a,
                 const amcik_motion *b, const amcik_concat_options *opt, amcik_concat_report *rep,
                 amcik_error *err);

#endif
