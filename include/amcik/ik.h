/*
 * ik.h - the Jacobian IK solver: end effectors reach their targets by moving
 * a chosen set of channels, all effectors together in one stacked Jacobian.
 *
 * Life cycle: amcik_ik_problem_init() once per problem (which effectors,
 * which channels may move; every buffer is sized there), optionally
 * amcik_ik_set_weights() (per-channel stiffness), then per frame set the
 * targets in problem->eff[i] and call amcik_ik_solve() or one of its
 * variants, which allocate nothing.  A problem is not shared between
 * threads; make one per thread.
 *
 * Joint limits: a channel the solver moves stays inside its allowed interval
 * [min(lo, source), max(hi, source)], lo and hi from the ASF.  Real captures
 * break their own limits (CMU wrists, thumbs), so the solver never yanks a
 * joint back into a range the capture itself left, and never moves it
 * further outside.  Near a bound a channel's freedom fades continuously (see
 * ik.c: soft limits) instead of switching off at the bound.
 *
 * Weights: each channel's share of a correction is weighted (1 - stiffness,
 * Blender's IK stiffness; a weighted least-norm step after Chan & Dubey,
 * "A weighted least-norm solution based scheme for avoiding joint limits
 * for redundant joint manipulators", IEEE Trans. Robotics and Automation
 * 11(2), 1995), so that a stiff wrist gives way to a free shoulder.
 *
 * Reach: a target farther from the first moving joint of its chain than the
 * chain can span (the summed lengths of its rigid segments) is drawn in
 * continuously onto the reachable sphere, solved as the closest reach in at
 * most AMCIK_IK_REACH_ITERATIONS iterations and reported unreachable.
 */
#ifndef AMCIK_IK_H
#define AMCIK_IK_H

#include "amcik/fk.h"
#include "amcik/skeleton.h"
#include "amcik/svd.h"

typedef enum amcik_ik_status {
    AMCIK_IK_CONVERGED,        /* every effector within the tolerance */
    AMCIK_IK_UNREACHABLE,      /* stopped at the closest reachable pose (least squares) */
    AMCIK_IK_MAX_ITERATIONS,   /* still improving when the iteration limit was hit */
    AMCIK_IK_SINGULAR          /* no movable channel can reduce the error at all */
} amcik_ik_status;

const char *amcik_ik_status_name(amcik_ik_status s);   /* "converged", ... */

/* How bad a status is, for the worst of several: converged 0 < max_iterations
 * 1 < unreachable 2 < singular 3. */
int amcik_ik_status_severity(amcik_ik_status s);

/* Iterations a part with a target beyond its chain's reach is given. */
#define AMCIK_IK_REACH_ITERATIONS 8

typedef struct amcik_ik_options {
    amcik_lsq_method method;   /* default SDLS */
    double tolerance;          /* 1e-4: position error, skeleton units */
    double orientation_tolerance;  /* 0.01 degrees, in radians: orientation error */
    int max_iterations;        /* 100 */
    double damping;            /* 0.05: lambda of DLS */
    int joint_limits;          /* 1 */
    double stay_close;         /* 0.01: gain of the pull toward the source in the null space */
    double max_step;           /* 0: with amcik_ik_solve_near(), the largest distance (radians)
                                  a rotation channel may end from near[]; 0 for none */
} amcik_ik_options;

void amcik_ik_options_default(amcik_ik_options *o);

typedef struct amcik_ik_effector {
    int bone;                  /* the effector is the end of this bone ... */
    double point[3];           /* ... plus this vector fixed to the bone (rest-pose world
                                  coordinates, rotated by G_b); usually 0 */
    int orientation;           /* also match target_R (set at init; adds 3 rows) */
    double weight;             /* > 0; rows are scaled by sqrt(weight) */
    int active;                /* per frame: 0 leaves the effector out of the solve */
    double target[3];          /* per frame */
    double target_R[9];        /* per frame when orientation: the wanted G_b, row-major */
} amcik_ik_effector;

typedef struct amcik_ik_result {
    amcik_ik_status status;    /* the worst over the effectors */
    int iterations;            /* the most over the effectors */
    int at_limits;             /* channels that ended held at a bound */
    double max_delta_deg;      /* largest rotation-channel change from the source, degrees */
    double error_before;       /* largest effector position error, before and after */
    double error_after;
    double *eff_error_before;  /* per effector position error (owned by the problem) */
    double *eff_error_after;
    double *eff_rot_error_before; /* per effector orientation error, radians (0 without) */
    double *eff_rot_error_after;
    unsigned char *eff_beyond;    /* per effector: its target lay beyond its chain's reach */
    amcik_ik_status *eff_status;  /* per effector: the status of its independent part */
    int *eff_iterations;          /* per effector: iterations of its part */
} amcik_ik_result;

typedef struct amcik_ik_problem {
    const amcik_skeleton *sk;
    int n_eff;
    amcik_ik_effector *eff;    /* n_eff, owned */
    int n_var;                 /* movable channels */
    int *var_chan;             /* channel index into a frame vector */
    int *var_bone;
    unsigned char *var_kind;   /* amcik_channel of the variable */
    unsigned char *affects;    /* n_eff * n_var: effector i descends from var j's bone */
    double *lo, *hi;           /* n_var: the ASF limits in the motion's unit (+-HUGE_VAL) */
    double *var_weight;        /* n_var: 1 - stiffness (all 1 after init) */
    unsigned char *var_on;     /* n_var, per frame: 0 keeps the variable at its source value
                                  (all 1 after init) */
    double angle_scale;        /* motion unit -> radians */
    int n_rel;                 /* bones whose pose the effectors depend on ... */
    int *rel;                  /* ... in parents-first order */
    int n_comp;                /* independent parts: effectors sharing no variable */
    int *comp_eff0, *comp_eff; /* part c's effectors: comp_eff[comp_eff0[c] .. comp_eff0[c+1]) */
    int *comp_var0, *comp_var; /* its variables */
    int *comp_dyn0, *comp_dyn; /* the bones its variables move, parents first */
    int *all_eff, *all_var;    /* 0, 1, 2, ... */
    amcik_pose pose;           /* full-size pose; only rel bones are kept current, and their
                                  G only at effector bones (eff_bone) */
    unsigned char *eff_bone;   /* n_bones: some effector is the end of bone b */
    double *axes;              /* n_channels * 3: world axis of each channel of a bone with
                                  variables (var j's at 3 * var_chan[j]) */
    int *bone_var0;            /* n_bones + 1: variables of bone b are bone_var0[b] .. [b+1]-1 */
    unsigned char *flags;      /* 2 * n_var: held, free */
    int *idx;                  /* n_var: free variable indices */
    double *basis;             /* per part c, at basis0[c]: the m x m basis (U of its wide
                                  SVD) its last solve ended with, m = basis_m[c] (0: none) */
    int *basis0, *basis_m;
    double *ws;                /* one block for every vector and matrix of the solve */
    size_t ws_len;
    amcik_ik_result result;
} amcik_ik_problem;

/* Sets up a problem on sk.  eff: n_eff effectors (bone, point, orientation,
 * weight are copied); movable: per channel of a frame vector, nonzero when the
 * channel may move.  Rotation channels of any bone and the root's translation
 * channels can move; other translation and length channels are kept fixed.
 * angle_rad: the motion's angle unit.  Fails with AMCIK_E_ARG on an effector
 * bone out of range or more variables than AMCIK_SVD_MAX_DIM. */
int amcik_ik_problem_init(amcik_ik_problem *p, const amcik_skeleton *sk, int n_eff,
                          const amcik_ik_effector *eff, const unsigned char *movable,
                          int angle_rad, amcik_error *err);
void amcik_ik_problem_release(amcik_ik_problem *p);

/* Sets the weight of every variable from weight[c] (n_channels values in
 * (0, 1]: 1 - stiffness of channel c). */
void amcik_ik_set_weights(amcik_ik_problem *p, const double *weight);

/* Solves one frame from the source pose src (sk->n_channels values) into out
 * (may equal src).  Channels that are not variables are copied.  Returns a
 * pointer to the problem's result record, valid until the next call. */
const amcik_ik_result *amcik_ik_solve(amcik_ik_problem *p, const double *src, double *out,
                                      const amcik_ik_options *o);

/* The same from another starting pose: start's variables (clamped into the
 * allowed interval, which still comes from src), src's other channels.  The
 * limits, the pull toward the source and max_delta_deg refer to src.  start
 * may be NULL (= src). */
const amcik_ik_result *amcik_ik_solve_from(amcik_ik_problem *p, const double *src,
                                           const double *start, double *out,
                                           const amcik_ik_options *o);

/* The same with every rotation variable kept within o->max_step of its
 * value in near[] (a channel vector; NULL: no such box, NaN: none for that
 * channel): the rate limit of solve.c, near[] the source plus the previous
 * frame's correction.  The
 * box is part of the allowed interval (intersected with it; a point on its
 * bound when they do not meet), so the soft limits fade a channel nearing
 * its rate limit as they fade one nearing its joint limit. */
const amcik_ik_result *amcik_ik_solve_near(amcik_ik_problem *p, const double *src,
                                           const double *start, const double *near, double *out,
                                           const amcik_ik_options *o);

/* The same for the frame after the one p solved last: each independent
 * part's SVD starts from the basis that part's last solve ended with
 * (amcik_svd_warm), which takes fewer Jacobi sweeps.  The result differs
 * from amcik_ik_solve_near()'s by rounding only, but it depends on the
 * solves before it: the same bits need the same sequence of calls (solve.c
 * calls it only for the frame after, or the same frame again, in a
 * sequence that does not depend on the threads). */
const amcik_ik_result *amcik_ik_solve_next(amcik_ik_problem *p, const double *src,
                                           const double *start, const double *near, double *out,
                                           const amcik_ik_options *o);

/* The stacked Jacobian at pose chan, for tests: rows per active effector
 * (3 position rows, then 3 orientation rows when it has them), columns per
 * variable, column-major with leading dimension ld; derivatives per radian
 * (rotation) or per unit (translation).  Returns the number of rows. */
int amcik_ik_jacobian(amcik_ik_problem *p, const double *chan, double *J, int ld);

/* Position of effector i at pose chan, by FK of the bones it depends on. */
void amcik_ik_effector_position(amcik_ik_problem *p, const double *chan, int i, double pos[3]);
/* The positions of every effector (pos: n_eff * 3) for one posing. */
void amcik_ik_effector_positions(amcik_ik_problem *p, const double *chan, double *pos);

#endif
