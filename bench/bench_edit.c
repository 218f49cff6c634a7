/*
 * bench_edit.c - clip editing speed in frames per second of output:
 * resampling (120 -> 50, where all but one frame in twelve is interpolated,
 * and 30 -> 120 upsampling), mirroring and joining, on acrobatics.amc (the
 * largest real clip) or the bundled walk.  One core, median of several runs.
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/concat.h"
#include "amcik/mirror.h"
#include "amcik/resample.h"

#include <stdlib.h>

#define RUNS 9

typedef int (*edit_fn)(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                       const void *arg, amcik_error *err);

typedef struct rates { double from, to; } rates;

static int do_resample(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                       const void *arg, amcik_error *err)
{
    const rates *r = arg;
    return amcik_resample(dst, sk, src, r->from, r->to, 6, NULL, err);
}

static int do_mirror(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                     const void *arg, amcik_error *err)
{
    return amcik_mirror_motion(dst, sk, arg, src, 6, err);
}

static int do_concat(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                     const void *arg, amcik_error *err)
{
    (void)arg;
    amcik_concat_options co = {30, 1, 6};
    return amcik_concat(dst, sk, src, src, &co, NULL, err);
}

/* Output frames per second of fn, and the output's frame count. */
static double time_edit(edit_fn fn, const amcik_skeleton *sk, const amcik_motion *src,
                        const void *arg, long *frames)
{
    double t[RUNS];
    *frames = 0;
    for (int r = 0; r < RUNS; r++) {
        amcik_motion out;
        amcik_error err;
        double t0 = bench_now();
        int rc = fn(&out, sk, src, arg, &err);
        t[r] = bench_now() - t0;
        if (rc != AMCIK_OK) {
            printf("  failed: %s\n", err.msg);
            return 0;
        }
        *frames = out.n_frames;
        amcik_motion_release(&out);
    }
    return (double)*frames / bench_median(t, RUNS);
}

void amcik_bench_edit(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    amcik_skeleton sk;
    amcik_motion m, m30;
    amcik_error err;
    printf("== edit (%s), one core, median of %d runs, output frames per second\n", amc, RUNS);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &sk, amc, &err) != AMCIK_OK) {
        printf("  cannot load: %s\n", err.msg);
        return;
    }
    long n;
    rates r50 = {120, 50}, r30 = {120, 30}, up = {30, 120};
    double fps = time_edit(do_resample, &sk, &m, &r50, &n);
    printf("  resample 120 -> 50:  %10.0f frames/s  (%ld frames, 11 in 12 interpolated)\n", fps, n);
    fps = time_edit(do_resample, &sk, &m, &r30, &n);
    printf("  resample 120 -> 30:  %10.0f frames/s  (%ld frames, all copied)\n", fps, n);
    if (amcik_resample(&m30, &sk, &m, 120, 30, 6, NULL, &err) == AMCIK_OK) {
        fps = time_edit(do_resample, &sk, &m30, &up, &n);
        printf("  resample 30 -> 120:  %10.0f frames/s  (%ld frames, 3 in 4 interpolated)\n", fps, n);
        amcik_motion_release(&m30);
    }
    int *partner = malloc((size_t)sk.n_bones * sizeof *partner);
    amcik_mirror mp;
    for (int b = 0; partner && b < sk.n_bones; b++)
        partner[b] = -1;
    if (partner) {
        amcik_mirror_find_pairs(&sk, partner);
        if (amcik_mirror_plan(&mp, &sk, partner, 1, &err) == AMCIK_OK) {
            fps = time_edit(do_mirror, &sk, &m, &mp, &n);
            printf("  mirror:              %10.0f frames/s  (%ld frames)\n", fps, n);
            amcik_mirror_release(&mp);
        }
    }
    free(partner);
    fps = time_edit(do_concat, &sk, &m, NULL, &n);
    printf("  concat (blend 30):   %10.0f frames/s  (%ld frames)\n", fps, n);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}
