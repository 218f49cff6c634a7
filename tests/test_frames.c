/*
 * test_frames.c - frame selections: the text form, its errors (exact
 * message and column), appending, copying and membership.
 */
#include "helpers.h"

#include <stdio.h>
#include <string.h>

#include "amcik/frames.h"

static void assert_ranges(const amcik_frameset *fs, const long (*want)[3], int n)
{
    assert_int_equal(fs->all, 0);
    assert_int_equal(fs->n, n);
    for (int i = 0; i < n; i++) {
        assert_int_equal(fs->ranges[i].first, want[i][0]);
        assert_int_equal(fs->ranges[i].last, want[i][1]);
        assert_int_equal(fs->ranges[i].column, want[i][2]);
        assert_int_equal(fs->ranges[i].line, 3);
    }
}

static void parse_ok(const char *text, const long (*want)[3], int n)
{
    amcik_frameset fs;
    amcik_error err;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, text, "s.yaml", 3, 10, &err), AMCIK_OK);
    assert_ranges(&fs, want, n);
    amcik_frameset_release(&fs);
}

static void test_init_is_empty(void **state)
{
    (void)state;
    amcik_frameset fs;
    amcik_frameset_init(&fs);
    assert_int_equal(fs.all, 0);
    assert_int_equal(fs.n, 0);
    assert_null(fs.ranges);
    assert_false(amcik_frameset_contains(&fs, 1));
    amcik_frameset_release(&fs);
    amcik_frameset_release(&fs);   /* idempotent */
    amcik_frameset_release(NULL);
}

static void test_parse_all(void **state)
{
    (void)state;
    const char *texts[] = {"all", "  all ", "\tall"};
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        amcik_frameset fs;
        amcik_error err;
        amcik_frameset_init(&fs);
        assert_int_equal(amcik_frameset_parse(&fs, texts[i], "s", 1, 1, &err), AMCIK_OK);
        assert_int_equal(fs.all, 1);
        assert_int_equal(fs.n, 0);
        assert_true(amcik_frameset_contains(&fs, 0));
        assert_true(amcik_frameset_contains(&fs, 123456));
        /* "all" twice is still all. */
        assert_int_equal(amcik_frameset_parse(&fs, "all", "s", 1, 1, &err), AMCIK_OK);
        assert_int_equal(fs.all, 1);
        amcik_frameset_release(&fs);
    }
}

static void test_parse_single(void **state)
{
    (void)state;
    static const long want[][3] = {{7, 7, 10}};
    parse_ok("7", want, 1);
    static const long want0[][3] = {{0, 0, 12}};
    parse_ok("  0  ", want0, 1);
}

static void test_parse_list(void **state)
{
    (void)state;
    static const long want[][3] = {{1, 1, 10}, {5, 5, 12}, {10, 20, 14}};
    parse_ok("1,5,10-20", want, 3);
}

static void test_parse_spaces(void **state)
{
    (void)state;
    /* Columns point at each item's first digit. */
    static const long want[][3] = {{1, 1, 11}, {5, 5, 15}, {10, 20, 19}};
    parse_ok(" 1 , 5 , 10 -\t20 ", want, 3);
    static const long want2[][3] = {{212, 260, 10}};
    parse_ok("212-260", want2, 1);
    static const long want3[][3] = {{3, 3, 10}, {1, 2, 12}};
    parse_ok("3,1-2", want3, 2);   /* kept in the order written */
}

static void test_parse_max(void **state)
{
    (void)state;
    static const long want[][3] = {{0, AMCIK_FRAME_MAX, 10}};
    parse_ok("0-999999999", want, 1);
}

struct bad {
    const char *text;
    long column;      /* given column 10; 0 means "given column 0" */
    const char *msg;
};

static const struct bad bad_rows[] = {
    {"x", 10, "expected a frame number or range like '10-20', found 'x'"},
    {"1,x,3", 12, "expected a frame number or range like '10-20', found 'x'"},
    {"1, 2 3", 13, "expected a frame number or range like '10-20', found '2 3'"},
    {"10-", 10, "expected a frame number or range like '10-20', found '10-'"},
    {"-5", 10, "expected a frame number or range like '10-20', found '-5'"},
    {"1-2-3", 10, "expected a frame number or range like '10-20', found '1-2-3'"},
    {"1.5", 10, "expected a frame number or range like '10-20', found '1.5'"},
    {"", 10, "expected a frame number or range like '10-20', found nothing"},
    {"   ", 13, "expected a frame number or range like '10-20', found nothing"},
    {"1,,2", 12, "expected a frame number or range like '10-20', found nothing"},
    {"1,2,", 14, "expected a frame number or range like '10-20', found nothing"},
    {"20-10", 10, "frame range '20-10' ends before it starts"},
    {"5, 30 - 7", 13, "frame range '30 - 7' ends before it starts"},
    {"1000000000", 10, "frame numbers must be at most 999999999, found '1000000000'"},
    {"1-99999999999999999999999", 10,
     "frame numbers must be at most 999999999, found '1-99999999999999999999999'"},
    {"1,all", 12, "'all' cannot be combined with frame numbers"},
    {"all,1", 10, "'all' cannot be combined with frame numbers"},
    {"x", 0, "expected a frame number or range like '10-20', found 'x'"},
};

static void test_parse_errors(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof bad_rows / sizeof bad_rows[0]; i++) {
        const struct bad *b = &bad_rows[i];
        amcik_frameset fs;
        amcik_error err;
        amcik_frameset_init(&fs);
        assert_int_equal(amcik_frameset_add(&fs, 1, 2, 1, 1, &err), AMCIK_OK);
        int rc = amcik_frameset_parse(&fs, b->text, "s.yaml", 4, b->column ? 10 : 0, &err);
        if (rc != AMCIK_E_DATA || strcmp(err.msg, b->msg) != 0 || err.column != b->column) {
            print_error("row %zu '%s': rc %d, column %ld, msg '%s'\n", i, b->text, rc,
                        err.column, err.msg);
            fail();
        }
        assert_string_equal(err.path, "s.yaml");
        assert_int_equal(err.line, 4);
        /* Unchanged on failure: the range added before is all there is. */
        assert_int_equal(fs.n, 1);
        assert_int_equal(fs.all, 0);
        amcik_frameset_release(&fs);
    }
}

static void test_error_format(void **state)
{
    (void)state;
    amcik_frameset fs;
    amcik_error err;
    char buf[512];
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "1, 5-x", "walk.yaml", 7, 12, &err), AMCIK_E_DATA);
    amcik_error_format(&err, buf, sizeof buf);
    assert_string_equal(buf, "walk.yaml:7:15: expected a frame number or range like '10-20', "
                             "found '5-x'");
    assert_int_equal(fs.n, 0);
    amcik_frameset_release(&fs);
}

static void test_all_then_numbers(void **state)
{
    (void)state;
    amcik_frameset fs;
    amcik_error err;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "all", "s", 2, 5, &err), AMCIK_OK);
    assert_int_equal(amcik_frameset_parse(&fs, " 3", "s", 2, 5, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "'all' cannot be combined with frame numbers");
    assert_int_equal(err.column, 6);
    assert_int_equal(fs.all, 1);
    assert_int_equal(fs.n, 0);
    amcik_frameset_release(&fs);

    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "3", "s", 2, 5, &err), AMCIK_OK);
    assert_int_equal(amcik_frameset_parse(&fs, "all", "s", 2, 5, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "'all' cannot be combined with frame numbers");
    assert_int_equal(fs.all, 0);
    assert_int_equal(fs.n, 1);
    amcik_frameset_release(&fs);
}

static void test_append_across_calls(void **state)
{
    (void)state;
    amcik_frameset fs;
    amcik_error err;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "1-3", "s", 1, 1, &err), AMCIK_OK);
    assert_int_equal(amcik_frameset_parse(&fs, "9", "s", 2, 4, &err), AMCIK_OK);
    assert_int_equal(fs.n, 2);
    assert_int_equal(fs.ranges[1].first, 9);
    assert_int_equal(fs.ranges[1].line, 2);
    assert_int_equal(fs.ranges[1].column, 4);
    amcik_frameset_release(&fs);
}

static void test_add(void **state)
{
    (void)state;
    amcik_frameset fs;
    amcik_error err;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_add(&fs, 5, 5, 0, 0, &err), AMCIK_OK);
    assert_int_equal(amcik_frameset_add(&fs, 7, 9, 3, 8, &err), AMCIK_OK);
    assert_int_equal(fs.n, 2);
    assert_int_equal(fs.ranges[1].line, 3);
    assert_int_equal(fs.ranges[1].column, 8);
    assert_int_equal(amcik_frameset_add(&fs, 9, 7, 0, 0, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "invalid frame range 9-7");
    assert_int_equal(amcik_frameset_add(&fs, -1, 7, 0, 0, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "invalid frame range -1-7");
    assert_int_equal(fs.n, 2);
    amcik_frameset_release(&fs);
}

static void test_contains(void **state)
{
    (void)state;
    amcik_frameset fs;
    amcik_error err;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "1,5,10-20", "s", 1, 1, &err), AMCIK_OK);
    static const struct { long num; int in; } rows[] = {
        {0, 0}, {1, 1}, {2, 0}, {4, 0}, {5, 1}, {6, 0}, {9, 0},
        {10, 1}, {15, 1}, {20, 1}, {21, 0}, {-1, 0},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        if (amcik_frameset_contains(&fs, rows[i].num) != rows[i].in) {
            print_error("contains(%ld) should be %d\n", rows[i].num, rows[i].in);
            fail();
        }
    amcik_frameset_release(&fs);
}

static void test_copy(void **state)
{
    (void)state;
    amcik_frameset a, b;
    amcik_error err;
    amcik_frameset_init(&a);
    assert_int_equal(amcik_frameset_parse(&a, "1,5,10-20", "s", 2, 3, &err), AMCIK_OK);
    assert_int_equal(amcik_frameset_copy(&b, &a, &err), AMCIK_OK);
    amcik_frameset_release(&a);
    static const long want[][3] = {{1, 1, 3}, {5, 5, 5}, {10, 20, 7}};
    assert_int_equal(b.n, 3);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(b.ranges[i].first, want[i][0]);
        assert_int_equal(b.ranges[i].last, want[i][1]);
        assert_int_equal(b.ranges[i].column, want[i][2]);
    }
    amcik_frameset_release(&b);

    amcik_frameset_init(&a);
    a.all = 1;
    assert_int_equal(amcik_frameset_copy(&b, &a, &err), AMCIK_OK);
    assert_int_equal(b.all, 1);
    assert_int_equal(b.n, 0);
    assert_null(b.ranges);
    amcik_frameset_release(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_is_empty),
        cmocka_unit_test(test_parse_all),
        cmocka_unit_test(test_parse_single),
        cmocka_unit_test(test_parse_list),
        cmocka_unit_test(test_parse_spaces),
        cmocka_unit_test(test_parse_max),
        cmocka_unit_test(test_parse_errors),
        cmocka_unit_test(test_error_format),
        cmocka_unit_test(test_all_then_numbers),
        cmocka_unit_test(test_append_across_calls),
        cmocka_unit_test(test_add),
        cmocka_unit_test(test_contains),
        cmocka_unit_test(test_copy),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
