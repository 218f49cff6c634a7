/*
 * frames.h - frame selections: "all", or a list of AMC frame numbers and
 * inclusive ranges such as "1,5,10-20", as the CLI's --frames and the
 * script's frames keys take them.
 */
#ifndef AMCIK_FRAMES_H
#define AMCIK_FRAMES_H

#include "amcik/error.h"

/* The largest frame number a selection may name: far enough below LONG_MAX,
 * even where long has 32 bits, that range arithmetic such as last + blend
 * cannot overflow. */
#define AMCIK_FRAME_MAX 999999999L

typedef struct amcik_frame_range {
    long first, last;     /* inclusive AMC frame numbers, first <= last */
    long line, column;    /* where it was written (for later range errors), or 0 */
} amcik_frame_range;

typedef struct amcik_frameset {
    int all;              /* every frame; ranges unused */
    int n;
    amcik_frame_range *ranges;   /* owned, in the order written */
} amcik_frameset;

void amcik_frameset_init(amcik_frameset *fs);      /* empty (not all) */
void amcik_frameset_release(amcik_frameset *fs);   /* leaves fs empty; accepts NULL */
/* Deep copy; dst is initialised by the call (and left empty on failure). */
int amcik_frameset_copy(amcik_frameset *dst, const amcik_frameset *src, amcik_error *err);

/* Appends the selection text ("all", "7", "1,5,10-20"; spaces allowed around
 * items and around the '-' of a range) to fs.  Errors are reported at
 * path:line:column + the offset of the bad item in text (column 0 stays 0);
 * on failure fs is as it was.  "all" cannot be mixed with frame numbers,
 * in one text or across calls. */
int amcik_frameset_parse(amcik_frameset *fs, const char *text, const char *path, long line,
                         long column, amcik_error *err);

/* Appends one range; AMCIK_E_ARG when first > last or first < 0. */
int amcik_frameset_add(amcik_frameset *fs, long first, long last, long line, long column,
                       amcik_error *err);

/* True when AMC frame number num is selected. */
int amcik_frameset_contains(const amcik_frameset *fs, long num);

#endif
