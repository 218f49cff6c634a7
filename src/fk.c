/*
 * fk.c - forward kinematics of one frame (fk.h), as conventions.md fixes it:
 *
 *     G_root = C_root * M_root * C_root^-1,   end_root = translation + position
 *     G_b    = G_p * C_b * M_b * C_b^-1
 *     end_b  = end_p + G_b * (length_b * unit(direction_b))
 *
 * evaluated in the local-frame form F_b = G_b * C_b = F_p * (C_p^-1 * C_b) * M_b
 * with end_b = end_p + F_b * (C_b^-1 * unit(direction_b) * length_b).  Both
 * constant factors come from skeleton.c, so a bone costs one 3x3 product, one
 * elementary column rotation per channel (M = R_last * ... * R_first is
 * applied to the right of F_p * C_p^-1 * C_b, last-listed channel first), one
 * product for G and one matrix-vector product.  The root acts as a child of a
 * frame with F = I and C = I.
 */
#include "amcik/fk.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int amcik_pose_init(amcik_pose *pose, const amcik_skeleton *sk, amcik_error *err)
{
    size_t n = (size_t)sk->n_bones;
    memset(pose, 0, sizeof *pose);
    double *block = malloc(n * 24 * sizeof *block);
    if (!block)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    pose->n_bones = sk->n_bones;
    pose->F = block;
    pose->G = block + 9 * n;
    pose->start = block + 18 * n;
    pose->end = block + 21 * n;
    return AMCIK_OK;
}

void amcik_pose_release(amcik_pose *pose)
{
    if (!pose)
        return;
    free(pose->F);
    memset(pose, 0, sizeof *pose);
}

/* A = A * R_last * ... * R_first for the bone's rotation channels.  When
 * axes is given, axes[k] gets the world axis of rotation channel k: column
 * `axis` of A just after R_k is applied (a rotation leaves its own axis
 * column unchanged), i.e. the axis rotated by every channel applied after it
 * (conventions.md, "Jacobian of a rotational channel"), and the other
 * channels' axes[k] are zeroed. */
static inline void apply_channels(const amcik_bone *b, const double *v, double scale, double A[9],
                                  double (*axes)[3])
{
    for (int k = b->n_dof - 1; k >= 0; k--) {
        int ch = b->dof[k];
        if (ch < AMCIK_CH_RX || ch > AMCIK_CH_RZ) {
            if (axes)
                axes[k][0] = axes[k][1] = axes[k][2] = 0.0;
            continue;
        }
        int ax = ch - AMCIK_CH_RX;
        double sn, cs;
        amcik_sincos(v[k] * scale, &sn, &cs);
        /* one inlined copy per axis, its columns known at compile time */
        switch (ax) {
        case 0:
            amcik_mat3_rotate_cols(A, 0, cs, sn);
            break;
        case 1:
            amcik_mat3_rotate_cols(A, 1, cs, sn);
            break;
        default:
            amcik_mat3_rotate_cols(A, 2, cs, sn);
            break;
        }
        if (axes) {
            axes[k][0] = A[ax];
            axes[k][1] = A[3 + ax];
            axes[k][2] = A[6 + ax];
        }
    }
}

void amcik_fk_bone_rotation(const amcik_bone *bone, const double *v, double angle_scale,
                            double M[9])
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(M, I, sizeof I);
    apply_channels(bone, v, angle_scale, M, NULL);
}

void amcik_fk_channel_rotation(const amcik_bone *bone, const double *chan, double angle_scale,
                               double M[9])
{
    amcik_fk_bone_rotation(bone, chan + bone->chan_offset, angle_scale, M);
}

/* a shifted by whole turns to lie within half a turn of near. */
static double nearest_turn(double a, double near)
{
    return a + 2 * AMCIK_PI * round((near - a) / (2 * AMCIK_PI));
}

/* The angle t maximising trace(X * R_axis(t)): with R = P + cos t (I - P) +
 * sin t K (P the axis' projector, K its cross-product matrix) the trace is
 * c0 + cos t * trace(X (I - P)) + sin t * trace(X K). */
static double best_angle(const double X[9], int axis)
{
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    return atan2(X[3 * i + j] - X[3 * j + i], X[3 * i + i] + X[3 * j + j]);
}

void amcik_fk_channel_angles(const amcik_bone *bone, const double M[9], double angle_scale,
                             const double *prev, double *v)
{
    int axes[3], idx[3], n = 0;
    for (int k = 0; k < bone->n_dof && n < 3; k++)
        if (bone->dof[k] >= AMCIK_CH_RX && bone->dof[k] <= AMCIK_CH_RZ) {
            axes[n] = bone->dof[k] - AMCIK_CH_RX;
            idx[n++] = k;
        }
    double p[3] = {0, 0, 0}, a[3] = {0, 0, 0};
    for (int r = 0; r < n; r++)
        p[axes[r]] = prev[idx[r]] * angle_scale;
    if (n == 3) {
        amcik_rot_decompose(M, axes, p, a);
    } else if (n == 1) {
        double Mt[9];
        amcik_mat3_transpose(M, Mt);
        a[axes[0]] = nearest_turn(best_angle(Mt, axes[0]), p[axes[0]]);
    } else if (n == 2) {
        /* M ~ R_b(beta) * R_a(alpha), a applied first.  Start from the Euler
         * angles with the missing axis c between them (M = R_b R_c R_a),
         * then maximise trace(M^T R_b R_a) over alpha and beta in turn:
         * each step is exact, the trace never falls, and with the small
         * residuals of real motions it settles in a few steps. */
        int ax = axes[0], bx = axes[1], cx = 3 - ax - bx;
        int order[3] = {ax, cx, bx};
        amcik_rot_decompose(M, order, p, a);
        double alpha = a[ax], beta = a[bx], Mt[9];
        amcik_mat3_transpose(M, Mt);
        for (int it = 0; it < 100; it++) {
            double Rb[9], Ra[9], X[9];
            amcik_rot_axis(bx, beta, Rb);
            amcik_mat3_mul(Mt, Rb, X);
            double na = nearest_turn(best_angle(X, ax), alpha);
            amcik_rot_axis(ax, na, Ra);
            amcik_mat3_mul(Ra, Mt, X);
            double nb = nearest_turn(best_angle(X, bx), beta);
            int done = fabs(na - alpha) <= 1e-15 * (1 + fabs(alpha)) &&
                       fabs(nb - beta) <= 1e-15 * (1 + fabs(beta));
            alpha = na;
            beta = nb;
            if (done)
                break;
        }
        a[ax] = nearest_turn(alpha, p[ax]);
        a[bx] = nearest_turn(beta, p[bx]);
    }
    for (int r = 0; r < n; r++)
        v[idx[r]] = a[axes[r]] / angle_scale;
}

/* G = F * C^-1 of a posed bone. */
static inline void bone_global(const amcik_bone *b, const double F[9], double G[9])
{
    if (b->c_identity)
        memcpy(G, F, 9 * sizeof *G);
    else
        amcik_mat3_mul(F, b->Cinv, G);
}

/* Translation and length channels: rare, so kept off the common path. */
static void bone_offset(const amcik_bone *b, const double *v, double off[3], int is_root)
{
    double t[3] = {0, 0, 0}, l = 0;
    int any = 0;
    for (int k = 0; k < b->n_dof; k++) {
        int ch = b->dof[k];
        if (ch <= AMCIK_CH_TZ && !(b->start_translation && !is_root)) {
            t[ch] = v[k];
            any = 1;
        } else if (ch == AMCIK_CH_L) {
            l = v[k];
            any = 1;
        }
    }
    if (is_root) {
        memcpy(off, t, sizeof t);
        return;
    }
    memcpy(off, b->local, 3 * sizeof *off);
    if (!any)
        return;
    /* The bone vector in its own frame, stretched to length + l. */
    double u[3];
    amcik_mat3_vec(b->Cinv, b->unit_dir, u);
    for (int k = 0; k < 3; k++)
        off[k] += u[k] * l + t[k];
}

/* start = end_parent + G_parent * (offset + t) = end_parent + F_parent *
 * C_parent^-1 * (offset + t), t the bone's tx ty tz when they are start
 * translations (BVH position channels).  Their Jacobian axes are the
 * parent's rest-pose world axes, G_parent * e. */
static void start_offset(const amcik_skeleton *sk, const amcik_bone *b, const double *v,
                         const double *Fp, double *start, const double *pe, double (*axes)[3])
{
    double o[3] = {b->offset_local[0], b->offset_local[1], b->offset_local[2]};
    const double *Cpinv = sk->bones[b->parent].Cinv;
    if (b->start_translation)
        for (int k = 0; k < b->n_dof; k++) {
            int ch = b->dof[k];
            if (ch > AMCIK_CH_TZ)
                continue;
            for (int c = 0; c < 3; c++)
                o[c] += Cpinv[3 * c + ch] * v[k];
            if (axes) {
                double e[3] = {Cpinv[ch], Cpinv[3 + ch], Cpinv[6 + ch]};
                amcik_mat3_vec(Fp, e, axes[k]);
            }
        }
    double w[3];
    amcik_mat3_vec(Fp, o, w);
    for (int c = 0; c < 3; c++)
        start[c] = pe[c] + w[c];
}

static inline void pose_bone(const amcik_skeleton *sk, int i, const double *chan, double scale,
                             amcik_pose *pose, double (*axes)[3], int with_g)
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const amcik_bone *b = &sk->bones[i];
    const double *v = chan + b->chan_offset;
    double *F = pose->F + 9 * i;
    const double *Fp = b->parent >= 0 ? pose->F + 9 * b->parent : I;
    if (b->cpc_identity)
        memcpy(F, Fp, 9 * sizeof *F);
    else
        amcik_mat3_mul(Fp, b->Cpinv_C, F);
    apply_channels(b, v, scale, F, axes);
    if (pose->G && with_g)
        bone_global(b, F, pose->G + 9 * i);
    double *start = pose->start + 3 * i, *end = pose->end + 3 * i;
    if (b->parent < 0) {
        double t[3];
        bone_offset(b, v, t, 1);
        for (int c = 0; c < 3; c++)
            start[c] = end[c] = sk->root_position[c] + t[c];
        if (axes)
            for (int k = 0; k < b->n_dof; k++)
                if (b->dof[k] <= AMCIK_CH_TZ)
                    axes[k][b->dof[k]] = 1.0;
        return;
    }
    const double *pe = pose->end + 3 * b->parent;
    double off[3], w[3];
    if (b->has_offset_channels)
        bone_offset(b, v, off, 0);
    else
        memcpy(off, b->local, sizeof off);
    amcik_mat3_vec(F, off, w);
    if (b->has_start) {
        start_offset(sk, b, v, Fp, start, pe, axes);
        for (int c = 0; c < 3; c++)
            end[c] = start[c] + w[c];
        return;
    }
    for (int c = 0; c < 3; c++) {
        start[c] = pe[c];
        end[c] = pe[c] + w[c];
    }
}

void amcik_fk_bone(const amcik_skeleton *sk, int b, const double *chan, double angle_scale,
                   amcik_pose *pose, double (*axes)[3])
{
    pose_bone(sk, b, chan, angle_scale, pose, axes, 1);
}

void amcik_fk_bone_local(const amcik_skeleton *sk, int b, const double *chan, double angle_scale,
                         amcik_pose *pose, double (*axes)[3])
{
    pose_bone(sk, b, chan, angle_scale, pose, axes, 0);
}

void amcik_fk_bone_global(const amcik_skeleton *sk, int b, amcik_pose *pose)
{
    if (pose->G)
        bone_global(&sk->bones[b], pose->F + 9 * b, pose->G + 9 * b);
}

void amcik_fk(const amcik_skeleton *sk, const double *chan, double angle_scale, amcik_pose *pose)
{
    for (int k = 0; k < sk->n_bones; k++)
        pose_bone(sk, sk->topo[k], chan, angle_scale, pose, NULL, 1);
}
