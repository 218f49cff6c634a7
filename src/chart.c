/*
 * chart.c - line charts over frames (chart.h): layout, 1-2-5 ticks,
 * Douglas-Peucker curves, shaded ranges, and the axis mapping written as
 * data attributes for the report's cursor.
 */
#include "amcik/chart.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LEFT 66.0
#define RIGHT 18.0
#define TOP_TITLE 30.0
#define TOP_PLAIN 8.0
#define BOTTOM 38.0
#define PANEL_TITLE 17.0
#define PANEL_GAP 8.0

#define INK 0x222222
#define GRID 0xe4e4e4
#define FRAME 0x999999
#define MUTED 0x555555

static double top_of(const amcik_chart *ch)
{
    return ch->title || ch->n_legend ? TOP_TITLE : TOP_PLAIN;
}

double amcik_chart_height(const amcik_chart *ch)
{
    return top_of(ch) + ch->n_panels * ch->panel_height + BOTTOM;
}

int amcik_ticks(double lo, double hi, int want, double *first, double *step)
{
    if (!(hi > lo) || !isfinite(lo) || !isfinite(hi)) {
        *first = lo;
        *step = 1;
        return 1;
    }
    double raw = (hi - lo) / (want > 1 ? want : 1);
    double mag = pow(10, floor(log10(raw)));
    double f = raw / mag, s;
    if (f < 1.5)
        s = 1;
    else if (f < 3.5)
        s = 2;
    else if (f < 7.5)
        s = 5;
    else
        s = 10;
    s *= mag;
    double t0 = ceil(lo / s - 1e-9) * s;
    int n = (int)floor((hi - t0) / s + 1e-9) + 1;
    if (n > 32)
        n = 32;
    if (n < 0)
        n = 0;
    *first = t0;
    *step = s;
    return n;
}

/* The value range of a panel: its curves and reference lines, padded by 5%
 * and rounded out to ticks. */
static void value_range(const amcik_panel *p, double *v0, double *v1)
{
    if (p->fixed_range) {
        *v0 = p->y_min;
        *v1 = p->y_max;
        return;
    }
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int s = 0; s < p->n_series; s++)
        for (long i = 0; i < p->series[s].n; i++) {
            double y = p->series[s].y[i];
            if (!isfinite(y))
                continue;
            lo = y < lo ? y : lo;
            hi = y > hi ? y : hi;
        }
    for (int h = 0; h < p->n_hlines; h++) {
        lo = p->hlines[h].y < lo ? p->hlines[h].y : lo;
        hi = p->hlines[h].y > hi ? p->hlines[h].y : hi;
    }
    if (lo > hi) {
        lo = 0;
        hi = 1;
    }
    if (hi - lo < 1e-12 * (fabs(lo) + fabs(hi)) || hi == lo) {
        double d = fabs(lo) > 0 ? fabs(lo) * 0.1 : 1;
        lo -= d;
        hi += d;
    }
    double pad = (hi - lo) * 0.05;
    lo -= pad;
    hi += pad;
    double first, step;
    amcik_ticks(lo, hi, 4, &first, &step);
    *v0 = floor(lo / step + 1e-9) * step;
    *v1 = ceil(hi / step - 1e-9) * step;
}

void amcik_chart_map(const amcik_chart *ch, int i, amcik_panel_map *m)
{
    double top = top_of(ch) + i * ch->panel_height + PANEL_TITLE;
    m->x0 = LEFT;
    m->x1 = ch->width - RIGHT;
    m->y1 = top;
    m->y0 = top_of(ch) + (i + 1) * ch->panel_height - PANEL_GAP;
    m->f0 = ch->x_min;
    m->f1 = ch->x_max > ch->x_min ? ch->x_max : ch->x_min + 1;
    value_range(&ch->panels[i], &m->v0, &m->v1);
}

static double px(const amcik_panel_map *m, double f)
{
    return m->x0 + (f - m->f0) / (m->f1 - m->f0) * (m->x1 - m->x0);
}

static double py(const amcik_panel_map *m, double v)
{
    return m->y0 + (v - m->v0) / (m->v1 - m->v0) * (m->y1 - m->y0);
}

long amcik_simplify(const double *xy, long n, double tol, unsigned char *keep, long *stack)
{
    if (n <= 0)
        return 0;
    memset(keep, 0, (size_t)n);
    keep[0] = keep[n - 1] = 1;
    long kept = n > 1 ? 2 : 1, sp = 0;
    if (n > 2) {
        stack[sp++] = 0;
        stack[sp++] = n - 1;
    }
    while (sp > 0) {
        long b = stack[--sp], a = stack[--sp];
        double ax = xy[2 * a], ay = xy[2 * a + 1];
        double dx = xy[2 * b] - ax, dy = xy[2 * b + 1] - ay;
        double len2 = dx * dx + dy * dy, best = -1;
        long at = -1;
        for (long i = a + 1; i < b; i++) {
            double ex = xy[2 * i] - ax, ey = xy[2 * i + 1] - ay, d2;
            /* Distance to the segment (not the infinite line), so a spike
             * that doubles back is kept. */
            double t = len2 > 0 ? (ex * dx + ey * dy) / len2 : 0;
            if (t < 0)
                t = 0;
            else if (t > 1)
                t = 1;
            double qx = ex - t * dx, qy = ey - t * dy;
            d2 = qx * qx + qy * qy;
            if (d2 > best) {
                best = d2;
                at = i;
            }
        }
        if (at >= 0 && best > tol * tol) {
            keep[at] = 1;
            kept++;
            stack[sp++] = a;
            stack[sp++] = at;
            stack[sp++] = at;
            stack[sp++] = b;
        }
    }
    return kept;
}

static void fmt_tick(char *buf, size_t size, double v, double step)
{
    int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    if (dec > 10)
        dec = 10;
    if (fabs(v) < step * 1e-6)
        v = 0;
    snprintf(buf, size, "%.*f", dec, v);
}

/* One curve: its finite runs, each simplified and drawn. */
static void draw_series(amcik_canvas *c, const amcik_panel_map *m, const amcik_series *s,
                       double *xy, unsigned char *keep, long *stack)
{
    amcik_style st = {s->colour, s->width > 0 ? s->width : 1.5, -1, 0, s->dash};
    long i = 0;
    while (i < s->n) {
        while (i < s->n && !isfinite(s->y[i]))
            i++;
        long n = 0;
        while (i < s->n && isfinite(s->y[i])) {
            double y = py(m, s->y[i]);
            y = y < m->y1 ? m->y1 : y > m->y0 ? m->y0 : y;
            xy[2 * n] = px(m, s->x[i]);
            xy[2 * n + 1] = y;
            n++;
            i++;
        }
        if (n == 1) {
            amcik_style dot = {-1, 0, s->colour, 0, 0};
            amcik_canvas_circle(c, xy[0], xy[1], st.width, &dot);
        } else if (n > 1) {
            amcik_simplify(xy, n, AMCIK_CHART_TOLERANCE, keep, stack);
            long k = 0;
            for (long j = 0; j < n; j++)
                if (keep[j]) {
                    xy[2 * k] = xy[2 * j];
                    xy[2 * k + 1] = xy[2 * j + 1];
                    k++;
                }
            amcik_canvas_polyline(c, xy, k, &st);
        }
    }
}

static void draw_panel(amcik_canvas *c, const amcik_chart *ch, int pi, const amcik_panel_map *m,
                       double *xy, unsigned char *keep, long *stack)
{
    const amcik_panel *p = &ch->panels[pi];
    char attrs[512];
    snprintf(attrs, sizeof attrs,
             "class=\"panel\" data-f0=\"%.10g\" data-f1=\"%.10g\" data-x0=\"%.10g\" data-x1=\"%.10g\" "
             "data-v0=\"%.10g\" data-v1=\"%.10g\" data-y0=\"%.10g\" data-y1=\"%.10g\"",
             m->f0, m->f1, m->x0, m->x1, m->v0, m->v1, m->y0, m->y1);
    amcik_canvas_group(c, attrs);
    amcik_style area = {-1, 0, 0xffffff, 0, 0};
    amcik_canvas_rect(c, m->x0, m->y1, m->x1 - m->x0, m->y0 - m->y1, &area);
    for (int i = 0; i < p->n_ybands; i++) {
        const amcik_yband *b = &p->ybands[i];
        double a = b->y0 < m->v0 ? m->v0 : b->y0, z = b->y1 > m->v1 ? m->v1 : b->y1;
        if (!(z > a))
            continue;
        amcik_style st = {-1, 0, b->colour, b->opacity, 0};
        amcik_canvas_rect(c, m->x0, py(m, z), m->x1 - m->x0, py(m, a) - py(m, z), &st);
    }
    double h = m->y0 - m->y1;
    for (int i = 0; i < p->n_bands; i++) {
        const amcik_band *b = &p->bands[i];
        double a = px(m, b->x0 - 0.5), z = px(m, b->x1 + 0.5);
        a = a < m->x0 ? m->x0 : a;
        z = z > m->x1 ? m->x1 : z;
        if (!(z > a))
            continue;
        amcik_style st = {-1, 0, b->colour, b->opacity, 0};
        amcik_canvas_rect(c, a, m->y1 + b->top * h, z - a, h * (1 - b->top - b->bottom), &st);
    }
    double first, step;
    char buf[64];
    amcik_style grid = {GRID, 1, -1, 0, 0};
    int nt = amcik_ticks(m->v0, m->v1, 4, &first, &step);
    for (int t = 0; t < nt; t++) {
        double v = first + t * step, y = py(m, v);
        amcik_canvas_line(c, m->x0, y, m->x1, y, &grid);
        fmt_tick(buf, sizeof buf, v, step);
        amcik_canvas_text(c, m->x0 - 5, y + 4, 10, MUTED, AMCIK_ANCHOR_END, buf);
    }
    nt = amcik_ticks(m->f0, m->f1, 8, &first, &step);
    if (step < 1) {
        step = 1;
        first = ceil(m->f0);
        nt = (int)(floor(m->f1) - first) + 1;
    }
    for (int t = 0; t < nt && t < 32; t++) {
        double x = px(m, first + t * step);
        amcik_canvas_line(c, x, m->y1, x, m->y0, &grid);
    }
    for (int i = 0; i < p->n_hlines; i++) {
        const amcik_hline *l = &p->hlines[i];
        if (l->y < m->v0 || l->y > m->v1)
            continue;
        amcik_style st = {l->colour, 1, -1, 0, l->dash};
        amcik_canvas_line(c, m->x0, py(m, l->y), m->x1, py(m, l->y), &st);
        if (l->label)
            amcik_canvas_text(c, m->x1 - 3, py(m, l->y) - 3, 9, l->colour, AMCIK_ANCHOR_END, l->label);
    }
    for (int s = 0; s < p->n_series; s++)
        draw_series(c, m, &p->series[s], xy, keep, stack);
    amcik_style border = {FRAME, 1, -1, 0, 0};
    amcik_canvas_rect(c, m->x0, m->y1, m->x1 - m->x0, m->y0 - m->y1, &border);
    if (p->title)
        amcik_canvas_text(c, m->x0, m->y1 - 5, 11, INK, AMCIK_ANCHOR_START, p->title);
    amcik_canvas_group_end(c);
}

int amcik_chart_draw(amcik_canvas *c, const amcik_chart *ch, amcik_error *err)
{
    long most = 2;
    for (int p = 0; p < ch->n_panels; p++)
        for (int s = 0; s < ch->panels[p].n_series; s++)
            most = ch->panels[p].series[s].n > most ? ch->panels[p].series[s].n : most;
    double *xy = malloc((size_t)most * 2 * sizeof *xy);
    unsigned char *keep = malloc((size_t)most);
    long *stack = malloc((size_t)most * 2 * sizeof *stack);
    if (!xy || !keep || !stack) {
        free(xy);
        free(keep);
        free(stack);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory drawing a chart");
    }
    if (ch->title)
        amcik_canvas_text(c, LEFT, 19, 14, INK, AMCIK_ANCHOR_START, ch->title);
    double lx = ch->width - RIGHT;
    for (int i = ch->n_legend - 1; i >= 0; i--) {
        const amcik_series *s = &ch->legend[i];
        const char *label = s->label ? s->label : "";
        double w = 7.0 * (double)strlen(label) + 30;
        lx -= w;
        amcik_style st = {s->colour, s->width > 0 ? s->width : 2, -1, 0, s->dash};
        amcik_canvas_line(c, lx, 15, lx + 20, 15, &st);
        amcik_canvas_text(c, lx + 24, 19, 11, INK, AMCIK_ANCHOR_START, label);
    }
    amcik_panel_map m;
    for (int p = 0; p < ch->n_panels; p++) {
        amcik_chart_map(ch, p, &m);
        draw_panel(c, ch, p, &m, xy, keep, stack);
    }
    if (ch->n_panels > 0) {
        double first, step;
        char buf[64];
        int nt = amcik_ticks(m.f0, m.f1, 8, &first, &step);
        if (step < 1) {
            step = 1;
            first = ceil(m.f0);
            nt = (int)(floor(m.f1) - first) + 1;
        }
        for (int t = 0; t < nt && t < 32; t++) {
            double x = px(&m, first + t * step);
            fmt_tick(buf, sizeof buf, first + t * step, step);
            amcik_canvas_text(c, x, m.y0 + 14, 10, MUTED, AMCIK_ANCHOR_MIDDLE, buf);
        }
        if (ch->x_label)
            amcik_canvas_text(c, (m.x0 + m.x1) / 2, m.y0 + 30, 11, INK, AMCIK_ANCHOR_MIDDLE, ch->x_label);
    }
    free(xy);
    free(keep);
    free(stack);
    return AMCIK_OK;
}
