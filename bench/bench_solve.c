/*
 * bench_solve.c - `amcik solve` as a user runs it: the whole process (exec,
 * reading, the solve, writing the staged outputs), timed from outside, on
 * subject-a's acrobatics.amc (or the bundled walk) with four effectors
 * (both feet and both hands, offset targets on every frame).  The figures
 * of issue 10, each beside an anchor run in the same loop (so that this
 * machine's drift falls on both): frames per second on one thread and two
 * (anchors: `amcik cat` of the same file, which reads and writes it, and
 * two one-thread solves started at once, whose throughput against one is
 * what the two virtual CPUs give at that time, a ceiling for two threads);
 * peak RSS at 1, 10 and 50 times the clip (anchor: cat's); a retarget
 * (--to subject-md) against a solve of the 8-effector script of
 * bench_retarget.c on the same clip; the time of 10 and 50 times the clip.
 * The longer clips are the clip's frames repeated and renumbered, written
 * as plain text into a temporary folder that is removed at exit.
 * Then, in the library, amcik_solve_run() with the defaults and with the
 * three coherence passes of radius 8 (which the CLI runs whole-clip).
 */
#include "bench.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/io.h"
#include "amcik/script.h"
#include "amcik/solve.h"

#include <fcntl.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define RUNS 7        /* whole-process runs of the clip */
#define LONG_RUNS 5   /* ... of the 10x and 50x clips */
#define LIB_RUNS 5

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

/* The temporary folder and what is in it. */
static struct {
    int ready;
    char dir[64], four[96], passes[96], eight[96], x10[96], x50[96], out[96], out2[96], out3[96];
    char asf[512], amc[512], dst[512];
    long frames;
    double size, size10, size50;   /* MiB */
} B;

static void cleanup(void)
{
    const char *files[] = {B.four, B.passes, B.eight, B.x10, B.x50, B.out, B.out2, B.out3};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        if (files[i][0])
            unlink(files[i]);
    if (B.dir[0])
        rmdir(B.dir);
}

static int write_text(const char *path, const char *text, size_t len)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return -1;
    size_t n = fwrite(text, 1, len, fp);
    return fclose(fp) == 0 && n == len ? 0 : -1;
}

/* A line of digits alone (blanks around): a frame number. */
static int frame_line(const char *p, const char *e)
{
    while (p < e && (*p == ' ' || *p == '\t'))
        p++;
    const char *d = p;
    while (p < e && *p >= '0' && *p <= '9')
        p++;
    if (p == d)
        return 0;
    while (p < e && (*p == ' ' || *p == '\t' || *p == '\r'))
        p++;
    return p == e;
}

/* The clip k times over, its frames renumbered 1, 2, ...: plain text. */
static int repeat_clip(const char *text, size_t len, int k, const char *path, long *frames, double *mib)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return -1;
    const char *end = text + len, *first = NULL;
    for (const char *p = text; p < end && !first;) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *e = nl ? nl : end;
        if (frame_line(p, e))
            first = p;
        p = nl ? nl + 1 : end;
    }
    if (!first) {
        fclose(fp);
        return -1;
    }
    fwrite(text, 1, (size_t)(first - text), fp);
    long n = 0;
    for (int c = 0; c < k; c++)
        for (const char *p = first; p < end;) {
            const char *nl = memchr(p, '\n', (size_t)(end - p));
            const char *e = nl ? nl : end;
            if (frame_line(p, e))
                fprintf(fp, "%ld\n", ++n);
            else {
                fwrite(p, 1, (size_t)(e - p), fp);
                fputc('\n', fp);
            }
            p = nl ? nl + 1 : end;
        }
    long size = ftell(fp);
    *frames = n;
    *mib = (double)size / 1048576.0;
    return fclose(fp) == 0 ? 0 : -1;
}

/* The folder, the scripts and the long clips, once. */
static int prepare(void)
{
    if (B.ready)
        return B.ready > 0 ? 0 : -1;
    B.ready = -1;
    bench_data("subject-a/skeleton.asf", "sample.asf", B.asf, sizeof B.asf);
    bench_data("subject-a/acrobatics.amc", "walk.amc", B.amc, sizeof B.amc);
    bench_data("subject-md/md.asf", "sample.asf", B.dst, sizeof B.dst);
    snprintf(B.dir, sizeof B.dir, "/tmp/amcik-bench-XXXXXX");
    if (!mkdtemp(B.dir)) {
        B.dir[0] = '\0';
        return -1;
    }
    atexit(cleanup);
    snprintf(B.four, sizeof B.four, "%s/four.yaml", B.dir);
    snprintf(B.passes, sizeof B.passes, "%s/passes.yaml", B.dir);
    snprintf(B.eight, sizeof B.eight, "%s/eight.yaml", B.dir);
    snprintf(B.x10, sizeof B.x10, "%s/x10.amc", B.dir);
    snprintf(B.x50, sizeof B.x50, "%s/x50.amc", B.dir);
    snprintf(B.out, sizeof B.out, "%s/out.amc", B.dir);
    snprintf(B.out2, sizeof B.out2, "%s/cat.amc", B.dir);
    snprintf(B.out3, sizeof B.out3, "%s/other.amc", B.dir);
    char text[sizeof SCRIPT + 16];
    int n = snprintf(text, sizeof text, SCRIPT, 0);
    if (write_text(B.four, text, (size_t)n))
        return -1;
    n = snprintf(text, sizeof text, SCRIPT, 8);
    if (write_text(B.passes, text, (size_t)n))
        return -1;
    char *clip;
    size_t len;
    amcik_error err;
    if (amcik_read_file(B.amc, &clip, &len, &err) != AMCIK_OK)
        return -1;
    long f10, f50;
    int bad = repeat_clip(clip, len, 1, B.out, &B.frames, &B.size) ||
              repeat_clip(clip, len, 10, B.x10, &f10, &B.size10) ||
              repeat_clip(clip, len, 50, B.x50, &f50, &B.size50);
    free(clip);
    struct stat st;
    if (bad || stat(B.amc, &st) != 0)
        return -1;
    B.size = (double)st.st_size / 1048576.0;
    B.ready = 1;
    return 0;
}

/* Wall seconds of n commands started at once, until the last ends (their
 * output to /dev/null), -1 when one fails. */
static double wall_of(int n, char *const *const argv[])
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    extern char **environ;
    pid_t pid[2];
    int bad = 0, started = 0;
    double t0 = bench_now();
    for (; started < n && started < 2; started++)
        if (posix_spawn(&pid[started], argv[started][0], &fa, NULL, argv[started], environ)) {
            bad = 1;
            break;
        }
    posix_spawn_file_actions_destroy(&fa);
    for (int i = 0; i < started; i++) {
        int status;
        if (waitpid(pid[i], &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status))
            bad = 1;
    }
    return bad ? -1 : bench_now() - t0;
}

static double wall(char *const argv[])
{
    char *const *const one[] = {argv};
    return wall_of(1, one);
}

/* The median wall time of each of n commands over runs rounds, the
 * commands taken in turn within a round; with pairs, also the median over
 * the rounds of command 2k + 1's time over command 2k's, into pairs[k]. */
static int timed_rounds(int n, char *const *const argv[], int runs, double *med, double *pairs)
{
    double t[8][RUNS];
    for (int r = 0; r < runs; r++)
        for (int i = 0; i < n; i++)
            if ((t[i][r] = wall(argv[i])) < 0)
                return -1;
    for (int i = 0; i < n; i++)
        med[i] = bench_median(t[i], runs);
    for (int k = 0; pairs && k < n / 2; k++) {
        double q[RUNS];
        for (int r = 0; r < runs; r++)
            q[r] = t[2 * k + 1][r] / t[2 * k][r];
        pairs[k] = bench_median(q, runs);
    }
    return 0;
}

static int medians(int n, char *const *const argv[], int runs, double *med)
{
    return timed_rounds(n, argv, runs, med, NULL);
}

#define SOLVE(motion, script, j) \
    {"./amcik", "solve", "-s", B.asf, "-m", (motion), "-c", (script), "-o", B.out, "-j", (j), "--quiet", NULL}
#define CAT(motion) {"./amcik", "cat", "-s", B.asf, "-m", (motion), "-o", B.out2, "--quiet", NULL}

void amcik_bench_solve_memory(void)
{
    printf("== memory of amcik solve (four effectors; peak RSS of the process)\n");
    if (prepare()) {
        printf("  cannot set up %s\n", B.dir);
        return;
    }
    const char *clips[3] = {B.amc, B.x10, B.x50};
    const char *names[3] = {"solve RSS x1", "solve RSS x10", "solve RSS x50"};
    double sizes[3] = {B.size, B.size10, B.size50};
    for (int k = 0; k < 3; k++) {
        char *solve[] = SOLVE((char *)clips[k], B.four, "2");
        char *cat[] = CAT((char *)clips[k]);
        long rss = bench_child_rss(solve), crss = bench_child_rss(cat);
        double limit = 2 * sizes[k] + 8, mib = (double)rss / 1024;
        printf("  %5.1f MiB clip: solve %6.1f MiB, cat %6.1f MiB (limit 2 x file + 8 MiB = %.1f MiB)\n",
               sizes[k], mib, (double)crss / 1024, limit);
        char me[64], an[96];
        snprintf(me, sizeof me, "%.1f MiB", mib);
        snprintf(an, sizeof an, "cat %.1f MiB; file %.1f MiB", (double)crss / 1024, sizes[k]);
        bench_table_add(names[k], "<= 2 x file + 8 MiB", me, an, rss > 0 ? mib <= limit : -1);
    }
    /* The whole-clip path, for comparison: the coherence passes. */
    char *passes[] = SOLVE(B.x10, B.passes, "2");
    long rss = bench_child_rss(passes);
    printf("  %5.1f MiB clip, coherence passes (whole clip, amcik_solve_run): %.1f MiB\n", B.size10,
           (double)rss / 1024);
}

static void whole_process(void)
{
    printf("== amcik solve, whole process (exec, read, solve, write), four effectors, %ld frames, "
           "median of %d runs taken in turn with their anchors\n", B.frames, RUNS);
    char *cat[] = CAT(B.amc);
    char *one[] = SOLVE(B.amc, B.four, "1");
    char *two[] = SOLVE(B.amc, B.four, "2");
    char *other[] = {"./amcik", "solve", "-s", B.asf, "-m", B.amc, "-c", B.four, "-o", B.out3,
                     "-j", "1", "--quiet", NULL};
    char *const *cmds[] = {cat, one, two};
    /* Two one-thread solves at once, in the same loop: what this machine's
     * two virtual CPUs give two processes that share nothing. */
    char *const *pair[] = {one, other};
    double t[4][RUNS], m[4];
    for (int r = 0; r < RUNS; r++) {
        for (int i = 0; i < 3; i++)
            t[i][r] = wall(cmds[i]);
        t[3][r] = wall_of(2, pair);
        if (t[0][r] < 0 || t[1][r] < 0 || t[2][r] < 0 || t[3][r] < 0) {
            printf("  a run failed\n");
            return;
        }
    }
    /* Each round's own two-thread gain too: its two runs are a second
     * apart, so a drift over minutes falls on both. */
    double q[RUNS];
    for (int r = 0; r < RUNS; r++)
        q[r] = t[1][r] / t[2][r];
    double q_med = bench_median(q, RUNS);   /* q is sorted now */
    for (int i = 0; i < 4; i++)
        m[i] = bench_median(t[i], RUNS);
    double fps1 = (double)B.frames / m[1], fps2 = (double)B.frames / m[2], pair_x = 2 * m[1] / m[3];
    printf("  cat %.1f ms; solve: 1 thread %.1f ms (%.0f frames/s), 2 threads %.1f ms (%.0f frames/s, "
           "%.2fx)\n", 1e3 * m[0], 1e3 * m[1], fps1, 1e3 * m[2], fps2, fps2 / fps1);
    printf("  2 threads against 1, round by round: median %.2fx (%.2f-%.2fx); the floor is read on "
           "the medians above\n", q_med, q[0], q[RUNS - 1]);
    printf("  two 1-thread solves at once: %.1f ms for both (%.2fx the throughput of one)\n",
           1e3 * m[3], pair_x);
    char me[64], an[96];
    snprintf(me, sizeof me, "%.0f frames/s", fps1);
    snprintf(an, sizeof an, "cat %.1f ms, solve %.1f ms", 1e3 * m[0], 1e3 * m[1]);
    bench_table_add("solve 1 thread", ">= 25000 frames/s", me, an, fps1 >= 25000);
    snprintf(me, sizeof me, "%.2fx (%.0f frames/s)", fps2 / fps1, fps2);
    snprintf(an, sizeof an, "1 thread %.0f f/s; 2 procs %.2fx", fps1, pair_x);
    bench_table_add("solve 2 threads", ">= 1.7x 1 thread", me, an, fps2 / fps1 >= 1.7);

    /* With every output: the statistics CSV and the summary too. */
    char stats[96], summary[96];
    snprintf(stats, sizeof stats, "%s/out.csv", B.dir);
    snprintf(summary, sizeof summary, "%s/out.json", B.dir);
    char *full[] = {"./amcik", "solve", "-s", B.asf, "-m", B.amc, "-c", B.four, "-o", B.out,
                    "--stats", stats, "--summary", summary, "-j", "1", "--quiet", NULL};
    char *const *fcmds[] = {full};
    if (medians(1, fcmds, RUNS, m) == 0)
        printf("  with --stats and --summary: 1 thread %.1f ms (%.0f frames/s)\n", 1e3 * m[0],
               (double)B.frames / m[0]);
    unlink(stats);
    unlink(summary);
}

static void retarget(void)
{
    amcik_skeleton sk;
    amcik_motion mo;
    amcik_error err;
    char text[8192];
    if (amcik_asf_load(&sk, B.asf, NULL, NULL, &err) != AMCIK_OK)
        return;
    int ok = amcik_amc_load(&mo, &sk, B.amc, &err) == AMCIK_OK;
    ok = ok && bench_retarget_script(&sk, &mo, text, sizeof text) == 0 &&
         write_text(B.eight, text, strlen(text)) == 0;
    if (ok)
        amcik_motion_release(&mo);
    amcik_skeleton_release(&sk);
    if (!ok)
        return;
    printf("== amcik solve --to %s against amcik solve of the 8-effector script (bench_retarget.c) "
           "on the same clip, whole process, 1 thread, median of %d runs\n", B.dst, RUNS);
    char *to[] = {"./amcik", "solve", "-s", B.asf, "-m", B.amc, "--to", B.dst, "-o", B.out, "-j", "1",
                  "--quiet", NULL};
    char *eight[] = SOLVE(B.amc, B.eight, "1");
    char *const *cmds[] = {eight, to};
    double m[2];
    if (medians(2, cmds, RUNS, m)) {
        printf("  a run failed\n");
        return;
    }
    printf("  retarget %.1f ms, 8-effector solve %.1f ms: x%.2f\n", 1e3 * m[1], 1e3 * m[0], m[1] / m[0]);
    char me[64], an[96];
    snprintf(me, sizeof me, "x%.2f (%.1f ms)", m[1] / m[0], 1e3 * m[1]);
    snprintf(an, sizeof an, "8-effector solve %.1f ms", 1e3 * m[0]);
    bench_table_add("retarget --to", "<= 2x solve, 8 eff.", me, an, m[1] / m[0] <= 2.0);
}

static void linear(void)
{
    printf("== time against clip length: 10x and 50x the clip (%.1f and %.1f MiB), 1 thread, "
           "median of %d runs; the ratios are medians of each round's (x10, then x50 right after, "
           "so that a drift of the machine over minutes moves both)\n",
           B.size10, B.size50, LONG_RUNS);
    char *c10[] = CAT(B.x10);
    char *c50[] = CAT(B.x50);
    char *s10[] = SOLVE(B.x10, B.four, "1");
    char *s50[] = SOLVE(B.x50, B.four, "1");
    char *const *cmds[] = {c10, c50, s10, s50};
    double m[4], x[2];
    if (timed_rounds(4, cmds, LONG_RUNS, m, x)) {
        printf("  a run failed\n");
        return;
    }
    printf("  cat %.2f s -> %.2f s (x%.2f); solve %.2f s -> %.2f s (x%.2f; %.0f -> %.0f frames/s)\n",
           m[0], m[1], x[0], m[2], m[3], x[1], 10 * B.frames / m[2], 50 * B.frames / m[3]);
    char me[64], an[96];
    snprintf(me, sizeof me, "x%.2f (%.2f -> %.2f s)", x[1], m[2], m[3]);
    snprintf(an, sizeof an, "cat x%.2f", x[0]);
    /* Linear: five times the frames, five times the time, within this
     * machine's noise (10%). */
    bench_table_add("solve x10 -> x50", "<= 5.5x (linear)", me, an, x[1] <= 5.5);
}

/* Frames per second of amcik_solve_run on threads threads, median of LIB_RUNS. */
static double solve_fps(const amcik_skeleton *sk, const amcik_plan *plan, const amcik_motion *m,
                        int threads, long *converged, double *jump)
{
    double t[LIB_RUNS];
    for (int r = 0; r < LIB_RUNS; r++) {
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
    return (double)m->n_frames / bench_median(t, LIB_RUNS);
}

static void library(void)
{
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    printf("== amcik_solve_run on %s (library, no reading or writing)\n", B.amc);
    if (amcik_asf_load(&sk, B.asf, NULL, NULL, &err) != AMCIK_OK ||
        amcik_amc_load(&m, &sk, B.amc, &err) != AMCIK_OK) {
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

void amcik_bench_solve(void)
{
    if (prepare()) {
        printf("== solve: cannot set up the temporary folder\n");
        return;
    }
    whole_process();
    retarget();
    linear();
    library();
}
