/*
 * test_script.c - the YAML constraint script: every key and default with its
 * exact value, every validation error with its exact FILE:LINE:COL message
 * (inline rows, and the tests/data/scripts/bad-NAME.yaml fixtures, whose first
 * line says "# error: LINE:COL: message"), the motion checks, and every
 * configs/ script against a CMU-like 31-bone skeleton built by hand, so that
 * these tests do not depend on the ASF reader.
 */
#include "helpers.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "amcik/script.h"

/* The CMU 31-bone topology in ASF order; parents index bones[] (0 = root).
 * Directions and lengths are plausible, not any subject's. */
static const amcik_test_bone cmu_spec[] = {
    {"lhipjoint", 0, {1, -1, 0}, 2.4, {0}, NULL, NULL},
    {"lfemur", 1, {0.3, -1, 0}, 7.0, {0}, NULL, "rx ry rz"},
    {"ltibia", 2, {0.3, -1, 0}, 7.8, {0}, NULL, "rx"},
    {"lfoot", 3, {0.1, -0.3, 1}, 2.2, {0}, NULL, "rx rz"},
    {"ltoes", 4, {0, 0, 1}, 1.1, {0}, NULL, "rx"},
    {"rhipjoint", 0, {-1, -1, 0}, 2.4, {0}, NULL, NULL},
    {"rfemur", 6, {-0.3, -1, 0}, 7.0, {0}, NULL, "rx ry rz"},
    {"rtibia", 7, {-0.3, -1, 0}, 7.8, {0}, NULL, "rx"},
    {"rfoot", 8, {-0.1, -0.3, 1}, 2.2, {0}, NULL, "rx rz"},
    {"rtoes", 9, {0, 0, 1}, 1.1, {0}, NULL, "rx"},
    {"lowerback", 0, {0, 1, 0}, 2.0, {0}, NULL, "rx ry rz"},
    {"upperback", 11, {0, 1, 0}, 2.0, {0}, NULL, "rx ry rz"},
    {"thorax", 12, {0, 1, 0}, 2.0, {0}, NULL, "rx ry rz"},
    {"lowerneck", 13, {0, 1, 0}, 1.5, {0}, NULL, "rx ry rz"},
    {"upperneck", 14, {0, 1, 0}, 1.5, {0}, NULL, "rx ry rz"},
    {"head", 15, {0, 1, 0}, 1.5, {0}, NULL, "rx ry rz"},
    {"lclavicle", 13, {1, 0.2, 0}, 3.5, {0}, NULL, "ry rz"},
    {"lhumerus", 17, {1, 0, 0}, 5.0, {0}, NULL, "rx ry rz"},
    {"lradius", 18, {1, 0, 0}, 3.4, {0}, NULL, "rx"},
    {"lwrist", 19, {1, 0, 0}, 1.7, {0}, NULL, "ry"},
    {"lhand", 20, {1, 0, 0}, 0.7, {0}, NULL, "rx rz"},
    {"lfingers", 21, {1, 0, 0}, 0.6, {0}, NULL, "rx"},
    {"lthumb", 20, {1, 0, 1}, 0.7, {0}, NULL, "rx rz"},
    {"rclavicle", 13, {-1, 0.2, 0}, 3.5, {0}, NULL, "ry rz"},
    {"rhumerus", 24, {-1, 0, 0}, 5.0, {0}, NULL, "rx ry rz"},
    {"rradius", 25, {-1, 0, 0}, 3.4, {0}, NULL, "rx"},
    {"rwrist", 26, {-1, 0, 0}, 1.7, {0}, NULL, "ry"},
    {"rhand", 27, {-1, 0, 0}, 0.7, {0}, NULL, "rx rz"},
    {"rfingers", 28, {-1, 0, 0}, 0.6, {0}, NULL, "rx"},
    {"rthumb", 27, {-1, 0, 1}, 0.7, {0}, NULL, "rx rz"},
};

static void build_cmu(amcik_skeleton *sk)
{
    amcik_test_build(sk, cmu_spec, (int)(sizeof cmu_spec / sizeof cmu_spec[0]),
                     "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    assert_int_equal(sk->n_bones, 31);
}

static int group_setup(void **state)
{
    amcik_skeleton *sk = malloc(sizeof *sk);
    if (!sk)
        return -1;
    build_cmu(sk);
    sk->length_unit = 0.45;   /* CMU's: lengths in a script convert through it */
    *state = sk;
    return 0;
}

static int group_teardown(void **state)
{
    amcik_skeleton_release(*state);
    free(*state);
    return 0;
}

static int bone(const amcik_skeleton *sk, const char *name)
{
    int b = amcik_skeleton_find_bone(sk, name);
    assert_true(b >= 0);
    return b;
}

static int parse(const char *yaml, const amcik_skeleton *sk, amcik_script *s, amcik_error *err)
{
    amcik_error_clear(err);
    return amcik_script_parse(s, yaml, strlen(yaml), "t.yaml", sk, err);
}

static void parse_ok(const char *yaml, const amcik_skeleton *sk, amcik_script *s)
{
    amcik_error err;
    if (parse(yaml, sk, s, &err) != AMCIK_OK) {
        char buf[512];
        amcik_error_format(&err, buf, sizeof buf);
        print_error("unexpected error: %s\n", buf);
        fail();
    }
}

static void assert_chain(const amcik_skeleton *sk, const amcik_constraint *c,
                         const char *const *names, int n)
{
    assert_int_equal(c->n_chain, n);
    for (int i = 0; i < n; i++)
        assert_string_equal(sk->bones[c->chain[i]].name, names[i]);
}

static void assert_vec(const double *v, double x, double y, double z)
{
    assert_near(v[0], x, 0);
    assert_near(v[1], y, 0);
    assert_near(v[2], z, 0);
}

static void assert_range(const amcik_frameset *fs, int i, long first, long last, long line,
                         long col)
{
    assert_true(i < fs->n);
    assert_int_equal(fs->ranges[i].first, first);
    assert_int_equal(fs->ranges[i].last, last);
    assert_int_equal(fs->ranges[i].line, line);
    assert_int_equal(fs->ranges[i].column, col);
}

/* ---- Values ----------------------------------------------------------- */

static void assert_defaults(const amcik_script *s)
{
    assert_int_equal(s->version, 1);
    assert_int_equal(s->solver.method, AMCIK_METHOD_SDLS);
    assert_near(s->solver.tolerance, 1.0e-4, 0);
    assert_int_equal(s->solver.max_iterations, 100);
    assert_near(s->solver.damping, 0.05, 0);
    assert_int_equal(s->solver.joint_limits, 1);
    assert_near(s->solver.stay_close, 0.01, 0);
    assert_int_equal(s->frames.all, 1);
    assert_int_equal(s->frames.n, 0);
    assert_int_equal(s->root_translate[0] + s->root_translate[1] + s->root_translate[2], 0);
    assert_int_equal(s->root_rotate, 0);
    assert_int_equal(s->n_constraints, 0);
    assert_null(s->constraints);
    assert_int_equal(s->retarget.present, 0);
}

static void test_solver_opts_default(void **state)
{
    (void)state;
    amcik_solver_opts o;
    memset(&o, 0xff, sizeof o);
    amcik_solver_opts_default(&o);
    assert_int_equal(o.method, AMCIK_METHOD_SDLS);
    assert_near(o.tolerance, 1.0e-4, 0);
    assert_int_equal(o.max_iterations, 100);
    assert_near(o.damping, 0.05, 0);
    assert_int_equal(o.joint_limits, 1);
    assert_near(o.stay_close, 0.01, 0);
    /* Off since the velocity prior (issue 9): the passes no longer earn
     * their cost. */
    assert_int_equal(o.coherence, 0);
    assert_int_equal(o.coherence_passes, 3);
    assert_near(o.orientation_tolerance, 0.01, 1e-15);
    assert_near(o.velocity_prior, 0.8, 0);
    assert_near(o.max_jump, 4.0, 0);
    assert_int_equal(o.stiffness_anatomy, 1);
    assert_int_equal(o.n_stiffness, 0);
    assert_null(o.stiffness_bone);
    assert_null(o.stiffness_value);
}

static void test_init_release(void **state)
{
    (void)state;
    amcik_script s;
    amcik_script_init(&s);
    assert_defaults(&s);
    amcik_script_release(&s);
    amcik_script_release(&s);   /* idempotent */
    assert_defaults(&s);
    amcik_script_release(NULL);
}

static void test_minimal_defaults(void **state)
{
    amcik_script s;
    parse_ok("version: 1\n", *state, &s);
    assert_defaults(&s);
    assert_string_equal(s.path, "t.yaml");
    amcik_script_release(&s);
    parse_ok("%YAML 1.1\n---\nversion: 1\nconstraints: []\n...\n", *state, &s);
    assert_defaults(&s);
    amcik_script_release(&s);
}

static void test_empty_sections_are_defaults(void **state)
{
    amcik_script s;
    parse_ok("version: 1\nsolver:\nroot: ~\nretarget: null\n", *state, &s);
    assert_int_equal(s.solver.method, AMCIK_METHOD_SDLS);
    assert_int_equal(s.root_rotate, 0);
    assert_int_equal(s.retarget.present, 1);
    amcik_script_release(&s);
}

static void test_solver_values(void **state)
{
    static const struct { const char *method; amcik_method want; } rows[] = {
        {"pinv", AMCIK_METHOD_PINV}, {"dls", AMCIK_METHOD_DLS}, {"sdls", AMCIK_METHOD_SDLS},
        {"'dls'", AMCIK_METHOD_DLS},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        char yaml[256];
        amcik_script s;
        snprintf(yaml, sizeof yaml,
                 "version: 1\nsolver:\n  method: %s\n  tolerance: 2\n  max_iterations: +7\n"
                 "  damping: 0\n  joint_limits: FALSE\n  stay_close: .5\n",
                 rows[i].method);
        parse_ok(yaml, *state, &s);
        assert_int_equal(s.solver.method, rows[i].want);
        assert_near(s.solver.tolerance, 2.0, 0);
        assert_int_equal(s.solver.max_iterations, 7);
        assert_near(s.solver.damping, 0.0, 0);
        assert_int_equal(s.solver.joint_limits, 0);
        assert_near(s.solver.stay_close, 0.5, 0);
        amcik_script_release(&s);
    }
}

static void test_booleans(void **state)
{
    static const struct { const char *text; int want; } rows[] = {
        {"true", 1}, {"True", 1}, {"TRUE", 1}, {"false", 0}, {"False", 0}, {"FALSE", 0},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        char yaml[128];
        amcik_script s;
        snprintf(yaml, sizeof yaml, "version: 1\nsolver: {joint_limits: %s}\nroot: {rotate: %s}\n",
                 rows[i].text, rows[i].text);
        parse_ok(yaml, *state, &s);
        assert_int_equal(s.solver.joint_limits, rows[i].want);
        assert_int_equal(s.root_rotate, rows[i].want);
        amcik_script_release(&s);
    }
}

static void test_numbers(void **state)
{
    static const struct { const char *text; double want; } rows[] = {
        {"1", 1.0},         {"+2.5", 2.5},     {".5", 0.5},   {"5.", 5.0},
        {"1.0e-4", 1.0e-4}, {"1E3", 1000.0},   {"007", 7.0},  {"1e-400", 0.0},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        char yaml[128];
        amcik_script s;
        snprintf(yaml, sizeof yaml, "version: 1\nsolver: {tolerance: %s, damping: -0.0}\n",
                 rows[i].text);
        if (rows[i].want == 0.0)   /* underflow reads as zero: not > 0 */
            snprintf(yaml, sizeof yaml, "version: 1\nsolver: {damping: %s}\n", rows[i].text);
        parse_ok(yaml, *state, &s);
        if (rows[i].want == 0.0)
            assert_near(s.solver.damping, 0.0, 1e-300);
        else
            assert_near(s.solver.tolerance, rows[i].want, 0);
        amcik_script_release(&s);
    }
}

static void test_frames_default_and_forms(void **state)
{
    amcik_script s;
    parse_ok("version: 1\nframes: 7\n", *state, &s);
    assert_int_equal(s.frames.all, 0);
    assert_int_equal(s.frames.n, 1);
    assert_range(&s.frames, 0, 7, 7, 2, 9);
    amcik_script_release(&s);

    parse_ok("version: 1\nframes: \"1,5,10-20\"\n", *state, &s);
    assert_int_equal(s.frames.n, 3);
    assert_range(&s.frames, 0, 1, 1, 2, 10);   /* inside the quotes */
    assert_range(&s.frames, 1, 5, 5, 2, 12);
    assert_range(&s.frames, 2, 10, 20, 2, 14);
    amcik_script_release(&s);

    parse_ok("version: 1\nframes: [3, \"5-9\", 12-14]\n", *state, &s);
    assert_int_equal(s.frames.n, 3);
    assert_range(&s.frames, 0, 3, 3, 2, 10);
    assert_range(&s.frames, 1, 5, 9, 2, 14);
    assert_range(&s.frames, 2, 12, 14, 2, 20);
    amcik_script_release(&s);

    parse_ok("version: 1\nframes: all\n", *state, &s);
    assert_int_equal(s.frames.all, 1);
    amcik_script_release(&s);
}

static void test_root_translate(void **state)
{
    static const struct { const char *text; int x, y, z; } rows[] = {
        {"true", 1, 1, 1}, {"false", 0, 0, 0}, {"[y]", 0, 1, 0},
        {"[x, z]", 1, 0, 1}, {"[z, 'x', y]", 1, 1, 1}, {"[]", 0, 0, 0},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        char yaml[128];
        amcik_script s;
        snprintf(yaml, sizeof yaml, "version: 1\nroot:\n  translate: %s\n", rows[i].text);
        parse_ok(yaml, *state, &s);
        assert_int_equal(s.root_translate[0], rows[i].x);
        assert_int_equal(s.root_translate[1], rows[i].y);
        assert_int_equal(s.root_translate[2], rows[i].z);
        assert_int_equal(s.root_rotate, 0);
        amcik_script_release(&s);
    }
}

#define CON(body) "version: 1\nconstraints:\n  - name: c\n" body

static void test_constraint_defaults(void **state)
{
    const amcik_skeleton *sk = *state;
    amcik_script s;
    parse_ok("version: 1\nframes: \"3-9\"\nconstraints:\n"
             "  - name: c\n    effector: lfoot\n    chain: lfemur\n    pin: first\n",
             sk, &s);
    assert_int_equal(s.n_constraints, 1);
    const amcik_constraint *c = &s.constraints[0];
    assert_string_equal(c->name, "c");
    assert_int_equal(c->line, 4);
    assert_int_equal(c->column, 5);
    assert_int_equal(c->effector, bone(sk, "lfoot"));
    assert_vec(c->effector_offset, 0, 0, 0);
    assert_int_equal(c->kind, AMCIK_TARGET_PIN);
    assert_int_equal(c->pin_mean, 0);
    assert_int_equal(c->blend, 0);
    assert_near(c->weight, 1.0, 0);
    assert_int_equal(c->orientation_source, 0);
    assert_int_equal(c->smooth, 0);
    assert_int_equal(c->n_keys, 0);
    /* Inherited from the script, positions included. */
    assert_int_equal(c->frames.all, 0);
    assert_int_equal(c->frames.n, 1);
    assert_range(&c->frames, 0, 3, 9, 2, 10);
    assert_true(c->frames.ranges != s.frames.ranges);
    amcik_script_release(&s);

    parse_ok(CON("    effector: lfoot\n    chain: lfemur\n    pin: first\n"), sk, &s);
    assert_int_equal(s.constraints[0].frames.all, 1);
    amcik_script_release(&s);
}

static void test_full_fixture(void **state)
{
    const amcik_skeleton *sk = *state;
    amcik_script s;
    amcik_error err;
    const char *path = amcik_test_data("scripts/good-full.yaml");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    *strrchr(dir, '/') = '\0';
    assert_int_equal(amcik_script_load(&s, path, sk, &err), AMCIK_OK);
    assert_string_equal(s.path, path);

    assert_int_equal(s.solver.method, AMCIK_METHOD_DLS);
    assert_near(s.solver.tolerance, 0.002, 0);
    assert_int_equal(s.solver.max_iterations, 25);
    assert_near(s.solver.damping, 0.2, 0);
    assert_int_equal(s.solver.joint_limits, 0);
    assert_near(s.solver.stay_close, 0.0, 0);
    assert_int_equal(s.frames.all, 0);
    assert_range(&s.frames, 0, 1, 200, 10, 10);
    assert_int_equal(s.root_translate[0], 1);
    assert_int_equal(s.root_translate[1], 0);
    assert_int_equal(s.root_translate[2], 1);
    assert_int_equal(s.root_rotate, 1);
    assert_int_equal(s.n_constraints, 5);

    const amcik_constraint *c = &s.constraints[0];
    static const char *const leg[] = {"lfemur", "ltibia", "lfoot"};
    assert_string_equal(c->name, "left-foot-plant");
    assert_int_equal(c->line, 15);
    assert_int_equal(c->effector, bone(sk, "lfoot"));
    assert_chain(sk, c, leg, 3);
    assert_int_equal(c->frames.n, 2);
    assert_range(&c->frames, 0, 12, 40, 18, 14);
    assert_range(&c->frames, 1, 60, 60, 18, 21);
    assert_int_equal(c->kind, AMCIK_TARGET_PIN);
    assert_int_equal(c->pin_mean, 1);
    assert_int_equal(c->blend, 8);
    assert_near(c->weight, 2.5, 0);

    c = &s.constraints[1];
    static const char *const arm[] = {"rclavicle", "rhumerus"};
    assert_string_equal(c->name, "reach");
    assert_int_equal(c->effector, bone(sk, "rhand"));
    assert_chain(sk, c, arm, 2);   /* listed bones, root side first */
    assert_vec(c->effector_offset, 0.5, 0, -1);
    assert_int_equal(c->kind, AMCIK_TARGET_POSITION);
    assert_vec(c->position, 12.0, 18.5, -3.0);
    assert_range(&c->frames, 0, 1, 200, 10, 10);

    c = &s.constraints[2];
    assert_int_equal(c->kind, AMCIK_TARGET_OFFSET);
    assert_vec(c->offset, 0, 2.0, 0);
    assert_int_equal(c->orientation_source, 1);

    c = &s.constraints[3];
    static const char *const spine[] = {"lowerback", "upperback", "thorax",
                                        "lowerneck", "upperneck", "head"};
    assert_chain(sk, c, spine, 6);
    assert_int_equal(c->frames.n, 3);
    assert_range(&c->frames, 0, 1, 1, 35, 14);
    assert_range(&c->frames, 1, 5, 9, 35, 18);
    assert_range(&c->frames, 2, 20, 20, 35, 24);
    assert_int_equal(c->kind, AMCIK_TARGET_KEYS);
    assert_int_equal(c->n_keys, 2);
    assert_int_equal(c->keys[0].frame, 1);
    assert_vec(c->keys[0].position, 0, 20, 0);
    assert_int_equal(c->keys[0].line, 36);
    assert_int_equal(c->keys[0].column, 20);
    assert_int_equal(c->keys[1].frame, 20);
    assert_vec(c->keys[1].position, 10, 20, 0);
    assert_int_equal(c->smooth, 1);

    c = &s.constraints[4];
    static const char *const below_root[] = {"lhipjoint", "lfemur", "ltibia", "lfoot", "ltoes"};
    assert_chain(sk, c, below_root, 5);   /* chain: root leaves the root out */
    assert_int_equal(c->kind, AMCIK_TARGET_ABOVE);
    assert_near(c->above, -0.5, 0);

    const amcik_retarget *r = &s.retarget;
    char to[4200];
    snprintf(to, sizeof to, "%s/subject-b.asf", dir);
    assert_int_equal(r->present, 1);
    assert_string_equal(r->to, to);
    assert_int_equal(r->n_map, 2);
    assert_string_equal(r->map_from[0], "lfoot");
    assert_string_equal(r->map_to[0], "LeftFoot");
    assert_string_equal(r->map_from[1], "rfoot");
    assert_string_equal(r->map_to[1], "RightFoot");
    assert_int_equal(r->root_scale_auto, 0);
    assert_near(r->root_scale, 0.9, 0);
    assert_int_equal(r->n_follow, 2);
    assert_int_equal(r->follow[0], bone(sk, "lhand"));
    assert_int_equal(r->follow[1], bone(sk, "rhand"));
    assert_int_equal(r->n_feet, 1);
    assert_int_equal(r->feet[0], bone(sk, "lfoot"));
    assert_int_equal(r->floor_auto, 0);
    assert_near(r->floor, -1, 0);
    assert_int_equal(r->height_auto, 0);
    assert_near(r->height, 0.5, 0);
    assert_int_equal(r->speed_auto, 0);
    assert_near(r->speed, 2, 0);
    assert_int_equal(r->min_frames, 6);
    amcik_script_release(&s);
}

static void test_minimal_fixture(void **state)
{
    amcik_script s;
    amcik_error err;
    assert_int_equal(amcik_script_load(&s, amcik_test_data("scripts/good-minimal.yaml"), *state,
                                       &err),
                     AMCIK_OK);
    assert_defaults(&s);
    amcik_script_release(&s);
}

static void test_load_missing_file(void **state)
{
    amcik_script s;
    amcik_error err;
    assert_int_equal(amcik_script_load(&s, amcik_test_data("scripts/no-such.yaml"), *state, &err),
                     AMCIK_E_IO);
    assert_int_equal(s.n_constraints, 0);
    amcik_script_release(&s);
}

static void test_chains(void **state)
{
    const amcik_skeleton *sk = *state;
    static const struct {
        const char *effector, *chain;
        int n;
        const char *want[6];
    } rows[] = {
        {"lfoot", "lfemur", 3, {"lfemur", "ltibia", "lfoot"}},
        {"lfoot", "lfoot", 1, {"lfoot"}},
        {"lfoot", "root", 4, {"lhipjoint", "lfemur", "ltibia", "lfoot"}},
        {"lfoot", "[lfoot, lfemur]", 2, {"lfemur", "lfoot"}},
        {"lfoot", "[ltibia]", 1, {"ltibia"}},
        {"rhand", "thorax", 6, {"thorax", "rclavicle", "rhumerus", "rradius", "rwrist", "rhand"}},
        {"lthumb", "lwrist", 2, {"lwrist", "lthumb"}},
        {"lhipjoint", "lhipjoint", 1, {"lhipjoint"}},   /* no channels, but the root moves */
        {"root", "root", 0, {NULL}},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        char yaml[256];
        amcik_script s;
        snprintf(yaml, sizeof yaml,
                 "version: 1\nroot: {translate: [y]}\nconstraints:\n  - name: c\n"
                 "    effector: %s\n    chain: %s\n    offset: [0, 0, 0]\n",
                 rows[i].effector, rows[i].chain);
        parse_ok(yaml, sk, &s);
        assert_chain(sk, &s.constraints[0], rows[i].want, rows[i].n);
        assert_true(rows[i].n > 0 || s.constraints[0].chain == NULL);
        amcik_script_release(&s);
    }
}

static void test_keys_and_interpolation(void **state)
{
    amcik_script s;
    parse_ok(CON("    effector: head\n    chain: lowerback\n    keys:\n"
                 "      - frame: 5\n        position: [1, 2, 3]\n"
                 "      - {frame: 9, position: [4, 5.5, -6]}\n"
                 "    interpolation: linear\n"),
             *state, &s);
    const amcik_constraint *c = &s.constraints[0];
    assert_int_equal(c->kind, AMCIK_TARGET_KEYS);
    assert_int_equal(c->n_keys, 2);
    assert_int_equal(c->keys[0].frame, 5);
    assert_int_equal(c->keys[0].line, 7);
    assert_int_equal(c->keys[0].column, 16);
    assert_vec(c->keys[0].position, 1, 2, 3);
    assert_int_equal(c->keys[1].frame, 9);
    assert_vec(c->keys[1].position, 4, 5.5, -6);
    assert_int_equal(c->smooth, 0);
    amcik_script_release(&s);
}

static void test_retarget_defaults(void **state)
{
    const amcik_skeleton *sk = *state;
    amcik_script s;
    parse_ok("version: 1\nretarget:\n  to: b.asf\n", sk, &s);
    const amcik_retarget *r = &s.retarget;
    assert_int_equal(r->present, 1);
    assert_string_equal(r->to, "b.asf");
    assert_int_equal(r->n_map, 0);
    assert_int_equal(r->root_scale_auto, 1);
    assert_int_equal(r->n_follow, 4);
    assert_int_equal(r->follow[0], bone(sk, "lfoot"));
    assert_int_equal(r->follow[1], bone(sk, "rfoot"));
    assert_int_equal(r->follow[2], bone(sk, "lhand"));
    assert_int_equal(r->follow[3], bone(sk, "rhand"));
    assert_int_equal(r->n_feet, 2);
    assert_int_equal(r->feet[0], bone(sk, "ltoes"));
    assert_int_equal(r->feet[1], bone(sk, "rtoes"));
    assert_int_equal(r->floor_auto, 1);
    assert_int_equal(r->height_auto, 1);
    assert_int_equal(r->speed_auto, 1);
    assert_int_equal(r->min_frames, 4);
    amcik_script_release(&s);

    parse_ok("version: 1\nretarget:\n  map:\n  follow: []\n  root_scale: auto\n"
             "  contacts: {floor: auto, height: 'auto'}\n",
             sk, &s);
    assert_string_equal(s.retarget.to, "");
    assert_int_equal(s.retarget.n_follow, 0);
    assert_int_equal(s.retarget.root_scale_auto, 1);
    assert_int_equal(s.retarget.floor_auto, 1);
    assert_int_equal(s.retarget.height_auto, 1);
    amcik_script_release(&s);
}

static void test_retarget_defaults_only_present_bones(void **state)
{
    (void)state;
    static const amcik_test_bone spec[] = {
        {"lfoot", 0, {0, -1, 0}, 1, {0}, NULL, "rx"},
        {"rtoes", 0, {0, -1, 0}, 1, {0}, NULL, "rx"},
    };
    amcik_skeleton sk;
    amcik_script s;
    amcik_test_build(&sk, spec, 2, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    parse_ok("version: 1\nretarget: {}\n", &sk, &s);
    assert_int_equal(s.retarget.n_follow, 1);
    assert_int_equal(s.retarget.follow[0], 1);
    assert_int_equal(s.retarget.n_feet, 1);
    assert_int_equal(s.retarget.feet[0], 2);
    amcik_script_release(&s);
    amcik_skeleton_release(&sk);
}

static void test_retarget_to_paths(void **state)
{
    static const struct { const char *path, *to, *want; } rows[] = {
        {"dir/sub/s.yaml", "b.asf", "dir/sub/b.asf"},
        {"dir/sub/s.yaml", "../b.asf", "dir/sub/../b.asf"},
        {"dir/s.yaml", "/abs/b.asf", "/abs/b.asf"},
        {"s.yaml", "b.asf", "b.asf"},
        {"-", "b.asf", "b.asf"},
        {"/s.yaml", "b.asf", "/b.asf"},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        char yaml[128];
        amcik_script s;
        amcik_error err;
        snprintf(yaml, sizeof yaml, "version: 1\nretarget: {to: '%s'}\n", rows[i].to);
        assert_int_equal(amcik_script_parse(&s, yaml, strlen(yaml), rows[i].path, *state, &err),
                         AMCIK_OK);
        assert_string_equal(s.retarget.to, rows[i].want);
        amcik_script_release(&s);
    }
}

static void test_retarget_to_too_long(void **state)
{
    static char path[4096], yaml[512];
    amcik_script s;
    amcik_error err;
    memset(path, 'd', 4000);
    path[4000] = '/';
    strcpy(path + 4001, "s.yaml");
    snprintf(yaml, sizeof yaml, "version: 1\nretarget:\n  to: %0200d\n", 0);
    assert_int_equal(amcik_script_parse(&s, yaml, strlen(yaml), path, *state, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "'to' is too long (at most 4095 characters)");
    assert_int_equal(err.line, 3);
    assert_int_equal(err.column, 7);
    amcik_script_release(&s);
}

static void test_not_nul_terminated(void **state)
{
    /* The length decides, not a NUL: the text after it is never read. */
    static const char text[] = "version: 1\nbogus: 1\n";
    amcik_script s;
    amcik_error err;
    assert_int_equal(amcik_script_parse(&s, text, 11, "t.yaml", *state, &err), AMCIK_OK);
    amcik_script_release(&s);
}

/* ---- Units ------------------------------------------------------------ */

static void test_units(void **state)
{
    const amcik_skeleton *sk = *state;
    const double L = 0.45;
    amcik_script s;
    parse_ok("version: 1\n", sk, &s);
    assert_int_equal(s.units, AMCIK_UNIT_FILE);
    amcik_script_release(&s);
    /* The script's unit, and values carrying their own, converted as
     * units.h says: v * L / D(u), in that order, to the bit. */
    parse_ok("version: 1\nunits: cm\nsolver: {tolerance: 0.01}\ncontacts: {height: 2, speed: 0.5 mm}\n"
             "constraints:\n"
             "  - {name: a, effector: lhand, chain: lclavicle, offset: [0, 10, -2.5]}\n"
             "  - {name: b, effector: lfoot, chain: lfemur, offset: [1 m, 10cm, 25.4 mm]}\n"
             "  - {name: c, effector: rfoot, chain: rfemur, above: 3 in, point: [1, 0, 0]}\n"
             "  - {name: d, effector: head, chain: lowerback, position: [0, 1.5 m, 0]}\n"
             "  - {name: e, effector: rhand, chain: rclavicle,\n"
             "     keys: [{frame: 1, position: [0, 100, 0]}, {frame: 9, position: [1e-3 m, 0, 0]}]}\n"
             "retarget: {contacts: {floor: -1, height: 4}}\n",
             sk, &s);
    assert_int_equal(s.units, AMCIK_UNIT_CM);
    assert_true(s.solver.tolerance == 0.01 * L / 2.54);
    assert_true(s.contacts.height == 2 * L / 2.54);
    assert_true(s.contacts.speed == 0.5 * L / 25.4);
    assert_true(s.constraints[0].offset[1] == 10 * L / 2.54);
    assert_true(s.constraints[0].offset[2] == -2.5 * L / 2.54);
    assert_true(s.constraints[1].offset[0] == 1 * L / 0.0254);
    assert_true(s.constraints[1].offset[1] == 10 * L / 2.54);
    assert_true(s.constraints[1].offset[2] == 25.4 * L / 25.4);
    assert_true(s.constraints[2].above == 3 * L / 1.0);
    assert_true(s.constraints[2].effector_offset[0] == 1 * L / 2.54);
    assert_true(s.constraints[3].position[1] == 1.5 * L / 0.0254);
    assert_true(s.constraints[4].keys[0].position[1] == 100 * L / 2.54);
    assert_true(s.constraints[4].keys[1].position[0] == 1e-3 * L / 0.0254);
    assert_true(s.retarget.floor == -1 * L / 2.54);
    assert_true(s.retarget.height == 4 * L / 2.54);
    /* The top-level contacts: are the retarget's defaults. */
    assert_int_equal(s.retarget.speed_auto, 0);
    assert_true(s.retarget.speed == 0.5 * L / 25.4);
    amcik_script_release(&s);
    /* file: no conversion; a per-value unit still converts. */
    parse_ok("version: 1\nunits: file\nconstraints:\n"
             "  - {name: a, effector: lhand, chain: lclavicle, offset: [0.1, 2 in, 0]}\n", sk, &s);
    assert_true(s.constraints[0].offset[0] == 0.1);
    assert_true(s.constraints[0].offset[1] == 2 * L);
    amcik_script_release(&s);
}

static void test_units_unknown_length(void **state)
{
    (void)state;
    static const amcik_test_bone spec[] = {{"lfemur", 0, {0, -1, 0}, 1, {0}, NULL, "rx ry rz"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, spec, 1, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    sk.length_unit_unknown = 1;   /* as a BVH file leaves it */
    amcik_script s;
    amcik_error err;
    char buf[512];
    parse_ok("version: 1\nunits: file\nconstraints:\n"
             "  - {name: a, effector: lfemur, chain: lfemur, offset: [0, 1, 0]}\n", &sk, &s);
    amcik_script_release(&s);
    assert_int_equal(parse("version: 1\nunits: cm\n", &sk, &s, &err), AMCIK_E_DATA);
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "t.yaml:2:8: 'units: cm' needs the skeleton's length unit, which a "
                             "BVH file does not give (write lengths in the file's units)");
    assert_int_equal(parse("version: 1\nconstraints:\n"
                           "  - {name: a, effector: lfemur, chain: lfemur, offset: [0, 1 cm, 0]}\n",
                           &sk, &s, &err), AMCIK_E_DATA);
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "t.yaml:3:62: 'offset' in cm needs the skeleton's length unit, which "
                             "a BVH file does not give (write lengths in the file's units)");
    amcik_skeleton_release(&sk);
}

/* ---- Chain shortcuts --------------------------------------------------- */

static void shortcut_expect(const amcik_skeleton *sk, const char *effector, const char *chain,
                            int n, const char *const *bones)
{
    char yaml[256];
    amcik_script s;
    snprintf(yaml, sizeof yaml, "version: 1\nconstraints:\n"
                                "  - {name: a, effector: %s, chain: %s, offset: [0, 0, 0]}\n",
             effector, chain);
    parse_ok(yaml, sk, &s);
    assert_int_equal(s.constraints[0].n_chain, n);
    for (int i = 0; i < n; i++)
        assert_string_equal(sk->bones[s.constraints[0].chain[i]].name, bones[i]);
    amcik_script_release(&s);
}

static void test_chain_shortcuts(void **state)
{
    const amcik_skeleton *sk = *state;
    static const char *const leg[] = {"lfemur", "ltibia", "lfoot", "ltoes"};
    static const char *const rleg[] = {"rfemur", "rtibia", "rfoot"};
    static const char *const arm[] = {"lclavicle", "lhumerus", "lradius", "lwrist", "lhand"};
    static const char *const thumb[] = {"rclavicle", "rhumerus", "rradius", "rwrist", "rthumb"};
    static const char *const spine[] = {"lowerback", "upperback", "thorax", "lowerneck",
                                        "upperneck", "head"};
    static const char *const spine_hand[] = {"lowerback", "upperback", "thorax", "lclavicle",
                                             "lhumerus", "lradius", "lwrist", "lhand"};
    shortcut_expect(sk, "ltoes", "leg", 4, leg);
    shortcut_expect(sk, "rfoot", "leg", 3, rleg);
    shortcut_expect(sk, "lhand", "arm", 5, arm);
    shortcut_expect(sk, "rthumb", "arm", 5, thumb);
    shortcut_expect(sk, "head", "spine", 6, spine);
    shortcut_expect(sk, "lhand", "spine", 8, spine_hand);
    amcik_script s;
    parse_ok(CON("    effector: ltoes\n    chain: leg\n    pin: first\n"), sk, &s);
    assert_int_equal(s.constraints[0].shortcut, AMCIK_CHAIN_LEG);
    amcik_script_release(&s);
    parse_ok(CON("    effector: ltoes\n    chain: lfemur\n    pin: first\n"), sk, &s);
    assert_int_equal(s.constraints[0].shortcut, AMCIK_CHAIN_BONES);
    amcik_script_release(&s);
}

/* Mixamo-style BVH names, a skeleton without clavicles, a bone named as a
 * shortcut (which wins). */
static void test_chain_shortcuts_conventions(void **state)
{
    (void)state;
    static const amcik_test_bone mixamo[] = {
        {"mixamorig:LeftUpLeg", 0, {0.1, -1, 0}, 4, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftLeg", 1, {0, -1, 0}, 4, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftFoot", 2, {0, -1, 0.3}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftToeBase", 3, {0, 0, 1}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:Spine", 0, {0, 1, 0}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:Spine1", 5, {0, 1, 0}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:Spine2", 6, {0, 1, 0}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:Neck", 7, {0, 1, 0}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:Head", 8, {0, 1, 0}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftShoulder", 7, {1, 0, 0}, 1, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftArm", 10, {1, 0, 0}, 2, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftForeArm", 11, {1, 0, 0}, 2, {0}, NULL, "rz rx ry"},
        {"mixamorig:LeftHand", 12, {1, 0, 0}, 1, {0}, NULL, "rz rx ry"},
    };
    amcik_skeleton sk;
    amcik_test_build(&sk, mixamo, 13, "tx ty tz rz rx ry", NULL, NULL, NULL, 0);
    static const char *const leg[] = {"mixamorig:LeftUpLeg", "mixamorig:LeftLeg",
                                      "mixamorig:LeftFoot", "mixamorig:LeftToeBase"};
    static const char *const arm[] = {"mixamorig:LeftShoulder", "mixamorig:LeftArm",
                                      "mixamorig:LeftForeArm", "mixamorig:LeftHand"};
    static const char *const spine[] = {"mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2",
                                        "mixamorig:Neck", "mixamorig:Head"};
    shortcut_expect(&sk, "mixamorig:LeftToeBase", "leg", 4, leg);
    shortcut_expect(&sk, "mixamorig:LeftHand", "arm", 4, arm);
    shortcut_expect(&sk, "mixamorig:Head", "spine", 5, spine);
    amcik_skeleton_release(&sk);

    static const amcik_test_bone plain[] = {
        {"chest", 0, {0, 1, 0}, 2, {0}, NULL, "rx ry rz"},
        {"LeftUpperArm", 1, {1, 0, 0}, 2, {0}, NULL, "rx ry rz"},
        {"LeftLowerArm", 2, {1, 0, 0}, 2, {0}, NULL, "rx"},
        {"LeftHand", 3, {1, 0, 0}, 1, {0}, NULL, "rx rz"},
        {"leg", 0, {0, -1, 0}, 3, {0}, NULL, "rx"},
        {"foot", 5, {0, -1, 0}, 1, {0}, NULL, "rx"},
    };
    amcik_test_build(&sk, plain, 6, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    static const char *const upper[] = {"LeftUpperArm", "LeftLowerArm", "LeftHand"};
    static const char *const chest[] = {"chest", "LeftUpperArm", "LeftLowerArm", "LeftHand"};
    static const char *const named[] = {"leg", "foot"};
    shortcut_expect(&sk, "LeftHand", "arm", 3, upper);     /* no clavicle: the upper arm */
    shortcut_expect(&sk, "LeftHand", "spine", 4, chest);   /* no spine bone: the chest */
    shortcut_expect(&sk, "foot", "leg", 2, named);         /* the bone called leg */
    amcik_skeleton_release(&sk);

    static const amcik_test_bone stiff[] = {
        {"lfemur", 0, {0, -1, 0}, 3, {0}, NULL, NULL},
        {"ltibia", 1, {0, -1, 0}, 3, {0}, NULL, NULL},
    };
    amcik_test_build(&sk, stiff, 2, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    amcik_script s;
    amcik_error err;
    char buf[512];
    assert_int_equal(parse(CON("    effector: ltibia\n    chain: leg\n    pin: first\n"), &sk, &s,
                           &err), AMCIK_E_DATA);
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "t.yaml:5:12: constraint 'c' can move nothing: chain 'leg' of "
                             "effector 'ltibia' resolved to lfemur..ltibia, which has no "
                             "channels, and the 'root' section frees none");
    amcik_skeleton_release(&sk);
}

/* ---- frames: contacts -------------------------------------------------- */

static void test_frames_contacts(void **state)
{
    const amcik_skeleton *sk = *state;
    amcik_script s;
    parse_ok("version: 1\nunits: cm\ncontacts: {height: 2, min_frames: 6}\nconstraints:\n"
             "  - {name: a, effector: ltoes, chain: leg, frames: contacts, pin: first,\n"
             "     contacts: {speed: 1, floor: auto}}\n"
             "  - {name: b, effector: rtoes, chain: leg, frames: \"contacts\", pin: mean}\n"
             "  - {name: c, effector: lhand, chain: arm, offset: [0, 1, 0]}\n",
             sk, &s);
    const amcik_constraint *a = &s.constraints[0], *b = &s.constraints[1], *c = &s.constraints[2];
    assert_int_equal(a->frames_contacts, 1);
    assert_int_equal(a->frames.all, 0);
    assert_int_equal(a->frames.n, 0);
    assert_int_equal(a->contacts.height_auto, 0);
    assert_true(a->contacts.height == 2 * 0.45 / 2.54);
    assert_int_equal(a->contacts.speed_auto, 0);
    assert_true(a->contacts.speed == 1 * 0.45 / 2.54);
    assert_int_equal(a->contacts.floor_auto, 1);
    assert_int_equal(a->contacts.min_frames, 6);
    assert_int_equal(b->frames_contacts, 1);
    assert_int_equal(b->contacts.speed_auto, 1);
    assert_int_equal(b->contacts.min_frames, 6);
    assert_int_equal(c->frames_contacts, 0);
    assert_int_equal(c->frames.all, 1);
    assert_int_equal(s.contacts_resolved, 0);
    amcik_script_release(&s);
    /* The top-level frames: contacts is inherited; a constraint's own
     * frames replace it. */
    parse_ok("version: 1\nframes: contacts\nconstraints:\n"
             "  - {name: a, effector: ltoes, chain: leg, pin: first}\n"
             "  - {name: b, effector: rtoes, chain: leg, pin: first, frames: 1-5}\n", sk, &s);
    assert_int_equal(s.frames_contacts, 1);
    assert_int_equal(s.constraints[0].frames_contacts, 1);
    assert_int_equal(s.constraints[1].frames_contacts, 0);
    assert_int_equal(s.constraints[1].frames.n, 1);
    amcik_script_release(&s);
}

/* ---- Errors, inline --------------------------------------------------- */

struct bad {
    const char *yaml;
    const char *want;   /* amcik_error_format() output */
};

#define LONG_NAME "nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn"   /* 64 */
#define NEST10 "[[[[[[[[[["
#define UNNEST10 "]]]]]]]]]]"

static const struct bad bad_rows[] = {
    /* The document */
    {"", "t.yaml:1:1: the script is empty"},
    {"# nothing\n", "t.yaml:2:1: the script is empty"},
    {"---\n", "t.yaml:2:1: the script is empty"},
    {"~\n", "t.yaml:1:1: the script is empty"},
    {"- 1\n", "t.yaml:1:1: the script must be a mapping of keys like 'version: 1', found a list "
              "of 1 item"},
    {"hello\n", "t.yaml:1:1: the script must be a mapping of keys like 'version: 1', found "
                "'hello'"},
    {"version: 1\n---\nversion: 1\n",
     "t.yaml:2:1: multiple documents are not supported (a script is one document)"},
    {"version: 1\nsolver: [1\n", "t.yaml:3:1: invalid YAML: did not find expected ',' or ']' "
                                 "(while parsing a flow sequence at line 2, column 9)"},
    {"version: 1\nsolver:\n\tmethod: dls\n",
     "t.yaml:3:1: invalid YAML: found character that cannot start any token (while scanning "
     "for the next token at line 3, column 1)"},
    {"version: 1\na: b: c\n", "t.yaml:2:5: invalid YAML: mapping values are not allowed in this "
                              "context"},
    {"version: 1\nx: 'abc\n", "t.yaml:3:1: invalid YAML: found unexpected end of stream (while "
                              "scanning a quoted scalar at line 2, column 4)"},
    {"version: 1\n\xff\n", "t.yaml:2:1: invalid YAML: invalid leading UTF-8 octet (0xFF)"},
    {"version: 1\nsolver: &s {}\n", "t.yaml:2:9: anchors are not supported"},
    {"version: 1\nsolver: *s\n", "t.yaml:2:9: aliases are not supported"},
    {"version: !!int 1\n", "t.yaml:1:10: tags are not supported"},
    {"version: 1\nversion: 1\n", "t.yaml:2:1: duplicate key 'version' (first at line 1)"},
    {"version: 1\nsolver:\n  damping: 1\n  damping: 2\n",
     "t.yaml:4:3: duplicate key 'damping' (first at line 3)"},
    {"version: 1\n? [a]\n: 1\n", "t.yaml:2:3: mapping keys must be names, found a list"},
    {"version: 1\n? {a: 1}\n: 1\n", "t.yaml:2:3: mapping keys must be names, found a mapping"},
    {"version: 1\nsolver: {method: \"a\\0b\"}\n",
     "t.yaml:2:18: strings must not contain NUL characters"},
    {"version: 1\nx: " NEST10 NEST10 NEST10 "[[[" UNNEST10 UNNEST10 UNNEST10 "]]]\n",
     "t.yaml:2:36: the script nests too deeply (more than 32 levels)"},
    /* version */
    {"solver: {}\n", "t.yaml:1:1: the script has no 'version' (add 'version: 1')"},
    {"version: 2\n", "t.yaml:1:10: unsupported version 2 (this program reads version 1)"},
    {"bogus: 1\nversion: 2\n", "t.yaml:2:10: unsupported version 2 (this program reads version 1)"},
    {"version: 0\n", "t.yaml:1:10: unsupported version 0 (this program reads version 1)"},
    {"version: 1.0\n", "t.yaml:1:10: 'version' must be an integer, found '1.0'"},
    {"version: \"1\"\n", "t.yaml:1:10: 'version' must be an integer, found the string '1'"},
    {"version:\n", "t.yaml:1:9: 'version' must be an integer, found nothing"},
    /* top-level keys */
    {"version: 1\nconstraint: []\n",
     "t.yaml:2:1: unknown key 'constraint' (did you mean 'constraints'?)"},
    {"version: 1\nbanana: 1\n", "t.yaml:2:1: unknown key 'banana'"},
    {"version: 1\nFrames: all\n", "t.yaml:2:1: unknown key 'Frames' (did you mean 'frames'?)"},
    /* solver */
    {"version: 1\nsolver: {tolerence: 1}\n",
     "t.yaml:2:10: unknown key 'tolerence' in 'solver' (did you mean 'tolerance'?)"},
    {"version: 1\nsolver: {iterations: 1}\n", "t.yaml:2:10: unknown key 'iterations' in 'solver'"},
    {"version: 1\nsolver: 5\n", "t.yaml:2:9: 'solver' must be a mapping, found '5'"},
    {"version: 1\nsolver: []\n", "t.yaml:2:9: 'solver' must be a mapping, found a list of 0 "
                                 "items"},
    {"version: 1\nsolver: {method: sdl}\n",
     "t.yaml:2:18: 'method' must be one of pinv, dls, sdls, found 'sdl'"},
    {"version: 1\nsolver: {method: [dls]}\n",
     "t.yaml:2:18: 'method' must be one of pinv, dls, sdls, found a list of 1 item"},
    {"version: 1\nsolver: {tolerance: 0}\n",
     "t.yaml:2:21: 'tolerance' must be greater than 0, found '0'"},
    {"version: 1\nsolver: {tolerance: -1e-3}\n",
     "t.yaml:2:21: 'tolerance' must be greater than 0, found '-1e-3'"},
    {"version: 1\nsolver: {tolerance: .nan}\n",
     "t.yaml:2:21: 'tolerance' must be a finite number, found '.nan'"},
    {"version: 1\nsolver: {tolerance: .inf}\n",
     "t.yaml:2:21: 'tolerance' must be a finite number, found '.inf'"},
    {"version: 1\nsolver: {tolerance: -.Inf}\n",
     "t.yaml:2:21: 'tolerance' must be a finite number, found '-.Inf'"},
    {"version: 1\nsolver: {tolerance: 1e999}\n",
     "t.yaml:2:21: 'tolerance' must be a finite number, found '1e999'"},
    {"version: 1\nsolver: {tolerance: nan}\n",
     "t.yaml:2:21: 'tolerance' must be a finite number, found 'nan'"},
    {"version: 1\nsolver: {tolerance: abc}\n",
     "t.yaml:2:21: 'tolerance' must be a number, found 'abc'"},
    {"version: 1\nsolver: {tolerance: 0x10}\n",
     "t.yaml:2:21: 'tolerance' must be a number, found '0x10'"},
    {"version: 1\nsolver: {tolerance: 1e}\n", "t.yaml:2:21: 'tolerance' must be a number, found "
                                              "'1e'"},
    {"version: 1\nsolver: {tolerance: 1_000}\n",
     "t.yaml:2:21: 'tolerance' must be a number, found '1_000'"},
    {"version: 1\nsolver: {tolerance: \"1e-4\"}\n",
     "t.yaml:2:21: 'tolerance' must be a number, found the string '1e-4'"},
    {"version: 1\nsolver: {tolerance: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa}\n",
     "t.yaml:2:21: 'tolerance' must be a number, found 'aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa...'"},
    {"version: 1\nsolver: {tolerance: [1]}\n",
     "t.yaml:2:21: 'tolerance' must be a number, found a list of 1 item"},
    {"version: 1\nsolver:\n  tolerance:\n", "t.yaml:3:13: 'tolerance' must be a number, found "
                                            "nothing"},
    {"version: 1\nsolver: {max_iterations: 1.5}\n",
     "t.yaml:2:26: 'max_iterations' must be an integer, found '1.5'"},
    {"version: 1\nsolver: {max_iterations: 1e2}\n",
     "t.yaml:2:26: 'max_iterations' must be an integer, found '1e2'"},
    {"version: 1\nsolver: {max_iterations: 0}\n",
     "t.yaml:2:26: 'max_iterations' must be at least 1, found '0'"},
    {"version: 1\nsolver: {max_iterations: 99999999999999999999}\n",
     "t.yaml:2:26: 'max_iterations' must be at most 100000, found '99999999999999999999'"},
    {"version: 1\nsolver: {max_iterations: 100001}\n",
     "t.yaml:2:26: 'max_iterations' must be at most 100000, found '100001'"},
    {"version: 1\nsolver: {coherence: 2147483647}\n",
     "t.yaml:2:21: 'coherence' must be at most 120, found '2147483647'"},
    {"version: 1\nsolver: {coherence: -1}\n",
     "t.yaml:2:21: 'coherence' must be at least 0, found '-1'"},
    {"version: 1\nsolver:\n  coherence_passes: 11\n",
     "t.yaml:3:21: 'coherence_passes' must be at most 10, found '11'"},
    {"version: 1\nsolver: {max_iterations: -99999999999999999999}\n",
     "t.yaml:2:26: 'max_iterations' must be at least 1, found '-99999999999999999999'"},
    {"version: 1\nsolver: {damping: -0.1}\n",
     "t.yaml:2:19: 'damping' must be at least 0, found '-0.1'"},
    {"version: 1\nsolver: {stay_close: -1}\n",
     "t.yaml:2:22: 'stay_close' must be at least 0, found '-1'"},
    {"version: 1\nsolver: {joint_limits: yes}\n",
     "t.yaml:2:24: 'joint_limits' must be true or false, found 'yes'"},
    {"version: 1\nsolver: {joint_limits: 1}\n",
     "t.yaml:2:24: 'joint_limits' must be true or false, found '1'"},
    {"version: 1\nsolver: {joint_limits: 'true'}\n",
     "t.yaml:2:24: 'joint_limits' must be true or false, found the string 'true'"},
    /* frames */
    {"version: 1\nframes: \"1-x\"\n",
     "t.yaml:2:10: expected a frame number or range like '10-20', found '1-x'"},
    {"version: 1\nframes: 20-10\n", "t.yaml:2:9: frame range '20-10' ends before it starts"},
    {"version: 1\nframes: -3\n",
     "t.yaml:2:9: expected a frame number or range like '10-20', found '-3'"},
    {"version: 1\nframes: 1.5\n",
     "t.yaml:2:9: expected a frame number or range like '10-20', found '1.5'"},
    {"version: 1\nframes:\n",
     "t.yaml:2:8: expected a frame number or range like '10-20', found nothing"},
    {"version: 1\nframes: []\n", "t.yaml:2:9: 'frames' is an empty list (write all, or frame "
                                 "numbers)"},
    {"version: 1\nframes: {a: 1}\n", "t.yaml:2:9: 'frames' must be all, frame numbers or ranges "
                                     "like '10-20', found a mapping"},
    {"version: 1\nframes: [1, [2]]\n", "t.yaml:2:13: 'frames' items must be frame numbers or "
                                       "ranges like '10-20', found a list of 1 item"},
    {"version: 1\nframes: [all, 5]\n", "t.yaml:2:15: 'all' cannot be combined with frame "
                                       "numbers"},
    {"version: 1\nframes: [1, 'x']\n",
     "t.yaml:2:14: expected a frame number or range like '10-20', found 'x'"},
    {"version: 1\nframes: 1000000000\n",
     "t.yaml:2:9: frame numbers must be at most 999999999, found '1000000000'"},
    /* root */
    {"version: 1\nroot: {translate: [w]}\n", "t.yaml:2:20: 'translate' axes are x, y and z, "
                                             "found 'w'"},
    {"version: 1\nroot: {translate: [xy]}\n", "t.yaml:2:20: 'translate' axes are x, y and z, "
                                              "found 'xy'"},
    {"version: 1\nroot: {translate: [y, y]}\n", "t.yaml:2:23: 'translate' lists axis 'y' twice"},
    {"version: 1\nroot: {translate: y}\n", "t.yaml:2:19: 'translate' must be true, false or a "
                                           "list of axes like [x, z], found 'y'"},
    {"version: 1\nroot: {rotate: 1}\n", "t.yaml:2:16: 'rotate' must be true or false, found '1'"},
    {"version: 1\nroot: {scale: 1}\n", "t.yaml:2:8: unknown key 'scale' in 'root'"},
    {"version: 1\nroot: {rotat: true}\n",
     "t.yaml:2:8: unknown key 'rotat' in 'root' (did you mean 'rotate'?)"},
    /* constraints: the list and names */
    {"version: 1\nconstraints: {}\n", "t.yaml:2:14: 'constraints' must be a list, found a "
                                      "mapping"},
    {"version: 1\nconstraints:\n", "t.yaml:2:13: 'constraints' must be a list, found nothing"},
    {"version: 1\nconstraints: [5]\n", "t.yaml:2:15: each constraint must be a mapping of keys, "
                                       "found '5'"},
    {"version: 1\nconstraints:\n  - effector: lfoot\n", "t.yaml:3:5: constraint 1 has no "
                                                        "'name'"},
    {"version: 1\nconstraints:\n  - name: ''\n", "t.yaml:3:11: 'name' must be a non-empty string, "
                                                 "found the string ''"},
    {"version: 1\nconstraints:\n  - name: [a]\n", "t.yaml:3:11: 'name' must be a non-empty string, "
                                                  "found a list of 1 item"},
    {"version: 1\nconstraints:\n  - name: " LONG_NAME "\n",
     "t.yaml:3:11: 'name' is too long (at most 63 characters)"},
    {"version: 1\nconstraints:\n"
     "  - {name: a, effector: lfoot, chain: lfemur, pin: first}\n"
     "  - {name: b, effector: lfoot, chain: lfemur, pin: first}\n"
     "  - {name: a, effector: lfoot, chain: lfemur, pin: first}\n",
     "t.yaml:5:12: duplicate constraint name 'a' (first at line 3)"},
    /* constraints: keys */
    {CON("    efector: lfoot\n"),
     "t.yaml:4:5: unknown key 'efector' in constraint 'c' (did you mean 'effector'?)"},
    {CON("    chain: lfemur\n    pin: first\n"), "t.yaml:3:5: constraint 'c' needs an 'effector'"},
    {CON("    effector: lfoot\n    pin: first\n"), "t.yaml:3:5: constraint 'c' needs a 'chain'"},
    {CON("    effector: lfoot\n    chain: lfemur\n"),
     "t.yaml:3:5: constraint 'c' needs a target: one of pin, position, offset, keys, above"},
    {CON("    effector: lfoot\n    chain: lfemur\n    pin: first\n    position: [1, 2, 3]\n"),
     "t.yaml:7:5: constraint 'c' has two targets, 'pin' and 'position' (it may have only one)"},
    {CON("    above: 0\n    keys: [{frame: 1, position: [1, 2, 3]}]\n"),
     "t.yaml:5:5: constraint 'c' has two targets, 'above' and 'keys' (it may have only one)"},
    {CON("    effector: lfemor\n"),
     "t.yaml:4:15: bone 'lfemor' is not in the skeleton (did you mean 'lfemur'?)"},
    {CON("    effector: banana\n"), "t.yaml:4:15: bone 'banana' is not in the skeleton"},
    {CON("    effector: [lfoot]\n"), "t.yaml:4:15: 'effector' must be a bone name, found a list "
                                     "of 1 item"},
    {CON("    effector: lfoot\n    chain: rfemur\n    pin: first\n"),
     "t.yaml:5:12: chain bone 'rfemur' does not lead to effector 'lfoot'"},
    {CON("    effector: lfemur\n    chain: ltibia\n    pin: first\n"),
     "t.yaml:5:12: chain bone 'ltibia' does not lead to effector 'lfemur'"},
    {CON("    effector: lfoot\n    chain: lfemr\n    pin: first\n"),
     "t.yaml:5:12: bone 'lfemr' is not in the skeleton (did you mean 'lfemur'?)"},
    {CON("    effector: lfoot\n    chain: [root, lfemur]\n    pin: first\n"),
     "t.yaml:5:13: chain bone 'root' cannot be listed: the 'root' section decides which root "
     "channels move"},
    {CON("    effector: lfoot\n    chain: [lfemur, ltibia, lfemur]\n    pin: first\n"),
     "t.yaml:5:29: 'chain' lists bone 'lfemur' twice"},
    {CON("    effector: lfoot\n    chain: [lfemur, rtibia]\n    pin: first\n"),
     "t.yaml:5:21: chain bone 'rtibia' does not lead to effector 'lfoot'"},
    {CON("    effector: lfoot\n    chain: []\n    pin: first\n"),
     "t.yaml:5:12: 'chain' must be a bone or a list of bones, found a list of 0 items"},
    {CON("    effector: lfoot\n    chain: {lfemur: 1}\n    pin: first\n"),
     "t.yaml:5:12: 'chain' must be a bone or a list of bones, found a mapping"},
    {CON("    effector: lfoot\n    chain:\n    pin: first\n"),
     "t.yaml:5:11: 'chain' must be a bone name, found nothing"},
    {CON("    effector: lhipjoint\n    chain: lhipjoint\n    pin: first\n"),
     "t.yaml:5:12: constraint 'c' can move nothing: its chain has no channels and the 'root' "
     "section frees none"},
    {CON("    effector: root\n    chain: root\n    pin: first\n"),
     "t.yaml:5:12: constraint 'c' can move nothing: its chain has no channels and the 'root' "
     "section frees none"},
    {CON("    position: [1, 2]\n"), "t.yaml:4:15: 'position' must be a list of 3 numbers, found a "
                                    "list of 2 items"},
    {CON("    position: [1, x, 3]\n"), "t.yaml:4:19: 'position' must be a list of 3 numbers, "
                                       "found 'x'"},
    {CON("    position: [1, .nan, 3]\n"), "t.yaml:4:19: 'position' must be a list of 3 finite "
                                          "numbers, found '.nan'"},
    {CON("    position: [1, 2, 1e999]\n"), "t.yaml:4:22: 'position' must be a list of 3 finite "
                                           "numbers, found '1e999'"},
    {CON("    offset: 5\n"), "t.yaml:4:13: 'offset' must be a list of 3 numbers, found '5'"},
    {CON("    point: [1, 2, 3, 4]\n"), "t.yaml:4:12: 'point' must be a list of 3 numbers, found a "
                                       "list of 4 items"},
    {CON("    point: [1, [2], 3]\n"), "t.yaml:4:16: 'point' must be a list of 3 numbers, found a "
                                      "list of 1 item"},
    {CON("    pin: last\n"), "t.yaml:4:10: 'pin' must be one of first, mean, found 'last'"},
    {CON("    effector: lfoot\n    chain: lfemur\n    pin: first\n    interpolation: smooth\n"),
     "t.yaml:7:5: 'interpolation' applies only to a 'keys' target"},
    {CON("    interpolation: cubic\n"), "t.yaml:4:20: 'interpolation' must be one of linear, "
                                        "smooth, found 'cubic'"},
    {CON("    orientation: target\n"), "t.yaml:4:18: 'orientation' must be one of source, found "
                                       "'target'"},
    {CON("    blend: -1\n"), "t.yaml:4:12: 'blend' must be at least 0, found '-1'"},
    {CON("    blend: 2.5\n"), "t.yaml:4:12: 'blend' must be an integer, found '2.5'"},
    {CON("    weight: 0\n"), "t.yaml:4:13: 'weight' must be greater than 0, found '0'"},
    {CON("    weight: -2\n"), "t.yaml:4:13: 'weight' must be greater than 0, found '-2'"},
    {CON("    above: x\n"), "t.yaml:4:12: 'above' must be a number, found 'x'"},
    {CON("    frames: \"1,x\"\n"),
     "t.yaml:4:16: expected a frame number or range like '10-20', found 'x'"},
    {CON("    frames: 9-3\n"), "t.yaml:4:13: frame range '9-3' ends before it starts"},
    /* keys */
    {CON("    keys: []\n"), "t.yaml:4:11: 'keys' must have at least one key"},
    {CON("    keys: 5\n"), "t.yaml:4:11: 'keys' must be a list like [{frame: 1, position: [0, 0, "
                           "0]}], found '5'"},
    {CON("    keys: [5]\n"), "t.yaml:4:12: each key must be a mapping like {frame: 1, position: "
                             "[0, 0, 0]}, found '5'"},
    {CON("    keys: [{frame: 1}]\n"), "t.yaml:4:12: a key needs a 'position'"},
    {CON("    keys: [{position: [1, 2, 3]}]\n"), "t.yaml:4:12: a key needs a 'frame'"},
    {CON("    keys: [{frame: 1, postion: [1, 2, 3]}]\n"),
     "t.yaml:4:23: unknown key 'postion' in a 'keys' item (did you mean 'position'?)"},
    {CON("    keys: [{frame: 1, frame: 2}]\n"), "t.yaml:4:23: duplicate key 'frame' (first at "
                                                "line 4)"},
    {CON("    keys:\n      - {frame: 10, position: [0, 0, 0]}\n"
         "      - {frame: 5, position: [0, 0, 0]}\n"),
     "t.yaml:6:17: key frames must increase: frame 5 comes after frame 10"},
    {CON("    keys:\n      - {frame: 5, position: [0, 0, 0]}\n"
         "      - {frame: 5, position: [0, 0, 0]}\n"),
     "t.yaml:6:17: key frames must increase: frame 5 comes after frame 5"},
    {CON("    keys: [{frame: -1, position: [0, 0, 0]}]\n"),
     "t.yaml:4:20: 'frame' must be at least 0, found '-1'"},
    {CON("    keys: [{frame: '3', position: [0, 0, 0]}]\n"),
     "t.yaml:4:20: 'frame' must be an integer, found the string '3'"},
    {CON("    keys: [{frame: 1, position: [0, 0]}]\n"),
     "t.yaml:4:33: 'position' must be a list of 3 numbers, found a list of 2 items"},
    /* retarget */
    {"version: 1\nretarget: 5\n", "t.yaml:2:11: 'retarget' must be a mapping, found '5'"},
    {"version: 1\nretarget: {too: x}\n",
     "t.yaml:2:12: unknown key 'too' in 'retarget' (did you mean 'to'?)"},
    {"version: 1\nretarget: {to: []}\n", "t.yaml:2:16: 'to' must be a path, found a list of 0 "
                                         "items"},
    {"version: 1\nretarget: {to: }\n", "t.yaml:2:16: 'to' must be a path, found nothing"},
    {"version: 1\nretarget: {map: {lfemor: x}}\n",
     "t.yaml:2:18: bone 'lfemor' is not in the skeleton (did you mean 'lfemur'?)"},
    {"version: 1\nretarget: {map: {lfoot: [a]}}\n",
     "t.yaml:2:25: 'lfoot' must be a bone name, found a list of 1 item"},
    {"version: 1\nretarget: {map: {lfoot: foot, rfoot: foot}}\n",
     "t.yaml:2:38: 'map' sends both 'lfoot' and 'rfoot' to 'foot'"},
    {"version: 1\nretarget: {map: {lfoot: a, lfoot: b}}\n",
     "t.yaml:2:28: duplicate key 'lfoot' (first at line 2)"},
    {"version: 1\nretarget: {map: 5}\n", "t.yaml:2:17: 'map' must be auto, names or a mapping of "
                                         "source bone to target bone, found '5'"},
    {"version: 1\nretarget: {root_scale: 0}\n",
     "t.yaml:2:24: 'root_scale' must be greater than 0, found '0'"},
    {"version: 1\nretarget: {root_scale: big}\n",
     "t.yaml:2:24: 'root_scale' must be auto or a number, found 'big'"},
    {"version: 1\nretarget: {root_scale: .inf}\n",
     "t.yaml:2:24: 'root_scale' must be auto or a finite number, found '.inf'"},
    {"version: 1\nretarget: {follow: [lfoot, lfoot]}\n",
     "t.yaml:2:28: 'follow' lists bone 'lfoot' twice"},
    {"version: 1\nretarget: {follow: lfoot}\n",
     "t.yaml:2:20: 'follow' must be a list of bones, found 'lfoot'"},
    {"version: 1\nretarget: {follow: [lfot]}\n",
     "t.yaml:2:21: bone 'lfot' is not in the skeleton (did you mean 'lfoot'?)"},
    {"version: 1\nretarget: {contacts: 5}\n", "t.yaml:2:22: 'contacts' must be a mapping, found "
                                              "'5'"},
    {"version: 1\nretarget: {contacts: {hieght: 1}}\n",
     "t.yaml:2:23: unknown key 'hieght' in 'contacts' (did you mean 'height'?)"},
    {"version: 1\nretarget: {contacts: {feet: [ltoe]}}\n",
     "t.yaml:2:30: bone 'ltoe' is not in the skeleton (did you mean 'ltoes'?)"},
    {"version: 1\nretarget: {contacts: {floor: low}}\n",
     "t.yaml:2:30: 'floor' must be auto or a number, found 'low'"},
    {"version: 1\nretarget: {contacts: {height: 0}}\n",
     "t.yaml:2:31: 'height' must be greater than 0, found '0'"},
    {"version: 1\nretarget: {contacts: {speed: -1}}\n",
     "t.yaml:2:30: 'speed' must be greater than 0, found '-1'"},
    {"version: 1\nretarget: {contacts: {min_frames: 0}}\n",
     "t.yaml:2:35: 'min_frames' must be at least 1, found '0'"},
    {"version: 1\nretarget: {contacts: {min_frames: auto}}\n",
     "t.yaml:2:35: 'min_frames' must be an integer, found 'auto'"},
    /* units */
    {"version: 1\nunits: cn\n",
     "t.yaml:2:8: 'units' must be one of file, m, cm, mm, in, found 'cn' (did you mean 'cm'?)"},
    {"version: 1\nunits: inch\n",
     "t.yaml:2:8: 'units' must be one of file, m, cm, mm, in, found 'inch' (did you mean 'in'?)"},
    {"version: 1\nunits: furlong\n",
     "t.yaml:2:8: 'units' must be one of file, m, cm, mm, in, found 'furlong'"},
    {"version: 1\nunits: [cm]\n",
     "t.yaml:2:8: 'units' must be one of file, m, cm, mm, in, found a list of 1 item"},
    {"version: 1\nunit: cm\n", "t.yaml:2:1: unknown key 'unit' (did you mean 'units'?)"},
    {CON("    offset: [0, 10 cn, 0]\n"),
     "t.yaml:4:20: unknown unit 'cn' (did you mean 'cm'?): a length takes m, cm, mm or in"},
    {CON("    offset: [0, 10cn, 0]\n"),
     "t.yaml:4:19: unknown unit 'cn' (did you mean 'cm'?): a length takes m, cm, mm or in"},
    {CON("    offset: [0, 10 parsecs, 0]\n"),
     "t.yaml:4:20: unknown unit 'parsecs': a length takes m, cm, mm or in"},
    {CON("    offset: [0, 10 file, 0]\n"),
     "t.yaml:4:20: unknown unit 'file': a length takes m, cm, mm or in"},
    {CON("    offset: [0, 10 c m, 0]\n"),
     "t.yaml:4:17: 'offset' must be a list of 3 numbers, found '10 c m'"},
    {CON("    above: 5em\n"), "t.yaml:4:12: 'above' must be a number, found '5em'"},
    {CON("    above: 1e999 cm\n"), "t.yaml:4:12: 'above' must be a finite number, found '1e999 cm'"},
    {CON("    above: '3 cm'\n"), "t.yaml:4:12: 'above' must be a number, found the string '3 cm'"},
    {CON("    above: 1e308 m\n"),
     "t.yaml:4:12: 'above' must be a finite length, found '1e308 m' (past 1.8e308 in the "
     "skeleton's units)"},
    {CON("    weight: 2 cm\n"), "t.yaml:4:13: 'weight' is not a length and takes no unit, found "
                               "'2 cm'"},
    {CON("    blend: 4 cm\n"), "t.yaml:4:12: 'blend' must be an integer, found '4 cm'"},
    {"version: 1\nsolver: {tolerance: 0 mm}\n",
     "t.yaml:2:21: 'tolerance' must be greater than 0, found '0 mm'"},
    {"version: 1\nsolver: {damping: 0.1 m}\n",
     "t.yaml:2:19: 'damping' is not a length and takes no unit, found '0.1 m'"},
    {"version: 1\nretarget: {root_scale: 2 cm}\n",
     "t.yaml:2:24: 'root_scale' is not a length and takes no unit, found '2 cm'"},
    {"version: 1\nretarget: {contacts: {height: 2 km}}\n",
     "t.yaml:2:33: unknown unit 'km' (did you mean 'm'?): a length takes m, cm, mm or in"},
    {"version: 1\nretarget: {contacts: {height: -2 cm}}\n",
     "t.yaml:2:31: 'height' must be greater than 0, found '-2 cm'"},
    /* chain shortcuts */
    {CON("    effector: lhand\n    chain: leg\n    pin: first\n"),
     "t.yaml:5:12: chain 'leg' of effector 'lhand' finds no thigh (lfemur, LeftUpLeg) on the way "
     "from it to the root"},
    {CON("    effector: ltoes\n    chain: arm\n    pin: first\n"),
     "t.yaml:5:12: chain 'arm' of effector 'ltoes' finds no clavicle or upper arm (lclavicle, "
     "LeftShoulder, lhumerus, LeftArm) on the way from it to the root"},
    {CON("    effector: rfoot\n    chain: spine\n    pin: first\n"),
     "t.yaml:5:12: chain 'spine' of effector 'rfoot' finds no spine or chest bone (lowerback, "
     "Spine, thorax, Chest) on the way from it to the root"},
    {CON("    effector: lhand\n    chain: lge\n    pin: first\n"),
     "t.yaml:5:12: chain 'lge' is neither a bone of the skeleton nor one of leg, arm, spine (did "
     "you mean 'leg'?)"},
    {CON("    effector: lhand\n    chain: [arm]\n    pin: first\n"),
     "t.yaml:5:13: bone 'arm' is not in the skeleton"},
    /* frames: contacts and contacts: */
    {"version: 1\nframes: [contacts, 5]\n",
     "t.yaml:2:10: 'contacts' cannot be combined with frame numbers (write 'frames: contacts' "
     "alone)"},
    {"version: 1\nframes: contact\n",
     "t.yaml:2:9: 'frames' must be all, contacts, or frame numbers and ranges like '10-20', found "
     "'contact' (did you mean 'contacts'?)"},
    {CON("    frames: [1, contats]\n"),
     "t.yaml:4:17: 'frames' must be all, contacts, or frame numbers and ranges like '10-20', "
     "found 'contats' (did you mean 'contacts'?)"},
    {CON("    effector: lfoot\n    chain: lfemur\n    pin: first\n    contacts: {height: 1}\n"),
     "t.yaml:7:5: 'contacts' applies only to a constraint with 'frames: contacts'"},
    {CON("    contacts: {hieght: 1}\n"),
     "t.yaml:4:16: unknown key 'hieght' in 'contacts' (did you mean 'height'?)"},
    {CON("    contacts: {feet: [ltoes]}\n"), "t.yaml:4:16: unknown key 'feet' in 'contacts'"},
    {"version: 1\ncontacts: {speed: 0}\n", "t.yaml:2:19: 'speed' must be greater than 0, found '0'"},
    {"version: 1\ncontacts: {floor: auto, min_frames: 0}\n",
     "t.yaml:2:37: 'min_frames' must be at least 1, found '0'"},
    {"version: 1\ncontacts: 5\n", "t.yaml:2:11: 'contacts' must be a mapping, found '5'"},
    {"version: 1\ncontact: {}\n", "t.yaml:2:1: unknown key 'contact' (did you mean 'contacts'?)"},
};

static void test_errors(void **state)
{
    int failed = 0;
    for (size_t i = 0; i < sizeof bad_rows / sizeof bad_rows[0]; i++) {
        amcik_script s;
        amcik_error err;
        char buf[512];
        int rc = parse(bad_rows[i].yaml, *state, &s, &err);
        amcik_error_format(&err, buf, sizeof buf);
        if (rc != AMCIK_E_DATA || strcmp(buf, bad_rows[i].want) != 0) {
            print_error("row %zu: rc %d\n  got  %s\n  want %s\n", i, rc, buf, bad_rows[i].want);
            failed = 1;
        }
        /* Released on failure: nothing left to free, defaults back. */
        assert_int_equal(s.n_constraints, 0);
        assert_null(s.constraints);
        assert_null(s.retarget.follow);
        assert_int_equal(s.frames.all, 1);
        amcik_script_release(&s);
    }
    assert_false(failed);
}

static void test_error_context(void **state)
{
    amcik_script s;
    amcik_error err;
    assert_int_equal(parse("version: 1\nsolver:\n  damping: -3\n", *state, &s, &err),
                     AMCIK_E_DATA);
    assert_string_equal(err.context, "  damping: -3");
    assert_int_equal(parse("version: 1\r\nsolver: {method: x}\r\n", *state, &s, &err),
                     AMCIK_E_DATA);
    assert_string_equal(err.context, "solver: {method: x}");
    assert_int_equal(err.line, 2);
}

static void test_null_error_record(void **state)
{
    amcik_script s;
    static const char yaml[] = "version: 2\n";
    assert_int_equal(amcik_script_parse(&s, yaml, strlen(yaml), "t.yaml", *state, NULL),
                     AMCIK_E_DATA);
    amcik_script_release(&s);
}

/* ---- Errors, fixtures ------------------------------------------------- */

static void check_bad_fixture(const amcik_skeleton *sk, const char *name, int *failed)
{
    char path[4096];
    snprintf(path, sizeof path, "%s", amcik_test_data("scripts/"));
    snprintf(path + strlen(path), sizeof path - strlen(path), "%s", name);
    char *text = amcik_test_slurp(path, NULL);
    long line = 0, col = 0;
    int off = 0;
    assert_int_equal(sscanf(text, "# error: %ld:%ld: %n", &line, &col, &off), 2);
    char *want = text + off;
    want[strcspn(want, "\n")] = '\0';

    amcik_script s;
    amcik_error err;
    int rc = amcik_script_load(&s, path, sk, &err);
    if (rc != AMCIK_E_DATA || err.line != line || err.column != col || strcmp(err.msg, want) ||
        strcmp(err.path, path)) {
        print_error("%s: rc %d\n  got  %ld:%ld: %s\n  want %ld:%ld: %s\n", name, rc, err.line,
                    err.column, err.msg, line, col, want);
        *failed = 1;
    }
    amcik_script_release(&s);
    free(text);
}

static int has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

static void test_bad_fixtures(void **state)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", amcik_test_data("scripts"));
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0, failed = 0;
    for (struct dirent *e; (e = readdir(d));)
        if (strncmp(e->d_name, "bad-", 4) == 0 && has_suffix(e->d_name, ".yaml")) {
            check_bad_fixture(*state, e->d_name, &failed);
            n++;
        }
    closedir(d);
    assert_true(n >= 20);
    assert_false(failed);
}

/* ---- The motion checks ------------------------------------------------ */

/* A motion with only what the checks read: frames first..first+n-1. */
static void fake_motion(amcik_motion *m, long n, long first)
{
    memset(m, 0, sizeof *m);
    m->n_frames = n;
    m->frame_number = calloc((size_t)n + 1, sizeof *m->frame_number);
    assert_non_null(m->frame_number);
    for (long i = 0; i < n; i++)
        m->frame_number[i] = first + i;
}

static void check_motion_expect(const amcik_skeleton *sk, const char *yaml, long n, long first,
                                const char *want)
{
    amcik_script s;
    amcik_motion m;
    amcik_error err;
    char buf[512];
    parse_ok(yaml, sk, &s);
    fake_motion(&m, n, first);
    amcik_error_clear(&err);
    int rc = amcik_script_check_motion(&s, &m, &err);
    amcik_error_format(&err, buf, sizeof buf);
    if (want ? rc != AMCIK_E_DATA || strcmp(buf, want) : rc != AMCIK_OK) {
        print_error("check_motion: rc %d\n  got  %s\n  want %s\n", rc, buf, want ? want : "ok");
        fail();
    }
    free(m.frame_number);
    amcik_script_release(&s);
}

#define PIN(frames) CON("    effector: lfoot\n    chain: lfemur\n    pin: first\n" frames)

static void test_check_motion(void **state)
{
    const amcik_skeleton *sk = *state;
    check_motion_expect(sk, "version: 1\n", 250, 1, NULL);
    check_motion_expect(sk, PIN(""), 250, 1, NULL);
    check_motion_expect(sk, PIN(""), 0, 1, NULL);   /* all: fine with no frames */
    check_motion_expect(sk, PIN("    frames: 1-250\n"), 250, 1, NULL);
    check_motion_expect(sk, PIN("    frames: \"1, 7, 200-250\"\n"), 250, 1, NULL);
    check_motion_expect(sk, PIN("    frames: 300-400\n"), 250, 1,
                        "t.yaml:7:13: frames 300-400 are outside the motion (frames 1-250)");
    check_motion_expect(sk, PIN("    frames: \"1-5, 200-300\"\n"), 250, 1,
                        "t.yaml:7:19: frames 200-300 are partly outside the motion (frames "
                        "1-250)");
    check_motion_expect(sk, PIN("    frames: [0]\n"), 250, 1,
                        "t.yaml:7:14: frame 0 is outside the motion (frames 1-250)");
    check_motion_expect(sk, PIN("    frames: 5-20\n"), 100, 10,
                        "t.yaml:7:13: frames 5-20 are partly outside the motion (frames "
                        "10-109)");
    check_motion_expect(sk, PIN("    frames: 1-5\n"), 0, 1,
                        "t.yaml:7:13: frames 1-5 are outside the motion (it has no frames)");
    /* Inherited frames are reported where the script wrote them. */
    check_motion_expect(sk, "version: 1\nframes: 240-260\nconstraints:\n"
                            "  - {name: a, effector: lfoot, chain: lfemur, pin: first}\n",
                        250, 1,
                        "t.yaml:2:9: frames 240-260 are partly outside the motion (frames "
                        "1-250)");
    check_motion_expect(sk, CON("    effector: head\n    chain: lowerback\n"
                                "    keys: [{frame: 1, position: [0, 0, 0]},\n"
                                "           {frame: 260, position: [0, 0, 0]}]\n"),
                        250, 1,
                        "t.yaml:7:20: key frame 260 is outside the motion (frames 1-250)");
    check_motion_expect(sk, CON("    effector: head\n    chain: lowerback\n"
                                "    keys: [{frame: 1, position: [0, 0, 0]},\n"
                                "           {frame: 250, position: [0, 0, 0]}]\n"),
                        250, 1, NULL);
}

static void test_check_motion_with_create(void **state)
{
    const amcik_skeleton *sk = *state;
    amcik_script s;
    amcik_motion m;
    amcik_error err;
    parse_ok(PIN("    frames: 3-12\n"), sk, &s);
    assert_int_equal(amcik_motion_create(&m, sk, 10, 3, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_script_check_motion(&s, &m, &err), AMCIK_OK);
    amcik_motion_release(&m);
    assert_int_equal(amcik_motion_create(&m, sk, 9, 3, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_script_check_motion(&s, &m, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "frames 3-12 are partly outside the motion (frames 3-11)");
    amcik_motion_release(&m);
    amcik_script_release(&s);
}

/* ---- configs/ --------------------------------------------------------- */

static void test_configs(void **state)
{
    const amcik_skeleton *sk = *state;
    char dir[4096];
    const char *top = getenv("AMCIK_TOP");
    snprintf(dir, sizeof dir, "%s/configs", top && *top ? top : ".");
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0, failed = 0, combined = 0;
    amcik_motion walk, sample;
    fake_motion(&walk, 148, 1);   /* the shortest CMU walk or run in ../shared */
    fake_motion(&sample, 360, 1); /* motions/walk.amc, which demo-*.yaml are written for */
    for (struct dirent *e; (e = readdir(d));) {
        if (!has_suffix(e->d_name, ".yaml"))
            continue;
        char path[8192];
        amcik_script s;
        amcik_error err;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        int rc = amcik_script_load(&s, path, sk, &err);
        if (!rc)
            rc = amcik_script_check_motion(&s, strncmp(e->d_name, "demo-", 5) ? &walk : &sample, &err);
        if (rc) {
            char buf[512];
            amcik_error_format(&err, buf, sizeof buf);
            print_error("%s\n", buf);
            failed = 1;
        }
        if (!rc && strcmp(e->d_name, "plant-feet-lift-hands.yaml") == 0) {
            combined = 1;
            assert_int_equal(s.n_constraints, 4);
            for (int i = 0; i < s.n_constraints; i++)
                assert_int_equal(s.constraints[i].frames.all, 1);
        }
        amcik_script_release(&s);
        n++;
    }
    closedir(d);
    free(walk.frame_number);
    free(sample.frame_number);
    assert_false(failed);
    assert_true(combined);
    assert_true(n >= 7);
}

/* The bounds of the solver keys are accepted, one past them is not (the
 * rows of test_errors). */
static void test_solver_bounds(void **state)
{
    amcik_script s;
    parse_ok("version: 1\nsolver: {max_iterations: 100000, coherence: 120, coherence_passes: 10}\n",
             *state, &s);
    assert_int_equal(s.solver.max_iterations, AMCIK_MAX_ITERATIONS_MAX);
    assert_int_equal(s.solver.coherence, AMCIK_COHERENCE_MAX);
    assert_int_equal(s.solver.coherence_passes, AMCIK_COHERENCE_PASSES_MAX);
    amcik_script_release(&s);
}

/* 80,000 keys in one mapping: the duplicate check is a hash, not a scan
 * of the keys before (which took 17 s); the repeat at the end is found
 * and named with the line of the first. */
static void test_many_keys(void **state)
{
    enum { N = 80000 };
    size_t cap = (size_t)N * 16 + 64, len = 0;
    char *yaml = malloc(cap);
    assert_non_null(yaml);
    len += (size_t)snprintf(yaml + len, cap - len, "version: 1\n");
    for (int i = 0; i < N; i++)
        len += (size_t)snprintf(yaml + len, cap - len, "k%d: %d\n", i, i);
    len += (size_t)snprintf(yaml + len, cap - len, "k4711: 0\n");
    amcik_script s;
    amcik_error err;
    assert_int_equal(amcik_script_parse(&s, yaml, len, "t.yaml", *state, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "duplicate key 'k4711' (first at line 4713)");
    assert_int_equal(err.line, N + 2);
    assert_int_equal(err.column, 1);
    /* Without the repeat every key is read, and the first unknown one named. */
    len -= strlen("k4711: 0\n");
    assert_int_equal(amcik_script_parse(&s, yaml, len, "t.yaml", *state, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "unknown key 'k0'");
    assert_int_equal(err.line, 2);
    free(yaml);
}

/* The solver keys of the hard-frames issue: orientation_tolerance,
 * velocity_prior, max_jump and stiffness, their values and their errors. */
static void test_temporal_and_stiffness_keys(void **state)
{
    const amcik_skeleton *sk = *state;
    amcik_script s;
    parse_ok("version: 1\nsolver: {orientation_tolerance: 0.5, velocity_prior: 0, max_jump: 0,\n"
             "  stiffness: {rwrist: 0.25, lhand: 0}}\n", sk, &s);
    assert_near(s.solver.orientation_tolerance, 0.5, 0);
    assert_near(s.solver.velocity_prior, 0, 0);
    assert_near(s.solver.max_jump, 0, 0);
    assert_int_equal(s.solver.stiffness_anatomy, 1);
    assert_int_equal(s.solver.n_stiffness, 2);
    assert_int_equal(s.solver.stiffness_bone[0], amcik_skeleton_find_bone(sk, "rwrist"));
    assert_near(s.solver.stiffness_value[0], 0.25, 0);
    assert_int_equal(s.solver.stiffness_bone[1], amcik_skeleton_find_bone(sk, "lhand"));
    assert_near(s.solver.stiffness_value[1], 0, 0);
    amcik_script_release(&s);
    assert_null(s.solver.stiffness_bone);
    static const struct { const char *text; int anatomy; double all; } forms[] = {
        {"anatomy", 1, 0}, {"none", 0, 0}, {"0.5", 0, 0.5}, {"0", 0, 0}, {"{}", 1, 0},
    };
    for (size_t i = 0; i < sizeof forms / sizeof forms[0]; i++) {
        char yaml[128];
        snprintf(yaml, sizeof yaml, "version: 1\nsolver: {stiffness: %s, velocity_prior: 0.999}\n",
                 forms[i].text);
        parse_ok(yaml, sk, &s);
        assert_int_equal(s.solver.stiffness_anatomy, forms[i].anatomy);
        assert_near(s.solver.stiffness_all, forms[i].all, 0);
        assert_int_equal(s.solver.n_stiffness, 0);
        assert_near(s.solver.velocity_prior, 0.999, 0);
        amcik_script_release(&s);
    }
    static const struct bad rows[] = {
        {"version: 1\nsolver: {velocity_prior: 1}\n",
         "t.yaml:2:26: 'velocity_prior' must be below 1, found '1'"},
        {"version: 1\nsolver: {velocity_prior: -0.5}\n",
         "t.yaml:2:26: 'velocity_prior' must be at least 0, found '-0.5'"},
        {"version: 1\nsolver: {velocity_prior: x}\n",
         "t.yaml:2:26: 'velocity_prior' must be a number, found 'x'"},
        {"version: 1\nsolver: {orientation_tolerance: 0}\n",
         "t.yaml:2:33: 'orientation_tolerance' must be greater than 0, found '0'"},
        {"version: 1\nsolver: {max_jump: -1}\n",
         "t.yaml:2:20: 'max_jump' must be at least 0, found '-1'"},
        {"version: 1\nsolver: {stiffness: 1}\n",
         "t.yaml:2:21: 'stiffness' must be below 1, found '1'"},
        {"version: 1\nsolver: {stiffness: yes}\n",
         "t.yaml:2:21: 'stiffness' must be anatomy, none, a number or a mapping of bones to numbers, "
         "found 'yes'"},
        {"version: 1\nsolver: {stiffness: [rwrist]}\n",
         "t.yaml:2:21: 'stiffness' must be anatomy, none, a number or a mapping of bones to numbers, "
         "found a list of 1 item"},
        {"version: 1\nsolver: {stiffness: {rwrist: 1}}\n",
         "t.yaml:2:30: the stiffness of 'rwrist' must be below 1, found '1'"},
        {"version: 1\nsolver: {stiffness: {rwrist: -0.1}}\n",
         "t.yaml:2:30: 'rwrist' must be at least 0, found '-0.1'"},
        {"version: 1\nsolver: {stiffness: {rwrsit: 0.5}}\n",
         "t.yaml:2:22: bone 'rwrsit' is not in the skeleton (did you mean 'rwrist'?)"},
        {"version: 1\nsolver: {stiffnes: 0.5}\n",
         "t.yaml:2:10: unknown key 'stiffnes' in 'solver' (did you mean 'stiffness'?)"},
    };
    int failed = 0;
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        amcik_error err;
        char buf[512];
        int rc = parse(rows[i].yaml, sk, &s, &err);
        amcik_error_format(&err, buf, sizeof buf);
        if (rc != AMCIK_E_DATA || strcmp(buf, rows[i].want) != 0) {
            print_error("row %zu: rc %d\n  got  %s\n  want %s\n", i, rc, buf, rows[i].want);
            failed = 1;
        }
        assert_null(s.solver.stiffness_bone);
        amcik_script_release(&s);
    }
    assert_false(failed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_solver_bounds),
        cmocka_unit_test(test_many_keys),
        cmocka_unit_test(test_solver_opts_default),
        cmocka_unit_test(test_temporal_and_stiffness_keys),
        cmocka_unit_test(test_init_release),
        cmocka_unit_test(test_minimal_defaults),
        cmocka_unit_test(test_empty_sections_are_defaults),
        cmocka_unit_test(test_solver_values),
        cmocka_unit_test(test_booleans),
        cmocka_unit_test(test_numbers),
        cmocka_unit_test(test_frames_default_and_forms),
        cmocka_unit_test(test_root_translate),
        cmocka_unit_test(test_constraint_defaults),
        cmocka_unit_test(test_full_fixture),
        cmocka_unit_test(test_minimal_fixture),
        cmocka_unit_test(test_load_missing_file),
        cmocka_unit_test(test_chains),
        cmocka_unit_test(test_keys_and_interpolation),
        cmocka_unit_test(test_retarget_defaults),
        cmocka_unit_test(test_retarget_defaults_only_present_bones),
        cmocka_unit_test(test_retarget_to_paths),
        cmocka_unit_test(test_retarget_to_too_long),
        cmocka_unit_test(test_not_nul_terminated),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_error_context),
        cmocka_unit_test(test_null_error_record),
        cmocka_unit_test(test_bad_fixtures),
        cmocka_unit_test(test_check_motion),
        cmocka_unit_test(test_check_motion_with_create),
        cmocka_unit_test(test_configs),
        cmocka_unit_test(test_units),
        cmocka_unit_test(test_units_unknown_length),
        cmocka_unit_test(test_chain_shortcuts),
        cmocka_unit_test(test_chain_shortcuts_conventions),
        cmocka_unit_test(test_frames_contacts),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
