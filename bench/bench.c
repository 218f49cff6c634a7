/*
 * bench.c - the benchmark program behind `make bench`: prints the figures the
 * issues ask for (parse/FK/write speed and memory, SVD, IK, solve).  Not a
 * test: nothing here passes or fails.  `amcik-bench [io|svd|ik|solve|retarget|matrix|bvh|report|edit]...`
 * runs only the named parts.
 */
#include "bench.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double bench_p95(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    int k = (int)(0.95 * n + 0.999999);
    return v[k > 0 ? k - 1 : 0];
}

const char *bench_data(const char *real, const char *sample, char *buf, size_t size)
{
    struct stat st;
    snprintf(buf, size, "../shared/mocap/cmu/%s", real);
    if (stat(buf, &st) == 0)
        return buf;
    snprintf(buf, size, "motions/%s", sample);
    return buf;
}

int main(int argc, char **argv)
{
    static const struct { const char *name; void (*run)(void); } parts[] = {
        {"io", amcik_bench_io}, {"svd", amcik_bench_svd}, {"ik", amcik_bench_ik},
        {"solve", amcik_bench_solve}, {"retarget", amcik_bench_retarget},
        {"matrix", amcik_bench_matrix}, {"bvh", amcik_bench_bvh},
        {"report", amcik_bench_report}, {"edit", amcik_bench_edit},
    };
    const int n = (int)(sizeof parts / sizeof parts[0]);
    setvbuf(stdout, NULL, _IOLBF, 0);
    amcik_bench_io_memory();
    amcik_bench_solve_memory();
    for (int i = 0; i < n; i++) {
        int wanted = argc < 2;
        for (int a = 1; a < argc; a++)
            wanted |= strcmp(argv[a], parts[i].name) == 0;
        if (wanted)
            parts[i].run();
    }
    return 0;
}
