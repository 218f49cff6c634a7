/*
 * bench_svd.c - nanoseconds per amcik_svd (U and V included) on the IK
 * shapes m x n, m in {3, 6, 9, 12} rows (one to four end effectors), n in
 * {3, ..., 45} joints, beside two anchors timed in the same run on the same
 * matrices when they are installed (test-only dependencies, found by the
 * Makefile): GSL's Golub-Reinsch (gsl_linalg_SV_decomp, Golub & Reinsch
 * 1970) and LAPACK's one-sided Jacobi (dgesvj, Drmac & Veselic 2008).  Both
 * want a tall matrix and overwrite it, so each call includes laying the
 * matrix out for them (a copy; a transposed copy where needed), as a caller
 * of either would.  Each shape cycles through NMAT random matrices from a
 * fixed seed; a run times enough decompositions to take about RUN_NS; the
 * median and 95th percentile are over RUNS runs, the three methods' runs
 * interleaved so that a drift of the machine's speed hits them alike.  The
 * singular values are summed into a printed checksum so that no call can
 * be optimised away, and each anchor's largest singular values are checked
 * against ours.
 *
 * Then amcik_svd_warm() on the IK's shapes, cold against warm-started from
 * the basis of a matrix 1% away (an IK step), on the same matrices.
 *
 * The floors (issue 10): at least 1.6x GSL on 12 x 15 and 9 x 30, at least
 * 2x dgesvj on the 3-row shapes.
 */
#include "bench.h"
#include "amcik/svd.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifdef AMCIK_BENCH_GSL
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#endif

enum { RUNS = 9, NMAT = 32, MAXM = 12, MAXN = 45 };
#define RUN_NS 20e6

#ifdef AMCIK_BENCH_LAPACK
/* LAPACK's Fortran interface, gfortran's calling convention (the lengths
 * of the character arguments last). */
void dgesvj_(const char *joba, const char *jobu, const char *jobv, const int *m, const int *n,
             double *a, const int *lda, double *sva, const int *mv, double *v, const int *ldv,
             double *work, const int *lwork, int *info, size_t l1, size_t l2, size_t l3);
#endif

static double uniform(uint64_t *s)
{
    /* splitmix64 */
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1p-52 - 1.0;
}

enum method { OURS, GSL, LAPACK, N_METHODS };
static const char *const method_name[N_METHODS] = {"amcik", "GSL SV_decomp", "LAPACK dgesvj"};

typedef struct shape {
    int m, n, k, p;        /* k x p: the tall orientation, k >= p */
    const double *a;       /* NMAT column-major m x n matrices */
    double *s, *u, *v, *w; /* outputs and work */
    double *t;             /* k x p scratch for the anchors */
    double *work;          /* the anchors' work */
} shape;

/* The tall k x p version of matrix a (m x n column-major) into t, laid
 * out as the anchor wants it: row-major for GSL, column-major for LAPACK. */
static void tall(const shape *sh, const double *a, int row_major, double *t)
{
    int wide = sh->m < sh->n;
    for (int i = 0; i < sh->k; i++)
        for (int j = 0; j < sh->p; j++) {
            /* entry (i, j) of the tall matrix */
            double x = wide ? a[j + (size_t)i * sh->m] : a[i + (size_t)j * sh->m];
            t[row_major ? (size_t)i * sh->p + j : i + (size_t)j * sh->k] = x;
        }
}

/* One decomposition of the matrix a by method me; returns the largest singular
 * value. */
static double decompose(shape *sh, enum method me, const double *a)
{
    switch (me) {
    case OURS:
        amcik_svd(sh->m, sh->n, a, sh->m, sh->s, sh->u, sh->m, sh->v, sh->n, sh->w);
        return sh->s[0];
#ifdef AMCIK_BENCH_GSL
    case GSL: {
        /* a column-major m x n with m <= n is a^T row-major: already tall */
        if (sh->m <= sh->n)
            memcpy(sh->t, a, (size_t)sh->m * sh->n * sizeof *a);
        else
            tall(sh, a, 1, sh->t);
        gsl_matrix_view A = gsl_matrix_view_array(sh->t, (size_t)sh->k, (size_t)sh->p);
        gsl_matrix_view V = gsl_matrix_view_array(sh->work, (size_t)sh->p, (size_t)sh->p);
        gsl_vector_view S = gsl_vector_view_array(sh->s, (size_t)sh->p);
        gsl_vector_view W = gsl_vector_view_array(sh->work + sh->p * sh->p, (size_t)sh->p);
        gsl_linalg_SV_decomp(&A.matrix, &V.matrix, &S.vector, &W.vector);
        return sh->s[0];
    }
#endif
#ifdef AMCIK_BENCH_LAPACK
    case LAPACK: {
        if (sh->m >= sh->n)
            memcpy(sh->t, a, (size_t)sh->m * sh->n * sizeof *a);
        else
            tall(sh, a, 0, sh->t);
        int info, lwork = sh->k + sh->p > 6 ? sh->k + sh->p : 6, mv = 0;
        dgesvj_("G", "U", "V", &sh->k, &sh->p, sh->t, &sh->k, sh->s, &mv, sh->work, &sh->p,
                sh->work + sh->p * sh->p, &lwork, &info, 1, 1, 1);
        /* work[0] of dgesvj's work is the scale of the singular values */
        double mx = 0.0;
        for (int i = 0; i < sh->p; i++)
            mx = sh->s[i] > mx ? sh->s[i] : mx;
        return mx * sh->work[sh->p * sh->p];
    }
#endif
    default:
        return 0.0;
    }
}

static int available(enum method me)
{
    switch (me) {
    case OURS:
        return 1;
    case GSL:
#ifdef AMCIK_BENCH_GSL
        return 1;
#else
        return 0;
#endif
    case LAPACK:
#ifdef AMCIK_BENCH_LAPACK
        return 1;
#else
        return 0;
#endif
    default:
        return 0;
    }
}

/* Seconds for reps decompositions of the matrices (cycling); adds the
 * largest singular values to *check. */
static double time_reps(shape *sh, enum method me, long reps, double *check)
{
    double t0 = bench_now();
    for (long r = 0; r < reps; r++)
        *check += decompose(sh, me, sh->a + (size_t)(r % NMAT) * sh->m * sh->n);
    return bench_now() - t0;
}

/* Whether method me finds our largest singular values on every matrix. */
static int agrees(shape *sh, enum method me)
{
    for (int r = 0; r < NMAT; r++) {
        const double *a = sh->a + (size_t)r * sh->m * sh->n;
        double want = decompose(sh, OURS, a), got = decompose(sh, me, a);
        if (!(fabs(got - want) <= 1e-12 * want))
            return 0;
    }
    return 1;
}

/* The ratios the floors are about, for the table at the end. */
static void floor_row(const char *figure, double ours, double anchor, double floor,
                      const char *anchor_name)
{
    char fl[64], me[64], an[96];
    snprintf(fl, sizeof fl, ">= %.1fx %s", floor, anchor_name);
    if (anchor > 0) {
        snprintf(me, sizeof me, "%.0f ns = %.2fx", ours, anchor / ours);
        snprintf(an, sizeof an, "%s %.0f ns", anchor_name, anchor);
    } else {
        snprintf(me, sizeof me, "%.0f ns", ours);
        snprintf(an, sizeof an, "%s not installed", anchor_name);
    }
    bench_table_add(figure, fl, me, an, anchor > 0 ? anchor / ours >= floor : -1);
}

/* Nanoseconds per decomposition of each of the NMAT matrices b (m x n,
 * m < n), cold or warm-started from the basis q (m x m each) of a nearby
 * matrix; adds the largest singular values to *check. */
static double warm_reps(int m, int n, const double *b, const double *q, int warm, long reps,
                        double *u, double *v, double *s, double *w, double *check)
{
    double t0 = bench_now();
    for (long r = 0; r < reps; r++) {
        size_t i = (size_t)(r % NMAT);
        if (warm)
            memcpy(u, q + i * m * m, (size_t)m * m * sizeof *u);
        amcik_svd_warm(m, n, b + i * m * n, m, s, u, m, v, n, w, warm);
        *check += s[0];
    }
    return (bench_now() - t0) * 1e9 / (double)reps;
}

/* The IK's case of amcik_svd_warm: a Jacobian decomposed again after a
 * step (b = a + 1% noise), from a's basis, against a cold decomposition
 * of the same b; the copy of the basis is timed with the warm one. */
static void bench_warm(double *w, double *check)
{
    static const int shapes[][2] = {{6, 27}, {3, 6}, {3, 21}, {6, 12}};
    enum { WM = 6, WN = 27 };
    static double a[NMAT * WM * WN], b[NMAT * WM * WN], q[NMAT * WM * WM], s[WM], u[WM * WM],
        v[WN * WM];
    printf("  warm starts (amcik_svd_warm from the basis of a matrix 1%% away: an IK step), "
           "median of %d runs\n", RUNS);
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1];
        uint64_t seed = 20261217u + 100u * (uint64_t)m + (uint64_t)n;
        for (int e = 0; e < NMAT * m * n; e++) {
            a[e] = uniform(&seed);
            b[e] = a[e] + 0.01 * uniform(&seed);
        }
        for (int r = 0; r < NMAT; r++) {
            amcik_svd(m, n, a + (size_t)r * m * n, m, s, u, m, v, n, w);
            memcpy(q + (size_t)r * m * m, u, (size_t)m * m * sizeof *u);
        }
        long reps = 16;
        while (warm_reps(m, n, b, q, 0, reps, u, v, s, w, check) * (double)reps < RUN_NS / 4)
            reps *= 2;
        reps *= 4;
        double tc[RUNS], tw[RUNS];
        for (int r = 0; r < RUNS; r++) {
            tc[r] = warm_reps(m, n, b, q, 0, reps, u, v, s, w, check);
            tw[r] = warm_reps(m, n, b, q, 1, reps, u, v, s, w, check);
        }
        double c = bench_median(tc, RUNS), h = bench_median(tw, RUNS);
        printf("  %2d x %-2d   cold %6.0f ns, warm %6.0f ns (%.2fx)\n", m, n, c, h, c / h);
    }
}

void amcik_bench_svd(void)
{
    static const int ms[] = {3, 6, 9, 12}, ns[] = {3, 6, 9, 15, 21, 30, 45};
    static double a[NMAT * MAXM * MAXN], s[MAXN], u[MAXM * MAXN], v[MAXN * MAXN],
        t[MAXM * MAXN], work[MAXN * MAXN + 2 * MAXN + 64];
    double *w = malloc(amcik_svd_work_size(MAXM, MAXN) * sizeof *w);
    double check = 0.0;
    if (!w) {
        printf("  cannot allocate the work array\n");
        return;
    }
#ifdef AMCIK_BENCH_GSL
    gsl_set_error_handler_off();
#endif
    printf("== svd: ns per decomposition (s, U and V), median (p95) of %d runs, one core\n", RUNS);
    for (int me = GSL; me < N_METHODS; me++)
        if (!available((enum method)me))
            printf("  %s: not installed (%s), not timed\n", method_name[me],
                   me == GSL ? "libgsl-dev" : "liblapack-dev");
    printf("  shape      %18s %26s %26s\n", method_name[OURS], method_name[GSL], method_name[LAPACK]);
    for (size_t i = 0; i < sizeof ms / sizeof ms[0]; i++)
        for (size_t j = 0; j < sizeof ns / sizeof ns[0]; j++) {
            int m = ms[i], n = ns[j];
            shape sh = {m, n, m > n ? m : n, m < n ? m : n, a, s, u, v, w, t, work};
            uint64_t seed = 20240601u + 100u * (uint64_t)m + (uint64_t)n;
            for (int e = 0; e < NMAT * m * n; e++)
                a[e] = uniform(&seed);
            long reps[N_METHODS];
            double tm[N_METHODS][RUNS], med[N_METHODS], p95[N_METHODS];
            for (int me = 0; me < N_METHODS; me++) {
                if (!available((enum method)me))
                    continue;
                if (me != OURS && !agrees(&sh, (enum method)me))
                    printf("  %dx%d: %s disagrees with amcik's singular values\n", m, n,
                           method_name[me]);
                /* calibrate the repetitions to RUN_NS, warming up on the way */
                reps[me] = 16;
                while (time_reps(&sh, (enum method)me, reps[me], &check) * 1e9 < RUN_NS / 4)
                    reps[me] *= 2;
                reps[me] *= 4;
            }
            for (int r = 0; r < RUNS; r++)
                for (int me = 0; me < N_METHODS; me++)
                    if (available((enum method)me))
                        tm[me][r] = time_reps(&sh, (enum method)me, reps[me], &check) * 1e9 /
                                    (double)reps[me];
            char cell[N_METHODS][64];
            for (int me = 0; me < N_METHODS; me++) {
                med[me] = p95[me] = 0.0;
                if (!available((enum method)me)) {
                    snprintf(cell[me], sizeof cell[me], "-");
                    continue;
                }
                p95[me] = bench_p95(tm[me], RUNS);
                med[me] = bench_median(tm[me], RUNS);
                if (me == OURS)
                    snprintf(cell[me], sizeof cell[me], "%7.0f (%.0f)", med[me], p95[me]);
                else
                    snprintf(cell[me], sizeof cell[me], "%7.0f (%.0f) %5.2fx", med[me], p95[me],
                             med[me] / med[OURS]);
            }
            printf("  %2d x %-2d   %18s %26s %26s\n", m, n, cell[OURS], cell[GSL], cell[LAPACK]);
            char fig[64];
            snprintf(fig, sizeof fig, "SVD %d x %d", m, n);
            if ((m == 12 && n == 15) || (m == 9 && n == 30))
                floor_row(fig, med[OURS], med[GSL], 1.6, "GSL");
            if (m == 3 && n >= 9)
                floor_row(fig, med[OURS], med[LAPACK], 2.0, "dgesvj");
        }
    bench_warm(w, &check);
    printf("  (checksum %.6g; ratios are the anchor's time over amcik's)\n", check);
    free(w);
}
