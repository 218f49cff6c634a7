/*
 * test_num.c - numbers as amcik writes them (num.h): amcik_format_g() is
 * "%.*g" except where that would round past DBL_MAX, amcik_round_g() is
 * exactly what a reader of the written text finds (strtod of the printed
 * digits), finite for every finite value and idempotent.  The scanner's own
 * tests (against strtod on real and random text) are in test_amc.c.
 */
#include "helpers.h"
#include "amcik/num.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void test_format_spelling(void **state)
{
    (void)state;
    char buf[AMCIK_NUM_BUF];
    assert_int_equal(amcik_format_g(buf, -0.0, 6), 1);
    assert_string_equal(buf, "0");
    amcik_format_g(buf, 1.0 / 3, 6);
    assert_string_equal(buf, "0.333333");
    amcik_format_g(buf, -6.93727e-15, 6);
    assert_string_equal(buf, "-6.93727e-15");
    amcik_format_g(buf, 123456789, 6);
    assert_string_equal(buf, "1.23457e+08");
    amcik_format_g(buf, 1.0 / 3, 17);
    assert_string_equal(buf, "0.33333333333333331");
    amcik_format_g(buf, 4.9406564584124654e-324, 3);
    assert_string_equal(buf, "4.94e-324");
}

/* The largest doubles: a few digits would round them past DBL_MAX
 * ("1.8e+308"), which no reader accepts; they get the digits they need. */
static void test_format_near_max(void **state)
{
    (void)state;
    char buf[AMCIK_NUM_BUF];
    const double x = DBL_MAX;   /* 1.7976931348623157e308 */
    for (int p = 1; p <= 5; p++) {
        amcik_format_g(buf, x, p);
        assert_string_equal(buf, "1.79769e+308");
        amcik_format_g(buf, -x, p);
        assert_string_equal(buf, "-1.79769e+308");
    }
    amcik_format_g(buf, x, 6);
    assert_string_equal(buf, "1.79769e+308");
    amcik_format_g(buf, x, 17);
    assert_string_equal(buf, "1.7976931348623157e+308");
    /* Below the edge nothing changes: 1.75e308 at 2 digits is "1.8e+308"
     * too, but 1.8e308 is past DBL_MAX, so it needs 3. */
    amcik_format_g(buf, 1.75e308, 2);
    assert_string_equal(buf, "1.75e+308");
    amcik_format_g(buf, 1.7e308, 2);
    assert_string_equal(buf, "1.7e+308");
    amcik_format_g(buf, 1e308, 1);
    assert_string_equal(buf, "1e+308");
    for (int p = 1; p <= 17; p++) {
        double r = amcik_round_g(x, p);
        assert_true(isfinite(r));
        assert_true(r <= x && r >= 1.79769e308);
    }
}

/* round_g is the value strtod finds in the printed text, for every
 * precision, over values of every magnitude; rounding twice is rounding
 * once. */
static void test_round_is_reading(void **state)
{
    (void)state;
    uint64_t seed = 0x9e3779b97f4a7c15ULL;
    long checked = 0;
    for (int i = 0; i < 200000; i++) {
        double mag = amcik_test_uniform(&seed, -320, 308.2);
        double x = pow(10, mag) * (amcik_test_uniform(&seed, 0, 1) < 0.5 ? -1 : 1);
        if (i % 7 == 0)   /* the values of real motions: degrees and units */
            x = amcik_test_uniform(&seed, -400, 400);
        if (i % 11 == 0)  /* on a decimal already: halfway cases and exact ones */
            x = (double)(long)amcik_test_uniform(&seed, -1e6, 1e6) / 1000.0 + 0.0005;
        if (!isfinite(x))
            continue;
        int p = 1 + i % 17;
        char buf[AMCIK_NUM_BUF];
        size_t n = amcik_format_g(buf, x, p);
        assert_int_equal(n, strlen(buf));
        double want = strtod(buf, NULL), got = amcik_round_g(x, p);
        if (memcmp(&want, &got, sizeof want) != 0) {
            print_error("x %.17g p %d: '%s' reads %.17g, round_g %.17g\n", x, p, buf, want, got);
            fail();
        }
        assert_true(isfinite(got));
        double again = amcik_round_g(got, p);
        if (memcmp(&again, &got, sizeof got) != 0) {
            print_error("x %.17g p %d: round_g %.17g, twice %.17g\n", x, p, got, again);
            fail();
        }
        /* 17 digits give the double back. */
        assert_true(amcik_round_g(x, 17) == x);
        checked++;
    }
    assert_true(checked > 190000);
}

static void test_round_special(void **state)
{
    (void)state;
    assert_true(isinf(amcik_round_g(HUGE_VAL, 6)));
    assert_true(isnan(amcik_round_g(NAN, 6)));
    double z = amcik_round_g(-0.0, 6);
    assert_true(z == 0 && !signbit(z));   /* written "0" */
    assert_true(amcik_round_g(-6.93727e-15 + 6e-30, 6) == amcik_round_g(-6.93727e-15, 6));
    assert_true(amcik_round_g(10.00001, 6) == 10);
    assert_true(amcik_round_g(10.0001, 6) == 10.0001);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_format_spelling),
        cmocka_unit_test(test_format_near_max),
        cmocka_unit_test(test_round_is_reading),
        cmocka_unit_test(test_round_special),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
