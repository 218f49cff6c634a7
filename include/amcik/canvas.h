/*
 * canvas.h - a small 2D drawing surface with two back ends: SVG text (for
 * the report's inline plots and `amcik plot`) and cairo (PNG files).  The
 * charts and the contact sheet draw through it once and get both formats;
 * nothing here knows about skeletons or motions.
 *
 * Coordinates are pixels, y down, origin top left.  Colours are 0xRRGGBB.
 * SVG numbers are written with 2 decimals (a hundredth of a pixel), so the
 * same drawing gives the same bytes on every run.  Text uses the generic
 * sans-serif family: no font is embedded or fetched.
 *
 * Errors: drawing calls return nothing; a write error or a cairo failure is
 * remembered and returned by amcik_canvas_end().
 */
#ifndef AMCIK_CANVAS_H
#define AMCIK_CANVAS_H

#include <stdio.h>
#include "amcik/error.h"

typedef enum amcik_canvas_kind { AMCIK_CANVAS_SVG, AMCIK_CANVAS_PNG } amcik_canvas_kind;

typedef struct amcik_style {
    long stroke;         /* colour, or -1 for none */
    double width;        /* stroke width, pixels */
    long fill;           /* colour, or -1 for none */
    double opacity;      /* of the fill and the stroke; 0 means 1 */
    int dash;            /* 0 solid, else the dash length in pixels */
} amcik_style;

typedef enum amcik_anchor { AMCIK_ANCHOR_START, AMCIK_ANCHOR_MIDDLE, AMCIK_ANCHOR_END } amcik_anchor;

typedef struct amcik_canvas {
    amcik_canvas_kind kind;
    FILE *fp;            /* where the SVG text or the PNG bytes go */
    double width, height;
    int standalone;      /* SVG: with the XML declaration (a file), not inline in HTML */
    void *cairo;         /* PNG: the cairo library, opened by amcik_canvas_begin() */
    void *cr;            /* PNG: the cairo context */
    void *surface;       /* PNG: the cairo image surface */
    int failed;
} amcik_canvas;

/* Starts a drawing of width x height pixels on a background colour (-1 for
 * none).  SVG: attrs, when not NULL, is inserted verbatim into the <svg>
 * element (e.g. "class=\"plot\"").  PNG: the image is scale times larger
 * (device pixels per canvas pixel) and written to fp by amcik_canvas_end().
 * AMCIK_E_NOMEM when cairo cannot make the surface, AMCIK_E_IO when the
 * cairo library cannot be loaded (canvas.c: it is opened on demand). */
int amcik_canvas_begin(amcik_canvas *c, amcik_canvas_kind kind, FILE *fp, double width,
                       double height, long background, double scale, int standalone,
                       const char *attrs, amcik_error *err);
/* Finishes the drawing (SVG: the closing tag; PNG: encodes and writes the
 * image) and releases it; AMCIK_E_IO when anything failed. */
int amcik_canvas_end(amcik_canvas *c, amcik_error *err);

/* A group: SVG <g> with attrs (verbatim, may be NULL); nothing in PNG. */
void amcik_canvas_group(amcik_canvas *c, const char *attrs);
void amcik_canvas_group_end(amcik_canvas *c);

void amcik_canvas_line(amcik_canvas *c, double x1, double y1, double x2, double y2,
                       const amcik_style *s);
/* An open polyline through n points xy[2 i], xy[2 i + 1] (n >= 2). */
void amcik_canvas_polyline(amcik_canvas *c, const double *xy, long n, const amcik_style *s);
/* A closed polygon, filled and/or stroked. */
void amcik_canvas_polygon(amcik_canvas *c, const double *xy, long n, const amcik_style *s);
void amcik_canvas_rect(amcik_canvas *c, double x, double y, double w, double h,
                       const amcik_style *s);
void amcik_canvas_circle(amcik_canvas *c, double cx, double cy, double r, const amcik_style *s);
/* Text with its baseline at y; escaped for XML. */
void amcik_canvas_text(amcik_canvas *c, double x, double y, double size, long colour,
                       amcik_anchor anchor, const char *text);

/* Writes s escaped for XML text and attribute values (& < > " '). */
void amcik_xml_escape(FILE *fp, const char *s);

#endif
