/*
 * plan.c - what a constraint script asks of every frame: the effector
 * targets of amcik_plan (solve.h), computed from the source motion before any
 * solving, so that the solve itself is frame-independent and parallel.
 *
 * Per constraint, over the frames of its selection (maximal runs of
 * consecutive selected frames are its "ranges"):
 *   pin       the source effector at the first frame of each range (first),
 *             or its mean over the range (mean), held for the whole range
 *   position  the fixed point given
 *   offset    the source effector of the frame plus the offset
 *   keys      piecewise linear, or a C1 cubic Hermite spline whose tangents
 *             are the centred differences of the keys (Catmull-Rom for
 *             unevenly spaced keys; one-sided at the ends), held constant
 *             before the first and after the last key
 *   above     y >= floor, decided per frame by the solver after the other
 *             targets are met (solve.c)
 * orientation: source adds the source's global rotation of the effector bone.
 * A floor is a hard limit: where another target of the same effector point
 * lies below a floor active in the same frame (a pin set down where the
 * capture sank into the ground), it is lifted onto the floor rather than
 * left to fight it (amcik_plan_floor_targets).
 * blend: N eases the target from the source position over the first and the
 * last N frames of a range, with a smoothstep weight, so that switching a
 * constraint on or off does not make the output jump; a range that starts at
 * the first frame of the motion (or ends at its last) is not eased there,
 * since nothing switches.
 * The plan also carries the weight (1 - stiffness) of every channel: the
 * script's stiffness of its bone, else the anatomical default of the bone's
 * name (anatomy.h).
 * A `frames: contacts` constraint needs its frames found in the motion
 * first (amcik_script_resolve_contacts, contacts.h): each contact is then
 * one range, pinned and blended on its own.
 */
#include "amcik/solve.h"
#include "amcik/anatomy.h"
#include "amcik/bigmem.h"
#include "amcik/fk.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void amcik_plan_init(amcik_plan *p)
{
    memset(p, 0, sizeof *p);
    amcik_ik_options_default(&p->opts);
    p->velocity_prior = AMCIK_VELOCITY_PRIOR_DEFAULT;
    p->opts.max_step = AMCIK_MAX_JUMP_DEFAULT * (AMCIK_PI / 180.0);
    p->coherence = AMCIK_COHERENCE_DEFAULT;
    p->coherence_passes = AMCIK_COHERENCE_PASSES_DEFAULT;
}

void amcik_plan_release(amcik_plan *p)
{
    if (!p)
        return;
    for (int i = 0; i < p->n_eff; i++)
        free(p->eff[i].chain);
    free(p->eff);
    amcik_big_free(p->t, p->t_map);
    free(p->root_mask);
    free(p->weight);
    amcik_plan_init(p);
}

int amcik_plan_alloc(amcik_plan *p, int n_eff, long n_frames, int n_channels, amcik_error *err)
{
    amcik_plan_init(p);
    p->eff = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof *p->eff);
    size_t nt = (size_t)(n_eff > 0 ? n_eff : 1) * (size_t)(n_frames > 0 ? n_frames : 1);
    p->t_map = nt <= SIZE_MAX / sizeof *p->t ? nt * sizeof *p->t : 0;
    p->t = p->t_map ? amcik_big_alloc(p->t_map) : NULL;
    p->root_mask = calloc((size_t)(n_channels > 0 ? n_channels : 1), 1);
    p->weight = malloc((size_t)(n_channels > 0 ? n_channels : 1) * sizeof *p->weight);
    int ok = p->eff && p->t && p->root_mask && p->weight;
    for (int c = 0; ok && c < n_channels; c++)
        p->weight[c] = 1.0;
    if (ok) {
        p->n_eff = n_eff;
        for (int i = 0; i < n_eff && ok; i++) {
            p->eff[i].weight = 1.0;
            p->eff[i].chain = calloc((size_t)(n_channels > 0 ? n_channels : 1), 1);
            ok = p->eff[i].chain != NULL;
        }
    }
    p->n_frames = n_frames;
    if (!ok) {
        amcik_plan_release(p);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}

static double smoothstep(double x)
{
    x = x < 0 ? 0 : (x > 1 ? 1 : x);
    return x * x * (3 - 2 * x);
}

static void keys_at(const amcik_constraint *c, double t, double out[3])
{
    const amcik_key *k = c->keys;
    int n = c->n_keys;
    if (n == 1 || t <= (double)k[0].frame) {
        memcpy(out, k[0].position, 3 * sizeof(double));
        return;
    }
    if (t >= (double)k[n - 1].frame) {
        memcpy(out, k[n - 1].position, 3 * sizeof(double));
        return;
    }
    int i = 0;
    while (t > (double)k[i + 1].frame)
        i++;
    double t0 = (double)k[i].frame, t1 = (double)k[i + 1].frame, h = t1 - t0;
    double s = (t - t0) / h;
    for (int d = 0; d < 3; d++) {
        double p0 = k[i].position[d], p1 = k[i + 1].position[d];
        if (!c->smooth) {
            out[d] = p0 + s * (p1 - p0);
            continue;
        }
        double m0 = i > 0 ? (p1 - k[i - 1].position[d]) / (t1 - (double)k[i - 1].frame) : (p1 - p0) / h;
        double m1 = i + 2 < n ? (k[i + 2].position[d] - p0) / ((double)k[i + 2].frame - t0)
                              : (p1 - p0) / h;
        double s2 = s * s, s3 = s2 * s;
        out[d] = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0 +
                 (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * m1;
    }
}

static int frame_selected(const amcik_frameset *fs, long num)
{
    return fs->all || amcik_frameset_contains(fs, num);
}

/* Chain channels: every dof of the chain bones except the root's (the root
 * moves only through the script's root: section). */
static void chain_mask(const amcik_skeleton *sk, const amcik_constraint *c, const int *map,
                       unsigned char *mask)
{
    for (int k = 0; k < c->n_chain; k++) {
        int b = map ? map[c->chain[k]] : c->chain[k];
        if (b == 0)
            continue;
        for (int d = 0; d < sk->bones[b].n_dof; d++)
            mask[sk->bones[b].chan_offset + d] = 1;
    }
}

/* The source position of a constraint's effector point in a posed frame,
 * and the effector bone's global rotation. */
static const double *source_point(const amcik_pose *pose, const amcik_constraint *c, int b,
                                  double p[3])
{
    const double *G = pose->G + 9 * b, *e = pose->end + 3 * b;
    double off[3] = {
        G[0] * c->effector_offset[0] + G[1] * c->effector_offset[1] + G[2] * c->effector_offset[2],
        G[3] * c->effector_offset[0] + G[4] * c->effector_offset[1] + G[5] * c->effector_offset[2],
        G[6] * c->effector_offset[0] + G[7] * c->effector_offset[1] + G[8] * c->effector_offset[2]};
    for (int d = 0; d < 3; d++)
        p[d] = e[d] + off[d];
    return G;
}

/* The target of constraint c at frame f (clip index; AMC frame number num)
 * of its range [f0, f1], sp the source's effector point there. */
static void frame_target(const amcik_constraint *c, long f, long num, long f0, long f1, long n_frames,
                         const double pin[3], const double sp[3], amcik_plan_target *tt)
{
    double goal[3];
    switch (c->kind) {
    case AMCIK_TARGET_PIN:
        memcpy(goal, pin, sizeof goal);
        break;
    case AMCIK_TARGET_POSITION:
        memcpy(goal, c->position, sizeof goal);
        break;
    case AMCIK_TARGET_OFFSET:
        for (int d = 0; d < 3; d++)
            goal[d] = sp[d] + c->offset[d];
        break;
    case AMCIK_TARGET_KEYS:
        keys_at(c, (double)num, goal);
        break;
    default:   /* above: the solver clamps the solved pose */
        memcpy(goal, sp, sizeof goal);
        goal[1] = c->above;
        break;
    }
    double w = 1.0;
    if (c->blend > 0 && c->kind != AMCIK_TARGET_ABOVE) {
        double b = (double)c->blend + 1.0;
        if (f0 > 0)
            w = fmin(w, smoothstep((double)(f - f0 + 1) / b));
        if (f1 < n_frames - 1)
            w = fmin(w, smoothstep((double)(f1 - f + 1) / b));
    }
    for (int d = 0; d < 3; d++)
        tt->pos[d] = sp[d] + w * (goal[d] - sp[d]);
    tt->active = 1;
}

void amcik_plan_ranges_release(amcik_plan_ranges *r)
{
    if (!r)
        return;
    free(r->first);
    free(r->f0);
    free(r->f1);
    free(r->pin);
    memset(r, 0, sizeof *r);
}

int amcik_plan_ranges_init(amcik_plan_ranges *r, const amcik_script *sc, const amcik_motion *clip,
                           amcik_error *err)
{
    memset(r, 0, sizeof *r);
    int nc = sc->n_constraints;
    long n = clip->n_frames, count = 0, cap = 16;
    r->n = nc;
    r->n_frames = n;
    r->first = malloc(((size_t)nc + 1) * sizeof *r->first);
    r->f0 = malloc((size_t)cap * sizeof *r->f0);
    r->f1 = malloc((size_t)cap * sizeof *r->f1);
    int ok = r->first && r->f0 && r->f1;
    for (int i = 0; i < nc && ok; i++) {
        const amcik_frameset *fs = &sc->constraints[i].frames;
        r->first[i] = count;
        long f = 0;
        while (f < n && ok) {
            if (!frame_selected(fs, clip->frame_number[f])) {
                f++;
                continue;
            }
            long f1 = f;
            while (f1 + 1 < n && frame_selected(fs, clip->frame_number[f1 + 1]))
                f1++;
            if (count == cap) {
                long *a = realloc(r->f0, (size_t)cap * 2 * sizeof *a);
                long *b = a ? realloc(r->f1, (size_t)cap * 2 * sizeof *b) : NULL;
                if (a)
                    r->f0 = a;
                if (b)
                    r->f1 = b;
                ok = a && b;
                cap *= 2;
            }
            if (ok) {
                r->f0[count] = f;
                r->f1[count] = f1;
                count++;
            }
            f = f1 + 1;
        }
    }
    if (ok) {
        r->first[nc] = count;
        ok = (r->pin = calloc((size_t)(count > 0 ? count : 1) * 3, sizeof *r->pin)) != NULL;
    }
    if (!ok) {
        amcik_plan_ranges_release(r);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}

int amcik_plan_ranges_pins(const amcik_plan_ranges *r, const amcik_script *sc)
{
    for (int i = 0; i < r->n; i++)
        if (sc->constraints[i].kind == AMCIK_TARGET_PIN && r->first[i + 1] > r->first[i])
            return 1;
    return 0;
}

/* The range of constraint i holding frame f at or after range k, or -1;
 * k moves on to it (frames asked in increasing order walk the ranges once). */
static long range_of(const amcik_plan_ranges *r, int i, long f, long *k)
{
    while (*k < r->first[i + 1] && r->f1[*k] < f)
        (*k)++;
    return *k < r->first[i + 1] && r->f0[*k] <= f ? *k : -1;
}

/* The first range of constraint i that ends at or after frame f. */
static long first_range(const amcik_plan_ranges *r, int i, long f)
{
    long lo = r->first[i], hi = r->first[i + 1];
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        if (r->f1[mid] < f)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* The bones a script's source points need: those from the root to every
 * constraint's effector, parents first (into order, n_bones room; returns
 * how many).  Posed alone with amcik_fk_bone() they get the bits amcik_fk()
 * gives them, for a third fewer bones on a CMU skeleton with four limbs'
 * effectors. */
static int source_bones(const amcik_skeleton *sk, const amcik_script *sc, const int *bone_map,
                        int *order)
{
    unsigned char mbuf[256], *mark = sk->n_bones <= 256 ? mbuf : calloc((size_t)sk->n_bones, 1);
    if (!mark) {
        for (int k = 0; k < sk->n_bones; k++)
            order[k] = sk->topo[k];
        return sk->n_bones;
    }
    memset(mark, 0, (size_t)sk->n_bones);
    for (int i = 0; i < sc->n_constraints; i++)
        for (int b = bone_map ? bone_map[sc->constraints[i].effector] : sc->constraints[i].effector;
             b >= 0 && !mark[b]; b = sk->bones[b].parent)
            mark[b] = 1;
    int n = 0;
    for (int k = 0; k < sk->n_bones; k++)
        if (mark[sk->topo[k]])
            order[n++] = sk->topo[k];
    if (mark != mbuf)
        free(mark);
    return n;
}

/* Poses the source bones; G only at the constraints' effectors, the one
 * place source_point() reads it. */
static void pose_source(const amcik_skeleton *sk, const amcik_script *sc, const int *bone_map,
                        const int *order, int n, const double *chan, double scale,
                        amcik_pose *pose)
{
    for (int k = 0; k < n; k++)
        amcik_fk_bone_local(sk, order[k], chan, scale, pose, NULL);
    for (int i = 0; i < sc->n_constraints; i++)
        amcik_fk_bone_global(sk, bone_map ? bone_map[sc->constraints[i].effector]
                                          : sc->constraints[i].effector, pose);
}

/* The scratch of a pass over frames: each constraint's current range (k,
 * r->n) and the source bones to pose (order, sk->n_bones), on the stack
 * for the usual sizes; 0, or -1 when the heap has no room. */
typedef struct scratch {
    long *k, kbuf[64];
    int *order, obuf[256];
} scratch;

static void scratch_put(scratch *w)
{
    if (w->k != w->kbuf)
        free(w->k);
    if (w->order != w->obuf)
        free(w->order);
}

static int scratch_get(scratch *w, const amcik_plan_ranges *r, const amcik_skeleton *sk)
{
    w->k = r->n <= 64 ? w->kbuf : malloc((size_t)r->n * sizeof *w->k);
    w->order = sk->n_bones <= 256 ? w->obuf : malloc((size_t)sk->n_bones * sizeof *w->order);
    if (w->k && w->order)
        return 0;
    scratch_put(w);
    return -1;
}

int amcik_plan_ranges_gather(amcik_plan_ranges *r, const amcik_skeleton *sk,
                             const amcik_script *sc, const int *bone_map, const amcik_motion *win,
                             long base, long a, long b, amcik_pose *pose, amcik_error *err)
{
    double scale = amcik_motion_angle_scale(win);
    scratch w;
    if (scratch_get(&w, r, sk))
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    long *k = w.k;
    int *order = w.order;
    int n_order = source_bones(sk, sc, bone_map, order);
    for (int i = 0; i < r->n; i++)
        k[i] = first_range(r, i, a);
    for (long f = a; f < b; f++) {
        int posed = 0;
        for (int i = 0; i < r->n; i++) {
            const amcik_constraint *c = &sc->constraints[i];
            long q;
            if (c->kind != AMCIK_TARGET_PIN || (q = range_of(r, i, f, &k[i])) < 0 ||
                (!c->pin_mean && f != r->f0[q]))
                continue;
            if (!posed)
                pose_source(sk, sc, bone_map, order, n_order, amcik_motion_frame(win, f - base),
                            scale, pose);
            posed = 1;
            double p[3];
            source_point(pose, c, bone_map ? bone_map[c->effector] : c->effector, p);
            for (int d = 0; d < 3; d++)
                r->pin[3 * q + d] = c->pin_mean ? r->pin[3 * q + d] + p[d] : p[d];
        }
    }
    scratch_put(&w);
    return AMCIK_OK;
}

void amcik_plan_ranges_finish(amcik_plan_ranges *r, const amcik_script *sc)
{
    for (int i = 0; i < r->n; i++) {
        const amcik_constraint *c = &sc->constraints[i];
        if (c->kind != AMCIK_TARGET_PIN || !c->pin_mean)
            continue;
        for (long q = r->first[i]; q < r->first[i + 1]; q++)
            for (int d = 0; d < 3; d++)
                r->pin[3 * q + d] /= (double)(r->f1[q] - r->f0[q] + 1);
    }
}

void amcik_plan_targets(const amcik_plan_ranges *r, int first, int ne, const amcik_skeleton *sk,
                        const amcik_script *sc, const int *bone_map, const amcik_motion *win,
                        long base, long a, long b, amcik_plan_target *t, amcik_pose *pose,
                        int *bad_eff, long *bad_frame)
{
    double scale = amcik_motion_angle_scale(win);
    *bad_eff = -1;
    *bad_frame = -1;
    scratch w;
    if (scratch_get(&w, r, sk)) {
        *bad_eff = -2;
        return;
    }
    long *k = w.k;
    int *order = w.order;
    int n_order = source_bones(sk, sc, bone_map, order);
    for (int i = 0; i < r->n; i++)
        k[i] = first_range(r, i, a);
    for (long f = a; f < b; f++) {
        pose_source(sk, sc, bone_map, order, n_order, amcik_motion_frame(win, f - base), scale,
                    pose);
        long num = win->frame_number[f - base];
        for (int i = 0; i < r->n; i++) {
            const amcik_constraint *c = &sc->constraints[i];
            amcik_plan_target *tt = &t[(size_t)(f - a) * (size_t)ne + (size_t)(first + i)];
            double sp[3];
            const double *G = source_point(pose, c, bone_map ? bone_map[c->effector] : c->effector,
                                           sp);
            long q = range_of(r, i, f, &k[i]);
            memset(tt, 0, sizeof *tt);
            memcpy(tt->src, sp, sizeof tt->src);
            tt->src_known = 1;
            if (q >= 0)
                frame_target(c, f, num, r->f0[q], r->f1[q], r->n_frames, r->pin + 3 * q, sp, tt);
            memcpy(tt->R, G, 9 * sizeof(double));
            /* Every figure of the solve must be a number a file can hold. */
            if (tt->active && !(isfinite(tt->pos[0]) && isfinite(tt->pos[1]) && isfinite(tt->pos[2])) &&
                (*bad_eff < 0 || i < *bad_eff)) {
                *bad_eff = i;
                *bad_frame = f;
            }
        }
    }
    scratch_put(&w);
}

int amcik_plan_target_error(const amcik_script *sc, const amcik_motion *clip, int eff, long frame,
                            amcik_error *err)
{
    const amcik_constraint *c = &sc->constraints[eff];
    return amcik_fail(err, AMCIK_E_DATA, sc->path, c->line, c->column,
                      "constraint '%s': its target in frame %ld is not a finite point "
                      "(the numbers carry it past 1.8e308)", c->name, clip->frame_number[frame]);
}

void amcik_plan_set_solver(amcik_plan *p, const amcik_solver_opts *so)
{
    p->opts.method = so->method == AMCIK_METHOD_PINV  ? AMCIK_LSQ_PINV
                     : so->method == AMCIK_METHOD_DLS ? AMCIK_LSQ_DLS
                                                      : AMCIK_LSQ_SDLS;
    p->opts.tolerance = so->tolerance;
    p->opts.orientation_tolerance = so->orientation_tolerance * (AMCIK_PI / 180.0);
    p->opts.max_iterations = so->max_iterations;
    p->opts.damping = so->damping;
    p->opts.joint_limits = so->joint_limits;
    p->opts.stay_close = so->stay_close;
    p->velocity_prior = so->velocity_prior;
    p->opts.max_step = so->max_jump * (AMCIK_PI / 180.0);
    p->coherence = so->coherence;
    p->coherence_passes = so->coherence_passes;
}

void amcik_plan_set_stiffness(amcik_plan *p, const amcik_solver_opts *so, const amcik_skeleton *sk,
                              const int *bone_map)
{
    for (int b = 0; b < sk->n_bones; b++) {
        double st = so->stiffness_anatomy ? amcik_anatomy_stiffness(sk->bones[b].name)
                                          : so->stiffness_all;
        for (int i = 0; i < so->n_stiffness; i++)
            if ((bone_map ? bone_map[so->stiffness_bone[i]] : so->stiffness_bone[i]) == b)
                st = so->stiffness_value[i];
        for (int k = 0; k < sk->bones[b].n_dof; k++)
            p->weight[sk->bones[b].chan_offset + k] = 1.0 - st;
    }
}

void amcik_plan_script_effectors(amcik_plan *p, int first, const amcik_skeleton *sk,
                                 const amcik_script *sc, const int *bone_map)
{
    const amcik_bone *root = &sk->bones[0];
    for (int d = 0; d < root->n_dof; d++) {
        int ch = root->dof[d];
        if ((ch <= AMCIK_CH_TZ && sc->root_translate[ch]) ||
            (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ && sc->root_rotate))
            p->root_mask[root->chan_offset + d] = 1;
    }
    for (int i = 0; i < sc->n_constraints; i++) {
        const amcik_constraint *c = &sc->constraints[i];
        amcik_plan_effector *e = &p->eff[first + i];
        snprintf(e->name, sizeof e->name, "%s", c->name);
        e->bone = bone_map ? bone_map[c->effector] : c->effector;
        memcpy(e->point, c->effector_offset, sizeof e->point);
        e->orientation = c->orientation_source;
        e->weight = c->weight;
        e->above = c->kind == AMCIK_TARGET_ABOVE;
        e->floor = c->above;
        chain_mask(sk, c, bone_map, e->chain);
    }
}

int amcik_plan_add_script(amcik_plan *p, int first, const amcik_skeleton *sk,
                          const amcik_script *sc, const int *bone_map, const amcik_motion *src,
                          amcik_error *err)
{
    int nc = sc->n_constraints, ne = p->n_eff;
    if (first < 0 || first + nc > ne || p->n_frames != src->n_frames) {
        amcik_plan_release(p);
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "plan of %d effectors over %ld frames has no room for %d constraints at %d",
                          ne, p->n_frames, nc, first);
    }
    for (int i = 0; i < nc; i++)
        if (sc->constraints[i].frames_contacts && !sc->contacts_resolved) {
            amcik_plan_release(p);
            return amcik_fail(err, AMCIK_E_ARG, sc->path, sc->constraints[i].line,
                              sc->constraints[i].column,
                              "constraint '%s': its 'frames: contacts' must be found in the "
                              "motion first (amcik_script_resolve_contacts)",
                              sc->constraints[i].name);
        }
    amcik_plan_script_effectors(p, first, sk, sc, bone_map);
    if (nc == 0)
        return AMCIK_OK;
    amcik_plan_ranges r;
    amcik_pose pose;
    int rc = amcik_plan_ranges_init(&r, sc, src, err);
    if (rc == AMCIK_OK && (rc = amcik_pose_init(&pose, sk, err)) != AMCIK_OK)
        amcik_plan_ranges_release(&r);
    if (rc) {
        amcik_plan_release(p);
        return rc;
    }
    if (amcik_plan_ranges_pins(&r, sc)) {
        if ((rc = amcik_plan_ranges_gather(&r, sk, sc, bone_map, src, 0, 0, src->n_frames, &pose,
                                           err)) != AMCIK_OK) {
            amcik_pose_release(&pose);
            amcik_plan_ranges_release(&r);
            amcik_plan_release(p);
            return rc;
        }
        amcik_plan_ranges_finish(&r, sc);
    }
    int bad;
    long bad_frame;
    amcik_plan_targets(&r, first, ne, sk, sc, bone_map, src, 0, 0, src->n_frames, p->t, &pose, &bad,
                       &bad_frame);
    if (bad == -2)
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    else if (bad >= 0)
        rc = amcik_plan_target_error(sc, src, bad, bad_frame, err);
    amcik_pose_release(&pose);
    amcik_plan_ranges_release(&r);
    if (rc)
        amcik_plan_release(p);
    return rc;
}

int amcik_plan_from_script(amcik_plan *p, const amcik_skeleton *sk, const amcik_script *sc,
                           const amcik_motion *src, amcik_error *err)
{
    int rc = amcik_plan_alloc(p, sc->n_constraints, src->n_frames, sk->n_channels, err);
    if (rc)
        return rc;
    amcik_plan_set_solver(p, &sc->solver);
    amcik_plan_set_stiffness(p, &sc->solver, sk, NULL);
    rc = amcik_plan_add_script(p, 0, sk, sc, NULL, src, err);
    if (rc == AMCIK_OK)
        amcik_plan_floor_targets(p);
    return rc;
}

void amcik_plan_floor_frames(const amcik_plan *p, amcik_plan_target *t, long n_frames)
{
    for (int a = 0; a < p->n_eff; a++) {
        const amcik_plan_effector *fl = &p->eff[a];
        if (!fl->above)
            continue;
        for (int i = 0; i < p->n_eff; i++) {
            const amcik_plan_effector *e = &p->eff[i];
            if (e->above || e->bone != fl->bone || memcmp(e->point, fl->point, sizeof e->point) != 0)
                continue;
            for (long f = 0; f < n_frames; f++) {
                amcik_plan_target *tt = &t[(size_t)f * p->n_eff + i];
                if (tt->active && t[(size_t)f * p->n_eff + a].active && tt->pos[1] < fl->floor)
                    tt->pos[1] = fl->floor;
            }
        }
    }
}

void amcik_plan_floor_targets(amcik_plan *p)
{
    amcik_plan_floor_frames(p, p->t, p->n_frames);
}
