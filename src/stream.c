/*
 * stream.c - the solve of an AMC clip as a pipeline of blocks (stream.h).
 *
 * Every block of the temporal scheme (solve.h) goes through five steps in
 * a slot of its own: sweep (its window's lines found in the text again,
 * its targets planned, its frames solved), join (to the block before, in
 * block order), format (its AMC bytes and statistics rows into the slot's
 * buffers, its counts and extra-jump terms), emit (those bytes written, its
 * rows added to the summary, in block order).  The run's threads (pool.h),
 * the caller's among them, take whatever step is ready, joins first (they are
 * the serial chain), then emits, then formats, then sweeps; a slot is
 * taken again once its block is emitted and the join after it, which reads
 * its seam, is done.  Every step reads only what steps before it in the
 * scheme's order wrote, so the bytes do not depend on the threads.
 *
 * Extra jump and acceleration: a block's terms whose frames all lie inside
 * it are taken when it is formatted; the terms across the join with the
 * block before (frames f0 - 2 .. f0 + 1) when it is emitted, from the last
 * two frames of the block before kept for that; merged in frame order, they
 * are amcik_extra_jump() and amcik_extra_accel() of the whole.
 *
 * Memory: the slots (window arrays, seams, output buffers) are one
 * allocation (bigmem.h), sized once from the block geometry and the
 * largest block's text; nothing is allocated per block but the summary's
 * growing error lists, the writer's buffer, and a block's output where it
 * outgrows its room.
 */
#define _GNU_SOURCE
#include "amcik/stream.h"
#include "amcik/bigmem.h"
#include "amcik/fk.h"
#include "amcik/pool.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { FREE, SWEEPING, SWEPT, JOINING, JOINED, FORMATTING, FORMATTED, EMITTING, EMITTED };

/* A growing byte buffer behind a FILE: in the arena first, in malloc()
 * memory once it outgrows that. */
typedef struct membuf {
    char *p;
    size_t n, cap;
    int own;                   /* p is malloc()ed */
    int failed;
} membuf;

typedef struct slot {
    long block;                /* -1: never used */
    int state;
    amcik_motion src, out;     /* the window's frames; out shares src's text and line tables */
    double *out_values;
    unsigned char *out_dirty, *out_digits;
    amcik_plan_target *t;
    amcik_solve_window win;
    amcik_solve_seam seam;
    membuf amc_text, csv_text;
    FILE *amc_fp, *csv_fp;
    /* What formatting found. */
    amcik_extra extra;
    long solved, status_count[4], more_digits, n_rows;
    int write_rc;
    amcik_error write_err;
} slot;

typedef struct stream {
    const amcik_skeleton *sk;
    const amcik_script *sc;
    const amcik_motion *ix;
    const amcik_solve_options *o;
    amcik_plan *plan;
    amcik_plan_ranges ranges;
    amcik_solve_engine *engine;
    amcik_solve_geometry g;
    int precision, threads, ne;
    amcik_pool *pool, *own_pool;   /* the run's threads; own_pool: started here, none given */
    long cap;                  /* frames a slot's window holds */
    int n_slots;
    slot *slots;
    char *arena;
    size_t arena_size;
    amcik_amc_window_reader *readers;   /* one per thread */
    amcik_pose *poses;
    /* The pipeline, under lock. */
    pthread_mutex_t lock;
    pthread_cond_t cond;
    long next_sweep, next_join, next_emit;
    int joining, emitting, stop, plan_bad;
    int rc;                    /* the first error in frame order */
    amcik_error err;
    long progress_done, progress_total;
    /* The emit step's (one at a time). */
    FILE *amc, *stats;
    amcik_stats_acc acc;
    amcik_solve_report *rep;
    amcik_extra extra;
    double *hist;              /* the last two frames emitted: source f - 2, f - 1, output f - 2, f - 1 */
    int hist_n;
} stream;

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int amcik_stream_supports(const amcik_script *sc)
{
    if (sc->solver.coherence)
        return 0;
    for (int i = 0; i < sc->n_constraints; i++)
        if (sc->constraints[i].frames_contacts)
            return 0;
    return 1;
}

/* ---- Buffers ----------------------------------------------------------------- */

static ssize_t membuf_write(void *cookie, const char *buf, size_t n)
{
    membuf *b = cookie;
    if (b->failed)
        return 0;
    if (b->n + n > b->cap) {
        size_t cap = b->cap * 2 > b->n + n ? b->cap * 2 : b->n + n;
        char *p = b->own ? realloc(b->p, cap) : malloc(cap);
        if (!p) {
            b->failed = 1;
            return 0;
        }
        if (!b->own)
            memcpy(p, b->p, b->n);
        b->p = p;
        b->cap = cap;
        b->own = 1;
    }
    memcpy(b->p + b->n, buf, n);
    b->n += n;
    return (ssize_t)n;
}

static FILE *membuf_open(membuf *b)
{
    cookie_io_functions_t io = {NULL, membuf_write, NULL, NULL};
    return fopencookie(b, "w", io);
}

/* Carves n bytes, 64-aligned, off the arena at *at. */
static void *carve(char *arena, size_t *at, size_t n)
{
    void *p = arena ? arena + *at : NULL;
    *at += (n + 63) & ~(size_t)63;
    return p;
}

/* Lays out slot memory over arena (NULL: only counts the bytes). */
static size_t layout(stream *st, char *arena, size_t amc_bytes, size_t csv_bytes)
{
    size_t at = 0, cap = (size_t)st->cap, ne = (size_t)st->ne;
    size_t nc = (size_t)st->sk->n_channels, nb = (size_t)st->sk->n_bones;
    size_t nl = (size_t)st->ix->n_lines, H = (size_t)st->g.head_len, K = (size_t)st->g.overlap;
    size_t nv = (size_t)(st->g.n_var > 0 ? st->g.n_var : 1);
    for (int k = 0; k < st->n_slots; k++) {
        slot *s = &st->slots[k];
        s->src.frame_number = carve(arena, &at, cap * sizeof(long));
        s->src.frame_off = carve(arena, &at, (cap + 1) * sizeof(size_t));
        s->src.line_off = carve(arena, &at, cap * nl * sizeof(uint32_t));
        s->src.line_bone = carve(arena, &at, cap * nl * sizeof(uint16_t));
        /* An index without values (amcik_amc_index_values_unkept) has each
         * window's parsed into the slot. */
        s->src.values = st->ix->values ? NULL : carve(arena, &at, cap * nc * sizeof(double));
        s->out_values = carve(arena, &at, cap * nc * sizeof(double));
        s->out_dirty = carve(arena, &at, cap * nb);
        s->out_digits = carve(arena, &at, cap * nb);
        s->t = carve(arena, &at, cap * ne * sizeof(amcik_plan_target));
        s->win.rows = carve(arena, &at, cap * ne * sizeof(amcik_solve_row));
        s->win.row_used = carve(arena, &at, cap * ne);
        s->win.frame_status = carve(arena, &at, cap);
        s->win.src_pos = carve(arena, &at, cap * ne * 3 * sizeof(double));
        s->win.src_rot = carve(arena, &at, cap * ne * sizeof(double));
        s->win.src_pos_known = carve(arena, &at, cap);
        s->seam.head = carve(arena, &at, H * nc * sizeof(double));
        s->seam.head_ok = carve(arena, &at, H);
        s->seam.tail = carve(arena, &at, (K + 1) * nc * sizeof(double));
        s->seam.tail_ok = carve(arena, &at, K + 1);
        s->seam.tail_on = carve(arena, &at, (K + 1) * nv);
        s->amc_text.p = carve(arena, &at, amc_bytes);
        s->amc_text.cap = amc_bytes;
        s->csv_text.p = csv_bytes ? carve(arena, &at, csv_bytes) : NULL;
        s->csv_text.cap = csv_bytes;
    }
    return at;
}

/* The largest text of a block: what its output takes when nothing changes. */
static size_t largest_block_text(const stream *st)
{
    size_t most = 0;
    for (long b = 0; b < st->g.n_blocks; b++) {
        long lo, f0, f1, hi;
        amcik_solve_block_frames(&st->g, b, &lo, &f0, &f1, &hi);
        size_t n = st->ix->frame_off[f1] - st->ix->frame_off[f0];
        most = n > most ? n : most;
    }
    return most;
}

/* ---- The steps ----------------------------------------------------------------- */

static slot *slot_of(stream *st, long b)
{
    return &st->slots[b % st->n_slots];
}

/* Block b's window read, planned and swept on thread t.  Returns the
 * frames it counts for progress, or -1 on an error (st->rc under lock). */
static long sweep(stream *st, int t, long b, slot *s, int *plan_bad, int *rc, amcik_error *err)
{
    long lo, f0, f1, hi;
    amcik_solve_block_frames(&st->g, b, &lo, &f0, &f1, &hi);
    long n = hi - lo;
    size_t ne = (size_t)st->ne, nc = (size_t)st->sk->n_channels, nb = (size_t)st->sk->n_bones;
    if (amcik_amc_read_window(&st->readers[t], lo, n, &s->src) != AMCIK_OK) {
        *rc = amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0, "the motion changed while it was read");
        return -1;
    }
    int bad;
    long bad_frame;
    amcik_plan_targets(&st->ranges, 0, st->plan->n_eff, st->sk, st->sc, NULL, &s->src, lo, lo, hi,
                       s->t, &st->poses[t], &bad, &bad_frame);
    if (bad == -2) {
        *rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        return -1;
    }
    if (bad >= 0) {
        *plan_bad = 1;
        return -1;
    }
    amcik_plan_floor_frames(st->plan, s->t, n);
    /* The output starts as the source: its lines clean, as read. */
    s->out = s->src;
    s->out.values = s->out_values;
    s->out.dirty = s->out_dirty;
    s->out.digits = s->out_digits;
    memcpy(s->out_values, s->src.values, (size_t)n * nc * sizeof(double));
    memset(s->out_dirty, 0, (size_t)n * nb);
    memset(s->out_digits, 0, (size_t)n * nb);
    s->win.base = lo;
    s->win.n = n;
    s->win.src = &s->src;
    s->win.out = &s->out;
    s->win.t = s->t;
    s->win.targets_of_src = 1;
    memset(s->win.row_used, 0, (size_t)n * ne);
    memset(s->win.frame_status, -1, (size_t)n);
    memset(s->win.src_pos_known, 0, (size_t)n);
    memset(s->seam.head_ok, 0, (size_t)st->g.head_len);
    memset(s->seam.tail_ok, 0, (size_t)st->g.overlap + 1);
    return amcik_solve_engine_sweep(st->engine, t, b, &s->win, st->g.overlap ? &s->seam : NULL);
}

/* Block b's output as AMC bytes and CSV rows, with its counts and inner
 * extra-jump terms. */
static void format(stream *st, long b, slot *s)
{
    long lo, f0, f1, hi;
    amcik_solve_block_frames(&st->g, b, &lo, &f0, &f1, &hi);
    const amcik_skeleton *sk = st->sk;
    size_t ne = (size_t)st->plan->n_eff, nc = (size_t)sk->n_channels, nb = (size_t)sk->n_bones;
    size_t nl = (size_t)st->ix->n_lines, k = (size_t)(f0 - lo);
    amcik_motion view = s->out;
    view.values += k * nc;
    view.frame_number += k;
    view.frame_off += k;
    view.line_off += k * nl;
    view.line_bone += k * nl;
    view.dirty += k * nb;
    view.digits += k * nb;
    view.n_frames = f1 - f0;
    static char no_header[1];   /* the header went out first: a block has none */
    view.header = no_header;
    view.header_len = 0;
    s->write_rc = amcik_amc_write(&view, sk, s->amc_fp, st->precision, &s->write_err);
    s->solved = s->more_digits = s->n_rows = 0;
    memset(s->status_count, 0, sizeof s->status_count);
    for (long f = f0; f < f1; f++) {
        size_t i = (size_t)(f - lo);
        for (size_t e = 0; e < ne; e++)
            if (s->win.row_used[i * ne + e]) {
                s->n_rows++;
                if (s->csv_fp)
                    amcik_stats_write_csv_rows(s->csv_fp, st->plan, &s->win.rows[i * ne + e], 1);
            }
        int status = s->win.frame_status[i];
        if (status < 0)
            continue;
        s->solved++;
        s->status_count[status]++;
        int more = 0;
        for (size_t bb = 0; bb < nb && !more; bb++)
            more = s->out_digits[i * nb + bb] > st->precision;
        s->more_digits += more;
    }
    if (s->csv_fp)
        fflush(s->csv_fp);
    /* A buffer that could not grow fails its writes: that is memory, not I/O. */
    if (s->amc_text.failed || s->csv_text.failed)
        s->write_rc = amcik_fail(&s->write_err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    double to_deg = st->ix->angle_rad ? 180.0 / 3.14159265358979323846 : 1.0;
    amcik_extra_init(&s->extra);
    const amcik_motion *a = &s->src, *o = &s->out;
    for (long f = f0 + 1; f < f1; f++)
        amcik_extra_jump_at(&s->extra, sk, to_deg, amcik_motion_frame(a, f - 1 - lo),
                            amcik_motion_frame(a, f - lo), amcik_motion_frame(o, f - 1 - lo),
                            amcik_motion_frame(o, f - lo), st->ix->frame_number[f]);
    for (long f = f0 + 1; f + 1 < f1; f++)
        amcik_extra_accel_at(&s->extra, sk, to_deg, amcik_motion_frame(a, f - 1 - lo),
                             amcik_motion_frame(a, f - lo), amcik_motion_frame(a, f + 1 - lo),
                             amcik_motion_frame(o, f - 1 - lo), amcik_motion_frame(o, f - lo),
                             amcik_motion_frame(o, f + 1 - lo), st->ix->frame_number[f]);
}

/* The terms across the join before block [f0, f1): jump at f0, acceleration
 * at f0 - 1 and f0 (when f0 + 1 is in the block; else the next block's f0 - 1). */
static void boundary_terms(stream *st, slot *s, long lo, long f0, long f1)
{
    const amcik_skeleton *sk = st->sk;
    size_t nc = (size_t)sk->n_channels;
    long n = st->ix->n_frames;
    double to_deg = st->ix->angle_rad ? 180.0 / 3.14159265358979323846 : 1.0;
    const double *hs0 = st->hist, *hs1 = st->hist + nc, *ho0 = st->hist + 2 * nc,
                 *ho1 = st->hist + 3 * nc;
    const double *s0 = amcik_motion_frame(&s->src, f0 - lo), *o0 = amcik_motion_frame(&s->out, f0 - lo);
    const long *num = st->ix->frame_number;
    if (f0 < 1 || st->hist_n < 1)
        return;
    amcik_extra_jump_at(&st->extra, sk, to_deg, hs1, s0, ho1, o0, num[f0]);
    if (f0 - 1 >= 1 && st->hist_n >= 2)
        amcik_extra_accel_at(&st->extra, sk, to_deg, hs0, hs1, s0, ho0, ho1, o0, num[f0 - 1]);
    if (f0 + 1 < n && f0 + 1 < f1)
        amcik_extra_accel_at(&st->extra, sk, to_deg, hs1, s0, amcik_motion_frame(&s->src, f0 + 1 - lo),
                             ho1, o0, amcik_motion_frame(&s->out, f0 + 1 - lo), num[f0]);
}

/* Keeps the last two frames of block [f0, f1) for the next join's terms. */
static void keep_history(stream *st, slot *s, long lo, long f0, long f1)
{
    size_t nc = (size_t)st->sk->n_channels, bytes = nc * sizeof(double);
    double *hs0 = st->hist, *hs1 = st->hist + nc, *ho0 = st->hist + 2 * nc, *ho1 = st->hist + 3 * nc;
    if (f1 - f0 >= 2) {
        memcpy(hs0, amcik_motion_frame(&s->src, f1 - 2 - lo), bytes);
        memcpy(ho0, amcik_motion_frame(&s->out, f1 - 2 - lo), bytes);
        st->hist_n = 2;
    } else {
        memcpy(hs0, hs1, bytes);
        memcpy(ho0, ho1, bytes);
        st->hist_n = st->hist_n < 2 ? st->hist_n + 1 : 2;
    }
    memcpy(hs1, amcik_motion_frame(&s->src, f1 - 1 - lo), bytes);
    memcpy(ho1, amcik_motion_frame(&s->out, f1 - 1 - lo), bytes);
}

/* Block b written out and counted, in block order.  Returns an error
 * (into err) or AMCIK_OK. */
static int emit(stream *st, long b, slot *s, amcik_error *err)
{
    long lo, f0, f1, hi;
    amcik_solve_block_frames(&st->g, b, &lo, &f0, &f1, &hi);
    if (s->write_rc) {
        *err = s->write_err;
        return s->write_rc;
    }
    size_t ne = (size_t)st->plan->n_eff;
    fwrite(s->amc_text.p, 1, s->amc_text.n, st->amc);
    if (st->stats)
        fwrite(s->csv_text.p, 1, s->csv_text.n, st->stats);
    s->amc_text.n = s->csv_text.n = 0;
    for (long f = f0; f < f1; f++) {
        size_t i = (size_t)(f - lo);
        for (size_t e = 0; e < ne; e++)
            if (s->win.row_used[i * ne + e]) {
                int rc = amcik_stats_acc_rows(&st->acc, &s->win.rows[i * ne + e], 1, err);
                if (rc)
                    return rc;
            }
    }
    amcik_solve_report *rep = st->rep;
    rep->frames_solved += s->solved;
    for (int k = 0; k < 4; k++)
        rep->status_count[k] += s->status_count[k];
    rep->frames_more_digits += s->more_digits;
    rep->n_rows += s->n_rows;
    boundary_terms(st, s, lo, f0, f1);
    amcik_extra_merge(&st->extra, &s->extra);
    keep_history(st, s, lo, f0, f1);
    return AMCIK_OK;
}

/* ---- The pool ------------------------------------------------------------------ */

typedef enum { NONE, DO_SWEEP, DO_JOIN, DO_FORMAT, DO_EMIT } task_kind;

/* A slot may take a new block once its block is emitted and the join
 * after it (which reads its seam) is done. */
static int slot_free(const stream *st, const slot *s)
{
    if (s->block < 0)
        return 1;
    return s->state == EMITTED &&
           (st->g.overlap == 0 || s->block + 1 >= st->g.n_blocks || st->next_join > s->block + 1);
}

/* The next step ready to run, marked taken; under lock. */
static task_kind pick(stream *st, long *block)
{
    /* Block 0, and every block without joins, is joined once swept. */
    while (st->next_join < st->next_sweep && !st->joining) {
        slot *s = slot_of(st, st->next_join);
        if (s->block != st->next_join || s->state != SWEPT)
            break;
        if (st->next_join > 0 && st->g.overlap > 0) {
            s->state = JOINING;
            st->joining = 1;
            *block = st->next_join;
            return DO_JOIN;
        }
        s->state = JOINED;
        st->next_join++;
    }
    if (!st->emitting && st->next_emit < st->next_join) {
        slot *s = slot_of(st, st->next_emit);
        if (s->block == st->next_emit && s->state == FORMATTED) {
            s->state = EMITTING;
            st->emitting = 1;
            *block = st->next_emit;
            return DO_EMIT;
        }
    }
    for (long b = st->next_emit; b < st->next_join; b++) {
        slot *s = slot_of(st, b);
        if (s->block == b && s->state == JOINED) {
            s->state = FORMATTING;
            *block = b;
            return DO_FORMAT;
        }
    }
    if (st->next_sweep < st->g.n_blocks) {
        slot *s = slot_of(st, st->next_sweep);
        if (slot_free(st, s)) {
            s->block = st->next_sweep++;
            s->state = SWEEPING;
            *block = s->block;
            return DO_SWEEP;
        }
    }
    return NONE;
}

static void fail_locked(stream *st, int rc, const amcik_error *err)
{
    if (st->rc == AMCIK_OK) {
        st->rc = rc;
        st->err = *err;
    }
    st->stop = 1;
}

/* Index t of the pool's job (pool.h): steps until the last block is
 * emitted, or, for t > 0, until nothing is left to take (below). */
static void run_steps(void *arg, int t)
{
    stream *st = arg;
    pthread_mutex_lock(&st->lock);
    while (!st->stop && st->next_emit < st->g.n_blocks) {
        long b;
        task_kind k = pick(st, &b);
        if (k == NONE) {
            /* Every sweep handed out: the steps left follow the sweeps
             * running, on their threads.  A worker asleep here would only
             * be woken to leave, and the caller would wait for that. */
            if (t > 0 && st->next_sweep >= st->g.n_blocks)
                break;
            pthread_cond_wait(&st->cond, &st->lock);
            continue;
        }
        slot *s = slot_of(st, b);
        pthread_mutex_unlock(&st->lock);
        int rc = AMCIK_OK, plan_bad = 0;
        long counted = 0;
        amcik_error err;
        switch (k) {
        case DO_SWEEP:
            counted = sweep(st, t, b, s, &plan_bad, &rc, &err);
            break;
        case DO_JOIN:
            amcik_solve_engine_join(st->engine, t, b, &s->win, &s->seam, &slot_of(st, b - 1)->seam);
            break;
        case DO_FORMAT:
            format(st, b, s);
            break;
        default:
            rc = emit(st, b, s, &err);
            break;
        }
        pthread_mutex_lock(&st->lock);
        switch (k) {
        case DO_SWEEP:
            s->state = SWEPT;
            if (counted > 0)
                st->progress_done += counted;
            if (t == 0 && counted >= 0 && st->o->progress)
                st->o->progress(st->o->progress_ctx, st->o->progress_before + st->progress_done,
                                st->progress_total);
            break;
        case DO_JOIN:
            s->state = JOINED;
            st->joining = 0;
            st->next_join++;
            break;
        case DO_FORMAT:
            s->state = FORMATTED;
            break;
        default:
            s->state = EMITTED;
            st->emitting = 0;
            st->next_emit++;
            break;
        }
        if (plan_bad) {
            st->plan_bad = 1;
            st->stop = 1;
        }
        if (rc)
            fail_locked(st, rc, &err);
        pthread_cond_broadcast(&st->cond);
    }
    pthread_cond_broadcast(&st->cond);
    pthread_mutex_unlock(&st->lock);
}

/* ---- Set-up --------------------------------------------------------------------- */

/* Frames selected by o->frames with some constraint active: the progress total. */
static long frames_to_solve(const stream *st)
{
    const amcik_plan_ranges *r = &st->ranges;
    long count = 0, *k = calloc((size_t)(r->n > 0 ? r->n : 1), sizeof *k);
    if (!k)
        return 0;
    for (int i = 0; i < r->n; i++)
        k[i] = r->first[i];
    for (long f = 0; f < st->ix->n_frames; f++) {
        int any = 0;
        for (int i = 0; i < r->n; i++) {
            while (k[i] < r->first[i + 1] && r->f1[k[i]] < f)
                k[i]++;
            any |= k[i] < r->first[i + 1] && r->f0[k[i]] <= f;
        }
        if (any && (!st->o->frames || amcik_frameset_contains(st->o->frames, st->ix->frame_number[f])))
            count++;
    }
    free(k);
    return count;
}

/* The pins' points: every block's own frames read and gathered in order. */
static int gather_pins(stream *st, amcik_error *err)
{
    slot *s = &st->slots[0];
    for (long b = 0; b < st->g.n_blocks; b++) {
        long lo, f0, f1, hi;
        amcik_solve_block_frames(&st->g, b, &lo, &f0, &f1, &hi);
        if (amcik_amc_read_window(&st->readers[0], f0, f1 - f0, &s->src) != AMCIK_OK)
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0, "the motion changed while it was read");
        int rc = amcik_plan_ranges_gather(&st->ranges, st->sk, st->sc, NULL, &s->src, f0, f0, f1,
                                          &st->poses[0], err);
        if (rc)
            return rc;
    }
    amcik_plan_ranges_finish(&st->ranges, st->sc);
    return AMCIK_OK;
}

/* Some block met a target that is not a finite point: the first in script
 * and frame order, as amcik_plan_from_script() finds it. */
static int first_bad_target(stream *st, amcik_error *err)
{
    slot *s = &st->slots[0];
    int best = -1;
    long best_frame = -1;
    for (long b = 0; b < st->g.n_blocks; b++) {
        long lo, f0, f1, hi;
        amcik_solve_block_frames(&st->g, b, &lo, &f0, &f1, &hi);
        if (amcik_amc_read_window(&st->readers[0], f0, f1 - f0, &s->src) != AMCIK_OK)
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0, "the motion changed while it was read");
        int bad;
        long bad_frame;
        amcik_plan_targets(&st->ranges, 0, st->plan->n_eff, st->sk, st->sc, NULL, &s->src, f0, f0, f1,
                           s->t, &st->poses[0], &bad, &bad_frame);
        if (bad == -2)
            return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        if (bad >= 0 && (best < 0 || bad < best)) {
            best = bad;
            best_frame = bad_frame;
        }
    }
    return amcik_plan_target_error(st->sc, st->ix, best < 0 ? 0 : best, best_frame < 0 ? 0 : best_frame,
                                   err);
}

static void release(stream *st)
{
    for (int k = 0; st->slots && k < st->n_slots; k++) {
        slot *s = &st->slots[k];
        if (s->amc_fp)
            fclose(s->amc_fp);
        if (s->csv_fp)
            fclose(s->csv_fp);
        if (s->amc_text.own)
            free(s->amc_text.p);
        if (s->csv_text.own)
            free(s->csv_text.p);
    }
    free(st->slots);
    amcik_big_free(st->arena, st->arena_size);
    for (int t = 0; st->readers && t < st->threads; t++)
        amcik_amc_window_reader_release(&st->readers[t]);
    for (int t = 0; st->poses && t < st->threads; t++)
        amcik_pose_release(&st->poses[t]);
    free(st->readers);
    free(st->poses);
    free(st->hist);
    amcik_solve_engine_free(st->engine);
    amcik_plan_ranges_release(&st->ranges);
    amcik_pool_free(st->own_pool);
}

static int setup(stream *st, amcik_error *err)
{
    const amcik_skeleton *sk = st->sk;
    int rc = amcik_plan_alloc(st->plan, st->sc->n_constraints, 0, sk->n_channels, err);
    if (rc)
        return rc;
    amcik_plan_set_solver(st->plan, &st->sc->solver);
    amcik_plan_set_stiffness(st->plan, &st->sc->solver, sk, NULL);
    amcik_plan_script_effectors(st->plan, 0, sk, st->sc, NULL);
    st->ne = st->plan->n_eff > 0 ? st->plan->n_eff : 1;
    if ((rc = amcik_plan_ranges_init(&st->ranges, st->sc, st->ix, err)) != AMCIK_OK ||
        (rc = amcik_solve_engine_new(&st->engine, sk, st->plan, st->ix->n_frames, st->ix->angle_rad,
                                     st->o, st->threads, err)) != AMCIK_OK)
        return rc;
    amcik_solve_engine_geometry(st->engine, &st->g);
    long before = st->g.overlap ? (st->g.lead_in > 1 ? st->g.lead_in : 1) : 0;
    st->cap = st->g.block + before + st->g.overlap;
    if (st->cap > st->ix->n_frames)
        st->cap = st->ix->n_frames > 0 ? st->ix->n_frames : 1;
    /* Enough slots that every thread has a block to sweep while others wait
     * to be joined and emitted. */
    st->n_slots = st->threads + 2;
    if (st->n_slots > st->g.n_blocks)
        st->n_slots = st->g.n_blocks > 0 ? (int)st->g.n_blocks : 1;
    if (st->n_slots < 2 && st->g.n_blocks > 1)
        st->n_slots = 2;
    st->slots = calloc((size_t)st->n_slots, sizeof *st->slots);
    st->readers = calloc((size_t)st->threads, sizeof *st->readers);
    st->poses = calloc((size_t)st->threads, sizeof *st->poses);
    st->hist = malloc(4 * (size_t)sk->n_channels * sizeof *st->hist);
    if (!st->slots || !st->readers || !st->poses || !st->hist)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    for (int t = 0; t < st->threads; t++)
        if ((rc = amcik_amc_window_reader_init(&st->readers[t], st->ix, sk, err)) != AMCIK_OK ||
            (rc = amcik_pose_init(&st->poses[t], sk, err)) != AMCIK_OK)
            return rc;
    /* A changed line is rarely much longer than the source's: room for the
     * largest block and a quarter, more only if it grows past that. */
    size_t amc_bytes = largest_block_text(st) * 5 / 4 + 4096;
    size_t csv_bytes = st->stats ? (size_t)st->g.block * (size_t)st->ne * 256 : 0;
    st->arena_size = layout(st, NULL, amc_bytes, csv_bytes);
    if (!(st->arena = amcik_big_alloc(st->arena_size)))
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    layout(st, st->arena, amc_bytes, csv_bytes);
    for (int k = 0; k < st->n_slots; k++) {
        slot *s = &st->slots[k];
        s->block = -1;
        s->amc_fp = membuf_open(&s->amc_text);
        s->csv_fp = st->stats ? membuf_open(&s->csv_text) : NULL;
        if (!s->amc_fp || (st->stats && !s->csv_fp))
            return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}

int amcik_solve_stream(const amcik_skeleton *sk, const amcik_script *sc,
                       const amcik_motion *index, const amcik_solve_options *o, FILE *amc,
                       FILE *stats, amcik_plan *plan, amcik_solve_report *rep,
                       amcik_constraint_summary *sum, amcik_error *err)
{
    double t0 = now_seconds();
    stream st;
    memset(&st, 0, sizeof st);
    memset(rep, 0, sizeof *rep);
    amcik_plan_init(plan);
    st.sk = sk;
    st.sc = sc;
    st.ix = index;
    st.o = o;
    st.plan = plan;
    st.amc = amc;
    st.stats = stats;
    st.rep = rep;
    st.threads = o->threads < 1 ? 1 : o->threads;
    st.pool = o->pool;
    st.precision = o->precision ? o->precision : AMCIK_AMC_PRECISION;
    if (!amcik_stream_supports(sc))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "the coherence passes need the whole clip");
    int rc = AMCIK_OK;
    if (!st.pool && st.threads > 1)
        rc = amcik_pool_new(&st.own_pool, st.threads, err);
    st.pool = st.pool ? st.pool : st.own_pool;
    if (st.threads > amcik_pool_size(st.pool))
        st.threads = amcik_pool_size(st.pool);
    if (rc == AMCIK_OK)
        rc = setup(&st, err);
    if (rc == AMCIK_OK && amcik_plan_ranges_pins(&st.ranges, sc))
        rc = gather_pins(&st, err);
    if (rc == AMCIK_OK)
        rc = amcik_stats_acc_init(&st.acc, plan, sum, err);
    if (rc) {
        release(&st);
        amcik_plan_release(plan);
        return rc;
    }
    amcik_extra_init(&st.extra);
    long count = frames_to_solve(&st);
    st.progress_total = o->progress_before + count + o->progress_after;
    fwrite(index->text, 1, index->header_len, amc);
    if (stats)
        amcik_stats_write_csv_header(stats);
    pthread_mutex_init(&st.lock, NULL);
    pthread_cond_init(&st.cond, NULL);
    amcik_pool_run(st.pool, st.threads, run_steps, &st);
    rc = st.rc;
    if (st.plan_bad)
        rc = first_bad_target(&st, err);
    else if (rc)
        *err = st.err;
    pthread_cond_destroy(&st.cond);
    pthread_mutex_destroy(&st.lock);
    if (rc == AMCIK_OK && o->progress)
        o->progress(o->progress_ctx, o->progress_before + count, st.progress_total);
    if (rc == AMCIK_OK && (fflush(amc) != 0 || ferror(amc) || (stats && (fflush(stats) != 0 || ferror(stats)))))
        rc = amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "write error: %s", strerror(errno));
    if (rc == AMCIK_OK) {
        amcik_stats_acc_finish(&st.acc);
        rep->frames = index->n_frames;
        rep->max_extra_jump_deg = st.extra.jump;
        rep->jump_frame = st.extra.jump_frame;
        rep->jump_bone = st.extra.jump_bone;
        rep->jump_dof = st.extra.jump_dof;
        rep->max_extra_accel_deg = st.extra.accel;
        rep->accel_frame = st.extra.accel_frame;
        rep->accel_bone = st.extra.accel_bone;
        rep->accel_dof = st.extra.accel_dof;
        rep->precision = st.precision;
        rep->wall_seconds = now_seconds() - t0;
    } else {
        amcik_stats_acc_release(&st.acc);
        amcik_solve_report_release(rep);
        amcik_plan_release(plan);
    }
    release(&st);
    return rc;
}
