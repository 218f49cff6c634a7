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
#include "amcik/pool.h"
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

/* The index the command line reads (values checked, none kept), on two
 * threads. */
static void load_lean(amcik_motion *lean, const amcik_skeleton *sk, const char *amc)
{
    char *text;
    size_t len, map;
    amcik_error err;
    assert_int_equal(amcik_read_file_big(amc, &text, &len, &map, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_index_values_unkept(lean, sk, text, len, map, amc, NULL, 2, &err), AMCIK_OK);
    assert_null(lean->values);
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
    load_lean(&lean, &sk, amc);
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
    /* Three threads from a pool made before (as the command line does),
     * the others from threads the stream starts itself. */
    amcik_pool *pool;
    assert_int_equal(amcik_pool_new(&pool, 3, &err), AMCIK_OK);
    for (int t = 1; t <= 3; t++) {
        so.threads = t;
        so.pool = t == 3 ? pool : NULL;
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
    assert_true(amcik_pool_jobs(pool) > 0);
    amcik_pool_free(pool);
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
    load_lean(&lean, &sk, amc);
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
        int r4 = amcik_amc_index_values_unkept(&ix, &sk, t4, (size_t)n, 0, "b.amc", NULL, 2, &e4);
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

/* ---- The index in parts (amc.c) ----------------------------------------- */

typedef struct seen_warnings {
    int n;
    amcik_error last;
} seen_warnings;

static void note_warning(void *ctx, const amcik_error *w)
{
    seen_warnings *ws = ctx;
    ws->n++;
    ws->last = *w;
}

typedef struct index_result {
    int rc, n_warnings;
    amcik_error err, warning;
    long n_frames;
    long *frame_number;
    size_t *frame_off;
} index_result;

/* The index of text on threads, with pool's warm threads when not NULL,
 * two parts cut after the line holding byte split_at when not 0. */
static index_result index_at(const amcik_skeleton *sk, const char *text, size_t len, int threads,
                             amcik_pool *pool, int allow_truncated, size_t split_at)
{
    index_result r;
    memset(&r, 0, sizeof r);
    seen_warnings ws = {0};
    amcik_amc_read_options o = {note_warning, &ws, allow_truncated, pool, split_at};
    char *copy = malloc(len + 1);
    assert_non_null(copy);
    memcpy(copy, text, len);
    copy[len] = '\0';
    amcik_motion m;
    amcik_error_clear(&r.err);
    r.rc = amcik_amc_index_values_unkept(&m, sk, copy, len, 0, "two.amc", &o, threads, &r.err);
    r.n_warnings = ws.n;
    r.warning = ws.last;
    if (r.rc == AMCIK_OK) {
        r.n_frames = m.n_frames;
        r.frame_number = malloc((size_t)m.n_frames * sizeof *r.frame_number);
        r.frame_off = malloc((size_t)(m.n_frames + 1) * sizeof *r.frame_off);
        assert_non_null(r.frame_number);
        assert_non_null(r.frame_off);
        memcpy(r.frame_number, m.frame_number, (size_t)m.n_frames * sizeof *r.frame_number);
        memcpy(r.frame_off, m.frame_off, (size_t)(m.n_frames + 1) * sizeof *r.frame_off);
        amcik_motion_release(&m);
    }
    return r;
}

static index_result index_of(const amcik_skeleton *sk, const char *text, size_t len, int threads,
                             amcik_pool *pool, int allow_truncated)
{
    return index_at(sk, text, len, threads, pool, allow_truncated, 0);
}

static void same_result(const char *what, const char *how, const index_result *a,
                        const index_result *b)
{
    if (a->rc != b->rc || strcmp(a->err.msg, b->err.msg) != 0 || a->err.line != b->err.line ||
        a->err.column != b->err.column)
        fail_msg("%s: one pass %d %ld:%ld '%s', %s %d %ld:%ld '%s'", what, a->rc, a->err.line,
                 a->err.column, a->err.msg, how, b->rc, b->err.line, b->err.column, b->err.msg);
    assert_int_equal(a->n_warnings, b->n_warnings);
    if (a->n_warnings) {
        assert_string_equal(a->warning.msg, b->warning.msg);
        assert_int_equal(a->warning.line, b->warning.line);
    }
    assert_int_equal(a->n_frames, b->n_frames);
    if (a->rc == AMCIK_OK) {
        assert_memory_equal(a->frame_number, b->frame_number, (size_t)a->n_frames * sizeof(long));
        assert_memory_equal(a->frame_off, b->frame_off, (size_t)(a->n_frames + 1) * sizeof(size_t));
    }
}

static void result_free(index_result *r)
{
    free(r->frame_number);
    free(r->frame_off);
}

/* One pass and parts give the same: status, message, place, warning,
 * frames; the parts on a thread started for them and on a warm pool's
 * (which must have run them: split says whether the text is long enough
 * for that), cut at fixed fractions and, on the pool, also in two at the
 * middle (cut_of() below).  Returns the status. */
static int same_index_split(const amcik_skeleton *sk, const char *what, const char *text, size_t len,
                            int allow_truncated, int split)
{
    amcik_pool *pool;
    amcik_error err;
    assert_int_equal(amcik_pool_new(&pool, 2, &err), AMCIK_OK);
    index_result a = index_of(sk, text, len, 1, NULL, allow_truncated);
    index_result b = index_of(sk, text, len, 2, NULL, allow_truncated);
    index_result c = index_of(sk, text, len, 2, pool, allow_truncated);
    index_result d = index_at(sk, text, len, 2, pool, allow_truncated, len / 2);
    same_result(what, "in parts", &a, &b);
    same_result(what, "in parts on a pool", &a, &c);
    same_result(what, "two parts cut at the middle", &a, &d);
    /* A cut given splits whatever the size. */
    if (amcik_pool_jobs(pool) != (unsigned long)split + 1)
        fail_msg("%s: the pool ran %lu jobs, not %d", what, amcik_pool_jobs(pool), split + 1);
    amcik_pool_free(pool);
    result_free(&a);
    result_free(&b);
    result_free(&c);
    result_free(&d);
    return a.rc;
}

static int same_index(const amcik_skeleton *sk, const char *what, const char *text, size_t len,
                      int allow_truncated)
{
    return same_index_split(sk, what, text, len, allow_truncated, 1);
}

#define WALKS 21   /* walk.amc's frames this many times: 4.3 MB, worth parts without a pool */

/* walk.amc's frames WALKS times (numbered on, each number 23 digits wide,
 * so that a number can be spoilt in place). */
static char *many_walks(size_t *len)
{
    size_t n;
    char *walk = amcik_test_slurp(top_path("motions/walk.amc"), &n);
    char *first = strstr(walk, "\n1\n") + 1;
    size_t cap = WALKS * (n + 360 * 24) + 4096, at = (size_t)(first - walk);
    char *t = malloc(cap);
    assert_non_null(t);
    memcpy(t, walk, at);
    for (int copy = 0; copy < WALKS; copy++)
        for (const char *p = first; p < walk + n;) {
            const char *nl = strchr(p, '\n');
            size_t l = (size_t)(nl - p);
            char *end;
            long f = strtol(p, &end, 10);
            if (end == nl) {
                at += (size_t)sprintf(t + at, "%023ld\n", f + 360 * copy);
            } else {
                memcpy(t + at, p, l + 1);
                at += l + 1;
            }
            p = nl + 1;
        }
    t[at] = '\0';
    free(walk);
    *len = at;
    return t;
}

/* A cut the index makes: the first frame number line after the line
 * holding byte at. */
static size_t cut_from(const char *t, size_t at)
{
    const char *p = strchr(t + at, '\n') + 1;
    for (;;) {
        const char *nl = strchr(p, '\n');
        size_t k = 0;
        while (p + k < nl && p[k] >= '0' && p[k] <= '9')
            k++;
        if (k > 0 && p + k == nl)
            return (size_t)(p - t);
        p = nl + 1;
    }
}

/* The cut at the middle: one of the parts' on two threads, and split_at's
 * at len / 2. */
static size_t cut_of(const char *t, size_t len)
{
    return cut_from(t, len / 2);
}

static size_t line_len(const char *p)
{
    return (size_t)(strchr(p, '\n') - p);
}

static long line_number(const char *t, size_t at)
{
    long n = 1;
    for (size_t i = 0; i < at; i++)
        n += t[i] == '\n';
    return n;
}

/* The start of the line before the one at p. */
static size_t line_before(const char *t, size_t p)
{
    size_t b = p - 1;
    while (b > 0 && t[b - 1] != '\n')
        b--;
    return b;
}

/* The start of the frame number line at or after at (a line start). */
static size_t frame_line_from(const char *t, size_t at)
{
    while (line_len(t + at) != 23 || t[at] < '0' || t[at] > '9')
        at += line_len(t + at) + 1;
    return at;
}

/* The start of the last frame number line before at. */
static size_t frame_line_before(const char *t, size_t at)
{
    do
        at = line_before(t, at);
    while (line_len(t + at) != 23 || t[at] < '0' || t[at] > '9');
    return at;
}

/* A bone line near at: the first line from there that is not a frame's number. */
static size_t bone_line(const char *t, size_t at)
{
    while (t[at] != '\n')
        at++;
    at++;
    if (t[at] >= '0' && t[at] <= '9')
        at += line_len(t + at) + 1;
    return at;
}

static void load_skeleton(amcik_skeleton *sk, const char *rel)
{
    amcik_error err;
    assert_int_equal(amcik_asf_load(sk, top_path(rel), NULL, NULL, &err), AMCIK_OK);
}

/* A copy of the len bytes of t (and their NUL) with the n bytes of put at at. */
static char *spoilt(const char *t, size_t len, size_t at, const char *put, size_t n)
{
    char *e = malloc(len + 1);
    assert_non_null(e);
    memcpy(e, t, len + 1);
    memcpy(e + at, put, n);
    return e;
}

static void test_index_two_parts(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, "motions/sample.asf");
    size_t len;
    char *t = many_walks(&len);
    assert_true(len > ((size_t)4 << 20));
    assert_int_equal(same_index(&sk, "valid", t, len, 0), AMCIK_OK);
    /* Every spoiling below keeps the length, so the cut stays where it is:
     * the errors at the middle cut line (one of the parts' too) are those
     * the parts must put back. */
    size_t cut = cut_of(t, len), before = line_before(t, cut), after = cut + line_len(t + cut) + 1;
    size_t early = bone_line(t, cut / 2), late = bone_line(t, cut + (len - cut) / 2);
    size_t last_a = frame_line_before(t, cut), later = frame_line_from(t, late);
    long cut_line = line_number(t, cut);
    char comment[256];
    memset(comment, ' ', sizeof comment);
    comment[0] = '#';
    char root_twice[256];
    snprintf(root_twice, sizeof root_twice, "root%*s", (int)line_len(t + after + line_len(t + after) + 1) - 4, "");
    struct {
        const char *what;
        size_t at;
        const char *put;
        size_t n;      /* bytes of put, 0: strlen */
        long line;     /* where the error must be, 0: anywhere */
    } cases[] = {
        {"frame number out of range on the cut line", cut, "99999999999999999999999", 0, cut_line},
        {"cut line's frame number not increasing", cut, "00000000000000000000005", 0, cut_line},
        {"first part's last frame incomplete", before, comment, line_len(t + before), cut_line},
        {"a keyword right after the cut", after, ":DEGREES", 0, cut_line + 1},
        {"a bone twice right after the cut", after + line_len(t + after) + 1, root_twice, 0, cut_line + 2},
        {"garbage after the first part's last frame number", last_a + 19, "36 x", 0, cut_line - 30},
        {"bad value in the first part", early + line_len(t + early) - 1, "x", 0, 0},
        {"bad value after the middle", late + line_len(t + late) - 5, "1e999", 0, 0},
        {"bad value on the line after the cut", after + line_len(t + after) - 1, "q", 0, cut_line + 1},
        {"frame number not increasing after the middle", later, "00000000000000000000003", 0, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *e = spoilt(t, len, cases[i].at, cases[i].put, cases[i].n ? cases[i].n : strlen(cases[i].put));
        assert_int_equal(cut_of(e, len), cut);
        if (same_index(&sk, cases[i].what, e, len, 0) != AMCIK_E_DATA)
            fail_msg("%s: no error", cases[i].what);
        if (cases[i].line) {
            index_result r = index_at(&sk, e, len, 2, NULL, 0, len / 2);
            if (r.err.line != cases[i].line)
                fail_msg("%s: the error is on line %ld, not %ld: %s", cases[i].what, r.err.line,
                         cases[i].line, r.err.msg);
        }
        free(e);
    }
    /* Cut inside a line of the last part: the error, or with
     * allow_truncated the frames before it and the warning. */
    size_t n = late + 5;
    assert_int_equal(same_index(&sk, "truncated", t, n, 0), AMCIK_E_DATA);
    assert_int_equal(same_index(&sk, "truncated, allowed", t, n, 1), AMCIK_OK);
    /* Below 4 MiB only a warm pool's thread is worth it: from 512 KiB on. */
    n = len / 5;
    n = frame_line_from(t, n);
    assert_true(n > ((size_t)512 << 10) && n < ((size_t)4 << 20));
    assert_int_equal(same_index_split(&sk, "1 MB", t, n, 0, 1), AMCIK_OK);
    size_t at = bone_line(t, cut_of(t, n));
    memcpy(t + at + line_len(t + at) - 1, "x", 1);
    assert_int_equal(same_index_split(&sk, "1 MB, bad value after its cut", t, n, 0, 1), AMCIK_E_DATA);
    n = frame_line_from(t, (size_t)400 << 10);
    assert_int_equal(same_index_split(&sk, "400 KB", t, n, 0, 0), AMCIK_OK);
    free(t);
    amcik_skeleton_release(&sk);
}

/* On two threads a long text is read in eight parts (amc.c: four a
 * thread), cut at the first frame line after each eighth: at every cut,
 * the errors the parts must put back are the one pass's, message and
 * place. */
static void test_index_parts(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, "motions/sample.asf");
    size_t len;
    char *t = many_walks(&len);
    char comment[256];
    memset(comment, ' ', sizeof comment);
    comment[0] = '#';
    for (int k = 1; k < 8; k++) {
        size_t cut = cut_from(t, len / 8 * (size_t)k), before = line_before(t, cut);
        size_t after = cut + line_len(t + cut) + 1;
        struct {
            const char *what;
            size_t at;
            const char *put;
            size_t n;
        } cases[] = {
            {"cut line's frame number not increasing", cut, "00000000000000000000002", 0},
            {"frame number out of range on the cut line", cut, "99999999999999999999999", 0},
            {"the part's last frame incomplete", before, comment, line_len(t + before)},
            {"bad value on the line after the cut", after + line_len(t + after) - 1, "q", 0},
        };
        for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            char *e = spoilt(t, len, cases[i].at, cases[i].put,
                             cases[i].n ? cases[i].n : strlen(cases[i].put));
            char what[128];
            snprintf(what, sizeof what, "cut %d of 8: %s", k, cases[i].what);
            if (same_index(&sk, what, e, len, 0) != AMCIK_E_DATA)
                fail_msg("%s: no error", what);
            index_result r = index_of(&sk, e, len, 2, NULL, 0);
            long line = line_number(e, cases[i].at) + (cases[i].at == before);
            if (r.err.line != line)
                fail_msg("%s: the error is on line %ld, not %ld: %s", what, r.err.line, line, r.err.msg);
            free(e);
        }
    }
    free(t);
    amcik_skeleton_release(&sk);
}

/* Wherever the two parts are cut, the index is the one pass's: valid, a
 * bad value, a bone line missing, a frame number not increasing; cuts
 * spread over the text and on the lines around each error. */
static void test_index_any_cut(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_error err;
    load_skeleton(&sk, "motions/sample.asf");
    size_t len;
    char *t = many_walks(&len);
    len = frame_line_from(t, len / 5);
    t[len] = '\0';
    amcik_pool *pool;
    assert_int_equal(amcik_pool_new(&pool, 2, &err), AMCIK_OK);
    size_t spot = bone_line(t, len / 3), frame = frame_line_from(t, (len / 3) * 2);
    struct {
        const char *what;
        size_t at;
        const char *put;
    } cases[] = {
        {"valid", 0, NULL},
        {"bad value", spot + line_len(t + spot) - 1, "x"},
        {"bone line missing", spot, "#"},
        {"frame number not increasing", frame, "00000000000000000000001"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *put = cases[i].put ? cases[i].put : "";
        char *e = spoilt(t, len, cases[i].at, put, strlen(put));
        index_result a = index_of(&sk, e, len, 1, NULL, 0);
        size_t cuts[48];
        int n = 0;
        for (int k = 1; k < 40; k++)
            cuts[n++] = len / 40 * (size_t)k;
        size_t near = cases[i].at ? cases[i].at : len / 2;
        for (int k = -4; k <= 4; k++) {   /* the lines around it */
            size_t at = near;
            for (int step = 0; step < (k < 0 ? -k : k); step++)
                at = k < 0 ? line_before(e, at) : at + line_len(e + at) + 1;
            cuts[n++] = at > 0 ? at - 1 : 0;
        }
        for (int k = 0; k < n; k++) {
            index_result b = index_at(&sk, e, len, 2, pool, 0, cuts[k] ? cuts[k] : 1);
            char how[64];
            snprintf(how, sizeof how, "cut after byte %zu", cuts[k]);
            same_result(cases[i].what, how, &a, &b);
            result_free(&b);
        }
        if (i > 0)
            assert_int_equal(a.rc, AMCIK_E_DATA);
        result_free(&a);
        free(e);
    }
    amcik_pool_free(pool);
    free(t);
    amcik_skeleton_release(&sk);
}

/* Frames smaller than the index's guess of room (amc.c: 256 bytes a frame)
 * make the frame arrays grow, in one pass and in each part. */
static void test_index_small_frames(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, "tests/data/tiny.asf");
    const long frames[2] = {24000, 8000};   /* 1.1 MB: parts on a pool; 370 KB: one */
    for (int k = 0; k < 2; k++) {
        size_t cap = (size_t)frames[k] * 64 + 64, len = 0;
        char *t = malloc(cap);
        assert_non_null(t);
        len += (size_t)sprintf(t, ":FULLY-SPECIFIED\n:DEGREES\n");
        for (long f = 1; f <= frames[k]; f++)
            len += (size_t)sprintf(t + len, "%ld\nroot 1 2 3 4 5 6\nleg 10 20 %ld\nfoot 7 8\n", f, f % 90);
        assert_true(len / (size_t)frames[k] < 64);
        assert_int_equal(same_index_split(&sk, k ? "370 KB of small frames" : "1.1 MB of small frames",
                                          t, len, 0, k == 0), AMCIK_OK);
        index_result r = index_of(&sk, t, len, 2, NULL, 0);
        assert_int_equal(r.rc, AMCIK_OK);
        assert_int_equal(r.n_frames, frames[k]);
        for (long f = 0; f < frames[k]; f++)
            assert_int_equal(r.frame_number[f], f + 1);
        assert_int_equal(r.frame_off[frames[k]], len);
        result_free(&r);
        free(t);
    }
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
        cmocka_unit_test(test_index_two_parts),
        cmocka_unit_test(test_index_parts),
        cmocka_unit_test(test_index_small_frames),
        cmocka_unit_test(test_index_any_cut),
        cmocka_unit_test(test_supports),      cmocka_unit_test(test_summary_rows),
        cmocka_unit_test(test_sample_four),
        cmocka_unit_test(test_demo_walk),     cmocka_unit_test(test_floor_keys_pins),
        cmocka_unit_test(test_acrobatics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
