/*
 * cli.h - what the subcommands share: exit codes, option parsing, error
 * reporting and the common loading steps.  Only the CLI (main.c, cmd_*.c,
 * cli.c) prints or exits; the library returns amcik_error records.
 */
#ifndef AMCIK_CLI_H
#define AMCIK_CLI_H

#include "amcik/amc.h"
#include "amcik/clip.h"
#include "amcik/error.h"
#include "amcik/frames.h"
#include "amcik/io.h"
#include "amcik/output.h"
#include "amcik/pool.h"
#include "amcik/provenance.h"
#include "amcik/skeleton.h"
#include "amcik/units.h"

#define AMCIK_VERSION "0.1.0"

/* Exit statuses, documented in man/amcik.1 (EXIT STATUS). */
enum amcik_exit {
    EXIT_OK = 0,
    EXIT_DIFFERENT = 1,   /* diff: differences beyond the tolerance */
    EXIT_USAGE = 2,
    EXIT_DATA = 3,        /* bad input data */
    EXIT_IO = 4,          /* I/O error (or out of memory) */
    EXIT_UNSOLVED = 5     /* solve --strict: a frame ended unreachable or not converged */
};

/* A run ended by signal sig (or, for SIGPIPE, by EPIPE on an output) exits
 * as a shell reports a process killed by it. */
#define EXIT_SIGNAL(sig) (128 + (sig))

/* -q, --quiet: a common option (cli_parse takes it for every command).
 * No warnings from the library, no progress, tables or remarks on stderr;
 * for check and diff, whose report is their only output, nothing on stdout
 * either: the exit status tells.  Errors are always printed. */
extern int cli_quiet;

typedef struct cli_cmd {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;     /* one line for amcik --help */
    const char *usage;       /* the full text of amcik help NAME */
} cli_cmd;

/* One option of a subcommand: --long / -s, with or without a value.  A value
 * option stores the argument in *value (the last one wins, unless list is set:
 * then each occurrence is appended by the command itself via repeat); a flag
 * sets *flag = 1. */
typedef struct cli_opt {
    const char *long_name;   /* without the dashes */
    char short_name;         /* 0 when none */
    const char **value;      /* value options */
    int *flag;               /* flags */
} cli_opt;

/* Parses argv[1..] of subcommand cmd: options anywhere, "--" ends them,
 * "--name=value" and "--name value" and "-s value" accepted, "-" is a
 * positional.  The common options (-q/--quiet; -h/--help is main's) are
 * taken for every command and need no entry in opts.  Positionals go to pos
 * (at most max_pos).  On a usage error it prints "amcik CMD: ..." (an
 * unknown option with the nearest known one: "did you mean '--threads'?")
 * and the usage hint and returns EXIT_USAGE; else 0. */
int cli_parse(const cli_cmd *cmd, int argc, char **argv, const cli_opt *opts, int n_opts,
              const char **pos, int max_pos, int *n_pos);

/* cli_parse, calling seen(ctx, opt, value) at every occurrence of one of
 * opts, in argv order (value NULL for a flag), for commands whose options
 * are steps applied in the order given (amcik edit).  A seen that returns
 * non-zero has printed a usage error: parsing stops with EXIT_USAGE. */
typedef int (*cli_seen_fn)(void *ctx, const cli_opt *opt, const char *value);
int cli_parse_each(const cli_cmd *cmd, int argc, char **argv, const cli_opt *opts, int n_opts,
                   const char **pos, int max_pos, int *n_pos, cli_seen_fn seen, void *ctx);

/* Prints "amcik: FILE:LINE:COL: message" to stderr and returns the exit
 * status for the error's code. */
int cli_report(const amcik_error *err);

/* Prints "amcik CMD: message" and a hint, returns EXIT_USAGE (cmd NULL:
 * "amcik: message" and the hint to amcik --help). */
int cli_usage_error(const cli_cmd *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The warning sink for library warnings: prints "amcik: warning: FILE:LINE:COL: message". */
void cli_warn(void *ctx, const amcik_error *w);

/* Parses an integer option value in [lo, hi]; prints a usage error. */
int cli_int(const cli_cmd *cmd, const char *opt, const char *text, long lo, long hi, long *out);
int cli_double(const cli_cmd *cmd, const char *opt, const char *text, double *out);

/* Parses a --units value (file, m, cm, mm, in) into *u; a usage error,
 * with the nearest unit, otherwise. */
int cli_units(const cli_cmd *cmd, const char *opt, const char *text, amcik_unit *u);

/* A usage error when unit u is not file and sk cannot say its length
 * unit (a BVH skeleton): what, e.g. "the statistics", would be a guess. */
int cli_units_known(const cli_cmd *cmd, const char *opt, amcik_unit u, const amcik_skeleton *sk,
                    const char *path);

/* Parses a --provenance value (name, full, none); a usage error otherwise. */
int cli_provenance(const cli_cmd *cmd, const char *text, amcik_provenance *p);
#define CLI_HELP_PROVENANCE \
    "      --provenance P    how the output names its input files: name (default:\n" \
    "                        file names, the same bytes from any folder), full\n" \
    "                        (absolute paths) or none\n"

/* Loads a skeleton; on failure reports and returns the exit status. */
int cli_load_skeleton(amcik_skeleton *sk, const char *path);

/* The option of every command that reads a motion: a clip cut inside a
 * frame is read as its complete frames, with a warning (amcik(1), INPUT). */
#define CLI_OPT_ALLOW_TRUNCATED(flag) {"allow-truncated", 0, NULL, (flag)}
#define CLI_HELP_ALLOW_TRUNCATED \
    "      --allow-truncated  a motion cut inside a frame: read its complete frames\n"

/* Parses an AMC motion already read against sk (it takes the text, as
 * amcik_amc_parse_text(), map 0 for amcik_read_file()'s, else
 * amcik_read_file_big()'s; warnings through cli_warn; allow_truncated as
 * the option); on failure reports and returns the exit status.  A clip is
 * loaded with cli_load_clip() below. */
int cli_parse_motion(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len, size_t map,
                     const char *path, int allow_truncated);

/* Loads a clip (clip.h): an AMC motion with its ASF skeleton (skel), or a
 * BVH clip alone (skel NULL), told apart by the motion's text or name;
 * warnings through cli_warn, allow_truncated as the option, for both
 * formats; *format (may be NULL) receives AMCIK_FORMAT_AMC or
 * AMCIK_FORMAT_BVH.  On failure reports ("amcik: FILE:LINE:COL: ...", the
 * --allow-truncated hint for a cut file) and returns the exit status: 2
 * for a BVH given an ASF or an AMC without one, 3 for bad data, 4 for I/O.
 * cli_parse_clip() takes text already read (and owns it from then on;
 * map: 0 for amcik_read_file()'s, else amcik_read_file_big()'s), for a
 * command that looked at it first. */
int cli_load_clip(amcik_skeleton *sk, amcik_motion *m, const char *skel, const char *motion,
                  int allow_truncated, int *format);
int cli_parse_clip(amcik_skeleton *sk, amcik_motion *m, const char *skel, char *text, size_t len,
                   size_t map, const char *motion, int allow_truncated, int *format);
/* The same, but an AMC motion into an index (amc.h: the text, frame
 * numbers and offsets, every value checked but none kept, for a solve that
 * reads its windows again: stream.h; on a pool of two threads or more, in
 * parts at once) with the same checks, warnings and messages; a BVH
 * clip is read whole (amcik_motion_is_index() tells them apart). */
int cli_index_clip(amcik_skeleton *sk, amcik_motion *m, const char *skel, const char *motion,
                   int allow_truncated, amcik_pool *pool, int *format);

/* Loads the skeleton of a rig for a retarget or a result: an ASF file, or
 * a BVH file (its skeleton; its motion into layout, whose hierarchy and
 * channel order a result on that skeleton is written in, see
 * amcik_bvh_adopt_layout).  *format (may be NULL): AMCIK_FORMAT_ASF or
 * AMCIK_FORMAT_BVH.  sk and layout are initialised by the call; release
 * both.  On failure reports and returns the exit status. */
int cli_load_rig(amcik_skeleton *sk, amcik_motion *layout, const char *path, int *format);

/* Parses a comma-separated list of bone names given to option opt into
 * bones[0 .. *n), in the order written; an unknown name (with a "did you
 * mean"), a repeat or more than max bones is a usage error (exit 2). */
int cli_bone_list(const cli_cmd *cmd, const char *opt, const amcik_skeleton *sk, const char *list,
                  int *bones, int max, int *n);

/* Parses a --frames value; reports and returns the exit status. */
int cli_frames(const cli_cmd *cmd, amcik_frameset *fs, const char *text);

/* A usage error when a --frames selection names frames the motion lacks
 * (the same rule as the script's frames). */
int cli_frames_inside(const cli_cmd *cmd, const amcik_frameset *fs, const amcik_motion *m);

/* The outputs of a run, as one output set (output.h) that the signal
 * handlers know about.  A command begins the set, registers its inputs and
 * declares its outputs before it reads or computes anything (so a bad path
 * fails at once), writes to the FILE*s it got, and ends the set:
 *
 *     amcik_outset set;
 *     FILE *out;
 *     cli_outputs_begin(&set);
 *     rc = cli_input(cmd, &set, "-m", motion);
 *     if (!rc) rc = cli_output(cmd, &set, "-o", out_path, &out);
 *     ... if (writer(out, &err) != AMCIK_OK) rc = cli_write_failed(&set, &err);
 *     return cli_outputs_end(&set, rc);
 *
 * Labels are what messages call the paths ("-o", "--stats", "A").  A NULL
 * path is skipped (an optional input or output not given; *fp = NULL).
 * cli_input and cli_output return 0, or print the problem and return the
 * exit status: 2 for the same file twice or an output over an input, 4 for
 * a path that cannot be written. */
void cli_outputs_begin(amcik_outset *set);
int cli_input(const cli_cmd *cmd, amcik_outset *set, const char *label, const char *path);
int cli_output(const cli_cmd *cmd, amcik_outset *set, const char *label, const char *path,
               FILE **fp);
/* The set begun with a clip's two inputs, "-s" skel (NULL for a BVH clip)
 * and "-m" motion: what most commands declare first.  Returns as
 * cli_input(). */
int cli_clip_inputs(const cli_cmd *cmd, amcik_outset *set, const char *skel, const char *motion);
/* Reports a writer's failure (err) and returns the exit status: an I/O
 * error on one of the set's streams in the set's words ("PATH: write error:
 * REASON"), anything else as it is. */
int cli_write_failed(amcik_outset *set, const amcik_error *err);
/* Commits the set when status is 0, else discards it; stops watching it;
 * returns the final exit status: status, 4 for a failed commit (reported
 * once), EXIT_SIGNAL(SIGPIPE) quietly when a pipe's reader had gone.  Safe
 * to call again (the set is then empty). */
int cli_outputs_end(amcik_outset *set, int status);

/* signals.c: installs the handlers of the signals that end a run (unless
 * ignored at start), and names the set they clean up (NULL: none). */
void cli_signals_install(void);
void cli_signals_watch(amcik_outset *set);

/* The command table (main.c). */
const cli_cmd *cli_find(const char *name);

/* The subcommands, one file each (cmd_NAME.c). */
extern const cli_cmd cli_cmd_info, cli_cmd_fk, cli_cmd_cat, cli_cmd_check, cli_cmd_solve,
    cli_cmd_diff, cli_cmd_contacts, cli_cmd_asf, cli_cmd_convert, cli_cmd_edit;
extern const cli_cmd cli_cmd_report, cli_cmd_plot;
#endif
