/*
 * mirror.h - swapping left and right: a clip reflected across the
 * skeleton's sagittal plane.
 *
 * Pairs.  Bones pair up by name (amcik_mirror_find_pairs): "l" + X with
 * "r" + X (CMU: lfemur, rfemur; also "L"/"R"), a name holding "Left" with
 * the same name holding "Right" there (BVH: LeftUpLeg, RightUpLeg; also
 * "left"/"right", "LEFT"/"RIGHT"), and the suffixes "_l"/"_r", "_L"/"_R",
 * ".l"/".r", ".L"/".R" (Blender).  A pair is made only when both names
 * exist.  Pairs given by the caller come first and take their bones out of
 * the search; every bone left without a partner is a centre bone, its own
 * mirror image.
 *
 * The plane.  It passes through the root's rest position (the root's end
 * with every channel 0), and its normal is found from the pairs' rest
 * geometry: for mirror images, the difference of the two unit directions
 * and the difference of the two start offsets (BVH joints) both lie along
 * the normal, whatever the bones' lengths.  Each such difference, as a
 * unit vector, is a candidate (the differences of the pairs' rest end
 * positions only where no pair's directions or offsets differ); the
 * candidate most others agree with to within a degree wins, and the normal
 * is the mean of those that agree: one asymmetric pair cannot tilt the
 * plane, and the check below names it.
 * When that is within 1e-6 degrees of a coordinate axis the axis is taken
 * exactly (in CMU and most BVH data the lateral axis is x); with
 * `asymmetric` the nearest coordinate axis is always taken.  Reflection
 * S = I - 2 n n^T, det -1.
 *
 * The motion.  For a bone b and its partner b', the mirrored pose has
 * G'_b' = S G_b S for every bone, so every posed point x goes to S x
 * (conventions.md: G_b = G_p C_b M_b C_b^-1), which needs
 *     M'_b' = T M_b T^T,   T = C_b'^-1 S C_b,
 * the root's translation t' = S t (the plane holds its rest position) and a
 * bone's own translation channels t' = T t (BVH position channels, in the
 * parent's rest frame: S t).  When T is a signed permutation of the axes
 * (mirrored axis frames: CMU's axis 0 0 20 and 0 0 -20), each channel of b
 * is one channel of b' with a sign: a rotation about axis a, T e_a = s e_j,
 * becomes the rotation about j by -s times the angle (a reflection turns
 * rotations the other way), a translation s times the value; the mirror
 * is then exact, value for value, and mirroring twice gives the input back
 * bit for bit.  When T is not (a skeleton symmetric about an oblique
 * plane), a bone with exactly three rotation channels and no other gets
 * T M T^T decomposed in its own order, each Euler branch nearest the
 * previous frame's.
 *
 * Symmetry, checked pair by pair in bone order, the first failure an
 * AMCIK_E_DATA error naming the pair and by how much: parents that are
 * each other's images; equal lengths; directions S u_b = u_b' (a centre
 * bone's in the plane); start offsets S o_b = o_b'; axis frames whose T
 * is a signed permutation (or the three-rotation case above); dof lists
 * that map onto each other in order; limits that map onto each other
 * (a channel with sign -1 takes (-max, -min)).  All to 1e-6 (relative for
 * lengths and limits, degrees for angles).  With `asymmetric`, differences
 * in lengths, directions, offsets and limits are accepted and the largest
 * of each recorded (the motion's channels are mirrored as above, and its FK
 * is the reflection of the source's up to the skeleton's own asymmetry):
 * every CMU subject differs left to right by up to a few percent.
 */
#ifndef AMCIK_MIRROR_H
#define AMCIK_MIRROR_H

#include "amcik/amc.h"
#include "amcik/error.h"
#include "amcik/skeleton.h"

typedef struct amcik_mirror {
    int n_bones, n_channels;
    int *partner;            /* n_bones: the bone's mirror image (itself for a centre bone) */
    int n_pairs;             /* pairs of distinct bones */
    double normal[3];        /* unit normal of the sagittal plane */
    double tilt_deg;         /* angle between the pairs' estimate and the normal taken */
    double S[9];             /* I - 2 n n^T */
    int *src_chan;           /* n_channels: output channel c is sign[c] * input channel src_chan[c],
                                or -1 for a channel of a decomposed bone */
    signed char *sign;       /* n_channels */
    double *T;               /* n_bones * 9: C_b'^-1 S C_b for the bone b' = partner of b, row-major */
    unsigned char *decompose;/* n_bones: the output bone's rotation comes from T M T^T */
    /* The largest differences accepted (asymmetric), and a pair showing each
     * (its first bone, -1 when all were 0). */
    double length_diff;      /* relative: |l_b - l_b'| / max */
    int length_bone;
    double direction_deg;    /* angle between S u_b and u_b' */
    int direction_bone;
    double offset_diff;      /* |S o_b - o_b'|, length units */
    int offset_bone;
    double limit_diff;       /* largest |mirrored limit - limit|, angle units */
    int limit_bone;
} amcik_mirror;

void amcik_mirror_init(amcik_mirror *mp);
void amcik_mirror_release(amcik_mirror *mp);   /* accepts NULL; idempotent */

/* Completes partner (sk->n_bones entries; -1 where the caller has not
 * paired the bone, else the partner's index, given both ways) with the
 * pairs found by name, then makes every bone still unpaired its own
 * partner.  Returns the number of pairs of distinct bones. */
int amcik_mirror_find_pairs(const amcik_skeleton *sk, int *partner);

/* Finds the plane and the channel map for the pairs in partner (every
 * entry set, symmetric: partner[partner[b]] == b) and checks the symmetry
 * as described above.  mp is initialised by the call and released on
 * failure.  AMCIK_E_DATA for an asymmetric skeleton or no pair; AMCIK_E_ARG
 * for a partner table that is not symmetric. */
int amcik_mirror_plan(amcik_mirror *mp, const amcik_skeleton *sk, const int *partner,
                      int asymmetric, amcik_error *err);

/* dst (initialised by the call) is src mirrored: every frame kept, each
 * bone's line the mirrored values of its partner's, written at precision
 * significant digits (the motion holds them as written), a line whose
 * values come out as they were left byte for byte. */
int amcik_mirror_motion(amcik_motion *dst, const amcik_skeleton *sk, const amcik_mirror *mp,
                        const amcik_motion *src, int precision, amcik_error *err);

#endif
