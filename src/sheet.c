/*
 * sheet.c - the contact sheet (sheet.h): FK of the shown frames, one
 * scale and floor for the sheet, stick figures per cell and view.
 */
#include "amcik/sheet.h"
#include "amcik/fk.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LABEL_W 56.0
#define HEAD_H 44.0
#define MARGIN 8.0

int amcik_sheet_pick(long n_frames, int n, long *frames)
{
    if (n_frames <= 0 || n <= 0)
        return 0;
    if (n > n_frames)
        n = (int)n_frames;
    for (int i = 0; i < n; i++)
        frames[i] = n == 1 ? 0 : (long)floor((double)i * (double)(n_frames - 1) / (double)(n - 1) + 0.5);
    return n;
}

void amcik_sheet_project(int view, const double p[3], double out[2])
{
    out[0] = view == AMCIK_VIEW_FRONT ? p[0] : p[2];
    out[1] = p[1];
}

double amcik_sheet_width(const amcik_sheet *s)
{
    return LABEL_W + s->n_shown * s->cell_w + MARGIN;
}

double amcik_sheet_height(const amcik_sheet *s)
{
    return HEAD_H + 2 * s->cell_h + MARGIN;
}

int amcik_sheet_draw(amcik_canvas *c, const amcik_sheet *s, amcik_error *err)
{
    int nm = s->n_motions, nb_max = 0;
    for (int k = 0; k < nm; k++)
        nb_max = s->mo[k].sk->n_bones > nb_max ? s->mo[k].sk->n_bones : nb_max;
    /* Every shown pose, [k][i] = ends and starts of motion k at shown frame i. */
    size_t per = (size_t)nb_max * 6;
    double *pts = malloc((size_t)(nm * s->n_shown > 0 ? nm * s->n_shown : 1) * per * sizeof *pts);
    if (!pts)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory drawing the contact sheet");
    double floor_y = HUGE_VAL, top = 0, half = 0;
    for (int k = 0; k < nm; k++) {
        const amcik_sheet_motion *mo = &s->mo[k];
        amcik_pose pose;
        int rc = amcik_pose_init(&pose, mo->sk, err);
        if (rc != AMCIK_OK) {
            free(pts);
            return rc;
        }
        for (int i = 0; i < s->n_shown; i++) {
            double *q = pts + (size_t)(k * s->n_shown + i) * per;
            amcik_fk(mo->sk, amcik_motion_frame(mo->m, s->frames[i]), amcik_motion_angle_scale(mo->m), &pose);
            for (int b = 0; b < mo->sk->n_bones; b++)
                for (int j = 0; j < 3; j++) {
                    q[6 * b + j] = pose.start[3 * b + j];
                    q[6 * b + 3 + j] = pose.end[3 * b + j];
                }
            for (int b = 0; b < mo->sk->n_bones; b++)
                floor_y = q[6 * b + 4] < floor_y ? q[6 * b + 4] : floor_y;
        }
        amcik_pose_release(&pose);
    }
    for (int k = 0; k < nm; k++)
        for (int i = 0; i < s->n_shown; i++) {
            const double *q = pts + (size_t)(k * s->n_shown + i) * per;
            for (int b = 0; b < s->mo[k].sk->n_bones; b++) {
                top = q[6 * b + 4] - floor_y > top ? q[6 * b + 4] - floor_y : top;
                for (int v = 0; v < 2; v++) {
                    double a[2], r[2];
                    amcik_sheet_project(v, q + 6 * b + 3, a);
                    amcik_sheet_project(v, q + 3, r);
                    half = fabs(a[0] - r[0]) > half ? fabs(a[0] - r[0]) : half;
                }
            }
        }
    double scale = HUGE_VAL;
    if (top > 0)
        scale = (s->cell_h - 2 * MARGIN) / top;
    if (half > 0 && (s->cell_w - 2 * MARGIN) / (2 * half) < scale)
        scale = (s->cell_w - 2 * MARGIN) / (2 * half);
    if (!isfinite(scale))
        scale = 1;
    if (s->title)
        amcik_canvas_text(c, LABEL_W, 18, 14, 0x222222, AMCIK_ANCHOR_START, s->title);
    double lx = amcik_sheet_width(s) - MARGIN;
    for (int k = nm - 1; k >= 0; k--) {
        const char *label = s->mo[k].label ? s->mo[k].label : "";
        lx -= 7.0 * (double)strlen(label) + 30;
        amcik_style st = {s->mo[k].colour, 2.5, -1, 0, 0};
        amcik_canvas_line(c, lx, 14, lx + 20, 14, &st);
        amcik_canvas_text(c, lx + 24, 18, 11, 0x222222, AMCIK_ANCHOR_START, label);
    }
    static const char *const views[2] = {"side", "front"};
    amcik_style ground = {0x999999, 1, -1, 0, 0};
    amcik_style cell = {0xdddddd, 1, 0xfbfbfb, 0, 0};
    char buf[64];
    for (int i = 0; i < s->n_shown; i++) {
        double x0 = LABEL_W + i * s->cell_w;
        snprintf(buf, sizeof buf, "frame %ld", s->mo[0].m->frame_number[s->frames[i]]);
        amcik_canvas_text(c, x0 + s->cell_w / 2, HEAD_H - 6, 11, 0x555555, AMCIK_ANCHOR_MIDDLE, buf);
    }
    for (int v = 0; v < 2; v++) {
        double y0 = HEAD_H + v * s->cell_h;
        amcik_canvas_text(c, LABEL_W - 8, y0 + s->cell_h / 2, 11, 0x555555, AMCIK_ANCHOR_END, views[v]);
        for (int i = 0; i < s->n_shown; i++) {
            double x0 = LABEL_W + i * s->cell_w, base = y0 + s->cell_h - MARGIN;
            amcik_canvas_rect(c, x0 + 1, y0 + 1, s->cell_w - 2, s->cell_h - 2, &cell);
            amcik_canvas_line(c, x0 + 4, base, x0 + s->cell_w - 4, base, &ground);
            for (int k = 0; k < nm; k++) {
                const amcik_sheet_motion *mo = &s->mo[k];
                const double *q = pts + (size_t)(k * s->n_shown + i) * per;
                double r[2];
                amcik_sheet_project(v, q + 3, r);
                amcik_style st = {mo->colour, 2, -1, nm > 1 ? 0.85 : 0, 0};
                for (int b = 1; b < mo->sk->n_bones; b++) {
                    double a[2], z[2];
                    amcik_sheet_project(v, q + 6 * b, a);
                    amcik_sheet_project(v, q + 6 * b + 3, z);
                    amcik_canvas_line(c, x0 + s->cell_w / 2 + (a[0] - r[0]) * scale,
                                      base - (a[1] - floor_y) * scale,
                                      x0 + s->cell_w / 2 + (z[0] - r[0]) * scale,
                                      base - (z[1] - floor_y) * scale, &st);
                }
                for (int j = 0; mo->contact && j < mo->n_feet; j++) {
                    if (!mo->contact[s->frames[i] * mo->n_feet + j])
                        continue;
                    double z[2];
                    amcik_sheet_project(v, q + 6 * mo->feet[j] + 3, z);
                    amcik_style dot = {-1, 0, mo->colour, 0, 0};
                    amcik_canvas_circle(c, x0 + s->cell_w / 2 + (z[0] - r[0]) * scale,
                                        base - (z[1] - floor_y) * scale, 3, &dot);
                }
            }
        }
    }
    free(pts);
    return AMCIK_OK;
}
