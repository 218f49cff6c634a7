/*
 * bench_solve.c - `amcik solve` throughput on subject-a's acrobatics.amc (or
 * the bundled walk) with four effectors (both feet and both hands, offset
 * targets on every frame), on one thread and on two, and the peak memory of
 * the amcik solve process against the AMC's size; with the defaults
 * (coherence passes off: the velocity prior keeps frames coherent) and with
 * the three coherence passes of radius 8 that were the default before it.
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

/* Feet raised and moved forward, hands lifted 2 units with the spine free:
 * every frame of acrobatics.amc reachable.  %d: the coherence radius. */
static const char SCRIPT[] =
    "version: 1\n"
    "solver: {coherence: %d}\n"
    "constraints:\n"
    "  - {name: lfoot-up, effector: lfoot, chain: lfemur, offset: [0, 0.5, 0.2]}\n"
    "  - {name: rfoot-up, effector: rfoot, chain: rfemur, offset: [0, 0.5, 0.2]}\n"
    "  - {name: lhand-lift, effector: lhand, chain: lowerback, offset: [0, 2, 0]}\n"
    "  - {name: rhand-lift, effector: rhand, chain: lowerback, offset: [0, 2, 0]}\n";

/* Frames per second of amcik_solve_run on threads threads, median of RUNS. */
static double solve_fps(const amcik_skeleton *sk, const amcik_plan *plan, const amcik_motion *m,
                        int threads, long *converged, double *jump)
{
    double t[RUNS];
    for (int r = 0; r < RUNS; r++) {
        amcik_solve_options so = {.threads = threads};
        amcik_solve_report rep;
        amcik_motion out;
        amcik_error err;
        double t0 = bench_now();
        if (amcik_solve_run(sk, plan, m, &out, &so, &rep, &err) != AMCIK_OK) {
            printf("  solve failed: %s\n", err.msg);
            return 0;
        }
        t[r] = bench_now() - t0;
        *converged = rep.status_count[AMCIK_IK_CONVERGED];
        *jump = rep.max_extra_jump_deg;
        amcik_solve_report_release(&rep);
        amcik_motion_release(&out);
    }
    return (double)m->n_frames / bench_median(t, RUNS);
}

void amcik_bench_solve(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    printf("== solve on %s: feet raised, hands lifted 2 units (four effectors, every frame)\n", amc);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &sk, amc, &err) != AMCIK_OK) {
        printf("  cannot load: %s\n", err.msg);
        return;
    }
    int radii[2] = {0, 8};
    for (int k = 0; k < 2; k++) {
        char text[sizeof SCRIPT + 16];
        snprintf(text, sizeof text, SCRIPT, radii[k]);
        amcik_script sc;
        amcik_plan plan;
        if (amcik_script_parse(&sc, text, strlen(text), "bench.yaml", &sk, &err) != AMCIK_OK ||
            amcik_plan_from_script(&plan, &sk, &sc, &m, &err) != AMCIK_OK) {
            printf("  cannot set up: %s\n", err.msg);
            return;
        }
        long conv1 = 0, conv2 = 0;
        double jump = 0;
        double one = solve_fps(&sk, &plan, &m, 1, &conv1, &jump);
        double two = solve_fps(&sk, &plan, &m, 2, &conv2, &jump);
        printf("  coherence %d%s: 1 thread %7.0f frames/s, 2 threads %7.0f frames/s (%.2fx); "
               "%ld of %ld converged, max extra jump %.2f deg\n",
               radii[k], k == 0 ? " (default)" : " (passes)", one, two, two / one, conv1, m.n_frames,
               jump);
        amcik_plan_release(&plan);
        amcik_script_release(&sc);
    }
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
    char text[sizeof SCRIPT + 16];
    int len = snprintf(text, sizeof text, SCRIPT, 0);
    if (write(fd, text, (size_t)len) == (ssize_t)len) {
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
