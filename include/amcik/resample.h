/*
 * resample.h - changing a clip's frame rate.
 *
 * Output frame k (from 0) stands at time k / to_rate after the first source
 * frame, source frame i at i / from_rate; the output covers the source's
 * span and no more: floor((n - 1) * to_rate / from_rate) + 1 frames,
 * numbered on from the source's first frame number.  An output frame at a
 * source instant is that source frame, copied (its lines byte for byte):
 * 120 -> 60 -> 120 gives back every other frame exactly.  Instants are
 * compared exactly, in integers, when both rates are whole numbers of
 * frames per second or of thousandths of one (29.97); other rates are
 * compared to within 1e-9 of a frame.
 *
 * Between source frames every channel is interpolated by the same
 * interpolating cubic, Catmull-Rom's (uniform, C1, through every sample):
 *  - translation and length channels as numbers;
 *  - a bone's rotation (M, in its own C-frame terms, conventions.md) as a
 *    unit quaternion, by the cumulative form of the same basis (Kim, Kim
 *    and Shin, "A general construction scheme for unit quaternion curves
 *    with simple high order derivatives", SIGGRAPH 1995):
 *        q(u) = q_i * exp(-B0(u) w_{i-1}) * exp(B~2(u) w_i) * exp(B3(u) w_{i+1})
 *    with w_j = log(q_j^-1 q_{j+1}) the rotation from frame j to j+1 and
 *    B0, B~2 = B2 + B3, B3 the Catmull-Rom blending functions.  It passes
 *    through every source rotation, its angular velocity is continuous at
 *    them (slerp's jumps at every sample, a visible jerk when upsampling),
 *    it follows the shortest way between neighbours, whatever the Euler
 *    angles' wraps, and for rotations about one axis it is exactly the
 *    Catmull-Rom curve of the angle, as the translations get.  At the ends
 *    the first and last steps are repeated (w_{-1} = w_0), which makes the
 *    end tangent the one-sided difference.
 * Each interpolated rotation goes back to the bone's own channels and order
 * (amcik_fk_channel_angles), each Euler branch nearest the previous output
 * frame's values.  A bone with one or two rotation channels keeps them: the
 * rotation is projected on what they reach, and the report gives the
 * largest angle between the interpolated rotation and the rotation of the
 * values as written.
 *
 * New lines are written with `precision` significant digits, and the
 * motion holds those rounded values (amcik_motion_set_bone_written), so
 * every figure is of the written file and a further edit starts from it.
 * The output says its rate: ":SAMPLES-PER-SECOND to_rate" (AMC) or
 * "Frame Time: 1/to_rate" (BVH).
 */
#ifndef AMCIK_RESAMPLE_H
#define AMCIK_RESAMPLE_H

#include "amcik/amc.h"
#include "amcik/error.h"
#include "amcik/skeleton.h"

/* The largest rate either side may have (frames per second). */
#define AMCIK_RATE_MAX 1e6

typedef struct amcik_resample_report {
    long n_frames;            /* frames written */
    long n_copied;            /* of them, source frames copied at their instants */
    double max_residual_deg;  /* largest projection residual of a bone with one or two
                                 rotation channels, in degrees, of the values as written;
                                 0 when no frame was interpolated */
    int residual_bone;        /* its bone, or -1 when no bone has one or two rotation channels */
    long residual_frame;      /* its output frame number */
} amcik_resample_report;

/* dst (initialised by the call) is src at to_rate, src taken to be at
 * from_rate.  AMCIK_E_ARG when a rate is not in (0, AMCIK_RATE_MAX],
 * precision not in 1..17, or the output would have more than
 * AMCIK_FRAME_MAX frames.  rep may be NULL. */
int amcik_resample(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                   double from_rate, double to_rate, int precision, amcik_resample_report *rep,
                   amcik_error *err);

#endif
