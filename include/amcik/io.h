/*
 * io.h - whole-file reading and atomic output.
 *
 * Inputs are read whole into memory (the parsers then work on one buffer);
 * "-" means standard input.  Outputs go to a temporary file beside the
 * destination and are renamed into place only by amcik_out_commit(), so a
 * failed run leaves no partial file and never truncates an existing one;
 * "-" means standard output.
 */
#ifndef AMCIK_IO_H
#define AMCIK_IO_H

#include <stdio.h>
#include "amcik/error.h"

/* Reads path ("-" for stdin) into a new NUL-terminated buffer *data of *len
 * bytes (the NUL not counted); the caller frees it. */
int amcik_read_file(const char *path, char **data, size_t *len, amcik_error *err);

typedef struct amcik_out {
    FILE *fp;           /* write here */
    char path[4096];    /* destination, "-" for stdout */
    char tmp[4096];     /* temporary file, "" for stdout */
} amcik_out;

/* Opens an atomic output.  Refuses (AMCIK_E_ARG) a destination that is the
 * same file as any of the n_inputs input paths. */
int amcik_out_open(amcik_out *out, const char *path, const char *const *inputs,
                   int n_inputs, amcik_error *err);
/* Flushes, checks for write errors, closes and renames into place. */
int amcik_out_commit(amcik_out *out, amcik_error *err);
/* Closes and removes the temporary file; safe after commit or on a zeroed out. */
void amcik_out_abort(amcik_out *out);

#endif
