/*
 * svd.h - the singular value decomposition amcik's IK is built on, and
 * least-squares solves on top of it.
 *
 * A one-sided Jacobi SVD (Hestenes' method) written for amcik: no LAPACK or
 * other library SVD is used anywhere in the project.  Matrices are
 * column-major like LAPACK: entry (i, j) of a is a[i + j * lda].  See svd.c
 * for the method, its convergence test, ordering and scaling.
 */
#ifndef AMCIK_SVD_H
#define AMCIK_SVD_H

#include <stddef.h>

/* Largest m and n accepted. */
#define AMCIK_SVD_MAX_DIM 256

enum amcik_svd_status {
    AMCIK_SVD_OK = 0,
    AMCIK_SVD_EARG = 1,        /* m or n < 1, a leading dimension too small, a NULL pointer */
    AMCIK_SVD_ENONFINITE = 2,  /* an entry of a (or b) is NaN or infinite */
    AMCIK_SVD_ETOOBIG = 3      /* m or n over AMCIK_SVD_MAX_DIM */
};

/* Number of doubles of work amcik_svd() needs for an m x n matrix. */
size_t amcik_svd_work_size(int m, int n);

/* Decomposes the m x n matrix a = U * diag(s) * V^T with r = min(m, n):
 * s gets the r singular values in descending order, u the m x r left
 * singular vectors (leading dimension ldu >= m), v the n x r right singular
 * vectors (ldv >= n).  work holds amcik_svd_work_size(m, n) doubles.  a is not
 * modified.  Deterministic; allocates nothing.  Returns an amcik_svd_status. */
int amcik_svd(int m, int n, const double *a, int lda, double *s, double *u, int ldu,
              double *v, int ldv, double *work);

/* amcik_svd() with Jacobi started from the r x r orthogonal matrix V0 that
 * the square factor (u when m < n, else v) holds on entry, when warm is
 * nonzero: the decomposition of the last, similar matrix (an IK iteration's
 * or frame's) makes it take fewer sweeps.  Any orthogonal V0 is valid; the
 * result then differs from amcik_svd()'s by rounding only.  The preconditioned
 * path (r >= 16, or r >= 8 with max(m, n) >= 3 r: see svd.c) ignores V0. */
int amcik_svd_warm(int m, int n, const double *a, int lda, double *s, double *u, int ldu,
                   double *v, int ldv, double *work, int warm);

typedef enum amcik_lsq_method {
    AMCIK_LSQ_PINV,   /* truncated pseudo-inverse: 1/s for s > rcond * s_max, else 0 */
    AMCIK_LSQ_DLS,    /* Tikhonov damping: s / (s^2 + lambda^2) */
    AMCIK_LSQ_SDLS    /* selectively damped least squares, Buss & Kim 2005 */
} amcik_lsq_method;

typedef struct amcik_lsq_params {
    amcik_lsq_method method;
    double rcond;       /* PINV (and the rank cut of every method): relative threshold */
    double lambda;      /* DLS damping */
    double gamma_max;   /* SDLS: largest change of any unknown in one solve (radians) */
    int block_rows;     /* SDLS: rows per end effector block (3); the rows form
                           m / block_rows consecutive blocks */
} amcik_lsq_params;

/* Doubles of work amcik_lsq_apply() / amcik_lsq_solve() need. */
size_t amcik_lsq_work_size(int m, int n);

/* x (n) = V * f(S) * U^T * b for a decomposition s, u, v of a from
 * amcik_svd(); a itself is needed by SDLS only (its per-block column norms)
 * and may be NULL for the other methods. */
int amcik_lsq_apply(int m, int n, const double *a, int lda, const double *s,
                    const double *u, int ldu, const double *v, int ldv, const double *b,
                    double *x, const amcik_lsq_params *p, double *work);

/* Decomposes a and applies: x = argmin-style solve of a x = b per p. */
int amcik_lsq_solve(int m, int n, const double *a, int lda, const double *b, double *x,
                    const amcik_lsq_params *p, double *work);

#endif
