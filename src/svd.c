/*
 * svd.c - one-sided Jacobi SVD and the least-squares solves built on it.
 *
 * Method.  Hestenes' one-sided Jacobi (Hestenes 1958; Nash 1979, ch. 3)
 * orthogonalises the columns of a matrix by plane rotations applied from the
 * right; when every pair is orthogonal the column norms are the singular
 * values, the normalised columns the left vectors and the accumulated
 * rotations the right vectors.  Demmel & Veselic (LAWN 15, 1989) show that it
 * computes singular values with high relative accuracy for matrices of the
 * form B * D (D diagonal, B well conditioned), which is why IK Jacobians with
 * badly scaled joints lose nothing here.
 *
 * Shape.  The matrix worked on is k x p with k >= p: a itself when m >= n,
 * else its transpose, so a 3 x 30 Jacobian rotates 3 columns of length 30
 * and never 30 columns; svd(a^T) is svd(a) with u and v swapped, bit for bit.
 *
 * Preconditioning (Drmac & Veselic 2008).  A Householder QR with column
 * pivoting B P = Q R comes first and Jacobi runs on the small p x p matrix
 * X = R^T: X J = W S gives B = (Q J) S (P W)^T.  This makes the work of the
 * sweeps independent of k, and because R R^T is much closer to diagonal than
 * B^T B (it is one step of the QR iteration on B^T B), the sweeps converge
 * in about half as many iterations.  Column pivoting also keeps the QR
 * relatively accurate for column-graded B, so the Demmel & Veselic property
 * survives the preconditioning.
 *
 * Sweeps.  Row-cyclic order with de Rijk's (1989) pivoting: before pairing
 * column i with the columns after it, the remaining column of largest norm
 * is moved (by index) to position i, which speeds convergence and leaves the
 * columns nearly sorted.  Squared column norms are cached and updated with
 * the rotation formulas a' = a - t c, b' = b + t c; the updates cancel when a
 * norm shrinks a lot, so a norm that drops below a sixteenth of its old value
 * is recomputed, and all are refreshed at the start of each sweep.
 *
 * Convergence.  A pair (x, y) is rotated only when
 * |x^T y| > sqrt(p) eps ||x|| ||y|| (as in LAPACK's dgesvj), the typical
 * rounding error of the computed dot product of length p itself: a looser
 * bound leaves the normalised vectors measurably less orthogonal at larger
 * p, a tighter one costs sweeps spent rotating by rounding noise.  The
 * sweep loop ends after a sweep that rotates nothing.  Convergence is
 * quadratic and the preconditioned matrices take 4 to 9 sweeps, the last
 * one only checking; the hard cap of 30 sweeps (dgesvj's too) only bounds
 * the time spent on a pathological input, whose last iterate is then
 * returned: a = U S V^T still holds, only the orthogonality of the
 * normalised vectors is then worse than the tolerance.
 *
 * Ordering.  Singular values are sorted descending at the end by a stable
 * insertion sort, so equal values keep the order of the sweeps and the
 * result is deterministic.
 *
 * Scaling.  The matrix is multiplied by a power of two (exact) that puts its
 * largest entry in [2^499, 2^500): squares of entries then neither overflow
 * (k p 2^1000 < 2^1024 for the largest allowed sizes) nor underflow for
 * entries down to 2^-1010 of the largest, so inputs whose entries span
 * 1e-150 to 1e150 lose nothing.  Columns whose squared norm falls below
 * DBL_MIN after scaling (below 2^-1010 of the largest entry) count as zero.
 *
 * Zero singular values.  The vectors on the rotated side (Q J) are always
 * orthonormal.  On the normalised side a column with a zero singular value
 * has no direction of its own; it is replaced by an orthonormal completion
 * (a Householder QR of the other columns), so u and v always have
 * orthonormal columns.  The zero matrix gets the leading columns of the
 * identity.
 *
 * Least squares.  x = V f(S) U^T b with f the truncated pseudo-inverse,
 * Tikhonov damping, or the selectively damped least squares of Buss & Kim
 * (2005), which damps each singular direction by how far it would move the
 * end effectors compared with how far it moves the joints.
 */
#include "amcik/svd.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

enum {
    SWEEP_CAP = 30,
    SCALE_EXP = 500,   /* frexp exponent of the scaled largest entry */
    POW2_MAX = 1000    /* largest exponent pow2() is asked for at once */
};

/* Above this ratio |b - a| / |c| the rotation tangent is c / (b - a) to
 * working precision and the general formula would square a huge zeta. */
#define BIG_ZETA_RATIO 0x1p27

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

static double sumsq(int len, const double *x)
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

static double dot(int len, const double *x, const double *y)
{
    double s0 = 0.0, s1 = 0.0;
    int i = 0;
    for (; i + 1 < len; i += 2) {
        s0 += x[i] * y[i];
        s1 += x[i + 1] * y[i + 1];
    }
    if (i < len)
        s0 += x[i] * y[i];
    return s0 + s1;
}

static void swap_cols(int len, double *x, double *y)
{
    for (int i = 0; i < len; i++) {
        double t = x[i];
        x[i] = y[i];
        y[i] = t;
    }
}

/* Copies a (m x n) into b (k x p, leading dimension k), transposed when
 * wide, and returns max |a_ij|, or -1 when an entry is NaN or infinite. */
static double load(int m, int n, const double *a, int lda, int wide, double *b)
{
    double mx = 0.0;
    int bad = 0;
    if (wide) {
        /* row i of a is column i of b: contiguous stores, strided loads */
        for (int i = 0; i < m; i++) {
            double *col = b + (size_t)i * n;
            for (int j = 0; j < n; j++) {
                double t = a[i + (size_t)j * lda], f = fabs(t);
                col[j] = t;
                mx = f > mx ? f : mx;
                bad |= !(f <= DBL_MAX);
            }
        }
    } else {
        for (int j = 0; j < n; j++) {
            const double *col = a + (size_t)j * lda;
            for (int i = 0; i < m; i++) {
                double t = col[i], f = fabs(t);
                b[i + (size_t)j * m] = t;
                mx = f > mx ? f : mx;
                bad |= !(f <= DBL_MAX);
            }
        }
    }
    return bad ? -1.0 : mx;
}

/* x (len) := 2^e x.  2^e may lie outside the range of a double, so it is
 * applied in two exact steps when needed. */
static void scale_pow2(size_t len, double *x, int e)
{
    int e1 = e > POW2_MAX ? POW2_MAX : e < -POW2_MAX ? -POW2_MAX : e;
    double f = pow2(e1);
    for (size_t i = 0; i < len; i++)
        x[i] *= f;
    if (e1 != e) {
        double f2 = pow2(e - e1);
        for (size_t i = 0; i < len; i++)
            x[i] *= f2;
    }
}

/* Householder reflector (LAPACK dlarfg convention): turns x (len) into
 * beta e_1 with H = I - tau v v^T, v = (1, x[1..]) stored in x[1..] and
 * beta in x[0]; returns tau, 0 when x is already a multiple of e_1. */
static double householder(int len, double *x)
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
static void reflect(int len, const double *v, double tau, double *y)
{
    double w = y[0] + dot(len - 1, v + 1, y + 1);
    w *= tau;
    y[0] -= w;
    for (int i = 1; i < len; i++)
        y[i] -= w * v[i];
}

/* Householder QR with column and row pivoting of b (k x p, leading
 * dimension k): Pr b Pc = Q R, R in the upper triangle, the reflectors
 * below it, tau (p).  cpiv[j] is the original column of pivoted column j,
 * rpiv[i] the original row of row i.  Column pivoting (largest remaining
 * norm first) orders R by size; row pivoting (Powell & Reid: the largest
 * entry of the pivot column leads its reflector) makes the factorisation
 * row-wise backward stable (Cox & Higham 1998), which keeps the relative
 * accuracy of row-graded b; a row swap at step j moves the stored parts of
 * the earlier reflectors with it, which is the same as having swapped the
 * rows of b at the start.  cn and ref (p) hold the partial column norms
 * downdated step by step; a norm is recomputed once the downdate has
 * cancelled away most of its digits. */
static void qr_pivoted(int k, int p, double *b, double *tau, double *cn, double *ref,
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
        int len = k - j;
        int r = 0;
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
            if (cn[l] <= 0x1p-20 * ref[l]) {
                cn[l] = ref[l] = sumsq(len - 1, y + 1);
            }
        }
    }
}

/* Overwrites the reflectors in b (k x p) with the k x p matrix
 * Q = H_0 ... H_{p-1} [I; 0] they define, as LAPACK's dorg2r does: column j
 * is H_j e_j in closed form, then H_j updates the columns to its right. */
static void form_q(int k, int p, double *b, const double *tau)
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

/* One Jacobi rotation of the augmented columns xi, xj (length 2p: the
 * column of X, then its rotation accumulator) that makes the X parts
 * orthogonal; a, b are their squared norms and c their dot product, updated
 * in place.  With d = b - a the rotation has tan(theta) = 2c sgn(d) / g,
 * g = |d| + sqrt(d^2 + 4c^2), cos = g / sqrt(2 r g): only two square roots
 * and a division lie between c and the rotated columns; the 1 / max(a, b)
 * that keeps the squares in range is computed before c is known. */
static void rotate(int p, double *xi, double *xj, double *a, double *b, double c)
{
    double d = *b - *a;
    double im = 1.0 / (*a > *b ? *a : *b);
    double tc;
    if (fabs(d) > BIG_ZETA_RATIO * fabs(c)) {
        /* tiny angle: cos = 1 to working precision, tan = c / (b - a) */
        double t = c / d;
        for (int r = 0; r < 2 * p; r++) {
            double u = xi[r], w = xj[r];
            xi[r] = u - t * w;
            xj[r] = w + t * u;
        }
        tc = t * c;
    } else {
        double ds = d * im, c2 = 2.0 * c * im;
        double r = sqrt(ds * ds + c2 * c2), g = fabs(ds) + r;
        double inv = 1.0 / sqrt(2.0 * r * g);
        double c2d = ds < 0.0 ? -c2 : c2;
        double cs = g * inv, sn = c2d * inv;
        for (int q = 0; q < 2 * p; q++) {
            double u = xi[q], w = xj[q];
            xi[q] = cs * u - sn * w;
            xj[q] = sn * u + cs * w;
        }
        tc = c2d / g * c;
    }
    double na = *a - tc, nb = *b + tc;
    *a = na < 0.0625 * *a ? sumsq(p, xi) : na;
    *b = nb < 0.0625 * *b ? sumsq(p, xj) : nb;
}

/* One-sided Jacobi on the columns of X, held with their rotation
 * accumulators J (initially I) as the augmented columns of xa (2p x p):
 * on return the X parts are orthogonal to the tolerance.  nrm and rt (p)
 * are the cached squared norms and their roots, ord the de Rijk order. */
static void jacobi(int p, double *xa, double *nrm, double *rt, int *ord)
{
    const double tol = sqrt((double)p) * DBL_EPSILON;
    const size_t ld = 2 * (size_t)p;
    for (int j = 0; j < p; j++) {
        ord[j] = j;
        nrm[j] = sumsq(p, xa + j * ld);
        rt[j] = sqrt(nrm[j]);
    }
    for (int sweep = 0; sweep < SWEEP_CAP; sweep++) {
        int rotated = 0;
        for (int i = 0; i + 1 < p; i++) {
            int q = i;
            for (int l = i + 1; l < p; l++)
                if (nrm[ord[l]] > nrm[ord[q]])
                    q = l;
            int ci = ord[q];
            ord[q] = ord[i];
            ord[i] = ci;
            /* the largest remaining column is negligible: so are the rest */
            if (nrm[ci] < DBL_MIN)
                break;
            double *xi = xa + ci * ld;
            for (int j = i + 1; j < p; j++) {
                int cj = ord[j];
                if (nrm[cj] < DBL_MIN)
                    continue;
                double *xj = xa + cj * ld;
                double c = dot(p, xi, xj);
                if (fabs(c) <= tol * rt[ci] * rt[cj])
                    continue;
                rotate(p, xi, xj, &nrm[ci], &nrm[cj], c);
                rt[ci] = sqrt(nrm[ci]);
                rt[cj] = sqrt(nrm[cj]);
                rotated = 1;
            }
        }
        if (!rotated)
            break;
    }
}

/* Replaces columns r..p-1 of w (p x p, leading dimension ldw), whose
 * columns 0..r-1 are orthonormal, by an orthonormal completion: the
 * trailing columns of the Q of a Householder QR of the leading ones.
 * scratch holds p * r + r doubles. */
static void complete_basis(int p, int r, double *w, int ldw, double *scratch)
{
    double *f = scratch, *tau = scratch + (size_t)p * r;
    for (int j = 0; j < r; j++)
        for (int i = 0; i < p; i++)
            f[i + (size_t)j * p] = w[i + (size_t)j * ldw];
    for (int j = 0; j < r; j++) {
        double *vj = f + j + (size_t)j * p;
        tau[j] = householder(p - j, vj);
        for (int l = j + 1; l < r; l++)
            if (tau[j] != 0.0)
                reflect(p - j, vj, tau[j], f + j + (size_t)l * p);
    }
    for (int c = r; c < p; c++) {
        double *y = w + (size_t)c * ldw;
        for (int i = 0; i < p; i++)
            y[i] = i == c;
        for (int j = r - 1; j >= 0; j--)
            if (tau[j] != 0.0)
                reflect(p - j, f + j + (size_t)j * p, tau[j], y + j);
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
static void sort_desc(int p, const double *sig, int *ord)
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

size_t amcik_svd_work_size(int m, int n)
{
    if (m < 1 || n < 1 || m > AMCIK_SVD_MAX_DIM || n > AMCIK_SVD_MAX_DIM)
        return 0;
    size_t k = (size_t)(m > n ? m : n), p = (size_t)(m < n ? m : n);
    return k * p + 2 * p * p + 5 * p;
}

int amcik_svd(int m, int n, const double *a, int lda, double *s, double *u, int ldu,
              double *v, int ldv, double *work)
{
    if (m < 1 || n < 1)
        return AMCIK_SVD_EARG;
    if (m > AMCIK_SVD_MAX_DIM || n > AMCIK_SVD_MAX_DIM)
        return AMCIK_SVD_ETOOBIG;
    if (!a || !s || !u || !v || !work || lda < m || ldu < m || ldv < n)
        return AMCIK_SVD_EARG;

    int wide = m < n;
    int k = wide ? n : m, p = wide ? m : n;
    /* B = Q J S (P W)^T: Q J goes to the vectors of length k, P W to those
     * of length p; for a wide a these are v and u respectively */
    double *ub = wide ? v : u, *vb = wide ? u : v;
    int ldub = wide ? ldv : ldu, ldvb = wide ? ldu : ldv;

    double *b = work;
    double *tau = b + (size_t)k * p;
    double *cn = tau + p, *ref = cn + p;
    double *xa = ref + p;
    double *nrm = xa + 2 * (size_t)p * p, *rt = nrm + p;
    int piv[AMCIK_SVD_MAX_DIM], ord[AMCIK_SVD_MAX_DIM], rpiv[AMCIK_SVD_MAX_DIM];

    double amax = load(m, n, a, lda, wide, b);
    if (amax < 0.0)
        return AMCIK_SVD_ENONFINITE;
    if (amax == 0.0) {
        zero_svd(k, p, s, ub, ldub, vb, ldvb);
        return AMCIK_SVD_OK;
    }
    int sc = SCALE_EXP - exponent(amax);
    scale_pow2((size_t)k * p, b, sc);

    qr_pivoted(k, p, b, tau, cn, ref, piv, rpiv);
    /* X = R^T above the identity, column by column */
    for (int j = 0; j < p; j++) {
        double *col = xa + 2 * (size_t)j * p;
        for (int i = 0; i < p; i++) {
            col[i] = i >= j ? b[j + (size_t)i * k] : 0.0;
            col[p + i] = i == j;
        }
    }
    jacobi(p, xa, nrm, rt, ord);

    /* nrm becomes the singular values, exactly recomputed, of the scaled B */
    int rank = 0;
    for (int j = 0; j < p; j++) {
        double t = sumsq(p, xa + 2 * (size_t)j * p);
        nrm[j] = t < DBL_MIN ? 0.0 : sqrt(t);
        rank += nrm[j] > 0.0;
    }
    sort_desc(p, nrm, ord);

    form_q(k, p, b, tau);
    for (int c = 0; c < p; c++) {
        int col = ord[c];
        double sig = nrm[col];
        const double *xc = xa + 2 * (size_t)col * p, *jc = xc + p;
        double *vc = vb + (size_t)c * ldvb, *uc = ub + (size_t)c * ldub;
        if (sig > 0.0) {
            double r = 1.0 / sig;
            for (int i = 0; i < p; i++)
                vc[piv[i]] = xc[i] * r;
        }
        /* U_B = Pr^T Q J, one column of J at a time */
        for (int i = 0; i < k; i++)
            uc[rpiv[i]] = b[i] * jc[0];
        for (int l = 1; l < p; l++) {
            const double *ql = b + (size_t)l * k;
            double f = jc[l];
            for (int i = 0; i < k; i++)
                uc[rpiv[i]] += ql[i] * f;
        }
        s[c] = sig;
    }
    scale_pow2((size_t)p, s, -sc);

    if (rank < p)
        complete_basis(p, rank, vb, ldvb, b);
    return AMCIK_SVD_OK;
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

/* Euclidean norm of len entries at stride inc, safe from overflow and
 * underflow of the squares (the blocks are short, so two passes are cheap). */
static double norm_strided(int len, const double *x, int inc)
{
    double mx = 0.0;
    for (int i = 0; i < len; i++)
        mx = fabs(x[(size_t)i * inc]) > mx ? fabs(x[(size_t)i * inc]) : mx;
    if (mx == 0.0)
        return 0.0;
    double r = 1.0 / mx, ss = 0.0;
    for (int i = 0; i < len; i++) {
        double t = x[(size_t)i * inc] * r;
        ss += t * t;
    }
    return mx * sqrt(ss);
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
     * the apply step's coefficients (r), rho and phi (n each) */
    size_t apply = r + 2 * (size_t)n;
    return r + (size_t)m * r + (size_t)n * r + (svd > apply ? svd : apply);
}

/* SDLS (Buss & Kim 2005): x = ClampMaxAbs(sum_i phi_i, gamma_max) with
 * phi_i = ClampMaxAbs(coef_i / s_i v_i, gamma_i); gamma_i shrinks when
 * direction i moves the joints (M_i) much more than the end effectors
 * (N_i), which is where a plain pseudo-inverse step blows up. */
static void sdls(int m, int n, int r, const double *a, int lda, const double *s,
                 const double *u, int ldu, const double *v, int ldv, const double *coef,
                 double cut, const amcik_lsq_params *p, double *x, double *rho, double *phi)
{
    int nb = m / p->block_rows, br = p->block_rows;
    for (int j = 0; j < n; j++) {
        double t = 0.0;
        for (int l = 0; l < nb; l++)
            t += norm_strided(br, a + (size_t)l * br + (size_t)j * lda, 1);
        rho[j] = t;
    }
    for (int j = 0; j < n; j++)
        x[j] = 0.0;
    for (int i = 0; i < r; i++) {
        if (!(s[i] > cut))
            break;
        const double *ui = u + (size_t)i * ldu, *vi = v + (size_t)i * ldv;
        double ni = 0.0, mi = 0.0;
        for (int l = 0; l < nb; l++)
            ni += norm_strided(br, ui + (size_t)l * br, 1);
        for (int j = 0; j < n; j++)
            mi += fabs(vi[j]) * rho[j];
        /* min(1, N_i / M_i) with M_i = mi / s_i, never dividing by zero */
        double ratio = ni * s[i] < mi ? ni * s[i] / mi : 1.0;
        double g = ratio * p->gamma_max;
        double f = coef[i] / s[i];
        for (int j = 0; j < n; j++)
            phi[j] = f * vi[j];
        clamp_max_abs(n, phi, g);
        for (int j = 0; j < n; j++)
            x[j] += phi[j];
    }
    clamp_max_abs(n, x, p->gamma_max);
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
    if (p->method == AMCIK_LSQ_SDLS && !all_finite(m, n, a, lda))
        return AMCIK_SVD_ENONFINITE;

    int r = m < n ? m : n;
    double *coef = work, *rho = coef + r, *phi = rho + n;
    /* s is descending, so s[0] is the largest; the cut also drops s == 0 */
    double cut = p->rcond * s[0];
    for (int i = 0; i < r; i++)
        coef[i] = dot(m, u + (size_t)i * ldu, b);

    if (p->method == AMCIK_LSQ_SDLS) {
        sdls(m, n, r, a, lda, s, u, ldu, v, ldv, coef, cut, p, x, rho, phi);
        return AMCIK_SVD_OK;
    }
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
