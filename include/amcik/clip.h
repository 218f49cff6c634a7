/*
 * clip.h - a clip, a skeleton with a motion, from whichever files hold it.
 *
 * Acclaim keeps a clip in two files (ASF skeleton, AMC motion), BVH in one.
 * amcik_clip_load_with() is the one call a command makes to get the same
 * amcik_skeleton and amcik_motion from either, with the same reading
 * options (warnings, allow_truncated) for both: a motion file named .bvh
 * or whose first word is HIERARCHY (so stdin works too) is BVH and carries
 * its skeleton; any other motion is AMC and needs its ASF.
 * amcik_clip_write() writes a motion back in the format it holds.
 */
#ifndef AMCIK_CLIP_H
#define AMCIK_CLIP_H

#include <stdio.h>
#include "amcik/amc.h"
#include "amcik/error.h"
#include "amcik/skeleton.h"

enum amcik_format { AMCIK_FORMAT_NONE = 0, AMCIK_FORMAT_AMC, AMCIK_FORMAT_BVH, AMCIK_FORMAT_ASF };

/* The format a path's extension names (.amc, .bvh, .asf, any case), or
 * AMCIK_FORMAT_NONE. */
int amcik_format_of_path(const char *path);

/* True when text (len bytes) starts, after a byte order mark and blanks,
 * with the word HIERARCHY: a BVH file. */
int amcik_text_is_bvh(const char *text, size_t len);

/* Loads a clip.  A BVH motion must come with skeleton_path NULL, an AMC one
 * with its ASF (AMCIK_E_ARG otherwise, without reading anything more).  sk
 * and m are initialised by the call and left released on failure; *format
 * (may be NULL) receives AMCIK_FORMAT_AMC or AMCIK_FORMAT_BVH. */
int amcik_clip_load(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                    const char *motion_path, int *format, amcik_warn_fn warn, void *warn_ctx,
                    amcik_error *err);

/* The same with the readers' options (amc.h: the warning sink and
 * allow_truncated, for AMC and BVH alike); opt may be NULL. */
int amcik_clip_load_with(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                         const char *motion_path, int *format, const amcik_amc_read_options *opt,
                         amcik_error *err);

/* The same from text already read (len bytes followed by a NUL, as
 * amcik_read_file() gives; the call takes it whatever it returns), the
 * format told by the text or motion_path. */
int amcik_clip_parse_with(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                          char *text, size_t len, const char *motion_path, int *format,
                          const amcik_amc_read_options *opt, amcik_error *err);
/* The same with text in either memory a motion owns (text_map as
 * amcik_motion.text_map: 0 for malloc(), else amcik_read_file_big()'s map,
 * which the loaders above read into). */
int amcik_clip_parse_text(amcik_skeleton *sk, amcik_motion *m, const char *skeleton_path,
                          char *text, size_t len, size_t text_map, const char *motion_path,
                          int *format, const amcik_amc_read_options *opt, amcik_error *err);

/* Writes the motion in the format it holds: a BVH motion (read from BVH,
 * or given a BVH layout) with amcik_bvh_write(), exactly or in its layout,
 * anything else with amcik_amc_write(); precision as theirs (0: the
 * default), the lines' own digits first. */
int amcik_clip_write(const amcik_motion *m, const amcik_skeleton *sk, FILE *out, int precision,
                     amcik_error *err);

#endif
