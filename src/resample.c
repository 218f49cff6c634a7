/*
 * resample.c - a clip at another frame rate (resample.h): source instants
 * copied, the frames between by Catmull-Rom on translations and its
 * cumulative quaternion form on rotations (Kim, Kim and Shin 1995).
 *
 * Everything the per-frame loop needs is computed before it: the unit
 * quaternion of every bone's rotation in every source frame and the steps
 * w_j between neighbours, so an interpolated bone costs three quaternion
 * exponentials and products, one matrix and one Euler decomposition.
 */
#include "amcik/resample.h"
#include "amcik/clipedit.h"
#include "amcik/fk.h"
#include "amcik/frames.h"
#include "amcik/num.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Where output frame k falls in the source: frame i plus the fraction u. */
typedef struct timing {
    int exact;                   /* integer arithmetic on rate * den */
    unsigned long long num, den; /* from_rate * d and to_rate * d */
    double ratio;                /* from_rate / to_rate, for the other rates */
} timing;

/* n, when x * d is within a billionth of the integer n (n <= 1e9), else 0. */
static unsigned long long whole(double x, double d)
{
    double y = x * d, r = round(y);
    return r >= 1 && r <= 1e9 && fabs(y - r) <= 1e-9 * r ? (unsigned long long)r : 0;
}

static void timing_init(timing *t, double from, double to)
{
    memset(t, 0, sizeof *t);
    t->ratio = from / to;
    for (double d = 1; d <= 1000; d *= 10) {
        unsigned long long a = whole(from, d), b = whole(to, d);
        if (a && b) {
            t->exact = 1;
            t->num = a;
            t->den = b;
            return;
        }
    }
}

/* floor(k * num / den) without overflow (num, den <= 1e9), and the rest. */
static unsigned long long mul_div(unsigned long long k, unsigned long long num,
                                  unsigned long long den, unsigned long long *rest)
{
    unsigned long long q = k / den, r = k % den;
    *rest = (r * num) % den;
    return q * num + (r * num) / den;
}

static void locate(const timing *t, long k, long *i, double *u)
{
    if (t->exact) {
        unsigned long long rest;
        *i = (long)mul_div((unsigned long long)k, t->num, t->den, &rest);
        *u = (double)rest / (double)t->den;
        return;
    }
    double s = (double)k * t->ratio, f = floor(s + 1e-9);
    *i = (long)f;
    *u = s - f < 1e-9 ? 0.0 : s - f;
}

/* The number of output frames covering n source frames. */
static long output_frames(const timing *t, long n)
{
    if (n <= 0)
        return 0;
    if (t->exact) {
        unsigned long long rest;
        unsigned long long k = mul_div((unsigned long long)(n - 1), t->den, t->num, &rest);
        return k >= (unsigned long long)AMCIK_FRAME_MAX ? AMCIK_FRAME_MAX + 1L : (long)k + 1;
    }
    double k = floor((double)(n - 1) / t->ratio + 1e-9);
    return k >= (double)AMCIK_FRAME_MAX ? AMCIK_FRAME_MAX + 1L : (long)k + 1;
}

/* The tangent at the node between the steps d (a neighbour's) and c (the
 * interval's own), (d + c) / 2, limited in length to 3 min(|d|, |c|) after
 * Fritsch and Carlson ("Monotone piecewise cubic interpolation", SIAM J.
 * Numer. Anal. 17, 1980): a step far larger than its neighbour (a capture
 * glitch, CMU's thumbs turning half a turn from one frame to the next)
 * would otherwise swing the curve past both ends of the quiet interval.
 * Both intervals at a node see the same limited tangent, so the curve stays
 * C1; smooth data, whose neighbouring steps are alike, is never limited.
 * d is replaced by the step 2 m - c that gives the limited tangent m. */
static void limit_step(double *d, const double *c, int dim)
{
    double m[3], mm = 0, dd = 0, cc = 0;
    for (int k = 0; k < dim; k++) {
        m[k] = 0.5 * (d[k] + c[k]);
        mm += m[k] * m[k];
        dd += d[k] * d[k];
        cc += c[k] * c[k];
    }
    double lim = 3.0 * sqrt(fmin(dd, cc));
    if (mm <= lim * lim)
        return;
    double f = lim / sqrt(mm);
    for (int k = 0; k < dim; k++)
        d[k] = 2.0 * m[k] * f - c[k];
}

/* The source's rotations as quaternions, and the steps between them,
 * computed for the frames the interpolated intervals need, once each. */
typedef struct spline {
    const amcik_skeleton *sk;
    const amcik_motion *src;
    double scale;
    double *q;             /* n_frames * n_bones * 4 */
    double *w;             /* (n_frames - 1) * n_bones * 3: w_j = log(q_j^-1 q_{j+1}) */
    unsigned char *have;   /* n_frames: 1 with q, 2 with q and w_{j-1} as well */
} spline;

static void need_quats(spline *sp, long f);

/* q of frame f, and w_{f-1} when f > 0. */
static void need_frame(spline *sp, long f)
{
    const size_t nb = (size_t)sp->sk->n_bones;
    need_quats(sp, f);
    if (f == 0 || sp->have[f] == 2)
        return;
    need_quats(sp, f - 1);
    for (size_t b = 0; b < nb; b++)
        amcik_quat_delta(sp->q + ((size_t)(f - 1) * nb + b) * 4, sp->q + ((size_t)f * nb + b) * 4,
                         sp->w + ((size_t)(f - 1) * nb + b) * 3);
    sp->have[f] = 2;
}

static int is_rot(int ch)
{
    return ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ;
}


static void need_quats(spline *sp, long f)
{
    if (sp->have[f])
        return;
    const size_t nb = (size_t)sp->sk->n_bones;
    for (size_t b = 0; b < nb; b++) {
        double M[9];
        double *qb = sp->q + ((size_t)f * nb + b) * 4;
        if (!amcik_bone_n_rotations(&sp->sk->bones[b])) {
            qb[0] = 1;
            qb[1] = qb[2] = qb[3] = 0;
            continue;
        }
        amcik_fk_channel_rotation(&sp->sk->bones[b], amcik_motion_frame(sp->src, f), sp->scale, M);
        amcik_quat_from_mat3(M, qb);
    }
    sp->have[f] = 1;
}

int amcik_resample(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                   double from_rate, double to_rate, int precision, amcik_resample_report *rep,
                   amcik_error *err)
{
    amcik_motion_init(dst);
    amcik_resample_report r = {0, 0, 0.0, -1, 0};
    if (!(from_rate > 0 && from_rate <= AMCIK_RATE_MAX) || !(to_rate > 0 && to_rate <= AMCIK_RATE_MAX))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "frame rates must be greater than 0 and at most %g", AMCIK_RATE_MAX);
    if (precision < 1 || precision > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", precision);
    timing tm;
    timing_init(&tm, from_rate, to_rate);
    const long n = src->n_frames;
    long n_out = output_frames(&tm, n);
    long first = n ? src->frame_number[0] : 1;
    if (n_out > AMCIK_FRAME_MAX || first > AMCIK_FRAME_MAX - (n_out - 1))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "resampling %ld frames from %g to %g frames per second makes more "
                          "frames than an AMC file can number",
                          n, from_rate, to_rate);
    const size_t nb = (size_t)sk->n_bones;
    amcik_frame_source *fsrc = malloc((size_t)(n_out ? n_out : 1) * sizeof *fsrc);
    long *numbers = malloc((size_t)(n_out ? n_out : 1) * sizeof *numbers);
    double *q = malloc((size_t)(n ? n : 1) * nb * 4 * sizeof *q);
    double *w = malloc((size_t)(n > 1 ? n - 1 : 1) * nb * 3 * sizeof *w);
    unsigned char *have = calloc((size_t)(n ? n : 1), 1);
    if (!fsrc || !numbers || !q || !w || !have) {
        free(fsrc);
        free(numbers);
        free(q);
        free(w);
        free(have);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (long k = 0; k < n_out; k++) {
        long i;
        double u;
        locate(&tm, k, &i, &u);
        fsrc[k].motion = u == 0.0 ? src : NULL;
        fsrc[k].frame = i;
        numbers[k] = first + k;
        r.n_copied += u == 0.0;
    }
    int rc = amcik_motion_assemble(dst, sk, src, to_rate, fsrc, numbers, n_out, err);
    free(fsrc);
    free(numbers);
    if (rc) {
        free(q);
        free(w);
        free(have);
        return rc;
    }

    const double scale = amcik_motion_angle_scale(src);
    spline sp = {sk, src, scale, q, w, have};
    for (int b = 0; b < sk->n_bones; b++)
        if (amcik_bone_n_rotations(&sk->bones[b]) > 0 && amcik_bone_n_rotations(&sk->bones[b]) < 3 && r.residual_bone < 0)
            r.residual_bone = b;

    for (long k = 0; k < n_out; k++) {
        long i;
        double u;
        locate(&tm, k, &i, &u);
        if (u == 0.0)
            continue;
        /* Catmull-Rom in cumulative form: p(u) = p_i - B0 d_{i-1} + B~2 d_i + B3 d_{i+1},
         * with the neighbouring steps d_{i-1}, d_{i+1} replaced by those that give the
         * limited node tangents (limit_step). */
        double u2 = u * u, u3 = u2 * u;
        double c0 = 0.5 * (u - 2 * u2 + u3), c1 = 0.5 * (u + 3 * u2 - 2 * u3), c2 = 0.5 * (u3 - u2);
        long jp = i > 0 ? i - 1 : i, jn = i + 1 < n - 1 ? i + 1 : i;
        const double *p0 = amcik_motion_frame(src, jp), *p1 = amcik_motion_frame(src, i);
        const double *p2 = amcik_motion_frame(src, i + 1);
        const double *p3 = amcik_motion_frame(src, jn + 1 < n ? jn + 1 : i + 1);
        const double *prev = amcik_motion_frame(dst, k - 1);
        for (long f = jp; f <= jn + 1 && f < n; f++)
            need_frame(&sp, f);
        for (int b = 0; b < sk->n_bones; b++) {
            const amcik_bone *bone = &sk->bones[b];
            if (bone->n_dof == 0)
                continue;
            double v[AMCIK_MAX_DOF];
            const int o = bone->chan_offset;
            for (int d = 0; d < bone->n_dof; d++) {
                if (is_rot(bone->dof[d]))
                    continue;
                double dp = p1[o + d] - p0[o + d], dc = p2[o + d] - p1[o + d], dn = p3[o + d] - p2[o + d];
                if (i == 0)
                    dp = dc;
                if (i + 1 >= n - 1)
                    dn = dc;
                limit_step(&dp, &dc, 1);
                limit_step(&dn, &dc, 1);
                v[d] = amcik_round_g(p1[o + d] + c0 * dp + c1 * dc + c2 * dn, precision);
            }
            int nr = amcik_bone_n_rotations(bone);
            if (nr > 0) {
                double wp[3], wc[3], wn[3];
                memcpy(wp, w + ((size_t)jp * nb + (size_t)b) * 3, sizeof wp);
                memcpy(wc, w + ((size_t)i * nb + (size_t)b) * 3, sizeof wc);
                memcpy(wn, w + ((size_t)jn * nb + (size_t)b) * 3, sizeof wn);
                limit_step(wp, wc, 3);
                limit_step(wn, wc, 3);
                double e[3], qe[4], qq[4], M[9], got[9];
                memcpy(qq, q + ((size_t)i * nb + (size_t)b) * 4, sizeof qq);
                const double *steps[3] = {wp, wc, wn};
                const double coef[3] = {c0, c1, c2};
                for (int st = 0; st < 3; st++) {
                    for (int c = 0; c < 3; c++)
                        e[c] = steps[st][c] * coef[st];
                    amcik_quat_exp(e, qe);
                    amcik_quat_mul(qq, qe, qq);
                }
                amcik_quat_to_mat3(qq, M);
                amcik_fk_channel_angles(bone, M, scale, prev + o, v);
                for (int d = 0; d < bone->n_dof; d++)
                    if (is_rot(bone->dof[d]))
                        v[d] = amcik_round_g(v[d], precision);
                if (nr < 3) {
                    amcik_fk_bone_rotation(bone, v, scale, got);
                    double res = amcik_mat3_angle(M, got) * 180.0 / AMCIK_PI;
                    if (res > r.max_residual_deg) {
                        r.max_residual_deg = res;
                        r.residual_bone = b;
                        r.residual_frame = dst->frame_number[k];
                    }
                }
            }
            amcik_motion_set_bone_written(dst, sk, k, b, v, precision);
        }
    }
    free(q);
    free(w);
    free(have);
    r.n_frames = n_out;
    if (rep)
        *rep = r;
    return AMCIK_OK;
}
