/*
 * concat.c - two clips joined, the second moved rigidly on the floor to
 * start where the first ends, with an optional cross-fade (concat.h).
 *
 * The move of B is one rotation R about the vertical through B's first
 * floor position and one floor translation: root position x -> R (x - c_B)
 * + c_A, root rotation G -> R G, so in the root's channel terms M -> K M
 * with K = C_root^-1 R C_root.  Nothing below the root changes.
 */
#include "amcik/concat.h"
#include "amcik/clipedit.h"
#include "amcik/fk.h"
#include "amcik/frames.h"
#include "amcik/num.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int is_rot(int ch)
{
    return ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ;
}


/* The angle in (-pi, pi]. */
static double wrap(double a)
{
    a = fmod(a, 2 * AMCIK_PI);
    if (a > AMCIK_PI)
        a -= 2 * AMCIK_PI;
    else if (a <= -AMCIK_PI)
        a += 2 * AMCIK_PI;
    return a;
}

/* Heading: the twist about the vertical of the root's world rotation
 * C M C^-1, from the values v of the root. */
static double heading(const amcik_bone *root, const double *v, double scale, int up)
{
    double M[9], X[9], q[4];
    amcik_fk_bone_rotation(root, v, scale, M);
    amcik_mat3_mul(root->C, M, X);
    amcik_mat3_mul(X, root->Cinv, M);
    amcik_quat_from_mat3(M, q);
    if (fabs(q[0]) < 1e-12 && fabs(q[1 + up]) < 1e-12)
        return 0;
    return wrap(2 * atan2(q[1 + up], q[0]));
}

/* The root's world position (translation plus :root position) from its values. */
static void root_position(const amcik_skeleton *sk, const double *v, double x[3])
{
    const amcik_bone *r = &sk->bones[0];
    memcpy(x, sk->root_position, 3 * sizeof *x);
    for (int k = 0; k < r->n_dof; k++)
        if (r->dof[k] <= AMCIK_CH_TZ)
            x[r->dof[k]] += v[k];
}

typedef struct move {
    double R[9];        /* the turn about the vertical */
    double K[9];        /* C_root^-1 R C_root */
    double from[3];     /* c_B: B's first floor position */
    double to[3];       /* c_A */
} move;

/* B's root values v moved: translation into t (3, by axis), rotation into M. */
static void moved_root(const amcik_skeleton *sk, const move *mv, const double *v, double scale,
                       double t[3], double M[9])
{
    double x[3], d[3], y[3];
    root_position(sk, v, x);
    for (int c = 0; c < 3; c++)
        d[c] = x[c] - mv->from[c];
    amcik_mat3_vec(mv->R, d, y);
    for (int c = 0; c < 3; c++)
        t[c] = y[c] + mv->to[c] - sk->root_position[c];
    double M0[9];
    amcik_fk_bone_rotation(&sk->bones[0], v, scale, M0);
    amcik_mat3_mul(mv->K, M0, M);
}

/* The values of frame f as a reader of the written file finds them, angles
 * times conv (B's unit in A's). */
static void written_frame(const amcik_motion *m, const amcik_skeleton *sk, long f, int prec,
                          double conv, double *out)
{
    for (int b = 0; b < sk->n_bones; b++) {
        const amcik_bone *bone = &sk->bones[b];
        if (bone->n_dof == 0)
            continue;
        amcik_motion_written_bone(m, sk, f, b, prec, out + bone->chan_offset);
        for (int k = 0; k < bone->n_dof && conv != 1.0; k++)
            if (is_rot(bone->dof[k]))
                out[bone->chan_offset + k] *= conv;
    }
}

/* Tracks the largest projection residual of the written values. */
static void residual(amcik_concat_report *r, const amcik_bone *bone, int b, const double M[9],
                     const double *v, double scale, long number)
{
    int nr = amcik_bone_n_rotations(bone);
    if (nr == 0 || nr == 3)
        return;
    double got[9];
    amcik_fk_bone_rotation(bone, v, scale, got);
    double res = amcik_mat3_angle(M, got) * 180.0 / AMCIK_PI;
    if (r->residual_bone < 0 || res > r->max_residual_deg) {
        r->max_residual_deg = res;
        r->residual_bone = b;
        r->residual_frame = number;
    }
}

int amcik_concat(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *a,
                 const amcik_motion *b, const amcik_concat_options *opt, amcik_concat_report *rep,
                 amcik_error *err)
{
    amcik_motion_init(dst);
    amcik_concat_report r = {0, 0, {0, 0, 0}, 0, -1, 0};
    const long na = a->n_frames, nb = b->n_frames, N = opt->blend;
    const int up = opt->up, prec = opt->precision;
    if (na < 1 || nb < 1)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "cannot join an empty clip");
    if (N < 0 || N > na || N > nb)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "a blend of %ld frames is longer than the clips (%ld and %ld frames)", N,
                          na, nb);
    if (up < 0 || up > 2)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "the vertical axis must be 0, 1 or 2");
    if (prec < 1 || prec > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", prec);
    const amcik_bone *root = &sk->bones[0];
    int has_t[3] = {0, 0, 0};
    for (int k = 0; k < root->n_dof; k++)
        if (root->dof[k] <= AMCIK_CH_TZ)
            has_t[root->dof[k]] = 1;
    if (!has_t[0] || !has_t[1] || !has_t[2] || amcik_bone_n_rotations(root) != 3)
        return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                          "the root needs translation and rotation channels about all three axes "
                          "to move the second clip");
    const long n_out = na + nb - N;
    const long last_a = a->frame_number[na - 1];
    if (last_a > AMCIK_FRAME_MAX - (nb - N))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "the joined clip would number frames past %ld", AMCIK_FRAME_MAX);
    const size_t nc = (size_t)(sk->n_channels ? sk->n_channels : 1);
    amcik_frame_source *fsrc = malloc((size_t)n_out * sizeof *fsrc);
    long *numbers = malloc((size_t)n_out * sizeof *numbers);
    double *va = malloc(nc * sizeof *va), *vb = malloc(nc * sizeof *vb);
    if (!fsrc || !numbers || !va || !vb) {
        free(fsrc);
        free(numbers);
        free(va);
        free(vb);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (long i = 0; i < n_out; i++) {
        int from_a = i < na - N, from_b = i >= na;
        fsrc[i].motion = from_a ? a : from_b ? b : NULL;
        fsrc[i].frame = from_a ? i : from_b ? N + (i - na) : 0;
        numbers[i] = i < na ? a->frame_number[i] : last_a + 1 + (i - na);
    }
    int rc = amcik_motion_assemble(dst, sk, a, 0, fsrc, numbers, n_out, err);
    free(fsrc);
    free(numbers);
    if (rc) {
        free(va);
        free(vb);
        return rc;
    }

    const double sa = amcik_motion_angle_scale(a), sb = amcik_motion_angle_scale(b);
    const double conv = sb / sa;   /* B's angle unit in A's */
    /* The move: B's first frame onto A's frame na - N (its last when N = 0). */
    move mv;
    long anchor = N > 0 ? na - N : na - 1;
    written_frame(a, sk, anchor, prec, 1.0, va);
    written_frame(b, sk, 0, prec, conv, vb);
    double turn = wrap(heading(root, va + root->chan_offset, sa, up) -
                       heading(root, vb + root->chan_offset, sa, up));
    amcik_rot_axis(up, turn, mv.R);
    double X[9];
    amcik_mat3_mul(root->Cinv, mv.R, X);
    amcik_mat3_mul(X, root->C, mv.K);
    root_position(sk, va + root->chan_offset, mv.to);
    root_position(sk, vb + root->chan_offset, mv.from);
    mv.to[up] = mv.from[up] = 0;

    for (long i = na - N; i < n_out; i++) {
        const int blend = i < na;
        const long fb = blend ? i - (na - N) : N + (i - na);
        const double w = blend ? (double)(i - (na - N) + 1) / (double)(N + 1) : 1.0;
        const double wb = w * w * (3 - 2 * w);
        written_frame(b, sk, fb, prec, conv, vb);
        if (blend)
            written_frame(a, sk, i, prec, 1.0, va);
        const double *prev = i > 0 ? amcik_motion_frame(dst, i - 1) : va;
        for (int bi = 0; bi < sk->n_bones; bi++) {
            const amcik_bone *bone = &sk->bones[bi];
            if (bone->n_dof == 0)
                continue;
            const int o = bone->chan_offset;
            double v[AMCIK_MAX_DOF], MB[9], M[9];
            int moved = bi == 0;
            double t[3] = {0, 0, 0};
            if (moved)
                moved_root(sk, &mv, vb + o, sa, t, MB);
            else
                amcik_fk_bone_rotation(bone, vb + o, sa, MB);
            for (int k = 0; k < bone->n_dof; k++)
                v[k] = moved && bone->dof[k] <= AMCIK_CH_TZ ? t[bone->dof[k]] : vb[o + k];
            if (!blend && !moved) {
                int same = 1;
                const double *now = amcik_motion_frame(dst, i) + o;
                for (int k = 0; k < bone->n_dof; k++)
                    same &= v[k] == now[k];
                if (same)
                    continue;
                for (int k = 0; k < bone->n_dof; k++)
                    v[k] = amcik_round_g(v[k], prec);
                amcik_motion_set_bone_written(dst, sk, i, bi, v, prec);
                continue;
            }
            memcpy(M, MB, sizeof M);
            if (blend) {
                double MA[9], qa[4], qb[4], q[4];
                amcik_fk_bone_rotation(bone, va + o, sa, MA);
                amcik_quat_from_mat3(MA, qa);
                amcik_quat_from_mat3(MB, qb);
                amcik_quat_slerp(qa, qb, wb, q);
                amcik_quat_to_mat3(q, M);
                for (int k = 0; k < bone->n_dof; k++)
                    if (!is_rot(bone->dof[k]))
                        v[k] = (1 - wb) * va[o + k] + wb * v[k];
            }
            if (amcik_bone_n_rotations(bone) > 0)
                amcik_fk_channel_angles(bone, M, sa, prev + o, v);
            for (int k = 0; k < bone->n_dof; k++)
                v[k] = amcik_round_g(v[k], prec);
            if (blend)
                residual(&r, bone, bi, M, v, sa, dst->frame_number[i]);
            amcik_motion_set_bone_written(dst, sk, i, bi, v, prec);
        }
    }
    /* The move as written: B's first frame after the blend, its heading and
     * root position in the output against B's. */
    if (nb > N) {
        written_frame(b, sk, N, prec, conv, vb);
        const double *out = amcik_motion_frame(dst, na);
        double x0[3], x1[3];
        root_position(sk, vb + root->chan_offset, x0);
        root_position(sk, out + root->chan_offset, x1);
        for (int c = 0; c < 3; c++)
            r.shift[c] = x1[c] - x0[c];
        r.turn_deg = wrap(heading(root, out + root->chan_offset, sa, up) -
                          heading(root, vb + root->chan_offset, sa, up)) * 180.0 / AMCIK_PI;
    } else {
        r.turn_deg = turn * 180.0 / AMCIK_PI;
    }
    free(va);
    free(vb);
    r.n_frames = n_out;
    if (rep)
        *rep = r;
    return AMCIK_OK;
}
