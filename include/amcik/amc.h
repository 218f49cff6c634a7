/*
 * amc.h - reading and writing Acclaim AMC motion files.
 *
 * An amcik_motion is frames x channels of doubles in one contiguous array
 * (frame f, channel c at values[f * n_channels + c]; the channel map is the
 * skeleton's chan_offset/dof), plus what exact writing needs: the header
 * bytes, and for a motion read from text the source bytes with the offset of
 * every frame and bone line.
 *
 * Exactness: the writer copies every line that was not changed from the
 * source bytes, so a motion read and written back unchanged is the input
 * byte for byte (CRLF, odd number spellings like -6.12195e-015 and bone line
 * order included).  A bone line whose values were changed through
 * amcik_motion_set_bone() is marked dirty and written as
 * "name v1 v2 ..." with each value printed by amcik_format_g() at the
 * line's digits (m->digits) or the writer's precision (default
 * AMCIK_AMC_PRECISION significant digits, as CMU files), keeping the source
 * line's own line ending.  Only finite values are written: the writer
 * refuses a motion holding an infinity or a NaN.  A motion built in memory (no
 * source text) is written in the skeleton's bone order.
 *
 * Angle units: values are in the file's unit.  ":RADIANS" or ":DEGREES" in
 * the header decides; without either the ASF's ":units angle" does.
 *
 * What the reader decides (the full grammar opens src/amc.c): a file with a
 * header and no frame is a valid motion of zero frames, but a file with no
 * non-blank line is refused (what a failed export leaves); blank and '#'
 * lines may appear between bone lines and are kept with the line before
 * them, and a '#' that starts a token ends a line's content (a comment
 * after the values, kept in the bytes); a bone without dof must not have a
 * line; numbers follow asf.h's NUM (finite, whole token) and read bit for
 * bit as strtod() would; ":SAMPLES-PER-SECOND N" (N > 0, at most once) is
 * the frame rate.  A re-formatted value that is a negative zero is
 * written "0".  A bone line that was re-formatted loses its comment.
 *
 * Memory: the text (1x the file) plus 8 bytes per value, 6 per bone line,
 * 16 per frame and 1 per bone and frame (dirty; a solved motion 1 more,
 * digits): about 1.9x the file for CMU motions.  amcik_motion_set_bone() touches frame f's data only, so
 * threads may edit distinct frames at once.
 */
#ifndef AMCIK_AMC_H
#define AMCIK_AMC_H

#include <stdint.h>
#include <stdio.h>
#include "amcik/skeleton.h"

#define AMCIK_AMC_PRECISION 6
#define AMCIK_AMC_LINE_MAX 65536   /* longest line the reader accepts */

typedef struct amcik_motion {
    char *header;            /* comment and keyword lines before the first frame, verbatim */
    size_t header_len;
    int angle_rad;           /* values are radians */
    double frame_rate;       /* ":SAMPLES-PER-SECOND N" of the header; 0 when absent */
    int n_bones;             /* of the skeleton it was read against */
    int n_channels;          /* the skeleton's n_channels */
    int n_lines;             /* bone lines per frame: bones with at least one dof */
    long n_frames;
    long *frame_number;      /* n_frames, strictly increasing */
    double *values;          /* n_frames * n_channels */

    /* Source text; all NULL for a motion built in memory. */
    char *text;              /* the whole source file, owned */
    size_t text_len;
    size_t *frame_off;       /* n_frames + 1: start of frame f's number line; [n_frames] = end of data */
    uint32_t *line_off;      /* n_frames * n_lines: start of each bone line, from frame_off[f] */
    uint16_t *line_bone;     /* n_frames * n_lines: bone index of each line, in source order */
    unsigned char *dirty;    /* n_frames * n_bones: 1 when the bone's line must be re-formatted */

    /* What text is: AMCIK_MOTION_AMC, or AMCIK_MOTION_BVH (bvh.h: one frame a
     * line, line_off and line_bone unused, file_chan maps the values of a
     * line to channels).  A writer of the other format ignores text. */
    int format;
    int *file_chan;          /* BVH: n_channels; value i of a frame line is channel file_chan[i] */
    /* n_frames * n_bones, or NULL: the significant digits a re-formatted
     * line is written with, 0 for the writer's precision.  The solver
     * records here the digits it rounded each changed line to
     * (amcik_motion_set_bone_written), so the file says exactly what it
     * measured. */
    unsigned char *digits;
    /* How text is owned: 0 for malloc() memory, else the size given to
     * amcik_big_alloc() (a large text of amcik_read_file_big() or of
     * amcik_motion_copy(); io.h: amcik_read_free). */
    size_t text_map;
    /* 1 for an index (amcik_amc_index_with below): the text, the frame
     * numbers and offsets only (and values, but for
     * amcik_amc_index_values_unkept). */
    int index;
    /* How values is owned: 0 for malloc() memory, else the size given to
     * amcik_big_alloc() (an index's, or a large copy's). */
    size_t values_map;
} amcik_motion;

enum { AMCIK_MOTION_AMC = 0, AMCIK_MOTION_BVH = 1 };

void amcik_motion_init(amcik_motion *m);
void amcik_motion_release(amcik_motion *m);   /* accepts NULL; idempotent */

/* How to read: what the plain calls below do with a NULL (no warnings,
 * a truncated file is an error). */
typedef struct amcik_amc_read_options {
    amcik_warn_fn warn;      /* warnings (code AMCIK_OK, FILE:LINE:COL); may be NULL */
    void *warn_ctx;
    int allow_truncated;     /* a file that ends inside a frame is its complete frames,
                                with a warning, instead of an error */
    struct amcik_pool *pool; /* warm threads for an index read in parts (pool.h);
                                may be NULL */
    size_t split_at;         /* 0, or an index on two threads is read in two parts
                                whatever its size, cut at the first frame line after
                                the line holding this byte instead of in four parts a
                                thread at fixed fractions of the text (amc.c): for
                                tests and fuzzing, the result being the same wherever
                                the cut */
} amcik_amc_read_options;

/* Parses text against sk.  The buffer must hold len bytes followed by a NUL
 * (as amcik_read_file() gives); the motion takes ownership of it whether or
 * not the call succeeds.  On success m is complete; on failure (AMCIK_E_DATA
 * with FILE:LINE:COL, AMCIK_E_NOMEM, AMCIK_E_ARG for a skeleton without
 * bones) m is released, holds nothing and err is filled.  Any bytes are
 * safe: a NUL inside the text is an error, never the end.
 *
 * A file that ends inside a frame (its last frame lacks bone lines, or an
 * error is in a last line without its newline) fails with "file ends inside
 * frame N: truncated? (WHY)"; with opt->allow_truncated the motion is the
 * frames before frame N and the warning "file ends inside frame N:
 * truncated; reading the K complete frames before it" is sent.  The bytes
 * of the cut frame are then not part of the motion (the writer leaves them
 * out).  Warnings: header keywords other than :FULLY-SPECIFIED, :DEGREES,
 * :RADIANS and :SAMPLES-PER-SECOND ("unknown keyword ':X' kept in the
 * header"), and a unit keyword that disagrees with the skeleton's
 * ":units angle". */
int amcik_amc_parse_with(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                         const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err);
/* The same with text in either memory a motion owns (text_map as
 * amcik_motion.text_map: 0 for malloc(), else amcik_read_file_big()'s map),
 * which amcik_amc_parse_with() takes to be malloc()'s. */
int amcik_amc_parse_text(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                         size_t text_map, const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err);
int amcik_amc_parse(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                    const char *path, amcik_error *err);

/* Reads path ("-" for stdin, see amcik_read_file()) and parses it. */
int amcik_amc_load_with(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                        const amcik_amc_read_options *opt, amcik_error *err);
int amcik_amc_load(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                   amcik_error *err);

/* ---- Reading a clip a window at a time -------------------------------------
 * A clip held whole costs its text plus 1 to 1.2 times more for the values
 * and the line tables (above: Memory).  A pipeline that solves and writes
 * a few blocks at a time (stream.h) keeps the text, the values and an
 * index instead: amcik_amc_index_with() reads and checks the whole file
 * exactly as amcik_amc_parse_with() does (the same errors, warnings and
 * truncation rule) but keeps only the header, the values, the frame
 * numbers and the frame offsets (line_off, line_bone and dirty stay NULL:
 * 16 bytes a frame besides the values), and amcik_amc_read_window() finds
 * the lines of any run of its frames again, without reading their numbers
 * twice, into a motion of those frames whose text and values are the
 * index's (not owned). */
int amcik_amc_index_with(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                         size_t text_map, const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err);
/* The same index, every value checked but none kept (m->values NULL): its
 * windows parse their own (amcik_amc_read_window).  A clip's values are
 * two thirds of its text again; a pipeline that reads each window once
 * needs them only there.  threads > 1: a text of 512 KiB or more when
 * opt->pool has a second thread (4 MiB or more without one: a thread is
 * then started for it) is read in parts side by side (amc.c), with the
 * errors, places and warnings of one pass. */
int amcik_amc_index_values_unkept(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                                  size_t text_map, const char *path,
                                  const amcik_amc_read_options *opt, int threads, amcik_error *err);
/* Reads path (amcik_read_file_big) and indexes it. */
int amcik_amc_load_index(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                         const amcik_amc_read_options *opt, amcik_error *err);
/* Whether m is an index (m->index), not a complete motion. */
int amcik_motion_is_index(const amcik_motion *m);
/* Turns an index into the complete motion amcik_amc_load_with() gives
 * (opt: the same allow_truncated; no warning is sent again).  On failure m
 * is released. */
int amcik_amc_index_complete(amcik_motion *m, const amcik_skeleton *sk,
                             const amcik_amc_read_options *opt, amcik_error *err);

/* What re-parsing windows of an index needs, one per thread. */
typedef struct amcik_amc_window_reader {
    const amcik_motion *index;
    const amcik_skeleton *sk;
    unsigned char *name_len;
    int *hash;
    size_t mask;
    int *dof_bones;
    long *seen_frame, *seen_line;
} amcik_amc_window_reader;

int amcik_amc_window_reader_init(amcik_amc_window_reader *r, const amcik_motion *index,
                                 const amcik_skeleton *sk, amcik_error *err);
void amcik_amc_window_reader_release(amcik_amc_window_reader *r);

/* Frames first .. first + count - 1 of the index into w, whose
 * frame_number, frame_off (count + 1), line_off and line_bone the caller
 * has sized for count frames (they are filled; the other members are set:
 * w->text points into the index's text at frame first, w->values into its
 * values, header empty, dirty and digits left as they are).  An index that
 * kept no values (amcik_amc_index_values_unkept) has them parsed into w->values,
 * which the caller then gives, count * n_channels doubles.
 * amcik_amc_write() of w writes those frames' bytes.  Returns AMCIK_E_DATA
 * only if the text changed since it was indexed. */
int amcik_amc_read_window(amcik_amc_window_reader *r, long first, long count, amcik_motion *w);

/* A motion of n_frames frames numbered first, first+1, ..., every value 0,
 * with the given header text (copied; may be NULL for ":FULLY-SPECIFIED" and
 * the angle keyword).  A ":SAMPLES-PER-SECOND N" line of the header sets
 * frame_rate, as reading it would. */
int amcik_motion_create(amcik_motion *m, const amcik_skeleton *sk, long n_frames,
                        long first, int angle_rad, const char *header, amcik_error *err);

/* Deep copy (same skeleton); dst is initialised by the call. */
int amcik_motion_copy(amcik_motion *dst, const amcik_motion *src, amcik_error *err);

/* Pointer to frame f's channel vector. */
static inline double *amcik_motion_frame(const amcik_motion *m, long f)
{
    return m->values + (size_t)f * (size_t)m->n_channels;
}

/* The clip's frame rate: its :SAMPLES-PER-SECOND, else CMU's 120. */
#define AMCIK_DEFAULT_FRAME_RATE 120.0
static inline double amcik_motion_frame_rate(const amcik_motion *m)
{
    return m->frame_rate > 0 ? m->frame_rate : AMCIK_DEFAULT_FRAME_RATE;
}

/* Multiplier turning the motion's angle values into radians. */
static inline double amcik_motion_angle_scale(const amcik_motion *m)
{
    return m->angle_rad ? 1.0 : 3.14159265358979323846 / 180.0;
}

/* Sets bone b's values in frame f from vals (bones[b].n_dof of them) and
 * marks its line dirty when any value differs from the stored one (its
 * digits, if any, go back to the writer's precision). */
void amcik_motion_set_bone(amcik_motion *m, const amcik_skeleton *sk, long f, int b,
                           const double *vals);

/* Marks every bone line of every frame dirty, so the writer re-formats all
 * of them (a normaliser: amcik cat --precision). */
void amcik_motion_touch_all(amcik_motion *m, const amcik_skeleton *sk);

/* ---- The motion as written --------------------------------------------
 * amcik_amc_write(m, sk, out, precision) copies a clean line of a motion
 * read from text byte for byte (a reader finds exactly m's values there)
 * and re-formats every other line (all lines of a motion built in memory)
 * with its digits: m->digits of the line, else precision.  A reader finds
 * amcik_round_g(v, digits) there.  These calls let a solver compute its
 * figures from those values, not from the unrounded ones. */

/* Whether the writer re-formats the line of bone b in frame f. */
static inline int amcik_motion_line_formatted(const amcik_motion *m, long f, int b)
{
    return !m->text || (m->dirty && m->dirty[(size_t)f * (size_t)m->n_bones + (size_t)b]);
}

/* The digits the writer gives that line when it re-formats it (precision 0
 * means AMCIK_AMC_PRECISION). */
static inline int amcik_motion_line_digits(const amcik_motion *m, long f, int b, int precision)
{
    int d = m->digits ? m->digits[(size_t)f * (size_t)m->n_bones + (size_t)b] : 0;
    return d ? d : precision ? precision : AMCIK_AMC_PRECISION;
}

/* The values (bones[b].n_dof) a reader of the written file finds on bone
 * b's line of frame f. */
void amcik_motion_written_bone(const amcik_motion *m, const amcik_skeleton *sk, long f, int b,
                               int precision, double *vals);

/* Allocates m->digits (all 0) unless it exists: before any call of
 * amcik_motion_set_bone_written, which allocates nothing. */
int amcik_motion_alloc_digits(amcik_motion *m, amcik_error *err);

/* Rounds every line the writer re-formats to the value written there, in
 * place, recording its digits when m->digits exists: afterwards m's values
 * are the written file's. */
void amcik_motion_round_written(amcik_motion *m, const amcik_skeleton *sk, int precision);

/* Sets bone b's line of frame f to vals, which must be values as written
 * with digits significant digits (amcik_round_g(x, digits)), marks it dirty
 * and records digits (m->digits must exist). */
void amcik_motion_set_bone_written(amcik_motion *m, const amcik_skeleton *sk, long f, int b,
                                   const double *vals, int digits);

/* The rule that keeps a line byte for byte when a solver changed it by
 * less than the written digits show: vals (bone b's new values in frame f)
 * rounded to digits, into out, and 1; or, when src's line as written
 * (amcik_motion_written_bone at precision) rounds to the same values at
 * digits, src's written values into out, and 0: the line stays src's. */
int amcik_motion_round_line(const amcik_motion *src, const amcik_skeleton *sk, long f, int b,
                            const double *vals, int digits, int precision, double *out);

/* Makes bone b's line of frame f of m what it is in src (m a copy of src,
 * or of a motion with the same frames): src's values as written at
 * precision, its dirty mark and its digits, so that the line is written as
 * src's is (byte for byte when src's line is a clean source line). */
void amcik_motion_copy_bone(amcik_motion *m, const amcik_motion *src, const amcik_skeleton *sk,
                            long f, int b, int precision);

/* Index of the frame with AMC frame number num, or -1. */
long amcik_motion_find_frame(const amcik_motion *m, long num);

/* Writes the motion.  precision is the number of significant digits of
 * re-formatted values on lines without digits of their own (1..17; 0 means
 * AMCIK_AMC_PRECISION).  AMCIK_E_DATA, before anything is written, when
 * a value to re-format is not finite. */
int amcik_amc_write(const amcik_motion *m, const amcik_skeleton *sk, FILE *out,
                    int precision, amcik_error *err);

#endif
