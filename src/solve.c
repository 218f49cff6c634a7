/*
 * solve.c - a plan solved over every frame (solve.h).
 *
 * Frames are independent: each starts from its own source pose, so they are
 * handed out in chunks to a pool of pthreads through one atomic counter, each
 * thread with its own IK problem (whose workspace is sized once), and every
 * frame's statistics rows have a fixed place.  The output and the rows are
 * therefore the same bytes for any thread count.
 *
 * A frame: the plan's active targets become effector targets, the union of
 * their chains (plus the root channels the script frees) may move, one
 * simultaneous solve.  Floors ("above") are checked on the solved pose and,
 * where an effector dips below, added as a target at the floor and the frame
 * is solved again from its source, so a floor acts only where it would be
 * violated.
 */
#include "amcik/solve.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CHUNK 16
#define FLOOR_SLACK 1e-9   /* below the floor by more than this counts as a violation */
#define COHERENCE_JUMP 1.0 /* degrees of extra change a frame that make a step rough */

typedef struct solve_job {
    const amcik_skeleton *sk;
    const amcik_plan *plan;
    const amcik_motion *src;
    amcik_motion *out;
    const amcik_solve_options *o;
    amcik_solve_row *rows;     /* n_frames * n_eff slots */
    unsigned char *row_used;   /* n_frames * n_eff */
    signed char *frame_status; /* n_frames: -1 unsolved, else amcik_ik_status */
    const double *start;       /* n_frames * n_channels starting poses, or NULL: the source */
    const unsigned char *todo; /* n_frames: frames this pass solves, or NULL: every frame */
    double *src_pos;           /* n_frames * n_eff * 3: source effector positions, once known */
    unsigned char *src_pos_known;  /* n_frames */
    long progress_base, progress_total;
    atomic_long next;
    atomic_long done;
} solve_job;

typedef struct worker {
    solve_job *job;
    int index;
    amcik_ik_problem ik;
    double *chan;              /* n_channels */
    double *pos_after;         /* n_eff * 3: effector positions of the result */
    pthread_t thread;
} worker;

static int effector_in_range(const amcik_plan *plan, long f, int i)
{
    return plan->t[(size_t)f * plan->n_eff + i].active;
}

static void set_targets(worker *w, long f, const unsigned char *use_above, const double *above_pos)
{
    const amcik_plan *plan = w->job->plan;
    amcik_ik_problem *ik = &w->ik;
    for (int i = 0; i < plan->n_eff; i++) {
        const amcik_plan_target *t = &plan->t[(size_t)f * plan->n_eff + i];
        amcik_ik_effector *e = &ik->eff[i];
        e->active = t->active && (!plan->eff[i].above || use_above[i]);
        if (plan->eff[i].above && use_above[i])
            memcpy(e->target, above_pos + 3 * i, 3 * sizeof(double));
        else
            memcpy(e->target, t->pos, sizeof e->target);
        memcpy(e->target_R, t->R, sizeof e->target_R);
    }
    /* A variable may move when an active effector's chain, or the root mask, frees it. */
    for (int j = 0; j < ik->n_var; j++) {
        int c = ik->var_chan[j], on = plan->root_mask[c];
        for (int i = 0; i < plan->n_eff && !on; i++)
            on = ik->eff[i].active && plan->eff[i].chain[c];
        ik->var_on[j] = (unsigned char)on;
    }
}

/* Solves frame f into w->chan; returns 0 when nothing was active. */
static int solve_frame(worker *w, long f, const amcik_ik_result **res, unsigned char *use_above,
                       double *above_pos)
{
    const amcik_plan *plan = w->job->plan;
    const double *src = amcik_motion_frame(w->job->src, f);
    int n_eff = plan->n_eff, any = 0, any_above = 0;
    for (int i = 0; i < n_eff; i++) {
        use_above[i] = 0;
        if (!effector_in_range(plan, f, i))
            continue;
        if (plan->eff[i].above)
            any_above = 1;
        else
            any = 1;
    }
    if (!any && !any_above)
        return 0;
    const double *start = w->job->start ? w->job->start + (size_t)f * w->job->sk->n_channels : NULL;
    memcpy(w->chan, src, (size_t)w->job->sk->n_channels * sizeof(double));
    *res = NULL;
    if (any) {
        set_targets(w, f, use_above, above_pos);
        *res = amcik_ik_solve_from(&w->ik, src, start, w->chan, &plan->opts);
    }
    if (!any_above)
        return 1;
    int again = 0;
    amcik_ik_effector_positions(&w->ik, w->chan, w->pos_after);
    for (int i = 0; i < n_eff; i++) {
        if (!plan->eff[i].above || !effector_in_range(plan, f, i))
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
    set_targets(w, f, use_above, above_pos);
    *res = amcik_ik_solve_from(&w->ik, src, start, w->chan, &plan->opts);
    return 1;
}

static void record_frame(worker *w, long f, const amcik_ik_result *r, const unsigned char *use_above)
{
    solve_job *job = w->job;
    const amcik_plan *plan = job->plan;
    double *pos_before = job->src_pos + (size_t)f * plan->n_eff * 3;
    if (!job->src_pos_known[f]) {
        amcik_ik_effector_positions(&w->ik, amcik_motion_frame(job->src, f), pos_before);
        job->src_pos_known[f] = 1;
    }
    amcik_ik_effector_positions(&w->ik, w->chan, w->pos_after);
    for (int i = 0; i < plan->n_eff; i++) {
        amcik_ik_effector *e = &w->ik.eff[i];
        if (!e->active || (plan->eff[i].above && !use_above[i]))
            continue;
        size_t slot = (size_t)f * plan->n_eff + i;
        amcik_solve_row *row = &job->rows[slot];
        const double *before = pos_before + 3 * i;
        double d2b = 0, d2a = 0;
        memcpy(row->achieved, w->pos_after + 3 * i, sizeof row->achieved);
        for (int d = 0; d < 3; d++) {
            row->target[d] = e->target[d];
            d2b += (e->target[d] - before[d]) * (e->target[d] - before[d]);
            d2a += (e->target[d] - row->achieved[d]) * (e->target[d] - row->achieved[d]);
        }
        row->frame = job->src->frame_number[f];
        row->eff = i;
        row->error_before = sqrt(d2b);
        row->error_after = sqrt(d2a);
        row->iterations = r->eff_iterations[i];
        row->status = r->eff_status[i];
        row->at_limits = r->at_limits;
        row->max_delta_deg = r->max_delta_deg;
        job->row_used[slot] = 1;
    }
    job->frame_status[f] = (signed char)r->status;
    const amcik_skeleton *sk = job->sk;
    for (int b = 0; b < sk->n_bones; b++)
        if (sk->bones[b].n_dof)
            amcik_motion_set_bone(job->out, sk, f, b, w->chan + sk->bones[b].chan_offset);
}

static void *work(void *arg)
{
    worker *w = arg;
    solve_job *job = w->job;
    long n = job->src->n_frames;
    unsigned char use_above[64];
    double above_pos[64 * 3];
    for (;;) {
        long f0 = atomic_fetch_add(&job->next, CHUNK);
        if (f0 >= n)
            break;
        long f1 = f0 + CHUNK < n ? f0 + CHUNK : n;
        for (long f = f0; f < f1; f++) {
            if (job->o->frames && !amcik_frameset_contains(job->o->frames, job->src->frame_number[f]))
                continue;
            if (job->todo && !job->todo[f])
                continue;
            const amcik_ik_result *r = NULL;
            if (solve_frame(w, f, &r, use_above, above_pos) && r)
                record_frame(w, f, r, use_above);
        }
        long done = atomic_fetch_add(&job->done, f1 - f0) + (f1 - f0);
        if (w->index == 0 && job->o->progress)
            job->o->progress(job->o->progress_ctx, job->progress_base + done, job->progress_total);
    }
    return NULL;
}

static int worker_init(worker *w, solve_job *job, int index, amcik_error *err)
{
    const amcik_plan *plan = job->plan;
    const amcik_skeleton *sk = job->sk;
    memset(w, 0, sizeof *w);
    w->job = job;
    w->index = index;
    unsigned char *movable = calloc((size_t)sk->n_channels, 1);
    amcik_ik_effector *eff = calloc((size_t)(plan->n_eff > 0 ? plan->n_eff : 1), sizeof *eff);
    w->chan = malloc((size_t)sk->n_channels * sizeof *w->chan);
    w->pos_after = malloc((size_t)(plan->n_eff > 0 ? plan->n_eff : 1) * 3 * sizeof(double));
    if (!movable || !eff || !w->chan || !w->pos_after) {
        free(movable);
        free(eff);
        free(w->chan);
        free(w->pos_after);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (int c = 0; c < sk->n_channels; c++) {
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
    int rc = amcik_ik_problem_init(&w->ik, sk, plan->n_eff, eff, movable, job->src->angle_rad, err);
    free(movable);
    free(eff);
    if (rc) {
        free(w->chan);
        free(w->pos_after);
        w->chan = NULL;
        w->pos_after = NULL;
    }
    return rc;
}

static void worker_release(worker *w)
{
    amcik_ik_problem_release(&w->ik);
    free(w->chan);
    free(w->pos_after);
}

void amcik_solve_report_release(amcik_solve_report *r)
{
    if (!r)
        return;
    free(r->rows);
    memset(r, 0, sizeof *r);
}

double amcik_extra_jump(const amcik_skeleton *sk, const amcik_motion *a, const amcik_motion *b,
                        long *frame, int *bone, int *dof)
{
    double worst = 0, to_deg = amcik_motion_angle_scale(a) * (180.0 / 3.14159265358979323846);
    *frame = 0;
    *bone = *dof = -1;
    for (long f = 1; f < a->n_frames && f < b->n_frames; f++) {
        const double *a0 = amcik_motion_frame(a, f - 1), *a1 = amcik_motion_frame(a, f);
        const double *b0 = amcik_motion_frame(b, f - 1), *b1 = amcik_motion_frame(b, f);
        for (int bi = 0; bi < sk->n_bones; bi++) {
            const amcik_bone *bn = &sk->bones[bi];
            for (int k = 0; k < bn->n_dof; k++) {
                if (bn->dof[k] < AMCIK_CH_RX || bn->dof[k] > AMCIK_CH_RZ)
                    continue;
                int c = bn->chan_offset + k;
                double extra = (fabs(b1[c] - b0[c]) - fabs(a1[c] - a0[c])) * to_deg;
                if (extra > worst) {
                    worst = extra;
                    *frame = b->frame_number[f];
                    *bone = bi;
                    *dof = k;
                }
            }
        }
    }
    return worst;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int compact_rows(solve_job *job, amcik_solve_report *rep, amcik_error *err)
{
    size_t slots = (size_t)job->src->n_frames * (size_t)job->plan->n_eff, n = 0;
    for (size_t s = 0; s < slots; s++)
        n += job->row_used[s];
    rep->rows = malloc((n > 0 ? n : 1) * sizeof *rep->rows);
    if (!rep->rows)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    n = 0;
    for (size_t s = 0; s < slots; s++)
        if (job->row_used[s])
            rep->rows[n++] = job->rows[s];
    rep->n_rows = (long)n;
    return AMCIK_OK;
}

/* One pass of every frame over the pool: worker 0 is this thread. */
static void run_pass(solve_job *job, worker *ws, int threads)
{
    atomic_store(&job->next, 0);
    atomic_store(&job->done, 0);
    memset(job->frame_status, -1, (size_t)(job->src->n_frames > 0 ? job->src->n_frames : 1));
    memset(job->row_used, 0, (size_t)(job->src->n_frames > 0 ? job->src->n_frames : 1) *
                                 (size_t)(job->plan->n_eff > 0 ? job->plan->n_eff : 1));
    int spawned = 1;
    for (int t = 1; t < threads; t++) {
        if (pthread_create(&ws[t].thread, NULL, work, &ws[t]) != 0)
            break;
        spawned++;
    }
    work(&ws[0]);
    for (int t = 1; t < spawned; t++)
        pthread_join(ws[t].thread, NULL);
}

/* Starting poses for the coherence pass: the source plus the first pass's
 * change, averaged over a Gaussian window of solved neighbours (sigma =
 * radius / 2) that stops at unsolved frames. */
static void coherent_starts(const solve_job *job, const amcik_motion *first, int radius, double *start)
{
    const amcik_motion *src = job->src;
    long n = src->n_frames;
    int nc = job->sk->n_channels;
    double sigma = radius / 2.0 > 0.5 ? radius / 2.0 : 0.5;
    for (long f = 0; f < n; f++) {
        double *st = start + (size_t)f * nc;
        memcpy(st, amcik_motion_frame(src, f), (size_t)nc * sizeof *st);
        if (job->frame_status[f] < 0)
            continue;
        long g0 = f, g1 = f;
        while (g0 > 0 && f - g0 < radius && job->frame_status[g0 - 1] >= 0)
            g0--;
        while (g1 + 1 < n && g1 - f < radius && job->frame_status[g1 + 1] >= 0)
            g1++;
        for (int c = 0; c < nc; c++) {
            double sum = 0, wsum = 0;
            for (long g = g0; g <= g1; g++) {
                double wt = exp(-(double)((g - f) * (g - f)) / (2 * sigma * sigma));
                sum += wt * (amcik_motion_frame(first, g)[c] - amcik_motion_frame(src, g)[c]);
                wsum += wt;
            }
            st[c] += sum / wsum;
        }
    }
}


/* After a coherence pass: frames it did not solve, and frames it made
 * worse, keep the previous pass's result. */
static void keep_better(solve_job *job, const double *prev, const signed char *status1,
                        const amcik_solve_row *rows1, const unsigned char *used1)
{
    const amcik_skeleton *sk = job->sk;
    int ne = job->plan->n_eff;
    for (long f = 0; f < job->src->n_frames; f++) {
        if (status1[f] < 0)
            continue;
        if (job->todo[f] && amcik_ik_status_severity(job->frame_status[f]) <=
                               amcik_ik_status_severity(status1[f]))
            continue;
        if (job->todo[f])
            for (int b = 0; b < sk->n_bones; b++)
                if (sk->bones[b].n_dof)
                    amcik_motion_set_bone(job->out, sk, f, b,
                                          prev + (size_t)f * sk->n_channels + sk->bones[b].chan_offset);
        memcpy(job->rows + (size_t)f * ne, rows1 + (size_t)f * ne, (size_t)ne * sizeof *rows1);
        memcpy(job->row_used + (size_t)f * ne, used1 + (size_t)f * ne, (size_t)ne);
        job->frame_status[f] = status1[f];
    }
}

/* Frames within radius of a step where some rotation channel of out moves
 * more than COHERENCE_JUMP degrees beyond the source's own change: where the
 * previous pass left the output rough.  Returns how many. */
static long rough_frames(const solve_job *job, const amcik_motion *out, int radius,
                         unsigned char *todo)
{
    const amcik_skeleton *sk = job->sk;
    const amcik_motion *src = job->src;
    long n = src->n_frames, count = 0;
    double to_deg = amcik_motion_angle_scale(src) * (180.0 / 3.14159265358979323846);
    memset(todo, 0, (size_t)(n > 0 ? n : 1));
    for (long f = 1; f < n; f++) {
        if (job->frame_status[f] < 0 && job->frame_status[f - 1] < 0)
            continue;
        const double *a0 = amcik_motion_frame(src, f - 1), *a1 = amcik_motion_frame(src, f);
        const double *b0 = amcik_motion_frame(out, f - 1), *b1 = amcik_motion_frame(out, f);
        int rough = 0;
        for (int b = 0; b < sk->n_bones && !rough; b++)
            for (int k = 0; k < sk->bones[b].n_dof && !rough; k++) {
                int c = sk->bones[b].chan_offset + k, ch = sk->bones[b].dof[k];
                if (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ)
                    rough = (fabs(b1[c] - b0[c]) - fabs(a1[c] - a0[c])) * to_deg > COHERENCE_JUMP;
            }
        if (!rough)
            continue;
        for (long g = f - radius; g < f + radius; g++)
            if (g >= 0 && g < n && job->frame_status[g] >= 0 && !todo[g]) {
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
 * to the source first, so only lines this pass changes are dirty. */
static int coherence_pass(solve_job *job, worker *ws, int threads, amcik_motion *out,
                          amcik_error *err)
{
    size_t n = (size_t)(job->src->n_frames > 0 ? job->src->n_frames : 1);
    size_t slots = n * (size_t)(job->plan->n_eff > 0 ? job->plan->n_eff : 1);
    int nc = job->sk->n_channels;
    size_t values = n * (size_t)nc;
    double *start = malloc(values * sizeof *start), *prev = malloc(values * sizeof *prev);
    signed char *status1 = malloc(n);
    amcik_solve_row *rows1 = malloc(slots * sizeof *rows1);
    unsigned char *used1 = malloc(slots), *todo = malloc(n);
    int rc = AMCIK_OK;
    if (!start || !prev || !status1 || !rows1 || !used1 || !todo) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    } else if (rough_frames(job, out, job->plan->coherence, todo) > 0) {
        coherent_starts(job, out, job->plan->coherence, start);
        memcpy(prev, out->values, values * sizeof *prev);
        memcpy(status1, job->frame_status, n);
        memcpy(rows1, job->rows, slots * sizeof *rows1);
        memcpy(used1, job->row_used, slots);
        for (long f = 0; f < job->src->n_frames; f++)
            if (todo[f]) {
                memcpy(amcik_motion_frame(out, f), amcik_motion_frame(job->src, f),
                       (size_t)nc * sizeof(double));
                if (out->dirty)   /* NULL for a motion built in memory */
                    memset(out->dirty + (size_t)f * (size_t)out->n_bones, 0, (size_t)out->n_bones);
            }
        job->start = start;
        job->todo = todo;
        job->progress_base += job->src->n_frames;
        run_pass(job, ws, threads);
        keep_better(job, prev, status1, rows1, used1);
        job->start = NULL;
        job->todo = NULL;
    }
    free(start);
    free(prev);
    free(status1);
    free(rows1);
    free(used1);
    free(todo);
    return rc;
}

int amcik_solve_run(const amcik_skeleton *sk, const amcik_plan *plan, const amcik_motion *src,
                    amcik_motion *out, const amcik_solve_options *o, amcik_solve_report *rep,
                    amcik_error *err)
{
    double t0 = now_seconds();
    memset(rep, 0, sizeof *rep);
    if (plan->n_eff > 64)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "at most 64 constraints, not %d", plan->n_eff);
    int rc = amcik_motion_copy(out, src, err);
    if (rc)
        return rc;
    int threads = o->threads < 1 ? 1 : o->threads;
    size_t slots = (size_t)(src->n_frames > 0 ? src->n_frames : 1) * (size_t)(plan->n_eff > 0 ? plan->n_eff : 1);
    solve_job job;
    memset(&job, 0, sizeof job);
    job.sk = sk;
    job.plan = plan;
    job.src = src;
    job.out = out;
    job.o = o;
    job.progress_total = src->n_frames * (plan->coherence > 0 ? 1 + plan->coherence_passes : 1);
    job.rows = calloc(slots, sizeof *job.rows);   /* zeroed padding: rows compare with memcmp */
    job.row_used = calloc(slots, 1);
    job.frame_status = malloc((size_t)(src->n_frames > 0 ? src->n_frames : 1));
    job.src_pos = malloc(slots * 3 * sizeof *job.src_pos);
    job.src_pos_known = calloc((size_t)(src->n_frames > 0 ? src->n_frames : 1), 1);
    worker *ws = calloc((size_t)threads, sizeof *ws);
    if (!job.rows || !job.row_used || !job.frame_status || !job.src_pos || !job.src_pos_known || !ws) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    atomic_init(&job.next, 0);
    atomic_init(&job.done, 0);
    int started = 0;
    for (int t = 0; t < threads && rc == AMCIK_OK; t++) {
        rc = worker_init(&ws[t], &job, t, err);
        if (rc == AMCIK_OK)
            started++;
    }
    if (rc == AMCIK_OK)
        run_pass(&job, ws, threads);
    for (int k = 0; rc == AMCIK_OK && plan->coherence > 0 && k < plan->coherence_passes; k++)
        rc = coherence_pass(&job, ws, threads, out, err);
    for (int t = 0; t < started; t++)
        worker_release(&ws[t]);
    if (rc == AMCIK_OK)
        rc = compact_rows(&job, rep, err);
    if (rc == AMCIK_OK) {
        rep->frames = src->n_frames;
        for (long f = 0; f < src->n_frames; f++)
            if (job.frame_status[f] >= 0) {
                rep->frames_solved++;
                rep->status_count[job.frame_status[f]]++;
            }
        rep->max_extra_jump_deg = amcik_extra_jump(sk, src, out, &rep->jump_frame, &rep->jump_bone,
                                                   &rep->jump_dof);
        rep->wall_seconds = now_seconds() - t0;
    }
done:
    free(job.rows);
    free(job.row_used);
    free(job.frame_status);
    free(job.src_pos);
    free(job.src_pos_known);
    free(ws);
    if (rc) {
        amcik_solve_report_release(rep);
        amcik_motion_release(out);
    }
    return rc;
}
