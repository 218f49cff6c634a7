/*
 * svd.c - one-sided Jacobi SVD and the least-squares solves built on it.
 *
 * Method.  Hestenes' one-sided Jacobi (Hestenes 1958; Nash 1979, ch. 3)
 * orthogonalises the columns of a matrix by plane rotations applied from
 * the right; once every pair is orthogonal the column norms are the
 * singular values, the normalised columns the left vectors and the
 * accumulated rotations the right ones.  Demmel & Veselic (LAWN 15, 1989)
 * show that it gets the singular values of B = C D (D diagonal, C well
 * conditioned) to high relative accuracy, and since the rotations mix
 * entries within a row only, rows scaled differently (B = D C) keep their
 * accuracy too: IK Jacobians with badly scaled joints or effectors lose
 * nothing.
 *
 * Shape.  The matrix worked on is B, k x p with k >= p: a itself when
 * m >= n, else its transpose, so a 3 x 30 Jacobian rotates 3 columns of
 * length 30, never 30 columns.  For m != n, svd(a^T) is svd(a) with u and v
 * swapped, bit for bit.
 *
 * Two paths.  Short and few columns (p < 8, or p < 16 with k < 3p: the
 * IK shapes) run Jacobi on B itself, with the rotation accumulators kept
 * under each column so that one pass rotates both.  There everything is
 * bound by the latency of each rotation, and a preconditioner is only
 * serial work in front of it.  Otherwise the QR preconditioning of Drmac &
 * Veselic (2008) comes first: a Householder QR with column and row
 * pivoting, Pr B Pc = Q R, then Jacobi on the small p x p X = R^T with
 * X J = W S, so B = (Pr^T Q J) S (Pc W)^T.  The sweeps then cost O(p^3)
 * whatever k is, and R R^T is much closer to diagonal than B^T B (one step
 * of the QR algorithm on B^T B), which halves the sweeps on rank-deficient
 * matrices.  The crossover was measured on the machine this was written
 * on (2-core x86-64, gcc 12 -O2).
 *
 * Sweeps.  With p <= 3 the pairs are taken cyclically.  With more, each
 * sweep is a tournament: p - 1 rounds of disjoint pairs whose rotations are
 * independent, so their dot products, square roots and divisions overlap in
 * the CPU instead of waiting for one another; that more than pays for the
 * 10-40% more rotations it takes than the row-cyclic order with de Rijk's
 * (1989) pivoting (largest remaining column first), which was measured
 * slower here for every size.  Squared column norms are cached and updated
 * by the rotation formulas (a' = a - t c, b' = b + t c), and recomputed
 * when they fall below a sixteenth of their last exact value.
 *
 * Convergence.  A pair (x, y) is rotated only when
 * |x^T y| > sqrt(len) eps ||x|| ||y|| (len the column length without the
 * padding; as in LAPACK's dgesvj), the size of the rounding error of the
 * computed dot product itself: a looser bound leaves the normalised
 * vectors measurably less orthogonal, a tighter one spends sweeps rotating
 * by rounding noise.  The loop ends after a sweep that rotates nothing.
 * Convergence is quadratic: 4 to 8 sweeps on random matrices, at most 13
 * on the rank-deficient, graded and clustered constructions of the tests
 * (the last sweep only checks).  The hard cap of 30 sweeps (dgesvj's too)
 * only bounds the time on a pathological input, whose last iterate is then
 * returned: a = U S V^T still holds, only the orthogonality of the
 * normalised vectors is then worse than the tolerance.
 *
 * Vectors.  The columns Jacobi rotates (B's on the direct path, R^T's on
 * the QR path) are padded with zero rows to a multiple of 4 and the
 * accumulators below them likewise, so that dot products and
 * rotations run in whole vectors with no scalar tail (zero rows stay zero
 * and add exact zeros).  Both paths are compiled twice, for x86-64's
 * baseline and for AVX2, and the first call picks the copy the CPU has
 * (GCC's target_clones; 12 x 15 takes about 20% less time with AVX2).  The
 * copies give the same bits: no FMA, no reassociation, only the vector
 * width differs (see CLONES below; test_svd.c checks it against a baseline
 * build of this file).
 *
 * Warm starts.  amcik_svd_warm() starts the direct path's Jacobi from an
 * orthogonal V0 given for the accumulated side instead of the identity: it
 * orthogonalises B V0 and accumulates onto V0, so B = U_B S (V0 J)^T as
 * before.  Any orthogonal V0 gives a valid decomposition; one close to V_B
 * (the last iteration's, or the last frame's, in the IK) leaves B V0 nearly
 * orthogonal, and the sweeps start where quadratic convergence already
 * holds (the bench's IK solve: 27 x 6 takes 3.9 sweeps a call, the last
 * only checking, where it took 5.7 from the identity; 6 x 3 3.0 for 4.4).  The product mixes entries within a row of B
 * only, so the row-wise relative accuracy above is kept; the column-wise
 * one (B = C D) is not, and does not matter there (B's columns are the
 * effectors' rows, all in the skeleton's units).  The QR path ignores V0.
 *
 * Ordering.  The singular values are sorted descending at the end by a
 * stable insertion sort, so equal values keep the order of the sweeps.  All
 * orders are fixed, nothing depends on the work array's contents or the
 * leading dimensions: the same input gives the same bits.
 *
 * Scaling.  B is multiplied by a power of two (exact) that puts its largest
 * entry in [2^499, 2^500): squares then neither overflow (k p 2^1000 is far
 * below 2^1024 for the largest sizes) nor underflow for entries down to
 * 2^-1010 of the largest, so entries from 1e-150 to 1e150 in one matrix lose
 * nothing.  A column whose squared norm falls below DBL_MIN after the
 * scaling (2^-1010 of the largest entry) counts as zero.
 *
 * Zero singular values.  The vectors on the accumulated side (V_B, or Q J)
 * are always orthonormal.  On the normalised side a column with a zero
 * singular value has no direction of its own: it is replaced by an
 * orthonormal completion (a Householder QR of the other columns), so u and
 * v always have orthonormal columns.  The zero matrix gets the leading
 * columns of the identity.
 *
 * Least squares.  x = V f(S) U^T b with f the truncated pseudo-inverse,
 * Tikhonov damping, or the selectively damped least squares of Buss & Kim
 * (2005), which damps each singular direction by how much its joint
 * changes cancel out in the end-effector motion.
 */
#include "amcik/svd.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

/* The two paths are compiled twice, for x86-64's baseline (SSE2) and for
 * AVX2, and the first call picks the one the CPU has (GCC's function
 * multi-versioning; its helpers are inlined into each copy, so that they
 * are vectorised at that width: 12 x 15 takes 20% less time with AVX2).
 * The results are the same bits either way: every operation is the same
 * IEEE operation on the same operands in the same order (elementwise
 * loops; sums over fixed accumulators), the AVX2 copy has no FMA (a
 * feature of its own, and contraction is off in ISO C mode), and the
 * vector width only decides how many are done at once. */
#define INLINE __attribute__((always_inline)) inline
#ifndef CLONES   /* CLONES defined empty builds one copy: test_svd.c's reference */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CLONES
#endif
#endif

enum {
    SWEEP_CAP = 30,
    SCALE_EXP = 500,   /* frexp exponent of the scaled largest entry */
    POW2_MAX = 1000    /* largest exponent pow2() is asked for at once */
};

/* 2^e for e in [-1022, 1023], built from its bits (exact, and much cheaper
 * than ldexp on these short paths). */
static double pow2(int e)
{
    uint64_t bits = (uint64_t)(e + 1023) << 52;
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

/* The exponent e of x = f 2^e, 0.5 <= f < 1, for finite x > 0 (frexp's). */
static int exponent(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    int biased = (int)(bits >> 52 & 0x7ff);
    if (biased == 0)
        return exponent(x * 0x1p54) - 54;
    return biased - 1022;
}

/* The loops below work on pairs of neighbouring entries: two independent
 * accumulators halve the chains of dependent additions, and the compiler
 * turns the pairs into vector operations without being asked to
 * reassociate anything, so the results do not depend on whether it does. */
INLINE static double sumsq(int len, const double *x)
{
    double s0 = 0.0, s1 = 0.0;
    int i = 0;
    for (; i + 1 < len; i += 2) {
        s0 += x[i] * x[i];
        s1 += x[i + 1] * x[i + 1];
    }
    if (i < len)
        s0 += x[i] * x[i];
    return s0 + s1;
}

/* Four accumulators here: the dot products are on the critical path of
 * every rotation. */
INLINE static double dot(int len, const double *x, const double *y)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 3 < len; i += 4) {
        s0 += x[i] * y[i];
        s1 += x[i + 1] * y[i + 1];
        s2 += x[i + 2] * y[i + 2];
        s3 += x[i + 3] * y[i + 3];
    }
    for (; i < len; i++)
        s0 += x[i] * y[i];
    return (s0 + s2) + (s1 + s3);
}

/* y (len) -= f x */
INLINE static void axpy(int len, double f, const double *x, double *y)
{
    int i = 0;
    for (; i + 1 < len; i += 2) {
        y[i] -= f * x[i];
        y[i + 1] -= f * x[i + 1];
    }
    if (i < len)
        y[i] -= f * x[i];
}

/* (x, y) := (cs x - sn y, sn x + cs y), len entries each */
INLINE static void rot(int len, double *restrict x, double *restrict y, double cs, double sn)
{
    for (int i = 0; i < len; i++) {
        double u = x[i], w = y[i];
        x[i] = cs * u - sn * w;
        y[i] = sn * u + cs * w;
    }
}

INLINE static void swap_cols(int len, double *x, double *y)
{
    for (int i = 0; i < len; i++) {
        double t = x[i];
        x[i] = y[i];
        y[i] = t;
    }
}

/* Copies n entries of stride inc from x to the contiguous out, keeping
 * the largest magnitude in mx[0..1] (two chains: the loop is bound by
 * their latency) and in pz[0..1] the sums of the entries times 0, which
 * stay 0 unless an entry is NaN or infinite (then NaN: two operations a
 * pair, in one vector, where comparing each entry took seven). */
static void copy_scan(int n, const double *x, size_t inc, double *out, double *mx, double *pz)
{
    double m0 = mx[0], m1 = mx[1], z0 = pz[0], z1 = pz[1];
    int j = 0;
    for (; j + 1 < n; j += 2) {
        double t0 = x[j * inc], t1 = x[(j + 1) * inc], f0 = fabs(t0), f1 = fabs(t1);
        out[j] = t0;
        out[j + 1] = t1;
        m0 = f0 > m0 ? f0 : m0;
        m1 = f1 > m1 ? f1 : m1;
        z0 += t0 * 0.0;
        z1 += t1 * 0.0;
    }
    if (j < n) {
        double t = x[j * inc], f = fabs(t);
        out[j] = t;
        m0 = f > m0 ? f : m0;
        z0 += t * 0.0;
    }
    mx[0] = m0;
    mx[1] = m1;
    pz[0] = z0;
    pz[1] = z1;
}

/* Copies a (m x n) into b (k x p, leading dimension ldb), transposed when
 * wide, and returns max |a_ij|, or -1 when an entry is NaN or infinite. */
static double load(int m, int n, const double *a, int lda, int wide, double *b, size_t ldb)
{
    double mx[2] = {0.0, 0.0}, pz[2] = {0.0, 0.0};
    if (wide)
        /* row i of a is column i of b */
        for (int i = 0; i < m; i++)
            copy_scan(n, a + i, (size_t)lda, b + i * ldb, mx, pz);
    else
        for (int j = 0; j < n; j++)
            copy_scan(m, a + (size_t)j * lda, 1, b + j * ldb, mx, pz);
    return !(pz[0] + pz[1] == 0.0) ? -1.0 : mx[0] > mx[1] ? mx[0] : mx[1];
}

/* The k x p block b (leading dimension ldb) := 2^e b.  2^e may lie outside
 * the range of a double, so it is applied in two exact steps when needed. */
static void scale_pow2(int k, int p, double *b, size_t ldb, int e)
{
    int e1 = e > POW2_MAX ? POW2_MAX : e < -POW2_MAX ? -POW2_MAX : e;
    double f1 = pow2(e1), f2 = pow2(e - e1);
    for (int j = 0; j < p; j++) {
        double *col = b + j * ldb;
        for (int i = 0; i < k; i++)
            col[i] *= f1;
        if (e1 != e)
            for (int i = 0; i < k; i++)
                col[i] *= f2;
    }
}

/* Householder reflector (LAPACK dlarfg convention): turns x (len) into
 * beta e_1 with H = I - tau v v^T, v = (1, x[1..]) stored in x[1..] and
 * beta in x[0]; returns tau, 0 when x is already a multiple of e_1. */
INLINE static double householder(int len, double *x)
{
    double alpha = x[0];
    double xn2 = sumsq(len - 1, x + 1);
    if (xn2 == 0.0)
        return 0.0;
    double beta = -copysign(sqrt(alpha * alpha + xn2), alpha);
    double tau = (beta - alpha) / beta;
    double r = 1.0 / (alpha - beta);
    for (int i = 1; i < len; i++)
        x[i] *= r;
    x[0] = beta;
    return tau;
}

/* y (len) := (I - tau v v^T) y with v = (1, v[1..]). */
INLINE static void reflect(int len, const double *v, double tau, double *y)
{
    double w = tau * (y[0] + dot(len - 1, v + 1, y + 1));
    y[0] -= w;
    axpy(len - 1, w, v + 1, y + 1);
}

/* Householder QR with column and row pivoting of b (k x p, leading
 * dimension k): Pr b Pc = Q R, R in the upper triangle, the reflectors
 * below it, tau (p).  cpiv[j] is the original column of pivoted column j,
 * rpiv[i] the original row of row i.  Column pivoting (largest remaining
 * norm first) orders R by size, which is what makes R R^T nearly diagonal;
 * row pivoting (Powell & Reid: the largest entry of the pivot column leads
 * its reflector) makes the factorisation row-wise backward stable (Cox &
 * Higham 1998), which keeps the relative accuracy of row-graded b.  A row
 * swap at step j moves the stored parts of the earlier reflectors with it,
 * which is the same as having swapped the rows of b at the start.  cn and
 * ref (p) hold the partial column norms, downdated step by step and
 * recomputed once the downdate has cancelled away most of their digits. */
INLINE static void qr_pivoted(int k, int p, double *b, double *tau, double *cn, double *ref,
                       int *cpiv, int *rpiv)
{
    for (int j = 0; j < p; j++) {
        cn[j] = ref[j] = sumsq(k, b + (size_t)j * k);
        cpiv[j] = j;
    }
    for (int i = 0; i < k; i++)
        rpiv[i] = i;
    for (int j = 0; j < p; j++) {
        int q = j;
        for (int l = j + 1; l < p; l++)
            if (cn[l] > cn[q])
                q = l;
        if (q != j) {
            swap_cols(k, b + (size_t)j * k, b + (size_t)q * k);
            double t = cn[j];
            cn[j] = cn[q];
            cn[q] = t;
            t = ref[j];
            ref[j] = ref[q];
            ref[q] = t;
            int it = cpiv[j];
            cpiv[j] = cpiv[q];
            cpiv[q] = it;
        }
        double *vj = b + j + (size_t)j * k;
        int len = k - j, r = 0;
        double best = fabs(vj[0]);
        for (int i = 1; i < len; i++)
            if (fabs(vj[i]) > best) {
                best = fabs(vj[i]);
                r = i;
            }
        if (r != 0) {
            for (int l = 0; l < p; l++) {
                double t = b[j + (size_t)l * k];
                b[j + (size_t)l * k] = b[j + r + (size_t)l * k];
                b[j + r + (size_t)l * k] = t;
            }
            int it = rpiv[j];
            rpiv[j] = rpiv[j + r];
            rpiv[j + r] = it;
        }
        tau[j] = householder(len, vj);
        for (int l = j + 1; l < p; l++) {
            double *y = b + j + (size_t)l * k;
            if (tau[j] != 0.0)
                reflect(len, vj, tau[j], y);
            cn[l] -= y[0] * y[0];
            if (cn[l] <= 0x1p-20 * ref[l])
                cn[l] = ref[l] = sumsq(len - 1, y + 1);
        }
    }
}

/* Overwrites the reflectors in b (k x p) with the k x p matrix
 * Q = H_0 ... H_{p-1} [I; 0] they define, as LAPACK's dorg2r does: column j
 * is H_j e_j in closed form, then H_j updates the columns to its right. */
INLINE static void form_q(int k, int p, double *b, const double *tau)
{
    for (int j = p - 1; j >= 0; j--) {
        double *vj = b + j + (size_t)j * k;
        if (tau[j] != 0.0)
            for (int l = j + 1; l < p; l++)
                reflect(k - j, vj, tau[j], b + j + (size_t)l * k);
        for (int i = 1; i < k - j; i++)
            vj[i] *= -tau[j];
        vj[0] = 1.0 - tau[j];
        for (int i = 0; i < j; i++)
            b[i + (size_t)j * k] = 0.0;
    }
}

/* The rotation that makes two columns with squared norms a, b and dot
 * product c orthogonal: in prm[0] c, out prm[0..2] cos, sin and tan * c
 * (the change of the squared norms).  Everything is scaled first by the
 * power of two that puts max(a, b) in [1, 2) (exact, and no division) so
 * that the squares below stay in range.  With d = b - a and r = sqrt(d^2 + 4 c^2),
 * g = |d| + r: tan = 2 c sgn(d) / g and cos = g / sqrt(2 r g), two square
 * roots and a division in sequence, and 1 / g = 2 r / (2 r g) from the
 * same division (these long operations, with the two square roots of the
 * updated norms, are a third of a rotation's time on 12 x 15).  A
 * small angle, |c| <= |d| / 2^14 (most rotations of the last sweeps), is
 * cheaper: tan = c d / (d^2 + c^2) and cos = 1 - tan^2 / 2 are exact to
 * rounding there (the neglected terms are below 2^-55). */
INLINE static void jacobi_angle(double a, double b, double *prm)
{
    double c = prm[0];
    /* im = 2^-e for max(a, b) in [2^e, 2^(e+1)), from the bits: a and b
     * are normal (needs_rotation) and at most k p 2^1000 <= 2^1016 (the
     * scaling of amcik_svd), so 2^-e is normal too */
    double mx = a > b ? a : b, im;
    uint64_t bits;
    memcpy(&bits, &mx, sizeof bits);
    bits = (UINT64_C(2046) - (bits >> 52)) << 52;
    memcpy(&im, &bits, sizeof im);
    double ds = (b - a) * im, cs = c * im;
    if (fabs(ds) >= 0x1p14 * fabs(cs)) {
        double t = cs * ds / (ds * ds + cs * cs);
        prm[0] = 1.0 - 0.5 * t * t;
        prm[1] = t * prm[0];
        prm[2] = t * c;
        return;
    }
    double c2 = 2.0 * cs;
    double r = sqrt(ds * ds + c2 * c2), g = fabs(ds) + r;
    double c2d = copysign(1.0, ds) * c2;
    double inv = 1.0 / sqrt(2.0 * r * g);
    prm[0] = g * inv;
    prm[1] = c2d * inv;
    /* tan = c2d / g, with 1 / g = 2 r inv^2: no second division */
    prm[2] = c2d * (2.0 * r * inv * inv) * c;
}

/* Sets the cached squared norm *nrm of column x (len) to its updated value
 * na, and *rt to its root.  The update cancels as the norm shrinks, and
 * its absolute error stays that of the last exactly computed value *ref,
 * which a column shrinking by small steps over many rotations would
 * otherwise carry down to a relative error of 100% (the angles computed
 * from such norms then stop converging): below a sixteenth of *ref the
 * norm is recomputed. */
INLINE static void update_norm(int len, const double *x, double na, double *nrm, double *ref,
                        double *rt)
{
    if (na < 0.0625 * *ref)
        na = *ref = sumsq(len, x);
    *nrm = na;
    *rt = sqrt(na);
}

/* The state of one Jacobi run: p columns of xa (leading dimension ld)
 * whose rows 0..len-1 are the matrix being orthogonalised and whose rows
 * after them (the rotation accumulators) are rotated along; the cached
 * squared norms, their last exact values and their roots (p each); the
 * rotation parameters of a round (3 per pair). */
typedef struct jacobi_state {
    int len, p;
    size_t ld;
    double tol;
    double *xa, *nrm, *ref, *rt, *prm;
} jacobi_state;

/* Whether columns i and j are to be rotated: neither is negligible and
 * |x_i^T x_j| > tol ||x_i|| ||x_j||; *c gets the dot product. */
INLINE static int needs_rotation(const jacobi_state *js, int i, int j, double *c)
{
    if (js->nrm[i] < DBL_MIN || js->nrm[j] < DBL_MIN)
        return 0;
    *c = dot(js->len, js->xa + i * js->ld, js->xa + j * js->ld);
    return fabs(*c) > js->tol * js->rt[i] * js->rt[j];
}

/* Rotates columns i and j by prm (from jacobi_angle) and updates their
 * norms. */
INLINE static void apply_rotation(jacobi_state *js, int i, int j, const double *prm)
{
    double *xi = js->xa + i * js->ld, *xj = js->xa + j * js->ld;
    rot((int)js->ld, xi, xj, prm[0], prm[1]);
    update_norm(js->len, xi, js->nrm[i] - prm[2], &js->nrm[i], &js->ref[i], &js->rt[i]);
    update_norm(js->len, xj, js->nrm[j] + prm[2], &js->nrm[j], &js->ref[j], &js->rt[j]);
}

/* One cyclic sweep (pairs (0,1), (0,2), (1,2)) for p <= 3, where every
 * pair shares a column with the next and nothing could overlap anyway;
 * returns the number of rotations. */
INLINE static int sweep_cyclic(jacobi_state *js)
{
    int rotated = 0;
    for (int i = 0; i + 1 < js->p; i++)
        for (int j = i + 1; j < js->p; j++)
            if (needs_rotation(js, i, j, &js->prm[0])) {
                jacobi_angle(js->nrm[i], js->nrm[j], js->prm);
                apply_rotation(js, i, j, js->prm);
                rotated++;
            }
    return rotated;
}

/* One tournament (round-robin) sweep: p - 1 rounds (p for odd p, one
 * column sitting out each round) of disjoint pairs, so that the rotations
 * of a round are independent: their dot products, their long chains of
 * square roots and divisions and their updates each run as a batch that
 * the CPU overlaps.  The seating (p rounded up to even seats np, seat 0
 * fixed) starts as the identity and turns the other seats by one a round,
 * so that a sweep turns it full circle: in round r seat t >= 1 holds
 * ring[np - 1 - r + t - 1], ring (2 (np - 1)) being 1 .. np - 1 twice,
 * read in place rather than moved; returns the number of rotations. */
INLINE static int sweep_tournament(jacobi_state *js, const int *ring)
{
    int np = js->p + (js->p & 1), half = np / 2, rotated = 0;
    int pi[AMCIK_SVD_MAX_DIM / 2], pj[AMCIK_SVD_MAX_DIM / 2];
    for (int round = 0; round + 1 < np; round++) {
        const int *seat = ring + (np - 2 - round);   /* seat[t] for t >= 1 */
        int cnt = 0;
        for (int t = 0; t < half; t++) {
            int i = t == 0 ? 0 : seat[t], j = seat[np - 1 - t];
            /* np - 1 is the empty seat of an odd p */
            if (i < js->p && j < js->p && needs_rotation(js, i, j, &js->prm[3 * cnt])) {
                pi[cnt] = i;
                pj[cnt] = j;
                cnt++;
            }
        }
        for (int t = 0; t < cnt; t++)
            jacobi_angle(js->nrm[pi[t]], js->nrm[pj[t]], js->prm + 3 * t);
        for (int t = 0; t < cnt; t++)
            apply_rotation(js, pi[t], pj[t], js->prm + 3 * t);
        rotated += cnt;
    }
    return rotated;
}

/* One-sided Jacobi until a sweep rotates nothing or SWEEP_CAP sweeps. */
INLINE static void jacobi(jacobi_state *js)
{
    int ring[2 * AMCIK_SVD_MAX_DIM];
    int np = js->p + (js->p & 1);
    for (int j = 0; j < js->p; j++) {
        js->nrm[j] = js->ref[j] = sumsq(js->len, js->xa + j * js->ld);
        js->rt[j] = sqrt(js->nrm[j]);
    }
    for (int q = 0; q + 1 < np; q++)
        ring[q] = ring[q + np - 1] = q + 1;
    for (int sweep = 0; sweep < SWEEP_CAP; sweep++)
        if ((js->p <= 3 ? sweep_cyclic(js) : sweep_tournament(js, ring)) == 0)
            break;
}

/* Replaces columns r..p-1 of w (len x p, leading dimension ldw), whose
 * columns 0..r-1 are orthonormal, by an orthonormal completion: the
 * trailing columns of the Q of a Householder QR of the leading ones.
 * scratch holds len * r + r doubles. */
static void complete_basis(int len, int p, int r, double *w, int ldw, double *scratch)
{
    double *f = scratch, *tau = scratch + (size_t)len * r;
    for (int j = 0; j < r; j++)
        memcpy(f + (size_t)j * len, w + (size_t)j * ldw, (size_t)len * sizeof *f);
    for (int j = 0; j < r; j++) {
        double *vj = f + j + (size_t)j * len;
        tau[j] = householder(len - j, vj);
        for (int l = j + 1; l < r; l++)
            if (tau[j] != 0.0)
                reflect(len - j, vj, tau[j], f + j + (size_t)l * len);
    }
    for (int c = r; c < p; c++) {
        double *y = w + (size_t)c * ldw;
        for (int i = 0; i < len; i++)
            y[i] = i == c;
        for (int j = r - 1; j >= 0; j--)
            if (tau[j] != 0.0)
                reflect(len - j, f + j + (size_t)j * len, tau[j], y + j);
    }
}

/* The SVD of the zero matrix: s = 0 and the leading identity columns. */
static void zero_svd(int k, int p, double *s, double *ub, int ldub, double *vb, int ldvb)
{
    for (int j = 0; j < p; j++) {
        s[j] = 0.0;
        for (int i = 0; i < k; i++)
            ub[i + (size_t)j * ldub] = i == j;
        for (int i = 0; i < p; i++)
            vb[i + (size_t)j * ldvb] = i == j;
    }
}

/* Orders ord (p) by sig descending, stably. */
INLINE static void sort_desc(int p, const double *sig, int *ord)
{
    for (int i = 0; i < p; i++)
        ord[i] = i;
    for (int i = 1; i < p; i++) {
        int c = ord[i], j = i;
        for (; j > 0 && sig[ord[j - 1]] < sig[c]; j--)
            ord[j] = ord[j - 1];
        ord[j] = c;
    }
}

/* sig (p) := the norms of the len x p columns of x (leading dimension ld),
 * 0 for those whose squared norm is below DBL_MIN; ord their descending
 * order; returns how many are nonzero. */
INLINE static int singular_values(int len, int p, const double *x, size_t ld, double *sig, int *ord)
{
    int rank = 0;
    for (int j = 0; j < p; j++) {
        double t = sumsq(len, x + j * ld);
        sig[j] = t < DBL_MIN ? 0.0 : sqrt(t);
        rank += sig[j] > 0.0;
    }
    sort_desc(p, sig, ord);
    return rank;
}

/* Work layouts (doubles): the direct path keeps the augmented columns
 * [B; J] (ld x p, from padded_layout(k, p)) and nrm, ref, rt (p each); the
 * QR path B (k x p), tau, cn, ref (p each; ref is the Jacobi's once the QR
 * is done), the augmented [R^T; J] (ld x p, from padded_layout(p, p)), nrm
 * and rt; both then the rotation parameters (3 (p + 1) / 2).
 *
 * The augmented columns: the len rows of the matrix Jacobi works on,
 * padded with zeros to lp, then the p rows of the accumulated rotations,
 * padded to ld: multiples of 4, so that the dot products and rotations
 * run in whole vectors (AVX2's 4 doubles; SSE2's 2) with no scalar tail
 * (12 x 15: 19% fewer instructions).  Zero rows stay zero under the
 * rotations and add exact zeros to the dot products and norms: nothing
 * but the speed changes. */
static void padded_layout(size_t len, size_t p, size_t *lp, size_t *ld)
{
    *lp = (len + 3) & ~(size_t)3;
    *ld = (*lp + p + 3) & ~(size_t)3;
}

static size_t direct_work(size_t k, size_t p)
{
    size_t kp, ld;
    padded_layout(k, p, &kp, &ld);
    return ld * p + 3 * p + 3 * (p + 1) / 2;
}

static size_t qr_work(size_t k, size_t p)
{
    size_t pp, ld;
    padded_layout(p, p, &pp, &ld);
    return k * p + 3 * p + ld * p + 2 * p + 3 * (p + 1) / 2;
}

/* y (k) := a x for a (k x p, leading dimension lda), the columns added
 * in order as whole-vector updates. */
INLINE static void combine_cols(int k, int p, const double *a, size_t lda, const double *x,
                                double *y)
{
    for (int i = 0; i < k; i++)
        y[i] = a[i] * x[0];
    for (int l = 1; l < p; l++) {
        const double *al = a + (size_t)l * lda;
        double f = x[l];
        for (int i = 0; i < k; i++)
            y[i] += al[i] * f;
    }
}

/* The columns of B (k x p, leading dimension ld) := B V0 (V0 p x p,
 * leading dimension ldv0), column by column over a copy of B in ub (the
 * output U_B, free until the end). */
INLINE static void times_basis(int k, int p, double *xa, size_t ld, const double *v0, int ldv0,
                               double *ub, int ldub)
{
    for (int l = 0; l < p; l++)
        memcpy(ub + (size_t)l * ldub, xa + l * ld, (size_t)k * sizeof *xa);
    for (int j = 0; j < p; j++)
        combine_cols(k, p, ub, (size_t)ldub, v0 + (size_t)j * ldv0, xa + j * ld);
}

/* B (k x p, scaled, in work as [B; I], or [B V0; V0] with a warm start v0)
 * = U_B S V_B^T by Jacobi on B itself: the normalised columns are U_B, the
 * accumulated rotations V_B. */
CLONES static void svd_direct(int k, int p, double *s, double *ub, int ldub, double *vb, int ldvb,
                       double *work, const double *v0)
{
    size_t kp, ld;
    padded_layout((size_t)k, (size_t)p, &kp, &ld);
    double *xa = work, *nrm = xa + ld * p, *ref = nrm + p, *rt = ref + p, *prm = rt + p;
    int ord[AMCIK_SVD_MAX_DIM];
    if (v0)
        times_basis(k, p, xa, ld, v0, ldvb, ub, ldub);
    for (int j = 0; j < p; j++) {
        double *col = xa + j * ld;
        for (size_t i = (size_t)k; i < kp; i++)
            col[i] = 0.0;
        for (size_t i = 0; i < ld - kp; i++)
            col[kp + i] = i >= (size_t)p ? 0.0 : v0 ? v0[i + (size_t)j * ldvb] : i == (size_t)j;
    }
    jacobi_state js = {(int)kp, p, ld, sqrt((double)k) * DBL_EPSILON, xa, nrm, ref, rt, prm};
    jacobi(&js);
    int rank = singular_values(k, p, xa, ld, nrm, ord);
    for (int c = 0; c < p; c++) {
        double sig = nrm[ord[c]];
        const double *xc = xa + ord[c] * ld;
        double *uc = ub + (size_t)c * ldub, *vc = vb + (size_t)c * ldvb;
        if (sig > 0.0) {
            double r = 1.0 / sig;
            for (int i = 0; i < k; i++)
                uc[i] = xc[i] * r;
        }
        for (int i = 0; i < p; i++)
            vc[i] = xc[kp + i];
        s[c] = sig;
    }
    if (rank < p)
        complete_basis(k, p, rank, ub, ldub, work);
}

/* B (k x p, scaled, in work) = U_B S V_B^T with the QR preconditioning of
 * Drmac & Veselic: Pr B Pc = Q R, Jacobi on X = R^T with X J = W S, so
 * B = (Pr^T Q J) S (Pc W)^T. */
CLONES static void svd_qr(int k, int p, double *s, double *ub, int ldub, double *vb, int ldvb,
                   double *work)
{
    size_t pp, ld;
    padded_layout((size_t)p, (size_t)p, &pp, &ld);
    double *b = work, *tau = b + (size_t)k * p, *cn = tau + p, *ref = cn + p;
    double *xa = ref + p, *nrm = xa + ld * p, *rt = nrm + p, *prm = rt + p;
    int cpiv[AMCIK_SVD_MAX_DIM], rpiv[AMCIK_SVD_MAX_DIM], ord[AMCIK_SVD_MAX_DIM];
    double tmp[AMCIK_SVD_MAX_DIM];
    qr_pivoted(k, p, b, tau, cn, ref, cpiv, rpiv);
    for (int j = 0; j < p; j++) {
        double *col = xa + j * ld;
        for (int i = 0; i < p; i++)
            col[i] = i >= j ? b[j + (size_t)i * k] : 0.0;
        for (size_t i = (size_t)p; i < pp; i++)
            col[i] = 0.0;
        for (size_t i = 0; i < ld - pp; i++)
            col[pp + i] = i == (size_t)j;
    }
    jacobi_state js = {(int)pp, p, ld, sqrt((double)p) * DBL_EPSILON, xa, nrm, ref, rt, prm};
    jacobi(&js);
    int rank = singular_values(p, p, xa, ld, cn, ord);
    form_q(k, p, b, tau);
    for (int c = 0; c < p; c++) {
        double sig = cn[ord[c]];
        const double *xc = xa + ord[c] * ld, *jc = xc + pp;
        double *vc = vb + (size_t)c * ldvb, *uc = ub + (size_t)c * ldub;
        if (sig > 0.0) {
            double r = 1.0 / sig;
            for (int i = 0; i < p; i++)
                vc[cpiv[i]] = xc[i] * r;
        }
        /* U_B = Pr^T Q J, one column of J at a time: Q J's column in
         * order in tmp (whole vectors), then its rows put back */
        combine_cols(k, p, b, (size_t)k, jc, tmp);
        for (int i = 0; i < k; i++)
            uc[rpiv[i]] = tmp[i];
        s[c] = sig;
    }
    if (rank < p)
        complete_basis(p, p, rank, vb, ldvb, b);
}

size_t amcik_svd_work_size(int m, int n)
{
    if (m < 1 || n < 1 || m > AMCIK_SVD_MAX_DIM || n > AMCIK_SVD_MAX_DIM)
        return 0;
    size_t k = (size_t)(m > n ? m : n), p = (size_t)(m < n ? m : n);
    size_t d = direct_work(k, p), q = qr_work(k, p);
    return d > q ? d : q;
}

int amcik_svd_warm(int m, int n, const double *a, int lda, double *s, double *u, int ldu,
                   double *v, int ldv, double *work, int warm)
{
    if (m < 1 || n < 1)
        return AMCIK_SVD_EARG;
    if (m > AMCIK_SVD_MAX_DIM || n > AMCIK_SVD_MAX_DIM)
        return AMCIK_SVD_ETOOBIG;
    if (!a || !s || !u || !v || !work || lda < m || ldu < m || ldv < n)
        return AMCIK_SVD_EARG;

    int wide = m < n;
    int k = wide ? n : m, p = wide ? m : n;
    /* B = U_B S V_B^T with B = a, or a^T when wide: then U_B is v and V_B u */
    double *ub = wide ? v : u, *vb = wide ? u : v;
    int ldub = wide ? ldv : ldu, ldvb = wide ? ldu : ldv;
    /* measured crossover: the QR pays for itself from 8 columns when they
     * are 3 times longer, and always from 16 */
    int qr = p >= 16 || (p >= 8 && k >= 3 * p);
    size_t kp, ldb = (size_t)k;
    if (!qr)
        padded_layout((size_t)k, (size_t)p, &kp, &ldb);

    double amax = load(m, n, a, lda, wide, work, ldb);
    if (amax < 0.0)
        return AMCIK_SVD_ENONFINITE;
    if (amax == 0.0) {
        zero_svd(k, p, s, ub, ldub, vb, ldvb);
        return AMCIK_SVD_OK;
    }
    int sc = SCALE_EXP - exponent(amax);
    scale_pow2(k, p, work, ldb, sc);
    if (qr)
        svd_qr(k, p, s, ub, ldub, vb, ldvb, work);
    else
        svd_direct(k, p, s, ub, ldub, vb, ldvb, work, warm ? vb : NULL);
    scale_pow2(p, 1, s, (size_t)p, -sc);
    return AMCIK_SVD_OK;
}

int amcik_svd(int m, int n, const double *a, int lda, double *s, double *u, int ldu,
              double *v, int ldv, double *work)
{
    return amcik_svd_warm(m, n, a, lda, s, u, ldu, v, ldv, work, 0);
}

/* ---- least squares ---------------------------------------------------- */

/* max |w_i| over len entries */
static double max_abs(int len, const double *w)
{
    double mx = 0.0;
    for (int i = 0; i < len; i++)
        mx = fabs(w[i]) > mx ? fabs(w[i]) : mx;
    return mx;
}

/* Buss & Kim's ClampMaxAbs: scales w so that max |w_i| <= d. */
static void clamp_max_abs(int len, double *w, double d)
{
    double mx = max_abs(len, w);
    if (mx > d) {
        double f = d / mx;
        for (int i = 0; i < len; i++)
            w[i] *= f;
    }
}

/* Euclidean norm of x (len), safe from overflow and underflow of the
 * squares (the blocks are short, so two passes are cheap).  Inlined: SDLS
 * takes one per effector block of every column and every direction.  A
 * NaN or infinite entry makes the plain sum NaN or infinite and so always
 * comes to the scaled pass, which sets *bad for it: that is the whole
 * finiteness check of a. */
INLINE static double block_norm(int len, const double *x, int *bad)
{
    /* The plain sum of squares when it can neither overflow nor lose the
     * small entries to underflow; scaled by the largest entry otherwise. */
    double ss = 0.0;
    for (int i = 0; i < len; i++)
        ss += x[i] * x[i];
    if (ss > 1e-280 && ss < 1e280)
        return sqrt(ss);
    int zero = 1;   /* a block of zeros (an effector a column does not move) is common */
    for (int i = 0; i < len; i++)
        zero &= x[i] == 0.0;
    if (zero)
        return 0.0;
    for (int i = 0; i < len; i++)
        *bad |= !(fabs(x[i]) <= DBL_MAX);
    double mx = max_abs(len, x);
    if (mx == 0.0)
        return 0.0;
    double r = 1.0 / mx;
    ss = 0.0;
    for (int i = 0; i < len; i++)
        ss += (x[i] * r) * (x[i] * r);
    return mx * sqrt(ss);
}

/* The sum of the norms of the nb blocks of br entries of x, first to last;
 * the blocks of the IK (3 rows) get a copy with the length fixed. */
INLINE static double block_norms(int nb, int br, const double *x, int *bad)
{
    double t = 0.0;
    if (br == 3)
        for (int l = 0; l < nb; l++)
            t += block_norm(3, x + (size_t)l * 3, bad);
    else
        for (int l = 0; l < nb; l++)
            t += block_norm(br, x + (size_t)l * br, bad);
    return t;
}

/* s / (s^2 + lambda^2) without forming squares that could overflow. */
static double dls_gain(double sig, double lambda)
{
    if (sig >= lambda) {
        double q = lambda / sig;
        return 1.0 / (sig * (1.0 + q * q));
    }
    double q = sig / lambda;
    return q / (lambda * (1.0 + q * q));
}

static int all_finite(int m, int n, const double *a, int lda)
{
    double poison = 0.0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++)
            poison += a[i + (size_t)j * lda] * 0.0;
    return poison == 0.0;
}

static int params_ok(int m, const amcik_lsq_params *p)
{
    if (!(p->rcond >= 0.0 && p->rcond <= DBL_MAX))
        return 0;
    switch (p->method) {
    case AMCIK_LSQ_PINV:
        return 1;
    case AMCIK_LSQ_DLS:
        return p->lambda >= 0.0 && p->lambda <= DBL_MAX;
    case AMCIK_LSQ_SDLS:
        return p->gamma_max > 0.0 && p->gamma_max <= DBL_MAX && p->block_rows >= 1 &&
               m % p->block_rows == 0;
    }
    return 0;
}

size_t amcik_lsq_work_size(int m, int n)
{
    size_t svd = amcik_svd_work_size(m, n);
    if (svd == 0)
        return 0;
    size_t r = (size_t)(m < n ? m : n);
    /* s, u, v of the decomposition, then the larger of the SVD's work and
     * the apply step's coefficients (r) and rho (n) */
    size_t apply = r + (size_t)n;
    return r + (size_t)m * r + (size_t)n * r + (svd > apply ? svd : apply);
}

/* SDLS (Buss & Kim 2005): x = ClampMaxAbs(sum_i phi_i, gamma_max) with
 * phi_i = ClampMaxAbs(coef_i / s_i v_i, gamma_i).  Per unit of coef_i,
 * direction i moves the end effectors by N_i = sum over blocks of
 * ||u_i||, while its joint changes, taken one by one without their
 * cancellations, could move them by up to M_i = sum_j |v_ji| rho_j / s_i
 * (rho_j: how far joint j moves all effectors); gamma_i = min(1, N_i / M_i)
 * gamma_max damps exactly the directions where M_i >> N_i, near
 * singularities, where a plain pseudo-inverse step blows up. */
static int sdls(int m, int n, int r, const double *a, int lda, const double *s,
                const double *u, int ldu, const double *v, int ldv, const double *coef,
                double cut, const amcik_lsq_params *p, double *x, double *rho)
{
    int nb = m / p->block_rows, br = p->block_rows, bad = 0;
    for (int j = 0; j < n; j++)
        rho[j] = block_norms(nb, br, a + (size_t)j * lda, &bad);
    if (bad)
        return AMCIK_SVD_ENONFINITE;
    for (int j = 0; j < n; j++)
        x[j] = 0.0;
    for (int i = 0; i < r; i++) {
        if (!(s[i] > cut))
            break;
        const double *ui = u + (size_t)i * ldu, *vi = v + (size_t)i * ldv;
        double ni = block_norms(nb, br, ui, &bad), f = coef[i] / s[i];
        /* In one pass: M_i's sum, first to last, and max_j |f v_ij| (for
         * phi = f v_i, ClampMaxAbs(phi, g), x += phi, with phi never
         * stored: f v_ij is formed again where it is added, the same
         * product, so the same bits), in two chains (the entries are >= 0
         * or NaN, which no comparison takes, so any order gives the same
         * maximum). */
        double mi = 0.0, m0 = 0.0, m1 = 0.0;
        int q = 0;
        for (; q + 1 < n; q += 2) {
            mi += fabs(vi[q]) * rho[q];
            mi += fabs(vi[q + 1]) * rho[q + 1];
            double t0 = fabs(f * vi[q]), t1 = fabs(f * vi[q + 1]);
            m0 = t0 > m0 ? t0 : m0;
            m1 = t1 > m1 ? t1 : m1;
        }
        if (q < n) {
            mi += fabs(vi[q]) * rho[q];
            double t = fabs(f * vi[q]);
            m0 = t > m0 ? t : m0;
        }
        /* min(1, N_i / M_i) with M_i = mi / s_i, never dividing by zero */
        double ratio = ni * s[i] < mi ? ni * s[i] / mi : 1.0;
        double g = ratio * p->gamma_max;
        double mx = m1 > m0 ? m1 : m0;
        if (mx > g) {
            double h = g / mx;
            for (int j = 0; j < n; j++)
                x[j] += (f * vi[j]) * h;
        } else {
            for (int j = 0; j < n; j++)
                x[j] += f * vi[j];
        }
    }
    clamp_max_abs(n, x, p->gamma_max);
    return AMCIK_SVD_OK;
}

int amcik_lsq_apply(int m, int n, const double *a, int lda, const double *s,
                    const double *u, int ldu, const double *v, int ldv, const double *b,
                    double *x, const amcik_lsq_params *p, double *work)
{
    if (m < 1 || n < 1)
        return AMCIK_SVD_EARG;
    if (m > AMCIK_SVD_MAX_DIM || n > AMCIK_SVD_MAX_DIM)
        return AMCIK_SVD_ETOOBIG;
    if (!s || !u || !v || !b || !x || !p || !work || ldu < m || ldv < n || !params_ok(m, p))
        return AMCIK_SVD_EARG;
    if (p->method == AMCIK_LSQ_SDLS && (!a || lda < m))
        return AMCIK_SVD_EARG;
    if (!all_finite(m, 1, b, m))
        return AMCIK_SVD_ENONFINITE;

    int r = m < n ? m : n;
    double *coef = work, *rho = coef + r;
    /* s is descending, so s[0] is the largest; the cut also drops s == 0 */
    double cut = p->rcond * s[0];
    for (int i = 0; i < r; i++)
        coef[i] = dot(m, u + (size_t)i * ldu, b);

    if (p->method == AMCIK_LSQ_SDLS)
        /* a's entries are checked there, before x is touched */
        return sdls(m, n, r, a, lda, s, u, ldu, v, ldv, coef, cut, p, x, rho);
    for (int j = 0; j < n; j++)
        x[j] = 0.0;
    for (int i = 0; i < r; i++) {
        if (!(s[i] > cut))
            break;
        double g = p->method == AMCIK_LSQ_DLS ? dls_gain(s[i], p->lambda) : 1.0 / s[i];
        double f = coef[i] * g;
        const double *vi = v + (size_t)i * ldv;
        for (int j = 0; j < n; j++)
            x[j] += f * vi[j];
    }
    return AMCIK_SVD_OK;
}

int amcik_lsq_solve(int m, int n, const double *a, int lda, const double *b, double *x,
                    const amcik_lsq_params *p, double *work)
{
    if (m < 1 || n < 1)
        return AMCIK_SVD_EARG;
    if (m > AMCIK_SVD_MAX_DIM || n > AMCIK_SVD_MAX_DIM)
        return AMCIK_SVD_ETOOBIG;
    if (!a || !b || !x || !p || !work || lda < m || !params_ok(m, p))
        return AMCIK_SVD_EARG;
    int r = m < n ? m : n;
    double *s = work, *u = s + r, *v = u + (size_t)m * r;
    double *rest = v + (size_t)n * r;
    int rc = amcik_svd(m, n, a, lda, s, u, m, v, n, rest);
    if (rc != AMCIK_SVD_OK)
        return rc;
    return amcik_lsq_apply(m, n, a, lda, s, u, m, v, n, b, x, p, rest);
}
