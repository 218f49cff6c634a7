/*
 * io.h - whole-file reading.
 *
 * Inputs are read whole into memory (the parsers then work on one buffer);
 * "-" means standard input.  Outputs are output.h's: a run's outputs as one
 * set, committed together or not at all.
 */
#ifndef AMCIK_IO_H
#define AMCIK_IO_H

#include <stdio.h>
#include "amcik/error.h"

/* The most bytes an input may have: 2 GiB.  An endless stream (a FIFO fed
 * by `yes`) ends in an error, not in a machine out of memory. */
#define AMCIK_READ_MAX ((size_t)1 << 31)

/* Reads path ("-" for stdin) into a new NUL-terminated buffer *data of *len
 * bytes (the NUL not counted); the caller frees it.  Input is text: the
 * read stops at the first NUL byte (AMCIK_E_DATA at its line and column,
 * so /dev/zero or /dev/urandom fail at once), at the magic bytes of a
 * compressed file (gzip, bzip2, xz, zstd, zip: AMCIK_E_DATA naming the
 * format and the command that decompresses it) and past AMCIK_READ_MAX
 * bytes (AMCIK_E_DATA).  On failure *data is NULL. */
int amcik_read_file(const char *path, char **data, size_t *len, amcik_error *err);

/* The same into memory that a large regular file gets in huge pages
 * (bigmem.h): *map is what amcik_read_free() needs (0 for malloc()
 * memory, which free() also releases). */
int amcik_read_file_big(const char *path, char **data, size_t *len, size_t *map, amcik_error *err);
void amcik_read_free(char *data, size_t map);

/* The same with another limit than AMCIK_READ_MAX (for tests). */
int amcik_read_file_max(const char *path, size_t max, char **data, size_t *len, amcik_error *err);

#endif
