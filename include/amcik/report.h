/*
 * report.h - what a run looks like: the pictures of a clip (and of a
 * solve's result and statistics) and the self-contained HTML report that
 * holds them with a 3D player.  `amcik report`, `amcik plot` and
 * `amcik solve --report` all go through these calls with structs in
 * memory (motions and statistics as read from, or as written to, files).
 *
 * Use: fill an amcik_report_input, amcik_report_prepare() computes the
 * figures (figures.h), then amcik_report_draw() draws one picture as SVG
 * or PNG and amcik_report_write_html() writes the whole report.
 *
 * The pictures, with the file names `amcik plot` gives them:
 *   feet-height    per foot: height of the source (and result) foot point,
 *                  the source's contacts shaded over the panel, the frames
 *                  a constraint holds the result's foot as a strip at the
 *                  top, the floor and the contact height as lines;
 *   feet-speed     per foot: horizontal speed, same shading;
 *   errors         per constraint (needs statistics): error before and after;
 *   iterations     per constraint (needs statistics): iterations;
 *   channels       per moved channel (needs a result): source and result
 *                  curves, the result skeleton's limits as lines with the
 *                  outside shaded;
 *   sheet          the contact sheet (sheet.h).
 * A picture whose input is missing is not drawn (amcik_report_has()).
 *
 * The HTML (one file, no network, no external script or font): the player
 * script and style sheet are inlined (src/report/player.js and
 * report.css), the pictures inlined as SVG, the bone positions quantised
 * to 1/16384 of the figure's size and coded as zigzag LEB128 varints of
 * their second differences over frames, base64 in a JSON block.  The
 * player's URL hash is documented in amcik(1) (REPORT).
 */
#ifndef AMCIK_REPORT_H
#define AMCIK_REPORT_H

#include <stdio.h>
#include "amcik/canvas.h"
#include "amcik/contacts.h"
#include "amcik/figures.h"
#include "amcik/json.h"
#include "amcik/stats_csv.h"

#define AMCIK_REPORT_CHANNELS 8       /* moved channels plotted by default */
#define AMCIK_REPORT_SHEET_FRAMES 8   /* frames of the contact sheet by default */
#define AMCIK_REPORT_QUANTA 16384.0   /* position quantum: the figure's size over this */

#define AMCIK_COLOUR_SOURCE 0x1f77b4
#define AMCIK_COLOUR_RESULT 0xd62728

typedef enum amcik_picture {
    AMCIK_PIC_FEET_HEIGHT, AMCIK_PIC_FEET_SPEED, AMCIK_PIC_ERRORS, AMCIK_PIC_ITERATIONS,
    AMCIK_PIC_CHANNELS, AMCIK_PIC_SHEET, AMCIK_PIC_COUNT
} amcik_picture;

/* "feet-height", "feet-speed", "errors", "iterations", "channels", "sheet". */
const char *amcik_picture_name(int pic);

typedef struct amcik_report_input {
    const char *title;                  /* NULL: "amcik report: MOTION" */
    const amcik_skeleton *sk;           /* the source */
    const amcik_motion *m;
    const char *skeleton_path, *motion_path;
    const amcik_skeleton *res_sk;       /* the result, or NULL (res_sk may equal sk) */
    const amcik_motion *res;
    const char *result_skeleton_path, *result_path;
    const amcik_stats_table *stats;     /* statistics of the result, or NULL */
    const amcik_json *summary;          /* the summary document, or NULL */
    const char *summary_path;
    int n_feet;
    const int *feet;                    /* foot point bones on sk */
    amcik_contact_params contacts;      /* thresholds; body is set per skeleton by prepare */
    int max_channels;                   /* 0: AMCIK_REPORT_CHANNELS; < 0: all */
    int sheet_frames;                   /* 0: AMCIK_REPORT_SHEET_FRAMES */
} amcik_report_input;

typedef struct amcik_report {
    const amcik_report_input *in;       /* borrowed, with everything it points to */
    double *frame_x;                    /* n_frames: AMC frame numbers as doubles */
    double body_src, body_res;          /* hip heights (amcik_hip_height) */
    amcik_feet_figure feet_src, feet_res;
    int *res_foot;                      /* n_feet: index into feet_res, -1 when the result lacks it */
    int has_errors, has_channels;
    amcik_error_figure errors;
    amcik_channels_figure channels;
    unsigned char *held;                /* n_frames * feet_res.n_feet */
} amcik_report;

void amcik_report_init(amcik_report *r);
void amcik_report_release(amcik_report *r);

/* Computes the figures.  AMCIK_E_DATA when the result's frame numbers are
 * not the source's (naming result_path) or a statistics row names a frame
 * the result lacks; r is initialised by the call and released on failure. */
int amcik_report_prepare(amcik_report *r, const amcik_report_input *in, amcik_error *err);

/* Whether picture pic has what it needs. */
int amcik_report_has(const amcik_report *r, int pic);

/* Draws picture pic: SVG (standalone: a file with its XML declaration;
 * else for inlining) or PNG (scale device pixels per pixel). */
int amcik_report_draw(const amcik_report *r, int pic, amcik_canvas_kind kind, FILE *fp,
                      int standalone, double scale, amcik_error *err);

/* The HTML report. */
int amcik_report_write_html(FILE *fp, const amcik_report *r, amcik_error *err);

/* The position coding of the report, exposed for tests: n values (integers
 * of at most 2^52 in magnitude) as zigzag LEB128 varints of their second
 * differences into out (at most 8 bytes per value); returns the bytes
 * written.  amcik_report_decode() is its inverse (the player's, in C). */
size_t amcik_report_encode(const long long *v, long n, unsigned char *out);
long amcik_report_decode(const unsigned char *in, size_t len, long long *v, long n);

#endif
