/*
 * cmd_solve.c - `amcik solve`: the main job.  Loads the skeleton, the motion
 * and the constraint script, turns the script into per-frame targets
 * (plan.c), solves every frame (solve.c) and writes the edited AMC, the
 * per-frame statistics CSV and the summary JSON, each atomically, plus a
 * short table on stderr.
 *
 * With a retarget: section or --to TARGET.asf the plan comes from
 * retarget.c instead (the naive copy on the target skeleton plus follow,
 * pin and floor targets, the script's constraints on top), the output is
 * the target skeleton's AMC and the summary gains a "retarget" object;
 * --contacts writes the contacts found.  The script is then optional.
 *
 * A BVH clip (-m CLIP.bvh, no -s) is solved the same way and written as
 * BVH.  The result is written in the format of the skeleton it is on: the
 * source's for a solve, the target's for a retarget (a BVH rig's result in
 * that file's hierarchy and channel order); an -o naming the other format
 * is refused, since every figure describes the file written.
 *
 * --units converts the lengths of the statistics, the summary, the table
 * and the contacts CSV (the CSV header stays as stats.h fixes it; the
 * summary's "units" names the unit); the HTML report, which reads the
 * figures back with the motions, gets them in file units.  --provenance
 * says how the retarget's header and summary name the input files.
 *
 * A plain solve of an AMC clip (no retarget, no report, no --units, no
 * coherence passes, no frames: contacts) streams (stream.h): the motion is
 * indexed, not held, and the AMC and the statistics are written block by
 * block while the solve runs, in the same bytes; everything else reads the
 * whole clip and solves it with amcik_solve_run().
 */
#include "cli.h"
#include "report_inputs.h"
#include "amcik/bvh.h"
#include "amcik/retarget.h"
#include "amcik/script.h"
#include "amcik/solve.h"
#include "amcik/stats.h"
#include "amcik/contacts.h"
#include "amcik/stream.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* The progress line, on a terminal only: redrawn at most every
 * PROGRESS_INTERVAL seconds, with a rate and the time left once
 * PROGRESS_ESTIMATE seconds have gone by (earlier they are noise), and
 * erased before anything else is printed. */
#define PROGRESS_INTERVAL 0.1
#define PROGRESS_ESTIMATE 0.5

typedef struct progress {
    double t0;      /* when the solve started */
    double last;    /* the last redraw */
    int shown;      /* a line is on the terminal */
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
    double t = now(), dt = t - p->t0;
    if (p->shown && t - p->last < PROGRESS_INTERVAL)
        return;
    p->last = t;
    p->shown = 1;
    if (dt < PROGRESS_ESTIMATE || done <= 0) {
        fprintf(stderr, "\r\033[Kamcik: %ld/%ld frames", done, total);
        return;
    }
    double fps = (double)done / dt;
    fprintf(stderr, "\r\033[Kamcik: %ld/%ld frames, %.0f frames/s, %.1f s left", done, total, fps,
            (double)(total - done) / fps);
}

static void clear_progress(progress *p)
{
    if (p->shown)
        fputs("\r\033[K", stderr);
    p->shown = 0;
}

typedef struct solve_args {
    const char *skel, *motion, *script, *out, *stats, *summary, *threads, *frames, *prec;
    const char *to, *contacts, *report, *map, *units, *provenance;
    int quiet, strict, allow_truncated;
} solve_args;

/* What a retarget adds to the outputs; all NULL for a plain solve. */
typedef struct retarget_out {
    const amcik_retargeting *rt;
    const amcik_retarget_metrics *m;
    const char *json;          /* the summary's "retarget" member */
} retarget_out;

/* The run's outputs, declared before the work starts (cli.h). */
typedef struct solve_outputs {
    amcik_outset set;
    FILE *amc, *stats, *summary, *contacts, *report;
} solve_outputs;

static int open_outputs(solve_outputs *o, const solve_args *a)
{
    const cli_cmd *cmd = &cli_cmd_solve;
    int rc = cli_clip_inputs(cmd, &o->set, a->skel, a->motion);
    if (!rc)
        rc = cli_input(cmd, &o->set, "-c", a->script);
    if (!rc)
        rc = cli_input(cmd, &o->set, "--to", a->to);
    if (!rc)
        rc = cli_output(cmd, &o->set, a->out ? "-o" : "-o (default)", a->out ? a->out : "-",
                        &o->amc);
    if (!rc)
        rc = cli_output(cmd, &o->set, "--stats", a->stats, &o->stats);
    if (!rc)
        rc = cli_output(cmd, &o->set, "--summary", a->summary, &o->summary);
    if (!rc)
        rc = cli_output(cmd, &o->set, "--contacts", a->contacts, &o->contacts);
    if (!rc)
        rc = cli_output(cmd, &o->set, "--report", a->report, &o->report);
    return rc;
}

/* Writes every output (but the AMC and the statistics a stream wrote
 * already) and commits them together: all or nothing. */
static int write_outputs(solve_outputs *o, const amcik_skeleton *sk, const amcik_plan *plan,
                         const amcik_motion *out_m, const amcik_solve_report *rep,
                         const amcik_constraint_summary *sum, int precision,
                         const retarget_out *ro, const cli_solve_run *run, int streamed)
{
    amcik_error err;
    amcik_error_clear(&err);
    int rc = 0;
    if ((!streamed && amcik_clip_write(out_m, sk, o->amc, precision, &err) != AMCIK_OK) ||
        (!streamed && o->stats && amcik_stats_write_csv(o->stats, plan, rep, &err) != AMCIK_OK) ||
        (o->summary &&
         amcik_stats_write_json(o->summary, sk, plan, rep, sum, ro->json, &err) != AMCIK_OK) ||
        (o->contacts &&
         amcik_retarget_write_contacts_csv(o->contacts, ro->rt, ro->m, &err) != AMCIK_OK))
        rc = cli_write_failed(&o->set, &err);
    /* The report is one more output of the set: it reads the others back. */
    if (!rc && o->report)
        rc = cli_solve_report(o->report, &o->set, run);
    return cli_outputs_end(&o->set, rc);
}

/* The retarget's line of the stderr table, lengths in unit u. */
static void retarget_table(const amcik_retargeting *rt, const amcik_retarget_metrics *m,
                           const char *to, amcik_unit u)
{
    double L = rt->dst_sk->length_unit;
    char in[32] = "";
    if (u != AMCIK_UNIT_FILE)
        snprintf(in, sizeof in, " (lengths in %s)", amcik_unit_name(u));
#define U(x) amcik_unit_from_file((x), u, L)
    fprintf(stderr, "retarget onto %s, root scale %.4g: %d contacts; skate %.4g -> %.4g (%.2f%% less); "
                    "penetration %.3g -> %.3g; effectors within %g on >= %.2f%% of their frames; "
                    "feet lifted up to %.3g, root shifted up to %.3g%s\n",
            to, rt->root_scale, rt->contacts.n, U(m->skate_total_naive),
            U(m->skate_total_result), 100 * m->skate_cut, U(m->penetration_max_naive),
            U(m->penetration_max_result), U(AMCIK_RETARGET_REACH_TOL), 100 * m->within_min,
            U(rt->lift_max), U(rt->root_shift_max), in);
#undef U
}

/* The report's rows with their lengths (targets, achieved points, errors)
 * in unit u, a copy into out that amcik_solve_report_release() frees. */
static int report_in_units(amcik_solve_report *out, const amcik_solve_report *rep, amcik_unit u,
                           double length_unit)
{
    *out = *rep;
    out->rows = malloc((size_t)(rep->n_rows > 0 ? rep->n_rows : 1) * sizeof *out->rows);
    out->rows_map = 0;
    if (!out->rows) {
        memset(out, 0, sizeof *out);
        return cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    }
    for (long i = 0; i < rep->n_rows; i++) {
        amcik_solve_row *r = &out->rows[i];
        *r = rep->rows[i];
        for (int d = 0; d < 3; d++) {
            r->target[d] = amcik_unit_from_file(r->target[d], u, length_unit);
            r->achieved[d] = amcik_unit_from_file(r->achieved[d], u, length_unit);
        }
        r->error_before = amcik_unit_from_file(r->error_before, u, length_unit);
        r->error_after = amcik_unit_from_file(r->error_after, u, length_unit);
    }
    return 0;
}

/* The summary's extra members: the unit, then the retarget's, as a new
 * string. */
static char *summary_extra(amcik_unit u, const char *retarget_json)
{
    const char *name = amcik_unit_name(u);
    size_t n = strlen(name) + (retarget_json ? strlen(retarget_json) : 0) + 32;
    char *s = malloc(n);
    if (s)
        snprintf(s, n, "\"units\": \"%s\"%s%s", name, retarget_json ? ",\n  " : "",
                 retarget_json ? retarget_json : "");
    return s;
}

static int check_args(solve_args *a, long *threads, long *precision, amcik_unit *units,
                      amcik_provenance *prov)
{
    const cli_cmd *cmd = &cli_cmd_solve;
    if (!a->motion || (!a->script && !a->to))
        return cli_usage_error(cmd, "needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH "
                                    "clip) and -c SCRIPT.yaml (or --to TARGET)");
    if (a->map && strcmp(a->map, "auto") && strcmp(a->map, "names"))
        return cli_usage_error(cmd, "--map must be auto or names, not '%s'", a->map);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    *threads = cores > 0 ? cores : 1;
    int rc = 0;
    if (a->threads && (rc = cli_int(cmd, "--threads", a->threads, 1, 256, threads)))
        return rc;
    *precision = 0;
    if (a->prec && (rc = cli_int(cmd, "--precision", a->prec, 1, 17, precision)))
        return rc;
    *units = AMCIK_UNIT_FILE;
    if (a->units && (rc = cli_units(cmd, "--units", a->units, units)))
        return rc;
    *prov = AMCIK_PROVENANCE_NAME;
    if (a->provenance && (rc = cli_provenance(cmd, a->provenance, prov)))
        return rc;
    return 0;
}

static int run(int argc, char **argv)
{
    solve_args a = {0};
    const cli_opt opts[] = {
        {"skeleton", 's', &a.skel, NULL},    {"motion", 'm', &a.motion, NULL},
        {"script", 'c', &a.script, NULL},    {"output", 'o', &a.out, NULL},
        {"stats", 0, &a.stats, NULL},        {"summary", 0, &a.summary, NULL},
        {"threads", 'j', &a.threads, NULL},  {"frames", 0, &a.frames, NULL},
        {"precision", 0, &a.prec, NULL},     {"strict", 0, NULL, &a.strict},
        {"to", 0, &a.to, NULL},              {"contacts", 0, &a.contacts, NULL},
        {"report", 0, &a.report, NULL},      {"units", 0, &a.units, NULL},
        {"provenance", 0, &a.provenance, NULL}, CLI_OPT_ALLOW_TRUNCATED(&a.allow_truncated),
        {"map", 0, &a.map, NULL},
    };
    const char *pos[1];
    int n_pos;
    long threads, precision;
    amcik_unit units;
    amcik_provenance prov;
    int rc = cli_parse(&cli_cmd_solve, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos,
                       0, &n_pos);
    if (rc || (rc = check_args(&a, &threads, &precision, &units, &prov)))
        return rc;
    a.quiet = cli_quiet;
    amcik_frameset fs;
    amcik_frameset_init(&fs);
    if (a.frames && (rc = cli_frames(&cli_cmd_solve, &fs, a.frames)))
        return rc;
    solve_outputs outs;
    if ((rc = open_outputs(&outs, &a))) {
        cli_outputs_end(&outs.set, rc);
        amcik_frameset_release(&fs);
        return rc;
    }
    amcik_skeleton sk, dst;
    amcik_motion src, out_m, layout;
    amcik_script sc;
    amcik_plan plan;
    amcik_retargeting rt;
    amcik_retarget_metrics rm;
    amcik_solve_report rep, rep_u;
    amcik_constraint_summary *sum = NULL, *sum_u = NULL;
    amcik_error err;
    char *rjson = NULL, *rjson_u = NULL, *extra = NULL, *extra_u = NULL;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    amcik_skeleton_init(&dst);
    amcik_motion_init(&src);
    amcik_motion_init(&out_m);
    amcik_motion_init(&layout);
    amcik_script_init(&sc);
    amcik_plan_init(&plan);
    amcik_retarget_init(&rt);
    memset(&rm, 0, sizeof rm);
    memset(&rep, 0, sizeof rep);
    memset(&rep_u, 0, sizeof rep_u);
    int src_format = 0, dst_format = 0;
    /* The threads, started before the reading that the first of them shares. */
    amcik_pool *pool = NULL;
    if (amcik_pool_new(&pool, (int)threads, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc)
        rc = cli_index_clip(&sk, &src, a.skel, a.motion, a.allow_truncated, pool, &src_format);
    if (!rc && a.frames)
        rc = cli_frames_inside(&cli_cmd_solve, &fs, &src);
    if (!rc && a.script && (amcik_script_load(&sc, a.script, &sk, &err) != AMCIK_OK ||
                            amcik_script_check_motion(&sc, &src, &err) != AMCIK_OK))
        rc = cli_report(&err);
    if (!rc && a.map)
        sc.retarget.map_mode = strcmp(a.map, "auto") == 0 ? AMCIK_MAP_AUTO : AMCIK_MAP_NAMES;
    /* A plain solve of an AMC clip streams; the rest needs the whole clip. */
    int retarget = a.to || sc.retarget.present;
    int streamed = !rc && amcik_motion_is_index(&src) && !retarget && !a.report &&
                   units == AMCIK_UNIT_FILE && amcik_stream_supports(&sc);
    if (!rc && amcik_motion_is_index(&src) && !streamed) {
        amcik_amc_read_options ro_opt = {NULL, NULL, a.allow_truncated, NULL, 0};
        if (amcik_amc_index_complete(&src, &sk, &ro_opt, &err) != AMCIK_OK)
            rc = cli_report(&err);
    }
    /* frames: contacts, found on the source as amcik contacts finds them
     * (and before a retarget maps the constraints onto its target). */
    if (!rc && amcik_script_resolve_contacts(&sc, &sk, &src, cli_warn, NULL, &err) != AMCIK_OK)
        rc = cli_report(&err);
    /* Which skeleton, plan and starting motion the solve works on. */
    const amcik_skeleton *solve_sk = &sk;
    const amcik_plan *solve_plan = &plan;
    const char *to = a.to ? a.to : sc.retarget.to;
    if (!rc && retarget && !to[0])
        rc = cli_usage_error(&cli_cmd_solve, "the script's retarget: section has no 'to'; "
                                             "give one there or --to TARGET.asf");
    if (!rc && !retarget && a.contacts)
        rc = cli_usage_error(&cli_cmd_solve, "--contacts needs a retarget (--to or a retarget: "
                                             "section)");
    if (!rc && !retarget && a.map)
        rc = cli_usage_error(&cli_cmd_solve, "--map needs a retarget (--to or a retarget: "
                                             "section)");
    if (!rc && retarget && !a.to)
        rc = cli_input(&cli_cmd_solve, &outs.set, "the script's retarget: to", to);
    if (!rc && retarget)
        rc = cli_load_rig(&dst, &layout, to, &dst_format);
    int result_bvh = retarget ? dst_format == AMCIK_FORMAT_BVH : src_format == AMCIK_FORMAT_BVH;
    int named = a.out ? amcik_format_of_path(a.out) : AMCIK_FORMAT_NONE;
    if (!rc && (named == AMCIK_FORMAT_AMC || named == AMCIK_FORMAT_BVH) &&
        (named == AMCIK_FORMAT_BVH) != result_bvh)
        rc = cli_usage_error(&cli_cmd_solve, "-o '%s': the result is on %s skeleton, so it is "
                             "written as %s (every figure describes that file); name it .%s, and "
                             "use amcik convert for %s", a.out,
                             retarget ? "the target's" : "the clip's", result_bvh ? "BVH" : "AMC",
                             result_bvh ? "bvh" : "amc", result_bvh ? "AMC" : "BVH");
    if (!rc && retarget) {
        amcik_retarget_options ropt;
        amcik_retarget_options_default(&ropt);
        ropt.source_motion = a.motion;
        ropt.source_skeleton = a.skel ? a.skel : a.motion;
        ropt.target_skeleton = to;
        ropt.producer = "amcik " AMCIK_VERSION;
        ropt.rotations = src_format == AMCIK_FORMAT_BVH || dst_format == AMCIK_FORMAT_BVH;
        ropt.warn = cli_warn;
        ropt.provenance = prov;
        if (!rc && amcik_retarget_prepare(&rt, &sk, &src, &dst, &sc, &ropt, &err) != AMCIK_OK)
            rc = cli_report(&err);
        solve_sk = &dst;
        solve_plan = &rt.plan;
    } else if (!rc && !streamed && amcik_plan_from_script(&plan, &sk, &sc, &src, &err) != AMCIK_OK) {
        rc = cli_report(&err);
    }
    if (!rc)
        rc = cli_units_known(&cli_cmd_solve, "--units", units, solve_sk, retarget ? to : a.skel);
    progress pr = {now(), 0, 0};
    amcik_solve_options so = {.threads = (int)threads, .frames = a.frames ? &fs : NULL,
                              .progress_ctx = &pr, .precision = (int)precision, .pool = pool};
    if (!a.quiet && isatty(STDERR_FILENO))
        so.progress = show_progress;
    if (!rc && streamed) {
        sum = calloc((size_t)(sc.n_constraints > 0 ? sc.n_constraints : 1), sizeof *sum);
        int solved = sum ? amcik_solve_stream(&sk, &sc, &src, &so, outs.amc, outs.stats, &plan, &rep,
                                              sum, &err)
                         : amcik_fail(&err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        clear_progress(&pr);
        if (solved != AMCIK_OK)
            rc = cli_write_failed(&outs.set, &err);
    } else if (!rc) {
        int solved = retarget ? amcik_retarget_solve(&rt, &so, &out_m, &rep, &err)
                              : amcik_solve_run(&sk, &plan, &src, &out_m, &so, &rep, &err);
        clear_progress(&pr);
        /* A retarget onto a BVH rig is written in the rig's own file layout. */
        if (solved == AMCIK_OK && retarget && result_bvh)
            solved = amcik_bvh_adopt_layout(&out_m, &layout, &err);
        if (solved != AMCIK_OK)
            rc = cli_report(&err);
        if (!rc) {
            sum = calloc((size_t)(solve_plan->n_eff > 0 ? solve_plan->n_eff : 1), sizeof *sum);
            if (!sum || amcik_stats_summarize(solve_plan, &rep, sum, &err) != AMCIK_OK)
                rc = cli_report(&err);
        }
    }
    /* The solving is done: the threads leave while the outputs are written. */
    amcik_pool_stop(pool);
    if (!rc && retarget && (amcik_retarget_evaluate(&rt, &out_m, &rep, &rm, &err) != AMCIK_OK ||
                            amcik_retarget_summary_json(&rt, &rm, &rjson, &err) != AMCIK_OK))
        rc = cli_report(&err);
    /* The figures written and shown, in --units; the report's in file units. */
    const amcik_solve_report *rep_out = &rep;
    const amcik_constraint_summary *sum_out = sum;
    if (!rc && units != AMCIK_UNIT_FILE) {
        rc = report_in_units(&rep_u, &rep, units, solve_sk->length_unit);
        sum_u = rc ? NULL : calloc((size_t)(solve_plan->n_eff > 0 ? solve_plan->n_eff : 1),
                                   sizeof *sum_u);
        if (!rc && (!sum_u || amcik_stats_summarize(solve_plan, &rep_u, sum_u, &err) != AMCIK_OK))
            rc = cli_report(&err);
        rt.units = units;
        if (!rc && retarget && amcik_retarget_summary_json(&rt, &rm, &rjson_u, &err) != AMCIK_OK)
            rc = cli_report(&err);
        rep_out = &rep_u;
        sum_out = sum_u;
    }
    if (!rc && (!(extra = summary_extra(AMCIK_UNIT_FILE, rjson)) ||
                !(extra_u = summary_extra(units, rjson_u ? rjson_u : rjson))))
        rc = cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    retarget_out ro = {retarget ? &rt : NULL, retarget ? &rm : NULL, extra_u};
    cli_solve_run report_run = {a.skel ? a.skel : a.motion, a.motion, a.script,
                                retarget ? to : NULL, a.out, a.stats,
                                a.summary, &sk, &src, solve_sk, &out_m, (int)precision,
                                solve_plan, &rep, sum, extra, retarget ? &rt : NULL};
    if (!rc)
        rc = write_outputs(&outs, solve_sk, solve_plan, &out_m, rep_out, sum_out, (int)precision,
                           &ro, &report_run, streamed);
    else
        cli_outputs_end(&outs.set, rc);
    if (!rc && !a.quiet) {
        amcik_stats_write_table(stderr, solve_plan, rep_out, sum_out);
        if (units != AMCIK_UNIT_FILE)
            fprintf(stderr, "(errors in %s)\n", amcik_unit_name(units));
        if (retarget)
            retarget_table(&rt, &rm, to, units);
    }
    /* Frames that did not converge are said in every status, exit 0 unless
     * --strict: a batch decides what they mean. */
    char statuses[160];
    long unsolved = rc ? 0 : amcik_stats_unsolved(statuses, sizeof statuses, &rep);
    if (unsolved > 0 && (a.strict || !a.quiet))
        fprintf(stderr, "amcik: %ld of %ld solved frames did not converge%s: %s\n", unsolved,
                rep.frames_solved, a.strict ? " (--strict)" : "", statuses);
    if (unsolved > 0 && a.strict)
        rc = EXIT_UNSOLVED;
    free(extra);
    free(extra_u);
    free(rjson);
    free(rjson_u);
    free(sum);
    free(sum_u);
    amcik_retarget_metrics_release(&rm);
    amcik_solve_report_release(&rep_u);
    amcik_solve_report_release(&rep);
    amcik_retarget_release(&rt);
    amcik_plan_release(&plan);
    amcik_script_release(&sc);
    amcik_motion_release(&out_m);
    amcik_motion_release(&layout);
    amcik_motion_release(&src);
    amcik_skeleton_release(&dst);
    amcik_skeleton_release(&sk);
    amcik_frameset_release(&fs);
    amcik_pool_free(pool);
    return rc;
}

const cli_cmd cli_cmd_solve = {
    "solve", run, "IK over every frame driven by a constraint script",
    "Usage: amcik solve -s SKEL.asf -m MOTION.amc -c SCRIPT.yaml [-o OUT.amc]\n"
    "       amcik solve -m CLIP.bvh -c SCRIPT.yaml [-o OUT.bvh]\n"
    "       amcik solve [-s SKEL.asf] -m MOTION --to TARGET.asf|RIG.bvh [-c SCRIPT]\n"
    "                   [--stats STATS.csv] [--summary SUMMARY.json] [--threads N]\n"
    "                   [--frames SEL] [--precision N] [--quiet] [--strict]\n"
    "                   [--map auto|names] [--contacts CONTACTS.csv] [--report HTML]\n"
    "                   [--units file|m|cm|mm|in] [--provenance name|full|none]\n"
    "\n"
    "Every frame: the script's active constraints become effector targets and one\n"
    "simultaneous IK solve moves their chains; the frame is written.  A frame with\n"
    "no active constraint is written unchanged, byte for byte, and in a changed\n"
    "frame only the changed bones' lines (a BVH frame: their values) change.  See\n"
    "amcik-script(5).  The result is written in the format of the skeleton it is\n"
    "on: a BVH clip's solve as BVH, a retarget onto a BVH rig in that rig's\n"
    "hierarchy; an -o named for the other format is refused (amcik convert).\n"
    "\n"
    "Retargeting (a retarget: section, or --to): the motion is copied onto the\n"
    "target skeleton (ASF, or a BVH file's), the root's path scaled; the follow\n"
    "effectors track the scaled source, every foot contact found on the source is\n"
    "pinned, the feet stay above the floor, and the script's own constraints apply\n"
    "on top.  Bones match by name, or by body part with --map auto (other naming\n"
    "conventions and topologies: CMU, Mixamo, ...).  The summary gains a\n"
    "\"retarget\" object (skate and penetration, naive copy vs result; reach).\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton (AMC motions only)\n"
    "  -m, --motion FILE     the AMC motion or BVH clip ('-' for stdin)\n"
    "  -c, --script FILE     the YAML constraint script (optional with --to)\n"
    "  -o, --output FILE     the edited motion (default '-', stdout)\n"
    "      --stats FILE      per-frame statistics CSV, one row per frame per constraint\n"
    "      --summary FILE    summary JSON\n"
    "  -j, --threads N       worker threads (default: the number of cores); the output\n"
    "                        is the same bytes for every N\n"
    "      --frames SEL      solve only these frames (e.g. 1-100,200); others unchanged\n"
    "      --precision N     significant digits of changed values (default 6); the solve\n"
    "                        finishes in them and every figure describes the values\n"
    "                        written (a line gets more digits where a converged\n"
    "                        constraint needs them)\n"
    "  -q, --quiet           no progress line and no summary table on stderr\n"
    "      --strict          exit 5 when any solved frame did not converge (without it\n"
    "                        such frames are counted on stderr and the exit is 0)\n"
    "      --to FILE         retarget onto this ASF or BVH rig (overrides the script's\n"
    "                        retarget: to; without -c, a retarget with every default)\n"
    "      --map NAME        how bones match: names (default) or auto (by body part\n"
    "                        and side; overrides the script's retarget: map name)\n"
    "      --contacts FILE   the contacts found and pinned, as CSV (with a retarget)\n"
    "      --report FILE     the HTML report of the run (see amcik report)\n"
    "      --units U         lengths of the statistics, summary, table and contacts in U:\n"
    "                        file (default: the skeleton's own), m, cm, mm or in\n"
    CLI_HELP_PROVENANCE
    CLI_HELP_ALLOW_TRUNCATED,
};
