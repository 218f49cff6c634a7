/*
 * skeleton.c - the per-bone data derived once from an ASF skeleton.
 *
 * amcik_skeleton_finish() turns what the file says into what FK and IK use
 * every frame, so that per-frame code does no parsing, no name lookups and
 * no trigonometry on constants:
 *   C      = the axis rotation (conventions.md: "XYZ" is Rz * Ry * Rx)
 *   Cinv   = C^T
 *   Cpinv_C= C_parent^-1 * C, the rest offset between local frames
 *   local  = C^-1 * unit(direction) * length, the bone vector in its own frame
 * plus the channel offsets, the child lists and a parents-first order.
 * Invariants after a successful finish: the hierarchy is a tree rooted at
 * bones[0], topo[0] == 0 and every parent precedes its children in topo.
 */
#include "amcik/skeleton.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void amcik_skeleton_init(amcik_skeleton *sk)
{
    memset(sk, 0, sizeof *sk);
    sk->mass = 1.0;
    sk->length_unit = 1.0;
}

void amcik_skeleton_release(amcik_skeleton *sk)
{
    if (!sk)
        return;
    for (int i = 0; i < sk->n_bones; i++)
        free(sk->bones[i].extra);
    free(sk->bones);
    free(sk->topo);
    free(sk->version);
    free(sk->name);
    free(sk->name_space);
    free(sk->documentation);
    free(sk->units_extra);
    amcik_skeleton_init(sk);
}

int amcik_skeleton_find_bone(const amcik_skeleton *sk, const char *name)
{
    for (int i = 0; i < sk->n_bones; i++)
        if (strcmp(sk->bones[i].name, name) == 0)
            return i;
    return -1;
}

const char *amcik_channel_name(int channel)
{
    static const char *const names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
    return channel >= 0 && channel <= AMCIK_CH_L ? names[channel] : "?";
}

double amcik_skeleton_angle_scale(const amcik_skeleton *sk)
{
    return sk->angle_rad ? 1.0 : AMCIK_PI / 180.0;
}

int amcik_skeleton_is_descendant(const amcik_skeleton *sk, int bone, int anc)
{
    for (int b = bone; b >= 0; b = sk->bones[b].parent)
        if (b == anc)
            return 1;
    return 0;
}

/* Children lists in bone order. */
static void link_children(amcik_skeleton *sk)
{
    for (int i = 0; i < sk->n_bones; i++)
        sk->bones[i].first_child = sk->bones[i].next_sibling = -1;
    for (int i = sk->n_bones - 1; i >= 1; i--) {
        int p = sk->bones[i].parent;
        if (p < 0)
            continue;
        sk->bones[i].next_sibling = sk->bones[p].first_child;
        sk->bones[p].first_child = i;
    }
}

/* Depth-first, parents first, children in order.  Returns the number of
 * bones reached from the root. */
static int order_bones(amcik_skeleton *sk)
{
    int n = 0, top = 0;
    int *pending = malloc((size_t)sk->n_bones * sizeof *pending);
    if (!pending)
        return -1;
    pending[top++] = 0;
    while (top > 0 && n < sk->n_bones) {
        int b = pending[--top];
        sk->topo[n++] = b;
        /* Push children in reverse so the first child is visited first. */
        int kids = 0;
        for (int c = sk->bones[b].first_child; c >= 0; c = sk->bones[c].next_sibling)
            kids++;
        if (top + kids > sk->n_bones)
            break;
        int k = top + kids;
        for (int c = sk->bones[b].first_child; c >= 0; c = sk->bones[c].next_sibling)
            pending[--k] = c;
        top += kids;
    }
    free(pending);
    return n;
}

static int derive_bone(amcik_skeleton *sk, int i, const char *path, amcik_error *err)
{
    amcik_bone *b = &sk->bones[i];
    int axes[3];
    if (amcik_rot_order(b->axis_order, axes) != 0)
        return amcik_fail(err, AMCIK_E_DATA, path, 0, 0, "bone '%s' has an invalid axis order '%s'",
                          b->name, b->axis_order);
    double scale = amcik_skeleton_angle_scale(sk);
    double a[3] = {b->axis[0] * scale, b->axis[1] * scale, b->axis[2] * scale};
    amcik_rot_euler(axes, a, b->C);
    amcik_mat3_transpose(b->C, b->Cinv);
    if (b->parent >= 0)
        amcik_mat3_mul(sk->bones[b->parent].Cinv, b->C, b->Cpinv_C);
    else
        memcpy(b->Cpinv_C, b->C, sizeof b->C);
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    b->c_identity = memcmp(b->C, I, sizeof I) == 0;
    b->cpc_identity = memcmp(b->Cpinv_C, I, sizeof I) == 0;
    b->has_offset_channels = 0;
    for (int k = 0; k < b->n_dof; k++)
        if (i > 0 && (b->dof[k] <= AMCIK_CH_TZ || b->dof[k] == AMCIK_CH_L))
            b->has_offset_channels = 1;
    memset(b->unit_dir, 0, sizeof b->unit_dir);
    memset(b->local, 0, sizeof b->local);
    if (i == 0) {
        memcpy(b->rest_end, sk->root_position, sizeof b->rest_end);
        return AMCIK_OK;
    }
    double n = sqrt(b->direction[0] * b->direction[0] + b->direction[1] * b->direction[1] +
                    b->direction[2] * b->direction[2]);
    if (!(n > 0) || !isfinite(n))
        return amcik_fail(err, AMCIK_E_DATA, path, 0, 0, "bone '%s' has a zero or non-finite direction",
                          b->name);
    double v[3];
    for (int k = 0; k < 3; k++) {
        b->unit_dir[k] = b->direction[k] / n;
        v[k] = b->unit_dir[k] * b->length;
        b->rest_end[k] = sk->bones[b->parent].rest_end[k] + v[k];   /* the parent came first */
    }
    amcik_mat3_vec(b->Cinv, v, b->local);
    return AMCIK_OK;
}

int amcik_skeleton_finish(amcik_skeleton *sk, const char *path, amcik_error *err)
{
    if (sk->n_bones < 1 || sk->bones[0].parent != -1)
        return amcik_fail(err, AMCIK_E_DATA, path, 0, 0, "skeleton has no root");
    for (int i = 1; i < sk->n_bones; i++)
        if (sk->bones[i].parent < 0 || sk->bones[i].parent >= sk->n_bones)
            return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                              "bone '%s' is not reachable from the root", sk->bones[i].name);
    link_children(sk);
    free(sk->topo);
    sk->topo = malloc((size_t)sk->n_bones * sizeof *sk->topo);
    if (!sk->topo)
        return amcik_fail(err, AMCIK_E_NOMEM, path, 0, 0, "out of memory");
    int reached = order_bones(sk);
    if (reached < 0)
        return amcik_fail(err, AMCIK_E_NOMEM, path, 0, 0, "out of memory");
    if (reached != sk->n_bones) {
        /* Bones in a cycle point at each other, never back to the root. */
        for (int i = 1; i < sk->n_bones; i++) {
            int seen = 0;
            for (int k = 0; k < reached; k++)
                seen |= sk->topo[k] == i;
            if (!seen)
                return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                                  "bone '%s' is not reachable from the root (a cycle?)",
                                  sk->bones[i].name);
        }
    }
    int off = 0;
    for (int i = 0; i < sk->n_bones; i++) {
        sk->bones[i].chan_offset = off;
        off += sk->bones[i].n_dof;
    }
    sk->n_channels = off;
    for (int k = 0; k < sk->n_bones; k++) {
        int rc = derive_bone(sk, sk->topo[k], path, err);
        if (rc)
            return rc;
    }
    return AMCIK_OK;
}

static char *dup_or_null(const char *s, int *fail)
{
    if (!s)
        return NULL;
    char *d = strdup(s);
    if (!d)
        *fail = 1;
    return d;
}

int amcik_skeleton_copy(amcik_skeleton *dst, const amcik_skeleton *src, amcik_error *err)
{
    int fail = 0;
    amcik_skeleton_init(dst);
    *dst = *src;
    dst->version = dup_or_null(src->version, &fail);
    dst->name = dup_or_null(src->name, &fail);
    dst->name_space = dup_or_null(src->name_space, &fail);
    dst->documentation = dup_or_null(src->documentation, &fail);
    dst->units_extra = dup_or_null(src->units_extra, &fail);
    dst->bones = malloc((size_t)src->n_bones * sizeof *dst->bones);
    dst->topo = malloc((size_t)src->n_bones * sizeof *dst->topo);
    if (!dst->bones || !dst->topo) {
        free(dst->bones);
        free(dst->topo);
        dst->bones = NULL;
        dst->topo = NULL;
        dst->n_bones = 0;
        fail = 1;
    } else {
        memcpy(dst->bones, src->bones, (size_t)src->n_bones * sizeof *dst->bones);
        memcpy(dst->topo, src->topo, (size_t)src->n_bones * sizeof *dst->topo);
        for (int i = 0; i < src->n_bones; i++)
            dst->bones[i].extra = dup_or_null(src->bones[i].extra, &fail);
    }
    if (fail) {
        amcik_skeleton_release(dst);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}
