/*
 * figures.h - the numbers behind every picture of the report and of
 * `amcik plot`, computed from the files (skeletons, motions as read, the
 * statistics CSV as read), so that each curve can be checked against FK
 * and the statistics exactly.
 *
 *  - feet: per foot point (the end of a feet bone) and frame, its height
 *    (world y) and its horizontal speed |p_xz(f+1) - p_xz(f-1)| / 2 in
 *    length units per frame (one-sided at the ends, as contacts.h), and
 *    the contacts found by amcik_contacts_detect();
 *  - errors: per constraint of the statistics and frame, error_before,
 *    error_after, iterations, target and achieved point; NaN on frames
 *    where the constraint has no row;
 *  - held: the frames where a constraint holds a foot point, i.e. a row's
 *    achieved point lies within AMCIK_HELD_TOL times the hip height of
 *    that foot point as the result motion places it (a pin or a floor on
 *    the toes; an effector at some other point is not the foot);
 *  - channels: the channels whose values differ between the source and
 *    the result (bones matched by name, channels by kind), largest change
 *    first, each with both curves and the result skeleton's ASF limits.
 *    Rotation channels are in degrees whatever the files' unit; translation
 *    and length channels in length units.
 *
 * Ownership: each figure owns its arrays; its release frees them.
 */
#ifndef AMCIK_FIGURES_H
#define AMCIK_FIGURES_H

#include "amcik/amc.h"
#include "amcik/contacts.h"
#include "amcik/skeleton.h"
#include "amcik/stats_csv.h"

#define AMCIK_HELD_TOL 1e-4

typedef struct amcik_feet_figure {
    int n_feet;
    long n_frames;
    int *bones;              /* n_feet: the feet bones on the motion's skeleton */
    double *pos;             /* n_frames * n_feet * 3: the foot points */
    double *height;          /* n_frames * n_feet */
    double *speed;           /* n_frames * n_feet */
    amcik_contacts contacts;
} amcik_feet_figure;

void amcik_feet_figure_init(amcik_feet_figure *f);
void amcik_feet_figure_release(amcik_feet_figure *f);

/* The feet figure of m on sk; p's thresholds (body included) as given. */
int amcik_figure_feet(amcik_feet_figure *out, const amcik_skeleton *sk, const amcik_motion *m,
                      const int *feet, int n_feet, const amcik_contact_params *p,
                      amcik_error *err);

typedef struct amcik_error_figure {
    int n;                   /* constraints, in the statistics' order */
    long n_frames;           /* of the motion */
    double *before, *after, *iterations;   /* n * n_frames, NaN where inactive */
    double *target, *achieved;             /* n * n_frames * 3, NaN where inactive */
} amcik_error_figure;

void amcik_error_figure_init(amcik_error_figure *e);
void amcik_error_figure_release(amcik_error_figure *e);

/* The statistics laid out over m's frames (frame numbers matched); a row
 * whose frame is not one of m's is AMCIK_E_DATA at the row's line,
 * naming motion_path. */
int amcik_figure_errors(amcik_error_figure *out, const amcik_stats_table *t,
                        const amcik_motion *m, const char *motion_path, amcik_error *err);

/* held[f * feet->n_feet + i] = 1 where a constraint holds foot i in frame
 * f (see the header comment); body is the hip height of the result's
 * skeleton.  feet is the figure of the result motion. */
void amcik_figure_held(unsigned char *held, const amcik_error_figure *e,
                       const amcik_feet_figure *feet, double body);

typedef struct amcik_channel_curve {
    char name[AMCIK_NAME_MAX + 4];   /* "lfemur rx" */
    int bone;                /* on the result skeleton */
    int kind;                /* amcik_channel */
    int chan_src, chan_res;  /* channel index in each motion's frame vector */
    double lo, hi;           /* ASF limits of the result skeleton, degrees or units;
                                -HUGE_VAL, HUGE_VAL when unlimited */
    double max_delta;        /* largest |result - source| */
} amcik_channel_curve;

typedef struct amcik_channels_figure {
    int n;
    long n_frames;
    amcik_channel_curve *c;  /* n, largest max_delta first (ties: result channel order) */
    double *src, *res;       /* n * n_frames, degrees or units */
} amcik_channels_figure;

void amcik_channels_figure_init(amcik_channels_figure *c);
void amcik_channels_figure_release(amcik_channels_figure *c);

/* The channels that differ between src (on src_sk) and res (on res_sk),
 * at most max of them (0: all).  The motions must have the same number of
 * frames (AMCIK_E_ARG otherwise). */
int amcik_figure_channels(amcik_channels_figure *out, const amcik_skeleton *src_sk,
                          const amcik_motion *src, const amcik_skeleton *res_sk,
                          const amcik_motion *res, int max, amcik_error *err);

#endif
