/*
 * asf.h - reading and writing Acclaim ASF 1.10 skeleton files.
 *
 * The reader fills an amcik_skeleton (see skeleton.h) and finishes it, so a
 * skeleton that loads is complete and consistent.  Every problem is an
 * AMCIK_E_DATA error with file, line and column; every line kept without
 * being understood is a warning through the optional warn callback, and
 * nothing is skipped in silence.
 *
 * What the reader decides (the full grammar opens src/asf.c):
 *  - :root, :bonedata and :hierarchy are required, :hierarchy after
 *    :bonedata; every known section and every keyword of a block at most
 *    once.  :namespace (CMU's files have one) is kept in sk->name_space.
 *  - A bone needs name, direction and length; id defaults to the bone's
 *    position, axis to "0 0 0 XYZ", dof to none.  Other per-bone keywords
 *    (bodymass, cofmass, ...) are kept, trimmed, one per line, in
 *    bone.extra; other :root keywords in bones[0].extra; other :units keys
 *    in units_extra.  Axis order tokens are three distinct letters of xyz
 *    (ASCII, any case), stored upper case.  A bone name is not a number,
 *    'begin' or 'end' and does not start with ':' (it would not read back).
 *  - Limits accept "inf" and "-inf" (the Acclaim spec's unbounded limit);
 *    every other number follows NUM below: finite, whole token.  '(' ')'
 *    and ',' separate, also glued to 'limits' ("limits(-160,20)").  An
 *    empty 'limits' on a bone without dof is no limits.
 *  - Warnings carry code AMCIK_OK, the keyword's line and column, and one
 *    of the messages "unknown bone keyword 'K' kept as it is" (not for
 *    bodymass and cofmass), "unknown ':root' keyword 'K' kept as it is",
 *    "unknown ':units' keyword 'K' kept as it is" and "unknown keyword ':K'
 *    skipped with its section".
 *  - A '#' that starts a line or a token starts a comment, after values
 *    too; comment lines are ignored everywhere, :documentation included;
 *    its other lines are kept verbatim (carriage returns at their end and
 *    trailing blank lines dropped).
 *
 * The buffer contract: amcik_asf_parse() reads exactly len bytes, which
 * need not end in a NUL; any bytes are safe (a NUL byte is an error at its
 * line and column).  On failure the skeleton holds nothing (released) and
 * err says why; on success it is finished.  Work is linear in the file.
 */
#ifndef AMCIK_ASF_H
#define AMCIK_ASF_H

#include <stdio.h>
#include "amcik/num.h"
#include "amcik/skeleton.h"

/* Longest line the reader accepts, in bytes. */
#define AMCIK_ASF_LINE_MAX 4096


/* Parses len bytes of text (need not be NUL-terminated); path names the file
 * in errors.  sk is initialised by the call and, on failure, left released. */
int amcik_asf_parse(amcik_skeleton *sk, const char *text, size_t len, const char *path,
                    amcik_warn_fn warn, void *warn_ctx, amcik_error *err);

/* Reads path ("-" for stdin) and parses it. */
int amcik_asf_load(amcik_skeleton *sk, const char *path, amcik_warn_fn warn,
                   void *warn_ctx, amcik_error *err);

/* Writes sk as an ASF file; lengths and numbers with %.17g-exact precision
 * trimmed to the shortest form that reads back to the same double.  The
 * layout is canonical (comments and spacing of the source are not kept);
 * amcik_asf_parse() of the output gives back sk field for field.  Children
 * are listed from the parent links, in bone order, so sk need not have been
 * finished.  Fails with AMCIK_E_IO when the stream reports an error. */
int amcik_asf_write(const amcik_skeleton *sk, FILE *out, amcik_error *err);

#endif
