/*
 * test_error.c - error records (filling, formatting, context) and the "did
 * you mean" search: transpositions count as one edit, case-insensitive
 * matches come first, and a name too far from every candidate gets none.
 */
#include "helpers.h"

#include <stdio.h>
#include <string.h>

#include "amcik/error.h"

/* The 31 bones of the CMU skeleton, in ASF order. */
static const char *const cmu[] = {
    "root",      "lhipjoint", "lfemur",    "ltibia",    "lfoot",     "ltoes",     "rhipjoint",
    "rfemur",    "rtibia",    "rfoot",     "rtoes",     "lowerback", "upperback", "thorax",
    "lowerneck", "upperneck", "head",      "lclavicle", "lhumerus",  "lradius",   "lwrist",
    "lhand",     "lfingers",  "lthumb",    "rclavicle", "rhumerus",  "rradius",   "rwrist",
    "rhand",     "rfingers",  "rthumb",
};
#define N_CMU (sizeof cmu / sizeof cmu[0])

static const char *const commands[] = {"info", "fk", "cat", "check", "solve", "diff",
                                       "contacts", "asf", "help"};

static const char *const solve_options[] = {
    "skeleton", "motion", "script", "output", "stats", "summary", "threads", "frames",
    "precision", "strict", "to", "contacts", "quiet", "help",
};

static void expect(const char *const *names, size_t n, const char *name, const char *want)
{
    const char *got = amcik_nearest_of(name, names, n);
    if (!want && got)
        fail_msg("'%s' suggested '%s', expected nothing", name, got);
    if (want && (!got || strcmp(got, want) != 0))
        fail_msg("'%s' suggested '%s', expected '%s'", name, got ? got : "(nothing)", want);
}

static void test_issue_cases(void **state)
{
    (void)state;
    expect(cmu, N_CMU, "rhnad", "rhand");   /* a swap, not 'head' at two edits */
    expect(cmu, N_CMU, "LThumb", "lthumb"); /* case only */
    expect(commands, 9, "slove", "solve");
    expect(solve_options, 14, "thread", "threads");
}

static void test_bones(void **state)
{
    (void)state;
    expect(cmu, N_CMU, "lfemor", "lfemur");
    expect(cmu, N_CMU, "lfmeur", "lfemur");
    expect(cmu, N_CMU, "RFOOT", "rfoot");
    expect(cmu, N_CMU, "Rfoto", "rfoot");
    expect(cmu, N_CMU, "ltoe", "ltoes");
    expect(cmu, N_CMU, "lhumreus", "lhumerus");
    expect(cmu, N_CMU, "thoarx", "thorax");
    expect(cmu, N_CMU, "haed", "head");
    expect(cmu, N_CMU, "rot", "root");
    expect(cmu, N_CMU, "pelvis", NULL);
    expect(cmu, N_CMU, "spine", NULL);
    expect(cmu, N_CMU, "", NULL);
}

static void test_commands_and_options(void **state)
{
    (void)state;
    expect(commands, 9, "ifno", "info");
    expect(commands, 9, "kf", "fk");
    expect(commands, 9, "SOLVE", "solve");
    expect(commands, 9, "contact", "contacts");
    expect(commands, 9, "dif", "diff");
    expect(commands, 9, "frobnicate", NULL);
    expect(commands, 9, "xy", NULL);   /* two edits in two letters: anything */
    expect(solve_options, 14, "sumary", "summary");
    expect(solve_options, 14, "stat", "stats");
    expect(solve_options, 14, "presicion", "precision");
    expect(solve_options, 14, "quite", "quiet");
    expect(solve_options, 14, "too", "to");
    expect(solve_options, 14, "verbose", NULL);
}

static void test_ties_and_case(void **state)
{
    (void)state;
    /* Equal with case ignored: the one with fewer case changes wins. */
    static const char *const two[] = {"LFoot", "lfoot"};
    expect(two, 2, "lfot", "lfoot");
    expect(two, 2, "LFot", "LFoot");
    /* Equal in every way: the first. */
    static const char *const tie[] = {"lhand", "rhand"};
    expect(tie, 2, "hand", "lhand");
    /* NULL entries are skipped. */
    static const char *const holes[] = {NULL, "threads", NULL};
    expect(holes, 3, "thraeds", "threads");
}

static void test_strided_search(void **state)
{
    (void)state;
    struct {
        int id;
        char name[16];
    } bones[] = {{1, "lfemur"}, {2, "rfemur"}, {3, "rhand"}};
    const char *got = amcik_nearest_name("rhnad", bones[0].name, 3, sizeof bones[0]);
    assert_ptr_equal(got, bones[2].name);
    assert_null(amcik_nearest_name("xyzzy", bones[0].name, 3, sizeof bones[0]));
    assert_null(amcik_nearest_name("rhand", bones[0].name, 0, sizeof bones[0]));
}

static void test_long_names_never_match(void **state)
{
    (void)state;
    char a[200], b[200];
    memset(a, 'a', 150);
    a[150] = '\0';
    memcpy(b, a, sizeof a);
    b[0] = 'b';
    const char *names[] = {b};
    assert_null(amcik_nearest_of(a, names, 1));
    a[100] = '\0';
    b[100] = '\0';
    assert_ptr_equal(amcik_nearest_of(a, names, 1), b);
}

static void test_fail_and_format(void **state)
{
    (void)state;
    amcik_error err;
    char buf[512];
    assert_int_equal(amcik_fail(&err, AMCIK_E_DATA, "walk.amc", 12, 7, "bone '%s' has %d values",
                                "lfemur", 2),
                     AMCIK_E_DATA);
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "walk.amc:12:7: bone 'lfemur' has 2 values");
    amcik_fail(&err, AMCIK_E_IO, "out/x.csv", 0, 0, "write error: %s", "No space left on device");
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "out/x.csv: write error: No space left on device");
    amcik_fail(&err, AMCIK_E_DATA, "s.yaml", 3, 0, "x");
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "s.yaml:3: x");
    amcik_fail(&err, AMCIK_E_ARG, NULL, 0, 0, "plain");
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "plain");
    assert_int_equal(amcik_fail(NULL, AMCIK_E_NOMEM, NULL, 0, 0, "ignored"), AMCIK_E_NOMEM);
    amcik_error_set_context(&err, "root 1 2 3\r\nnext", 16);
    assert_string_equal(err.context, "root 1 2 3");
    amcik_error_clear(&err);
    assert_int_equal(err.code, AMCIK_OK);
    assert_string_equal(err.msg, "");
}

static void test_show(void **state)
{
    (void)state;
    assert_string_equal(amcik_show("lfemur 1 2", 6).s, "lfemur");
    char longname[100];
    memset(longname, 'x', sizeof longname);
    amcik_shown s = amcik_show(longname, sizeof longname);
    assert_int_equal(strlen(s.s), 47);
    assert_string_equal(s.s + 44, "...");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_issue_cases),
        cmocka_unit_test(test_bones),
        cmocka_unit_test(test_commands_and_options),
        cmocka_unit_test(test_ties_and_case),
        cmocka_unit_test(test_strided_search),
        cmocka_unit_test(test_long_names_never_match),
        cmocka_unit_test(test_fail_and_format),
        cmocka_unit_test(test_show),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
