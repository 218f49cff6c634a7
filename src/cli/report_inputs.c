/*
 * report_inputs.c - what `amcik report` and `amcik plot` share (their
 * options, loading the files into an amcik_report_input), and the hook
 * that lets `amcik solve --report` write the report of its own run.
 *
 * The solve hook reads back what the run wrote: the result AMC, the
 * statistics CSV and the summary are written to memory exactly as to
 * their files and parsed with the same readers, so the report of a solve
 * shows the same numbers as `amcik report` on its output files.
 */
#include "report_inputs.h"
#include "amcik/anatomy.h"
#include "amcik/bvh.h"

#include <stdlib.h>
#include <string.h>

void cli_report_init(cli_report_data *d)
{
    memset(d, 0, sizeof *d);
    amcik_skeleton_init(&d->sk);
    amcik_skeleton_init(&d->res_sk);
    amcik_motion_init(&d->m);
    amcik_motion_init(&d->res);
    amcik_stats_table_init(&d->stats);
    amcik_json_init(&d->summary);
    amcik_script_init(&d->sc);
    amcik_report_init(&d->report);
}

void cli_report_release(cli_report_data *d)
{
    amcik_report_release(&d->report);
    amcik_script_release(&d->sc);
    amcik_json_release(&d->summary);
    amcik_stats_table_release(&d->stats);
    amcik_motion_release(&d->res);
    amcik_motion_release(&d->m);
    amcik_skeleton_release(&d->res_sk);
    amcik_skeleton_release(&d->sk);
    free(d->feet);
    d->feet = NULL;
}

/* A threshold option: "auto" or a number (> 0 unless any_sign). */
static int threshold(const cli_cmd *cmd, const char *opt, const char *text, int any_sign,
                     int *is_auto, double *v)
{
    if (strcmp(text, "auto") == 0) {
        *is_auto = 1;
        return 0;
    }
    int rc = cli_double(cmd, opt, text, v);
    if (rc)
        return rc;
    if (!any_sign && !(*v > 0))
        return cli_usage_error(cmd, "option '%s' needs 'auto' or a number > 0, not '%s'", opt, text);
    *is_auto = 0;
    return 0;
}

/* The feet: --feet, else the script's retarget feet, else the toes (or
 * feet) the bones' names say (amcik_anatomy_feet: ltoes rtoes on CMU's). */
static int pick_feet(const cli_cmd *cmd, const cli_report_args *a, cli_report_data *d)
{
    const amcik_skeleton *sk = &d->sk;
    d->feet = malloc((size_t)sk->n_bones * sizeof *d->feet);
    if (!d->feet)
        return cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    d->n_feet = 0;
    if (a->feet) {
        int rc = cli_bone_list(cmd, "--feet", sk, a->feet, d->feet, sk->n_bones, &d->n_feet);
        for (int i = 0; i < d->n_feet && !rc; i++)
            if (d->feet[i] == 0)
                rc = cli_usage_error(cmd, "--feet: 'root' is not a bone below the root");
        return rc;
    }
    if (d->sc.retarget.present) {
        memcpy(d->feet, d->sc.retarget.feet, (size_t)d->sc.retarget.n_feet * sizeof *d->feet);
        d->n_feet = d->sc.retarget.n_feet;
        return 0;
    }
    d->n_feet = amcik_anatomy_feet(sk, d->feet, sk->n_bones < 2 ? sk->n_bones : 2);
    return 0;
}

static int contact_options(const cli_cmd *cmd, const cli_report_args *a, amcik_contact_params *cp)
{
    int rc = 0;
    long v;
    if (a->floor && (rc = threshold(cmd, "--floor", a->floor, 1, &cp->floor_auto, &cp->floor)))
        return rc;
    if (a->height && (rc = threshold(cmd, "--height", a->height, 0, &cp->height_auto, &cp->height)))
        return rc;
    if (a->speed && (rc = threshold(cmd, "--speed", a->speed, 0, &cp->speed_auto, &cp->speed)))
        return rc;
    if (a->min_frames && !(rc = cli_int(cmd, "--min-frames", a->min_frames, 1, 1000000, &v)))
        cp->min_frames = (int)v;
    return rc;
}

int cli_report_inputs(const cli_cmd *cmd, amcik_outset *set, const cli_report_args *a)
{
    const char *label[7] = {"-s", "-m", "--compare", "--to", "--stats", "--summary", "-c"};
    const char *path[7] = {a->skel, a->motion, a->compare, a->to, a->stats, a->summary, a->script};
    int rc = 0;
    for (int i = 0; i < 7 && !rc; i++)
        rc = cli_input(cmd, set, label[i], path[i]);
    return rc;
}

int cli_report_load(const cli_cmd *cmd, const cli_report_args *a, cli_report_data *d)
{
    amcik_error err;
    amcik_error_clear(&err);
    cli_report_init(d);
    if (!a->motion)
        return cli_usage_error(cmd, "needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH "
                                    "clip)");
    if (a->to && !a->compare)
        return cli_usage_error(cmd, "--to needs --compare RESULT.amc (the motion on that skeleton)");
    long channels = 0, sheet = 0;
    int rc = 0;
    if (a->channels && strcmp(a->channels, "all") == 0)
        channels = -1;
    else if (a->channels && (rc = cli_int(cmd, "--channels", a->channels, 1, 10000, &channels)))
        return rc;
    if (a->sheet_frames && (rc = cli_int(cmd, "--sheet-frames", a->sheet_frames, 1, 64, &sheet)))
        return rc;
    amcik_contact_params cp;
    amcik_contact_params_default(&cp);
    rc = cli_load_clip(&d->sk, &d->m, a->skel, a->motion, a->allow_truncated, NULL);
    if (!rc && a->script && amcik_script_load(&d->sc, a->script, &d->sk, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc && d->sc.retarget.present)
        amcik_contact_params_from_thresholds(&cp, &d->sc.retarget.contacts);
    if (!rc)
        rc = contact_options(cmd, a, &cp);
    if (!rc)
        rc = pick_feet(cmd, a, d);
    /* The result: a BVH clip on its own skeleton, or an AMC motion on --to's
     * (an ASF, or a BVH rig's hierarchy), else on the source's. */
    const amcik_skeleton *res_sk = &d->sk;
    char *text = NULL;
    size_t len = 0, map = 0;
    if (!rc && a->compare && amcik_read_file_big(a->compare, &text, &len, &map, &err) != AMCIK_OK)
        rc = cli_report(&err);
    int res_bvh = text && (amcik_text_is_bvh(text, len) ||
                           amcik_format_of_path(a->compare) == AMCIK_FORMAT_BVH);
    if (!rc && res_bvh && a->to) {
        amcik_read_free(text, map);
        return cli_usage_error(cmd, "--to: '%s' is a BVH clip, which carries its skeleton",
                               a->compare);
    }
    if (!rc && res_bvh) {
        rc = cli_parse_clip(&d->res_sk, &d->res, NULL, text, len, map, a->compare,
                            a->allow_truncated, NULL);
        res_sk = &d->res_sk;
    } else if (!rc && a->compare) {
        amcik_motion rig;
        if (a->to) {
            rc = cli_load_rig(&d->res_sk, &rig, a->to, NULL);
            amcik_motion_release(&rig);
            res_sk = &d->res_sk;
        }
        if (!rc)
            rc = cli_parse_motion(&d->res, res_sk, text, len, map, a->compare, a->allow_truncated);
        else
            amcik_read_free(text, map);
    } else {
        amcik_read_free(text, map);
    }
    if (!rc && a->stats && amcik_stats_csv_load(&d->stats, a->stats, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc && a->summary && amcik_json_load(&d->summary, a->summary, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (rc)
        return rc;
    amcik_report_input *in = &d->in;
    memset(in, 0, sizeof *in);
    in->title = a->title;
    in->sk = &d->sk;
    in->m = &d->m;
    in->skeleton_path = a->skel;
    in->motion_path = a->motion;
    if (a->compare) {
        in->res_sk = res_sk;
        in->res = &d->res;
        in->result_skeleton_path = a->to ? a->to : a->skel;
        in->result_path = a->compare;
    }
    in->stats = a->stats ? &d->stats : NULL;
    in->summary = a->summary ? &d->summary : NULL;
    in->summary_path = a->summary;
    in->n_feet = d->n_feet;
    in->feet = d->feet;
    in->contacts = cp;
    in->max_channels = (int)channels;
    in->sheet_frames = (int)sheet;
    if (!cli_quiet && d->n_feet == 0)
        fprintf(stderr, "amcik: note: the skeleton has no toes or feet by any name amcik knows "
                        "(ltoes, LeftToeBase, ...): no feet pictures (name the feet with --feet)\n");
    if (a->stats && !a->compare && !cli_quiet)
        fprintf(stderr, "amcik: note: --stats without --compare: the statistics are laid over "
                        "the motion itself\n");
    if (amcik_report_prepare(&d->report, in, &err) != AMCIK_OK)
        return cli_report(&err);
    return 0;
}

/* Writes what fill() writes to memory; *text is NUL-terminated. */
typedef int (*fill_fn)(FILE *fp, const void *ctx, amcik_error *err);

static int to_memory(fill_fn fill, const void *ctx, char **text, size_t *len, amcik_error *err)
{
    *text = NULL;
    *len = 0;
    FILE *fp = open_memstream(text, len);
    if (!fp)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    int rc = fill(fp, ctx, err);
    if (fclose(fp) != 0 && rc == AMCIK_OK)
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    if (rc != AMCIK_OK) {
        free(*text);
        *text = NULL;
    }
    return rc;
}

typedef struct run_ctx {
    const cli_solve_run *run;
} run_ctx;

static int fill_amc(FILE *fp, const void *ctx, amcik_error *err)
{
    const cli_solve_run *r = ((const run_ctx *)ctx)->run;
    return amcik_clip_write(r->result, r->res_sk, fp, r->precision, err);
}

static int fill_csv(FILE *fp, const void *ctx, amcik_error *err)
{
    const cli_solve_run *r = ((const run_ctx *)ctx)->run;
    return amcik_stats_write_csv(fp, r->plan, r->rep, err);
}

static int fill_json(FILE *fp, const void *ctx, amcik_error *err)
{
    const cli_solve_run *r = ((const run_ctx *)ctx)->run;
    return amcik_stats_write_json(fp, r->res_sk, r->plan, r->rep, r->sum, r->extra, err);
}

int cli_solve_report(FILE *fp, amcik_outset *set, const cli_solve_run *run)
{
    amcik_error err;
    amcik_error_clear(&err);
    cli_report_data d;
    cli_report_init(&d);
    run_ctx ctx = {run};
    const char *res_name = run->out && strcmp(run->out, "-") != 0 ? run->out : "result";
    const char *stats_name = run->stats ? run->stats : "statistics";
    const char *sum_name = run->summary ? run->summary : "summary";
    char *text = NULL;
    size_t len = 0;
    int rc = to_memory(fill_amc, &ctx, &text, &len, &err);
    /* The parser owns text from here, whatever it returns; a BVH result is
     * read with the skeleton it carries, which is run->res_sk's again. */
    const amcik_skeleton *res_sk = run->res_sk;
    if (rc == AMCIK_OK && run->result->format == AMCIK_MOTION_BVH) {
        rc = amcik_bvh_parse(&d.res_sk, &d.res, text, len, res_name, NULL, NULL, &err);
        res_sk = &d.res_sk;
    } else if (rc == AMCIK_OK) {
        rc = amcik_amc_parse(&d.res, run->res_sk, text, len, res_name, &err);
    }
    if (rc == AMCIK_OK && (rc = to_memory(fill_csv, &ctx, &text, &len, &err)) == AMCIK_OK) {
        rc = amcik_stats_csv_parse(&d.stats, text, len, stats_name, &err);
        free(text);
    }
    if (rc == AMCIK_OK && (rc = to_memory(fill_json, &ctx, &text, &len, &err)) == AMCIK_OK) {
        rc = amcik_json_parse(&d.summary, text, len, sum_name, &err);
        free(text);
    }
    const amcik_skeleton *sk = run->sk;
    int n_feet = 0;
    if (rc == AMCIK_OK && !(d.feet = malloc((size_t)sk->n_bones * sizeof *d.feet)))
        rc = amcik_fail(&err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    amcik_contact_params cp;
    amcik_contact_params_default(&cp);
    if (rc == AMCIK_OK && run->rt) {
        memcpy(d.feet, run->rt->feet_src, (size_t)run->rt->n_feet * sizeof *d.feet);
        n_feet = run->rt->n_feet;
        cp = run->rt->contact_params;
    } else if (rc == AMCIK_OK) {
        n_feet = amcik_anatomy_feet(sk, d.feet, sk->n_bones < 2 ? sk->n_bones : 2);
    }
    amcik_report_input *in = &d.in;
    memset(in, 0, sizeof *in);
    in->sk = sk;
    in->m = run->src;
    in->skeleton_path = run->skel;
    in->motion_path = run->motion;
    in->res_sk = res_sk;
    in->res = &d.res;
    in->result_skeleton_path = run->to ? run->to : run->skel;
    in->result_path = res_name;
    in->stats = &d.stats;
    in->summary = &d.summary;
    in->summary_path = run->summary;
    in->n_feet = n_feet;
    in->feet = d.feet;
    in->contacts = cp;
    if (rc == AMCIK_OK)
        rc = amcik_report_prepare(&d.report, in, &err);
    if (rc == AMCIK_OK) {
        rc = amcik_report_write_html(fp, &d.report, &err) == AMCIK_OK ? 0 : cli_write_failed(set, &err);
        cli_report_release(&d);
        return rc;
    }
    cli_report_release(&d);
    return cli_report(&err);
}
