/*
 * output.h - the outputs of a run as one set: committed together or not at
 * all, and no temporary file outliving the process.
 *
 * A command registers its inputs and declares every output up front
 * (amcik_outset_input, amcik_outset_add), so that a bad path fails before
 * any work is done; writes each output through the FILE* it was given; and
 * ends with amcik_outset_commit() (or amcik_outset_abort() on failure).
 * Until the commit nothing reaches a destination: every output is staged.
 *
 *   - A regular file (new, or existing and to be replaced) is staged in a
 *     file in its destination's directory.  On Linux that file is opened
 *     with O_TMPFILE and has no name at all until the commit links it in,
 *     so nothing ever appears in the directory early and even SIGKILL
 *     leaves nothing behind; where the filesystem lacks O_TMPFILE (or /proc
 *     is not mounted) it is a named "DIR/.NAME.XXXXXX" (mkstemp), removed on
 *     abort and by amcik_outset_cleanup() from a signal handler.
 *   - A device, FIFO or socket, and standard output ("-"), are streams: they
 *     cannot be replaced, only written.  Their bytes are staged in an
 *     unlinked temporary file in tmpdir (not in memory: a clip can be
 *     100 MB), and copied to the destination at the commit.
 *
 * The commit: every staged output is flushed and checked; then the streams
 * are written, in the order they were added (a failure there - /dev/full,
 * a reader gone from a pipe - aborts every regular file: none is put in
 * place); then, with signals blocked, every regular file is moved onto its
 * destination by rename(2), so a reader sees either the old file or the
 * whole new one.  An existing file is never opened for writing, so never
 * truncated; a replaced file keeps its permission bits, a new one gets
 * 0666 less the umask.  What cannot be taken back: bytes already written
 * to a stream when a later stream fails.
 *
 * Paths: an output symlink is written through (its target is replaced,
 * the link stays).  Two outputs that are the same file (device and inode
 * when both exist, else the same path once its directory is resolved) are
 * refused (AMCIK_E_ARG), and so is "-" twice, and an output that is the
 * same file as an input; character devices (/dev/null, a terminal) may be
 * named several times, as writing to them twice loses nothing.  Among the
 * inputs, "-" (standard input) twice is refused, and so is the same FIFO
 * or socket twice: a stream can be read only once.  Messages name the
 * paths by the labels the caller gives ("-o", "--stats"):
 *   'x.amc' is given for both -o and --stats
 *   -o 'x.amc' and --stats './x.amc' are the same file
 *   '-' (standard input) is given for both -s and -m; it can be read only once
 *   -o: refusing to write over the input -m 'walk.amc'
 * Write errors read "PATH: write error: REASON" for every output, PATH
 * being "standard output" for "-".
 *
 * Signals: the set keeps no global state.  A CLI's handler for SIGINT,
 * SIGTERM, ... calls amcik_outset_cleanup() on the set it knows and then
 * ends the process; cleanup only unlinks named temporary files, which is
 * async-signal-safe.  Every change of which temporary files have names
 * happens with the catchable asynchronous signals blocked in the calling
 * thread, so a handler never sees half a change.  A SIGINT, SIGTERM,
 * SIGHUP, SIGQUIT or SIGPIPE pending when the regular files are about to be
 * moved into place aborts the commit instead.
 */
#ifndef AMCIK_OUTPUT_H
#define AMCIK_OUTPUT_H

#include <signal.h>
#include <stdio.h>
#include <sys/types.h>
#include "amcik/error.h"

/* The most inputs and the most outputs one set holds. */
#define AMCIK_OUTSET_MAX 16

/* Flags of amcik_outset_init. */
#define AMCIK_OUTSET_NAMED_TEMPS 1u   /* stage regular files under a visible name
                                       * (mkstemp) even where O_TMPFILE works:
                                       * the fallback, selectable for tests */

enum amcik_output_kind {
    AMCIK_OUTPUT_FILE = 1,     /* a regular file, new or replaced */
    AMCIK_OUTPUT_STREAM,       /* a device, FIFO or socket, written in place */
    AMCIK_OUTPUT_STDOUT        /* "-" */
};

typedef struct amcik_output {
    FILE *fp;                  /* write the output here */
    int kind;                  /* an amcik_output_kind */
    char label[32];            /* names the output in messages, e.g. "--stats" */
    char *path;                /* as given */
    /* The rest is the set's own. */
    char *dest;                /* FILE: the resolved destination */
    char *tmp;                 /* the staged file's name while it has one */
    volatile sig_atomic_t named;   /* tmp exists: cleanup must unlink it */
    int fd;                    /* the staged file, -1 when closed */
    int error;                 /* the first errno of a write to the staged file */
    int exists;                /* the destination existed when added */
    dev_t dev;                 /* ... and was this file */
    ino_t ino;
    mode_t mode;               /* its type and permission bits */
} amcik_output;

typedef struct amcik_input_path {
    char label[32];
    char *path;
    int exists, is_stdin;
    dev_t dev;
    ino_t ino;
    mode_t mode;
} amcik_input_path;

typedef struct amcik_outset {
    amcik_output out[AMCIK_OUTSET_MAX];
    int n_out;
    amcik_input_path in[AMCIK_OUTSET_MAX];
    int n_in;
    char tmpdir[256];          /* where streams are staged */
    unsigned flags;
    int broken_pipe;           /* the commit failed because a pipe's reader had
                                * gone (EPIPE): a CLI ends quietly with 141 */
} amcik_outset;

/* An empty set (on a new or released one).  tmpdir is where stream outputs
 * are staged (NULL or "": "/tmp"; a CLI passes $TMPDIR); flags are
 * AMCIK_OUTSET_* bits.  The set must stay where it is while it holds
 * outputs: their FILE*s refer into it. */
void amcik_outset_init(amcik_outset *set, const char *tmpdir, unsigned flags);

/* Registers an input, so that no output of the set is the same file.  path
 * NULL is ignored; "-" is standard input.  A path that does not exist is
 * not an error here (the reader reports it).  AMCIK_E_ARG for "-" twice or
 * the same stream twice, or an input that is already an output. */
int amcik_outset_input(amcik_outset *set, const char *label, const char *path, amcik_error *err);

/* Declares and stages an output; *fp is where to write it (NULL and
 * AMCIK_OK when path is NULL: an optional output not asked for).
 * AMCIK_E_ARG when it is the same file as an output or input of the set,
 * AMCIK_E_IO when it cannot be staged (a missing or read-only directory, a
 * read-only existing file, a directory): "PATH: cannot create output:
 * REASON".  More than AMCIK_OUTSET_MAX outputs is AMCIK_E_ARG. */
int amcik_outset_add(amcik_outset *set, const char *label, const char *path, FILE **fp,
                     amcik_error *err);

/* Flushes every staged output and reports the first write error as
 * "PATH: write error: REASON" (AMCIK_E_IO); AMCIK_OK when none failed.  A
 * writer that returned AMCIK_E_IO failed on one of these streams: this
 * gives its message in the set's words. */
int amcik_outset_check(amcik_outset *set, amcik_error *err);

/* Commits the set as described above, then releases it.  On failure no
 * regular-file output has been put in place (except when a rename fails
 * after others succeeded, which needs the directory to change under the
 * run) and no temporary file is left; set->broken_pipe tells an EPIPE. */
int amcik_outset_commit(amcik_outset *set, amcik_error *err);

/* Discards every output and releases the set; no destination is touched.
 * Safe on a released or committed set. */
void amcik_outset_abort(amcik_outset *set);

/* For a signal handler that is about to end the process: unlinks every
 * named temporary file of the set, and does nothing else (no close, no
 * free), so it is async-signal-safe.  The set must not be used afterwards
 * except to end the process. */
void amcik_outset_cleanup(const amcik_outset *set);

#endif
