/*
 * bench_bvh.c - BVH read and write speed in MB/s beside the AMC reader and
 * writer on the same clip in the same run (acrobatics.amc converted to BVH
 * in memory), so the two formats compare on equal terms.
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

static double time_write(const writer *w, size_t cap)
{
    double t[RUNS];
    size_t bytes = 0;
    char *buf = malloc(cap);
    for (int r = 0; r < RUNS; r++) {
        FILE *fp = fmemopen(buf, cap, "w");
        amcik_error err;
        double t0 = bench_now();
        if (w->bvh)
            amcik_bvh_write(w->m, w->sk, fp, &w->opt, &err);
        else
            amcik_amc_write(w->m, w->sk, fp, 0, &err);
        fflush(fp);
        t[r] = bench_now() - t0;
        bytes = (size_t)ftell(fp);
        fclose(fp);
    }
    free(buf);
    return (double)bytes / bench_median(t, RUNS) / 1e6;
}

static double time_parse(const amcik_skeleton *sk, const char *text, size_t len, int bvh)
{
    double t[RUNS];
    for (int r = 0; r < RUNS; r++) {
        char *copy = malloc(len + 1);
        memcpy(copy, text, len + 1);
        amcik_skeleton bsk;
        amcik_motion m;
        amcik_error err;
        double t0 = bench_now();
        int rc = bvh ? amcik_bvh_parse(&bsk, &m, copy, len, "bench", NULL, NULL, &err)
                     : amcik_amc_parse(&m, sk, copy, len, "bench", &err);
        t[r] = bench_now() - t0;
        if (rc != AMCIK_OK) {
            printf("  parse failed: %s\n", err.msg);
            return 0;
        }
        if (bvh)
            amcik_skeleton_release(&bsk);
        amcik_motion_release(&m);
    }
    return (double)len / bench_median(t, RUNS) / 1e6;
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
    printf("  AMC parse:  %8.1f MB/s  (%.2f MB)\n", time_parse(&sk, text, len, 0), (double)len / 1e6);
    printf("  BVH parse:  %8.1f MB/s  (%.2f MB, %ld frames, %d channels)\n",
           time_parse(NULL, bvh, blen, 1), (double)blen / 1e6, bm.n_frames, bsk.n_channels);
    writer w = {&m, &sk, 0, {0}};
    printf("  AMC write:  %8.1f MB/s  unchanged (copied)\n", time_write(&w, cap));
    w = (writer){&bm, &bsk, 1, {0}};
    printf("  BVH write:  %8.1f MB/s  unchanged (copied)\n", time_write(&w, cap));
    amcik_motion_touch_all(&m, &sk);
    amcik_motion_touch_all(&bm, &bsk);
    /* Per value too: a BVH byte holds more values than an AMC byte (no
     * bone names, three channels on every joint), and formatting values
     * is most of a writer's time. */
    double nv_amc = (double)m.n_frames * sk.n_channels, nv_bvh = (double)bm.n_frames * bsk.n_channels;
    w = (writer){&m, &sk, 0, {0}};
    double rate = time_write(&w, cap);
    printf("  AMC write:  %8.1f MB/s  every line re-formatted (%%.6g), %.1f M values/s\n", rate,
           rate * 1e6 / (double)len * nv_amc / 1e6);
    w = (writer){&bm, &bsk, 1, {0}};
    rate = time_write(&w, cap);
    printf("  BVH write:  %8.1f MB/s  every value re-formatted (%%.6g), %.1f M values/s\n", rate,
           rate * 1e6 / (double)blen * nv_bvh / 1e6);
    w = (writer){&m, &sk, 1, {0}};
    printf("  BVH write:  %8.1f MB/s  from the ASF/AMC clip (C M C^-1 to ZXY Euler, %%.6g)\n",
           time_write(&w, cap));
    free(bvh);
    free(text);
    amcik_motion_release(&bm);
    amcik_skeleton_release(&bsk);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}
