/*
 * test_svd.c - the one-sided Jacobi SVD against matrices whose singular
 * values are known by construction (U diag V^T with random orthogonal
 * factors, diagonal, graded Q D and D Q^T), random, rank-deficient and
 * Hilbert matrices of every shape up to 12 x 12 plus the IK shapes; the
 * error codes, determinism, extreme scaling; and the least-squares solves
 * against answers computed independently (normal equations, Gaussian
 * elimination, hand-worked SDLS).
 *
 * Tolerances are the issue's: ||A - U S V^T||_F <= 1e-13 ||A||_F,
 * ||U^T U - I||_F and ||V^T V - I||_F <= 1e-13 (over every column: the
 * columns of zero singular values are an orthonormal completion, so the
 * bound holds for all of them), singular values within 1e-13 relative for
 * well-conditioned constructions and 1e-12 relative for graded ones whose
 * small singular values are determined to that accuracy by the entries.
 */
#include "helpers.h"
#include "amcik/svd.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* svd.c once more, as the reference of test_clones_same_bits: one copy of
 * its paths (CLONES empty) compiled for this file's target, x86-64's
 * baseline, at this file's optimisation level, its public functions
 * renamed so that the library's own stay what the other tests call. */
#define CLONES
#define amcik_svd ref_svd
#define amcik_svd_warm ref_svd_warm
#define amcik_svd_work_size ref_svd_work_size
#define amcik_lsq_work_size ref_lsq_work_size
#define amcik_lsq_apply ref_lsq_apply
#define amcik_lsq_solve ref_lsq_solve
#include "../src/svd.c"
#undef amcik_svd
#undef amcik_svd_warm
#undef amcik_svd_work_size
#undef amcik_lsq_work_size
#undef amcik_lsq_apply
#undef amcik_lsq_solve

#define TOL 1e-13
#define GRADED_TOL 1e-12

/* ---- deterministic random numbers (splitmix64) ------------------------ */

typedef struct rng {
    uint64_t s;
} rng;

static uint64_t next_u64(rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* uniform in (0, 1) */
static double uniform(rng *r)
{
    return ((double)(next_u64(r) >> 11) + 0.5) * 0x1p-53;
}

static double gauss(rng *r)
{
    double u1 = uniform(r), u2 = uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static int below(rng *r, int n)
{
    return (int)(next_u64(r) % (uint64_t)n);
}

/* ---- small dense helpers (column-major, independent of svd.c) -------- */

static double *alloc(size_t n)
{
    double *p = calloc(n ? n : 1, sizeof *p);
    assert_non_null(p);
    return p;
}

/* q (n x c, c <= n) := the first c columns of the Q of a Householder QR of
 * an n x n Gaussian matrix, with the signs fixed so that diag(R) > 0: a
 * Haar-distributed orthogonal matrix. */
static void random_orthonormal(rng *r, int n, int c, double *q)
{
    double *g = alloc((size_t)n * n), *tau = alloc((size_t)n), *sgn = alloc((size_t)n);
    for (int i = 0; i < n * n; i++)
        g[i] = gauss(r);
    for (int j = 0; j < n; j++) {
        double *x = g + j + (size_t)j * n;
        int len = n - j;
        double nrm = 0.0;
        for (int i = 0; i < len; i++)
            nrm += x[i] * x[i];
        nrm = sqrt(nrm);
        double beta = x[0] >= 0 ? -nrm : nrm;
        sgn[j] = beta < 0 ? -1.0 : 1.0;
        if (nrm == 0.0 || len == 1) {
            tau[j] = 0.0;
            sgn[j] = x[0] < 0 ? -1.0 : 1.0;
            continue;
        }
        double v0 = x[0] - beta;
        for (int i = 1; i < len; i++)
            x[i] /= v0;
        tau[j] = (beta - x[0]) / beta;
        x[0] = beta;
        for (int l = j + 1; l < n; l++) {
            double *y = g + j + (size_t)l * n;
            double w = y[0];
            for (int i = 1; i < len; i++)
                w += x[i] * y[i];
            w *= tau[j];
            y[0] -= w;
            for (int i = 1; i < len; i++)
                y[i] -= w * x[i];
        }
    }
    for (int col = 0; col < c; col++) {
        double *y = q + (size_t)col * n;
        for (int i = 0; i < n; i++)
            y[i] = i == col;
        for (int j = n - 1; j >= 0; j--) {
            if (tau[j] == 0.0)
                continue;
            const double *x = g + j + (size_t)j * n;
            double w = y[j];
            for (int i = j + 1; i < n; i++)
                w += x[i - j] * y[i];
            w *= tau[j];
            y[j] -= w;
            for (int i = j + 1; i < n; i++)
                y[i] -= w * x[i - j];
        }
        for (int i = 0; i < n; i++)
            y[i] *= sgn[col];
    }
    free(g);
    free(tau);
    free(sgn);
}

/* a (m x n) := U diag(sig) V^T with random orthonormal U (m x r), V (n x r),
 * r = min(m, n). */
static void construct(rng *r, int m, int n, const double *sig, double *a)
{
    int k = m < n ? m : n;
    double *u = alloc((size_t)m * k), *v = alloc((size_t)n * k);
    random_orthonormal(r, m, k, u);
    random_orthonormal(r, n, k, v);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++) {
            double t = 0.0;
            for (int l = 0; l < k; l++)
                t += u[i + (size_t)l * m] * sig[l] * v[j + (size_t)l * n];
            a[i + (size_t)j * m] = t;
        }
    free(u);
    free(v);
}

static int cmp_desc(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a < b) - (a > b);
}

/* ---- the checks --------------------------------------------------------- */

typedef struct result {
    int m, n, r;
    double *s, *u, *v;
} result;

static void result_free(result *res)
{
    free(res->s);
    free(res->u);
    free(res->v);
}

/* ||U^T U - I||_F over the r columns of u (len x r). */
static double orth_error(int len, int r, const double *u, int ldu)
{
    double e = 0.0;
    for (int p = 0; p < r; p++)
        for (int q = 0; q < r; q++) {
            double t = 0.0;
            for (int i = 0; i < len; i++)
                t += u[i + (size_t)p * ldu] * u[i + (size_t)q * ldu];
            t -= p == q;
            e += t * t;
        }
    return sqrt(e);
}

/* ||A - U S V^T||_F / ||A||_F (0 for the zero matrix when the product is
 * 0), everything scaled by a power of two near 1 / max |a_ij| first so
 * that the squares neither overflow nor underflow in the extreme-scaling
 * tests. */
static double recon_error(int m, int n, const double *a, int lda, const result *res)
{
    double mx = 0.0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++)
            mx = fmax(mx, fabs(a[i + (size_t)j * lda]));
    int ex = 0;
    frexp(mx, &ex);
    double e = 0.0, na = 0.0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++) {
            double t = 0.0;
            for (int l = 0; l < res->r; l++)
                t += res->u[i + (size_t)l * m] * ldexp(res->s[l], -ex) *
                     res->v[j + (size_t)l * n];
            double aij = ldexp(a[i + (size_t)j * lda], -ex);
            e += (t - aij) * (t - aij);
            na += aij * aij;
        }
    return na > 0.0 ? sqrt(e / na) : sqrt(e);
}

/* Runs amcik_svd on a and checks everything that must hold for any input:
 * success, a untouched, s finite, non-negative and descending, the
 * reconstruction and the orthonormality of u and v. */
static result svd_checked(int m, int n, const double *a, int lda)
{
    result res = {m, n, m < n ? m : n, NULL, NULL, NULL};
    res.s = alloc((size_t)res.r);
    res.u = alloc((size_t)m * res.r);
    res.v = alloc((size_t)n * res.r);
    double *w = alloc(amcik_svd_work_size(m, n));
    size_t asz = (size_t)lda * (n - 1) + m;
    double *copy = alloc(asz);
    memcpy(copy, a, asz * sizeof *a);
    int rc = amcik_svd(m, n, a, lda, res.s, res.u, m, res.v, n, w);
    assert_int_equal(rc, AMCIK_SVD_OK);
    assert_memory_equal(copy, a, asz * sizeof *a);
    for (int i = 0; i < res.r; i++) {
        assert_true(isfinite(res.s[i]) && res.s[i] >= 0.0);
        if (i > 0)
            assert_true(res.s[i] <= res.s[i - 1]);
    }
    for (int i = 0; i < m * res.r; i++)
        assert_true(isfinite(res.u[i]));
    for (int i = 0; i < n * res.r; i++)
        assert_true(isfinite(res.v[i]));
    double rec = recon_error(m, n, a, lda, &res);
    double ou = orth_error(m, res.r, res.u, m), ov = orth_error(n, res.r, res.v, n);
    if (rec > TOL || ou > TOL || ov > TOL)
        print_error("%dx%d: recon %g, U^T U - I %g, V^T V - I %g\n", m, n, rec, ou, ov);
    assert_true(rec <= TOL);
    assert_true(ou <= TOL);
    assert_true(ov <= TOL);
    free(w);
    free(copy);
    return res;
}

/* Each computed singular value within rel * sigma_i of the known one, or
 * (for known zeros) within rel * sigma_max. */
static void assert_sigma(const result *res, const double *known, double rel)
{
    double *sorted = alloc((size_t)res->r);
    memcpy(sorted, known, (size_t)res->r * sizeof *known);
    qsort(sorted, (size_t)res->r, sizeof *sorted, cmp_desc);
    for (int i = 0; i < res->r; i++) {
        double scale = sorted[i] > 0.0 ? sorted[i] : sorted[0];
        if (fabs(res->s[i] - sorted[i]) > rel * scale) {
            print_error("%dx%d: sigma_%d = %.17g, known %.17g (rel %g)\n", res->m, res->n, i,
                        res->s[i], sorted[i], fabs(res->s[i] - sorted[i]) / scale);
            fail();
        }
    }
    free(sorted);
}

static void check_known(rng *r, int m, int n, const double *sig, double rel)
{
    double *a = alloc((size_t)m * n);
    construct(r, m, n, sig, a);
    result res = svd_checked(m, n, a, m);
    assert_sigma(&res, sig, rel);
    result_free(&res);
    free(a);
}

static void check_random(rng *r, int m, int n)
{
    double *a = alloc((size_t)m * n);
    for (int i = 0; i < m * n; i++)
        a[i] = 2.0 * uniform(r) - 1.0;
    result res = svd_checked(m, n, a, m);
    result_free(&res);
    free(a);
}

/* Shuffles x (n) in place. */
static void shuffle(rng *r, int n, int *x)
{
    for (int i = n - 1; i > 0; i--) {
        int j = below(r, i + 1), t = x[i];
        x[i] = x[j];
        x[j] = t;
    }
}

/* ---- decompositions ------------------------------------------------------ */

/* Random matrices, well-conditioned constructions, clustered singular
 * values and rank-deficient constructions on every shape up to 12 x 12. */
static void test_all_small_shapes(void **state)
{
    (void)state;
    rng r = {1};
    double sig[12];
    for (int m = 1; m <= 12; m++)
        for (int n = 1; n <= 12; n++) {
            int k = m < n ? m : n;
            for (int rep = 0; rep < 4; rep++)
                check_random(&r, m, n);
            for (int rep = 0; rep < 4; rep++) {
                for (int i = 0; i < k; i++)
                    sig[i] = 0.1 + uniform(&r);
                check_known(&r, m, n, sig, TOL);
            }
            /* clusters: equal and nearly equal singular values */
            for (int i = 0; i < k; i++)
                sig[i] = i < k / 2 ? 1.0 : 0.5 * (1.0 + 1e-9 * i);
            check_known(&r, m, n, sig, TOL);
            for (int i = 0; i < k; i++)
                sig[i] = 3.0;
            check_known(&r, m, n, sig, TOL);
            /* rank deficient: trailing zeros, then zeros mixed in */
            for (int rank = 0; rank < k; rank++) {
                for (int i = 0; i < k; i++)
                    sig[i] = i < rank ? 0.2 + uniform(&r) : 0.0;
                check_known(&r, m, n, sig, TOL);
            }
        }
}

/* The IK shapes (3 rows per end effector), the extremes of the size range
 * and single rows and columns. */
static void test_ik_and_extreme_shapes(void **state)
{
    (void)state;
    static const int shapes[][2] = {
        {3, 21}, {3, 30}, {6, 45}, {45, 6}, {64, 64}, {1, 1},  {30, 1}, {1, 30}, {256, 1},
        {1, 256}, {3, 256}, {256, 3}, {12, 45}, {45, 12}, {9, 60}, {21, 3}, {40, 40},
    };
    rng r = {2};
    double sig[64];
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
        int reps = m * n > 1000 ? 2 : 10;
        for (int rep = 0; rep < reps; rep++) {
            check_random(&r, m, n);
            for (int i = 0; i < k; i++)
                sig[i] = 0.1 + uniform(&r);
            check_known(&r, m, n, sig, TOL);
            for (int i = 0; i < k; i++)
                sig[i] = i % 3 == 2 ? 0.0 : 0.1 + uniform(&r);
            check_known(&r, m, n, sig, TOL);
        }
    }
}

/* Diagonal matrices with signs, zeros and permuted rows and columns: the
 * singular values are the absolute diagonal, to rounding. */
static void test_diagonal(void **state)
{
    (void)state;
    rng r = {3};
    for (int m = 1; m <= 12; m++)
        for (int n = 1; n <= 12; n++)
            for (int rep = 0; rep < 3; rep++) {
                int k = m < n ? m : n;
                double *a = alloc((size_t)m * n), d[12];
                int rows[12], cols[12];
                for (int i = 0; i < 12; i++)
                    rows[i] = cols[i] = i;
                shuffle(&r, m, rows);
                shuffle(&r, n, cols);
                for (int i = 0; i < k; i++) {
                    d[i] = (uniform(&r) < 0.5 ? -1.0 : 1.0) * pow(10.0, -6.0 * uniform(&r));
                    if (rep == 2 && i % 2 == 1)
                        d[i] = 0.0;
                    a[rows[i] + (size_t)cols[i] * m] = d[i];
                }
                result res = svd_checked(m, n, a, m);
                double ad[12];
                for (int i = 0; i < k; i++)
                    ad[i] = fabs(d[i]);
                assert_sigma(&res, ad, 1e-15);
                result_free(&res);
                free(a);
            }
}

/* One graded m x n matrix whose singular values d (1 down to 1e-12, in a
 * shuffled order) are determined to high relative accuracy by its
 * entries: kind 0 is Q D (a k x k orthonormal Q with columns scaled, one-
 * sided Jacobi's home ground, Demmel & Veselic), kind 1 D Q^T (rows
 * scaled), both scattered into random rows (tall) or columns (wide) of an
 * otherwise zero matrix; kind 2 a dense Q D (tall, Q m x k) or D Q^T
 * (wide). */
static void check_graded(rng *r, int m, int n, int kind)
{
    int k = m < n ? m : n, big = m > n ? m : n;
    double *d = alloc((size_t)k), *q = alloc((size_t)big * k), *a = alloc((size_t)m * n);
    int *perm = calloc((size_t)big, sizeof *perm), *dord = calloc((size_t)k, sizeof *dord);
    assert_true(perm && dord);
    for (int i = 0; i < k; i++)
        dord[i] = i;
    shuffle(r, k, dord);
    for (int i = 0; i < k; i++)
        d[i] = k == 1 ? 1.0 : pow(10.0, -12.0 * dord[i] / (k - 1));
    for (int i = 0; i < big; i++)
        perm[i] = i;
    shuffle(r, big, perm);
    if (kind < 2) {
        random_orthonormal(r, k, k, q);
        for (int i = 0; i < k; i++)
            for (int j = 0; j < k; j++) {
                double core = kind == 1 ? d[i] * q[j + (size_t)i * k] : q[i + (size_t)j * k] * d[j];
                int ai = m >= n ? perm[i] : i, aj = m >= n ? j : perm[j];
                a[ai + (size_t)aj * m] = core;
            }
    } else {
        random_orthonormal(r, big, k, q);
        for (int i = 0; i < m; i++)
            for (int j = 0; j < n; j++)
                a[i + (size_t)j * m] = m >= n ? q[i + (size_t)j * m] * d[j]
                                              : d[i] * q[j + (size_t)i * n];
    }
    result res = svd_checked(m, n, a, m);
    assert_sigma(&res, d, GRADED_TOL);
    result_free(&res);
    free(d);
    free(q);
    free(a);
    free(perm);
    free(dord);
}

/* Graded matrices on every shape up to 14 x 14 and on shapes that take
 * the QR-preconditioned path, singular values within 1e-12 relative.
 * General U diag(10^0 .. 10^-12) V^T only determines its singular values to
 * ||A|| eps absolutely, which is what is checked for those. */
static void test_graded(void **state)
{
    (void)state;
    rng r = {4};
    for (int m = 1; m <= 14; m++)
        for (int n = 1; n <= 14; n++)
            for (int kind = 0; kind < 3; kind++)
                check_graded(&r, m, n, kind);
    static const int qr_shapes[][2] = {{40, 10}, {10, 40}, {20, 20}, {64, 16}, {16, 64}};
    for (size_t t = 0; t < sizeof qr_shapes / sizeof qr_shapes[0]; t++)
        for (int kind = 0; kind < 3; kind++)
            check_graded(&r, qr_shapes[t][0], qr_shapes[t][1], kind);
    for (int m = 2; m <= 12; m++)
        for (int n = 2; n <= 12; n++) {
            int k = m < n ? m : n;
            double d[12];
            for (int i = 0; i < k; i++)
                d[i] = pow(10.0, -12.0 * i / (k - 1));
            double *a = alloc((size_t)m * n);
            construct(&r, m, n, d, a);
            result res = svd_checked(m, n, a, m);
            for (int i = 0; i < k; i++)
                assert_near(res.s[i], d[i], TOL);
            result_free(&res);
            free(a);
        }
}

/* Hilbert matrices (symmetric positive definite, so the singular values are
 * the eigenvalues): their sum is the trace, their product the Cauchy
 * determinant, which the ill-conditioning limits to n <= 5 here.  Also
 * rectangular Hilbert-like 1 / (i + j + 1). */
static void test_hilbert(void **state)
{
    (void)state;
    for (int m = 1; m <= 12; m++)
        for (int n = 1; n <= 12; n++) {
            double *a = alloc((size_t)m * n);
            for (int j = 0; j < n; j++)
                for (int i = 0; i < m; i++)
                    a[i + (size_t)j * m] = 1.0 / (i + j + 1);
            result res = svd_checked(m, n, a, m);
            if (m == n) {
                double trace = 0.0, sum = 0.0;
                for (int i = 0; i < n; i++) {
                    trace += 1.0 / (2 * i + 1);
                    sum += res.s[i];
                }
                assert_near(sum, trace, TOL * trace);
                if (n <= 5) {
                    long double det = 1.0L, prod = 1.0L;
                    for (int i = 0; i < n; i++)
                        for (int j = 0; j < n; j++) {
                            if (i < j)
                                det *= (long double)(j - i) * (j - i);
                            det /= (long double)(i + j + 1);
                        }
                    for (int i = 0; i < n; i++)
                        prod *= res.s[i];
                    assert_near((double)(prod / det), 1.0, 1e-9);
                }
            }
            result_free(&res);
            free(a);
        }
}

/* The zero matrix (s = 0, u and v the leading identity columns), a single
 * nonzero entry, every other column (or row) zero with one repeated, and a
 * rank-one matrix, all m x n. */
static void check_zero_and_repeated(rng *r, int m, int n)
{
    int k = m < n ? m : n;
    double *a = alloc((size_t)m * n);
    result z = svd_checked(m, n, a, m);
    for (int i = 0; i < k; i++)
        assert_true(z.s[i] == 0.0);
    for (int j = 0; j < k; j++) {
        for (int i = 0; i < m; i++)
            assert_true(z.u[i + (size_t)j * m] == (i == j));
        for (int i = 0; i < n; i++)
            assert_true(z.v[i + (size_t)j * n] == (i == j));
    }
    result_free(&z);
    a[below(r, m) + (size_t)below(r, n) * m] = -2.5;
    result one = svd_checked(m, n, a, m);
    assert_true(one.s[0] == 2.5);
    for (int i = 1; i < k; i++)
        assert_true(one.s[i] == 0.0);
    result_free(&one);
    for (int i = 0; i < m * n; i++)
        a[i] = 2.0 * uniform(r) - 1.0;
    for (int j = 1; j < n; j += 2)
        for (int i = 0; i < m; i++)
            a[i + (size_t)j * m] = 0.0;
    if (n > 2)
        memcpy(a + 2 * (size_t)m, a, (size_t)m * sizeof *a);
    result res = svd_checked(m, n, a, m);
    result_free(&res);
    for (int i = 0; i < m * n; i++)
        a[i] = 2.0 * uniform(r) - 1.0;
    for (int j = 0; j < n; j++) {
        for (int i = 1; i < m; i += 2)
            a[i + (size_t)j * m] = 0.0;
        if (m > 2)
            a[2 + (size_t)j * m] = a[(size_t)j * m];
    }
    res = svd_checked(m, n, a, m);
    result_free(&res);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++)
            a[i + (size_t)j * m] = (i + 1.0) * (1.0 - 0.3 * j);
    res = svd_checked(m, n, a, m);
    result_free(&res);
    free(a);
}

/* Every shape up to 10 x 10, and shapes that take the QR path. */
static void test_zero_and_repeated(void **state)
{
    (void)state;
    rng r = {5};
    for (int m = 1; m <= 10; m++)
        for (int n = 1; n <= 10; n++)
            check_zero_and_repeated(&r, m, n);
    static const int qr_shapes[][2] = {{40, 10}, {10, 40}, {20, 20}, {48, 16}};
    for (size_t t = 0; t < sizeof qr_shapes / sizeof qr_shapes[0]; t++)
        check_zero_and_repeated(&r, qr_shapes[t][0], qr_shapes[t][1]);
}

/* ---- scaling ------------------------------------------------------------ */

static int all_normal_or_zero(int len, const double *x)
{
    for (int i = 0; i < len; i++)
        if (!(x[i] == 0.0 || isnormal(x[i])))
            return 0;
    return 1;
}

/* Power-of-two multiples give the same vectors bit for bit and exactly
 * scaled singular values; 1e-150 and 1e150 multiples give singular values
 * scaled to rounding, all normal numbers. */
static void test_extreme_scaling(void **state)
{
    (void)state;
    rng r = {6};
    static const int shapes[][2] = {{3, 21}, {6, 6}, {12, 5}, {1, 7}, {8, 1}, {45, 6},
                                    {40, 10}, {20, 20}};
    static const double factors[] = {1e-150, 1e150, 1e-300, 1e300, 0x1p-900, 0x1p900};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
        double *a = alloc((size_t)m * n), *b = alloc((size_t)m * n);
        for (int i = 0; i < m * n; i++)
            a[i] = 2.0 * uniform(&r) - 1.0;
        result ref = svd_checked(m, n, a, m);
        for (size_t f = 0; f < sizeof factors / sizeof factors[0]; f++) {
            for (int i = 0; i < m * n; i++)
                b[i] = a[i] * factors[f];
            result res = svd_checked(m, n, b, m);
            assert_true(all_normal_or_zero(k, res.s));
            int exact = frexp(factors[f], &(int){0}) == 0.5;
            for (int i = 0; i < k; i++) {
                double want = ref.s[i] * factors[f];
                if (exact)
                    assert_true(res.s[i] == want);
                else
                    assert_near(res.s[i] / factors[f], ref.s[i], TOL * ref.s[0]);
            }
            if (exact) {
                assert_memory_equal(res.u, ref.u, (size_t)m * k * sizeof(double));
                assert_memory_equal(res.v, ref.v, (size_t)n * k * sizeof(double));
            }
            result_free(&res);
        }
        result_free(&ref);
        free(a);
        free(b);
    }
}

/* Entries from 1e-150 to 1e150 in one matrix: diagonal, graded D Q^T
 * whose rows are 1e150 down to 1e-150 times orthonormal rows, and
 * subnormal entries. */
static void test_mixed_magnitudes(void **state)
{
    (void)state;
    rng r = {7};
    double diag[4] = {1e150, 0.0, 0.0, 1e-150};
    result res = svd_checked(2, 2, diag, 2);
    assert_true(res.s[0] == 1e150);
    assert_true(res.s[1] == 1e-150);
    result_free(&res);

    double d[3] = {1e150, 1.0, 1e-150};
    for (int rep = 0; rep < 20; rep++) {
        int n = 3 + below(&r, 40);
        double *q = alloc((size_t)n * 3), *a = alloc((size_t)3 * n);
        random_orthonormal(&r, n, 3, q);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < n; j++)
                a[i + (size_t)j * 3] = d[i] * q[j + (size_t)i * n];
        res = svd_checked(3, n, a, 3);
        assert_sigma(&res, d, GRADED_TOL);
        assert_true(all_normal_or_zero(3, res.s));
        result_free(&res);
        free(q);
        free(a);
    }

    /* the same through the QR path: ten rows from 1e150 down to 1e-150 */
    double d10[10];
    for (int i = 0; i < 10; i++)
        d10[i] = pow(10.0, 150.0 - 300.0 * i / 9);
    for (int rep = 0; rep < 5; rep++) {
        double *q = alloc(40 * 10), *a = alloc(10 * 40), *at = alloc(40 * 10);
        random_orthonormal(&r, 40, 10, q);
        for (int i = 0; i < 10; i++)
            for (int j = 0; j < 40; j++) {
                a[i + (size_t)j * 10] = d10[i] * q[j + (size_t)i * 40];
                at[j + (size_t)i * 40] = a[i + (size_t)j * 10];
            }
        res = svd_checked(10, 40, a, 10);
        assert_sigma(&res, d10, GRADED_TOL);
        assert_true(all_normal_or_zero(10, res.s));
        result_free(&res);
        res = svd_checked(40, 10, at, 40);
        assert_sigma(&res, d10, GRADED_TOL);
        result_free(&res);
        free(q);
        free(a);
        free(at);
    }

    /* subnormal input: exact powers of two survive exactly */
    double tiny[4] = {0x1p-1060, 0.0, 0.0, -0x1p-1065};
    res = svd_checked(2, 2, tiny, 2);
    assert_true(res.s[0] == 0x1p-1060);
    assert_true(res.s[1] == 0x1p-1065);
    result_free(&res);
}

/* ---- interface ------------------------------------------------------------ */

static void test_error_codes(void **state)
{
    (void)state;
    double a[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
    double s[4], u[16], v[16], w[256];
    assert_int_equal(amcik_svd(0, 2, a, 2, s, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 0, a, 2, s, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(-1, 2, a, 2, s, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(257, 2, a, 257, s, u, 257, v, 2, w), AMCIK_SVD_ETOOBIG);
    assert_int_equal(amcik_svd(2, 257, a, 2, s, u, 2, v, 257, w), AMCIK_SVD_ETOOBIG);
    assert_int_equal(amcik_svd(3, 2, a, 2, s, u, 3, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(3, 2, a, 3, s, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 3, a, 2, s, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 2, NULL, 2, s, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 2, a, 2, NULL, u, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 2, a, 2, s, NULL, 2, v, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 2, a, 2, s, u, 2, NULL, 2, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_svd(2, 2, a, 2, s, u, 2, v, 2, NULL), AMCIK_SVD_EARG);
    static const double bad[] = {NAN, INFINITY, -INFINITY};
    for (int b = 0; b < 3; b++)
        for (int pos = 0; pos < 6; pos++) {
            double c[6] = {1, 2, 3, 4, 5, 6};
            c[pos] = bad[b];
            assert_int_equal(amcik_svd(2, 3, c, 2, s, u, 2, v, 3, w), AMCIK_SVD_ENONFINITE);
            assert_int_equal(amcik_svd(3, 2, c, 3, s, u, 3, v, 2, w), AMCIK_SVD_ENONFINITE);
        }
    /* rows beyond m in the leading dimension are not part of a */
    double padded[6] = {1, 2, NAN, 3, 4, INFINITY};
    assert_int_equal(amcik_svd(2, 2, padded, 3, s, u, 2, v, 2, w), AMCIK_SVD_OK);
    assert_true(amcik_svd_work_size(0, 3) == 0);
    assert_true(amcik_svd_work_size(3, 257) == 0);
    assert_true(amcik_svd_work_size(1, 1) > 0);
    assert_true(amcik_svd_work_size(3, 30) == amcik_svd_work_size(30, 3));
    assert_true(amcik_svd_work_size(256, 256) > amcik_svd_work_size(255, 256));
}

/* Same input, same bits: twice over with different garbage in the work
 * array, with padded leading dimensions (whose padding is left alone), and
 * for the transpose, whose decomposition is this one with u and v swapped. */
static void test_determinism(void **state)
{
    (void)state;
    rng r = {8};
    static const int shapes[][2] = {{3, 21}, {21, 3}, {7, 7}, {12, 45}, {1, 5}, {5, 1}, {64, 64}};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
        int lda = m + 3, ldu = m + 2, ldv = n + 5;
        size_t ws = amcik_svd_work_size(m, n);
        double *a = alloc((size_t)lda * n), *at = alloc((size_t)n * m);
        double *w = alloc(ws), *s1 = alloc((size_t)k), *s2 = alloc((size_t)k);
        double *u1 = alloc((size_t)m * k), *v1 = alloc((size_t)n * k);
        double *u2 = alloc((size_t)ldu * k), *v2 = alloc((size_t)ldv * k);
        for (int j = 0; j < n; j++)
            for (int i = 0; i < lda; i++)
                a[i + (size_t)j * lda] = i < m ? gauss(&r) : NAN;
        for (size_t i = 0; i < ws; i++)
            w[i] = 1.0 + (double)i;
        assert_int_equal(amcik_svd(m, n, a, lda, s1, u1, m, v1, n, w), AMCIK_SVD_OK);
        for (size_t i = 0; i < ws; i++)
            w[i] = i % 2 ? NAN : -1e300;
        for (size_t i = 0; i < (size_t)ldu * k; i++)
            u2[i] = 42.0;
        for (size_t i = 0; i < (size_t)ldv * k; i++)
            v2[i] = 43.0;
        assert_int_equal(amcik_svd(m, n, a, lda, s2, u2, ldu, v2, ldv, w), AMCIK_SVD_OK);
        assert_memory_equal(s1, s2, (size_t)k * sizeof *s1);
        for (int j = 0; j < k; j++) {
            assert_memory_equal(u1 + (size_t)j * m, u2 + (size_t)j * ldu, (size_t)m * 8);
            assert_memory_equal(v1 + (size_t)j * n, v2 + (size_t)j * ldv, (size_t)n * 8);
            for (int i = m; i < ldu; i++)
                assert_true(u2[i + (size_t)j * ldu] == 42.0);
            for (int i = n; i < ldv; i++)
                assert_true(v2[i + (size_t)j * ldv] == 43.0);
        }
        if (m == n)
            goto done;
        /* the transpose (of a non-square a: both are decomposed as the
         * same tall matrix) */
        for (int j = 0; j < n; j++)
            for (int i = 0; i < m; i++)
                at[j + (size_t)i * n] = a[i + (size_t)j * lda];
        assert_int_equal(amcik_svd(n, m, at, n, s2, v2, n, u2, m, w), AMCIK_SVD_OK);
        assert_memory_equal(s1, s2, (size_t)k * sizeof *s1);
        assert_memory_equal(u1, u2, (size_t)m * k * sizeof *u1);
        assert_memory_equal(v1, v2, (size_t)n * k * sizeof *v1);
    done:
        free(a);
        free(at);
        free(w);
        free(s1);
        free(s2);
        free(u1);
        free(v1);
        free(u2);
        free(v2);
    }
}

/* The library picks its AVX2 copy of the paths on a CPU that has AVX2 and
 * the baseline copy elsewhere; both must give the bits of the reference
 * (svd.c compiled into this file as one baseline copy, see the top), so
 * that a clip solves to the same bytes on every x86-64 machine.  Both
 * paths (direct and QR), wide and tall, random, graded, rank-deficient
 * and scaled to the extremes, with work arrays of different garbage. */
static void test_clones_same_bits(void **state)
{
    (void)state;
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
    if (!__builtin_cpu_supports("avx2"))
        print_message("note: no AVX2 here, the library ran its baseline copy\n");
#endif
    rng r = {10};
    static const int shapes[][2] = {{3, 3},  {3, 7},   {3, 21},  {3, 45},  {6, 30},
                                    {9, 30}, {12, 15}, {15, 12}, {12, 45}, {7, 7},
                                    {8, 24}, {16, 16}, {5, 60},  {40, 33}, {1, 9}};
    int compared = 0;
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++)
        for (int kind = 0; kind < 4; kind++) {
            int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
            size_t ws = amcik_svd_work_size(m, n);
            assert_true(ref_svd_work_size(m, n) == ws);
            double *a = alloc((size_t)m * n), *w = alloc(ws);
            double *s1 = alloc((size_t)k), *u1 = alloc((size_t)m * k), *v1 = alloc((size_t)n * k);
            double *s2 = alloc((size_t)k), *u2 = alloc((size_t)m * k), *v2 = alloc((size_t)n * k);
            for (int j = 0; j < n; j++)
                for (int i = 0; i < m; i++) {
                    double x = gauss(&r);
                    if (kind == 1) /* graded rows and columns */
                        x = ldexp(x, (i * 7 + j * 5) % 60 - 30);
                    else if (kind == 2) /* rank <= 2: columns j and j mod 2 parallel */
                        x = (j % 2 ? 1.0 : -3.0) * (double)(i + 1) * (j + 1) +
                            (j % 3 == 0 ? (double)i * i : 0.0);
                    else if (kind == 3)
                        x = ldexp(x, -1000);
                    a[i + (size_t)j * m] = x;
                }
            for (size_t i = 0; i < ws; i++)
                w[i] = (double)i;
            assert_int_equal(amcik_svd(m, n, a, m, s1, u1, m, v1, n, w), AMCIK_SVD_OK);
            for (size_t i = 0; i < ws; i++)
                w[i] = -1e300;
            assert_int_equal(ref_svd(m, n, a, m, s2, u2, m, v2, n, w), AMCIK_SVD_OK);
            assert_memory_equal(s1, s2, (size_t)k * sizeof *s1);
            assert_memory_equal(u1, u2, (size_t)m * k * sizeof *u1);
            assert_memory_equal(v1, v2, (size_t)n * k * sizeof *v1);
            /* warm-started from one random basis, in both copies */
            double *sq1 = m < n ? u1 : v1, *sq2 = m < n ? u2 : v2;
            int ldsq = m < n ? m : n;
            random_orthonormal(&r, k, k, sq1);
            for (int j = 0; j < k; j++)
                memcpy(sq2 + (size_t)j * ldsq, sq1 + (size_t)j * ldsq, (size_t)k * sizeof *sq1);
            assert_int_equal(amcik_svd_warm(m, n, a, m, s1, u1, m, v1, n, w, 1), AMCIK_SVD_OK);
            assert_int_equal(ref_svd_warm(m, n, a, m, s2, u2, m, v2, n, w, 1), AMCIK_SVD_OK);
            assert_memory_equal(s1, s2, (size_t)k * sizeof *s1);
            assert_memory_equal(u1, u2, (size_t)m * k * sizeof *u1);
            assert_memory_equal(v1, v2, (size_t)n * k * sizeof *v1);
            compared++;
            free(a);
            free(w);
            free(s1);
            free(u1);
            free(v1);
            free(s2);
            free(u2);
            free(v2);
        }
    assert_int_equal(compared, 60);
}

/* ---- warm starts ---------------------------------------------------------- */

/* The decomposition of a (m x n, known singular values sig) warm-started
 * from v0 (r x r), as svd_checked() checks a cold one, and its singular
 * values against sig. */
static void check_warm(int m, int n, const double *a, const double *v0, const double *sig)
{
    int r = m < n ? m : n;
    double *s = alloc((size_t)r), *u = alloc((size_t)m * r), *v = alloc((size_t)n * r);
    double *w = alloc(amcik_svd_work_size(m, n));
    double *sq = m < n ? u : v;
    int ldsq = m < n ? m : n;
    for (int j = 0; j < r; j++)
        memcpy(sq + (size_t)j * ldsq, v0 + (size_t)j * r, (size_t)r * sizeof *v0);
    assert_int_equal(amcik_svd_warm(m, n, a, m, s, u, m, v, n, w, 1), AMCIK_SVD_OK);
    result res = {m, n, r, s, u, v};
    double rec = recon_error(m, n, a, m, &res);
    double ou = orth_error(m, r, u, m), ov = orth_error(n, r, v, n);
    if (rec > TOL || ou > TOL || ov > TOL)
        print_error("%dx%d warm: recon %g, U^T U - I %g, V^T V - I %g\n", m, n, rec, ou, ov);
    assert_true(rec <= TOL);
    assert_true(ou <= TOL);
    assert_true(ov <= TOL);
    for (int i = 1; i < r; i++)
        assert_true(s[i] <= s[i - 1]);
    assert_sigma(&res, sig, TOL);
    result_free(&res);
    free(w);
}

/* Any orthogonal start gives the decomposition: a random one, the exact
 * answer's own basis (nothing left to rotate: the result keeps the start's
 * signs), the basis of a nearby
 * matrix (the IK's case) and, on a rank-deficient matrix, a random one;
 * on the IK's shapes, wide and tall, and on both sides of the direct
 * path's sizes. */
static void test_warm_start(void **state)
{
    (void)state;
    rng r = {21};
    static const int shapes[][2] = {{6, 27}, {3, 6},  {3, 21}, {27, 6}, {6, 3}, {5, 5},
                                    {1, 9},  {9, 1},  {7, 15}, {15, 7}, {12, 15}, {2, 2}};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
        double sig[16], *a = alloc((size_t)m * n), *v0 = alloc((size_t)k * k);
        double *u = alloc((size_t)m * k), *v = alloc((size_t)n * k), *s = alloc((size_t)k);
        double *w = alloc(amcik_svd_work_size(m, n));
        for (int i = 0; i < k; i++)
            sig[i] = 0.1 + uniform(&r);
        construct(&r, m, n, sig, a);
        random_orthonormal(&r, k, k, v0);
        check_warm(m, n, a, v0, sig);
        /* the answer's own basis, then a nearby matrix's */
        assert_int_equal(amcik_svd(m, n, a, m, s, u, m, v, n, w), AMCIK_SVD_OK);
        double *sq = m < n ? u : v;
        int ldsq = m < n ? m : n;
        for (int j = 0; j < k; j++)
            for (int i = 0; i < k; i++)
                v0[i + (size_t)j * k] = -sq[i + (size_t)j * ldsq];
        check_warm(m, n, a, v0, sig);
        /* from the answer's basis with its signs flipped, the sweeps rotate
         * nothing, and the start's signs are the result's: it was used */
        for (int j = 0; j < k; j++)
            memcpy(sq + (size_t)j * ldsq, v0 + (size_t)j * k, (size_t)k * sizeof *v0);
        assert_int_equal(amcik_svd_warm(m, n, a, m, s, u, m, v, n, w, 1), AMCIK_SVD_OK);
        for (int j = 0; j < k; j++)
            for (int i = 0; i < k; i++)
                assert_true(fabs(sq[i + (size_t)j * ldsq] - v0[i + (size_t)j * k]) < 1e-12);
        double *b = alloc((size_t)m * n), sig_b[16];
        rng r2 = r;
        construct(&r2, m, n, sig, b);
        for (int i = 0; i < m * n; i++)
            b[i] = a[i] + 1e-3 * b[i];
        assert_int_equal(amcik_svd(m, n, b, m, sig_b, u, m, v, n, w), AMCIK_SVD_OK);
        check_warm(m, n, b, v0, sig_b);
        /* rank k - 1 */
        sig[k - 1] = 0.0;
        construct(&r, m, n, sig, a);
        random_orthonormal(&r, k, k, v0);
        check_warm(m, n, a, v0, sig);
        free(a);
        free(b);
        free(v0);
        free(u);
        free(v);
        free(s);
        free(w);
    }
}

/* warm = 0 is amcik_svd(), bit for bit; the identity as the start gives
 * the same values (the product adds signed zeros only); the preconditioned
 * path (12 x 45) ignores any start. */
static void test_warm_identity_and_qr(void **state)
{
    (void)state;
    rng r = {22};
    static const int shapes[][2] = {{6, 27}, {27, 6}, {3, 6}, {12, 45}, {45, 12}};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
        int qr = k >= 8;
        double *a = alloc((size_t)m * n), *w = alloc(amcik_svd_work_size(m, n));
        double *s1 = alloc((size_t)k), *u1 = alloc((size_t)m * k), *v1 = alloc((size_t)n * k);
        double *s2 = alloc((size_t)k), *u2 = alloc((size_t)m * k), *v2 = alloc((size_t)n * k);
        for (int i = 0; i < m * n; i++)
            a[i] = gauss(&r);
        assert_int_equal(amcik_svd(m, n, a, m, s1, u1, m, v1, n, w), AMCIK_SVD_OK);
        for (int i = 0; i < m * k; i++)
            u2[i] = 7.0;   /* garbage: warm = 0 reads no start */
        for (int i = 0; i < n * k; i++)
            v2[i] = 7.0;
        assert_int_equal(amcik_svd_warm(m, n, a, m, s2, u2, m, v2, n, w, 0), AMCIK_SVD_OK);
        assert_memory_equal(s1, s2, (size_t)k * sizeof *s1);
        assert_memory_equal(u1, u2, (size_t)m * k * sizeof *u1);
        assert_memory_equal(v1, v2, (size_t)n * k * sizeof *v1);
        double *sq = m < n ? u2 : v2;
        int ldsq = m < n ? m : n;
        if (qr)
            random_orthonormal(&r, k, k, sq);
        else
            for (int j = 0; j < k; j++)
                for (int i = 0; i < k; i++)
                    sq[i + (size_t)j * ldsq] = i == j;
        assert_int_equal(amcik_svd_warm(m, n, a, m, s2, u2, m, v2, n, w, 1), AMCIK_SVD_OK);
        assert_memory_equal(s1, s2, (size_t)k * sizeof *s1);
        for (int i = 0; i < m * k; i++)
            assert_true(u1[i] == u2[i]);
        for (int i = 0; i < n * k; i++)
            assert_true(v1[i] == v2[i]);
        free(a);
        free(w);
        free(s1);
        free(u1);
        free(v1);
        free(s2);
        free(u2);
        free(v2);
    }
}

/* ---- least squares -------------------------------------------------------- */

/* Solves the n x n system g x = h by Gaussian elimination with partial
 * pivoting (g and h are overwritten). */
static void gauss_solve(int n, double *g, double *h, double *x)
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int i = c + 1; i < n; i++)
            if (fabs(g[i + (size_t)c * n]) > fabs(g[p + (size_t)c * n]))
                p = i;
        for (int j = 0; j < n; j++) {
            double t = g[c + (size_t)j * n];
            g[c + (size_t)j * n] = g[p + (size_t)j * n];
            g[p + (size_t)j * n] = t;
        }
        double t = h[c];
        h[c] = h[p];
        h[p] = t;
        for (int i = c + 1; i < n; i++) {
            double f = g[i + (size_t)c * n] / g[c + (size_t)c * n];
            for (int j = c; j < n; j++)
                g[i + (size_t)j * n] -= f * g[c + (size_t)j * n];
            h[i] -= f * h[c];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double t = h[i];
        for (int j = i + 1; j < n; j++)
            t -= g[i + (size_t)j * n] * x[j];
        x[i] = t / g[i + (size_t)i * n];
    }
}

/* x = (A^T A + lambda^2 I)^-1 A^T b when m >= n, else the equivalent
 * A^T (A A^T + lambda^2 I)^-1 b, by Gaussian elimination. */
static void reference_solve(int m, int n, const double *a, const double *b, double lambda,
                            double *x)
{
    int k = m >= n ? n : m;
    double *g = alloc((size_t)k * k), *h = alloc((size_t)k), *y = alloc((size_t)k);
    for (int p = 0; p < k; p++) {
        for (int q = 0; q < k; q++) {
            double t = 0.0;
            if (m >= n)
                for (int i = 0; i < m; i++)
                    t += a[i + (size_t)p * m] * a[i + (size_t)q * m];
            else
                for (int j = 0; j < n; j++)
                    t += a[p + (size_t)j * m] * a[q + (size_t)j * m];
            g[p + (size_t)q * k] = t + (p == q ? lambda * lambda : 0.0);
        }
        double t = 0.0;
        if (m >= n)
            for (int i = 0; i < m; i++)
                t += a[i + (size_t)p * m] * b[i];
        else
            t = b[p];
        h[p] = t;
    }
    gauss_solve(k, g, h, y);
    if (m >= n) {
        memcpy(x, y, (size_t)n * sizeof *x);
    } else {
        for (int j = 0; j < n; j++) {
            double t = 0.0;
            for (int i = 0; i < m; i++)
                t += a[i + (size_t)j * m] * y[i];
            x[j] = t;
        }
    }
    free(g);
    free(h);
    free(y);
}

static void solve(int m, int n, const double *a, const double *b, const amcik_lsq_params *p,
                  double *x)
{
    double *w = alloc(amcik_lsq_work_size(m, n));
    assert_int_equal(amcik_lsq_solve(m, n, a, m, b, x, p, w), AMCIK_SVD_OK);
    free(w);
}

static double max_rel_diff(int n, const double *x, const double *y)
{
    double d = 0.0, ny = 0.0;
    for (int i = 0; i < n; i++) {
        d = fmax(d, fabs(x[i] - y[i]));
        ny = fmax(ny, fabs(y[i]));
    }
    return ny > 0.0 ? d / ny : d;
}

/* Full-rank pseudo-inverse solutions equal the normal-equations solution
 * (overdetermined) and the minimum-norm solution (underdetermined). */
static void test_lsq_pinv(void **state)
{
    (void)state;
    rng r = {9};
    amcik_lsq_params p = {AMCIK_LSQ_PINV, 1e-12, 0.0, 0.0, 3};
    static const int shapes[][2] = {{3, 21}, {21, 3}, {6, 30}, {30, 6}, {12, 11}, {1, 1},
                                    {1, 9},  {9, 1},  {12, 45}, {5, 4}};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++)
        for (int rep = 0; rep < 10; rep++) {
            int m = shapes[t][0], n = shapes[t][1];
            double *a = alloc((size_t)m * n), *b = alloc((size_t)m), *x = alloc((size_t)n);
            double *want = alloc((size_t)n);
            for (int i = 0; i < m * n; i++)
                a[i] = gauss(&r);
            for (int i = 0; i < m; i++)
                b[i] = gauss(&r);
            solve(m, n, a, b, &p, x);
            reference_solve(m, n, a, b, 0.0, want);
            assert_true(max_rel_diff(n, x, want) < 1e-10);
            free(a);
            free(b);
            free(x);
            free(want);
        }
}

/* Singular values below rcond * s_max are dropped: with A = U diag V^T
 * known, x = sum over the kept i of v_i u_i^T b / s_i. */
static void test_lsq_truncated(void **state)
{
    (void)state;
    rng r = {10};
    static const int shapes[][2] = {{3, 21}, {21, 3}, {6, 6}, {9, 30}};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++) {
        int m = shapes[t][0], n = shapes[t][1], k = m < n ? m : n;
        double *u = alloc((size_t)m * k), *v = alloc((size_t)n * k), *a = alloc((size_t)m * n);
        double *b = alloc((size_t)m), *x = alloc((size_t)n), *want = alloc((size_t)n);
        double sig[9];
        for (int i = 0; i < k; i++)
            sig[i] = i == k - 1 ? 1e-14 : 1.0 / (i + 1);
        random_orthonormal(&r, m, k, u);
        random_orthonormal(&r, n, k, v);
        for (int j = 0; j < n; j++)
            for (int i = 0; i < m; i++) {
                double s = 0.0;
                for (int l = 0; l < k; l++)
                    s += u[i + (size_t)l * m] * sig[l] * v[j + (size_t)l * n];
                a[i + (size_t)j * m] = s;
            }
        for (int i = 0; i < m; i++)
            b[i] = gauss(&r);
        for (int j = 0; j < n; j++)
            want[j] = 0.0;
        for (int l = 0; l < k - 1; l++) {
            double c = 0.0;
            for (int i = 0; i < m; i++)
                c += u[i + (size_t)l * m] * b[i];
            for (int j = 0; j < n; j++)
                want[j] += v[j + (size_t)l * n] * c / sig[l];
        }
        amcik_lsq_params p = {AMCIK_LSQ_PINV, 1e-10, 0.0, 0.0, 3};
        solve(m, n, a, b, &p, x);
        assert_true(max_rel_diff(n, x, want) < 1e-12);
        /* rcond 0 keeps the tiny one, which then dominates */
        p.rcond = 0.0;
        solve(m, n, a, b, &p, x);
        assert_true(max_rel_diff(n, x, want) > 1e6);
        /* DLS shares the cut */
        p = (amcik_lsq_params){AMCIK_LSQ_DLS, 1e-10, 0.0, 0.0, 3};
        solve(m, n, a, b, &p, x);
        assert_true(max_rel_diff(n, x, want) < 1e-12);
        free(u);
        free(v);
        free(a);
        free(b);
        free(x);
        free(want);
    }
}

/* DLS equals (A^T A + lambda^2 I)^-1 A^T b computed by Gaussian
 * elimination, including rank-deficient A, where the damping alone keeps
 * the system regular. */
static void test_lsq_dls(void **state)
{
    (void)state;
    rng r = {11};
    static const int shapes[][2] = {{3, 30}, {6, 21}, {12, 7}, {21, 3}, {1, 1}, {3, 3}, {9, 45}};
    static const double lambdas[] = {1e-3, 0.1, 1.0, 30.0};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++)
        for (size_t l = 0; l < sizeof lambdas / sizeof lambdas[0]; l++)
            for (int rep = 0; rep < 4; rep++) {
                int m = shapes[t][0], n = shapes[t][1];
                double *a = alloc((size_t)m * n), *b = alloc((size_t)m);
                double *x = alloc((size_t)n), *want = alloc((size_t)n);
                for (int i = 0; i < m * n; i++)
                    a[i] = gauss(&r);
                if (rep == 3 && n > 1 && lambdas[l] >= 0.1)
                    /* repeated column: rank deficient (with enough damping
                     * for the reference's normal equations to be accurate) */
                    memcpy(a + m, a, (size_t)m * sizeof *a);
                for (int i = 0; i < m; i++)
                    b[i] = gauss(&r);
                amcik_lsq_params p = {AMCIK_LSQ_DLS, 0.0, lambdas[l], 0.0, 3};
                solve(m, n, a, b, &p, x);
                reference_solve(m, n, a, b, lambdas[l], want);
                assert_true(max_rel_diff(n, x, want) < 1e-10);
                /* lambda = 0 is the pseudo-inverse */
                if (rep == 0) {
                    amcik_lsq_params q = {AMCIK_LSQ_PINV, 1e-12, 0.0, 0.0, 3};
                    double *y = alloc((size_t)n);
                    p.lambda = 0.0;
                    p.rcond = 1e-12;
                    solve(m, n, a, b, &p, x);
                    solve(m, n, a, b, &q, y);
                    assert_true(max_rel_diff(n, x, y) < 1e-14);
                    free(y);
                }
                free(a);
                free(b);
                free(x);
                free(want);
            }
}

/* SDLS by hand (Buss & Kim 2005): one end effector, two joints with columns
 * (1, 0.1, 0) and (1, -0.1, 0).  s_1 = sqrt 2 with u_1 = e_1,
 * v_1 = (1, 1) / sqrt 2; s_2 = 0.1 sqrt 2 with u_2 = e_2,
 * v_2 = (1, -1) / sqrt 2; rho_j = sqrt 1.01; N_i = 1;
 * M_1 = sqrt 1.01, M_2 = 10 sqrt 1.01. */
static void test_lsq_sdls_by_hand(void **state)
{
    (void)state;
    double a[6] = {1, 0.1, 0, 1, -0.1, 0}, x[2];
    double rho = sqrt(1.01);
    amcik_lsq_params p = {AMCIK_LSQ_SDLS, 1e-12, 0.0, 1.0, 3};
    /* b = e_2: the pseudo-inverse step (5, -5) is clamped to gamma_2 */
    double b2[3] = {0, 1, 0};
    solve(3, 2, a, b2, &p, x);
    double g2 = 1.0 / (10.0 * rho);
    assert_near(x[0], g2, 1e-14);
    assert_near(x[1], -g2, 1e-14);
    /* b = e_1: the step (0.5, 0.5) is within gamma_1 = 1 / rho */
    double b1[3] = {1, 0, 0};
    solve(3, 2, a, b1, &p, x);
    assert_near(x[0], 0.5, 1e-14);
    assert_near(x[1], 0.5, 1e-14);
    /* neither step clamped: the pseudo-inverse (0.15, 0.15) + (0.005, -0.005) */
    double b3[3] = {0.3, 0.001, 0};
    solve(3, 2, a, b3, &p, x);
    assert_near(x[0], 0.155, 1e-14);
    assert_near(x[1], 0.145, 1e-14);
    /* gamma_max = 0.2: gamma_1 = 0.2 / rho clamps the first */
    p.gamma_max = 0.2;
    solve(3, 2, a, b1, &p, x);
    assert_near(x[0], 0.2 / rho, 1e-14);
    assert_near(x[1], 0.2 / rho, 1e-14);
    /* both: phi_1 = (0.2, 0.2) / rho, phi_2 = (0.02, -0.02) / rho, and the
     * sum (0.22, 0.18) / rho is clamped to gamma_max again */
    double b12[3] = {1, 1, 0};
    solve(3, 2, a, b12, &p, x);
    assert_near(x[0], 0.2, 1e-14);
    assert_near(x[1], 0.2 * 0.18 / 0.22, 1e-14);
}

/* Two end effectors: column 0 moves only the first, column 1 both,
 * column 2 only the second, so N_i and rho_j sum over both blocks. */
static void test_lsq_sdls_two_blocks(void **state)
{
    (void)state;
    rng r = {12};
    double a[18], b[6], x[3], want[3];
    for (int i = 0; i < 18; i++)
        a[i] = gauss(&r);
    for (int i = 3; i < 6; i++)
        a[i] = 0.0;      /* column 0, second block */
    for (int i = 12; i < 15; i++)
        a[i] = 0.0;      /* column 2, first block */
    for (int i = 0; i < 6; i++)
        b[i] = gauss(&r);
    /* an independent evaluation of the formulas from the SVD */
    double s[3], u[18], v[9], w[200];
    assert_int_equal(amcik_svd(6, 3, a, 6, s, u, 6, v, 3, w), AMCIK_SVD_OK);
    double gmax = 0.05, rho[3];
    for (int j = 0; j < 3; j++)
        rho[j] = hypot(hypot(a[6 * j], a[6 * j + 1]), a[6 * j + 2]) +
                 hypot(hypot(a[6 * j + 3], a[6 * j + 4]), a[6 * j + 5]);
    memset(want, 0, sizeof want);
    for (int i = 0; i < 3; i++) {
        const double *ui = u + 6 * i, *vi = v + 3 * i;
        double ni = hypot(hypot(ui[0], ui[1]), ui[2]) + hypot(hypot(ui[3], ui[4]), ui[5]);
        double mi = 0.0, c = 0.0, phi[3], mx = 0.0;
        for (int j = 0; j < 3; j++)
            mi += fabs(vi[j]) * rho[j];
        mi /= s[i];
        for (int l = 0; l < 6; l++)
            c += ui[l] * b[l];
        double gi = fmin(1.0, ni / mi) * gmax;
        for (int j = 0; j < 3; j++) {
            phi[j] = c / s[i] * vi[j];
            mx = fmax(mx, fabs(phi[j]));
        }
        for (int j = 0; j < 3; j++)
            want[j] += mx > gi ? phi[j] * gi / mx : phi[j];
    }
    double mx = fmax(fmax(fabs(want[0]), fabs(want[1])), fabs(want[2]));
    for (int j = 0; j < 3; j++)
        if (mx > gmax)
            want[j] *= gmax / mx;
    amcik_lsq_params p = {AMCIK_LSQ_SDLS, 1e-12, 0.0, gmax, 3};
    solve(6, 3, a, b, &p, x);
    for (int j = 0; j < 3; j++)
        assert_near(x[j], want[j], 1e-14);
    /* one 6-row block is a different problem */
    p.block_rows = 6;
    double y[3];
    solve(6, 3, a, b, &p, y);
    assert_true(max_rel_diff(3, x, y) > 0.0);
}

/* Random Jacobians: no unknown ever moves more than gamma_max, and small
 * well-conditioned steps are the pseudo-inverse step. */
static void test_lsq_sdls_random(void **state)
{
    (void)state;
    rng r = {13};
    static const int shapes[][2] = {{3, 21}, {6, 30}, {12, 15}, {3, 3}, {6, 4}, {9, 45}};
    for (size_t t = 0; t < sizeof shapes / sizeof shapes[0]; t++)
        for (int rep = 0; rep < 30; rep++) {
            int m = shapes[t][0], n = shapes[t][1];
            double *a = alloc((size_t)m * n), *b = alloc((size_t)m);
            double *x = alloc((size_t)n), *y = alloc((size_t)n);
            for (int i = 0; i < m * n; i++)
                a[i] = gauss(&r);
            if (rep % 3 == 1 && n > 1)
                memcpy(a + m, a, (size_t)m * sizeof *a);
            for (int i = 0; i < m; i++)
                b[i] = gauss(&r) * pow(10.0, 3.0 * uniform(&r) - 1.0);
            double gmax = 0.01 + uniform(&r);
            amcik_lsq_params p = {AMCIK_LSQ_SDLS, 1e-10, 0.0, gmax, 3};
            solve(m, n, a, b, &p, x);
            for (int j = 0; j < n; j++)
                assert_true(fabs(x[j]) <= gmax * (1.0 + 1e-15));
            if (rep % 3 != 1) {
                /* shrink b until no clamp applies: then SDLS is the
                 * pseudo-inverse */
                for (int i = 0; i < m; i++)
                    b[i] *= 1e-9;
                solve(m, n, a, b, &p, x);
                amcik_lsq_params q = {AMCIK_LSQ_PINV, 1e-10, 0.0, 0.0, 3};
                solve(m, n, a, b, &q, y);
                assert_true(max_rel_diff(n, x, y) < 1e-12);
            }
            free(a);
            free(b);
            free(x);
            free(y);
        }
}

/* amcik_lsq_solve is amcik_svd followed by amcik_lsq_apply, bit for bit;
 * the zero matrix gives x = 0; the parameter and input checks. */
static void test_lsq_interface(void **state)
{
    (void)state;
    rng r = {14};
    enum { M = 6, N = 9 };
    double a[M * N], b[M], x[N], y[N], s[M], u[M * M], v[N * M];
    double *w = alloc(amcik_lsq_work_size(M, N));
    for (int i = 0; i < M * N; i++)
        a[i] = gauss(&r);
    for (int i = 0; i < M; i++)
        b[i] = gauss(&r);
    static const amcik_lsq_method methods[] = {AMCIK_LSQ_PINV, AMCIK_LSQ_DLS, AMCIK_LSQ_SDLS};
    for (int k = 0; k < 3; k++) {
        amcik_lsq_params p = {methods[k], 1e-10, 0.1, 0.5, 3};
        assert_int_equal(amcik_lsq_solve(M, N, a, M, b, x, &p, w), AMCIK_SVD_OK);
        assert_int_equal(amcik_svd(M, N, a, M, s, u, M, v, N, w), AMCIK_SVD_OK);
        const double *aa = methods[k] == AMCIK_LSQ_SDLS ? a : NULL;
        assert_int_equal(amcik_lsq_apply(M, N, aa, M, s, u, M, v, N, b, y, &p, w), AMCIK_SVD_OK);
        assert_memory_equal(x, y, sizeof x);
        double z[M * N] = {0};
        assert_int_equal(amcik_lsq_solve(M, N, z, M, b, x, &p, w), AMCIK_SVD_OK);
        for (int j = 0; j < N; j++)
            assert_true(x[j] == 0.0);
    }
    amcik_lsq_params ok = {AMCIK_LSQ_SDLS, 1e-10, 0.1, 0.5, 3};
    amcik_lsq_params bad[] = {
        {AMCIK_LSQ_PINV, -1.0, 0.0, 0.0, 3},  {AMCIK_LSQ_PINV, NAN, 0.0, 0.0, 3},
        {AMCIK_LSQ_DLS, 0.0, -0.1, 0.0, 3},   {AMCIK_LSQ_DLS, 0.0, INFINITY, 0.0, 3},
        {AMCIK_LSQ_SDLS, 0.0, 0.0, 0.0, 3},   {AMCIK_LSQ_SDLS, 0.0, 0.0, NAN, 3},
        {AMCIK_LSQ_SDLS, 0.0, 0.0, 0.5, 0},   {AMCIK_LSQ_SDLS, 0.0, 0.0, 0.5, 4},
        {(amcik_lsq_method)7, 0.0, 0.0, 0.5, 3},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(amcik_lsq_solve(M, N, a, M, b, x, &bad[i], w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(M, N, a, M - 1, b, x, &ok, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(M, N, a, M, NULL, x, &ok, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(M, N, a, M, b, NULL, &ok, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(M, N, a, M, b, x, NULL, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(M, N, a, M, b, x, &ok, NULL), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(0, N, a, M, b, x, &ok, w), AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_solve(300, N, a, 300, b, x, &ok, w), AMCIK_SVD_ETOOBIG);
    assert_int_equal(amcik_lsq_apply(M, N, NULL, M, s, u, M, v, N, b, x, &ok, w),
                     AMCIK_SVD_EARG);
    assert_int_equal(amcik_lsq_apply(M, N, a, M, s, u, M - 1, v, N, b, x, &ok, w),
                     AMCIK_SVD_EARG);
    double nb[M] = {1, 2, NAN, 4, 5, 6};
    assert_int_equal(amcik_lsq_solve(M, N, a, M, nb, x, &ok, w), AMCIK_SVD_ENONFINITE);
    assert_int_equal(amcik_lsq_apply(M, N, a, M, s, u, M, v, N, nb, x, &ok, w),
                     AMCIK_SVD_ENONFINITE);
    a[7] = INFINITY;
    assert_int_equal(amcik_lsq_solve(M, N, a, M, b, x, &ok, w), AMCIK_SVD_ENONFINITE);
    assert_int_equal(amcik_lsq_apply(M, N, a, M, s, u, M, v, N, b, x, &ok, w),
                     AMCIK_SVD_ENONFINITE);
    assert_true(amcik_lsq_work_size(0, 1) == 0);
    assert_true(amcik_lsq_work_size(3, 30) >= amcik_svd_work_size(3, 30));
    free(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_codes),
        cmocka_unit_test(test_all_small_shapes),
        cmocka_unit_test(test_ik_and_extreme_shapes),
        cmocka_unit_test(test_diagonal),
        cmocka_unit_test(test_graded),
        cmocka_unit_test(test_hilbert),
        cmocka_unit_test(test_zero_and_repeated),
        cmocka_unit_test(test_extreme_scaling),
        cmocka_unit_test(test_mixed_magnitudes),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_clones_same_bits),
        cmocka_unit_test(test_warm_start),
        cmocka_unit_test(test_warm_identity_and_qr),
        cmocka_unit_test(test_lsq_pinv),
        cmocka_unit_test(test_lsq_truncated),
        cmocka_unit_test(test_lsq_dls),
        cmocka_unit_test(test_lsq_sdls_by_hand),
        cmocka_unit_test(test_lsq_sdls_two_blocks),
        cmocka_unit_test(test_lsq_sdls_random),
        cmocka_unit_test(test_lsq_interface),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
