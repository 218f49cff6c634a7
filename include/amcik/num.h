/*
 * num.h - decimal numbers as amcik reads and writes them.
 *
 * One definition of a number's spelling for every format (ASF, AMC, and the
 * statistics): the readers scan with amcik_scan_double(), the writers print
 * with amcik_format_g(), and amcik_round_g() is the value an outside program
 * finds when it reads back what amcik_format_g() wrote, which is the value
 * every figure amcik reports must be computed from.
 */
#ifndef AMCIK_NUM_H
#define AMCIK_NUM_H

#include <stddef.h>

/* Strict decimal numbers, shared by the readers:
 *   NUM ::= [+-]? (D+ ('.' D*)? | '.' D+) ([eE] [+-]? D+)?
 * no hex, no "nan" or "inf", no leading blanks.  amcik_scan_double() reads
 * the longest prefix of [p, end) matching NUM, sets *stop past it and *out
 * to the nearest double, bit for bit what strtod() gives for the same
 * characters (in the C locale).  The caller checks that *stop is at a
 * delimiter, so "1.5x" is rejected by the caller, not here.  Underflow to a
 * subnormal or to zero is accepted (that is still the nearest double);
 * overflow is AMCIK_NUM_RANGE.  A number of more than AMCIK_NUM_LEN_MAX
 * characters that the exact fast path cannot take is refused with
 * AMCIK_NUM_LONG rather than copied to the heap. */
#define AMCIK_NUM_LEN_MAX 511
enum amcik_num_status {
    AMCIK_NUM_OK = 0,
    AMCIK_NUM_SYNTAX,    /* no number at p; *stop == p */
    AMCIK_NUM_RANGE,     /* magnitude too large for a double */
    AMCIK_NUM_LONG       /* longer than AMCIK_NUM_LEN_MAX and not on the fast path */
};
int amcik_scan_double(const char *p, const char *end, const char **stop, double *out);

/* Room for any amcik_format_g() output with its NUL. */
#define AMCIK_NUM_BUF 32

/* Writes x with prec significant digits (1..17) in the "%.*g" spelling into
 * buf (AMCIK_NUM_BUF bytes), NUL-terminated, a negative zero as "0";
 * returns the length.  x must be finite.  Where prec digits would round x
 * past DBL_MAX (1.7976931348623157e308 is "1.8e+308" at 2 or 3 digits),
 * which no reader accepts, x gets the fewest more digits that read back:
 * everything amcik writes, amcik reads. */
size_t amcik_format_g(char *buf, double x, int prec);

/* Whether c separates values on a line of a text format: space, tab, CR,
 * VT or FF (the BVH reader's blanks and amcik_scan_row()'s). */
static inline int amcik_is_blank(int c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* A row of values as a reader finds them: up to n numbers, each after
 * blanks (space, tab, CR, VT, FF) and followed by one or by ce, into
 * out[at[0]], ..., out[at[n-1]] (at NULL: out[0], ...), each the double
 * amcik_scan_double() reads.  Returns how many were read: it stops before
 * the blanks of the first that is missing, is no number or runs into
 * something else, *stop there (after the last one read), so that the
 * caller can say what is wrong with it.  The same as a call of
 * amcik_scan_double() a value, without the call: a BVH frame line is one
 * row. */
int amcik_scan_row(const char *s, const char *ce, int n, const int *at, double *out,
                   const char **stop);

/* A row of values as a writer's line holds them: v[at[0]], ..., v[at[n-1]]
 * (at NULL: v[0], ..., v[n-1]), each as amcik_format_g(.., prec) spells
 * it, one blank between two, at p, which has room for n * (AMCIK_NUM_BUF +
 * 1) bytes (those past the returned length are scratch; no NUL).  The
 * same bytes as a call of amcik_format_g() a value, without a call, the
 * precision's check and a buffer each: a BVH frame line is one row. */
size_t amcik_format_g_row(char *p, const double *v, const int *at, int n, int prec);

/* The double that amcik_scan_double() reads from amcik_format_g(x, prec):
 * x rounded to prec significant digits, as written.  Finite for finite x
 * (see above); idempotent (rounding a rounded value again changes
 * nothing); non-finite x is returned as it is. */
double amcik_round_g(double x, int prec);

#endif
