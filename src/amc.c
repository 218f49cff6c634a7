/*
 * amc.c - Acclaim AMC motions: a fast exact reader and a byte-exact writer.
 *
 * The grammar the reader accepts (lines end in LF or CRLF; WS is spaces and
 * tabs; NUM as in asf.h, finite; a leading UTF-8 byte order mark is kept in
 * the header bytes and otherwise ignored):
 *
 *   file    ::= header frame*                   -- not empty: some non-blank line
 *   header  ::= (blank | comment | keyword)*    -- kept verbatim in m->header
 *   comment ::= WS* '#' ANY* NL
 *   keyword ::= WS* ':' WORD ANY* NL            -- ':DEGREES' / ':RADIANS' set the unit,
 *                                                  ':SAMPLES-PER-SECOND' NUM the frame rate;
 *                                                  others but ':FULLY-SPECIFIED' warn
 *   frame   ::= WS* DIGIT+ WS* TAIL NL (bone | blank | comment)*
 *   bone    ::= WS* NAME (WS+ NUM){n_dof} WS* TAIL NL
 *   TAIL    ::= ('#' ANY*)?                     -- a comment after the values
 *
 * A file that ends inside its last frame (bone lines missing at the end, or
 * an error in a last line without its newline) is "truncated?": an error,
 * or with allow_truncated the frames before it (amc.h).
 *
 * Every bone of the skeleton with at least one dof has exactly one line per
 * frame, in any order; a bone without dof has none.  Frame numbers strictly
 * increase.  A file with a header and no frame is a valid motion of zero
 * frames; a file with no non-blank line at all is refused, since that is
 * what a failed export leaves behind.
 *
 * Speed: one memchr() per line, names matched first against the bone the
 * previous frame had at the same position (capture sessions repeat their
 * order), numbers through amcik_scan_double()'s exact fast path, and every
 * array sized once from a count of the newlines (a frame has at least
 * n_lines + 1 lines, so that count bounds the frames), then trimmed; an
 * index without values, 16 bytes a frame, from a guess that grows.
 *
 * Exactness: each source line owns the bytes from its start to the start of
 * the next non-blank, non-comment line, so blank lines, comments and line
 * ends travel with the line before them and an unchanged frame is one
 * fwrite() of its bytes.
 */
#include "amcik/amc.h"
#include "amcik/num.h"
#include "amcik/asf.h"
#include "amcik/io.h"
#include "amcik/bigmem.h"
#include "amcik/textout.h"
#include "amcik/pool.h"

#include <limits.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <math.h>

#if defined(__GNUC__)
#define PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define PRINTF(a, b)
#endif

void amcik_motion_init(amcik_motion *m)
{
    memset(m, 0, sizeof *m);
}

void amcik_motion_release(amcik_motion *m)
{
    if (!m)
        return;
    free(m->header);
    free(m->frame_number);
    amcik_big_free(m->values, m->values_map);
    amcik_read_free(m->text, m->text_map);
    free(m->frame_off);
    free(m->line_off);
    free(m->line_bone);
    free(m->dirty);
    free(m->file_chan);
    free(m->digits);
    amcik_motion_init(m);
}

/* malloc of a * b * size bytes, refusing overflow; a zero size gives NULL
 * and success, so that empty arrays need no special case. */
static int alloc_array(void **out, size_t a, size_t b, size_t size, int zero)
{
    *out = NULL;
    if (a == 0 || b == 0)
        return 0;
    if (a > SIZE_MAX / b || a * b > SIZE_MAX / size)
        return -1;
    *out = zero ? calloc(a * b, size) : malloc(a * b * size);
    return *out ? 0 : -1;
}

/* Shrinks an array to its final size; keeps the old block if realloc fails. */
static void *shrink(void *p, size_t bytes)
{
    if (!p)
        return NULL;
    if (bytes == 0) {
        free(p);
        return NULL;
    }
    void *q = realloc(p, bytes);
    return q ? q : p;
}

/* ------------------------------------------------------------------------ */
/* Reading                                                                   */

typedef struct amc_parser {
    const amcik_skeleton *sk;
    amcik_motion *m;
    const char *text, *end;
    const char *path;
    amcik_error *err;
    long lineno;
    const char *line, *ce;    /* current line and the end of its content */
    long cap;                 /* frames the arrays hold */
    unsigned char *name_len;  /* n_bones */
    int *hash;                /* bone index + 1, 0 empty */
    size_t mask;
    int *dof_bones;           /* n_lines: the bones with dof, in skeleton order */
    long *seen_frame;         /* n_bones: last frame index the bone's line was in */
    long *seen_line;          /* n_bones: and the line number there */
    const amcik_amc_read_options *opt;   /* never NULL */
    long frame;               /* index of the frame being read, -1 before the first */
    int in_bone_line;         /* an error now is in a bone line ... */
    int unterminated;         /* ... of a last line without its newline */
    size_t data_end;          /* end of the frames kept: the file, or where a cut frame starts */
    long rate_line;           /* line of :SAMPLES-PER-SECOND, 0 when none */
    int index;                /* line tables of two frames only (an index); 2: values too */
    int values_known;         /* lines checked and values kept already (a window of an index) */
    const char *start;        /* where the lines read begin: text, or a part's first frame line */
    const char *more;         /* a part's but the last: the end of the text its frame line at end leads on to */
} amc_parser;

/* The row of frame f in the line tables: f, or in an index one of two
 * rows (the previous frame's line order is the next one's guess). */
static size_t row_of(const amc_parser *P, long f)
{
    return P->index ? (size_t)(f & 1) : (size_t)f;
}

/* An index that keeps no values checks each frame's in one of two scratch
 * rows. */
static int scratch_values(const amc_parser *P)
{
    return P->index == 2;
}

static size_t values_row(const amc_parser *P, long f)
{
    return scratch_values(P) ? (size_t)(f & 1) : (size_t)f;
}

static int PRINTF(3, 4) fail_at(amc_parser *P, const char *at, const char *fmt, ...)
{
    char msg[sizeof P->err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    amcik_fail(P->err, AMCIK_E_DATA, P->path, P->lineno, (long)(at - P->line) + 1, "%s", msg);
    amcik_error_set_context(P->err, P->line, (size_t)(P->ce - P->line));
    return AMCIK_E_DATA;
}

/* Moves the error position to the end of the file (just past its last
 * character), for what is missing there. */
static void at_eof(amc_parser *P)
{
    if (P->end == P->text || P->end[-1] == '\n') {
        P->lineno++;
        P->line = P->ce = P->end;
    } else {
        P->ce = P->end;
    }
}

static void PRINTF(3, 4) warn_at(amc_parser *P, const char *at, const char *fmt, ...)
{
    if (!P->opt->warn)
        return;
    char msg[sizeof P->err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    amcik_error w;
    amcik_fail(&w, AMCIK_OK, P->path, P->lineno, (long)(at - P->line) + 1, "%s", msg);
    amcik_error_set_context(&w, P->line, (size_t)(P->ce - P->line));
    P->opt->warn(P->opt->warn_ctx, &w);
}

static int nomem(amc_parser *P)
{
    return amcik_fail(P->err, AMCIK_E_NOMEM, P->path, 0, 0, "out of memory");
}


static int is_ws(int c)
{
    return c == ' ' || c == '\t';
}

/* The token at s, up to a blank or the end of the content. */
static size_t tok_len(const char *s, const char *ce)
{
    const char *t = s;
    while (t < ce && !is_ws(*t))
        t++;
    return (size_t)(t - s);
}

/* A token for an error message, or the NUL byte inside it: a NUL would
 * silently cut the message short. */
static int bad_token(amc_parser *P, const char *s, const char *fmt)
{
    size_t n = tok_len(s, P->ce);
    const char *z = memchr(s, '\0', n);
    if (z)
        return fail_at(P, z, "unexpected NUL byte");
    return fail_at(P, s, fmt, amcik_show(s, n).s);
}

/* Like bad_token(), with the bone's name kept out of the format string. */
static int bad_value(amc_parser *P, const char *s, const char *bone)
{
    size_t n = tok_len(s, P->ce);
    const char *z = memchr(s, '\0', n);
    if (z)
        return fail_at(P, z, "unexpected NUL byte");
    return fail_at(P, s, "expected a number for bone '%s', found '%s'", bone, amcik_show(s, n).s);
}

static size_t name_hash(const char *s, size_t n)
{
    uint64_t h = 1469598103934665603ULL;   /* FNV-1a */
    for (size_t i = 0; i < n; i++)
        h = (h ^ (unsigned char)s[i]) * 1099511628211ULL;
    return (size_t)h;
}

static int lookup(const amc_parser *P, const char *s, size_t n)
{
    for (size_t i = name_hash(s, n) & P->mask;; i = (i + 1) & P->mask) {
        int b = P->hash[i] - 1;
        if (b < 0)
            return -1;
        if (P->name_len[b] == n && memcmp(P->sk->bones[b].name, s, n) == 0)
            return b;
    }
}

static int setup(amc_parser *P)
{
    const amcik_skeleton *sk = P->sk;
    int nb = sk->n_bones, nl = 0;
    size_t size = 16;
    while (size < 2 * (size_t)nb)
        size *= 2;
    P->mask = size - 1;
    P->name_len = malloc((size_t)nb);
    P->hash = calloc(size, sizeof *P->hash);
    P->dof_bones = malloc((size_t)nb * sizeof *P->dof_bones);
    P->seen_frame = malloc((size_t)nb * sizeof *P->seen_frame);
    P->seen_line = malloc((size_t)nb * sizeof *P->seen_line);
    if (!P->name_len || !P->hash || !P->dof_bones || !P->seen_frame || !P->seen_line)
        return nomem(P);
    for (int b = 0; b < nb; b++) {
        const char *name = sk->bones[b].name;
        size_t n = strnlen(name, AMCIK_NAME_MAX - 1);
        P->name_len[b] = (unsigned char)n;
        P->seen_frame[b] = -1;
        if (sk->bones[b].n_dof > 0)
            P->dof_bones[nl++] = b;
        if (lookup(P, name, n) >= 0)
            continue;   /* a duplicate name: the first one wins, as in find_bone */
        size_t i = name_hash(name, n) & P->mask;
        while (P->hash[i])
            i = (i + 1) & P->mask;
        P->hash[i] = b + 1;
    }
    P->m->n_lines = nl;
    return AMCIK_OK;
}

/* A clip's values (read, indexed or made) in huge pages (bigmem.h), since
 * touching a clip's worth of fresh 4 KiB pages costs more than parsing
 * them on a virtual machine.  Replaces (and copies) any values m has. */
static int alloc_big_values(amcik_motion *m, size_t frames)
{
    size_t nc = (size_t)m->n_channels;
    if (nc && frames > SIZE_MAX / nc / sizeof(double))
        return -1;
    size_t size = frames * nc * sizeof(double);
    double *v = amcik_big_alloc(size);
    if (!v)
        return -1;
    if (m->values)
        memcpy(v, m->values, m->values_map < size ? m->values_map : size);
    amcik_big_free(m->values, m->values_map);
    m->values = v;
    m->values_map = size;
    return 0;
}

static int alloc_frames(amc_parser *P, long cap)
{
    amcik_motion *m = P->m;
    size_t c = (size_t)cap, nl = (size_t)m->n_lines, nc = (size_t)m->n_channels;
    size_t rows = P->index ? 2 : c, value_rows = scratch_values(P) ? 2 : c;
    if (alloc_array((void **)&m->frame_number, c, 1, sizeof *m->frame_number, 0) ||
        alloc_array((void **)&m->frame_off, c + 1, 1, sizeof *m->frame_off, 0) ||
        alloc_array((void **)&m->line_off, rows, nl, sizeof *m->line_off, 0) ||
        alloc_array((void **)&m->line_bone, rows, nl, sizeof *m->line_bone, 0) ||
        (!scratch_values(P) ? alloc_big_values(m, c)
                            : alloc_array((void **)&m->values, value_rows, nc, sizeof *m->values, 0)))
        return nomem(P);
    P->cap = cap;
    return AMCIK_OK;
}

static int grow(void **p, size_t n, size_t size)
{
    if (n == 0)
        return 0;
    void *q = realloc(*p, n * size);
    if (!q)
        return -1;
    *p = q;
    return 0;
}

/* Reached when a guess (frames_guess) was short; with frames_bound, only if
 * that bound were wrong, kept so that a mistake there costs speed, not
 * memory safety. */
static int grow_frames(amc_parser *P)
{
    amcik_motion *m = P->m;
    size_t c = 2 * (size_t)P->cap + 16, nl = (size_t)m->n_lines, nc = (size_t)m->n_channels;
    size_t rows = P->index ? 2 : c, value_rows = scratch_values(P) ? 2 : c;
    if ((nl && c > SIZE_MAX / nl / sizeof(uint32_t)) || (nc && c > SIZE_MAX / nc / sizeof(double)) ||
        grow((void **)&m->frame_number, c, sizeof *m->frame_number) ||
        grow((void **)&m->frame_off, c + 1, sizeof *m->frame_off) ||
        grow((void **)&m->line_off, rows * nl, sizeof *m->line_off) ||
        grow((void **)&m->line_bone, rows * nl, sizeof *m->line_bone) ||
        (!scratch_values(P) ? alloc_big_values(m, c)
                            : grow((void **)&m->values, value_rows * nc, sizeof *m->values)))
        return nomem(P);
    P->cap = (long)c;
    return AMCIK_OK;
}

static int keyword_is(const char *q, size_t n, const char *word)
{
    if (strlen(word) != n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if ((q[i] >= 'a' && q[i] <= 'z' ? q[i] - 'a' + 'A' : q[i]) != word[i])
            return 0;
    return 1;
}

/* The end of a line's content: its end, or a '#' comment after blanks. */
static int at_end(const char *s, const char *ce)
{
    return s == ce || *s == '#';
}

/* ":SAMPLES-PER-SECOND N": the clip's frame rate, a positive number. */
static int frame_rate(amc_parser *P, const char *q, size_t n)
{
    const char *s = q + n, *stop;
    double v = 0;
    while (s < P->ce && is_ws(*s))
        s++;
    if (P->rate_line)
        return fail_at(P, q, "duplicate '%s' (first on line %ld)", amcik_show(q, n).s, P->rate_line);
    if (at_end(s, P->ce))
        return fail_at(P, s, "expected a frame rate after '%s', found end of line", amcik_show(q, n).s);
    int st = amcik_scan_double(s, P->ce, &stop, &v);
    if (st != AMCIK_NUM_OK || (stop < P->ce && !is_ws(*stop)) || !(v > 0))
        return bad_token(P, s, "expected a positive frame rate, found '%s'");
    while (stop < P->ce && is_ws(*stop))
        stop++;
    if (!at_end(stop, P->ce))
        return bad_token(P, stop, "expected end of line after the frame rate, found '%s'");
    P->m->frame_rate = v;
    P->rate_line = P->lineno;
    return AMCIK_OK;
}

static int header_keyword(amc_parser *P, const char *q, int *unit, long *unit_line)
{
    size_t n = tok_len(q, P->ce);
    int rad = keyword_is(q, n, ":RADIANS") ? 1 : keyword_is(q, n, ":DEGREES") ? 0 : -1;
    if (keyword_is(q, n, ":SAMPLES-PER-SECOND"))
        return frame_rate(P, q, n);
    int known = rad >= 0 || keyword_is(q, n, ":FULLY-SPECIFIED");
    if (known) {
        const char *s = q + n;
        while (s < P->ce && is_ws(*s))
            s++;
        if (!at_end(s, P->ce))
            return bad_token(P, s, "expected end of line after the keyword, found '%s'");
    }
    if (rad < 0) {
        /* Kept in the header bytes either way. */
        if (!known)
            warn_at(P, q, "unknown keyword '%s' kept in the header", amcik_show(q, n).s);
        return AMCIK_OK;
    }
    if (*unit >= 0 && *unit != rad)
        return fail_at(P, q, "'%s' contradicts '%s' on line %ld", amcik_show(q, n).s,
                       rad ? ":DEGREES" : ":RADIANS", *unit_line);
    if (*unit < 0 && rad != P->sk->angle_rad)
        warn_at(P, q, "'%s' disagrees with the skeleton's ':units angle %s': the motion's values "
                "are read as %s", amcik_show(q, n).s, P->sk->angle_rad ? "rad" : "deg",
                rad ? "radians" : "degrees");
    *unit = rad;
    *unit_line = P->lineno;
    return AMCIK_OK;
}

static int missing_bone(amc_parser *P, long f, const char *at)
{
    const amcik_skeleton *sk = P->sk;
    for (int i = 0; i < P->m->n_lines; i++) {
        int b = P->dof_bones[i];
        if (P->seen_frame[b] != f)
            return fail_at(P, at, "frame %ld has no line for bone '%s'", P->m->frame_number[f],
                           sk->bones[b].name);
    }
    return fail_at(P, at, "frame %ld is incomplete", P->m->frame_number[f]);   /* unreachable */
}

static int unknown_bone(amc_parser *P, const char *q, size_t n)
{
    const amcik_skeleton *sk = P->sk;
    const char *z = memchr(q, '\0', n);
    if (z)
        return fail_at(P, z, "unexpected NUL byte");
    char name[AMCIK_NAME_MAX];
    const char *near = NULL;
    if (n < sizeof name) {
        memcpy(name, q, n);
        name[n] = '\0';
        near = amcik_nearest_name(name, sk->bones[0].name, (size_t)sk->n_bones, sizeof(amcik_bone));
    }
    if (near)
        return fail_at(P, q, "bone '%s' is not in the skeleton (did you mean '%s'?)", amcik_show(q, n).s,
                       near);
    return fail_at(P, q, "bone '%s' is not in the skeleton", amcik_show(q, n).s);
}

static int count_tokens(const char *s, const char *ce)
{
    int n = 0;
    while (s < ce) {
        while (s < ce && is_ws(*s))
            s++;
        if (at_end(s, ce))
            break;
        n++;
        s += tok_len(s, ce);
    }
    return n;
}

static int parse_lines(amc_parser *P)
{
    const amcik_skeleton *sk = P->sk;
    amcik_motion *m = P->m;
    const char *text = P->text, *end = P->end, *p = P->start;
    const int nl = m->n_lines, nc = m->n_channels;
    int unit = -1, any = 0;
    long unit_line = 0, f = -1;
    int k = 0;   /* bone lines so far in frame f */
    const char *frame_start = p;

    while (p < end) {
        P->lineno++;
        const char *nlp = memchr(p, '\n', (size_t)(end - p));
        const char *next = nlp ? nlp + 1 : end;
        const char *ce = nlp ? nlp : end;
        if (ce > p && ce[-1] == '\r')
            ce--;
        P->line = p;
        P->ce = ce;
        P->unterminated = nlp == NULL;
        if (ce - p > AMCIK_AMC_LINE_MAX)
            return fail_at(P, p + AMCIK_AMC_LINE_MAX, "line is longer than %d bytes",
                           AMCIK_AMC_LINE_MAX);
        const char *q = p;
        if (p == text && ce - p >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0)
            q += 3;   /* a UTF-8 byte order mark: kept in the bytes, skipped as text */
        while (q < ce && is_ws(*q))
            q++;
        if (q == ce || *q == '#') {
            any |= q < ce;
            p = next;
            continue;
        }
        any = 1;
        const char *t = q;
        if ((unsigned)(*q - '0') < 10u) {
            while (t < ce && (unsigned)(*t - '0') < 10u)
                t++;
            if (t == ce || is_ws(*t)) {
                /* A frame number line. */
                if (f >= 0 && k < nl)
                    return missing_bone(P, f, q);
                long num = 0;
                for (const char *s = q; s < t; s++) {
                    int d = *s - '0';
                    if (num > (LONG_MAX - d) / 10)
                        return fail_at(P, q, "frame number '%s' is out of range",
                                       amcik_show(q, (size_t)(t - q)).s);
                    num = num * 10 + d;
                }
                const char *s = t;
                while (s < ce && is_ws(*s))
                    s++;
                if (!at_end(s, ce))
                    return bad_token(P, s, "expected end of line after the frame number, found '%s'");
                if (f >= 0 && num <= m->frame_number[f])
                    return fail_at(P, q, "frame number %ld does not increase (the previous frame is %ld)",
                                   num, m->frame_number[f]);
                if (++f >= P->cap) {
                    int rc = grow_frames(P);
                    if (rc)
                        return rc;
                }
                m->frame_off[f] = (size_t)(p - text);
                m->frame_number[f] = num;
                P->frame = f;
                frame_start = p;
                k = 0;
                p = next;
                continue;
            }
        }
        if (*q == ':') {
            if (f >= 0)
                return bad_token(P, q, "unexpected keyword '%s' after the first frame");
            int rc = header_keyword(P, q, &unit, &unit_line);
            if (rc)
                return rc;
            p = next;
            continue;
        }
        /* A bone line. */
        P->in_bone_line = f >= 0;
        while (t < ce && !is_ws(*t))
            t++;
        size_t n = (size_t)(t - q);
        int b = -1;
        if (k < nl && f >= 0) {
            int e = f > 0 ? m->line_bone[row_of(P, f - 1) * (size_t)nl + (size_t)k] : P->dof_bones[k];
            if (P->name_len[e] == n && memcmp(sk->bones[e].name, q, n) == 0)
                b = e;
        }
        if (b < 0)
            b = lookup(P, q, n);
        if (f < 0) {
            if (b >= 0)
                return fail_at(P, q, "bone '%s' appears before the first frame number",
                               sk->bones[b].name);
            return bad_token(P, q, "expected a frame number, found '%s'");
        }
        if (b < 0)
            return unknown_bone(P, q, n);
        const amcik_bone *bone = &sk->bones[b];
        if (bone->n_dof == 0)
            return fail_at(P, q, "bone '%s' has no dof and cannot appear in a frame", bone->name);
        if (P->seen_frame[b] == f)
            return fail_at(P, q, "bone '%s' appears twice in frame %ld (first on line %ld)",
                           bone->name, m->frame_number[f], P->seen_line[b]);
        P->seen_frame[b] = f;
        P->seen_line[b] = P->lineno;
        if ((size_t)(p - frame_start) > UINT32_MAX)
            return fail_at(P, q, "frame %ld is longer than 4 GiB", m->frame_number[f]);
        size_t idx = row_of(P, f) * (size_t)nl + (size_t)k++;
        m->line_off[idx] = (uint32_t)(p - frame_start);
        m->line_bone[idx] = (uint16_t)b;
        if (P->values_known) {
            P->in_bone_line = 0;
            p = next;
            continue;
        }
        double *v = m->values + values_row(P, f) * (size_t)nc + (size_t)bone->chan_offset;
        const char *s = t;
        for (int i = 0; i < bone->n_dof; i++) {
            while (s < ce && is_ws(*s))
                s++;
            if (at_end(s, ce))
                return fail_at(P, s, "bone '%s' has %d value%s but its dof lists %d", bone->name, i,
                               i == 1 ? "" : "s", bone->n_dof);
            const char *stop;
            int st = amcik_scan_double(s, ce, &stop, &v[i]);
            if (st != AMCIK_NUM_OK || (stop < ce && !is_ws(*stop))) {
                if (st == AMCIK_NUM_RANGE && (stop == ce || is_ws(*stop)))
                    return bad_token(P, s, "value '%s' is out of range");
                if (st == AMCIK_NUM_LONG)
                    return fail_at(P, s, "value '%s' is longer than %d characters",
                                   amcik_show(s, tok_len(s, ce)).s, AMCIK_NUM_LEN_MAX);
                return bad_value(P, s, bone->name);
            }
            s = stop;
        }
        while (s < ce && is_ws(*s))
            s++;
        if (!at_end(s, ce)) {
            int extra = count_tokens(s, ce);
            return fail_at(P, s, "bone '%s' has %d values but its dof lists %d", bone->name,
                           bone->n_dof + extra, bone->n_dof);
        }
        P->in_bone_line = 0;
        p = next;
    }
    if (!any) {
        at_eof(P);
        return fail_at(P, P->line, "file is empty (expected an AMC header and frames)");
    }
    m->angle_rad = unit >= 0 ? unit : sk->angle_rad;
    if (f >= 0 && k < nl && P->more) {
        /* The frame number line that follows finds this frame incomplete,
         * as it would reading on. */
        const char *nlp = memchr(end, '\n', (size_t)(P->more - end)), *q = end;
        P->lineno++;
        P->line = end;
        P->ce = nlp ? nlp : P->more;
        if (P->ce > end && P->ce[-1] == '\r')
            P->ce--;
        while (q < P->ce && is_ws(*q))
            q++;
        return missing_bone(P, f, q);
    }
    if (f >= 0 && k < nl) {
        at_eof(P);
        P->in_bone_line = P->unterminated = 1;   /* the cut is at the end */
        for (int i = 0; i < nl; i++)
            if (P->seen_frame[P->dof_bones[i]] != f)
                return fail_at(P, P->ce, "no line for bone '%s'", sk->bones[P->dof_bones[i]].name);
    }
    m->n_frames = f + 1;
    return AMCIK_OK;
}

/* An error in the last frame, in a last line without its newline or at the
 * end of the file, is a cut file (a copy or export that stopped): it is
 * named as such, or with allow_truncated the frames before it are the
 * motion. */
static int truncated(amc_parser *P)
{
    amcik_motion *m = P->m;
    long f = P->frame;
    if (!P->opt->allow_truncated) {
        char why[sizeof P->err->msg];
        memcpy(why, P->err->msg, sizeof why);
        /* Cut to fit, the reason last: the news is the truncation. */
        int n = snprintf(P->err->msg, sizeof P->err->msg, "file ends inside frame %ld: truncated? (",
                         m->frame_number[f]);
        snprintf(P->err->msg + n, sizeof P->err->msg - (size_t)n, "%.*s)",
                 (int)(sizeof P->err->msg - (size_t)n - 2), why);
        return AMCIK_E_DATA;
    }
    if (P->opt->warn) {
        amcik_error w = *P->err;
        w.code = AMCIK_OK;
        snprintf(w.msg, sizeof w.msg, "file ends inside frame %ld: truncated; reading the %ld "
                 "complete frame%s before it", m->frame_number[f], f, f == 1 ? "" : "s");
        P->opt->warn(P->opt->warn_ctx, &w);
    }
    amcik_error_clear(P->err);
    m->n_frames = f;
    P->data_end = m->frame_off[f];
    return AMCIK_OK;
}

static int bad_skeleton(const amcik_skeleton *sk, amcik_error *err)
{
    if (!sk || sk->n_bones < 1 || !sk->bones)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "skeleton has no bones");
    if (sk->n_bones > UINT16_MAX)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "skeleton has more than %d bones", UINT16_MAX);
    return AMCIK_OK;
}

int amcik_amc_parse(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                    const char *path, amcik_error *err)
{
    return amcik_amc_parse_with(m, sk, text, len, path, NULL, err);
}

/* The newlines in [p, end), eight bytes at a time (a memchr() a line costs
 * a call per 25 bytes): a byte of x = word ^ "\n\n..." is zero exactly where
 * ((x & 0x7f..) + 0x7f..) | x has its top bit clear; those bits, shifted to
 * the bottom of each byte, add up bytewise for up to 255 words. */
static long count_lines(const char *p, const char *end)
{
    const uint64_t lo7 = 0x7f7f7f7f7f7f7f7fULL, nl = 0x0a0a0a0a0a0a0a0aULL;
    long n = 0;
    while (end - p >= 8) {
        uint64_t acc = 0;
        for (int k = 0; k < 255 && end - p >= 8; k++, p += 8) {
            uint64_t x;
            memcpy(&x, p, 8);
            x ^= nl;
            acc += (~(((x & lo7) + lo7) | x) >> 7) & 0x0101010101010101ULL;
        }
        n += (long)((acc * 0x0101010101010101ULL) >> 56);
    }
    for (; p < end; p++)
        n += *p == '\n';
    return n;
}

/* The frames [text, end) can hold at most: every frame has its number line
 * and n_lines bone lines. */
static long frames_bound(const char *text, const char *end, int n_lines)
{
    return (long)(((size_t)count_lines(text, end) + 1) / (size_t)(n_lines + 1) + 1);
}

/* Room for the frames of len bytes without counting them: an index without
 * values keeps 16 bytes a frame, so a guess that grows when short
 * (grow_frames) costs less than the 0.3 ms that counting 1.8 MB takes.
 * CMU frames are 500-800 bytes. */
static long frames_guess(size_t len)
{
    return (long)(len / 256 + 16);
}

/* ---- Parts at once -----------------------------------------------------------
 * An index read for a solve on several threads (amcik_amc_index_values_unkept)
 * is parsed in parts side by side, each from a frame number line to the next
 * part's.  What the one pass would report at each cut is then put back, cut
 * by cut in order: the part before it ending in an incomplete frame
 * (parse_lines() with P->more), an error on the cut line itself, then the
 * cut's frame number not increasing, then the part's own first error, so
 * that every message, place and warning is the one reading on would give
 * (only the first part holds the header; frames warn of nothing).  A part's
 * line numbers count from its start; the lines before it are added once the
 * parts before it are known good, and a part that failed is read again with
 * its right numbers, since its message may hold one.
 *
 * The cuts are fixed before any thread starts, at the first frame line after
 * each of n equal fractions of the text, so what a part holds never depends
 * on timing; the threads then claim the parts in order, as many as each
 * reaches.  Two halves would leave one thread waiting for the other here: a
 * worker wakes 0.04-2.9 ms after it is signalled (an idle virtual CPU
 * woken), and while both are busy the two virtual CPUs run up to 1.4x apart
 * in speed.  Halves cut where the second thread found the middle of what was
 * left when it started (the reading before this one) took 2.5-3.4 ms for
 * 1.8 MB in 7 of 8 runs, against 2.9 ms on one thread; eight parts took
 * 1.8-2.2 ms in 12 of 16 runs of the same minutes, and a late worker takes
 * fewer of them.
 * opt->split_at fixes a single cut instead (tests, fuzzing). */

/* A text worth a second thread: one started for it (no pool given) runs
 * 0.2-2 ms after it is made, so from 4 MiB on (18 MB: 30.6 -> 20 ms); a
 * pool's, started before the text was read, from 512 KiB on.  Parts per
 * thread, so that the faster thread can take more, and no part under
 * PART_MIN, whose set-up would cost more than it shares. */
#define SPLIT_MIN ((size_t)4 << 20)
#define SPLIT_MIN_WARM ((size_t)512 << 10)
#define PARTS_PER_THREAD 4
#define PARTS_MAX 64
#define PART_MIN ((size_t)128 << 10)

/* Whether [p, ce) is a frame number line and nothing else. */
static int frame_line_only(const char *p, const char *ce)
{
    while (p < ce && is_ws(*p))
        p++;
    const char *d = p;
    while (p < ce && (unsigned)(*p - '0') < 10u)
        p++;
    if (p == d)
        return 0;
    while (p < ce && is_ws(*p))
        p++;
    return p == ce;
}

/* The start of the line [p, ...) ends at, its content's end into *ce. */
static const char *line_end(const char *p, const char *end, const char **ce)
{
    const char *nlp = memchr(p, '\n', (size_t)(end - p));
    *ce = nlp ? nlp : end;
    if (*ce > p && (*ce)[-1] == '\r')
        (*ce)--;
    return nlp ? nlp + 1 : end;
}

/* The end of the first frame number line, or NULL when there is none; the
 * start of the header's last line into *last (the text when it has none). */
static const char *first_frame_end(const amc_parser *P, const char **last)
{
    const char *text = P->text, *end = P->end, *ce;
    *last = text;
    for (const char *p = text, *next; p < end; p = next) {
        next = line_end(p, end, &ce);
        if (frame_line_only(p == text && ce - p >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0 ? p + 3 : p, ce))
            return next;
        *last = p;
    }
    return NULL;
}

/* Where to cut: the first frame number line after the line that holds byte
 * `from` and after first (the first frame line's end), or NULL. */
static const char *cut_after(const amc_parser *P, const char *first, size_t from)
{
    const char *text = P->text, *end = P->end, *ce, *next = first;
    if (from >= (size_t)(end - text))
        return NULL;
    const char *mid = text + from;
    if (next <= mid) {
        const char *nlp = memchr(mid, '\n', (size_t)(end - mid));
        if (!nlp)
            return NULL;
        next = nlp + 1;
    }
    for (const char *p = next; p < end; p = next) {
        next = line_end(p, end, &ce);
        if (frame_line_only(p, ce))
            return p;
    }
    return NULL;
}

/* Where the parts start, into at: the text, then the cuts (above) for
 * `threads`, or opt->split_at's alone.  Returns how many parts. */
static int part_starts(const amc_parser *P, int threads, const char **at)
{
    size_t len = (size_t)(P->end - P->text);
    int want = P->opt->split_at ? 2 : threads * PARTS_PER_THREAD, n = 1;
    if (want > PARTS_MAX)
        want = PARTS_MAX;
    while (want > 2 && len / (size_t)want < PART_MIN)
        want--;
    at[0] = P->text;
    const char *last, *first = first_frame_end(P, &last);
    for (int k = 1; first && k < want; k++) {
        size_t from = P->opt->split_at ? P->opt->split_at : len / (size_t)want * (size_t)k;
        if (from < (size_t)(last - P->text))
            continue;   /* in the header, before its last line: no cut */
        const char *c = cut_after(P, first, from);
        if (c && c > at[n - 1])
            at[n++] = c;
    }
    return n;
}

/* A part after the first: its own parser over [start, end), the first's
 * tables, arrays of its own (made by the thread that reads it, so that the
 * first touch of their pages is shared out too). */
typedef struct part {
    amc_parser P;
    amcik_motion m;
    amcik_error err;
    int rc;
    int made;       /* its arrays were allocated */
} part;

static void part_release(part *b)
{
    b->made = 0;
    free(b->P.seen_frame);
    free(b->P.seen_line);
    amcik_motion_release(&b->m);
}

/* The part ready to read from its first line, its line numbers after `lines`. */
static void part_rewind(part *b, long lines)
{
    b->P.line = b->P.ce = b->P.start;
    b->P.lineno = lines;
    b->P.frame = -1;
    b->P.in_bone_line = b->P.unterminated = 0;
    for (int i = 0; i < b->P.sk->n_bones; i++)
        b->P.seen_frame[i] = -1;
    b->m.n_frames = 0;
    amcik_error_clear(&b->err);
    b->rc = AMCIK_OK;
}

/* Sets part b up to read [start, end) of P's text, P as it was before any
 * part was read.  AMCIK_OK or AMCIK_E_NOMEM. */
static int part_init(part *b, const amc_parser *P, const char *start, const char *end)
{
    size_t nb = (size_t)P->sk->n_bones;
    b->P = *P;
    b->P.m = &b->m;
    b->P.err = &b->err;
    b->P.start = start;
    b->P.end = end;
    b->P.more = end < P->end ? P->end : NULL;
    b->P.seen_frame = malloc(nb * sizeof *b->P.seen_frame);
    b->P.seen_line = malloc(nb * sizeof *b->P.seen_line);
    amcik_motion_init(&b->m);
    b->m.n_bones = P->m->n_bones;
    b->m.n_channels = P->m->n_channels;
    b->m.n_lines = P->m->n_lines;
    if (!b->P.seen_frame || !b->P.seen_line ||
        alloc_frames(&b->P, frames_guess((size_t)(end - start))) != AMCIK_OK) {
        part_release(b);
        return AMCIK_E_NOMEM;
    }
    part_rewind(b, 0);
    b->made = 1;
    return AMCIK_OK;
}

/* The job of the parts: each thread takes the next part not taken, part 0
 * being the caller's parser P. */
typedef struct parts_job {
    amc_parser *P;
    amc_parser start;   /* P before it read: what the other parts copy */
    const char **at;    /* where the parts start */
    part *rest;         /* parts 1 .. n - 1 */
    int n;
    atomic_int next;
    int rc;             /* part 0's */
} parts_job;

static void parse_parts(void *ctx, int worker)
{
    parts_job *j = ctx;
    (void)worker;
    for (int k; (k = atomic_fetch_add_explicit(&j->next, 1, memory_order_relaxed)) < j->n;) {
        if (k == 0) {
            j->rc = parse_lines(j->P);
            continue;
        }
        part *b = &j->rest[k - 1];
        if (part_init(b, &j->start, j->at[k], k + 1 < j->n ? j->at[k + 1] : j->start.end) == AMCIK_OK)
            b->rc = parse_lines(&b->P);
    }
}

/* Part b put after what P holds, as reading on would find it (above), its
 * cut line the line after P->lineno.  Returns the status. */
static int join_part(amc_parser *P, part *b)
{
    amcik_motion *m = P->m;
    if (!b->made)
        return nomem(P);
    const char *cut = b->P.start;
    long fa = m->n_frames, before = P->lineno;
    /* An error on the cut line comes first: the part then never read its
     * first frame number (b->P.frame < 0). */
    if (b->P.frame >= 0 && b->m.frame_number[0] <= m->frame_number[fa - 1]) {
        const char *q = cut;
        P->lineno = before + 1;
        P->line = cut;
        line_end(cut, P->end, &P->ce);
        while (q < P->ce && is_ws(*q))
            q++;
        return fail_at(P, q, "frame number %ld does not increase (the previous frame is %ld)",
                       b->m.frame_number[0], m->frame_number[fa - 1]);
    }
    if (b->rc) {
        part_rewind(b, before);
        b->rc = parse_lines(&b->P);
    } else {
        b->P.lineno += before;
    }
    /* The part's frames after the others, the frame an error cut short
     * among them (truncated() may keep the ones before it). */
    long fb = b->rc ? b->P.frame + 1 : b->m.n_frames;
    for (int rc; fa + fb > P->cap;)
        if ((rc = grow_frames(P)) != AMCIK_OK)
            return rc;
    memcpy(m->frame_number + fa, b->m.frame_number, (size_t)fb * sizeof *m->frame_number);
    memcpy(m->frame_off + fa, b->m.frame_off, (size_t)fb * sizeof *m->frame_off);
    m->n_frames = fa + fb;
    P->frame = fa + b->P.frame;
    P->in_bone_line = b->P.in_bone_line;
    P->unterminated = b->P.unterminated;
    P->lineno = b->P.lineno;
    if (b->rc)
        *P->err = b->err;
    return b->rc;
}

/* The text parsed in parts on up to `threads` of pool's threads (above),
 * the result as one pass gives it. */
static int parse_in_parts(amc_parser *P, amcik_pool *pool, int threads)
{
    const char *at[PARTS_MAX];
    int n = part_starts(P, threads, at);
    part *rest = n > 1 ? calloc((size_t)n - 1, sizeof *rest) : NULL;
    if (!rest)   /* one pass, then */
        return parse_lines(P);
    parts_job job = {P, *P, at, rest, n, 0, AMCIK_OK};
    atomic_init(&job.next, 0);
    const char *end = P->end;
    P->end = at[1];
    P->more = end;
    amcik_pool_run(pool, threads, parse_parts, &job);
    P->end = end;
    P->more = NULL;
    int rc = job.rc;
    for (int k = 0; k < n - 1 && rc == AMCIK_OK; k++)
        rc = join_part(P, &rest[k]);
    for (int k = 0; k < n - 1; k++)
        if (rest[k].made)
            part_release(&rest[k]);
    free(rest);
    return rc;
}

/* The reader (above), into a complete motion or, with index set, an index
 * (amc.h; 2: one that keeps no values).  text_map: how text is owned
 * (amcik_motion.text_map). */
static int parse_text(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                      size_t text_map, const char *path, const amcik_amc_read_options *opt,
                      int index, int threads, amcik_error *err)
{
    static const amcik_amc_read_options none = {0};
    amcik_motion_init(m);
    m->text = text;
    m->text_len = len;
    m->text_map = text_map;
    int rc = bad_skeleton(sk, err);
    if (rc) {
        amcik_motion_release(m);
        return rc;
    }
    amc_parser P;
    memset(&P, 0, sizeof P);
    P.sk = sk;
    P.m = m;
    P.text = text;
    P.end = text + len;
    P.path = path ? path : "";
    P.err = err;
    P.line = P.ce = text;
    P.opt = opt ? opt : &none;
    P.frame = -1;
    P.data_end = len;
    P.index = index;
    P.start = text;
    m->n_bones = sk->n_bones;
    m->n_channels = sk->n_channels;
    rc = setup(&P);
    int parts = 0;   /* threads to read it in parts on, 0: one pass */
    /* Parts need a second thread: the caller's pool's, or one started. */
    amcik_pool *pool = P.opt->pool, *own = NULL;
    int warm = amcik_pool_size(pool) > 1;
    if (!rc) {
        if (index == 2 && threads > 1 && (P.opt->split_at || len >= (warm ? SPLIT_MIN_WARM : SPLIT_MIN)))
            parts = warm ? threads : 2;
        amcik_error no_pool;
        if (parts && !warm && (amcik_pool_new(&own, 2, &no_pool) != AMCIK_OK || amcik_pool_size(own) < 2))
            parts = 0;   /* one pass, then */
        pool = warm ? pool : own;
        rc = alloc_frames(&P, index == 2 ? frames_guess(len)
                                         : frames_bound(text, P.end, m->n_lines));
    }
    if (!rc) {
        rc = parts ? parse_in_parts(&P, pool, parts) : parse_lines(&P);
        if (rc == AMCIK_E_DATA && P.in_bone_line && P.unterminated)
            rc = truncated(&P);
    }
    if (!rc) {
        size_t nf = (size_t)m->n_frames, nl = (size_t)m->n_lines, nb = (size_t)m->n_bones;
        m->frame_off[nf] = P.data_end;
        m->header_len = nf ? m->frame_off[0] : P.data_end;
        m->header = malloc(m->header_len + 1);
        if (!m->header || (!index && alloc_array((void **)&m->dirty, nf, nb, 1, 1))) {
            rc = nomem(&P);
        } else {
            memcpy(m->header, text, m->header_len);
            m->header[m->header_len] = '\0';
            m->frame_number = shrink(m->frame_number, nf * sizeof *m->frame_number);
            m->frame_off = shrink(m->frame_off, (nf + 1) * sizeof *m->frame_off);
            if (index) {
                m->index = 1;
                free(m->line_off);
                free(m->line_bone);
                m->line_off = NULL;
                m->line_bone = NULL;
                if (index == 2) {
                    free(m->values);
                    m->values = NULL;
                }
            } else {
                m->line_off = shrink(m->line_off, nf * nl * sizeof *m->line_off);
                m->line_bone = shrink(m->line_bone, nf * nl * sizeof *m->line_bone);
            }
        }
    }
    free(P.name_len);
    free(P.hash);
    free(P.dof_bones);
    free(P.seen_frame);
    free(P.seen_line);
    amcik_pool_free(own);
    if (rc)
        amcik_motion_release(m);
    return rc;
}

int amcik_amc_parse_with(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                         const char *path, const amcik_amc_read_options *opt, amcik_error *err)
{
    return parse_text(m, sk, text, len, 0, path, opt, 0, 1, err);
}

int amcik_amc_parse_text(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                         size_t text_map, const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err)
{
    return parse_text(m, sk, text, len, text_map, path, opt, 0, 1, err);
}

int amcik_amc_index_with(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                         size_t text_map, const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err)
{
    return parse_text(m, sk, text, len, text_map, path, opt, 1, 1, err);
}

int amcik_amc_index_values_unkept(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len,
                                  size_t text_map, const char *path,
                                  const amcik_amc_read_options *opt, int threads, amcik_error *err)
{
    return parse_text(m, sk, text, len, text_map, path, opt, 2, threads, err);
}

/* The file at path read whole and parsed, as an index or not. */
static int load_file(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                     const amcik_amc_read_options *opt, int index, amcik_error *err)
{
    char *text;
    size_t len, map;
    amcik_motion_init(m);
    int rc = amcik_read_file_big(path, &text, &len, &map, err);
    if (rc)
        return rc;
    return parse_text(m, sk, text, len, map, path, opt, index, 1, err);
}

int amcik_amc_load_index(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                         const amcik_amc_read_options *opt, amcik_error *err)
{
    return load_file(m, sk, path, opt, 1, err);
}

int amcik_motion_is_index(const amcik_motion *m)
{
    return m->index;
}

int amcik_amc_index_complete(amcik_motion *m, const amcik_skeleton *sk,
                             const amcik_amc_read_options *opt, amcik_error *err)
{
    amcik_amc_read_options quiet = {0};
    if (opt)
        quiet = *opt;
    quiet.warn = NULL;
    char *text = m->text;
    size_t len = m->text_len, map = m->text_map;
    m->text = NULL;
    amcik_motion_release(m);
    return parse_text(m, sk, text, len, map, "", &quiet, 0, 1, err);
}

int amcik_amc_window_reader_init(amcik_amc_window_reader *r, const amcik_motion *index,
                                 const amcik_skeleton *sk, amcik_error *err)
{
    amc_parser P;
    amcik_motion scratch;
    memset(r, 0, sizeof *r);
    memset(&P, 0, sizeof P);
    amcik_motion_init(&scratch);
    P.sk = sk;
    P.m = &scratch;
    P.err = err;
    P.path = "";
    int rc = bad_skeleton(sk, err);
    if (rc == AMCIK_OK)
        rc = setup(&P);
    r->index = index;
    r->sk = sk;
    r->name_len = P.name_len;
    r->hash = P.hash;
    r->mask = P.mask;
    r->dof_bones = P.dof_bones;
    r->seen_frame = P.seen_frame;
    r->seen_line = P.seen_line;
    if (rc)
        amcik_amc_window_reader_release(r);
    return rc;
}

void amcik_amc_window_reader_release(amcik_amc_window_reader *r)
{
    if (!r)
        return;
    free(r->name_len);
    free(r->hash);
    free(r->dof_bones);
    free(r->seen_frame);
    free(r->seen_line);
    memset(r, 0, sizeof *r);
}

int amcik_amc_read_window(amcik_amc_window_reader *r, long first, long count, amcik_motion *w)
{
    static const amcik_amc_read_options none = {0};
    const amcik_motion *ix = r->index;
    const amcik_skeleton *sk = r->sk;
    amc_parser P;
    amcik_error err;
    memset(&P, 0, sizeof P);
    P.sk = sk;
    P.m = w;
    P.text = P.start = ix->text + ix->frame_off[first];
    P.end = ix->text + ix->frame_off[first + count];
    P.path = "";
    P.err = &err;
    P.line = P.ce = P.text;
    P.opt = &none;
    P.frame = -1;
    P.data_end = (size_t)(P.end - P.text);
    P.cap = count;
    P.name_len = r->name_len;
    P.hash = r->hash;
    P.mask = r->mask;
    P.dof_bones = r->dof_bones;
    P.seen_frame = r->seen_frame;
    P.seen_line = r->seen_line;
    P.values_known = ix->values != NULL;
    for (int b = 0; b < sk->n_bones; b++)
        r->seen_frame[b] = -1;
    w->header = NULL;
    w->header_len = 0;
    w->text = (char *)P.text;
    w->text_len = (size_t)(P.end - P.text);
    w->text_map = 0;
    w->n_bones = ix->n_bones;
    w->n_channels = ix->n_channels;
    w->n_lines = ix->n_lines;
    w->n_frames = 0;
    w->format = AMCIK_MOTION_AMC;
    w->frame_rate = ix->frame_rate;
    int rc = count > 0 ? parse_lines(&P) : AMCIK_OK;
    if (rc == AMCIK_OK && w->n_frames != count)
        rc = AMCIK_E_DATA;
    if (rc == AMCIK_OK)
        w->frame_off[count] = w->text_len;
    if (ix->values)
        w->values = ix->values + (size_t)first * (size_t)ix->n_channels;
    w->values_map = 0;
    w->angle_rad = ix->angle_rad;
    return rc;
}

int amcik_amc_load(amcik_motion *m, const amcik_skeleton *sk, const char *path, amcik_error *err)
{
    return amcik_amc_load_with(m, sk, path, NULL, err);
}

int amcik_amc_load_with(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                        const amcik_amc_read_options *opt, amcik_error *err)
{
    return load_file(m, sk, path, opt, 0, err);
}

/* ------------------------------------------------------------------------ */
/* Motions in memory                                                         */

/* The N of a ":SAMPLES-PER-SECOND N" line of a header, 0 when none is. */
static double header_frame_rate(const char *h)
{
    const char *line = h;
    while (*line) {
        size_t len = strcspn(line, "\n");
        const char *q = line + strspn(line, " \t"), *end = line + strcspn(line, "\r\n"), *stop;
        size_t n = strcspn(q, " \t\r\n");
        double v;
        if (keyword_is(q, n, ":SAMPLES-PER-SECOND") &&
            amcik_scan_double(q + n + strspn(q + n, " \t"), end, &stop, &v) == AMCIK_NUM_OK && v > 0)
            return v;
        line += len + (line[len] == '\n');
    }
    return 0;
}

int amcik_motion_create(amcik_motion *m, const amcik_skeleton *sk, long n_frames, long first,
                        int angle_rad, const char *header, amcik_error *err)
{
    amcik_motion_init(m);
    int rc = bad_skeleton(sk, err);
    if (rc)
        return rc;
    if (n_frames < 0 || (n_frames > 0 && (first < 0 || first > LONG_MAX - (n_frames - 1))))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "invalid frame range (%ld frames from %ld)",
                          n_frames, first);
    if (!header)
        header = angle_rad ? ":FULLY-SPECIFIED\n:RADIANS\n" : ":FULLY-SPECIFIED\n:DEGREES\n";
    m->header_len = strlen(header);
    m->header = malloc(m->header_len + 1);
    m->angle_rad = angle_rad != 0;
    m->n_bones = sk->n_bones;
    m->n_channels = sk->n_channels;
    for (int b = 0; b < sk->n_bones; b++)
        m->n_lines += sk->bones[b].n_dof > 0;
    m->n_frames = n_frames;
    if (!m->header ||
        alloc_array((void **)&m->frame_number, (size_t)n_frames, 1, sizeof *m->frame_number, 0) ||
        (n_frames > 0 && sk->n_channels > 0 && alloc_big_values(m, (size_t)n_frames))) {
        amcik_motion_release(m);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    memcpy(m->header, header, m->header_len + 1);
    m->frame_rate = header_frame_rate(header);
    for (long f = 0; f < n_frames; f++)
        m->frame_number[f] = first + f;
    return AMCIK_OK;
}

static int dup_array(void **dst, const void *src, size_t a, size_t b, size_t size)
{
    if (!src || alloc_array(dst, a, b, size, 0))
        return src ? -1 : 0;
    if (*dst)
        memcpy(*dst, src, a * b * size);
    return 0;
}

/* A copy of the n bytes at src, from AMCIK_BIG_MIN bytes on in
 * amcik_big_alloc() memory with its size into *map, below that in malloc()
 * memory with *map 0, as amcik_read_file_big() does: a clip's values or
 * text copied into fresh 4 KiB pages would fault them in page by page
 * (bigmem.h).  A whole copy of a 2,400-frame clip took 10-15 ms here,
 * 2.2-2.9 ms with these two in huge pages. */
static int dup_big(void **dst, size_t *map, const void *src, size_t n)
{
    *dst = NULL;
    *map = 0;
    if (!src || !n)
        return 0;
    if (n < AMCIK_BIG_MIN)
        return dup_array(dst, src, n, 1, 1);
    if (!(*dst = amcik_big_alloc(n)))
        return -1;
    memcpy(*dst, src, n);
    *map = n;
    return 0;
}

int amcik_motion_copy(amcik_motion *dst, const amcik_motion *src, amcik_error *err)
{
    amcik_motion_init(dst);
    *dst = *src;
    dst->header = dst->text = NULL;
    dst->frame_number = NULL;
    dst->values = NULL;
    dst->frame_off = NULL;
    dst->line_off = NULL;
    dst->line_bone = NULL;
    dst->dirty = NULL;
    dst->file_chan = NULL;
    dst->digits = NULL;
    dst->text_map = 0;
    dst->values_map = 0;
    size_t nf = (size_t)src->n_frames, nl = (size_t)src->n_lines;
    int bad = dup_array((void **)&dst->header, src->header, src->header_len + 1, 1, 1) ||
              dup_array((void **)&dst->frame_number, src->frame_number, nf, 1, sizeof(long)) ||
              (nf && (size_t)src->n_channels > SIZE_MAX / sizeof(double) / nf) ||
              dup_big((void **)&dst->values, &dst->values_map, src->values,
                      nf * (size_t)src->n_channels * sizeof(double)) ||
              dup_big((void **)&dst->text, &dst->text_map, src->text, src->text_len + 1) ||
              dup_array((void **)&dst->frame_off, src->frame_off, nf + 1, 1, sizeof(size_t)) ||
              dup_array((void **)&dst->line_off, src->line_off, nf, nl, sizeof(uint32_t)) ||
              dup_array((void **)&dst->line_bone, src->line_bone, nf, nl, sizeof(uint16_t)) ||
              dup_array((void **)&dst->dirty, src->dirty, nf, (size_t)src->n_bones, 1) ||
              dup_array((void **)&dst->file_chan, src->file_chan, (size_t)src->n_channels, 1,
                        sizeof(int)) ||
              dup_array((void **)&dst->digits, src->digits, nf, (size_t)src->n_bones, 1);
    if (bad) {
        amcik_motion_release(dst);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    return AMCIK_OK;
}

void amcik_motion_set_bone(amcik_motion *m, const amcik_skeleton *sk, long f, int b,
                           const double *vals)
{
    if (f < 0 || f >= m->n_frames || b < 0 || b >= sk->n_bones || sk->n_bones != m->n_bones)
        return;
    const amcik_bone *bone = &sk->bones[b];
    double *v = amcik_motion_frame(m, f) + bone->chan_offset;
    int changed = 0;
    for (int k = 0; k < bone->n_dof; k++) {
        /* Bitwise, so that -0 for 0 or a NaN payload counts as a change. */
        if (memcmp(&v[k], &vals[k], sizeof v[k]) != 0) {
            v[k] = vals[k];
            changed = 1;
        }
    }
    size_t i = (size_t)f * (size_t)m->n_bones + (size_t)b;
    if (changed && m->dirty)
        m->dirty[i] = 1;
    if (changed && m->digits)
        m->digits[i] = 0;   /* the writer's precision again: these values were not rounded */
}

void amcik_motion_touch_all(amcik_motion *m, const amcik_skeleton *sk)
{
    if (!m->dirty)
        return;
    for (long f = 0; f < m->n_frames; f++)
        for (int b = 0; b < m->n_bones; b++)
            m->dirty[(size_t)f * (size_t)m->n_bones + (size_t)b] = sk->bones[b].n_dof > 0;
}

void amcik_motion_written_bone(const amcik_motion *m, const amcik_skeleton *sk, long f, int b,
                               int precision, double *vals)
{
    const amcik_bone *bone = &sk->bones[b];
    const double *v = amcik_motion_frame(m, f) + bone->chan_offset;
    if (!amcik_motion_line_formatted(m, f, b)) {
        memcpy(vals, v, (size_t)bone->n_dof * sizeof *vals);
        return;
    }
    int d = amcik_motion_line_digits(m, f, b, precision);
    for (int k = 0; k < bone->n_dof; k++)
        vals[k] = amcik_round_g(v[k], d);
}

int amcik_motion_alloc_digits(amcik_motion *m, amcik_error *err)
{
    if (m->digits || m->n_frames == 0)
        return AMCIK_OK;
    if (alloc_array((void **)&m->digits, (size_t)m->n_frames, (size_t)m->n_bones, 1, 1))
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    return AMCIK_OK;
}

void amcik_motion_round_written(amcik_motion *m, const amcik_skeleton *sk, int precision)
{
    const size_t nb = (size_t)m->n_bones;
    for (long f = 0; f < m->n_frames; f++)
        for (int b = 0; b < sk->n_bones; b++) {
            const amcik_bone *bone = &sk->bones[b];
            if (bone->n_dof == 0 || !amcik_motion_line_formatted(m, f, b))
                continue;
            int d = amcik_motion_line_digits(m, f, b, precision);
            double *v = amcik_motion_frame(m, f) + bone->chan_offset;
            for (int k = 0; k < bone->n_dof; k++)
                v[k] = amcik_round_g(v[k], d);
            if (m->digits)
                m->digits[(size_t)f * nb + (size_t)b] = (unsigned char)d;
        }
}

void amcik_motion_set_bone_written(amcik_motion *m, const amcik_skeleton *sk, long f, int b,
                                   const double *vals, int digits)
{
    const amcik_bone *bone = &sk->bones[b];
    size_t i = (size_t)f * (size_t)m->n_bones + (size_t)b;
    memcpy(amcik_motion_frame(m, f) + bone->chan_offset, vals, (size_t)bone->n_dof * sizeof *vals);
    if (m->dirty)
        m->dirty[i] = 1;
    m->digits[i] = (unsigned char)digits;
}

int amcik_motion_round_line(const amcik_motion *src, const amcik_skeleton *sk, long f, int b,
                            const double *vals, int digits, int precision, double *out)
{
    const amcik_bone *bone = &sk->bones[b];
    double o[AMCIK_MAX_DOF];
    amcik_motion_written_bone(src, sk, f, b, precision, o);
    if (memcmp(vals, o, (size_t)bone->n_dof * sizeof *o) == 0) {
        memcpy(out, o, (size_t)bone->n_dof * sizeof *o);
        return 0;
    }
    int same = 1;
    for (int k = 0; k < bone->n_dof; k++) {
        out[k] = amcik_round_g(vals[k], digits);
        same &= amcik_round_g(o[k], digits) == out[k];
    }
    if (same)
        memcpy(out, o, (size_t)bone->n_dof * sizeof *o);
    return !same;
}

void amcik_motion_copy_bone(amcik_motion *m, const amcik_motion *src, const amcik_skeleton *sk,
                            long f, int b, int precision)
{
    size_t i = (size_t)f * (size_t)m->n_bones + (size_t)b;
    amcik_motion_written_bone(src, sk, f, b, precision,
                              amcik_motion_frame(m, f) + sk->bones[b].chan_offset);
    if (m->dirty)
        m->dirty[i] = src->dirty ? src->dirty[i] : 0;
    if (m->digits)
        m->digits[i] = amcik_motion_line_formatted(src, f, b)
                           ? (unsigned char)amcik_motion_line_digits(src, f, b, precision)
                           : 0;
}

long amcik_motion_find_frame(const amcik_motion *m, long num)
{
    long lo = 0, hi = m->n_frames - 1;
    while (lo <= hi) {
        long mid = lo + (hi - lo) / 2;
        long x = m->frame_number[mid];
        if (x == num)
            return mid;
        if (x < num)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* ------------------------------------------------------------------------ */
/* Writing                                                                   */

/* The longest bone line the writer formats: name, the values with their
 * blanks, a line end. */
#define LINE_ROOM (AMCIK_NAME_MAX + AMCIK_MAX_DOF * (AMCIK_NUM_BUF + 1) + 2)

/* "name v1 v2 ..." without a line end, at p (LINE_ROOM bytes), the name of
 * nlen bytes; returns the length.  A negative zero is written "0": it is
 * the same angle, and "-0" lines are noise in diffs. */
static size_t format_line(char *p, const amcik_bone *b, size_t nlen, const double *v, int prec)
{
    memcpy(p, b->name, nlen);
    size_t n = nlen;
    for (int k = 0; k < b->n_dof; k++) {
        p[n++] = ' ';
        n += amcik_format_g(p + n, v[k], prec);
    }
    return n;
}

/* The decimal digits of a frame number and a line end at p (24 bytes). */
static size_t format_frame_number(char *p, long num)
{
    char d[24];
    int i = (int)sizeof d;
    unsigned long u = num < 0 ? 0UL - (unsigned long)num : (unsigned long)num;
    do
        d[--i] = (char)('0' + u % 10);
    while (u /= 10);
    if (num < 0)
        d[--i] = '-';
    size_t n = sizeof d - (size_t)i;
    memcpy(p, d + i, n);
    p[n] = '\n';
    return n + 1;
}

/* The first value the writer would re-format that is not finite. */
static int check_finite(const amcik_motion *m, const amcik_skeleton *sk, amcik_error *err)
{
    for (long f = 0; f < m->n_frames; f++)
        for (int b = 0; b < sk->n_bones; b++) {
            const amcik_bone *bone = &sk->bones[b];
            if (bone->n_dof == 0 || !amcik_motion_line_formatted(m, f, b))
                continue;
            const double *v = amcik_motion_frame(m, f) + bone->chan_offset;
            for (int k = 0; k < bone->n_dof; k++)
                if (!isfinite(v[k]))
                    return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                      "frame %ld: bone '%s' channel %s is %s, which no AMC holds",
                                      m->frame_number[f], bone->name,
                                      amcik_channel_name(bone->dof[k]), isnan(v[k]) ? "NaN" : "infinite");
        }
    return AMCIK_OK;
}

int amcik_amc_write(const amcik_motion *m, const amcik_skeleton *sk, FILE *out, int precision,
                    amcik_error *err)
{
    if (precision == 0)
        precision = AMCIK_AMC_PRECISION;
    if (precision < 1 || precision > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", precision);
    if (sk->n_bones != m->n_bones || sk->n_channels != m->n_channels)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "motion was read against another skeleton (%d bones, %d channels)",
                          m->n_bones, m->n_channels);
    int rc = check_finite(m, sk, err);
    if (rc)
        return rc;
    /* The names' lengths, once: every line starts with one. */
    size_t *nlen = malloc((size_t)(sk->n_bones > 0 ? sk->n_bones : 1) * sizeof *nlen);
    if (!nlen)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    for (int b = 0; b < sk->n_bones; b++)
        nlen[b] = strlen(sk->bones[b].name);
    amcik_textout t;
    if ((rc = amcik_textout_open(&t, out, err)) != AMCIK_OK) {
        free(nlen);
        return rc;
    }
    /* A BVH motion's header is its hierarchy: AMC gets the keywords instead. */
    const char *header = m->header;
    size_t header_len = m->header_len;
    if (m->format != AMCIK_MOTION_AMC) {
        header = m->angle_rad ? ":FULLY-SPECIFIED\n:RADIANS\n" : ":FULLY-SPECIFIED\n:DEGREES\n";
        header_len = strlen(header);
    }
    amcik_textout_put(&t, header, header_len);
    const size_t nl = (size_t)m->n_lines, nb = (size_t)m->n_bones;
    if (m->text && m->format == AMCIK_MOTION_AMC) {
        size_t run = m->n_frames ? m->frame_off[0] : 0;   /* start of unchanged bytes not yet written */
        for (long f = 0; f < m->n_frames && !t.failed; f++) {
            const unsigned char *d = m->dirty ? m->dirty + (size_t)f * nb : NULL;
            if (!d || !memchr(d, 1, nb))
                continue;
            size_t base = m->frame_off[f], fend = m->frame_off[f + 1];
            size_t first = nl ? base + m->line_off[(size_t)f * nl] : fend;
            amcik_textout_put(&t, m->text + run, first - run);
            for (size_t k = 0; k < nl; k++) {
                size_t start = base + m->line_off[(size_t)f * nl + k];
                size_t stop = k + 1 < nl ? base + m->line_off[(size_t)f * nl + k + 1] : fend;
                int b = m->line_bone[(size_t)f * nl + k];
                if (!d[b]) {
                    amcik_textout_put(&t, m->text + start, stop - start);
                    continue;
                }
                char *p = amcik_textout_room(&t, LINE_ROOM);
                amcik_textout_wrote(&t, format_line(p, &sk->bones[b], nlen[b],
                                                    amcik_motion_frame(m, f) + sk->bones[b].chan_offset,
                                                    amcik_motion_line_digits(m, f, b, precision)));
                /* The source line's own ending and whatever follows it. */
                const char *nlp = memchr(m->text + start, '\n', stop - start);
                if (nlp) {
                    size_t term = (size_t)(nlp - m->text);
                    if (term > start && m->text[term - 1] == '\r')
                        term--;
                    amcik_textout_put(&t, m->text + term, stop - term);
                }
            }
            run = fend;
        }
        size_t tail = m->n_frames ? m->frame_off[m->n_frames] : 0;
        if (tail > run)
            amcik_textout_put(&t, m->text + run, tail - run);
    } else {
        for (long f = 0; f < m->n_frames && !t.failed; f++) {
            amcik_textout_wrote(&t, format_frame_number(amcik_textout_room(&t, 24), m->frame_number[f]));
            for (int b = 0; b < sk->n_bones; b++) {
                const amcik_bone *bone = &sk->bones[b];
                if (bone->n_dof == 0)
                    continue;
                char *p = amcik_textout_room(&t, LINE_ROOM);
                size_t n = format_line(p, bone, nlen[b], amcik_motion_frame(m, f) + bone->chan_offset,
                                       amcik_motion_line_digits(m, f, b, precision));
                p[n++] = '\n';
                amcik_textout_wrote(&t, n);
            }
        }
    }
    free(nlen);
    return amcik_textout_close(&t, err);
}
