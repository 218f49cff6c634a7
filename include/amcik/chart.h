/*
 * chart.h - line charts over the frames of a clip, drawn on a canvas
 * (canvas.h): one or more panels stacked on one frame axis, each with its
 * own y axis, curves, shaded frame ranges (contacts), shaded value ranges
 * (outside joint limits) and reference lines.  Used by the report's inline
 * plots and by `amcik plot`; it knows frames and numbers, not skeletons.
 *
 * Curves: point i is (x[i], y[i]) with x an AMC frame number; a non-finite
 * y breaks the curve (a constraint inactive on that frame).  A curve is
 * drawn as its Douglas-Peucker simplification at AMCIK_CHART_TOLERANCE
 * pixels (Douglas & Peucker, "Algorithms for the reduction of the number of
 * points required to represent a digitized line", Cartographica 10(2),
 * 1973): every sample lies within that distance of the drawn line, and a
 * 2,422-frame curve costs a few hundred points instead of thousands.
 *
 * The axis mapping of each panel is written into the SVG as data attributes
 * of its <g class="panel">: data-f0/data-f1 (frame numbers at the left and
 * right edge of the plot area) at data-x0/data-x1 (pixels), data-v0/data-v1
 * (values at the bottom and top) at data-y0/data-y1 (pixels).  The report's
 * shared cursor and click-to-seek use them, and so can a test.
 */
#ifndef AMCIK_CHART_H
#define AMCIK_CHART_H

#include "amcik/canvas.h"

#define AMCIK_CHART_TOLERANCE 0.25

typedef struct amcik_series {
    const double *x, *y;
    long n;
    long colour;
    double width;        /* 0 means 1.5 */
    int dash;
    const char *label;   /* for the legend; NULL for none */
} amcik_series;

typedef struct amcik_band {  /* frames x0..x1 shaded over the panel's height */
    double x0, x1;
    long colour;
    double opacity;
    double top, bottom;      /* share of the height left unshaded above and below (0 0: all) */
} amcik_band;

typedef struct amcik_yband { /* values y0..y1 shaded across the panel (may be +-HUGE_VAL) */
    double y0, y1;
    long colour;
    double opacity;
} amcik_yband;

typedef struct amcik_hline {
    double y;
    long colour;
    int dash;
    const char *label;       /* written at the right end; may be NULL */
} amcik_hline;

typedef struct amcik_panel {
    const char *title;       /* top left of the panel */
    int n_series;
    const amcik_series *series;
    int n_bands;
    const amcik_band *bands;
    int n_ybands;
    const amcik_yband *ybands;
    int n_hlines;
    const amcik_hline *hlines;
    int fixed_range;         /* use y_min..y_max as given, else from the curves and lines */
    double y_min, y_max;
} amcik_panel;

typedef struct amcik_chart {
    const char *title;
    const char *x_label;     /* e.g. "frame" */
    double width;            /* pixels */
    double panel_height;     /* pixels per panel, plot area plus its title */
    double x_min, x_max;     /* frame numbers of the axis */
    int n_panels;
    const amcik_panel *panels;
    int n_legend;            /* legend entries: curves drawn in the title row */
    const amcik_series *legend;
} amcik_chart;

/* Where panel i's plot area is and what it shows: pixel edges (x0 left,
 * x1 right, y0 bottom, y1 top) and the value range v0 (bottom) .. v1 (top)
 * after rounding out to the ticks. */
typedef struct amcik_panel_map {
    double x0, x1, y0, y1;
    double f0, f1, v0, v1;
} amcik_panel_map;

/* The total height of the chart in pixels. */
double amcik_chart_height(const amcik_chart *ch);

/* The mapping of panel i, as amcik_chart_draw() uses it. */
void amcik_chart_map(const amcik_chart *ch, int i, amcik_panel_map *m);

/* Draws the chart at (0, 0) of c; AMCIK_E_NOMEM when a curve's scratch
 * buffer cannot be had. */
int amcik_chart_draw(amcik_canvas *c, const amcik_chart *ch, amcik_error *err);

/* Douglas-Peucker: marks keep[i] = 1 for the points of xy (n points, pixel
 * coordinates) that the simplified line keeps, at tolerance tol; the first
 * and the last are always kept.  stack: room for 2 n longs.  Returns the
 * number kept. */
long amcik_simplify(const double *xy, long n, double tol, unsigned char *keep, long *stack);

/* Tick values at a 1-2-5 step for the range lo..hi, about `want` of them:
 * *first, *step and the count returned (at most 32). */
int amcik_ticks(double lo, double hi, int want, double *first, double *step);

#endif
