/*
 * textout.h - text written in large blocks: the writers (AMC, BVH) format
 * their lines straight into one buffer, which goes to the FILE in blocks of
 * AMCIK_TEXTOUT_CAP bytes, instead of a stdio call per line or per value
 * (each of which takes the stream's lock and copies: a third of the time
 * of writing a clip, measured with callgrind).
 *
 * Usage: amcik_textout_open(), then amcik_textout_room() for at most
 * AMCIK_TEXTOUT_CAP bytes at a time (the line is formatted there and
 * amcik_textout_wrote() counts it) or amcik_textout_put() for bytes of any
 * length, then amcik_textout_close(), which flushes, frees and says whether
 * every write succeeded (the first failure stops the writing; later calls
 * do nothing).  Allocates once, in open.
 */
#ifndef AMCIK_TEXTOUT_H
#define AMCIK_TEXTOUT_H

#include <stddef.h>
#include <stdio.h>
#include "amcik/error.h"

#define AMCIK_TEXTOUT_CAP ((size_t)1 << 16)

typedef struct amcik_textout {
    FILE *out;
    char *buf;        /* AMCIK_TEXTOUT_CAP bytes */
    size_t len;       /* bytes in buf not yet written */
    int failed;       /* a write failed */
} amcik_textout;

/* AMCIK_E_NOMEM when the buffer cannot be had. */
int amcik_textout_open(amcik_textout *t, FILE *out, amcik_error *err);

/* Writes out the buffer; sets failed on a short write. */
void amcik_textout_flush(amcik_textout *t);

/* A pointer to n (<= AMCIK_TEXTOUT_CAP) free bytes, flushing first when
 * fewer are left. */
static inline char *amcik_textout_room(amcik_textout *t, size_t n)
{
    if (AMCIK_TEXTOUT_CAP - t->len < n)
        amcik_textout_flush(t);
    return t->buf + t->len;
}

/* Counts n bytes written at amcik_textout_room(). */
static inline void amcik_textout_wrote(amcik_textout *t, size_t n)
{
    t->len += n;
}

/* Appends n bytes of p (a long run goes to the FILE directly). */
void amcik_textout_put(amcik_textout *t, const void *p, size_t n);

/* Flushes, then the FILE too, frees the buffer; AMCIK_E_IO ("write error:
 * REASON") when any write failed. */
int amcik_textout_close(amcik_textout *t, amcik_error *err);

#endif
