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

/* Reads path ("-" for stdin) into a new NUL-terminated buffer *data of *len
 * bytes (the NUL not counted); the caller frees it. */
int amcik_read_file(const char *path, char **data, size_t *len, amcik_error *err);

#endif
