/*
 * transfer.c - a pose given from one skeleton to another (transfer.h): the
 * channel copy by kind, and the world-rotation transfer with the rest-pose
 * alignment of each bone, the usual way to play a clip on a rig of other
 * axis frames and rest pose (the "pose space" copy of Monzani et al.,
 * "Using an intermediate skeleton and inverse kinematics for motion
 * retargeting", Eurographics 2000, without their intermediate skeleton:
 * the alignment rotations A_t play its part).
 */
#include "amcik/transfer.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

void amcik_transfer_release(amcik_transfer *t)
{
    if (!t)
        return;
    free(t->of);
    free(t->by_kind);
    free(t->from);
    free(t->mult);
    free(t->align);
    free(t->G);
    amcik_pose_release(&t->pose);
    memset(t, 0, sizeof *t);
}

/* R: the shortest rotation taking unit a to unit b (Rodrigues); for
 * opposite vectors a half turn about an axis normal to a. */
static void rotation_between(const double a[3], const double b[3], double R[9])
{
    double k[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double s = sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
    double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    if (s < 1e-12) {
        if (c > 0) {
            memcpy(R, I3, sizeof I3);
            return;
        }
        /* Normal to a: crossed with the axis a is least along. */
        int m = fabs(a[0]) <= fabs(a[1]) && fabs(a[0]) <= fabs(a[2]) ? 0 : fabs(a[1]) <= fabs(a[2]) ? 1 : 2;
        double e[3] = {0, 0, 0};
        e[m] = 1;
        k[0] = a[1] * e[2] - a[2] * e[1];
        k[1] = a[2] * e[0] - a[0] * e[2];
        k[2] = a[0] * e[1] - a[1] * e[0];
        s = sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
        for (int i = 0; i < 3; i++)
            k[i] /= s;
        /* R = 2 k k^T - I */
        for (int r = 0; r < 3; r++)
            for (int q = 0; q < 3; q++)
                R[3 * r + q] = 2 * k[r] * k[q] - (r == q);
        return;
    }
    for (int i = 0; i < 3; i++)
        k[i] /= s;
    double v = 1 - c;
    double K[9] = {0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0};
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++)
            R[3 * r + q] = (r == q) + s * K[3 * r + q] + v * (k[r] * k[q] - (r == q));
}

static int has_length(const amcik_bone *b)
{
    return b->length > 0 && (b->unit_dir[0] != 0 || b->unit_dir[1] != 0 || b->unit_dir[2] != 0);
}

int amcik_transfer_init(amcik_transfer *t, const amcik_skeleton *src, int src_angle_rad,
                        const amcik_skeleton *dst, int dst_angle_rad, const int *map,
                        double root_scale, int rotations, amcik_error *err)
{
    memset(t, 0, sizeof *t);
    t->src = src;
    t->dst = dst;
    size_t nb = (size_t)dst->n_bones, nc = (size_t)(dst->n_channels > 0 ? dst->n_channels : 1);
    t->of = malloc(nb * sizeof *t->of);
    t->by_kind = malloc(nb);
    t->from = malloc(nc * sizeof *t->from);
    t->mult = malloc(nc * sizeof *t->mult);
    t->align = malloc(nb * 9 * sizeof *t->align);
    t->G = malloc(nb * 9 * sizeof *t->G);
    if (!t->of || !t->by_kind || !t->from || !t->mult || !t->align || !t->G) {
        amcik_transfer_release(t);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (size_t d = 0; d < nb; d++)
        t->of[d] = -1;
    for (int b = 0; b < src->n_bones; b++) {
        int d = map[b];
        if (d < 0)
            continue;
        if (d >= dst->n_bones || t->of[d] >= 0) {
            amcik_transfer_release(t);
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "two source bones go to one target bone");
        }
        t->of[d] = b;
    }
    t->src_angle = src_angle_rad ? 1.0 : AMCIK_PI / 180.0;
    t->dst_angle = dst_angle_rad ? 1.0 : AMCIK_PI / 180.0;
    double angle = src_angle_rad == dst_angle_rad ? 1.0
                   : src_angle_rad                ? 180.0 / AMCIK_PI
                                                  : AMCIK_PI / 180.0;
    for (int c = 0; c < dst->n_channels; c++)
        t->from[c] = -1;
    for (int d = 0; d < dst->n_bones; d++) {
        const amcik_bone *db = &dst->bones[d];
        int b = t->of[d];
        memcpy(t->align + 9 * d, I3, sizeof I3);
        t->by_kind[d] = 1;
        if (b < 0)
            continue;
        const amcik_bone *sb = &src->bones[b];
        t->by_kind[d] = !rotations && memcmp(sb->C, db->C, sizeof sb->C) == 0;
        if (!t->by_kind[d]) {
            t->any_rotation = 1;
            if (has_length(sb) && has_length(db))
                rotation_between(db->unit_dir, sb->unit_dir, t->align + 9 * d);
        }
        for (int k = 0; k < db->n_dof; k++) {
            int c = db->chan_offset + k, kind = db->dof[k];
            int rot = kind >= AMCIK_CH_RX && kind <= AMCIK_CH_RZ;
            if (rot && !t->by_kind[d])
                continue;   /* computed per frame */
            for (int j = 0; j < sb->n_dof; j++)
                if (sb->dof[j] == kind)
                    t->from[c] = sb->chan_offset + j;
            t->mult[c] = rot                               ? angle
                         : b == 0 && kind <= AMCIK_CH_TZ ? root_scale
                                                           : 1.0;
        }
    }
    if (t->any_rotation && amcik_pose_init(&t->pose, src, err) != AMCIK_OK) {
        amcik_transfer_release(t);
        return AMCIK_E_NOMEM;
    }
    return AMCIK_OK;
}

void amcik_transfer_frame(amcik_transfer *t, const double *src_chan, const double *prev,
                          double *dst_chan)
{
    static const double zero[AMCIK_MAX_DOF];
    const amcik_skeleton *dst = t->dst;
    for (int c = 0; c < dst->n_channels; c++)
        dst_chan[c] = t->from[c] >= 0 ? src_chan[t->from[c]] * t->mult[c] : 0.0;
    if (!t->any_rotation)
        return;
    amcik_fk(t->src, src_chan, t->src_angle, &t->pose);
    for (int i = 0; i < dst->n_bones; i++) {
        int d = dst->topo[i];
        const amcik_bone *db = &dst->bones[d];
        const double *Gp = db->parent >= 0 ? t->G + 9 * db->parent : I3;
        double *Gd = t->G + 9 * d, M[9], T[9];
        int b = t->of[d];
        if (b >= 0 && !t->by_kind[d]) {
            /* M_t = C^-1 * G'_p^T * G_s * A_t * C */
            double W[9], Gpt[9];
            amcik_mat3_mul(t->pose.G + 9 * b, t->align + 9 * d, W);
            amcik_mat3_transpose(Gp, Gpt);
            amcik_mat3_mul(Gpt, W, T);
            amcik_mat3_mul(db->Cinv, T, M);
            amcik_mat3_mul(M, db->C, M);
            amcik_fk_channel_angles(db, M, t->dst_angle, prev ? prev + db->chan_offset : zero,
                                    dst_chan + db->chan_offset);
        }
        /* G'_t from the channels as set: what the children build on. */
        amcik_fk_channel_rotation(db, dst_chan, t->dst_angle, M);
        amcik_mat3_mul(db->C, M, T);
        amcik_mat3_mul(T, db->Cinv, T);
        amcik_mat3_mul(Gp, T, Gd);
    }
}
