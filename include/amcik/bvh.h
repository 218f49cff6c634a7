/*
 * bvh.h - reading and writing Biovision Hierarchy (BVH) motion files.
 *
 * BVH is a peer of ASF/AMC over the one skeleton model (skeleton.h): the
 * reader builds the same amcik_skeleton and amcik_motion the ASF and AMC
 * readers do, so FK, IK, contacts and retargeting have no second code path,
 * and the writer writes any skeleton and motion, whichever file they came
 * from.  There is no BVH standard document; the format is the one of
 * Biovision's files as Meredith & Maddock describe it ("Motion Capture File
 * Formats Explained", 2001), with Blender's reading where they leave room
 * (io_anim_bvh, which the tests compare with):
 *  - a joint's rotation channels compose in the order listed: "Zrotation
 *    Xrotation Yrotation" is R = Rz * Rx * Ry, angles in degrees;
 *  - a joint's world position is its parent's plus the parent's world
 *    rotation times its OFFSET, except that a joint with position channels
 *    is placed at the channel values instead (in the parent's frame; missing
 *    ones count as 0) and its OFFSET is only its rest place.  For the ROOT
 *    that means: with position channels its position is theirs, without
 *    them its OFFSET.
 *
 * The mapping to the model: every joint is a bone with C = I (so the BVH
 * zero pose is the rest pose), its rotation the joint's; the bone starts at
 * the joint and its vector is its End Site's OFFSET, else its first child's
 * OFFSET (zero for a childless joint, given direction 0 1 0 and length 0).
 * Its other children get start offsets (skeleton.h), OFFSET minus the
 * vector; a joint with position channels is a start_translation bone.  The
 * root is bones[0] under the root joint's own name.  A bone's dof lists
 * its position channels in file order, then its rotation channels in the
 * reverse of file order (dof composes first-listed-first-applied), and
 * motion.file_chan maps the values of a frame line to channels.  Frames are
 * numbered from 1; the frame rate is 1 / Frame Time, snapped to an integer
 * within 0.01% (frame times are rounded renderings of 1/120, 1/30, ...).
 *
 * The writer derives every joint from the model: the joint of bone b sits
 * at b's start with the local rotation G_parent^-1 * G_b = C_b * M_b * C_b^-1
 * (identity at rest, so BVH's zero pose is the ASF rest pose), OFFSET the
 * parent's bone vector plus b's start offset, an End Site of b's own vector
 * on a leaf; the root has OFFSET 0 0 0 and six channels, its translation
 * plus :root position and C_root * M_root * C_root^-1; every other joint
 * three rotation channels in the chosen order (default ZXY; all three even
 * for a bone without dof, since most tools expect them), and position
 * channels when it is a start_translation bone.  Angles are decomposed with
 * amcik_rot_decompose() nearest the previous frame's, so they are
 * continuous.  A bone with ASF translation or length channels (which move
 * its end in its own frame; no CMU file has them) is refused.
 *
 * Exactness: a motion read from BVH keeps its text; written back with the
 * skeleton it was read with (and no option that changes the layout) its
 * hierarchy and every frame whose values were not changed are copied byte
 * for byte, and a changed frame's line keeps the spelling of its unchanged
 * values and re-formats the dirty bones' values ("%.*g" at the line's
 * digits, amcik_motion_line_digits(): the settle step's digits where a
 * solver recorded them, else the precision), exactly as amc.c writes a
 * dirty AMC line, so the figures of a solve describe the BVH it wrote.
 * So a BVH read and written unchanged is the input byte for byte.  The
 * 'Frames:' count and 'Frame Time:' are re-spelled only when the motion
 * says otherwise (a truncated clip read with allow_truncated, a trimmed or
 * resampled one).  A motion built in memory on a skeleton read from BVH
 * can take that file's layout (amcik_bvh_adopt_layout: a retarget onto a
 * BVH rig); it is written with the file's hierarchy and channel order, all
 * of its values re-formatted at their lines' digits.
 *
 * A truncated file: a last line without its newline while frames are
 * missing, an error a cut makes in such a line (too few values, a number
 * cut short), or an end of file before 'Frames:' lines, is "file ends
 * inside frame N: truncated? (WHY)", N the first frame not complete;
 * with allow_truncated (amcik_amc_read_options, as for AMC) the motion is
 * the N - 1 frames before it, with the warning "file ends inside frame N:
 * truncated; reading the K complete frames before it".

 * The grammar the reader accepts, tokens separated by spaces, tabs and CR
 * (lines end in LF or CRLF), keywords in any case, a UTF-8 byte order mark
 * skipped:
 *
 *   file     ::= 'HIERARCHY' 'ROOT' joint motion
 *   joint    ::= NAME NL '{' (offset & channels) (child | endsite)* '}'
 *   child    ::= 'JOINT' joint
 *   offset   ::= 'OFFSET' NUM NUM NUM NL
 *   channels ::= 'CHANNELS' INT CHANNEL{INT} NL       -- INT in 0..6, distinct
 *   CHANNEL  ::= 'Xposition' | 'Yposition' | 'Zposition'
 *              | 'Xrotation' | 'Yrotation' | 'Zrotation'
 *   endsite  ::= 'End' 'Site' NL '{' offset '}'      -- at most one per joint
 *   motion   ::= 'MOTION' NL 'Frames:' INT NL 'Frame' 'Time:' NUM NL frame{Frames}
 *   frame    ::= NUM{channels of all joints, in hierarchy order} NL
 *   NUM      ::= as in num.h, finite
 *
 * NAME is the rest of its line (a '{' closing it may share the line);
 * blanks inside a name are read as '_' with a warning, as Blender does.
 * Joint names are unique and at most AMCIK_NAME_MAX - 1 bytes; '{' and '}'
 * stand alone as tokens; blank lines may appear anywhere and, among the
 * frames, are kept with the frame before them.  A file with more or fewer
 * frame lines than 'Frames:' says is refused, and so is anything after the
 * frames.
 */
#ifndef AMCIK_BVH_H
#define AMCIK_BVH_H

#include <stdio.h>
#include "amcik/amc.h"
#include "amcik/error.h"
#include "amcik/skeleton.h"

#define AMCIK_BVH_ORDER "ZXY"   /* rotation channels of written joints, in file order */

typedef struct amcik_bvh_options {
    const char *order;   /* file order of written rotation channels, e.g. "ZXY"; NULL for the default */
    int precision;       /* significant digits of written values, 1..17; 0 for AMCIK_AMC_PRECISION */
    double scale;        /* multiplies every length (units); 0 means 1 */
    int derive;          /* write from the model even when the motion holds BVH text */
} amcik_bvh_options;

/* Parses len bytes of text (followed by a NUL) into a skeleton and a motion.
 * The motion takes ownership of text whether or not the call succeeds; sk
 * and m are initialised by the call and left released on failure.  opt (may
 * be NULL: no warnings, a truncated file is an error) is the AMC reader's:
 * warnings (a joint name with blanks, a truncated file read) go to its
 * sink, allow_truncated reads a cut file's complete frames. */
int amcik_bvh_parse_with(amcik_skeleton *sk, amcik_motion *m, char *text, size_t len,
                         const char *path, const amcik_amc_read_options *opt, amcik_error *err);
/* The same with text in either memory a motion owns (text_map as
 * amcik_motion.text_map: 0 for malloc(), else amcik_read_file_big()'s map). */
int amcik_bvh_parse_text(amcik_skeleton *sk, amcik_motion *m, char *text, size_t len,
                         size_t text_map, const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err);
int amcik_bvh_parse(amcik_skeleton *sk, amcik_motion *m, char *text, size_t len, const char *path,
                    amcik_warn_fn warn, void *warn_ctx, amcik_error *err);

/* Reads path ("-" for stdin) and parses it. */
int amcik_bvh_load_with(amcik_skeleton *sk, amcik_motion *m, const char *path,
                        const amcik_amc_read_options *opt, amcik_error *err);
int amcik_bvh_load(amcik_skeleton *sk, amcik_motion *m, const char *path, amcik_warn_fn warn,
                   void *warn_ctx, amcik_error *err);

/* Gives m, a motion built in memory (no text) on the skeleton that layout
 * was read with, layout's BVH layout: its header (hierarchy) and channel
 * order, so that amcik_bvh_write() writes m as that file would hold it.
 * AMCIK_E_ARG when m has text or layout is not a BVH motion of the same
 * channels. */
int amcik_bvh_adopt_layout(amcik_motion *m, const amcik_motion *layout, amcik_error *err);

/* Writes the motion with its skeleton as BVH (see above).  opt may be NULL
 * for the defaults.  A motion holding BVH text is copied exactly, and one
 * with a BVH layout (amcik_bvh_adopt_layout) is written in it, unless opt
 * asks for another order, scale or derive; otherwise every joint and value
 * is derived.  AMCIK_E_DATA, before anything is written, for a value to
 * re-format that is not finite.  Fails with AMCIK_E_ARG on a bad option, AMCIK_E_DATA on
 * a skeleton BVH cannot express, AMCIK_E_IO on a write error. */
int amcik_bvh_write(const amcik_motion *m, const amcik_skeleton *sk, FILE *out,
                    const amcik_bvh_options *opt, amcik_error *err);

#endif
