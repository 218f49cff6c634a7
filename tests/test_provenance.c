/*
 * test_provenance.c - how written files name their inputs
 * (provenance.h): file names by default, absolute paths, none, standard
 * input, paths that do not exist, buffers too small.
 */
#define _XOPEN_SOURCE 700   /* realpath() */
#include "helpers.h"
#include "amcik/provenance.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void test_name(void **state)
{
    (void)state;
    char buf[256];
    static const struct { const char *path, *want; } rows[] = {
        {"walk.amc", "walk.amc"},         {"motions/walk.amc", "walk.amc"},
        {"/a/b/c/walk.amc", "walk.amc"},  {"../x/y.asf", "y.asf"},
        {"dir/", "dir"},                  {"-", "-"},
        {"a//b", "b"},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        amcik_provenance_name(buf, sizeof buf, rows[i].path, AMCIK_PROVENANCE_NAME);
        assert_string_equal(buf, rows[i].want);
    }
    amcik_provenance_name(buf, sizeof buf, "motions/walk.amc", AMCIK_PROVENANCE_NONE);
    assert_string_equal(buf, "");
    amcik_provenance_name(buf, sizeof buf, NULL, AMCIK_PROVENANCE_NAME);
    assert_string_equal(buf, "");
    amcik_provenance_name(buf, 5, "dir/walk.amc", AMCIK_PROVENANCE_NAME);
    assert_string_equal(buf, "walk");   /* cut to fit, NUL-terminated */
    assert_string_equal(amcik_provenance_names[AMCIK_PROVENANCE_FULL], "full");
}

static void test_full(void **state)
{
    (void)state;
    char buf[PATH_MAX + 64], cwd[PATH_MAX], want[PATH_MAX + 64];
    assert_non_null(getcwd(cwd, sizeof cwd));
    /* An existing path: resolved. */
    const char *walk = amcik_test_data("../../motions/walk.amc");
    amcik_provenance_name(buf, sizeof buf, walk, AMCIK_PROVENANCE_FULL);
    char *real = realpath(walk, NULL);
    assert_non_null(real);
    assert_string_equal(buf, real);
    assert_true(buf[0] == '/' && !strstr(buf, "/../") && !strstr(buf, "/./"));
    assert_string_equal(buf + strlen(buf) - strlen("/motions/walk.amc"), "/motions/walk.amc");
    free(real);
    /* A path that does not exist: joined to the current directory. */
    amcik_provenance_name(buf, sizeof buf, "no/such.amc", AMCIK_PROVENANCE_FULL);
    snprintf(want, sizeof want, "%s/no/such.amc", cwd);
    assert_string_equal(buf, want);
    amcik_provenance_name(buf, sizeof buf, "/no/such.amc", AMCIK_PROVENANCE_FULL);
    assert_string_equal(buf, "/no/such.amc");
    amcik_provenance_name(buf, sizeof buf, "-", AMCIK_PROVENANCE_FULL);
    assert_string_equal(buf, "-");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_name),
        cmocka_unit_test(test_full),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
