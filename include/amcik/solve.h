/*
 * solve.h - IK over every frame of a motion: a plan of effector targets per
 * frame (built from a script by amcik_plan_from_script(), or by retargeting),
 * solved frame by frame, in parallel, into an output motion plus one
 * statistics row per frame per active constraint.
 *
 * Temporal coherence: each frame's solve knows the previous frame's (its
 * correction d = solution - source): it starts from the prior point src +
 * velocity_prior * d, and the IK's least-norm steps keep what the targets
 * do not ask to change, so the output's change between frames stays close
 * to the source's (a velocity prior) while velocity_prior < 1 returns the
 * free part of the correction to the source by that factor a frame.  And
 * no rotation channel the previous frame moved may end more than max_jump
 * (plan->opts.max_step) from src + d (the rate limit, amcik_ik_solve_near):
 * the output never steps more than that beyond the source.  A frame with
 * nothing to solve (or not selected) starts the chain again from the
 * source.
 *
 * Determinism: frames depend on their predecessor, so the clip is cut into
 * fixed blocks of amcik_solve_block() frames (a function of velocity_prior
 * only, never of the thread count; amcik_solve_options.block overrides it).
 * A thread takes a whole block and solves it in order, after a lead-in of
 * amcik_solve_lead_in() frames before it, solved from the source up and
 * discarded (velocity_prior^lead_in <= AMCIK_LEAD_IN_RESIDUE: the block
 * starts near where the frames before lead), and on AMCIK_SOLVE_OVERLAP
 * frames past its end.  Two runs need not meet (a redundant chain at a
 * joint limit keeps its choice), so the joins are then mended, in block
 * order, on one thread: block b is solved again from its join, each frame
 * within the rate limit of the frame before, the overlap frames from a
 * smoothstep crossfade of block b - 1's run into block b's, then from block
 * b's own solution until that lies within the rate limit (block b then goes
 * on as it did), at most AMCIK_SOLVE_CATCH_UP frames more, and on through
 * the block and its tail when it never does.  Every step reads only
 * solutions computed before it, and the rows have fixed places: the output
 * and the statistics are the same bytes for any thread count.
 *
 * The written file is the product: the solve finishes in the output's
 * precision (amcik_solve_options.precision).  Each solved frame is
 * settled: its changed channels rounded as amcik_amc_write() will write
 * them, a line whose rounded values equal the source's kept as the source's
 * (byte for byte), and where a converged effector would leave its tolerance
 * in the rounded pose, the frame's changed lines get more digits (up to 17,
 * the exact solution).  The output motion holds the written values, and
 * every figure of the report (achieved, errors, max_delta_deg, at_limits,
 * the extra jump) is computed from them: a reader of the written file finds
 * the same.  amcik-script(5), "Precision", says it for users.
 */
#ifndef AMCIK_SOLVE_H
#define AMCIK_SOLVE_H

#include "amcik/amc.h"
#include "amcik/ik.h"
#include "amcik/script.h"

/* The coherence passes' defaults (solver: coherence, coherence_passes):
 * off, the velocity prior keeps the output smooth; they stay for scripts
 * that set them. */
#define AMCIK_COHERENCE_DEFAULT 0
#define AMCIK_COHERENCE_PASSES_DEFAULT 3

/* The velocity prior's default (solver: velocity_prior). */
#define AMCIK_VELOCITY_PRIOR_DEFAULT 0.8
/* The rate limit's default (solver: max_jump), degrees. */
#define AMCIK_MAX_JUMP_DEFAULT 4.0
/* Blocks: at least this many frames, and at least 4 lead-ins. */
#define AMCIK_SOLVE_BLOCK_MIN 256
/* What the prior leaves of the lead-in's start at a block's first frame. */
#define AMCIK_LEAD_IN_RESIDUE 1e-3
/* Frames a block is solved past its end, and crossfaded at a join. */
#define AMCIK_SOLVE_OVERLAP 16
/* Frames after those a join may take to come back to the later block's
 * own solution within the rate limit. */
#define AMCIK_SOLVE_CATCH_UP 32

/* One effector of the plan: what a constraint becomes. */
typedef struct amcik_plan_effector {
    char name[AMCIK_NAME_MAX];
    int bone;
    double point[3];
    int orientation;          /* orientation rows (target_R per frame) */
    double weight;
    int above;                /* a floor: active only where the solved pose dips below it */
    double floor;
    unsigned char *chain;     /* n_channels: channels this effector lets move */
} amcik_plan_effector;

/* Per frame per effector. */
typedef struct amcik_plan_target {
    unsigned char active;
    unsigned char src_known;  /* src holds the source's effector point (amcik_plan_targets) */
    double pos[3];
    double R[9];
    double src[3];            /* the effector's point in the source frame the target was made from */
} amcik_plan_target;

typedef struct amcik_plan {
    int n_eff;
    amcik_plan_effector *eff;
    long n_frames;
    amcik_plan_target *t;      /* n_frames * n_eff */
    size_t t_map;              /* how t is owned: the size given to amcik_big_alloc() (bigmem.h;
                                  a clip's targets would otherwise be faulted in page by page) */
    unsigned char *root_mask;  /* n_channels: root channels that may move in every solved frame */
    amcik_ik_options opts;
    double velocity_prior;     /* in [0, 1): the share of the previous frame's correction the
                                  next starts from; 0 solves every frame from its source alone */
    double *weight;            /* n_channels: 1 - stiffness of each channel (all 1 after alloc) */
    int coherence;             /* > 0: passes from neighbour-smoothed starts over this many
                                  frames each side (solve.c); 0: none */
    int coherence_passes;      /* how many such passes */
} amcik_plan;

void amcik_plan_init(amcik_plan *p);
void amcik_plan_release(amcik_plan *p);

/* Allocates a plan of n_eff effectors over n_frames frames, everything
 * inactive and zero, effector chains empty. */
int amcik_plan_alloc(amcik_plan *p, int n_eff, long n_frames, int n_channels, amcik_error *err);

/* The targets of a script's constraints on the source motion: pins, fixed
 * positions, offsets, keys, floors, orientation, blending (see
 * amcik-script(5)). */
int amcik_plan_from_script(amcik_plan *p, const amcik_skeleton *sk, const amcik_script *sc,
                           const amcik_motion *src, amcik_error *err);

/* The solver options of a script (solver: section) into p->opts. */
void amcik_plan_set_solver(amcik_plan *p, const amcik_solver_opts *so);

/* The weight (1 - stiffness) of every channel of sk into p->weight: the
 * script's stiffness of its bone (solver: stiffness), else the anatomical
 * default of the bone's name (anatomy.h).  sc names bones of the skeleton
 * it was read against; bone_map, when not NULL, turns them into bones of sk
 * (as for amcik_plan_add_script()). */
void amcik_plan_set_stiffness(amcik_plan *p, const amcik_solver_opts *so, const amcik_skeleton *sk,
                              const int *bone_map);

/* Lead-in frames and block length of the temporal scheme for a velocity
 * prior (see the top of this file): the smallest L with prior^L <=
 * AMCIK_LEAD_IN_RESIDUE (0 for a prior of 0), and max(AMCIK_SOLVE_BLOCK_MIN,
 * 4 L). */
long amcik_solve_lead_in(double velocity_prior);
long amcik_solve_block(double velocity_prior);

/* Fills plan effectors first .. first + sc->n_constraints - 1 of an allocated
 * plan (amcik_plan_alloc over src's frames) with the script's constraints,
 * their targets computed on src as amcik_plan_from_script() does, and adds
 * the script's root: section to p->root_mask.  bone_map, when not NULL,
 * turns the bone indices of the skeleton the script was read against into
 * bones of sk (retargeting: the script names source bones, the plan is on
 * the target skeleton); NULL when sk is that skeleton.  The plan's other
 * effectors are left alone.  On failure the plan is released. */
int amcik_plan_add_script(amcik_plan *p, int first, const amcik_skeleton *sk,
                          const amcik_script *sc, const int *bone_map, const amcik_motion *src,
                          amcik_error *err);

/* Lifts every target that lies below a floor ("above") of the same
 * effector point active in the same frame onto that floor. */
void amcik_plan_floor_targets(amcik_plan *p);
/* The same for n_frames frames of targets t (n_frames * p->n_eff) of p. */
void amcik_plan_floor_frames(const amcik_plan *p, amcik_plan_target *t, long n_frames);

/* ---- A script's targets, any frames at a time ---------------------------
 * What amcik_plan_add_script() computes, in pieces, for a caller that holds
 * a clip a window at a time (stream.h): what the targets need of the whole
 * clip (each constraint's ranges of consecutive selected frames and, for
 * pins, the point each range holds), then the targets of any frames from
 * those frames of the source alone.  The same numbers either way. */
typedef struct amcik_plan_ranges {
    int n;                    /* constraints */
    long n_frames;            /* of the clip */
    long *first;              /* n + 1: constraint i's ranges are first[i] .. first[i + 1] - 1 */
    long *f0, *f1;            /* each range's first and last frame index */
    double *pin;              /* 3 per range: the point a pin holds there */
} amcik_plan_ranges;

/* The ranges of sc's constraints over the frame numbers of clip (only its
 * frame numbers and count are read). */
int amcik_plan_ranges_init(amcik_plan_ranges *r, const amcik_script *sc, const amcik_motion *clip,
                           amcik_error *err);
void amcik_plan_ranges_release(amcik_plan_ranges *r);
/* Whether some range is a pin's: then every frame of the clip must be
 * gathered, in order, before any target is computed. */
int amcik_plan_ranges_pins(const amcik_plan_ranges *r, const amcik_script *sc);
/* Gathers frames a .. b - 1 of the clip for the pins: win holds them (clip
 * frame f is its frame f - base); pose is scratch FK of sk.  Call over the
 * clip in frame order, each frame once, then amcik_plan_ranges_finish.
 * AMCIK_E_NOMEM when its scratch cannot be had (skeletons over 256 bones,
 * scripts over 64 constraints). */
int amcik_plan_ranges_gather(amcik_plan_ranges *r, const amcik_skeleton *sk,
                             const amcik_script *sc, const int *bone_map, const amcik_motion *win,
                             long base, long a, long b, amcik_pose *pose, amcik_error *err);
void amcik_plan_ranges_finish(amcik_plan_ranges *r, const amcik_script *sc);
/* The targets of frames a .. b - 1 into t (frame a's targets first, ne a
 * frame, the script's at first .. first + sc->n_constraints - 1), from win
 * as above.  *bad_eff is the first constraint (in script order) with an
 * active target that is not a finite point, *bad_frame its first such frame
 * (clip index); -1 when none, -2 for out of memory. */
void amcik_plan_targets(const amcik_plan_ranges *r, int first, int ne, const amcik_skeleton *sk,
                        const amcik_script *sc, const int *bone_map, const amcik_motion *win,
                        long base, long a, long b, amcik_plan_target *t, amcik_pose *pose,
                        int *bad_eff, long *bad_frame);
/* The error amcik_plan_add_script() gives for that target. */
int amcik_plan_target_error(const amcik_script *sc, const amcik_motion *clip, int eff, long frame,
                            amcik_error *err);
/* Plan effectors first .. of sc's constraints, and sc's root: section in
 * p->root_mask: amcik_plan_add_script() without the targets. */
void amcik_plan_script_effectors(amcik_plan *p, int first, const amcik_skeleton *sk,
                                 const amcik_script *sc, const int *bone_map);

/* One row of the statistics. */
typedef struct amcik_solve_row {
    long frame;               /* AMC frame number */
    int eff;                  /* plan effector index */
    double target[3], achieved[3];
    double error_before, error_after;
    double rot_error_before_deg, rot_error_after_deg;   /* orientation error, degrees (0 without) */
    int iterations;
    amcik_ik_status status;
    int at_limits;
    double max_delta_deg;
} amcik_solve_row;

/* Progress: done of total frames solved, counting each frame with
 * something to solve once (the coherence passes re-solve a few frames and
 * are not counted); called from the calling thread only, at most once per
 * chunk of frames, and once with done == total when the frames are done.
 * progress_before and progress_after shift the count for a caller that
 * runs several solves as one job (the retarget's two passes): done and
 * total gain progress_before, total gains progress_after. */
typedef void (*amcik_progress_fn)(void *ctx, long done, long total);

typedef struct amcik_solve_options {
    int threads;                      /* >= 1 */
    const amcik_frameset *frames;     /* frames to solve, NULL for all */
    amcik_progress_fn progress;       /* may be NULL */
    void *progress_ctx;
    int precision;                    /* significant digits the output will be written with
                                         (amcik_amc_write's precision, 1..17; 0 means
                                         AMCIK_AMC_PRECISION) */
    long progress_before, progress_after;
    long block;                       /* frames per block of the temporal scheme; 0 for
                                         amcik_solve_block(plan->velocity_prior).  The
                                         output depends on it within the lead-in's residue
                                         (tests, benchmarks), never on threads */
    struct amcik_pool *pool;          /* the run's threads (pool.h), warm, of which a solve
                                         takes up to `threads`; NULL: it starts its own */
} amcik_solve_options;

typedef struct amcik_solve_report {
    long frames;              /* in the motion */
    long frames_solved;       /* with at least one active effector */
    long status_count[4];     /* frames per amcik_ik_status */
    long n_rows;
    amcik_solve_row *rows;    /* frame order, effectors in plan order */
    size_t rows_map;          /* how rows is owned: 0 for malloc() memory, else the size
                                 given to amcik_big_alloc() (bigmem.h) */
    double max_extra_jump_deg;
    long jump_frame;          /* AMC frame number where it happens, 0 when none */
    int jump_bone, jump_dof;
    double max_extra_accel_deg;   /* amcik_extra_accel(): a zigzag the jump cannot see */
    long accel_frame;
    int accel_bone, accel_dof;
    double wall_seconds;
    int precision;            /* the output's significant digits (resolved: 1..17) */
    long frames_more_digits;  /* solved frames whose changed lines needed more digits than
                                 precision to keep their converged effectors converged */
} amcik_solve_report;

void amcik_solve_report_release(amcik_solve_report *r);

/* Solves the plan over src into out (a copy of src made by the call: out is
 * initialised here).  Frames with no active effector are copied unchanged,
 * and in a solved frame only lines whose written values changed are marked
 * dirty, with the digits they need (out->digits).  out's values are the
 * values amcik_amc_write(out, sk, fp, o->precision) writes (a motion built
 * in memory, written in full, is rounded in full).  Any number of
 * effectors. */
int amcik_solve_run(const amcik_skeleton *sk, const amcik_plan *plan, const amcik_motion *src,
                    amcik_motion *out, const amcik_solve_options *o, amcik_solve_report *rep,
                    amcik_error *err);

/* ---- The temporal scheme in pieces ---------------------------------------
 * amcik_solve_run() holds every frame at once.  A caller that holds a clip
 * a few blocks at a time (stream.h: read, planned, solved and written in
 * windows) drives the same scheme through an engine, block by block, and
 * gets the same bytes: amcik_solve_run() is these calls over one window of
 * every frame.  What a block needs:
 *   - a window from lo to hi (amcik_solve_block_frames): the block's frames
 *     f0 .. f1 - 1, its lead-in before and its overlap after;
 *   - its sweep (amcik_solve_engine_sweep), on any worker, in any order
 *     with the other blocks' sweeps;
 *   - for b > 0 (when the geometry has an overlap), its join
 *     (amcik_solve_engine_join), after its own sweep and after block b - 1's
 *     join (or sweep, for block 0): joins go in block order.
 * After its join a block's output frames, rows and statuses are final.
 * Different workers may run at the same time on different blocks. */

/* Frames [base, base + n) of the clip with what the solve reads and writes
 * there; frame i of each array is clip frame base + i. */
typedef struct amcik_solve_window {
    long base, n;
    const amcik_motion *src;          /* the source's frames */
    amcik_motion *out;                /* the output's: the source's values as written, dirty
                                         and digits 0, before the sweep */
    const amcik_plan_target *t;       /* n * plan->n_eff targets */
    amcik_solve_row *rows;            /* n * n_eff row slots (zeroed: rows compare with memcmp) */
    unsigned char *row_used;          /* n * n_eff, 0 before the sweep */
    signed char *frame_status;        /* n, -1 before the sweep: unsolved, else amcik_ik_status */
    double *src_pos;                  /* n * n_eff * 3, scratch */
    double *src_rot;                  /* n * n_eff, scratch */
    unsigned char *src_pos_known;     /* n, 0 before the sweep */
    int targets_of_src;               /* t came from src's own frames (amcik_plan_targets on
                                         this window): their src points are src's */
} amcik_solve_window;

/* What the join after a block reads of it (raw IK solutions). */
typedef struct amcik_solve_seam {
    double *head;                     /* head_len * n_channels: its first frames */
    unsigned char *head_ok;           /* head_len, 0 before the sweep */
    double *tail;                     /* (overlap + 1) * n_channels: its last frame and those after */
    unsigned char *tail_ok;           /* overlap + 1, 0 before the sweep */
    unsigned char *tail_on;           /* (overlap + 1) * n_var: the variables each moved */
} amcik_solve_seam;

typedef struct amcik_solve_geometry {
    long n_frames;                    /* of the clip */
    long block, lead_in, overlap, head_len, n_blocks;
    int n_channels, n_var;
} amcik_solve_geometry;

typedef struct amcik_solve_engine amcik_solve_engine;

/* An engine for plan (whose effectors, chains, options and weights it
 * reads; not its targets) over a clip of n_frames frames in unit angle_rad,
 * with workers IK problems, one per thread that calls it.  o's threads is
 * not used; its frames, precision, block and progress are. */
int amcik_solve_engine_new(amcik_solve_engine **e, const amcik_skeleton *sk, const amcik_plan *plan,
                           long n_frames, int angle_rad, const amcik_solve_options *o, int workers,
                           amcik_error *err);
void amcik_solve_engine_free(amcik_solve_engine *e);   /* accepts NULL */
void amcik_solve_engine_geometry(const amcik_solve_engine *e, amcik_solve_geometry *g);

/* Block b's frames: the window it needs [*lo, *hi) and its own [*f0, *f1). */
void amcik_solve_block_frames(const amcik_solve_geometry *g, long b, long *lo, long *f0, long *f1,
                              long *hi);

/* Solves block b in w (which holds at least its window) on worker
 * `worker`, keeping in s what its join and the next block's join read (s
 * may be NULL when the geometry has no overlap).  Returns the block's
 * frames with something to solve (progress). */
long amcik_solve_engine_sweep(amcik_solve_engine *e, int worker, long b, amcik_solve_window *w,
                              amcik_solve_seam *s);

/* Joins block b > 0 (solve.h, top) to block b - 1 on worker `worker`: w and
 * s are block b's, prev block b - 1's seam as its own join left it. */
void amcik_solve_engine_join(amcik_solve_engine *e, int worker, long b, amcik_solve_window *w,
                             amcik_solve_seam *s, const amcik_solve_seam *prev);

/* The extra jump and acceleration (amcik_extra_jump, amcik_extra_accel)
 * taken term by term: the jump term of frame f compares the steps f - 1 ->
 * f, the acceleration term of f the steps around it (a0..a2 the source's
 * frames f - 1, f, f + 1, b0..b2 the output's; to_deg the motion's unit to
 * degrees).  Each keeps the first largest term in the order fed; runs
 * measured apart (blocks, in parallel) merge in frame order
 * (amcik_extra_merge) into what one pass over the clip finds. */
typedef struct amcik_extra {
    double jump, accel;
    long jump_frame, accel_frame;     /* AMC frame numbers, 0 when none */
    int jump_bone, jump_dof, accel_bone, accel_dof;
} amcik_extra;
void amcik_extra_init(amcik_extra *x);
void amcik_extra_jump_at(amcik_extra *x, const amcik_skeleton *sk, double to_deg, const double *a0,
                         const double *a1, const double *b0, const double *b1, long frame);
void amcik_extra_accel_at(amcik_extra *x, const amcik_skeleton *sk, double to_deg,
                          const double *a0, const double *a1, const double *a2, const double *b0,
                          const double *b1, const double *b2, long frame);
/* x followed by y: as if y's terms had been fed after x's. */
void amcik_extra_merge(amcik_extra *x, const amcik_extra *y);

/* The largest amount by which a rotation channel's change between
 * consecutive frames of b exceeds its change in a (degrees), with where.
 * Changes are steps modulo 360 degrees (wrapped into (-180, 180]): a
 * channel going from 179 to -179 steps by 2. */
double amcik_extra_jump(const amcik_skeleton *sk, const amcik_motion *a, const amcik_motion *b,
                        long *frame, int *bone, int *dof);

/* The largest amount by which a rotation channel's change of step (its
 * second difference, at frame f: step(f, f+1) - step(f-1, f), steps
 * compared modulo 360) differs between b and a, in degrees, with where
 * (the middle frame).  A zigzag of consecutive frames taking turns between
 * the channels of a redundant chain stays within any jump limit and shows
 * here: a smooth correction of any size keeps it near the source's. */
double amcik_extra_accel(const amcik_skeleton *sk, const amcik_motion *a, const amcik_motion *b,
                         long *frame, int *bone, int *dof);

/* |a - b| without overflow or underflow on the way (scaled, as hypot): finite
 * whenever the distance is, for points as far as 1e308 apart. */
double amcik_distance3(const double a[3], const double b[3]);

#endif
