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
#include "amcik/fk.h"
#include "amcik/rot.h"

#include <math.h>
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
    free(p->t);
    free(p->root_mask);
    free(p->weight);
    amcik_plan_init(p);
}

int amcik_plan_alloc(amcik_plan *p, int n_eff, long n_frames, int n_channels, amcik_error *err)
{
    amcik_plan_init(p);
    p->eff = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof *p->eff);
    p->t = calloc((size_t)(n_eff > 0 ? n_eff : 1) * (size_t)(n_frames > 0 ? n_frames : 1), sizeof *p->t);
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

/* The source position of every constraint's effector point and rotation, per frame. */
static int source_effectors(const amcik_skeleton *sk, const amcik_script *sc, const int *map,
                            const amcik_motion *src, double *pos, double *R, amcik_error *err)
{
    amcik_pose pose;
    if (amcik_pose_init(&pose, sk, err) != AMCIK_OK)
        return AMCIK_E_NOMEM;
    double scale = amcik_motion_angle_scale(src);
    int nc = sc->n_constraints;
    for (long f = 0; f < src->n_frames; f++) {
        amcik_fk(sk, amcik_motion_frame(src, f), scale, &pose);
        for (int i = 0; i < nc; i++) {
            const amcik_constraint *c = &sc->constraints[i];
            int b = map ? map[c->effector] : c->effector;
            const double *G = pose.G + 9 * b, *e = pose.end + 3 * b;
            double off[3] = {
                G[0] * c->effector_offset[0] + G[1] * c->effector_offset[1] + G[2] * c->effector_offset[2],
                G[3] * c->effector_offset[0] + G[4] * c->effector_offset[1] + G[5] * c->effector_offset[2],
                G[6] * c->effector_offset[0] + G[7] * c->effector_offset[1] + G[8] * c->effector_offset[2]};
            double *p = pos + 3 * ((size_t)f * nc + i);
            for (int d = 0; d < 3; d++)
                p[d] = e[d] + off[d];
            memcpy(R + 9 * ((size_t)f * nc + i), G, 9 * sizeof(double));
        }
    }
    amcik_pose_release(&pose);
    return AMCIK_OK;
}

/* Targets of constraint i over one range [f0, f1] of frame indices. */
static void range_targets(const amcik_constraint *c, int i, int nc, const amcik_motion *src,
                          const double *pos, long f0, long f1, amcik_plan_target *t)
{
    double pin[3] = {0, 0, 0};
    if (c->kind == AMCIK_TARGET_PIN) {
        if (c->pin_mean) {
            for (long f = f0; f <= f1; f++)
                for (int d = 0; d < 3; d++)
                    pin[d] += pos[3 * ((size_t)f * nc + i) + d];
            for (int d = 0; d < 3; d++)
                pin[d] /= (double)(f1 - f0 + 1);
        } else {
            memcpy(pin, pos + 3 * ((size_t)f0 * nc + i), sizeof pin);
        }
    }
    for (long f = f0; f <= f1; f++) {
        amcik_plan_target *tt = &t[(size_t)f * nc + i];
        const double *sp = pos + 3 * ((size_t)f * nc + i);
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
            keys_at(c, (double)src->frame_number[f], goal);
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
            if (f1 < src->n_frames - 1)
                w = fmin(w, smoothstep((double)(f1 - f + 1) / b));
        }
        for (int d = 0; d < 3; d++)
            tt->pos[d] = sp[d] + w * (goal[d] - sp[d]);
        tt->active = 1;
    }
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
    const amcik_bone *root = &sk->bones[0];
    for (int d = 0; d < root->n_dof; d++) {
        int ch = root->dof[d];
        if ((ch <= AMCIK_CH_TZ && sc->root_translate[ch]) ||
            (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ && sc->root_rotate))
            p->root_mask[root->chan_offset + d] = 1;
    }
    if (nc == 0)
        return AMCIK_OK;
    /* Targets are computed per constraint (stride nc) and then placed at
     * plan slot first + i (stride ne). */
    size_t n = (size_t)(src->n_frames > 0 ? src->n_frames : 1) * (size_t)nc;
    double *pos = malloc(n * 3 * sizeof *pos), *R = malloc(n * 9 * sizeof *R);
    amcik_plan_target *t = calloc(n, sizeof *t);
    int rc = AMCIK_OK;
    if (!pos || !R || !t)
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    if (rc == AMCIK_OK)
        rc = source_effectors(sk, sc, bone_map, src, pos, R, err);
    for (int i = 0; i < nc && rc == AMCIK_OK; i++) {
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
        long f = 0;
        while (f < src->n_frames) {
            if (!frame_selected(&c->frames, src->frame_number[f])) {
                f++;
                continue;
            }
            long f1 = f;
            while (f1 + 1 < src->n_frames && frame_selected(&c->frames, src->frame_number[f1 + 1]))
                f1++;
            range_targets(c, i, nc, src, pos, f, f1, t);
            f = f1 + 1;
        }
        for (f = 0; f < src->n_frames && rc == AMCIK_OK; f++) {
            amcik_plan_target *dst = &p->t[(size_t)f * ne + first + i];
            *dst = t[(size_t)f * nc + i];
            memcpy(dst->R, R + 9 * ((size_t)f * nc + i), 9 * sizeof(double));
            /* Every figure of the solve must be a number a file can hold. */
            if (dst->active && !(isfinite(dst->pos[0]) && isfinite(dst->pos[1]) && isfinite(dst->pos[2])))
                rc = amcik_fail(err, AMCIK_E_DATA, sc->path, c->line, c->column,
                                "constraint '%s': its target in frame %ld is not a finite point "
                                "(the numbers carry it past 1.8e308)", c->name, src->frame_number[f]);
        }
    }
    free(pos);
    free(R);
    free(t);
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

void amcik_plan_floor_targets(amcik_plan *p)
{
    for (int a = 0; a < p->n_eff; a++) {
        const amcik_plan_effector *fl = &p->eff[a];
        if (!fl->above)
            continue;
        for (int i = 0; i < p->n_eff; i++) {
            const amcik_plan_effector *e = &p->eff[i];
            if (e->above || e->bone != fl->bone || memcmp(e->point, fl->point, sizeof e->point) != 0)
                continue;
            for (long f = 0; f < p->n_frames; f++) {
                amcik_plan_target *t = &p->t[(size_t)f * p->n_eff + i];
                if (t->active && p->t[(size_t)f * p->n_eff + a].active && t->pos[1] < fl->floor)
                    t->pos[1] = fl->floor;
            }
        }
    }
}
