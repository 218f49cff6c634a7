/*
 * bench_io.c - AMC parse and write speed, FK frames per second, and the peak
 * memory of `amcik cat` on the largest real clip (acrobatics.amc).
 */
#define _DEFAULT_SOURCE   /* wait4 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/fk.h"
#include "amcik/io.h"

#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define RUNS 15

/* Peak RSS in kB of a child running argv. */
long bench_child_rss(char *const argv[]);

/* Linux carries a process's peak RSS across fork and exec, so a child
 * started later would report the benchmark's own peak: the memory figures
 * are taken first, while this process is still small (bench.c). */
long bench_child_rss(char *const argv[])
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    extern char **environ;
    int bad = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (bad)
        return -1;
    int status;
    struct rusage ru;
    if (pid < 0 || wait4(pid, &status, 0, &ru) < 0 || !WIFEXITED(status) || WEXITSTATUS(status))
        return -1;
    return ru.ru_maxrss;
}

static double time_parse(const amcik_skeleton *sk, const char *text, size_t len, long *frames)
{
    double t[RUNS];
    for (int r = 0; r < RUNS; r++) {
        char *copy = malloc(len + 1);
        memcpy(copy, text, len + 1);
        amcik_motion m;
        amcik_error err;
        double t0 = bench_now();
        if (amcik_amc_parse(&m, sk, copy, len, "bench", &err) != AMCIK_OK) {
            printf("  parse failed: %s\n", err.msg);
            return 0;
        }
        t[r] = bench_now() - t0;
        *frames = m.n_frames;
        amcik_motion_release(&m);
    }
    return (double)len / bench_median(t, RUNS) / 1e6;
}

static double time_fk(const amcik_skeleton *sk, const amcik_motion *m)
{
    amcik_pose pose;
    amcik_error err;
    amcik_pose_init(&pose, sk, &err);
    double scale = amcik_motion_angle_scale(m), t[RUNS], sink = 0;
    int reps = 20;
    for (int r = 0; r < RUNS; r++) {
        double t0 = bench_now();
        for (int k = 0; k < reps; k++)
            for (long f = 0; f < m->n_frames; f++) {
                amcik_fk(sk, amcik_motion_frame(m, f), scale, &pose);
                sink += pose.end[3 * (sk->n_bones - 1)];
            }
        t[r] = (bench_now() - t0) / (double)(reps * m->n_frames);
    }
    amcik_pose_release(&pose);
    if (sink == 12345.678)
        printf("%g", sink);
    return 1.0 / bench_median(t, RUNS);
}

static double time_write(const amcik_skeleton *sk, const amcik_motion *m, size_t *bytes)
{
    double t[RUNS];
    char *buf = malloc(m->text_len * 2 + 4096);
    for (int r = 0; r < RUNS; r++) {
        FILE *fp = fmemopen(buf, m->text_len * 2 + 4096, "w");
        amcik_error err;
        double t0 = bench_now();
        amcik_amc_write(m, sk, fp, 0, &err);
        fflush(fp);
        t[r] = bench_now() - t0;
        *bytes = (size_t)ftell(fp);
        fclose(fp);
    }
    free(buf);
    return (double)*bytes / bench_median(t, RUNS) / 1e6;
}

void amcik_bench_io(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    amcik_skeleton sk;
    amcik_error err;
    char *text;
    size_t len;
    printf("== AMC and FK (%s), one core, median of %d runs\n", amc, RUNS);
    if (amcik_asf_load(&sk, asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_read_file(amc, &text, &len, &err) != AMCIK_OK) {
        printf("  cannot load: %s\n", err.msg);
        return;
    }
    long frames = 0;
    double parse = time_parse(&sk, text, len, &frames);
    printf("  AMC parse:  %8.1f MB/s  (%.2f MB, %ld frames)\n", parse, (double)len / 1e6, frames);
    amcik_motion m;
    amcik_amc_parse(&m, &sk, text, len, amc, &err);
    printf("  FK:         %8.0f frames/s  (%d bones, every bone's G, start, end)\n", time_fk(&sk, &m),
           sk.n_bones);
    size_t bytes;
    printf("  AMC write:  %8.1f MB/s  unchanged lines (copied)\n", time_write(&sk, &m, &bytes));
    amcik_motion_touch_all(&m, &sk);
    printf("  AMC write:  %8.1f MB/s  every line re-formatted (%%.6g)\n", time_write(&sk, &m, &bytes));
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

void amcik_bench_io_memory(void)
{
    char asf_buf[512], amc_buf[512];
    const char *asf = bench_data("subject-a/skeleton.asf", "sample.asf", asf_buf, sizeof asf_buf);
    const char *amc = bench_data("subject-a/acrobatics.amc", "walk.amc", amc_buf, sizeof amc_buf);
    struct stat st;
    if (stat(amc, &st) != 0)
        return;
    double size = (double)st.st_size / 1048576.0;
    char *argv[] = {"./amcik", "cat", "-s", (char *)asf, "-m", (char *)amc, "-o", "/dev/null", NULL};
    long rss = bench_child_rss(argv);
    printf("== memory\n  peak RSS of amcik cat on %s: %.1f MiB (limit 2 x %.2f MiB + 8 MiB = %.1f MiB)\n",
           amc, (double)rss / 1024, size, 2 * size + 8);
}
