/*
 * bvh.c - Biovision Hierarchy files: a strict reader onto the one skeleton
 * model and a writer that is exact for what it read (bvh.h has the grammar,
 * the mapping and the references).
 *
 * Reading is two passes over one buffer: the hierarchy token by token
 * (joints kept on an explicit stack, so no input can exhaust the C stack),
 * then the frames line by line, the way amc.c reads AMC: one memchr() per
 * line, numbers through amcik_scan_double()'s exact fast path, arrays sized
 * from the declared frame count (checked against the newlines, so a lying
 * count cannot make us allocate more than the file can fill).
 *
 * Writing derives each joint's local rotation C * M * C^-1 and decomposes it
 * into the chosen Euler order nearest the previous frame's angles
 * (amcik_rot_decompose), or, for a motion read from BVH, copies the source
 * bytes of every frame nobody changed.
 */
#include "amcik/bvh.h"
#include "amcik/bigmem.h"
#include "amcik/fk.h"
#include "amcik/io.h"
#include "amcik/num.h"
#include "amcik/rot.h"
#include "amcik/textout.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#if defined(__GNUC__)
#define PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define PRINTF(a, b)
#endif

/* ------------------------------------------------------------------------ */
/* Reading: tokens                                                           */

typedef struct tok {
    const char *s;
    size_t n;          /* 0: end of line (or of file); s then points there */
} tok;

/* What the hierarchy says about a joint, beyond its bone. */
typedef struct joint {
    double offset[3];
    unsigned char fch[6];       /* file channels: 0..2 position x y z, 3..5 rotation x y z */
    int n_fch;
    int has_pos;
    int has_end;
    double end[3];              /* End Site OFFSET */
    int has_offset, has_channels;
    long line;                  /* of its ROOT/JOINT keyword, for errors found later */
} joint;

typedef struct parser {
    const char *text, *end, *path;
    const char *p;              /* cursor */
    const char *line;           /* start of the cursor's line */
    long lineno;
    amcik_error *err;
    amcik_warn_fn warn;
    void *warn_ctx;
    amcik_skeleton *sk;
    amcik_motion *m;
    joint *joints;
    int cap;
    int *hash;                  /* joint index + 1, 0 empty */
    size_t mask;
} parser;

static const char *line_end(const parser *P, const char *s)
{
    const char *e = memchr(s, '\n', (size_t)(P->end - s));
    e = e ? e : P->end;
    while (e > s && e[-1] == '\r')
        e--;
    return e;
}

static int PRINTF(3, 4) fail_at(parser *P, const char *at, const char *fmt, ...)
{
    char msg[sizeof P->err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    amcik_fail(P->err, AMCIK_E_DATA, P->path, P->lineno, (long)(at - P->line) + 1, "%s", msg);
    amcik_error_set_context(P->err, P->line, (size_t)(line_end(P, P->line) - P->line));
    return AMCIK_E_DATA;
}

static int nomem(parser *P)
{
    return amcik_fail(P->err, AMCIK_E_NOMEM, P->path, 0, 0, "out of memory");
}

/* The next token on the cursor's line; n == 0 at its end. */
static tok same_line(parser *P)
{
    const char *p = P->p;
    while (p < P->end && amcik_is_blank(*p))
        p++;
    const char *s = p;
    while (p < P->end && !amcik_is_blank(*p) && *p != '\n')
        p++;
    P->p = p;
    return (tok){s, (size_t)(p - s)};
}

/* The next token, on this line or a later one; n == 0 at the end of file. */
static tok next_tok(parser *P)
{
    for (;;) {
        tok t = same_line(P);
        if (t.n || P->p >= P->end)
            return t;
        P->p++;   /* past the '\n' */
        P->line = P->p;
        P->lineno++;
    }
}

/* Moves past the end of the current line; fails when a token is left. */
static int end_line(parser *P, const char *after)
{
    tok t = same_line(P);
    if (t.n)
        return fail_at(P, t.s, "expected end of line after '%s', found '%s'", after,
                       amcik_show(t.s, t.n).s);
    return AMCIK_OK;
}

static int tok_is(tok t, const char *word)
{
    size_t n = strlen(word);
    if (t.n != n)
        return 0;
    for (size_t i = 0; i < n; i++) {
        int c = (unsigned char)t.s[i];
        if ((c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c) != word[i])
            return 0;
    }
    return 1;
}

/* A token for a message, or the NUL byte inside it. */
static int bad_tok(parser *P, tok t, const char *fmt)
{
    const char *z = memchr(t.s, '\0', t.n);
    if (z)
        return fail_at(P, z, "unexpected NUL byte");
    if (!t.n)
        return fail_at(P, t.s, fmt, P->p >= P->end ? "end of file" : "end of line");
    char shown[64];
    snprintf(shown, sizeof shown, "'%s'", amcik_show(t.s, t.n).s);
    return fail_at(P, t.s, fmt, shown);
}

static int number(parser *P, tok t, const char *what, double *out)
{
    const char *stop;
    if (!t.n)
        return fail_at(P, t.s, "expected a number for '%s', found end of line", what);
    int st = amcik_scan_double(t.s, t.s + t.n, &stop, out);
    if (st == AMCIK_NUM_OK && stop == t.s + t.n)
        return AMCIK_OK;
    if (st == AMCIK_NUM_RANGE && stop == t.s + t.n)
        return fail_at(P, t.s, "value '%s' is out of range", amcik_show(t.s, t.n).s);
    if (st == AMCIK_NUM_LONG)
        return fail_at(P, t.s, "value '%s' is longer than %d characters", amcik_show(t.s, t.n).s,
                       AMCIK_NUM_LEN_MAX);
    const char *z = memchr(t.s, '\0', t.n);
    if (z)
        return fail_at(P, z, "unexpected NUL byte");
    return fail_at(P, t.s, "expected a number for '%s', found '%s'", what, amcik_show(t.s, t.n).s);
}

/* A non-negative integer token no larger than max (< LONG_MAX); the
 * digits past max are still checked, but not accumulated. */
static int count(parser *P, tok t, const char *what, long max, long *out)
{
    long v = 0;
    int ok = t.n > 0;
    for (size_t i = 0; i < t.n && ok; i++) {
        int d = t.s[i] - '0';
        ok = d >= 0 && d <= 9;
        if (ok && v <= max)
            v = v > (max - d) / 10 ? max + 1 : v * 10 + d;
    }
    if (!ok)
        return bad_tok(P, t, what);
    if (v > max)
        return fail_at(P, t.s, "'%s' is more than %ld", amcik_show(t.s, t.n).s, max);
    *out = v;
    return AMCIK_OK;
}

/* ------------------------------------------------------------------------ */
/* Reading: the hierarchy                                                    */

static size_t name_hash(const char *s, size_t n)
{
    uint64_t h = 1469598103934665603ULL;   /* FNV-1a */
    for (size_t i = 0; i < n; i++)
        h = (h ^ (unsigned char)s[i]) * 1099511628211ULL;
    return (size_t)h;
}

/* Index of the joint called name, or -1; inserts b when it is >= 0. */
static int name_slot(parser *P, const char *name, int b)
{
    size_t n = strlen(name);
    for (size_t i = name_hash(name, n) & P->mask;; i = (i + 1) & P->mask) {
        int j = P->hash[i] - 1;
        if (j < 0) {
            if (b >= 0)
                P->hash[i] = b + 1;
            return -1;
        }
        if (strcmp(P->sk->bones[j].name, name) == 0)
            return j;
    }
}

static int grow_joints(parser *P)
{
    amcik_skeleton *sk = P->sk;
    if (sk->n_bones < P->cap)
        return AMCIK_OK;
    if (P->cap >= UINT16_MAX)
        return -1;
    int cap = P->cap ? 2 * P->cap : 64;
    if (cap > UINT16_MAX)
        cap = UINT16_MAX;
    amcik_bone *b = realloc(sk->bones, (size_t)cap * sizeof *b);
    if (!b)
        return nomem(P);
    sk->bones = b;
    joint *j = realloc(P->joints, (size_t)cap * sizeof *j);
    if (!j)
        return nomem(P);
    P->joints = j;
    /* The name table stays at most half full. */
    size_t size = 16;
    while (size < 2 * (size_t)cap)
        size *= 2;
    int *h = calloc(size, sizeof *h);
    if (!h)
        return nomem(P);
    free(P->hash);
    P->hash = h;
    P->mask = size - 1;
    P->cap = cap;
    for (int i = 0; i < sk->n_bones; i++)
        name_slot(P, sk->bones[i].name, i);
    return AMCIK_OK;
}

/* ROOT/JOINT NAME [{]: the name is the rest of the line. */
static int joint_name(parser *P, tok kw, int parent, int *brace)
{
    amcik_skeleton *sk = P->sk;
    if (sk->n_bones >= UINT16_MAX)
        return fail_at(P, kw.s, "more than %d joints", UINT16_MAX - 1);
    int rc = grow_joints(P);
    if (rc)
        return rc;
    int b = sk->n_bones;
    amcik_bone *bone = &sk->bones[b];
    joint *j = &P->joints[b];
    memset(bone, 0, sizeof *bone);
    memset(j, 0, sizeof *j);
    memcpy(bone->axis_order, "XYZ", 4);
    for (int k = 0; k < AMCIK_MAX_DOF; k++) {
        bone->limits[k][0] = -HUGE_VAL;
        bone->limits[k][1] = HUGE_VAL;
    }
    bone->parent = parent;
    bone->first_child = bone->next_sibling = -1;
    bone->id = b;
    j->line = P->lineno;
    const char *first = NULL;
    size_t n = 0;
    int words = 0;
    *brace = 0;
    char name[AMCIK_NAME_MAX];
    for (tok t = same_line(P); t.n; t = same_line(P)) {
        if (t.n == 1 && t.s[0] == '{') {
            tok after = same_line(P);
            if (after.n)
                return bad_tok(P, after, "expected end of line after '{', found %s");
            *brace = 1;
            break;
        }
        if (!first)
            first = t.s;
        const char *z = memchr(t.s, '\0', t.n);
        if (z)
            return fail_at(P, z, "unexpected NUL byte");
        for (size_t i = 0; i < t.n; i++)
            if (t.s[i] == '{' || t.s[i] == '}')
                return fail_at(P, t.s + i, "unexpected '%c' in the name of a joint", t.s[i]);
        if (n + (words > 0) + t.n >= sizeof name)
            return fail_at(P, first, "joint name '%s' is longer than %d bytes",
                           amcik_show(first, (size_t)(t.s + t.n - first)).s, AMCIK_NAME_MAX - 1);
        if (words++)
            name[n++] = '_';
        memcpy(name + n, t.s, t.n);
        n += t.n;
    }
    if (!first)
        return fail_at(P, P->p, "expected a name after '%s'", amcik_show(kw.s, kw.n).s);
    name[n] = '\0';
    if (words > 1 && P->warn) {
        amcik_error w;
        amcik_error_clear(&w);
        amcik_fail(&w, AMCIK_OK, P->path, P->lineno, (long)(first - P->line) + 1,
                   "joint name with blanks read as '%s'", name);
        P->warn(P->warn_ctx, &w);
    }
    int dup = name_slot(P, name, -1);
    if (dup >= 0)
        return fail_at(P, first, "duplicate joint name '%s' (first on line %ld)", name,
                       P->joints[dup].line);
    memcpy(bone->name, name, n + 1);
    name_slot(P, bone->name, b);
    sk->n_bones++;
    return AMCIK_OK;
}

static int expect_brace(parser *P, int have, const char *what)
{
    if (have)
        return AMCIK_OK;
    tok t = next_tok(P);
    if (t.n == 1 && t.s[0] == '{')
        return end_line(P, "{");
    char fmt[96];
    snprintf(fmt, sizeof fmt, "expected '{' after %s, found %%s", what);
    return bad_tok(P, t, fmt);
}

static int offset_line(parser *P, double v[3])
{
    for (int k = 0; k < 3; k++) {
        int rc = number(P, same_line(P), "OFFSET", &v[k]);
        if (rc)
            return rc;
    }
    return end_line(P, "OFFSET");
}

static int channels_line(parser *P, tok kw, int b)
{
    joint *j = &P->joints[b];
    long n;
    tok t = same_line(P);
    if (!t.n)
        return fail_at(P, t.s, "expected the number of channels after 'CHANNELS', found end of line");
    int rc = count(P, t, "expected the number of channels after 'CHANNELS', found %s", 6, &n);
    if (rc)
        return rc;
    static const char *const names[6] = {"xposition", "yposition", "zposition",
                                          "xrotation", "yrotation", "zrotation"};
    for (long i = 0;; i++) {
        t = same_line(P);
        if (!t.n) {
            if (i == n)
                break;
            return fail_at(P, kw.s, "'CHANNELS %ld' lists %ld channel%s", n, i, i == 1 ? "" : "s");
        }
        int c = -1;
        for (int k = 0; k < 6 && c < 0; k++)
            if (tok_is(t, names[k]))
                c = k;
        if (c < 0) {
            const char *z = memchr(t.s, '\0', t.n);
            if (z)
                return fail_at(P, z, "unexpected NUL byte");
            if (i >= n && (unsigned)(t.s[0] - '0') >= 10u)
                return fail_at(P, kw.s, "'CHANNELS %ld' lists more channels", n);
            return fail_at(P, t.s,
                           "unknown channel '%s' (expected Xposition, Yposition, Zposition, "
                           "Xrotation, Yrotation or Zrotation)",
                           amcik_show(t.s, t.n).s);
        }
        if (i >= n)
            return fail_at(P, kw.s, "'CHANNELS %ld' lists more channels", n);
        for (int k = 0; k < j->n_fch; k++)
            if (j->fch[k] == c)
                return fail_at(P, t.s, "channel '%s' is listed twice", amcik_show(t.s, t.n).s);
        j->fch[j->n_fch++] = (unsigned char)c;
        j->has_pos |= c < 3;
    }
    return AMCIK_OK;
}

/* OFFSET and CHANNELS lines of a joint, in either order, once each. */
static int joint_head(parser *P, int b)
{
    joint *j = &P->joints[b];
    long off_line = 0, ch_line = 0;
    for (;;) {
        const char *save = P->p, *save_line = P->line;
        long save_no = P->lineno;
        tok t = next_tok(P);
        if (tok_is(t, "offset") || tok_is(t, "channels")) {
            int is_off = tok_is(t, "offset");
            long *seen = is_off ? &off_line : &ch_line;
            if (*seen)
                return fail_at(P, t.s, "duplicate '%s' in joint '%s' (first on line %ld)",
                               is_off ? "OFFSET" : "CHANNELS", P->sk->bones[b].name, *seen);
            *seen = P->lineno;
            int rc = is_off ? offset_line(P, j->offset) : channels_line(P, t, b);
            if (rc)
                return rc;
            continue;
        }
        if (!off_line || !ch_line)
            return bad_tok(P, t, off_line ? "expected 'CHANNELS', found %s"
                                          : "expected 'OFFSET', found %s");
        P->p = save;
        P->line = save_line;
        P->lineno = save_no;
        return AMCIK_OK;
    }
}

static int end_site(parser *P, tok kw, int b)
{
    joint *j = &P->joints[b];
    tok site = same_line(P);
    if (!tok_is(site, "site"))
        return bad_tok(P, site, "expected 'Site' after 'End', found %s");
    if (j->has_end)
        return fail_at(P, kw.s, "joint '%s' has a second End Site", P->sk->bones[b].name);
    int brace = 0;
    tok t = same_line(P);
    if (t.n == 1 && t.s[0] == '{')
        brace = 1;
    else if (t.n)
        return bad_tok(P, t, "expected end of line after 'End Site', found %s");
    int rc = expect_brace(P, brace, "'End Site'");
    if (rc)
        return rc;
    t = next_tok(P);
    if (!tok_is(t, "offset"))
        return bad_tok(P, t, "expected 'OFFSET' in the End Site, found %s");
    if ((rc = offset_line(P, j->end)))
        return rc;
    t = next_tok(P);
    if (!(t.n == 1 && t.s[0] == '}'))
        return bad_tok(P, t, "expected '}' closing the End Site, found %s");
    j->has_end = 1;
    return end_line(P, "}");
}

static int parse_hierarchy(parser *P)
{
    tok t = next_tok(P);
    if (t.n >= 3 && P->text == t.s && memcmp(t.s, "\xEF\xBB\xBF", 3) == 0) {
        t.s += 3;
        t.n -= 3;
        if (!t.n)
            t = next_tok(P);
    }
    if (!tok_is(t, "hierarchy"))
        return bad_tok(P, t, "expected 'HIERARCHY', found %s");
    int rc = end_line(P, "HIERARCHY");
    if (rc)
        return rc;
    t = next_tok(P);
    if (!tok_is(t, "root"))
        return bad_tok(P, t, "expected 'ROOT', found %s");
    int brace;
    if ((rc = joint_name(P, t, -1, &brace)) || (rc = expect_brace(P, brace, "the joint name")) ||
        (rc = joint_head(P, 0)))
        return rc;
    /* Open joints, innermost last. */
    int *stack = malloc(64 * sizeof *stack), depth = 1, cap = 64;
    if (!stack)
        return nomem(P);
    stack[0] = 0;
    while (depth > 0) {
        int b = stack[depth - 1];
        t = next_tok(P);
        if (t.n == 1 && t.s[0] == '}') {
            depth--;
            if ((rc = end_line(P, "}")))
                break;
            continue;
        }
        if (tok_is(t, "end")) {
            if ((rc = end_site(P, t, b)))
                break;
            continue;
        }
        if (tok_is(t, "joint")) {
            if (depth == cap) {
                int *ns = realloc(stack, (size_t)cap * 2 * sizeof *ns);
                if (!ns) {
                    rc = nomem(P);
                    break;
                }
                stack = ns;
                cap *= 2;
            }
            if ((rc = joint_name(P, t, b, &brace)) ||
                (rc = expect_brace(P, brace, "the joint name")) ||
                (rc = joint_head(P, P->sk->n_bones - 1)))
                break;
            stack[depth++] = P->sk->n_bones - 1;
            continue;
        }
        if (!t.n) {
            rc = fail_at(P, t.s, "unexpected end of file: expected '}' closing joint '%s' (line %ld)",
                         P->sk->bones[b].name, P->joints[b].line);
            break;
        }
        if (tok_is(t, "root")) {
            rc = fail_at(P, t.s, "'ROOT' inside joint '%s': a file has one root",
                         P->sk->bones[b].name);
            break;
        }
        if (tok_is(t, "motion")) {
            rc = fail_at(P, t.s, "expected '}' closing joint '%s' (line %ld), found 'MOTION'",
                         P->sk->bones[b].name, P->joints[b].line);
            break;
        }
        rc = bad_tok(P, t, "expected 'JOINT', 'End Site' or '}', found %s");
        break;
    }
    free(stack);
    return rc;
}

/* The bones from the joints: vectors, start offsets, dof and file_chan. */
static int build_bones(parser *P)
{
    amcik_skeleton *sk = P->sk;
    amcik_motion *m = P->m;
    int nb = sk->n_bones, nc = 0;
    for (int b = 0; b < nb; b++)
        nc += P->joints[b].n_fch;
    m->file_chan = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *m->file_chan);
    double (*vec)[3] = calloc((size_t)nb, sizeof *vec);
    int *first = malloc((size_t)nb * sizeof *first);
    if (!m->file_chan || !vec || !first) {
        free(vec);
        free(first);
        return nomem(P);
    }
    for (int b = 0; b < nb; b++)
        first[b] = -1;
    for (int b = 1; b < nb; b++)
        if (first[sk->bones[b].parent] < 0)
            first[sk->bones[b].parent] = b;
    int slot = 0, chan = 0;
    for (int b = 0; b < nb; b++) {
        amcik_bone *bone = &sk->bones[b];
        const joint *j = &P->joints[b];
        if (j->has_end)
            memcpy(vec[b], j->end, sizeof vec[b]);
        else if (first[b] >= 0)
            memcpy(vec[b], P->joints[first[b]].offset, sizeof vec[b]);
        double len = sqrt(vec[b][0] * vec[b][0] + vec[b][1] * vec[b][1] + vec[b][2] * vec[b][2]);
        if (!isfinite(len)) {
            free(vec);
            free(first);
            return amcik_fail(P->err, AMCIK_E_DATA, P->path, j->line, 1,
                              "joint '%s' is too long (its vector overflows)", bone->name);
        }
        if (b > 0) {
            bone->length = len;
            if (len > 0)
                memcpy(bone->direction, vec[b], sizeof vec[b]);
            else
                bone->direction[1] = 1;   /* any direction: the length is zero */
        }
        /* dof: positions in file order, then rotations reversed. */
        int k = 0;
        for (int i = 0; i < j->n_fch; i++)
            if (j->fch[i] < 3) {
                bone->dof[k] = (unsigned char)(AMCIK_CH_TX + j->fch[i]);
                m->file_chan[slot + i] = chan + k;
                k++;
            }
        for (int i = j->n_fch - 1; i >= 0; i--)
            if (j->fch[i] >= 3) {
                bone->dof[k] = (unsigned char)(AMCIK_CH_RX + j->fch[i] - 3);
                m->file_chan[slot + i] = chan + k;
                k++;
            }
        bone->n_dof = k;
        slot += j->n_fch;
        chan += k;
        if (b == 0) {
            if (!j->has_pos)
                memcpy(sk->root_position, j->offset, sizeof sk->root_position);
            continue;
        }
        /* The root has no bone vector: its children start at its position. */
        static const double zero[3] = {0, 0, 0};
        const double *vp = bone->parent == 0 ? zero : vec[bone->parent];
        bone->start_translation = (unsigned char)j->has_pos;
        for (int c = 0; c < 3; c++)
            bone->offset[c] = (j->has_pos ? 0.0 : j->offset[c]) - vp[c];
        for (int c = 0; c < 3; c++)
            if (bone->offset[c] == 0)
                bone->offset[c] = 0.0;   /* not -0: zero offsets must test as zero */
    }
    free(vec);
    free(first);
    return AMCIK_OK;
}

/* ------------------------------------------------------------------------ */
/* Reading: the motion                                                       */

static int parse_motion_header(parser *P, long *frames, double *frame_time)
{
    tok t = next_tok(P);
    if (t.n == 1 && t.s[0] == '}')
        return fail_at(P, t.s, "'}' closes no joint");
    if (tok_is(t, "root"))
        return fail_at(P, t.s, "a second 'ROOT': a file has one root");
    if (!tok_is(t, "motion"))
        return bad_tok(P, t, "expected 'MOTION' after the hierarchy, found %s");
    int rc = end_line(P, "MOTION");
    if (rc)
        return rc;
    t = next_tok(P);
    if (!tok_is(t, "frames:"))
        return bad_tok(P, t, "expected 'Frames:', found %s");
    tok v = same_line(P);
    if (!v.n)
        return fail_at(P, v.s, "expected the number of frames after 'Frames:', found end of line");
    if ((rc = count(P, v, "expected the number of frames after 'Frames:', found %s", LONG_MAX / 2,
                    frames)) ||
        (rc = end_line(P, "Frames:")))
        return rc;
    t = next_tok(P);
    tok t2 = same_line(P);
    if (!tok_is(t, "frame") || !tok_is(t2, "time:"))
        return bad_tok(P, t, "expected 'Frame Time:', found %s");
    v = same_line(P);
    if ((rc = number(P, v, "Frame Time", frame_time)))
        return rc;
    if (!(*frame_time > 0))
        return fail_at(P, v.s, "frame time '%s' is not positive", amcik_show(v.s, v.n).s);
    if ((rc = end_line(P, "Frame Time:")))
        return rc;
    if (P->p < P->end) {   /* past the newline: frames start on the next line */
        P->p++;
        P->line = P->p;
        P->lineno++;
    }
    return AMCIK_OK;
}

/* The frame lines, up to 'Frames:' of them.  *cut receives the index of
 * the frame the file ends inside when it is cut short (-1 otherwise): a
 * last line without its newline before the declared frames are all there,
 * an error in the last line without its newline that a cut makes (too few
 * values, a number cut short), or a clean end before the declared count;
 * the error is then filled as for any other, and truncated() decides. */
static int parse_frames(parser *P, long declared, long *cut)
{
    amcik_motion *m = P->m;
    const int nc = m->n_channels;
    const int *fc = m->file_chan;
    const char *p = P->p, *end = P->end, *text = P->text;
    long f = 0;
    *cut = -1;
    while (p < end) {
        const char *nlp = memchr(p, '\n', (size_t)(end - p));
        const char *next = nlp ? nlp + 1 : end;
        const char *ce = nlp ? nlp : end;
        P->line = p;
        const char *s = p;
        while (s < ce && amcik_is_blank(*s))
            s++;
        while (ce > s && ce[-1] == '\r')
            ce--;
        if (s == ce) {
            P->lineno++;
            p = next;
            continue;
        }
        if (f >= declared) {
            /* The line number counts from the header's. */
            return fail_at(P, s, "more frames than 'Frames: %ld' says", declared);
        }
        /* A cut makes a last line without its newline. */
        if (!nlp)
            *cut = f;
        m->frame_off[f] = (size_t)(p - text);
        double *v = m->values + (size_t)f * (size_t)nc;
        /* The whole line at once; value by value from the first that does
         * not read, to say why. */
        for (int i = amcik_scan_row(s, ce, nc, fc, v, &s); i < nc; i++) {
            while (s < ce && amcik_is_blank(*s))
                s++;
            if (s == ce)
                return fail_at(P, s, "frame %ld has %d value%s but the hierarchy has %d channels",
                               f + 1, i, i == 1 ? "" : "s", nc);
            const char *stop;
            int st = amcik_scan_double(s, ce, &stop, &v[fc[i]]);
            if (st != AMCIK_NUM_OK || (stop < ce && !amcik_is_blank(*stop))) {
                const char *t = s;
                while (t < ce && !amcik_is_blank(*t))
                    t++;
                size_t n = (size_t)(t - s);
                const char *z = memchr(s, '\0', n);
                if (t != ce || z)
                    *cut = -1;   /* a bad value before the line's end is no cut */
                if (z)
                    return fail_at(P, z, "unexpected NUL byte");
                if (st == AMCIK_NUM_RANGE && (stop == ce || amcik_is_blank(*stop)))
                    return fail_at(P, s, "value '%s' is out of range", amcik_show(s, n).s);
                if (st == AMCIK_NUM_LONG)
                    return fail_at(P, s, "value '%s' is longer than %d characters",
                                   amcik_show(s, n).s, AMCIK_NUM_LEN_MAX);
                return fail_at(P, s, "expected a number in frame %ld, found '%s'", f + 1,
                               amcik_show(s, n).s);
            }
            s = stop;
        }
        while (s < ce && amcik_is_blank(*s))
            s++;
        if (s < ce) {
            int extra = 0;
            for (const char *t = s; t < ce;) {
                while (t < ce && amcik_is_blank(*t))
                    t++;
                if (t == ce)
                    break;
                extra++;
                while (t < ce && !amcik_is_blank(*t))
                    t++;
            }
            *cut = -1;
            return fail_at(P, s, "frame %ld has %d values but the hierarchy has %d channels", f + 1,
                           nc + extra, nc);
        }
        f++;
        P->lineno++;
        p = next;
        if (!nlp && f < declared) {
            /* Complete values, but the line has no end and frames are missing. */
            P->lineno--;
            P->p = P->end;
            return fail_at(P, P->end, "the line of frame %ld has no end and 'Frames:' says %ld",
                           f, declared);
        }
        *cut = -1;
    }
    if (f < declared) {
        P->line = P->p = end;
        if (end > text && end[-1] != '\n') {
            const char *ls = end;
            while (ls > text && ls[-1] != '\n')
                ls--;
            P->line = ls;
            P->lineno--;
        }
        m->frame_off[f] = (size_t)(end - text);
        *cut = f;
        return fail_at(P, end, "file ends after %ld frame%s but 'Frames:' says %ld", f,
                       f == 1 ? "" : "s", declared);
    }
    m->n_frames = f;
    return AMCIK_OK;
}

/* A file that ends inside frame cut (0-based), as amc.c says it of AMC: an
 * error naming the truncation, or with allow_truncated the frames before
 * it, with a warning. */
static int truncated(parser *P, const amcik_amc_read_options *opt, long cut)
{
    amcik_error *err = P->err;
    if (!opt->allow_truncated) {
        char why[sizeof err->msg];
        memcpy(why, err->msg, sizeof why);
        int n = snprintf(err->msg, sizeof err->msg, "file ends inside frame %ld: truncated? (", cut + 1);
        snprintf(err->msg + n, sizeof err->msg - (size_t)n, "%.*s)",
                 (int)(sizeof err->msg - (size_t)n - 2), why);
        return AMCIK_E_DATA;
    }
    if (opt->warn) {
        amcik_error w = *err;
        w.code = AMCIK_OK;
        snprintf(w.msg, sizeof w.msg, "file ends inside frame %ld: truncated; reading the %ld "
                 "complete frame%s before it", cut + 1, cut, cut == 1 ? "" : "s");
        opt->warn(opt->warn_ctx, &w);
    }
    amcik_error_clear(err);
    P->m->n_frames = cut;
    return AMCIK_OK;
}

/* 1 / frame time, snapped to an integer rate within 0.01%. */
static double rate_of(double frame_time)
{
    double r = 1.0 / frame_time, n = round(r);
    return n >= 1 && fabs(r - n) <= 1e-4 * n ? n : r;
}

int amcik_bvh_parse_with(amcik_skeleton *sk, amcik_motion *m, char *text, size_t len,
                         const char *path, const amcik_amc_read_options *opt, amcik_error *err)
{
    return amcik_bvh_parse_text(sk, m, text, len, 0, path, opt, err);
}

int amcik_bvh_parse_text(amcik_skeleton *sk, amcik_motion *m, char *text, size_t len,
                         size_t text_map, const char *path, const amcik_amc_read_options *opt,
                         amcik_error *err)
{
    static const amcik_amc_read_options none = {0};
    if (!opt)
        opt = &none;
    amcik_skeleton_init(sk);
    amcik_motion_init(m);
    sk->length_unit_unknown = 1;
    m->text = text;
    m->text_len = len;
    m->text_map = text_map;
    m->format = AMCIK_MOTION_BVH;
    parser P;
    memset(&P, 0, sizeof P);
    P.text = P.p = P.line = text;
    P.end = text + len;
    P.path = path ? path : "";
    P.lineno = 1;
    P.err = err;
    P.warn = opt->warn;
    P.warn_ctx = opt->warn_ctx;
    P.sk = sk;
    P.m = m;
    long declared = 0;
    double frame_time = 0;
    int rc = parse_hierarchy(&P);
    if (!rc)
        rc = parse_motion_header(&P, &declared, &frame_time);
    if (!rc)
        rc = build_bones(&P);
    if (!rc && (rc = amcik_skeleton_finish(sk, P.path, err)) != AMCIK_OK)
        rc = amcik_fail(err, rc, P.path, 1, 1, "%s", err->msg);
    if (!rc) {
        m->n_bones = sk->n_bones;
        m->n_channels = sk->n_channels;
        for (int b = 0; b < sk->n_bones; b++)
            m->n_lines += sk->bones[b].n_dof > 0;
        m->frame_rate = rate_of(frame_time);
        m->header_len = (size_t)(P.p - text);
        /* Every frame needs a line, so the arrays need no more frames than
         * the text has lines, whatever 'Frames:' claims. */
        size_t lines = 1;
        for (const char *s = P.p; (s = memchr(s, '\n', (size_t)(P.end - s))) != NULL; s++)
            lines++;
        size_t nf = (size_t)declared;
        if ((size_t)declared > lines)
            nf = lines;
        m->header = malloc(m->header_len + 1);
        m->frame_number = malloc((nf ? nf : 1) * sizeof *m->frame_number);
        m->frame_off = malloc((nf + 1) * sizeof *m->frame_off);
        /* In huge pages (bigmem.h): a clip's worth of fresh 4 KiB pages
         * costs more to touch than to parse on a virtual machine. */
        m->values_map = (nf ? nf : 1) * (size_t)(sk->n_channels ? sk->n_channels : 1) *
                        sizeof *m->values;
        m->values = amcik_big_alloc(m->values_map);
        if (!m->header || !m->frame_number || !m->frame_off || !m->values)
            rc = nomem(&P);
        if (!rc) {
            memcpy(m->header, text, m->header_len);
            m->header[m->header_len] = '\0';
            long cut;
            rc = parse_frames(&P, declared, &cut);
            if (rc == AMCIK_E_DATA && cut >= 0)
                rc = truncated(&P, opt, cut);
            else if (!rc)
                m->frame_off[m->n_frames] = len;
        }
        if (!rc) {
            size_t n = (size_t)m->n_frames;
            for (size_t f = 0; f < n; f++)
                m->frame_number[f] = (long)f + 1;
            m->dirty = calloc((n ? n : 1) * (size_t)sk->n_bones, 1);
            if (!m->dirty)
                rc = nomem(&P);
        }
    }
    free(P.joints);
    free(P.hash);
    if (rc) {
        amcik_skeleton_release(sk);
        amcik_motion_release(m);
    }
    return rc;
}

int amcik_bvh_parse(amcik_skeleton *sk, amcik_motion *m, char *text, size_t len, const char *path,
                    amcik_warn_fn warn, void *warn_ctx, amcik_error *err)
{
    amcik_amc_read_options o = {warn, warn_ctx, 0, NULL, 0};
    return amcik_bvh_parse_with(sk, m, text, len, path, &o, err);
}

int amcik_bvh_load_with(amcik_skeleton *sk, amcik_motion *m, const char *path,
                        const amcik_amc_read_options *opt, amcik_error *err)
{
    char *text;
    size_t len, map;
    amcik_skeleton_init(sk);
    amcik_motion_init(m);
    int rc = amcik_read_file_big(path, &text, &len, &map, err);
    if (rc)
        return rc;
    return amcik_bvh_parse_text(sk, m, text, len, map, path, opt, err);
}

int amcik_bvh_load(amcik_skeleton *sk, amcik_motion *m, const char *path, amcik_warn_fn warn,
                   void *warn_ctx, amcik_error *err)
{
    amcik_amc_read_options o = {warn, warn_ctx, 0, NULL, 0};
    return amcik_bvh_load_with(sk, m, path, &o, err);
}

/* ------------------------------------------------------------------------ */
/* Writing                                                                   */

/* The shortest "%.*g" that reads back as the same double. */
static size_t exact_num(char *buf, double v)
{
    size_t n = 0;
    for (int prec = 6; prec <= 17; prec++) {
        n = amcik_format_g(buf, v, prec);
        const char *stop;
        double back;
        if (amcik_scan_double(buf, buf + n, &stop, &back) == AMCIK_NUM_OK && back == v)
            break;
    }
    return n;
}

/* The header (the reader's: hierarchy, MOTION, 'Frames:', 'Frame Time:')
 * with 'Frames:' n_frames and 'Frame Time:' 1 / rate, each re-spelled only
 * when it says something else: a clip cut short, trimmed or resampled
 * stays a file amcik reads back, and an unchanged one keeps its bytes. */
static int write_header(FILE *out, const char *h, size_t len, long n_frames, double rate)
{
    size_t at = len;
    for (size_t s = 0; s < len && at == len;) {
        size_t t = s;
        while (t < len && amcik_is_blank(h[t]))
            t++;
        if (len - t >= 6 && strncasecmp(h + t, "motion", 6) == 0 &&
            (t + 6 == len || amcik_is_blank(h[t + 6]) || h[t + 6] == '\n'))
            at = t + 6;
        const char *nl = memchr(h + s, '\n', len - s);
        s = nl ? (size_t)(nl - h) + 1 : len;
    }
    /* The spans of the tokens after MOTION: Frames: N Frame Time: T. */
    size_t tok_s[5], tok_e[5];
    int n_tok = 0;
    for (size_t p = at; p < len && n_tok < 5;) {
        while (p < len && (amcik_is_blank(h[p]) || h[p] == '\n'))
            p++;
        size_t e = p;
        while (e < len && !amcik_is_blank(h[e]) && h[e] != '\n')
            e++;
        if (e > p) {
            tok_s[n_tok] = p;
            tok_e[n_tok++] = e;
        }
        p = e;
    }
    if (n_tok < 5)
        return fwrite(h, 1, len, out) == len;
    char count[32], time[AMCIK_NUM_BUF];
    size_t cn = (size_t)snprintf(count, sizeof count, "%ld", n_frames), tn = 0;
    /* By value: "Frames: 007" the reader took for 7 frames stays as written. */
    long said = 0;
    int same_count = 1;
    for (size_t i = tok_s[1]; i < tok_e[1] && same_count; i++) {
        if (h[i] < '0' || h[i] > '9' || said > (LONG_MAX - 9) / 10)
            same_count = 0;
        else
            said = said * 10 + (h[i] - '0');
    }
    same_count = same_count && said == n_frames;
    const char *stop;
    double ft = 0;
    int same_time = !(rate > 0) ||
                    (amcik_scan_double(h + tok_s[4], h + tok_e[4], &stop, &ft) == AMCIK_NUM_OK &&
                     stop == h + tok_e[4] && ft > 0 && rate_of(ft) == rate);
    if (!same_time)
        tn = exact_num(time, 1.0 / rate);
    int ok = 1;
    size_t run = 0;
    if (!same_count) {
        ok = fwrite(h, 1, tok_s[1], out) == tok_s[1] && fwrite(count, 1, cn, out) == cn;
        run = tok_e[1];
    }
    if (!same_time) {
        ok = ok && fwrite(h + run, 1, tok_s[4] - run, out) == tok_s[4] - run &&
             fwrite(time, 1, tn, out) == tn;
        run = tok_e[4];
    }
    return ok && fwrite(h + run, 1, len - run, out) == len - run;
}

/* The bone of every channel, for the writers that go value by value. */
static int *channel_bones(const amcik_skeleton *sk)
{
    int *cb = malloc((size_t)(sk->n_channels > 0 ? sk->n_channels : 1) * sizeof *cb);
    if (cb)
        for (int b = 0; b < sk->n_bones; b++)
            for (int k = 0; k < sk->bones[b].n_dof; k++)
                cb[sk->bones[b].chan_offset + k] = b;
    return cb;
}

/* The first value the writer re-formats that is not finite: no file amcik
 * writes holds one, and no reader would take it back.  A frame whose
 * values are all finite (every frame of a file that reads back) is passed
 * by one test a value, without looking at its bones. */
static int check_finite(const amcik_motion *m, const amcik_skeleton *sk, int all, amcik_error *err)
{
    const size_t nb = (size_t)m->n_bones;
    for (long f = 0; f < m->n_frames; f++) {
        if (!all && !memchr(m->dirty + (size_t)f * nb, 1, nb))
            continue;   /* exact mode (m->dirty exists): a clean line is copied */
        const double *fv = amcik_motion_frame(m, f);
        /* the exponent field plus one carries into the sign bit exactly
         * when it is all ones (inf or NaN): integer operations a compiler
         * vectorises */
        uint64_t odd = 0;
        for (int c = 0; c < m->n_channels; c++) {
            uint64_t u;
            memcpy(&u, fv + c, sizeof u);
            odd |= (u & UINT64_C(0x7ff0000000000000)) + (UINT64_C(1) << 52);
        }
        if (!(odd >> 63))
            continue;
        for (int b = 0; b < sk->n_bones; b++) {
            const amcik_bone *bone = &sk->bones[b];
            if (!all && !amcik_motion_line_formatted(m, f, b))
                continue;
            const double *v = fv + bone->chan_offset;
            for (int k = 0; k < bone->n_dof; k++)
                if (!isfinite(v[k]))
                    return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                      "frame %ld: bone '%s' channel %s is %s, which no BVH holds",
                                      m->frame_number[f], bone->name,
                                      amcik_channel_name(bone->dof[k]),
                                      isnan(v[k]) ? "NaN" : "infinite");
        }
    }
    return AMCIK_OK;
}

/* The digits of every value of frame f when the writer re-formats them all
 * at the same digits (the usual case: a clip re-formatted, or built in
 * memory), so that the frame's values are one amcik_format_g_row(); else
 * 0. */
static int row_digits(const amcik_motion *m, const amcik_skeleton *sk, long f, int prec)
{
    const size_t at = (size_t)f * (size_t)m->n_bones;
    if (m->text) {   /* exact mode: every bone with channels dirty */
        if (!m->dirty)
            return 0;
        int all = 1;
        for (int b = 0; b < sk->n_bones; b++)
            all &= m->dirty[at + (size_t)b] | !sk->bones[b].n_dof;
        if (!all)
            return 0;
    }
    if (m->n_channels * (AMCIK_NUM_BUF + 1) > (int)AMCIK_TEXTOUT_CAP || m->n_channels == 0)
        return 0;
    if (!m->digits)
        return prec;
    int dg = 0;
    for (int b = 0; b < sk->n_bones; b++) {
        if (!sk->bones[b].n_dof)
            continue;
        int d = m->digits[at + (size_t)b] ? m->digits[at + (size_t)b] : prec;
        if (dg && d != dg)
            return 0;
        dg = d;
    }
    return dg;
}

/* The end of the n values of a frame's line s..e (its values as the reader
 * took them, then its end and any blank lines) when they are one blank
 * apart from its first byte, as amcik writes them; else NULL.  Then a
 * re-formatted line is one row.  Eight bytes at a time: with every byte of
 * the values below 0x80 (the reader checked them), ~((x | 0x80...) -
 * 0x21...) & 0x80... marks exactly the bytes below 0x21, the same with
 * 0x20 those below ' ' (the high bit set in every byte, no borrow crosses
 * one), so the values are single-spaced when n - 1 bytes are marked, none
 * below ' ', and the line starts with a value. */
static const char *single_spaced(const char *s, const char *e, int n)
{
    const uint64_t ones = UINT64_C(0x0101010101010101), high = UINT64_C(0x8080808080808080);
    while (e > s && (unsigned char)e[-1] <= ' ')
        e--;
    if (e == s || (unsigned char)*s <= ' ')
        return NULL;
    const char *p = s;
    uint64_t below = 0, x;
    long count = 0;
    while (e - p >= 8) {
        /* lanes of at most 255 marks, summed in 16-bit lanes */
        uint64_t lanes = 0;
        long nw = (e - p) / 8 < 255 ? (e - p) / 8 : 255;
        for (long w = 0; w < nw; w++) {
            memcpy(&x, p + 8 * w, 8);
            x |= high;
            lanes += (~(x - 0x21 * ones) & high) >> 7;
            below |= ~(x - 0x20 * ones) & high;
        }
        p += 8 * nw;
        uint64_t pairs = (lanes & UINT64_C(0x00ff00ff00ff00ff)) + (lanes >> 8 & UINT64_C(0x00ff00ff00ff00ff));
        count += (long)((pairs * UINT64_C(0x0001000100010001)) >> 48);
    }
    x = UINT64_C(0x4141414141414141);   /* 'A' past the end */
    memcpy(&x, p, (size_t)(e - p));
    x |= high;
    uint64_t last = (~(x - 0x21 * ones) & high) >> 7;
    count += (long)((last * ones) >> 56);
    below |= ~(x - 0x20 * ones) & high;
    return !below && count == n - 1 ? e : NULL;
}

/* The start of the exact and layout writers: the bone of every channel
 * (*chan_bone, the caller frees it), the header h (m->header_len bytes)
 * written, then t opened for the frames. */
static int begin_frames(const amcik_motion *m, const amcik_skeleton *sk, FILE *out, const char *h,
                        int **chan_bone, amcik_textout *t, amcik_error *err)
{
    if (!(*chan_bone = channel_bones(sk)))
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    int rc = write_header(out, h, m->header_len, m->n_frames, amcik_motion_frame_rate(m))
                 ? amcik_textout_open(t, out, err)
                 : amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "write error: %s", strerror(errno));
    if (rc) {
        free(*chan_bone);
        *chan_bone = NULL;
    }
    return rc;
}

/* The end of the value at s: the reader checked the line (blank-separated
 * numbers, all ASCII), so it is the first byte at or below ' '.  Eight
 * bytes at a time: with every byte below 0x80, (x - 0x21...) & ~x & 0x80...
 * marks exactly the bytes below 0x21 from the lowest one up (the first
 * borrow is exact), and the lowest mark is the end. */
static const char *value_end(const char *s, const char *e)
{
    const uint64_t ones = UINT64_C(0x0101010101010101), high = UINT64_C(0x8080808080808080);
    while (e - s >= 8) {
        uint64_t x;
        memcpy(&x, s, sizeof x);
        uint64_t hit = (x - 0x21 * ones) & ~x & high;
        if (hit)
            return s + (__builtin_ctzll(hit) >> 3);
        s += 8;
    }
    while (s < e && (unsigned char)*s > ' ')
        s++;
    return s;
}

/* Frame f's line s..e into p: its blanks and clean values as read, the
 * dirty bones' values re-formatted; returns the bytes written, at most
 * (e - s) + n_channels * AMCIK_NUM_BUF. */
static size_t exact_line(const amcik_motion *m, const int *chan_bone, long f,
                         const unsigned char *d, int prec, const char *s, const char *e, char *p)
{
    const double *v = amcik_motion_frame(m, f);
    char *p0 = p;
    for (int i = 0; i < m->n_channels; i++) {
        if (s < e && *s == ' ')   /* mostly one blank */
            *p++ = *s++;
        while (s < e && amcik_is_blank(*s))
            *p++ = *s++;
        const char *tk = value_end(s, e);
        int c = m->file_chan[i], b = chan_bone[c];
        if (d[b]) {
            p += amcik_format_g(p, v[c], amcik_motion_line_digits(m, f, b, prec));
        } else {
            memcpy(p, s, (size_t)(tk - s));
            p += tk - s;
        }
        s = tk;
    }
    memcpy(p, s, (size_t)(e - s));
    return (size_t)(p + (e - s) - p0);
}

/* Exact mode: the hierarchy and untouched frames as read; a dirty bone's
 * values re-formatted at its line's digits (amcik_motion_line_digits), the
 * rest of its frame's line as it was.  A line longer than the buffer goes
 * value by value. */
static int write_exact(const amcik_motion *m, const amcik_skeleton *sk, FILE *out, int prec,
                       amcik_error *err)
{
    const size_t nb = (size_t)m->n_bones;
    int *chan_bone;
    amcik_textout t;
    int rc = begin_frames(m, sk, out, m->text, &chan_bone, &t, err);
    if (rc)
        return rc;
    size_t run = m->header_len;   /* start of unchanged bytes not yet written */
    for (long f = 0; f < m->n_frames && !t.failed; f++) {
        const unsigned char *d = m->dirty + (size_t)f * nb;
        if (!memchr(d, 1, nb))
            continue;
        size_t start = m->frame_off[f], stop = m->frame_off[f + 1];
        amcik_textout_put(&t, m->text + run, start - run);
        const char *s = m->text + start, *e = m->text + stop;
        const double *v = amcik_motion_frame(m, f);
        int dg = row_digits(m, sk, f, prec);
        const char *ve = dg ? single_spaced(s, e, m->n_channels) : NULL;
        if (ve) {
            char *p = amcik_textout_room(&t, (size_t)m->n_channels * (AMCIK_NUM_BUF + 1));
            amcik_textout_wrote(&t, amcik_format_g_row(p, v, m->file_chan, m->n_channels, dg));
            amcik_textout_put(&t, ve, (size_t)(e - ve));
            run = stop;
            continue;
        }
        size_t most = (stop - start) + (size_t)m->n_channels * AMCIK_NUM_BUF;
        if (most <= AMCIK_TEXTOUT_CAP) {
            amcik_textout_wrote(&t, exact_line(m, chan_bone, f, d, prec, s, e,
                                               amcik_textout_room(&t, most)));
            run = stop;
            continue;
        }
        for (int i = 0; i < m->n_channels; i++) {
            const char *b0 = s;
            while (s < e && amcik_is_blank(*s))
                s++;
            const char *tk = s;
            while (tk < e && !amcik_is_blank(*tk) && *tk != '\n')
                tk++;
            int c = m->file_chan[i], b = chan_bone[c];
            amcik_textout_put(&t, b0, (size_t)(s - b0));
            if (d[b])
                amcik_textout_wrote(&t, amcik_format_g(amcik_textout_room(&t, AMCIK_NUM_BUF), v[c],
                                                       amcik_motion_line_digits(m, f, b, prec)));
            else
                amcik_textout_put(&t, s, (size_t)(tk - s));
            s = tk;
        }
        amcik_textout_put(&t, s, (size_t)(e - s));
        run = stop;
    }
    /* Up to the end of the last frame kept: a cut frame is left out. */
    size_t tail = m->frame_off[m->n_frames];
    if (tail > run)
        amcik_textout_put(&t, m->text + run, tail - run);
    free(chan_bone);
    return amcik_textout_close(&t, err);
}

/* Layout mode: a motion built in memory with a BVH file's layout
 * (amcik_bvh_adopt_layout): that file's hierarchy, then every frame's
 * values in its channel order, each at its line's digits, lines ending as
 * the hierarchy's first line does. */
static int write_layout(const amcik_motion *m, const amcik_skeleton *sk, FILE *out, int prec,
                        amcik_error *err)
{
    const char *nl = memchr(m->header, '\n', m->header_len);
    int crlf = nl && nl > m->header && nl[-1] == '\r';
    int *chan_bone;
    amcik_textout t;
    int rc = begin_frames(m, sk, out, m->header, &chan_bone, &t, err);
    if (rc)
        return rc;
    if (m->header_len > 0 && m->header[m->header_len - 1] != '\n' && m->n_frames > 0)
        amcik_textout_put(&t, crlf ? "\r\n" : "\n", crlf ? 2 : 1);
    for (long f = 0; f < m->n_frames && !t.failed; f++) {
        const double *v = amcik_motion_frame(m, f);
        int dg = row_digits(m, sk, f, prec);
        if (dg) {
            char *p = amcik_textout_room(&t, (size_t)m->n_channels * (AMCIK_NUM_BUF + 1));
            amcik_textout_wrote(&t, amcik_format_g_row(p, v, m->file_chan, m->n_channels, dg));
        }
        for (int i = 0; i < m->n_channels && !dg; i++) {
            int c = m->file_chan[i];
            char *p = amcik_textout_room(&t, AMCIK_NUM_BUF + 1);
            size_t n = 0;
            if (i)
                p[n++] = ' ';
            n += amcik_format_g(p + n, v[c], amcik_motion_line_digits(m, f, chan_bone[c], prec));
            amcik_textout_wrote(&t, n);
        }
        amcik_textout_put(&t, crlf ? "\r\n" : "\n", crlf ? 2 : 1);
    }
    free(chan_bone);
    return amcik_textout_close(&t, err);
}

int amcik_bvh_adopt_layout(amcik_motion *m, const amcik_motion *layout, amcik_error *err)
{
    if (m->text || layout->format != AMCIK_MOTION_BVH || !layout->file_chan || !layout->header ||
        m->n_bones != layout->n_bones || m->n_channels != layout->n_channels)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "a BVH layout goes to a motion built in memory on its own skeleton");
    size_t nc = (size_t)(m->n_channels > 0 ? m->n_channels : 1);
    int *fc = malloc(nc * sizeof *fc);
    char *h = malloc(layout->header_len + 1);
    if (!fc || !h) {
        free(fc);
        free(h);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    memcpy(fc, layout->file_chan, (size_t)m->n_channels * sizeof *fc);
    memcpy(h, layout->header, layout->header_len);
    h[layout->header_len] = '\0';
    free(m->file_chan);
    free(m->header);
    m->file_chan = fc;
    m->header = h;
    m->header_len = layout->header_len;
    m->format = AMCIK_MOTION_BVH;
    return AMCIK_OK;
}

static void put_indent(FILE *out, int depth)
{
    for (int i = 0; i < depth; i++)
        putc('\t', out);
}

static void put_vec(FILE *out, const double v[3], double scale)
{
    char buf[AMCIK_NUM_BUF];
    for (int c = 0; c < 3; c++) {
        exact_num(buf, v[c] * scale + 0.0);
        fprintf(out, " %s", buf);
    }
}

/* The parent's bone vector (the root has none) plus b's start offset. */
static void joint_offset(const amcik_skeleton *sk, int b, double o[3])
{
    const amcik_bone *bone = &sk->bones[b];
    for (int c = 0; c < 3; c++)
        o[c] = 0;
    if (bone->parent < 0)
        return;
    const amcik_bone *p = &sk->bones[bone->parent];
    for (int c = 0; c < 3; c++)
        o[c] = (bone->parent > 0 ? p->unit_dir[c] * p->length : 0.0) + bone->offset[c];
}

/* Whether joint b needs position channels: the root, a start translation,
 * or a parent whose ASF translation or length channels move its end (and
 * so b's start) frame by frame. */
static int has_position(const amcik_skeleton *sk, int b)
{
    const amcik_bone *bone = &sk->bones[b];
    return b == 0 || bone->start_translation || sk->bones[bone->parent].has_offset_channels;
}

/* Joint b's position channels for the frame chan: its place in the parent
 * joint's rest frame, the parent's bone vector as posed by its own
 * translation and length channels (C_p * t + unit(dir_p) * (length_p + l),
 * since G_p^-1 * F_p = C_p) plus b's offset and start translation. */
static void joint_position(const amcik_skeleton *sk, int b, const double *chan, double p[3])
{
    const amcik_bone *bone = &sk->bones[b];
    if (b == 0) {
        memcpy(p, sk->root_position, 3 * sizeof *p);
        for (int i = 0; i < bone->n_dof; i++)
            if (bone->dof[i] <= AMCIK_CH_TZ)
                p[bone->dof[i]] += chan[bone->chan_offset + i];
        return;
    }
    const amcik_bone *pa = &sk->bones[bone->parent];
    double t[3] = {0, 0, 0}, l = 0;
    for (int i = 0; bone->parent > 0 && i < pa->n_dof; i++) {
        int ch = pa->dof[i];
        if (ch <= AMCIK_CH_TZ && !pa->start_translation)
            t[ch] = chan[pa->chan_offset + i];
        else if (ch == AMCIK_CH_L)
            l = chan[pa->chan_offset + i];
    }
    double ct[3];
    amcik_mat3_vec(pa->C, t, ct);
    for (int c = 0; c < 3; c++)
        p[c] = (bone->parent > 0 ? ct[c] + pa->unit_dir[c] * (pa->length + l) : 0.0) + bone->offset[c];
    for (int i = 0; bone->start_translation && i < bone->n_dof; i++)
        if (bone->dof[i] <= AMCIK_CH_TZ)
            p[bone->dof[i]] += chan[bone->chan_offset + i];
}

static int write_hierarchy(const amcik_skeleton *sk, FILE *out, const char *order, double scale,
                           int *depth)
{
    static const char *const pos = "Xposition Yposition Zposition";
    fputs("HIERARCHY\n", out);
    for (int k = 0; k < sk->n_bones; k++) {
        int b = sk->topo[k];
        const amcik_bone *bone = &sk->bones[b];
        int dep = bone->parent >= 0 ? depth[bone->parent] + 1 : 0;
        depth[b] = dep;
        put_indent(out, dep);
        fprintf(out, "%s %s\n", b == 0 ? "ROOT" : "JOINT", bone->name);
        put_indent(out, dep);
        fputs("{\n", out);
        double o[3];
        joint_offset(sk, b, o);
        put_indent(out, dep + 1);
        fputs("OFFSET", out);
        put_vec(out, o, scale);
        putc('\n', out);
        put_indent(out, dep + 1);
        int six = has_position(sk, b);
        fprintf(out, "CHANNELS %d%s%s %crotation %crotation %crotation\n", six ? 6 : 3,
                six ? " " : "", six ? pos : "", order[0], order[1], order[2]);
        if (bone->first_child < 0) {
            double v[3];
            for (int c = 0; c < 3; c++)
                v[c] = b > 0 ? bone->unit_dir[c] * bone->length : 0.0;
            put_indent(out, dep + 1);
            fputs("End Site\n", out);
            put_indent(out, dep + 1);
            fputs("{\n", out);
            put_indent(out, dep + 2);
            fputs("OFFSET", out);
            put_vec(out, v, scale);
            putc('\n', out);
            put_indent(out, dep + 1);
            fputs("}\n", out);
        }
        /* Close every joint whose subtree ends here. */
        int next = k + 1 < sk->n_bones ? sk->topo[k + 1] : -1;
        int next_dep = next >= 0 ? depth[sk->bones[next].parent] + 1 : 0;
        for (int d = dep; d >= next_dep; d--) {
            put_indent(out, d);
            fputs("}\n", out);
        }
    }
    return 0;
}

/* One value of a derived frame line, a blank before all but the first. */
static void put_value(amcik_textout *t, int *first, double v, int prec)
{
    char *p = amcik_textout_room(t, AMCIK_NUM_BUF + 1);
    size_t n = 0;
    if (!*first)
        p[n++] = ' ';
    *first = 0;
    amcik_textout_wrote(t, n + amcik_format_g(p + n, v, prec));
}

static int write_derived(const amcik_motion *m, const amcik_skeleton *sk, FILE *out,
                         const char *order, int prec, double scale, amcik_error *err)
{
    int axes[3];   /* applied first first: the reverse of the file order */
    char rev[4] = {order[2], order[1], order[0], '\0'};
    amcik_rot_order(rev, axes);
    for (int b = 1; b < sk->n_bones; b++)
        if (sk->bones[b].has_offset_channels && sk->bones[b].first_child < 0)
            return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                              "leaf bone '%s' has translation or length channels, which a BVH "
                              "End Site cannot follow",
                              sk->bones[b].name);
    size_t nb = (size_t)sk->n_bones;
    int *depth = malloc(nb * sizeof *depth);
    double *prev = calloc(nb * 3, sizeof *prev);
    if (!depth || !prev) {
        free(depth);
        free(prev);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    write_hierarchy(sk, out, order, scale, depth);
    char ft[AMCIK_NUM_BUF];
    exact_num(ft, 1.0 / amcik_motion_frame_rate(m));
    fprintf(out, "MOTION\nFrames: %ld\nFrame Time: %s\n", m->n_frames, ft);
    double ang = amcik_motion_angle_scale(m), deg = 180.0 / AMCIK_PI;
    amcik_textout t;
    int rc = amcik_textout_open(&t, out, err);
    if (rc) {
        free(depth);
        free(prev);
        return rc;
    }
    for (long f = 0; f < m->n_frames && !t.failed; f++) {
        const double *chan = amcik_motion_frame(m, f);
        int first = 1;
        for (int k = 0; k < sk->n_bones; k++) {
            int b = sk->topo[k];
            const amcik_bone *bone = &sk->bones[b];
            if (has_position(sk, b)) {
                double p[3];
                joint_position(sk, b, chan, p);
                for (int c = 0; c < 3; c++) {
                    if (!isfinite(p[c] * scale)) {
                        free(depth);
                        free(prev);
                        amcik_textout_close(&t, NULL);
                        return amcik_fail(err, AMCIK_E_DATA, NULL, 0, 0,
                                          "frame %ld: joint '%s' lies past the largest double "
                                          "(1.8e308), which no BVH holds", m->frame_number[f],
                                          bone->name);
                    }
                    put_value(&t, &first, p[c] * scale, prec);
                }
            }
            /* C * M * C^-1, decomposed nearest the previous frame's angles. */
            double M[9], T[9], R[9], a[3];
            amcik_fk_channel_rotation(bone, chan, ang, M);
            amcik_mat3_mul(bone->C, M, T);
            amcik_mat3_mul(T, bone->Cinv, R);
            amcik_rot_decompose(R, axes, prev + 3 * b, a);
            memcpy(prev + 3 * b, a, sizeof a);
            for (int i = 0; i < 3; i++) {
                put_value(&t, &first, a[order[i] - 'X'] * deg, prec);
            }
        }
        amcik_textout_put(&t, "\n", 1);
    }
    free(depth);
    free(prev);
    return amcik_textout_close(&t, err);
}

int amcik_bvh_write(const amcik_motion *m, const amcik_skeleton *sk, FILE *out,
                    const amcik_bvh_options *opt, amcik_error *err)
{
    amcik_bvh_options o = {0};
    if (opt)
        o = *opt;
    int prec = o.precision ? o.precision : AMCIK_AMC_PRECISION;
    if (prec < 1 || prec > 17)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "precision %d is not in 1..17", prec);
    char order[4] = AMCIK_BVH_ORDER;
    if (o.order) {
        int axes[3];
        if (amcik_rot_order(o.order, axes) != 0)
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "rotation order '%s' is not three distinct letters of XYZ", o.order);
        for (int i = 0; i < 3; i++)
            order[i] = (char)("XYZ"[axes[i]]);
    }
    double scale = o.scale != 0 ? o.scale : 1.0;
    if (!isfinite(scale) || !(scale > 0))
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "scale must be positive and finite");
    if (sk->n_bones != m->n_bones || sk->n_channels != m->n_channels || sk->n_bones < 1)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                          "motion was read against another skeleton (%d bones, %d channels)",
                          m->n_bones, m->n_channels);
    int as_read = m->format == AMCIK_MOTION_BVH && m->file_chan && !o.order && o.scale == 0 &&
                  !o.derive;
    int exact = as_read && m->text && m->dirty;
    int rc = check_finite(m, sk, !exact, err);
    if (rc)
        return rc;
    if (exact)
        rc = write_exact(m, sk, out, prec, err);
    else if (as_read && !m->text && m->header)
        rc = write_layout(m, sk, out, prec, err);
    else
        rc = write_derived(m, sk, out, order, prec, scale, err);
    if (!rc && (fflush(out) != 0 || ferror(out)))
        rc = amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "write error: %s", strerror(errno));
    return rc;
}
