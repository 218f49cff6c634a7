/*
 * contacts.h - foot contacts: the frames where a foot point (the end of a
 * `feet` bone, e.g. ltoes) is planted on the floor, found from the motion
 * alone, as the footskate-cleanup literature does before constraining the
 * feet (Kovar, Schreiner & Gleicher, "Footskate cleanup for motion capture
 * editing", SCA 2002; Choi & Ko, "Online motion retargetting", 2000).
 *
 * A frame is in contact for a foot when the point is within `height` of the
 * floor and moves slower than `speed` (units per frame), with hysteresis:
 * a contact starts when both hold and lasts while the point stays within
 * AMCIK_CONTACT_HYSTERESIS times both thresholds; contacts shorter than
 * `min_frames` are dropped.
 *
 * Every threshold may be `auto`, resolved per foot from the clip's own
 * statistics (percentiles by nearest rank on the sorted values, index
 * round(q * (n - 1))):
 *   speed  = max(sqrt(P10 * P90), P90 / 10) of the point's speed, a
 *            geometric middle between its resting and its moving speeds
 *            (the P90 / 10 floor keeps a perfectly still foot, P10 = 0,
 *            from giving a zero threshold);
 *   floor  = P5 of the point's heights over its slow frames (speed below
 *            the threshold; all frames when none is): the height the point
 *            has when planted, robust to the odd frame below it.  One
 *            floor per foot, since the two toe ends of a calibrated
 *            skeleton rarely sit at the same height;
 *   height = max((P95 of the heights - floor) / 2, body / 20), half way up
 *            the point's usual lift, but at least 5% of `body` (the hip
 *            height, see amcik_hip_height()) for a foot that hardly lifts.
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
