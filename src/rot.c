/*
 * rot.c - elementary rotations, Euler order tokens, 3x3 products and unit
 * quaternions (rot.h).
 */
#include "amcik/rot.h"

#include <math.h>
#include <string.h>

int amcik_rot_order(const char *token, int axes[3])
{
    int seen = 0;
    for (int i = 0; i < 3; i++) {
        int c = token[i];
        int ax = (c == 'X' || c == 'x') ? 0 : (c == 'Y' || c == 'y') ? 1
               : (c == 'Z' || c == 'z') ? 2 : -1;
        if (ax < 0 || (seen & (1 << ax)))
            return -1;
        seen |= 1 << ax;
        axes[i] = ax;
    }
    return token[3] == '\0' ? 0 : -1;
}

void amcik_rot_axis(int axis, double angle, double R[9])
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(R, I, sizeof I);
    amcik_mat3_rotate_cols(R, axis, cos(angle), sin(angle));
}

void amcik_rot_euler(const int axes[3], const double a[3], double R[9])
{
    /* R = R3 * R2 * R1 is built from the left: I * R3, then * R2, then * R1. */
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(R, I, sizeof I);
    for (int k = 2; k >= 0; k--) {
        double ang = a[axes[k]];
        amcik_mat3_rotate_cols(R, axes[k], cos(ang), sin(ang));
    }
}

void amcik_mat3_transpose(const double A[9], double T[9])
{
    double t[9] = {A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8]};
    memcpy(T, t, sizeof t);
}

void amcik_mat3_tvec(const double A[9], const double x[3], double y[3])
{
    double t0 = A[0] * x[0] + A[3] * x[1] + A[6] * x[2];
    double t1 = A[1] * x[0] + A[4] * x[1] + A[7] * x[2];
    double t2 = A[2] * x[0] + A[5] * x[1] + A[8] * x[2];
    y[0] = t0;
    y[1] = t1;
    y[2] = t2;
}

void amcik_rot_log(const double R[9], double w[3])
{
    /* Axis from the skew part, angle from atan2 of its norm and the trace:
     * accurate near 0 and, with the symmetric-part branch, near pi. */
    double x = R[7] - R[5], y = R[2] - R[6], z = R[3] - R[1];
    double s = sqrt(x * x + y * y + z * z);          /* 2 sin(theta) */
    double c = R[0] + R[4] + R[8] - 1.0;             /* 2 cos(theta) */
    double theta = atan2(s, c);
    if (s < 1e-300 && c > 0) {
        w[0] = w[1] = w[2] = 0.0;
        return;
    }
    if (theta < 3.0) {
        double k = theta / s;
        w[0] = x * k;
        w[1] = y * k;
        w[2] = z * k;
        return;
    }
    /* Near pi: the axis is the dominant column of (R + I) / 2 = a a^T + ... */
    double d[3] = {R[0], R[4], R[8]};
    int i = d[0] >= d[1] && d[0] >= d[2] ? 0 : (d[1] >= d[2] ? 1 : 2);
    double a[3];
    a[i] = sqrt(fmax(0.0, (d[i] - (c / 2.0)) / (1.0 - c / 2.0)));
    for (int j = 0; j < 3; j++)
        if (j != i)
            a[j] = (R[3 * i + j] + R[3 * j + i]) / (2.0 * (1.0 - c / 2.0) * a[i]);
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double sign = (a[0] * x + a[1] * y + a[2] * z) < 0 ? -1.0 : 1.0;
    for (int j = 0; j < 3; j++)
        w[j] = sign * a[j] / n * theta;
}

void amcik_sincos_slow(double x, double *s, double *c)
{
    *s = sin(x);
    *c = cos(x);
}

/* a, shifted by a multiple of 2 pi to lie within pi of near. */
static double nearest_turn(double a, double near)
{
    return a + 2 * AMCIK_PI * round((near - a) / (2 * AMCIK_PI));
}

/* The last-applied angle C that completes R = R_i(A) * R_j(B) * R_k(C):
 * R_k(C) = R_j(B)^T * R_i(A)^T * R, read off its k-rotation block. */
static double last_angle(const double R[9], int i, int j, int k, double A, double B)
{
    double Ri[9], Rj[9], T[9], M[9];
    amcik_rot_axis(i, A, Ri);
    amcik_rot_axis(j, B, Rj);
    amcik_mat3_mul(Ri, Rj, T);
    double Tt[9];
    amcik_mat3_transpose(T, Tt);
    amcik_mat3_mul(Tt, R, M);
    int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    return atan2(M[3 * k2 + k1], M[3 * k1 + k1]);
}

void amcik_rot_decompose(const double R[9], const int axes[3], const double prev[3], double a[3])
{
    /* R = R_i(A) * R_j(B) * R_k(C) with i the last-applied axis, so that
     * R[i][k] = s sin B, s = +1 for the cyclic orders (XYZ, YZX, ZXY). */
    int i = axes[2], j = axes[1], k = axes[0];
    double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
    double pa = prev[i], pb = prev[j], pc = prev[k];
    double cb = sqrt(R[3 * i + i] * R[3 * i + i] + R[3 * i + j] * R[3 * i + j]);
    double B = atan2(s * R[3 * i + k], cb);
    double best[3] = {0, 0, 0}, best_d = HUGE_VAL;
    for (int alt = 0; alt < 2; alt++) {
        double A, Bx = alt ? AMCIK_PI - B : B;
        if (cb < 1e-12)
            A = pa;   /* gimbal lock: only A +- C is fixed */
        else
            A = atan2(-s * R[3 * j + k], R[3 * k + k]) + (alt ? AMCIK_PI : 0.0);
        A = nearest_turn(A, pa);
        Bx = nearest_turn(Bx, pb);
        double C = nearest_turn(last_angle(R, i, j, k, A, Bx), pc);
        double d = (A - pa) * (A - pa) + (Bx - pb) * (Bx - pb) + (C - pc) * (C - pc);
        if (d < best_d) {
            best_d = d;
            best[0] = A;
            best[1] = Bx;
            best[2] = C;
        }
    }
    a[i] = best[0];
    a[j] = best[1];
    a[k] = best[2];
}

/* ------------------------------------------------------------------------ */
/* Unit quaternions                                                          */

void amcik_quat_from_mat3(const double R[9], double q[4])
{
    double tr = R[0] + R[4] + R[8];
    double w, x, y, z;
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        double s = 2.0 * sqrt(1.0 + tr);   /* 4w */
        w = 0.25 * s;
        x = (R[7] - R[5]) / s;
        y = (R[2] - R[6]) / s;
        z = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        double s = 2.0 * sqrt(1.0 + R[0] - R[4] - R[8]);   /* 4x */
        w = (R[7] - R[5]) / s;
        x = 0.25 * s;
        y = (R[1] + R[3]) / s;
        z = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        double s = 2.0 * sqrt(1.0 + R[4] - R[0] - R[8]);   /* 4y */
        w = (R[2] - R[6]) / s;
        x = (R[1] + R[3]) / s;
        y = 0.25 * s;
        z = (R[5] + R[7]) / s;
    } else {
        double s = 2.0 * sqrt(1.0 + R[8] - R[0] - R[4]);   /* 4z */
        w = (R[3] - R[1]) / s;
        x = (R[2] + R[6]) / s;
        y = (R[5] + R[7]) / s;
        z = 0.25 * s;
    }
    double sign = w < 0 ? -1.0 : 1.0;
    double n = sign / sqrt(w * w + x * x + y * y + z * z);
    q[0] = w * n;
    q[1] = x * n;
    q[2] = y * n;
    q[3] = z * n;
}

void amcik_quat_to_mat3(const double q[4], double R[9])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
    double wx = w * x, wy = w * y, wz = w * z;
    R[0] = 1 - 2 * (yy + zz);
    R[1] = 2 * (xy - wz);
    R[2] = 2 * (xz + wy);
    R[3] = 2 * (xy + wz);
    R[4] = 1 - 2 * (xx + zz);
    R[5] = 2 * (yz - wx);
    R[6] = 2 * (xz - wy);
    R[7] = 2 * (yz + wx);
    R[8] = 1 - 2 * (xx + yy);
}

void amcik_quat_mul(const double a[4], const double b[4], double c[4])
{
    double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    c[0] = w;
    c[1] = x;
    c[2] = y;
    c[3] = z;
}

void amcik_quat_exp(const double w[3], double q[4])
{
    double t = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    /* sin(t/2)/t by its series where the quotient would lose digits. */
    double k = t < 1e-4 ? 0.5 - t * t / 48.0 : sin(0.5 * t) / t;
    q[0] = cos(0.5 * t);
    q[1] = w[0] * k;
    q[2] = w[1] * k;
    q[3] = w[2] * k;
}

void amcik_quat_log(const double q[4], double w[3])
{
    double sign = q[0] < 0 ? -1.0 : 1.0;
    double qw = sign * q[0], x = sign * q[1], y = sign * q[2], z = sign * q[3];
    double s = sqrt(x * x + y * y + z * z);
    /* angle / s = 2 atan2(s, qw) / s, by its series near the identity. */
    double k = s < 1e-8 ? 2.0 / qw : 2.0 * atan2(s, qw) / s;
    w[0] = x * k;
    w[1] = y * k;
    w[2] = z * k;
}

void amcik_quat_delta(const double a[4], const double b[4], double w[3])
{
    double ai[4] = {a[0], -a[1], -a[2], -a[3]}, d[4];
    amcik_quat_mul(ai, b, d);
    amcik_quat_log(d, w);
}

void amcik_quat_slerp(const double a[4], const double b[4], double t, double q[4])
{
    double w[3], e[4];
    amcik_quat_delta(a, b, w);
    for (int i = 0; i < 3; i++)
        w[i] *= t;
    amcik_quat_exp(w, e);
    amcik_quat_mul(a, e, q);
}

double amcik_quat_angle(const double a[4], const double b[4])
{
    double w[3];
    amcik_quat_delta(a, b, w);
    return sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}

double amcik_mat3_angle(const double A[9], const double B[9])
{
    double At[9], D[9], w[3];
    amcik_mat3_transpose(A, At);
    amcik_mat3_mul(At, B, D);
    amcik_rot_log(D, w);
    return sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}
