/*
 * gen-sample.c - writes amcik's bundled sample: motions/sample.asf and three
 * motions on it, walk.amc, reach.amc and jump.amc.
 *
 * Why: the project ships data it made itself, reproducible from this file
 * (the CMU captures beside the project may not be copied into it).  The
 * skeleton has CMU's 31 bones, hierarchy, dof sets and order, limits and
 * axis conventions, so whatever reads CMU data reads it and CMU motions mean
 * the same on it; its dimensions are its own: an adult of about 1.72 m
 * (30.5 units; :units length 0.45, so 1 unit is 1/0.45 inch).
 *
 * How: joint angles are smooth curves through key values, the kind a gait
 * lab plots (a C1 cubic, see curve(); periodic over the gait cycle for the
 * walk).  Foot and toe angles are solved by FK for a world pitch, so a foot
 * lies flat in stance and rolls from heel to ball to toe tip.  The root
 * translation comes from FK too: the lowest foot point (heel, ball or toe
 * tip) is put on the floor y = 0 and the point that carries the weight does
 * not slide (plant()).  The walk goes further (walk_plant()): the root moves
 * on a smoothed path, each planted foot is held in place by small hip and
 * ankle corrections, both feet stay down in double support, and the toe
 * lifts cleanly at toe off.  Then it gets deliberate small errors (a few
 * hundredths of sliding, floor penetration up to about 0.05) for foot-plant
 * cleanup to fix.  There is no randomness: the output depends only on this
 * file, the library's FK and libm, so `make sample` rewrites identical files.
 *
 *   make sample                 builds this against build/libamcik.a, runs it
 *   build/tools/gen-sample DIR  writes DIR/sample.asf, walk.amc, reach.amc, jump.amc
 *
 * The ASF text is written here with fprintf, not by the library's writer.
 */
#include "amcik/fk.h"
#include "amcik/rot.h"
#include "amcik/skeleton.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FPS 120.0
#define DEG (AMCIK_PI / 180.0)
#define LENGTH_UNIT 0.45                       /* 1 unit = 1/0.45 inch */
#define GRAVITY (9.81 / 0.0254 * LENGTH_UNIT)  /* units/s^2, about 173.8 */
#define FOOT_DROP 0.42   /* sine of the ankle-to-ball slope of a flat foot */
#define TOES_DROP 0.03   /* the same for ball to toe tip */
#define HEEL_BACK 0.45   /* the heel, a point behind the ankle on the floor */

typedef struct key { double t, v; } key;
#define NKEYS(k) ((int)(sizeof(k) / sizeof((k)[0])))

/* ---- the skeleton -------------------------------------------------------- */

typedef struct bone_def {
    const char *name, *parent;
    double dir[3], len, axis[3];
    const char *dof;
    double lim[3][2];
} bone_def;

/* ASF order, parents first.  Leg bones lean 18 degrees outwards in the rest
 * pose (CMU's lean 20) and the axis of each follows its lean; the foot drops
 * FOOT_DROP from ankle to ball.  Arms are horizontal (a T pose) with CMU's
 * arm axes.  The limits are CMU's, which are the same for every subject. */
static const bone_def bone_defs[] = {
    {"lhipjoint", "root", {0.6, -0.76, 0.25}, 2.45, {0, 0, 0}, "", {{0}}},
    {"lfemur", "lhipjoint", {0.309017, -0.951057, 0}, 7.4, {0, 0, 18}, "rx ry rz",
     {{-160, 20}, {-70, 70}, {-60, 70}}},
    {"ltibia", "lfemur", {0.309017, -0.951057, 0}, 7.6, {0, 0, 18}, "rx", {{5, 170}}},
    {"lfoot", "ltibia", {0.129787, -0.399444, 0.907524}, 2.35, {-90, 0, 18}, "rx rz",
     {{-45, 90}, {-70, 20}}},
    {"ltoes", "lfoot", {0.00927, -0.028532, 0.99955}, 1.05, {-90, 0, 18}, "rx", {{-90, 20}}},
    {"rhipjoint", "root", {-0.6, -0.76, 0.25}, 2.45, {0, 0, 0}, "", {{0}}},
    {"rfemur", "rhipjoint", {-0.309017, -0.951057, 0}, 7.4, {0, 0, -18}, "rx ry rz",
     {{-160, 20}, {-70, 70}, {-70, 60}}},
    {"rtibia", "rfemur", {-0.309017, -0.951057, 0}, 7.6, {0, 0, -18}, "rx", {{5, 170}}},
    {"rfoot", "rtibia", {-0.129787, -0.399444, 0.907524}, 2.35, {-90, 0, -18}, "rx rz",
     {{-45, 90}, {-20, 70}}},
    {"rtoes", "rfoot", {-0.00927, -0.028532, 0.99955}, 1.05, {-90, 0, -18}, "rx", {{-90, 20}}},
    {"lowerback", "root", {0, 0.99, -0.141}, 2.4, {0, 0, 0}, "rx ry rz",
     {{-20, 45}, {-30, 30}, {-30, 30}}},
    {"upperback", "lowerback", {0, 0.999, 0.045}, 2.4, {0, 0, 0}, "rx ry rz",
     {{-10, 35}, {-20, 20}, {-20, 20}}},
    {"thorax", "upperback", {0, 0.99, 0.141}, 2.4, {0, 0, 0}, "rx ry rz",
     {{-10, 35}, {-20, 20}, {-20, 20}}},
    {"lowerneck", "thorax", {0, 0.97, 0.243}, 1.8, {0, 0, 0}, "rx ry rz",
     {{-20, 45}, {-30, 30}, {-30, 30}}},
    {"upperneck", "lowerneck", {0, 0.99, -0.141}, 1.75, {0, 0, 0}, "rx ry rz",
     {{-20, 45}, {-30, 30}, {-30, 30}}},
    {"head", "upperneck", {0, 0.998, -0.06}, 2.0, {0, 0, 0}, "rx ry rz",
     {{-20, 45}, {-30, 30}, {-30, 30}}},
    {"lclavicle", "thorax", {0.93, 0.29, -0.22}, 3.5, {0, 0, 0}, "ry rz", {{-20, 10}, {0, 20}}},
    {"lhumerus", "lclavicle", {1, 0, 0}, 5.5, {180, -30, -90}, "rx ry rz",
     {{-60, 90}, {-90, 90}, {-90, 90}}},
    {"lradius", "lhumerus", {1, 0, 0}, 3.7, {180, -30, -90}, "rx", {{-10, 170}}},
    {"lwrist", "lradius", {1, 0, 0}, 1.85, {0, 90, 90}, "ry", {{-180, 0}}},
    {"lhand", "lwrist", {1, 0, 0}, 0.65, {0, 90, 90}, "rx rz", {{-90, 90}, {-45, 45}}},
    {"lfingers", "lhand", {1, 0, 0}, 0.5, {0, 90, 90}, "rx", {{0, 90}}},
    {"lthumb", "lwrist", {0.707107, 0, 0.707107}, 0.7, {-90, 45, 0}, "rx rz",
     {{-45, 45}, {-45, 45}}},
    {"rclavicle", "thorax", {-0.93, 0.29, -0.22}, 3.5, {0, 0, 0}, "ry rz", {{-10, 20}, {-20, 0}}},
    {"rhumerus", "rclavicle", {-1, 0, 0}, 5.5, {180, 30, 90}, "rx ry rz",
     {{-90, 60}, {-90, 90}, {-90, 90}}},
    {"rradius", "rhumerus", {-1, 0, 0}, 3.7, {180, 30, 90}, "rx", {{-10, 170}}},
    {"rwrist", "rradius", {-1, 0, 0}, 1.85, {0, -90, -90}, "ry", {{-180, 0}}},
    {"rhand", "rwrist", {-1, 0, 0}, 0.65, {0, -90, -90}, "rx rz", {{-90, 90}, {-45, 45}}},
    {"rfingers", "rhand", {-1, 0, 0}, 0.5, {0, -90, -90}, "rx", {{0, 90}}},
    {"rthumb", "rwrist", {-0.707107, 0, 0.707107}, 0.7, {-90, -45, 0}, "rx rz",
     {{-45, 45}, {-45, 45}}},
};
#define N_DEFS NKEYS(bone_defs)

/* The bone lines of an AMC frame, in CMU's order. */
static const char *const amc_order[] = {
    "root", "lowerback", "upperback", "thorax", "lowerneck", "upperneck", "head",
    "rclavicle", "rhumerus", "rradius", "rwrist", "rhand", "rfingers", "rthumb",
    "lclavicle", "lhumerus", "lradius", "lwrist", "lhand", "lfingers", "lthumb",
    "rfemur", "rtibia", "rfoot", "rtoes", "lfemur", "ltibia", "lfoot", "ltoes",
};

static void die(const char *what)
{
    fprintf(stderr, "gen-sample: %s\n", what);
    exit(1);
}

static int bone(const amcik_skeleton *sk, const char *name)
{
    int b = amcik_skeleton_find_bone(sk, name);
    if (b < 0)
        die("internal error: unknown bone");
    return b;
}

static void parse_dof(amcik_bone *b, const char *spec)
{
    static const char *const tok[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
    for (const char *p = spec; *p; p++)
        for (int c = 0; c < 6; c++)
            if (strncmp(p, tok[c], 2) == 0)
                b->dof[b->n_dof++] = (unsigned char)c;
}

static void build_skeleton(amcik_skeleton *sk)
{
    amcik_error err;
    amcik_skeleton_init(sk);
    sk->length_unit = LENGTH_UNIT;
    sk->n_bones = 1 + N_DEFS;
    sk->bones = calloc((size_t)sk->n_bones, sizeof *sk->bones);
    if (!sk->bones)
        die("out of memory");
    amcik_bone *root = &sk->bones[0];
    strcpy(root->name, "root");
    strcpy(root->axis_order, "XYZ");
    parse_dof(root, "tx ty tz rx ry rz");
    root->parent = -1;
    for (int i = 0; i < N_DEFS; i++) {
        const bone_def *d = &bone_defs[i];
        amcik_bone *b = &sk->bones[i + 1];
        double n = sqrt(d->dir[0] * d->dir[0] + d->dir[1] * d->dir[1] + d->dir[2] * d->dir[2]);
        snprintf(b->name, sizeof b->name, "%s", d->name);
        strcpy(b->axis_order, "XYZ");
        b->id = i + 1;
        b->length = d->len;
        for (int k = 0; k < 3; k++) {
            b->direction[k] = d->dir[k] / n;
            b->axis[k] = d->axis[k];
        }
        parse_dof(b, d->dof);
        b->has_limits = b->n_dof > 0;
        for (int k = 0; k < b->n_dof; k++) {
            b->limits[k][0] = d->lim[k][0];
            b->limits[k][1] = d->lim[k][1];
        }
        b->parent = bone(sk, d->parent);   /* earlier in the table */
    }
    if (amcik_skeleton_finish(sk, "sample.asf", &err) != AMCIK_OK)
        die(err.msg);
}

/* %.6g without "-0" and without 1e-17 noise. */
static double clean(double v)
{
    return fabs(v) < 5e-7 ? 0.0 : v;
}

static void write_asf(FILE *f, const amcik_skeleton *sk)
{
    fprintf(f, "# ASF generated by tools/gen-sample.c (amcik): a synthetic adult, about 1.72 m,\n"
               "# with the bones, dof and limits of the CMU motion-capture skeletons\n"
               ":version 1.10\n:name amcik-sample\n"
               ":units\n  mass 1.0\n  length 0.45\n  angle deg\n"
               ":documentation\n"
               "  Sample skeleton of the amcik project, made by tools/gen-sample.c\n"
               ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n"
               "   position 0 0 0\n   orientation 0 0 0\n:bonedata\n");
    for (int i = 1; i < sk->n_bones; i++) {
        const amcik_bone *b = &sk->bones[i];
        fprintf(f, "  begin\n     id %d\n     name %s\n", b->id, b->name);
        fprintf(f, "     direction %.6g %.6g %.6g\n", clean(b->direction[0]),
                clean(b->direction[1]), clean(b->direction[2]));
        fprintf(f, "     length %.6g\n     axis %.6g %.6g %.6g  XYZ\n", b->length,
                clean(b->axis[0]), clean(b->axis[1]), clean(b->axis[2]));
        if (b->n_dof > 0) {
            fprintf(f, "    dof");
            for (int k = 0; k < b->n_dof; k++)
                fprintf(f, " %s", amcik_channel_name(b->dof[k]));
            for (int k = 0; k < b->n_dof; k++)
                fprintf(f, "\n    %s (%.1f %.1f)", k ? "      " : "limits", b->limits[k][0],
                        b->limits[k][1]);
            fprintf(f, "\n");
        }
        fprintf(f, "  end\n");
    }
    fprintf(f, ":hierarchy\n  begin\n");
    for (int i = 0; i < sk->n_bones; i++) {
        if (sk->bones[i].first_child < 0)
            continue;
        fprintf(f, "    %s", sk->bones[i].name);
        for (int c = sk->bones[i].first_child; c >= 0; c = sk->bones[c].next_sibling)
            fprintf(f, " %s", sk->bones[c].name);
        fprintf(f, "\n");
    }
    fprintf(f, "  end\n");
}

/* ---- curves -------------------------------------------------------------- */

/* Key j of a table, for any j: a periodic table repeats with period 1. */
static key knot(const key *k, int n, int periodic, int j)
{
    int w = ((j % n) + n) % n;
    key r = k[periodic ? w : (j < 0 ? 0 : j >= n ? n - 1 : j)];
    if (periodic)
        r.t += (double)((j - w) / n);
    return r;
}

/* Slope at key j: Catmull-Rom, zero at an extremum or a flat, and limited
 * (Fritsch-Carlson) so that the curve never overshoots its keys. */
static double slope(const key *k, int n, int periodic, int j)
{
    if (!periodic && (j == 0 || j == n - 1))
        return 0.0;
    key a = knot(k, n, periodic, j - 1), b = knot(k, n, periodic, j);
    key c = knot(k, n, periodic, j + 1);
    double d0 = (b.v - a.v) / (b.t - a.t), d1 = (c.v - b.v) / (c.t - b.t);
    if (d0 * d1 <= 0)
        return 0.0;
    double m = (c.v - a.v) / (c.t - a.t), lim = 3.0 * fmin(fabs(d0), fabs(d1));
    return fabs(m) > lim ? copysign(lim, m) : m;
}

/* The C1 cubic through the keys (t ascending) at t.  Periodic tables cover
 * one period [0, 1); others hold their end values outside their range. */
static double curve(const key *k, int n, int periodic, double t)
{
    if (periodic)
        t -= floor(t);
    else if (t <= k[0].t)
        return k[0].v;
    else if (t >= k[n - 1].t)
        return k[n - 1].v;
    int j = -1;                                  /* the key at or before t */
    while (j + 1 < n && k[j + 1].t <= t)
        j++;
    key a = knot(k, n, periodic, j), b = knot(k, n, periodic, j + 1);
    double h = b.t - a.t, s = (t - a.t) / h;
    double ma = slope(k, n, periodic, j) * h, mb = slope(k, n, periodic, j + 1) * h;
    return a.v * (2 * s * s * s - 3 * s * s + 1) + ma * (s * s * s - 2 * s * s + s) +
           b.v * (-2 * s * s * s + 3 * s * s) + mb * (s * s * s - s * s);
}
#define CYCLE(k, t) curve(k, NKEYS(k), 1, t)
#define TIMED(k, t) curve(k, NKEYS(k), 0, t)

/* ---- poses --------------------------------------------------------------- */

typedef struct gen {
    amcik_skeleton sk;
    amcik_pose pose;
} gen;

/* The first channel of a bone in the frame ch. */
static double *chan(const gen *g, double *ch, const char *name)
{
    return ch + g->sk.bones[bone(&g->sk, name)].chan_offset;
}

/* Sets a bone's channels in dof order (extra values are ignored). */
static void set(const gen *g, double *ch, const char *name, double a, double b, double c)
{
    const amcik_bone *bn = &g->sk.bones[bone(&g->sk, name)];
    double v[3] = {a, b, c};
    for (int k = 0; k < bn->n_dof && k < 3; k++)
        ch[bn->chan_offset + k] = v[k];
}

/* Leg bones by side, 0 right and 1 left as foot_points() numbers them. */
static const char *const leg_bones[2][4] = {{"rfemur", "rtibia", "rfoot", "rtoes"},
                                            {"lfemur", "ltibia", "lfoot", "ltoes"}};

static void fk(gen *g, const double *ch)
{
    amcik_fk(&g->sk, ch, DEG, &g->pose);
}

/* World pitch of a bone, degrees, toes-down positive, relative to lying on
 * a flat floor (slope asin(drop)). */
static double pitch(const gen *g, int b, double drop)
{
    const double *s = g->pose.start + 3 * b, *e = g->pose.end + 3 * b;
    double dx = e[0] - s[0], dy = e[1] - s[1], dz = e[2] - s[2];
    return (atan2(-dy, hypot(dx, dz)) - asin(drop)) / DEG;
}

/* Solves the rx (first channel) of foot or toes for a world pitch. */
static void aim(gen *g, double *ch, const char *name, double drop, double want)
{
    int b = bone(&g->sk, name);
    for (int it = 0; it < 5; it++) {
        fk(g, ch);
        ch[g->sk.bones[b].chan_offset] += want - pitch(g, b, drop);
    }
}

/* Leg pose: the thigh's world pitch (flexion forward positive) and its
 * adduction from vertical, so that pelvis tilt and roll do not move the
 * feet; knee flexion; turn-out of the foot at the hip. */
static void leg(gen *g, double *ch, int left, double thigh, double knee, double adduct,
                double turn_out)
{
    double s = left ? 1.0 : -1.0, tilt = 18.0;   /* the femur's lean in the rest pose */
    set(g, ch, leg_bones[left][0], -thigh - ch[3], s * turn_out, -s * (tilt + adduct) - ch[5]);
    set(g, ch, leg_bones[left][1], knee, 0, 0);
}

/* Foot and toe world pitches, solved after everything above them is set. */
static void feet(gen *g, double *ch, double lfoot, double ltoes, double rfoot, double rtoes)
{
    aim(g, ch, "lfoot", FOOT_DROP, lfoot);
    aim(g, ch, "rfoot", FOOT_DROP, rfoot);
    aim(g, ch, "ltoes", TOES_DROP, ltoes);
    aim(g, ch, "rtoes", TOES_DROP, rtoes);
}

/* Arms: swing (degrees forward of hanging), elbow flexion, per side. */
static void arms(gen *g, double *ch, double lswing, double lelbow, double rswing, double relbow)
{
    set(g, ch, "lclavicle", 0, 2, 0);
    set(g, ch, "rclavicle", 0, -2, 0);
    set(g, ch, "lhumerus", -30 + lswing, -8, 88);
    set(g, ch, "rhumerus", -30 + rswing, 8, -88);
    set(g, ch, "lradius", lelbow, 0, 0);
    set(g, ch, "rradius", relbow, 0, 0);
    set(g, ch, "lwrist", -10, 0, 0);
    set(g, ch, "rwrist", -10, 0, 0);
    set(g, ch, "lhand", -10, 5, 0);
    set(g, ch, "rhand", -10, -5, 0);
    set(g, ch, "lfingers", 10, 0, 0);
    set(g, ch, "rfingers", 10, 0, 0);
    set(g, ch, "lthumb", 0, 20, 0);
    set(g, ch, "rthumb", 0, -20, 0);
}

/* The contact points of a foot: heel (a point below and behind the ankle,
 * fixed to the foot), ball (the foot's end) and toe tip (the toes' end). */
static void foot_points(const gen *g, int left, double pts[3][3])
{
    int foot = bone(&g->sk, leg_bones[left][2]), toes = bone(&g->sk, leg_bones[left][3]);
    int tibia = g->sk.bones[foot].parent;
    const amcik_bone *fb = &g->sk.bones[foot];
    double heel[3], w[3];
    for (int k = 0; k < 3; k++)
        heel[k] = fb->length * FOOT_DROP * g->sk.bones[tibia].unit_dir[k] - (k == 2) * HEEL_BACK;
    amcik_mat3_vec(g->pose.G + 9 * foot, heel, w);
    for (int k = 0; k < 3; k++) {
        pts[0][k] = g->pose.start[3 * foot + k] + w[k];
        pts[1][k] = g->pose.end[3 * foot + k];
        pts[2][k] = g->pose.end[3 * toes + k];
    }
}

static int lowest(double pts[][3], int from, int to)
{
    int low = from;
    for (int i = from + 1; i < to; i++)
        if (pts[i][1] < pts[low][1])
            low = i;
    return low;
}

/* Root translation by contact (reach, jump, and the walk's first pass): the
 * lowest of the six foot points (heel, ball, tip; left then right) is put
 * on the floor, and the point that was lowest in the previous frame keeps
 * its horizontal place: the feet roll, the body moves over them. */
static void plant(gen *g, double *frames, long n)
{
    int nc = g->sk.n_channels, s = 0;
    double prev[6][3], cur[6][3];
    for (long f = 0; f < n; f++) {
        double *ch = frames + f * nc;
        ch[0] = ch[1] = ch[2] = 0;
        fk(g, ch);
        foot_points(g, 1, cur);
        foot_points(g, 0, cur + 3);
        int low = lowest(cur, 0, 6);
        ch[1] = -cur[low][1];
        if (f > 0) {
            ch[0] = frames[(f - 1) * nc] - (cur[s][0] - prev[s][0]);
            ch[2] = frames[(f - 1) * nc + 2] - (cur[s][2] - prev[s][2]);
        }
        memcpy(prev, cur, sizeof cur);
        s = low;
    }
}

/* A leg channel: 0 hip flexion (femur rx), 1 hip adduction (femur rz),
 * 2 knee (tibia rx), 3 ankle (foot rx), 4 toes (toes rx). */
static double *leg_chan(const gen *g, double *ch, int left, int which)
{
    return chan(g, ch, leg_bones[left][which < 2 ? 0 : which - 1]) + (which == 1 ? 2 : 0);
}

/* Adds d degrees to a leg channel.  The joint below undoes it where the
 * two turn about the same axis: the ankle for hip flexion and knee (the
 * foot keeps its pitch), the toes for the ankle (they stay flat). */
static void nudge(const gen *g, double *ch, int left, int which, double d)
{
    *leg_chan(g, ch, left, which) += d;
    if (which != 1)
        *chan(g, ch, leg_bones[left][which == 3 ? 3 : 2]) -= d;
}

/* Solves A x = b for n <= 3, A | b in the rows of m, x left in m[i][n]. */
static int gauss(double m[3][4], int n)
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(m[r][c]) > fabs(m[p][c]))
                p = r;
        if (fabs(m[p][c]) < 1e-12)
            return -1;
        for (int k = 0; k <= n; k++) {
            double t = m[c][k];
            m[c][k] = m[p][k], m[p][k] = t;
        }
        for (int r = 0; r < n; r++)
            for (int k = n; k >= c && r != c; k--)
                m[r][k] -= m[r][c] / m[c][c] * m[c][k];
    }
    for (int r = 0; r < n; r++)
        m[r][n] /= m[r][r];
    return 0;
}

/* Moves n leg channels which[] (see leg_chan) until foot point pt (0 heel,
 * 1 ball, 2 tip) is at target in the n coordinates axis[]: Newton steps on a
 * numeric Jacobian.  Ends on the best pose it met, so that an unreachable
 * target cannot throw it off. */
static void solve_leg(gen *g, double *ch, int left, int pt, const double target[3], int n,
                      const int *which, const int *axis)
{
    double p[3][3], m[3][4], r[3], best[5], best_err = HUGE_VAL, *keep[5];
    for (int k = 0; k < 5; k++)
        keep[k] = leg_chan(g, ch, left, k);
    for (int it = 0; it < 12; it++) {
        fk(g, ch);
        foot_points(g, left, p);
        double err = 0;
        for (int i = 0; i < n; i++)
            r[i] = p[pt][axis[i]] - target[axis[i]], err += r[i] * r[i];
        if (err < best_err)
            for (int k = 0; k < 5; k++)
                best[k] = *keep[k], best_err = err;
        if (err < 1e-14)
            break;
        for (int k = 0; k < n; k++) {
            nudge(g, ch, left, which[k], 0.1);
            fk(g, ch);
            foot_points(g, left, p);
            for (int i = 0; i < n; i++)
                m[i][k] = (p[pt][axis[i]] - target[axis[i]] - r[i]) / 0.1;
            nudge(g, ch, left, which[k], -0.1);
        }
        for (int i = 0; i < n; i++)
            m[i][n] = -r[i];
        if (gauss(m, n) != 0)
            break;
        for (int k = 0; k < n; k++)
            nudge(g, ch, left, which[k], fmax(-5, fmin(5, m[k][n])));
    }
    for (int k = 0; k < 5; k++)
        *keep[k] = best[k];
    fk(g, ch);
}

/* ---- the walk ------------------------------------------------------------ */

#define WALK_FRAMES 360
#define WALK_CYCLE 1.1   /* seconds per stride (two steps) */
#define TOE_OFF 0.61     /* phase where double support ends */

/* Per leg, phase 0 = heel strike, toe off at about 0.62: world pitches of
 * thigh, foot and toes, knee flexion and hip adduction, after the gait-lab
 * curves of a normal walk. */
static const key walk_thigh[] = {{0.0, 20}, {0.1, 17}, {0.3, 1}, {0.5, -13}, {0.6, -8}, {0.87, 24}};
static const key walk_knee[] = {{0.0, 5}, {0.12, 12}, {0.3, 9}, {0.42, 7}, {0.62, 38}, {0.73, 61},
                                {0.94, 6}};
static const key walk_foot[] = {{0.0, -16}, {0.09, 0}, {0.34, 0}, {0.5, 6}, {0.55, 14}, {0.62, 55},
                                {0.71, 22}, {0.8, 2}, {0.92, -12}};
static const key walk_toes[] = {{0.0, -16}, {0.09, 0}, {0.55, 0}, {0.63, 12}, {0.7, 22},
                                {0.8, 0}, {0.92, -12}};
static const key walk_adduct[] = {{0.0, 1}, {0.25, 4}, {0.62, 1}, {0.8, 0}};

/* Gait phase of a leg at t seconds: the right leg is half a cycle behind. */
static double walk_phase(double t, int left)
{
    double p = t / WALK_CYCLE + (left ? 0.3 : 0.8);
    return p - floor(p);
}

static void walk_frame(gen *g, double t, double *ch)
{
    double pl = walk_phase(t, 1), pr = walk_phase(t, 0), w = 2 * AMCIK_PI * pl;
    double yaw = -4 * cos(w), roll = 3 * sin(w);   /* the pelvis turns with the legs */
    ch[3] = 2 + 1.5 * cos(2 * w);
    ch[4] = yaw;
    ch[5] = roll;
    leg(g, ch, 1, CYCLE(walk_thigh, pl), CYCLE(walk_knee, pl), CYCLE(walk_adduct, pl), 5);
    leg(g, ch, 0, CYCLE(walk_thigh, pr), CYCLE(walk_knee, pr), CYCLE(walk_adduct, pr), 5);
    /* The spine turns the chest against the pelvis; the arms swing against
     * the legs, the elbow bending as the arm comes forward. */
    set(g, ch, "lowerback", 3 + cos(2 * w), -0.5 * yaw, -0.5 * roll);
    set(g, ch, "upperback", 1, -0.4 * yaw, -0.3 * roll);
    set(g, ch, "thorax", 1 - 0.5 * cos(2 * w), -0.6 * yaw, -0.2 * roll);
    set(g, ch, "lowerneck", -8, 0.5 * yaw, 0);
    set(g, ch, "upperneck", 5, 0, 0);
    set(g, ch, "head", 2 + 0.8 * cos(2 * w), 0, 0);
    double ls = 0.6 * (CYCLE(walk_thigh, pr) - 6), rs = 0.6 * (CYCLE(walk_thigh, pl) - 6);
    arms(g, ch, ls, 20 + 0.5 * ls, rs, 20 + 0.5 * rs);
    feet(g, ch, CYCLE(walk_foot, pl), CYCLE(walk_toes, pl), CYCLE(walk_foot, pr),
         CYCLE(walk_toes, pr));
}

static double bump(double t, double at, double width)
{
    return exp(-(t - at) * (t - at) / (width * width));
}

/* Smooths the root's horizontal path: its per-frame steps are averaged with
 * Gaussian weights (sigma in frames), renormalised at the ends. */
static void smooth_path(const gen *g, double *frames, double sigma)
{
    int nc = g->sk.n_channels;
    double step[WALK_FRAMES], out[WALK_FRAMES];
    for (int k = 0; k <= 2; k += 2) {
        for (int f = 0; f + 1 < WALK_FRAMES; f++)
            step[f] = frames[(f + 1) * nc + k] - frames[f * nc + k];
        for (int f = 0; f + 1 < WALK_FRAMES; f++) {
            double sum = 0, wsum = 0;
            for (int j = 0; j + 1 < WALK_FRAMES; j++) {
                double w = exp(-0.5 * (j - f) * (j - f) / (sigma * sigma));
                sum += w * step[j], wsum += w;
            }
            out[f] = sum / wsum;
        }
        for (int f = 0; f + 1 < WALK_FRAMES; f++)
            frames[(f + 1) * nc + k] = frames[f * nc + k] + out[f];
    }
}

/* A foot's lowest point (0 heel, 1 ball, 2 tip) in the current pose. */
static int foot_low(const gen *g, int left, double p[3][3])
{
    foot_points(g, left, p);
    return lowest(p, 0, 3);
}

/* The walk's contacts.  The root follows the horizontal path in frames.  A
 * foot that touches the floor late in its swing is planted: the point it
 * stands on (the heel, then ball or tip as it rolls) is held in place by hip
 * flexion and adduction.  The leading foot, the one planted last, sets the
 * root height; the trailing one, in double support, also turns its ankle to
 * stay on the floor until toe off.  Then it lifts the toe straight up for
 * LIFT frames and lets go: its correction fades out, at knee, ankle and toes
 * within a few frames, at the hip over more. */
#define LIFT 3
#define LIFT_STEP 0.07
static void walk_plant(gen *g, double *frames)
{
    static const int hip[2] = {0, 1}, hip_ankle[3] = {0, 1, 3}, xz[2] = {0, 2}, xyz[3] = {0, 1, 2};
    static const int release[5] = {30, 30, 8, 8, 8};  /* frames, per leg channel */
    int nc = g->sk.n_channels, planted[2] = {0, 1}, pt[2] = {0, 0}, lead = 1, since[2] = {99, 99};
    int lift[2] = {0, 0};
    double anchor[2][3] = {{0}}, fix[2][5] = {{0}}, p[3][3];
    for (int f = 0; f < WALK_FRAMES; f++) {
        double t = f / FPS, *ch = frames + f * nc, design[2][5];
        int other = !lead;
        double ph = walk_phase(t, other);
        if (planted[other] && ph >= TOE_OFF && ph < 0.85 && ++lift[other] > LIFT)
            planted[other] = 0, since[other] = 1;     /* toe off, the toe lifted */
        ch[1] = 0;
        for (int side = 0; side < 2; side++) {
            for (int j = 0; j < 5; j++) {
                double *u = leg_chan(g, ch, side, j);
                double a = planted[side] ? 1 : fmax(0, 1 - (double)since[side] / release[j]);
                design[side][j] = *u;
                *u += (j >= 2 ? a * a : a * a * (3 - 2 * a)) * fix[side][j];
            }
            since[side]++;
        }
        if (f == 0) {                    /* the left foot stands where it is */
            fk(g, ch);
            pt[1] = foot_low(g, 1, p);
            anchor[1][0] = p[pt[1]][0], anchor[1][2] = p[pt[1]][2];
        }
        solve_leg(g, ch, lead, pt[lead], anchor[lead], 2, hip, xz);
        int low = foot_low(g, lead, p);
        ch[1] = -p[low][1];
        if (low != pt[lead]) {           /* rolling onto another point */
            pt[lead] = low;
            anchor[lead][0] = p[low][0], anchor[lead][2] = p[low][2];
        }
        if (planted[other]) {
            double at[3] = {anchor[other][0], LIFT_STEP * lift[other], anchor[other][2]};
            solve_leg(g, ch, other, pt[other], at, 3, hip_ankle, xyz);
        } else if (ph > 0.9 || ph < 0.15) {
            fk(g, ch);
            int touch = foot_low(g, other, p);
            if (p[touch][1] < 0.01) {    /* heel strike: this foot leads now */
                planted[other] = 1, pt[other] = touch, lead = other, lift[other] = 0;
                memcpy(anchor[other], p[touch], sizeof anchor[other]);
                anchor[other][1] = 0;
                memset(fix[other], 0, sizeof fix[other]);
            }
        }
        for (int side = 0; side < 2; side++)
            for (int j = 0; j < 5 && planted[side]; j++)
                fix[side][j] = *leg_chan(g, ch, side, j) - design[side][j];
    }
}

static void walk(gen *g, double *frames)
{
    int nc = g->sk.n_channels;
    for (int f = 0; f < WALK_FRAMES; f++)
        walk_frame(g, f / FPS, frames + f * nc);
    /* The root's path is the legs' own: planted by plain contact first, then
     * smoothed (contact alone brakes the body at every heel strike). */
    plant(g, frames, WALK_FRAMES);
    smooth_path(g, frames, 10);
    walk_plant(g, frames);
    double x_mid = 0, z_mid = 0.5 * (frames[2] + frames[(WALK_FRAMES - 1) * nc + 2]);
    for (int f = 0; f < WALK_FRAMES; f++)
        x_mid += frames[f * nc] / WALK_FRAMES;
    /* The capture's imperfections: marker jitter, a sliding drift and two
     * short dips through the floor. */
    for (int f = 0; f < WALK_FRAMES; f++) {
        double t = f / FPS, *ch = frames + f * nc;
        ch[0] += 0.02 * sin(2 * AMCIK_PI * 0.45 * t + 1.0) - x_mid;
        ch[1] += 0.008 * sin(2 * AMCIK_PI * 0.9 * t + 0.5) -
                 0.05 * (bump(t, 0.85, 0.06) + bump(t, 2.1, 0.05));
        ch[2] += 0.035 * sin(2 * AMCIK_PI * 0.8 * t + 0.3) - z_mid;
    }
}

/* ---- the reach ----------------------------------------------------------- */

#define REACH_FRAMES 240

static void stand(gen *g, double *ch)
{
    ch[3] = 1;
    leg(g, ch, 1, 0, 6, 1.5, 6);
    leg(g, ch, 0, 0, 6, 1.5, 6);
    set(g, ch, "lowerback", 3, 0, 0);
    set(g, ch, "upperback", 1, 0, 0);
    set(g, ch, "thorax", 1, 0, 0);
    set(g, ch, "lowerneck", -8, 0, 0);
    set(g, ch, "upperneck", 5, 0, 0);
    set(g, ch, "head", 2, 0, 0);
    arms(g, ch, 0, 12, 0, 12);
}

static const key reach_amount[] = {{0.0, 0}, {0.35, 0}, {1.0, 1}, {1.3, 1}, {1.95, 0}};

static void reach(gen *g, double *frames)
{
    int nc = g->sk.n_channels;
    for (int f = 0; f < REACH_FRAMES; f++) {
        double t = f / FPS, *ch = frames + f * nc, a = TIMED(reach_amount, t);
        stand(g, ch);
        /* CMU's limit keeps the right upper arm at or below horizontal
         * forward (rx 60), so the reach also leans the chest back a little. */
        set(g, ch, "lowerback", 3 - 6 * a, 0, -2 * a);
        set(g, ch, "upperback", 1 - 5 * a, -4 * a, 0);
        set(g, ch, "thorax", 1 - 4 * a + 0.4 * sin(2 * AMCIK_PI * 0.3 * t), -4 * a, 0);
        set(g, ch, "lowerneck", -8 + 4 * a, 0, 0);
        set(g, ch, "head", 2 - 4 * a, -6 * a, 0);
        set(g, ch, "rclavicle", 6 * a, -2 - 8 * a, 0);
        set(g, ch, "rhumerus", -30 + 90 * a, 8 - 3 * a, -88 + 6 * a);
        set(g, ch, "rradius", 12 - 6 * a, 0, 0);
        set(g, ch, "rwrist", -10 - 50 * a, 0, 0);
        set(g, ch, "rhand", -10 + 10 * a, -5, 0);
        set(g, ch, "rfingers", 10 - 8 * a, 0, 0);
        feet(g, ch, 0, 0, 0, 0);
    }
    plant(g, frames, REACH_FRAMES);
}

/* ---- the jump ------------------------------------------------------------ */

#define JUMP_FRAMES 240
#define PUSH 0.85       /* seconds; take-off is at the push's fastest frame after it */

/* Countermovement crouch to 0.7 s, push (the feet leave the floor when the
 * body rises fastest, the legs nearly straight), flight, landing into a knee
 * bend that has begun in the air, standing again by 2 s. */
static const key jump_thigh[] = {{0.25, 0}, {0.7, 60}, {0.8, 55}, {0.88, 36}, {0.95, 8},
                                 {1.02, 2}, {1.25, 8}, {1.48, 16}, {1.7, 45}, {2.0, 0}};
static const key jump_knee[] = {{0.25, 6}, {0.7, 95}, {0.8, 88}, {0.88, 60}, {0.94, 20},
                                {0.98, 6}, {1.22, 20}, {1.46, 32}, {1.58, 66}, {1.74, 75},
                                {2.0, 6}};
static const key jump_foot[] = {{0.5, 0}, {0.8, 0}, {0.95, 34}, {1.05, 40}, {1.25, 30},
                                {1.46, 10}, {1.53, 0}};
static const key jump_toes[] = {{0.95, 0}, {1.1, 25}, {1.38, 8}, {1.46, 0}};
static const key jump_lean[] = {{0.25, 3}, {0.7, 28}, {1.0, 2}, {1.46, 4}, {1.7, 20}, {2.0, 3}};
static const key jump_arms[] = {{0.25, 0}, {0.7, -30}, {1.02, 90}, {1.25, 60}, {1.58, 15},
                                {1.72, 5}, {2.0, 0}};

/* How far the root rose into frame f. */
static double rise(const gen *g, const double *frames, long f)
{
    int nc = g->sk.n_channels;
    return frames[f * nc + 1] - frames[(f - 1) * nc + 1];
}

static void jump(gen *g, double *frames)
{
    int nc = g->sk.n_channels;
    double width[2][3] = {{0}};
    for (int f = 0; f < JUMP_FRAMES; f++) {
        double t = f / FPS, *ch = frames + f * nc;
        double thigh = TIMED(jump_thigh, t), knee = TIMED(jump_knee, t);
        double foot = TIMED(jump_foot, t), lean = TIMED(jump_lean, t);
        double arm = TIMED(jump_arms, t), toes = TIMED(jump_toes, t);
        stand(g, ch);
        leg(g, ch, 1, thigh, knee, 1.5, 6);
        leg(g, ch, 0, thigh, knee, 1.5, 6);
        set(g, ch, "lowerback", lean, 0, 0);
        set(g, ch, "upperback", 0.3 * lean, 0, 0);
        set(g, ch, "lowerneck", -8 - 0.4 * lean, 0, 0);
        arms(g, ch, arm, 12 + 0.2 * fabs(arm), arm, 12 + 0.2 * fabs(arm));
        feet(g, ch, foot, toes, foot, toes);
        /* The feet turn out, so bent knees would spread them: hip adduction
         * keeps each toe tip at its standing distance from the midline. */
        static const int adduction[1] = {1}, x_axis[1] = {0};
        double p[3][3];
        for (int side = 0; side < 2; side++) {
            fk(g, ch);
            foot_points(g, side, p);
            if (f == 0)
                width[side][0] = p[2][0];
            solve_leg(g, ch, side, 2, width[side], 1, adduction, x_axis);
        }
    }
    plant(g, frames, JUMP_FRAMES);
    /* Flight: a parabola under gravity from the take-off frame, at the speed
     * the push gave the root, to the frame where it meets the height the
     * landing pose stands at. */
    long f0 = lround(PUSH * FPS), f1 = f0 + 40;
    while (rise(g, frames, f0 + 1) > rise(g, frames, f0))
        f0++;
    double *a = frames + f0 * nc, v0 = rise(g, frames, f0) * FPS;
    for (int it = 0; it < 8; it++) {
        double dy = frames[f1 * nc + 1] - a[1];
        f1 = f0 + lround((v0 + sqrt(v0 * v0 - 2 * GRAVITY * dy)) / GRAVITY * FPS);
    }
    double *b = frames + f1 * nc, T = (f1 - f0) / FPS;
    for (long f = f0 + 1; f < f1; f++) {
        double u = (double)(f - f0) / (double)(f1 - f0), t = (f - f0) / FPS, *ch = frames + f * nc;
        for (int k = 0; k <= 2; k += 2) {     /* horizontally: the cubic that keeps the speeds */
            double va = a[k] - a[k - nc], vb = b[k + nc] - b[k], n = (double)(f1 - f0);
            ch[k] = a[k] * (2 * u * u * u - 3 * u * u + 1) + va * n * (u * u * u - 2 * u * u + u) +
                    b[k] * (-2 * u * u * u + 3 * u * u) + vb * n * (u * u * u - u * u);
        }
        ch[1] = a[1] + u * (b[1] - a[1]) + 0.5 * GRAVITY * t * (T - t);
    }
}

/* ---- output -------------------------------------------------------------- */

static FILE *open_out(const char *dir, const char *name, char *path, size_t size)
{
    snprintf(path, size, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        exit(1);
    }
    return f;
}

static void close_out(FILE *f, const char *path)
{
    if (ferror(f) | fclose(f)) {
        perror(path);
        exit(1);
    }
}

static void write_amc(const gen *g, const char *dir, const char *name, const char *what,
                      const double *frames, long n)
{
    char path[4096];
    FILE *f = open_out(dir, name, path, sizeof path);
    fprintf(f, "#!OML:ASF sample.asf\n# %s, generated by tools/gen-sample.c (amcik)\n"
               ":FULLY-SPECIFIED\n:DEGREES\n", what);
    for (long i = 0; i < n; i++) {
        const double *ch = frames + i * g->sk.n_channels;
        fprintf(f, "%ld\n", i + 1);
        for (int k = 0; k < NKEYS(amc_order); k++) {
            const amcik_bone *b = &g->sk.bones[bone(&g->sk, amc_order[k])];
            fprintf(f, "%s", b->name);
            for (int c = 0; c < b->n_dof; c++)
                fprintf(f, " %.6g", clean(ch[b->chan_offset + c]));
            fprintf(f, "\n");
        }
    }
    close_out(f, path);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gen-sample DIR  (writes DIR/sample.asf, walk.amc, reach.amc, "
                        "jump.amc)\n");
        return 2;
    }
    gen g;
    amcik_error err;
    char path[4096];
    build_skeleton(&g.sk);
    if (amcik_pose_init(&g.pose, &g.sk, &err) != AMCIK_OK)
        die(err.msg);
    FILE *f = open_out(argv[1], "sample.asf", path, sizeof path);
    write_asf(f, &g.sk);
    close_out(f, path);

    double *frames = calloc((size_t)WALK_FRAMES * (size_t)g.sk.n_channels, sizeof *frames);
    if (!frames)
        die("out of memory");
    walk(&g, frames);
    write_amc(&g, argv[1], "walk.amc", "a walk, 3 s at 120 fps", frames, WALK_FRAMES);
    memset(frames, 0, (size_t)WALK_FRAMES * (size_t)g.sk.n_channels * sizeof *frames);
    reach(&g, frames);
    write_amc(&g, argv[1], "reach.amc", "standing, the right arm reaches forward and up",
              frames, REACH_FRAMES);
    memset(frames, 0, (size_t)WALK_FRAMES * (size_t)g.sk.n_channels * sizeof *frames);
    jump(&g, frames);
    write_amc(&g, argv[1], "jump.amc", "a vertical jump", frames, JUMP_FRAMES);

    free(frames);
    amcik_pose_release(&g.pose);
    amcik_skeleton_release(&g.sk);
    return 0;
}
