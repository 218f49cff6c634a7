/*
 * bench_ik.c - the IK tasks of the solver issue, on subject-a's walk.amc (or
 * the bundled walk): (a) one leg (lfemur rx ry rz, ltibia rx, lfoot rx rz),
 * target = the frame's own foot end + (0, 1.5, 0.5); (b) both feet and both
 * hands together, each target displaced by 1 unit.  Each solve starts from
 * the frame's pose.  Prints median and p95 microseconds per solve, mean
 * iterations, and the share of frames that converge at tolerances 1e-5, 1e-4
 * and 1e-3, plus any channel found outside its allowed interval.
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/ik.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PASSES 9

typedef struct task {
    const char *title;
    const char *eff[4];
    const char *chains[4][6];
    double disp[4][3];
    int n_eff;
} task;

static void mark_chain(const amcik_skeleton *sk, const char *const *bones, unsigned char *mv)
{
    for (int k = 0; k < 6 && bones[k]; k++) {
        int b = amcik_skeleton_find_bone(sk, bones[k]);
        for (int d = 0; d < sk->bones[b].n_dof; d++)
            mv[sk->bones[b].chan_offset + d] = 1;
    }
}

static int outside(const amcik_ik_problem *p, const double *src, const double *out)
{
    int bad = 0;
    for (int j = 0; j < p->n_var; j++) {
        double s = src[p->var_chan[j]], v = out[p->var_chan[j]];
        if (v < fmin(p->lo[j], s) || v > fmax(p->hi[j], s))
            bad++;
    }
    return bad;
}

static void run_task(const amcik_skeleton *sk, const amcik_motion *m, const task *t)
{
    unsigned char *mv = calloc((size_t)sk->n_channels, 1);
    amcik_ik_effector eff[4];
    memset(eff, 0, sizeof eff);
    for (int i = 0; i < t->n_eff; i++) {
        eff[i].bone = amcik_skeleton_find_bone(sk, t->eff[i]);
        eff[i].weight = 1.0;
        eff[i].active = 1;
        mark_chain(sk, t->chains[i], mv);
    }
    amcik_ik_problem p;
    amcik_error err;
    if (amcik_ik_problem_init(&p, sk, t->n_eff, eff, mv, m->angle_rad, &err) != AMCIK_OK) {
        printf("  %s: %s\n", t->title, err.msg);
        free(mv);
        return;
    }
    double tols[3] = {1e-5, 1e-4, 1e-3};
    long n = m->n_frames;
    double *us = malloc((size_t)n * PASSES * sizeof *us);
    double *out = malloc((size_t)sk->n_channels * sizeof *out);
    printf("  %s (%d variables, %ld frames)\n", t->title, p.n_var, n);
    for (int k = 0; k < 3; k++) {
        amcik_ik_options o;
        amcik_ik_options_default(&o);
        o.tolerance = tols[k];
        long conv = 0, iters = 0, bad = 0, ns = 0;
        for (int pass = 0; pass < PASSES; pass++)
            for (long f = 0; f < n; f++) {
                const double *src = amcik_motion_frame(m, f);
                for (int i = 0; i < t->n_eff; i++) {
                    double pos[3];
                    amcik_ik_effector_position(&p, src, i, pos);
                    for (int c = 0; c < 3; c++)
                        p.eff[i].target[c] = pos[c] + t->disp[i][c];
                }
                double t0 = bench_now();
                const amcik_ik_result *r = amcik_ik_solve(&p, src, out, &o);
                us[ns++] = (bench_now() - t0) * 1e6;
                if (pass == 0) {
                    conv += r->status == AMCIK_IK_CONVERGED;
                    iters += r->iterations;
                    bad += outside(&p, src, out);
                }
            }
        double p95 = bench_p95(us, (int)ns), med = bench_median(us, (int)ns);
        printf("    tol %.0e: median %6.2f us, p95 %6.2f us, %.2f iterations, converged %5.1f%%, "
               "channels outside allowed interval: %ld\n",
               tols[k], med, p95, (double)iters / (double)n, 100.0 * (double)conv / (double)n, bad);
    }
    free(us);
    free(out);
    free(mv);
    amcik_ik_problem_release(&p);
}

void amcik_bench_ik(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/walk.amc", "walk.amc", amc_buf, sizeof amc_buf);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    printf("== IK on %s (method sdls, defaults), one core\n", amc);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &sk, amc, &err) != AMCIK_OK) {
        printf("  cannot load: %s\n", err.msg);
        return;
    }
    const double u = 1.0 / sqrt(3.0);
    task a = {"(a) one leg, target foot + (0, 1.5, 0.5)", {"lfoot"}, {{"lfemur", "ltibia", "lfoot"}},
              {{0, 1.5, 0.5}}, 1};
    task b = {"(b) both feet and both hands, each displaced by 1 unit",
              {"lfoot", "rfoot", "lhand", "rhand"},
              {{"lfemur", "ltibia", "lfoot"},
               {"rfemur", "rtibia", "rfoot"},
               {"lclavicle", "lhumerus", "lradius", "lwrist", "lhand"},
               {"rclavicle", "rhumerus", "rradius", "rwrist", "rhand"}},
              {{0, u, u}, {0, u, u}, {u, u, u}, {-u, u, u}}, 4};
    b.disp[0][0] = u;
    b.disp[1][0] = -u;
    run_task(&sk, &m, &a);
    run_task(&sk, &m, &b);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}
