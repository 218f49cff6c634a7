/*
 * test_asf.c - the ASF reader and writer: fixtures checked field by field,
 * CRLF, warnings, the strict number scanner, write/parse round trips, and
 * every real skeleton under ../shared/mocap (skipped when it is absent).
 * Malformed files are in test_corpus.c.
 */
#include "helpers.h"

#include "amcik/asf.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const real_asf[] = {
    "cmu/subject-a/skeleton.asf", "cmu/subject-131/131.asf", "cmu/subject-md/md.asf",
    "cmu/subject-walk/walk.asf",
};

typedef struct warnings {
    int n;
    amcik_error last[4];
} warnings;

static void count_warning(void *ctx, const amcik_error *w)
{
    warnings *ws = ctx;
    if (ws->n < 4)
        ws->last[ws->n] = *w;
    ws->n++;
}

static void load_ok(amcik_skeleton *sk, const char *path, warnings *ws)
{
    amcik_error err;
    int rc = amcik_asf_load(sk, path, ws ? count_warning : NULL, ws, &err);
    if (rc) {
        char buf[512];
        amcik_error_format(&err, buf, sizeof buf);
        print_error("%s\n", buf);
    }
    assert_int_equal(rc, AMCIK_OK);
}

static void parse_ok(amcik_skeleton *sk, const char *text, size_t len, warnings *ws)
{
    amcik_error err;
    int rc = amcik_asf_parse(sk, text, len, "mem.asf", ws ? count_warning : NULL, ws, &err);
    if (rc) {
        char buf[512];
        amcik_error_format(&err, buf, sizeof buf);
        print_error("%s\n", buf);
    }
    assert_int_equal(rc, AMCIK_OK);
}

/* Bitwise double comparison: a round trip must give back the same doubles. */
static void same_doubles(const double *a, const double *b, int n, const char *what, const char *bone)
{
    if (memcmp(a, b, (size_t)n * sizeof *a) == 0)
        return;
    for (int i = 0; i < n; i++)
        if (memcmp(&a[i], &b[i], sizeof *a) != 0)
            print_error("bone '%s' %s[%d]: %.17g != %.17g\n", bone, what, i, a[i], b[i]);
    fail();
}

static void same_string(const char *a, const char *b, const char *what)
{
    if ((a == NULL) != (b == NULL)) {
        print_error("%s: %s vs %s\n", what, a ? a : "NULL", b ? b : "NULL");
        fail();
    }
    if (a)
        assert_string_equal(a, b);
}

static void same_skeleton(const amcik_skeleton *x, const amcik_skeleton *y)
{
    same_string(x->version, y->version, "version");
    same_string(x->name, y->name, "name");
    same_string(x->name_space, y->name_space, "name_space");
    same_string(x->documentation, y->documentation, "documentation");
    same_string(x->units_extra, y->units_extra, "units_extra");
    same_doubles(&x->mass, &y->mass, 1, "mass", "-");
    same_doubles(&x->length_unit, &y->length_unit, 1, "length_unit", "-");
    assert_int_equal(x->angle_rad, y->angle_rad);
    same_doubles(x->root_position, y->root_position, 3, "root_position", "-");
    assert_int_equal(x->n_bones, y->n_bones);
    assert_int_equal(x->n_channels, y->n_channels);
    assert_memory_equal(x->topo, y->topo, (size_t)x->n_bones * sizeof *x->topo);
    for (int i = 0; i < x->n_bones; i++) {
        const amcik_bone *a = &x->bones[i], *b = &y->bones[i];
        assert_string_equal(a->name, b->name);
        assert_int_equal(a->id, b->id);
        same_doubles(a->direction, b->direction, 3, "direction", a->name);
        same_doubles(&a->length, &b->length, 1, "length", a->name);
        same_doubles(a->axis, b->axis, 3, "axis", a->name);
        assert_string_equal(a->axis_order, b->axis_order);
        assert_int_equal(a->n_dof, b->n_dof);
        assert_memory_equal(a->dof, b->dof, sizeof a->dof);
        same_doubles(&a->limits[0][0], &b->limits[0][0], 2 * AMCIK_MAX_DOF, "limits", a->name);
        assert_int_equal(a->has_limits, b->has_limits);
        same_string(a->extra, b->extra, "extra");
        assert_int_equal(a->parent, b->parent);
        assert_int_equal(a->first_child, b->first_child);
        assert_int_equal(a->next_sibling, b->next_sibling);
        assert_int_equal(a->chan_offset, b->chan_offset);
        same_doubles(a->C, b->C, 9, "C", a->name);
        same_doubles(a->Cinv, b->Cinv, 9, "Cinv", a->name);
        same_doubles(a->Cpinv_C, b->Cpinv_C, 9, "Cpinv_C", a->name);
        same_doubles(a->unit_dir, b->unit_dir, 3, "unit_dir", a->name);
        same_doubles(a->local, b->local, 3, "local", a->name);
    }
}

static char *write_to_string(const amcik_skeleton *sk, size_t *len)
{
    char *buf = NULL;
    FILE *fp = open_memstream(&buf, len);
    assert_non_null(fp);
    amcik_error err;
    assert_int_equal(amcik_asf_write(sk, fp, &err), AMCIK_OK);
    assert_int_equal(fclose(fp), 0);
    return buf;
}

/* parse(write(sk)) == sk, field by field, and writing is idempotent. */
static void check_round_trip(const amcik_skeleton *sk)
{
    size_t len, len2;
    char *text = write_to_string(sk, &len);
    amcik_skeleton back;
    parse_ok(&back, text, len, NULL);
    same_skeleton(sk, &back);
    char *text2 = write_to_string(&back, &len2);
    assert_int_equal(len, len2);
    assert_memory_equal(text, text2, len);
    free(text);
    free(text2);
    amcik_skeleton_release(&back);
}

static void expect_limits(const amcik_bone *b, int k, double lo, double hi)
{
    assert_true(b->limits[k][0] == lo);
    assert_true(b->limits[k][1] == hi);
}

static void test_tiny(void **state)
{
    (void)state;
    amcik_skeleton sk;
    warnings ws = {0};
    load_ok(&sk, amcik_test_data("tiny.asf"), &ws);
    assert_int_equal(ws.n, 0);
    assert_string_equal(sk.version, "1.10");
    assert_string_equal(sk.name, "tiny");
    assert_string_equal(sk.documentation,
                        "  A small skeleton for the amcik tests.\n"
                        "    Indented documentation is kept verbatim.\n");
    assert_null(sk.units_extra);
    assert_true(sk.mass == 2.5);
    assert_true(sk.length_unit == 0.45);
    assert_int_equal(sk.angle_rad, 0);
    assert_int_equal(sk.n_bones, 4);
    assert_int_equal(sk.n_channels, 11);

    const amcik_bone *root = &sk.bones[0];
    assert_string_equal(root->name, "root");
    assert_int_equal(root->id, 0);
    assert_int_equal(root->parent, -1);
    assert_int_equal(root->n_dof, 6);
    static const unsigned char root_dof[] = {AMCIK_CH_TX, AMCIK_CH_TY, AMCIK_CH_TZ,
                                             AMCIK_CH_RX, AMCIK_CH_RY, AMCIK_CH_RZ};
    assert_memory_equal(root->dof, root_dof, 6);
    assert_string_equal(root->axis_order, "XYZ");
    assert_true(root->axis[0] == 0 && root->axis[1] == 0 && root->axis[2] == 0);
    assert_true(sk.root_position[0] == 0 && sk.root_position[1] == 0 && sk.root_position[2] == 0);
    assert_int_equal(root->has_limits, 0);
    assert_true(root->limits[0][0] == -HUGE_VAL && root->limits[0][1] == HUGE_VAL);
    assert_null(root->extra);
    assert_int_equal(root->chan_offset, 0);

    const amcik_bone *hip = &sk.bones[1];
    assert_string_equal(hip->name, "hip");
    assert_int_equal(hip->id, 1);
    assert_true(hip->direction[0] == 1 && hip->direction[1] == 0 && hip->direction[2] == 0);
    assert_true(hip->length == 1.5);
    assert_int_equal(hip->n_dof, 0);
    assert_int_equal(hip->has_limits, 0);
    assert_int_equal(hip->parent, 0);
    assert_int_equal(hip->chan_offset, 6);

    const amcik_bone *leg = &sk.bones[2];
    assert_string_equal(leg->name, "leg");
    assert_int_equal(leg->id, 2);
    assert_true(leg->direction[0] == 0 && leg->direction[1] == -1 && leg->direction[2] == 0);
    assert_true(leg->length == 4);
    assert_true(leg->axis[0] == 0 && leg->axis[1] == 0 && leg->axis[2] == 20);
    assert_string_equal(leg->axis_order, "XYZ");
    assert_int_equal(leg->n_dof, 3);
    static const unsigned char leg_dof[] = {AMCIK_CH_RX, AMCIK_CH_RY, AMCIK_CH_RZ};
    assert_memory_equal(leg->dof, leg_dof, 3);
    assert_int_equal(leg->has_limits, 1);
    expect_limits(leg, 0, -160, 20);
    expect_limits(leg, 1, -70, 70);
    expect_limits(leg, 2, -60, 70);
    expect_limits(leg, 3, -HUGE_VAL, HUGE_VAL);
    assert_int_equal(leg->parent, 1);
    assert_int_equal(leg->chan_offset, 6);

    const amcik_bone *foot = &sk.bones[3];
    assert_string_equal(foot->name, "foot");
    assert_true(foot->direction[0] == 0.0943956 && foot->direction[1] == -0.25935 &&
                foot->direction[2] == 0.961159);
    assert_true(foot->length == 2.25);
    assert_true(foot->axis[0] == -90 && foot->axis[1] == 7.62852e-016 && foot->axis[2] == 20);
    assert_int_equal(foot->n_dof, 2);
    assert_int_equal(foot->dof[0], AMCIK_CH_RX);
    assert_int_equal(foot->dof[1], AMCIK_CH_RZ);
    expect_limits(foot, 0, -45, 90);
    expect_limits(foot, 1, -70, 20);
    assert_int_equal(foot->parent, 2);
    assert_int_equal(foot->chan_offset, 9);
    assert_int_equal(amcik_skeleton_find_bone(&sk, "foot"), 3);
    amcik_skeleton_release(&sk);
}

static void test_odd(void **state)
{
    (void)state;
    amcik_skeleton sk;
    warnings ws = {0};
    load_ok(&sk, amcik_test_data("odd.asf"), &ws);

    /* :namespace is known, bodymass and cofmass are the spec's; the
     * vendor keywords are kept, with a warning each. */
    assert_int_equal(ws.n, 3);
    assert_int_equal(ws.last[0].line, 12);
    assert_int_equal(ws.last[0].column, 2);
    assert_string_equal(ws.last[0].msg, "unknown ':units' keyword 'force' kept as it is");
    assert_string_equal(ws.last[0].context, "\tforce 9.81 N");
    assert_int_equal(ws.last[1].line, 24);
    assert_int_equal(ws.last[1].column, 4);
    assert_string_equal(ws.last[1].msg, "unknown ':root' keyword 'vendorroot' kept as it is");
    assert_int_equal(ws.last[2].line, 52);
    assert_int_equal(ws.last[2].column, 1);
    assert_string_equal(ws.last[2].msg, "unknown keyword ':future-keyword' skipped with its section");
    assert_string_equal(ws.last[2].path, amcik_test_data("odd.asf"));

    assert_string_equal(sk.name, "Odd Subject");
    assert_string_equal(sk.name_space, "ODD");
    assert_true(sk.mass == 70 && sk.length_unit == 1);
    assert_int_equal(sk.angle_rad, 1);
    assert_string_equal(sk.units_extra, "force 9.81 N\n");
    assert_string_equal(sk.documentation,
                        "Free text, first line.\n\n    Third line, indented, after a blank one.\n");

    const amcik_bone *root = &sk.bones[0];
    static const unsigned char root_dof[] = {AMCIK_CH_RX, AMCIK_CH_RY, AMCIK_CH_RZ,
                                             AMCIK_CH_TX, AMCIK_CH_TY, AMCIK_CH_TZ};
    assert_int_equal(root->n_dof, 6);
    assert_memory_equal(root->dof, root_dof, 6);
    assert_string_equal(root->axis_order, "ZYX");
    assert_true(root->axis[0] == 0.1 && root->axis[1] == 0.2 && root->axis[2] == 0.3);
    assert_true(sk.root_position[0] == 1 && sk.root_position[1] == -2 && sk.root_position[2] == 3.5);
    assert_string_equal(root->extra, "vendorroot yes\n");

    assert_int_equal(sk.n_bones, 3);
    const amcik_bone *spine = &sk.bones[1];
    assert_string_equal(spine->name, "spine");
    assert_int_equal(spine->id, 7);
    assert_true(spine->direction[0] == 0 && spine->direction[1] == 1 && spine->direction[2] == 0);
    assert_true(spine->length == 10);
    assert_true(spine->axis[0] == 0.5 && spine->axis[1] == -0.25 && spine->axis[2] == 0);
    assert_string_equal(spine->axis_order, "YZX");
    assert_int_equal(spine->n_dof, 3);
    assert_int_equal(spine->dof[0], AMCIK_CH_RZ);
    assert_int_equal(spine->dof[1], AMCIK_CH_TX);
    assert_int_equal(spine->dof[2], AMCIK_CH_L);
    assert_int_equal(spine->has_limits, 1);
    expect_limits(spine, 0, -HUGE_VAL, HUGE_VAL);
    expect_limits(spine, 1, -1.5, 2);
    expect_limits(spine, 2, 0, 1);
    assert_string_equal(spine->extra, "bodymass 3.5\ncofmass   0.5\n");
    assert_int_equal(spine->parent, 0);

    const amcik_bone *head = &sk.bones[2];
    assert_string_equal(head->name, "head");
    assert_int_equal(head->id, 2);   /* no id line: its position */
    assert_true(head->direction[2] == -2);
    assert_true(head->length == 0);
    assert_string_equal(head->axis_order, "XZY");
    assert_int_equal(head->n_dof, 1);
    assert_int_equal(head->dof[0], AMCIK_CH_RY);
    expect_limits(head, 0, -3.14159, 3.14159);
    assert_null(head->extra);
    assert_int_equal(head->parent, 1);
    assert_int_equal(sk.n_channels, 10);
    assert_int_equal(head->chan_offset, 9);

    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

/* The same file with CRLF line ends, and with a final line without any. */
static void test_crlf(void **state)
{
    (void)state;
    size_t len;
    char *lf = amcik_test_slurp(amcik_test_data("tiny.asf"), &len);
    char *crlf = malloc(2 * len + 1);
    assert_non_null(crlf);
    size_t n = 0;
    for (size_t i = 0; i < len; i++) {
        if (lf[i] == '\n')
            crlf[n++] = '\r';
        crlf[n++] = lf[i];
    }
    amcik_skeleton a, b, c;
    parse_ok(&a, lf, len, NULL);
    parse_ok(&b, crlf, n, NULL);
    parse_ok(&c, crlf, n - 2, NULL);   /* no final line end */
    same_skeleton(&a, &b);
    same_skeleton(&a, &c);
    amcik_skeleton_release(&a);
    amcik_skeleton_release(&b);
    amcik_skeleton_release(&c);
    free(lf);
    free(crlf);
}

static void test_byte_order_mark(void **state)
{
    (void)state;
    size_t len;
    char *text = amcik_test_slurp(amcik_test_data("tiny.asf"), &len);
    char *bom = malloc(len + 3);
    assert_non_null(bom);
    memcpy(bom, "\xEF\xBB\xBF", 3);
    memcpy(bom + 3, text, len);
    amcik_skeleton a, b;
    parse_ok(&a, text, len, NULL);
    parse_ok(&b, bom, len + 3, NULL);
    same_skeleton(&a, &b);
    amcik_skeleton_release(&a);
    amcik_skeleton_release(&b);
    free(text);
    free(bom);
}

static void test_crlf_error_column(void **state)
{
    (void)state;
    static const char text[] = ":root\r\n   order TX TY TQ\r\n";
    amcik_skeleton sk;
    amcik_error err;
    assert_int_equal(amcik_asf_parse(&sk, text, sizeof text - 1, "x.asf", NULL, NULL, &err),
                     AMCIK_E_DATA);
    assert_int_equal(err.line, 2);
    assert_int_equal(err.column, 16);
    assert_string_equal(err.context, "   order TX TY TQ");
    assert_string_equal(err.msg, "'TQ' is not a channel (expected tx, ty, tz, rx, ry, rz or l)");
    assert_int_equal(sk.n_bones, 0);   /* released on failure */
}

static void test_minimal(void **state)
{
    (void)state;
    static const char text[] = ":root\n:bonedata\n:hierarchy\n begin\n end";
    amcik_skeleton sk;
    parse_ok(&sk, text, sizeof text - 1, NULL);
    assert_int_equal(sk.n_bones, 1);
    assert_int_equal(sk.n_channels, 0);
    assert_null(sk.version);
    assert_null(sk.name);
    assert_true(sk.mass == 1 && sk.length_unit == 1);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

/* Text needs no NUL and is never read past len. */
static void test_not_nul_terminated(void **state)
{
    (void)state;
    size_t len;
    char *text = amcik_test_slurp(amcik_test_data("tiny.asf"), &len);
    char *exact = malloc(len);
    assert_non_null(exact);
    memcpy(exact, text, len);
    amcik_skeleton a, b;
    parse_ok(&a, text, len, NULL);
    parse_ok(&b, exact, len, NULL);
    same_skeleton(&a, &b);
    amcik_skeleton_release(&a);
    amcik_skeleton_release(&b);
    free(text);
    free(exact);
}

static void test_round_trip_tiny(void **state)
{
    (void)state;
    amcik_skeleton sk;
    load_ok(&sk, amcik_test_data("tiny.asf"), NULL);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

static void test_write_layout(void **state)
{
    (void)state;
    static const char text[] =
        ":units\n angle rad\n:root\n order rx TX\n axis yzx\n position 0.1 -0 1e-300\n"
        ":bonedata\n begin\n name a\n direction 0.30000000000000004 0 0\n length 2\n"
        " axis 0 0 0 xyz\n dof ry\n limits (-inf 1.5)\n end\n"
        ":hierarchy\n begin\n root a\n end\n";
    static const char expected[] =
        "# ASF skeleton written by amcik\n"
        ":units\n  mass 1\n  length 1\n  angle rad\n"
        ":root\n   order RX TX\n   axis YZX\n   position 0.1 -0 1e-300\n   orientation 0 0 0\n"
        ":bonedata\n  begin\n     id 1\n     name a\n     direction 0.30000000000000004 0 0\n"
        "     length 2\n     axis 0 0 0 XYZ\n     dof ry\n     limits (-inf 1.5)\n  end\n"
        ":hierarchy\n  begin\n    root a\n  end\n";
    amcik_skeleton sk;
    parse_ok(&sk, text, sizeof text - 1, NULL);
    size_t len;
    char *out = write_to_string(&sk, &len);
    assert_string_equal(out, expected);
    free(out);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

static void test_write_error(void **state)
{
    (void)state;
    FILE *fp = fopen("/dev/full", "w");
    if (!fp)
        skip();
    amcik_skeleton sk;
    load_ok(&sk, amcik_test_data("tiny.asf"), NULL);
    amcik_error err;
    assert_int_equal(amcik_asf_write(&sk, fp, &err), AMCIK_E_IO);
    fclose(fp);
    amcik_skeleton_release(&sk);
}

static void test_missing_file(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("no-such.asf"), NULL, NULL, &err),
                     AMCIK_E_IO);
    assert_int_equal(sk.n_bones, 0);
    amcik_skeleton_release(&sk);
}

static void scan_ok(const char *s, size_t consumed, double want)
{
    const char *stop;
    double v = 12345;
    int st = amcik_scan_double(s, s + strlen(s), &stop, &v);
    if (st != AMCIK_NUM_OK || (size_t)(stop - s) != consumed || memcmp(&v, &want, sizeof v) != 0) {
        print_error("'%s': status %d, consumed %d, value %.17g (want %zu, %.17g)\n", s, st,
                    (int)(stop - s), v, consumed, want);
        fail();
    }
}

static void scan_bad(const char *s, int status)
{
    const char *stop;
    double v = 12345;
    assert_int_equal(amcik_scan_double(s, s + strlen(s), &stop, &v), status);
    assert_true(v == 12345);
}

static void test_scan_double(void **state)
{
    (void)state;
    scan_ok("0", 1, 0.0);
    scan_ok("-0", 2, -0.0);
    scan_ok("+1.5", 4, 1.5);
    scan_ok("5.", 2, 5.0);
    scan_ok(".25", 3, 0.25);
    scan_ok("-6.12195e-015", 13, -6.12195e-15);
    scan_ok("1E+3", 4, 1000.0);
    scan_ok("0.1", 3, 0.1);
    scan_ok("1.5x", 3, 1.5);   /* the caller rejects the 'x' */
    scan_ok("1e", 1, 1.0);     /* "e" without digits is not an exponent */
    scan_ok("2e+", 1, 2.0);
    scan_ok("1.2.3", 3, 1.2);
    scan_ok("007", 3, 7.0);
    scan_ok("0e999999999999", 14, 0.0);
    scan_ok("1e-400", 6, 0.0);   /* underflow: the nearest double */
    scan_ok("4.9406564584124654e-324", 23, 4.9406564584124654e-324);
    scan_ok("123456789012345678901234567890", 30, 123456789012345678901234567890.0);
    scan_ok("9007199254740993", 16, 9007199254740992.0);   /* 2^53 + 1 rounds to even */
    scan_ok("1.7976931348623157e308", 22, 1.7976931348623157e308);
    scan_bad("", AMCIK_NUM_SYNTAX);
    scan_bad("-", AMCIK_NUM_SYNTAX);
    scan_bad(".", AMCIK_NUM_SYNTAX);
    scan_bad("e5", AMCIK_NUM_SYNTAX);
    scan_bad("nan", AMCIK_NUM_SYNTAX);
    scan_bad("inf", AMCIK_NUM_SYNTAX);
    scan_bad("-infinity", AMCIK_NUM_SYNTAX);
    scan_bad(" 1", AMCIK_NUM_SYNTAX);
    scan_ok("0x10", 1, 0.0);   /* no hex: "x10" is left to the caller */
    scan_bad("1e309", AMCIK_NUM_RANGE);
    scan_bad("-1.8e308", AMCIK_NUM_RANGE);
    char longnum[AMCIK_NUM_LEN_MAX + 8];
    memset(longnum, '1', sizeof longnum - 1);
    longnum[sizeof longnum - 1] = '\0';
    scan_bad(longnum, AMCIK_NUM_LONG);
    /* Long but on the fast path: leading zeros do not count. */
    memset(longnum, '0', sizeof longnum - 1);
    longnum[sizeof longnum - 2] = '5';
    scan_ok(longnum, sizeof longnum - 1, 5.0);
    /* The end bound is respected: "12" of "123". */
    const char *stop;
    double v;
    assert_int_equal(amcik_scan_double("123", "123" + 2, &stop, &v), AMCIK_NUM_OK);
    assert_true(v == 12.0);
}

static void test_real_skeletons(void **state)
{
    (void)state;
    if (!amcik_test_shared(real_asf[0])) {
        print_message("skipping: ../shared/mocap is absent\n");
        skip();
    }
    struct {
        const char *lfemur_len, *rthumb_len, *rthumb_axis2, *name, *name_space;
    } want[] = {
        {"7.03469", "0.865083", "-2.19363e-014", "VICON", NULL},
        {"7.28989", "0.713662", "-2.85299e-015", "Michael Jackson", "MJACKSON"},
        {"6.57749", "0.944599", "-2.85299e-015", "Modern Dance", "MODERNDANCE"},
        {"6.92462", "0.718216", "6.68868e-015", "Walk Skeleton", "WALK"},
    };
    for (size_t i = 0; i < sizeof real_asf / sizeof real_asf[0]; i++) {
        amcik_skeleton sk;
        warnings ws = {0};
        load_ok(&sk, amcik_test_shared(real_asf[i]), &ws);
        assert_int_equal(ws.n, 0);   /* :namespace is known */
        if (want[i].name_space)
            assert_string_equal(sk.name_space, want[i].name_space);
        else
            assert_null(sk.name_space);
        assert_string_equal(sk.name, want[i].name);
        assert_string_equal(sk.version, "1.10");
        assert_int_equal(sk.n_bones, 31);
        assert_int_equal(sk.n_channels, 62);
        assert_true(sk.length_unit == 0.45 && sk.mass == 1.0 && sk.angle_rad == 0);
        assert_string_equal(sk.documentation,
                            "   .ast/.asf automatically generated from VICON data using\n"
                            "   VICON BodyBuilder and BodyLanguage model FoxedUp or BRILLIANT.MOD\n");
        int lf = amcik_skeleton_find_bone(&sk, "lfemur");
        assert_int_equal(lf, 2);
        const amcik_bone *b = &sk.bones[lf];
        assert_int_equal(b->id, 2);
        assert_true(b->length == strtod(want[i].lfemur_len, NULL));
        assert_true(b->direction[0] == 0.34202 && b->direction[1] == -0.939693 &&
                    b->direction[2] == 0);
        assert_true(b->axis[0] == 0 && b->axis[1] == 0 && b->axis[2] == 20);
        assert_int_equal(b->n_dof, 3);
        expect_limits(b, 0, -160, 20);
        expect_limits(b, 1, -70, 70);
        expect_limits(b, 2, -60, 70);
        assert_int_equal(b->parent, amcik_skeleton_find_bone(&sk, "lhipjoint"));
        int rt = amcik_skeleton_find_bone(&sk, "rthumb");
        assert_int_equal(rt, 30);
        assert_true(sk.bones[rt].length == strtod(want[i].rthumb_len, NULL));
        assert_true(sk.bones[rt].axis[0] == -90 && sk.bones[rt].axis[1] == -45 &&
                    sk.bones[rt].axis[2] == strtod(want[i].rthumb_axis2, NULL));
        assert_int_equal(sk.bones[rt].parent, amcik_skeleton_find_bone(&sk, "rwrist"));
        assert_int_equal(sk.bones[amcik_skeleton_find_bone(&sk, "lhipjoint")].n_dof, 0);
        assert_int_equal(sk.bones[0].n_dof, 6);
        check_round_trip(&sk);
        amcik_skeleton_release(&sk);
    }
}

/* Every .asf under ../shared/mocap/cmu, found by listing. */
static void test_every_real_skeleton(void **state)
{
    (void)state;
    if (!amcik_test_shared("cmu")) {
        print_message("skipping: ../shared/mocap is absent\n");
        skip();
    }
    char root[512];
    snprintf(root, sizeof root, "%.300s", amcik_test_shared("cmu"));
    DIR *top = opendir(root);
    assert_non_null(top);
    int n = 0;
    for (struct dirent *d; (d = readdir(top)) != NULL;) {
        char dir[600];
        snprintf(dir, sizeof dir, "%.300s/%.200s", root, d->d_name);
        DIR *sub = d->d_name[0] == '.' ? NULL : opendir(dir);
        for (struct dirent *e; sub && (e = readdir(sub)) != NULL;) {
            size_t len = strlen(e->d_name);
            if (len < 5 || strcmp(e->d_name + len - 4, ".asf") != 0)
                continue;
            char path[1024];
            snprintf(path, sizeof path, "%s/%.200s", dir, e->d_name);
            amcik_skeleton sk;
            load_ok(&sk, path, NULL);
            assert_int_equal(sk.n_bones, 31);
            assert_int_equal(sk.n_channels, 62);
            assert_string_equal(sk.bones[0].name, "root");
            check_round_trip(&sk);
            amcik_skeleton_release(&sk);
            n++;
        }
        if (sub)
            closedir(sub);
    }
    closedir(top);
    print_message("%d real skeletons read and written back\n", n);
    assert_true(n >= 4);
}

/* A one-bone skeleton whose bone block holds the given lines. */
static void parse_bone(amcik_skeleton *sk, const char *lines, warnings *ws)
{
    char text[2048];
    int n = snprintf(text, sizeof text,
                     ":root\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 1\n"
                     "%s  end\n:hierarchy\n  begin\n    root a\n  end\n", lines);
    parse_ok(sk, text, (size_t)n, ws);
}

/* Limits as other writers spell them (Vicon, HDM05, by hand): parentheses
 * and commas separate, also glued to the keyword and to each other. */
static void test_limits_spellings(void **state)
{
    (void)state;
    static const char *const two[] = {
        "    dof rx rz\n    limits(-160 20)\n           (-70 70)\n",
        "    dof rx rz\n    limits (-160,20)(-70,70)\n",
        "    dof rx rz\n    limits(-160,20),(-70,70)\n",
        "    dof rx rz\n    LIMITS(-160 20) (-70 70)\n",
        "    dof rx rz\n    limits,(-160, 20)\n    ,(-70, 70)\n",
        "    dof rx rz\n    limits (-160 20) # the knee\n           (-70 70) # and the twist\n",
        "    dof rx rz\n    limits -160 20 -70 70\n",
    };
    for (size_t i = 0; i < sizeof two / sizeof two[0]; i++) {
        amcik_skeleton sk;
        warnings ws = {0};
        parse_bone(&sk, two[i], &ws);
        assert_int_equal(ws.n, 0);
        const amcik_bone *a = &sk.bones[1];
        assert_int_equal(a->has_limits, 1);
        expect_limits(a, 0, -160, 20);
        expect_limits(a, 1, -70, 70);
        assert_null(a->extra);   /* nothing of the line was kept aside */
        amcik_skeleton_release(&sk);
    }
    amcik_skeleton sk;
    parse_bone(&sk, "    dof ry\n    limits(-inf,inf)\n", NULL);
    expect_limits(&sk.bones[1], 0, -HUGE_VAL, HUGE_VAL);
    amcik_skeleton_release(&sk);
    /* An empty limits on a bone without dof is no limits (and so writes back). */
    parse_bone(&sk, "    limits\n", NULL);
    assert_int_equal(sk.bones[1].has_limits, 0);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

/* A '#' that starts a token is a comment, after values too. */
static void test_comments_after_values(void **state)
{
    (void)state;
    static const char text[] =
        ":version 1.10 # Acclaim\n:name Hand Made # by me\n:units\n  mass 2 # kg\n"
        "  length 0.5 # m\n  angle rad # radians\n:root\n  order TX TY TZ RX RY RZ # six\n"
        "  axis XYZ # order\n  position 1 2 3 # start\n  orientation 0 0 0 #\n:bonedata\n"
        "  begin # a bone\n    id 4 # its id\n    name a#b # a name with '#' inside\n"
        "    direction 0 -1 0 # down\n    length 2.5 # long\n    axis 0 0 0 XZY # axes\n"
        "    dof rx rz # two\n    limits (-1 1) (-2 2) # range\n  end # done\n"
        ":hierarchy # links\n  begin\n    root a#b # one child\n  end # over\n";
    amcik_skeleton sk;
    warnings ws = {0};
    parse_ok(&sk, text, sizeof text - 1, &ws);
    assert_int_equal(ws.n, 0);
    assert_string_equal(sk.version, "1.10");
    assert_string_equal(sk.name, "Hand Made");
    assert_true(sk.mass == 2 && sk.length_unit == 0.5 && sk.angle_rad == 1);
    assert_true(sk.root_position[2] == 3);
    const amcik_bone *a = &sk.bones[1];
    assert_string_equal(a->name, "a#b");
    assert_int_equal(a->id, 4);
    assert_true(a->length == 2.5 && a->direction[1] == -1);
    assert_string_equal(a->axis_order, "XZY");
    assert_int_equal(a->n_dof, 2);
    expect_limits(a, 1, -2, 2);
    assert_int_equal(a->parent, 0);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

/* Every line the reader keeps without understanding it is a warning with
 * its line and column; the Acclaim spec's bodymass and cofmass are not. */
static void test_unknown_lines_warn(void **state)
{
    (void)state;
    amcik_skeleton sk;
    warnings ws = {0};
    parse_bone(&sk, "    bodymass 2\n    cofmass 0.5\n    vicon-colour red\n    limits[1 2]\n", &ws);
    assert_int_equal(ws.n, 2);
    assert_string_equal(ws.last[0].msg, "unknown bone keyword 'vicon-colour' kept as it is");
    assert_string_equal(ws.last[0].path, "mem.asf");
    assert_int_equal(ws.last[0].line, 9);
    assert_int_equal(ws.last[0].column, 5);
    assert_string_equal(ws.last[1].msg, "unknown bone keyword 'limits[1' kept as it is");
    assert_int_equal(ws.last[1].line, 10);
    assert_string_equal(sk.bones[1].extra, "bodymass 2\ncofmass 0.5\nvicon-colour red\nlimits[1 2]\n");
    amcik_skeleton_release(&sk);
}

/* :namespace (every CMU skeleton has one) is read, kept and written back. */
static void test_namespace(void **state)
{
    (void)state;
    static const char text[] = "\xEF\xBB\xBF:name N\n:namespace WALK\n:root\n:bonedata\n"
                               ":hierarchy\n begin\n end\n";
    amcik_skeleton sk;
    warnings ws = {0};
    parse_ok(&sk, text, sizeof text - 1, &ws);
    assert_int_equal(ws.n, 0);
    assert_string_equal(sk.name_space, "WALK");
    size_t len;
    char *out = write_to_string(&sk, &len);
    assert_non_null(strstr(out, "\n:name N\n:namespace WALK\n"));
    free(out);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

/* What an outside fuzzing campaign found the writer could not give back:
 * documentation that starts with ':' (on the keyword's line) or whose line
 * ends in a bare CR. */
static void test_documentation_round_trip(void **state)
{
    (void)state;
    static const char colon[] = ":documentation :name is not a section here\nsecond\n"
                                ":root\n:bonedata\n:hierarchy\n begin\n end\n";
    amcik_skeleton sk;
    parse_ok(&sk, colon, sizeof colon - 1, NULL);
    assert_string_equal(sk.documentation, ":name is not a section here\nsecond\n");
    assert_null(sk.name);
    size_t len;
    char *out = write_to_string(&sk, &len);
    assert_non_null(strstr(out, "\n:documentation :name is not a section here\nsecond\n"));
    free(out);
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
    static const char cr[] = ":documentation\nends in CR\r\r\nnext\r\n:root\n:bonedata\n"
                             ":hierarchy\n begin\n end\n";
    parse_ok(&sk, cr, sizeof cr - 1, NULL);
    assert_string_equal(sk.documentation, "ends in CR\nnext\n");
    check_round_trip(&sk);
    amcik_skeleton_release(&sk);
}

/* A 65,535-bone chain (the most bones a skeleton has) reads, and the rest
 * pose is derived in one pass: the end of the chain is 65,534 below. */
static void test_long_chain(void **state)
{
    (void)state;
    enum { N = 65534 };
    size_t cap = (size_t)N * 100 + 256, n = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    n += (size_t)snprintf(text + n, cap - n, ":root\n:bonedata\n");
    for (int i = 1; i <= N; i++)
        n += (size_t)snprintf(text + n, cap - n,
                              " begin\n name b%d\n direction 0 -1 0\n length 1\n dof rx\n end\n", i);
    n += (size_t)snprintf(text + n, cap - n, ":hierarchy\n begin\n root b1\n");
    for (int i = 1; i < N; i++)
        n += (size_t)snprintf(text + n, cap - n, " b%d b%d\n", i, i + 1);
    n += (size_t)snprintf(text + n, cap - n, " end\n");
    amcik_skeleton sk;
    parse_ok(&sk, text, n, NULL);
    assert_int_equal(sk.n_bones, N + 1);
    assert_true(sk.bones[N].rest_end[1] == -(double)N);
    free(text);
    amcik_skeleton_release(&sk);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_limits_spellings),
        cmocka_unit_test(test_comments_after_values),
        cmocka_unit_test(test_unknown_lines_warn),
        cmocka_unit_test(test_namespace),
        cmocka_unit_test(test_documentation_round_trip),
        cmocka_unit_test(test_long_chain),
        cmocka_unit_test(test_tiny),
        cmocka_unit_test(test_odd),
        cmocka_unit_test(test_crlf),
        cmocka_unit_test(test_byte_order_mark),
        cmocka_unit_test(test_crlf_error_column),
        cmocka_unit_test(test_minimal),
        cmocka_unit_test(test_not_nul_terminated),
        cmocka_unit_test(test_round_trip_tiny),
        cmocka_unit_test(test_write_layout),
        cmocka_unit_test(test_write_error),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_scan_double),
        cmocka_unit_test(test_real_skeletons),
        cmocka_unit_test(test_every_real_skeleton),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
