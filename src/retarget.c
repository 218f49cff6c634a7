/*
 * retarget.c - retargeting a clip onto another skeleton (retarget.h): the
 * classic recipe of Choi & Ko ("Online motion retargetting", J. Visual. and
 * Comput. Animation 11(5), 2000) - copy the joint angles, scale the root's
 * path, enforce end-effector targets with IK frame by frame - with targets
 * normalised by limb length so that they can be reached, keeping what the
 * motion means as Gleicher's retargetting does ("Retargetting motion to new
 * characters", SIGGRAPH 98), and the contacts, pins, root adjustment and
 * offset blending of footskate cleanup (Kovar, Schreiner & Gleicher,
 * "Footskate cleanup for motion capture editing", SCA 2002).  This file builds the data - the naive copy, the
 * plans of targets, the measurements - and runs the two passes through
 * amcik_solve_run(); solve.c and ik.c do the solving.
 *
 * Decisions, step by step:
 *  - Matching: every source bone goes to the target bone retarget: map
 *    names for it, the root to the root, the others by the map's name.  By
 *    names (the default) the target bone of its own name, and the two trees
 *    must then be the same: same parents, no bone left over on either side.
 *    By body part (map: auto, for rigs of other conventions: CMU against
 *    Mixamo, LAFAN1, ...) amcik_anatomy_match() pairs the bones chain by
 *    chain, so the trees may differ and a bone may have no counterpart;
 *    only an order turned round (a counterpart above its ancestor's) is
 *    refused, and the bones the retarget acts through (follow, feet, the
 *    script's constraints) must have counterparts.  The bones with
 *    channels that only one side has are warned about.  Errors name the
 *    bones and the target file.
 *  - Root scale s: the number given, or (auto) hip_dst / hip_src with
 *    amcik_hip_height(): the rest-pose (all channels 0) height of the root
 *    above the lowest end of the feet bones.  Every source point p lands at
 *    s * p + offset, offset = position_dst - s * position_src (the :root
 *    position presets), exactly where the target's root goes when its
 *    translation channels are the source's times s.  The floor scales alike.
 *  - Naive copy (transfer.h): per target bone, per channel, the source
 *    bone's channel of the same kind (rx, ry, ...) whatever its place in
 *    the dof list, angles converted when the units differ, 0 for a kind the
 *    source lacks; the root's tx ty tz times s - where the two bones share
 *    their axis frame, as the CMU subjects do.  Where they do not, and on
 *    every bone when rotations are asked for (a BVH rig, map: auto: other
 *    conventions, rotation orders, rest poses), each target bone gets its
 *    source bone's world rotation, aligned by the shortest rotation between
 *    their rest directions, written into its own channels.
 *  - Follow effectors (default the feet and hands by their names,
 *    amcik_anatomy_follow(): lfoot rfoot lhand rhand on CMU's): relative
 *    to the limb they end.  The limb hangs from the nearest bone with more than
 *    one child (thorax for an arm, the root for a leg: limb_root()) and
 *    starts at its first bone with channels there (lclavicle, lfemur); the
 *    source's vector from that bone's start to the follow point, times the
 *    ratio of the limbs' lengths (target over source: follow_scale), is
 *    laid from that bone's start in the naive copy (follow_targets()).  A
 *    shorter arm then reaches toward the same direction at the same share
 *    of its length as the source's, which s * p + offset (hip-height
 *    scaling) did not: onto subject-md, whose forearms are a third shorter,
 *    60% of the acrobatics frames were out of reach that way, none this
 *    way.  Measured on the CMU pairs, relative to the limb beats relative
 *    to the chain's root (the pelvis): a spine of other proportions then
 *    moves the hands' targets, and two hands on one spine pulled it 44
 *    degrees over (shoot onto subject-131).  A follow bone without a moving
 *    limb above it is scaled as the root is.
 *  - Contacts: found on the source's feet points (contacts.h; default the
 *    toes by their names, amcik_anatomy_feet()), thresholds from the
 *    script or auto with body = the source's hip height.  Each
 *    becomes a pin, held for the whole contact and eased in before and out
 *    after over `blend` frames with a smoothstep weight w: across (x, z) at
 *    the mean of the contact's scaled points, up (y) on the scaled source's
 *    point (pin_point(); never below the floor).  Skate is horizontal, and
 *    a planted toe rises as its heel comes off: held at one height, the
 *    ankle had to pay for the whole roll in the last frames of the contact
 *    (5 to 8 degrees a frame beyond the source on the walk and run pairs).
 *    The ease blends the offset, not the position (pin_target): the target
 *    is the foot's own path plus w times the offset the pin makes at the
 *    contact's nearer end, so a foot swinging in is not drawn to its
 *    landing spot early.  Between two contacts of one foot closer than two
 *    blends the offset is handed from the one to the other across the gap
 *    (their weights sum to 1): released and taken up again over a gap of a
 *    few frames, it made the leg jump (6 degrees on subject-131's clips).
 *    Nothing is eased at the clip's ends.
 *  - A follow effector on the same limb as a foot point (one bone the
 *    ancestor of the other, lfoot over ltoes) gives way while that foot is
 *    pinned or easing: two targets on one rigid foot of other proportions
 *    cannot both be met, and the planted point is what matters.
 *  - Floors: one `above` effector per foot point at its scaled floor (solve.c
 *    acts on it only where the solved pose dips below), and a sinking foot
 *    is lifted whole (pass2_plan).
 *  - Chains: an effector may move every bone on its path from the root's
 *    child down to it, what a script's "chain: root" means: lhipjoint ..
 *    lfoot for a foot, lowerback .. lhand for a hand on the CMU skeleton,
 *    with no names hard-coded.  Measured on the CMU pairs, letting the spine
 *    help the hands beats stopping at the clavicle: another subject's
 *    shorter forearm then reaches the scaled source's hand by small changes
 *    spread over many joints instead of straightening the elbow and pinning
 *    the clavicle at its limit (subject-a's jump onto subject-md: 44% of the
 *    frames within 1e-3 with clavicle chains, all with spine chains).  The
 *    root's channels move only as the script's root: section says.
 *  - Two passes (amcik_retarget_solve): pass 1 solves the follow targets
 *    (and the script's constraints) on every frame from the naive copy;
 *    pass 2 starts from pass 1's result and solves only the frames that
 *    have a pin, a lift or a root shift, with the pins eased from where
 *    pass 1 put the feet.  At the edge of an ease the pin's target is then
 *    exactly where the foot already is, so handing a foot from its follow
 *    target to its pin cannot make the output jump - which one pass, easing
 *    from the scaled source, did (up to 22 degrees a frame on the running
 *    clip).  Follow effectors whose chains nothing in pass 2 moves keep
 *    pass 1's solution (no second solve of hands out of reach).
 *  - The script's own constraints apply on top, on the target through the
 *    map, their targets computed on the naive copy (plan.c), in both passes.
 *  - Measurements: skate = horizontal drift of the planted point summed
 *    over every contact (contacts.h), on the naive copy and on the result,
 *    both by FK on the target; penetration = the worst floor - y of the
 *    points over all frames; reach = rows of the solve within
 *    AMCIK_RETARGET_REACH_TOL.  They are computed from the motions in
 *    memory, before the AMC writer rounds values to its precision.
 * Nothing here allocates per frame inside a loop; the solve's hot loops
 * are solve.c's, sized once.
 */
#include "amcik/retarget.h"
#include "amcik/anatomy.h"
#include "amcik/bigmem.h"
#include "amcik/fk.h"
#include "amcik/rot.h"
#include "amcik/stats.h"
#include "amcik/transfer.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void amcik_retarget_options_default(amcik_retarget_options *o)
{
    memset(o, 0, sizeof *o);
    o->blend = -1;
}

void amcik_retarget_init(amcik_retargeting *rt)
{
    memset(rt, 0, sizeof *rt);
    amcik_motion_init(&rt->naive);
    amcik_contacts_init(&rt->contacts);
    amcik_plan_init(&rt->plan);
    amcik_plan_init(&rt->plan1);
    amcik_contact_params_default(&rt->contact_params);
}

void amcik_retarget_release(amcik_retargeting *rt)
{
    if (!rt)
        return;
    free(rt->bone_map);
    free(rt->follow);
    free(rt->follow_scale);
    free(rt->feet_src);
    free(rt->feet_dst);
    free(rt->floor);
    free(rt->pins);
    free(rt->pin_w);
    free(rt->pin_of);
    free(rt->pin_w2);
    free(rt->pin_of2);
    free(rt->feet_path);
    free(rt->root_shift);
    free(rt->lift);
    free(rt->pass2);
    free(rt->carry);
    amcik_motion_release(&rt->naive);
    amcik_contacts_release(&rt->contacts);
    amcik_plan_release(&rt->plan);
    amcik_plan_release(&rt->plan1);
    amcik_retarget_init(rt);
}

/* Rest pose: every channel 0 makes every G the identity, so a bone's end is
 * the root position plus the bone vectors on its path (bone.rest_end). */
double amcik_hip_height(const amcik_skeleton *sk, const int *feet, int n_feet)
{
    double low = HUGE_VAL;
    int n = n_feet > 0 ? n_feet : sk->n_bones;
    for (int i = 0; i < n; i++) {
        double y = sk->bones[n_feet > 0 ? feet[i] : i].rest_end[1];
        if (y < low)
            low = y;
    }
    return sk->root_position[1] - low;
}

/* The bone after b in a depth-first walk of the subtree of top, or -1:
 * with the child and sibling links no stack is needed, and a whole walk
 * costs one visit per bone. */
static int subtree_next(const amcik_skeleton *sk, int b, int top)
{
    if (sk->bones[b].first_child >= 0)
        return sk->bones[b].first_child;
    while (b != top && sk->bones[b].next_sibling < 0)
        b = sk->bones[b].parent;
    return b == top ? -1 : sk->bones[b].next_sibling;
}

void amcik_skeleton_legs(const amcik_skeleton *sk, unsigned char *mark)
{
    double root_y = sk->root_position[1];
    for (int c = sk->bones[0].first_child; c >= 0; c = sk->bones[c].next_sibling) {
        double low = HUGE_VAL;
        for (int b = c; b >= 0; b = subtree_next(sk, b, c))
            low = fmin(low, sk->bones[b].rest_end[1]);
        if (!(low < root_y))
            continue;
        for (int b = c; b >= 0; b = subtree_next(sk, b, c))
            if (sk->bones[b].n_dof)
                mark[b] = 1;
    }
}

int amcik_skeleton_scale(amcik_skeleton *sk, const double *factor, amcik_error *err)
{
    for (int b = 0; b < sk->n_bones; b++)
        if (!(factor[b] > 0) || !isfinite(factor[b]))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "scale factor %g for bone '%s' is not a positive number", factor[b],
                              sk->bones[b].name);
    /* A length past DBL_MAX would be written "inf", which no reader takes;
     * and every rest-pose point must stay finite, which the root's distance
     * plus the sum of the lengths bounds. */
    double span = 0;
    for (int k = 0; k < 3; k++) {
        double v = sk->root_position[k] * factor[0];
        if (!isfinite(v))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "scaling the root position (%g) by %g gives a number past the largest "
                              "double", sk->root_position[k], factor[0]);
        span = fmax(span, fabs(v));
    }
    for (int b = 1; b < sk->n_bones; b++) {
        double v = sk->bones[b].length * factor[b];
        if (!isfinite(v))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "scaling bone '%s' (length %g) by %g gives a length past the largest "
                              "double", sk->bones[b].name, sk->bones[b].length, factor[b]);
        span += v;
    }
    if (!isfinite(span))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "the scaled skeleton would reach past the largest double (1.8e308) in its "
                          "rest pose");
    for (int k = 0; k < 3; k++)
        sk->root_position[k] *= factor[0];
    for (int b = 1; b < sk->n_bones; b++)
        sk->bones[b].length *= factor[b];
    return amcik_skeleton_finish(sk, NULL, err);
}

/* The target name of a source bone; *entry is its map entry, or -1. */
static const char *mapped_name(const amcik_retarget *r, const char *name, int *entry)
{
    *entry = -1;
    for (int i = 0; r && i < r->n_map; i++)
        if (strcmp(r->map_from[i], name) == 0) {
            *entry = i;
            return r->map_to[i];
        }
    return name;
}

static int match(const amcik_skeleton *src, const amcik_skeleton *dst, const amcik_retarget *r,
                 const char *path, int *map, int *entry, amcik_error *err);

int amcik_retarget_match(const amcik_skeleton *src, const amcik_skeleton *dst,
                         const amcik_retarget *r, const char *dst_path, int *map,
                         amcik_error *err)
{
    const char *path = dst_path ? dst_path : "";
    int *entry = malloc((size_t)src->n_bones * sizeof *entry);
    if (!entry)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    int rc = match(src, dst, r, path, map, entry, err);
    free(entry);
    return rc;
}

/* An error about the map entry e of r: at its place in the script. */
#define AT_ENTRY(r, e) (r)->path, (r)->map_at[e].line, (r)->map_at[e].column

/* The target bone of a source bone's map entry, checked as the names rule
 * checks every bone: -1 (err filled) when the target lacks it. */
static int entry_target(const amcik_skeleton *src, const amcik_skeleton *dst,
                        const amcik_retarget *r, const char *path, int b, int e, amcik_error *err)
{
    const char *name = e >= 0 ? r->map_to[e] : src->bones[b].name;
    int d = amcik_skeleton_find_bone(dst, name);
    if (d > 0)
        return d;
    if (e >= 0) {
        amcik_fail(err, AMCIK_E_DATA, AT_ENTRY(r, e),
                   "retarget map sends bone '%s' to '%s', which is not in the target skeleton "
                   "'%s'", src->bones[b].name, name, path);
        return -1;
    }
    const char *near = amcik_nearest_name(name, dst->bones[0].name, (size_t)dst->n_bones,
                                          sizeof dst->bones[0]);
    if (near)
        amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                   "source bone '%s' is not in the target skeleton (did you mean '%s'? map it "
                   "under retarget: map)", name, near);
    else
        amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                   "source bone '%s' is not in the target skeleton (map it under retarget: map, "
                   "or match the bones by body part with map: auto)", name);
    return -1;
}

/* Pre-order numbers of dst's bones and the end of each subtree, by an
 * explicit walk (the tree may be as deep as it has bones): d is below a
 * when in[a] <= in[d] < out[a]. */
static void subtree_spans(const amcik_skeleton *sk, int *in, int *out)
{
    int b = 0, k = 0;
    while (b >= 0) {
        in[b] = k++;
        if (sk->bones[b].first_child >= 0) {
            b = sk->bones[b].first_child;
            continue;
        }
        while (b >= 0 && sk->bones[b].next_sibling < 0) {
            out[b] = k;
            b = sk->bones[b].parent;
        }
        if (b >= 0) {
            out[b] = k;
            b = sk->bones[b].next_sibling;
        }
    }
}

/* map: auto: the entries, then anatomy; the order along the body checked. */
static int match_auto(const amcik_skeleton *src, const amcik_skeleton *dst, const amcik_retarget *r,
                      const char *path, int *map, const int *entry, amcik_error *err)
{
    int rc = amcik_anatomy_match(src, dst, map, err);
    if (rc)
        return rc;
    int n = 0;
    for (int b = 1; b < src->n_bones; b++)
        n += map[b] >= 0;
    if (n == 0)
        return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                          "retarget map auto: no bone of the source matches one of the target by "
                          "body part");
    int *in = malloc((size_t)dst->n_bones * sizeof *in), *out = malloc((size_t)dst->n_bones * sizeof *out);
    int *up = malloc((size_t)src->n_bones * sizeof *up);
    if (!in || !out || !up) {
        free(in), free(out), free(up);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    subtree_spans(dst, in, out);
    /* up[b]: b's nearest matched strict ancestor in the source. */
    for (int i = 0; i < src->n_bones && !rc; i++) {
        int b = src->topo[i], p = src->bones[b].parent;
        up[b] = p < 0 ? -1 : map[p] >= 0 ? p : up[p];
        if (b == 0 || map[b] < 0 || up[b] < 0)
            continue;
        /* Conventions hang some parts elsewhere (CMU's thumb from the wrist,
         * Mixamo's from the hand), which the transfer of world rotations
         * takes in stride; an order turned round is a wrong match. */
        int a = up[b], da = map[a], db = map[b];
        if (!(in[db] < in[da] && in[da] < out[db]))
            continue;
        int e = entry[b] >= 0 ? entry[b] : entry[a];
        if (e >= 0)
            rc = amcik_fail(err, AMCIK_E_DATA, AT_ENTRY(r, e),
                            "retarget map sends '%s' to '%s' and '%s' to '%s', which is above "
                            "it in the target skeleton '%s'", src->bones[a].name,
                            dst->bones[da].name, src->bones[b].name, dst->bones[db].name, path);
        else
            rc = amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                            "retarget map auto: '%s' goes to '%s' and '%s' to '%s', which is "
                            "above it in the target: the skeletons' bodies differ (map the bones "
                            "under retarget: map)", src->bones[a].name,
                            dst->bones[da].name, src->bones[b].name, dst->bones[db].name);
    }
    free(in), free(out), free(up);
    return rc;
}

static int match(const amcik_skeleton *src, const amcik_skeleton *dst, const amcik_retarget *r,
                 const char *path, int *map, int *entry, amcik_error *err)
{
    int by_part = r && r->map_mode == AMCIK_MAP_AUTO;
    map[0] = 0;
    entry[0] = -1;
    for (int b = 1; b < src->n_bones; b++) {
        mapped_name(r, src->bones[b].name, &entry[b]);
        map[b] = -1;
    }
    for (int b = 1; b < src->n_bones; b++) {
        if (by_part && entry[b] < 0)
            continue;
        int d = entry_target(src, dst, r, path, b, entry[b], err);
        if (d < 0)
            return AMCIK_E_DATA;
        for (int a = 1; a < b; a++)
            if (map[a] == d) {
                /* Two names meet only through the map: at the entry that does it. */
                int e = entry[b] >= 0 ? entry[b] : entry[a];
                if (e < 0)   /* a skeleton built with two bones of one name */
                    return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                                      "source bones '%s' and '%s' both go to target bone '%s'",
                                      src->bones[a].name, src->bones[b].name, dst->bones[d].name);
                return amcik_fail(err, AMCIK_E_DATA, AT_ENTRY(r, e),
                                  "source bones '%s' and '%s' both go to target bone '%s'",
                                  src->bones[a].name, src->bones[b].name, dst->bones[d].name);
            }
        map[b] = d;
    }
    if (by_part)
        return match_auto(src, dst, r, path, map, entry, err);
    for (int b = 1; b < src->n_bones; b++) {
        int p = src->bones[b].parent, dp = dst->bones[map[b]].parent;
        if (dp != map[p])
            return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                              "the skeletons differ: bone '%s' hangs from '%s' in the source, "
                              "but target bone '%s' hangs from '%s'", src->bones[b].name,
                              src->bones[p].name, dst->bones[map[b]].name,
                              dp >= 0 ? dst->bones[dp].name : "nothing");
    }
    if (dst->n_bones != src->n_bones) {
        for (int d = 1; d < dst->n_bones; d++) {
            int found = 0;
            for (int b = 1; b < src->n_bones && !found; b++)
                found = map[b] == d;
            if (!found)
                return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                                  "the skeletons differ: target bone '%s' has no source bone",
                                  dst->bones[d].name);
        }
    }
    return AMCIK_OK;
}

/* ---- The naive copy ------------------------------------------------------ */

/* Appends s to buf (of size cap, at *len); put_clean replaces control
 * characters, so a file name cannot end the comment line. */
static void put_str(char *buf, size_t cap, size_t *len, const char *s, int clean)
{
    for (; s && *s && *len + 1 < cap; s++)
        buf[(*len)++] = clean && (unsigned char)*s < 0x20 ? '?' : *s;
    buf[*len] = '\0';
}

static void put_raw(char *buf, size_t cap, size_t *len, const char *s)
{
    put_str(buf, cap, len, s, 0);
}

static void put_clean(char *buf, size_t cap, size_t *len, const char *s)
{
    put_str(buf, cap, len, s, 1);
}

static void put_text(char *buf, size_t cap, size_t *len, const char *fmt, double v)
{
    if (*len + 1 >= cap)
        return;
    int n = snprintf(buf + *len, cap - *len, fmt, v);
    if (n > 0)
        *len += (size_t)n < cap - *len ? (size_t)n : cap - *len - 1;
}

static void make_header(const amcik_retargeting *rt, const amcik_retarget_options *o, double rate,
                        char *buf, size_t cap)
{
    static const char *const label[] = {"\n# source motion: ", "\n# source skeleton: ",
                                        "\n# target skeleton: "};
    const char *name[] = {rt->source_motion, rt->source_skeleton, rt->target_skeleton};
    size_t len = 0;
    buf[0] = '\0';
    put_raw(buf, cap, &len, "# retargeted by ");
    put_clean(buf, cap, &len, o->producer ? o->producer : "amcik");
    for (int i = 0; i < 3 && rt->provenance != AMCIK_PROVENANCE_NONE; i++) {
        put_raw(buf, cap, &len, label[i]);
        put_clean(buf, cap, &len, name[i][0] ? name[i] : "(unnamed)");
    }
    put_text(buf, cap, &len, "\n# root scale: %.9g", rt->root_scale);
    if (rt->root_scale_auto) {
        put_text(buf, cap, &len, " (auto: hip height %.9g", rt->hip_dst);
        put_text(buf, cap, &len, " / %.9g)", rt->hip_src);
    }
    put_raw(buf, cap, &len, rt->dst_sk->angle_rad ? "\n:FULLY-SPECIFIED\n:RADIANS\n"
                                                  : "\n:FULLY-SPECIFIED\n:DEGREES\n");
    /* The source's own rate (a BVH clip's, an AMC's keyword), so the result plays as fast. */
    if (rate > 0)
        put_text(buf, cap, &len, ":SAMPLES-PER-SECOND %.17g\n", rate);
}

static int naive_copy(amcik_retargeting *rt, const amcik_motion *src, const char *header,
                      int rotations, amcik_error *err)
{
    const amcik_skeleton *ss = rt->src_sk, *ds = rt->dst_sk;
    long n = src->n_frames;
    int rc = amcik_motion_create(&rt->naive, ds, n, n > 0 ? src->frame_number[0] : 1,
                                 ds->angle_rad, header, err);
    if (rc)
        return rc;
    for (long f = 0; f < n; f++)
        rt->naive.frame_number[f] = src->frame_number[f];
    /* Dirty marks, as a motion read from text has: the solver resets and
     * sets them per frame (the writer formats every line of a motion built
     * in memory whatever they say). */
    rt->naive.dirty = calloc((size_t)(n > 0 ? n : 1) * (size_t)ds->n_bones, 1);
    if (!rt->naive.dirty)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    amcik_transfer tr;
    if ((rc = amcik_transfer_init(&tr, ss, src->angle_rad, ds, ds->angle_rad, rt->bone_map,
                                  rt->root_scale, rotations, err)))
        return rc;
    for (long f = 0; f < n; f++)
        amcik_transfer_frame(&tr, amcik_motion_frame(src, f),
                             f > 0 ? amcik_motion_frame(&rt->naive, f - 1) : NULL,
                             amcik_motion_frame(&rt->naive, f));
    amcik_transfer_release(&tr);
    return AMCIK_OK;
}

/* ---- The plan -------------------------------------------------------------- */

static int same_limb(const amcik_skeleton *sk, int a, int b)
{
    return amcik_skeleton_is_descendant(sk, a, b) || amcik_skeleton_is_descendant(sk, b, a);
}

/* The chain of effector bone e: every channel on the path from the root's
 * child down to e (see the file header). */
static void chain_for(const amcik_skeleton *sk, int e, unsigned char *mask)
{
    for (int b = e; b > 0; b = sk->bones[b].parent)
        for (int k = 0; k < sk->bones[b].n_dof; k++)
            mask[sk->bones[b].chan_offset + k] = 1;
}

static void scaled(const amcik_retargeting *rt, const double *p, double *out)
{
    for (int k = 0; k < 3; k++)
        out[k] = rt->root_scale * p[k] + rt->offset[k];
}

static double smoothstep(double x)
{
    x = x < 0 ? 0 : (x > 1 ? 1 : x);
    return x * x * (3 - 2 * x);
}

/* Pin weights of every foot: 1 over its contacts, easing over the blend
 * frames before and after (nothing eased at the clip's ends), 0 elsewhere;
 * and the contact each weighted frame belongs to.  Between two contacts of
 * one foot closer than two blends the correction is handed from the one to
 * the other across the gap (the first's weight falling as the second's
 * rises, summing to 1) instead of easing out and back in: a short lift
 * between two stances would otherwise release and take up the whole
 * correction within a frame or two. */
static void pin_weights(amcik_retargeting *rt)
{
    const amcik_contacts *cs = &rt->contacts;
    int nt = rt->n_feet;
    long n = cs->n_frames;
    for (size_t i = 0; i < (size_t)n * (size_t)nt; i++) {
        rt->pin_of[i] = rt->pin_of2[i] = -1;
        rt->pin_w[i] = rt->pin_w2[i] = 0;
    }
    for (int k = 0; k < cs->n; k++) {
        const amcik_contact *c = &cs->c[k];
        int j = c->foot, next = -1;
        long prev_last = -1, next_first = n;
        for (int q = 0; q < cs->n; q++) {
            const amcik_contact *o = &cs->c[q];
            if (o->foot != j || q == k)
                continue;
            if (o->last < c->first && o->last > prev_last)
                prev_last = o->last;
            if (o->first > c->last && o->first < next_first) {
                next_first = o->first;
                next = q;
            }
        }
        long gap_in = c->first - prev_last - 1, gap_out = next_first - c->last - 1;
        int handed_in = prev_last >= 0 && gap_in <= 2 * rt->blend;
        int hand_out = next >= 0 && gap_out <= 2 * rt->blend;
        long b_in = handed_in ? 0 : gap_in < rt->blend ? gap_in : rt->blend;
        long b_out = hand_out ? 0 : gap_out < rt->blend ? gap_out : rt->blend;
        for (long f = c->first - b_in; f <= c->last + b_out; f++) {
            double w = 1.0;
            if (f < c->first)
                w = smoothstep((double)(f - (c->first - b_in) + 1) / (double)(b_in + 1));
            else if (f > c->last)
                w = smoothstep((double)(c->last + b_out - f + 1) / (double)(b_out + 1));
            rt->pin_w[(size_t)f * nt + j] = w;
            rt->pin_of[(size_t)f * nt + j] = k;
        }
        for (long f = c->last + 1; hand_out && f < next_first; f++) {
            double s2 = smoothstep((double)(f - c->last) / (double)(gap_out + 1));
            size_t i = (size_t)f * nt + j;
            rt->pin_of[i] = k;
            rt->pin_w[i] = 1 - s2;
            rt->pin_of2[i] = next;
            rt->pin_w2[i] = s2;
        }
    }
}

/* Where contact k of foot j holds its point in frame g: its pin across
 * (x and z), the scaled source's point up (y).  Held horizontally: skate
 * is horizontal drift, and the point's rise and fall while planted (a
 * heel or a toe rolling) is the source's. */
static void pin_point(const amcik_retargeting *rt, int k, long g, int j, double *p)
{
    const double *pin = rt->pins + 3 * k;
    p[0] = pin[0];
    p[1] = rt->feet_path[3 * ((size_t)g * rt->n_feet + j) + 1];
    p[2] = pin[2];
}

/* The pin target of foot j in frame f.  path is the foot point's own path
 * (n_frames * n_feet * 3), plus offs (the same layout) when not NULL.  Over
 * the contact the target is the pin point; in an ease it is the path plus w
 * times the offset from the path to the pin point at the contact's nearer
 * end (and, in a gap handed between two contacts, plus w2 times the next
 * one's): the offset is blended in, not the position, so a foot swinging in
 * to land is not drawn toward its landing spot early (which the joints
 * would pay for in speed), and the target still meets the pin when the
 * contact starts.  Never below the floor. */
static void pin_target(const amcik_retargeting *rt, long f, int j, const double *path,
                       const double *offs, double *t)
{
    int nt = rt->n_feet;
    size_t i = (size_t)f * nt + j;
    int k = rt->pin_of[i];
    const amcik_contact *c = &rt->contacts.c[k];
    if (f >= c->first && f <= c->last) {
        pin_point(rt, k, f, j, t);
    } else {
        for (int d = 0; d < 3; d++)
            t[d] = path[3 * i + d] + (offs ? offs[3 * i + d] : 0);
        for (int h = 0; h < 2; h++) {
            int kk = h ? rt->pin_of2[i] : k;
            if (kk < 0)
                continue;
            const amcik_contact *ck = &rt->contacts.c[kk];
            long g = f < ck->first ? ck->first : ck->last;
            size_t ig = (size_t)g * nt + j;
            double w = h ? rt->pin_w2[i] : rt->pin_w[i], pg[3];
            pin_point(rt, kk, g, j, pg);
            for (int d = 0; d < 3; d++)
                t[d] += w * (pg[d] - path[3 * ig + d] - (offs ? offs[3 * ig + d] : 0));
        }
    }
    if (t[1] < rt->floor[j])
        t[1] = rt->floor[j];
}

/* The first bone with channels on the path from the root's child to b,
 * where the limb's motion starts, or -1. */
static int limb_base(const amcik_skeleton *sk, int b)
{
    int base = -1;
    for (; b > 0; b = sk->bones[b].parent)
        if (sk->bones[b].n_dof)
            base = b;
    return base;
}

/* Spreads raw (n * 3) over r frames each side into out: a running maximum
 * (by length) and then a Hann window of the same width, so that a shift
 * needed at one frame is kept in full there and reached smoothly. */
static void spread(const double *raw, long n, long r, double *wide, double *out)
{
    for (long f = 0; f < n; f++) {
        double best = 0;
        memset(wide + 3 * f, 0, 3 * sizeof *wide);
        for (long g = f - r; g <= f + r; g++) {
            if (g < 0 || g >= n)
                continue;
            const double *v = raw + 3 * g;
            double m = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if (m > best) {
                best = m;
                memcpy(wide + 3 * f, v, 3 * sizeof *v);
            }
        }
    }
    for (long f = 0; f < n; f++) {
        double sum[3] = {0, 0, 0}, wsum = 0;
        for (long g = f - r; g <= f + r; g++) {
            if (g < 0 || g >= n)
                continue;
            double wt = 1.0 + cos(AMCIK_PI * (double)(g - f) / (double)(r + 1));
            for (int k = 0; k < 3; k++)
                sum[k] += wt * wide[3 * g + k];
            wsum += wt;
        }
        for (int k = 0; k < 3; k++)
            out[3 * f + k] = sum[k] / wsum;
    }
}

/* Pass 2 from pass 1's result m1: its frames, its targets, and m1 turned
 * into its starting motion.
 *  - Lift: where m1 put a foot point below its floor (pass 1 has no floors),
 *    the follow targets of that limb rise by the depth, spread (spread())
 *    so the foot eases up and down: the foot is lifted whole, as footskate
 *    cleanup lifts a foot that sinks, instead of leaving a follow target and
 *    the floor to fight.  The floor effectors then hold what remains.
 *  - Pins ease from where m1 put the feet points (lifted): at the edge of an
 *    ease the target is m1's own point, so handing the foot from its follow
 *    target to the pin does not move it.
 *  - Root adjustment: where a pinned target lies beyond its leg's reach
 *    (AMCIK_RETARGET_REACH_MARGIN of the summed bone lengths from the leg's
 *    first moving bone) from the hip m1 puts there, the root moves toward it
 *    by the excess - Kovar et al.'s root adjustment in its simplest form -
 *    and the body with it: the unpinned paths and the follow targets shift
 *    by the same amount.  The shifts needed (cyclic projection over the
 *    pinned feet of a frame) are spread as the lift is; three rounds catch
 *    what spreading leaves.
 * Pass 2 solves the frames with a pin, a lift or a shift; the others keep
 * m1's pose. */
static int pass2_plan(amcik_retargeting *rt, amcik_motion *m1, amcik_error *err)
{
    const amcik_skeleton *ds = rt->dst_sk;
    int nt = rt->n_feet, ne = rt->plan.n_eff;
    long n = m1->n_frames;
    size_t n1 = (size_t)(n > 0 ? n : 1), nt1 = (size_t)(nt > 0 ? nt : 1);
    double *base = malloc(n1 * nt1 * 3 * sizeof *base), *hips = calloc(n1 * nt1 * 3, sizeof *hips);
    double *offs = calloc(n1 * nt1 * 3, sizeof *offs);
    double *raw = calloc(n1 * 3, sizeof *raw), *wide = malloc(n1 * 3 * sizeof *wide);
    double *add = malloc(n1 * 3 * sizeof *add), *reach = malloc(nt1 * sizeof *reach);
    int *hip = malloc(nt1 * sizeof *hip);
    unsigned char *shares = malloc((size_t)ne * (size_t)ne), *drives = malloc((size_t)ne);
    amcik_pose pose = {0};
    int rc = AMCIK_OK;
    if (!base || !hips || !offs || !raw || !wide || !add || !reach || !hip || !shares || !drives ||
        amcik_pose_init(&pose, ds, err) != AMCIK_OK) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    for (int j = 0; j < nt; j++) {
        int first = limb_base(ds, rt->feet_dst[j]);
        reach[j] = 0;
        hip[j] = first > 0 ? ds->bones[first].parent : -1;
        for (int b = rt->feet_dst[j]; first > 0 && b > 0; b = ds->bones[b].parent) {
            reach[j] += ds->bones[b].length;
            if (b == first)
                break;
        }
        reach[j] *= AMCIK_RETARGET_REACH_MARGIN;
    }
    double ang = amcik_motion_angle_scale(m1);
    for (long f = 0; f < n; f++) {
        amcik_fk(ds, amcik_motion_frame(m1, f), ang, &pose);
        for (int j = 0; j < nt; j++) {
            memcpy(base + 3 * ((size_t)f * nt + j), pose.end + 3 * rt->feet_dst[j], 3 * sizeof(double));
            if (hip[j] >= 0)
                memcpy(hips + 3 * ((size_t)f * nt + j), pose.end + 3 * hip[j], 3 * sizeof(double));
        }
    }
    long r = rt->blend > 0 ? rt->blend : 1;

    /* The lift of every foot. */
    for (int j = 0; j < nt; j++) {
        for (long f = 0; f < n; f++) {
            raw[3 * f] = raw[3 * f + 2] = 0;
            /* Deeper than the solver's tolerance only: the rest is round-off. */
            double depth = rt->floor[j] - base[3 * ((size_t)f * nt + j) + 1];
            raw[3 * f + 1] = depth > rt->plan.opts.tolerance ? AMCIK_RETARGET_LIFT_MARGIN * depth : 0;
        }
        spread(raw, n, r, wide, add);
        for (long f = 0; f < n; f++) {
            rt->lift[(size_t)f * nt + j] = add[3 * f + 1];
            offs[3 * ((size_t)f * nt + j) + 1] = add[3 * f + 1];
        }
    }

    /* The root shift. */
    double *shift = rt->root_shift;
    memset(shift, 0, n1 * 3 * sizeof *shift);
    for (int round = 0; round < 3; round++) {
        int any = 0;
        for (long f = 0; f < n; f++) {
            double *dl = raw + 3 * f;
            memset(dl, 0, 3 * sizeof *dl);
            for (int sweep = 0; sweep < 4; sweep++)
                for (int j = 0; j < nt; j++) {
                    size_t i = (size_t)f * nt + j;
                    if (rt->pin_of[i] < 0 || hip[j] < 0)
                        continue;
                    /* The target moves with the shift at the contact's end
                     * (pin_target), by w of it relative to the hip. */
                    double w = rt->pin_w[i] + rt->pin_w2[i], t0[3], d[3];
                    pin_target(rt, f, j, base, offs, t0);
                    for (int k = 0; k < 3; k++)
                        d[k] = t0[k] - hips[3 * i + k] - w * (shift[3 * f + k] + dl[k]);
                    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                    if (len > reach[j]) {
                        any = 1;
                        for (int k = 0; k < 3; k++)
                            dl[k] += (len - reach[j]) * d[k] / len / fmax(w, 0.05);
                    }
                }
        }
        if (!any)
            break;
        spread(raw, n, r, wide, add);
        for (size_t k = 0; k < 3 * (size_t)n; k++)
            shift[k] += add[k];
    }

    /* Which effectors' chains share a channel. */
    amcik_plan *p1 = &rt->plan1, *p2 = &rt->plan;
    for (int a = 0; a < ne; a++)
        for (int b = 0; b < ne; b++) {
            int any = 0;
            for (int c = 0; c < ds->n_channels && !any; c++)
                any = p2->eff[a].chain[c] && p2->eff[b].chain[c];
            shares[(size_t)a * ne + b] = (unsigned char)any;
        }

    /* Pass 2's frames and targets, and its start. */
    const amcik_bone *root = &ds->bones[0];
    rt->root_shift_max = rt->lift_max = 0;
    for (long f = 0; f < n; f++) {
        const double *v = shift + 3 * f;
        int shifted = v[0] != 0 || v[1] != 0 || v[2] != 0, moved = shifted;
        rt->root_shift_max = fmax(rt->root_shift_max, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
        for (int j = 0; j < nt; j++) {
            double l = rt->lift[(size_t)f * nt + j];
            rt->lift_max = fmax(rt->lift_max, l);
            moved |= l > 0;
            for (int k = 0; k < 3; k++)
                offs[3 * ((size_t)f * nt + j) + k] += v[k];
        }
        if (moved && !rt->pass2[f]) {
            for (int i = 0; i < ne; i++)
                p2->t[(size_t)f * ne + i] = p1->t[(size_t)f * ne + i];
            rt->pass2[f] = 1;
            rt->frames_pass2++;
        }
        if (!rt->pass2[f])
            continue;
        amcik_plan_target *t = p2->t + (size_t)f * ne;
        memset(drives, 0, (size_t)ne);
        for (int i = rt->eff_script; i < ne; i++)
            drives[i] = t[i].active;
        for (int j = 0; j < nt; j++) {
            int pinned = rt->pin_of[(size_t)f * nt + j] >= 0;
            int lifted = rt->lift[(size_t)f * nt + j] > 0;
            if (pinned)
                pin_target(rt, f, j, base, offs, t[rt->eff_pin + j].pos);
            /* A floor matters where pass 2 moves its foot; elsewhere m1
             * already keeps the point above it (no lift there). */
            t[rt->eff_floor + j].active = (unsigned char)(pinned || lifted || shifted);
            drives[rt->eff_pin + j] = (unsigned char)pinned;
            drives[rt->eff_floor + j] = t[rt->eff_floor + j].active;
        }
        for (int i = 0; i < rt->n_follow; i++) {
            double *pos = t[rt->eff_follow + i].pos, l = 0;
            for (int j = 0; j < nt; j++)
                if (amcik_skeleton_is_descendant(ds, rt->feet_dst[j], rt->follow[i]))
                    l = fmax(l, rt->lift[(size_t)f * nt + j]);
            for (int d = 0; d < 3; d++)
                pos[d] += v[d];
            pos[1] += l;
            drives[rt->eff_follow + i] = (unsigned char)(t[rt->eff_follow + i].active && (l > 0 || shifted));
        }
        /* A follow effector whose chain nothing in pass 2 moves keeps pass
         * 1's solution and rows ("carried"): re-solving it from where it
         * already is would only cost time (much of it on targets out of
         * reach, which iterate the longest). */
        for (int i = rt->eff_follow; i < rt->eff_follow + rt->n_follow; i++) {
            if (!t[i].active || drives[i])
                continue;
            int touched = 0;
            for (int k = 0; k < ne && !touched; k++)
                touched = drives[k] && shares[(size_t)i * ne + k];
            if (!touched) {
                t[i].active = 0;
                rt->carry[(size_t)f * ne + i] = 1;
            }
        }
        double *ch = amcik_motion_frame(m1, f);
        for (int k = 0; k < root->n_dof; k++)
            if (root->dof[k] <= AMCIK_CH_TZ)
                ch[root->chan_offset + k] += v[root->dof[k]];
    }
done:
    amcik_pose_release(&pose);
    free(base);
    free(hips);
    free(offs);
    free(raw);
    free(wide);
    free(add);
    free(reach);
    free(hip);
    free(shares);
    free(drives);
    return rc;
}

/* Defines effector i of both plans. */
static void define(amcik_retargeting *rt, int i, const char *kind, int bone, int above,
                   double floor_y)
{
    amcik_plan *both[2] = {&rt->plan1, &rt->plan};
    for (int k = 0; k < 2; k++) {
        amcik_plan_effector *e = &both[k]->eff[i];
        snprintf(e->name, sizeof e->name, "%s-%.48s", kind, rt->dst_sk->bones[bone].name);
        e->bone = bone;
        e->above = above;
        e->floor = floor_y;
        chain_for(rt->dst_sk, bone, e->chain);
    }
}

static int build_plans(amcik_retargeting *rt, const amcik_script *sc, const double *fol_pos,
                       const double *feet_free, amcik_error *err)
{
    const amcik_skeleton *ds = rt->dst_sk;
    int nf = rt->n_follow, nt = rt->n_feet, nc = sc->n_constraints;
    int ne = nf + 2 * nt + nc;
    long n = rt->naive.n_frames;
    int rc = amcik_plan_alloc(&rt->plan1, ne, n, ds->n_channels, err);
    if (rc == AMCIK_OK && (rc = amcik_plan_alloc(&rt->plan, ne, n, ds->n_channels, err)))
        amcik_plan_release(&rt->plan1);
    if (rc)
        return rc;
    amcik_plan *p1 = &rt->plan1, *p2 = &rt->plan;
    amcik_plan_set_solver(p1, &sc->solver);
    amcik_plan_set_solver(p2, &sc->solver);
    amcik_plan_set_stiffness(p1, &sc->solver, ds, rt->bone_map);
    amcik_plan_set_stiffness(p2, &sc->solver, ds, rt->bone_map);
    rt->eff_follow = 0;
    rt->eff_pin = nf;
    rt->eff_floor = nf + nt;
    rt->eff_script = nf + 2 * nt;
    for (int i = 0; i < nf; i++)
        define(rt, rt->eff_follow + i, "follow", rt->follow[i], 0, 0);
    for (int j = 0; j < nt; j++) {
        define(rt, rt->eff_pin + j, "pin", rt->feet_dst[j], 0, 0);
        define(rt, rt->eff_floor + j, "floor", rt->feet_dst[j], 1, rt->floor[j]);
    }
    rt->frames_pass2 = 0;
    for (long f = 0; f < n; f++) {
        int pinned = 0;
        for (int j = 0; j < nt; j++)
            pinned |= rt->pin_of[(size_t)f * nt + j] >= 0;
        rt->pass2[f] = (unsigned char)pinned;
        rt->frames_pass2 += pinned;
        for (int i = 0; i < nf; i++) {
            size_t s = (size_t)f * ne + rt->eff_follow + i;
            memcpy(p1->t[s].pos, fol_pos + 3 * ((size_t)f * nf + i), 3 * sizeof(double));
            p1->t[s].active = 1;
            p2->t[s] = p1->t[s];
            /* A follow effector gives way on its limb while the foot is pinned. */
            for (int j = 0; j < nt; j++)
                if (rt->pin_of[(size_t)f * nt + j] >= 0 && same_limb(ds, rt->follow[i], rt->feet_dst[j]))
                    p2->t[s].active = 0;
        }
        for (int j = 0; j < nt; j++) {
            size_t s = (size_t)f * ne + rt->eff_floor + j, sp = (size_t)f * ne + rt->eff_pin + j;
            /* Floors act in pass 2 only (pass2_plan). */
            memcpy(p1->t[s].pos, feet_free + 3 * ((size_t)f * nt + j), 3 * sizeof(double));
            p1->t[s].pos[1] = rt->floor[j];
            p2->t[s] = p1->t[s];
            p2->t[s].active = 1;
            if (rt->pin_of[(size_t)f * nt + j] >= 0) {
                /* Eased from the scaled source until pass 1 gives the real path. */
                pin_target(rt, f, j, feet_free, NULL, p2->t[sp].pos);
                p2->t[sp].active = 1;
            }
        }
    }
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (long f = 0; f < n; f++)
        for (int i = 0; i < rt->eff_script; i++) {
            memcpy(p1->t[(size_t)f * ne + i].R, I, sizeof I);
            memcpy(p2->t[(size_t)f * ne + i].R, I, sizeof I);
        }
    if ((rc = amcik_plan_add_script(p1, rt->eff_script, ds, sc, rt->bone_map, &rt->naive, err)))
        return rc;
    if ((rc = amcik_plan_add_script(p2, rt->eff_script, ds, sc, rt->bone_map, &rt->naive, err)))
        return rc;
    /* The second pass solves only the pinned frames; the others keep pass 1's. */
    for (long f = 0; f < n; f++)
        if (!rt->pass2[f])
            for (int i = 0; i < ne; i++)
                p2->t[(size_t)f * ne + i].active = 0;
    amcik_plan_floor_targets(p1);
    amcik_plan_floor_targets(p2);
    return AMCIK_OK;
}

/* ---- Preparing ------------------------------------------------------------- */

/* The base of the limb that ends in bone b: going up from b while the
 * parent is not the root and has no other child (the limb hangs from the
 * nearest branching bone: thorax for an arm, the root for a leg), then the
 * first bone with channels from there down to b (CMU's lclavicle and lfemur,
 * Mixamo's LeftShoulder and LeftUpLeg); -1 when none has channels. */
static int limb_root(const amcik_skeleton *sk, int b)
{
    int top = b;
    while (top > 0) {
        int p = sk->bones[top].parent;
        if (p <= 0 || sk->bones[sk->bones[p].first_child].next_sibling >= 0)
            break;
        top = p;
    }
    int base = -1;
    for (int a = b; a > 0; a = sk->bones[a].parent) {
        if (sk->bones[a].n_dof)
            base = a;
        if (a == top)
            break;
    }
    return base;
}

/* The summed lengths of the bones from base down to b. */
static double limb_length(const amcik_skeleton *sk, int base, int b)
{
    double len = 0;
    for (; b > 0; b = sk->bones[b].parent) {
        len += sk->bones[b].length;
        if (b == base)
            break;
    }
    return len;
}

/* The follow targets in rel (n_frames * n_follow * 3), in place: each
 * effector's vector from its limb's base in the source, scaled by the
 * ratio of the limb lengths and set at the limb's base in the naive copy
 * (the file header), or, for a follow bone without a moving limb above
 * it, the source point scaled as the root is. */
static int follow_targets(amcik_retargeting *rt, const int *base_dst, double *rel, amcik_error *err)
{
    amcik_pose pose;
    int nf = rt->n_follow;
    if (amcik_pose_init(&pose, rt->dst_sk, err) != AMCIK_OK)
        return AMCIK_E_NOMEM;
    double ang = amcik_motion_angle_scale(&rt->naive);
    for (long f = 0; f < rt->naive.n_frames; f++) {
        amcik_fk(rt->dst_sk, amcik_motion_frame(&rt->naive, f), ang, &pose);
        for (int i = 0; i < nf; i++) {
            double *q = rel + 3 * ((size_t)f * nf + i), t[3];
            double k = rt->follow_scale[i];
            if (k > 0)
                for (int d = 0; d < 3; d++)
                    t[d] = pose.start[3 * base_dst[i] + d] + k * q[d];
            else
                scaled(rt, q, t);
            memcpy(q, t, sizeof t);
        }
    }
    amcik_pose_release(&pose);
    return AMCIK_OK;
}

/* The script's bones when it has a retarget: section, else the defaults
 * (anatomy.h), each once. */
static int pick_bones(int present, const int *given, int n_given, const int *dflt, int n_dflt,
                      int **out, int *n_out)
{
    int n = present ? n_given : n_dflt;
    *out = malloc((size_t)(n > 0 ? n : 1) * sizeof **out);
    if (!*out)
        return -1;
    *n_out = 0;
    for (int i = 0; i < n; i++) {
        int b = present ? given[i] : dflt[i];
        int dup = 0;
        for (int k = 0; k < *n_out; k++)
            dup |= (*out)[k] == b;
        if (b >= 0 && !dup)
            (*out)[(*n_out)++] = b;
    }
    return 0;
}

/* What a bone is, for messages: "lhand (left hand)". */
static void describe_bone(const amcik_skeleton *sk, int b, char *buf, size_t cap)
{
    amcik_bone_part bp = amcik_anatomy_classify(sk->bones[b].name);
    if (bp.part == AMCIK_PART_NONE)
        snprintf(buf, cap, "'%s'", sk->bones[b].name);
    else
        snprintf(buf, cap, "'%s' (%s%s)", sk->bones[b].name,
                 bp.side == AMCIK_SIDE_LEFT ? "left " : bp.side == AMCIK_SIDE_RIGHT ? "right " : "",
                 amcik_part_name(bp.part));
}

/* Every bone the retarget acts through must have a counterpart: the follow
 * effectors, the feet, the script's constraints' effectors and chains. */
static int check_counterparts(const amcik_retargeting *rt, const amcik_script *sc,
                              const int *follow_src, const char *target_path, amcik_error *err)
{
    const amcik_retarget *r = &sc->retarget;
    const char *path = target_path ? target_path : "";
    char what[AMCIK_NAME_MAX + 32];
    for (int i = 0; i < rt->n_follow; i++)
        if (rt->bone_map[follow_src[i]] < 0) {
            describe_bone(rt->src_sk, follow_src[i], what, sizeof what);
            amcik_pos at = r->follow_at.line ? r->follow_at : r->at;
            return amcik_fail(err, AMCIK_E_DATA, at.line ? r->path : path, at.line, at.column,
                              "follow effector %s has no counterpart in the target skeleton '%s' "
                              "(map it under retarget: map, or leave it out of follow)", what, path);
        }
    for (int j = 0; j < rt->n_feet; j++)
        if (rt->bone_map[rt->feet_src[j]] < 0) {
            describe_bone(rt->src_sk, rt->feet_src[j], what, sizeof what);
            amcik_pos at = r->feet_at.line ? r->feet_at : r->at;
            return amcik_fail(err, AMCIK_E_DATA, at.line ? r->path : path, at.line, at.column,
                              "foot %s has no counterpart in the target skeleton '%s' (map it "
                              "under retarget: map, or name others under contacts: feet)", what,
                              path);
        }
    for (int i = 0; i < sc->n_constraints; i++) {
        const amcik_constraint *c = &sc->constraints[i];
        int bad = rt->bone_map[c->effector] < 0 ? c->effector : -1;
        for (int k = 0; k < c->n_chain && bad < 0; k++)
            if (rt->bone_map[c->chain[k]] < 0)
                bad = c->chain[k];
        if (bad >= 0) {
            describe_bone(rt->src_sk, bad, what, sizeof what);
            return amcik_fail(err, AMCIK_E_DATA, sc->path, c->line, c->column,
                              "constraint '%s': bone %s has no counterpart in the target skeleton "
                              "'%s' (map it under retarget: map)", c->name, what, path);
        }
    }
    return AMCIK_OK;
}

/* Up to four names of the bones with channels that mark selects, end
 * markers (HeadTop_End) left out, for a warning: "a, b, c, d and 4 more". */
static int list_bones(const amcik_skeleton *sk, const unsigned char *mark, char *buf, size_t cap)
{
    int n = 0;
    size_t len = 0;
    buf[0] = '\0';
    for (int b = 1; b < sk->n_bones; b++) {
        if (!mark[b] || sk->bones[b].n_dof == 0 || amcik_anatomy_classify(sk->bones[b].name).end)
            continue;
        if (n < 4 && len + 1 < cap) {
            int w = snprintf(buf + len, cap - len, "%s'%s'", n ? ", " : "", sk->bones[b].name);
            len += w > 0 && (size_t)w < cap - len ? (size_t)w : 0;
        }
        n++;
    }
    if (n > 4 && len + 1 < cap)
        snprintf(buf + len, cap - len, " and %d more", n - 4);
    return n;
}

/* Says which bones with channels have no counterpart: the motion of a
 * source bone reaches the target only through its descendants' world
 * rotations, and a target bone keeps its rest pose under its parent. */
static int warn_unmatched(const amcik_retargeting *rt, const amcik_retarget_options *o,
                          amcik_error *err)
{
    const amcik_skeleton *ss = rt->src_sk, *ds = rt->dst_sk;
    unsigned char *ms = calloc((size_t)ss->n_bones, 1), *md = malloc((size_t)ds->n_bones);
    if (!ms || !md) {
        free(ms), free(md);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    memset(md, 1, (size_t)ds->n_bones);
    for (int b = 0; b < ss->n_bones; b++) {
        ms[b] = rt->bone_map[b] < 0;
        if (rt->bone_map[b] >= 0)
            md[rt->bone_map[b]] = 0;
    }
    char names[200];
    amcik_error w;
    amcik_error_clear(&w);
    int n = list_bones(ss, ms, names, sizeof names);
    if (n > 0) {
        amcik_fail(&w, AMCIK_OK, o->target_skeleton, 0, 0,
                   "%d source bone%s with channels match%s nothing in the target (%s motion "
                   "reaches it through %s children's): %s", n, n == 1 ? "" : "s",
                   n == 1 ? "es" : "", n == 1 ? "its" : "their", n == 1 ? "its" : "their", names);
        o->warn(o->warn_ctx, &w);
    }
    n = list_bones(ds, md, names, sizeof names);
    if (n > 0) {
        amcik_fail(&w, AMCIK_OK, o->target_skeleton, 0, 0,
                   "%d target bone%s with channels match%s nothing in the source and keep%s "
                   "%s rest pose: %s", n, n == 1 ? "" : "s", n == 1 ? "es" : "",
                   n == 1 ? "s" : "", n == 1 ? "its" : "their", names);
        o->warn(o->warn_ctx, &w);
    }
    free(ms), free(md);
    return AMCIK_OK;
}

static void copy_name(char *dst, size_t cap, const char *path, amcik_provenance mode)
{
    amcik_provenance_name(dst, cap, path, mode);
}

int amcik_retarget_prepare(amcik_retargeting *rt, const amcik_skeleton *src_sk,
                           const amcik_motion *src, const amcik_skeleton *dst_sk,
                           const amcik_script *sc, const amcik_retarget_options *o,
                           amcik_error *err)
{
    amcik_retarget_options dflt;
    if (!o) {
        amcik_retarget_options_default(&dflt);
        o = &dflt;
    }
    const amcik_retarget *r = &sc->retarget;
    amcik_retarget_init(rt);
    rt->src_sk = src_sk;
    rt->dst_sk = dst_sk;
    rt->blend = o->blend >= 0 ? o->blend : AMCIK_RETARGET_BLEND;
    rt->provenance = o->provenance;
    copy_name(rt->source_motion, sizeof rt->source_motion, o->source_motion, o->provenance);
    copy_name(rt->source_skeleton, sizeof rt->source_skeleton, o->source_skeleton,
              o->provenance);
    copy_name(rt->target_skeleton, sizeof rt->target_skeleton, o->target_skeleton,
              o->provenance);
    long n = src->n_frames;
    double *fol_pos = NULL, *feet_pos = NULL;
    char *header = NULL;
    amcik_pose pose = {0};
    int rc = AMCIK_OK, *follow_src = NULL, *base_src = NULL, *base_dst = NULL;
    rt->bone_map = malloc((size_t)src_sk->n_bones * sizeof *rt->bone_map);
    if (!rt->bone_map) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    if ((rc = amcik_retarget_match(src_sk, dst_sk, r->present || r->map_mode ? r : NULL,
                                   o->target_skeleton, rt->bone_map, err)))
        goto done;
    int dflt_follow[4], dflt_feet[2];
    int n_dflt_follow = amcik_anatomy_follow(src_sk, dflt_follow, 4);
    int n_dflt_feet = amcik_anatomy_feet(src_sk, dflt_feet, 2);
    if (pick_bones(r->present, r->follow, r->n_follow, dflt_follow, n_dflt_follow, &follow_src,
                   &rt->n_follow) ||
        pick_bones(r->present, r->feet, r->n_feet, dflt_feet, n_dflt_feet, &rt->feet_src,
                   &rt->n_feet)) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    if ((rc = check_counterparts(rt, sc, follow_src, o->target_skeleton, err)) ||
        (o->warn && (rc = warn_unmatched(rt, o, err))))
        goto done;
    int nf = rt->n_follow, nt = rt->n_feet;
    rt->follow = malloc((size_t)(nf > 0 ? nf : 1) * sizeof *rt->follow);
    rt->follow_scale = malloc((size_t)(nf > 0 ? nf : 1) * sizeof *rt->follow_scale);
    base_src = malloc((size_t)(nf > 0 ? nf : 1) * sizeof *base_src);
    base_dst = malloc((size_t)(nf > 0 ? nf : 1) * sizeof *base_dst);
    rt->feet_dst = malloc((size_t)(nt > 0 ? nt : 1) * sizeof *rt->feet_dst);
    rt->floor = malloc((size_t)(nt > 0 ? nt : 1) * sizeof *rt->floor);
    size_t n1 = (size_t)(n > 0 ? n : 1);
    fol_pos = malloc(n1 * (size_t)(nf > 0 ? nf : 1) * 3 * sizeof *fol_pos);
    feet_pos = malloc(n1 * (size_t)(nt > 0 ? nt : 1) * 3 * sizeof *feet_pos);
    header = malloc(4096);
    if (!rt->follow || !rt->follow_scale || !base_src || !base_dst || !rt->feet_dst || !rt->floor ||
        !fol_pos || !feet_pos || !header) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    for (int i = 0; i < nf; i++)
        rt->follow[i] = rt->bone_map[follow_src[i]];
    for (int j = 0; j < nt; j++)
        rt->feet_dst[j] = rt->bone_map[rt->feet_src[j]];

    /* Root scale and the affine map of source points. */
    rt->hip_src = amcik_hip_height(src_sk, rt->feet_src, nt);
    rt->hip_dst = amcik_hip_height(dst_sk, rt->feet_dst, nt);
    rt->root_scale_auto = r->root_scale_auto;
    if (r->root_scale_auto) {
        if (!(rt->hip_src > 0) || !(rt->hip_dst > 0)) {
            amcik_pos at = r->root_scale_at.line ? r->root_scale_at : r->at;
            rc = amcik_fail(err, AMCIK_E_DATA, sc->path, at.line, at.column,
                            "root_scale: auto needs the root above the feet in the rest pose "
                            "(hip heights %g and %g); give a number", rt->hip_src, rt->hip_dst);
            goto done;
        }
        rt->root_scale = rt->hip_dst / rt->hip_src;
    } else {
        rt->root_scale = r->root_scale;
    }
    for (int k = 0; k < 3; k++)
        rt->offset[k] = dst_sk->root_position[k] - rt->root_scale * src_sk->root_position[k];

    /* The source's effector and feet points, every frame. */
    if ((rc = amcik_pose_init(&pose, src_sk, err)))
        goto done;
    double ang = amcik_motion_angle_scale(src);
    for (int i = 0; i < nf; i++) {
        int bs = limb_root(src_sk, follow_src[i]), bd = limb_root(dst_sk, rt->follow[i]);
        double ls = bs > 0 ? limb_length(src_sk, bs, follow_src[i]) : 0;
        double ld = bd > 0 ? limb_length(dst_sk, bd, rt->follow[i]) : 0;
        base_src[i] = bs;
        base_dst[i] = bd;
        rt->follow_scale[i] = ls > 0 && ld > 0 && bs > 0 && bd > 0 ? ld / ls : 0;
    }
    for (long f = 0; f < n; f++) {
        amcik_fk(src_sk, amcik_motion_frame(src, f), ang, &pose);
        for (int i = 0; i < nf; i++) {
            double *q = fol_pos + 3 * ((size_t)f * nf + i);
            for (int k = 0; k < 3; k++)
                q[k] = pose.end[3 * follow_src[i] + k] -
                       (rt->follow_scale[i] > 0 ? pose.start[3 * base_src[i] + k] : 0);
        }
        for (int j = 0; j < nt; j++)
            memcpy(feet_pos + 3 * ((size_t)f * nt + j), pose.end + 3 * rt->feet_src[j],
                   3 * sizeof(double));
    }

    /* Contacts on the source, pins and floors on the target. */
    amcik_contact_params_from_thresholds(&rt->contact_params, &r->contacts);
    rt->contact_params.body = rt->hip_src;
    if ((rc = amcik_contacts_find(&rt->contacts, feet_pos, n, nt, &rt->contact_params, err)))
        goto done;
    for (int j = 0; j < nt; j++)
        rt->floor[j] = rt->root_scale * rt->contacts.feet[j].floor + rt->offset[1];
    rt->pins = malloc((size_t)(rt->contacts.n > 0 ? rt->contacts.n : 1) * 3 * sizeof *rt->pins);
    if (!rt->pins) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    for (int k = 0; k < rt->contacts.n; k++) {
        double *pin = rt->pins + 3 * k;
        scaled(rt, rt->contacts.c[k].mean, pin);
        if (pin[1] < rt->floor[rt->contacts.c[k].foot])
            pin[1] = rt->floor[rt->contacts.c[k].foot];
    }

    rt->pin_w = calloc(n1 * (size_t)(nt > 0 ? nt : 1), sizeof *rt->pin_w);
    rt->pin_of = malloc(n1 * (size_t)(nt > 0 ? nt : 1) * sizeof *rt->pin_of);
    rt->pin_w2 = calloc(n1 * (size_t)(nt > 0 ? nt : 1), sizeof *rt->pin_w2);
    rt->pin_of2 = malloc(n1 * (size_t)(nt > 0 ? nt : 1) * sizeof *rt->pin_of2);
    rt->root_shift = calloc(n1 * 3, sizeof *rt->root_shift);
    rt->lift = calloc(n1 * (size_t)(nt > 0 ? nt : 1), sizeof *rt->lift);
    rt->pass2 = calloc(n1, 1);
    rt->carry = calloc(n1 * (size_t)(nf + 2 * nt + sc->n_constraints), 1);
    if (!rt->pin_w || !rt->pin_of || !rt->pin_w2 || !rt->pin_of2 || !rt->root_shift || !rt->lift || !rt->pass2 || !rt->carry) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    /* From here on the feet points are the scaled source's (in place). */
    for (size_t i = 0; i < n1 * (size_t)nt && n > 0; i++) {
        double q[3];
        scaled(rt, feet_pos + 3 * i, q);
        memcpy(feet_pos + 3 * i, q, sizeof q);
    }
    pin_weights(rt);
    make_header(rt, o, src->frame_rate, header, 4096);
    if ((rc = naive_copy(rt, src, header, o->rotations || r->map_mode == AMCIK_MAP_AUTO, err)))
        goto done;
    if ((rc = follow_targets(rt, base_dst, fol_pos, err)))
        goto done;
    rt->feet_path = feet_pos;
    feet_pos = NULL;
    rc = build_plans(rt, sc, fol_pos, rt->feet_path, err);
done:
    amcik_pose_release(&pose);
    free(follow_src);
    free(base_src);
    free(base_dst);
    free(fol_pos);
    free(feet_pos);
    free(header);
    if (rc)
        amcik_retarget_release(rt);
    return rc;
}

/* ---- Solving --------------------------------------------------------------- */

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}


/* Position of plan effector i at the pose (the bone's end plus its point). */
static void effector_at(const amcik_plan *p, int i, const amcik_pose *pose, double *out)
{
    const amcik_plan_effector *e = &p->eff[i];
    const double *G = pose->G + 9 * e->bone;
    amcik_mat3_vec(G, e->point, out);
    for (int d = 0; d < 3; d++)
        out[d] += pose->end[3 * e->bone + d];
}

/* The largest rotation-channel change of frame f from the naive copy
 * (degrees): what the two passes changed together. */
static double delta_from_naive(const amcik_retargeting *rt, const amcik_motion *out, long f)
{
    const amcik_skeleton *sk = rt->dst_sk;
    const double *a = amcik_motion_frame(&rt->naive, f), *b = amcik_motion_frame(out, f);
    double to_deg = rt->naive.angle_rad ? 180.0 / AMCIK_PI : 1.0, worst = 0;
    for (int i = 0; i < sk->n_bones; i++)
        for (int k = 0; k < sk->bones[i].n_dof; k++) {
            int c = sk->bones[i].chan_offset + k, ch = sk->bones[i].dof[k];
            if (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ)
                worst = fmax(worst, fabs(b[c] - a[c]) * to_deg);
        }
    return worst;
}

/* Each frame's rows from the last pass that solved it; statistics of the
 * whole against the naive copy (as written, like out). */
static int merge(const amcik_retargeting *rt, const amcik_solve_report *r1,
                 const amcik_solve_report *r2, const amcik_motion *out, int precision,
                 amcik_solve_report *rep, amcik_error *err)
{
    const amcik_motion *nv = &rt->naive;
    int ne = rt->plan.n_eff;
    memset(rep, 0, sizeof *rep);
    /* In huge pages (bigmem.h), as amcik_solve_run()'s own. */
    rep->rows_map = (size_t)(r1->n_rows + r2->n_rows > 0 ? r1->n_rows + r2->n_rows : 1) *
                    sizeof *rep->rows;
    rep->rows = amcik_big_alloc(rep->rows_map);
    const amcik_solve_row **pick = malloc((size_t)(ne > 0 ? 2 * ne : 1) * sizeof *pick);
    amcik_pose pose = {0};
    if (!rep->rows || !pick || amcik_pose_init(&pose, rt->dst_sk, err) != AMCIK_OK) {
        amcik_big_free(rep->rows, rep->rows_map);
        free(pick);
        rep->rows = NULL;
        rep->rows_map = 0;
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    double ang = amcik_motion_angle_scale(nv);
    size_t nb = (size_t)out->n_bones;
    long i1 = 0, i2 = 0;
    for (long f = 0; f < nv->n_frames; f++) {
        long num = nv->frame_number[f], a1 = i1, a2 = i2;
        while (i1 < r1->n_rows && r1->rows[i1].frame == num)
            i1++;
        while (i2 < r2->n_rows && r2->rows[i2].frame == num)
            i2++;
        /* Pass 2's rows of a frame it solved, with the carried rows of pass
         * 1 in effector order; pass 1's rows elsewhere. */
        long k = 0;
        if (rt->pass2[f]) {
            long q1 = a1, q2 = a2;
            while (q1 < i1 || q2 < i2) {
                while (q1 < i1 && !rt->carry[(size_t)f * ne + r1->rows[q1].eff])
                    q1++;
                if (q1 < i1 && (q2 >= i2 || r1->rows[q1].eff < r2->rows[q2].eff))
                    pick[k++] = &r1->rows[q1++];
                else if (q2 < i2)
                    pick[k++] = &r2->rows[q2++];
            }
        } else {
            for (long q = a1; q < i1; q++)
                pick[k++] = &r1->rows[q];
        }
        if (k == 0)
            continue;
        amcik_fk(rt->dst_sk, amcik_motion_frame(nv, f), ang, &pose);
        amcik_ik_status worst = AMCIK_IK_CONVERGED;
        double delta = delta_from_naive(rt, out, f);
        for (long r = 0; r < k; r++) {
            amcik_solve_row *row = &rep->rows[rep->n_rows++];
            double before[3];
            *row = *pick[r];
            effector_at(&rt->plan, row->eff, &pose, before);
            row->error_before = amcik_distance3(row->target, before);
            row->max_delta_deg = delta;
            if (amcik_ik_status_severity(row->status) > amcik_ik_status_severity(worst))
                worst = row->status;
        }
        rep->frames_solved++;
        rep->status_count[worst]++;
        int more = 0;
        for (size_t b = 0; b < nb && out->digits && !more; b++)
            more = out->digits[(size_t)f * nb + b] > precision;
        rep->frames_more_digits += more;
    }
    amcik_pose_release(&pose);
    free(pick);
    rep->frames = nv->n_frames;
    rep->precision = precision;
    rep->max_extra_accel_deg = amcik_extra_accel(rt->dst_sk, nv, out, &rep->accel_frame,
                                                 &rep->accel_bone, &rep->accel_dof);
    rep->max_extra_jump_deg = amcik_extra_jump(rt->dst_sk, nv, out, &rep->jump_frame,
                                               &rep->jump_bone, &rep->jump_dof);
    return AMCIK_OK;
}

/* The two passes' progress as one count: pass 2 goes on from where pass 1
 * ended. */
typedef struct relay {
    amcik_progress_fn fn;
    void *ctx;
    long done;
} relay;

static void relay_progress(void *ctx, long done, long total)
{
    relay *r = ctx;
    r->done = done;
    r->fn(r->ctx, done, total);
}

int amcik_retarget_solve(amcik_retargeting *rt, const amcik_solve_options *o, amcik_motion *out,
                         amcik_solve_report *rep, amcik_error *err)
{
    double t0 = now_seconds();
    amcik_motion m1;
    amcik_solve_report r1, r2;
    memset(rep, 0, sizeof *rep);
    memset(&r2, 0, sizeof r2);
    amcik_motion_init(out);
    if (rt->solved)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "a retarget is solved only once");
    int precision = o->precision ? o->precision : AMCIK_AMC_PRECISION;
    if (precision < 1 || precision > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", precision);
    rt->solved = 1;
    /* The naive copy as it would be written: what pass 1 starts from and
     * what the metrics compare with. */
    amcik_motion_round_written(&rt->naive, rt->dst_sk, precision);
    relay rl = {o->progress, o->progress_ctx, 0};
    amcik_solve_options o1 = *o, o2 = *o;
    if (o->progress) {
        o1.progress = o2.progress = relay_progress;
        o1.progress_ctx = o2.progress_ctx = &rl;
        o1.progress_after = o->progress_after + rt->frames_pass2;   /* the pins; lifts come later */
    }
    int rc = amcik_solve_run(rt->dst_sk, &rt->plan1, &rt->naive, &m1, &o1, &r1, err);
    if (rc)
        return rc;
    rc = pass2_plan(rt, &m1, err);
    o2.progress_before = rl.done;
    if (rc == AMCIK_OK && rt->frames_pass2 == 0) {
        *out = m1;   /* nothing to pin, lift or shift */
        amcik_motion_init(&m1);
        if (o->progress)
            o->progress(o->progress_ctx, rl.done, rl.done + o->progress_after);
    } else if (rc == AMCIK_OK) {
        rc = amcik_solve_run(rt->dst_sk, &rt->plan, &m1, out, &o2, &r2, err);
    }
    amcik_motion_release(&m1);
    if (rc == AMCIK_OK)
        rc = merge(rt, &r1, &r2, out, precision, rep, err);
    amcik_solve_report_release(&r1);
    amcik_solve_report_release(&r2);
    if (rc) {
        amcik_motion_release(out);
        amcik_solve_report_release(rep);
        return rc;
    }
    rep->wall_seconds = now_seconds() - t0;
    return AMCIK_OK;
}

/* ---- Measuring ------------------------------------------------------------- */

void amcik_retarget_metrics_release(amcik_retarget_metrics *m)
{
    if (!m)
        return;
    free(m->skate_naive);
    free(m->skate_result);
    free(m->penetration_naive);
    free(m->penetration_result);
    free(m->contact_skate_naive);
    free(m->contact_skate_result);
    free(m->reach);
    memset(m, 0, sizeof *m);
}

static double cut(double naive, double result)
{
    if (naive > 0)
        return 1.0 - result / naive;
    return result > 0 ? 0.0 : 1.0;
}

int amcik_retarget_evaluate(const amcik_retargeting *rt, const amcik_motion *out,
                            const amcik_solve_report *rep, amcik_retarget_metrics *m,
                            amcik_error *err)
{
    memset(m, 0, sizeof *m);
    int nt = rt->n_feet, nk = rt->contacts.n, nr = rt->eff_floor - rt->eff_follow;
    long n = rt->naive.n_frames;
    if (out->n_frames != n || out->n_channels != rt->dst_sk->n_channels)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "the result has %ld frames of %d channels, the naive copy %ld of %d",
                          out->n_frames, out->n_channels, n, rt->dst_sk->n_channels);
    size_t nt1 = (size_t)(nt > 0 ? nt : 1), n1 = (size_t)(n > 0 ? n : 1);
    m->n_feet = nt;
    m->n_contacts = nk;
    m->n_reach = nr;
    m->skate_naive = calloc(nt1, sizeof(double));
    m->skate_result = calloc(nt1, sizeof(double));
    m->penetration_naive = calloc(nt1, sizeof(double));
    m->penetration_result = calloc(nt1, sizeof(double));
    m->contact_skate_naive = calloc((size_t)(nk > 0 ? nk : 1), sizeof(double));
    m->contact_skate_result = calloc((size_t)(nk > 0 ? nk : 1), sizeof(double));
    m->reach = calloc((size_t)(nr > 0 ? nr : 1), sizeof *m->reach);
    double *pn = malloc(n1 * nt1 * 3 * sizeof *pn), *pr = malloc(n1 * nt1 * 3 * sizeof *pr);
    int rc = AMCIK_OK;
    if (!m->skate_naive || !m->skate_result || !m->penetration_naive || !m->penetration_result ||
        !m->contact_skate_naive || !m->contact_skate_result || !m->reach || !pn || !pr)
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    if (rc == AMCIK_OK)
        rc = amcik_feet_positions(rt->dst_sk, &rt->naive, rt->feet_dst, nt, pn, err);
    if (rc == AMCIK_OK)
        rc = amcik_feet_positions(rt->dst_sk, out, rt->feet_dst, nt, pr, err);
    if (rc) {
        free(pn);
        free(pr);
        amcik_retarget_metrics_release(m);
        return rc;
    }
    for (int k = 0; k < nk; k++) {
        const amcik_contact *c = &rt->contacts.c[k];
        m->contact_skate_naive[k] = amcik_skate(pn, nt, c->foot, c->first, c->last);
        m->contact_skate_result[k] = amcik_skate(pr, nt, c->foot, c->first, c->last);
        m->skate_naive[c->foot] += m->contact_skate_naive[k];
        m->skate_result[c->foot] += m->contact_skate_result[k];
    }
    for (int j = 0; j < nt; j++) {
        for (long f = 0; f < n; f++) {
            double dn = rt->floor[j] - pn[3 * ((size_t)f * nt + j) + 1];
            double dr = rt->floor[j] - pr[3 * ((size_t)f * nt + j) + 1];
            if (dn > m->penetration_naive[j])
                m->penetration_naive[j] = dn;
            if (dr > m->penetration_result[j])
                m->penetration_result[j] = dr;
        }
        m->skate_total_naive += m->skate_naive[j];
        m->skate_total_result += m->skate_result[j];
        if (m->penetration_naive[j] > m->penetration_max_naive)
            m->penetration_max_naive = m->penetration_naive[j];
        if (m->penetration_result[j] > m->penetration_max_result)
            m->penetration_max_result = m->penetration_result[j];
    }
    m->skate_cut = cut(m->skate_total_naive, m->skate_total_result);
    for (long i = 0; i < rep->n_rows; i++) {
        const amcik_solve_row *row = &rep->rows[i];
        int e = row->eff - rt->eff_follow;
        if (e < 0 || e >= nr)
            continue;
        amcik_retarget_reach *a = &m->reach[e];
        a->frames++;
        a->within += row->error_after <= AMCIK_RETARGET_REACH_TOL;
        if (row->error_after > a->error_max)
            a->error_max = row->error_after;
    }
    m->within_min = 1.0;
    for (int e = 0; e < nr; e++)
        if (m->reach[e].frames > 0) {
            double w = (double)m->reach[e].within / (double)m->reach[e].frames;
            if (w < m->within_min)
                m->within_min = w;
        }
    m->max_extra_jump_deg = rep->max_extra_jump_deg;
    free(pn);
    free(pr);
    return AMCIK_OK;
}

/* ---- Reporting ------------------------------------------------------------- */

static void json_vec(FILE *fp, const double *v)
{
    for (int k = 0; k < 3; k++) {
        fputs(k ? ", " : "[", fp);
        amcik_json_number(fp, v[k], 10);
    }
    fputc(']', fp);
}

/* text, then x as a JSON number (null when not finite). */
static void json_put(FILE *fp, const char *text, double x, int digits)
{
    fputs(text, fp);
    amcik_json_number(fp, x, digits);
}

/* A provenance name, or null when the files are not named. */
static void json_name(FILE *fp, const amcik_retargeting *rt, const char *name)
{
    if (rt->provenance == AMCIK_PROVENANCE_NONE)
        fputs("null", fp);
    else
        amcik_json_string(fp, name);
}

/* A length of the target (T) or the source (S) skeleton in the reported unit. */
#define T(x) amcik_unit_from_file((x), rt->units, rt->dst_sk->length_unit)
#define S(x) amcik_unit_from_file((x), rt->units, rt->src_sk->length_unit)

static void summary(FILE *fp, const amcik_retargeting *rt, const amcik_retarget_metrics *m)
{
    const amcik_skeleton *ds = rt->dst_sk;
    const long *num = rt->naive.frame_number;
    fputs("\"retarget\": {\n    \"source_motion\": ", fp);
    json_name(fp, rt, rt->source_motion);
    fputs(",\n    \"source_skeleton\": ", fp);
    json_name(fp, rt, rt->source_skeleton);
    fputs(",\n    \"target_skeleton\": ", fp);
    json_name(fp, rt, rt->target_skeleton);
    fprintf(fp, ",\n    \"units\": \"%s\"", amcik_unit_name(rt->units));
    json_put(fp, ",\n    \"root_scale\": ", rt->root_scale, 10);
    fprintf(fp, ", \"root_scale_auto\": %s", rt->root_scale_auto ? "true" : "false");
    json_put(fp, ", \"hip_height\": {\"source\": ", S(rt->hip_src), 10);
    json_put(fp, ", \"target\": ", T(rt->hip_dst), 10);
    fprintf(fp, "},\n    \"blend_frames\": %d, \"min_frames\": %d, \"reach_tolerance\": %g,\n",
            rt->blend, rt->contact_params.min_frames, T(AMCIK_RETARGET_REACH_TOL));
    fprintf(fp, "    \"frames_pass2\": %ld", rt->frames_pass2);
    json_put(fp, ", \"lift_max\": ", T(rt->lift_max), 6);
    json_put(fp, ", \"root_shift_max\": ", T(rt->root_shift_max), 6);
    json_put(fp, ",\n    \"skate\": {\"naive\": ", T(m->skate_total_naive), 6);
    json_put(fp, ", \"result\": ", T(m->skate_total_result), 6);
    json_put(fp, ", \"cut\": ", m->skate_cut, 6);
    json_put(fp, "},\n    \"penetration\": {\"naive\": ", T(m->penetration_max_naive), 6);
    json_put(fp, ", \"result\": ", T(m->penetration_max_result), 6);
    json_put(fp, "},\n    \"within_tolerance_min\": ", m->within_min, 6);
    json_put(fp, ",\n    \"max_extra_jump_deg\": ", m->max_extra_jump_deg, 6);
    fputs(",\n    \"feet\": [", fp);
    for (int j = 0; j < rt->n_feet; j++) {
        const amcik_contact_foot *ft = &rt->contacts.feet[j];
        long count = 0;
        for (int k = 0; k < rt->contacts.n; k++)
            count += rt->contacts.c[k].foot == j;
        fputs(j ? ",\n      {\"foot\": " : "\n      {\"foot\": ", fp);
        amcik_json_string(fp, ds->bones[rt->feet_dst[j]].name);
        fprintf(fp, ", \"contacts\": %ld, \"contact_frames\": %ld", count, ft->frames);
        json_put(fp, ", \"source_floor\": ", S(ft->floor), 10);
        json_put(fp, ", \"height\": ", S(ft->height), 10);
        json_put(fp, ", \"speed\": ", S(ft->speed), 10);
        json_put(fp, ", \"floor\": ", T(rt->floor[j]), 10);
        json_put(fp, ",\n       \"skate_naive\": ", T(m->skate_naive[j]), 6);
        json_put(fp, ", \"skate_result\": ", T(m->skate_result[j]), 6);
        json_put(fp, ", \"skate_cut\": ", cut(m->skate_naive[j], m->skate_result[j]), 6);
        json_put(fp, ", \"penetration_naive\": ", T(m->penetration_naive[j]), 6);
        json_put(fp, ", \"penetration_result\": ", T(m->penetration_result[j]), 6);
        fputc('}', fp);
    }
    fputs(rt->n_feet ? "\n    ],\n" : "],\n", fp);
    fputs("    \"effectors\": [", fp);
    for (int e = 0; e < m->n_reach; e++) {
        const amcik_retarget_reach *a = &m->reach[e];
        fputs(e ? ",\n      {\"name\": " : "\n      {\"name\": ", fp);
        amcik_json_string(fp, rt->plan.eff[rt->eff_follow + e].name);
        fprintf(fp, ", \"frames\": %ld, \"within_tolerance\": %ld", a->frames, a->within);
        if (e < rt->n_follow)
            json_put(fp, ", \"limb_scale\": ", rt->follow_scale[e], 10);
        json_put(fp, ", \"fraction\": ", a->frames ? (double)a->within / (double)a->frames : 1.0, 6);
        json_put(fp, ", \"error_max\": ", T(a->error_max), 6);
        fputc('}', fp);
    }
    fputs(m->n_reach ? "\n    ],\n" : "],\n", fp);
    fputs("    \"contacts\": [", fp);
    for (int k = 0; k < rt->contacts.n; k++) {
        const amcik_contact *c = &rt->contacts.c[k];
        const double *pin = rt->pins + 3 * k;
        const double p[3] = {T(pin[0]), T(pin[1]), T(pin[2])};
        fputs(k ? ",\n      {\"foot\": " : "\n      {\"foot\": ", fp);
        amcik_json_string(fp, ds->bones[rt->feet_dst[c->foot]].name);
        fprintf(fp, ", \"first\": %ld, \"last\": %ld, \"frames\": %ld, \"pin\": ",
                num[c->first], num[c->last], c->last - c->first + 1);
        json_vec(fp, p);
        json_put(fp, ", \"skate_naive\": ", T(m->contact_skate_naive[k]), 6);
        json_put(fp, ", \"skate_result\": ", T(m->contact_skate_result[k]), 6);
        fputc('}', fp);
    }
    fputs(rt->contacts.n ? "\n    ]\n  }" : "]\n  }", fp);
}

int amcik_retarget_summary_json(const amcik_retargeting *rt, const amcik_retarget_metrics *m,
                                char **json, amcik_error *err)
{
    size_t len = 0;
    *json = NULL;
    FILE *fp = open_memstream(json, &len);
    if (!fp)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    summary(fp, rt, m);
    int bad = ferror(fp);
    if (fclose(fp) != 0 || bad) {
        free(*json);
        *json = NULL;
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}

int amcik_retarget_write_contacts_csv(FILE *fp, const amcik_retargeting *rt,
                                      const amcik_retarget_metrics *m, amcik_error *err)
{
    const long *num = rt->naive.frame_number;
    fputs("foot,first,last,frames,pin_x,pin_y,pin_z,skate_naive,skate_result\n", fp);
    for (int k = 0; k < rt->contacts.n; k++) {
        const amcik_contact *c = &rt->contacts.c[k];
        const double *pin = rt->pins + 3 * k;
        const double v[5] = {T(pin[0]), T(pin[1]), T(pin[2]), T(m->contact_skate_naive[k]),
                             T(m->contact_skate_result[k])};
        amcik_csv_field(fp, rt->dst_sk->bones[rt->feet_dst[c->foot]].name);
        fprintf(fp, ",%ld,%ld,%ld", num[c->first], num[c->last], c->last - c->first + 1);
        for (int i = 0; i < 5; i++) {
            fputc(',', fp);
            amcik_csv_number(fp, v[i]);
        }
        fputc('\n', fp);
    }
    if (ferror(fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the contacts");
    return AMCIK_OK;
}

#undef T
#undef S
