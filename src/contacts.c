/*
 * contacts.c - foot contact detection (contacts.h): per foot point, a
 * speed and a height test with hysteresis and a minimum length, the
 * thresholds either given or taken from the clip's own statistics.  This is
 * the detection step of footskate cleanup (Kovar, Schreiner & Gleicher,
 * SCA 2002), who mark the frames where a foot should be planted before
 * enforcing them with IK; retarget.c turns the contacts into pins.
 *
 * Why these statistics (contacts.h gives the formulas): a walking, running
 * or dancing foot alternates between resting (speeds near the capture's
 * noise) and moving (speeds of the swing), so the geometric mean of a low and
 * a high percentile falls between the two populations whatever the frame
 * rate or the length unit; the floor is taken over the slow frames only,
 * where the foot is planted or nearly so; the height test only rejects a
 * foot that is slow but lifted (held in the air, or at the top of a kick).
 * Real captures are not flat: a walk that climbs, a jump onto a step.  The
 * height threshold is therefore generous and the speed test does the work.
 * The hysteresis forgives one frame only: a classic Schmitt band (stay in
 * while below 1.5 x the thresholds) let a running toe stay "planted" for
 * three or four frames of lift-off, and holding it there cost the retarget
 * ankle steps of 9 degrees a frame on subject-a's running clip.
 *
 * Not done here: heel/toe roll (each point is tested alone) and the frame
 * rate (speeds are per frame).
 */
#include "amcik/contacts.h"
#include "amcik/fk.h"
#include "amcik/retarget.h"
#include "amcik/stats.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void amcik_contact_params_default(amcik_contact_params *p)
{
    memset(p, 0, sizeof *p);
    p->floor_auto = p->height_auto = p->speed_auto = 1;
    p->min_frames = 4;
}

void amcik_contact_params_from_script(amcik_contact_params *p, const amcik_retarget *r)
{
    amcik_contact_params_default(p);
    p->floor_auto = r->floor_auto;
    p->height_auto = r->height_auto;
    p->speed_auto = r->speed_auto;
    p->floor = r->floor;
    p->height = r->height;
    p->speed = r->speed;
    p->min_frames = r->min_frames;
}

void amcik_contact_params_from_thresholds(amcik_contact_params *p,
                                          const amcik_contact_thresholds *t)
{
    amcik_contact_params_default(p);
    p->floor_auto = t->floor_auto;
    p->height_auto = t->height_auto;
    p->speed_auto = t->speed_auto;
    p->floor = t->floor;
    p->height = t->height;
    p->speed = t->speed;
    p->min_frames = t->min_frames;
}

void amcik_contacts_init(amcik_contacts *c)
{
    memset(c, 0, sizeof *c);
}

void amcik_contacts_release(amcik_contacts *c)
{
    if (!c)
        return;
    free(c->feet);
    free(c->c);
    free(c->in_contact);
    amcik_contacts_init(c);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Nearest-rank percentile of v[0..n) (n >= 1), sorting it in place. */
static double percentile(double *v, long n, double q)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    long k = (long)floor(q * (double)(n - 1) + 0.5);
    return v[k < 0 ? 0 : (k >= n ? n - 1 : k)];
}

double amcik_skate(const double *pos, int n_feet, int i, long first, long last)
{
    double sum = 0;
    for (long f = first + 1; f <= last; f++) {
        const double *a = pos + 3 * ((size_t)(f - 1) * n_feet + i), *b = pos + 3 * ((size_t)f * n_feet + i);
        sum += hypot(b[0] - a[0], b[2] - a[2]);
    }
    return sum;
}

/* Speed of point i in frame f: central difference, one-sided at the ends. */
static double speed_at(const double *pos, long n, int n_feet, int i, long f)
{
    long a = f > 0 ? f - 1 : 0, b = f + 1 < n ? f + 1 : n - 1;
    if (a == b)
        return 0;
    const double *p = pos + 3 * ((size_t)a * n_feet + i), *q = pos + 3 * ((size_t)b * n_feet + i);
    double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
    return sqrt(dx * dx + dy * dy + dz * dz) / (double)(b - a);
}

/* The speed threshold of foot i (contacts.h) from its speeds v; work holds n doubles. */
static double speed_threshold(const double *v, long n, double *work)
{
    memcpy(work, v, (size_t)n * sizeof *work);
    double p10 = percentile(work, n, 0.10), p90 = percentile(work, n, 0.90);
    double s = fmax(sqrt(p10 * p90), p90 / 10);
    return s > 0 ? s : DBL_MIN;   /* a point that never moves: every frame is slow */
}

/* P5 of foot i's heights over its slow frames (all frames when none is slow). */
static double foot_floor(const double *pos, long n, int n_feet, int i, const double *v,
                         double speed, double *work)
{
    long k = 0;
    for (long f = 0; f < n; f++)
        if (v[f] < speed)
            work[k++] = pos[3 * ((size_t)f * n_feet + i) + 1];
    if (k == 0)
        for (long f = 0; f < n; f++)
            work[k++] = pos[3 * ((size_t)f * n_feet + i) + 1];
    return percentile(work, k, 0.05);
}

static double height_threshold(const double *pos, long n, int n_feet, int i, double floor_y,
                               double body, double *work)
{
    for (long f = 0; f < n; f++)
        work[f] = pos[3 * ((size_t)f * n_feet + i) + 1];
    double h = fmax((percentile(work, n, 0.95) - floor_y) / 2, body / 20);
    return h > 0 ? h : DBL_MIN;
}

static int add_contact(amcik_contacts *out, int *cap, int foot, long first, long last,
                       const double *pos, int n_feet)
{
    if (out->n == *cap) {
        int nc = *cap ? 2 * *cap : 16;
        amcik_contact *c = realloc(out->c, (size_t)nc * sizeof *c);
        if (!c)
            return -1;
        out->c = c;
        *cap = nc;
    }
    amcik_contact *c = &out->c[out->n++];
    c->foot = foot;
    c->first = first;
    c->last = last;
    memset(c->mean, 0, sizeof c->mean);
    for (long f = first; f <= last; f++)
        for (int k = 0; k < 3; k++)
            c->mean[k] += pos[3 * ((size_t)f * n_feet + foot) + k];
    for (int k = 0; k < 3; k++)
        c->mean[k] /= (double)(last - first + 1);
    c->skate = amcik_skate(pos, n_feet, foot, first, last);
    out->feet[foot].frames += last - first + 1;
    out->feet[foot].skate += c->skate;
    for (long f = first; f <= last; f++)
        out->in_contact[(size_t)f * n_feet + foot] = 1;
    return 0;
}

int amcik_contacts_find(amcik_contacts *out, const double *pos, long n_frames, int n_feet,
                        const amcik_contact_params *p, amcik_error *err)
{
    amcik_contacts_init(out);
    if (p->min_frames < 1 || (!p->height_auto && !(p->height > 0)) ||
        (!p->speed_auto && !(p->speed > 0)) || (!p->floor_auto && !isfinite(p->floor)))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "contact thresholds: height and speed must be positive, min_frames at least 1");
    size_t n1 = (size_t)(n_frames > 0 ? n_frames : 1);
    out->n_frames = n_frames;
    out->n_feet = n_feet;
    out->feet = calloc((size_t)(n_feet > 0 ? n_feet : 1), sizeof *out->feet);
    out->in_contact = calloc(n1 * (size_t)(n_feet > 0 ? n_feet : 1), 1);
    /* v: scratch for percentiles (n1), then the speeds of every foot. */
    double *v = malloc((2 + (size_t)(n_feet > 0 ? n_feet : 1)) * n1 * sizeof *v);
    int cap = 0, rc = AMCIK_OK;
    if (!out->feet || !out->in_contact || !v) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    if (n_frames == 0) {
        for (int i = 0; i < n_feet; i++) {
            amcik_contact_foot *ft = &out->feet[i];
            ft->floor = p->floor_auto ? 0 : p->floor;
            ft->height = p->height_auto ? 0 : p->height;
            ft->speed = p->speed_auto ? 0 : p->speed;
        }
        goto done;
    }
    /* Speeds and speed thresholds per foot, then the one floor (the lowest
     * of the feet's), then per foot the height threshold and the scan. */
    double *vs = v + 2 * n1, floor_y = HUGE_VAL;
    for (int i = 0; i < n_feet; i++) {
        amcik_contact_foot *ft = &out->feet[i];
        double *vi = vs + (size_t)i * n1;
        for (long f = 0; f < n_frames; f++)
            vi[f] = speed_at(pos, n_frames, n_feet, i, f);
        ft->speed = p->speed_auto ? speed_threshold(vi, n_frames, v) : p->speed;
        if (p->floor_auto)
            floor_y = fmin(floor_y, foot_floor(pos, n_frames, n_feet, i, vi, ft->speed, v));
    }
    if (!p->floor_auto)
        floor_y = p->floor;
    for (int i = 0; i < n_feet; i++) {
        amcik_contact_foot *ft = &out->feet[i];
        const double *vi = vs + (size_t)i * n1;
        ft->floor = floor_y;
        ft->height = p->height_auto ? height_threshold(pos, n_frames, n_feet, i, floor_y, p->body, v)
                                    : p->height;
        /* A frame is "in" when it passes both tests, "near" when it fails one
         * but stays within the hysteresis band (AMCIK_CONTACT_HYSTERESIS times
         * both thresholds).  A contact starts at an "in" frame and goes on
         * through "in" frames and through single "near" frames followed by
         * an "in" one: noise around a threshold does not split a contact,
         * while a foot that starts to move ends it at once (a longer tail
         * would hold a lifting toe and make the ankle pay for it). */
        double k = AMCIK_CONTACT_HYSTERESIS;
        long start = -1;
        for (long f = 0; f <= n_frames; f++) {
            int in = 0;
            if (f < n_frames) {
                double h = pos[3 * ((size_t)f * n_feet + i) + 1] - ft->floor;
                in = vi[f] < ft->speed && h < ft->height;
                if (!in && start >= 0 && f + 1 < n_frames && vi[f] < k * ft->speed &&
                    h < k * ft->height) {
                    double h1 = pos[3 * ((size_t)(f + 1) * n_feet + i) + 1] - ft->floor;
                    in = vi[f + 1] < ft->speed && h1 < ft->height;
                }
            }
            if (in && start < 0)
                start = f;
            if (!in && start >= 0) {
                if (f - start >= p->min_frames &&
                    add_contact(out, &cap, i, start, f - 1, pos, n_feet) != 0) {
                    rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
                    goto done;
                }
                start = -1;
            }
        }
    }
done:
    free(v);
    if (rc)
        amcik_contacts_release(out);
    return rc;
}

int amcik_feet_positions(const amcik_skeleton *sk, const amcik_motion *m, const int *feet,
                         int n_feet, double *pos, amcik_error *err)
{
    amcik_pose pose;
    if (amcik_pose_init(&pose, sk, err) != AMCIK_OK)
        return AMCIK_E_NOMEM;
    double scale = amcik_motion_angle_scale(m);
    for (long f = 0; f < m->n_frames; f++) {
        amcik_fk(sk, amcik_motion_frame(m, f), scale, &pose);
        for (int i = 0; i < n_feet; i++)
            memcpy(pos + 3 * ((size_t)f * n_feet + i), pose.end + 3 * feet[i], 3 * sizeof(double));
    }
    amcik_pose_release(&pose);
    return AMCIK_OK;
}

int amcik_contacts_detect(amcik_contacts *out, const amcik_skeleton *sk, const amcik_motion *m,
                          const int *feet, int n_feet, const amcik_contact_params *p,
                          amcik_error *err)
{
    amcik_contacts_init(out);
    size_t n = (size_t)(m->n_frames > 0 ? m->n_frames : 1) * (size_t)(n_feet > 0 ? n_feet : 1);
    double *pos = malloc(3 * n * sizeof *pos);
    if (!pos)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    int rc = amcik_feet_positions(sk, m, feet, n_feet, pos, err);
    if (rc == AMCIK_OK)
        rc = amcik_contacts_find(out, pos, m->n_frames, n_feet, p, err);
    free(pos);
    return rc;
}

static int check(FILE *fp, amcik_error *err)
{
    if (ferror(fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the contacts");
    return AMCIK_OK;
}

int amcik_contacts_write_csv(FILE *fp, const amcik_contacts *c, const amcik_skeleton *sk,
                             const int *feet, const long *frame_number, amcik_error *err)
{
    fputs("foot,first,last,frames,x,y,z,skate\n", fp);
    for (int k = 0; k < c->n; k++) {
        const amcik_contact *ct = &c->c[k];
        fprintf(fp, "%s,%ld,%ld,%ld,%.10g,%.10g,%.10g,%.10g\n", sk->bones[feet[ct->foot]].name,
                frame_number[ct->first], frame_number[ct->last], ct->last - ct->first + 1,
                ct->mean[0] + 0.0, ct->mean[1] + 0.0, ct->mean[2] + 0.0, ct->skate);
    }
    return check(fp, err);
}

int amcik_contacts_write_json(FILE *fp, const amcik_contacts *c, const amcik_skeleton *sk,
                              const int *feet, const long *frame_number, amcik_error *err)
{
    fputs("{\"feet\": [", fp);
    for (int i = 0; i < c->n_feet; i++) {
        const amcik_contact_foot *ft = &c->feet[i];
        fputs(i ? ",\n  {\"foot\": " : "\n  {\"foot\": ", fp);
        amcik_json_string(fp, sk->bones[feet[i]].name);
        fprintf(fp, ", \"floor\": %.10g, \"height\": %.10g, \"speed\": %.10g, \"frames\": %ld, "
                    "\"skate\": %.10g, \"contacts\": [",
                ft->floor + 0.0, ft->height, ft->speed, ft->frames, ft->skate);
        int first = 1;
        for (int k = 0; k < c->n; k++) {
            const amcik_contact *ct = &c->c[k];
            if (ct->foot != i)
                continue;
            fprintf(fp, "%s\n    {\"first\": %ld, \"last\": %ld, \"frames\": %ld, "
                        "\"position\": [%.10g, %.10g, %.10g], \"skate\": %.10g}",
                    first ? "" : ",", frame_number[ct->first], frame_number[ct->last],
                    ct->last - ct->first + 1, ct->mean[0] + 0.0, ct->mean[1] + 0.0,
                    ct->mean[2] + 0.0, ct->skate);
            first = 0;
        }
        fputs(first ? "]}" : "\n  ]}", fp);
    }
    fputs(c->n_feet ? "\n]}\n" : "]}\n", fp);
    return check(fp, err);
}

/* ---- Contacts as frames ------------------------------------------------ */

static int same_thresholds(const amcik_contact_thresholds *a, const amcik_contact_thresholds *b)
{
    return a->floor_auto == b->floor_auto && a->height_auto == b->height_auto &&
           a->speed_auto == b->speed_auto && a->min_frames == b->min_frames &&
           (a->floor_auto || a->floor == b->floor) && (a->height_auto || a->height == b->height) &&
           (a->speed_auto || a->speed == b->speed);
}

static int same_point(const amcik_constraint *a, const amcik_constraint *b)
{
    return a->effector == b->effector &&
           memcmp(a->effector_offset, b->effector_offset, sizeof a->effector_offset) == 0;
}

/* The contact search of the group of constraints whose thresholds are
 * those of constraint lead: its distinct points as feet, their positions
 * over m, the contacts, and every member's frames from them. */
static int resolve_group(amcik_script *s, int lead, const amcik_skeleton *sk,
                         const amcik_motion *m, const double *world, const int *point_of,
                         int n_points, unsigned char *done, amcik_warn_fn warn, void *warn_ctx,
                         amcik_error *err)
{
    int nc = s->n_constraints, n_feet = 0;
    long nf = m->n_frames;
    const amcik_contact_thresholds *t = &s->constraints[lead].contacts;
    int *foot_point = malloc((size_t)nc * sizeof *foot_point);   /* foot -> world point */
    int *foot_of = malloc((size_t)nc * sizeof *foot_of);         /* constraint -> foot */
    int *bones = malloc((size_t)nc * sizeof *bones);
    double *pos = malloc((size_t)(nf > 0 ? nf : 1) * (size_t)nc * 3 * sizeof *pos);
    amcik_contacts cs;
    amcik_contacts_init(&cs);
    int rc = AMCIK_OK;
    if (!foot_point || !foot_of || !bones || !pos) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    for (int i = lead; i < nc; i++) {
        const amcik_constraint *con = &s->constraints[i];
        foot_of[i] = -1;
        if (done[i] || !con->frames_contacts || !same_thresholds(&con->contacts, t))
            continue;
        int foot = 0;
        while (foot < n_feet && foot_point[foot] != point_of[i])
            foot++;
        if (foot == n_feet) {
            foot_point[n_feet] = point_of[i];
            bones[n_feet++] = con->effector;
        }
        foot_of[i] = foot;
        done[i] = 1;
    }
    for (long f = 0; f < nf; f++)
        for (int k = 0; k < n_feet; k++)
            memcpy(pos + 3 * ((size_t)f * n_feet + k),
                   world + 3 * ((size_t)f * n_points + foot_point[k]), 3 * sizeof *pos);
    amcik_contact_params p;
    amcik_contact_params_from_thresholds(&p, t);
    p.body = amcik_hip_height(sk, bones, n_feet);
    if ((rc = amcik_contacts_find(&cs, pos, nf, n_feet, &p, err)))
        goto done;
    for (int i = lead; i < nc && !rc; i++) {
        amcik_constraint *con = &s->constraints[i];
        if (foot_of[i] < 0)
            continue;
        amcik_frameset_release(&con->frames);
        for (int k = 0; k < cs.n && !rc; k++)
            if (cs.c[k].foot == foot_of[i])
                rc = amcik_frameset_add(&con->frames, m->frame_number[cs.c[k].first],
                                        m->frame_number[cs.c[k].last], con->line, con->column,
                                        err);
        if (!rc && con->frames.n == 0 && warn) {
            amcik_error w;
            amcik_fail(&w, AMCIK_OK, s->path, con->line, con->column,
                       "constraint '%s': 'frames: contacts' finds no contact of '%s' in the "
                       "motion, so the constraint is never active", con->name,
                       sk->bones[con->effector].name);
            warn(warn_ctx, &w);
        }
    }
done:
    amcik_contacts_release(&cs);
    free(foot_point);
    free(foot_of);
    free(bones);
    free(pos);
    return rc;
}

int amcik_script_resolve_contacts(amcik_script *s, const amcik_skeleton *sk,
                                  const amcik_motion *m, amcik_warn_fn warn, void *warn_ctx,
                                  amcik_error *err)
{
    int nc = s->n_constraints, n_points = 0;
    long nf = m->n_frames;
    /* Every distinct effector point of a frames: contacts constraint,
     * posed once per frame. */
    int *point_of = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *point_of);
    int *lead_of = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *lead_of);
    unsigned char *done = calloc((size_t)(nc > 0 ? nc : 1), 1);
    double *world = NULL;
    amcik_pose pose = {0};
    int rc = AMCIK_OK;
    if (!point_of || !lead_of || !done) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    for (int i = 0; i < nc; i++) {
        point_of[i] = -1;
        if (!s->constraints[i].frames_contacts)
            continue;
        int j = 0;
        while (j < i && !(s->constraints[j].frames_contacts &&
                          same_point(&s->constraints[j], &s->constraints[i])))
            j++;
        point_of[i] = j < i ? point_of[j] : n_points++;
        lead_of[point_of[i]] = i;
    }
    if (n_points == 0)
        goto done;
    world = malloc((size_t)(nf > 0 ? nf : 1) * (size_t)n_points * 3 * sizeof *world);
    if (!world) {
        rc = amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        goto done;
    }
    if ((rc = amcik_pose_init(&pose, sk, err)))
        goto done;
    double scale = amcik_motion_angle_scale(m);
    for (long f = 0; f < nf; f++) {
        amcik_fk(sk, amcik_motion_frame(m, f), scale, &pose);
        for (int q = 0; q < n_points; q++) {
            const amcik_constraint *con = &s->constraints[lead_of[q]];
            const double *G = pose.G + 9 * con->effector, *e = pose.end + 3 * con->effector;
            const double *o = con->effector_offset;
            double *w = world + 3 * ((size_t)f * n_points + q);
            for (int d = 0; d < 3; d++)
                w[d] = e[d] + (G[3 * d] * o[0] + G[3 * d + 1] * o[1] + G[3 * d + 2] * o[2]);
        }
    }
    for (int i = 0; i < nc && !rc; i++)
        if (s->constraints[i].frames_contacts && !done[i])
            rc = resolve_group(s, i, sk, m, world, point_of, n_points, done, warn, warn_ctx, err);
done:
    if (!rc)
        s->contacts_resolved = 1;
    amcik_pose_release(&pose);
    free(world);
    free(point_of);
    free(lead_of);
    free(done);
    return rc;
}

void amcik_contacts_write_frames(FILE *fp, const amcik_contacts *c, int foot,
                                 const long *frame_number)
{
    int first = 1;
    fputc('[', fp);
    for (int k = 0; k < c->n; k++) {
        const amcik_contact *ct = &c->c[k];
        if (ct->foot != foot)
            continue;
        if (ct->first == ct->last)
            fprintf(fp, "%s\"%ld\"", first ? "" : ", ", frame_number[ct->first]);
        else
            fprintf(fp, "%s\"%ld-%ld\"", first ? "" : ", ", frame_number[ct->first],
                    frame_number[ct->last]);
        first = 0;
    }
    fputc(']', fp);
}
