/*
 * solve.c - a plan solved over every frame (solve.h).
 *
 * Frames follow their predecessor (solve.h: the velocity prior and the
 * rate limit), so the clip is cut into fixed blocks that are handed out
 * whole to the run's threads (pool.h) through one atomic counter, each with
 * its own IK problem (whose workspace is sized once).  A block is solved
 * in order after its lead-in and on past its end (solved, not recorded);
 * each frame starts from its source plus velocity_prior times the
 * previous frame's correction, the IK's own solution before the settle
 * rounds it (rounding is no information to carry on), within the rate
 * limit of it.  Then the joins are mended in block order on this thread
 * (join_block(): solve.h).  Every frame's statistics rows have a fixed
 * place.  The output and the rows are therefore the same bytes for any
 * thread count.
 *
 * Windows: the frames a block reads and writes are addressed through an
 * amcik_solve_window (clip frame f is its frame f - base), and what its
 * join reads through its seam.  amcik_solve_run() has one window of every
 * frame and a seam per block; the engine calls let stream.c hold a few
 * blocks' windows at a time and run the very same sweeps and joins.
 *
 * A frame: the plan's active targets become effector targets, the union of
 * their chains (plus the root channels the script frees) may move, one
 * simultaneous solve.  Floors ("above") are checked on the solved pose and,
 * where an effector dips below, added as a target at the floor and the frame
 * is solved again from the same start, so a floor acts only where it would
 * be violated.
 *
 * Settling (solve.h): right after a frame's IK, in the same worker, its
 * solution is rounded line by line to the output's digits (a line whose
 * rounded values equal the source's, rounded the same way, stays the
 * source's line), and the rounded pose is posed again: where an effector
 * the IK called converged is now beyond the tolerance (or a rounded channel
 * the solver moved has left its allowed interval, or a floor the solve left
 * alone is now undercut by more than the tolerance), the frame's changed
 * lines get one more digit and are rounded again, up to 17 digits, which
 * give the IK's doubles back exactly and so always settle.  The rows are
 * computed from the settled pose.  Nothing of the unrounded motion is kept
 * beyond the frame.
 */
#include "amcik/solve.h"
#include "amcik/bigmem.h"
#include "amcik/num.h"
#include "amcik/rot.h"
#include "amcik/pool.h"

#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define FLOOR_SLACK 1e-9   /* below the floor by more than this counts as a violation */
#define COHERENCE_JUMP 1.0 /* degrees of extra change a frame that make a step rough */

typedef amcik_solve_window window;
typedef amcik_solve_seam seam;

typedef struct solve_job {
    const amcik_skeleton *sk;
    const amcik_plan *plan;
    const amcik_solve_options *o;
    long n_frames;             /* of the clip */
    int angle_rad;
    int precision;             /* the output's digits, 1..17 */
    int report;                /* this pass reports progress */
    long progress_before, progress_total;
    long block, lead_in;       /* the temporal scheme: amcik_solve_block(), _lead_in() */
    long overlap, n_blocks;    /* frames solved past a block's end, and crossfaded at a join */
    long head_len;             /* frames at a block's start a join may solve again */
    int n_var;                 /* the workers' variables */
    /* amcik_solve_run: every frame in one window, and a seam per block. */
    window *whole;
    seam *seams;
    const double *start;       /* n_frames * n_channels starting poses, or NULL: the source */
    const unsigned char *todo; /* n_frames: frames this pass solves, or NULL: every frame */
    atomic_long next;
    atomic_long done;
} solve_job;

typedef struct worker {
    solve_job *job;
    int index;
    amcik_ik_problem ik;
    double *chan;              /* n_channels: the IK's result, then the settled pose */
    double *sol;               /* n_channels: the IK's result while it is settled */
    double *wsrc;              /* n_channels: the source frame as written */
    double *pos_after;         /* n_eff * 3: effector positions of the settled pose */
    double *rot_after;         /* n_eff: orientation errors of the settled pose (radians) */
    unsigned char *changed;    /* n_bones: the settled line differs from the source's */
    unsigned char *use_above;  /* n_eff: floors acting in this frame */
    double *above_pos;         /* n_eff * 3: their targets */
    double *prior;             /* n_channels: the prior point and start of the frame */
    double *near;              /* n_channels: the centre of its rate limit */
    const double *blend;       /* a join's start for the frame, or NULL */
    double *start;             /* n_channels: a join's start */
    double *prev;              /* n_channels: the previous frame's IK solution ... */
    long prev_frame;           /* ... of this frame index, -1 when none */
    unsigned char *prev_on;    /* n_var: the variables it moved */
    long ik_frame;             /* the frame ik last solved in this block's (or join's) order,
                                  -1 when none: the next frame's may start from its bases */
    uint64_t *var_effs;        /* n_var, with at most 64 effectors (else NULL): bit i set where
                                  effector i's chain frees the variable */
} worker;

struct amcik_solve_engine {
    solve_job job;
    worker *ws;
    int n_workers;
};

/* Frame f's pieces in a window (f a clip frame inside it). */
static long at(const window *W, long f)
{
    return f - W->base;
}

static const double *src_frame(const window *W, long f)
{
    return amcik_motion_frame(W->src, at(W, f));
}

static const amcik_plan_target *target(const window *W, const amcik_plan *plan, long f, int i)
{
    return &W->t[(size_t)at(W, f) * (size_t)plan->n_eff + (size_t)i];
}

static int effector_in_range(const window *W, const amcik_plan *plan, long f, int i)
{
    return target(W, plan, f, i)->active;
}

static void set_targets(worker *w, const window *W, long f, const unsigned char *use_above,
                        const double *above_pos)
{
    const amcik_plan *plan = w->job->plan;
    amcik_ik_problem *ik = &w->ik;
    for (int i = 0; i < plan->n_eff; i++) {
        const amcik_plan_target *t = target(W, plan, f, i);
        amcik_ik_effector *e = &ik->eff[i];
        e->active = t->active && (!plan->eff[i].above || use_above[i]);
        if (plan->eff[i].above && use_above[i])
            memcpy(e->target, above_pos + 3 * i, 3 * sizeof(double));
        else
            memcpy(e->target, t->pos, sizeof e->target);
        memcpy(e->target_R, t->R, sizeof e->target_R);
    }
    /* A variable may move when an active effector's chain, or the root mask, frees it. */
    uint64_t act = 0;
    if (w->var_effs)
        for (int i = 0; i < plan->n_eff; i++)
            act |= (uint64_t)(ik->eff[i].active != 0) << i;
    for (int j = 0; j < ik->n_var; j++) {
        int c = ik->var_chan[j], on = plan->root_mask[c];
        if (w->var_effs)
            on = on ? on : (w->var_effs[j] & act) != 0;
        else
            for (int i = 0; i < plan->n_eff && !on; i++)
                on = ik->eff[i].active && plan->eff[i].chain[c];
        ik->var_on[j] = (unsigned char)on;
    }
}

/* The frame's start: the source, a coherence pass's start, or the prior
 * point src + velocity_prior * (prev - src_prev) on the variables; and
 * where there is a previous frame, *near = src + (prev - src_prev), the
 * centre of the rate limit (NULL otherwise), NaN for the variables the
 * previous frame left at their source: a chain that a constraint switches
 * on starts where the script says (blend eases it), not at a rate. */
static const double *frame_start(worker *w, const window *W, long f, const double **near)
{
    const solve_job *job = w->job;
    size_t nc = (size_t)job->sk->n_channels;
    *near = NULL;
    if (job->start)
        return job->start + (size_t)f * nc;
    if (w->prev_frame < 0 || w->prev_frame != f - 1)
        return w->blend;
    const double *src = src_frame(W, f), *src0 = src_frame(W, f - 1);
    double g = job->plan->velocity_prior;
    double half_box = job->plan->opts.max_step > 0 ? 0.5 * job->plan->opts.max_step / w->ik.angle_scale
                                                   : HUGE_VAL;
    for (int j = 0; j < w->ik.n_var; j++) {
        int c = w->ik.var_chan[j], kind = w->ik.var_kind[j];
        double d = w->prev[c] - src0[c], decay = (1 - g) * d;
        /* The prior's return to the source is at most half the rate box a
         * frame, so the start stays inside the box with room on both
         * sides: a start on the box's edge (a large correction decaying by
         * more than max_jump) made consecutive frames take turns between
         * the channels of a redundant chain, a zigzag of a few degrees
         * that the jump figure cannot see. */
        if (w->prev_on[j] && kind >= AMCIK_CH_RX && kind <= AMCIK_CH_RZ && fabs(decay) > half_box)
            decay = copysign(half_box, decay);
        w->near[c] = w->prev_on[j] ? src[c] + d : NAN;
        w->prior[c] = src[c] + d - decay;
    }
    *near = w->near;
    return w->blend ? w->blend : g > 0 ? w->prior : NULL;
}

/* The IK of frame f into w->chan, from the bases of the frame before (or
 * of f itself) when ik solved that last, in an order fixed by the blocks. */
static const amcik_ik_result *ik_solve(worker *w, long f, const double *src, const double *start,
                                       const double *near)
{
    const amcik_ik_options *o = &w->job->plan->opts;
    int next = w->ik_frame >= 0 && (w->ik_frame == f - 1 || w->ik_frame == f);
    w->ik_frame = f;
    return next ? amcik_ik_solve_next(&w->ik, src, start, near, w->chan, o)
                : amcik_ik_solve_near(&w->ik, src, start, near, w->chan, o);
}

/* Solves frame f into w->chan; returns 0 when nothing was active. */
static int solve_frame(worker *w, const window *W, long f, const amcik_ik_result **res,
                       unsigned char *use_above, double *above_pos)
{
    const amcik_plan *plan = w->job->plan;
    const double *src = src_frame(W, f);
    int n_eff = plan->n_eff, any = 0, any_above = 0;
    for (int i = 0; i < n_eff; i++) {
        use_above[i] = 0;
        if (!effector_in_range(W, plan, f, i))
            continue;
        if (plan->eff[i].above)
            any_above = 1;
        else
            any = 1;
    }
    if (!any && !any_above)
        return 0;
    const double *near, *start = frame_start(w, W, f, &near);
    memcpy(w->chan, src, (size_t)w->job->sk->n_channels * sizeof(double));
    *res = NULL;
    if (any) {
        set_targets(w, W, f, use_above, above_pos);
        *res = ik_solve(w, f, src, start, near);
    }
    if (!any_above)
        return 1;
    int again = 0;
    amcik_ik_effector_positions(&w->ik, w->chan, w->pos_after);
    for (int i = 0; i < n_eff; i++) {
        if (!plan->eff[i].above || !effector_in_range(W, plan, f, i))
            continue;
        double *p = above_pos + 3 * i;
        memcpy(p, w->pos_after + 3 * i, 3 * sizeof(double));
        if (p[1] < plan->eff[i].floor - FLOOR_SLACK) {
            p[1] = plan->eff[i].floor;
            use_above[i] = 1;
            again = 1;
        }
    }
    if (!again)
        return any;
    set_targets(w, W, f, use_above, above_pos);
    *res = ik_solve(w, f, src, start, near);
    return 1;
}

/* fmin and fmax for the hot loops below, without the call: NaN is the
 * missing value as there (which zero a mixed pair of signed zeros gives
 * does not matter to the comparisons they feed). */
static double min_num(double a, double b)
{
    return b < a || a != a ? b : a;
}

static double max_num(double a, double b)
{
    return b > a || a != a ? b : a;
}

/* The IK's solution w->sol rounded to digits, into w->chan, line by line
 * (amcik_motion_round_line: the source's line where rounding both gives
 * the same, changed[b] = 0).  Returns 0 when a rounded channel the solver
 * moved left its allowed interval [min(lo, source), max(hi, source)]. */
static int round_pose(worker *w, const window *W, long f, int digits)
{
    const solve_job *job = w->job;
    const amcik_skeleton *sk = job->sk;
    for (int b = 0; b < sk->n_bones; b++) {
        int off = sk->bones[b].chan_offset;
        w->changed[b] = sk->bones[b].n_dof &&
                        amcik_motion_round_line(W->src, sk, at(W, f), b, w->sol + off, digits,
                                                job->precision, w->chan + off);
    }
    const amcik_ik_problem *ik = &w->ik;
    if (!job->plan->opts.joint_limits)
        return 1;
    const double *src = src_frame(W, f);
    for (int j = 0; j < ik->n_var; j++) {
        int ch = ik->var_chan[j];
        if (!ik->var_on[j] || !w->changed[ik->var_bone[j]] || w->chan[ch] == w->sol[ch])
            continue;
        if (w->chan[ch] < min_num(ik->lo[j], src[ch]) || w->chan[ch] > max_num(ik->hi[j], src[ch]))
            return 0;
    }
    return 1;
}

/* Rotation error (radians) of effector i at the pose just computed. */
static double rot_error(const amcik_ik_problem *ik, int i)
{
    const amcik_ik_effector *e = &ik->eff[i];
    double GT[9], Rt[9], v[3];
    amcik_mat3_transpose(ik->pose.G + 9 * e->bone, GT);
    amcik_mat3_mul(e->target_R, GT, Rt);
    amcik_rot_log(Rt, v);
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Poses w->chan into w->pos_after; whether it keeps what the IK achieved:
 * every effector it called converged within the tolerance, and no floor
 * that did not act undercut by more than it. */
static int pose_holds(worker *w, const window *W, long f, const amcik_ik_result *r,
                      const unsigned char *use_above)
{
    const amcik_plan *plan = w->job->plan;
    double tol = plan->opts.tolerance, rot_tol = plan->opts.orientation_tolerance;
    amcik_ik_effector_positions(&w->ik, w->chan, w->pos_after);
    for (int i = 0; i < plan->n_eff; i++) {
        const amcik_ik_effector *e = &w->ik.eff[i];
        const double *p = w->pos_after + 3 * i;
        if (e->active) {
            if (r->eff_status[i] == AMCIK_IK_CONVERGED &&
                (amcik_distance3(e->target, p) > tol || (e->orientation && rot_error(&w->ik, i) > rot_tol)))
                return 0;
        } else if (plan->eff[i].above && !use_above[i] && effector_in_range(W, plan, f, i) &&
                   p[1] < plan->eff[i].floor - tol) {
            return 0;
        }
    }
    return 1;
}

/* Settles frame f (see the top of the file): w->chan becomes the pose as
 * written, its lines go into the output, w->pos_after holds its effectors. */
static void settle_frame(worker *w, const window *W, long f, const amcik_ik_result *r,
                         const unsigned char *use_above)
{
    solve_job *job = w->job;
    const amcik_skeleton *sk = job->sk;
    long i = at(W, f);
    memcpy(w->sol, w->chan, (size_t)sk->n_channels * sizeof *w->sol);
    for (int b = 0; b < sk->n_bones; b++)
        if (sk->bones[b].n_dof)
            amcik_motion_written_bone(W->src, sk, i, b, job->precision,
                                      w->wsrc + sk->bones[b].chan_offset);
    int digits = job->precision;
    for (;; digits++) {
        int inside = round_pose(w, W, f, digits);
        if ((pose_holds(w, W, f, r, use_above) && inside) || digits >= 17)
            break;
    }
    for (int b = 0; b < sk->n_bones; b++) {
        if (!sk->bones[b].n_dof)
            continue;
        if (w->changed[b])
            amcik_motion_set_bone_written(W->out, sk, i, b, w->chan + sk->bones[b].chan_offset,
                                          digits);
        else
            amcik_motion_copy_bone(W->out, W->src, sk, i, b, job->precision);
    }
}

/* What the written frame changed: the largest rotation-channel change from
 * the source (degrees) and the moved channels that sit on a bound of their
 * allowed interval. */
static void written_change(const worker *w, const window *W, long f, double *max_delta_deg,
                           int *at_limits)
{
    const solve_job *job = w->job;
    const amcik_skeleton *sk = job->sk;
    const amcik_ik_problem *ik = &w->ik;
    const double *src = src_frame(W, f);
    double to_deg = job->angle_rad ? 180.0 / 3.14159265358979323846 : 1.0;
    *max_delta_deg = 0;
    *at_limits = 0;
    for (int b = 0; b < sk->n_bones; b++) {
        const amcik_bone *bone = &sk->bones[b];
        for (int k = 0; k < bone->n_dof; k++) {
            int c = bone->chan_offset + k;
            if (bone->dof[k] >= AMCIK_CH_RX && bone->dof[k] <= AMCIK_CH_RZ)
                *max_delta_deg = max_num(*max_delta_deg, fabs(w->chan[c] - w->wsrc[c]) * to_deg);
        }
    }
    if (!job->plan->opts.joint_limits)
        return;
    for (int j = 0; j < ik->n_var; j++) {
        int c = ik->var_chan[j];
        double v = w->chan[c], lo = min_num(ik->lo[j], src[c]), hi = max_num(ik->hi[j], src[c]);
        *at_limits += v != src[c] && isfinite(v) && (v == lo || v == hi);
    }
}

/* The source's effector points of frame f as its targets hold them, when
 * they are those posing w->wsrc would give: the targets were made from
 * this window's source (amcik_plan_targets poses the same bones with the
 * same FK and adds the effector's point the same way), the frame is
 * written as it was read (w->wsrc is the source, bit for bit), and no
 * effector has orientation rows (whose errors need the pose itself).
 * Posing the frame again is a thirtieth of a plain solve. */
static int source_points(const worker *w, const window *W, long f, double *pos, double *rot)
{
    const amcik_plan *plan = w->job->plan;
    if (!W->targets_of_src ||
        memcmp(w->wsrc, src_frame(W, f), (size_t)w->job->sk->n_channels * sizeof(double)) != 0)
        return 0;
    for (int i = 0; i < plan->n_eff; i++)
        if (!target(W, plan, f, i)->src_known || w->ik.eff[i].orientation)
            return 0;
    for (int i = 0; i < plan->n_eff; i++) {
        memcpy(pos + 3 * i, target(W, plan, f, i)->src, 3 * sizeof(double));
        rot[i] = 0;
    }
    return 1;
}

static void record_frame(worker *w, window *W, long f, const amcik_ik_result *r,
                         const unsigned char *use_above)
{
    solve_job *job = w->job;
    const amcik_plan *plan = job->plan;
    size_t ne = (size_t)plan->n_eff, li = (size_t)at(W, f);
    settle_frame(w, W, f, r, use_above);
    /* The settled pose is the one posed last. */
    for (int i = 0; i < plan->n_eff; i++)
        w->rot_after[i] = w->ik.eff[i].active && w->ik.eff[i].orientation ? rot_error(&w->ik, i) : 0;
    double *pos_before = W->src_pos + li * ne * 3;
    double *rot_before = W->src_rot + li * ne;
    if (!W->src_pos_known[li] && !source_points(w, W, f, pos_before, rot_before)) {
        amcik_ik_effector_positions(&w->ik, w->wsrc, pos_before);
        for (int i = 0; i < plan->n_eff; i++)
            rot_before[i] = w->ik.eff[i].orientation ? rot_error(&w->ik, i) : 0;
    }
    W->src_pos_known[li] = 1;
    double max_delta;
    int at_limits;
    written_change(w, W, f, &max_delta, &at_limits);
    for (int i = 0; i < plan->n_eff; i++) {
        amcik_ik_effector *e = &w->ik.eff[i];
        if (!e->active || (plan->eff[i].above && !use_above[i]))
            continue;
        size_t slot = li * ne + (size_t)i;
        amcik_solve_row *row = &W->rows[slot];
        memcpy(row->achieved, w->pos_after + 3 * i, sizeof row->achieved);
        memcpy(row->target, e->target, sizeof row->target);
        row->frame = W->src->frame_number[li];
        row->eff = i;
        row->error_before = amcik_distance3(e->target, pos_before + 3 * i);
        row->error_after = amcik_distance3(e->target, row->achieved);
        row->rot_error_before_deg = rot_before[i] * (180.0 / AMCIK_PI);
        row->rot_error_after_deg = w->rot_after[i] * (180.0 / AMCIK_PI);
        row->iterations = r->eff_iterations[i];
        row->status = r->eff_status[i];
        row->at_limits = at_limits;
        row->max_delta_deg = max_delta;
        W->row_used[slot] = 1;
    }
    W->frame_status[li] = (signed char)r->status;
}

static int frame_selected(const solve_job *job, const window *W, long f)
{
    return (!job->o->frames ||
            amcik_frameset_contains(job->o->frames, W->src->frame_number[at(W, f)])) &&
           (!job->todo || job->todo[f]);
}

/* Whether frame f has an active target: the progress counts it. */
static int frame_has_work(const solve_job *job, const window *W, long f)
{
    for (int i = 0; i < job->plan->n_eff; i++)
        if (effector_in_range(W, job->plan, f, i))
            return 1;
    return 0;
}

static double smoothstep(double x)
{
    x = x < 0 ? 0 : (x > 1 ? 1 : x);
    return x * x * (3 - 2 * x);
}

/* The previous frame's solution is w->chan (raw) for frame f. */
static void remember(worker *w, long f)
{
    memcpy(w->prev, w->chan, (size_t)w->job->sk->n_channels * sizeof *w->prev);
    memcpy(w->prev_on, w->ik.var_on, (size_t)w->ik.n_var);
    w->prev_frame = f;
}

/* Keeps the raw solution of frame f as the seam's tail (f in [f1 - 1, f1 +
 * overlap), f1 the block's end). */
static void keep_tail(worker *w, seam *s, long f1, long f)
{
    solve_job *job = w->job;
    size_t nc = (size_t)job->sk->n_channels, k = (size_t)(f - f1 + 1);
    memcpy(s->tail + k * nc, w->chan, nc * sizeof(double));
    memcpy(s->tail_on + k * (size_t)job->n_var, w->ik.var_on, (size_t)job->n_var);
    s->tail_ok[k] = 1;
}

/* Keeps the raw solution of frame f of block [f0, f1) where a join needs it. */
static void keep_for_join(worker *w, seam *s, long f0, long f1, long f)
{
    solve_job *job = w->job;
    size_t nc = (size_t)job->sk->n_channels;
    if (f >= f0 && f < f0 + job->head_len) {
        size_t k = (size_t)(f - f0);
        memcpy(s->head + k * nc, w->chan, nc * sizeof(double));
        s->head_ok[k] = 1;
    }
    if (f >= f1 - 1 && f < f1 + job->overlap)
        keep_tail(w, s, f1, f);
}

/* Block b solved in order from its lead-in on, and on past its end by the
 * overlap (solve.h).  A coherence pass (job->start) solves its frames from
 * their starts alone, so a block needs neither there.  Returns the frames
 * with something to solve. */
static long sweep_block(worker *w, window *W, seam *s, long b)
{
    solve_job *job = w->job;
    long n = job->n_frames, f0 = b * job->block;
    long f1 = f0 + job->block < n ? f0 + job->block : n, counted = 0;
    long lead = job->start || !job->overlap ? f0 : f0 > job->lead_in ? f0 - job->lead_in : 0;
    long end = job->start || !job->overlap ? f1 : f1 + job->overlap < n ? f1 + job->overlap : n;
    w->prev_frame = -1;
    w->ik_frame = -1;
    for (long f = lead; f < end; f++) {
        if (!frame_selected(job, W, f))
            continue;
        int keep = f >= f0 && f < f1;
        counted += keep && frame_has_work(job, W, f);
        const amcik_ik_result *r = NULL;
        if (!solve_frame(w, W, f, &r, w->use_above, w->above_pos) || !r)
            continue;
        remember(w, f);
        if (job->overlap && !job->start)
            keep_for_join(w, s, f0, f1, f);
        if (keep)
            record_frame(w, W, f, r, w->use_above);
    }
    return counted;
}

/* The whole clip's blocks, in order from one atomic counter. */
static void work(void *arg, int index)
{
    worker *w = (worker *)arg + index;
    solve_job *job = w->job;
    long n = job->n_frames;
    for (;;) {
        long b = atomic_fetch_add(&job->next, 1);
        if (b < 0 || b * job->block >= n)
            break;
        long counted = sweep_block(w, job->whole, job->seams ? &job->seams[b] : NULL, b);
        long done = atomic_fetch_add(&job->done, counted) + counted;
        if (w->index == 0 && job->report && job->o->progress)
            job->o->progress(job->o->progress_ctx, job->progress_before + done, job->progress_total);
    }
}

/* Whether solution x of frame f lies within the rate limit of the frame
 * before, w->prev (frame f - 1), on every variable the limit holds. */
static int within_rate(const worker *w, const window *W, long f, const double *x)
{
    const solve_job *job = w->job;
    const double *src = src_frame(W, f), *src0 = src_frame(W, f - 1);
    double step = job->plan->opts.max_step / w->ik.angle_scale;
    if (!(job->plan->opts.max_step > 0))
        return 1;
    for (int j = 0; j < w->ik.n_var; j++) {
        int c = w->ik.var_chan[j], kind = w->ik.var_kind[j];
        if (!w->prev_on[j] || kind < AMCIK_CH_RX || kind > AMCIK_CH_RZ)
            continue;
        if (fabs(x[c] - (src[c] + w->prev[c] - src0[c])) > step)
            return 0;
    }
    return 1;
}

/* The join of block b (solve.h): where it meets block b - 1 (as block b - 1
 * finally came out, its tail included: prev), block b is solved again from
 * the join on, in order, each frame within the rate limit of the one
 * before: the overlap frames from the crossfade of the two runs (smoothstep
 * weights, the earlier block's first), then from block b's own solution,
 * until that lies within the limit of the frame before (the rest of the
 * block then follows from it as it did: the join ends there) or for
 * head_len frames, and then on as the sequential solve goes, through the
 * block's end and its tail, which the next join starts from.  Up to the
 * first frame either run left unsolved, after which both start from the
 * source alike.  Only solutions computed before are read: the result does
 * not depend on the threads. */
static void join_block(worker *w, window *W, seam *s, const seam *prev, long b)
{
    solve_job *job = w->job;
    size_t nc = (size_t)job->sk->n_channels, K = (size_t)job->overlap, H = (size_t)job->head_len;
    long n = job->n_frames;
    long f0 = b * job->block, f1 = f0 + job->block < n ? f0 + job->block : n;
    long end = f1 + job->overlap < n ? f1 + job->overlap : n;
    w->prev_frame = -1;
    w->ik_frame = -1;
    if (prev->tail_ok[0]) {
        memcpy(w->prev, prev->tail, nc * sizeof(double));
        memcpy(w->prev_on, prev->tail_on, (size_t)job->n_var);
        w->prev_frame = f0 - 1;
    }
    for (long f = f0; f < end; f++) {
        size_t k = (size_t)(f - f0);
        if ((k < H && !s->head_ok[k]) || (k < K && !prev->tail_ok[k + 1]) ||
            !frame_selected(job, W, f))
            break;
        const double *c = k < H ? s->head + k * nc : NULL;
        if (c && k >= K && w->prev_frame == f - 1 && within_rate(w, W, f, c))
            break;
        if (k < K) {
            const double *a = prev->tail + (k + 1) * nc;
            double wt = smoothstep((double)(k + 1) / (double)(K + 1));
            for (size_t i = 0; i < nc; i++)
                w->start[i] = (1 - wt) * a[i] + wt * c[i];
        } else if (c) {
            memcpy(w->start, c, nc * sizeof(double));
        }
        const amcik_ik_result *r = NULL;
        w->blend = c ? w->start : NULL;
        int solved = solve_frame(w, W, f, &r, w->use_above, w->above_pos) && r;
        w->blend = NULL;
        if (!solved)
            break;
        remember(w, f);
        if (f >= f1 - 1)
            keep_tail(w, s, f1, f);
        if (f < f1)
            record_frame(w, W, f, r, w->use_above);
    }
}

static void worker_release(worker *w)
{
    amcik_ik_problem_release(&w->ik);
    free(w->chan);
    free(w->sol);
    free(w->wsrc);
    free(w->pos_after);
    free(w->changed);
    free(w->use_above);
    free(w->above_pos);
    free(w->rot_after);
    free(w->prior);
    free(w->near);
    free(w->start);
    free(w->prev);
    free(w->prev_on);
    free(w->var_effs);
    memset(w, 0, sizeof *w);
}

static int worker_init(worker *w, solve_job *job, int index, amcik_error *err)
{
    const amcik_plan *plan = job->plan;
    const amcik_skeleton *sk = job->sk;
    size_t nc = (size_t)sk->n_channels, ne = (size_t)(plan->n_eff > 0 ? plan->n_eff : 1);
    memset(w, 0, sizeof *w);
    w->job = job;
    w->index = index;
    unsigned char *movable = calloc(nc, 1);
    amcik_ik_effector *eff = calloc(ne, sizeof *eff);
    w->chan = malloc(nc * sizeof *w->chan);
    w->sol = malloc(nc * sizeof *w->sol);
    w->wsrc = malloc(nc * sizeof *w->wsrc);
    w->pos_after = malloc(ne * 3 * sizeof *w->pos_after);
    w->changed = malloc((size_t)sk->n_bones);
    w->use_above = calloc(ne, 1);
    w->above_pos = calloc(ne * 3, sizeof *w->above_pos);
    w->rot_after = calloc(ne, sizeof *w->rot_after);
    w->prior = malloc(nc * sizeof *w->prior);
    w->near = malloc(nc * sizeof *w->near);
    w->start = malloc(nc * sizeof *w->start);
    w->prev = malloc(nc * sizeof *w->prev);
    w->prev_frame = -1;
    w->ik_frame = -1;
    if (!movable || !eff || !w->chan || !w->sol || !w->wsrc || !w->pos_after || !w->changed ||
        !w->use_above || !w->above_pos || !w->rot_after || !w->prior || !w->near || !w->start || !w->prev) {
        free(movable);
        free(eff);
        worker_release(w);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (size_t c = 0; c < nc; c++) {
        movable[c] = plan->root_mask[c];
        for (int i = 0; i < plan->n_eff; i++)
            movable[c] |= plan->eff[i].chain[c];
    }
    for (int i = 0; i < plan->n_eff; i++) {
        eff[i].bone = plan->eff[i].bone;
        memcpy(eff[i].point, plan->eff[i].point, sizeof eff[i].point);
        eff[i].orientation = plan->eff[i].orientation;
        eff[i].weight = plan->eff[i].weight;
    }
    int rc = amcik_ik_problem_init(&w->ik, sk, plan->n_eff, eff, movable, job->angle_rad, err);
    free(movable);
    free(eff);
    if (rc == AMCIK_OK && !(w->prev_on = malloc((size_t)(w->ik.n_var > 0 ? w->ik.n_var : 1))))
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    if (rc == AMCIK_OK && plan->n_eff <= 64) {
        w->var_effs = calloc((size_t)(w->ik.n_var > 0 ? w->ik.n_var : 1), sizeof *w->var_effs);
        if (!w->var_effs)
            rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        for (int j = 0; w->var_effs && j < w->ik.n_var; j++)
            for (int i = 0; i < plan->n_eff; i++)
                w->var_effs[j] |= (uint64_t)(plan->eff[i].chain[w->ik.var_chan[j]] != 0) << i;
    }
    if (rc)
        worker_release(w);
    else if (plan->weight)
        amcik_ik_set_weights(&w->ik, plan->weight);
    return rc;
}

void amcik_solve_report_release(amcik_solve_report *r)
{
    if (!r)
        return;
    amcik_big_free(r->rows, r->rows_map);
    memset(r, 0, sizeof *r);
}

long amcik_solve_lead_in(double velocity_prior)
{
    if (!(velocity_prior > 0))
        return 0;
    if (!(velocity_prior < 1))
        return AMCIK_SOLVE_BLOCK_MIN;
    return (long)ceil(log(AMCIK_LEAD_IN_RESIDUE) / log(velocity_prior));
}

long amcik_solve_block(double velocity_prior)
{
    long l = amcik_solve_lead_in(velocity_prior);
    return 4 * l > AMCIK_SOLVE_BLOCK_MIN ? 4 * l : AMCIK_SOLVE_BLOCK_MIN;
}

/* ---- The engine ----------------------------------------------------------- */

void amcik_solve_engine_free(amcik_solve_engine *e)
{
    if (!e)
        return;
    for (int t = 0; t < e->n_workers; t++)
        worker_release(&e->ws[t]);
    free(e->ws);
    free(e);
}

int amcik_solve_engine_new(amcik_solve_engine **out, const amcik_skeleton *sk, const amcik_plan *plan,
                           long n_frames, int angle_rad, const amcik_solve_options *o, int workers,
                           amcik_error *err)
{
    *out = NULL;
    int precision = o->precision ? o->precision : AMCIK_AMC_PRECISION;
    if (precision < 1 || precision > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", precision);
    if (workers < 1)
        workers = 1;
    amcik_solve_engine *e = calloc(1, sizeof *e);
    worker *ws = calloc((size_t)workers, sizeof *ws);
    if (!e || !ws) {
        free(e);
        free(ws);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    e->ws = ws;
    solve_job *job = &e->job;
    job->sk = sk;
    job->plan = plan;
    job->o = o;
    job->n_frames = n_frames;
    job->angle_rad = angle_rad;
    job->precision = precision;
    job->report = 1;
    job->block = o->block > 0 ? o->block : amcik_solve_block(plan->velocity_prior);
    job->lead_in = amcik_solve_lead_in(plan->velocity_prior);
    /* Frames carry over only with a prior or a rate limit: else blocks are
     * independent frames and need no join. */
    job->overlap = plan->velocity_prior > 0 || plan->opts.max_step > 0 ? AMCIK_SOLVE_OVERLAP : 0;
    if (job->overlap > job->block)
        job->overlap = job->block;
    job->n_blocks = (n_frames + job->block - 1) / job->block;
    if (job->n_blocks < 2)
        job->overlap = 0;
    job->head_len = job->overlap + AMCIK_SOLVE_CATCH_UP < job->block ? job->overlap + AMCIK_SOLVE_CATCH_UP
                                                                     : job->block;
    atomic_init(&job->next, 0);
    atomic_init(&job->done, 0);
    int rc = AMCIK_OK;
    for (int t = 0; t < workers && rc == AMCIK_OK; t++) {
        rc = worker_init(&ws[t], job, t, err);
        if (rc == AMCIK_OK)
            e->n_workers++;
    }
    if (rc) {
        amcik_solve_engine_free(e);
        return rc;
    }
    job->n_var = ws[0].ik.n_var;
    *out = e;
    return AMCIK_OK;
}

void amcik_solve_engine_geometry(const amcik_solve_engine *e, amcik_solve_geometry *g)
{
    const solve_job *job = &e->job;
    g->n_frames = job->n_frames;
    g->block = job->block;
    g->lead_in = job->lead_in;
    g->overlap = job->overlap;
    g->head_len = job->head_len;
    g->n_blocks = job->n_blocks;
    g->n_channels = job->sk->n_channels;
    g->n_var = job->n_var;
}

void amcik_solve_block_frames(const amcik_solve_geometry *g, long b, long *lo, long *f0, long *f1,
                              long *hi)
{
    long n = g->n_frames;
    *f0 = b * g->block;
    *f1 = *f0 + g->block < n ? *f0 + g->block : n;
    /* A join reads the source frame before the block even without a lead-in. */
    long before = g->overlap ? (g->lead_in > 1 ? g->lead_in : 1) : 0;
    *lo = *f0 > before ? *f0 - before : 0;
    *hi = *f1 + g->overlap < n ? *f1 + g->overlap : n;
}

long amcik_solve_engine_sweep(amcik_solve_engine *e, int index, long b, amcik_solve_window *w,
                              amcik_solve_seam *s)
{
    return sweep_block(&e->ws[index], w, s, b);
}

void amcik_solve_engine_join(amcik_solve_engine *e, int index, long b, amcik_solve_window *w,
                             amcik_solve_seam *s, const amcik_solve_seam *prev)
{
    join_block(&e->ws[index], w, s, prev, b);
}

/* ---- Extra jump and acceleration ------------------------------------------ */

/* The step from angle a to b in degrees, modulo 360: in (-180, 180]. */
static double signed_step(double a, double b)
{
    double d = b - a;
    /* fmod is exact, and the identity below 360: the test spares the call. */
    if (!(fabs(d) < 360.0))
        d = fmod(d, 360.0);
    if (d > 180)
        d -= 360;
    else if (d <= -180)
        d += 360;
    return d;
}

static double angle_step(double a, double b)
{
    return fabs(signed_step(a, b));
}

/* How far a rotation channel's step from frame 0 to 1 of b exceeds the
 * same step of a, in degrees (to_deg: the motions' unit to degrees). */
static double extra_step(const double *a0, const double *a1, const double *b0, const double *b1,
                         int c, double to_deg)
{
    return angle_step(b0[c] * to_deg, b1[c] * to_deg) - angle_step(a0[c] * to_deg, a1[c] * to_deg);
}

void amcik_extra_init(amcik_extra *x)
{
    x->jump = x->accel = 0;
    x->jump_frame = x->accel_frame = 0;
    x->jump_bone = x->jump_dof = x->accel_bone = x->accel_dof = -1;
}

void amcik_extra_jump_at(amcik_extra *x, const amcik_skeleton *sk, double to_deg, const double *a0,
                         const double *a1, const double *b0, const double *b1, long frame)
{
    for (int bi = 0; bi < sk->n_bones; bi++) {
        const amcik_bone *bn = &sk->bones[bi];
        for (int k = 0; k < bn->n_dof; k++) {
            int c = bn->chan_offset + k;
            /* Equal values take equal steps: no extra (the commonest case,
             * a channel the solve left alone; NaNs compare unequal and are
             * stepped as before). */
            if (bn->dof[k] < AMCIK_CH_RX || bn->dof[k] > AMCIK_CH_RZ ||
                (a0[c] == b0[c] && a1[c] == b1[c]))
                continue;
            double extra = extra_step(a0, a1, b0, b1, c, to_deg);
            if (extra > x->jump) {
                x->jump = extra;
                x->jump_frame = frame;
                x->jump_bone = bi;
                x->jump_dof = k;
            }
        }
    }
}

void amcik_extra_accel_at(amcik_extra *x, const amcik_skeleton *sk, double to_deg,
                          const double *a0, const double *a1, const double *a2, const double *b0,
                          const double *b1, const double *b2, long frame)
{
    for (int bi = 0; bi < sk->n_bones; bi++) {
        const amcik_bone *bn = &sk->bones[bi];
        for (int k = 0; k < bn->n_dof; k++) {
            int c = bn->chan_offset + k;
            if (bn->dof[k] < AMCIK_CH_RX || bn->dof[k] > AMCIK_CH_RZ ||
                (a0[c] == b0[c] && a1[c] == b1[c] && a2[c] == b2[c]))   /* as in jump_at */
                continue;
            double db = signed_step(b1[c] * to_deg, b2[c] * to_deg) -
                        signed_step(b0[c] * to_deg, b1[c] * to_deg);
            double da = signed_step(a1[c] * to_deg, a2[c] * to_deg) -
                        signed_step(a0[c] * to_deg, a1[c] * to_deg);
            double extra = fabs(db - da);
            if (extra > x->accel) {
                x->accel = extra;
                x->accel_frame = frame;
                x->accel_bone = bi;
                x->accel_dof = k;
            }
        }
    }
}

void amcik_extra_merge(amcik_extra *x, const amcik_extra *y)
{
    if (y->jump > x->jump) {
        x->jump = y->jump;
        x->jump_frame = y->jump_frame;
        x->jump_bone = y->jump_bone;
        x->jump_dof = y->jump_dof;
    }
    if (y->accel > x->accel) {
        x->accel = y->accel;
        x->accel_frame = y->accel_frame;
        x->accel_bone = y->accel_bone;
        x->accel_dof = y->accel_dof;
    }
}

double amcik_extra_jump(const amcik_skeleton *sk, const amcik_motion *a, const amcik_motion *b,
                        long *frame, int *bone, int *dof)
{
    double to_deg = a->angle_rad ? 180.0 / 3.14159265358979323846 : 1.0;
    amcik_extra x;
    amcik_extra_init(&x);
    for (long f = 1; f < a->n_frames && f < b->n_frames; f++)
        amcik_extra_jump_at(&x, sk, to_deg, amcik_motion_frame(a, f - 1), amcik_motion_frame(a, f),
                            amcik_motion_frame(b, f - 1), amcik_motion_frame(b, f), b->frame_number[f]);
    *frame = x.jump_frame;
    *bone = x.jump_bone;
    *dof = x.jump_dof;
    return x.jump;
}

double amcik_extra_accel(const amcik_skeleton *sk, const amcik_motion *a, const amcik_motion *b,
                         long *frame, int *bone, int *dof)
{
    double to_deg = a->angle_rad ? 180.0 / 3.14159265358979323846 : 1.0;
    amcik_extra x;
    amcik_extra_init(&x);
    for (long f = 1; f + 1 < a->n_frames && f + 1 < b->n_frames; f++)
        amcik_extra_accel_at(&x, sk, to_deg, amcik_motion_frame(a, f - 1), amcik_motion_frame(a, f),
                             amcik_motion_frame(a, f + 1), amcik_motion_frame(b, f - 1),
                             amcik_motion_frame(b, f), amcik_motion_frame(b, f + 1),
                             b->frame_number[f]);
    *frame = x.accel_frame;
    *bone = x.accel_bone;
    *dof = x.accel_dof;
    return x.accel;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ---- Every frame at once (amcik_solve_run) --------------------------------- */

/* The used row slots, moved down in frame order over the others: the
 * window's array (rows_map bytes of amcik_big_alloc()) becomes the
 * report's.  A fresh array would be touched page by page (bigmem.h): 3.1-4.9
 * ms of a 2,400-frame clip here. */
static void compact_rows(solve_job *job, amcik_solve_report *rep, size_t rows_map)
{
    window *W = job->whole;
    size_t slots = (size_t)job->n_frames * (size_t)job->plan->n_eff, n = 0;
    for (size_t s = 0; s < slots; s++)
        if (W->row_used[s])
            W->rows[n++] = W->rows[s];
    rep->rows = W->rows;
    rep->rows_map = rows_map;
    rep->n_rows = (long)n;
    W->rows = NULL;
}

/* One pass of fn over the pool: worker 0 is this thread. */
static void run_pass(solve_job *job, worker *ws, amcik_pool *pool, int threads, amcik_pool_fn fn)
{
    window *W = job->whole;
    size_t n1 = (size_t)(job->n_frames > 0 ? job->n_frames : 1);
    atomic_store(&job->next, 0);
    atomic_store(&job->done, 0);
    memset(W->frame_status, -1, n1);
    memset(W->row_used, 0, n1 * (size_t)(job->plan->n_eff > 0 ? job->plan->n_eff : 1));
    amcik_pool_run(pool, threads, fn, ws);
}

/* Starting poses for the coherence pass: the source plus the first pass's
 * change, averaged over a Gaussian window of solved neighbours (sigma =
 * radius / 2) that stops at unsolved frames.  The weights depend on the
 * distance alone, so they are computed once, not per frame and channel. */
static void coherent_starts(const solve_job *job, const amcik_motion *first, int radius,
                            const double *wt, double *start)
{
    const window *W = job->whole;
    const amcik_motion *src = W->src;
    long n = src->n_frames;
    int nc = job->sk->n_channels;
    for (long f = 0; f < n; f++) {
        double *st = start + (size_t)f * nc;
        memcpy(st, amcik_motion_frame(src, f), (size_t)nc * sizeof *st);
        if (W->frame_status[f] < 0)
            continue;
        long g0 = f, g1 = f;
        while (g0 > 0 && f - g0 < radius && W->frame_status[g0 - 1] >= 0)
            g0--;
        while (g1 + 1 < n && g1 - f < radius && W->frame_status[g1 + 1] >= 0)
            g1++;
        for (int c = 0; c < nc; c++) {
            double sum = 0, wsum = 0;
            for (long g = g0; g <= g1; g++) {
                double k = wt[g > f ? g - f : f - g];
                sum += k * (amcik_motion_frame(first, g)[c] - amcik_motion_frame(src, g)[c]);
                wsum += k;
            }
            st[c] += sum / wsum;
        }
    }
}

/* What keep_better() may have to put back: the previous pass's output
 * (values as written, dirty marks and digits) and its rows. */
typedef struct pass_result {
    double *values;            /* n_frames * n_channels */
    unsigned char *dirty;      /* n_frames * n_bones, or NULL when out has none */
    unsigned char *digits;     /* likewise */
    signed char *status;       /* n_frames */
    amcik_solve_row *rows;     /* n_frames * n_eff */
    unsigned char *used;
} pass_result;

/* After a coherence pass: frames it did not solve, and frames it made
 * worse, keep the previous pass's result. */
static void keep_better(solve_job *job, const pass_result *prev)
{
    window *W = job->whole;
    amcik_motion *out = W->out;
    size_t ne = (size_t)job->plan->n_eff, nc = (size_t)out->n_channels, nb = (size_t)out->n_bones;
    for (long f = 0; f < job->n_frames; f++) {
        if (prev->status[f] < 0)
            continue;
        if (job->todo[f] && amcik_ik_status_severity(W->frame_status[f]) <=
                               amcik_ik_status_severity(prev->status[f]))
            continue;
        if (job->todo[f]) {
            memcpy(amcik_motion_frame(out, f), prev->values + (size_t)f * nc, nc * sizeof(double));
            if (prev->dirty)
                memcpy(out->dirty + (size_t)f * nb, prev->dirty + (size_t)f * nb, nb);
            if (prev->digits)
                memcpy(out->digits + (size_t)f * nb, prev->digits + (size_t)f * nb, nb);
        }
        memcpy(W->rows + (size_t)f * ne, prev->rows + (size_t)f * ne, ne * sizeof *prev->rows);
        memcpy(W->row_used + (size_t)f * ne, prev->used + (size_t)f * ne, ne);
        W->frame_status[f] = prev->status[f];
    }
}

/* Frames within radius of a step where some rotation channel of out moves
 * more than COHERENCE_JUMP degrees beyond the source's own change: where the
 * previous pass left the output rough.  Returns how many. */
static long rough_frames(const solve_job *job, const amcik_motion *out, int radius,
                         unsigned char *todo)
{
    const amcik_skeleton *sk = job->sk;
    const window *W = job->whole;
    const amcik_motion *src = W->src;
    long n = src->n_frames, count = 0;
    double to_deg = src->angle_rad ? 180.0 / 3.14159265358979323846 : 1.0;
    memset(todo, 0, (size_t)(n > 0 ? n : 1));
    for (long f = 1; f < n; f++) {
        if (W->frame_status[f] < 0 && W->frame_status[f - 1] < 0)
            continue;
        const double *a0 = amcik_motion_frame(src, f - 1), *a1 = amcik_motion_frame(src, f);
        const double *b0 = amcik_motion_frame(out, f - 1), *b1 = amcik_motion_frame(out, f);
        int rough = 0;
        for (int b = 0; b < sk->n_bones && !rough; b++)
            for (int k = 0; k < sk->bones[b].n_dof && !rough; k++) {
                int c = sk->bones[b].chan_offset + k, ch = sk->bones[b].dof[k];
                if (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ)
                    rough = extra_step(a0, a1, b0, b1, c, to_deg) > COHERENCE_JUMP;
            }
        if (!rough)
            continue;
        /* The window clamped to the motion: a radius far beyond it costs nothing. */
        long g0 = f - radius > 0 ? f - radius : 0, g1 = f + radius < n ? f + radius : n;
        for (long g = g0; g < g1; g++)
            if (W->frame_status[g] >= 0 && !todo[g]) {
                todo[g] = 1;
                count++;
            }
    }
    return count;
}

/* A coherence pass (plan->coherence > 0): the frames around rough steps
 * solved again from a start that follows their neighbours' solutions, so
 * that redundant chains choose alike in consecutive frames instead of
 * wherever each frame's own path led (a capture glitch or a joint reaching
 * its limit would otherwise make the output jump where the source does not).
 * Each pass depends only on the previous pass's complete result, so the
 * output is still the same for any thread count.  Re-solved frames are reset
 * to the source first, so only lines this pass changes are dirty.  *rough
 * says whether there was anything to do (else the later passes have
 * nothing either). */
static int coherence_pass(solve_job *job, worker *ws, amcik_pool *pool, int threads, long *rough,
                          amcik_error *err)
{
    const amcik_skeleton *sk = job->sk;
    window *W = job->whole;
    amcik_motion *out = W->out;
    int radius = job->plan->coherence;
    size_t n = (size_t)(job->n_frames > 0 ? job->n_frames : 1);
    size_t slots = n * (size_t)(job->plan->n_eff > 0 ? job->plan->n_eff : 1);
    size_t values = n * (size_t)sk->n_channels, lines = n * (size_t)out->n_bones;
    pass_result prev;
    /* A clip's worth each, in huge pages (bigmem.h): the three passes of a
     * 2,400-frame clip took 41-42 ms here in fresh 4 KiB pages, 12 ms so. */
    double *start = amcik_big_alloc(values * sizeof *start);
    double *wt = malloc(((size_t)radius + 1) * sizeof *wt);
    prev.values = amcik_big_alloc(values * sizeof *prev.values);
    prev.dirty = out->dirty ? malloc(lines) : NULL;
    prev.digits = out->digits ? malloc(lines) : NULL;
    prev.status = malloc(n);
    prev.rows = amcik_big_alloc(slots * sizeof *prev.rows);
    prev.used = malloc(slots);
    unsigned char *todo = malloc(n);
    int rc = AMCIK_OK;
    *rough = 0;
    if (!start || !wt || !prev.values || (out->dirty && !prev.dirty) ||
        (out->digits && !prev.digits) || !prev.status || !prev.rows || !prev.used || !todo) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    } else if ((*rough = rough_frames(job, out, radius, todo)) > 0) {
        double sigma = radius / 2.0 > 0.5 ? radius / 2.0 : 0.5;
        for (long d = 0; d <= radius; d++)
            wt[d] = exp(-(double)(d * d) / (2 * sigma * sigma));
        coherent_starts(job, out, radius, wt, start);
        memcpy(prev.values, out->values, values * sizeof *prev.values);
        if (prev.dirty)
            memcpy(prev.dirty, out->dirty, lines);
        if (prev.digits)
            memcpy(prev.digits, out->digits, lines);
        memcpy(prev.status, W->frame_status, n);
        memcpy(prev.rows, W->rows, slots * sizeof *prev.rows);
        memcpy(prev.used, W->row_used, slots);
        for (long f = 0; f < job->n_frames; f++)
            if (todo[f])
                for (int b = 0; b < sk->n_bones; b++)
                    if (sk->bones[b].n_dof)
                        amcik_motion_copy_bone(out, W->src, sk, f, b, job->precision);
        job->start = start;
        job->todo = todo;
        job->report = 0;
        run_pass(job, ws, pool, threads, work);
        keep_better(job, &prev);
        job->start = NULL;
        job->todo = NULL;
    }
    amcik_big_free(start, values * sizeof *start);
    free(wt);
    amcik_big_free(prev.values, values * sizeof *prev.values);
    free(prev.dirty);
    free(prev.digits);
    free(prev.status);
    amcik_big_free(prev.rows, slots * sizeof *prev.rows);
    free(prev.used);
    free(todo);
    return rc;
}

double amcik_distance3(const double a[3], const double b[3])
{
    double d[3], big = 0;
    for (int k = 0; k < 3; k++) {
        /* Halved first, so that the difference of two huge values stays finite. */
        d[k] = a[k] / 2 - b[k] / 2;
        big = fmax(big, fabs(d[k]));
    }
    if (big == 0 || !isfinite(big))
        return big * 2;   /* 0, or the infinity or NaN of a point that is not finite */
    double sum = 0;
    for (int k = 0; k < 3; k++) {
        double q = d[k] / big;
        sum += q * q;
    }
    return 2 * big * sqrt(sum);
}

/* Frames selected by o->frames with an active target: the progress count. */
static long frames_to_solve(const amcik_plan *plan, const amcik_motion *src,
                            const amcik_solve_options *o)
{
    long count = 0;
    for (long f = 0; f < src->n_frames; f++) {
        if (o->frames && !amcik_frameset_contains(o->frames, src->frame_number[f]))
            continue;
        int any = 0;
        for (int i = 0; i < plan->n_eff && !any; i++)
            any = plan->t[(size_t)f * plan->n_eff + i].active;
        count += any;
    }
    return count;
}

/* Solved frames some of whose changed lines got more than the precision. */
static long more_digits(const solve_job *job)
{
    const window *W = job->whole;
    const amcik_motion *out = W->out;
    long count = 0;
    size_t nb = (size_t)out->n_bones;
    for (long f = 0; f < out->n_frames && out->digits; f++) {
        if (W->frame_status[f] < 0)
            continue;
        int more = 0;
        for (size_t b = 0; b < nb && !more; b++)
            more = out->digits[(size_t)f * nb + b] > job->precision;
        count += more;
    }
    return count;
}

/* The seams the joins read, one per block, sized once per run. */
typedef struct seam_store {
    double *head, *tail;
    unsigned char *head_ok, *tail_ok, *tail_on;
} seam_store;

static int seams_alloc(solve_job *job, seam_store *st, amcik_error *err)
{
    size_t nb = (size_t)job->n_blocks, K = (size_t)job->overlap, H = (size_t)job->head_len;
    size_t nc = (size_t)job->sk->n_channels, nv = (size_t)(job->n_var > 0 ? job->n_var : 1);
    st->head = malloc(nb * H * nc * sizeof *st->head);
    st->tail = malloc(nb * (K + 1) * nc * sizeof *st->tail);
    st->head_ok = calloc(nb * H, 1);
    st->tail_ok = calloc(nb * (K + 1), 1);
    st->tail_on = malloc(nb * (K + 1) * nv);
    job->seams = malloc(nb * sizeof *job->seams);
    if (!st->head || !st->tail || !st->head_ok || !st->tail_ok || !st->tail_on || !job->seams)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    for (size_t b = 0; b < nb; b++) {
        seam *s = &job->seams[b];
        s->head = st->head + b * H * nc;
        s->head_ok = st->head_ok + b * H;
        s->tail = st->tail + b * (K + 1) * nc;
        s->tail_ok = st->tail_ok + b * (K + 1);
        s->tail_on = st->tail_on + b * (K + 1) * nv;
    }
    return AMCIK_OK;
}

int amcik_solve_run(const amcik_skeleton *sk, const amcik_plan *plan, const amcik_motion *src,
                    amcik_motion *out, const amcik_solve_options *o, amcik_solve_report *rep,
                    amcik_error *err)
{
    double t0 = now_seconds();
    memset(rep, 0, sizeof *rep);
    amcik_motion_init(out);
    int precision = o->precision ? o->precision : AMCIK_AMC_PRECISION;
    if (precision < 1 || precision > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", precision);
    int rc = amcik_motion_copy(out, src, err);
    if (rc == AMCIK_OK)
        rc = amcik_motion_alloc_digits(out, err);
    if (rc) {
        amcik_motion_release(out);
        return rc;
    }
    /* From here on out holds the values the file will have. */
    amcik_motion_round_written(out, sk, precision);
    int threads = o->threads < 1 ? 1 : o->threads;
    size_t n1 = (size_t)(src->n_frames > 0 ? src->n_frames : 1);
    size_t slots = n1 * (size_t)(plan->n_eff > 0 ? plan->n_eff : 1);
    size_t rows_size = slots * sizeof(amcik_solve_row), pos_size = slots * 3 * sizeof(double),
           rot_size = slots * sizeof(double);
    amcik_solve_engine *e = NULL;
    amcik_pool *pool = o->pool, *own = NULL;
    seam_store st;
    memset(&st, 0, sizeof st);
    window W = {
        .base = 0,
        .n = src->n_frames,
        .src = src,
        .out = out,
        .t = plan->t,
        /* Zeroed padding: rows compare with memcmp.  A clip's worth of
         * each in huge pages (bigmem.h). */
        .rows = amcik_big_alloc(rows_size),
        .row_used = calloc(slots, 1),
        .frame_status = malloc(n1),
        .src_pos = amcik_big_alloc(pos_size),
        .src_rot = amcik_big_alloc(rot_size),
        .src_pos_known = calloc(n1, 1),
    };
    if (!W.rows || !W.row_used || !W.frame_status || !W.src_pos || !W.src_rot || !W.src_pos_known) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    if (!pool && threads > 1 && (rc = amcik_pool_new(&own, threads, err)) != AMCIK_OK)
        goto done;
    pool = pool ? pool : own;
    rc = amcik_solve_engine_new(&e, sk, plan, src->n_frames, src->angle_rad, o, threads, err);
    if (rc)
        goto done;
    solve_job *job = &e->job;
    job->whole = &W;
    long count = frames_to_solve(plan, src, o);
    job->progress_before = o->progress_before;
    job->progress_total = o->progress_before + count + o->progress_after;
    if (job->overlap > 0 && (rc = seams_alloc(job, &st, err)) != AMCIK_OK)
        goto done;
    run_pass(job, e->ws, pool, threads, work);
    /* Rows at the same places: only the frames after the joins are solved again. */
    for (long b = 1; job->overlap > 0 && b < job->n_blocks; b++)
        join_block(&e->ws[0], &W, &job->seams[b], &job->seams[b - 1], b);
    if (o->progress)
        o->progress(o->progress_ctx, job->progress_before + count, job->progress_total);
    long rough = 1;
    for (int k = 0; rc == AMCIK_OK && rough && plan->coherence > 0 && k < plan->coherence_passes; k++)
        rc = coherence_pass(job, e->ws, pool, threads, &rough, err);
    if (rc == AMCIK_OK) {
        compact_rows(job, rep, rows_size);
        rep->frames = src->n_frames;
        for (long f = 0; f < src->n_frames; f++)
            if (W.frame_status[f] >= 0) {
                rep->frames_solved++;
                rep->status_count[W.frame_status[f]]++;
            }
        rep->max_extra_accel_deg = amcik_extra_accel(sk, src, out, &rep->accel_frame,
                                                     &rep->accel_bone, &rep->accel_dof);
        rep->max_extra_jump_deg = amcik_extra_jump(sk, src, out, &rep->jump_frame, &rep->jump_bone,
                                                   &rep->jump_dof);
        rep->precision = precision;
        rep->frames_more_digits = more_digits(job);
        rep->wall_seconds = now_seconds() - t0;
    }
done:
    if (e)
        free(e->job.seams);
    amcik_solve_engine_free(e);
    amcik_pool_free(own);
    amcik_big_free(W.rows, rows_size);
    free(W.row_used);
    free(W.frame_status);
    amcik_big_free(W.src_pos, pos_size);
    amcik_big_free(W.src_rot, rot_size);
    free(W.src_pos_known);
    free(st.head);
    free(st.tail);
    free(st.head_ok);
    free(st.tail_ok);
    free(st.tail_on);
    if (rc) {
        amcik_solve_report_release(rep);
        amcik_motion_release(out);
    }
    return rc;
}
