/*
 * test_amc.c - the AMC reader and writer: fixture values, bone line orders,
 * angle units, exact output bytes after edits and for motions built in
 * memory, byte-exact round trips of every real motion, and the number
 * scanner against strtod() on every real value and on random strings.
 * Malformed files are in test_corpus.c.
 */
#include "helpers.h"

#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/bigmem.h"
#include "amcik/num.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct {
    const char *asf, *amc;
    long frames;
} real[] = {
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/walk.amc", 173},
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/running.amc", 148},
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/jump.amc", 410},
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/shoot.amc", 329},
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/gymnastics.amc", 481},
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/acrobatics.amc", 2422},
    {"cmu/subject-a/skeleton.asf", "cmu/subject-a/IK.amc", 1},
    {"cmu/subject-131/131.asf", "cmu/subject-131/131_01.amc", 994},
    {"cmu/subject-131/131.asf", "cmu/subject-131/131_02.amc", 1247},
    {"cmu/subject-131/131.asf", "cmu/subject-131/131_03.amc", 1102},
    {"cmu/subject-131/131.asf", "cmu/subject-131/131_04.amc", 1086},
    {"cmu/subject-md/md.asf", "cmu/subject-md/md_walk.amc", 598},
    {"cmu/subject-md/md.asf", "cmu/subject-md/md_03.amc", 434},
    {"cmu/subject-walk/walk.asf", "cmu/subject-walk/walk_03.amc", 415},
};

static void show_error(int rc, const amcik_error *err)
{
    if (rc) {
        char buf[512];
        amcik_error_format(err, buf, sizeof buf);
        print_error("%s\n  %s\n", buf, err->context);
    }
}

static void load_skeleton(amcik_skeleton *sk, const char *path)
{
    amcik_error err;
    int rc = amcik_asf_load(sk, path, NULL, NULL, &err);
    show_error(rc, &err);
    assert_int_equal(rc, AMCIK_OK);
}

/* Parses a copy of the string (the motion takes ownership of its text). */
static void parse_string(amcik_motion *m, const amcik_skeleton *sk, const char *s, size_t len)
{
    char *text = malloc(len + 1);
    assert_non_null(text);
    memcpy(text, s, len);
    text[len] = '\0';
    amcik_error err;
    int rc = amcik_amc_parse(m, sk, text, len, "mem.amc", &err);
    show_error(rc, &err);
    assert_int_equal(rc, AMCIK_OK);
}

static char *write_string(const amcik_motion *m, const amcik_skeleton *sk, int precision,
                          size_t *len)
{
    char *buf = NULL;
    FILE *fp = open_memstream(&buf, len);
    assert_non_null(fp);
    amcik_error err;
    int rc = amcik_amc_write(m, sk, fp, precision, &err);
    show_error(rc, &err);
    assert_int_equal(rc, AMCIK_OK);
    assert_int_equal(fclose(fp), 0);
    return buf;
}

static void expect_output(const amcik_motion *m, const amcik_skeleton *sk, int precision,
                          const char *expected)
{
    size_t len;
    char *out = write_string(m, sk, precision, &len);
    assert_int_equal(len, strlen(expected));
    assert_string_equal(out, expected);
    free(out);
}

static void expect_values(const amcik_motion *m, const amcik_skeleton *sk, long f,
                          const char *bone, const double *want)
{
    int b = amcik_skeleton_find_bone(sk, bone);
    assert_true(b >= 0);
    const double *v = amcik_motion_frame(m, f) + sk->bones[b].chan_offset;
    for (int k = 0; k < sk->bones[b].n_dof; k++)
        if (memcmp(&v[k], &want[k], sizeof v[k]) != 0) {
            print_error("frame %ld bone %s value %d: %.17g != %.17g\n", f, bone, k, v[k], want[k]);
            fail();
        }
}

typedef struct warnings {
    int n;
    amcik_error last[4];
} warnings;

static void keep_warning(void *ctx, const amcik_error *w)
{
    warnings *ws = ctx;
    if (ws->n < 4)
        ws->last[ws->n] = *w;
    ws->n++;
}

/* Parses a copy with options: returns the status, the error in *err. */
static int parse_with(amcik_motion *m, const amcik_skeleton *sk, const char *s, int allow_truncated,
                      warnings *ws, amcik_error *err)
{
    size_t len = strlen(s);
    char *text = malloc(len + 1);
    assert_non_null(text);
    memcpy(text, s, len + 1);
    amcik_amc_read_options o = {keep_warning, ws, allow_truncated, NULL, 0};
    return amcik_amc_parse_with(m, sk, text, len, "mem.amc", &o, err);
}

typedef struct fixture {
    amcik_skeleton sk;
    amcik_motion m;
    char *text;
    size_t len;
} fixture;

static int setup_tiny(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    if (!fx)
        return -1;
    amcik_error err;
    if (amcik_asf_load(&fx->sk, amcik_test_data("tiny.asf"), NULL, NULL, &err) ||
        amcik_amc_load(&fx->m, &fx->sk, amcik_test_data("tiny.amc"), &err)) {
        free(fx);
        return -1;
    }
    fx->text = amcik_test_slurp(amcik_test_data("tiny.amc"), &fx->len);
    *state = fx;
    return 0;
}

static int teardown_tiny(void **state)
{
    fixture *fx = *state;
    amcik_motion_release(&fx->m);
    amcik_skeleton_release(&fx->sk);
    free(fx->text);
    free(fx);
    return 0;
}

static void test_tiny_values(void **state)
{
    fixture *fx = *state;
    const amcik_motion *m = &fx->m;
    const amcik_skeleton *sk = &fx->sk;
    assert_int_equal(m->n_frames, 3);
    assert_int_equal(m->n_bones, 4);
    assert_int_equal(m->n_channels, 11);
    assert_int_equal(m->n_lines, 3);
    assert_int_equal(m->angle_rad, 0);
    assert_int_equal(m->header_len, strlen("#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"));
    assert_string_equal(m->header, "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n");
    assert_int_equal(m->frame_number[0], 1);
    assert_int_equal(m->frame_number[1], 2);
    assert_int_equal(m->frame_number[2], 3);
    expect_values(m, sk, 0, "root", (const double[]){1, 2, 3, 4, 5, 6});
    expect_values(m, sk, 0, "leg", (const double[]){10, 20, 30});
    expect_values(m, sk, 0, "foot", (const double[]){-6.12195e-015, 5});
    expect_values(m, sk, 1, "foot", (const double[]){7, 8});
    expect_values(m, sk, 1, "root", (const double[]){1.5, 2.5, 3.5, 4.5, 5.5, 6.5});
    expect_values(m, sk, 1, "leg", (const double[]){11, 21, -31});
    expect_values(m, sk, 2, "root", (const double[]){-0.0, 0.25, 100, -4, 5.5, 6});
    expect_values(m, sk, 2, "leg", (const double[]){12, 22.5, 32});
    expect_values(m, sk, 2, "foot", (const double[]){9, 10});
    /* The exactness data: where each frame and line starts, in source order. */
    assert_int_equal(m->text_len, fx->len);
    assert_memory_equal(m->text, fx->text, fx->len);
    assert_int_equal(m->frame_off[0], m->header_len);
    assert_int_equal(m->frame_off[3], fx->len);
    assert_memory_equal(m->text + m->frame_off[1], "2\nfoot 7 8\n", 11);
    assert_int_equal(m->line_off[0], 2);
    assert_int_equal(m->line_bone[0], 0);
    assert_int_equal(m->line_bone[1], 2);
    assert_int_equal(m->line_bone[2], 3);
    assert_int_equal(m->line_bone[3], 3);   /* frame 2 starts with foot */
    assert_int_equal(m->line_bone[4], 0);
    assert_int_equal(m->line_bone[5], 2);
    assert_memory_equal(m->text + m->frame_off[1] + m->line_off[4], "root 1.5", 8);
    for (long i = 0; i < 3 * 4; i++)
        assert_int_equal(m->dirty[i], 0);
}

static void test_unchanged_round_trip(void **state)
{
    fixture *fx = *state;
    size_t len;
    char *out = write_string(&fx->m, &fx->sk, 0, &len);
    assert_int_equal(len, fx->len);
    assert_memory_equal(out, fx->text, len);
    free(out);
}

static void test_set_bone_write(void **state)
{
    fixture *fx = *state;
    amcik_motion *m = &fx->m;
    const amcik_skeleton *sk = &fx->sk;
    int leg = amcik_skeleton_find_bone(sk, "leg"), root = 0;
    amcik_motion_set_bone(m, sk, 1, leg, (const double[]){1.0 / 3, -0.0, 123456789});
    /* Same values bit for bit: nothing to re-format. */
    amcik_motion_set_bone(m, sk, 0, root, (const double[]){1, 2, 3, 4, 5, 6});
    /* -0 to +0 is a change of bits; it prints "0" either way. */
    amcik_motion_set_bone(m, sk, 2, root, (const double[]){0.0, 0.25, 100, -4, 5.5, 6});
    assert_int_equal(m->dirty[1 * 4 + leg], 1);
    assert_int_equal(m->dirty[0 * 4 + root], 0);
    assert_int_equal(m->dirty[2 * 4 + root], 1);
    expect_values(m, sk, 1, "leg", (const double[]){1.0 / 3, -0.0, 123456789});
    expect_output(m, sk, 0,
                  "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
                  "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot -6.12195e-015 5\n"
                  "2\nfoot 7 8\nroot 1.5 2.5 3.5 4.5 5.5 6.5\nleg 0.333333 0 1.23457e+08\n"
                  "3\nroot 0 0.25 100 -4 5.5 6\nleg 12 22.5 32\nfoot 9 10\n");
    expect_output(m, sk, 17,
                  "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
                  "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot -6.12195e-015 5\n"
                  "2\nfoot 7 8\nroot 1.5 2.5 3.5 4.5 5.5 6.5\nleg 0.33333333333333331 0 123456789\n"
                  "3\nroot 0 0.25 100 -4 5.5 6\nleg 12 22.5 32\nfoot 9 10\n");
    expect_output(m, sk, 2,
                  "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
                  "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot -6.12195e-015 5\n"
                  "2\nfoot 7 8\nroot 1.5 2.5 3.5 4.5 5.5 6.5\nleg 0.33 0 1.2e+08\n"
                  "3\nroot 0 0.25 1e+02 -4 5.5 6\nleg 12 22.5 32\nfoot 9 10\n");
    /* Out of range: ignored, no crash. */
    amcik_motion_set_bone(m, sk, 3, leg, (const double[]){0, 0, 0});
    amcik_motion_set_bone(m, sk, -1, leg, (const double[]){0, 0, 0});
    amcik_motion_set_bone(m, sk, 0, 4, (const double[]){0, 0, 0});
}

/* The settle rule and the digits of a line: a change the digits do not show
 * keeps the line's bytes, "-6.12195e-015" included; a line set with its own
 * digits is written with them whatever the writer's precision; what a
 * reader finds is amcik_motion_written_bone(). */
static void test_written_lines(void **state)
{
    fixture *fx = *state;
    const amcik_skeleton *sk = &fx->sk;
    amcik_motion out;
    amcik_error err;
    assert_int_equal(amcik_motion_copy(&out, &fx->m, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_alloc_digits(&out, &err), AMCIK_OK);
    int leg = amcik_skeleton_find_bone(sk, "leg"), foot = amcik_skeleton_find_bone(sk, "foot");
    double v[AMCIK_MAX_DOF];
    /* Frame 1: foot by 6e-30 (7 ulps) and 1e-14, leg 10 by 1e-5: at 6 digits
     * nothing shows, both lines stay. */
    assert_int_equal(amcik_motion_round_line(&fx->m, sk, 0, foot,
                                             (const double[]){-6.12195e-15 + 6e-30, 5 + 1e-14}, 6, 6, v),
                     0);
    expect_values(&fx->m, sk, 0, "foot", v);
    amcik_motion_copy_bone(&out, &fx->m, sk, 0, foot, 6);
    assert_int_equal(amcik_motion_round_line(&fx->m, sk, 0, leg, (const double[]){10.00001, 20, 30}, 6, 6, v), 0);
    /* Frame 2: leg 11 to 11.0001 shows, at 6 digits; 1/3 at 17. */
    assert_int_equal(amcik_motion_round_line(&fx->m, sk, 1, leg, (const double[]){11.0001, 21, -31}, 6, 6, v), 1);
    assert_true(v[0] == 11.0001 && v[1] == 21 && v[2] == -31);
    amcik_motion_set_bone_written(&out, sk, 1, leg, v, 6);
    assert_int_equal(amcik_motion_round_line(&fx->m, sk, 2, leg, (const double[]){1.0 / 3, 22.5, 32}, 17, 6, v), 1);
    amcik_motion_set_bone_written(&out, sk, 2, leg, v, 17);
    assert_int_equal(out.digits[1 * 4 + leg], 6);
    assert_int_equal(out.digits[2 * 4 + leg], 17);
    assert_int_equal(out.digits[0 * 4 + foot], 0);
    const char *want = "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
                       "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot -6.12195e-015 5\n"
                       "2\nfoot 7 8\nroot 1.5 2.5 3.5 4.5 5.5 6.5\nleg 11.0001 21 -31\n"
                       "3\nroot -0 0.25 1e2 -4 5.5 6\nleg 0.33333333333333331 22.5 32\nfoot 9 10\n";
    /* The lines' own digits win over the writer's precision. */
    expect_output(&out, sk, 0, want);
    expect_output(&out, sk, 3, want);
    /* A reader of those bytes finds the written values. */
    size_t len;
    char *bytes = write_string(&out, sk, 3, &len);
    amcik_motion back;
    parse_string(&back, sk, bytes, len);
    for (long f = 0; f < out.n_frames; f++)
        for (int b = 0; b < sk->n_bones; b++) {
            if (!sk->bones[b].n_dof)
                continue;
            amcik_motion_written_bone(&out, sk, f, b, 3, v);
            expect_values(&back, sk, f, sk->bones[b].name, v);
        }
    /* Copying the source's line back restores its bytes, digits and mark. */
    amcik_motion_copy_bone(&out, &fx->m, sk, 2, leg, 6);
    assert_int_equal(out.digits[2 * 4 + leg], 0);
    assert_int_equal(out.dirty[2 * 4 + leg], 0);
    amcik_motion_copy_bone(&out, &fx->m, sk, 1, leg, 6);
    size_t n;
    char *same = write_string(&out, sk, 0, &n);
    assert_int_equal(n, fx->len);
    assert_memory_equal(same, fx->text, n);
    free(same);
    free(bytes);
    amcik_motion_release(&back);
    amcik_motion_release(&out);
}

/* A motion built in memory is written in full: amcik_motion_round_written
 * makes its values those of the file. */
static void test_round_written(void **state)
{
    fixture *fx = *state;
    const amcik_skeleton *sk = &fx->sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_motion_create(&m, sk, 2, 1, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_alloc_digits(&m, &err), AMCIK_OK);
    for (int c = 0; c < sk->n_channels; c++) {
        amcik_motion_frame(&m, 0)[c] = 1.0 / (c + 3);
        amcik_motion_frame(&m, 1)[c] = 1e-20 / (c + 7) - 2;
    }
    size_t len;
    char *before = write_string(&m, sk, 5, &len);
    amcik_motion_round_written(&m, sk, 5);
    amcik_motion back;
    parse_string(&back, sk, before, len);
    assert_memory_equal(back.values, m.values, (size_t)(2 * sk->n_channels) * sizeof(double));
    assert_int_equal(m.digits[0], 5);   /* the root's line */
    size_t len2;
    char *after = write_string(&m, sk, 0, &len2);   /* its digits, not the default 6 */
    assert_int_equal(len2, len);
    assert_memory_equal(after, before, len);
    free(before);
    free(after);
    amcik_motion_release(&back);
    amcik_motion_release(&m);
}

/* What no reader accepts is never written: a value that is not finite is
 * refused before a byte goes out; one that 3 digits would round past
 * DBL_MAX gets the digits it needs (cat --precision 3). */
static void test_write_readable(void **state)
{
    fixture *fx = *state;
    const amcik_skeleton *sk = &fx->sk;
    int leg = amcik_skeleton_find_bone(sk, "leg");
    amcik_motion_set_bone(&fx->m, sk, 1, leg, (const double[]){1.7976931348623157e308, -1.7976931348623157e308, 1e308});
    expect_output(&fx->m, sk, 3,
                  "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
                  "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot -6.12195e-015 5\n"
                  "2\nfoot 7 8\nroot 1.5 2.5 3.5 4.5 5.5 6.5\nleg 1.79769e+308 -1.79769e+308 1e+308\n"
                  "3\nroot -0 0.25 1e2 -4 5.5 6\nleg 12 22.5 32\nfoot 9 10\n");
    size_t len;
    char *bytes = write_string(&fx->m, sk, 3, &len);
    amcik_motion back;
    parse_string(&back, sk, bytes, len);
    free(bytes);
    amcik_motion_release(&back);
    const double bad[3] = {NAN, HUGE_VAL, -HUGE_VAL};
    for (int k = 0; k < 3; k++) {
        double v[3] = {1, 2, 3};
        v[k] = bad[k];
        amcik_motion_set_bone(&fx->m, sk, 2, leg, v);
        char *buf = NULL;
        size_t n = 0;
        FILE *fp = open_memstream(&buf, &n);
        amcik_error err;
        assert_int_equal(amcik_amc_write(&fx->m, sk, fp, 0, &err), AMCIK_E_DATA);
        fclose(fp);
        assert_int_equal(n, 0);
        assert_non_null(strstr(err.msg, "frame 3: bone 'leg' channel r"));
        assert_non_null(strstr(err.msg, k ? "is infinite, which no AMC holds" : "is NaN, which no AMC holds"));
        free(buf);
    }
}

static void test_bad_precision(void **state)
{
    fixture *fx = *state;
    amcik_error err;
    FILE *fp = fopen("/dev/null", "w");
    assert_non_null(fp);
    assert_int_equal(amcik_amc_write(&fx->m, &fx->sk, fp, 18, &err), AMCIK_E_ARG);
    assert_int_equal(amcik_amc_write(&fx->m, &fx->sk, fp, -1, &err), AMCIK_E_ARG);
    fclose(fp);
}

static void test_write_error(void **state)
{
    fixture *fx = *state;
    FILE *fp = fopen("/dev/full", "w");
    if (!fp)
        skip();
    amcik_error err;
    assert_int_equal(amcik_amc_write(&fx->m, &fx->sk, fp, 0, &err), AMCIK_E_IO);
    fclose(fp);
}

static void test_find_frame(void **state)
{
    fixture *fx = *state;
    assert_int_equal(amcik_motion_find_frame(&fx->m, 1), 0);
    assert_int_equal(amcik_motion_find_frame(&fx->m, 2), 1);
    assert_int_equal(amcik_motion_find_frame(&fx->m, 3), 2);
    assert_int_equal(amcik_motion_find_frame(&fx->m, 0), -1);
    assert_int_equal(amcik_motion_find_frame(&fx->m, 4), -1);
    amcik_motion empty;
    amcik_motion_init(&empty);
    assert_int_equal(amcik_motion_find_frame(&empty, 1), -1);
}

static void test_copy(void **state)
{
    fixture *fx = *state;
    amcik_motion c;
    amcik_error err;
    assert_int_equal(amcik_motion_copy(&c, &fx->m, &err), AMCIK_OK);
    amcik_motion_set_bone(&c, &fx->sk, 0, 3, (const double[]){1, 2});
    size_t len;
    char *out = write_string(&fx->m, &fx->sk, 0, &len);
    assert_memory_equal(out, fx->text, len);   /* the original is untouched */
    free(out);
    expect_output(&c, &fx->sk, 0,
                  "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
                  "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot 1 2\n"
                  "2\nfoot 7 8\nroot 1.5 2.5 3.5 4.5 5.5 6.5\nleg 11 21 -31\n"
                  "3\nroot -0 0.25 1e2 -4 5.5 6\nleg 12 22.5 32\nfoot 9 10\n");
    amcik_motion_release(&c);
    amcik_motion_release(&c);   /* idempotent */
    amcik_motion_release(NULL);
}

/* A clip of n frames of tiny.asf in amcik_big_alloc() memory (*map its
 * size), frame n's leg line "leg 1 2 x" when bad. */
static char *big_clip(long n, int bad, size_t *len, size_t *map)
{
    *map = 64 * (size_t)n + 64;
    char *t = amcik_big_alloc(*map);
    assert_non_null(t);
    size_t k = (size_t)sprintf(t, ":FULLY-SPECIFIED\n:DEGREES\n");
    for (long f = 1; f <= n; f++)
        k += (size_t)sprintf(t + k, "%ld\nroot %ld 2 3 4 5 6\nleg 10 20 %s\nfoot 1 2\n", f, f % 97,
                             bad && f == n ? "x" : "30");
    *len = k;
    return t;
}

/* A text in huge pages is the motion's to release (amcik_read_free with its
 * map: ASan or glibc stops a free() of it), read or refused; the values and
 * a copy's values and text are in huge pages too, the copy's bytes the
 * same. */
static void test_big_text(void **state)
{
    fixture *fx = *state;
    const long n = 30000;
    size_t len, map;
    char *text = big_clip(n, 0, &len, &map);
    assert_true(map >= AMCIK_BIG_MIN);
    amcik_motion m, c;
    amcik_error err;
    int rc = amcik_amc_parse_text(&m, &fx->sk, text, len, map, "big.amc", NULL, &err);
    show_error(rc, &err);
    assert_int_equal(rc, AMCIK_OK);
    assert_int_equal(m.n_frames, n);
    assert_ptr_equal(m.text, text);
    assert_int_equal(m.text_map, map);
    assert_int_equal(m.values_map >= (size_t)n * (size_t)m.n_channels * sizeof(double), 1);
    expect_values(&m, &fx->sk, n - 1, "root", (const double[]){n % 97, 2, 3, 4, 5, 6});
    assert_int_equal(amcik_motion_copy(&c, &m, &err), AMCIK_OK);
    assert_int_equal(c.text_map, len + 1);
    assert_int_equal(c.values_map, (size_t)n * (size_t)m.n_channels * sizeof(double));
    size_t la, lb;
    char *a = write_string(&m, &fx->sk, 0, &la), *b = write_string(&c, &fx->sk, 0, &lb);
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, la);
    free(a);
    free(b);
    amcik_motion_release(&c);
    amcik_motion_release(&m);
    text = big_clip(n, 1, &len, &map);
    assert_int_equal(amcik_amc_parse_text(&m, &fx->sk, text, len, map, "big.amc", NULL, &err),
                     AMCIK_E_DATA);
    assert_int_equal(err.line, 2 + 4 * (n - 1) + 3);
    assert_int_equal(err.column, 11);
    assert_string_equal(err.msg, "expected a number for bone 'leg', found 'x'");
    assert_null(m.text);
}

static void test_orders_and_units(void **state)
{
    (void)state;
    amcik_skeleton deg, rad;
    load_skeleton(&deg, amcik_test_data("tiny.asf"));
    load_skeleton(&rad, amcik_test_data("odd.asf"));
    static const char frames[] =
        "1\nfoot 1 2\nleg 3 4 5\nroot 6 7 8 9 10 11\n"
        "2\nleg 3 4 5\nroot 6 7 8 9 10 11\nfoot 1 2\n"
        "10\n  root\t6  7 8 9 10\t11  \n\tfoot 1\t2\nleg 3 4 5\n";
    amcik_motion m;
    parse_string(&m, &deg, frames, strlen(frames));
    assert_int_equal(m.n_frames, 3);
    assert_int_equal(m.header_len, 0);
    assert_int_equal(m.angle_rad, 0);   /* no keyword: the skeleton's unit */
    for (long f = 0; f < 3; f++) {
        expect_values(&m, &deg, f, "root", (const double[]){6, 7, 8, 9, 10, 11});
        expect_values(&m, &deg, f, "leg", (const double[]){3, 4, 5});
        expect_values(&m, &deg, f, "foot", (const double[]){1, 2});
    }
    assert_int_equal(m.frame_number[2], 10);
    assert_int_equal(m.line_bone[6], 0);
    assert_int_equal(m.line_bone[7], 3);
    amcik_motion_release(&m);

    static const char with_rad[] = ":FULLY-SPECIFIED\n:radians\n1\nfoot 1 2\nleg 3 4 5\nroot 6 7 8 9 10 11\n";
    parse_string(&m, &deg, with_rad, strlen(with_rad));
    assert_int_equal(m.angle_rad, 1);
    amcik_motion_release(&m);

    static const char with_deg[] = ":DEGREES\n1\nspine 1 2 3\nhead 4\nroot 1 2 3 4 5 6\n";
    parse_string(&m, &rad, with_deg, strlen(with_deg));
    assert_int_equal(m.angle_rad, 0);
    amcik_motion_release(&m);
    static const char no_unit[] = "# no unit keyword\n1\nspine 1 2 3\nhead 4\nroot 1 2 3 4 5 6\n";
    parse_string(&m, &rad, no_unit, strlen(no_unit));
    assert_int_equal(m.angle_rad, 1);   /* odd.asf says angle rad */
    expect_values(&m, &rad, 0, "spine", (const double[]){1, 2, 3});
    amcik_motion_release(&m);
    amcik_skeleton_release(&deg);
    amcik_skeleton_release(&rad);
}

/* CRLF, blank and comment lines inside frames, trailing blanks and a last
 * line without a line end: all kept, also around re-formatted lines. */
static void test_exact_layout(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));
    static const char text[] =
        "#h\r\n:DEGREES\r\n1\r\nroot 1 2 3 4 5 6\r\n\r\nleg 1 2 3   \r\n# note\r\nfoot 1 2\r\n"
        "2\r\nroot 1 2 3 4 5 6\r\nleg 1 2 3\r\nfoot 1 2";
    amcik_motion m;
    parse_string(&m, &sk, text, strlen(text));
    assert_int_equal(m.n_frames, 2);
    expect_output(&m, &sk, 0, text);
    amcik_motion_set_bone(&m, &sk, 0, 2, (const double[]){4, 5, 6});
    amcik_motion_set_bone(&m, &sk, 1, 3, (const double[]){7, 8.25});
    expect_output(&m, &sk, 0,
                  "#h\r\n:DEGREES\r\n1\r\nroot 1 2 3 4 5 6\r\n\r\nleg 4 5 6\r\n# note\r\nfoot 1 2\r\n"
                  "2\r\nroot 1 2 3 4 5 6\r\nleg 1 2 3\r\nfoot 7 8.25");
    amcik_motion_release(&m);

    /* A byte order mark stays in the header bytes. */
    static const char bom[] = "\xEF\xBB\xBF#h\n1\nroot 1 2 3 4 5 6\nleg 1 2 3\nfoot 1 2\n";
    parse_string(&m, &sk, bom, strlen(bom));
    assert_int_equal(m.n_frames, 1);
    assert_int_equal(m.header_len, 6);
    expect_output(&m, &sk, 0, bom);
    amcik_motion_release(&m);

    /* A header and no frame: a valid, empty motion written back as it was. */
    static const char header_only[] = "# nothing yet\n:FULLY-SPECIFIED\n:DEGREES\n\n";
    parse_string(&m, &sk, header_only, strlen(header_only));
    assert_int_equal(m.n_frames, 0);
    assert_int_equal(m.frame_off[0], strlen(header_only));
    assert_int_equal(amcik_motion_find_frame(&m, 1), -1);
    expect_output(&m, &sk, 0, header_only);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

static void test_create_write(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_motion_create(&m, &sk, 2, 5, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(m.n_frames, 2);
    assert_int_equal(m.n_lines, 3);
    assert_null(m.text);
    amcik_motion_set_bone(&m, &sk, 0, 0, (const double[]){1, -2.5, 1e-7, 0.1, 90, -0.0});
    amcik_motion_set_bone(&m, &sk, 1, 3, (const double[]){1.0 / 3, 2.0 / 3});
    static const char expected[] =
        ":FULLY-SPECIFIED\n:DEGREES\n"
        "5\nroot 1 -2.5 1e-07 0.1 90 0\nleg 0 0 0\nfoot 0 0\n"
        "6\nroot 0 0 0 0 0 0\nleg 0 0 0\nfoot 0.333333 0.666667\n";
    expect_output(&m, &sk, 0, expected);
    expect_output(&m, &sk, 3,
                  ":FULLY-SPECIFIED\n:DEGREES\n"
                  "5\nroot 1 -2.5 1e-07 0.1 90 0\nleg 0 0 0\nfoot 0 0\n"
                  "6\nroot 0 0 0 0 0 0\nleg 0 0 0\nfoot 0.333 0.667\n");
    assert_int_equal(amcik_motion_find_frame(&m, 6), 1);

    /* What it writes reads back to the same values at full precision. */
    size_t len;
    char *out = write_string(&m, &sk, 17, &len);
    amcik_motion back;
    parse_string(&back, &sk, out, len);
    assert_int_equal(back.n_frames, 2);
    assert_true(back.frame_number[0] == 5 && back.frame_number[1] == 6);
    for (long i = 0; i < 2 * m.n_channels; i++)
        assert_true(back.values[i] == m.values[i]);
    free(out);
    amcik_motion_release(&back);

    amcik_motion c;
    assert_int_equal(amcik_motion_copy(&c, &m, &err), AMCIK_OK);
    expect_output(&c, &sk, 0, expected);
    amcik_motion_release(&c);
    amcik_motion_release(&m);

    assert_int_equal(amcik_motion_create(&m, &sk, 1, 0, 1, "# mine\n:RADIANS\n", &err), AMCIK_OK);
    assert_int_equal(m.angle_rad, 1);
    expect_output(&m, &sk, 0, "# mine\n:RADIANS\n0\nroot 0 0 0 0 0 0\nleg 0 0 0\nfoot 0 0\n");
    amcik_motion_release(&m);
    assert_int_equal(amcik_motion_create(&m, &sk, 0, 1, 1, NULL, &err), AMCIK_OK);
    expect_output(&m, &sk, 0, ":FULLY-SPECIFIED\n:RADIANS\n");
    amcik_motion_release(&m);
    assert_int_equal(amcik_motion_create(&m, &sk, -1, 1, 0, NULL, &err), AMCIK_E_ARG);
    amcik_skeleton_release(&sk);
}

/* ------------------------------------------------------------------------ */
/* Real data                                                                 */

static int shared_or_skip(void)
{
    if (amcik_test_shared(real[0].asf))
        return 1;
    print_message("skipping: ../shared/mocap is absent\n");
    return 0;
}

/* Every .amc under ../shared/mocap/cmu, each with the one .asf of its
 * folder: found by listing, so that a file added there is tested too. */
typedef struct pair {
    char asf[1024], amc[1024];
} pair;

static int list_real(pair *out, int max)
{
    char root[512];
    snprintf(root, sizeof root, "%.300s", amcik_test_shared("cmu"));
    DIR *top = opendir(root);
    assert_non_null(top);
    int n = 0;
    for (struct dirent *d; (d = readdir(top)) != NULL;) {
        if (d->d_name[0] == '.')
            continue;
        char dir[600], asf[1024] = "";
        snprintf(dir, sizeof dir, "%.300s/%.200s", root, d->d_name);
        DIR *sub = opendir(dir);
        if (!sub)
            continue;
        int first = n;
        for (struct dirent *e; (e = readdir(sub)) != NULL;) {
            size_t len = strlen(e->d_name);
            if (len > 4 && strcmp(e->d_name + len - 4, ".asf") == 0) {
                assert_true(asf[0] == '\0');   /* one skeleton per subject */
                snprintf(asf, sizeof asf, "%s/%.200s", dir, e->d_name);
            } else if (len > 4 && strcmp(e->d_name + len - 4, ".amc") == 0 && n < max) {
                snprintf(out[n++].amc, sizeof out->amc, "%s/%.200s", dir, e->d_name);
            }
        }
        closedir(sub);
        for (int i = first; i < n; i++)
            snprintf(out[i].asf, sizeof out->asf, "%s", asf);
    }
    closedir(top);
    return n;
}

static long expected_frames(const char *path)
{
    for (size_t i = 0; i < sizeof real / sizeof real[0]; i++) {
        size_t a = strlen(path), b = strlen(real[i].amc);
        if (a >= b && strcmp(path + a - b, real[i].amc) == 0)
            return real[i].frames;
    }
    return -1;
}

static void test_real_round_trip(void **state)
{
    (void)state;
    if (!shared_or_skip())
        skip();
    pair *files = calloc(256, sizeof *files);
    assert_non_null(files);
    int n = list_real(files, 256), known = 0;
    for (int i = 0; i < n; i++) {
        amcik_skeleton sk;
        amcik_motion m;
        amcik_error err;
        assert_true(files[i].asf[0] != '\0');
        load_skeleton(&sk, files[i].asf);
        int rc = amcik_amc_load(&m, &sk, files[i].amc, &err);
        show_error(rc, &err);
        assert_int_equal(rc, AMCIK_OK);
        long want = expected_frames(files[i].amc);
        if (want >= 0) {
            known++;
            assert_int_equal(m.n_frames, want);
            assert_int_equal(m.n_lines, 29);
            assert_int_equal(m.frame_number[0], 1);
            assert_int_equal(m.frame_number[m.n_frames - 1], want);
        }
        size_t flen;
        char *file = amcik_test_slurp(files[i].amc, &flen);
        size_t len;
        char *out = write_string(&m, &sk, 0, &len);
        if (len != flen || memcmp(out, file, len) != 0) {
            print_error("%s: written motion differs from the file\n", files[i].amc);
            fail();
        }
        free(out);

        /* Edit one bone in every frame; only those lines change, and the
         * result reads back to the edited values at the precision written. */
        int lf = amcik_skeleton_find_bone(&sk, "lfemur");
        assert_true(lf >= 0);
        for (long f = 0; f < m.n_frames; f++) {
            double v[3];
            memcpy(v, amcik_motion_frame(&m, f) + sk.bones[lf].chan_offset, sizeof v);
            v[0] += 1.0 / 3;
            amcik_motion_set_bone(&m, &sk, f, lf, v);
        }
        out = write_string(&m, &sk, 9, &len);
        amcik_motion back;
        parse_string(&back, &sk, out, len);
        assert_int_equal(back.n_frames, m.n_frames);
        assert_int_equal(back.header_len, m.header_len);
        for (long f = 0; f < m.n_frames; f++)
            for (int c = 0; c < m.n_channels; c++) {
                double a = amcik_motion_frame(&m, f)[c], b = amcik_motion_frame(&back, f)[c];
                if (c >= sk.bones[lf].chan_offset && c < sk.bones[lf].chan_offset + 3)
                    assert_near(b, a, 1e-8 * fabs(a) + 1e-300);
                else
                    assert_true(memcmp(&a, &b, sizeof a) == 0);
            }
        assert_memory_equal(back.line_bone, m.line_bone,
                            (size_t)m.n_frames * (size_t)m.n_lines * sizeof *m.line_bone);
        amcik_motion_release(&back);
        free(out);
        free(file);
        amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
    print_message("%d real motions written back byte for byte\n", n);
    assert_int_equal(known, (int)(sizeof real / sizeof real[0]));
    free(files);
}

/* The one frame of IK.amc: bone lines in a non-ASF order and lthumb far
 * outside its limits (kept: limits are the IK's business, not the reader's). */
static void test_real_ik(void **state)
{
    (void)state;
    if (!shared_or_skip())
        skip();
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    load_skeleton(&sk, amcik_test_shared("cmu/subject-a/skeleton.asf"));
    assert_int_equal(amcik_amc_load(&m, &sk, amcik_test_shared("cmu/subject-a/IK.amc"), &err),
                     AMCIK_OK);
    assert_string_equal(m.header, "#Unknow ASF file\n:FULLY-SPECIFIED\n:DEGREES\n");
    expect_values(&m, &sk, 0, "lthumb", (const double[]){-1.31372, -286.656});
    expect_values(&m, &sk, 0, "lclavicle", (const double[]){-6.12195e-015, -5.91384e-015});
    expect_values(&m, &sk, 0, "root",
                  (const double[]){0.590969, 17.2875, -16.0743, -1.10083, -4.485, -4.98517});
    assert_int_equal(m.line_bone[1], amcik_skeleton_find_bone(&sk, "lfemur"));
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* ------------------------------------------------------------------------ */
/* The number scanner against strtod                                         */

static long n_compared;

/* The scanner on [s, s + n) must agree with strtod bit for bit: same value,
 * whole token consumed; overflow where strtod gives infinity. */
static void compare_strtod(const char *s, size_t n)
{
    char buf[AMCIK_NUM_LEN_MAX + 1];
    assert_true(n <= AMCIK_NUM_LEN_MAX);
    memcpy(buf, s, n);
    buf[n] = '\0';
    errno = 0;
    char *end;
    double want = strtod(buf, &end);
    int range = errno == ERANGE && isinf(want);
    const char *stop;
    double got = 0;
    int st = amcik_scan_double(s, s + n, &stop, &got);
    n_compared++;
    if (range) {
        if (st != AMCIK_NUM_RANGE) {
            print_error("'%s': expected an overflow, got status %d value %.17g\n", buf, st, got);
            fail();
        }
        return;
    }
    if (st != AMCIK_NUM_OK || stop != s + n || end != buf + n ||
        memcmp(&got, &want, sizeof got) != 0) {
        print_error("'%s': status %d, consumed %d of %d, %a vs strtod %a\n", buf, st,
                    (int)(stop - s), (int)n, got, want);
        fail();
    }
    /* Again with more of a line after the token, as the readers scan it
     * (the scanner then reads eight bytes at a time): the same value, the
     * same stop. */
    char line[AMCIK_NUM_LEN_MAX + 32];
    int ln = snprintf(line, sizeof line, "%s 1234567 89", buf);
    double again = 0;
    st = amcik_scan_double(line, line + ln, &stop, &again);
    if (st != AMCIK_NUM_OK || stop != line + n || memcmp(&again, &want, sizeof again) != 0) {
        print_error("'%s' in a line: status %d, consumed %d of %d, %a vs strtod %a\n", buf, st,
                    (int)(stop - line), (int)n, again, want);
        fail();
    }
}

static void test_scan_real_values(void **state)
{
    (void)state;
    if (!shared_or_skip())
        skip();
    n_compared = 0;
    pair *files = calloc(256, sizeof *files);
    assert_non_null(files);
    int n_files = list_real(files, 256);
    for (int i = 0; i < n_files; i++) {
        size_t len;
        char *text = amcik_test_slurp(files[i].amc, &len);
        /* Every token after the first of a line that starts with a letter. */
        for (char *line = text; line < text + len;) {
            char *nl = memchr(line, '\n', (size_t)(text + len - line));
            char *e = nl ? nl : text + len;
            if (e > line && e[-1] == '\r')
                e--;
            if ((*line >= 'a' && *line <= 'z') || (*line >= 'A' && *line <= 'Z')) {
                char *p = line;
                while (p < e && *p != ' ')
                    p++;
                while (p < e) {
                    while (p < e && *p == ' ')
                        p++;
                    char *t = p;
                    while (p < e && *p != ' ')
                        p++;
                    if (p > t)
                        compare_strtod(t, (size_t)(p - t));
                }
            }
            line = nl ? nl + 1 : text + len;
        }
        free(text);
    }
    free(files);
    print_message("compared %ld real values with strtod\n", n_compared);
    assert_true(n_compared > 500000);
}

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;

static uint64_t rng(void)
{
    /* xorshift64*: deterministic, so a failure reproduces. */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ULL;
}

static unsigned rnd(unsigned n)
{
    return (unsigned)(rng() % n);
}

static size_t put_digits(char *s, unsigned n, int first_nonzero)
{
    for (unsigned i = 0; i < n; i++)
        s[i] = (char)('0' + (i == 0 && first_nonzero ? 1 + rnd(9) : rnd(10)));
    return n;
}

static size_t put_exponent(char *s, int lo, int hi, int pad)
{
    int e = lo + (int)rnd((unsigned)(hi - lo + 1));
    const char *sign = e < 0 ? "-" : rnd(2) ? "+" : "";
    return (size_t)sprintf(s, "%c%s%0*d", rnd(2) ? 'e' : 'E', sign, pad, e < 0 ? -e : e);
}

static void test_scan_random(void **state)
{
    (void)state;
    char s[96];
    n_compared = 0;
    for (int i = 0; i < 100000; i++) {
        size_t n = 0;
        int kind = (int)rnd(6);
        if (rnd(2))
            s[n++] = rnd(4) ? '-' : '+';
        switch (kind) {
        case 0:   /* short decimals, as in motion files */
            n += put_digits(s + n, 1 + rnd(4), 0);
            s[n++] = '.';
            n += put_digits(s + n, rnd(7), 0);
            if (rnd(4) == 0)
                n += put_exponent(s + n, -25, 25, (int)rnd(4));
            break;
        case 1: { /* long mantissas, 17-25 digits, the point anywhere */
            unsigned d = 17 + rnd(9), point = rnd(d + 1);
            char digits[32];
            put_digits(digits, d, 1);
            for (unsigned k = 0; k < d; k++) {
                if (k == point)
                    s[n++] = '.';
                s[n++] = digits[k];
            }
            n += put_exponent(s + n, -320, 320, (int)rnd(4));
            break;
        }
        case 2:   /* subnormals and the underflow edge */
            n += put_digits(s + n, 1 + rnd(20), 1);
            n += put_exponent(s + n, -345, -300, 0);
            break;
        case 3:   /* integers around 2^53 and 2^64 */
            n += put_digits(s + n, 15 + rnd(6), 1);
            break;
        case 4:   /* the fast path's edge: exponents near +-22, 15-16 digits */
            n += put_digits(s + n, 1 + rnd(16), 1);
            n += put_exponent(s + n, -24, 24, 0);
            break;
        default:  /* overflow and the largest doubles */
            n += put_digits(s + n, 1 + rnd(18), 1);
            if (rnd(2)) {
                s[n++] = '.';
                n += put_digits(s + n, 1 + rnd(5), 0);
            }
            n += put_exponent(s + n, 290, 330, 0);
            break;
        }
        compare_strtod(s, n);
    }
    /* Halfway cases that need the slow path to round correctly. */
    compare_strtod("9007199254740993", 16);
    compare_strtod("9007199254740995", 16);
    compare_strtod("2.2250738585072011e-308", 23);
    compare_strtod("2.4703282292062327e-324", 23);
    compare_strtod("2.4703282292062328e-324", 23);
    compare_strtod("1.7976931348623158e308", 22);
    compare_strtod("1.7976931348623159e308", 22);
    assert_int_equal(n_compared, 100007);
}

/* The short spellings' path (num.c scan_short) and where it hands over:
 * each agrees with strtod, the prefix cases stopping where strtod stops. */
static void test_scan_short_edges(void **state)
{
    (void)state;
    static const char *const whole[] = {
        ".5", "5.", "-0", "+0", "-0.000", "0e5", "-0e-30", "1e22", "1e23", "1e-22", "1e-23",
        "123456789012345", "1234567890123456", "123456789012345e7", "0.000000000000001",
        "000000000000001.5", "1.5e0022", "1.5e022", "-2.04748e-014", "9.99999999999999e22",
        "4.5e+000", "1E5", "7.e3", ".0e1",
    };
    n_compared = 0;
    for (size_t i = 0; i < sizeof whole / sizeof whole[0]; i++)
        compare_strtod(whole[i], strlen(whole[i]));
    assert_int_equal(n_compared, (long)(sizeof whole / sizeof whole[0]));
    /* "1e" and "1e+" are the number 1 followed by garbage. */
    static const char *const prefix[] = {"1e", "1e+", "2.5E-", "-3e x"};
    static const double value[] = {1, 1, 2.5, -3};
    static const int used[] = {1, 1, 3, 2};
    for (size_t i = 0; i < sizeof prefix / sizeof prefix[0]; i++) {
        const char *stop;
        double v = 0;
        assert_int_equal(amcik_scan_double(prefix[i], prefix[i] + strlen(prefix[i]), &stop, &v),
                         AMCIK_NUM_OK);
        assert_true(v == value[i]);
        assert_int_equal(stop - prefix[i], used[i]);
    }
    /* Digit runs of every length across the eight-byte steps, followed by
     * every kind of byte. */
    static const char follow[] = " \t.\n\r#,e-x/:\x80\xff";
    for (int digits = 1; digits <= 15; digits++)
        for (size_t f = 0; f < sizeof follow - 1; f++)
            for (int point = 0; point <= digits; point++) {
                char t[64];
                int k = 0, pointed = 0;
                for (int d = 0; d < digits; d++) {
                    if (d == point && point > 0) {
                        t[k++] = '.';
                        pointed = 1;
                    }
                    t[k++] = (char)('1' + (d * 7 + point) % 9);
                }
                int tok = k;
                t[k++] = follow[f];
                memcpy(t + k, "98765432", 8);
                k += 8;
                t[k] = '\0';
                const char *stop;
                double v = 0, want = strtod(t, NULL);
                int st = amcik_scan_double(t, t + k, &stop, &v), took = (int)(stop - t);
                if (follow[f] == 'e') {   /* an exponent of 98765432: beyond a double */
                    assert_int_equal(st, AMCIK_NUM_RANGE);
                    continue;
                }
                if (follow[f] == '.' && !pointed)   /* "123.98765432": one number */
                    tok = k;
                else
                    t[tok] = '\0', want = strtod(t, NULL);
                if (st != AMCIK_NUM_OK || took != tok || v != want)
                    fail_msg("'%.*s': status %d, used %d of %d, %.17g vs %.17g", k, t, st, took, tok,
                             v, want);
            }
    /* The end bound is kept: digits past it are not read. */
    const char *stop;
    double v = 0;
    assert_int_equal(amcik_scan_double("12.5e3", "12.5e3" + 3, &stop, &v), AMCIK_NUM_OK);
    assert_true(v == 12.0);
    assert_int_equal(amcik_scan_double("-.", "-." + 2, &stop, &v), AMCIK_NUM_SYNTAX);
}

/* '#' after the values of a line is a comment, kept in the bytes. */
static void test_comments_after_values(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));
    static const char text[] = ":DEGREES # the unit\n1 # first frame\nroot 1 2 3 4 5 6 # root\n"
                               "leg 10 20 30\t# leg\nfoot 1 2 #\n";
    amcik_motion m;
    warnings ws = {0};
    amcik_error err;
    assert_int_equal(parse_with(&m, &sk, text, 0, &ws, &err), AMCIK_OK);
    assert_int_equal(ws.n, 0);
    assert_int_equal(m.n_frames, 1);
    expect_values(&m, &sk, 0, "root", (const double[]){1, 2, 3, 4, 5, 6});
    expect_values(&m, &sk, 0, "foot", (const double[]){1, 2});
    expect_output(&m, &sk, 0, text);
    amcik_motion_release(&m);
    /* A value glued to '#' is not a comment. */
    static const char glued[] = "1\nroot 1 2 3 4 5 6\nleg 10 20 30#x\nfoot 1 2\n";
    assert_int_equal(parse_with(&m, &sk, glued, 0, &ws, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "expected a number for bone 'leg', found '30#x'");
    amcik_skeleton_release(&sk);
}

/* A UTF-8 byte order mark before the first line: skipped as text, kept
 * in the bytes. */
static void test_byte_order_mark(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));
    static const char text[] = "\xEF\xBB\xBF:FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 4 5 6\n"
                               "leg 10 20 30\nfoot 1 2\n";
    amcik_motion m;
    warnings ws = {0};
    amcik_error err;
    assert_int_equal(parse_with(&m, &sk, text, 0, &ws, &err), AMCIK_OK);
    assert_int_equal(ws.n, 0);
    assert_int_equal(m.n_frames, 1);
    expect_output(&m, &sk, 0, text);
    amcik_motion_release(&m);
    static const char bare[] = "\xEF\xBB\xBF" "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot 1 2\n";
    assert_int_equal(parse_with(&m, &sk, bare, 0, &ws, &err), AMCIK_OK);
    assert_int_equal(m.frame_number[0], 1);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* :SAMPLES-PER-SECOND is the clip's frame rate; copy and create keep it. */
static void test_frame_rate(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));
    static const char text[] = ":FULLY-SPECIFIED\n:samples-per-second 60 # Hz\n:DEGREES\n1\n"
                               "root 1 2 3 4 5 6\nleg 10 20 30\nfoot 1 2\n";
    amcik_motion m, c, n;
    warnings ws = {0};
    amcik_error err;
    assert_int_equal(parse_with(&m, &sk, text, 0, &ws, &err), AMCIK_OK);
    assert_int_equal(ws.n, 0);
    assert_true(m.frame_rate == 60);
    assert_true(amcik_motion_frame_rate(&m) == 60);
    expect_output(&m, &sk, 0, text);
    assert_int_equal(amcik_motion_copy(&c, &m, &err), AMCIK_OK);
    assert_true(c.frame_rate == 60);
    assert_int_equal(amcik_motion_create(&n, &sk, 2, 1, 0, m.header, &err), AMCIK_OK);
    assert_true(n.frame_rate == 60);
    amcik_motion_release(&n);
    amcik_motion_release(&c);
    amcik_motion_release(&m);
    assert_int_equal(amcik_motion_create(&n, &sk, 2, 1, 0, NULL, &err), AMCIK_OK);
    assert_true(n.frame_rate == 0);
    assert_true(amcik_motion_frame_rate(&n) == AMCIK_DEFAULT_FRAME_RATE);
    amcik_motion_release(&n);
    amcik_skeleton_release(&sk);
}

/* Header keywords: unknown ones are kept with a warning; a unit that
 * disagrees with the skeleton's is used, with a warning. */
static void test_header_warnings(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));   /* angle deg */
    static const char text[] = "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:VICON-EXPORT 2.1\n  :radians\n"
                               "1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot 1 2\n";
    amcik_motion m;
    warnings ws = {0};
    amcik_error err;
    assert_int_equal(parse_with(&m, &sk, text, 0, &ws, &err), AMCIK_OK);
    assert_int_equal(m.angle_rad, 1);
    assert_int_equal(ws.n, 2);
    assert_string_equal(ws.last[0].msg, "unknown keyword ':VICON-EXPORT' kept in the header");
    assert_int_equal(ws.last[0].line, 3);
    assert_int_equal(ws.last[0].column, 1);
    assert_int_equal(ws.last[0].code, AMCIK_OK);
    assert_string_equal(ws.last[1].msg, "':radians' disagrees with the skeleton's ':units angle deg': "
                                        "the motion's values are read as radians");
    assert_string_equal(ws.last[1].path, "mem.amc");
    assert_int_equal(ws.last[1].line, 4);
    assert_int_equal(ws.last[1].column, 3);
    expect_output(&m, &sk, 0, text);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

/* A file that ends inside a frame: named as truncated, or with
 * allow_truncated its complete frames, written back as the file up to the
 * cut frame. */
static void test_truncated(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_skeleton(&sk, amcik_test_data("tiny.asf"));
    static const char whole[] = ":DEGREES\n1\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot 1 2\n"
                                "2\nroot 1 2 3 4 5 6\nleg 10 20 30\nfoot 1 2\n";
    static const struct {
        size_t cut;
        long line, column;
        const char *why;
    } cuts[] = {
        {sizeof whole - 1 - 5, 9, 5, "bone 'foot' has 0 values but its dof lists 2"},
        {sizeof whole - 1 - 3, 9, 7, "bone 'foot' has 1 value but its dof lists 2"},
        {sizeof whole - 1 - 9, 9, 1, "no line for bone 'foot'"},
        {sizeof whole - 1 - 13, 8, 10, "bone 'leg' has 2 values but its dof lists 3"},
        {sizeof whole - 1 - 1, 9, 9, "found"},   /* "foot 1 2" without its newline: complete */
    };
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        char text[sizeof whole];
        memcpy(text, whole, cuts[i].cut);
        text[cuts[i].cut] = '\0';
        amcik_motion m;
        warnings ws = {0};
        amcik_error err;
        int rc = parse_with(&m, &sk, text, 0, &ws, &err);
        if (strcmp(cuts[i].why, "found") == 0) {
            assert_int_equal(rc, AMCIK_OK);   /* a last line without newline that is whole */
            assert_int_equal(m.n_frames, 2);
            amcik_motion_release(&m);
            continue;
        }
        char want[256];
        snprintf(want, sizeof want, "file ends inside frame 2: truncated? (%s)", cuts[i].why);
        assert_int_equal(rc, AMCIK_E_DATA);
        assert_string_equal(err.msg, want);
        assert_int_equal(err.line, cuts[i].line);
        assert_int_equal(err.column, cuts[i].column);
        assert_int_equal(ws.n, 0);
        assert_int_equal(parse_with(&m, &sk, text, 1, &ws, &err), AMCIK_OK);
        assert_int_equal(m.n_frames, 1);
        assert_int_equal(ws.n, 1);
        assert_string_equal(ws.last[0].msg,
                            "file ends inside frame 2: truncated; reading the 1 complete frame before it");
        assert_int_equal(ws.last[0].line, cuts[i].line);
        char *prefix = strndup(whole, 50);   /* the header and frame 1 */
        expect_output(&m, &sk, 0, prefix);
        free(prefix);
        amcik_motion_release(&m);
    }
    /* A frame missing a bone in the middle of the file is no truncation. */
    static const char middle[] = "1\nroot 1 2 3 4 5 6\nleg 10 20 30\n2\nroot 1 2 3 4 5 6\n"
                                 "leg 10 20 30\nfoot 1 2\n";
    amcik_motion m;
    amcik_error err;
    assert_int_equal(parse_with(&m, &sk, middle, 1, NULL, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "frame 1 has no line for bone 'foot'");
    amcik_skeleton_release(&sk);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_comments_after_values),
        cmocka_unit_test(test_byte_order_mark),
        cmocka_unit_test(test_frame_rate),
        cmocka_unit_test(test_header_warnings),
        cmocka_unit_test(test_truncated),
        cmocka_unit_test_setup_teardown(test_tiny_values, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_unchanged_round_trip, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_set_bone_write, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_written_lines, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_round_written, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_write_readable, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_bad_precision, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_write_error, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_find_frame, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_copy, setup_tiny, teardown_tiny),
        cmocka_unit_test_setup_teardown(test_big_text, setup_tiny, teardown_tiny),
        cmocka_unit_test(test_orders_and_units),
        cmocka_unit_test(test_exact_layout),
        cmocka_unit_test(test_create_write),
        cmocka_unit_test(test_real_round_trip),
        cmocka_unit_test(test_real_ik),
        cmocka_unit_test(test_scan_real_values),
        cmocka_unit_test(test_scan_random),
        cmocka_unit_test(test_scan_short_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
