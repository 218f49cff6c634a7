/*
 * pictures.c - the pictures of a run (report.h): the figures of
 * figures.h computed once per report, then laid out as charts (chart.h)
 * or as the contact sheet (sheet.h) on a canvas.
 */
#include "amcik/report.h"
#include "amcik/chart.h"
#include "amcik/retarget.h"
#include "amcik/sheet.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define WIDTH 900.0
#define PANEL_H 120.0
#define BEFORE_COLOUR 0x888888
#define ITER_COLOUR 0x9467bd
#define LIMIT_COLOUR 0xd62728
#define LINE_COLOUR 0x777777

static const char *const names[AMCIK_PIC_COUNT] = {
    "feet-height", "feet-speed", "errors", "iterations", "channels", "sheet",
};

const char *amcik_picture_name(int pic)
{
    return pic >= 0 && pic < AMCIK_PIC_COUNT ? names[pic] : "?";
}

void amcik_report_init(amcik_report *r)
{
    memset(r, 0, sizeof *r);
    amcik_feet_figure_init(&r->feet_src);
    amcik_feet_figure_init(&r->feet_res);
    amcik_error_figure_init(&r->errors);
    amcik_channels_figure_init(&r->channels);
}

void amcik_report_release(amcik_report *r)
{
    if (!r)
        return;
    free(r->frame_x);
    free(r->res_foot);
    free(r->held);
    amcik_feet_figure_release(&r->feet_src);
    amcik_feet_figure_release(&r->feet_res);
    amcik_error_figure_release(&r->errors);
    amcik_channels_figure_release(&r->channels);
    amcik_report_init(r);
}

static int same_frames(const amcik_motion *a, const amcik_motion *b)
{
    if (a->n_frames != b->n_frames)
        return 0;
    for (long f = 0; f < a->n_frames; f++)
        if (a->frame_number[f] != b->frame_number[f])
            return 0;
    return 1;
}

int amcik_report_prepare(amcik_report *r, const amcik_report_input *in, amcik_error *err)
{
    amcik_report_init(r);
    r->in = in;
    long n = in->m->n_frames;
    int rc = AMCIK_OK;
    r->frame_x = malloc((size_t)(n > 0 ? n : 1) * sizeof *r->frame_x);
    r->res_foot = malloc((size_t)(in->n_feet > 0 ? in->n_feet : 1) * sizeof *r->res_foot);
    if (!r->frame_x || !r->res_foot) {
        amcik_report_release(r);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (long f = 0; f < n; f++)
        r->frame_x[f] = (double)in->m->frame_number[f];
    if (in->res && !same_frames(in->m, in->res)) {
        long a0 = n ? in->m->frame_number[0] : 0, a1 = n ? in->m->frame_number[n - 1] : 0;
        long rn = in->res->n_frames;
        rc = amcik_fail(err, AMCIK_E_DATA, in->result_path, 0, 0,
                        "the result has %ld frames (%ld-%ld) but the source %ld (%ld-%ld): not its result",
                        rn, rn ? in->res->frame_number[0] : 0, rn ? in->res->frame_number[rn - 1] : 0,
                        n, a0, a1);
        amcik_report_release(r);
        return rc;
    }
    amcik_contact_params cp = in->contacts;
    r->body_src = amcik_hip_height(in->sk, in->feet, in->n_feet);
    cp.body = r->body_src;
    rc = amcik_figure_feet(&r->feet_src, in->sk, in->m, in->feet, in->n_feet, &cp, err);
    if (rc == AMCIK_OK && in->res) {
        int *rf = malloc((size_t)(in->n_feet > 0 ? in->n_feet : 1) * sizeof *rf), nrf = 0;
        if (!rf)
            rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        for (int i = 0; rc == AMCIK_OK && i < in->n_feet; i++) {
            int b = amcik_skeleton_find_bone(in->res_sk, in->sk->bones[in->feet[i]].name);
            r->res_foot[i] = b > 0 ? nrf : -1;
            if (b > 0)
                rf[nrf++] = b;
        }
        if (rc == AMCIK_OK) {
            r->body_res = amcik_hip_height(in->res_sk, rf, nrf);
            cp.body = r->body_res;
            rc = amcik_figure_feet(&r->feet_res, in->res_sk, in->res, rf, nrf, &cp, err);
        }
        free(rf);
    } else {
        for (int i = 0; i < in->n_feet; i++)
            r->res_foot[i] = -1;
    }
    if (rc == AMCIK_OK && in->res) {
        rc = amcik_figure_channels(&r->channels, in->sk, in->m, in->res_sk, in->res,
                                   in->max_channels == 0 ? AMCIK_REPORT_CHANNELS
                                   : in->max_channels < 0 ? 0 : in->max_channels, err);
        r->has_channels = rc == AMCIK_OK && r->channels.n > 0;
    }
    if (rc == AMCIK_OK && in->stats) {
        const amcik_motion *sm = in->res ? in->res : in->m;
        rc = amcik_figure_errors(&r->errors, in->stats, sm, in->res ? in->result_path : in->motion_path, err);
        r->has_errors = rc == AMCIK_OK && r->errors.n > 0;
    }
    if (rc == AMCIK_OK && in->res) {
        size_t cells = (size_t)(n > 0 ? n : 1) * (size_t)(r->feet_res.n_feet > 0 ? r->feet_res.n_feet : 1);
        r->held = calloc(cells, 1);
        if (!r->held)
            rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        else if (r->has_errors)
            amcik_figure_held(r->held, &r->errors, &r->feet_res, r->body_res);
    }
    if (rc != AMCIK_OK)
        amcik_report_release(r);
    return rc;
}

int amcik_report_has(const amcik_report *r, int pic)
{
    switch (pic) {
    case AMCIK_PIC_FEET_HEIGHT:
    case AMCIK_PIC_FEET_SPEED:
        return r->feet_src.n_feet > 0 && r->in->m->n_frames > 0;
    case AMCIK_PIC_ERRORS:
    case AMCIK_PIC_ITERATIONS:
        return r->has_errors;
    case AMCIK_PIC_CHANNELS:
        return r->has_channels;
    case AMCIK_PIC_SHEET:
        return r->in->m->n_frames > 0;
    default:
        return 0;
    }
}

/* Scratch for one chart: panels and what they point at. */
typedef struct layout {
    amcik_panel *panels;
    amcik_series *series;
    amcik_band *bands;
    amcik_yband *ybands;
    amcik_hline *hlines;
    char (*titles)[192];
    char (*labels)[64];
    int ns, nb, nyb, nh;
} layout;

static void layout_release(layout *l)
{
    free(l->panels);
    free(l->series);
    free(l->bands);
    free(l->ybands);
    free(l->hlines);
    free(l->titles);
    free(l->labels);
}

static int layout_alloc(layout *l, int panels, int series, int bands, int hlines, amcik_error *err)
{
    memset(l, 0, sizeof *l);
    l->panels = calloc((size_t)(panels > 0 ? panels : 1), sizeof *l->panels);
    l->series = calloc((size_t)(series > 0 ? series : 1), sizeof *l->series);
    l->bands = calloc((size_t)(bands > 0 ? bands : 1), sizeof *l->bands);
    l->ybands = calloc((size_t)(panels > 0 ? 2 * panels : 1), sizeof *l->ybands);
    l->hlines = calloc((size_t)(hlines > 0 ? hlines : 1), sizeof *l->hlines);
    l->titles = calloc((size_t)(panels > 0 ? panels : 1), sizeof *l->titles);
    l->labels = calloc((size_t)(hlines > 0 ? hlines : 1), sizeof *l->labels);
    if (!l->panels || !l->series || !l->bands || !l->ybands || !l->hlines || !l->titles || !l->labels) {
        layout_release(l);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}

static amcik_series curve(const amcik_report *r, const double *y, long colour, int dash,
                          const char *label)
{
    amcik_series s = {r->frame_x, y, r->in->m->n_frames, colour, 1.5, dash, label};
    return s;
}

/* Frame ranges where flags[f * stride + i] is set, as bands. */
static int add_runs(layout *l, const unsigned char *flags, long n, int stride, int i, long colour,
                    double opacity, double top, double bottom, const double *frame_x)
{
    int added = 0;
    for (long f = 0; f < n;) {
        if (!flags[f * stride + i]) {
            f++;
            continue;
        }
        long a = f;
        while (f < n && flags[f * stride + i])
            f++;
        amcik_band b = {frame_x[a], frame_x[f - 1], colour, opacity, top, bottom};
        l->bands[l->nb++] = b;
        added++;
    }
    return added;
}

static long count_runs(const unsigned char *flags, long n, int stride, int i)
{
    long runs = 0;
    for (long f = 0; f < n; f++)
        if (flags[f * stride + i] && (f == 0 || !flags[(f - 1) * stride + i]))
            runs++;
    return runs;
}

static int draw_chart(const amcik_report *r, amcik_canvas *c, amcik_canvas_kind kind, FILE *fp,
                      int standalone, double scale, const char *title, const layout *l, int n_panels,
                      const amcik_series *legend, int n_legend, const char *name, amcik_error *err)
{
    amcik_chart ch = {title, "frame", WIDTH, PANEL_H, r->frame_x[0],
                      r->frame_x[r->in->m->n_frames - 1], n_panels, l->panels, n_legend, legend};
    char attrs[128];
    snprintf(attrs, sizeof attrs, "class=\"plot\" data-picture=\"%s\"", name);
    int rc = amcik_canvas_begin(c, kind, fp, WIDTH, amcik_chart_height(&ch), 0xffffff, scale,
                                standalone, attrs, err);
    if (rc == AMCIK_OK)
        rc = amcik_chart_draw(c, &ch, err);
    int rc2 = amcik_canvas_end(c, err);
    return rc != AMCIK_OK ? rc : rc2;
}

static int draw_feet(const amcik_report *r, int speed, amcik_canvas_kind kind, FILE *fp,
                     int standalone, double scale, amcik_error *err)
{
    const amcik_feet_figure *fs = &r->feet_src, *fr = &r->feet_res;
    const amcik_report_input *in = r->in;
    long n = in->m->n_frames;
    long bands = 0;
    for (int i = 0; i < fs->n_feet; i++) {
        bands += count_runs(fs->contacts.in_contact, n, fs->n_feet, i);
        if (r->held && r->res_foot[i] >= 0)
            bands += count_runs(r->held, n, fr->n_feet, r->res_foot[i]);
    }
    layout l;
    int rc = layout_alloc(&l, fs->n_feet, 2 * fs->n_feet, (int)bands, 2 * fs->n_feet, err);
    if (rc != AMCIK_OK)
        return rc;
    double *col = malloc((size_t)(2 * fs->n_feet) * (size_t)n * sizeof *col);
    if (!col) {
        layout_release(&l);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (int i = 0; i < fs->n_feet; i++) {
        amcik_panel *p = &l.panels[i];
        const char *foot = in->sk->bones[fs->bones[i]].name;
        snprintf(l.titles[i], sizeof l.titles[i], "%s %s%s", foot,
                 speed ? "horizontal speed (units per frame)" : "height (units)",
                 fs->contacts.n ? "; shaded: contacts of the source" : "");
        p->title = l.titles[i];
        double *ys = col + (size_t)(2 * i) * (size_t)n, *yr = ys + n;
        const double *src = speed ? fs->speed : fs->height;
        for (long f = 0; f < n; f++)
            ys[f] = src[f * fs->n_feet + i];
        p->series = &l.series[l.ns];
        l.series[l.ns++] = curve(r, ys, AMCIK_COLOUR_SOURCE, 0, NULL);
        p->n_series = 1;
        int j = r->res_foot[i];
        if (j >= 0) {
            const double *res = speed ? fr->speed : fr->height;
            for (long f = 0; f < n; f++)
                yr[f] = res[f * fr->n_feet + j];
            l.series[l.ns++] = curve(r, yr, AMCIK_COLOUR_RESULT, 0, NULL);
            p->n_series = 2;
        }
        p->bands = &l.bands[l.nb];
        p->n_bands = add_runs(&l, fs->contacts.in_contact, n, fs->n_feet, i, AMCIK_COLOUR_SOURCE,
                              0.13, 0, 0, r->frame_x);
        if (r->held && j >= 0)
            p->n_bands += add_runs(&l, r->held, n, fr->n_feet, j, AMCIK_COLOUR_RESULT, 0.45, 0, 0.88,
                                   r->frame_x);
        if (!speed && fs->contacts.feet) {
            const amcik_contact_foot *cf = &fs->contacts.feet[i];
            p->hlines = &l.hlines[l.nh];
            snprintf(l.labels[l.nh], sizeof l.labels[l.nh], "floor %.4g", cf->floor);
            amcik_hline h1 = {cf->floor, LINE_COLOUR, 4, l.labels[l.nh]};
            l.hlines[l.nh++] = h1;
            snprintf(l.labels[l.nh], sizeof l.labels[l.nh], "contact height %.4g", cf->floor + cf->height);
            amcik_hline h2 = {cf->floor + cf->height, LINE_COLOUR, 2, l.labels[l.nh]};
            l.hlines[l.nh++] = h2;
            p->n_hlines = 2;
        }
    }
    amcik_series legend[2] = {{NULL, NULL, 0, AMCIK_COLOUR_SOURCE, 2, 0, "source"},
                              {NULL, NULL, 0, AMCIK_COLOUR_RESULT, 2, 0, "result"}};
    amcik_canvas c;
    rc = draw_chart(r, &c, kind, fp, standalone, scale,
                    speed ? "Feet: horizontal speed" : "Feet: height", &l, fs->n_feet, legend,
                    in->res ? 2 : 1, speed ? "feet-speed" : "feet-height", err);
    free(col);
    layout_release(&l);
    return rc;
}

static int draw_errors(const amcik_report *r, int iterations, amcik_canvas_kind kind, FILE *fp,
                       int standalone, double scale, amcik_error *err)
{
    const amcik_error_figure *e = &r->errors;
    long n = r->in->m->n_frames;
    layout l;
    int rc = layout_alloc(&l, e->n, 2 * e->n, 0, 0, err);
    if (rc != AMCIK_OK)
        return rc;
    for (int i = 0; i < e->n; i++) {
        amcik_panel *p = &l.panels[i];
        const char *name = r->in->stats->names[i];
        snprintf(l.titles[i], sizeof l.titles[i], "%s: %s", name,
                 iterations ? "iterations" : "error (units)");
        p->title = l.titles[i];
        p->series = &l.series[l.ns];
        if (iterations) {
            l.series[l.ns++] = curve(r, e->iterations + (size_t)i * (size_t)n, ITER_COLOUR, 0, NULL);
            p->n_series = 1;
        } else {
            l.series[l.ns++] = curve(r, e->before + (size_t)i * (size_t)n, BEFORE_COLOUR, 3, NULL);
            l.series[l.ns++] = curve(r, e->after + (size_t)i * (size_t)n, AMCIK_COLOUR_RESULT, 0, NULL);
            p->n_series = 2;
        }
    }
    amcik_series legend[2] = {{NULL, NULL, 0, BEFORE_COLOUR, 2, 3, "before"},
                              {NULL, NULL, 0, AMCIK_COLOUR_RESULT, 2, 0, "after"}};
    amcik_series legend_it = {NULL, NULL, 0, ITER_COLOUR, 2, 0, "iterations"};
    amcik_canvas c;
    rc = draw_chart(r, &c, kind, fp, standalone, scale,
                    iterations ? "Constraints: iterations per frame" : "Constraints: error before and after",
                    &l, e->n, iterations ? &legend_it : legend, iterations ? 1 : 2,
                    iterations ? "iterations" : "errors", err);
    layout_release(&l);
    return rc;
}

static int draw_channels(const amcik_report *r, amcik_canvas_kind kind, FILE *fp, int standalone,
                         double scale, amcik_error *err)
{
    const amcik_channels_figure *ch = &r->channels;
    long n = r->in->m->n_frames;
    layout l;
    int rc = layout_alloc(&l, ch->n, 2 * ch->n, 0, 2 * ch->n, err);
    if (rc != AMCIK_OK)
        return rc;
    for (int i = 0; i < ch->n; i++) {
        const amcik_channel_curve *cv = &ch->c[i];
        amcik_panel *p = &l.panels[i];
        int rot = cv->kind >= AMCIK_CH_RX && cv->kind <= AMCIK_CH_RZ;
        snprintf(l.titles[i], sizeof l.titles[i], "%s (%s), moved up to %.4g", cv->name,
                 rot ? "degrees" : "units", cv->max_delta);
        p->title = l.titles[i];
        const double *ys = ch->src + (size_t)i * (size_t)n, *yr = ch->res + (size_t)i * (size_t)n;
        p->series = &l.series[l.ns];
        l.series[l.ns++] = curve(r, ys, AMCIK_COLOUR_SOURCE, 0, NULL);
        l.series[l.ns++] = curve(r, yr, AMCIK_COLOUR_RESULT, 0, NULL);
        p->n_series = 2;
        /* A limit far from the curves would flatten them: it is drawn only
         * within half the curves' span of them. */
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (long f = 0; f < n; f++) {
            lo = ys[f] < lo ? ys[f] : lo;
            lo = yr[f] < lo ? yr[f] : lo;
            hi = ys[f] > hi ? ys[f] : hi;
            hi = yr[f] > hi ? yr[f] : hi;
        }
        double reach = (hi - lo) * 0.5 + 1e-9;
        p->hlines = &l.hlines[l.nh];
        p->ybands = &l.ybands[l.nyb];
        if (isfinite(cv->lo) && cv->lo >= lo - reach) {
            amcik_hline h = {cv->lo, LIMIT_COLOUR, 3, "limit"};
            l.hlines[l.nh++] = h;
            p->n_hlines++;
            amcik_yband b = {-HUGE_VAL, cv->lo, LIMIT_COLOUR, 0.08};
            l.ybands[l.nyb++] = b;
            p->n_ybands++;
        }
        if (isfinite(cv->hi) && cv->hi <= hi + reach) {
            amcik_hline h = {cv->hi, LIMIT_COLOUR, 3, "limit"};
            l.hlines[l.nh++] = h;
            p->n_hlines++;
            amcik_yband b = {cv->hi, HUGE_VAL, LIMIT_COLOUR, 0.08};
            l.ybands[l.nyb++] = b;
            p->n_ybands++;
        }
    }
    amcik_series legend[2] = {{NULL, NULL, 0, AMCIK_COLOUR_SOURCE, 2, 0, "source"},
                              {NULL, NULL, 0, AMCIK_COLOUR_RESULT, 2, 0, "result"}};
    amcik_canvas c;
    rc = draw_chart(r, &c, kind, fp, standalone, scale, "Channels the solve moved", &l, ch->n,
                    legend, 2, "channels", err);
    layout_release(&l);
    return rc;
}

static int draw_sheet(const amcik_report *r, amcik_canvas_kind kind, FILE *fp, int standalone,
                      double scale, amcik_error *err)
{
    const amcik_report_input *in = r->in;
    int want = in->sheet_frames > 0 ? in->sheet_frames : AMCIK_REPORT_SHEET_FRAMES;
    long *frames = malloc((size_t)want * sizeof *frames);
    if (!frames)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    amcik_sheet s;
    memset(&s, 0, sizeof s);
    s.title = "Contact sheet";
    s.n_shown = amcik_sheet_pick(in->m->n_frames, want, frames);
    s.frames = frames;
    s.cell_w = 110;
    s.cell_h = 190;
    amcik_sheet_motion src = {in->sk, in->m, AMCIK_COLOUR_SOURCE, "source", r->feet_src.n_feet,
                              r->feet_src.bones, r->feet_src.contacts.in_contact};
    s.mo[0] = src;
    s.n_motions = 1;
    if (in->res) {
        amcik_sheet_motion res = {in->res_sk, in->res, AMCIK_COLOUR_RESULT, "result",
                                  r->feet_res.n_feet, r->feet_res.bones, r->held};
        s.mo[1] = res;
        s.n_motions = 2;
    }
    amcik_canvas c;
    int rc = amcik_canvas_begin(&c, kind, fp, amcik_sheet_width(&s), amcik_sheet_height(&s),
                                0xffffff, scale, standalone, "class=\"sheet\" data-picture=\"sheet\"", err);
    if (rc == AMCIK_OK)
        rc = amcik_sheet_draw(&c, &s, err);
    int rc2 = amcik_canvas_end(&c, err);
    free(frames);
    return rc != AMCIK_OK ? rc : rc2;
}

int amcik_report_draw(const amcik_report *r, int pic, amcik_canvas_kind kind, FILE *fp,
                      int standalone, double scale, amcik_error *err)
{
    if (!amcik_report_has(r, pic))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "the picture '%s' has no data",
                          amcik_picture_name(pic));
    switch (pic) {
    case AMCIK_PIC_FEET_HEIGHT: return draw_feet(r, 0, kind, fp, standalone, scale, err);
    case AMCIK_PIC_FEET_SPEED: return draw_feet(r, 1, kind, fp, standalone, scale, err);
    case AMCIK_PIC_ERRORS: return draw_errors(r, 0, kind, fp, standalone, scale, err);
    case AMCIK_PIC_ITERATIONS: return draw_errors(r, 1, kind, fp, standalone, scale, err);
    case AMCIK_PIC_CHANNELS: return draw_channels(r, kind, fp, standalone, scale, err);
    default: return draw_sheet(r, kind, fp, standalone, scale, err);
    }
}
