/*
 * test_units.c - length units (units.h): names, the documented order of
 * the conversion (a value and its conversion written out by hand read as
 * the same double), round trips, CMU's metres per unit.
 */
#include "helpers.h"
#include "amcik/units.h"

#include <math.h>
#include <string.h>

static void test_names(void **state)
{
    (void)state;
    static const char *const names[] = {"file", "m", "cm", "mm", "in"};
    for (int i = 0; i < AMCIK_UNIT_COUNT; i++) {
        amcik_unit u = AMCIK_UNIT_COUNT;
        assert_string_equal(amcik_unit_name((amcik_unit)i), names[i]);
        assert_int_equal(amcik_unit_find(names[i], strlen(names[i]), &u), 1);
        assert_int_equal(u, i);
    }
    amcik_unit u = AMCIK_UNIT_M;
    assert_int_equal(amcik_unit_find("CM", 2, &u), 0);
    assert_int_equal(amcik_unit_find("cmx", 2, &u), 1);   /* n bytes only */
    assert_int_equal(u, AMCIK_UNIT_CM);
    assert_int_equal(amcik_unit_find("", 0, &u), 0);
    assert_int_equal(amcik_unit_find("inch", 4, &u), 0);
    assert_string_equal(amcik_unit_name(AMCIK_UNIT_COUNT), "file");
}

static void test_conversion(void **state)
{
    (void)state;
    const double L = 0.45;
    /* Exactly v * L / D(u), in that order. */
    assert_true(amcik_unit_to_file(10, AMCIK_UNIT_CM, L) == 10 * L / 2.54);
    assert_true(amcik_unit_to_file(1.5, AMCIK_UNIT_M, L) == 1.5 * L / 0.0254);
    assert_true(amcik_unit_to_file(7, AMCIK_UNIT_MM, L) == 7 * L / 25.4);
    assert_true(amcik_unit_to_file(3, AMCIK_UNIT_IN, L) == 3 * L / 1.0);
    assert_true(amcik_unit_to_file(-0.25, AMCIK_UNIT_FILE, L) == -0.25);
    assert_true(amcik_unit_from_file(2, AMCIK_UNIT_CM, L) == 2 * 2.54 / L);
    assert_true(amcik_unit_from_file(2, AMCIK_UNIT_FILE, L) == 2);
    /* CMU: one unit is 1/0.45 inch, 0.056444 m (conventions.md). */
    assert_near(amcik_unit_from_file(1, AMCIK_UNIT_M, L), 0.0564444444, 1e-9);
    assert_near(amcik_unit_to_file(10, AMCIK_UNIT_CM, L), 1.7716535433, 1e-9);
    /* Round trips, within one rounding of each operation. */
    for (int u = AMCIK_UNIT_M; u < AMCIK_UNIT_COUNT; u++)
        for (double v = -3.7; v < 4; v += 0.9) {
            double back = amcik_unit_from_file(amcik_unit_to_file(v, (amcik_unit)u, L),
                                               (amcik_unit)u, L);
            assert_near(back, v, 4e-16 * fabs(v) + 1e-300);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_conversion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
