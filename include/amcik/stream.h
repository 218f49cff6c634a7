/*
 * stream.h - the solve of an AMC clip as a pipeline: read, planned, solved
 * and written a few blocks at a time.
 *
 * amcik_solve_run() holds the whole clip three times over (the source, the
 * output, the targets and rows of every frame: about 5 KB a frame for a
 * CMU clip with four effectors, 6.8 times the file).  A command-line solve
 * needs none of that at once: its output goes to a file.  The stream keeps
 * the clip's text and values (its index, amc.h: 0.65 times the text more
 * for a CMU clip), 8 bytes per statistics row for the summary's percentile,
 * and a few slots of one block each (solve.h: the temporal scheme's
 * blocks); every block's lines are found in the text again, its targets
 * planned, its frames swept, joined to the block before, formatted and
 * written in turn, on every thread, so that planning and writing run in
 * parallel with the solve too.  The slots are sized once (bigmem.h).
 *
 * The bytes are amcik_solve_run()'s: the same AMC, the same statistics
 * rows, the same summary figures, for any thread count; what amcik-script(5)
 * and solve.h say holds unchanged.  The stream runs what a plain solve's
 * script asks (amcik_stream_supports): not the coherence passes, which
 * read the whole output of the pass before, nor frames: contacts, found on
 * the whole clip first.  The CLI leaves to amcik_solve_run() those, a
 * retarget, a BVH clip, --report (which reads the whole result back) and
 * --units (the rows converted before they are written).
 *
 * Errors are amcik_solve_run()'s and amcik_plan_from_script()'s, the same
 * messages: a target that is not a finite point (the first in script and
 * frame order, found by a second look at the clip once some block met one)
 * and a value the writer cannot write (the first in frame order).  The
 * outputs may then hold part of the run: the caller discards them (the
 * CLI's outputs are staged, output.h).
 */
#ifndef AMCIK_STREAM_H
#define AMCIK_STREAM_H

#include <stdio.h>
#include "amcik/solve.h"
#include "amcik/stats.h"

/* Whether amcik_solve_stream() runs sc (else amcik_solve_run() must). */
int amcik_stream_supports(const amcik_script *sc);

/* Solves sc over the clip of index (amcik_amc_index_with or
 * amcik_amc_load_index, read against sk) with o's threads, frames,
 * precision and progress, writing the AMC to amc and, when stats is not
 * NULL, the statistics CSV to it.  plan receives the plan's effectors
 * (names, chains, options; no targets: the caller releases it), rep the
 * report without rows (n_rows counts them), sum the per-constraint
 * summaries (sc->n_constraints of them). */
int amcik_solve_stream(const amcik_skeleton *sk, const amcik_script *sc,
                       const amcik_motion *index, const amcik_solve_options *o, FILE *amc,
                       FILE *stats, amcik_plan *plan, amcik_solve_report *rep,
                       amcik_constraint_summary *sum, amcik_error *err);

#endif
