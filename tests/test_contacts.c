/*
 * test_contacts.c - foot contact detection (contacts.h) on point tracks
 * built by hand, where the intervals are known: auto thresholds, given
 * thresholds, the one-frame hysteresis, min_frames, degenerate tracks, the
 * CSV and JSON writers, errors; and the real CMU walk, whose four stance
 * phases must be found (skipped, visibly, without ../shared/mocap).
 */
#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/contacts.h"
#include "amcik/retarget.h"
#include "amcik/script.h"
#include "amcik/solve.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define N 100

/* One foot: resting at (0, 0, 0) on frames [0, 29], a swing of 30 frames up
 * to height 3 and 6 forward, resting at (0, 0, 6) on [60, 99] - plus, on
 * frame `blip`, an extra step of `blip_dz` (0 for none). */
static void track(double *pos, int blip, double blip_dz)
{
    for (int f = 0; f < N; f++) {
        double *p = pos + 3 * f;
        p[0] = 0;
        if (f < 30) {
            p[1] = 0;
            p[2] = 0;
        } else if (f < 60) {
            double s = (f - 29) / 31.0;
            p[1] = 3 * sin(3.14159265358979 * s);
            p[2] = 6 * s;
        } else {
            p[1] = 0;
            p[2] = 6;
        }
    }
    if (blip >= 0)
        for (int f = blip; f < N; f++)
            pos[3 * f + 2] += blip_dz;
}

static void test_two_rests_auto(void **state)
{
    (void)state;
    double pos[3 * N];
    track(pos, -1, 0);
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    amcik_contacts c;
    amcik_error err;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, &err), AMCIK_OK);
    assert_int_equal(c.n, 2);
    /* Frames 29 and 60 touch the swing (central differences): they move. */
    assert_int_equal(c.c[0].first, 0);
    assert_int_equal(c.c[0].last, 28);
    assert_int_equal(c.c[1].first, 61);
    assert_int_equal(c.c[1].last, 99);
    assert_near(c.c[0].mean[2], 0, 1e-12);
    assert_near(c.c[1].mean[2], 6, 1e-12);
    assert_near(c.c[0].skate + c.c[1].skate, 0, 1e-12);
    assert_near(c.feet[0].floor, 0, 1e-12);
    assert_int_equal(c.feet[0].frames, 68);
    assert_true(c.feet[0].speed > 0);
    assert_true(c.in_contact[0] && c.in_contact[28] && !c.in_contact[29] && c.in_contact[61]);
    amcik_contacts_release(&c);
    amcik_contacts_release(&c);   /* idempotent */
}

/* Auto thresholds follow the documented formulas. */
static void test_auto_formulas(void **state)
{
    (void)state;
    double pos[3 * N], v[N], h[N];
    track(pos, -1, 0);
    for (int f = 0; f < N; f++) {
        int a = f > 0 ? f - 1 : 0, b = f + 1 < N ? f + 1 : N - 1;
        double dy = pos[3 * b + 1] - pos[3 * a + 1], dz = pos[3 * b + 2] - pos[3 * a + 2];
        v[f] = sqrt(dy * dy + dz * dz) / (b - a);
        h[f] = pos[3 * f + 1];
    }
    /* Nearest rank on the sorted speeds. */
    for (int i = 0; i < N; i++)
        for (int k = i + 1; k < N; k++)
            if (v[k] < v[i]) {
                double t = v[i];
                v[i] = v[k];
                v[k] = t;
            }
    for (int i = 0; i < N; i++)
        for (int k = i + 1; k < N; k++)
            if (h[k] < h[i]) {
                double t = h[i];
                h[i] = h[k];
                h[k] = t;
            }
    double p10 = v[(int)floor(0.1 * 99 + 0.5)], p90 = v[(int)floor(0.9 * 99 + 0.5)];
    double speed = fmax(sqrt(p10 * p90), p90 / 10);
    double p95 = h[(int)floor(0.95 * 99 + 0.5)];
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    p.body = 100;   /* height floor of body / 20 = 5 wins over (p95 - 0) / 2 */
    amcik_contacts c;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_near(c.feet[0].speed, speed, 1e-15);
    assert_near(c.feet[0].height, 5, 1e-15);
    amcik_contacts_release(&c);
    p.body = 0;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_near(c.feet[0].height, p95 / 2, 1e-15);
    amcik_contacts_release(&c);
}

/* A step of 0.2 on one frame inside the second rest: one frame in the band
 * (below 1.5 x speed) keeps the contact whole; a larger step splits it. */
static void test_hysteresis(void **state)
{
    (void)state;
    double pos[3 * N];
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    p.speed_auto = 0;
    p.speed = 0.1;
    amcik_contacts c;
    /* The step at frame 80 makes frames 79 and 80 move 0.06 (central
     * differences): slower than 0.1, the contact holds. */
    track(pos, 80, 0.12);
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 2);
    assert_int_equal(c.c[1].first, 61);
    assert_int_equal(c.c[1].last, 99);
    amcik_contacts_release(&c);
    /* 0.24: frames 79 and 80 at 0.12, in the band but two in a row: split. */
    track(pos, 80, 0.24);
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 3);
    assert_int_equal(c.c[1].last, 78);
    assert_int_equal(c.c[2].first, 81);
    amcik_contacts_release(&c);
    /* A lone spike: frame 80 displaced by 0.26 moves frames 79 and 81 at
     * 0.13 (in the band) and frame 80 at 0; each band frame is followed by a
     * passing one, so the contact holds. */
    track(pos, -1, 0);
    pos[3 * 80 + 2] += 0.26;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 2);
    amcik_contacts_release(&c);
    /* Beyond the band (0.4 -> 0.2 > 0.15): split even for one frame. */
    track(pos, -1, 0);
    pos[3 * 80 + 2] += 0.4;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 3);
    amcik_contacts_release(&c);
}

static void test_min_frames_and_height(void **state)
{
    (void)state;
    double pos[3 * N];
    track(pos, -1, 0);
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    p.min_frames = 35;   /* the first rest (30 frames) is too short */
    amcik_contacts c;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 1);
    assert_int_equal(c.c[0].first, 61);
    amcik_contacts_release(&c);
    /* A floor given far below: both rests are then too high. */
    amcik_contact_params_default(&p);
    p.floor_auto = p.height_auto = 0;
    p.floor = -10;
    p.height = 5;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 0);
    assert_near(c.feet[0].floor, -10, 0);
    amcik_contacts_release(&c);
}

/* Two feet: one floor for both, the lowest of the feet's. */
static void test_two_feet_one_floor(void **state)
{
    (void)state;
    double one[3 * N], pos[6 * N];
    track(one, -1, 0);
    for (int f = 0; f < N; f++) {
        memcpy(pos + 6 * f, one + 3 * f, 3 * sizeof(double));
        memcpy(pos + 6 * f + 3, one + 3 * ((f + 50) % N), 3 * sizeof(double));
        pos[6 * f + 4] += 0.25;   /* the second point sits higher when planted */
    }
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    amcik_contacts c;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 2, &p, NULL), AMCIK_OK);
    assert_near(c.feet[0].floor, 0, 1e-12);
    assert_near(c.feet[1].floor, 0, 1e-12);
    int per[2] = {0, 0};
    for (int k = 0; k < c.n; k++) {
        per[c.c[k].foot]++;
        if (k > 0)
            assert_true(c.c[k].foot > c.c[k - 1].foot ||
                        (c.c[k].foot == c.c[k - 1].foot && c.c[k].first > c.c[k - 1].last));
    }
    assert_true(per[0] == 2 && per[1] >= 2);
    amcik_contacts_release(&c);
}

static void test_degenerate(void **state)
{
    (void)state;
    double pos[3 * N];
    for (int i = 0; i < 3 * N; i++)
        pos[i] = 1.0;   /* never moves */
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    amcik_contacts c;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 1);   /* one contact over the whole clip */
    assert_int_equal(c.c[0].first, 0);
    assert_int_equal(c.c[0].last, N - 1);
    amcik_contacts_release(&c);
    assert_int_equal(amcik_contacts_find(&c, pos, 0, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 0);
    amcik_contacts_release(&c);
    assert_int_equal(amcik_contacts_find(&c, pos, 1, 1, &p, NULL), AMCIK_OK);
    assert_int_equal(c.n, 0);   /* one frame is shorter than min_frames */
    amcik_contacts_release(&c);
}

static void test_bad_params(void **state)
{
    (void)state;
    double pos[3 * N];
    track(pos, -1, 0);
    amcik_contact_params p;
    amcik_contacts c;
    amcik_error err;
    amcik_contact_params_default(&p);
    p.min_frames = 0;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, &err), AMCIK_E_ARG);
    amcik_contact_params_default(&p);
    p.speed_auto = 0;
    p.speed = 0;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, &err), AMCIK_E_ARG);
    assert_non_null(strstr(err.msg, "positive"));
    amcik_contact_params_default(&p);
    p.floor_auto = 0;
    p.floor = NAN;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, &err), AMCIK_E_ARG);
}

/* The writers: exact text on a one-bone skeleton. */
static void test_writers(void **state)
{
    (void)state;
    amcik_test_bone spec[] = {{"ltoes", 0, {0, 0, 1}, 1, {0, 0, 0}, NULL, "rx"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, spec, 1, "tx ty tz", NULL, NULL, NULL, 0);
    double pos[3 * N];
    track(pos, -1, 0);
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    p.speed_auto = p.height_auto = p.floor_auto = 0;
    p.speed = 0.1;
    p.height = 1;
    p.floor = 0;
    amcik_contacts c;
    assert_int_equal(amcik_contacts_find(&c, pos, N, 1, &p, NULL), AMCIK_OK);
    long num[N];
    for (int f = 0; f < N; f++)
        num[f] = f + 1;
    int feet[1] = {1};
    char *buf = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&buf, &len);
    assert_int_equal(amcik_contacts_write_csv(fp, &c, &sk, feet, num, NULL), AMCIK_OK);
    fclose(fp);
    assert_string_equal(buf, "foot,first,last,frames,x,y,z,skate\n"
                             "ltoes,1,29,29,0,0,0,0\n"
                             "ltoes,62,100,39,0,0,6,0\n");
    free(buf);
    fp = open_memstream(&buf, &len);
    assert_int_equal(amcik_contacts_write_json(fp, &c, &sk, feet, num, NULL), AMCIK_OK);
    fclose(fp);
    assert_string_equal(buf,
        "{\"feet\": [\n"
        "  {\"foot\": \"ltoes\", \"floor\": 0, \"height\": 1, \"speed\": 0.1, \"frames\": 68, "
        "\"skate\": 0, \"contacts\": [\n"
        "    {\"first\": 1, \"last\": 29, \"frames\": 29, \"position\": [0, 0, 0], \"skate\": 0},\n"
        "    {\"first\": 62, \"last\": 100, \"frames\": 39, \"position\": [0, 0, 6], \"skate\": 0}\n"
        "  ]}\n"
        "]}\n");
    free(buf);
    amcik_contacts_release(&c);
    amcik_skeleton_release(&sk);
}

/* The real walk of subject-a: two stances of each foot, each a contact,
 * and a planted toe that drifts little during them. */
static void test_real_walk(void **state)
{
    (void)state;
    const char *asf = amcik_test_shared("cmu/subject-a/skeleton.asf");
    if (!asf) {
        print_message("skipped: ../shared/mocap is absent\n");
        skip();
    }
    char asf_path[4096];
    snprintf(asf_path, sizeof asf_path, "%s", asf);
    const char *amc = amcik_test_shared("cmu/subject-a/walk.amc");
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, asf_path, NULL, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_load(&m, &sk, amc, &err), AMCIK_OK);
    int feet[2] = {amcik_skeleton_find_bone(&sk, "ltoes"), amcik_skeleton_find_bone(&sk, "rtoes")};
    amcik_contact_params p;
    amcik_contact_params_default(&p);
    p.body = amcik_hip_height(&sk, feet, 2);
    amcik_contacts c;
    assert_int_equal(amcik_contacts_detect(&c, &sk, &m, feet, 2, &p, &err), AMCIK_OK);
    assert_int_equal(c.n, 4);
    for (int k = 0; k < c.n; k++) {
        long len = c.c[k].last - c.c[k].first + 1;
        assert_true(len >= 20 && len <= 35);   /* a stance at 120 frames/s */
        assert_true(c.c[k].skate / (double)len < 0.08);
    }
    /* The stances seen in the data: left 59-85 and 152-173, right 13-41 and 106-131. */
    assert_true(c.c[0].foot == 0 && labs(m.frame_number[c.c[0].first] - 59) <= 3);
    assert_true(c.c[2].foot == 1 && labs(m.frame_number[c.c[2].first] - 13) <= 3);
    amcik_contacts_release(&c);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* ---- Contacts as frames (amcik_script_resolve_contacts) ---------------- */

typedef struct sample_clip {
    amcik_skeleton sk;
    amcik_motion m;
} sample_clip;

static void load_sample(sample_clip *c)
{
    amcik_error err;
    assert_int_equal(amcik_asf_load(&c->sk, amcik_test_data("../../motions/sample.asf"), NULL,
                                    NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_load(&c->m, &c->sk, amcik_test_data("../../motions/walk.amc"),
                                    &err), AMCIK_OK);
}

static void release_sample(sample_clip *c)
{
    amcik_motion_release(&c->m);
    amcik_skeleton_release(&c->sk);
}

static void script_on(amcik_script *s, const char *yaml, const amcik_skeleton *sk)
{
    amcik_error err;
    int rc = amcik_script_parse(s, yaml, strlen(yaml), "t.yaml", sk, &err);
    if (rc != AMCIK_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(rc, AMCIK_OK);
}

/* The frames of a resolved constraint are the contacts of its foot that
 * amcik_contacts_detect() finds with the same feet and thresholds. */
static void assert_frames_are(const amcik_frameset *fs, const amcik_contacts *cs, int foot,
                              const amcik_motion *m)
{
    int k = 0;
    for (int i = 0; i < cs->n; i++) {
        if (cs->c[i].foot != foot)
            continue;
        assert_true(k < fs->n);
        assert_int_equal(fs->ranges[k].first, m->frame_number[cs->c[i].first]);
        assert_int_equal(fs->ranges[k].last, m->frame_number[cs->c[i].last]);
        k++;
    }
    assert_int_equal(k, fs->n);
}

static int warnings;
static char last_warning[1024];
static void count_warning(void *ctx, const amcik_error *w)
{
    (void)ctx;
    warnings++;
    snprintf(last_warning, sizeof last_warning, "%s:%ld:%ld: %s", w->path, w->line, w->column,
             w->msg);
}

static void test_script_contacts(void **state)
{
    (void)state;
    sample_clip c;
    load_sample(&c);
    amcik_script s;
    amcik_error err;
    script_on(&s, "version: 1\nconstraints:\n"
                  "  - {name: l, effector: ltoes, chain: leg, frames: contacts, pin: first}\n"
                  "  - {name: r, effector: rtoes, chain: leg, frames: contacts, pin: first}\n"
                  "  - {name: l2, effector: ltoes, chain: leg, frames: contacts, offset: [0, 0, 0],\n"
                  "     orientation: source}\n"
                  "  - {name: hand, effector: lhand, chain: arm, offset: [0, 1, 0]}\n", &c.sk);
    /* Unresolved, the plan refuses to guess. */
    amcik_plan p;
    assert_int_equal(amcik_plan_from_script(&p, &c.sk, &s, &c.m, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "constraint 'l': its 'frames: contacts' must be found in the "
                                 "motion first (amcik_script_resolve_contacts)");
    warnings = 0;
    assert_int_equal(amcik_script_resolve_contacts(&s, &c.sk, &c.m, count_warning, NULL, &err),
                     AMCIK_OK);
    assert_int_equal(warnings, 0);
    assert_int_equal(s.contacts_resolved, 1);
    /* What `amcik contacts` finds: feet ltoes, rtoes, every threshold auto. */
    int feet[2] = {amcik_skeleton_find_bone(&c.sk, "ltoes"), amcik_skeleton_find_bone(&c.sk, "rtoes")};
    amcik_contact_params cp;
    amcik_contact_params_default(&cp);
    cp.body = amcik_hip_height(&c.sk, feet, 2);
    amcik_contacts cs;
    assert_int_equal(amcik_contacts_detect(&cs, &c.sk, &c.m, feet, 2, &cp, &err), AMCIK_OK);
    assert_int_equal(cs.n, 6);   /* three stances a foot in the 3 s sample walk */
    assert_frames_are(&s.constraints[0].frames, &cs, 0, &c.m);
    assert_frames_are(&s.constraints[1].frames, &cs, 1, &c.m);
    assert_frames_are(&s.constraints[2].frames, &cs, 0, &c.m);   /* the same point: the same foot */
    assert_int_equal(s.constraints[3].frames.all, 1);
    /* Each contact is its own range: a pin holds it at its own first frame. */
    assert_int_equal(amcik_plan_from_script(&p, &c.sk, &s, &c.m, &err), AMCIK_OK);
    const amcik_frame_range *r1 = &s.constraints[0].frames.ranges[1];
    long f0 = amcik_motion_find_frame(&c.m, r1->first), f1 = amcik_motion_find_frame(&c.m, r1->last);
    const amcik_plan_target *t0 = &p.t[(size_t)f0 * p.n_eff], *t1 = &p.t[(size_t)f1 * p.n_eff];
    assert_true(t0->active && t1->active && !p.t[(size_t)(f0 - 1) * p.n_eff].active);
    for (int d = 0; d < 3; d++)
        assert_true(t0->pos[d] == t1->pos[d]);
    amcik_plan_release(&p);
    /* Resolving again finds the same. */
    assert_int_equal(amcik_script_resolve_contacts(&s, &c.sk, &c.m, count_warning, NULL, &err),
                     AMCIK_OK);
    assert_frames_are(&s.constraints[0].frames, &cs, 0, &c.m);
    amcik_contacts_release(&cs);
    amcik_script_release(&s);

    /* The YAML writer gives the same ranges as a frames: value. */
    assert_int_equal(amcik_contacts_detect(&cs, &c.sk, &c.m, feet, 2, &cp, &err), AMCIK_OK);
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    assert_non_null(fp);
    amcik_contacts_write_frames(fp, &cs, 0, c.m.frame_number);
    fclose(fp);
    assert_string_equal(text, "[\"1-41\", \"104-173\", \"236-305\"]");
    free(text);
    amcik_contacts_release(&cs);
    release_sample(&c);
}

/* Other thresholds make another search (its own floor); a point that never
 * rests gives no contact and a warning at its constraint. */
static void test_script_contacts_groups(void **state)
{
    (void)state;
    sample_clip c;
    load_sample(&c);
    amcik_script s;
    amcik_error err;
    script_on(&s, "version: 1\ncontacts: {min_frames: 60}\nconstraints:\n"
                  "  - {name: l, effector: ltoes, chain: leg, frames: contacts, pin: first}\n"
                  "  - {name: r, effector: rtoes, chain: leg, frames: contacts, pin: mean,\n"
                  "     contacts: {min_frames: 4}}\n"
                  "  - {name: head, effector: head, chain: spine, frames: contacts, pin: first,\n"
                  "     contacts: {height: 0.001, speed: 1e-9}}\n", &c.sk);
    warnings = 0;
    assert_int_equal(amcik_script_resolve_contacts(&s, &c.sk, &c.m, count_warning, NULL, &err),
                     AMCIK_OK);
    assert_int_equal(warnings, 1);
    assert_string_equal(last_warning, "t.yaml:7:5: constraint 'head': 'frames: contacts' finds no "
                                      "contact of 'head' in the motion, so the constraint is never "
                                      "active");
    assert_int_equal(s.constraints[2].frames.n, 0);
    /* ltoes alone, min_frames 60: its floor is its own; its three stances
     * are 41, 70 and 70 frames long. */
    int lt = amcik_skeleton_find_bone(&c.sk, "ltoes");
    amcik_contact_params cp;
    amcik_contact_params_default(&cp);
    cp.min_frames = 60;
    cp.body = amcik_hip_height(&c.sk, &lt, 1);
    amcik_contacts cs;
    assert_int_equal(amcik_contacts_detect(&cs, &c.sk, &c.m, &lt, 1, &cp, &err), AMCIK_OK);
    assert_frames_are(&s.constraints[0].frames, &cs, 0, &c.m);
    assert_int_equal(s.constraints[0].frames.n, 2);
    amcik_contacts_release(&cs);
    assert_int_equal(s.constraints[1].frames.n, 3);
    amcik_script_release(&s);
    release_sample(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_rests_auto),   cmocka_unit_test(test_auto_formulas),
        cmocka_unit_test(test_hysteresis),       cmocka_unit_test(test_min_frames_and_height),
        cmocka_unit_test(test_two_feet_one_floor), cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_bad_params),       cmocka_unit_test(test_writers),
        cmocka_unit_test(test_real_walk),
        cmocka_unit_test(test_script_contacts),  cmocka_unit_test(test_script_contacts_groups),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
