/*
 * error.h - the error record every fallible amcik call fills.
 *
 * Errors are values: a call returns AMCIK_OK (0) or a negative AMCIK_E_* code
 * and, on failure, fills a caller-provided amcik_error with the file, the
 * 1-based line and column, a message and, where known, the offending line.
 * The record holds no pointers and is never allocated, so even running out
 * of memory can be reported.  Nothing in the library prints; the CLI formats
 * the record with amcik_error_format() as "FILE:LINE:COL: message".
 *
 * Message style (after git): lowercase, no final period, the subject quoted:
 *   bone 'lfemur' has 2 values but its dof lists 3
 */
#ifndef AMCIK_ERROR_H
#define AMCIK_ERROR_H

#include <stddef.h>

enum amcik_status {
    AMCIK_OK = 0,
    AMCIK_E_DATA = -1,   /* the input is malformed or inconsistent (exit 3) */
    AMCIK_E_IO = -2,     /* a file could not be read or written (exit 4) */
    AMCIK_E_NOMEM = -3,  /* out of memory (exit 4) */
    AMCIK_E_ARG = -4     /* a caller passed an invalid argument (exit 2) */
};

typedef struct amcik_error {
    int code;            /* AMCIK_OK or an AMCIK_E_* value */
    char path[256];      /* the file, "-" for stdin, "" when none */
    long line, column;   /* 1-based; 0 when not applicable */
    char msg[256];
    char context[96];    /* the offending line, possibly truncated, or "" */
} amcik_error;

/* A warning sink: the library reports recoverable oddities (an unknown ASF
 * keyword, say) through it instead of printing.  May be NULL. */
typedef void (*amcik_warn_fn)(void *ctx, const amcik_error *warning);

void amcik_error_clear(amcik_error *err);

/* Fills err (which may be NULL) and returns code, so that a failing path
 * reads `return amcik_fail(err, AMCIK_E_DATA, path, line, col, "...", ...);`.
 * path may be NULL. */
int amcik_fail(amcik_error *err, int code, const char *path, long line,
               long column, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

/* Copies the text of the offending line (up to its end of line) into
 * err->context, truncated to fit. */
void amcik_error_set_context(amcik_error *err, const char *line, size_t len);

/* Writes "PATH:LINE:COL: MSG" (parts that are unset left out) into buf, NUL
 * terminated; returns the length it would have had, like snprintf. */
size_t amcik_error_format(const amcik_error *err, char *buf, size_t size);

/* A token of n bytes (not NUL-terminated) made fit for a message: copied
 * whole, or cut with "..." when long.  Returned by value so that several can
 * stand in one printf. */
typedef struct amcik_shown {
    char s[48];
} amcik_shown;
amcik_shown amcik_show(const char *s, size_t n);

/* The closest of n candidate names to name, or NULL when none is close
 * enough to be a plausible typo ("did you mean ...?").  Closeness is the
 * optimal string alignment distance (insertions, deletions, substitutions
 * and swaps of neighbours, one edit each), case-insensitive matches first:
 * "rhnad" finds "rhand", "LThumb" finds "lthumb", "slove" finds "solve".
 * Accepted: one edit for names of up to 3 characters, else up to a third
 * of the name and at least 2.  Ties go to the fewest edits with case
 * counted, then to the first candidate.  Names of 128 bytes or more never
 * match.  The candidates are NUL-terminated strings at first,
 * first + stride, ... so that a name field inside an array of structs can
 * be searched in place. */
const char *amcik_nearest_name(const char *name, const char *first, size_t n,
                               size_t stride);

/* The same over an array of n string pointers (NULL entries skipped): the
 * command and option tables of the CLI. */
const char *amcik_nearest_of(const char *name, const char *const *names, size_t n);

#endif
