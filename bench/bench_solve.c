/*
 * bench_solve.c - `amcik solve` throughput on subject-a's acrobatics.amc (or
 * the bundled walk) with four effectors (both feet and both hands, offset
 * targets on every frame), on one thread and on two, and the peak memory of
 * the amcik solve process against the AMC's size.
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/script.h"
#include "amcik/solve.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define RUNS 5

long bench_child_rss(char *const argv[]);

static const char SCRIPT[] =
    "version: 1\n"
    "constraints:\n"
    "  - {name: lfoot-up, effector: lfoot, chain: lfemur, offset: [0, 0.5, 0.2]}\n"
    "  - {name: rfoot-up, effector: rfoot, chain: rfemur, offset: [0, 0.5, 0.2]}\n"
    "  - {name: lhand-lift, effector: lhand, chain: lclavicle, offset: [0, 1.0, 0]}\n"
    "  - {name: rhand-lift, effector: rhand, chain: rclavicle, offset: [0, 1.0, 0]}\n";

void amcik_bench_solve(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_script sc;
    amcik_plan plan;
    amcik_error err;
    printf("== solve on %s, four effectors (feet and hands, offsets on every frame)\n", amc);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &sk, amc, &err) != AMCIK_OK ||
        amcik_script_parse(&sc, SCRIPT, strlen(SCRIPT), "bench.yaml", &sk, &err) != AMCIK_OK ||
        amcik_plan_from_script(&plan, &sk, &sc, &m, &err) != AMCIK_OK) {
        printf("  cannot set up: %s\n", err.msg);
        return;
    }
    double one = 0;
    for (int threads = 1; threads <= 2; threads++) {
        double t[RUNS];
        long converged = 0;
        for (int r = 0; r < RUNS; r++) {
            amcik_solve_options so = {threads, NULL, NULL, NULL};
            amcik_solve_report rep;
            amcik_motion out;
            double t0 = bench_now();
            if (amcik_solve_run(&sk, &plan, &m, &out, &so, &rep, &err) != AMCIK_OK) {
                printf("  solve failed: %s\n", err.msg);
                return;
            }
            t[r] = bench_now() - t0;
            converged = rep.status_count[AMCIK_IK_CONVERGED];
            amcik_solve_report_release(&rep);
            amcik_motion_release(&out);
        }
        double fps = (double)m.n_frames / bench_median(t, RUNS);
        if (threads == 1)
            one = fps;
        printf("  %d thread%s: %8.0f frames/s (median of %d), %ld of %ld frames converged\n",
               threads, threads == 1 ? " " : "s", fps, RUNS, converged, m.n_frames);
        if (threads == 2)
            printf("  speed-up with the second core: %.2fx\n", fps / one);
    }
    amcik_plan_release(&plan);
    amcik_script_release(&sc);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

void amcik_bench_solve_memory(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    struct stat st;
    char path[] = "/tmp/amcik-bench-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0 || stat(amc, &st) != 0)
        return;
    if (write(fd, SCRIPT, sizeof SCRIPT - 1) == (ssize_t)(sizeof SCRIPT - 1)) {
        char *argv[] = {"./amcik", "solve", "-s", (char *)asf, "-m", (char *)amc, "-c", path,
                        "-o", "/dev/null", "--quiet", NULL};
        long rss = bench_child_rss(argv);
        double size = (double)st.st_size / 1048576.0;
        printf("  peak RSS of amcik solve (four effectors): %.1f MiB (limit 2 x %.2f MiB + 16 MiB = %.1f MiB)\n",
               (double)rss / 1024, size, 2 * size + 16);
    }
    close(fd);
    unlink(path);
}
