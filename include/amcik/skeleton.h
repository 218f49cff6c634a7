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
    unsigned char has_offset_channels;  /* a tx, ty, tz or l channel (not the root) */
} amcik_bone;

typedef struct amcik_skeleton {
    char *version;                /* ":version" value, or NULL */
    char *name;                   /* ":name" value, or NULL */
    char *name_space;             /* ":namespace" value (CMU's files have one), or NULL */
    char *documentation;          /* ":documentation" lines, verbatim, or NULL */
    char *units_extra;            /* ":units" lines other than mass/length/angle, or NULL */
    double mass;                  /* ":units mass", 1 when absent */
    double length_unit;           /* ":units length", 1 when absent */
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

/* True when bone is anc or a descendant of anc. */
int amcik_skeleton_is_descendant(const amcik_skeleton *sk, int bone, int anc);

#endif
