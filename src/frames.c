/*
 * frames.c - frame selections: parsing the text form, appending, copying
 * and membership (see frames.h).  The text form, spaces and tabs allowed
 * around every token:
 *
 *   selection ::= "all" | item ("," item)*
 *   item      ::= NUMBER | NUMBER "-" NUMBER      inclusive, first <= last
 *   NUMBER    ::= [0-9]+                          0 .. AMCIK_FRAME_MAX
 *
 * Ranges are kept in the order written, neither sorted nor merged, so that
 * an error found later (a range outside the motion) can point at the range
 * the user wrote.  Membership is a linear scan: selections are a handful of
 * ranges and are asked once per frame.
 */
#include "amcik/frames.h"

#include <stdlib.h>
#include <string.h>

void amcik_frameset_init(amcik_frameset *fs)
{
    memset(fs, 0, sizeof *fs);
}

void amcik_frameset_release(amcik_frameset *fs)
{
    if (!fs)
        return;
    free(fs->ranges);
    amcik_frameset_init(fs);
}

int amcik_frameset_copy(amcik_frameset *dst, const amcik_frameset *src, amcik_error *err)
{
    amcik_frameset_init(dst);
    if (src->n > 0) {
        dst->ranges = malloc((size_t)src->n * sizeof *dst->ranges);
        if (!dst->ranges)
            return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        memcpy(dst->ranges, src->ranges, (size_t)src->n * sizeof *dst->ranges);
    }
    dst->all = src->all;
    dst->n = src->n;
    return AMCIK_OK;
}

int amcik_frameset_add(amcik_frameset *fs, long first, long last, long line, long column,
                       amcik_error *err)
{
    if (first < 0 || first > last)
        return amcik_fail(err, AMCIK_E_ARG, NULL, line, column,
                          "invalid frame range %ld-%ld", first, last);
    amcik_frame_range *r = realloc(fs->ranges, ((size_t)fs->n + 1) * sizeof *r);
    if (!r)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, line, column, "out of memory");
    fs->ranges = r;
    r[fs->n++] = (amcik_frame_range){first, last, line, column};
    return AMCIK_OK;
}

int amcik_frameset_contains(const amcik_frameset *fs, long num)
{
    if (fs->all)
        return 1;
    for (int i = 0; i < fs->n; i++)
        if (fs->ranges[i].first <= num && num <= fs->ranges[i].last)
            return 1;
    return 0;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t';
}

static const char *skip_space(const char *p, const char *end)
{
    while (p < end && is_space(*p))
        p++;
    return p;
}

static const char *trim_end(const char *start, const char *end)
{
    while (end > start && is_space(end[-1]))
        end--;
    return end;
}

static int is_word(const char *p, const char *end, const char *word)
{
    size_t n = strlen(word);
    return (size_t)(end - p) == n && memcmp(p, word, n) == 0;
}

/* Reads the digits at *p into *num.  Returns 0 when there are none, -1 when
 * the number exceeds AMCIK_FRAME_MAX, 1 otherwise. */
static int read_number(const char **p, const char *end, long *num)
{
    const char *q = *p;
    long v = 0;
    int big = 0;
    while (q < end && *q >= '0' && *q <= '9') {
        /* Saturate instead of overflowing: only "too large" matters. */
        if (!big && (v = v * 10 + (*q - '0')) > AMCIK_FRAME_MAX)
            big = 1;
        q++;
    }
    if (q == *p)
        return 0;
    *p = q;
    *num = v;
    return big ? -1 : 1;
}

/* One item, [start, end) trimmed, parsed into *first..*last. */
static int parse_item(const char *start, const char *end, const char *path, long line,
                      long col, long *first, long *last, amcik_error *err)
{
    int len = (int)(end - start);
    const char *p = start;
    if (start == end)
        return amcik_fail(err, AMCIK_E_DATA, path, line, col,
                          "expected a frame number or range like '10-20', found nothing");
    if (is_word(start, end, "all"))
        return amcik_fail(err, AMCIK_E_DATA, path, line, col,
                          "'all' cannot be combined with frame numbers");
    int r1 = read_number(&p, end, first), r2 = 1;
    *last = *first;
    p = skip_space(p, end);
    if (r1 != 0 && p < end && *p == '-') {
        p = skip_space(p + 1, end);
        r2 = read_number(&p, end, last);
    }
    if (r1 == 0 || r2 == 0 || p != end)
        return amcik_fail(err, AMCIK_E_DATA, path, line, col,
                          "expected a frame number or range like '10-20', found '%.*s'", len,
                          start);
    if (r1 < 0 || r2 < 0)
        return amcik_fail(err, AMCIK_E_DATA, path, line, col,
                          "frame numbers must be at most %ld, found '%.*s'", AMCIK_FRAME_MAX,
                          len, start);
    if (*first > *last)
        return amcik_fail(err, AMCIK_E_DATA, path, line, col,
                          "frame range '%.*s' ends before it starts", len, start);
    return AMCIK_OK;
}

int amcik_frameset_parse(amcik_frameset *fs, const char *text, const char *path, long line,
                         long column, amcik_error *err)
{
    const char *end = text + strlen(text);
    const char *p = skip_space(text, end);
    const char *last_char = trim_end(p, end);
    int n0 = fs->n, rc = AMCIK_OK;
    if (is_word(p, last_char, "all")) {
        if (fs->n > 0)
            return amcik_fail(err, AMCIK_E_DATA, path, line, column > 0 ? column + (p - text) : 0,
                              "'all' cannot be combined with frame numbers");
        fs->all = 1;
        return AMCIK_OK;
    }
    if (fs->all)
        return amcik_fail(err, AMCIK_E_DATA, path, line, column > 0 ? column + (p - text) : 0,
                          "'all' cannot be combined with frame numbers");
    for (;;) {
        p = skip_space(p, end);
        const char *comma = memchr(p, ',', (size_t)(end - p));
        const char *stop = comma ? comma : end;
        long col = column > 0 ? column + (p - text) : 0;
        long first = 0, last = 0;
        rc = parse_item(p, trim_end(p, stop), path, line, col, &first, &last, err);
        if (rc == AMCIK_OK)
            rc = amcik_frameset_add(fs, first, last, line, col, err);
        if (rc != AMCIK_OK || !comma)
            break;
        p = comma + 1;
    }
    if (rc != AMCIK_OK)
        fs->n = n0;   /* as it was: the grown buffer is kept, its extra ranges dropped */
    return rc;
}
