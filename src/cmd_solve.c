/*
 * cmd_solve.c - `amcik solve`: the main job.  Loads the skeleton, the motion
 * and the constraint script, turns the script into per-frame targets
 * (plan.c), solves every frame (solve.c) and writes the edited AMC, the
 * per-frame statistics CSV and the summary JSON, each atomically, plus a
 * short table on stderr.
 */
#include "cli.h"
#include "amcik/script.h"
#include "amcik/solve.h"
#include "amcik/stats.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

typedef struct progress {
    double t0;
} progress;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void show_progress(void *ctx, long done, long total)
{
    progress *p = ctx;
    double dt = now() - p->t0, fps = dt > 0 ? (double)done / dt : 0;
    double left = fps > 0 ? (double)(total - done) / fps : 0;
    fprintf(stderr, "\ramcik: %ld/%ld frames, %.0f frames/s, %.1f s left   ", done, total, fps, left);
}

static int open_output(amcik_out *out, const char *path, const char *const *inputs, int n)
{
    amcik_error err;
    amcik_error_clear(&err);
    if (amcik_out_open(out, path, inputs, n, &err) != AMCIK_OK)
        return cli_report(&err);
    return 0;
}

typedef struct solve_args {
    const char *skel, *motion, *script, *out, *stats, *summary, *threads, *frames, *prec;
    int quiet, strict;
} solve_args;

static int write_outputs(const solve_args *a, const amcik_skeleton *sk, const amcik_plan *plan,
                         const amcik_motion *out_m, const amcik_solve_report *rep,
                         const amcik_constraint_summary *sum, int precision)
{
    const char *inputs[3] = {a->skel, a->motion, a->script};
    amcik_out o_amc = {0}, o_stats = {0}, o_sum = {0};
    amcik_error err;
    amcik_error_clear(&err);
    int rc = open_output(&o_amc, a->out, inputs, 3);
    if (!rc && a->stats)
        rc = open_output(&o_stats, a->stats, inputs, 3);
    if (!rc && a->summary)
        rc = open_output(&o_sum, a->summary, inputs, 3);
    if (!rc && amcik_amc_write(out_m, sk, o_amc.fp, precision, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc && a->stats && amcik_stats_write_csv(o_stats.fp, plan, rep, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc && a->summary &&
        amcik_stats_write_json(o_sum.fp, sk, plan, rep, sum, NULL, &err) != AMCIK_OK)
        rc = cli_report(&err);
    /* All or nothing: commit only when every output was written. */
    if (!rc)
        rc = cli_finish_output(&o_amc, 0);
    else
        amcik_out_abort(&o_amc);
    if (a->stats)
        rc = cli_finish_output(&o_stats, rc);
    if (a->summary)
        rc = cli_finish_output(&o_sum, rc);
    return rc;
}

static int check_args(solve_args *a, long *threads, long *precision)
{
    const cli_cmd *cmd = &cli_cmd_solve;
    if (!a->skel || !a->motion || !a->script)
        return cli_usage_error(cmd, "needs -s SKEL.asf, -m MOTION.amc and -c SCRIPT.yaml");
    int to_stdout = (strcmp(a->out, "-") == 0) + (a->stats && strcmp(a->stats, "-") == 0) +
                    (a->summary && strcmp(a->summary, "-") == 0);
    if (to_stdout > 1)
        return cli_usage_error(cmd, "only one of -o, --stats and --summary may be '-' (stdout)");
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    *threads = cores > 0 ? cores : 1;
    int rc = 0;
    if (a->threads && (rc = cli_int(cmd, "--threads", a->threads, 1, 256, threads)))
        return rc;
    *precision = 0;
    if (a->prec && (rc = cli_int(cmd, "--precision", a->prec, 1, 17, precision)))
        return rc;
    return 0;
}

static int run(int argc, char **argv)
{
    solve_args a = {0};
    a.out = "-";
    const cli_opt opts[] = {
        {"skeleton", 's', &a.skel, NULL},    {"motion", 'm', &a.motion, NULL},
        {"script", 'c', &a.script, NULL},    {"output", 'o', &a.out, NULL},
        {"stats", 0, &a.stats, NULL},        {"summary", 0, &a.summary, NULL},
        {"threads", 'j', &a.threads, NULL},  {"frames", 0, &a.frames, NULL},
        {"precision", 0, &a.prec, NULL},     {"quiet", 'q', NULL, &a.quiet},
        {"strict", 0, NULL, &a.strict},
    };
    const char *pos[1];
    int n_pos;
    long threads, precision;
    int rc = cli_parse(&cli_cmd_solve, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos,
                       0, &n_pos);
    if (rc || (rc = check_args(&a, &threads, &precision)))
        return rc;
    amcik_frameset fs;
    amcik_frameset_init(&fs);
    if (a.frames && (rc = cli_frames(&cli_cmd_solve, &fs, a.frames)))
        return rc;
    amcik_skeleton sk;
    amcik_motion src, out_m;
    amcik_script sc;
    amcik_plan plan;
    amcik_solve_report rep;
    amcik_constraint_summary *sum = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_motion_init(&src);
    amcik_motion_init(&out_m);
    amcik_script_init(&sc);
    amcik_plan_init(&plan);
    memset(&rep, 0, sizeof rep);
    rc = cli_load_skeleton(&sk, a.skel);
    if (!rc)
        rc = cli_load_motion(&src, &sk, a.motion);
    if (!rc && (amcik_script_load(&sc, a.script, &sk, &err) != AMCIK_OK ||
                amcik_script_check_motion(&sc, &src, &err) != AMCIK_OK ||
                amcik_plan_from_script(&plan, &sk, &sc, &src, &err) != AMCIK_OK))
        rc = cli_report(&err);
    progress pr = {now()};
    amcik_solve_options so = {(int)threads, a.frames ? &fs : NULL, NULL, &pr};
    if (!a.quiet && isatty(STDERR_FILENO))
        so.progress = show_progress;
    if (!rc && amcik_solve_run(&sk, &plan, &src, &out_m, &so, &rep, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (so.progress && !rc)
        fputc('\n', stderr);
    if (!rc) {
        sum = calloc((size_t)(plan.n_eff > 0 ? plan.n_eff : 1), sizeof *sum);
        if (!sum || amcik_stats_summarize(&plan, &rep, sum, &err) != AMCIK_OK)
            rc = cli_report(&err);
    }
    if (!rc)
        rc = write_outputs(&a, &sk, &plan, &out_m, &rep, sum, (int)precision);
    if (!rc && !a.quiet)
        amcik_stats_write_table(stderr, &plan, &rep, sum);
    if (!rc && a.strict && rep.status_count[AMCIK_IK_CONVERGED] != rep.frames_solved) {
        fprintf(stderr, "amcik: %ld of %ld solved frames did not converge (--strict)\n",
                rep.frames_solved - rep.status_count[AMCIK_IK_CONVERGED], rep.frames_solved);
        rc = EXIT_UNSOLVED;
    }
    free(sum);
    amcik_solve_report_release(&rep);
    amcik_plan_release(&plan);
    amcik_script_release(&sc);
    amcik_motion_release(&out_m);
    amcik_motion_release(&src);
    amcik_skeleton_release(&sk);
    amcik_frameset_release(&fs);
    return rc;
}

const cli_cmd cli_cmd_solve = {
    "solve", run, "IK over every frame driven by a constraint script",
    "Usage: amcik solve -s SKEL.asf -m MOTION.amc -c SCRIPT.yaml [-o OUT.amc]\n"
    "                   [--stats STATS.csv] [--summary SUMMARY.json] [--threads N]\n"
    "                   [--frames SEL] [--precision N] [--quiet] [--strict]\n"
    "\n"
    "Every frame: the script's active constraints become effector targets and one\n"
    "simultaneous IK solve moves their chains; the frame is written.  A frame with\n"
    "no active constraint is written unchanged, byte for byte, and in a changed\n"
    "frame only the changed bones' lines change.  See amcik-script(5).\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton\n"
    "  -m, --motion FILE     the AMC motion ('-' for stdin)\n"
    "  -c, --script FILE     the YAML constraint script\n"
    "  -o, --output FILE     the edited AMC (default '-', stdout)\n"
    "      --stats FILE      per-frame statistics CSV, one row per frame per constraint\n"
    "      --summary FILE    summary JSON\n"
    "  -j, --threads N       worker threads (default: the number of cores); the output\n"
    "                        is the same bytes for every N\n"
    "      --frames SEL      solve only these frames (e.g. 1-100,200); others unchanged\n"
    "      --precision N     significant digits of changed values (default 6)\n"
    "  -q, --quiet           no progress line and no summary table on stderr\n"
    "      --strict          exit 5 when any solved frame did not converge\n",
};
