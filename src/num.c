/*
 * num.c - decimal numbers in and out, the way every amcik reader and writer
 * spells them (num.h).
 *
 * Scanning: Clinger's fast path (exact when the significand and the power
 * of ten are both exact doubles), strtod() on a bounded copy otherwise, so
 * the result is bit for bit strtod()'s.
 *
 * Formatting: the "%.*g" spelling of ISO C 7.21.6.1, digits rounded as
 * glibc rounds them (exactly, half to even), so that a value formatted and
 * scanned back is exactly the value a reader of the written file finds
 * (amcik_round_g).  snprintf() costs about 250 ns a value, most of it in
 * the multiple-precision arithmetic glibc uses for every input; the values
 * written here (angles and lengths, 1e-20 to 1e20) take an exact shortcut
 * instead.  A finite x is m 2^q exactly (m < 2^53), so with k = prec - 1 -
 * e (10^e <= |x| < 10^(e+1)) the scaled value |x| 10^k is the rational
 * m 5^k 2^(q+k) for k >= 0, m 2^q / 10^-k for k < 0: one 64 x 64 -> 128-bit
 * product and a shift, or one division, give its integer part and the
 * exact remainder, hence the correctly rounded prec digits with the tie
 * (an exact half) to even, which is what glibc prints.  This is the
 * integer scaling of Steele & White's (1990) fixed-precision printing
 * (the "exact" half of Ryu printf, Adams 2019, without its tables, since
 * 128 bits cover the range taken); outside it (k > 27, or a quotient or
 * shift that would not fit) snprintf() prints, so the spelling is glibc's
 * for every input.  The same digits give amcik_round_g() its value by one
 * more correctly rounded operation (Clinger), without a scan.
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

/* Past an optional sign at s; *neg for a minus. */
static inline const char *skip_sign(const char *s, const char *end, int *neg)
{
    *neg = s < end && *s == '-';
    return s < end && (*s == '+' || *s == '-') ? s + 1 : s;
}

/* The spelling of nearly every value of a motion file: a sign, at most 15
 * digits around an optional point, an optional exponent of at most three
 * digits, the power of ten they make together within 10^-22..10^22.  The
 * digits then make an exact double m (< 10^15 < 2^53) and the power an
 * exact double, so one multiplication or division is Clinger's correctly
 * rounded result, the one the general scan below gives; anything else
 * returns 0 and is scanned there. */
static inline int scan_short(const char *p, const char *end, const char **stop, double *out)
{
    int neg;
    const char *s = skip_sign(p, end, &neg);
    uint64_t m = 0;
    const char *d0 = s;
    while (s < end && (unsigned)(*s - '0') < 10u)
        m = m * 10 + (unsigned)(*s++ - '0');
    long n = s - d0, frac = 0;
    if (s < end && *s == '.') {
        const char *f0 = ++s;
        while (s < end && (unsigned)(*s - '0') < 10u)
            m = m * 10 + (unsigned)(*s++ - '0');
        frac = s - f0;
    }
    if (n + frac == 0 || n + frac > 15)
        return 0;
    long e10 = -frac;
    if (s < end && (*s == 'e' || *s == 'E')) {
        const char *t = s + 1, *x0;
        int eneg = t < end && *t == '-';
        if (t < end && (*t == '+' || *t == '-'))
            t++;
        long x = 0;
        for (x0 = t; t < end && t - x0 < 4 && (unsigned)(*t - '0') < 10u; t++)
            x = x * 10 + (*t - '0');
        if (t == x0 || t - x0 > 3)
            return 0;   /* "1e" (the number 1 and garbage), or a long exponent */
        e10 += eneg ? -x : x;
        s = t;
    }
    if (e10 < -22 || e10 > 22)
        return 0;
    double v = (double)m;
    v = e10 < 0 ? v / exact_pow10[-e10] : v * exact_pow10[e10];
    *stop = s;
    *out = neg ? -v : v;
    return 1;
}

int amcik_scan_double(const char *p, const char *end, const char **stop, double *out)
{
#if FAST_PATH
    if (scan_short(p, end, stop, out))
        return AMCIK_NUM_OK;
#endif
    int neg;
    const char *s = skip_sign(p, end, &neg);
    *stop = p;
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

int amcik_scan_row(const char *s, const char *ce, int n, const int *at, double *out,
                   const char **stop)
{
    int i = 0;
    for (; i < n; i++) {
        const char *p = s;
        while (p < ce && amcik_is_blank(*p))
            p++;
        const char *q;
        double v;
        if (p == ce)
            break;
#if FAST_PATH
        if (!scan_short(p, ce, &q, &v))
#endif
            if (amcik_scan_double(p, ce, &q, &v) != AMCIK_NUM_OK)
                break;
        if (q < ce && !amcik_is_blank(*q))
            break;
        out[at ? at[i] : i] = v;
        s = q;
    }
    *stop = s;
    return i;
}

/* 5^k for k <= 27, the largest power below 2^64 whose product with a
 * 53-bit significand stays below 2^117; 10^n for n <= 19 (below 2^64). */
static const uint64_t pow5[28] = {
    1ULL, 5ULL, 25ULL, 125ULL, 625ULL, 3125ULL, 15625ULL, 78125ULL, 390625ULL, 1953125ULL,
    9765625ULL, 48828125ULL, 244140625ULL, 1220703125ULL, 6103515625ULL, 30517578125ULL,
    152587890625ULL, 762939453125ULL, 3814697265625ULL, 19073486328125ULL,
    95367431640625ULL, 476837158203125ULL, 2384185791015625ULL, 11920928955078125ULL,
    59604644775390625ULL, 298023223876953125ULL, 1490116119384765625ULL,
    7450580596923828125ULL,
};
static const uint64_t pow10_u64[20] = {
    1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
    100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL, 1000000000000ULL,
    10000000000000ULL, 100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL,
    100000000000000000ULL, 1000000000000000000ULL, 10000000000000000000ULL,
};

#if defined(__SIZEOF_INT128__)
typedef unsigned __int128 u128;

/* floor(v) and whether v rounds up (v - floor(v) > 1/2, or = 1/2 with an
 * odd floor) for v = m 2^q 10^k; 0 when this cannot be done in 128 bits. */
static inline int scaled(uint64_t m, int q, int k, uint64_t *fl, int *up)
{
    if (k >= 0) {
        if (k > 27)
            return 0;
        int sh = q + k;
        u128 p = (u128)m * pow5[k];
        uint64_t hi = (uint64_t)(p >> 64), lo = (uint64_t)p;
        if (sh >= 0) {
            if (sh > 63 || hi || (lo >> (63 - sh)) > 1)
                return 0;
            *fl = lo << sh;
            *up = 0;
            return 1;
        }
        /* the integer part f and the remainder rh:rl of p / 2^s, against
         * the half hh:hl, in 64-bit halves (a shift of a 128-bit value by
         * a variable count is a chain of branches) */
        int s = -sh;
        uint64_t f, rh = 0, rl, hh = 0, hl = 0;
        if (s < 64) {
            if (hi >> s)
                return 0;
            f = (hi << (64 - s)) | (lo >> s);
            rl = lo & ((UINT64_C(1) << s) - 1);
            hl = UINT64_C(1) << (s - 1);
        } else if (s == 64) {
            f = hi;
            rl = lo;
            hl = UINT64_C(1) << 63;
        } else if (s < 128) {
            f = hi >> (s - 64);
            rh = hi & ((UINT64_C(1) << (s - 64)) - 1);
            rl = lo;
            hh = UINT64_C(1) << (s - 65);
        } else {
            return 0;
        }
        *fl = f;
        *up = rh > hh || (rh == hh && (rl > hl || (rl == hl && (f & 1))));
        return 1;
    }
    int n = -k;
    if (n > 19)
        return 0;
    uint64_t d = pow10_u64[n];
    if (q >= 0) {
        if (q > 74)
            return 0;
        u128 num = (u128)m << q, f = num / d, rem = num - f * d;
        if (f >> 64)
            return 0;
        *fl = (uint64_t)f;
        *up = 2 * rem > d || (2 * rem == d && (*fl & 1));
        return 1;
    }
    /* v = m / (10^n 2^-q): the divisor is at most m, or v < 1 */
    if (-q > 63 || (d >> (64 + q)) != 0)
        return 0;
    uint64_t dd = d << -q, f = m / dd, rem = m - f * dd;
    *fl = f;
    *up = rem > dd - rem || (rem == dd - rem && (f & 1));
    return 1;
}

/* The prec (1..17) significant digits of finite nonzero x as "%.*g"
 * rounds them: *r in [10^(prec-1), 10^prec) and the decimal exponent *e of
 * the first digit, so that the printed value is r 10^(*e - prec + 1).
 * Returns 0 where the exact arithmetic would not fit (then snprintf). */
static inline __attribute__((always_inline)) int digits_of(double x, int prec, uint64_t *r,
                                                           int *e)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    int be = (int)(bits >> 52 & 0x7ff);
    uint64_t m = bits & ((UINT64_C(1) << 52) - 1);
    int q;
    if (be == 0) {
        q = -1074;
    } else {
        m |= UINT64_C(1) << 52;
        q = be - 1075;
    }
    if (m == 0)
        return 0;
    /* 2^lg <= |x| < 2^(lg+1), so floor(log10 |x|) is ex or ex + 1 */
    int lg = q + 63 - __builtin_clzll(m);
    /* floor(lg log10(2)), exactly for every |lg| < 1200 (checked against
     * a 50-digit log10(2)); >> of a negative value floors with gcc and
     * clang, the compilers of __int128 */
    int ex = (int)(((int64_t)lg * 646456993) >> 31);
#if FAST_PATH
    /* First in doubles: y = |x| 10^k by one correctly rounded operation on
     * an exact power of ten is within half an ulp of the exact scaled
     * value (and on the same side of 10^prec, an exact double), and below
     * 10^15 < 2^50 y and y - trunc(y) are exact, so unless that fraction
     * is within y 2^-52 (an ulp or more) of one half, rounding y rounds
     * the exact value the same way.  Nearly every value is decided here;
     * ties and near-ties go on to the exact integers below. */
    if (prec <= 15 && be != 0) {
        const double a = fabs(x);
        int k = prec - 1 - ex;
        if (k >= -21 && k <= 22) {
            double y, y1;
            if (k >= 1) {   /* both products, one chosen: no branch on the data */
                y = a * exact_pow10[k];
                y1 = a * exact_pow10[k - 1];
            } else {
                y = k >= 0 ? a * exact_pow10[k] : a / exact_pow10[-k];
                y1 = a / exact_pow10[1 - k];
            }
            int up10 = y >= exact_pow10[prec];   /* the exponent is ex + 1 */
            int ey = ex + up10;
            y = up10 ? y1 : y;
            uint64_t fl = (uint64_t)y;
            double d = y - (double)fl;
            if (fabs(d - 0.5) > y * 0x1p-52) {
                fl += d > 0.5;
                if (fl == pow10_u64[prec]) {
                    fl = pow10_u64[prec - 1];
                    ey++;
                }
                *r = fl;
                *e = ey;
                return 1;
            }
        }
    }
#endif
    for (int tries = 0; tries < 2; tries++, ex++) {
        int k = prec - 1 - ex;
        uint64_t fl;
        int up;
        if (!scaled(m, q, k, &fl, &up))
            return 0;
        if (fl >= pow10_u64[prec])
            continue;   /* the exponent is ex + 1 */
        fl += (uint64_t)up;
        if (fl == pow10_u64[prec]) {   /* 9.9999996 -> 10.0000 */
            fl = pow10_u64[prec - 1];
            ex++;
        }
        *r = fl;
        *e = ex;
        return 1;
    }
    return 0;
}
#else
static int digits_of(double x, int prec, uint64_t *r, int *e)
{
    (void)x;
    (void)prec;
    (void)r;
    (void)e;
    return 0;
}
#endif

static const char two_digits[201] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

/* The n decimal digits of r (r < 10^n) at p.  For n <= 9, by fixed-point
 * arithmetic: y = r M with M = floor(2^57 / 10^(n-L)) + 1 (L = 1 or 2
 * leading digits, so that the rest pair up) is r / 10^(n-L) in 57
 * fractional bits, too large by less than r / 2^57 < 10^(L-n) 10^(2n-L)
 * / 2^57 < 10^(L-n) (2n - L <= 17), so the integer part of y and of its
 * fraction times 100, again and again, are the exact digits, with one
 * multiplication per pair and no division (the method of James Anhalt's
 * and Junekey Jeon's integer printers).  Longer ones, two digits at a time
 * from the right. */
static inline __attribute__((always_inline)) void put_digits(char *p, uint64_t r, int n)
{
    if (n <= 9) {
        static const uint64_t mul[5] = {
            UINT64_C(144115188075855873), UINT64_C(1441151880758559), UINT64_C(14411518807586),
            UINT64_C(144115188076), UINT64_C(1441151881),
        };
        const uint64_t frac = (UINT64_C(1) << 57) - 1;
        uint64_t y = r * mul[(n - 1) / 2];
        int i;
        if (n & 1) {
            p[0] = (char)('0' + (y >> 57));
            i = 1;
        } else {
            memcpy(p, two_digits + 2 * (y >> 57), 2);
            i = 2;
        }
        for (; i < n; i += 2) {
            y = (y & frac) * 100;
            memcpy(p + i, two_digits + 2 * (y >> 57), 2);
        }
        return;
    }
    while (n >= 2) {
        unsigned t = (unsigned)(r % 100) * 2;
        r /= 100;
        p[--n] = two_digits[t + 1];
        p[--n] = two_digits[t];
    }
    if (n)
        p[0] = (char)('0' + r);
}

/* "%.*g" of the digits r (prec of them, exponent e; see digits_of) with a
 * '-' when neg, into buf (AMCIK_NUM_BUF bytes): style f for -4 <= e < prec,
 * else style e, trailing zeros of the fraction and a bare decimal point
 * left out.  The digits are put where they end up, the point made room
 * for by moving what follows it (a fixed 16-byte move where it fits in
 * buf: one load and one store). */
static inline __attribute__((always_inline)) size_t spell_digits(char *buf, int neg, uint64_t r, int prec, int e)
{
    char *p = buf + neg;
    buf[0] = '-';
    if (e >= 0 && e < prec) {
        put_digits(p, r, prec);
        int nd = prec;
        while (nd > e + 1 && p[nd - 1] == '0')
            nd--;
        if (nd == e + 1) {
            p[nd] = '\0';
            return (size_t)(p + nd - buf);
        }
        char *pt = p + e + 1;
        if (pt + 1 + 16 <= buf + AMCIK_NUM_BUF)
            memmove(pt + 1, pt, 16);
        else
            memmove(pt + 1, pt, (size_t)(nd - e - 1));
        *pt = '.';
        p[nd + 1] = '\0';
        return (size_t)(p + nd + 1 - buf);
    }
    if (e < 0 && e >= -4) {
        memcpy(p, "0.0000", 6);
        char *d = p + 1 - e;   /* after "0." and -e - 1 zeros */
        put_digits(d, r, prec);
        int nd = prec;
        while (nd > 1 && d[nd - 1] == '0')
            nd--;
        d[nd] = '\0';
        return (size_t)(d + nd - buf);
    }
    /* style e: the digits from p + 1, the first moved before the point */
    put_digits(p + 1, r, prec);
    int nd = prec;
    while (nd > 1 && p[nd] == '0')
        nd--;
    p[0] = p[1];
    char *q = p + 1;
    if (nd > 1) {
        p[1] = '.';
        q = p + nd + 1;
    }
    *q++ = 'e';
    *q++ = e < 0 ? '-' : '+';
    unsigned a = (unsigned)(e < 0 ? -e : e);
    if (a >= 100) {
        *q++ = (char)('0' + a / 100);
        a %= 100;
    }
    *q++ = two_digits[2 * a];
    *q++ = two_digits[2 * a + 1];
    *q = '\0';
    return (size_t)(q - buf);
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

/* The general route of amcik_format_g() (prec in 1..17, x finite and
 * nonzero) where the exact shortcut does not go: snprintf(), and near
 * DBL_MAX the digits that read back.  Out of line, so that the shortcut
 * inlined into amcik_format_g_row() stays small. */
static __attribute__((noinline)) size_t format_general(char *buf, double x, int prec)
{
    if (!(fabs(x) >= 1e308)) {
        int n = snprintf(buf, AMCIK_NUM_BUF, "%.*g", prec, x);
        return n > 0 ? (size_t)n : 0;
    }
    /* Near DBL_MAX few digits may round up past it ("1.8e+308" at 2), which
     * no reader accepts: such a value gets the digits it needs (17 always
     * suffice: they give x back exactly). */
    double back;
    size_t n;
    while ((n = spell(buf, x, prec, &back)) == 0 && prec < 17)
        prec++;
    return n;
}

/* amcik_format_g() of x for prec already in 1..17. */
static inline __attribute__((always_inline)) size_t format_one(char *buf, double x, int prec)
{
    uint64_t r;
    int e;
    if (x == 0) {   /* a negative zero too */
        buf[0] = '0';
        buf[1] = '\0';
        return 1;
    }
    if (!(fabs(x) >= 1e308) && digits_of(x, prec, &r, &e))
        return spell_digits(buf, x < 0, r, prec, e);
    return format_general(buf, x, prec);
}

static int clamp_prec(int prec)
{
    return prec < 1 ? 1 : prec > 17 ? 17 : prec;
}

/* The row loop, inlined with its precision a constant where it is the
 * usual one (AMCIK_AMC_PRECISION, 6: every writer's default), so that the
 * digits of that case come out of straight-line code. */
static inline __attribute__((always_inline)) size_t row(char *p, const double *v, const int *at,
                                                        int n, int prec)
{
    char *p0 = p;
    for (int i = 0; i < n; i++) {
        p += format_one(p, v[at ? at[i] : i], prec);
        *p++ = ' ';
    }
    return (size_t)(p - p0) - (n > 0);
}

size_t amcik_format_g(char *buf, double x, int prec)
{
    if (prec == 6)
        return format_one(buf, x, 6);
    return format_one(buf, x, clamp_prec(prec));
}

#if FAST_PATH && defined(__SIZEOF_INT128__)
/* A row in batches: first the digits of a batch of values together, then
 * their spelling one by one.  The first half has no branch, so it runs
 * eight values at once where the hardware has AVX-512 (x86-64-v4:
 * 64-bit lanes with integer multiplication, conversion to and from
 * doubles and compares into masks); the bytes are the same either way,
 * every lane's operation the same IEEE operation on the same operands as
 * the scalar loop's (no contraction in ISO C mode).  The rows of a
 * 2,422-frame BVH clip at 6 digits: 11.8 -> 8.5 ns a value on an AVX-512
 * machine, the scalar loop alone about 11.1. */
enum { BATCH = 32 };

#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
#define ROW_AVX512 1
#include <immintrin.h>
#else
#define ROW_AVX512 0
#endif

/* digits_of()'s first, double, path on x[0..n) at once: the digits r[i]
 * and exponent e[i]; bit i of the result 0 where it does not decide (zero,
 * a subnormal, |x| 10^k out of the exact powers' reach, a near-tie; then
 * format_one()). */
static inline __attribute__((always_inline)) uint32_t batch_digits(const double *x, int n,
                                                                   int prec, int64_t *r,
                                                                   int64_t *e)
{
    uint32_t ok = 0;
    for (int i = 0; i < n; i++) {
        uint64_t bits;
        memcpy(&bits, &x[i], sizeof bits);
        const int64_t be = (int64_t)(bits >> 52 & 0x7ff);
        const int64_t ex = ((be - 1023) * 646456993) >> 31;
        const int64_t k = prec - 1 - ex;
        int good = (be != 0) & ((uint64_t)(k - 1) < 22u);
        const int64_t kc = good ? k : 1;
        const double a = good ? fabs(x[i]) : 1.0;
        const double y0 = a * exact_pow10[kc], y1 = a * exact_pow10[kc - 1];
        const int up10 = y0 >= exact_pow10[prec];
        const double y = up10 ? y1 : y0;
        int64_t fl = (int64_t)y;
        const double d = y - (double)fl;
        good &= fabs(d - 0.5) > y * 0x1p-52;
        fl += d > 0.5;
        const int wrap = fl == (int64_t)pow10_u64[prec];
        r[i] = wrap ? (int64_t)pow10_u64[prec - 1] : fl;
        e[i] = ex + up10 + wrap;
        ok |= (uint32_t)good << i;
    }
    return ok;
}

#if ROW_AVX512
/* batch_digits() eight lanes at a time, n a multiple of 8. */
static __attribute__((target("avx512f,avx512dq"))) uint32_t batch_digits_avx512(const double *x,
                                                                                  int n, int prec,
                                                                                  int64_t *r,
                                                                                  int64_t *e)
{
    const __m512i one = _mm512_set1_epi64(1), p10 = _mm512_set1_epi64((int64_t)pow10_u64[prec]),
                  p10lo = _mm512_set1_epi64((int64_t)pow10_u64[prec - 1]);
    const __m512d top = _mm512_set1_pd(exact_pow10[prec]), half = _mm512_set1_pd(0.5);
    uint32_t ok = 0;
    for (int i = 0; i < n; i += 8) {
        const __m512d xv = _mm512_loadu_pd(x + i);
        const __m512i be = _mm512_and_si512(_mm512_srli_epi64(_mm512_castpd_si512(xv), 52),
                                            _mm512_set1_epi64(0x7ff));
        const __m512i ex = _mm512_srai_epi64(
            _mm512_mullo_epi64(_mm512_sub_epi64(be, _mm512_set1_epi64(1023)),
                               _mm512_set1_epi64(646456993)),
            31);
        const __m512i k = _mm512_sub_epi64(_mm512_set1_epi64(prec - 1), ex);
        __mmask8 good = _mm512_test_epi64_mask(be, be) &
                        _mm512_cmplt_epu64_mask(_mm512_sub_epi64(k, one), _mm512_set1_epi64(22));
        const __m512i kc = _mm512_mask_blend_epi64(good, one, k);
        const __m512d a = _mm512_mask_blend_pd(good, _mm512_set1_pd(1.0), _mm512_abs_pd(xv));
        const __m512d y0 = _mm512_mul_pd(a, _mm512_i64gather_pd(kc, exact_pow10, 8));
        const __m512d y1 =
            _mm512_mul_pd(a, _mm512_i64gather_pd(_mm512_sub_epi64(kc, one), exact_pow10, 8));
        const __mmask8 up10 = _mm512_cmp_pd_mask(y0, top, _CMP_GE_OQ);
        const __m512d y = _mm512_mask_blend_pd(up10, y0, y1);
        __m512i fl = _mm512_cvttpd_epi64(y);
        const __m512d d = _mm512_sub_pd(y, _mm512_cvtepi64_pd(fl));
        good &= _mm512_cmp_pd_mask(_mm512_abs_pd(_mm512_sub_pd(d, half)),
                                   _mm512_mul_pd(y, _mm512_set1_pd(0x1p-52)), _CMP_GT_OQ);
        fl = _mm512_mask_add_epi64(fl, _mm512_cmp_pd_mask(d, half, _CMP_GT_OQ), fl, one);
        const __mmask8 wrap = _mm512_cmpeq_epi64_mask(fl, p10);
        _mm512_storeu_si512(r + i, _mm512_mask_blend_epi64(wrap, fl, p10lo));
        const __m512i ey = _mm512_mask_add_epi64(ex, up10, ex, one);
        _mm512_storeu_si512(e + i, _mm512_mask_add_epi64(ey, wrap, ey, one));
        ok |= (uint32_t)good << i;
    }
    return ok;
}
#endif

static inline __attribute__((always_inline)) char *batch(char *p, const double *x, int n,
                                                         int prec, int wide)
{
    int64_t r[BATCH], e[BATCH];
#if ROW_AVX512
    const uint32_t ok = wide ? batch_digits_avx512(x, (n + 7) & ~7, prec, r, e)
                             : batch_digits(x, n, prec, r, e);
#else
    (void)wide;
    const uint32_t ok = batch_digits(x, n, prec, r, e);
#endif
    for (int i = 0; i < n; i++) {
        if (ok >> i & 1)
            p += spell_digits(p, x[i] < 0, (uint64_t)r[i], prec, (int)e[i]);
        else
            p += format_one(p, x[i], prec);
        *p++ = ' ';
    }
    return p;
}

/* The row for prec <= 15 (digits_of()'s double path), precision 6
 * inlined as a constant. */
static size_t row_batched(char *p, const double *v, const int *at, int n, int prec)
{
#if ROW_AVX512
    const int wide = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#else
    const int wide = 0;
#endif
    char *p0 = p;
    double x[BATCH];
    for (int i0 = 0; i0 < n; i0 += BATCH) {
        const int m = n - i0 < BATCH ? n - i0 : BATCH;
        for (int i = 0; i < m; i++)
            x[i] = v[at ? at[i0 + i] : i0 + i];
        for (int i = m; i < ((m + 7) & ~7); i++)
            x[i] = 0;
        p = prec == 6 ? batch(p, x, m, 6, wide) : batch(p, x, m, prec, wide);
    }
    return (size_t)(p - p0) - (n > 0);
}
#endif

size_t amcik_format_g_row(char *p, const double *v, const int *at, int n, int prec)
{
    prec = clamp_prec(prec);
#if FAST_PATH && defined(__SIZEOF_INT128__)
    if (prec <= 15)
        return row_batched(p, v, at, n, prec);
#endif
    if (prec == 6)
        return row(p, v, at, n, 6);
    return row(p, v, at, n, prec);
}

double amcik_round_g(double x, int prec)
{
    if (!isfinite(x))
        return x;
    if (x == 0)
        return 0.0;   /* written "0" */
    if (prec >= 17)
        return x;     /* 17 digits give every double back */
    if (prec < 1)
        prec = 1;
#if FAST_PATH
    /* The digits r 10^t as strtod reads them: one correctly rounded
     * operation on exact operands when r <= 2^53 and |t| <= 22 (Clinger
     * 1990), as in amcik_scan_double. */
    uint64_t r;
    int e;
    if (!(fabs(x) >= 1e308) && digits_of(x, prec, &r, &e)) {
        int t = e - prec + 1;
        if (r <= (UINT64_C(1) << 53) && t >= -22 && t <= 22) {
            double v = (double)r;
            v = t < 0 ? v / exact_pow10[-t] : v * exact_pow10[t];
            return x < 0 ? -v : v;
        }
    }
#endif
    char buf[AMCIK_NUM_BUF];
    size_t n = amcik_format_g(buf, x, prec);
    const char *stop;
    double v;
    amcik_scan_double(buf, buf + n, &stop, &v);
    return v;
}
