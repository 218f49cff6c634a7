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
#include <stdio.h>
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

static int differs(double x, double y, double tol)
{
    return fabs(x - y) > tol * fmax(1.0, fmax(fabs(x), fabs(y)));
}

int amcik_skeleton_same(const amcik_skeleton *a, const amcik_skeleton *b, double tol, char *why,
                        size_t size)
{
    if (a->n_bones != b->n_bones) {
        snprintf(why, size, "the first has %d bones and the second %d", a->n_bones, b->n_bones);
        return 0;
    }
    if (a->angle_rad != b->angle_rad) {
        snprintf(why, size, "the first measures angles in %s and the second in %s",
                 a->angle_rad ? "radians" : "degrees", b->angle_rad ? "radians" : "degrees");
        return 0;
    }
    for (int c = 0; c < 3; c++)
        if (differs(a->root_position[c], b->root_position[c], tol)) {
            snprintf(why, size, "the root position differs (%g in the first, %g in the second)",
                     a->root_position[c], b->root_position[c]);
            return 0;
        }
    for (int i = 0; i < a->n_bones; i++) {
        const amcik_bone *x = &a->bones[i], *y = &b->bones[i];
        if (strcmp(x->name, y->name) != 0) {
            snprintf(why, size, "bone %d is '%s' in the first and '%s' in the second", i, x->name,
                     y->name);
            return 0;
        }
        if (x->parent != y->parent || x->start_translation != y->start_translation ||
            x->n_dof != y->n_dof || memcmp(x->dof, y->dof, (size_t)x->n_dof) != 0) {
            snprintf(why, size, "bone '%s' has another %s", x->name,
                     x->parent != y->parent ? "parent" : "dof list");
            return 0;
        }
        if (differs(x->length, y->length, tol)) {
            snprintf(why, size, "bone '%s' has length %.6g in the first and %.6g in the second",
                     x->name, x->length, y->length);
            return 0;
        }
        for (int c = 0; c < 3; c++)
            if (differs(x->unit_dir[c], y->unit_dir[c], tol) || differs(x->offset[c], y->offset[c], tol)) {
                snprintf(why, size, "bone '%s' has another %s", x->name,
                         differs(x->offset[c], y->offset[c], tol) ? "start offset" : "direction");
                return 0;
            }
        for (int k = 0; k < 9; k++)
            if (differs(x->C[k], y->C[k], tol)) {
                snprintf(why, size, "bone '%s' has another axis frame", x->name);
                return 0;
            }
    }
    return 1;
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
        if (i > 0 && ((b->dof[k] <= AMCIK_CH_TZ && !b->start_translation) || b->dof[k] == AMCIK_CH_L))
            b->has_offset_channels = 1;
    memset(b->unit_dir, 0, sizeof b->unit_dir);
    memset(b->local, 0, sizeof b->local);
    memset(b->offset_local, 0, sizeof b->offset_local);
    int has_offset = b->offset[0] != 0 || b->offset[1] != 0 || b->offset[2] != 0;
    if (!isfinite(b->offset[0]) || !isfinite(b->offset[1]) || !isfinite(b->offset[2]))
        return amcik_fail(err, AMCIK_E_DATA, path, 0, 0, "bone '%s' has a non-finite start offset",
                          b->name);
    if (i == 0) {
        b->has_start = 0;
        if (has_offset || b->start_translation)
            return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                              "the root '%s' cannot have a start offset", b->name);
        memcpy(b->rest_end, sk->root_position, sizeof b->rest_end);
        return AMCIK_OK;
    }
    b->has_start = has_offset || b->start_translation;
    amcik_mat3_vec(sk->bones[b->parent].Cinv, b->offset, b->offset_local);
    double n = sqrt(b->direction[0] * b->direction[0] + b->direction[1] * b->direction[1] +
                    b->direction[2] * b->direction[2]);
    if (!(n > 0) || !isfinite(n))
        return amcik_fail(err, AMCIK_E_DATA, path, 0, 0, "bone '%s' has a zero or non-finite direction",
                          b->name);
    double v[3];
    for (int k = 0; k < 3; k++) {
        b->unit_dir[k] = b->direction[k] / n;
        v[k] = b->unit_dir[k] * b->length;
        /* The parent came first (topo order); a start offset is in rest
         * world coordinates, and start translations are 0 at rest. */
        b->rest_end[k] = sk->bones[b->parent].rest_end[k] + b->offset[k] + v[k];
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

/* A name not yet used in dst: base + "_offset", then "_offset2", ... */
static int unique_name(const amcik_skeleton *sk, int n, const char *base, char out[AMCIK_NAME_MAX])
{
    for (int k = 1; k < 1000; k++) {
        char suffix[16];
        snprintf(suffix, sizeof suffix, k == 1 ? "_offset" : "_offset%d", k);
        size_t bl = strlen(base), sl = strlen(suffix);
        if (bl + sl >= AMCIK_NAME_MAX)
            bl = AMCIK_NAME_MAX - 1 - sl;
        memcpy(out, base, bl);
        memcpy(out + bl, suffix, sl + 1);
        int taken = 0;
        for (int i = 0; i < n && !taken; i++)
            taken = strcmp(sk->bones[i].name, out) == 0;
        if (!taken)
            return 0;
    }
    return -1;
}

int amcik_skeleton_acclaim(amcik_skeleton *dst, int **chan_map, const amcik_skeleton *src,
                           amcik_error *err)
{
    *chan_map = NULL;
    int rc = amcik_skeleton_copy(dst, src, err);
    if (rc)
        return rc;
    int extra = 0;
    for (int i = 1; i < src->n_bones; i++)
        extra += src->bones[i].has_start;
    for (int i = 1; i < src->n_bones; i++)
        if (strcmp(src->bones[i].name, "root") == 0 && strcmp(src->bones[0].name, "root") != 0) {
            amcik_skeleton_release(dst);
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                              "bone 'root' is not the root, which ASF cannot say");
        }
    int n = src->n_bones + extra;
    amcik_bone *bones = calloc((size_t)n, sizeof *bones);
    int *map = malloc((size_t)src->n_bones * sizeof *map);          /* src bone -> dst bone */
    int *cmap = malloc((size_t)(src->n_channels > 0 ? src->n_channels : 1) * sizeof *cmap);
    if (!bones || !map || !cmap) {
        free(bones);
        free(map);
        free(cmap);
        amcik_skeleton_release(dst);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    /* dst's bones own src's extra strings copied by amcik_skeleton_copy. */
    int d = 0, nc = 0;
    for (int i = 0; i < src->n_bones; i++) {
        const amcik_bone *s = &src->bones[i];
        int parent = s->parent >= 0 ? map[s->parent] : -1;
        if (i > 0 && s->has_start) {
            amcik_bone *x = &bones[d];
            for (int k = 0; k < AMCIK_MAX_DOF; k++) {
                x->limits[k][0] = -HUGE_VAL;
                x->limits[k][1] = HUGE_VAL;
            }
            if (unique_name(src, src->n_bones, s->name, x->name) != 0) {
                rc = amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0, "no free name for the offset of '%s'",
                                s->name);
                break;
            }
            for (int j = 0; j < d && !rc; j++)
                if (strcmp(bones[j].name, x->name) == 0)
                    rc = amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                    "no free name for the offset of '%s'", s->name);
            if (rc)
                break;
            double len = sqrt(s->offset[0] * s->offset[0] + s->offset[1] * s->offset[1] +
                              s->offset[2] * s->offset[2]);
            memcpy(x->axis_order, "XYZ", 4);
            if (len > 0) {
                memcpy(x->direction, s->offset, sizeof x->direction);
            } else {
                x->direction[1] = 1;   /* any direction: the length is zero */
            }
            x->length = len;
            x->parent = parent;
            if (s->start_translation)
                for (int k = 0; k < s->n_dof; k++)
                    if (s->dof[k] <= AMCIK_CH_TZ) {
                        x->dof[x->n_dof] = s->dof[k];
                        x->limits[x->n_dof][0] = s->limits[k][0];
                        x->limits[x->n_dof][1] = s->limits[k][1];
                        x->has_limits = s->has_limits;
                        x->n_dof++;
                        cmap[nc++] = s->chan_offset + k;
                    }
            parent = d++;
        }
        amcik_bone *b = &bones[d];
        *b = dst->bones[i];
        b->parent = parent;
        memset(b->offset, 0, sizeof b->offset);
        b->start_translation = 0;
        b->n_dof = 0;
        for (int k = 0; k < s->n_dof; k++) {
            if (i > 0 && s->start_translation && s->dof[k] <= AMCIK_CH_TZ)
                continue;
            b->dof[b->n_dof] = s->dof[k];
            b->limits[b->n_dof][0] = s->limits[k][0];
            b->limits[b->n_dof][1] = s->limits[k][1];
            b->n_dof++;
            cmap[nc++] = s->chan_offset + k;
        }
        for (int k = b->n_dof; k < AMCIK_MAX_DOF; k++) {
            b->limits[k][0] = -HUGE_VAL;
            b->limits[k][1] = HUGE_VAL;
        }
        map[i] = d++;
    }
    if (rc) {
        for (int i = 0; i < src->n_bones; i++)
            free(dst->bones[i].extra);   /* not yet moved into bones */
        free(bones);
        free(map);
        free(cmap);
        free(dst->bones);
        dst->bones = NULL;
        dst->n_bones = 0;
        amcik_skeleton_release(dst);
        return rc;
    }
    free(dst->bones);
    dst->bones = bones;
    dst->n_bones = n;
    for (int i = 0; i < n; i++)
        bones[i].id = i;
    memcpy(bones[0].name, "root", 5);
    free(map);
    rc = amcik_skeleton_finish(dst, NULL, err);
    if (rc) {
        free(cmap);
        amcik_skeleton_release(dst);
        return rc;
    }
    *chan_map = cmap;
    return AMCIK_OK;
}
