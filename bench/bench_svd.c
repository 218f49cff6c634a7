/*
 * bench_svd.c - nanoseconds per amcik_svd (U and V included) on the IK
 * shapes m x n, m in {3, 6, 12} rows (one to four end effectors), n in
 * {3, ..., 45} joints.  Each shape cycles through NMAT random matrices from
 * a fixed seed; a run times enough decompositions to take about RUN_NS;
 * the median and 95th percentile are over RUNS runs.  The singular values
 * are summed into a printed checksum so that no call can be optimised away.
 */
#include "bench.h"
#include "amcik/svd.h"

#include <stdint.h>
#include <stdlib.h>

enum { RUNS = 9, NMAT = 32, MAXM = 12, MAXN = 45 };
#define RUN_NS 20e6

static double uniform(uint64_t *s)
{
    /* splitmix64 */
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1p-52 - 1.0;
}

/* Seconds for reps decompositions of the matrices in a (cycling); adds
 * the largest singular values to *check. */
static double time_reps(int m, int n, const double *a, long reps, double *s, double *u,
                        double *v, double *w, double *check)
{
    double t0 = bench_now();
    for (long r = 0; r < reps; r++) {
        amcik_svd(m, n, a + (size_t)(r % NMAT) * m * n, m, s, u, m, v, n, w);
        *check += s[0];
    }
    return bench_now() - t0;
}

void amcik_bench_svd(void)
{
    static const int ms[] = {3, 6, 12}, ns[] = {3, 6, 9, 15, 21, 30, 45};
    static double a[NMAT * MAXM * MAXN], s[MAXM], u[MAXM * MAXN], v[MAXN * MAXN];
    double *w = malloc(amcik_svd_work_size(MAXM, MAXN) * sizeof *w);
    double check = 0.0;
    if (!w) {
        printf("  cannot allocate the work array\n");
        return;
    }
    printf("== svd: ns per decomposition (s, U and V), median and p95 of %d runs\n", RUNS);
    for (size_t i = 0; i < sizeof ms / sizeof ms[0]; i++)
        for (size_t j = 0; j < sizeof ns / sizeof ns[0]; j++) {
            int m = ms[i], n = ns[j];
            uint64_t seed = 20240601u + 100u * (uint64_t)m + (uint64_t)n;
            for (int e = 0; e < NMAT * m * n; e++)
                a[e] = uniform(&seed);
            /* calibrate the repetitions to RUN_NS, warming up on the way */
            long reps = 16;
            while (time_reps(m, n, a, reps, s, u, v, w, &check) * 1e9 < RUN_NS / 4)
                reps *= 2;
            reps *= 4;
            double t[RUNS];
            for (int r = 0; r < RUNS; r++)
                t[r] = time_reps(m, n, a, reps, s, u, v, w, &check) * 1e9 / (double)reps;
            double p95 = bench_p95(t, RUNS), med = bench_median(t, RUNS);
            printf("  %2d x %-2d  %7.0f ns  (p95 %.0f)\n", m, n, med, p95);
        }
    printf("  (checksum %.6g)\n", check);
    free(w);
}
