/*
 * num.c - decimal numbers in and out, the way every amcik reader and writer
 * spells them (num.h).
 *
 * Scanning: Clinger's fast path (exact when the significand and the power
 * of ten are both exact doubles), strtod() on a bounded copy otherwise, so
 * the result is bit for bit strtod()'s.  Formatting: the "%.*g" spelling, so
 * that a value formatted and scanned back is exactly the value a reader of
 * the written file finds (amcik_round_g).
 */
#include "amcik/num.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Every power of ten up to 1e22 is an exact double (5^22 < 2^53). */
static const double exact_pow10[23] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

/* Clinger's fast path needs each operation rounded once, to double; with
 * x87 extended evaluation it would round twice, so it is left out there. */
#if defined(FLT_EVAL_METHOD) && (FLT_EVAL_METHOD == 0 || FLT_EVAL_METHOD == 1)
#define FAST_PATH 1
#else
#define FAST_PATH 0
#endif

int amcik_scan_double(const char *p, const char *end, const char **stop, double *out)
{
    const char *s = p;
    int neg = 0;
    *stop = p;
    if (s < end && (*s == '+' || *s == '-')) {
        neg = *s == '-';
        s++;
    }
    uint64_t m = 0;
    int nd = 0;      /* significant digits in m */
    int inexact = 0; /* more than 19 significant digits: m lost some */
    long e10 = 0;
    long digits = 0;
    while (s < end && (unsigned)(*s - '0') < 10u) {
        unsigned d = (unsigned)(*s - '0');
        if (nd < 19) {
            if (m || d) {
                m = m * 10 + d;
                nd++;
            }
        } else {
            inexact = 1;
        }
        digits++;
        s++;
    }
    if (s < end && *s == '.') {
        s++;
        while (s < end && (unsigned)(*s - '0') < 10u) {
            unsigned d = (unsigned)(*s - '0');
            if (nd < 19) {
                if (m || d) {
                    m = m * 10 + d;
                    nd++;
                }
                e10--;
            } else {
                inexact = 1;
            }
            digits++;
            s++;
        }
    }
    if (!digits)
        return AMCIK_NUM_SYNTAX;
    if (s < end && (*s == 'e' || *s == 'E')) {
        /* "1e" or "1e+" is the number 1 followed by garbage, as for strtod. */
        const char *t = s + 1;
        int eneg = 0;
        if (t < end && (*t == '+' || *t == '-')) {
            eneg = *t == '-';
            t++;
        }
        if (t < end && (unsigned)(*t - '0') < 10u) {
            long x = 0;
            for (; t < end && (unsigned)(*t - '0') < 10u; t++)
                if (x < 100000000L)   /* far past any double; avoids overflow */
                    x = x * 10 + (*t - '0');
            e10 += eneg ? -x : x;
            s = t;
        }
    }
    *stop = s;
    if (!inexact) {
        if (m == 0) {
            *out = neg ? -0.0 : 0.0;
            return AMCIK_NUM_OK;
        }
#if FAST_PATH
        /* Both operands are exact doubles, so the one IEEE operation gives
         * the correctly rounded quotient or product (Clinger 1990). */
        if (m <= (UINT64_C(1) << 53) && e10 >= -22 && e10 <= 22) {
            double v = (double)m;
            v = e10 < 0 ? v / exact_pow10[-e10] : v * exact_pow10[e10];
            *out = neg ? -v : v;
            return AMCIK_NUM_OK;
        }
#endif
    }
    size_t n = (size_t)(s - p);
    if (n > AMCIK_NUM_LEN_MAX)
        return AMCIK_NUM_LONG;
    char buf[AMCIK_NUM_LEN_MAX + 1];
    memcpy(buf, p, n);
    buf[n] = '\0';
    int saved = errno;
    errno = 0;
    char *q;
    double v = strtod(buf, &q);
    int range = errno == ERANGE && isinf(v);
    errno = saved;
    if (q != buf + n)   /* cannot happen: NUM is a subset of strtod's syntax */
        return AMCIK_NUM_SYNTAX;
    if (range)
        return AMCIK_NUM_RANGE;
    *out = v;
    return AMCIK_NUM_OK;
}

/* "%.*g" of x; the reading of it back, through amcik_scan_double(), into
 * *back.  Returns the length, 0 when the digits carry x past DBL_MAX. */
static size_t spell(char *buf, double x, int prec, double *back)
{
    int n = snprintf(buf, AMCIK_NUM_BUF, "%.*g", prec, x);
    if (n <= 0)
        return 0;
    const char *stop;
    if (amcik_scan_double(buf, buf + n, &stop, back) != AMCIK_NUM_OK)
        return 0;
    return (size_t)n;
}

size_t amcik_format_g(char *buf, double x, int prec)
{
    double back;
    if (x == 0)
        x = 0.0;   /* a negative zero is written "0" */
    if (prec < 1)
        prec = 1;
    if (prec > 17)
        prec = 17;
    if (!(fabs(x) >= 1e308)) {
        int n = snprintf(buf, AMCIK_NUM_BUF, "%.*g", prec, x);
        return n > 0 ? (size_t)n : 0;
    }
    /* Near DBL_MAX few digits may round up past it ("1.8e+308" at 2), which
     * no reader accepts: such a value gets the digits it needs (17 always
     * suffice: they give x back exactly). */
    size_t n;
    while ((n = spell(buf, x, prec, &back)) == 0 && prec < 17)
        prec++;
    return n;
}

/* x rounded to prec (1..15) significant digits without printing it, or 0
 * when this cannot be sure to match the printed digits bit for bit (then
 * the caller prints).  With 10^e <= |x| < 10^(e+1) and k = prec - 1 - e,
 * y = |x| 10^k is one correctly rounded operation on exact operands
 * (|k| <= 22), so it is within half an ulp of the exact product; away from
 * a halfway point by more than that, its nearest integer R is the exact
 * product's, which is what "%.*g" prints (R 10^-k), and R / 10^k (or
 * R * 10^-k) is again one correct rounding of exact operands: the double
 * strtod reads from those digits (Clinger 1990). */
static double round_fast(double x, int prec)
{
#if FAST_PATH
    double a = fabs(x);
    int be;
    frexp(a, &be);
    int e = (int)floor((be - 1) * 0.30102999566398120);   /* log10(2): within 1 of the exponent */
    for (int tries = 0; tries < 3; tries++) {
        int k = prec - 1 - e;
        if (k < -22 || k > 22)
            return 0;
        double y = k >= 0 ? a * exact_pow10[k] : a / exact_pow10[-k];
        if (y < exact_pow10[prec - 1]) {
            e--;
            continue;
        }
        if (y >= exact_pow10[prec]) {
            e++;
            continue;
        }
        double fl = floor(y), t = y - fl;   /* exact: y < 2^50 */
        if (fabs(t - 0.5) <= y * 0x1p-51)
            return 0;   /* too close to halfway to tell */
        double r = fl + (t > 0.5);
        double v = k >= 0 ? r / exact_pow10[k] : r * exact_pow10[-k];
        return x < 0 ? -v : v;
    }
#else
    (void)x;
    (void)prec;
#endif
    return 0;
}

double amcik_round_g(double x, int prec)
{
    if (!isfinite(x))
        return x;
    if (x == 0)
        return 0.0;   /* written "0" */
    if (prec >= 17)
        return x;     /* 17 digits give every double back */
    if (prec >= 1 && prec <= 15) {
        double v = round_fast(x, prec);
        if (v != 0)
            return v;
    }
    char buf[AMCIK_NUM_BUF];
    size_t n = amcik_format_g(buf, x, prec);
    const char *stop;
    double v;
    amcik_scan_double(buf, buf + n, &stop, &v);
    return v;
}
