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
static int script_for(const amcik_skeleton *sk, const amcik_motion *m, char *buf, size_t size)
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
    if (script_for(&a, &m, text, sizeof text) != 0 ||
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
