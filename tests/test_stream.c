/*
 * test_stream.c - amcik_solve_stream() against the whole-clip path: the
 * same AMC bytes, statistics CSV bytes, summary JSON bytes (the wall time
 * aside) and report figures as amcik_solve_run() followed by the writers,
 * for every script shape the stream runs (offsets, pins with blends, keys,
 * floors, root freedom, frames), for 1, 2 and 3 threads, with blocks small
 * enough to give many seams, with --frames, on the bundled sample and the
 * real acrobatics clip; the index (amc.h) and its window reader on their
 * own; the scripts the stream leaves to amcik_solve_run().
 */
#define _GNU_SOURCE
#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/frames.h"
#include "amcik/io.h"
#include "amcik/script.h"
#include "amcik/solve.h"
#include "amcik/stats.h"
#include "amcik/stream.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char FOUR[] =
    "version: 1\n"
    "constraints:\n"
    "  - {name: lfoot-up, effector: lfoot, chain: lfemur, offset: [0, 0.5, 0.2]}\n"
    "  - {name: rfoot-up, effector: rfoot, chain: rfemur, offset: [0, 0.5, 0.2]}\n"
    "  - {name: lhand-lift, effector: lhand, chain: lowerback, offset: [0, 2, 0]}\n"
    "  - {name: rhand-lift, effector: rhand, chain: lowerback, offset: [0, 2, 0]}\n";

static const char *top_path(const char *name)
{
    static char buf[1024];
    const char *top = getenv("AMCIK_TOP");
    snprintf(buf, sizeof buf, "%s/%s", top ? top : ".", name);
    return buf;
}

typedef struct outputs {
    char *amc, *csv, *json;
    size_t amc_n, csv_n, json_n;
    amcik_solve_report rep;
} outputs;

static void outputs_free(outputs *o)
{
    free(o->amc);
    free(o->csv);
    free(o->json);
    amcik_solve_report_release(&o->rep);
}

static void json_of(outputs *o, const amcik_skeleton *sk, const amcik_plan *plan,
                    const amcik_constraint_summary *sum)
{
    amcik_error err;
    FILE *fp = open_memstream(&o->json, &o->json_n);
    assert_non_null(fp);
    o->rep.wall_seconds = 1.0;   /* the one figure that is the clock's */
    assert_int_equal(amcik_stats_write_json(fp, sk, plan, &o->rep, sum, NULL, &err), AMCIK_OK);
    fclose(fp);
}

static void by_run(outputs *o, const amcik_skeleton *sk, const amcik_script *sc,
                   const amcik_motion *m, const amcik_solve_options *so)
{
    amcik_plan plan;
    amcik_motion out;
    amcik_error err;
    assert_int_equal(amcik_plan_from_script(&plan, sk, sc, m, &err), AMCIK_OK);
    assert_int_equal(amcik_solve_run(sk, &plan, m, &out, so, &o->rep, &err), AMCIK_OK);
    FILE *a = open_memstream(&o->amc, &o->amc_n), *c = open_memstream(&o->csv, &o->csv_n);
    assert_int_equal(amcik_amc_write(&out, sk, a, so->precision, &err), AMCIK_OK);
    assert_int_equal(amcik_stats_write_csv(c, &plan, &o->rep, &err), AMCIK_OK);
    fclose(a);
    fclose(c);
    amcik_constraint_summary *sum = calloc((size_t)plan.n_eff + 1, sizeof *sum);
    assert_int_equal(amcik_stats_summarize(&plan, &o->rep, sum, &err), AMCIK_OK);
    json_of(o, sk, &plan, sum);
    free(sum);
    amcik_motion_release(&out);
    amcik_plan_release(&plan);
}

static void by_stream(outputs *o, const amcik_skeleton *sk, const amcik_script *sc,
                      const amcik_motion *ix, const amcik_solve_options *so)
{
    amcik_plan plan;
    amcik_error err;
    FILE *a = open_memstream(&o->amc, &o->amc_n), *c = open_memstream(&o->csv, &o->csv_n);
    amcik_constraint_summary *sum = calloc((size_t)sc->n_constraints + 1, sizeof *sum);
    int rc = amcik_solve_stream(sk, sc, ix, so, a, c, &plan, &o->rep, sum, &err);
    if (rc != AMCIK_OK)
        fail_msg("stream: %s", err.msg);
    fclose(a);
    fclose(c);
    assert_null(o->rep.rows);
    json_of(o, sk, &plan, sum);
    free(sum);
    amcik_plan_release(&plan);
}

static void assert_same_bytes(const char *what, const char *a, size_t an, const char *b, size_t bn)
{
    size_t n = an < bn ? an : bn, k = 0;
    while (k < n && a[k] == b[k])
        k++;
    if (k < n || an != bn)
        fail_msg("%s: %zu and %zu bytes, first difference at byte %zu", what, an, bn, k);
}

/* The stream gives what the whole-clip path gives, whatever the threads. */
static void compare(const char *asf, const char *amc, const char *script_text,
                    const char *script_path, long block, const char *frames, int precision)
{
    amcik_skeleton sk;
    amcik_motion m, ix;
    amcik_script sc;
    amcik_frameset fs;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, asf, NULL, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_load(&m, &sk, amc, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_load_index(&ix, &sk, amc, NULL, &err), AMCIK_OK);
    assert_true(amcik_motion_is_index(&ix));
    assert_false(amcik_motion_is_index(&m));
    assert_int_equal(ix.n_frames, m.n_frames);
    /* The index the command line reads, without values: the odd thread
     * counts stream from it, the even ones from ix. */
    amcik_motion lean;
    char *text;
    size_t len, map;
    assert_int_equal(amcik_read_file_big(amc, &text, &len, &map, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_index_values_unkept(&lean, &sk, text, len, map, amc, NULL, &err), AMCIK_OK);
    assert_null(lean.values);
    int rc = script_text ? amcik_script_parse(&sc, script_text, strlen(script_text), "t.yaml", &sk, &err)
                         : amcik_script_load(&sc, script_path, &sk, &err);
    if (rc != AMCIK_OK)
        fail_msg("script: %s", err.msg);
    assert_true(amcik_stream_supports(&sc));
    amcik_frameset_init(&fs);
    if (frames)
        assert_int_equal(amcik_frameset_parse(&fs, frames, NULL, 0, 0, &err), AMCIK_OK);
    amcik_solve_options so = {.threads = 1, .frames = frames ? &fs : NULL, .block = block,
                              .precision = precision};
    outputs ref;
    memset(&ref, 0, sizeof ref);
    by_run(&ref, &sk, &sc, &m, &so);
    assert_true(ref.rep.frames_solved > 0);
    for (int t = 1; t <= 3; t++) {
        so.threads = t;
        outputs got;
        memset(&got, 0, sizeof got);
        by_stream(&got, &sk, &sc, t % 2 ? &lean : &ix, &so);
        assert_same_bytes("AMC", ref.amc, ref.amc_n, got.amc, got.amc_n);
        assert_same_bytes("CSV", ref.csv, ref.csv_n, got.csv, got.csv_n);
        assert_same_bytes("JSON", ref.json, ref.json_n, got.json, got.json_n);
        assert_int_equal(got.rep.n_rows, ref.rep.n_rows);
        assert_int_equal(got.rep.frames_solved, ref.rep.frames_solved);
        assert_int_equal(got.rep.frames_more_digits, ref.rep.frames_more_digits);
        for (int k = 0; k < 4; k++)
            assert_int_equal(got.rep.status_count[k], ref.rep.status_count[k]);
        assert_true(got.rep.max_extra_jump_deg == ref.rep.max_extra_jump_deg);
        assert_true(got.rep.max_extra_accel_deg == ref.rep.max_extra_accel_deg);
        assert_int_equal(got.rep.jump_frame, ref.rep.jump_frame);
        assert_int_equal(got.rep.accel_frame, ref.rep.accel_frame);
        outputs_free(&got);
    }
    outputs_free(&ref);
    amcik_frameset_release(&fs);
    amcik_script_release(&sc);
    amcik_motion_release(&ix);
    amcik_motion_release(&lean);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}


static void sample(const char *script, long block, const char *frames, int precision)
{
    char asf[1024], amc[1024];
    snprintf(asf, sizeof asf, "%s", top_path("motions/sample.asf"));
    snprintf(amc, sizeof amc, "%s", top_path("motions/walk.amc"));
    char path[1024];
    snprintf(path, sizeof path, "%s", top_path(script));
    compare(asf, amc, NULL, path, block, frames, precision);
}

static void test_demo_walk(void **state)
{
    (void)state;
    sample("configs/demo-walk.yaml", 0, NULL, 0);
    sample("configs/demo-walk.yaml", 16, NULL, 0);
    sample("configs/demo-walk.yaml", 7, "10-200", 4);
}

static void test_floor_keys_pins(void **state)
{
    (void)state;
    static const char *const scripts[] = {"configs/floor-above.yaml", "configs/head-path-keys.yaml",
                                          "configs/pin-feet.yaml", "configs/plant-feet-lift-hands.yaml",
                                          "configs/lift-offset.yaml", "configs/reach-position.yaml"};
    for (size_t i = 0; i < sizeof scripts / sizeof scripts[0]; i++) {
        sample(scripts[i], 0, NULL, 0);
        sample(scripts[i], 10, "3-50,90-300", 0);
    }
}

static void test_sample_four(void **state)
{
    (void)state;
    char asf[1024], amc[1024];
    snprintf(asf, sizeof asf, "%s", top_path("motions/sample.asf"));
    snprintf(amc, sizeof amc, "%s", top_path("motions/walk.amc"));
    compare(asf, amc, FOUR, NULL, 0, NULL, 0);
    compare(asf, amc, FOUR, NULL, 1, NULL, 0);
    compare(asf, amc, FOUR, NULL, 33, "5-5,7-100", 17);
}

static void test_acrobatics(void **state)
{
    (void)state;
    const char *a = amcik_test_shared("cmu/subject-a/skeleton.asf");
    if (!a)
        skip();
    char asf[1024], amc[1024];
    snprintf(asf, sizeof asf, "%s", a);
    snprintf(amc, sizeof amc, "%s", amcik_test_shared("cmu/subject-a/acrobatics.amc"));
    compare(asf, amc, FOUR, NULL, 0, NULL, 0);
    compare(asf, amc, FOUR, NULL, 50, "100-1900", 0);
}

/* The index keeps the frames' places; a window reads them as the whole
 * motion has them. */
static void test_index_windows(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, ix;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, top_path("motions/sample.asf"), NULL, NULL, &err), AMCIK_OK);
    char amc[1024];
    snprintf(amc, sizeof amc, "%s", top_path("motions/walk.amc"));
    assert_int_equal(amcik_amc_load(&m, &sk, amc, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_load_index(&ix, &sk, amc, NULL, &err), AMCIK_OK);
    assert_memory_equal(ix.values, m.values, (size_t)m.n_frames * (size_t)sk.n_channels * sizeof(double));
    assert_int_equal(ix.header_len, m.header_len);
    assert_memory_equal(ix.frame_number, m.frame_number, (size_t)m.n_frames * sizeof(long));
    assert_memory_equal(ix.frame_off, m.frame_off, (size_t)(m.n_frames + 1) * sizeof(size_t));
    amcik_amc_window_reader r;
    assert_int_equal(amcik_amc_window_reader_init(&r, &ix, &sk, &err), AMCIK_OK);
    long cap = 37;
    size_t nc = (size_t)sk.n_channels, nl = (size_t)m.n_lines;
    amcik_motion w;
    amcik_motion_init(&w);
    w.frame_number = malloc((size_t)cap * sizeof *w.frame_number);
    w.frame_off = malloc((size_t)(cap + 1) * sizeof *w.frame_off);
    w.line_off = malloc((size_t)cap * nl * sizeof *w.line_off);
    w.line_bone = malloc((size_t)cap * nl * sizeof *w.line_bone);
    for (long first = 0; first < m.n_frames; first += cap) {
        long n = m.n_frames - first < cap ? m.n_frames - first : cap;
        assert_int_equal(amcik_amc_read_window(&r, first, n, &w), AMCIK_OK);
        assert_int_equal(w.n_frames, n);
        assert_memory_equal(w.values, m.values + (size_t)first * nc, (size_t)n * nc * sizeof(double));
        assert_memory_equal(w.frame_number, m.frame_number + first, (size_t)n * sizeof(long));
        assert_memory_equal(w.line_bone, m.line_bone + (size_t)first * nl, (size_t)n * nl * sizeof(uint16_t));
        assert_int_equal(w.frame_off[n], m.frame_off[first + n] - m.frame_off[first]);
    }
    amcik_amc_window_reader_release(&r);
    /* Without values kept, each window parses its own into the caller's
     * buffer, the same doubles. */
    amcik_motion lean;
    char *text;
    size_t len, map;
    assert_int_equal(amcik_read_file_big(amc, &text, &len, &map, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_index_values_unkept(&lean, &sk, text, len, map, amc, NULL, &err), AMCIK_OK);
    assert_null(lean.values);
    assert_memory_equal(lean.frame_off, m.frame_off, (size_t)(m.n_frames + 1) * sizeof(size_t));
    assert_int_equal(amcik_amc_window_reader_init(&r, &lean, &sk, &err), AMCIK_OK);
    double *values = malloc((size_t)cap * nc * sizeof *values);
    assert_non_null(values);
    for (long first = 0; first < m.n_frames; first += cap) {
        long n = m.n_frames - first < cap ? m.n_frames - first : cap;
        w.values = values;
        assert_int_equal(amcik_amc_read_window(&r, first, n, &w), AMCIK_OK);
        assert_ptr_equal(w.values, values);
        assert_memory_equal(w.values, m.values + (size_t)first * nc, (size_t)n * nc * sizeof(double));
        assert_memory_equal(w.line_bone, m.line_bone + (size_t)first * nl, (size_t)n * nl * sizeof(uint16_t));
    }
    free(values);
    amcik_amc_window_reader_release(&r);
    amcik_motion_release(&lean);
    free(w.frame_number);
    free(w.frame_off);
    free(w.line_off);
    free(w.line_bone);
    /* Completed, the index is the motion. */
    assert_int_equal(amcik_amc_index_complete(&ix, &sk, NULL, &err), AMCIK_OK);
    assert_false(amcik_motion_is_index(&ix));
    assert_int_equal(ix.n_frames, m.n_frames);
    assert_memory_equal(ix.values, m.values, (size_t)m.n_frames * nc * sizeof(double));
    amcik_motion_release(&ix);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* The index reads as strictly as the parser: the same message. */
static void test_index_errors(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m, ix;
    amcik_error e1, e2;
    assert_int_equal(amcik_asf_load(&sk, top_path("motions/sample.asf"), NULL, NULL, &e1), AMCIK_OK);
    static const char bad[] = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur 1 x 2\n";
    char *t1 = strdup(bad), *t2 = strdup(bad);
    int r1 = amcik_amc_parse(&m, &sk, t1, strlen(bad), "b.amc", &e1);
    int r2 = amcik_amc_index_with(&ix, &sk, t2, strlen(bad), 0, "b.amc", NULL, &e2);
    assert_int_not_equal(r1, AMCIK_OK);
    assert_int_equal(r1, r2);
    assert_string_equal(e1.msg, e2.msg);
    assert_int_equal(e1.line, e2.line);
    assert_int_equal(e1.column, e2.column);
    /* Without values kept, every value is still checked: walk.amc's first
     * two frames with the last value of the second made bad, an overflow
     * and a syntax error, each with the parser's message and place. */
    size_t wn;
    char *walk = amcik_test_slurp(top_path("motions/walk.amc"), &wn);
    char *third = strstr(walk, "\n3\n");
    assert_non_null(third);
    char *last = third;
    while (last[-1] != ' ')
        last--;
    static const char *const spoilt[] = {"1e999", "7x"};
    static const char *const message[] = {"value '1e999' is out of range",
                                          "expected a number for bone 'ltoes', found '7x'"};
    for (size_t i = 0; i < sizeof spoilt / sizeof spoilt[0]; i++) {
        char text[8192];
        int n = snprintf(text, sizeof text, "%.*s%s\n", (int)(last - walk), walk, spoilt[i]);
        assert_true(n > 0 && (size_t)n < sizeof text);
        amcik_error e3, e4;
        char *t3 = strdup(text), *t4 = strdup(text);
        int r3 = amcik_amc_parse(&m, &sk, t3, (size_t)n, "b.amc", &e3);
        int r4 = amcik_amc_index_values_unkept(&ix, &sk, t4, (size_t)n, 0, "b.amc", NULL, &e4);
        assert_int_equal(r3, AMCIK_E_DATA);
        assert_int_equal(r4, AMCIK_E_DATA);
        assert_string_equal(e3.msg, message[i]);
        assert_string_equal(e4.msg, message[i]);
        assert_int_equal(e3.line, e4.line);
        assert_int_equal(e3.column, e4.column);
    }
    free(walk);
    amcik_skeleton_release(&sk);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The summary from rows given a few at a time is the summary of them all;
 * its 95th percentile (selected, not sorted) the nearest rank of a sort. */
static void test_summary_rows(void **state)
{
    (void)state;
    uint64_t seed = 0x9e3779b97f4a7c15u;
    static const long sizes[] = {1, 2, 3, 19, 20, 21, 100, 257, 4001};
    for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
        long n = sizes[z];
        amcik_plan plan;
        amcik_error err;
        assert_int_equal(amcik_plan_alloc(&plan, 2, 1, 1, &err), AMCIK_OK);
        snprintf(plan.eff[0].name, sizeof plan.eff[0].name, "a");
        snprintf(plan.eff[1].name, sizeof plan.eff[1].name, "b");
        amcik_solve_row *rows = calloc((size_t)(2 * n), sizeof *rows);
        double *e0 = malloc((size_t)n * sizeof *e0);
        for (long r = 0; r < 2 * n; r++) {
            rows[r].frame = r / 2 + 1;
            rows[r].eff = (int)(r % 2);
            /* Few distinct values on one effector: ties for the selection. */
            rows[r].error_after = r % 2 ? amcik_test_uniform(&seed, 0, 1)
                                        : (double)(long)amcik_test_uniform(&seed, 0, 4);
            rows[r].iterations = (int)(r % 7);
            rows[r].status = (amcik_ik_status)(r % 4);
            if (r % 2 == 0)
                e0[r / 2] = rows[r].error_after;
        }
        amcik_solve_report rep = {.n_rows = 2 * n, .rows = rows};
        amcik_constraint_summary whole[2], part[2];
        assert_int_equal(amcik_stats_summarize(&plan, &rep, whole, &err), AMCIK_OK);
        amcik_stats_acc acc;
        assert_int_equal(amcik_stats_acc_init(&acc, &plan, part, &err), AMCIK_OK);
        for (long r = 0; r < 2 * n; r += 5)
            assert_int_equal(amcik_stats_acc_rows(&acc, rows + r, 2 * n - r < 5 ? 2 * n - r : 5, &err),
                             AMCIK_OK);
        amcik_stats_acc_finish(&acc);
        assert_memory_equal(whole, part, sizeof whole);
        qsort(e0, (size_t)n, sizeof *e0, cmp_double);
        long rank = (long)ceil(0.95 * (double)n);
        assert_true(whole[0].error_p95 == e0[rank - 1]);
        assert_int_equal(whole[0].frames, n);
        free(e0);
        free(rows);
        amcik_plan_release(&plan);
    }
}

/* What the stream does not run, it refuses, and says so. */
static void test_supports(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_script sc;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, top_path("motions/sample.asf"), NULL, NULL, &err), AMCIK_OK);
    static const char coh[] = "version: 1\nsolver: {coherence: 8}\nconstraints:\n"
                              "  - {name: a, effector: lfoot, chain: lfemur, offset: [0, 1, 0]}\n";
    assert_int_equal(amcik_script_parse(&sc, coh, strlen(coh), "c.yaml", &sk, &err), AMCIK_OK);
    assert_false(amcik_stream_supports(&sc));
    amcik_motion ix;
    assert_int_equal(amcik_amc_load_index(&ix, &sk, top_path("motions/walk.amc"), NULL, &err), AMCIK_OK);
    amcik_plan plan;
    amcik_solve_report rep;
    amcik_constraint_summary sum[2];
    amcik_solve_options so = {.threads = 1};
    FILE *fp = fopen("/dev/null", "w");
    assert_int_equal(amcik_solve_stream(&sk, &sc, &ix, &so, fp, NULL, &plan, &rep, sum, &err),
                     AMCIK_E_ARG);
    assert_string_equal(err.msg, "the coherence passes need the whole clip");
    fclose(fp);
    amcik_script_release(&sc);
    static const char con[] = "version: 1\nconstraints:\n"
                              "  - {name: a, effector: ltoes, chain: lfemur, frames: contacts, pin: first}\n";
    assert_int_equal(amcik_script_parse(&sc, con, strlen(con), "c.yaml", &sk, &err), AMCIK_OK);
    assert_false(amcik_stream_supports(&sc));
    amcik_script_release(&sc);
    amcik_motion_release(&ix);
    amcik_skeleton_release(&sk);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_index_windows), cmocka_unit_test(test_index_errors),
        cmocka_unit_test(test_supports),      cmocka_unit_test(test_summary_rows),
        cmocka_unit_test(test_sample_four),
        cmocka_unit_test(test_demo_walk),     cmocka_unit_test(test_floor_keys_pins),
        cmocka_unit_test(test_acrobatics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
