/*
 * retarget.h - a clip recorded on one skeleton made to play on another (of
 * the same topology with bone names through an optional map, or of another
 * naming convention and topology matched by body part), feet planted where
 * the source planted them and hands reaching where the source reached,
 * scaled.  The classic recipe: copy the
 * joint angles, scale the root's path, then enforce end-effector
 * constraints frame by frame with IK (Choi & Ko, "Online motion
 * retargetting", J. Visualization and Computer Animation 11(5), 2000;
 * Kovar, Schreiner & Gleicher, "Footskate cleanup for motion capture
 * editing", SCA 2002).
 *
 * Use: amcik_retarget_prepare() builds the naive copy on the target skeleton
 * and the plans of per-frame targets (solve.h); amcik_retarget_solve() solves
 * them in two passes of amcik_solve_run(); amcik_retarget_evaluate() then
 * measures skate, penetration and reach on the naive copy and the result,
 * and amcik_retarget_summary_json() / amcik_retarget_write_contacts_csv()
 * report them.  What each step decides, and why, is written at the top of
 * src/retarget.c.  The output is deterministic for any thread count.
 *
 * Ownership: an amcik_retargeting borrows the two skeletons (they must
 * outlive it) and owns everything else; amcik_retarget_release() frees it.
 */
#ifndef AMCIK_RETARGET_H
#define AMCIK_RETARGET_H

#include <stdio.h>
#include "amcik/amc.h"
#include "amcik/contacts.h"
#include "amcik/provenance.h"
#include "amcik/script.h"
#include "amcik/solve.h"

#define AMCIK_RETARGET_BLEND 8         /* default frames of easing into and out of a pin */
#define AMCIK_RETARGET_REACH_TOL 1e-3  /* an effector "reaches" within this (length units) */
#define AMCIK_RETARGET_REACH_MARGIN 0.98  /* a pin is kept within this share of its leg's length
                                             (a straight knee is a singular pose) */
#define AMCIK_RETARGET_LIFT_MARGIN 1.1    /* a sinking foot is lifted by this times the depth: the
                                             foot tilts as its leg lifts it, 10% covers that */

typedef struct amcik_retarget_options {
    const char *source_motion;     /* paths of the inputs, named in the AMC header and the
                                      summary as provenance says; may be NULL */
    const char *source_skeleton;
    const char *target_skeleton;   /* also the path, as given, in skeleton-matching errors */
    const char *producer;          /* e.g. "amcik 0.1.0"; NULL for "amcik" */
    int blend;                     /* frames of easing; < 0 for AMCIK_RETARGET_BLEND */
    int rotations;                 /* the naive copy transfers world rotations on every bone
                                      (transfer.h), not channels by kind where the axis frames
                                      agree: for skeletons of other conventions (a BVH rig);
                                      map: auto implies it */
    amcik_warn_fn warn;            /* warnings (bones without counterparts); may be NULL */
    void *warn_ctx;
    amcik_provenance provenance;   /* how the header and the summary name the three files:
                                      file names (default), full paths, or not at all */
} amcik_retarget_options;

void amcik_retarget_options_default(amcik_retarget_options *o);

typedef struct amcik_retargeting {
    const amcik_skeleton *src_sk, *dst_sk;   /* borrowed */
    int *bone_map;             /* src_sk->n_bones: the target bone of each source bone */
    double hip_src, hip_dst;   /* rest-pose hip heights (amcik_hip_height) */
    double root_scale;
    int root_scale_auto;
    double offset[3];          /* source point p lands at root_scale * p + offset */
    amcik_motion naive;        /* the naive copy, on dst_sk */
    int n_follow;
    int *follow;               /* n_follow target bones */
    double *follow_scale;      /* n_follow: the ratio of limb lengths of each (0: scaled as the
                                  root, the follow bone has no moving limb above it) */
    int n_feet;
    int *feet_src, *feet_dst;  /* n_feet: the contact points' bones */
    amcik_contact_params contact_params;   /* as resolved: body = hip_src */
    amcik_contacts contacts;   /* found on the source */
    double *floor;             /* n_feet: target floor heights (the source's, scaled) */
    double *feet_path;         /* n_frames * n_feet * 3: the source's contact points, scaled */
    double *pins;              /* contacts.n * 3: where each contact is held on the target */
    int blend;
    double *pin_w;             /* n_frames * n_feet: weight of the pin, 0 when none */
    int *pin_of;               /* n_frames * n_feet: its contact, -1 when none */
    double *pin_w2;            /* n_frames * n_feet: in a gap handed between two contacts, the
                                  weight of the next one (pin_w: the first's), else 0 */
    int *pin_of2;              /* n_frames * n_feet: that next contact, -1 when none */
    double *root_shift;        /* n_frames * 3: the root adjustment of pass 2 */
    double root_shift_max;     /* its largest length */
    double *lift;              /* n_frames * n_feet: how far pass 2 lifts the foot's limb */
    double lift_max;
    amcik_plan plan1;          /* pass 1: the follow targets (and script constraints), every frame */
    amcik_plan plan;           /* pass 2: pins, floors, lifts, shifts, from pass 1's result */
    unsigned char *pass2;      /* n_frames: frames of pass 2 */
    unsigned char *carry;      /* n_frames * plan.n_eff: pass 2 keeps pass 1's solution and row */
    long frames_pass2;
    int solved;                /* amcik_retarget_solve() was called */
    int eff_follow, eff_pin, eff_floor, eff_script;   /* first effector of each group, both plans */
    char source_motion[256], source_skeleton[256], target_skeleton[256];   /* as provenance
                                                                              names them */
    amcik_provenance provenance;
    amcik_unit units;          /* the unit of the lengths the summary and the contacts CSV
                                  report: file (each skeleton's own) after prepare; a caller
                                  may set it before those calls */
} amcik_retargeting;

void amcik_retarget_init(amcik_retargeting *rt);
void amcik_retarget_release(amcik_retargeting *rt);   /* accepts NULL; idempotent */

/* The rest-pose (every channel 0) height of the root's end above the lowest
 * end of the feet bones (all bones when n_feet is 0): the "hip height"
 * whose ratio is root_scale: auto. */
double amcik_hip_height(const amcik_skeleton *sk, const int *feet, int n_feet);

/* Marks (mark[b] = 1, n_bones entries, others left alone) the bones of the
 * legs: every bone with channels in the subtrees of the root's children
 * that reach below the root in the rest pose.  Bones without channels there
 * (CMU's lhipjoint, rhipjoint) are fixed offsets of the pelvis, not of the
 * leg, and are left out.  For `amcik asf --scale-legs`. */
void amcik_skeleton_legs(const amcik_skeleton *sk, unsigned char *mark);

/* Multiplies the length of every bone b by factor[b] (> 0 and finite; the
 * root's entry scales :root position instead) and derives the skeleton's
 * per-bone data again.  AMCIK_E_ARG, sk unchanged, on a bad factor and on
 * factors that would carry a length, the root position or the rest pose
 * past the largest double (which would be written "inf"). */
int amcik_skeleton_scale(amcik_skeleton *sk, const double *factor, amcik_error *err);

/* Fills map[b] (src->n_bones entries) with the target bone of every source
 * bone: its name through r's map entries (r may be NULL), the root to the
 * root, the others by r->map_mode.  By names (the default): the bone's own
 * name; fails with AMCIK_E_DATA, naming the bones and dst_path, when a
 * name is missing from the target, two bones land on one, a bone hangs
 * from a different parent, or the target has bones the source lacks.  By
 * body part (AMCIK_MAP_AUTO): amcik_anatomy_match() after the entries, so
 * the trees may differ and map[b] is -1 for a bone with no counterpart;
 * fails when nothing but the root matches, or when a bone's counterpart
 * does not hang below the counterpart of its nearest matched ancestor (the
 * order along the body must hold). */
int amcik_retarget_match(const amcik_skeleton *src, const amcik_skeleton *dst,
                         const amcik_retarget *r, const char *dst_path, int *map,
                         amcik_error *err);

/* The naive copy and the plan.  sc is the script read against src_sk: its
 * retarget: section (defaults when absent), solver: options, root: section
 * and constraints (which then apply on the target, through the map, with
 * targets computed on the naive copy).  rt is initialised by the call and,
 * on failure, released. */
int amcik_retarget_prepare(amcik_retargeting *rt, const amcik_skeleton *src_sk,
                           const amcik_motion *src, const amcik_skeleton *dst_sk,
                           const amcik_script *sc, const amcik_retarget_options *o,
                           amcik_error *err);

/* Solves the retarget in two passes of amcik_solve_run() (see
 * src/retarget.c): pass 1 over every frame from rt->naive with the follow
 * targets and the script's constraints; pass 2 over the frames with a pin,
 * a lift or a root shift, from pass 1's result, with the pins eased from
 * the path pass 1 gave the feet, the floors, and the follow targets lifted
 * and shifted.  out (initialised here) is the motion on rt->dst_sk; rep merges the
 * passes (each frame's rows from its last pass, error_before measured on
 * the naive copy, the extra jump against the naive copy, the wall time of
 * both).  It completes rt->plan (the pins' eases, the root adjustment), so
 * it may be called once per prepared retarget (AMCIK_E_ARG after).  o is
 * passed to both passes: o->frames limits both, o->precision is the
 * output's (rt->naive is first rounded to it in place: the naive copy as it
 * would be written, which pass 1 starts from and the metrics compare with),
 * and o->progress hears the two passes as one count of frames (pass 2's
 * frames after pass 1's; the estimate of pass 2 grows once pass 1 has found
 * the lifts and shifts). */
int amcik_retarget_solve(amcik_retargeting *rt, const amcik_solve_options *o, amcik_motion *out,
                         amcik_solve_report *rep, amcik_error *err);

typedef struct amcik_retarget_reach {
    long frames;               /* rows of the effector in the solve */
    long within;               /* of them with error_after <= AMCIK_RETARGET_REACH_TOL */
    double error_max;
} amcik_retarget_reach;

typedef struct amcik_retarget_metrics {
    int n_feet, n_contacts, n_reach;
    double *skate_naive, *skate_result;             /* n_feet: summed over its contacts */
    double *penetration_naive, *penetration_result; /* n_feet: worst floor - y, 0 if never below */
    double *contact_skate_naive, *contact_skate_result;   /* n_contacts */
    amcik_retarget_reach *reach;   /* n_reach: the follow and pin effectors, plan order */
    double skate_total_naive, skate_total_result;
    double skate_cut;              /* 1 - result / naive; 1 when both are 0 */
    double penetration_max_naive, penetration_max_result;
    double within_min;             /* lowest within / frames over effectors with rows; 1 if none */
    double max_extra_jump_deg;     /* of the report */
} amcik_retarget_metrics;

void amcik_retarget_metrics_release(amcik_retarget_metrics *m);

/* Measures the naive copy and out (the solved motion on dst_sk) by forward
 * kinematics: skate of each planted point over its contacts (the horizontal
 * drift summed, as contacts.h), penetration below the floor over every
 * frame, and from rep the share of frames on which each follow and pin
 * effector came within AMCIK_RETARGET_REACH_TOL.  After
 * amcik_retarget_solve() both motions hold their values as written, so the
 * figures are those of the files.  m is initialised. */
int amcik_retarget_evaluate(const amcik_retargeting *rt, const amcik_motion *out,
                            const amcik_solve_report *rep, amcik_retarget_metrics *m,
                            amcik_error *err);

/* The summary's "retarget" member, "\"retarget\": {...}", as a new string
 * (the caller frees it), for amcik_stats_write_json()'s extra.  Lengths
 * are in rt->units: the source's (its floor, thresholds and hip height)
 * through the source skeleton's length unit, the others through the
 * target's; the member "units" names the unit. */
int amcik_retarget_summary_json(const amcik_retargeting *rt, const amcik_retarget_metrics *m,
                                char **json, amcik_error *err);

/* CSV: foot,first,last,frames,pin_x,pin_y,pin_z,skate_naive,skate_result,
 * one row per contact, AMC frame numbers, 10 significant digits, lengths
 * in rt->units. */
int amcik_retarget_write_contacts_csv(FILE *fp, const amcik_retargeting *rt,
                                      const amcik_retarget_metrics *m, amcik_error *err);

#endif
