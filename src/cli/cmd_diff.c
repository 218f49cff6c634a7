/*
 * cmd_diff.c - `amcik diff A B`: regression diffs of two clips, channel by
 * channel and, with --positions, bone end positions by FK.  Exit 0 within
 * the tolerance, 1 beyond it (or when frames are missing on one side), 3
 * on bad input, 2 on a usage error.
 *
 * What users compare, and how it is done:
 *   - Clips of different lengths: the frames both have are compared (the
 *     same AMC frame number, or with --align time the same instant, each
 *     clip's time being (number - its first number) / its frame rate), and
 *     the frames only one side has are counted.  Under time alignment a
 *     frame that falls between the other clip's samples, inside its span,
 *     is not missing: the clips sample the same motion at other rates.
 *   - Two skeletons (-s A.asf -s2 B.asf, or a BVH clip, which carries its
 *     own): the bones of the same name are compared by position, lengths
 *     converted between the skeletons' length units (units.h) and reported
 *     in --units; channels of different skeletons mean different rotations
 *     and are not compared.
 *   - A line per bone (text) or an entry per bone (--format json) with its
 *     largest difference and where, largest first.
 *
 * Without any skeleton two AMC files can still be compared value by
 * value: the channel layout is taken from A's first frame (every bone line
 * and its value count), and channels are named by their place in the line.
 *
 * A motion is BVH when its name ends in .bvh or its text starts with
 * HIERARCHY (clip.h's rule); each file is read once, so '-' works for
 * either.
 */
#include "cli.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/clip.h"
#include "amcik/fk.h"
#include "amcik/io.h"
#include "amcik/solve.h"
#include "amcik/stats.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHOW_FRAMES 10
#define SHOW_RANGES 3

static int is_frame_line(const char *p, const char *end)
{
    while (p < end && (*p == ' ' || *p == '\t'))
        p++;
    if (p == end || !isdigit((unsigned char)*p))
        return 0;
    while (p < end && isdigit((unsigned char)*p))
        p++;
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
        p++;
    return p == end;
}

/* A skeleton whose bones are the lines of the first frame: every bone a child
 * of the root, with as many channels as values. */
static int infer_layout(amcik_skeleton *sk, const char *text, size_t len, const char *path)
{
    const char *p = text, *end = text + len;
    int in_frame = 0, n = 1;
    amcik_bone bones[256];
    memset(bones, 0, sizeof bones);
    strcpy(bones[0].name, "root");
    bones[0].parent = -1;
    strcpy(bones[0].axis_order, "XYZ");
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end;
        if (*p != '#' && *p != ':' && le > p) {
            if (is_frame_line(p, le)) {
                if (in_frame)
                    break;
                in_frame = 1;
            } else if (in_frame) {
                char name[AMCIK_NAME_MAX];
                int k = 0, vals = 0;
                const char *q = p;
                while (q < le && !isspace((unsigned char)*q) && k < AMCIK_NAME_MAX - 1)
                    name[k++] = *q++;
                name[k] = '\0';
                while (q < le) {
                    while (q < le && isspace((unsigned char)*q))
                        q++;
                    if (q < le)
                        vals++;
                    while (q < le && !isspace((unsigned char)*q))
                        q++;
                }
                amcik_bone *b = strcmp(name, "root") == 0 ? &bones[0] : (n < 256 ? &bones[n++] : NULL);
                if (!b || vals > AMCIK_MAX_DOF) {
                    amcik_error err;
                    amcik_fail(&err, AMCIK_E_DATA, path, 0, 0,
                               "cannot take the channel layout from bone '%s' (give -s SKEL.asf)", name);
                    return cli_report(&err);
                }
                if (b != &bones[0]) {
                    strcpy(b->name, name);
                    b->parent = 0;
                    b->direction[0] = 1;
                    strcpy(b->axis_order, "XYZ");
                }
                b->n_dof = vals;
                for (int d = 0; d < vals; d++) {
                    b->dof[d] = (unsigned char)(AMCIK_CH_RX + d % 3);
                    b->limits[d][0] = -HUGE_VAL;
                    b->limits[d][1] = HUGE_VAL;
                }
            }
        }
        p = le + 1;
    }
    amcik_skeleton_init(sk);
    sk->bones = malloc((size_t)n * sizeof *sk->bones);
    if (!sk->bones) {
        amcik_error err;
        amcik_fail(&err, AMCIK_E_NOMEM, path, 0, 0, "out of memory");
        return cli_report(&err);
    }
    memcpy(sk->bones, bones, (size_t)n * sizeof *sk->bones);
    sk->n_bones = n;
    amcik_error err;
    if (amcik_skeleton_finish(sk, path, &err) != AMCIK_OK)
        return cli_report(&err);
    return 0;
}

/* ---- The two clips ---------------------------------------------------- */

typedef struct clip {
    const char *path;
    char *text;                /* until parsed (the motion then owns it) */
    size_t len, map;           /* map: amcik_read_file_big()'s */
    int bvh;
    amcik_skeleton own;        /* a BVH clip's, an inferred layout, or a loaded ASF */
    const amcik_skeleton *sk;  /* own, or the other clip's */
    amcik_motion m;
} clip;

static void clip_init(clip *c, const char *path)
{
    memset(c, 0, sizeof *c);
    c->path = path;
    amcik_skeleton_init(&c->own);
    amcik_motion_init(&c->m);
}

static void clip_release(clip *c)
{
    amcik_read_free(c->text, c->map);
    amcik_motion_release(&c->m);
    amcik_skeleton_release(&c->own);
}

static int clip_read(clip *c)
{
    amcik_error err;
    amcik_error_clear(&err);
    if (amcik_read_file_big(c->path, &c->text, &c->len, &c->map, &err) != AMCIK_OK)
        return cli_report(&err);
    c->bvh = amcik_text_is_bvh(c->text, c->len) ||
             amcik_format_of_path(c->path) == AMCIK_FORMAT_BVH;
    return 0;
}

/* The motion of c on c->sk (a BVH clip: on its own skeleton). */
static int clip_parse(clip *c, int allow_truncated)
{
    char *text = c->text;
    c->text = NULL;
    if (!c->bvh)
        return cli_parse_motion(&c->m, c->sk, text, c->len, c->map, c->path, allow_truncated);
    amcik_error err;
    amcik_error_clear(&err);
    amcik_amc_read_options o = {cli_warn, NULL, 0, NULL, 0};
    if (amcik_bvh_parse_text(&c->own, &c->m, text, c->len, c->map, c->path, &o, &err) != AMCIK_OK)
        return cli_report(&err);
    c->sk = &c->own;
    return 0;
}

/* ---- Frames in common ------------------------------------------------- */

/* Which frames are compared: pairs (a[k], b[k]) of frame indices, and what
 * is left over on each side. */
typedef struct alignment {
    long n, *a, *b;
    long only[2];              /* frames missing on the other side: a difference */
    long between[2];           /* --align time: frames between the other's samples */
    long *only_idx[2];         /* their indices, for the report */
} alignment;

static void alignment_release(alignment *al)
{
    free(al->a);
    free(al->b);
    free(al->only_idx[0]);
    free(al->only_idx[1]);
}

static double frame_time(const amcik_motion *m, long f)
{
    return (double)(m->frame_number[f] - m->frame_number[0]) / amcik_motion_frame_rate(m);
}

/* Frame f of m (side s) has no partner: missing when outside the other
 * clip's span (its last sample covering one of its frame periods), else
 * merely between the other's samples. */
static void unmatched(alignment *al, int s, const amcik_motion *m, long f, const amcik_motion *o,
                      int by_time, double eps)
{
    if (by_time && o->n_frames > 0) {
        double t = frame_time(m, f), last = frame_time(o, o->n_frames - 1);
        if (t >= -eps && t < last + 1.0 / amcik_motion_frame_rate(o) - eps) {
            al->between[s]++;
            return;
        }
    }
    al->only_idx[s][al->only[s]++] = f;
}

static int align_frames(alignment *al, const amcik_motion *a, const amcik_motion *b, int by_time)
{
    memset(al, 0, sizeof *al);
    size_t na = (size_t)(a->n_frames > 0 ? a->n_frames : 1);
    size_t nb = (size_t)(b->n_frames > 0 ? b->n_frames : 1);
    al->a = malloc((na < nb ? na : nb) * sizeof *al->a);
    al->b = malloc((na < nb ? na : nb) * sizeof *al->b);
    al->only_idx[0] = malloc(na * sizeof *al->only_idx[0]);
    al->only_idx[1] = malloc(nb * sizeof *al->only_idx[1]);
    if (!al->a || !al->b || !al->only_idx[0] || !al->only_idx[1])
        return cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    /* Instants closer than a millionth of the shorter frame period are one. */
    double ra = amcik_motion_frame_rate(a), rb = amcik_motion_frame_rate(b);
    double eps = 1e-6 / (ra > rb ? ra : rb);
    long i = 0, j = 0;
    while (i < a->n_frames && j < b->n_frames) {
        int cmp;
        if (by_time) {
            double ta = frame_time(a, i), tb = frame_time(b, j);
            cmp = fabs(ta - tb) <= eps ? 0 : ta < tb ? -1 : 1;
        } else {
            cmp = a->frame_number[i] == b->frame_number[j] ? 0
                  : a->frame_number[i] < b->frame_number[j] ? -1 : 1;
        }
        if (cmp == 0) {
            al->a[al->n] = i++;
            al->b[al->n++] = j++;
        } else if (cmp < 0) {
            unmatched(al, 0, a, i++, b, by_time, eps);
        } else {
            unmatched(al, 1, b, j++, a, by_time, eps);
        }
    }
    while (i < a->n_frames)
        unmatched(al, 0, a, i++, b, by_time, eps);
    while (j < b->n_frames)
        unmatched(al, 1, b, j++, a, by_time, eps);
    return 0;
}

/* ---- Results ---------------------------------------------------------- */

/* The largest difference of one bone, and where. */
typedef struct bone_diff {
    int bone;                  /* A's bone index */
    int bone_b;                /* B's */
    double max;
    long pair;                 /* index into the alignment, -1 when none */
    int chan;                  /* channels: the dof of the largest */
    long beyond;               /* values (or frames) beyond the tolerance */
} bone_diff;

typedef struct diff_result {
    long values, frames;       /* channels: differing values, and frames holding one */
    double worst;
    long worst_pair;
    int worst_chan;
    int angle_converted;       /* B's angles were turned into A's unit */
    bone_diff *chan_bones;     /* n_bones of A: per bone, channels */
    long pos_diffs;            /* positions: (frame, bone) beyond the tolerance */
    int n_pos_bones;
    bone_diff *pos_bones;      /* the bones compared by position */
    int only_bones[2];         /* bones of one skeleton without a namesake in the other */
} diff_result;

static void result_release(diff_result *r)
{
    free(r->chan_bones);
    free(r->pos_bones);
}

static int by_difference(const void *x, const void *y)
{
    const bone_diff *a = x, *b = y;
    if (a->max != b->max)
        return a->max < b->max ? 1 : -1;
    return (a->bone > b->bone) - (a->bone < b->bone);
}

static void channel_label(const amcik_skeleton *sk, int inferred, int c, char *buf, size_t n)
{
    for (int b = 0; b < sk->n_bones; b++) {
        const amcik_bone *bn = &sk->bones[b];
        if (c < bn->chan_offset || c >= bn->chan_offset + bn->n_dof)
            continue;
        int k = c - bn->chan_offset;
        if (inferred)
            snprintf(buf, n, "%s #%d", bn->name, k + 1);
        else
            snprintf(buf, n, "%s %s", bn->name, amcik_channel_name(bn->dof[k]));
        return;
    }
    snprintf(buf, n, "channel %d", c);
}

/* Only the dof's label: "rx", or "#2" for an inferred layout. */
static void dof_label(const amcik_skeleton *sk, int inferred, int b, int k, char *buf, size_t n)
{
    if (inferred)
        snprintf(buf, n, "#%d", k + 1);
    else
        snprintf(buf, n, "%s", amcik_channel_name(sk->bones[b].dof[k]));
}

/* "frame 12", or "frame 24 (B 12)" when the pair's numbers differ. */
static void where(char *buf, size_t n, const alignment *al, const amcik_motion *a,
                  const amcik_motion *b, long pair)
{
    long fa = a->frame_number[al->a[pair]], fb = b->frame_number[al->b[pair]];
    if (fa == fb)
        snprintf(buf, n, "frame %ld", fa);
    else
        snprintf(buf, n, "frame %ld (B %ld)", fa, fb);
}

/* Channels over the common frames.  B's rotation channels are turned into
 * A's angle unit when the files differ.  The first differing frames are
 * shown on fp (NULL: not shown). */
static int compare_channels(FILE *fp, const amcik_skeleton *sk, int inferred, const amcik_motion *a,
                            const amcik_motion *b, const alignment *al, double tol, diff_result *r)
{
    double conv = amcik_motion_angle_scale(b) / amcik_motion_angle_scale(a);
    r->angle_converted = a->angle_rad != b->angle_rad;
    r->chan_bones = calloc((size_t)sk->n_bones, sizeof *r->chan_bones);
    if (!r->chan_bones)
        return cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    for (int bn = 0; bn < sk->n_bones; bn++) {
        r->chan_bones[bn].bone = r->chan_bones[bn].bone_b = bn;
        r->chan_bones[bn].pair = -1;
    }
    r->worst_pair = -1;
    for (long k = 0; k < al->n; k++) {
        const double *va = amcik_motion_frame(a, al->a[k]), *vb = amcik_motion_frame(b, al->b[k]);
        long here = 0;
        double fw = 0, fva = 0, fvb = 0;
        int fc = 0;
        for (int bn = 0; bn < sk->n_bones; bn++) {
            const amcik_bone *bone = &sk->bones[bn];
            bone_diff *bd = &r->chan_bones[bn];
            for (int d = 0; d < bone->n_dof; d++) {
                int c = bone->chan_offset + d;
                double y = bone->dof[d] >= AMCIK_CH_RX && bone->dof[d] <= AMCIK_CH_RZ
                               ? vb[c] * conv : vb[c];
                double diff = fabs(va[c] - y);
                if (!(diff <= tol)) {
                    here++;
                    bd->beyond++;
                    if (diff > fw) {
                        fw = diff;
                        fc = c;
                        fva = va[c];
                        fvb = y;
                    }
                }
                if (bd->pair < 0 || diff > bd->max) {
                    bd->max = diff;
                    bd->pair = k;
                    bd->chan = d;
                }
                if (r->worst_pair < 0 || diff > r->worst) {
                    r->worst = diff;
                    r->worst_pair = k;
                    r->worst_chan = c;
                }
            }
        }
        if (!here)
            continue;
        if (fp && r->frames < SHOW_FRAMES) {
            char label[AMCIK_NAME_MAX + 16], at[64];
            channel_label(sk, inferred, fc, label, sizeof label);
            where(at, sizeof at, al, a, b, k);
            fprintf(fp, "%s: %ld value%s differ; largest %s: %.10g vs %.10g (%.3g)\n", at, here,
                    here == 1 ? "" : "s", label, fva, fvb, fw);
        }
        r->values += here;
        r->frames++;
    }
    return 0;
}

/* How positions are measured: B's converted to A's file units (kb), the
 * tolerance in those units, figures reported in unit u of the reference
 * skeleton (length_unit). */
typedef struct pos_units {
    double kb, tol, length_unit;
    amcik_unit u;
    double scale_a;            /* --scale: A's positions times this */
} pos_units;

static double shown(const pos_units *pu, double x)
{
    return amcik_unit_from_file(x, pu->u, pu->length_unit);
}

static int compare_positions(const clip *A, const clip *B, const alignment *al,
                             const pos_units *pu, diff_result *r)
{
    const amcik_skeleton *ska = A->sk, *skb = B->sk;
    const amcik_motion *a = &A->m, *b = &B->m;
    amcik_pose pa, pb;
    amcik_error err;
    amcik_error_clear(&err);
    r->pos_bones = calloc((size_t)ska->n_bones, sizeof *r->pos_bones);
    if (!r->pos_bones)
        return cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    for (int bn = 0; bn < ska->n_bones; bn++) {
        int ob = ska == skb ? bn : amcik_skeleton_find_bone(skb, ska->bones[bn].name);
        if (ob < 0) {
            r->only_bones[0]++;
            continue;
        }
        bone_diff *bd = &r->pos_bones[r->n_pos_bones++];
        bd->bone = bn;
        bd->bone_b = ob;
        bd->pair = -1;
    }
    r->only_bones[1] = skb->n_bones - r->n_pos_bones;
    if (r->n_pos_bones == 0) {
        amcik_fail(&err, AMCIK_E_DATA, NULL, 0, 0, "the skeletons of '%s' and '%s' have no bone "
                   "name in common (positions are compared by bone name)", A->path, B->path);
        return cli_report(&err);
    }
    if (amcik_pose_init(&pa, ska, &err) != AMCIK_OK)
        return cli_report(&err);
    if (amcik_pose_init(&pb, skb, &err) != AMCIK_OK) {
        amcik_pose_release(&pa);
        return cli_report(&err);
    }
    double sa = amcik_motion_angle_scale(a), sb = amcik_motion_angle_scale(b);
    for (long k = 0; k < al->n; k++) {
        amcik_fk(ska, amcik_motion_frame(a, al->a[k]), sa, &pa);
        amcik_fk(skb, amcik_motion_frame(b, al->b[k]), sb, &pb);
        for (int i = 0; i < r->n_pos_bones; i++) {
            bone_diff *bd = &r->pos_bones[i];
            const double *ea = pa.end + 3 * bd->bone, *eb = pb.end + 3 * bd->bone_b;
            const double p[3] = {ea[0] * pu->scale_a, ea[1] * pu->scale_a, ea[2] * pu->scale_a};
            const double q[3] = {eb[0] * pu->kb, eb[1] * pu->kb, eb[2] * pu->kb};
            double d = amcik_distance3(p, q);
            if (!(d <= pu->tol)) {
                r->pos_diffs++;
                bd->beyond++;
            }
            if (bd->pair < 0 || d > bd->max) {
                bd->max = d;
                bd->pair = k;
            }
        }
    }
    amcik_pose_release(&pa);
    amcik_pose_release(&pb);
    return 0;
}

/* ---- Reports ---------------------------------------------------------- */

typedef struct diff_setup {
    const clip *A, *B;
    int by_time, channels, positions, inferred;
    double tol, pos_tol;       /* as given: pos_tol in units */
    pos_units pu;
} diff_setup;

/* The frames of side s missing on the other, as at most SHOW_RANGES
 * ranges of frame numbers. */
static void only_ranges(FILE *fp, const alignment *al, int s, const amcik_motion *m)
{
    long n = al->only[s], shown_ranges = 0;
    for (long i = 0; i < n;) {
        long j = i;
        while (j + 1 < n && al->only_idx[s][j + 1] == al->only_idx[s][j] + 1)
            j++;
        if (shown_ranges++ == SHOW_RANGES) {
            fputs(", ...", fp);
            break;
        }
        long f0 = m->frame_number[al->only_idx[s][i]], f1 = m->frame_number[al->only_idx[s][j]];
        fprintf(fp, "%s%ld", shown_ranges > 1 ? ", " : " (frames ", f0);
        if (f1 != f0)
            fprintf(fp, "-%ld", f1);
        i = j + 1;
    }
    if (n)
        fputc(')', fp);
}

static void text_frames(FILE *fp, const diff_setup *ds, const alignment *al)
{
    const amcik_motion *a = &ds->A->m, *b = &ds->B->m;
    if (!ds->by_time && !al->only[0] && !al->only[1])
        return;
    if (ds->by_time)
        fprintf(fp, "frames: %ld in common (by time: A at %g, B at %g frames per second)", al->n,
                amcik_motion_frame_rate(a), amcik_motion_frame_rate(b));
    else
        fprintf(fp, "frames: %ld in common (by frame number)", al->n);
    fprintf(fp, "; %ld only in A", al->only[0]);
    only_ranges(fp, al, 0, a);
    fprintf(fp, ", %ld only in B", al->only[1]);
    only_ranges(fp, al, 1, b);
    if (al->between[0] || al->between[1])
        fprintf(fp, "; between the other's samples: %ld of A, %ld of B", al->between[0],
                al->between[1]);
    fputc('\n', fp);
}

static void text_channels(FILE *fp, const diff_setup *ds, const alignment *al,
                          const diff_result *r)
{
    const amcik_skeleton *sk = ds->A->sk;
    const amcik_motion *a = &ds->A->m, *b = &ds->B->m;
    char label[AMCIK_NAME_MAX + 16], at[64];
    if (r->angle_converted)
        fprintf(fp, "note: B's angles are in %s; they are compared in A's %s\n",
                b->angle_rad ? "radians" : "degrees", a->angle_rad ? "radians" : "degrees");
    if (!r->values) {
        fprintf(fp, "motions agree within %g on every channel of %ld frames (largest difference "
                    "%.3g)\n", ds->tol, al->n, r->worst);
        return;
    }
    channel_label(sk, ds->inferred, r->worst_chan, label, sizeof label);
    where(at, sizeof at, al, a, b, r->worst_pair);
    fprintf(fp, "%ld value%s differ in %ld of %ld frames (tolerance %g); largest difference %.6g "
                "at %s, %s\n", r->values, r->values == 1 ? "" : "s", r->frames, al->n, ds->tol,
            r->worst, at, label);
    bone_diff *sorted = malloc((size_t)sk->n_bones * sizeof *sorted);
    if (!sorted)
        return;
    memcpy(sorted, r->chan_bones, (size_t)sk->n_bones * sizeof *sorted);
    qsort(sorted, (size_t)sk->n_bones, sizeof *sorted, by_difference);
    for (int i = 0; i < sk->n_bones && sorted[i].beyond; i++) {
        char dof[16];
        dof_label(sk, ds->inferred, sorted[i].bone, sorted[i].chan, dof, sizeof dof);
        where(at, sizeof at, al, a, b, sorted[i].pair);
        fprintf(fp, "  %s: %.6g at %s (%s); %ld value%s beyond the tolerance\n",
                sk->bones[sorted[i].bone].name, sorted[i].max, at, dof, sorted[i].beyond,
                sorted[i].beyond == 1 ? "" : "s");
    }
    free(sorted);
}

static void text_positions(FILE *fp, const diff_setup *ds, const alignment *al,
                           diff_result *r)
{
    const amcik_skeleton *sk = ds->A->sk;
    const amcik_motion *a = &ds->A->m, *b = &ds->B->m;
    const pos_units *pu = &ds->pu;
    char unit[16] = "", at[64] = "";
    if (pu->u != AMCIK_UNIT_FILE)
        snprintf(unit, sizeof unit, " %s", amcik_unit_name(pu->u));
    qsort(r->pos_bones, (size_t)r->n_pos_bones, sizeof *r->pos_bones, by_difference);
    const bone_diff *w = &r->pos_bones[0];
    if (r->only_bones[0] || r->only_bones[1])
        fprintf(fp, "positions: %d bones compared by name; %d only in A's skeleton, %d only in "
                    "B's\n", r->n_pos_bones, r->only_bones[0], r->only_bones[1]);
    if (w->max == 0) {
        fprintf(fp, "positions: every bone position is the same in both motions\n");
        return;
    }
    if (w->pair >= 0)
        where(at, sizeof at, al, a, b, w->pair);
    if (!r->pos_diffs) {
        fprintf(fp, "positions: every bone is within %g%s (largest difference %.3g%s at %s, "
                    "%s)\n", ds->pos_tol, unit, shown(pu, w->max), unit, at,
                sk->bones[w->bone].name);
        return;
    }
    fprintf(fp, "positions: %ld bone position%s differ by more than %g%s; largest %.6g%s at %s, "
                "%s\n", r->pos_diffs, r->pos_diffs == 1 ? "" : "s", ds->pos_tol, unit,
            shown(pu, w->max), unit, at, sk->bones[w->bone].name);
    for (int i = 0; i < r->n_pos_bones && r->pos_bones[i].beyond; i++) {
        where(at, sizeof at, al, a, b, r->pos_bones[i].pair);
        fprintf(fp, "  %s: %.6g%s at %s; %ld frame%s beyond the tolerance\n",
                sk->bones[r->pos_bones[i].bone].name, shown(pu, r->pos_bones[i].max), unit, at,
                r->pos_bones[i].beyond, r->pos_bones[i].beyond == 1 ? "" : "s");
    }
}

static void json_where(FILE *fp, const alignment *al, const amcik_motion *a,
                       const amcik_motion *b, long pair)
{
    if (pair < 0) {
        fputs("\"frame\": null, \"frame_b\": null", fp);
        return;
    }
    fprintf(fp, "\"frame\": %ld, \"frame_b\": %ld", a->frame_number[al->a[pair]],
            b->frame_number[al->b[pair]]);
}

/* The frames of side s missing on the other, as [first, last] ranges. */
static void json_only(FILE *fp, const alignment *al, int s, const amcik_motion *m)
{
    long n = al->only[s];
    fputc('[', fp);
    for (long i = 0; i < n;) {
        long j = i;
        while (j + 1 < n && al->only_idx[s][j + 1] == al->only_idx[s][j] + 1)
            j++;
        fprintf(fp, "%s[%ld, %ld]", i ? ", " : "", m->frame_number[al->only_idx[s][i]],
                m->frame_number[al->only_idx[s][j]]);
        i = j + 1;
    }
    fputc(']', fp);
}

static void json_report(FILE *fp, const diff_setup *ds, const alignment *al, diff_result *r,
                        int differ)
{
    const amcik_skeleton *sk = ds->A->sk;
    const amcik_motion *a = &ds->A->m, *b = &ds->B->m;
    fputs("{\n  \"a\": ", fp);
    amcik_json_string(fp, ds->A->path);
    fputs(", \"b\": ", fp);
    amcik_json_string(fp, ds->B->path);
    fprintf(fp, ",\n  \"same\": %s,\n  \"align\": \"%s\",\n", differ ? "false" : "true",
            ds->by_time ? "time" : "number");
    fprintf(fp, "  \"frames\": {\"a\": %ld, \"b\": %ld, \"common\": %ld, \"only_a\": %ld, "
                "\"only_b\": %ld, \"only_a_ranges\": ", a->n_frames, b->n_frames, al->n,
            al->only[0], al->only[1]);
    json_only(fp, al, 0, a);
    fputs(", \"only_b_ranges\": ", fp);
    json_only(fp, al, 1, b);
    fprintf(fp, ", \"between_a\": %ld, \"between_b\": %ld, \"rate_a\": ", al->between[0],
            al->between[1]);
    amcik_json_number(fp, amcik_motion_frame_rate(a), 10);
    fputs(", \"rate_b\": ", fp);
    amcik_json_number(fp, amcik_motion_frame_rate(b), 10);
    fputs("},\n  \"channels\": ", fp);
    if (!ds->channels) {
        fputs("null", fp);
    } else {
        fputs("{\"tolerance\": ", fp);
        amcik_json_number(fp, ds->tol, 10);
        fprintf(fp, ", \"values_differ\": %ld, \"frames_differ\": %ld, \"max\": ", r->values,
                r->frames);
        amcik_json_number(fp, r->worst, 10);
        fputs(", ", fp);
        json_where(fp, al, a, b, r->worst_pair);
        fprintf(fp, ", \"b_angles_converted\": %s,\n    \"bones\": [",
                r->angle_converted ? "true" : "false");
        qsort(r->chan_bones, (size_t)sk->n_bones, sizeof *r->chan_bones, by_difference);
        int first = 1;
        for (int i = 0; i < sk->n_bones; i++) {
            const bone_diff *bd = &r->chan_bones[i];
            if (sk->bones[bd->bone].n_dof == 0)
                continue;
            char dof[16];
            dof_label(sk, ds->inferred, bd->bone, bd->chan, dof, sizeof dof);
            fputs(first ? "\n      {\"bone\": " : ",\n      {\"bone\": ", fp);
            first = 0;
            amcik_json_string(fp, sk->bones[bd->bone].name);
            fputs(", \"max\": ", fp);
            amcik_json_number(fp, bd->max, 10);
            fputs(", ", fp);
            json_where(fp, al, a, b, bd->pair);
            fputs(", \"channel\": ", fp);
            if (bd->pair < 0)
                fputs("null", fp);
            else
                amcik_json_string(fp, dof);
            fprintf(fp, ", \"beyond\": %ld}", bd->beyond);
        }
        fputs(first ? "]}" : "\n    ]}", fp);
    }
    fputs(",\n  \"positions\": ", fp);
    if (!ds->positions) {
        fputs("null\n}\n", fp);
        return;
    }
    const pos_units *pu = &ds->pu;
    fprintf(fp, "{\"units\": \"%s\", \"tolerance\": ", amcik_unit_name(pu->u));
    amcik_json_number(fp, ds->pos_tol, 10);
    fprintf(fp, ", \"bones_compared\": %d, \"bones_only_a\": %d, \"bones_only_b\": %d, "
                "\"differ\": %ld,\n    \"bones\": [", r->n_pos_bones, r->only_bones[0],
            r->only_bones[1], r->pos_diffs);
    qsort(r->pos_bones, (size_t)r->n_pos_bones, sizeof *r->pos_bones, by_difference);
    for (int i = 0; i < r->n_pos_bones; i++) {
        const bone_diff *bd = &r->pos_bones[i];
        fputs(i ? ",\n      {\"bone\": " : "\n      {\"bone\": ", fp);
        amcik_json_string(fp, sk->bones[bd->bone].name);
        fputs(", \"max\": ", fp);
        amcik_json_number(fp, shown(pu, bd->max), 10);
        fputs(", ", fp);
        json_where(fp, al, a, b, bd->pair);
        fprintf(fp, ", \"beyond\": %ld}", bd->beyond);
    }
    fputs(r->n_pos_bones ? "\n    ]}\n}\n" : "]}\n}\n", fp);
}

/* ---- The command ------------------------------------------------------ */

/* The skeletons of the two clips: a BVH clip's own, an AMC clip's from -s
 * (A; B too unless -s2), the inferred layout when neither is given. */
static int load_skeletons(clip *A, clip *B, const char *skel, const char *skel2, int positions)
{
    const cli_cmd *cmd = &cli_cmd_diff;
    if (B->bvh && skel2)
        return cli_usage_error(cmd, "-s2: B '%s' is a BVH file, which carries its skeleton",
                               B->path);
    if (A->bvh && (B->bvh || skel2) && skel)
        return cli_usage_error(cmd, "-s: %s a BVH file, which carries its skeleton",
                               B->bvh ? "both motions are" : "A is");
    if (!A->bvh && !skel && (skel2 || B->bvh))
        return cli_usage_error(cmd, "A '%s' needs its skeleton: give -s SKEL.asf", A->path);
    if (!A->bvh && !skel && positions)
        return cli_usage_error(cmd, "--positions needs -s SKEL.asf");
    int rc = 0;
    if (!A->bvh) {
        rc = skel ? cli_load_skeleton(&A->own, skel) : infer_layout(&A->own, A->text, A->len, A->path);
        A->sk = &A->own;
    }
    if (!rc && !B->bvh) {
        if (skel2 && (!skel || strcmp(skel2, skel) != 0)) {
            rc = cli_load_skeleton(&B->own, skel2);
            B->sk = &B->own;
        } else if (A->bvh && !skel) {
            rc = cli_usage_error(cmd, "B '%s' needs its skeleton: give -s2 SKEL.asf", B->path);
        } else if (A->bvh) {
            rc = cli_load_skeleton(&B->own, skel);
            B->sk = &B->own;
        } else {
            B->sk = A->sk;
        }
    }
    return rc;
}

/* argv with the spelling -s2 turned into --skeleton2 (cli_parse reads
 * "-s2" as -s with the value 2). */
static char **spell_s2(int argc, char **argv)
{
    char **v = malloc(((size_t)argc + 1) * sizeof *v);
    if (!v)
        return NULL;
    for (int i = 0; i < argc; i++)
        v[i] = strcmp(argv[i], "-s2") == 0 ? (char *)"--skeleton2" : argv[i];
    v[argc] = NULL;
    return v;
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *skel2 = NULL, *tol_text = NULL, *pos_tol_text = NULL;
    const char *align = "number", *format = "text", *units_text = NULL, *scale_text = NULL;
    int positions = 0, allow_truncated = 0;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},
        {"skeleton2", 0, &skel2, NULL},
        {"tol", 0, &tol_text, NULL},
        {"pos-tol", 0, &pos_tol_text, NULL},
        {"positions", 0, NULL, &positions},
        {"align", 0, &align, NULL},
        {"units", 0, &units_text, NULL},
        {"scale", 0, &scale_text, NULL},
        {"format", 0, &format, NULL},
        CLI_OPT_ALLOW_TRUNCATED(&allow_truncated),
    };
    const cli_cmd *cmd = &cli_cmd_diff;
    const char *pos[2];
    int n_pos;
    char **args = spell_s2(argc, argv);
    if (!args)
        return cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    int rc = cli_parse(cmd, argc, args, opts, (int)(sizeof opts / sizeof opts[0]), pos, 2, &n_pos);
    free(args);
    if (rc)
        return rc;
    if (n_pos != 2)
        return cli_usage_error(cmd, "needs two motions, A and B");
    int by_time = strcmp(align, "time") == 0, json = strcmp(format, "json") == 0;
    if (!by_time && strcmp(align, "number") != 0)
        return cli_usage_error(cmd, "--align must be number or time, not '%s'", align);
    if (!json && strcmp(format, "text") != 0)
        return cli_usage_error(cmd, "--format must be text or json, not '%s'", format);
    double tol = 1e-6, pos_tol;
    if (tol_text && (rc = cli_double(cmd, "--tol", tol_text, &tol)))
        return rc;
    if (tol < 0)
        return cli_usage_error(cmd, "--tol must not be negative");
    pos_tol = tol;
    if (pos_tol_text && (rc = cli_double(cmd, "--pos-tol", pos_tol_text, &pos_tol)))
        return rc;
    if (pos_tol < 0)
        return cli_usage_error(cmd, "--pos-tol must not be negative");
    amcik_unit units = AMCIK_UNIT_FILE;
    if (units_text && (rc = cli_units(cmd, "--units", units_text, &units)))
        return rc;
    double scale = 1.0;
    if (scale_text && (rc = cli_double(cmd, "--scale", scale_text, &scale)))
        return rc;
    if (!(scale > 0))
        return cli_usage_error(cmd, "--scale must be greater than 0");
    if ((units_text || pos_tol_text || scale_text) && !positions)
        return cli_usage_error(cmd, "%s applies to --positions",
                               units_text ? "--units" : pos_tol_text ? "--pos-tol" : "--scale");

    clip A, B;
    clip_init(&A, pos[0]);
    clip_init(&B, pos[1]);
    amcik_outset set;
    FILE *out = NULL;
    alignment al;
    diff_result r;
    memset(&al, 0, sizeof al);
    memset(&r, 0, sizeof r);
    cli_outputs_begin(&set);
    rc = cli_input(cmd, &set, "A", pos[0]);
    if (!rc)
        rc = cli_input(cmd, &set, "B", pos[1]);
    if (!rc)
        rc = cli_input(cmd, &set, "-s", skel);
    if (!rc && (!skel || !skel2 || strcmp(skel, skel2) != 0))
        rc = cli_input(cmd, &set, "-s2", skel2);
    if (!rc && !cli_quiet)
        rc = cli_output(cmd, &set, "stdout", "-", &out);
    if (!rc)
        rc = clip_read(&A);
    if (!rc)
        rc = clip_read(&B);
    if (!rc)
        rc = load_skeletons(&A, &B, skel, skel2, positions);
    if (!rc) {
        rc = clip_parse(&A, allow_truncated);
        int rb = clip_parse(&B, allow_truncated);
        rc = rc ? rc : rb;
    }
    char why[256] = "";
    int same_sk = !rc && (A.sk == B.sk || amcik_skeleton_same(A.sk, B.sk, 1e-12, why, sizeof why));
    if (!rc && !same_sk && !positions)
        rc = cli_usage_error(cmd, "A and B are on different skeletons (%s); compare their bone "
                                  "positions with --positions", why);
    diff_setup ds = {&A, &B, by_time, same_sk, positions, A.sk == &A.own && !skel && !A.bvh,
                     tol, pos_tol, {1.0, pos_tol, 1.0, units, scale}};
    if (!rc && positions) {
        /* Lengths in the reference skeleton's file units: A's, or B's when
         * A cannot say its unit. */
        const amcik_skeleton *ref = A.sk->length_unit_unknown ? B.sk : A.sk;
        if (!A.sk->length_unit_unknown && !B.sk->length_unit_unknown)
            ds.pu.kb = A.sk->length_unit / B.sk->length_unit;
        ds.pu.length_unit = ref->length_unit;
        rc = cli_units_known(cmd, "--units", units, ref, ref == A.sk ? A.path : B.path);
        ds.pu.tol = amcik_unit_to_file(pos_tol, units, ref->length_unit);
    }
    if (!rc)
        rc = align_frames(&al, &A.m, &B.m, by_time);
    if (!rc && out && !json)
        text_frames(out, &ds, &al);
    if (!rc && same_sk)
        rc = compare_channels(json ? NULL : out, A.sk, ds.inferred, &A.m, &B.m, &al, tol, &r);
    if (!rc && positions)
        rc = compare_positions(&A, &B, &al, &ds.pu, &r);
    if (!rc) {
        int differ = r.values || r.pos_diffs || al.only[0] || al.only[1];
        if (out && json) {
            json_report(out, &ds, &al, &r, differ);
        } else if (out) {
            if (same_sk)
                text_channels(out, &ds, &al, &r);
            if (positions)
                text_positions(out, &ds, &al, &r);
        }
        rc = differ ? EXIT_DIFFERENT : EXIT_OK;
    }
    /* 1 (the motions differ) is a result, and the report of it an output. */
    int differ = rc == EXIT_DIFFERENT;
    rc = cli_outputs_end(&set, differ ? 0 : rc);
    if (!rc && differ)
        rc = EXIT_DIFFERENT;
    result_release(&r);
    alignment_release(&al);
    clip_release(&A);
    clip_release(&B);
    return rc;
}

const cli_cmd cli_cmd_diff = {
    "diff", run, "compare two motions: channels, bone positions, frames in common",
    "Usage: amcik diff A B [-s SKEL.asf] [-s2 SKEL_B.asf] [--tol 1e-6] [--positions]\n"
    "                  [--pos-tol X] [--units file|m|cm|mm|in] [--scale X]\n"
    "                  [--align number|time]\n"
    "                  [--format text|json] [-q]\n"
    "\n"
    "Compares two clips (AMC, or BVH, which carries its skeleton) over the frames\n"
    "both have: the same frame number, or with --align time the same instant (each\n"
    "clip's time is (frame - its first frame) / its frame rate).  Prints the first\n"
    "differing frames, a summary (how many values differ, the largest difference\n"
    "and where), and a line per differing bone, largest first; with --positions\n"
    "the same for bone end positions by FK.  Frames only one side has are counted\n"
    "and named.  On two skeletons (-s and -s2, or a BVH clip) the bones of the same\n"
    "name are compared by position (--positions), lengths converted between the\n"
    "skeletons' units; a retarget is compared with its source this way.\n"
    "Exits 0 when everything is within the tolerance, 1 when something differs or\n"
    "frames are missing on one side (a frame between the other clip's samples\n"
    "under --align time is not missing), 2 on a usage error, 3 on bad input.\n"
    "Without any skeleton the channel layout comes from A's first frame.  With -q\n"
    "nothing is printed: the exit status tells.\n"
    "\n"
    "  -s, --skeleton FILE   the ASF skeleton of the AMC motions (needed for --positions)\n"
    "      -s2, --skeleton2 FILE\n"
    "                        B's own ASF skeleton, when it is not A's\n"
    "      --tol X           absolute tolerance (default 1e-6): channels in the files'\n"
    "                        own units, positions in --units\n"
    "      --positions       compare bone end positions by FK (bones by name)\n"
    "      --pos-tol X       the tolerance of positions (default: --tol), in --units\n"
    "      --scale X         multiply A's positions by X first (a retarget's root scale,\n"
    "                        from its header: how closely it follows the scaled source)\n"
    "      --units U         unit of position tolerances and figures: file (default:\n"
    "                        A's skeleton's own), m, cm, mm or in\n"
    "      --align HOW       number (default): frames of the same number; time: of the\n"
    "                        same instant, at each clip's frame rate\n"
    "      --format FMT      text (default) or json (every bone, sorted, for machines)\n"
    "  -q, --quiet           print nothing (and no warnings); only the exit status\n"
    CLI_HELP_ALLOW_TRUNCATED,
};
