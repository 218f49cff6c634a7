/*
 * bench_bvh.c - BVH read and write speed in MB/s beside the AMC reader and
 * writer on the same clip in the same run (acrobatics.amc converted to BVH
 * in memory), so the two formats compare on equal terms: their runs taken
 * in turn, the floors (BVH at least AMC's MB/s, issue 11) in the table.
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/io.h"

#include <stdlib.h>
#include <string.h>

#define RUNS 15

typedef struct writer {
    const amcik_motion *m;
    const amcik_skeleton *sk;
    int bvh;
    amcik_bvh_options opt;
} writer;

/* MB/s of each of n (at most 2) writers, their runs taken in turn so that
 * the machine's drift falls on both alike. */
static void time_write(const writer *w, int n, size_t cap, double *rate)
{
    double t[2][RUNS];
    size_t bytes[2] = {0, 0};
    char *buf = malloc(cap);
    for (int r = 0; r < RUNS; r++)
        for (int i = 0; i < n; i++) {
            FILE *fp = fmemopen(buf, cap, "w");
            amcik_error err;
            double t0 = bench_now();
            if (w[i].bvh)
                amcik_bvh_write(w[i].m, w[i].sk, fp, &w[i].opt, &err);
            else
                amcik_amc_write(w[i].m, w[i].sk, fp, 0, &err);
            fflush(fp);
            t[i][r] = bench_now() - t0;
            bytes[i] = (size_t)ftell(fp);
            fclose(fp);
        }
    free(buf);
    for (int i = 0; i < n; i++)
        rate[i] = (double)bytes[i] / bench_median(t[i], RUNS) / 1e6;
}

/* A row of the floors table: BVH's MB/s at least the AMC figure of the
 * same run (issue 11). */
static void floor_row(const char *figure, double bvh, double amc)
{
    char me[64], an[96];
    snprintf(me, sizeof me, "%.1f MB/s = %.2fx", bvh, amc > 0 ? bvh / amc : 0);
    snprintf(an, sizeof an, "AMC %.1f MB/s", amc);
    bench_table_add(figure, ">= 1x AMC (MB/s)", me, an, amc > 0 ? bvh >= amc : -1);
}

/* MB/s of the AMC parse (rate[0]) and the BVH parse (rate[1]), their runs
 * taken in turn. */
static int time_parse(const amcik_skeleton *sk, const char *amc, size_t alen, const char *bvh,
                      size_t blen, double *rate)
{
    double t[2][RUNS];
    for (int r = 0; r < RUNS; r++)
        for (int i = 0; i < 2; i++) {
            const char *text = i ? bvh : amc;
            size_t len = i ? blen : alen;
            char *copy = malloc(len + 1);
            memcpy(copy, text, len + 1);
            amcik_skeleton bsk;
            amcik_motion m;
            amcik_error err;
            double t0 = bench_now();
            int rc = i ? amcik_bvh_parse(&bsk, &m, copy, len, "bench", NULL, NULL, &err)
                       : amcik_amc_parse(&m, sk, copy, len, "bench", &err);
            t[i][r] = bench_now() - t0;
            if (rc != AMCIK_OK) {
                printf("  parse failed: %s\n", err.msg);
                return -1;
            }
            if (i)
                amcik_skeleton_release(&bsk);
            amcik_motion_release(&m);
        }
    rate[0] = (double)alen / bench_median(t[0], RUNS) / 1e6;
    rate[1] = (double)blen / bench_median(t[1], RUNS) / 1e6;
    return 0;
}

void amcik_bench_bvh(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    amcik_skeleton sk, bsk;
    amcik_motion m, bm;
    amcik_error err;
    char *text, *bvh = NULL;
    size_t len, blen = 0;
    printf("== BVH beside AMC (%s), one core, median of %d runs\n", amc, RUNS);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_read_file(amc, &text, &len, &err) != AMCIK_OK) {
        printf("  cannot load: %s\n", err.msg);
        return;
    }
    char *copy = malloc(len + 1);
    memcpy(copy, text, len + 1);
    amcik_amc_parse(&m, &sk, copy, len, amc, &err);
    FILE *fp = open_memstream(&bvh, &blen);
    amcik_bvh_write(&m, &sk, fp, NULL, &err);
    fclose(fp);
    char *bcopy = malloc(blen + 1);
    memcpy(bcopy, bvh, blen + 1);
    amcik_bvh_parse(&bsk, &bm, bcopy, blen, "bench", NULL, NULL, &err);
    size_t cap = (len > blen ? len : blen) * 3 + 65536;
    double rate[2];
    if (time_parse(&sk, text, len, bvh, blen, rate) == 0) {
        printf("  AMC parse:  %8.1f MB/s  (%.2f MB)\n", rate[0], (double)len / 1e6);
        printf("  BVH parse:  %8.1f MB/s  (%.2f MB, %ld frames, %d channels)\n", rate[1],
               (double)blen / 1e6, bm.n_frames, bsk.n_channels);
        floor_row("BVH parse", rate[1], rate[0]);
    }
    writer w[2] = {{&m, &sk, 0, {0}}, {&bm, &bsk, 1, {0}}};
    time_write(w, 2, cap, rate);
    printf("  AMC write:  %8.1f MB/s  unchanged (copied)\n", rate[0]);
    printf("  BVH write:  %8.1f MB/s  unchanged (copied)\n", rate[1]);
    floor_row("BVH write copied", rate[1], rate[0]);
    amcik_motion_touch_all(&m, &sk);
    amcik_motion_touch_all(&bm, &bsk);
    /* Per value too: a BVH byte holds more values than an AMC byte (no
     * bone names, three channels on every joint), and formatting values
     * is most of a writer's time. */
    double nv_amc = (double)m.n_frames * sk.n_channels, nv_bvh = (double)bm.n_frames * bsk.n_channels;
    time_write(w, 2, cap, rate);
    printf("  AMC write:  %8.1f MB/s  every line re-formatted (%%.6g), %.1f M values/s\n", rate[0],
           rate[0] * 1e6 / (double)len * nv_amc / 1e6);
    printf("  BVH write:  %8.1f MB/s  every value re-formatted (%%.6g), %.1f M values/s\n", rate[1],
           rate[1] * 1e6 / (double)blen * nv_bvh / 1e6);
    floor_row("BVH write re-formatted", rate[1], rate[0]);
    w[0] = (writer){&m, &sk, 1, {0}};
    time_write(w, 1, cap, rate);
    printf("  BVH write:  %8.1f MB/s  from the ASF/AMC clip (C M C^-1 to ZXY Euler, %%.6g)\n", rate[0]);
    free(bvh);
    free(text);
    amcik_motion_release(&bm);
    amcik_skeleton_release(&bsk);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}
