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

static uint64_t next_bits(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);   /* splitmix64 */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* amcik_format_g(x, p) against snprintf("%.*g") and amcik_round_g(x, p)
 * against strtod of that (below 1e308, where the two agree by design;
 * test_format_near_max has the rest); returns the number of mismatches (printing the
 * first few). */
static long compare(double x, int p)
{
    static long shown;
    if (fabs(x) >= 1e308)
        return 0;   /* the rule of test_format_near_max, not snprintf's */
    char ours[AMCIK_NUM_BUF], want[64];
    size_t n = amcik_format_g(ours, x, p);
    snprintf(want, sizeof want, "%.*g", p, x == 0 ? 0.0 : x);
    long bad = 0;
    if (strcmp(ours, want) != 0 || n != strlen(want)) {
        if (shown++ < 10)
            print_error("%a (%.17g) at %d: '%s', snprintf '%s'\n", x, x, p, ours, want);
        bad++;
    }
    double got = amcik_round_g(x, p), back = strtod(want, NULL);
    if (memcmp(&got, &back, sizeof got) != 0) {
        if (shown++ < 10)
            print_error("%a at %d: round_g %.17g, strtod('%s') %.17g\n", x, p, got, want, back);
        bad++;
    }
    return bad;
}

/* Random doubles: every bit pattern (so every exponent, subnormals
 * included), the magnitudes of real motions, and decimals of a few digits
 * (what the readers produce, re-formatted at fewer digits or more). */
static double random_double(uint64_t *seed, int kind)
{
    uint64_t b = next_bits(seed);
    double x;
    switch (kind) {
    case 0:   /* any finite double */
        b &= ~(UINT64_C(0x7ff) << 52) | ((b % 0x7ff) << 52);
        memcpy(&x, &b, sizeof x);
        return x;
    case 1:   /* a uniform magnitude of 10^-30 .. 10^30 */
        x = pow(10, (double)(b % 61) - 30) * (1 + (double)(next_bits(seed) >> 11) * 0x1p-53);
        return b & 1 ? -x : x;
    case 2:   /* degrees and lengths */
        return amcik_test_uniform(seed, -400, 400);
    default:  /* d.dddddd spellings read back */
        x = (double)(int64_t)(b % 20000001) - 10000000;
        return x / pow(10, (double)(next_bits(seed) % 12));
    }
}

static void test_format_random(void **state)
{
    (void)state;
    uint64_t seed = 20240602;
    long bad = 0;
    for (long i = 0; i < 1000000; i++) {
        double x = random_double(&seed, (int)(i % 4));
        bad += compare(x, 1 + (int)(i % 17));
        bad += compare(x, 6);
    }
    for (long i = 0; i < 60000; i++) {
        double x = random_double(&seed, (int)(i % 4));
        for (int p = 1; p <= 17; p++)
            bad += compare(x, p);
    }
    assert_int_equal(bad, 0);
}

/* Where rounding is hardest: exact halves (to even, as glibc), the values
 * either side of them, powers of ten and their neighbours, carries into a
 * new power of ten (9.9999995 -> "10"), the style switch at 1e-4 and at
 * 10^p, subnormals, the smallest and largest doubles. */
static void test_format_hard_cases(void **state)
{
    (void)state;
    long bad = 0;
    uint64_t seed = 7;
    /* n + 1/2 for n of every length: a tie at the digits of n */
    for (int i = 0; i < 12000; i++) {
        int len = 1 + i % 16;
        uint64_t n = next_bits(&seed) % (UINT64_C(1) << (len * 10 / 3 + 1));
        for (int sh = 1; sh <= 12; sh += 11) {
            double x = ldexp((double)(2 * n + 1), -sh);   /* odd / 2^sh: exact */
            double y = x * pow(10, (double)(i % 7) - 3);
            for (int p = 1; p <= 17; p++) {
                bad += compare(x, p) + compare(-x, p) + compare(y, p);
                bad += compare(nextafter(x, 0), p) + compare(nextafter(x, INFINITY), p);
            }
        }
    }
    for (int e = -323; e <= 308; e++) {
        double t = pow(10, e);
        double xs[] = {t, nextafter(t, 0), nextafter(t, INFINITY), 9.5 * t, 9.9999995 * t,
                       9.99999949999 * t, 5 * t, 4.5 * t, 0.5 * t, 0.0001 * t};
        for (size_t k = 0; k < sizeof xs / sizeof xs[0]; k++)
            for (int p = 1; p <= 17; p++)
                if (isfinite(xs[k]) && xs[k] < 1e308)
                    bad += compare(xs[k], p) + compare(-xs[k], p);
    }
    double special[] = {4.9406564584124654e-324, 2.2250738585072009e-308, DBL_MIN,
                        0x1.fffffffffffffp-1023, 0x1p-1060, 1e-4, 0.0001 - 1e-20, 9.99995e-5,
                        999999.5, 9999995, 0.5, 1.5, 2.5, 0.125, 0.375, 1e22, 1e23, 9.9999995,
                        -9.9999995, 99.999995, 1e15, 1e16, 1e17, 123456789012345678.0,
                        0x1p53, 0x1p63, 0x1p64, 0x1p100, 1.7e308, 9.999999999999999e307};
    for (size_t k = 0; k < sizeof special / sizeof special[0]; k++)
        for (int p = 1; p <= 17; p++)
            bad += compare(special[k], p) + compare(-special[k], p);
    assert_int_equal(bad, 0);
    char buf[AMCIK_NUM_BUF];
    amcik_format_g(buf, 9.9999995, 6);   /* not "10.0000" nor "9.99999" */
    assert_string_equal(buf, "10");
    amcik_format_g(buf, 2.5, 1);         /* a tie goes to the even digit */
    assert_string_equal(buf, "2");
    amcik_format_g(buf, 0.000123456, 6);
    assert_string_equal(buf, "0.000123456");
    amcik_format_g(buf, 0.0000123456, 6);
    assert_string_equal(buf, "1.23456e-05");
    amcik_format_g(buf, 123456, 6);
    assert_string_equal(buf, "123456");
    amcik_format_g(buf, 1234567, 6);
    assert_string_equal(buf, "1.23457e+06");
}

/* A row is the values' amcik_format_g() spellings one blank apart, at
 * every precision (the usual one, 6, has its own inlined loop), in the
 * order the index gives, zeros, ties and the largest doubles included. */
static void test_format_row(void **state)
{
    (void)state;
    enum { N = 40 };
    uint64_t seed = 99;
    double v[N];
    int at[N];
    char row[N * (AMCIK_NUM_BUF + 1)], want[N * (AMCIK_NUM_BUF + 1)], one[AMCIK_NUM_BUF];
    long bad = 0;
    for (int t = 0; t < 6000; t++) {
        int n = t % N + (t % 7 == 0 ? 0 : 1);
        if (n > N)
            n = N;
        for (int i = 0; i < n; i++) {
            v[i] = random_double(&seed, (t + i) % 4);
            if ((t + i) % 13 == 0)
                v[i] = (t + i) % 2 ? -0.0 : 0.0;
            if ((t + i) % 17 == 0)
                v[i] = (double)(next_bits(&seed) % 2000 + 1) / 8;   /* halves and eighths: ties */
            if ((t + i) % 97 == 0)
                v[i] = (t % 2 ? -1 : 1) * 1.7976931348623157e308;
            at[i] = (int)((i * 7 + t) % n);
        }
        for (int p = 0; p <= 18; p++) {
            const int *idx = t % 2 ? at : NULL;
            size_t len = amcik_format_g_row(row, v, idx, n, p), wl = 0;
            for (int i = 0; i < n; i++) {
                size_t k = amcik_format_g(one, v[idx ? idx[i] : i], p);
                if (i)
                    want[wl++] = ' ';
                memcpy(want + wl, one, k);
                wl += k;
            }
            if (len != wl || memcmp(row, want, wl) != 0) {
                if (bad++ < 5)
                    print_error("row of %d at %d: '%.*s', want '%.*s'\n", n, p, (int)len, row,
                                (int)wl, want);
            }
        }
    }
    assert_int_equal(bad, 0);
    double xs[3] = {1.5, -0.0, 2.5e-7};
    size_t len = amcik_format_g_row(row, xs, NULL, 3, 6);
    assert_int_equal(len, 13);
    assert_memory_equal(row, "1.5 0 2.5e-07", 13);
    assert_int_equal(amcik_format_g_row(row, xs, NULL, 0, 6), 0);
}

/* A value of the kinds a row meets, and those at its digits' edges: a
 * decimal of 1 to 17 digits (a motion file's values read back), a power
 * of ten and its neighbours a few ulps away (the exponent's estimate, the
 * 10^prec boundary, 9.99..95 rounding up), a tie at some digit, a
 * subnormal, the extremes, a zero of either sign, any bit pattern. */
static double row_value(uint64_t *seed)
{
    uint64_t b = next_bits(seed);
    int kind = (int)(b % 9), sign = b >> 63 ? -1 : 1;
    double x;
    switch (kind) {
    case 0:
    case 1: {   /* a decimal: m 10^t, m of 1..17 digits */
        int nd = (int)(next_bits(seed) % 17) + 1;
        uint64_t m = next_bits(seed) % (uint64_t)pow(10, nd);
        x = (double)m * pow(10, (double)(next_bits(seed) % 44) - 30);
        break;
    }
    case 2: {   /* 10^t, nudged by -3..3 ulps */
        x = pow(10, (double)(next_bits(seed) % 50) - 25);
        for (int s = (int)(next_bits(seed) % 7) - 3; s != 0; s += s > 0 ? -1 : 1)
            x = nextafter(x, s > 0 ? INFINITY : 0);
        break;
    }
    case 3: {   /* 0.99..95 10^t and its neighbours: rounds up to the next power */
        int nd = (int)(next_bits(seed) % 15) + 1;
        x = (1 - 0.5 * pow(10, -nd)) * pow(10, (double)(next_bits(seed) % 40) - 20);
        x = nextafter(x, next_bits(seed) % 2 ? INFINITY : 0);
        break;
    }
    case 4: {   /* a tie at some digit: (2j + 1) / 2^s, an exact half */
        int s = (int)(next_bits(seed) % 12) + 1;
        x = (double)(2 * (next_bits(seed) % 100000) + 1) / ldexp(1, s);
        break;
    }
    case 5:     /* a subnormal or the smallest normals */
        x = ldexp((double)(next_bits(seed) >> 11), -1074 - 53 + (int)(next_bits(seed) % 60));
        break;
    case 6: {   /* angles and lengths as a clip holds them */
        x = ((double)(next_bits(seed) >> 11) * 0x1p-53 - 0.5) * 720;
        x = ldexp(x, -(int)(next_bits(seed) % 64));
        break;
    }
    case 7:
        x = next_bits(seed) % 2 ? 0.0 : DBL_MAX / (double)(next_bits(seed) % 1000 + 1);
        break;
    default: {
        uint64_t bits = next_bits(seed);
        memcpy(&x, &bits, sizeof x);
        if (!isfinite(x))
            x = 1;
        break;
    }
    }
    return sign * x;
}

/* Rows of every length around the batches' (8 and 32 values) at every
 * precision, clamping included: each value as snprintf("%.*g") spells it
 * (below 1e308) and as amcik_format_g() does, one blank apart. */
static void test_format_row_random(void **state)
{
    (void)state;
    enum { N = 75 };
    uint64_t seed = 2024;
    double v[N];
    int at[N];
    char row[N * (AMCIK_NUM_BUF + 1)], want[N * (AMCIK_NUM_BUF + 1)], one[AMCIK_NUM_BUF],
        ref[64];
    long bad = 0, values = 0;
    for (int t = 0; t < 4000; t++) {
        int n = (int)(next_bits(&seed) % (N + 1));
        for (int i = 0; i < n; i++) {
            v[i] = row_value(&seed);
            at[i] = (int)(next_bits(&seed) % (uint64_t)n);
        }
        const int *idx = t % 3 == 0 ? at : NULL;
        for (int p = 0; p <= 18; p++) {
            size_t len = amcik_format_g_row(row, v, idx, n, p), wl = 0;
            int cp = p < 1 ? 1 : p > 17 ? 17 : p;
            for (int i = 0; i < n; i++) {
                double x = v[idx ? idx[i] : i];
                size_t k = amcik_format_g(one, x, p);
                if (fabs(x) < 1e308) {
                    snprintf(ref, sizeof ref, "%.*g", cp, x == 0 ? 0.0 : x);
                    if (strlen(ref) != k || memcmp(ref, one, k) != 0) {
                        if (bad++ < 5)
                            print_error("%a at %d: '%.*s', snprintf '%s'\n", x, p, (int)k, one, ref);
                    }
                }
                if (i)
                    want[wl++] = ' ';
                memcpy(want + wl, one, k);
                wl += k;
                values++;
            }
            if (len != wl || memcmp(row, want, wl) != 0) {
                if (bad++ < 5)
                    print_error("row of %d at %d: '%.*s', want '%.*s'\n", n, p, (int)len, row,
                                (int)wl, want);
            }
        }
    }
    assert_int_equal(bad, 0);
    assert_true(values > 2000000);
    /* the edges, at 6 digits: each style, the point left out, the
     * exponent's three digits, 10^prec and a near-tie */
    double xs[] = {999999.5,   99999.95, 0.0001, 9.999995e-5, 1e-17,   1.5e-18, 123456,
                   -1234567,   0.5,      -0.0,   1e+100,      4.9e-324, 2.5e-7,  100000,
                   0.00012345, 1.0000005};
    const char *spelt = "1e+06 99999.9 0.0001 0.0001 1e-17 1.5e-18 123456 -1.23457e+06 "
                        "0.5 0 1e+100 4.94066e-324 2.5e-07 100000 0.00012345 1";
    size_t len = amcik_format_g_row(row, xs, NULL, (int)(sizeof xs / sizeof *xs), 6);
    assert_int_equal(len, strlen(spelt));
    assert_memory_equal(row, spelt, len);
}

/* amcik_scan_row() is amcik_scan_double() a value: on random rows of
 * numbers of every spelling with every blank between them, some spoilt,
 * the same doubles where they land, the same count and the same stop as
 * scanning value by value until the first one that does not read. */
static void test_scan_row(void **state)
{
    (void)state;
    static const char *const spellings[] = {
        "0", "-0", "+1.5", "12.25", "-0.000125", "7.", ".5", "1e5", "2.5E-3", "-4.48902e-011",
        "123456789012345", "1234567890123456789012", "1e-320", "9.9e307", "1e400", "x1", "1e",
        "--2", "3.5x", "0x10",
    };
    static const char *const blanks[] = {" ", "  ", "\t", " \t", "\r", "\v", "\f"};
    uint64_t seed = 0x5eed5eedULL;
    long rows = 0, short_rows = 0;
    for (int r = 0; r < 3000; r++) {
        char line[4096];
        int n = (int)(amcik_test_uniform(&seed, 0, 40)), k = 0;
        int at[40];
        for (int i = 0; i < n; i++) {
            at[i] = (i * 7) % n;
            /* The last six do not read (or not alone): one value in 40. */
            int bad = amcik_test_uniform(&seed, 0, 40) < 1;
            const char *sp = spellings[bad ? 14 + (int)amcik_test_uniform(&seed, 0, 6)
                                           : (int)amcik_test_uniform(&seed, 0, 14)];
            const char *bl = blanks[(int)amcik_test_uniform(&seed, 0, 7)];
            k += snprintf(line + k, sizeof line - (size_t)k, "%s%s", i || r % 2 ? bl : "", sp);
        }
        if (r % 3 == 0)
            k += snprintf(line + k, sizeof line - (size_t)k, " ");
        const char *ce = line + k;
        double got[40], want[40];
        for (int i = 0; i < 40; i++)
            got[i] = want[i] = -7.0;
        const char *stop;
        const int *idx = r % 4 ? at : NULL;
        int m = amcik_scan_row(line, ce, n, idx, got, &stop);
        /* Value by value, as a reader did before. */
        const char *s = line;
        int i = 0;
        for (; i < n; i++) {
            const char *p = s, *q;
            while (p < ce && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\v' || *p == '\f'))
                p++;
            double v;
            if (p == ce || amcik_scan_double(p, ce, &q, &v) != AMCIK_NUM_OK ||
                (q < ce && !(*q == ' ' || *q == '\t' || *q == '\r' || *q == '\v' || *q == '\f')))
                break;
            want[idx ? idx[i] : i] = v;
            s = q;
        }
        assert_int_equal(m, i);
        assert_ptr_equal(stop, s);
        assert_memory_equal(got, want, sizeof got);
        rows++;
        short_rows += m < n;
    }
    print_message("scanned %ld rows, %ld of them stopping early\n", rows, short_rows);
    assert_true(short_rows > 100 && short_rows < rows - 100);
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
        cmocka_unit_test(test_format_random),
        cmocka_unit_test(test_format_hard_cases),
        cmocka_unit_test(test_format_row),
        cmocka_unit_test(test_format_row_random),
        cmocka_unit_test(test_scan_row),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
