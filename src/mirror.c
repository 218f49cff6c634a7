/*
 * mirror.c - left and right swapped across the sagittal plane (mirror.h):
 * pairs by name, the plane from the pairs' rest positions, the symmetry
 * checks, and the channel map that mirrors a frame value by value.
 *
 * The map is worked out once per skeleton (amcik_mirror_plan): for mirrored
 * axis frames every output channel is one input channel times +-1, so the
 * per-frame work is a gather; only a bone whose frames do not mirror onto
 * its partner's (an oblique plane) needs T M T^T and an Euler decomposition.
 */
#include "amcik/mirror.h"
#include "amcik/clipedit.h"
#include "amcik/fk.h"
#include "amcik/num.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SYM_TOL 1e-6          /* relative for lengths, limits and offsets; degrees for angles */
#define DEG (180.0 / AMCIK_PI)

void amcik_mirror_init(amcik_mirror *mp)
{
    memset(mp, 0, sizeof *mp);
    mp->length_bone = mp->direction_bone = mp->offset_bone = mp->limit_bone = -1;
}

void amcik_mirror_release(amcik_mirror *mp)
{
    if (!mp)
        return;
    free(mp->partner);
    free(mp->src_chan);
    free(mp->sign);
    free(mp->T);
    free(mp->decompose);
    amcik_mirror_init(mp);
}

/* ------------------------------------------------------------------------ */
/* Pairs by name                                                             */

static int try_pair(const amcik_skeleton *sk, int *partner, int b, const char *cand)
{
    int o = amcik_skeleton_find_bone(sk, cand);
    if (o < 0 || o == b || partner[o] != -1)
        return 0;
    partner[b] = o;
    partner[o] = b;
    return 1;
}

/* The right-hand name for a left-hand one by each naming rule, in turn. */
static int pair_by_name(const amcik_skeleton *sk, int *partner, int b)
{
    static const char *const words[][2] = {{"Left", "Right"}, {"left", "right"}, {"LEFT", "RIGHT"}};
    static const char *const suffixes[][2] = {{"_l", "_r"}, {"_L", "_R"}, {".l", ".r"}, {".L", ".R"}};
    const char *name = sk->bones[b].name;
    size_t len = strlen(name);
    char cand[2 * AMCIK_NAME_MAX];
    if (len > 1 && (name[0] == 'l' || name[0] == 'L')) {
        snprintf(cand, sizeof cand, "%c%s", name[0] == 'l' ? 'r' : 'R', name + 1);
        if (try_pair(sk, partner, b, cand))
            return 1;
    }
    for (size_t w = 0; w < sizeof words / sizeof words[0]; w++) {
        const char *at = strstr(name, words[w][0]);
        if (!at)
            continue;
        snprintf(cand, sizeof cand, "%.*s%s%s", (int)(at - name), name, words[w][1],
                 at + strlen(words[w][0]));
        if (try_pair(sk, partner, b, cand))
            return 1;
    }
    for (size_t s = 0; s < sizeof suffixes / sizeof suffixes[0]; s++)
        if (len > 2 && strcmp(name + len - 2, suffixes[s][0]) == 0) {
            snprintf(cand, sizeof cand, "%.*s%s", (int)(len - 2), name, suffixes[s][1]);
            if (try_pair(sk, partner, b, cand))
                return 1;
        }
    return 0;
}

int amcik_mirror_find_pairs(const amcik_skeleton *sk, int *partner)
{
    for (int b = 0; b < sk->n_bones; b++)
        if (partner[b] == -1)
            pair_by_name(sk, partner, b);
    int n = 0;
    for (int b = 0; b < sk->n_bones; b++) {
        if (partner[b] == -1)
            partner[b] = b;
        n += partner[b] > b;
    }
    return n;
}

/* ------------------------------------------------------------------------ */
/* The plan                                                                  */

static double angle_deg(const double a[3], const double b[3])
{
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return atan2(s, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * DEG;
}

/* For an orthogonal A: how far (degrees) its columns are from signed unit
 * axes, and when within the tolerance the axis j and sign of each column. */
static double perm_of(const double A[9], int col_axis[3], int col_sign[3])
{
    double worst = 0;
    for (int a = 0; a < 3; a++) {
        int j = 0;
        for (int r = 1; r < 3; r++)
            if (fabs(A[3 * r + a]) > fabs(A[3 * j + a]))
                j = r;
        col_axis[a] = j;
        col_sign[a] = A[3 * j + a] < 0 ? -1 : 1;
        worst = fmax(worst, acos(fmin(1.0, fabs(A[3 * j + a]))) * DEG);
    }
    return worst;
}

static const char *dof_list(const amcik_bone *b, char *buf, size_t size)
{
    size_t n = 0;
    buf[0] = '\0';
    for (int k = 0; k < b->n_dof && n + 4 < size; k++)
        n += (size_t)snprintf(buf + n, size - n, "%s%s", k ? " " : "", amcik_channel_name(b->dof[k]));
    if (b->n_dof == 0)
        snprintf(buf, size, "none");
    return buf;
}

/* Whether a limit pair matches the mirrored one; *diff the difference. */
static double limit_gap(double lo, double hi, double elo, double ehi)
{
    double d = 0;
    const double v[2][2] = {{lo, elo}, {hi, ehi}};
    for (int i = 0; i < 2; i++) {
        if (v[i][0] == v[i][1])
            continue;
        if (isinf(v[i][0]) || isinf(v[i][1]))
            return HUGE_VAL;
        d = fmax(d, fabs(v[i][0] - v[i][1]) / fmax(1.0, fmax(fabs(v[i][0]), fabs(v[i][1]))));
    }
    return d;
}

/* The channel map from bone b to its partner p when T (and S, for world
 * translations) are signed permutations. */
static int map_channels(amcik_mirror *mp, const amcik_skeleton *sk, int b, int asymmetric,
                        amcik_error *err)
{
    const amcik_bone *bb = &sk->bones[b];
    int p = mp->partner[b];
    const amcik_bone *pb = &sk->bones[p];
    int tax[3], tsg[3], sax[3], ssg[3];
    perm_of(mp->T + 9 * b, tax, tsg);
    perm_of(mp->S, sax, ssg);
    const int world_t = b == 0 || bb->start_translation;
    char l1[64], l2[64];
    unsigned char used[AMCIK_MAX_DOF] = {0};
    int rot_src[3], rot_dst[3], nr = 0, nr_p = 0;
    if (bb->n_dof != pb->n_dof)
        goto mismatch;
    for (int k = 0; k < bb->n_dof; k++) {
        int ch = bb->dof[k], target, s;
        if (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ) {
            int a = ch - AMCIK_CH_RX;
            target = AMCIK_CH_RX + tax[a];
            s = -tsg[a];
            rot_src[nr++] = target;
        } else if (ch <= AMCIK_CH_TZ) {
            target = AMCIK_CH_TX + (world_t ? sax[ch] : tax[ch]);
            s = world_t ? ssg[ch] : tsg[ch];
        } else {
            target = ch;
            s = 1;
        }
        int kp = 0;
        while (kp < pb->n_dof && pb->dof[kp] != target)
            kp++;
        if (kp == pb->n_dof || used[kp])
            goto mismatch;
        used[kp] = 1;
        int c = pb->chan_offset + kp;
        mp->src_chan[c] = bb->chan_offset + k;
        mp->sign[c] = (signed char)s;
        if (bb->has_limits || pb->has_limits) {
            if (!bb->has_limits || !pb->has_limits)
                return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                  "skeleton is not symmetric: '%s' has limits and '%s' has none",
                                  bb->has_limits ? bb->name : pb->name,
                                  bb->has_limits ? pb->name : bb->name);
            double lo = bb->limits[k][0], hi = bb->limits[k][1];
            double elo = s > 0 ? lo : -hi, ehi = s > 0 ? hi : -lo;
            double gap = limit_gap(pb->limits[kp][0], pb->limits[kp][1], elo, ehi);
            if (gap > SYM_TOL && !asymmetric)
                return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                  "skeleton is not symmetric: the limits of '%s' %s (%g %g) and "
                                  "'%s' %s (%g %g) are not mirror images: mirrored, '%s' %s is "
                                  "(%g %g)",
                                  bb->name, amcik_channel_name(ch), lo, hi, pb->name,
                                  amcik_channel_name(target), pb->limits[kp][0], pb->limits[kp][1],
                                  bb->name, amcik_channel_name(ch), elo, ehi);
            double shown = fmax(fabs(pb->limits[kp][0] - elo), fabs(pb->limits[kp][1] - ehi));
            if (gap > SYM_TOL && shown > mp->limit_diff) {
                mp->limit_diff = shown;
                mp->limit_bone = b < p ? b : p;
            }
        }
    }
    for (int k = 0; k < pb->n_dof; k++)
        if (pb->dof[k] >= AMCIK_CH_RX && pb->dof[k] <= AMCIK_CH_RZ)
            rot_dst[nr_p++] = pb->dof[k];
    if (nr != nr_p || memcmp(rot_src, rot_dst, (size_t)nr * sizeof *rot_src) != 0)
        goto mismatch;
    return AMCIK_OK;
mismatch:
    return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                      "skeleton is not symmetric: the channels of '%s' (dof %s) do not mirror "
                      "onto those of '%s' (dof %s)",
                      bb->name, dof_list(bb, l1, sizeof l1), pb->name, dof_list(pb, l2, sizeof l2));
}

/* Whether bones b and p can be mirrored by decomposition: three rotation
 * channels each, translations only as whole vectors, no limits. */
static int decomposable(const amcik_bone *a, const amcik_bone *b)
{
    int na[AMCIK_CH_L + 1] = {0}, nb[AMCIK_CH_L + 1] = {0};
    for (int k = 0; k < a->n_dof; k++)
        na[a->dof[k]]++;
    for (int k = 0; k < b->n_dof; k++)
        nb[b->dof[k]]++;
    int rot_a = na[AMCIK_CH_RX] + na[AMCIK_CH_RY] + na[AMCIK_CH_RZ];
    int rot_b = nb[AMCIK_CH_RX] + nb[AMCIK_CH_RY] + nb[AMCIK_CH_RZ];
    int t_a = na[AMCIK_CH_TX] + na[AMCIK_CH_TY] + na[AMCIK_CH_TZ];
    int t_b = nb[AMCIK_CH_TX] + nb[AMCIK_CH_TY] + nb[AMCIK_CH_TZ];
    return (rot_a == 0 || rot_a == 3) && rot_a == rot_b && (t_a == 0 || t_a == 3) && t_a == t_b &&
           na[AMCIK_CH_L] == nb[AMCIK_CH_L] && !a->has_limits && !b->has_limits;
}

static int check_pair(amcik_mirror *mp, const amcik_skeleton *sk, int b, int asymmetric,
                      amcik_error *err)
{
    int p = mp->partner[b];
    const amcik_bone *bb = &sk->bones[b], *pb = &sk->bones[p];
    const double *S = mp->S;
    if (b == 0 && p != 0)
        return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                          "the root cannot be paired with '%s': it is its own mirror image", pb->name);
    if (b != 0 && (bb->parent < 0 || pb->parent != mp->partner[bb->parent]))
        return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                          "skeleton is not symmetric: '%s' and '%s' hang from '%s' and '%s', which "
                          "are not mirror images",
                          bb->name, pb->name, sk->bones[bb->parent].name, sk->bones[pb->parent].name);
    double lmax = fmax(bb->length, pb->length);
    double ldiff = lmax > 0 ? fabs(bb->length - pb->length) / lmax : 0;
    if (ldiff > SYM_TOL) {
        if (!asymmetric)
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                              "skeleton is not symmetric: '%s' and '%s' differ in length by %.6g "
                              "(%.6g and %.6g)",
                              bb->name, pb->name, fabs(bb->length - pb->length), bb->length,
                              pb->length);
        if (ldiff > mp->length_diff) {
            mp->length_diff = ldiff;
            mp->length_bone = b;
        }
    }
    if (b != 0 && (bb->length > 0 || pb->length > 0)) {
        double su[3];
        amcik_mat3_vec(S, bb->unit_dir, su);
        double dev = angle_deg(su, pb->unit_dir);
        if (dev > SYM_TOL && !asymmetric) {
            if (b == p) {
                double nu = fabs(mp->normal[0] * bb->unit_dir[0] + mp->normal[1] * bb->unit_dir[1] +
                                 mp->normal[2] * bb->unit_dir[2]);
                return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                  "skeleton is not symmetric: '%s' has no partner and points %.3g "
                                  "deg out of the sagittal plane",
                                  bb->name, asin(fmin(1.0, nu)) * DEG);
            }
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                              "skeleton is not symmetric: the directions of '%s' and '%s' are "
                              "%.3g deg from mirror images",
                              bb->name, pb->name, dev);
        }
        if (dev > SYM_TOL && dev > mp->direction_deg) {
            mp->direction_deg = dev;
            mp->direction_bone = b;
        }
    }
    if (bb->start_translation != pb->start_translation)
        return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                          "skeleton is not symmetric: '%s' and '%s' do not both have position "
                          "channels",
                          bb->name, pb->name);
    double so[3], od = 0, omax = 0;
    amcik_mat3_vec(S, bb->offset, so);
    for (int c = 0; c < 3; c++) {
        od = fmax(od, fabs(so[c] - pb->offset[c]));
        omax = fmax(omax, fmax(fabs(so[c]), fabs(pb->offset[c])));
    }
    if (od > SYM_TOL * fmax(1.0, omax)) {
        if (!asymmetric)
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                              "skeleton is not symmetric: the start offsets of '%s' and '%s' are "
                              "%.6g from mirror images",
                              bb->name, pb->name, od);
        if (od > mp->offset_diff) {
            mp->offset_diff = od;
            mp->offset_bone = b;
        }
    }
    int tax[3], tsg[3], sax[3], ssg[3];
    double tdev = perm_of(mp->T + 9 * b, tax, tsg);
    double sdev = perm_of(S, sax, ssg);
    int world_t = b == 0 || bb->start_translation, has_t = 0;
    for (int k = 0; k < bb->n_dof; k++)
        has_t |= bb->dof[k] <= AMCIK_CH_TZ;
    if (tdev <= SYM_TOL && (sdev <= SYM_TOL || !(world_t && has_t)))
        return map_channels(mp, sk, b, asymmetric, err);
    if (!decomposable(bb, pb)) {
        if (tdev > SYM_TOL)
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                              "skeleton is not symmetric: the axis frames of '%s' and '%s' are "
                              "%.3g deg from mirror images",
                              bb->name, pb->name, tdev);
        return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                          "skeleton is not symmetric: the position channels of '%s' and '%s' "
                          "cannot mirror across a plane %.3g deg off the axes",
                          bb->name, pb->name, sdev);
    }
    mp->decompose[p] = 1;
    for (int k = 0; k < pb->n_dof; k++)
        mp->src_chan[pb->chan_offset + k] = -1;
    return AMCIK_OK;
}

int amcik_mirror_plan(amcik_mirror *mp, const amcik_skeleton *sk, const int *partner,
                      int asymmetric, amcik_error *err)
{
    amcik_mirror_init(mp);
    const int nb = sk->n_bones;
    for (int b = 0; b < nb; b++)
        if (partner[b] < 0 || partner[b] >= nb || partner[partner[b]] != b)
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "bone '%s' and its partner are not paired both ways", sk->bones[b].name);
    mp->n_bones = nb;
    mp->n_channels = sk->n_channels;
    size_t nc = (size_t)(sk->n_channels ? sk->n_channels : 1);
    mp->partner = malloc((size_t)nb * sizeof *mp->partner);
    mp->src_chan = malloc(nc * sizeof *mp->src_chan);
    mp->sign = malloc(nc * sizeof *mp->sign);
    mp->T = malloc((size_t)nb * 9 * sizeof *mp->T);
    mp->decompose = calloc((size_t)nb, 1);
    double *zero = calloc(nc, sizeof *zero), *cand = NULL;
    amcik_pose pose = {0};
    int rc = AMCIK_OK;
    if (!mp->partner || !mp->src_chan || !mp->sign || !mp->T || !mp->decompose || !zero ||
        amcik_pose_init(&pose, sk, err) != AMCIK_OK) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    memcpy(mp->partner, partner, (size_t)nb * sizeof *partner);
    for (int b = 0; b < nb; b++)
        mp->n_pairs += partner[b] > b;
    if (mp->n_pairs == 0) {
        rc = amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                        "no left/right bone pairs to swap: no names like lfemur/rfemur, "
                        "LeftArm/RightArm or foot_l/foot_r (pair bones with --map)");
        goto done;
    }
    /* The plane's normal: for a mirrored pair, u_l - u_r (unit directions)
     * and o_l - o_r (start offsets) both lie along it, whatever the lengths
     * (the rest ends' difference only where neither says anything).  Each
     * such difference is a candidate; the one most others agree with (to a
     * degree) wins, and the normal is the mean of those that agree, so one
     * asymmetric pair cannot tilt the plane and hide its own fault. */
    cand = malloc((size_t)nb * 2 * 3 * sizeof *cand);
    if (!cand) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    int n_cand = 0;
    for (int pass = 0; pass < 2 && n_cand == 0; pass++) {
        if (pass == 1)
            amcik_fk(sk, zero, amcik_skeleton_angle_scale(sk), &pose);
        for (int b = 0; b < nb; b++) {
            int p = partner[b];
            if (p <= b)
                continue;
            for (int what = 0; what < (pass ? 1 : 2); what++) {
                const double *x = pass ? pose.end + 3 * b : what ? sk->bones[b].offset : sk->bones[b].unit_dir;
                const double *y = pass ? pose.end + 3 * p : what ? sk->bones[p].offset : sk->bones[p].unit_dir;
                double d[3], len = 0;
                for (int c = 0; c < 3; c++) {
                    d[c] = x[c] - y[c];
                    len += d[c] * d[c];
                }
                len = sqrt(len);
                if (!(len > 1e-9))
                    continue;
                for (int c = 0; c < 3; c++)
                    cand[3 * n_cand + c] = d[c] / len;
                n_cand++;
            }
        }
    }
    const double agree = cos(1.0 / DEG);
    int best = -1, best_n = 0;
    for (int i = 0; i < n_cand; i++) {
        int nagree = 0;
        for (int j = 0; j < n_cand; j++)
            nagree += fabs(cand[3 * i] * cand[3 * j] + cand[3 * i + 1] * cand[3 * j + 1] +
                           cand[3 * i + 2] * cand[3 * j + 2]) >= agree;
        if (nagree > best_n) {
            best_n = nagree;
            best = i;
        }
    }
    double sum[3] = {0, 0, 0};
    for (int j = 0; j < n_cand && best >= 0; j++) {
        const double *ci = cand + 3 * best, *cj = cand + 3 * j;
        double dot = ci[0] * cj[0] + ci[1] * cj[1] + ci[2] * cj[2];
        if (fabs(dot) >= agree)
            for (int c = 0; c < 3; c++)
                sum[c] += dot < 0 ? -cj[c] : cj[c];
    }
    double sn = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
    if (!(sn > 1e-9)) {
        rc = amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                        "cannot find the sagittal plane: every left bone ends where its right "
                        "partner does at rest");
        goto done;
    }
    int k = 0;
    for (int c = 0; c < 3; c++) {
        mp->normal[c] = sum[c] / sn;
        if (fabs(mp->normal[c]) > fabs(mp->normal[k]))
            k = c;
    }
    double tilt = acos(fmin(1.0, fabs(mp->normal[k]))) * DEG;
    if (asymmetric || tilt <= SYM_TOL) {
        double s = mp->normal[k] < 0 ? -1.0 : 1.0;
        mp->normal[0] = mp->normal[1] = mp->normal[2] = 0;
        mp->normal[k] = s;
        mp->tilt_deg = tilt <= SYM_TOL ? 0 : tilt;
    }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            mp->S[3 * r + c] = (r == c ? 1.0 : 0.0) - 2.0 * mp->normal[r] * mp->normal[c];
    for (int b = 0; b < nb; b++) {
        double X[9];
        amcik_mat3_mul(sk->bones[partner[b]].Cinv, mp->S, X);
        amcik_mat3_mul(X, sk->bones[b].C, mp->T + 9 * b);
    }
    for (int b = 0; b < nb && !rc; b++)
        if (partner[b] >= b)
            rc = check_pair(mp, sk, b, asymmetric, err);
    for (int b = 0; b < nb && !rc; b++)
        if (partner[b] < b) {
            /* The other half of the pair, b onto its partner q: T_b = T_q^T. */
            int q = partner[b];
            if (mp->decompose[b]) {
                mp->decompose[q] = 1;
                for (int c = 0; c < sk->bones[q].n_dof; c++)
                    mp->src_chan[sk->bones[q].chan_offset + c] = -1;
            } else {
                rc = map_channels(mp, sk, b, 1, err);
            }
        }
done:
    free(cand);
    free(zero);
    amcik_pose_release(&pose);
    if (rc)
        amcik_mirror_release(mp);
    return rc;
}

/* ------------------------------------------------------------------------ */
/* Mirroring a motion                                                        */


/* Output bone p's values for a decomposed pair: T M T^T in p's order, and
 * translations as vectors. */
static void mirror_decomposed(const amcik_mirror *mp, const amcik_skeleton *sk, int p,
                              const double *in, double scale, const double *prev, double *out)
{
    int b = mp->partner[p];
    const amcik_bone *bb = &sk->bones[b], *pb = &sk->bones[p];
    const double *T = mp->T + 9 * b;
    double M[9], X[9], Tt[9], t[3] = {0, 0, 0}, mt[3];
    amcik_fk_bone_rotation(bb, in + bb->chan_offset, scale, M);
    amcik_mat3_transpose(T, Tt);
    amcik_mat3_mul(T, M, X);
    amcik_mat3_mul(X, Tt, M);
    amcik_fk_channel_angles(pb, M, scale, prev, out);
    double l = 0;
    for (int k = 0; k < bb->n_dof; k++) {
        if (bb->dof[k] <= AMCIK_CH_TZ)
            t[bb->dof[k]] = in[bb->chan_offset + k];
        else if (bb->dof[k] == AMCIK_CH_L)
            l = in[bb->chan_offset + k];
    }
    amcik_mat3_vec(b == 0 || bb->start_translation ? mp->S : T, t, mt);
    for (int k = 0; k < pb->n_dof; k++) {
        if (pb->dof[k] <= AMCIK_CH_TZ)
            out[k] = mt[pb->dof[k]];
        else if (pb->dof[k] == AMCIK_CH_L)
            out[k] = l;
    }
}

int amcik_mirror_motion(amcik_motion *dst, const amcik_skeleton *sk, const amcik_mirror *mp,
                        const amcik_motion *src, int precision, amcik_error *err)
{
    amcik_motion_init(dst);
    if (mp->n_bones != sk->n_bones || mp->n_channels != sk->n_channels)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "mirror plan is for another skeleton");
    if (precision < 1 || precision > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", precision);
    const long n = src->n_frames;
    size_t nc = (size_t)(sk->n_channels ? sk->n_channels : 1);
    amcik_frame_source *fsrc = malloc((size_t)(n ? n : 1) * sizeof *fsrc);
    long *numbers = malloc((size_t)(n ? n : 1) * sizeof *numbers);
    double *in = malloc(nc * sizeof *in);
    if (!fsrc || !numbers || !in) {
        free(fsrc);
        free(numbers);
        free(in);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (long f = 0; f < n; f++) {
        fsrc[f].motion = src;
        fsrc[f].frame = f;
        numbers[f] = src->frame_number[f];
    }
    int rc = amcik_motion_assemble(dst, sk, src, 0, fsrc, numbers, n, err);
    free(fsrc);
    free(numbers);
    const double scale = amcik_motion_angle_scale(src);
    for (long f = 0; f < n && !rc; f++) {
        for (int b = 0; b < sk->n_bones; b++)
            if (sk->bones[b].n_dof > 0)
                amcik_motion_written_bone(src, sk, f, b, precision, in + sk->bones[b].chan_offset);
        for (int p = 0; p < sk->n_bones; p++) {
            const amcik_bone *pb = &sk->bones[p];
            if (pb->n_dof == 0)
                continue;
            double out[AMCIK_MAX_DOF];
            const double *now = in + pb->chan_offset;
            if (mp->decompose[p]) {
                const double *prev = f > 0 ? amcik_motion_frame(dst, f - 1) + pb->chan_offset : now;
                mirror_decomposed(mp, sk, p, in, scale, prev, out);
            } else {
                for (int k = 0; k < pb->n_dof; k++) {
                    int c = pb->chan_offset + k;
                    out[k] = mp->sign[c] * in[mp->src_chan[c]];
                }
            }
            int same = 1;
            for (int k = 0; k < pb->n_dof; k++)
                same &= out[k] == now[k];
            if (same)
                continue;
            for (int k = 0; k < pb->n_dof; k++)
                out[k] = amcik_round_g(out[k], precision);
            amcik_motion_set_bone_written(dst, sk, f, p, out, precision);
        }
    }
    free(in);
    if (rc)
        amcik_motion_release(dst);
    return rc;
}
