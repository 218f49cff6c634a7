/*
 * provenance.h - how a written file names the files it was made from: the
 * "# source motion: ..." lines of a retarget's AMC header, the "#!OML:ASF"
 * line of a converted clip, the names in a retarget's summary.
 *
 * By default a file names its inputs by their file names alone, so that
 * the same run made from two folders (or two machines) writes the same
 * bytes, and golden-file comparisons do not depend on where they ran.
 * FULL writes the absolute path (for a record of where the inputs lay);
 * NONE writes no names at all.
 */
#ifndef AMCIK_PROVENANCE_H
#define AMCIK_PROVENANCE_H

#include <stddef.h>

typedef enum amcik_provenance {
    AMCIK_PROVENANCE_NAME = 0,   /* "walk.amc": the last component of the path */
    AMCIK_PROVENANCE_FULL,       /* "/data/cmu/walk.amc": the absolute path */
    AMCIK_PROVENANCE_NONE        /* no name: the writer leaves the line out */
} amcik_provenance;

/* "name", "full", "none" in that order (for parsing and "did you mean"). */
extern const char *const amcik_provenance_names[3];

/* path as a written file names it under mode, into buf (size bytes, NUL
 * terminated, cut to fit): its file name; or its absolute path, symbolic
 * links resolved when it exists, else the current directory joined to it;
 * or "" for NONE.  "-" (standard input) stays "-". */
void amcik_provenance_name(char *buf, size_t size, const char *path, amcik_provenance mode);

#endif
