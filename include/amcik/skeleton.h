/*
 * skeleton.h - an Acclaim skeleton and the per-bone data derived from it.
 *
 * amcik_skeleton holds what an ASF file says (filled by asf.c) plus what
 * forward and inverse kinematics need, computed once by
 * amcik_skeleton_finish(): the local frame C and its inverse, the bone vector,
 * the channel map, parents, children and a parents-first order.  The
 * conventions are those of ../shared/mocap/conventions.md.
 *
 * bones[0] is always the root: its dof are the :root order, its axis the
 * :root orientation with the :root axis token, and root_position the :root
 * position.  The other bones follow in ASF order.  A frame of a motion is a
 * vector of n_channels values, bone b's channels at bones[b].chan_offset in
 * its dof order; values are in the file's angle unit.
 *
 * Start offsets (the one extension beyond ASF): a bone's start is its
 * parent's end plus G_parent * offset, offset a rest-pose world vector that
 * is zero for every ASF bone.  A BVH joint whose children sit at different
 * places needs it (an ASF bone's children all start at its end; bvh.h).
 * A bone with start_translation set reads its tx ty tz channels as BVH
 * position channels: they move its start, in the parent's rest-pose frame,
 * start = end_parent + G_parent * (offset + t), instead of moving its end
 * in its own frame as ASF translation channels do.  ASF cannot say either;
 * amcik_skeleton_acclaim() spells them with extra bones.
 *
 * Ownership: every string in an amcik_skeleton belongs to it and is freed by
 * amcik_skeleton_release().  Bones are referred to by index, never by a
 * pointer kept across a reload.
 */
#ifndef AMCIK_SKELETON_H
#define AMCIK_SKELETON_H

#include "amcik/error.h"

#define AMCIK_NAME_MAX 64   /* longest bone name, with its NUL */
#define AMCIK_MAX_DOF 7     /* tx ty tz rx ry rz l, each at most once */

typedef enum amcik_channel {
    AMCIK_CH_TX, AMCIK_CH_TY, AMCIK_CH_TZ,
    AMCIK_CH_RX, AMCIK_CH_RY, AMCIK_CH_RZ,
    AMCIK_CH_L
} amcik_channel;

typedef struct amcik_bone {
    /* As written in the ASF (angles in the file's unit). */
    char name[AMCIK_NAME_MAX];
    int id;                       /* ASF id; 0 for the root */
    double direction[3];          /* rest-pose world direction, not unit */
    double length;                /* file length units */
    double axis[3];               /* root: the :root orientation */
    char axis_order[4];           /* e.g. "XYZ": elementary rotations, first applied first */
    int n_dof;
    unsigned char dof[AMCIK_MAX_DOF];      /* amcik_channel values, in AMC order */
    double limits[AMCIK_MAX_DOF][2];       /* (min, max) per dof; -HUGE_VAL..HUGE_VAL when absent */
    int has_limits;
    char *extra;                  /* other keyword lines of the bone, verbatim, or NULL */
    double offset[3];             /* start offset from the parent's end, rest-pose world; 0 for ASF */
    unsigned char start_translation; /* tx ty tz move the start (BVH position channels) */

    /* Derived by amcik_skeleton_finish(). */
    int parent;                   /* -1 for the root */
    int first_child, next_sibling;/* -1 when none; children in bone order */
    int chan_offset;              /* first channel of the bone in a frame vector */
    double C[9], Cinv[9];         /* local frame from axis, row-major */
    double Cpinv_C[9];            /* C_parent^-1 * C (root: C) */
    double unit_dir[3];           /* unit(direction); zero for the root */
    double local[3];              /* C^-1 * unit(direction) * length */
    double rest_end[3];           /* the bone's end with every channel 0: the root position
                                     plus the bone vectors of the path, root side first */
    unsigned char c_identity;     /* C == I exactly: G_b = F_b */
    unsigned char cpc_identity;   /* C_parent^-1 * C == I exactly: F_b = F_p * M_b */
    unsigned char has_offset_channels;  /* a tx, ty, tz or l channel moving the end (not the root) */
    unsigned char has_start;      /* offset != 0 or start_translation: start is not the parent's end */
    double offset_local[3];       /* C_parent^-1 * offset */
} amcik_bone;

typedef struct amcik_skeleton {
    char *version;                /* ":version" value, or NULL */
    char *name;                   /* ":name" value, or NULL */
    char *name_space;             /* ":namespace" value (CMU's files have one), or NULL */
    char *documentation;          /* ":documentation" lines, verbatim, or NULL */
    char *units_extra;            /* ":units" lines other than mass/length/angle, or NULL */
    double mass;                  /* ":units mass", 1 when absent */
    double length_unit;           /* ":units length", 1 when absent */
    unsigned char length_unit_unknown;  /* the file cannot say its length unit (BVH):
                                     length_unit is only the default, and a conversion to
                                     metres or inches (units.h) would be a guess */
    int angle_rad;                /* ":units angle rad" */
    double root_position[3];      /* ":root position" */

    int n_bones;
    amcik_bone *bones;            /* n_bones; bones[0] is the root */
    int n_channels;               /* sum of n_dof */
    int *topo;                    /* n_bones indices, every parent before its children */
} amcik_skeleton;

void amcik_skeleton_init(amcik_skeleton *sk);
void amcik_skeleton_release(amcik_skeleton *sk);   /* accepts NULL; idempotent */

/* Computes the derived fields from the written ones and the parent links
 * (bones[i].parent must be set, the root's -1).  Fails with AMCIK_E_DATA on
 * a cycle, a bone that the root does not reach, or a zero or non-finite
 * direction; path names the file in the error. */
int amcik_skeleton_finish(amcik_skeleton *sk, const char *path, amcik_error *err);

/* Index of the bone called name, or -1. */
int amcik_skeleton_find_bone(const amcik_skeleton *sk, const char *name);

/* Deep copy; dst is initialised by the call. */
int amcik_skeleton_copy(amcik_skeleton *dst, const amcik_skeleton *src, amcik_error *err);

/* "tx", "ry", "l", ... */
const char *amcik_channel_name(int channel);

/* Multiplier turning a value of the file's angle unit into radians. */
double amcik_skeleton_angle_scale(const amcik_skeleton *sk);

/* The skeleton spelled with what ASF can say, for writing it as ASF: every
 * bone with a start offset gets a parent bone without dof (the way CMU's
 * lhipjoint is one) whose vector is the offset, a start_translation bone
 * gets one with dof tx ty tz instead, and the root is named "root".  Added
 * bones are named NAME_offset (NAME_offset2, ... when taken).  chan_map
 * (dst->n_channels ints, malloc'd, the caller frees) gives for every channel
 * of dst the channel of src it copies, so a motion converts by copying; FK
 * of dst equals FK of src at every bone of src, by name.  src must be
 * finished; dst is finished by the call. */
int amcik_skeleton_acclaim(amcik_skeleton *dst, int **chan_map, const amcik_skeleton *src,
                           amcik_error *err);

/* Whether a and b are the same skeleton for a motion: the same bones in
 * the same order (names, parents, dof lists, start translations), lengths,
 * directions, axis frames, start offsets and root position within tol
 * (relative), the same angle unit.  Limits and other keywords do not
 * count.  Returns 1 when they are; 0 with the first difference in why
 * ("bone 'lfemur' has length 7.03469 in the first and 6.58 in the second"). */
int amcik_skeleton_same(const amcik_skeleton *a, const amcik_skeleton *b, double tol, char *why,
                        size_t size);

/* True when bone is anc or a descendant of anc. */
int amcik_skeleton_is_descendant(const amcik_skeleton *sk, int bone, int anc);

#endif
