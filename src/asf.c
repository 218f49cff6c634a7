/*
 * asf.c - the Acclaim ASF 1.10 skeleton reader and canonical writer.
 *
 * The reader is line oriented: tokens are separated by spaces or tabs (CR,
 * VT and FF count as blanks too), lines end in LF or CRLF, keywords match in
 * any case, a leading UTF-8 byte order mark is skipped.  The grammar:
 *
 *   file      ::= (blank | comment | section)*
 *   comment   ::= WS* '#' ANY*                     -- ignored wherever it appears,
 *                                                     also after a line's tokens
 *   section   ::= ':version' REST | ':name' REST | ':namespace' REST
 *               | ':units' NL unit*
 *               | ':documentation' REST? NL doc*
 *               | ':root' NL root*
 *               | ':bonedata' NL bone*
 *               | ':hierarchy' NL 'begin' NL link* 'end'   -- after :bonedata
 *               | ':' WORD REST NL other*          -- unknown: skipped with a warning
 *   unit      ::= 'mass' NUM | 'length' NUM | 'angle' ('deg' | 'rad')
 *               | WORD REST                        -- kept in units_extra
 *   doc       ::= a line not starting with ':'     -- kept verbatim
 *   root      ::= 'order' CHANNEL* | 'axis' ORDER | 'position' NUM NUM NUM
 *               | 'orientation' NUM NUM NUM
 *               | WORD REST                        -- kept in bones[0].extra
 *   bone      ::= 'begin' NL field* 'end'
 *   field     ::= 'id' INT | 'name' NAME | 'direction' NUM NUM NUM | 'length' NUM
 *               | 'axis' NUM NUM NUM ORDER | 'dof' CHANNEL* | 'limits' LIM+ (NL LIM+)*
 *               | WORD REST                        -- vendor keyword, kept in bone.extra
 *                                                     (a warning but for bodymass, cofmass)
 *   LIM       ::= NUM | 'inf' | '-inf'             -- '(' ')' ',' count as blanks, also
 *                                                     right after 'limits'; continuation
 *                                                     lines start with '(', ',' or a number
 *   NAME      ::= WORD, not all digits, not 'begin' or 'end', not starting with ':' 
 *   link      ::= WORD WORD*                       -- parent child child ...
 *   CHANNEL   ::= 'tx' | 'ty' | 'tz' | 'rx' | 'ry' | 'rz' | 'l'
 *   ORDER     ::= three distinct letters of 'xyz'
 *   NUM       ::= [+-]? (D+ ('.' D*)? | '.' D+) ([eE] [+-]? D+)?   -- finite
 *
 * Sections and keywords may each appear once.  Every structural problem,
 * including those only visible once the whole file is read (a bone no
 * :hierarchy line reaches, a cycle), is reported at the line that causes it,
 * which is why the reachability checks live here rather than in
 * amcik_skeleton_finish(), which knows no lines.
 */
#include "amcik/asf.h"
#include "amcik/io.h"
#include "amcik/num.h"
#include "amcik/rot.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------ */
/* Lines and tokens                                                          */

typedef struct tok {
    const char *s;
    size_t n;        /* 0 at the end of the line; s then points there */
} tok;

/* A place in the text kept for an error found later (the bone's name line
 * when the hierarchy turns out not to reach it, say). */
typedef struct mark {
    const char *line;
    size_t len;
    long lineno;
    const char *at;
    size_t at_len;
} mark;

typedef struct reader {
    const char *end, *next;
    const char *line, *eol;   /* current line's content: its comment and trailing blanks cut */
    const char *raw;          /* its end without the terminator (for :documentation) */
    long lineno;
    int again;                /* hand out the current line once more */
    const char *path;
    amcik_error *err;
} reader;

static int is_blank(int c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static int is_limit_blank(int c)
{
    return is_blank(c) || c == '(' || c == ')' || c == ',';
}

static tok next_tok(const char **pp, const char *e, int limits)
{
    const char *p = *pp;
    while (p < e && (limits ? is_limit_blank(*p) : is_blank(*p)))
        p++;
    const char *s = p;
    while (p < e && !(limits ? is_limit_blank(*p) : is_blank(*p)))
        p++;
    *pp = p;
    return (tok){s, (size_t)(p - s)};
}

static const char *skip_blank(const char *p, const char *e)
{
    while (p < e && is_blank(*p))
        p++;
    return p;
}

static const char *trim_end(const char *s, const char *e)
{
    while (e > s && is_blank(e[-1]))
        e--;
    return e;
}

static int lower(int c)
{
    return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c;
}

/* Case-insensitive, ASCII only: keywords are not subject to the locale. */
static int tok_is(tok t, const char *word)
{
    size_t n = strlen(word);
    if (t.n != n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)t.s[i]) != word[i])
            return 0;
    return 1;
}

/* A token for a message: long ones are cut with "..." so that the message
 * keeps its end. */

static amcik_shown show_tok(tok t)
{
    return amcik_show(t.s, t.n);
}

#define SHOW(t) (show_tok(t).s)

static int vfail(reader *r, long lineno, const char *line, size_t len, long col, const char *fmt,
                 va_list ap)
{
    char msg[sizeof r->err->msg];
    vsnprintf(msg, sizeof msg, fmt, ap);
    amcik_fail(r->err, AMCIK_E_DATA, r->path, lineno, col, "%s", msg);
    amcik_error_set_context(r->err, line, len);
    return AMCIK_E_DATA;
}

#if defined(__GNUC__)
#define PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define PRINTF(a, b)
#endif

/* An error at `at`, a position in the current line. */
static int PRINTF(3, 4) fail_at(reader *r, const char *at, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(r, r->lineno, r->line, (size_t)(r->raw - r->line), (long)(at - r->line) + 1,
                   fmt, ap);
    va_end(ap);
    return rc;
}

static int PRINTF(3, 4) fail_mark(reader *r, const mark *mk, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(r, mk->lineno, mk->line, mk->len, (long)(mk->at - mk->line) + 1, fmt, ap);
    va_end(ap);
    return rc;
}

static mark mark_tok(const reader *r, tok t)
{
    return (mark){r->line, (size_t)(r->raw - r->line), r->lineno, t.s, t.n};
}

/* The end of the file: just past the last character, which is the start of
 * an empty line after a final newline. */
static mark mark_eof(const reader *r)
{
    if (r->lineno == 0 || r->next[-1] == '\n')
        return (mark){r->end, 0, r->lineno + 1, r->end, 0};
    return (mark){r->line, (size_t)(r->raw - r->line), r->lineno, r->end, 0};
}

static int nomem(reader *r)
{
    return amcik_fail(r->err, AMCIK_E_NOMEM, r->path, 0, 0, "out of memory");
}

/* 1: a line is current; 0: end of the text; <0: an error. */
static int next_line(reader *r)
{
    if (r->again) {
        r->again = 0;
        return 1;
    }
    if (r->next >= r->end)
        return 0;
    const char *s = r->next;
    const char *nl = memchr(s, '\n', (size_t)(r->end - s));
    const char *e = nl ? nl : r->end;
    r->next = nl ? nl + 1 : r->end;
    r->lineno++;
    r->line = s;
    if (e > s && e[-1] == '\r')
        e--;
    r->eol = r->raw = e;
    if (e - s > AMCIK_ASF_LINE_MAX)
        return fail_at(r, s + AMCIK_ASF_LINE_MAX, "line is longer than %d bytes",
                       AMCIK_ASF_LINE_MAX);
    const char *z = memchr(s, '\0', (size_t)(e - s));
    if (z)
        return fail_at(r, z, "unexpected NUL byte");
    /* A '#' that starts a token starts a comment, also after values. */
    for (const char *h = s; (h = memchr(h, '#', (size_t)(e - h))) != NULL; h++)
        if (h == s || is_blank(h[-1])) {
            r->eol = trim_end(s, h);
            break;
        }
    return 1;
}

/* Reads the next line that is neither blank nor a comment; *p is then its
 * first character.  Returns like next_line(). */
static int next_content(reader *r, const char **p)
{
    for (;;) {
        int rc = next_line(r);
        if (rc <= 0)
            return rc;
        *p = skip_blank(r->line, r->eol);
        if (*p < r->eol && **p != '#')
            return 1;
    }
}

static int expect_eol(reader *r, const char *p, const char *after)
{
    tok t = next_tok(&p, r->eol, 0);
    if (t.n)
        return fail_at(r, t.s, "expected end of line after '%s', found '%s'", after, SHOW(t));
    return AMCIK_OK;
}

static int tok_number(reader *r, tok t, const char *what, double *out)
{
    if (!t.n)
        return fail_at(r, t.s, "expected a number for '%s', found end of line", what);
    const char *stop;
    int st = amcik_scan_double(t.s, t.s + t.n, &stop, out);
    if (st == AMCIK_NUM_RANGE)
        return fail_at(r, t.s, "number '%s' is out of range", SHOW(t));
    if (st == AMCIK_NUM_LONG)
        return fail_at(r, t.s, "number '%s' is longer than %d characters", SHOW(t),
                       AMCIK_NUM_LEN_MAX);
    if (st != AMCIK_NUM_OK || stop != t.s + t.n)
        return fail_at(r, t.s, "expected a number for '%s', found '%s'", what, SHOW(t));
    return AMCIK_OK;
}

/* n numbers from *p on, then the end of the line. */
static int numbers_line(reader *r, const char *p, const char *what, double *v, int n)
{
    for (int i = 0; i < n; i++) {
        int rc = tok_number(r, next_tok(&p, r->eol, 0), what, &v[i]);
        if (rc)
            return rc;
    }
    return expect_eol(r, p, what);
}

static int axis_order(reader *r, tok t, const char *what, char order[4])
{
    int axes[3];
    char buf[4] = "";
    if (!t.n)
        return fail_at(r, t.s, "expected an axis order for '%s', found end of line", what);
    if (t.n == 3) {
        for (int i = 0; i < 3; i++) {
            int c = lower((unsigned char)t.s[i]);
            buf[i] = (char)(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : '?');
        }
        buf[3] = '\0';
    }
    if (t.n != 3 || amcik_rot_order(buf, axes) != 0)
        return fail_at(r, t.s, "invalid axis order '%s' (expected three distinct letters of xyz)",
                       SHOW(t));
    memcpy(order, buf, 4);
    return AMCIK_OK;
}

/* The channel tokens of a 'dof' or root 'order' line. */
static int channels(reader *r, const char *p, amcik_bone *b)
{
    static const char *const names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
    b->n_dof = 0;
    for (tok t = next_tok(&p, r->eol, 0); t.n; t = next_tok(&p, r->eol, 0)) {
        int ch = -1;
        for (int c = 0; c <= AMCIK_CH_L; c++)
            if (tok_is(t, names[c]))
                ch = c;
        if (ch < 0)
            return fail_at(r, t.s, "'%s' is not a channel (expected tx, ty, tz, rx, ry, rz or l)",
                           SHOW(t));
        for (int k = 0; k < b->n_dof; k++)
            if (b->dof[k] == ch)
                return fail_at(r, t.s, "channel '%s' is listed twice", SHOW(t));
        b->dof[b->n_dof++] = (unsigned char)ch;
    }
    return AMCIK_OK;
}

/* Appends the n bytes at s and a newline to the string *dst. */
static int append_line(char **dst, const char *s, size_t n)
{
    size_t old = *dst ? strlen(*dst) : 0;
    char *d = realloc(*dst, old + n + 2);
    if (!d)
        return AMCIK_E_NOMEM;
    memcpy(d + old, s, n);
    d[old + n] = '\n';
    d[old + n + 1] = '\0';
    *dst = d;
    return AMCIK_OK;
}

/* The current line from p on, trimmed, as a line of an "extra" string. */
static int keep_line(reader *r, const char *p, char **dst)
{
    if (append_line(dst, p, (size_t)(trim_end(p, r->eol) - p)) != AMCIK_OK)
        return nomem(r);
    return AMCIK_OK;
}

/* ------------------------------------------------------------------------ */
/* The parser                                                                */

typedef struct bone_info {
    mark name;        /* the name token, for errors found after the bone */
    mark link;        /* where :hierarchy made it a child */
    int has_parent;
} bone_info;

enum section {
    S_VERSION, S_NAME, S_NAMESPACE, S_UNITS, S_DOC, S_ROOT, S_BONEDATA, S_HIERARCHY, N_SECTIONS
};

static const char *const section_names[N_SECTIONS] = {
    ":version", ":name", ":namespace", ":units", ":documentation", ":root", ":bonedata", ":hierarchy",
};

typedef struct parser {
    reader r;
    amcik_skeleton *sk;
    int cap;
    bone_info *info;        /* parallel to sk->bones */
    int *hash;              /* bone index + 1, 0 empty; hash_mask + 1 slots */
    size_t hash_mask;
    long section_line[N_SECTIONS];
    amcik_warn_fn warn;
    void *warn_ctx;
} parser;

/* A warning at `at` in the current line. */
static void PRINTF(3, 4) warn_at(parser *P, const char *at, const char *fmt, ...)
{
    reader *r = &P->r;
    if (!P->warn)
        return;
    char msg[sizeof r->err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    amcik_error w;
    amcik_fail(&w, AMCIK_OK, r->path, r->lineno, (long)(at - r->line) + 1, "%s", msg);
    amcik_error_set_context(&w, r->line, (size_t)(r->raw - r->line));
    P->warn(P->warn_ctx, &w);
}

static void bone_init(amcik_bone *b)
{
    memset(b, 0, sizeof *b);
    memcpy(b->axis_order, "XYZ", 4);
    for (int k = 0; k < AMCIK_MAX_DOF; k++) {
        b->limits[k][0] = -HUGE_VAL;
        b->limits[k][1] = HUGE_VAL;
    }
    b->parent = b->first_child = b->next_sibling = -1;
}

/* Keys of a block seen so far, with the line of each, for "duplicate" errors. */
typedef struct keys {
    long line[16];
} keys;

static int once(reader *r, keys *k, int key, tok t)
{
    if (k->line[key])
        return fail_at(r, t.s, "duplicate '%s' (first on line %ld)", SHOW(t), k->line[key]);
    k->line[key] = r->lineno;
    return AMCIK_OK;
}

static int parse_units(parser *P)
{
    reader *r = &P->r;
    amcik_skeleton *sk = P->sk;
    keys seen = {{0}};
    const char *p;
    int rc;
    while ((rc = next_content(r, &p)) > 0) {
        if (*p == ':') {
            r->again = 1;
            return AMCIK_OK;
        }
        const char *start = p;
        tok k = next_tok(&p, r->eol, 0);
        if (tok_is(k, "mass") || tok_is(k, "length")) {
            int is_mass = tok_is(k, "mass");
            double v;
            tok t = next_tok(&p, r->eol, 0);
            if ((rc = once(r, &seen, is_mass, k)) || (rc = tok_number(r, t, is_mass ? "mass" : "length", &v)))
                return rc;
            if (!(v > 0))
                return fail_at(r, t.s, "':units %s' must be positive, found '%s'",
                               is_mass ? "mass" : "length", SHOW(t));
            if ((rc = expect_eol(r, p, is_mass ? "mass" : "length")))
                return rc;
            *(is_mass ? &sk->mass : &sk->length_unit) = v;
        } else if (tok_is(k, "angle")) {
            tok t = next_tok(&p, r->eol, 0);
            if ((rc = once(r, &seen, 2, k)))
                return rc;
            if (tok_is(t, "deg"))
                sk->angle_rad = 0;
            else if (tok_is(t, "rad"))
                sk->angle_rad = 1;
            else
                return fail_at(r, t.s, "expected 'deg' or 'rad' for 'angle', found '%s'",
                               t.n ? SHOW(t) : "end of line");
            if ((rc = expect_eol(r, p, "angle")))
                return rc;
        } else {
            warn_at(P, k.s, "unknown ':units' keyword '%s' kept as it is", SHOW(k));
            if ((rc = keep_line(r, start, &sk->units_extra)))
                return rc;
        }
    }
    return rc;
}

static int parse_documentation(parser *P, const char *rest)
{
    reader *r = &P->r;
    char **doc = &P->sk->documentation;
    const char *e = trim_end(rest, r->eol);
    if (e > rest && append_line(doc, rest, (size_t)(e - rest)) != AMCIK_OK)
        return nomem(r);
    int rc;
    while ((rc = next_line(r)) > 0) {
        const char *p = skip_blank(r->line, r->raw), *le = r->raw;
        if (p < le && *p == '#')
            continue;
        if (p < le && *p == ':') {
            r->again = 1;
            break;
        }
        /* Kept verbatim but for carriage returns at its end, which the
         * writer's line end would turn into a different line. */
        while (le > r->line && le[-1] == '\r')
            le--;
        if (append_line(doc, r->line, (size_t)(le - r->line)) != AMCIK_OK)
            return nomem(r);
    }
    if (rc < 0)
        return rc;
    /* Blank lines before the next section separate, they do not document. */
    if (*doc) {
        size_t n = strlen(*doc);
        while (n > 0) {
            size_t s = n - 1;   /* the newline ending the last line */
            while (s > 0 && (*doc)[s - 1] != '\n')
                s--;
            if (skip_blank(*doc + s, *doc + n - 1) != *doc + n - 1)
                break;
            n = s;
        }
        (*doc)[n] = '\0';
        if (n == 0) {
            free(*doc);
            *doc = NULL;
        }
    }
    return AMCIK_OK;
}

static int parse_root(parser *P)
{
    reader *r = &P->r;
    amcik_bone *root = &P->sk->bones[0];
    keys seen = {{0}};
    const char *p;
    int rc;
    while ((rc = next_content(r, &p)) > 0) {
        if (*p == ':') {
            r->again = 1;
            return AMCIK_OK;
        }
        const char *start = p;
        tok k = next_tok(&p, r->eol, 0);
        if (tok_is(k, "order")) {
            if ((rc = once(r, &seen, 0, k)) || (rc = channels(r, p, root)))
                return rc;
        } else if (tok_is(k, "axis")) {
            if ((rc = once(r, &seen, 1, k)) ||
                (rc = axis_order(r, next_tok(&p, r->eol, 0), "axis", root->axis_order)) ||
                (rc = expect_eol(r, p, "axis")))
                return rc;
        } else if (tok_is(k, "position")) {
            if ((rc = once(r, &seen, 2, k)) ||
                (rc = numbers_line(r, p, "position", P->sk->root_position, 3)))
                return rc;
        } else if (tok_is(k, "orientation")) {
            if ((rc = once(r, &seen, 3, k)) || (rc = numbers_line(r, p, "orientation", root->axis, 3)))
                return rc;
        } else {
            warn_at(P, k.s, "unknown ':root' keyword '%s' kept as it is", SHOW(k));
            if ((rc = keep_line(r, start, &root->extra)))
                return rc;
        }
    }
    return rc;
}

static int push_bone(parser *P, const amcik_bone *b, const mark *name)
{
    amcik_skeleton *sk = P->sk;
    if (sk->n_bones == P->cap) {
        int cap = P->cap ? 2 * P->cap : 32;
        amcik_bone *nb = realloc(sk->bones, (size_t)cap * sizeof *nb);
        if (!nb)
            return nomem(&P->r);
        sk->bones = nb;
        bone_info *ni = realloc(P->info, (size_t)cap * sizeof *ni);
        if (!ni)
            return nomem(&P->r);
        P->info = ni;
        P->cap = cap;
    }
    sk->bones[sk->n_bones] = *b;
    P->info[sk->n_bones] = (bone_info){*name, {0}, 0};
    sk->n_bones++;
    return AMCIK_OK;
}

/* Whether a name reads back as itself where the writer puts it: first on
 * a :hierarchy line, and first on an AMC bone line. */
static int name_writable(tok t)
{
    size_t digits = 0;
    while (digits < t.n && t.s[digits] >= '0' && t.s[digits] <= '9')
        digits++;
    return t.s[0] != ':' && digits < t.n && !tok_is(t, "begin") && !tok_is(t, "end");
}

enum bone_key { K_ID, K_NAME, K_DIR, K_LEN, K_AXIS, K_DOF, K_LIMITS };

static int starts_limit_line(int c)
{
    return c == '(' || c == ',' || c == '+' || c == '-' || c == '.' || (c >= '0' && c <= '9');
}

/* Limit values from *p to the end of the line. */
static int limit_values(reader *r, const char *p, double *lim, mark *where, int *n)
{
    for (tok t = next_tok(&p, r->eol, 1); t.n; t = next_tok(&p, r->eol, 1)) {
        double v;
        if (*n == 2 * AMCIK_MAX_DOF)
            return fail_at(r, t.s, "too many limits (at most %d pairs)", AMCIK_MAX_DOF);
        if (tok_is(t, "inf") || tok_is(t, "+inf")) {
            v = HUGE_VAL;
        } else if (tok_is(t, "-inf")) {
            v = -HUGE_VAL;
        } else {
            int rc = tok_number(r, t, "limits", &v);
            if (rc)
                return rc;
        }
        where[*n] = mark_tok(r, t);
        lim[(*n)++] = v;
    }
    return AMCIK_OK;
}

static int finish_bone(parser *P, amcik_bone *b, const keys *seen, const mark *mk, tok end_tok,
                       long begin_line, const double *lim, const mark *lim_at, int n_lim)
{
    reader *r = &P->r;
    if (!seen->line[K_NAME])
        return fail_at(r, end_tok.s, "bone has no 'name' (its block begins on line %ld)", begin_line);
    if (!seen->line[K_DIR])
        return fail_at(r, end_tok.s, "bone '%s' has no 'direction'", b->name);
    if (!seen->line[K_LEN])
        return fail_at(r, end_tok.s, "bone '%s' has no 'length'", b->name);
    double n = sqrt(b->direction[0] * b->direction[0] + b->direction[1] * b->direction[1] +
                    b->direction[2] * b->direction[2]);
    if (!(n > 0) || !isfinite(n))
        return fail_mark(r, &mk[K_DIR], "bone '%s' has a zero or non-finite direction", b->name);
    if (b->length < 0)
        return fail_mark(r, &mk[K_LEN], "bone '%s' has a negative length '%s'", b->name,
                         amcik_show(mk[K_LEN].at, mk[K_LEN].at_len).s);
    if (seen->line[K_LIMITS] && (n_lim > 0 || b->n_dof > 0)) {
        if (n_lim % 2)
            return fail_mark(r, &mk[K_LIMITS], "bone '%s' has an odd number of limit values (%d)",
                             b->name, n_lim);
        if (n_lim / 2 != b->n_dof)
            return fail_mark(r, &mk[K_LIMITS], "bone '%s' has %d limit%s but its dof lists %d",
                             b->name, n_lim / 2, n_lim == 2 ? "" : "s", b->n_dof);
        for (int k = 0; k < b->n_dof; k++) {
            if (lim[2 * k] > lim[2 * k + 1])
                return fail_mark(r, &lim_at[2 * k],
                                 "bone '%s' limit (%s %s) has its minimum above its maximum",
                                 b->name, amcik_show(lim_at[2 * k].at, lim_at[2 * k].at_len).s,
                                 amcik_show(lim_at[2 * k + 1].at, lim_at[2 * k + 1].at_len).s);
            b->limits[k][0] = lim[2 * k];
            b->limits[k][1] = lim[2 * k + 1];
        }
        b->has_limits = 1;
    }
    if (!seen->line[K_ID])
        b->id = P->sk->n_bones;
    return push_bone(P, b, &mk[K_NAME]);
}

static int parse_bone_lines(parser *P, amcik_bone *b, long begin_line)
{
    reader *r = &P->r;
    keys seen = {{0}};
    mark mk[K_LIMITS + 1];
    double lim[2 * AMCIK_MAX_DOF];
    mark lim_at[2 * AMCIK_MAX_DOF];
    int n_lim = 0, in_limits = 0;
    const char *p;
    int rc;
    memset(mk, 0, sizeof mk);
    while ((rc = next_content(r, &p)) > 0) {
        if (in_limits && starts_limit_line((unsigned char)*p)) {
            if ((rc = limit_values(r, p, lim, lim_at, &n_lim)))
                return rc;
            continue;
        }
        in_limits = 0;
        if (*p == ':') {
            tok t = next_tok(&p, r->eol, 0);
            return fail_at(r, t.s, "expected 'end' for the 'begin' on line %ld, found '%s'",
                           begin_line, SHOW(t));
        }
        if (starts_limit_line((unsigned char)*p)) {
            tok t = next_tok(&p, r->eol, 0);
            return fail_at(r, t.s, "unexpected '%s' (limit values must follow 'limits')", SHOW(t));
        }
        const char *start = p;
        tok k = next_tok(&p, r->eol, 0);
        /* "limits(-160 20)": the parenthesis separates as a blank would. */
        if (k.n > 6 && (k.s[6] == '(' || k.s[6] == ',') && tok_is((tok){k.s, 6}, "limits")) {
            k.n = 6;
            p = k.s + 6;
        }
        int key = tok_is(k, "id") ? K_ID : tok_is(k, "name") ? K_NAME
                : tok_is(k, "direction") ? K_DIR : tok_is(k, "length") ? K_LEN
                : tok_is(k, "axis") ? K_AXIS : tok_is(k, "dof") ? K_DOF
                : tok_is(k, "limits") ? K_LIMITS : -1;
        if (key >= 0 && (rc = once(r, &seen, key, k)))
            return rc;
        if (key >= 0)
            mk[key] = mark_tok(r, k);
        switch (key) {
        case K_ID: {
            tok t = next_tok(&p, r->eol, 0);
            const char *q = t.s, *e = t.s + t.n;
            long v = 0;
            int neg = q < e && *q == '-';
            if (q < e && (*q == '-' || *q == '+'))
                q++;
            int ok = q < e;
            for (; q < e && ok; q++) {
                ok = *q >= '0' && *q <= '9' && v <= (2147483647L - (*q - '0')) / 10;
                v = v * 10 + (*q - '0');
            }
            if (!ok)
                return fail_at(r, t.s, "expected an integer for 'id', found '%s'",
                               t.n ? SHOW(t) : "end of line");
            b->id = (int)(neg ? -v : v);
            rc = expect_eol(r, p, "id");
            break;
        }
        case K_NAME: {
            tok t = next_tok(&p, r->eol, 0);
            mk[K_NAME] = mark_tok(r, t);
            if (!t.n)
                return fail_at(r, t.s, "expected a bone name for 'name', found end of line");
            if (t.n >= AMCIK_NAME_MAX)
                return fail_at(r, t.s, "bone name '%s' is longer than %d bytes", SHOW(t),
                               AMCIK_NAME_MAX - 1);
            if (t.n == 4 && memcmp(t.s, "root", 4) == 0)
                return fail_at(r, t.s, "a bone cannot be named 'root' (the name belongs to the :root)");
            if (!name_writable(t))
                return fail_at(r, t.s, "a bone cannot be named '%s' (a name is not a number, "
                               "'begin' or 'end' and does not start with ':')", SHOW(t));
            memcpy(b->name, t.s, t.n);
            b->name[t.n] = '\0';
            rc = expect_eol(r, p, "name");
            break;
        }
        case K_DIR:
            mk[K_DIR] = mark_tok(r, k);
            rc = numbers_line(r, p, "direction", b->direction, 3);
            break;
        case K_LEN: {
            const char *q = p;
            mk[K_LEN] = mark_tok(r, next_tok(&q, r->eol, 0));
            rc = numbers_line(r, p, "length", &b->length, 1);
            break;
        }
        case K_AXIS:
            for (int i = 0; i < 3; i++)
                if ((rc = tok_number(r, next_tok(&p, r->eol, 0), "axis", &b->axis[i])))
                    return rc;
            if ((rc = axis_order(r, next_tok(&p, r->eol, 0), "axis", b->axis_order)))
                return rc;
            rc = expect_eol(r, p, "axis");
            break;
        case K_DOF:
            rc = channels(r, p, b);
            break;
        case K_LIMITS:
            in_limits = 1;
            rc = limit_values(r, p, lim, lim_at, &n_lim);
            break;
        default:
            if (tok_is(k, "end")) {
                if ((rc = expect_eol(r, p, "end")))
                    return rc;
                return finish_bone(P, b, &seen, mk, k, begin_line, lim, lim_at, n_lim);
            }
            if (tok_is(k, "begin"))
                return fail_at(r, k.s, "expected 'end' for the 'begin' on line %ld, found 'begin'",
                               begin_line);
            /* The Acclaim spec's other bone keywords are kept in silence. */
            if (!tok_is(k, "bodymass") && !tok_is(k, "cofmass"))
                warn_at(P, k.s, "unknown bone keyword '%s' kept as it is", SHOW(k));
            rc = keep_line(r, start, &b->extra);
            break;
        }
        if (rc)
            return rc;
    }
    if (rc < 0)
        return rc;
    mark eof = mark_eof(r);
    return fail_mark(r, &eof, "unexpected end of file: expected 'end' for the 'begin' on line %ld",
                     begin_line);
}

static int parse_bonedata(parser *P)
{
    reader *r = &P->r;
    const char *p;
    int rc;
    while ((rc = next_content(r, &p)) > 0) {
        if (*p == ':') {
            r->again = 1;
            return AMCIK_OK;
        }
        tok k = next_tok(&p, r->eol, 0);
        if (!tok_is(k, "begin"))
            return fail_at(r, k.s, "expected 'begin' in ':bonedata', found '%s'", SHOW(k));
        if ((rc = expect_eol(r, p, "begin")))
            return rc;
        if (P->sk->n_bones > UINT16_MAX - 1)
            return fail_at(r, k.s, "too many bones (at most %d)", UINT16_MAX);
        amcik_bone b;
        bone_init(&b);
        rc = parse_bone_lines(P, &b, r->lineno);
        if (rc) {
            free(b.extra);
            return rc;
        }
    }
    return rc;
}

static size_t name_hash(const char *s, size_t n)
{
    uint64_t h = 1469598103934665603ULL;   /* FNV-1a */
    for (size_t i = 0; i < n; i++)
        h = (h ^ (unsigned char)s[i]) * 1099511628211ULL;
    return (size_t)h;
}

/* Index of the bone called t, or -1. */
static int lookup(const parser *P, tok t)
{
    for (size_t i = name_hash(t.s, t.n) & P->hash_mask;; i = (i + 1) & P->hash_mask) {
        int b = P->hash[i] - 1;
        if (b < 0)
            return -1;
        const char *name = P->sk->bones[b].name;
        if (strlen(name) == t.n && memcmp(name, t.s, t.n) == 0)
            return b;
    }
}

/* The name table, built once :bonedata is complete; it also finds the
 * duplicate names (the second one is reported). */
static int build_names(parser *P)
{
    amcik_skeleton *sk = P->sk;
    size_t size = 16;
    while (size < 2 * (size_t)sk->n_bones)
        size *= 2;
    free(P->hash);
    P->hash = calloc(size, sizeof *P->hash);
    if (!P->hash)
        return nomem(&P->r);
    P->hash_mask = size - 1;
    for (int b = 0; b < sk->n_bones; b++) {
        const char *name = sk->bones[b].name;
        tok t = {name, strlen(name)};
        int other = lookup(P, t);
        if (other >= 0)
            return fail_mark(&P->r, &P->info[b].name, "duplicate bone name '%s' (first on line %ld)",
                             name, P->info[other].name.lineno);
        size_t i = name_hash(t.s, t.n) & P->hash_mask;
        while (P->hash[i])
            i = (i + 1) & P->hash_mask;
        P->hash[i] = b + 1;
    }
    return AMCIK_OK;
}

static int unknown_bone(parser *P, tok t)
{
    char name[AMCIK_NAME_MAX];
    snprintf(name, sizeof name, "%.*s", (int)(t.n < sizeof name ? t.n : sizeof name - 1), t.s);
    const char *near = t.n < sizeof name
        ? amcik_nearest_name(name, P->sk->bones[0].name, (size_t)P->sk->n_bones, sizeof(amcik_bone))
        : NULL;
    if (near)
        return fail_at(&P->r, t.s, "bone '%s' is not in ':bonedata' (did you mean '%s'?)", SHOW(t),
                       near);
    return fail_at(&P->r, t.s, "bone '%s' is not in ':bonedata'", SHOW(t));
}

static int parse_hierarchy(parser *P)
{
    reader *r = &P->r;
    amcik_skeleton *sk = P->sk;
    long begin_line = 0;
    const char *p;
    int rc;
    while ((rc = next_content(r, &p)) > 0) {
        if (*p == ':') {
            tok t = next_tok(&p, r->eol, 0);
            if (!begin_line)
                return fail_at(r, t.s, "expected 'begin' after ':hierarchy', found '%s'", SHOW(t));
            return fail_at(r, t.s, "expected 'end' for the 'begin' on line %ld, found '%s'",
                           begin_line, SHOW(t));
        }
        tok k = next_tok(&p, r->eol, 0);
        if (!begin_line) {
            if (!tok_is(k, "begin"))
                return fail_at(r, k.s, "expected 'begin' after ':hierarchy', found '%s'", SHOW(k));
            if ((rc = expect_eol(r, p, "begin")))
                return rc;
            begin_line = r->lineno;
            continue;
        }
        if (tok_is(k, "end"))
            return expect_eol(r, p, "end");
        if (tok_is(k, "begin"))
            return fail_at(r, k.s, "expected 'end' for the 'begin' on line %ld, found 'begin'",
                           begin_line);
        int parent = lookup(P, k);
        if (parent < 0)
            return unknown_bone(P, k);
        for (tok t = next_tok(&p, r->eol, 0); t.n; t = next_tok(&p, r->eol, 0)) {
            int child = lookup(P, t);
            if (child < 0)
                return unknown_bone(P, t);
            if (child == 0)
                return fail_at(r, t.s, "bone 'root' cannot be a child of '%s'",
                               sk->bones[parent].name);
            bone_info *ci = &P->info[child];
            if (ci->has_parent)
                return fail_at(r, t.s, "bone '%s' has two parents: '%s' (line %ld) and '%s'",
                               sk->bones[child].name, sk->bones[sk->bones[child].parent].name,
                               ci->link.lineno, sk->bones[parent].name);
            ci->has_parent = 1;
            ci->link = mark_tok(r, t);
            sk->bones[child].parent = parent;
        }
    }
    if (rc < 0)
        return rc;
    mark eof = mark_eof(r);
    if (!begin_line)
        return fail_mark(r, &eof, "unexpected end of file: expected 'begin' after ':hierarchy'");
    return fail_mark(r, &eof, "unexpected end of file: expected 'end' for the 'begin' on line %ld",
                     begin_line);
}

/* Every bone has a parent and following parents leads to the root. */
static int check_tree(parser *P)
{
    amcik_skeleton *sk = P->sk;
    int n = sk->n_bones;
    for (int b = 1; b < n; b++)
        if (!P->info[b].has_parent)
            return fail_mark(&P->r, &P->info[b].name,
                             "bone '%s' is not reachable from the root (no parent in ':hierarchy')",
                             sk->bones[b].name);
    /* 0 unknown, 1 reaches the root, 2 on the path being walked. */
    unsigned char *state = calloc((size_t)n, 1);
    int *path = malloc((size_t)n * sizeof *path);
    int rc = AMCIK_OK;
    if (!state || !path) {
        rc = nomem(&P->r);
        goto done;
    }
    state[0] = 1;
    for (int b = 1; b < n && rc == AMCIK_OK; b++) {
        int len = 0, c = b;
        while (state[c] == 0) {
            state[c] = 2;
            path[len++] = c;
            c = sk->bones[c].parent;
        }
        if (state[c] == 2) {
            /* c is on a cycle.  Report the link of the cycle that comes last in
             * the file: reading top down, that is the one that closes it. */
            int worst = c;
            for (int d = sk->bones[c].parent; d != c; d = sk->bones[d].parent)
                if (P->info[d].link.at > P->info[worst].link.at)
                    worst = d;
            rc = fail_mark(&P->r, &P->info[worst].link,
                           "making '%s' a child of '%s' creates a cycle", sk->bones[worst].name,
                           sk->bones[sk->bones[worst].parent].name);
        }
        for (int i = 0; i < len; i++)
            state[path[i]] = 1;
    }
done:
    free(state);
    free(path);
    return rc;
}

static int parse_file(parser *P)
{
    reader *r = &P->r;
    amcik_skeleton *sk = P->sk;
    const char *p;
    int rc;
    while ((rc = next_content(r, &p)) > 0) {
        if (*p != ':') {
            tok t = next_tok(&p, r->eol, 0);
            return fail_at(r, t.s, "expected a ':' keyword, found '%s'", SHOW(t));
        }
        tok k = next_tok(&p, r->eol, 0);
        int s = -1;
        for (int i = 0; i < N_SECTIONS; i++)
            if (tok_is(k, section_names[i]))
                s = i;
        if (s < 0) {
            warn_at(P, k.s, "unknown keyword '%s' skipped with its section", SHOW(k));
            while ((rc = next_content(r, &p)) > 0 && *p != ':')
                ;
            if (rc < 0)
                return rc;
            r->again = rc > 0;
            continue;
        }
        if (P->section_line[s])
            return fail_at(r, k.s, "duplicate '%s' section (first on line %ld)", section_names[s],
                           P->section_line[s]);
        P->section_line[s] = r->lineno;
        rc = AMCIK_OK;
        if (s != S_VERSION && s != S_NAME && s != S_NAMESPACE && s != S_DOC &&
            (rc = expect_eol(r, p, section_names[s])))
            return rc;
        switch (s) {
        case S_VERSION:
        case S_NAME:
        case S_NAMESPACE: {
            const char *v = skip_blank(p, r->eol), *e = trim_end(v, r->eol);
            if (v == e)
                return fail_at(r, v, "expected a value for '%s', found end of line", section_names[s]);
            char *d = malloc((size_t)(e - v) + 1);
            if (!d)
                return nomem(r);
            memcpy(d, v, (size_t)(e - v));
            d[e - v] = '\0';
            *(s == S_VERSION ? &sk->version : s == S_NAME ? &sk->name : &sk->name_space) = d;
            break;
        }
        case S_UNITS:
            rc = parse_units(P);
            break;
        case S_DOC:
            rc = parse_documentation(P, skip_blank(p, r->eol));
            break;
        case S_ROOT:
            rc = parse_root(P);
            break;
        case S_BONEDATA:
            if (!(rc = parse_bonedata(P)))
                rc = build_names(P);
            break;
        case S_HIERARCHY:
            if (!P->section_line[S_BONEDATA])
                return fail_at(r, k.s, "':hierarchy' must come after ':bonedata'");
            rc = parse_hierarchy(P);
            break;
        }
        if (rc)
            return rc;
    }
    if (rc < 0)
        return rc;
    static const int required[] = {S_ROOT, S_BONEDATA, S_HIERARCHY};
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++)
        if (!P->section_line[required[i]]) {
            mark eof = mark_eof(r);
            return fail_mark(r, &eof, "missing '%s' section", section_names[required[i]]);
        }
    return check_tree(P);
}

int amcik_asf_parse(amcik_skeleton *sk, const char *text, size_t len, const char *path,
                    amcik_warn_fn warn, void *warn_ctx, amcik_error *err)
{
    amcik_skeleton_init(sk);
    parser P;
    memset(&P, 0, sizeof P);
    /* A UTF-8 byte order mark, as some Windows editors write, is not text. */
    size_t bom = len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    P.r = (reader){.end = text + len, .next = text + bom, .line = text + bom, .eol = text + bom,
                   .raw = text + bom, .path = path ? path : "", .err = err};
    P.sk = sk;
    P.warn = warn;
    P.warn_ctx = warn_ctx;
    amcik_bone root;
    bone_init(&root);
    memcpy(root.name, "root", 5);
    mark none = {text, 0, 0, text, 0};
    int rc = push_bone(&P, &root, &none);
    if (!rc)
        rc = parse_file(&P);
    if (!rc)
        rc = amcik_skeleton_finish(sk, P.r.path, err);
    free(P.info);
    free(P.hash);
    if (rc)
        amcik_skeleton_release(sk);
    return rc;
}

int amcik_asf_load(amcik_skeleton *sk, const char *path, amcik_warn_fn warn, void *warn_ctx,
                   amcik_error *err)
{
    char *text;
    size_t len;
    amcik_skeleton_init(sk);
    int rc = amcik_read_file(path, &text, &len, err);
    if (rc)
        return rc;
    rc = amcik_asf_parse(sk, text, len, path, warn, warn_ctx, err);
    free(text);
    return rc;
}

/* ------------------------------------------------------------------------ */
/* The writer                                                                */

/* The shortest "%.*g" that reads back to the same double.  %g drops
 * trailing zeros, so starting at 6 digits loses nothing for short values. */
static const char *fmt_num(char buf[32], double v)
{
    if (isinf(v))
        return v < 0 ? "-inf" : "inf";
    for (int prec = 6; prec <= 17; prec++) {
        snprintf(buf, 32, "%.*g", prec, v);
        double back = strtod(buf, NULL);
        if (memcmp(&back, &v, sizeof v) == 0)
            break;
    }
    return buf;
}

static void put_lines(FILE *out, const char *indent, const char *lines)
{
    for (const char *s = lines; s && *s;) {
        const char *e = strchr(s, '\n');
        size_t n = e ? (size_t)(e - s) : strlen(s);
        fprintf(out, "%s%.*s\n", indent, (int)n, s);
        s += n + (e != NULL);
    }
}

static void put_channels(FILE *out, const amcik_bone *b, int upper)
{
    for (int k = 0; k < b->n_dof; k++) {
        const char *c = amcik_channel_name(b->dof[k]);
        putc(' ', out);
        for (; *c; c++)
            putc(upper ? *c - 'a' + 'A' : *c, out);
    }
}

int amcik_asf_write(const amcik_skeleton *sk, FILE *out, amcik_error *err)
{
    char a[32], b[32], c[32];
    int n = sk->n_bones;
    if (n < 1 || !sk->bones)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "skeleton has no root");
    int *head = malloc((size_t)n * sizeof *head), *next = malloc((size_t)n * sizeof *next);
    if (!head || !next) {
        free(head);
        free(next);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    fputs("# ASF skeleton written by amcik\n", out);
    if (sk->version)
        fprintf(out, ":version %s\n", sk->version);
    if (sk->name)
        fprintf(out, ":name %s\n", sk->name);
    if (sk->name_space)
        fprintf(out, ":namespace %s\n", sk->name_space);
    fprintf(out, ":units\n  mass %s\n  length %s\n  angle %s\n", fmt_num(a, sk->mass),
            fmt_num(b, sk->length_unit), sk->angle_rad ? "rad" : "deg");
    put_lines(out, "  ", sk->units_extra);
    if (sk->documentation) {
        /* A first line that starts with ':' came from the keyword's own
         * line, and only there does it read back as documentation. */
        const char *doc = sk->documentation;
        fputs(":documentation", out);
        if (doc[0] == ':') {
            const char *e = strchr(doc, '\n');
            size_t len = e ? (size_t)(e - doc) : strlen(doc);
            fprintf(out, " %.*s", (int)len, doc);
            doc += len + (e != NULL);
        }
        putc('\n', out);
        put_lines(out, "", doc);
    }
    const amcik_bone *root = &sk->bones[0];
    fputs(":root\n", out);
    if (root->n_dof) {
        fputs("   order", out);
        put_channels(out, root, 1);
        putc('\n', out);
    }
    fprintf(out, "   axis %s\n", root->axis_order);
    fprintf(out, "   position %s %s %s\n", fmt_num(a, sk->root_position[0]),
            fmt_num(b, sk->root_position[1]), fmt_num(c, sk->root_position[2]));
    fprintf(out, "   orientation %s %s %s\n", fmt_num(a, root->axis[0]), fmt_num(b, root->axis[1]),
            fmt_num(c, root->axis[2]));
    put_lines(out, "   ", root->extra);
    fputs(":bonedata\n", out);
    for (int i = 1; i < n; i++) {
        const amcik_bone *bo = &sk->bones[i];
        fprintf(out, "  begin\n     id %d\n     name %s\n", bo->id, bo->name);
        fprintf(out, "     direction %s %s %s\n", fmt_num(a, bo->direction[0]),
                fmt_num(b, bo->direction[1]), fmt_num(c, bo->direction[2]));
        fprintf(out, "     length %s\n", fmt_num(a, bo->length));
        fprintf(out, "     axis %s %s %s %s\n", fmt_num(a, bo->axis[0]), fmt_num(b, bo->axis[1]),
                fmt_num(c, bo->axis[2]), bo->axis_order);
        if (bo->n_dof) {
            fputs("     dof", out);
            put_channels(out, bo, 0);
            putc('\n', out);
        }
        for (int k = 0; bo->has_limits && k < bo->n_dof; k++)
            fprintf(out, "%s(%s %s)\n", k ? "            " : "     limits ",
                    fmt_num(a, bo->limits[k][0]), fmt_num(b, bo->limits[k][1]));
        put_lines(out, "     ", bo->extra);
        fputs("  end\n", out);
    }
    /* Children listed in bone order, from the parent links alone, so that an
     * unfinished skeleton writes correctly too. */
    for (int i = 0; i < n; i++)
        head[i] = -1;
    for (int i = n - 1; i >= 1; i--) {
        int p = sk->bones[i].parent;
        next[i] = -1;
        if (p >= 0 && p < n) {
            next[i] = head[p];
            head[p] = i;
        }
    }
    fputs(":hierarchy\n  begin\n", out);
    for (int i = 0; i < n; i++) {
        if (head[i] < 0)
            continue;
        fprintf(out, "    %s", sk->bones[i].name);
        for (int ch = head[i]; ch >= 0; ch = next[ch])
            fprintf(out, " %s", sk->bones[ch].name);
        putc('\n', out);
    }
    fputs("  end\n", out);
    free(head);
    free(next);
    if (fflush(out) != 0 || ferror(out))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "write error: %s", strerror(errno));
    return AMCIK_OK;
}
