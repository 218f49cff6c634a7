/*
 * sheet.h - a contact sheet: N frames of a clip side by side, one row seen
 * from the side and one from the front, the source and (optionally) the
 * result overlaid in two colours, drawn as stick figures on a canvas.
 *
 * The views are orthographic, y up:
 *   front: seen from +z, screen right = +x;
 *   side:  seen from -x, screen right = +z.
 * Every figure of a cell is centred on its own root's horizontal position
 * (the pose is compared, not the path); one scale and one floor (the
 * lowest bone end over the shown poses) serve every cell, so heights
 * compare across the sheet.  Feet in contact are marked with a dot.
 */
#ifndef AMCIK_SHEET_H
#define AMCIK_SHEET_H

#include "amcik/amc.h"
#include "amcik/canvas.h"
#include "amcik/skeleton.h"

enum { AMCIK_VIEW_SIDE, AMCIK_VIEW_FRONT };

typedef struct amcik_sheet_motion {
    const amcik_skeleton *sk;
    const amcik_motion *m;
    long colour;
    const char *label;
    int n_feet;
    const int *feet;                  /* bones marked when in contact */
    const unsigned char *contact;     /* n_frames * n_feet, or NULL */
} amcik_sheet_motion;

typedef struct amcik_sheet {
    const char *title;
    int n_motions;                    /* 1 or 2 */
    amcik_sheet_motion mo[2];         /* same frame count */
    int n_shown;
    const long *frames;               /* n_shown frame indices */
    double cell_w, cell_h;            /* pixels */
} amcik_sheet;

/* n evenly spaced frame indices of a clip of n_frames (the first and the
 * last included): round(i (n_frames - 1) / (n - 1)); returns how many were
 * written (fewer when the clip is shorter). */
int amcik_sheet_pick(long n_frames, int n, long *frames);

/* The screen coordinates (right, up) of world point p in a view. */
void amcik_sheet_project(int view, const double p[3], double out[2]);

double amcik_sheet_width(const amcik_sheet *s);
double amcik_sheet_height(const amcik_sheet *s);

int amcik_sheet_draw(amcik_canvas *c, const amcik_sheet *s, amcik_error *err);

#endif
