/*
 * clipedit.h - the frames of an edited clip, and cutting a range.
 *
 * Every editing operation (trimming here, resample.h, mirror.h, concat.h)
 * produces its result with amcik_motion_assemble(): a new motion whose
 * frames are each a copy of a frame of some source motion, or new.  The
 * result is an ordinary amcik_motion that either writer takes, and it keeps
 * the writers' exactness rule (amc.h, bvh.h) across the edit: a copied
 * frame keeps its source bytes, so a line the operation leaves alone is
 * written byte for byte, and only the lines an operation changes (marked
 * through amcik_motion_set_bone_written) are re-formatted.  Operations
 * chain: the output of one is the source of the next.
 *
 * What the builder writes into the new motion's text, so that the writers
 * need no special case:
 *  - AMC: the header (with :SAMPLES-PER-SECOND set when a rate is given),
 *    then for a copied frame its number line, with the number re-spelled
 *    when it changes (its blanks, comments and line end kept), and its bone
 *    lines as they were; for a new frame "N" and one "name 0 ..." line per
 *    bone with dof, in the order of the first frame of the source's text
 *    (skeleton order without one), every line to be re-formatted.  Lines
 *    end as the source's first line does (LF or CRLF).  A frame copied from
 *    the end of a file without a final newline gets one when a frame
 *    follows it.
 *  - BVH: the hierarchy and MOTION section with 'Frames:' set to the new
 *    count and 'Frame Time:' to 1 / rate when a rate is given (the shortest
 *    spelling that reads back), then one line a frame as above.
 * A source without text (built in memory), or of the other format, or a
 * BVH source with another channel layout, contributes values only; those
 * frames are re-formatted whole.
 */
#ifndef AMCIK_CLIPEDIT_H
#define AMCIK_CLIPEDIT_H

#include "amcik/amc.h"
#include "amcik/error.h"
#include "amcik/frames.h"
#include "amcik/skeleton.h"

/* Where frame i of an assembled motion comes from. */
typedef struct amcik_frame_source {
    const amcik_motion *motion;   /* the source motion (same skeleton), or NULL for a new frame */
    long frame;                   /* the frame's index in motion */
} amcik_frame_source;

/* Builds dst (initialised by the call) of n_frames frames on sk: frame i a
 * copy of src[i] (values, dirty marks and digits; with text as described
 * above), or, for src[i].motion NULL, a new frame of zeros with every line
 * marked for re-formatting, numbered numbers[i] (strictly increasing, 0 ..
 * AMCIK_FRAME_MAX).  The header, format, angle unit and frame rate are
 * like's; frame_rate > 0 replaces the rate (and says so in the header).
 * dst->digits exists (all 0 for new frames), so an operation may go on with
 * amcik_motion_set_bone_written.  AMCIK_E_ARG on frame numbers that do not
 * increase, a source frame out of range or a source on another skeleton. */
int amcik_motion_assemble(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *like,
                          double frame_rate, const amcik_frame_source *src, const long *numbers,
                          long n_frames, amcik_error *err);

/* Keeps the frames of src that fs selects (by frame number; in the clip's
 * order, each once), numbered from 1, or with their own numbers when
 * keep_numbers is set.  AMCIK_E_ARG when a range of fs reaches outside the
 * clip's first..last frame numbers (the message names it, as the CLI's
 * --frames rule does: "frames 300-400 are outside the motion (frames
 * 1-343)") or when fs selects no frame. */
int amcik_motion_trim(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                      const amcik_frameset *fs, int keep_numbers, amcik_error *err);

#endif
