/*
 * figures.c - the numbers behind the pictures (figures.h): foot heights
 * and speeds by FK, the statistics laid out over the frames, the frames a
 * constraint holds a foot, and the channels a solve moved.
 */
#include "amcik/figures.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int nomem(amcik_error *err)
{
    return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
}

void amcik_feet_figure_init(amcik_feet_figure *f)
{
    memset(f, 0, sizeof *f);
    amcik_contacts_init(&f->contacts);
}

void amcik_feet_figure_release(amcik_feet_figure *f)
{
    if (!f)
        return;
    free(f->bones);
    free(f->pos);
    free(f->height);
    free(f->speed);
    amcik_contacts_release(&f->contacts);
    amcik_feet_figure_init(f);
}

int amcik_figure_feet(amcik_feet_figure *out, const amcik_skeleton *sk, const amcik_motion *m,
                      const int *feet, int n_feet, const amcik_contact_params *p,
                      amcik_error *err)
{
    amcik_feet_figure_init(out);
    long n = m->n_frames;
    size_t cells = (size_t)(n > 0 ? n : 1) * (size_t)(n_feet > 0 ? n_feet : 1);
    out->n_feet = n_feet;
    out->n_frames = n;
    out->bones = malloc((size_t)(n_feet > 0 ? n_feet : 1) * sizeof *out->bones);
    out->pos = malloc(cells * 3 * sizeof *out->pos);
    out->height = malloc(cells * sizeof *out->height);
    out->speed = malloc(cells * sizeof *out->speed);
    if (!out->bones || !out->pos || !out->height || !out->speed) {
        amcik_feet_figure_release(out);
        return nomem(err);
    }
    if (n_feet == 0)
        return AMCIK_OK;
    memcpy(out->bones, feet, (size_t)n_feet * sizeof *feet);
    int rc = amcik_feet_positions(sk, m, feet, n_feet, out->pos, err);
    if (rc == AMCIK_OK && n > 0)
        rc = amcik_contacts_find(&out->contacts, out->pos, n, n_feet, p, err);
    if (rc != AMCIK_OK) {
        amcik_feet_figure_release(out);
        return rc;
    }
    for (long f = 0; f < n; f++)
        for (int i = 0; i < n_feet; i++) {
            const double *a = out->pos + 3 * ((f > 0 ? f - 1 : f) * n_feet + i);
            const double *b = out->pos + 3 * ((f + 1 < n ? f + 1 : f) * n_feet + i);
            double span = (double)((f + 1 < n ? f + 1 : f) - (f > 0 ? f - 1 : f));
            double dx = b[0] - a[0], dz = b[2] - a[2];
            out->height[f * n_feet + i] = out->pos[3 * (f * n_feet + i) + 1];
            out->speed[f * n_feet + i] = span > 0 ? sqrt(dx * dx + dz * dz) / span : 0;
        }
    return AMCIK_OK;
}

void amcik_error_figure_init(amcik_error_figure *e)
{
    memset(e, 0, sizeof *e);
}

void amcik_error_figure_release(amcik_error_figure *e)
{
    if (!e)
        return;
    free(e->before);
    free(e->after);
    free(e->iterations);
    free(e->target);
    free(e->achieved);
    amcik_error_figure_init(e);
}

int amcik_figure_errors(amcik_error_figure *out, const amcik_stats_table *t,
                        const amcik_motion *m, const char *motion_path, amcik_error *err)
{
    amcik_error_figure_init(out);
    out->n = t->n_names;
    out->n_frames = m->n_frames;
    size_t cells = (size_t)(t->n_names > 0 ? t->n_names : 1) * (size_t)(m->n_frames > 0 ? m->n_frames : 1);
    out->before = malloc(cells * sizeof *out->before);
    out->after = malloc(cells * sizeof *out->after);
    out->iterations = malloc(cells * sizeof *out->iterations);
    out->target = malloc(cells * 3 * sizeof *out->target);
    out->achieved = malloc(cells * 3 * sizeof *out->achieved);
    if (!out->before || !out->after || !out->iterations || !out->target || !out->achieved) {
        amcik_error_figure_release(out);
        return nomem(err);
    }
    for (size_t i = 0; i < cells; i++) {
        out->before[i] = out->after[i] = out->iterations[i] = NAN;
        for (int k = 0; k < 3; k++)
            out->target[3 * i + k] = out->achieved[3 * i + k] = NAN;
    }
    /* Rows come in frame order (the reader checks), so one forward walk
     * over the motion's frames finds each. */
    long f = 0;
    for (long r = 0; r < t->n_rows; r++) {
        const amcik_solve_row *row = &t->rows[r];
        while (f < m->n_frames && m->frame_number[f] < row->frame)
            f++;
        if (f >= m->n_frames || m->frame_number[f] != row->frame) {
            long line = t->line ? t->line[r] : 0;
            int rc = amcik_fail(err, AMCIK_E_DATA, t->path, line, 1,
                                "frame %ld is not a frame of '%s'", row->frame,
                                motion_path ? motion_path : "the motion");
            amcik_error_figure_release(out);
            return rc;
        }
        size_t i = (size_t)row->eff * (size_t)m->n_frames + (size_t)f;
        out->before[i] = row->error_before;
        out->after[i] = row->error_after;
        out->iterations[i] = row->iterations;
        for (int k = 0; k < 3; k++) {
            out->target[3 * i + k] = row->target[k];
            out->achieved[3 * i + k] = row->achieved[k];
        }
    }
    return AMCIK_OK;
}

void amcik_figure_held(unsigned char *held, const amcik_error_figure *e,
                       const amcik_feet_figure *feet, double body)
{
    long n = feet->n_frames;
    int nf = feet->n_feet;
    double tol = AMCIK_HELD_TOL * body;
    memset(held, 0, (size_t)(n * nf));
    for (int c = 0; c < e->n && n == e->n_frames; c++)
        for (long f = 0; f < n; f++) {
            const double *a = e->achieved + 3 * ((size_t)c * (size_t)n + (size_t)f);
            if (!isfinite(a[0]))
                continue;
            for (int i = 0; i < nf; i++) {
                const double *p = feet->pos + 3 * (f * nf + i);
                double dx = a[0] - p[0], dy = a[1] - p[1], dz = a[2] - p[2];
                if (dx * dx + dy * dy + dz * dz <= tol * tol)
                    held[f * nf + i] = 1;
            }
        }
}

void amcik_channels_figure_init(amcik_channels_figure *c)
{
    memset(c, 0, sizeof *c);
}

void amcik_channels_figure_release(amcik_channels_figure *c)
{
    if (!c)
        return;
    free(c->c);
    free(c->src);
    free(c->res);
    amcik_channels_figure_init(c);
}

static int by_delta(const void *pa, const void *pb)
{
    const amcik_channel_curve *a = pa, *b = pb;
    if (a->max_delta != b->max_delta)
        return a->max_delta < b->max_delta ? 1 : -1;
    return (a->chan_res > b->chan_res) - (a->chan_res < b->chan_res);
}

/* Multiplier from a motion's values of channel kind into the figure's unit. */
static double unit_of(int kind, const amcik_motion *m)
{
    return kind >= AMCIK_CH_RX && kind <= AMCIK_CH_RZ ? amcik_motion_angle_scale(m) * 180.0 / 3.14159265358979323846
                                                      : 1.0;
}

int amcik_figure_channels(amcik_channels_figure *out, const amcik_skeleton *src_sk,
                          const amcik_motion *src, const amcik_skeleton *res_sk,
                          const amcik_motion *res, int max, amcik_error *err)
{
    amcik_channels_figure_init(out);
    if (src->n_frames != res->n_frames)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "the motions have %ld and %ld frames",
                          src->n_frames, res->n_frames);
    long n = src->n_frames;
    out->n_frames = n;
    out->c = malloc((size_t)(res_sk->n_channels > 0 ? res_sk->n_channels : 1) * sizeof *out->c);
    if (!out->c)
        return nomem(err);
    int found = 0;
    for (int b = 0; b < res_sk->n_bones; b++) {
        const amcik_bone *rb = &res_sk->bones[b];
        int sb = b == 0 ? 0 : amcik_skeleton_find_bone(src_sk, rb->name);
        if (sb < 0)
            continue;
        const amcik_bone *s = &src_sk->bones[sb];
        for (int k = 0; k < rb->n_dof; k++) {
            int ks = -1;
            for (int j = 0; j < s->n_dof; j++)
                if (s->dof[j] == rb->dof[k])
                    ks = j;
            if (ks < 0)
                continue;
            amcik_channel_curve cv;
            memset(&cv, 0, sizeof cv);
            snprintf(cv.name, sizeof cv.name, "%s %s", rb->name, amcik_channel_name(rb->dof[k]));
            cv.bone = b;
            cv.kind = rb->dof[k];
            cv.chan_src = s->chan_offset + ks;
            cv.chan_res = rb->chan_offset + k;
            double us = unit_of(cv.kind, src), ur = unit_of(cv.kind, res);
            double lim = cv.kind >= AMCIK_CH_RX && cv.kind <= AMCIK_CH_RZ
                             ? amcik_skeleton_angle_scale(res_sk) * 180.0 / 3.14159265358979323846 : 1.0;
            cv.lo = isfinite(rb->limits[k][0]) ? rb->limits[k][0] * lim : -HUGE_VAL;
            cv.hi = isfinite(rb->limits[k][1]) ? rb->limits[k][1] * lim : HUGE_VAL;
            int same_unit = us == ur;
            for (long f = 0; f < n; f++) {
                double a = amcik_motion_frame(src, f)[cv.chan_src];
                double z = amcik_motion_frame(res, f)[cv.chan_res];
                /* Same unit: any difference of the values as read counts. */
                double d = same_unit ? fabs(z - a) * us : fabs(z * ur - a * us);
                if (same_unit ? z != a : d > 1e-9)
                    cv.max_delta = d > cv.max_delta ? d : cv.max_delta;
            }
            if (cv.max_delta > 0)
                out->c[found++] = cv;
        }
    }
    qsort(out->c, (size_t)found, sizeof *out->c, by_delta);
    out->n = max > 0 && found > max ? max : found;
    size_t cells = (size_t)(out->n > 0 ? out->n : 1) * (size_t)(n > 0 ? n : 1);
    out->src = malloc(cells * sizeof *out->src);
    out->res = malloc(cells * sizeof *out->res);
    if (!out->src || !out->res) {
        amcik_channels_figure_release(out);
        return nomem(err);
    }
    for (int i = 0; i < out->n; i++) {
        const amcik_channel_curve *cv = &out->c[i];
        double us = unit_of(cv->kind, src), ur = unit_of(cv->kind, res);
        for (long f = 0; f < n; f++) {
            out->src[(size_t)i * (size_t)n + (size_t)f] = amcik_motion_frame(src, f)[cv->chan_src] * us;
            out->res[(size_t)i * (size_t)n + (size_t)f] = amcik_motion_frame(res, f)[cv->chan_res] * ur;
        }
    }
    return AMCIK_OK;
}
