/*
 * rot.h - 3x3 rotations, row-major, as conventions.md writes them.
 *
 * Rx(a), Ry(a), Rz(a) are the elementary right-handed rotations about the
 * fixed axes.  An order token such as "XYZ" applies them first letter first
 * (about fixed axes): XYZ with angles (a1, a2, a3) is Rz(a3) * Ry(a2) * Rx(a1).
 */
#ifndef AMCIK_ROT_H
#define AMCIK_ROT_H

#define AMCIK_PI 3.14159265358979323846

/* Parses an order token ("XYZ", "zyx", ...): three distinct axes.  Writes
 * axes[i] in 0..2 (x, y, z) and returns 0, or -1 when it is not a valid token. */
int amcik_rot_order(const char *token, int axes[3]);

/* R = rotation about axis (0 x, 1 y, 2 z) by angle (radians). */
void amcik_rot_axis(int axis, double angle, double R[9]);

/* R = R_{axes[2]}(a[axes[2]]) * R_{axes[1]}(a[axes[1]]) * R_{axes[0]}(a[axes[0]]),
 * angles a[] indexed by axis (x, y, z), in radians: the :axis/:orientation
 * convention, where the angles are written x y z whatever the order. */
void amcik_rot_euler(const int axes[3], const double a[3], double R[9]);

/* The inverse of amcik_rot_euler(): angles a[] (indexed by axis, radians)
 * with amcik_rot_euler(axes, a) == R, choosing among the two solutions and
 * their 2 pi shifts the one nearest prev[] (also indexed by axis), so that a
 * sequence of rotations decomposes into continuous angles (no 360 degree
 * flips).  In gimbal lock the first-applied angle stays at prev's and the
 * last one takes the rest. */
void amcik_rot_decompose(const double R[9], const int axes[3], const double prev[3], double a[3]);

/* C = A * B; C may alias A or B.  Inline: FK and IK call it per bone. */
static inline void amcik_mat3_mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            T[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
    for (int k = 0; k < 9; k++)
        C[k] = T[k];
}

/* y = A * x; y may alias x. */
static inline void amcik_mat3_vec(const double A[9], const double x[3], double y[3])
{
    double t0 = A[0] * x[0] + A[1] * x[1] + A[2] * x[2];
    double t1 = A[3] * x[0] + A[4] * x[1] + A[5] * x[2];
    double t2 = A[6] * x[0] + A[7] * x[1] + A[8] * x[2];
    y[0] = t0;
    y[1] = t1;
    y[2] = t2;
}

void amcik_mat3_transpose(const double A[9], double T[9]);
void amcik_mat3_tvec(const double A[9], const double x[3], double y[3]);   /* y = A^T * x */

/* A = A * Raxis(angle) in place, with c = cos(angle), s = sin(angle): the
 * right-multiplication by an elementary rotation touches two columns only. */
static inline void amcik_mat3_rotate_cols(double A[9], int axis, double c, double s)
{
    int i = (axis + 1) % 3, j = (axis + 2) % 3;   /* plane of the rotation */
    for (int r = 0; r < 3; r++) {
        double ai = A[3 * r + i], aj = A[3 * r + j];
        A[3 * r + i] = ai * c + aj * s;
        A[3 * r + j] = aj * c - ai * s;
    }
}

/* sin and cos of x (radians) for the per-frame paths: reduction by pi/2 in
 * three parts (Cody & Waite) and fdlibm's minimax polynomials on
 * [-pi/4, pi/4]; within 2 ulp of libm for |x| < 1e5, where every angle of a
 * motion lies, and libm's own sin and cos beyond. */
void amcik_sincos_slow(double x, double *s, double *c);
static inline void amcik_sincos(double x, double *s, double *c)
{
    if (!(x > -1e5 && x < 1e5)) {
        amcik_sincos_slow(x, s, c);
        return;
    }
    /* k = round(t), halves away from zero, without libm's round() (x86-64's
     * baseline has no instruction for it, so gcc calls it: a twentieth of a
     * pose).  Adding and taking away 1.5 * 2^52 rounds |t| < 2^51 to the
     * nearest integer, halves to even; an exact half (t - k is exact
     * here) is then taken away from zero, as round() takes it. */
    double t = x * 0.63661977236758134308;   /* 2/pi */
    const double big = 6755399441055744.0;   /* 1.5 * 2^52 */
    double k = (t + big) - big;
    if (__builtin_fabs(t - k) == 0.5)
        k = t + __builtin_copysign(0.5, t);
    double r = x - k * 1.57079632673412561417e+00;
    r -= k * 6.07710050630396597660e-11;
    r -= k * 2.02226624879595063154e-21;
    double z = r * r;
    double sn = r + r * z * (-1.66666666666666324348e-01 + z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 + z * (2.75573137070700676789e-06 +
                    z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
    double cs = 1.0 - 0.5 * z + z * z * (4.16666666666666019037e-02 + z * (-1.38888888888741095749e-03 +
                    z * (2.48015872894767294178e-05 + z * (-2.75573143513906633035e-07 +
                    z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
    switch ((long)k & 3) {
    case 0: *s = sn;  *c = cs;  break;
    case 1: *s = cs;  *c = -sn; break;
    case 2: *s = -sn; *c = -cs; break;
    default: *s = -cs; *c = sn; break;
    }
}

/* Rotation vector (axis * angle, radians) of the rotation R. */
void amcik_rot_log(const double R[9], double w[3]);

/* The angle (radians, 0..pi) of the rotation A^T * B: how far apart the
 * rotations A and B are. */
double amcik_mat3_angle(const double A[9], const double B[9]);

/* ---- Unit quaternions ---------------------------------------------------
 * q = (w, x, y, z), Hamilton's product, q and -q the same rotation; the
 * matrix of q is the R with R * v = q v q^-1 (column vectors, as above).
 * A rotation vector w is axis * angle (radians), as amcik_rot_log gives it.
 * They serve interpolation (resample.c, concat.c): rotations are blended on
 * the sphere, never angle by angle, so Euler wraps and orders play no part. */

/* q of the rotation R (Shepperd's method: the largest of the four squares
 * decides, so every R is accurate), with w >= 0. */
void amcik_quat_from_mat3(const double R[9], double q[4]);

/* R of the unit quaternion q. */
void amcik_quat_to_mat3(const double q[4], double R[9]);

/* c = a * b (apply b, then a); c may alias a or b. */
void amcik_quat_mul(const double a[4], const double b[4], double c[4]);

/* The quaternion of the rotation vector w: (cos |w|/2, sin(|w|/2) w/|w|). */
void amcik_quat_exp(const double w[3], double q[4]);

/* The rotation vector of q, of angle at most pi (q is taken as -q when w < 0). */
void amcik_quat_log(const double q[4], double w[3]);

/* The rotation vector from a to b in a's frame: log(a^-1 * b), the shortest
 * way round, so that a * exp(result) == b. */
void amcik_quat_delta(const double a[4], const double b[4], double w[3]);

/* Spherical linear interpolation (Shoemake 1985) from a (t = 0) to b
 * (t = 1) the shortest way round: a * exp(t * log(a^-1 * b)). */
void amcik_quat_slerp(const double a[4], const double b[4], double t, double q[4]);

/* The angle (radians, 0..pi) of the rotation taking a to b. */
double amcik_quat_angle(const double a[4], const double b[4]);

#endif
