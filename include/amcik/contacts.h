/*
 * contacts.h - foot contacts: the frames where a foot point (the end of a
 * `feet` bone, e.g. ltoes) is planted on the floor, found from the motion
 * alone, as the footskate-cleanup literature does before constraining the
 * feet (Kovar, Schreiner & Gleicher, "Footskate cleanup for motion capture
 * editing", SCA 2002; Choi & Ko, "Online motion retargetting", 2000).
 *
 * A frame is in contact for a foot when the point is within `height` of the
 * floor and moves slower than `speed` (units per frame).  Hysteresis: inside
 * a contact, a single frame that fails a test but stays within
 * AMCIK_CONTACT_HYSTERESIS times both thresholds, followed by a frame that
 * passes, does not end it (noise around a threshold does not split a
 * stance); any other failing frame does, at once (a longer tail would hold a
 * toe that has begun to lift).  Contacts shorter than `min_frames` are
 * dropped.
 *
 * Every threshold may be `auto`, resolved from the clip's own statistics
 * (percentiles by nearest rank on the sorted values, index round(q (n - 1))):
 *   speed  = max(sqrt(P10 * P90), P90 / 10) of the point's speed, per foot:
 *            a geometric middle between its resting and its moving speeds
 *            (the P90 / 10 floor keeps a perfectly still foot, P10 = 0,
 *            from a zero threshold; a point that never moves gets the
 *            smallest positive double, so that every frame is slow);
 *   floor  = the lowest over the feet of P5 of a point's heights over its
 *            slow frames (speed below its threshold; all frames when none
 *            is): the height a point has when planted, robust to the odd
 *            frame below it.  One floor for all the feet: the ground is one,
 *            and per-foot floors were measured too high on real clips whose
 *            ground is not level (subject-a's walk climbs about one unit);
 *   height = max((P95 of the point's heights - floor) / 2, body / 20), per
 *            foot: half way up its usual lift, at least 5% of `body` (the
 *            hip height, see amcik_hip_height()) for a foot that hardly
 *            lifts.  Generous on purpose: real grounds are not flat (the
 *            same walk, a jump onto a step), the speed test does the work
 *            and the height test only rejects a foot held still in the air.
 * The speed of frame f is |p(f+1) - p(f-1)| / 2 (one-sided at the ends).
 * A number given for floor applies to every foot.
 *
 * Ownership: an amcik_contacts owns its arrays; amcik_contacts_release()
 * frees them.
 */
#ifndef AMCIK_CONTACTS_H
#define AMCIK_CONTACTS_H

#include <stdio.h>
#include "amcik/amc.h"
#include "amcik/script.h"
#include "amcik/skeleton.h"

#define AMCIK_CONTACT_HYSTERESIS 1.5

typedef struct amcik_contact_params {
    int floor_auto, height_auto, speed_auto;   /* default 1 each */
    double floor, height, speed;               /* used when not auto; height, speed > 0 */
    int min_frames;                            /* >= 1, default 4 */
    double body;                               /* hip height for the smallest auto height; 0 none */
} amcik_contact_params;

/* The defaults: everything auto, min_frames 4, body 0. */
void amcik_contact_params_default(amcik_contact_params *p);

/* The thresholds of a script's retarget: contacts: section. */
void amcik_contact_params_from_script(amcik_contact_params *p, const amcik_retarget *r);

/* The thresholds of a script's contacts: mapping (body 0). */
void amcik_contact_params_from_thresholds(amcik_contact_params *p,
                                          const amcik_contact_thresholds *t);

typedef struct amcik_contact {
    int foot;                 /* index into the feet */
    long first, last;         /* frame indices (not AMC numbers), inclusive */
    double mean[3];           /* mean position of the point over the contact */
    double skate;             /* horizontal drift: sum over first < f <= last of |p_xz(f) - p_xz(f-1)| */
} amcik_contact;

typedef struct amcik_contact_foot {
    double floor, height, speed;   /* the thresholds used, auto ones resolved */
    long frames;                   /* frames in contact */
    double skate;                  /* sum of its contacts' skate */
} amcik_contact_foot;

typedef struct amcik_contacts {
    long n_frames;
    int n_feet;
    amcik_contact_foot *feet;      /* n_feet */
    int n;
    amcik_contact *c;              /* n: by foot, then by time */
    unsigned char *in_contact;     /* n_frames * n_feet: 1 inside a contact */
} amcik_contacts;

void amcik_contacts_init(amcik_contacts *c);
void amcik_contacts_release(amcik_contacts *c);   /* accepts NULL; idempotent */

/* Contacts of n_feet points over n_frames, from their positions
 * pos[3 * (f * n_feet + i) + k] (y up).  out is initialised by the call;
 * AMCIK_E_ARG on a threshold that is not positive or min_frames < 1. */
int amcik_contacts_find(amcik_contacts *out, const double *pos, long n_frames, int n_feet,
                        const amcik_contact_params *p, amcik_error *err);

/* The end of every feet[i] bone of sk in every frame of m, into pos as above
 * (n_frames * n_feet * 3 doubles, caller-owned). */
int amcik_feet_positions(const amcik_skeleton *sk, const amcik_motion *m, const int *feet,
                         int n_feet, double *pos, amcik_error *err);

/* Both steps on a motion. */
int amcik_contacts_detect(amcik_contacts *out, const amcik_skeleton *sk, const amcik_motion *m,
                          const int *feet, int n_feet, const amcik_contact_params *p,
                          amcik_error *err);

/* Horizontal (x, z) drift of point i of pos over frames [first, last]. */
double amcik_skate(const double *pos, int n_feet, int i, long first, long last);

/* Contacts as frames: fills the frames of every `frames: contacts`
 * constraint of s with the ranges where its effector point (the end of
 * its effector bone plus its point) is in contact in m, found as
 * amcik_contacts_detect() finds them.  Constraints whose thresholds are
 * the same are searched together, their distinct effector points being
 * the feet (one auto floor for all, as `amcik contacts --feet A,B` finds
 * it; body the hip height of their bones), so that two feet with the
 * default thresholds get exactly the contacts `amcik contacts` and a
 * retarget find.  Each contact is one range (contacts never touch), so a
 * pin holds each at its own first frame or mean, eased in and out by the
 * constraint's blend.  A constraint that finds no contact is warned about
 * (through warn, at the constraint) and stays inactive.  Sets
 * s->contacts_resolved; calling it again finds the same frames.  sk and m
 * are those the script was read and checked against. */
int amcik_script_resolve_contacts(amcik_script *s, const amcik_skeleton *sk,
                                  const amcik_motion *m, amcik_warn_fn warn, void *warn_ctx,
                                  amcik_error *err);

/* The ranges of one foot (contacts of foot i) as a YAML flow list of quoted
 * AMC frame ranges, a ready `frames:` value: ["15-41", "61-83"]; [] when it
 * has none. */
void amcik_contacts_write_frames(FILE *fp, const amcik_contacts *c, int foot,
                                 const long *frame_number);

/* CSV: foot,first,last,frames,x,y,z,skate - one row per contact, first and
 * last AMC frame numbers (frame_number[]), x y z the mean planted point,
 * numbers with 10 significant digits. */
int amcik_contacts_write_csv(FILE *fp, const amcik_contacts *c, const amcik_skeleton *sk,
                             const int *feet, const long *frame_number, amcik_error *err);

/* JSON: {"feet": [{"foot", "floor", "height", "speed", "frames", "skate",
 * "contacts": [{"first", "last", "frames", "position", "skate"}, ...]}, ...]}. */
int amcik_contacts_write_json(FILE *fp, const amcik_contacts *c, const amcik_skeleton *sk,
                              const int *feet, const long *frame_number, amcik_error *err);

#endif
