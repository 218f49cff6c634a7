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

void amcik_mat3_mul(const double A[9], const double B[9], double C[9]);     /* C = A * B */
void amcik_mat3_transpose(const double A[9], double T[9]);
void amcik_mat3_vec(const double A[9], const double x[3], double y[3]);    /* y = A * x */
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

/* Rotation vector (axis * angle, radians) of the rotation R. */
void amcik_rot_log(const double R[9], double w[3]);

#endif
