/*
 * bench_report.c - what the report costs (the issue: a 2,422-frame clip in
 * at most 2 MB, written in under 0.3 s).  The clip is subject-a's
 * acrobatics (2,422 frames; the bundled walk without ../shared/mocap),
 * retargeted once onto subject-md (or the walk solved onto itself) to have
 * a result and its statistics; then, medians of RUNS runs:
 *   source    amcik_report_prepare + amcik_report_write_html of the clip alone;
 *   full      the same with the result, the statistics and the summary (the
 *             statistics and summary read back from memory, as solve --report);
 * each with the bytes written.
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/report.h"
#include "amcik/retarget.h"
#include "amcik/stats.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RUNS 5

static double run(const amcik_report_input *in, long *bytes)
{
    double t[RUNS];
    for (int i = 0; i < RUNS; i++) {
        char *text = NULL;
        size_t len = 0;
        FILE *fp = open_memstream(&text, &len);
        amcik_report r;
        amcik_error err;
        double t0 = bench_now();
        if (!fp || amcik_report_prepare(&r, in, &err) != AMCIK_OK ||
            amcik_report_write_html(fp, &r, &err) != AMCIK_OK) {
            fprintf(stderr, "bench report: %s\n", err.msg);
            exit(1);
        }
        fflush(fp);
        t[i] = bench_now() - t0;
        amcik_report_release(&r);
        fclose(fp);
        *bytes = (long)len;
        free(text);
    }
    return bench_median(t, RUNS);
}

void amcik_bench_report(void)
{
    char pa[512], pm[512], pt[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", pa, sizeof pa);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", pm, sizeof pm);
    const char *to = bench_data("subject-md/md.asf", "sample.asf", pt, sizeof pt);
    amcik_skeleton sk, dst;
    amcik_motion m, out;
    amcik_script sc;
    amcik_retargeting rt;
    amcik_solve_report rep;
    amcik_error err;
    amcik_motion_init(&m);
    amcik_script_init(&sc);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_asf_load(&dst, to, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &sk, amc, &err) != AMCIK_OK) {
        fprintf(stderr, "bench report: %s\n", err.msg);
        return;
    }
    amcik_retarget_options ro;
    amcik_retarget_options_default(&ro);
    amcik_solve_options so = {.threads = 2};
    memset(&rep, 0, sizeof rep);
    if (amcik_retarget_prepare(&rt, &sk, &m, &dst, &sc, &ro, &err) != AMCIK_OK ||
        amcik_retarget_solve(&rt, &so, &out, &rep, &err) != AMCIK_OK) {
        fprintf(stderr, "bench report: %s\n", err.msg);
        return;
    }
    amcik_constraint_summary *sum = calloc((size_t)rt.plan.n_eff, sizeof *sum);
    char *csv = NULL, *json = NULL;
    size_t csv_len = 0, json_len = 0;
    FILE *fc = open_memstream(&csv, &csv_len), *fj = open_memstream(&json, &json_len);
    amcik_stats_summarize(&rt.plan, &rep, sum, &err);
    amcik_stats_write_csv(fc, &rt.plan, &rep, &err);
    amcik_stats_write_json(fj, &dst, &rt.plan, &rep, sum, NULL, &err);
    fclose(fc);
    fclose(fj);
    amcik_stats_table t;
    amcik_json j;
    if (amcik_stats_csv_parse(&t, csv, csv_len, "stats", &err) != AMCIK_OK ||
        amcik_json_parse(&j, json, json_len, "summary", &err) != AMCIK_OK) {
        fprintf(stderr, "bench report: %s\n", err.msg);
        return;
    }
    amcik_report_input in;
    memset(&in, 0, sizeof in);
    in.sk = &sk;
    in.m = &m;
    in.motion_path = amc;
    in.n_feet = rt.n_feet;
    in.feet = rt.feet_src;
    in.contacts = rt.contact_params;
    long bytes_src, bytes_full;
    double t_src = run(&in, &bytes_src);
    in.res_sk = &dst;
    in.res = &out;
    in.stats = &t;
    in.summary = &j;
    double t_full = run(&in, &bytes_full);
    printf("report: %s, %ld frames (median of %d runs)\n", amc, m.n_frames, RUNS);
    printf("  source only                     %7.3f s  %9ld bytes\n", t_src, bytes_src);
    printf("  with result, %d constraints    %7.3f s  %9ld bytes\n", t.n_names, t_full, bytes_full);
    amcik_json_release(&j);
    amcik_stats_table_release(&t);
    free(csv);
    free(json);
    free(sum);
    amcik_solve_report_release(&rep);
    amcik_motion_release(&out);
    amcik_retarget_release(&rt);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&dst);
    amcik_skeleton_release(&sk);
}
