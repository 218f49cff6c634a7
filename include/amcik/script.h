/*
 * script.h - the YAML constraint script, validated and resolved against a
 * skeleton into plain C structs (script.c is the only file that includes
 * <yaml.h>).  The key names are the interface; man/amcik-script.5 documents
 * them.  Bones are resolved to indices of the skeleton given to the loader.
 *
 * Ownership: everything in an amcik_script belongs to it and is freed by
 * amcik_script_release().
 */
#ifndef AMCIK_SCRIPT_H
#define AMCIK_SCRIPT_H

#include "amcik/amc.h"
#include "amcik/frames.h"
#include "amcik/skeleton.h"
#include "amcik/units.h"

typedef enum amcik_method { AMCIK_METHOD_PINV, AMCIK_METHOD_DLS, AMCIK_METHOD_SDLS } amcik_method;

/* The largest values the solver: keys take (amcik-script(5)): each bounds
 * the work of a run, and past them nothing is gained. */
#define AMCIK_MAX_ITERATIONS_MAX 100000
#define AMCIK_COHERENCE_MAX 120          /* frames each side: a second of CMU's 120 Hz */
#define AMCIK_COHERENCE_PASSES_MAX 10

/* A place in the script, for errors found after reading it. */
typedef struct amcik_pos {
    long line, column;       /* 1-based; 0 when the script does not say (a default) */
} amcik_pos;

typedef struct amcik_solver_opts {
    amcik_method method;     /* default SDLS */
    double tolerance;        /* 1e-4, skeleton length units */
    double orientation_tolerance;   /* 0.01, degrees */
    int max_iterations;      /* 100 */
    double damping;          /* 0.05, lambda of dls */
    int joint_limits;        /* 1 */
    double stay_close;       /* 0.01, pull toward the source pose */
    double velocity_prior;   /* 0.8, in [0, 1): share of the previous frame's correction */
    double max_jump;         /* 4, degrees >= 0: rate limit of the correction; 0 none */
    int coherence;           /* 0: frames each side of the coherence passes; 0 turns them off */
    int coherence_passes;    /* 3 */
    /* stiffness: anatomy (the default: each bone's anatomical default,
     * anatomy.h), none or NUM (every bone 0 or NUM), or {BONE: NUM, ...}
     * (those bones, the others anatomy).  Values in [0, 1).  The arrays
     * belong to the script. */
    int stiffness_anatomy;   /* 1: bones not listed take their anatomical default */
    double stiffness_all;    /* with stiffness_anatomy 0: every bone not listed */
    int n_stiffness;
    int *stiffness_bone;     /* n_stiffness bone indices */
    double *stiffness_value; /* n_stiffness values */
} amcik_solver_opts;

typedef enum amcik_target_kind {
    AMCIK_TARGET_PIN, AMCIK_TARGET_POSITION, AMCIK_TARGET_OFFSET,
    AMCIK_TARGET_KEYS, AMCIK_TARGET_ABOVE
} amcik_target_kind;

typedef struct amcik_key {
    long frame;              /* AMC frame number */
    double position[3];
    long line, column;       /* of the key's frame value, for later range errors */
} amcik_key;

/* The thresholds of a contact search (contacts.h), as a `contacts:` mapping
 * gives them: at the top level for every `frames: contacts` (and as the
 * defaults of retarget: contacts:), in a constraint for its own.  Lengths
 * in file units. */
typedef struct amcik_contact_thresholds {
    int floor_auto, height_auto, speed_auto;   /* default 1 each */
    double floor, height, speed;
    int min_frames;          /* default 4 */
} amcik_contact_thresholds;

/* The chain shortcuts (`chain: leg`, ...; amcik-script(5), CHAIN RULES). */
typedef enum amcik_chain_shortcut {
    AMCIK_CHAIN_BONES = 0,   /* a bone or a list of bones, as written */
    AMCIK_CHAIN_LEG, AMCIK_CHAIN_ARM, AMCIK_CHAIN_SPINE
} amcik_chain_shortcut;

typedef struct amcik_constraint {
    char name[AMCIK_NAME_MAX];
    long line, column;       /* of the constraint's mapping, for later errors */
    int effector;            /* bone index: the effector is the end of this bone */
    double effector_offset[3]; /* key 'point': a point fixed to the bone, rest-pose
                                  world coordinates relative to its end; default 0 */
    int n_chain;
    int *chain;              /* bone indices whose channels may move, root side first */
    amcik_chain_shortcut shortcut;   /* how the chain was named; the bones are resolved */
    amcik_frameset frames;   /* the constraint's own, else the script's default */
    int frames_contacts;     /* frames: contacts: the frames where the effector point is
                                in contact; frames stays empty until
                                amcik_script_resolve_contacts() (contacts.h) fills it */
    amcik_contact_thresholds contacts;   /* the search's thresholds: the top-level
                                            contacts: with the constraint's own on top */
    amcik_target_kind kind;
    int pin_mean;            /* pin: 0 first, 1 mean */
    double position[3];      /* position */
    double offset[3];        /* offset */
    int n_keys;
    amcik_key *keys;         /* keys, sorted by frame */
    int smooth;              /* keys: interpolation smooth (1) or linear (0) */
    double above;            /* above: the floor height */
    int orientation_source;  /* orientation: source */
    int blend;               /* frames of easing at range boundaries, default 0 */
    double weight;           /* default 1 */
} amcik_constraint;

/* How a retarget matches the source's bones to the target's (retarget:
 * map: NAME, amcik-script(5)): by their names, or by body part and side
 * (anatomy.h), for skeletons of other naming conventions and topologies. */
typedef enum amcik_map_mode { AMCIK_MAP_NAMES = 0, AMCIK_MAP_AUTO } amcik_map_mode;

typedef struct amcik_retarget {
    int present;             /* the script has a retarget: section */
    amcik_map_mode map_mode; /* default AMCIK_MAP_NAMES; explicit map entries come first */
    amcik_pos map_mode_at;   /* where the map's name is; 0 when absent */
    char path[4096];         /* the script's, for errors at the places below */
    amcik_pos at;            /* the retarget: key */
    amcik_pos root_scale_at, follow_at, feet_at;   /* their values; 0 when absent */
    amcik_pos *map_at;       /* n_map: each map entry's target name */
    char to[4096];           /* target ASF, resolved relative to the script's folder; "" if unset */
    int n_map;
    char (*map_from)[AMCIK_NAME_MAX], (*map_to)[AMCIK_NAME_MAX];
    int root_scale_auto;     /* default 1 */
    double root_scale;
    int n_follow;
    int *follow;             /* source bone indices; default the feet and hands (anatomy.h:
                                lfoot rfoot lhand rhand on CMU skeletons), those present */
    int n_feet;
    int *feet;               /* source bone indices; default amcik_anatomy_feet() (ltoes rtoes) */
    int floor_auto, height_auto, speed_auto;   /* default 1 each */
    double floor, height, speed;   /* file units; default: the top-level contacts: */
    int min_frames;          /* default 4 */
} amcik_retarget;

typedef struct amcik_script {
    char path[4096];
    int version;             /* 1 */
    amcik_unit units;        /* units: the unit of lengths written without one (default
                                file); every length below is converted to file units */
    amcik_solver_opts solver;
    amcik_frameset frames;   /* default frames: all */
    int frames_contacts;     /* the default frames are `contacts` */
    amcik_contact_thresholds contacts;   /* top-level contacts: (defaults: all auto, 4) */
    int contacts_resolved;   /* amcik_script_resolve_contacts() has filled the frames of
                                every frames: contacts constraint */
    int root_translate[3];   /* x, y, z may move */
    int root_rotate;
    int n_constraints;
    amcik_constraint *constraints;
    amcik_retarget retarget;
} amcik_script;

/* The defaults of every key, as documented. */
void amcik_solver_opts_default(amcik_solver_opts *o);

void amcik_script_init(amcik_script *s);
void amcik_script_release(amcik_script *s);

/* Parses and validates a script against sk; errors carry the script's
 * FILE:LINE:COL.  Lengths are converted to sk's file units (units.h) as
 * they are read; a unit other than `file` is refused for a skeleton whose
 * length unit is unknown (a BVH file).  Chain shortcuts are resolved from
 * sk's bone names (anatomy.h).  s is initialised by the call and, on
 * failure, released.  text holds len bytes and need not be NUL-terminated; any bytes are safe
 * (a NUL or invalid UTF-8 is an error).  Work is linear in the script's
 * size (duplicate keys are found through a hash), and the solver: keys are
 * bounded (AMCIK_*_MAX above), so a script cannot make a run endless. */
int amcik_script_parse(amcik_script *s, const char *text, size_t len, const char *path,
                       const amcik_skeleton *sk, amcik_error *err);
int amcik_script_load(amcik_script *s, const char *path, const amcik_skeleton *sk,
                      amcik_error *err);

/* Checks what needs the motion: frame ranges and keys inside its frames. */
int amcik_script_check_motion(const amcik_script *s, const amcik_motion *m, amcik_error *err);

#endif
