/*
 * svd.c - one-sided Jacobi SVD and the least-squares solves built on it.
 *
 * HEADER-PLACEHOLDER
 */
#include "amcik/svd.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

enum {
    SWEEP_CAP = 30,
    SCALE_EXP = 500,   /* frexp exponent of the scaled largest entry */
    POW2_MAX = 1000,   /* largest exponent pow2() is asked for at once */
    QR_RATIO = 8       /* QR preconditioning when k >= QR_RATIO * p */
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
 * turns the pairs into 16-byte SSE2 operations without being asked to
 * reassociate anything, so the results do not depend on whether it does. */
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

/* y (len) -= f x */
static void axpy(int len, double f, const double *x, double *y)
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
static void rot(int len, double *x, double *y, double cs, double sn)
{
    int i = 0;
    for (; i + 1 < len; i += 2) {
        double u0 = x[i], u1 = x[i + 1], w0 = y[i], w1 = y[i + 1];
        x[i] = cs * u0 - sn * w0;
        x[i + 1] = cs * u1 - sn * w1;
        y[i] = sn * u0 + cs * w0;
        y[i + 1] = sn * u1 + cs * w1;
    }
    if (i < len) {
        double u = x[i], w = y[i];
        x[i] = cs * u - sn * w;
        y[i] = sn * u + cs * w;
    }
}

static void swap_cols(int len, double *x, double *y)
{
    for (int i = 0; i < len; i++) {
        double t = x[i];
        x[i] = y[i];
        y[i] = t;
    }
}

/* Copies a (m x n) into b (k x p, leading dimension ldb), transposed when
 * wide, and returns max |a_ij|, or -1 when an entry is NaN or infinite. */
static double load(int m, int n, const double *a, int lda, int wide, double *b, size_t ldb)
{
    double mx = 0.0;
    int bad = 0;
    if (wide) {
        /* row i of a is column i of b: contiguous stores, strided loads */
        for (int i = 0; i < m; i++) {
            double *col = b + i * ldb;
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
            double *out = b + j * ldb;
            for (int i = 0; i < m; i++) {
                double t = col[i], f = fabs(t);
                out[i] = t;
                mx = f > mx ? f : mx;
                bad |= !(f <= DBL_MAX);
            }
        }
    }
    return bad ? -1.0 : mx;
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
        int len = k - j, r = 0;
        for (int i = 1; i < len; i++)
            if (fabs(vj[i]) > fabs(vj[r]))
                r = i;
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

/* The rotation that makes two columns with squared norms a, b and dot
 * product c orthogonal: in prm[0] c, out prm[0..2] cos, sin and tan * c
 * (the change of the squared norms).  With d = b - a and
 * r = sqrt(d^2 + 4 c^2), g = |d| + r: tan = 2 c sgn(d) / g and
 * cos = g / sqrt(2 r g), scaled by 1 / max(a, b) so that the squares stay
 * in range.  It needs no branch, which keeps the independent rotations of a
 * round overlapping in the CPU, and it is exact to rounding for tiny
 * angles too (then r = |d| and cos = 1). */
static void jacobi_angle(double a, double b, double *prm)
{
    double c = prm[0];
    double im = 1.0 / (a > b ? a : b);
    double ds = (b - a) * im, c2 = 2.0 * c * im;
    double r = sqrt(ds * ds + c2 * c2), g = fabs(ds) + r;
    double c2d = copysign(1.0, ds) * c2;
    double inv = 1.0 / sqrt(2.0 * r * g);
    prm[0] = g * inv;
    prm[1] = c2d * inv;
    prm[2] = c2d / g * c;
}

/* Sets the cached squared norm *nrm of column x (len) to its updated value
 * na, and *rt to its root.  The update cancels as the norm shrinks, and
 * its absolute error stays that of the last exactly computed value *ref,
 * which a column shrinking by small steps over many rotations would
 * otherwise carry down to a relative error of 100% (the angles computed
 * from such norms then stop converging): below a sixteenth of *ref the
 * norm is recomputed. */
static void update_norm(int len, const double *x, double na, double *nrm, double *ref,
                        double *rt)
{
    if (na < 0.0625 * *ref)
        na = *ref = sumsq(len, x);
    *nrm = na;
    *rt = sqrt(na);
}

/* One-sided Jacobi on the p columns of xa (leading dimension ld): rows
 * 0..len-1 are the matrix being orthogonalised, the rows after them (the
 * rotation accumulators) are rotated along.  nrm, ref and rt (p) are the
 * cached squared norms, their last exact values and their roots; prm holds
 * 3 (p + 1) / 2 doubles.
 *
 * Tournament (round-robin) order: each sweep is p - 1 rounds (p for odd
 * p, one column sitting out each round) of disjoint pairs, so that the
 * rotations of a round are independent and their long chains of square
 * roots and divisions overlap instead of running one after the other. */
static void jacobi(int len, int p, size_t ld, double *xa, double *nrm, double *ref,
                   double *rt, double *prm)
{
    const double tol = sqrt((double)len) * DBL_EPSILON;
    int np = p + (p & 1), half = np / 2;
    int pos[AMCIK_SVD_MAX_DIM + 1], pi[AMCIK_SVD_MAX_DIM / 2 + 1], pj[AMCIK_SVD_MAX_DIM / 2 + 1];
    for (int j = 0; j < p; j++) {
        nrm[j] = ref[j] = sumsq(len, xa + j * ld);
        rt[j] = sqrt(nrm[j]);
    }
    for (int i = 0; i < np; i++)
        pos[i] = i;
    for (int sweep = 0; sweep < SWEEP_CAP; sweep++) {
        int rotated = 0;
        for (int round = 0; round + 1 < np; round++) {
            int cnt = 0;
            for (int t = 0; t < half; t++) {
                int ci = pos[t], cj = pos[np - 1 - t];
                /* the extra player of an odd p, and negligible columns, sit out */
                if (ci >= p || cj >= p || nrm[ci] < DBL_MIN || nrm[cj] < DBL_MIN)
                    continue;
                double c = dot(len, xa + ci * ld, xa + cj * ld);
                if (fabs(c) <= tol * rt[ci] * rt[cj])
                    continue;
                pi[cnt] = ci;
                pj[cnt] = cj;
                prm[3 * cnt] = c;
                cnt++;
            }
            for (int t = 0; t < cnt; t++)
                jacobi_angle(nrm[pi[t]], nrm[pj[t]], prm + 3 * t);
            for (int t = 0; t < cnt; t++) {
                int ci = pi[t], cj = pj[t];
                double *xi = xa + ci * ld, *xj = xa + cj * ld;
                rot((int)ld, xi, xj, prm[3 * t], prm[3 * t + 1]);
                update_norm(len, xi, nrm[ci] - prm[3 * t + 2], &nrm[ci], &ref[ci], &rt[ci]);
                update_norm(len, xj, nrm[cj] + prm[3 * t + 2], &nrm[cj], &ref[cj], &rt[cj]);
            }
            rotated += cnt;
            int last = pos[np - 1];
            for (int i = np - 1; i > 1; i--)
                pos[i] = pos[i - 1];
            pos[1] = last;
        }
        if (!rotated)
            break;
    }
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

/* sig (p) := the norms of the len x p columns of x (leading dimension ld),
 * 0 for those whose squared norm is below DBL_MIN; ord their descending
 * order; returns how many are nonzero. */
static int singular_values(int len, int p, const double *x, size_t ld, double *sig, int *ord)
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
 * [B; J] ((k + p) x p) and nrm, ref, rt (p each); the QR path B (k x p),
 * tau, cn, ref (p each; ref is the Jacobi's once the QR is done), the
 * augmented [R^T; J] (2p x p), nrm and rt; both then the rotation
 * parameters (3 (p + 1) / 2). */
static size_t direct_work(size_t k, size_t p)
{
    return (k + p) * p + 3 * p + 3 * (p + 1) / 2;
}

static size_t qr_work(size_t k, size_t p)
{
    return k * p + 3 * p + 2 * p * p + 2 * p + 3 * (p + 1) / 2;
}

/* B (k x p, scaled, in work as [B; I]) = U_B S V_B^T by Jacobi on B itself:
 * the normalised columns are U_B, the accumulated rotations V_B. */
static void svd_direct(int k, int p, double *s, double *ub, int ldub, double *vb, int ldvb,
                       double *work)
{
    size_t ld = (size_t)k + p;
    double *xa = work, *nrm = xa + ld * p, *ref = nrm + p, *rt = ref + p, *prm = rt + p;
    int ord[AMCIK_SVD_MAX_DIM];
    for (int j = 0; j < p; j++)
        for (int i = 0; i < p; i++)
            xa[k + i + j * ld] = i == j;
    jacobi(k, p, ld, xa, nrm, ref, rt, prm);
    int rank = singular_values(k, p, xa, ld, s, ord);
    for (int c = 0; c < p; c++) {
        const double *xc = xa + ord[c] * ld;
        double *uc = ub + (size_t)c * ldub, *vc = vb + (size_t)c * ldvb;
        if (s[ord[c]] > 0.0) {
            double r = 1.0 / s[ord[c]];
            for (int i = 0; i < k; i++)
                uc[i] = xc[i] * r;
        }
        memcpy(vc, xc + k, (size_t)p * sizeof *vc);
    }
    /* s in descending order, through nrm */
    for (int c = 0; c < p; c++)
        nrm[c] = s[ord[c]];
    memcpy(s, nrm, (size_t)p * sizeof *s);
    if (rank < p)
        complete_basis(k, p, rank, ub, ldub, work);
}

/* B (k x p, scaled, in work) = U_B S V_B^T with the QR preconditioning of
 * Drmac & Veselic: Pr B Pc = Q R, Jacobi on X = R^T with X J = W S, so
 * B = (Pr^T Q J) S (Pc W)^T. */
static void svd_qr(int k, int p, double *s, double *ub, int ldub, double *vb, int ldvb,
                   double *work)
{
    size_t ld = 2 * (size_t)p;
    double *b = work, *tau = b + (size_t)k * p, *cn = tau + p, *ref = cn + p;
    double *xa = ref + p, *nrm = xa + ld * p, *rt = nrm + p, *prm = rt + p;
    int cpiv[AMCIK_SVD_MAX_DIM], rpiv[AMCIK_SVD_MAX_DIM], ord[AMCIK_SVD_MAX_DIM];
    qr_pivoted(k, p, b, tau, cn, ref, cpiv, rpiv);
    for (int j = 0; j < p; j++) {
        double *col = xa + j * ld;
        for (int i = 0; i < p; i++) {
            col[i] = i >= j ? b[j + (size_t)i * k] : 0.0;
            col[p + i] = i == j;
        }
    }
    jacobi(p, p, ld, xa, nrm, ref, rt, prm);
    int rank = singular_values(p, p, xa, ld, cn, ord);
    form_q(k, p, b, tau);
    for (int c = 0; c < p; c++) {
        double sig = cn[ord[c]];
        const double *xc = xa + ord[c] * ld, *jc = xc + p;
        double *vc = vb + (size_t)c * ldvb, *uc = ub + (size_t)c * ldub;
        if (sig > 0.0) {
            double r = 1.0 / sig;
            for (int i = 0; i < p; i++)
                vc[cpiv[i]] = xc[i] * r;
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
    /* B = U_B S V_B^T with B = a, or a^T when wide: then U_B is v and V_B u */
    double *ub = wide ? v : u, *vb = wide ? u : v;
    int ldub = wide ? ldv : ldu, ldvb = wide ? ldu : ldv;
    int qr = k >= QR_RATIO * p;
    size_t ldb = qr ? (size_t)k : (size_t)k + p;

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
        svd_direct(k, p, s, ub, ldub, vb, ldvb, work);
    scale_pow2(p, 1, s, (size_t)p, -sc);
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
