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

enum { TABLE_MAX = 64 };
static struct row {
    char figure[48], floor[48], measured[64], anchor[96];
    int met;
} table[TABLE_MAX];
static int table_len;

void bench_table_add(const char *figure, const char *floor, const char *measured,
                     const char *anchor, int met)
{
    if (table_len == TABLE_MAX)
        return;
    struct row *r = &table[table_len++];
    snprintf(r->figure, sizeof r->figure, "%s", figure);
    snprintf(r->floor, sizeof r->floor, "%s", floor);
    snprintf(r->measured, sizeof r->measured, "%s", measured);
    snprintf(r->anchor, sizeof r->anchor, "%s", anchor);
    r->met = met;
}

static void print_table(void)
{
    if (!table_len)
        return;
    printf("== floors: figure, floor, measured (median), anchor in the same run\n");
    printf("  %-22s %-20s %-26s %-34s %s\n", "figure", "floor", "measured", "anchor", "");
    for (int i = 0; i < table_len; i++)
        printf("  %-22s %-20s %-26s %-34s %s\n", table[i].figure, table[i].floor,
               table[i].measured, table[i].anchor,
               table[i].met > 0 ? "ok" : table[i].met == 0 ? "BELOW" : "?");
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
    print_table();
    return 0;
}
