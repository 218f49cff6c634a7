/*
 * bench_retarget.c - what a retarget costs against a solve with the same
 * number of effectors on the same clip (the issue: at most twice).  Per
 * clip, medians of RUNS runs on one thread:
 *   retarget  amcik_retarget_prepare + _solve + _evaluate of subject-a's clip
 *             onto subject-md (or the bundled sample onto itself with legs
 *             20% shorter): 4 follow effectors, 2 pins, 2 floors, two passes;
 *   script    amcik_plan_from_script + amcik_solve_run of a script with the
 *             same 8 effectors on the source clip: offsets on lfoot, rfoot,
 *             lhand, rhand, pins on ltoes and rtoes over the contacts found,
 *             floors on both, every chain from the root's child (the chains a
 *             retarget uses);
 *   one pass  amcik_solve_run of the retarget's own pass-1 plan alone: the
 *             same targets solved once, what the retarget's machinery adds.
 * `amcik-bench matrix` runs the retarget against the script on every real
 * clip onto every other real skeleton (the table of the hard-frames issue).
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/contacts.h"
#include "amcik/retarget.h"
#include "amcik/script.h"
#include "amcik/solve.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RUNS 5

/* The 8-effector script on the clip's own contacts. */
int bench_retarget_script(const amcik_skeleton *sk, const amcik_motion *m, char *buf, size_t size)
{
    int feet[2] = {amcik_skeleton_find_bone(sk, "ltoes"), amcik_skeleton_find_bone(sk, "rtoes")};
    if (feet[0] < 0 || feet[1] < 0)
        return -1;
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    p.body = amcik_hip_height(sk, feet, 2);
    amcik_contacts c;
    amcik_error err;
    if (amcik_contacts_detect(&c, sk, m, feet, 2, &p, &err) != AMCIK_OK)
        return -1;
    size_t len = (size_t)snprintf(buf, size,
        "version: 1\nconstraints:\n"
        "  - {name: lfoot, effector: lfoot, chain: root, offset: [0, 0.5, 0.2]}\n"
        "  - {name: rfoot, effector: rfoot, chain: root, offset: [0, 0.5, 0.2]}\n"
        "  - {name: lhand, effector: lhand, chain: root, offset: [0, 1.0, 0]}\n"
        "  - {name: rhand, effector: rhand, chain: root, offset: [0, 1.0, 0]}\n");
    for (int j = 0; j < 2 && len < size; j++) {
        const char *name = j ? "rtoes" : "ltoes";
        char frames[2048] = "";
        size_t fl = 0;
        for (int k = 0; k < c.n && fl < sizeof frames - 32; k++)
            if (c.c[k].foot == j)
                fl += (size_t)snprintf(frames + fl, sizeof frames - fl, "%s%ld-%ld", fl ? "," : "",
                                       m->frame_number[c.c[k].first], m->frame_number[c.c[k].last]);
        if (fl)
            len += (size_t)snprintf(buf + len, size - len,
                                    "  - {name: pin-%s, effector: %s, chain: root, frames: \"%s\", "
                                    "pin: mean, blend: 8}\n", name, name, frames);
        len += (size_t)snprintf(buf + len, size - len,
                                "  - {name: floor-%s, effector: %s, chain: root, above: %.9g}\n", name,
                                name, c.feet[0].floor);
    }
    amcik_contacts_release(&c);
    return len < size ? 0 : -1;
}

static void one_clip(const char *asf, const char *amc, const char *dst_asf, double legs)
{
    amcik_skeleton a, b;
    amcik_motion m;
    amcik_error err;
    if (amcik_asf_load(&a, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_asf_load(&b, dst_asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &a, amc, &err) != AMCIK_OK) {
        printf("  cannot load %s: %s\n", err.path, err.msg);
        return;
    }
    if (legs != 1.0) {
        unsigned char *leg = calloc((size_t)b.n_bones, 1);
        double *f = malloc((size_t)b.n_bones * sizeof *f);
        amcik_skeleton_legs(&b, leg);
        for (int i = 0; i < b.n_bones; i++)
            f[i] = leg[i] ? legs : 1.0;
        amcik_skeleton_scale(&b, f, &err);
        free(leg);
        free(f);
    }
    char text[8192];
    amcik_script sc, empty;
    amcik_script_init(&empty);
    if (bench_retarget_script(&a, &m, text, sizeof text) != 0 ||
        amcik_script_parse(&sc, text, strlen(text), "bench.yaml", &a, &err) != AMCIK_OK) {
        printf("  cannot set up the script: %s\n", err.msg);
        return;
    }
    amcik_solve_options so = {.threads = 1};
    double t_rt[RUNS], t_sc[RUNS], t_one[RUNS];
    double cut = 0, pen = 0, within = 0, jump = 0;
    for (int r = 0; r < RUNS; r++) {
        amcik_retargeting rt;
        amcik_motion out, one;
        amcik_solve_report rep, rep1;
        amcik_retarget_metrics mm;
        double t0 = bench_now();
        if (amcik_retarget_prepare(&rt, &a, &m, &b, &empty, NULL, &err) != AMCIK_OK ||
            amcik_retarget_solve(&rt, &so, &out, &rep, &err) != AMCIK_OK ||
            amcik_retarget_evaluate(&rt, &out, &rep, &mm, &err) != AMCIK_OK) {
            printf("  retarget failed: %s\n", err.msg);
            return;
        }
        t_rt[r] = bench_now() - t0;
        cut = mm.skate_cut;
        pen = mm.penetration_max_result;
        within = mm.within_min;
        jump = mm.max_extra_jump_deg;
        t0 = bench_now();
        if (amcik_solve_run(&b, &rt.plan1, &rt.naive, &one, &so, &rep1, &err) != AMCIK_OK) {
            printf("  solve failed: %s\n", err.msg);
            return;
        }
        t_one[r] = bench_now() - t0;
        amcik_motion_release(&one);
        amcik_solve_report_release(&rep1);
        amcik_retarget_metrics_release(&mm);
        amcik_solve_report_release(&rep);
        amcik_motion_release(&out);
        amcik_retarget_release(&rt);
        amcik_plan plan;
        t0 = bench_now();
        if (amcik_plan_from_script(&plan, &a, &sc, &m, &err) != AMCIK_OK ||
            amcik_solve_run(&a, &plan, &m, &out, &so, &rep, &err) != AMCIK_OK) {
            printf("  solve failed: %s\n", err.msg);
            return;
        }
        t_sc[r] = bench_now() - t0;
        amcik_plan_release(&plan);
        amcik_solve_report_release(&rep);
        amcik_motion_release(&out);
    }
    double rt_s = bench_median(t_rt, RUNS), sc_s = bench_median(t_sc, RUNS);
    double one_s = bench_median(t_one, RUNS);
    const char *base = strrchr(amc, '/');
    printf("  %-16s %5ld frames: retarget %7.1f ms, 8-effector script %7.1f ms (x%.2f), "
           "its own plan once %7.1f ms (x%.2f); skate cut %.2f%%, penetration %.3g, "
           "within 1e-3 >= %.2f%%, extra jump %.2f deg\n",
           base ? base + 1 : amc, m.n_frames, 1e3 * rt_s, 1e3 * sc_s, rt_s / sc_s, 1e3 * one_s,
           rt_s / one_s, 100 * cut, pen, 100 * within, jump);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&a);
}

void amcik_bench_retarget(void)
{
    char a[512], b[512], m[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", a, sizeof a);
    const char *dst = bench_data("subject-md/md.asf", "sample.asf", b, sizeof b);
    int real = strstr(asf, "shared") != NULL;
    printf("== retarget vs solve, one thread (%s)\n",
           real ? "subject-a onto subject-md" : "the bundled sample onto itself, legs 20% shorter");
    static const char *const clips[][2] = {{"subject-a/walk.amc", "walk.amc"},
                                           {"subject-a/running.amc", "jump.amc"},
                                           {"subject-a/jump.amc", "reach.amc"},
                                           {"subject-a/acrobatics.amc", NULL}};
    for (int i = 0; i < 4; i++) {
        if (!real && !clips[i][1])
            continue;
        one_clip(asf, bench_data(clips[i][0], clips[i][1] ? clips[i][1] : "walk.amc", m, sizeof m),
                 dst, real ? 1.0 : 0.8);
    }
}

/* ---- The matrix of the hard-frames issue ----------------------------------
 * Every real clip onto every other real skeleton: the retarget against the
 * 8-effector script on the source clip (one_clip's "script"), medians of
 * MATRIX_RUNS runs on one thread (MATRIX_RUNS_SHORT for a clip under 100
 * frames, whose runs take microseconds and scatter), with the retarget's
 * figures.  Only pairs whose "clip:skeleton" contains $AMCIK_BENCH_MATRIX
 * run when it is set (e.g. "acrobatics:md"), so one pair can be run under
 * callgrind. */

#define MATRIX_RUNS 3
#define MATRIX_RUNS_SHORT 31

typedef struct subject {
    const char *dir, *asf, *clips[8];
} subject;

static const subject subjects[] = {
    {"subject-a", "skeleton.asf",
     {"walk", "running", "jump", "shoot", "gymnastics", "acrobatics", "IK", NULL}},
    {"subject-131", "131.asf", {"131_01", "131_02", "131_03", "131_04", NULL}},
    {"subject-md", "md.asf", {"md_walk", "md_03", NULL}},
    {"subject-walk", "walk.asf", {"walk_03", NULL}},
};

/* One pair: the ratio of the medians, or 0 when something failed. */
static double matrix_pair(const amcik_skeleton *a, const amcik_motion *m, const amcik_skeleton *b,
                          const amcik_script *sc, amcik_retarget_metrics *keep, long *unreach)
{
    amcik_script empty;
    amcik_script_init(&empty);
    amcik_solve_options so = {.threads = 1};
    amcik_error err;
    double t_rt[MATRIX_RUNS_SHORT], t_sc[MATRIX_RUNS_SHORT];
    int runs = m->n_frames < 100 ? MATRIX_RUNS_SHORT : MATRIX_RUNS;
    for (int r = 0; r < runs; r++) {
        amcik_retargeting rt;
        amcik_motion out;
        amcik_solve_report rep;
        amcik_retarget_metrics mm;
        double t0 = bench_now();
        if (amcik_retarget_prepare(&rt, a, m, b, &empty, NULL, &err) != AMCIK_OK ||
            amcik_retarget_solve(&rt, &so, &out, &rep, &err) != AMCIK_OK ||
            amcik_retarget_evaluate(&rt, &out, &rep, &mm, &err) != AMCIK_OK) {
            printf("  retarget failed: %s\n", err.msg);
            return 0;
        }
        t_rt[r] = bench_now() - t0;
        if (r == 0) {
            *keep = mm;
            *unreach = 0;
            for (long i = 0; i < rep.n_rows; i++)
                *unreach += rep.rows[i].eff < rt.eff_floor && rep.rows[i].status == AMCIK_IK_UNREACHABLE;
        } else {
            amcik_retarget_metrics_release(&mm);
        }
        amcik_solve_report_release(&rep);
        amcik_motion_release(&out);
        amcik_retarget_release(&rt);
        amcik_plan plan;
        t0 = bench_now();
        if (amcik_plan_from_script(&plan, a, sc, m, &err) != AMCIK_OK ||
            amcik_solve_run(a, &plan, m, &out, &so, &rep, &err) != AMCIK_OK) {
            printf("  solve failed: %s\n", err.msg);
            return 0;
        }
        t_sc[r] = bench_now() - t0;
        amcik_plan_release(&plan);
        amcik_solve_report_release(&rep);
        amcik_motion_release(&out);
    }
    return bench_median(t_rt, runs) / bench_median(t_sc, runs);
}

void amcik_bench_matrix(void)
{
    const char *only = getenv("AMCIK_BENCH_MATRIX");
    char path[512];
    const int n_sub = (int)(sizeof subjects / sizeof subjects[0]);
    if (!strstr(bench_data("subject-a/skeleton.asf", "sample.asf", path, sizeof path), "shared")) {
        printf("== retarget matrix: skipped, ../shared/mocap is absent\n");
        return;
    }
    printf("== retarget matrix, one thread: within 1e-3 (lowest over the follow and pin "
           "effectors), rows marked unreachable, extra jump, cost against the 8-effector script\n");
    printf("  %-12s %-13s %6s %9s %7s %8s %6s\n", "clip", "onto", "frames", "within%", "unreach",
           "jump", "cost");
    double worst_ratio = 0, worst_jump = 0;
    for (int s = 0; s < n_sub; s++) {
        amcik_skeleton a;
        amcik_error err;
        snprintf(path, sizeof path, "../shared/mocap/cmu/%s/%s", subjects[s].dir, subjects[s].asf);
        if (amcik_asf_load(&a, path, NULL, NULL, &err) != AMCIK_OK) {
            printf("  cannot load %s: %s\n", path, err.msg);
            return;
        }
        for (int c = 0; subjects[s].clips[c]; c++) {
            amcik_motion m;
            char text[8192];
            amcik_script sc;
            snprintf(path, sizeof path, "../shared/mocap/cmu/%s/%s.amc", subjects[s].dir,
                     subjects[s].clips[c]);
            int loaded = amcik_amc_load(&m, &a, path, &err) == AMCIK_OK;
            if (!loaded || bench_retarget_script(&a, &m, text, sizeof text) != 0 ||
                amcik_script_parse(&sc, text, strlen(text), "bench.yaml", &a, &err) != AMCIK_OK) {
                printf("  cannot set up %s: %s\n", path, err.msg);
                if (loaded)
                    amcik_motion_release(&m);
                continue;
            }
            for (int t = 0; t < n_sub; t++) {
                char name[128];
                snprintf(name, sizeof name, "%s:%s", subjects[s].clips[c], subjects[t].asf);
                if (t == s || (only && *only && !strstr(name, only)))
                    continue;
                amcik_skeleton b;
                snprintf(path, sizeof path, "../shared/mocap/cmu/%s/%s", subjects[t].dir,
                         subjects[t].asf);
                if (amcik_asf_load(&b, path, NULL, NULL, &err) != AMCIK_OK) {
                    printf("  cannot load %s: %s\n", path, err.msg);
                    continue;
                }
                amcik_retarget_metrics mm;
                long unreach = 0;
                double ratio = matrix_pair(&a, &m, &b, &sc, &mm, &unreach);
                if (ratio > 0) {
                    printf("  %-12s %-13s %6ld %8.2f%% %7ld %7.2f° %5.2fx\n", subjects[s].clips[c],
                           subjects[t].asf, m.n_frames, 100 * mm.within_min, unreach,
                           mm.max_extra_jump_deg, ratio);
                    worst_ratio = ratio > worst_ratio ? ratio : worst_ratio;
                    worst_jump = mm.max_extra_jump_deg > worst_jump ? mm.max_extra_jump_deg : worst_jump;
                    amcik_retarget_metrics_release(&mm);
                }
                amcik_skeleton_release(&b);
            }
            amcik_script_release(&sc);
            amcik_motion_release(&m);
        }
        amcik_skeleton_release(&a);
    }
    printf("  worst: extra jump %.2f deg, cost %.2fx (floor: 5 deg, 2x)\n", worst_jump, worst_ratio);
}
