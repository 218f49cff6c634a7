/*
 * script.c - the YAML constraint script: libyaml events -> a small tree of
 * nodes -> a validated amcik_script with bones resolved against a skeleton.
 * The only file that includes <yaml.h>.  It reads, checks and copies out;
 * it solves nothing and prints nothing.
 *
 * Schema (every key optional unless marked; defaults in brackets):
 *
 *   script     ::= { version: 1                  required; the only version
 *                    units: file|m|cm|mm|in      [file]; of every LENGTH written bare
 *                    solver: solver              [every default]
 *                    frames: FRAMES              [all]; default of every constraint
 *                    contacts: contacts          [all auto]; of every frames: contacts,
 *                                                and the defaults of retarget: contacts:
 *                    root: root                  [no root channel moves]
 *                    constraints: [constraint*]  [none]
 *                    retarget: retarget }        [absent]
 *   solver     ::= { method: pinv|dls|sdls [sdls]   tolerance: LENGTH > 0 [1.0e-4]
 *                    orientation_tolerance: NUM > 0 [0.01], degrees
 *                    max_iterations: INT 1..100000 [100]   damping: NUM >= 0 [0.05]
 *                    joint_limits: BOOL [true]      stay_close: NUM >= 0 [0.01]
 *                    velocity_prior: 0 <= NUM < 1 [0.8]   max_jump: NUM >= 0 [4], degrees
 *                    stiffness: anatomy | none | NUM | {BONE: NUM, ...} [anatomy],
 *                               values 0 <= NUM < 1
 *                    coherence: INT 0..120 [0]      coherence_passes: INT 1..10 [3] }
 *   root       ::= { translate: BOOL | [x|y|z, ...] [false]   rotate: BOOL [false] }
 *   constraint ::= { name: NAME                  required, unique
 *                    effector: BONE              required; the END of the bone
 *                    chain: BONE | leg|arm|spine | [BONE, ...]   required
 *                    point: VEC3                 [0, 0, 0], offset from the bone's end
 *                    frames: FRAMES              [the script's frames]
 *                    contacts: contacts          [the script's]; only with frames: contacts
 *                    target                      required, exactly one of
 *                      pin: first|mean | position: VEC3 | offset: VEC3 | above: LENGTH
 *                      | keys: [{frame: INT >= 0, position: VEC3}, ...]  frames increasing
 *                    interpolation: linear|smooth [linear]   only with keys
 *                    orientation: source         [absent]
 *                    blend: INT >= 0 [0]         weight: NUM > 0 [1] }
 *   contacts   ::= { floor: auto | LENGTH [auto]   height: auto | LENGTH > 0 [auto]
 *                    speed: auto | LENGTH > 0 [auto]   min_frames: INT >= 1 [4] }
 *   retarget   ::= { to: PATH                    relative to the script's folder
 *                    map: MAP | [MAP, ...]       [names]; at most one of auto|names
 *                    root_scale: auto | NUM > 0  [auto]
 *                    follow: [BONE, ...]         [the feet and hands in sk, by anatomy.h:
 *                                                 lfoot rfoot lhand rhand on CMU's]
 *                    contacts: { feet: [BONE, ...] [amcik_anatomy_feet: ltoes rtoes on CMU's]
 *                                and the keys of contacts, defaults the script's } }
 *   MAP        ::= auto | names | {BONE: NAME, ...}  target names distinct, each bone once
 *   FRAMES     ::= all | contacts | INT | "A-B" | "1,5,10-20" | [INT | "A-B", ...]
 *   VEC3       ::= [LENGTH, LENGTH, LENGTH]
 *   LENGTH     ::= NUM | NUM UNIT | NUMUNIT     UNIT one of m cm mm in; converted to
 *                                               the skeleton's units (units.h)
 *
 * The events become a tree of nodes first (a script is small): checks that
 * span keys - one target per constraint, a chain that needs the effector,
 * frames that default to the top-level ones - then do not depend on the
 * order the keys were written in, and every node keeps its mark.
 *
 * Decisions:
 * - A constraint must name its chain: no default could guess how much of
 *   the body the user means to move.
 * - The root's channels are governed by the root: section alone.  "chain:
 *   root" means the whole path from the root's child on that side down to
 *   the effector; a chain list may not name the root.
 * - A quoted scalar is always a string.  NUM and INT are plain decimal
 *   scalars, parsed whole and finite (1e999, .inf and .nan are refused, so
 *   are YAML 1.1's 0x10 and 1_000); an INT has no point or exponent.  BOOL is true or false
 *   (True, TRUE, False, FALSE too, as YAML 1.2): YAML 1.1's yes/no/on/off
 *   are refused because "no" silently meaning false surprises people.
 * - An empty value (or ~, null) for solver, root, retarget, contacts or map
 *   means an empty mapping, so a section can be left with its keys
 *   commented out.
 * - Anchors, aliases, tags and multiple documents are refused.
 * - Keys are checked in document order; the top-level sections are
 *   processed as version, units, solver, frames, contacts, root,
 *   constraints, retarget, because lengths use the units and constraints
 *   the frames, contacts and root settings.
 * - A length is converted as it is read, so that the rest of amcik knows
 *   only the skeleton's units; a unit after a number that is no length is
 *   an error rather than a silent misreading.
 * - The chain shortcuts (leg, arm, spine) are resolved here from the bone
 *   names (anatomy.h): the constraint then holds bones like any other.  A
 *   bone named like a shortcut is that bone.
 * - frames: contacts needs the motion: the constraint keeps the flag and
 *   its thresholds, and amcik_script_resolve_contacts() (contacts.h) fills
 *   its frames.
 */
#include "amcik/script.h"
#include "amcik/anatomy.h"
#include "amcik/io.h"
#include "amcik/rot.h"
#include "amcik/solve.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <yaml.h>

#define MAX_DEPTH 32   /* the schema nests 6 deep; this stops runaway input */

/* ---- A tree of the document, built from events ------------------------ */

typedef enum node_kind { NODE_SCALAR, NODE_LIST, NODE_MAP } node_kind;

typedef struct node {
    node_kind kind;
    int plain;               /* plain scalar: may be a number, bool or null */
    int quoted;              /* '...' or "...": the text starts one column in */
    long line, column;       /* 1-based */
    char *text;              /* scalar text, NUL-terminated; NULL otherwise */
    int n, cap;              /* list items, or map keys and values alternating */
    struct node *kids;
} node;

typedef struct ctx {
    yaml_parser_t parser;
    const char *path;
    const char *text;
    size_t len;
    const amcik_skeleton *sk;
    amcik_script *s;
    amcik_error *err;
    amcik_unit unit;         /* of lengths written without one: the units: key */
    char found[80];          /* describe()'s buffer: one description per message */
} ctx;

static void node_free(node *n)
{
    for (int i = 0; i < n->n; i++)
        node_free(&n->kids[i]);
    free(n->kids);
    free(n->text);
}

/* The one place where libyaml's 0-based marks become amcik's 1-based ones. */
static void set_mark(node *n, yaml_mark_t mark)
{
    n->line = (long)mark.line + 1;
    n->column = (long)mark.column + 1;
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static int fail(ctx *c, const node *at, const char *fmt, ...)
{
    char msg[sizeof c->err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return amcik_fail(c->err, AMCIK_E_DATA, c->path, at->line, at->column, "%s", msg);
}

static int no_memory(ctx *c)
{
    return amcik_fail(c->err, AMCIK_E_NOMEM, c->path, 0, 0, "out of memory reading the script");
}

/* libyaml's reader reports a byte offset, not a mark. */
static void offset_position(const ctx *c, size_t off, node *at)
{
    at->line = 1;
    at->column = 1;
    for (size_t i = 0; i < off && i < c->len; i++) {
        if (c->text[i] == '\n') {
            at->line++;
            at->column = 1;
        } else {
            at->column++;
        }
    }
}

static int syntax_error(ctx *c)
{
    const yaml_parser_t *p = &c->parser;
    const char *problem = p->problem ? p->problem : "syntax error";
    node at = {0}, where = {0};
    if (p->error == YAML_MEMORY_ERROR)
        return no_memory(c);
    if (p->error == YAML_READER_ERROR) {
        offset_position(c, p->problem_offset, &at);
        if (p->problem_value != -1)
            return fail(c, &at, "invalid YAML: %s (0x%X)", problem, (unsigned)p->problem_value);
        return fail(c, &at, "invalid YAML: %s", problem);
    }
    set_mark(&at, p->problem_mark);
    if (!p->context)
        return fail(c, &at, "invalid YAML: %s", problem);
    set_mark(&where, p->context_mark);
    return fail(c, &at, "invalid YAML: %s (%s at line %ld, column %ld)", problem, p->context,
                where.line, where.column);
}

/* Fills *ev; on failure *ev holds nothing that needs deleting. */
static int next_event(ctx *c, yaml_event_t *ev)
{
    if (yaml_parser_parse(&c->parser, ev))
        return AMCIK_OK;
    yaml_event_delete(ev);
    return syntax_error(c);
}

static node *add_kid(node *parent)
{
    if (parent->n == parent->cap) {
        int cap = parent->cap ? parent->cap * 2 : 4;
        node *k = realloc(parent->kids, (size_t)cap * sizeof *k);
        if (!k)
            return NULL;
        parent->kids = k;
        parent->cap = cap;
    }
    node *kid = &parent->kids[parent->n++];
    memset(kid, 0, sizeof *kid);
    return kid;
}

static int build_node(ctx *c, yaml_event_t *ev, node *out, int depth);

/* The keys of a mapping being built: kid index + 1 per slot, 0 empty;
 * open addressing, at most half full, so that a check is O(1). */
typedef struct key_set {
    int *slot;
    size_t mask;             /* slots - 1; 0 before the first key */
    int n;
} key_set;

static size_t text_hash(const char *s)
{
    uint64_t h = 1469598103934665603ULL;   /* FNV-1a */
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 1099511628211ULL;
    return (size_t)h;
}

static int key_set_grow(key_set *ks, const node *map)
{
    size_t size = ks->mask ? 2 * (ks->mask + 1) : 16;
    int *slot = calloc(size, sizeof *slot);
    if (!slot)
        return -1;
    for (size_t i = 0; ks->mask && i <= ks->mask; i++)
        if (ks->slot[i]) {
            size_t j = text_hash(map->kids[ks->slot[i] - 1].text) & (size - 1);
            while (slot[j])
                j = (j + 1) & (size - 1);
            slot[j] = ks->slot[i];
        }
    free(ks->slot);
    ks->slot = slot;
    ks->mask = size - 1;
    return 0;
}

/* A key just built at kids[n-1]: must be a scalar and new in the mapping. */
static int check_key(ctx *c, const node *map, key_set *ks)
{
    int at = map->n - 1;
    const node *key = &map->kids[at];
    if (key->kind != NODE_SCALAR)
        return fail(c, key, "mapping keys must be names, found a %s",
                    key->kind == NODE_LIST ? "list" : "mapping");
    if (2 * ((size_t)ks->n + 1) > ks->mask + 1 && key_set_grow(ks, map))
        return no_memory(c);
    size_t j = text_hash(key->text) & ks->mask;
    for (; ks->slot[j]; j = (j + 1) & ks->mask) {
        const node *first = &map->kids[ks->slot[j] - 1];
        if (strcmp(first->text, key->text) == 0)
            return fail(c, key, "duplicate key '%s' (first at line %ld)", key->text, first->line);
    }
    ks->slot[j] = at + 1;
    ks->n++;
    return AMCIK_OK;
}

/* Builds the items of a list or the pairs of a mapping up to its end event. */
static int build_children(ctx *c, node *out, yaml_event_type_t end, int depth)
{
    key_set keys = {NULL, 0, 0};
    int rc;
    for (;;) {
        yaml_event_t kid;
        if ((rc = next_event(c, &kid)))
            break;
        if (kid.type == end) {
            yaml_event_delete(&kid);
            break;
        }
        node *slot = add_kid(out);
        if (!slot) {
            yaml_event_delete(&kid);
            rc = no_memory(c);
            break;
        }
        rc = build_node(c, &kid, slot, depth + 1);
        /* Mapping children alternate key, value: odd counts end on a key. */
        if (!rc && out->kind == NODE_MAP && out->n % 2 == 1)
            rc = check_key(c, out, &keys);
        if (rc)
            break;
    }
    free(keys.slot);
    return rc;
}

static int build_scalar(ctx *c, const yaml_event_t *ev, node *out)
{
    const char *v = (const char *)ev->data.scalar.value;
    size_t len = ev->data.scalar.length;
    yaml_scalar_style_t style = ev->data.scalar.style;
    out->kind = NODE_SCALAR;
    out->plain = style == YAML_PLAIN_SCALAR_STYLE;
    out->quoted = style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
                  style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
    if (memchr(v, '\0', len))
        return fail(c, out, "strings must not contain NUL characters");
    out->text = malloc(len + 1);
    if (!out->text)
        return no_memory(c);
    memcpy(out->text, v, len);
    out->text[len] = '\0';
    return AMCIK_OK;
}

/* Turns the event, and for a collection the events up to its end, into
 * *out.  Takes ownership of *ev.  On failure *out may be partly built; the
 * caller frees it with the rest of the tree. */
static int build_node(ctx *c, yaml_event_t *ev, node *out, int depth)
{
    int rc = AMCIK_OK;
    const yaml_char_t *anchor = NULL, *tag = NULL;
    set_mark(out, ev->start_mark);
    switch (ev->type) {
    case YAML_SCALAR_EVENT:
        anchor = ev->data.scalar.anchor;
        tag = ev->data.scalar.tag;
        break;
    case YAML_SEQUENCE_START_EVENT:
        anchor = ev->data.sequence_start.anchor;
        tag = ev->data.sequence_start.tag;
        break;
    case YAML_MAPPING_START_EVENT:
        anchor = ev->data.mapping_start.anchor;
        tag = ev->data.mapping_start.tag;
        break;
    case YAML_ALIAS_EVENT:
        rc = fail(c, out, "aliases are not supported");
        goto done;
    default:   /* libyaml emits only nodes where a node is due */
        rc = fail(c, out, "invalid YAML: unexpected event");
        goto done;
    }
    if (anchor) {
        rc = fail(c, out, "anchors are not supported");
    } else if (tag) {
        rc = fail(c, out, "tags are not supported");
    } else if (depth > MAX_DEPTH) {
        rc = fail(c, out, "the script nests too deeply (more than %d levels)", MAX_DEPTH);
    } else if (ev->type == YAML_SCALAR_EVENT) {
        rc = build_scalar(c, ev, out);
    } else if (ev->type == YAML_SEQUENCE_START_EVENT) {
        out->kind = NODE_LIST;
        rc = build_children(c, out, YAML_SEQUENCE_END_EVENT, depth);
    } else {
        out->kind = NODE_MAP;
        rc = build_children(c, out, YAML_MAPPING_END_EVENT, depth);
    }
done:
    yaml_event_delete(ev);
    return rc;
}

/* The stream must hold exactly one document.  Each event is deleted before
 * the next is read; deleting one twice is harmless, as libyaml zeroes it. */
static int read_tree(ctx *c, node *root)
{
    yaml_event_t ev;
    node at = {0};
    int rc;
    memset(&ev, 0, sizeof ev);
    if ((rc = next_event(c, &ev)))   /* stream start */
        goto done;
    yaml_event_delete(&ev);
    if ((rc = next_event(c, &ev)))
        goto done;
    if (ev.type == YAML_STREAM_END_EVENT) {
        set_mark(&at, ev.start_mark);
        rc = fail(c, &at, "the script is empty");
        goto done;
    }
    yaml_event_delete(&ev);   /* document start */
    if ((rc = next_event(c, &ev)) || (rc = build_node(c, &ev, root, 0)))
        goto done;
    if ((rc = next_event(c, &ev)))   /* document end */
        goto done;
    yaml_event_delete(&ev);
    if ((rc = next_event(c, &ev)))
        goto done;
    if (ev.type == YAML_DOCUMENT_START_EVENT) {
        set_mark(&at, ev.start_mark);
        rc = fail(c, &at, "multiple documents are not supported (a script is one document)");
    }
done:
    yaml_event_delete(&ev);
    return rc;
}

/* ---- Reading values --------------------------------------------------- */

static int is_null(const node *n)
{
    static const char *const nulls[] = {"", "~", "null", "Null", "NULL"};
    if (n->kind != NODE_SCALAR || !n->plain)
        return 0;
    for (size_t i = 0; i < sizeof nulls / sizeof nulls[0]; i++)
        if (strcmp(n->text, nulls[i]) == 0)
            return 1;
    return 0;
}

/* How a value reads after "found". */
static const char *describe(ctx *c, const node *n)
{
    if (n->kind == NODE_MAP)
        return "a mapping";
    if (n->kind == NODE_LIST) {
        snprintf(c->found, sizeof c->found, "a list of %d item%s", n->n, n->n == 1 ? "" : "s");
        return c->found;
    }
    if (n->plain && n->text[0] == '\0')
        return "nothing";
    int cut = strlen(n->text) > 40;
    snprintf(c->found, sizeof c->found, "%s'%.*s%s'", n->quoted ? "the string " : "",
             cut ? 37 : 40, n->text, cut ? "..." : "");
    return c->found;
}

enum { NUM_OK, NUM_BAD, NUM_NONFINITE, NUM_UNIT };

static int nonfinite_word(const char *t)
{
    static const char *const words[] = {".inf", ".nan", "inf", "nan", "infinity"};
    if (*t == '+' || *t == '-')
        t++;
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (strcasecmp(t, words[i]) == 0)
            return 1;
    return 0;
}

/* The n bytes at t as a whole finite decimal number. */
static int decimal(const char *t, size_t n, double *out)
{
    char buf[128];
    /* strtod alone would take hex, "inf" and leading spaces. */
    if (n == 0 || n >= sizeof buf || strspn(t, "0123456789+-.eE") < n)
        return NUM_BAD;
    memcpy(buf, t, n);
    buf[n] = '\0';
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (end == buf || *end)
        return NUM_BAD;
    /* Overflow is refused; underflow to (nearly) zero is a fair reading. */
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return NUM_NONFINITE;
    *out = v;
    return NUM_OK;
}

/* A plain scalar "NUM" or, for a length, "NUM UNIT" / "NUMUNIT" (a YAML
 * plain scalar keeps the space: `[0, 10 cm, 0]`).  NUM_UNIT: the number
 * carries a word of letters after it, at text + *unit_off, *unit_len
 * bytes; the caller decides whether it names a unit. */
static int scalar_value(const node *n, double *out, size_t *unit_off, size_t *unit_len)
{
    if (n->kind != NODE_SCALAR || !n->plain)
        return NUM_BAD;
    const char *t = n->text;
    if (nonfinite_word(t))
        return NUM_NONFINITE;
    size_t len = strlen(t), num = strspn(t, "0123456789+-.eE");
    if (num == len)
        return decimal(t, len, out);
    /* The unit is a word of letters after the number, spaces between
     * allowed; a number that ends in an exponent's e ("1e", "5em") is no
     * number at all. */
    size_t end = num;
    if (end > 0 && (t[end - 1] == 'e' || t[end - 1] == 'E'))
        return NUM_BAD;
    size_t u = end;
    while (u < len && (t[u] == ' ' || t[u] == '\t'))
        u++;
    size_t w = u;
    while (w < len && isalpha((unsigned char)t[w]))
        w++;
    if (w == u || w != len)
        return NUM_BAD;
    int st = decimal(t, end, out);
    if (st != NUM_OK)
        return st;
    *unit_off = u;
    *unit_len = w - u;
    return NUM_UNIT;
}

static int scalar_number(const node *n, double *out)
{
    size_t off, len;
    int st = scalar_value(n, out, &off, &len);
    return st == NUM_UNIT ? NUM_BAD : st;
}

enum bound { ANY, NONNEG, POSITIVE };

static int check_bound(ctx *c, const node *k, const node *v, enum bound b, double x)
{
    if (b == POSITIVE && !(x > 0))
        return fail(c, v, "'%s' must be greater than 0, found %s", k->text, describe(c, v));
    if (b == NONNEG && x < 0)
        return fail(c, v, "'%s' must be at least 0, found %s", k->text, describe(c, v));
    return AMCIK_OK;
}

/* A number for key k that is not a length carries a unit: say so. */
static int unit_on_number(ctx *c, const node *k, const node *v)
{
    double x;
    size_t off, len;
    if (scalar_value(v, &x, &off, &len) != NUM_UNIT)
        return AMCIK_OK;
    return fail(c, v, "'%s' is not a length and takes no unit, found %s", k->text,
                describe(c, v));
}

static int get_number(ctx *c, const node *k, const node *v, enum bound b, double *out)
{
    double x = 0;
    int st = scalar_number(v, &x);
    if (st == NUM_BAD) {
        int rc = unit_on_number(c, k, v);
        return rc ? rc : fail(c, v, "'%s' must be a number, found %s", k->text, describe(c, v));
    }
    if (st == NUM_NONFINITE)
        return fail(c, v, "'%s' must be a finite number, found %s", k->text, describe(c, v));
    int rc = check_bound(c, k, v, b, x);
    if (!rc)
        *out = x;
    return rc;
}

/* The unit named at the n bytes of v's text from off, or an error there. */
static int find_unit(ctx *c, const node *v, size_t off, size_t n, amcik_unit *u)
{
    if (amcik_unit_find(v->text + off, n, u) && *u != AMCIK_UNIT_FILE)
        return AMCIK_OK;
    node at = *v;
    at.column += (long)off;
    char word[40];
    snprintf(word, sizeof word, "%.*s", n > 32 ? 32 : (int)n, v->text + off);
    /* "file" is the script's default, not a unit to write after a number. */
    const char *near = amcik_nearest_of(word, amcik_unit_names + 1, AMCIK_UNIT_COUNT - 1);
    if (near)
        return fail(c, &at, "unknown unit '%s' (did you mean '%s'?): a length takes m, cm, mm or "
                            "in", word, near);
    return fail(c, &at, "unknown unit '%s': a length takes m, cm, mm or in", word);
}

/* x in unit u at v, in file units. */
static int to_file_units(ctx *c, const node *k, const node *v, long col, double x, amcik_unit u,
                         double *out)
{
    node at = *v;
    at.column += col;
    if (u != AMCIK_UNIT_FILE && c->sk->length_unit_unknown)
        return fail(c, &at, "'%s' in %s needs the skeleton's length unit, which a BVH file "
                            "does not give (write lengths in the file's units)", k->text,
                    amcik_unit_name(u));
    double y = amcik_unit_to_file(x, u, c->sk->length_unit);
    if (!isfinite(y))
        return fail(c, v, "'%s' must be a finite length, found %s (past 1.8e308 in the "
                          "skeleton's units)", k->text, describe(c, v));
    *out = y;
    return AMCIK_OK;
}

/* A length: a number in the script's units, or with its own unit
 * ("10 cm"), converted to file units.  The bound applies to the value as
 * written (the conversion keeps its sign). */
static int get_length(ctx *c, const node *k, const node *v, enum bound b, double *out)
{
    double x = 0;
    size_t off = 0, len = 0;
    amcik_unit u = c->unit;
    int st = scalar_value(v, &x, &off, &len);
    if (st == NUM_BAD)
        return fail(c, v, "'%s' must be a number, found %s", k->text, describe(c, v));
    if (st == NUM_NONFINITE)
        return fail(c, v, "'%s' must be a finite number, found %s", k->text, describe(c, v));
    int rc = st == NUM_UNIT ? find_unit(c, v, off, len, &u) : AMCIK_OK;
    if (!rc)
        rc = check_bound(c, k, v, b, x);
    return rc ? rc : to_file_units(c, k, v, st == NUM_UNIT ? (long)off : 0, x, u, out);
}

/* auto, or a number within bound b: *is_auto and *out are set
 * accordingly.  length: the number is a length (get_length). */
static int get_auto_value(ctx *c, const node *k, const node *v, enum bound b, int length,
                          int *is_auto, double *out)
{
    double x = 0;
    if (v->kind == NODE_SCALAR && strcmp(v->text, "auto") == 0) {
        *is_auto = 1;
        return AMCIK_OK;
    }
    size_t off, len;
    int st = scalar_value(v, &x, &off, &len);
    if (st == NUM_UNIT && !length)
        return unit_on_number(c, k, v);
    if (st == NUM_BAD)
        return fail(c, v, "'%s' must be auto or a number, found %s", k->text, describe(c, v));
    if (st == NUM_NONFINITE)
        return fail(c, v, "'%s' must be auto or a finite number, found %s", k->text,
                    describe(c, v));
    int rc = length ? get_length(c, k, v, b, &x) : check_bound(c, k, v, b, x);
    if (!rc) {
        *is_auto = 0;
        *out = x;
    }
    return rc;
}

static int get_auto_number(ctx *c, const node *k, const node *v, enum bound b, int *is_auto,
                           double *out)
{
    return get_auto_value(c, k, v, b, 0, is_auto, out);
}

static int get_auto_length(ctx *c, const node *k, const node *v, enum bound b, int *is_auto,
                           double *out)
{
    return get_auto_value(c, k, v, b, 1, is_auto, out);
}

static int get_long(ctx *c, const node *k, const node *v, long min, long max, long *out)
{
    const char *t = v->kind == NODE_SCALAR ? v->text : "";
    const char *digits = t + (*t == '+' || *t == '-');
    if (!v->plain || !*digits || strspn(digits, "0123456789") != strlen(digits))
        return fail(c, v, "'%s' must be an integer, found %s", k->text, describe(c, v));
    errno = 0;
    long x = strtol(t, NULL, 10);
    if (x < min || (errno == ERANGE && x < 0))
        return fail(c, v, "'%s' must be at least %ld, found %s", k->text, min, describe(c, v));
    if (x > max || errno == ERANGE)
        return fail(c, v, "'%s' must be at most %ld, found %s", k->text, max, describe(c, v));
    *out = x;
    return AMCIK_OK;
}

static int get_int_in(ctx *c, const node *k, const node *v, int min, int max, int *out)
{
    long x;
    int rc = get_long(c, k, v, min, max, &x);
    if (!rc)
        *out = (int)x;
    return rc;
}

static int get_int(ctx *c, const node *k, const node *v, int min, int *out)
{
    return get_int_in(c, k, v, min, INT_MAX, out);
}

/* Sets *out to 1 or 0 and returns 1 when v is a boolean, else returns 0. */
static int scalar_bool(const node *v, int *out)
{
    static const char *const words[] = {"false", "False", "FALSE", "true", "True", "TRUE"};
    if (v->kind != NODE_SCALAR || !v->plain)
        return 0;
    for (int i = 0; i < 6; i++)
        if (strcmp(v->text, words[i]) == 0) {
            *out = i >= 3;
            return 1;
        }
    return 0;
}

static int get_bool(ctx *c, const node *k, const node *v, int *out)
{
    if (!scalar_bool(v, out))
        return fail(c, v, "'%s' must be true or false, found %s", k->text, describe(c, v));
    return AMCIK_OK;
}

static int get_enum(ctx *c, const node *k, const node *v, const char *const *names, int n,
                    int *out)
{
    for (int i = 0; v->kind == NODE_SCALAR && i < n; i++)
        if (strcmp(v->text, names[i]) == 0) {
            *out = i;
            return AMCIK_OK;
        }
    char list[128] = "";
    for (int i = 0; i < n; i++) {
        size_t used = strlen(list);
        snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", names[i]);
    }
    return fail(c, v, "'%s' must be one of %s, found %s", k->text, list, describe(c, v));
}

/* A VEC3 of lengths (point, position, offset, a key's position). */
static int get_vec3(ctx *c, const node *k, const node *v, double out[3])
{
    double x[3];
    if (v->kind != NODE_LIST || v->n != 3)
        return fail(c, v, "'%s' must be a list of 3 numbers, found %s", k->text, describe(c, v));
    for (int i = 0; i < 3; i++) {
        const node *e = &v->kids[i];
        size_t off, len;
        int st = scalar_value(e, &x[i], &off, &len);
        if (st == NUM_BAD)
            return fail(c, e, "'%s' must be a list of 3 numbers, found %s", k->text,
                        describe(c, e));
        if (st == NUM_NONFINITE)
            return fail(c, e, "'%s' must be a list of 3 finite numbers, found %s", k->text,
                        describe(c, e));
        int rc = get_length(c, k, e, ANY, &x[i]);
        if (rc)
            return rc;
    }
    memcpy(out, x, sizeof x);
    return AMCIK_OK;
}

/* A non-empty scalar that fits in size bytes; what names it ("a name"). */
static int get_string(ctx *c, const node *k, const node *v, const char *what, char *out,
                      size_t size)
{
    if (v->kind != NODE_SCALAR || is_null(v) || v->text[0] == '\0')
        return fail(c, v, "'%s' must be %s, found %s", k->text, what, describe(c, v));
    if (strlen(v->text) >= size)
        return fail(c, v, "'%s' is too long (at most %zu characters)", k->text, size - 1);
    memcpy(out, v->text, strlen(v->text) + 1);
    return AMCIK_OK;
}

static int find_bone(ctx *c, const node *v, int *out)
{
    const amcik_skeleton *sk = c->sk;
    int b = amcik_skeleton_find_bone(sk, v->text);
    if (b >= 0) {
        *out = b;
        return AMCIK_OK;
    }
    const char *near = amcik_nearest_name(v->text, sk->bones[0].name, (size_t)sk->n_bones,
                                          sizeof sk->bones[0]);
    if (near)
        return fail(c, v, "bone '%s' is not in the skeleton (did you mean '%s'?)", v->text, near);
    return fail(c, v, "bone '%s' is not in the skeleton", v->text);
}

static int get_bone(ctx *c, const node *k, const node *v, int *out)
{
    char name[AMCIK_NAME_MAX];
    int rc = get_string(c, k, v, "a bone name", name, sizeof name);
    return rc ? rc : find_bone(c, v, out);
}

/* A list of distinct bones into a new array. */
static int get_bone_list(ctx *c, const node *k, const node *v, int **out, int *n_out)
{
    if (v->kind != NODE_LIST)
        return fail(c, v, "'%s' must be a list of bones, found %s", k->text, describe(c, v));
    int *bones = malloc(((size_t)v->n + 1) * sizeof *bones);
    unsigned char *listed = calloc((size_t)c->sk->n_bones, 1);
    if (!bones || !listed) {
        free(bones);
        free(listed);
        return no_memory(c);
    }
    for (int i = 0; i < v->n; i++) {
        int rc = get_bone(c, k, &v->kids[i], &bones[i]);
        if (!rc && listed[bones[i]]++)
            rc = fail(c, &v->kids[i], "'%s' lists bone '%s' twice", k->text, v->kids[i].text);
        if (rc) {
            free(bones);
            free(listed);
            return rc;
        }
    }
    free(listed);
    *out = bones;
    *n_out = v->n;
    return AMCIK_OK;
}

/* A word where frame numbers were expected: a typo of all or contacts is
 * said as one; anything else is left to the frame parser's message. */
static int frames_word(ctx *c, const node *k, const node *v)
{
    static const char *const words[] = {"all", "contacts"};
    const char *t = v->text;
    if (!*t || strspn(t, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ") != strlen(t))
        return AMCIK_OK;
    const char *near = amcik_nearest_of(t, words, 2);
    if (!near || strcmp(near, t) == 0)
        return AMCIK_OK;
    return fail(c, v, "'%s' must be all, contacts, or frame numbers and ranges like '10-20', "
                      "found %s (did you mean '%s'?)", k->text, describe(c, v), near);
}

static int frames_item(ctx *c, const node *k, const node *v, amcik_frameset *fs)
{
    int rc = frames_word(c, k, v);
    return rc ? rc : amcik_frameset_parse(fs, v->text, c->path, v->line, v->column + v->quoted,
                                          c->err);
}

/* Replaces *fs by the selection v; *contacts is set when v is the word
 * contacts (the frames then come from amcik_script_resolve_contacts()). */
static int get_frames(ctx *c, const node *k, const node *v, amcik_frameset *fs, int *contacts)
{
    amcik_frameset_release(fs);
    *contacts = 0;
    if (v->kind == NODE_SCALAR && strcmp(v->text, "contacts") == 0) {
        *contacts = 1;
        return AMCIK_OK;
    }
    if (v->kind == NODE_SCALAR)
        return frames_item(c, k, v, fs);
    if (v->kind != NODE_LIST)
        return fail(c, v, "'%s' must be all, frame numbers or ranges like '10-20', found %s",
                    k->text, describe(c, v));
    if (v->n == 0)
        return fail(c, v, "'%s' is an empty list (write all, or frame numbers)", k->text);
    for (int i = 0; i < v->n; i++) {
        const node *e = &v->kids[i];
        int rc;
        if (e->kind == NODE_SCALAR && strcmp(e->text, "contacts") == 0)
            rc = fail(c, e, "'contacts' cannot be combined with frame numbers (write "
                            "'%s: contacts' alone)", k->text);
        else if (e->kind == NODE_SCALAR)
            rc = frames_item(c, k, e, fs);
        else
            rc = fail(c, e, "'%s' items must be frame numbers or ranges like '10-20', found %s",
                      k->text, describe(c, e));
        if (rc)
            return rc;
    }
    return AMCIK_OK;
}

/* ---- Mappings: a table of known keys per section ---------------------- */

typedef int (*key_fn)(ctx *c, const node *k, const node *v, void *obj);

typedef struct key_def {
    char name[24];           /* inline, so that amcik_nearest_name can scan the table */
    key_fn fn;
} key_def;

#define N_KEYS(t) (sizeof(t) / sizeof((t)[0]))

/* The value of key name in map m (and the key in *key), or NULL. */
static const node *map_get(const node *m, const char *name, const node **key)
{
    for (int i = 0; m->kind == NODE_MAP && i + 1 < m->n; i += 2)
        if (strcmp(m->kids[i].text, name) == 0) {
            if (key)
                *key = &m->kids[i];
            return &m->kids[i + 1];
        }
    return NULL;
}

/* Calls each key's handler in document order; where names the mapping in
 * the unknown-key message ("in 'solver'"), NULL for the top level. */
static int walk_map(ctx *c, const node *m, const char *where, const key_def *defs, size_t n,
                    void *obj)
{
    for (int i = 0; i + 1 < m->n; i += 2) {
        const node *k = &m->kids[i];
        size_t d = 0;
        while (d < n && strcmp(defs[d].name, k->text) != 0)
            d++;
        if (d < n) {
            int rc = defs[d].fn(c, k, &m->kids[i + 1], obj);
            if (rc)
                return rc;
            continue;
        }
        const char *near = amcik_nearest_name(k->text, defs[0].name, n, sizeof defs[0]);
        char in[96] = "";
        if (where)
            snprintf(in, sizeof in, " in %s", where);
        if (near)
            return fail(c, k, "unknown key '%s'%s (did you mean '%s'?)", k->text, in, near);
        return fail(c, k, "unknown key '%s'%s", k->text, in);
    }
    return AMCIK_OK;
}

/* A section that is a mapping, or empty (every default). */
static int walk_section(ctx *c, const node *k, const node *v, const key_def *defs, size_t n,
                        void *obj)
{
    char where[64];
    if (is_null(v))
        return AMCIK_OK;
    if (v->kind != NODE_MAP)
        return fail(c, v, "'%s' must be a mapping, found %s", k->text, describe(c, v));
    snprintf(where, sizeof where, "'%s'", k->text);
    return walk_map(c, v, where, defs, n, obj);
}

/* For keys read before the walk, which lists them only to know them. */
static int key_done(ctx *c, const node *k, const node *v, void *obj)
{
    (void)c, (void)k, (void)v, (void)obj;
    return AMCIK_OK;
}

/* ---- solver: and root: ------------------------------------------------ */

static int solver_method(ctx *c, const node *k, const node *v, void *obj)
{
    static const char *const names[] = {"pinv", "dls", "sdls"};   /* amcik_method order */
    int m;
    int rc = get_enum(c, k, v, names, 3, &m);
    if (!rc)
        ((amcik_solver_opts *)obj)->method = (amcik_method)m;
    return rc;
}

static int solver_tolerance(ctx *c, const node *k, const node *v, void *obj)
{
    return get_length(c, k, v, POSITIVE, &((amcik_solver_opts *)obj)->tolerance);
}

static int solver_max_iterations(ctx *c, const node *k, const node *v, void *obj)
{
    return get_int_in(c, k, v, 1, AMCIK_MAX_ITERATIONS_MAX,
                      &((amcik_solver_opts *)obj)->max_iterations);
}

static int solver_damping(ctx *c, const node *k, const node *v, void *obj)
{
    return get_number(c, k, v, NONNEG, &((amcik_solver_opts *)obj)->damping);
}

static int solver_joint_limits(ctx *c, const node *k, const node *v, void *obj)
{
    return get_bool(c, k, v, &((amcik_solver_opts *)obj)->joint_limits);
}

static int solver_stay_close(ctx *c, const node *k, const node *v, void *obj)
{
    return get_number(c, k, v, NONNEG, &((amcik_solver_opts *)obj)->stay_close);
}

static int solver_orientation_tolerance(ctx *c, const node *k, const node *v, void *obj)
{
    return get_number(c, k, v, POSITIVE, &((amcik_solver_opts *)obj)->orientation_tolerance);
}

/* A number in [0, 1), what names it ("'velocity_prior'"). */
static int get_unit_share(ctx *c, const node *k, const node *v, const char *what, double *out)
{
    double x;
    int rc = get_number(c, k, v, NONNEG, &x);
    if (!rc && !(x < 1))
        rc = fail(c, v, "%s must be below 1, found %s", what, describe(c, v));
    if (!rc)
        *out = x;
    return rc;
}

static int solver_velocity_prior(ctx *c, const node *k, const node *v, void *obj)
{
    return get_unit_share(c, k, v, "'velocity_prior'", &((amcik_solver_opts *)obj)->velocity_prior);
}

/* anatomy | none | NUM | {BONE: NUM, ...}. */
static int solver_stiffness(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_solver_opts *so = obj;
    if (v->kind == NODE_SCALAR && v->plain && strcmp(v->text, "anatomy") == 0)
        return AMCIK_OK;
    if (v->kind == NODE_SCALAR && v->plain && strcmp(v->text, "none") == 0) {
        so->stiffness_anatomy = 0;
        so->stiffness_all = 0;
        return AMCIK_OK;
    }
    if (v->kind == NODE_SCALAR) {
        double x;
        if (scalar_number(v, &x) != NUM_OK)
            return fail(c, v, "'%s' must be anatomy, none, a number or a mapping of bones to "
                              "numbers, found %s", k->text, describe(c, v));
        int rc = get_unit_share(c, k, v, "'stiffness'", &x);
        if (!rc) {
            so->stiffness_anatomy = 0;
            so->stiffness_all = x;
        }
        return rc;
    }
    if (v->kind != NODE_MAP)
        return fail(c, v, "'%s' must be anatomy, none, a number or a mapping of bones to numbers, "
                          "found %s", k->text, describe(c, v));
    int n = v->n / 2;
    if (n == 0)
        return AMCIK_OK;
    so->stiffness_bone = malloc((size_t)n * sizeof *so->stiffness_bone);
    so->stiffness_value = malloc((size_t)n * sizeof *so->stiffness_value);
    if (!so->stiffness_bone || !so->stiffness_value)
        return no_memory(c);
    for (int i = 0; i < n; i++) {
        const node *bk = &v->kids[2 * i], *bv = &v->kids[2 * i + 1];
        char what[AMCIK_NAME_MAX + 32];
        int rc = find_bone(c, bk, &so->stiffness_bone[i]);
        snprintf(what, sizeof what, "the stiffness of '%s'", bk->text);
        if (!rc)
            rc = get_unit_share(c, bk, bv, what, &so->stiffness_value[i]);
        if (rc)
            return rc;
        so->n_stiffness = i + 1;
    }
    return AMCIK_OK;
}

static int solver_max_jump(ctx *c, const node *k, const node *v, void *obj)
{
    return get_number(c, k, v, NONNEG, &((amcik_solver_opts *)obj)->max_jump);
}

static int solver_coherence(ctx *c, const node *k, const node *v, void *obj)
{
    return get_int_in(c, k, v, 0, AMCIK_COHERENCE_MAX, &((amcik_solver_opts *)obj)->coherence);
}

static int solver_coherence_passes(ctx *c, const node *k, const node *v, void *obj)
{
    return get_int_in(c, k, v, 1, AMCIK_COHERENCE_PASSES_MAX,
                      &((amcik_solver_opts *)obj)->coherence_passes);
}

static const key_def solver_keys[] = {
    {"method", solver_method},       {"tolerance", solver_tolerance},
    {"max_iterations", solver_max_iterations}, {"damping", solver_damping},
    {"joint_limits", solver_joint_limits}, {"stay_close", solver_stay_close},
    {"coherence", solver_coherence}, {"coherence_passes", solver_coherence_passes},
    {"orientation_tolerance", solver_orientation_tolerance},
    {"velocity_prior", solver_velocity_prior}, {"stiffness", solver_stiffness},
    {"max_jump", solver_max_jump},
};

static int root_translate(ctx *c, const node *k, const node *v, void *obj)
{
    int *axes = ((amcik_script *)obj)->root_translate;
    int all, seen[3] = {0, 0, 0};
    if (scalar_bool(v, &all)) {
        axes[0] = axes[1] = axes[2] = all;
        return AMCIK_OK;
    }
    if (v->kind != NODE_LIST)
        return fail(c, v, "'%s' must be true, false or a list of axes like [x, z], found %s",
                    k->text, describe(c, v));
    for (int i = 0; i < v->n; i++) {
        const node *e = &v->kids[i];
        int a = e->kind == NODE_SCALAR && e->text[0] && !e->text[1] ? e->text[0] - 'x' : -1;
        if (a < 0 || a > 2)
            return fail(c, e, "'%s' axes are x, y and z, found %s", k->text, describe(c, e));
        if (seen[a]++)
            return fail(c, e, "'%s' lists axis '%s' twice", k->text, e->text);
    }
    for (int a = 0; a < 3; a++)
        axes[a] = seen[a];
    return AMCIK_OK;
}

static int root_rotate(ctx *c, const node *k, const node *v, void *obj)
{
    return get_bool(c, k, v, &((amcik_script *)obj)->root_rotate);
}

static const key_def root_keys[] = {{"translate", root_translate}, {"rotate", root_rotate}};

/* ---- contacts: ------------------------------------------------------- */

/* The thresholds of a contacts: mapping, wherever it stands. */
static int contacts_floor(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_contact_thresholds *t = obj;
    return get_auto_length(c, k, v, ANY, &t->floor_auto, &t->floor);
}

static int contacts_height(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_contact_thresholds *t = obj;
    return get_auto_length(c, k, v, POSITIVE, &t->height_auto, &t->height);
}

static int contacts_speed(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_contact_thresholds *t = obj;
    return get_auto_length(c, k, v, POSITIVE, &t->speed_auto, &t->speed);
}

static int contacts_min_frames(ctx *c, const node *k, const node *v, void *obj)
{
    return get_int(c, k, v, 1, &((amcik_contact_thresholds *)obj)->min_frames);
}

static const key_def contacts_keys[] = {
    {"floor", contacts_floor}, {"height", contacts_height}, {"speed", contacts_speed},
    {"min_frames", contacts_min_frames},
};

/* ---- constraints: ----------------------------------------------------- */

/* What a constraint's keys leave for the checks after its walk. */
typedef struct cstate {
    amcik_constraint *con;
    const node *chain_key, *chain;   /* resolved once the effector is known */
    const node *target;              /* the key that chose the target kind */
    const node *interp;              /* the interpolation key */
    const node *contacts;            /* the contacts key */
    int has_effector, has_frames;
} cstate;

static int set_target(ctx *c, cstate *st, const node *k, amcik_target_kind kind)
{
    if (st->target)
        return fail(c, k, "constraint '%s' has two targets, '%s' and '%s' (it may have only one)",
                    st->con->name, st->target->text, k->text);
    st->target = k;
    st->con->kind = kind;
    return AMCIK_OK;
}

static int con_effector(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    st->has_effector = 1;
    return get_bone(c, k, v, &st->con->effector);
}

static int con_chain(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    (void)c;
    st->chain_key = k;
    st->chain = v;
    return AMCIK_OK;
}

static int con_point(ctx *c, const node *k, const node *v, void *obj)
{
    return get_vec3(c, k, v, ((cstate *)obj)->con->effector_offset);
}

static int con_frames(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    st->has_frames = 1;
    return get_frames(c, k, v, &st->con->frames, &st->con->frames_contacts);
}

static int con_pin(ctx *c, const node *k, const node *v, void *obj)
{
    static const char *const names[] = {"first", "mean"};
    cstate *st = obj;
    int rc = set_target(c, st, k, AMCIK_TARGET_PIN);
    return rc ? rc : get_enum(c, k, v, names, 2, &st->con->pin_mean);
}

static int con_position(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    int rc = set_target(c, st, k, AMCIK_TARGET_POSITION);
    return rc ? rc : get_vec3(c, k, v, st->con->position);
}

static int con_offset(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    int rc = set_target(c, st, k, AMCIK_TARGET_OFFSET);
    return rc ? rc : get_vec3(c, k, v, st->con->offset);
}

static int con_above(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    int rc = set_target(c, st, k, AMCIK_TARGET_ABOVE);
    return rc ? rc : get_length(c, k, v, ANY, &st->con->above);
}

/* One {frame, position} key. */
typedef struct kstate {
    amcik_key *key;
    const node *frame;
    int has_position;
} kstate;

static int key_frame(ctx *c, const node *k, const node *v, void *obj)
{
    kstate *ks = obj;
    ks->frame = v;
    ks->key->line = v->line;
    ks->key->column = v->column;
    return get_long(c, k, v, 0, AMCIK_FRAME_MAX, &ks->key->frame);
}

static int key_position(ctx *c, const node *k, const node *v, void *obj)
{
    kstate *ks = obj;
    ks->has_position = 1;
    return get_vec3(c, k, v, ks->key->position);
}

static const key_def key_keys[] = {{"frame", key_frame}, {"position", key_position}};

static int con_keys(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    amcik_constraint *con = st->con;
    int rc = set_target(c, st, k, AMCIK_TARGET_KEYS);
    if (rc)
        return rc;
    if (v->kind != NODE_LIST)
        return fail(c, v, "'%s' must be a list like [{frame: 1, position: [0, 0, 0]}], found %s",
                    k->text, describe(c, v));
    if (v->n == 0)
        return fail(c, v, "'%s' must have at least one key", k->text);
    con->keys = calloc((size_t)v->n, sizeof *con->keys);
    if (!con->keys)
        return no_memory(c);
    for (int i = 0; i < v->n; i++) {
        const node *e = &v->kids[i];
        kstate ks = {&con->keys[i], NULL, 0};
        if (e->kind != NODE_MAP)
            return fail(c, e, "each key must be a mapping like {frame: 1, position: [0, 0, 0]}, "
                              "found %s", describe(c, e));
        if ((rc = walk_map(c, e, "a 'keys' item", key_keys, N_KEYS(key_keys), &ks)))
            return rc;
        if (!ks.frame || !ks.has_position)
            return fail(c, e, "a key needs a '%s'", ks.frame ? "position" : "frame");
        if (i > 0 && con->keys[i].frame <= con->keys[i - 1].frame)
            return fail(c, ks.frame, "key frames must increase: frame %ld comes after frame %ld",
                        con->keys[i].frame, con->keys[i - 1].frame);
        con->n_keys = i + 1;
    }
    return AMCIK_OK;
}

static int con_interpolation(ctx *c, const node *k, const node *v, void *obj)
{
    static const char *const names[] = {"linear", "smooth"};
    cstate *st = obj;
    st->interp = k;
    return get_enum(c, k, v, names, 2, &st->con->smooth);
}

static int con_orientation(ctx *c, const node *k, const node *v, void *obj)
{
    static const char *const names[] = {"source"};
    int which;
    int rc = get_enum(c, k, v, names, 1, &which);
    if (!rc)
        ((cstate *)obj)->con->orientation_source = 1;
    return rc;
}

static int con_blend(ctx *c, const node *k, const node *v, void *obj)
{
    return get_int(c, k, v, 0, &((cstate *)obj)->con->blend);
}

static int con_weight(ctx *c, const node *k, const node *v, void *obj)
{
    return get_number(c, k, v, POSITIVE, &((cstate *)obj)->con->weight);
}

static int con_contacts(ctx *c, const node *k, const node *v, void *obj)
{
    cstate *st = obj;
    st->contacts = k;
    return walk_section(c, k, v, contacts_keys, N_KEYS(contacts_keys), &st->con->contacts);
}

static const key_def constraint_keys[] = {
    {"name", key_done},        {"effector", con_effector}, {"chain", con_chain},
    {"point", con_point},      {"frames", con_frames},     {"pin", con_pin},
    {"position", con_position}, {"offset", con_offset},    {"keys", con_keys},
    {"above", con_above},      {"interpolation", con_interpolation},
    {"orientation", con_orientation}, {"blend", con_blend}, {"weight", con_weight},
    {"contacts", con_contacts},
};

/* The chain shortcuts (amcik-script(5), CHAIN RULES): the part each
 * starts at, nearest the root on the effector's path, and the part it
 * falls back on when the skeleton has none. */
static const struct {
    char name[8];            /* inline, for amcik_nearest_name */
    amcik_part part, fallback;
    const char *says;        /* what the part is, for messages */
} shortcuts[] = {
    {"", AMCIK_PART_NONE, AMCIK_PART_NONE, ""},
    {"leg", AMCIK_PART_THIGH, AMCIK_PART_NONE, "thigh (lfemur, LeftUpLeg)"},
    {"arm", AMCIK_PART_CLAVICLE, AMCIK_PART_UPPERARM,
     "clavicle or upper arm (lclavicle, LeftShoulder, lhumerus, LeftArm)"},
    {"spine", AMCIK_PART_SPINE, AMCIK_PART_CHEST,
     "spine or chest bone (lowerback, Spine, thorax, Chest)"},
};

static amcik_chain_shortcut shortcut_named(const char *t)
{
    for (int i = AMCIK_CHAIN_LEG; i <= AMCIK_CHAIN_SPINE; i++)
        if (strcmp(shortcuts[i].name, t) == 0)
            return (amcik_chain_shortcut)i;
    return AMCIK_CHAIN_BONES;
}

/* The bone a shortcut starts at: of its part (else its fallback part),
 * the one nearest the root on the path from the effector, the root
 * itself left out (the root: section governs it). */
static int shortcut_top(ctx *c, const cstate *st, amcik_chain_shortcut sc, const node *v,
                        int *top)
{
    const amcik_skeleton *sk = c->sk;
    int eff = st->con->effector;
    for (int pass = 0; pass < 2; pass++) {
        amcik_part want = pass ? shortcuts[sc].fallback : shortcuts[sc].part;
        *top = -1;
        for (int p = eff; want != AMCIK_PART_NONE && p > 0; p = sk->bones[p].parent) {
            amcik_bone_part bp = amcik_anatomy_classify(sk->bones[p].name);
            if (bp.part == want && !bp.end)
                *top = p;
        }
        if (*top > 0)
            return AMCIK_OK;
    }
    return fail(c, v, "chain '%s' of effector '%s' finds no %s on the way from it to the root",
                shortcuts[sc].name, sk->bones[eff].name, shortcuts[sc].says);
}

/* A chain that is one bone, or a shortcut, into *b. */
static int chain_bone(ctx *c, cstate *st, const node *k, const node *v, int *b)
{
    const amcik_skeleton *sk = c->sk;
    char name[AMCIK_NAME_MAX];
    int rc = get_string(c, k, v, "a bone name", name, sizeof name);
    if (rc)
        return rc;
    /* A bone of that name wins: a script that names it keeps its meaning. */
    if ((*b = amcik_skeleton_find_bone(sk, name)) >= 0)
        return AMCIK_OK;
    amcik_chain_shortcut sc = shortcut_named(name);
    if (sc != AMCIK_CHAIN_BONES) {
        st->con->shortcut = sc;
        return shortcut_top(c, st, sc, v, b);
    }
    if (amcik_nearest_name(name, sk->bones[0].name, (size_t)sk->n_bones, sizeof sk->bones[0]))
        return find_bone(c, v, b);
    const char *near = amcik_nearest_name(name, shortcuts[1].name, 3, sizeof shortcuts[0]);
    if (near)
        return fail(c, v, "chain '%s' is neither a bone of the skeleton nor one of leg, arm, "
                          "spine (did you mean '%s'?)", name, near);
    return find_bone(c, v, b);
}

/* Marks in on[] the bones a chain value selects. */
static int select_chain(ctx *c, cstate *st, unsigned char *on, unsigned char *path)
{
    const amcik_skeleton *sk = c->sk;
    const node *k = st->chain_key, *v = st->chain;
    int eff = st->con->effector, single = v->kind == NODE_SCALAR;
    int n = single ? 1 : v->n;
    if (v->kind == NODE_MAP || (!single && n == 0))
        return fail(c, v, "'%s' must be a bone or a list of bones, found %s", k->text,
                    describe(c, v));
    /* The effector's path, marked once: a list is checked in its length,
     * not in its length times the skeleton's depth. */
    for (int p = eff; p >= 0; p = sk->bones[p].parent)
        path[p] = 1;
    for (int i = 0; i < n; i++) {
        const node *e = single ? v : &v->kids[i];
        int b, rc = single ? chain_bone(c, st, k, e, &b) : get_bone(c, k, e, &b);
        if (rc)
            return rc;
        if (!path[b])
            return fail(c, e, "chain bone '%s' does not lead to effector '%s'", e->text,
                        sk->bones[eff].name);
        if (single) {
            /* The root itself stays out: the root: section governs it. */
            for (int p = eff; p != b && p > 0; p = sk->bones[p].parent)
                on[p] = 1;
            on[b] = b > 0;
        } else if (b == 0) {
            return fail(c, e, "chain bone '%s' cannot be listed: the 'root' section decides "
                              "which root channels move", e->text);
        } else if (on[b]++) {
            return fail(c, e, "'%s' lists bone '%s' twice", k->text, e->text);
        }
    }
    return AMCIK_OK;
}

/* The chain, root side first, from the bones on the effector's path. */
static int resolve_chain(ctx *c, cstate *st)
{
    const amcik_skeleton *sk = c->sk;
    amcik_constraint *con = st->con;
    int n = 0, dof = 0;
    unsigned char *on = calloc((size_t)sk->n_bones, 1), *path = calloc((size_t)sk->n_bones, 1);
    if (!on || !path) {
        free(on);
        free(path);
        return no_memory(c);
    }
    int rc = select_chain(c, st, on, path);
    free(path);
    for (int b = con->effector; !rc && b >= 0; b = sk->bones[b].parent)
        if (on[b]) {
            n++;
            dof += sk->bones[b].n_dof;
        }
    if (!rc && n > 0 && !(con->chain = malloc((size_t)n * sizeof *con->chain)))
        rc = no_memory(c);
    if (!rc) {
        con->n_chain = n;
        for (int b = con->effector; b >= 0; b = sk->bones[b].parent)
            if (on[b])
                con->chain[--n] = b;
    }
    const amcik_script *s = c->s;
    int root_moves = s->root_translate[0] || s->root_translate[1] || s->root_translate[2] ||
                     s->root_rotate;
    if (!rc && dof == 0 && !root_moves && con->shortcut != AMCIK_CHAIN_BONES)
        rc = fail(c, st->chain, "constraint '%s' can move nothing: chain '%s' of effector '%s' "
                                "resolved to %s..%s, which has no channels, and the 'root' "
                                "section frees none", con->name, shortcuts[con->shortcut].name,
                  sk->bones[con->effector].name, sk->bones[con->chain[0]].name,
                  sk->bones[con->effector].name);
    else if (!rc && dof == 0 && !root_moves)
        rc = fail(c, st->chain, "constraint '%s' can move nothing: its chain has no channels "
                                "and the 'root' section frees none", con->name);
    free(on);
    return rc;
}

static void constraint_init(amcik_constraint *con)
{
    memset(con, 0, sizeof *con);
    con->effector = -1;
    con->weight = 1.0;
    con->contacts.floor_auto = con->contacts.height_auto = con->contacts.speed_auto = 1;
    con->contacts.min_frames = 4;
    amcik_frameset_init(&con->frames);
}

static int parse_constraint(ctx *c, const node *m, int idx)
{
    amcik_constraint *con = &c->s->constraints[idx];
    cstate st = {con, NULL, NULL, NULL, NULL, NULL, 0, 0};
    const node *name_key, *name;
    char where[AMCIK_NAME_MAX + 16];
    if (m->kind != NODE_MAP)
        return fail(c, m, "each constraint must be a mapping of keys, found %s", describe(c, m));
    con->line = m->line;
    con->column = m->column;
    /* The name first, so that every later message can use it. */
    if (!(name = map_get(m, "name", &name_key)))
        return fail(c, m, "constraint %d has no 'name'", idx + 1);
    int rc = get_string(c, name_key, name, "a non-empty string", con->name, sizeof con->name);
    for (int j = 0; !rc && j < idx; j++)
        if (strcmp(c->s->constraints[j].name, con->name) == 0)
            rc = fail(c, name, "duplicate constraint name '%s' (first at line %ld)", con->name,
                      c->s->constraints[j].line);
    if (rc)
        return rc;
    snprintf(where, sizeof where, "constraint '%s'", con->name);
    con->contacts = c->s->contacts;
    if ((rc = walk_map(c, m, where, constraint_keys, N_KEYS(constraint_keys), &st)))
        return rc;
    if (!st.has_effector)
        return fail(c, m, "constraint '%s' needs an 'effector'", con->name);
    if (!st.chain)
        return fail(c, m, "constraint '%s' needs a 'chain'", con->name);
    if (!st.target)
        return fail(c, m, "constraint '%s' needs a target: one of pin, position, offset, keys, "
                          "above", con->name);
    if (st.interp && con->kind != AMCIK_TARGET_KEYS)
        return fail(c, st.interp, "'interpolation' applies only to a 'keys' target");
    if (!st.has_frames) {
        if ((rc = amcik_frameset_copy(&con->frames, &c->s->frames, c->err)))
            return rc;
        con->frames_contacts = c->s->frames_contacts;
    }
    if (st.contacts && !con->frames_contacts)
        return fail(c, st.contacts, "'contacts' applies only to a constraint with 'frames: "
                                    "contacts'");
    return resolve_chain(c, &st);
}

static int parse_constraints(ctx *c, const node *k, const node *v)
{
    amcik_script *s = c->s;
    if (v->kind != NODE_LIST)
        return fail(c, v, "'%s' must be a list, found %s", k->text, describe(c, v));
    if (v->n == 0)
        return AMCIK_OK;
    s->constraints = malloc((size_t)v->n * sizeof *s->constraints);
    if (!s->constraints)
        return no_memory(c);
    s->n_constraints = v->n;
    for (int i = 0; i < v->n; i++)
        constraint_init(&s->constraints[i]);
    for (int i = 0; i < v->n; i++) {
        int rc = parse_constraint(c, &v->kids[i], i);
        if (rc)
            return rc;
    }
    return AMCIK_OK;
}

/* ---- retarget: -------------------------------------------------------- */

typedef struct rstate {
    amcik_retarget *r;
    int has_follow, has_feet;
} rstate;

/* Relative to the script's folder; a script from stdin resolves against
 * the current directory. */
static int ret_to(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_retarget *r = ((rstate *)obj)->r;
    int rc = get_string(c, k, v, "a path", r->to, sizeof r->to);
    const char *slash = strrchr(c->s->path, '/');
    if (rc || v->text[0] == '/' || !slash)
        return rc;
    int dir = (int)(slash - c->s->path) + 1;
    if (snprintf(r->to, sizeof r->to, "%.*s%s", dir, c->s->path, v->text) >= (int)sizeof r->to)
        return fail(c, v, "'%s' is too long (at most %zu characters)", k->text,
                    sizeof r->to - 1);
    return AMCIK_OK;
}

/* A built-in matching by name: auto (body parts, anatomy.h) or names. */
static int map_name(ctx *c, const node *k, const node *v, amcik_retarget *r)
{
    if (r->map_mode_at.line)
        return fail(c, v, "'%s' names two matchings (the first on line %ld)", k->text,
                    r->map_mode_at.line);
    if (strcmp(v->text, "auto") == 0)
        r->map_mode = AMCIK_MAP_AUTO;
    else if (strcmp(v->text, "names") == 0)
        r->map_mode = AMCIK_MAP_NAMES;
    else
        return fail(c, v, "'%s' must be auto, names or a mapping of source bone to target bone, "
                    "found %s", k->text, describe(c, v));
    r->map_mode_at = (amcik_pos){v->line, v->column};
    return AMCIK_OK;
}

/* The entries of one mapping, after the r->n_map already read. */
static int map_entries(ctx *c, const node *k, const node *v, amcik_retarget *r)
{
    for (int i = 0; i < v->n / 2; i++) {
        const node *from = &v->kids[2 * i], *to = &v->kids[2 * i + 1];
        int b, rc, at = r->n_map;
        if ((rc = get_bone(c, k, from, &b)) ||
            (rc = get_string(c, from, to, "a bone name", r->map_to[at], sizeof r->map_to[at])))
            return rc;
        memcpy(r->map_from[at], from->text, strlen(from->text) + 1);
        r->map_at[at] = (amcik_pos){to->line, to->column};
        for (int j = 0; j < at; j++) {
            if (strcmp(r->map_from[j], r->map_from[at]) == 0)
                return fail(c, from, "'%s' maps bone '%s' twice (first on line %ld)", k->text,
                            r->map_from[at], r->map_at[j].line);
            if (strcmp(r->map_to[j], r->map_to[at]) == 0)
                return fail(c, to, "'%s' sends both '%s' and '%s' to '%s'", k->text,
                            r->map_from[j], r->map_from[at], r->map_to[at]);
        }
        r->n_map = at + 1;
    }
    return AMCIK_OK;
}

/* map: NAME | {BONE: NAME, ...} | [NAME | {BONE: NAME, ...}, ...]. */
static int ret_map(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_retarget *r = ((rstate *)obj)->r;
    if (is_null(v))
        return AMCIK_OK;
    if (v->kind == NODE_SCALAR)
        return map_name(c, k, v, r);
    const node *items = v->kind == NODE_LIST ? v->kids : v;
    int n_items = v->kind == NODE_LIST ? v->n : 1, n = 0;
    for (int i = 0; i < n_items; i++) {
        const node *e = &items[i];
        if (e->kind == NODE_MAP)
            n += e->n / 2;
        else if (e->kind != NODE_SCALAR || is_null(e))
            return fail(c, e, "'%s' must be auto, names or a mapping of source bone to target "
                        "bone, found %s", k->text, describe(c, e));
    }
    if (n > 0) {
        r->map_from = malloc((size_t)n * sizeof *r->map_from);
        r->map_to = malloc((size_t)n * sizeof *r->map_to);
        r->map_at = malloc((size_t)n * sizeof *r->map_at);
        if (!r->map_from || !r->map_to || !r->map_at)
            return no_memory(c);
    }
    for (int i = 0; i < n_items; i++) {
        int rc = items[i].kind == NODE_MAP ? map_entries(c, k, &items[i], r)
                                           : map_name(c, k, &items[i], r);
        if (rc)
            return rc;
    }
    return AMCIK_OK;
}

static int ret_root_scale(ctx *c, const node *k, const node *v, void *obj)
{
    amcik_retarget *r = ((rstate *)obj)->r;
    r->root_scale_at = (amcik_pos){v->line, v->column};
    return get_auto_number(c, k, v, POSITIVE, &r->root_scale_auto, &r->root_scale);
}

static int ret_follow(ctx *c, const node *k, const node *v, void *obj)
{
    rstate *st = obj;
    st->has_follow = 1;
    st->r->follow_at = (amcik_pos){v->line, v->column};
    return get_bone_list(c, k, v, &st->r->follow, &st->r->n_follow);
}

static int contacts_feet(ctx *c, const node *k, const node *v, void *obj)
{
    rstate *st = obj;
    st->has_feet = 1;
    st->r->feet_at = (amcik_pos){v->line, v->column};
    return get_bone_list(c, k, v, &st->r->feet, &st->r->n_feet);
}

/* retarget: contacts: the thresholds, and the feet. */
typedef struct retarget_contacts {
    rstate *st;
    amcik_contact_thresholds t;
} retarget_contacts;

static int ret_contacts_key(ctx *c, const node *k, const node *v, void *obj)
{
    retarget_contacts *rc = obj;
    for (size_t i = 0; i < N_KEYS(contacts_keys); i++)
        if (strcmp(contacts_keys[i].name, k->text) == 0)
            return contacts_keys[i].fn(c, k, v, &rc->t);
    return contacts_feet(c, k, v, rc->st);
}

static const key_def ret_contacts_keys[] = {
    {"feet", ret_contacts_key},   {"floor", ret_contacts_key}, {"height", ret_contacts_key},
    {"speed", ret_contacts_key}, {"min_frames", ret_contacts_key},
};

static int ret_contacts(ctx *c, const node *k, const node *v, void *obj)
{
    rstate *st = obj;
    amcik_retarget *r = st->r;
    retarget_contacts rc = {st, {r->floor_auto, r->height_auto, r->speed_auto, r->floor,
                                 r->height, r->speed, r->min_frames}};
    int e = walk_section(c, k, v, ret_contacts_keys, N_KEYS(ret_contacts_keys), &rc);
    r->floor_auto = rc.t.floor_auto;
    r->height_auto = rc.t.height_auto;
    r->speed_auto = rc.t.speed_auto;
    r->floor = rc.t.floor;
    r->height = rc.t.height;
    r->speed = rc.t.speed;
    r->min_frames = rc.t.min_frames;
    return e;
}

static const key_def retarget_keys[] = {
    {"to", ret_to},         {"map", ret_map},           {"root_scale", ret_root_scale},
    {"follow", ret_follow}, {"contacts", ret_contacts},
};

static int parse_retarget(ctx *c, const node *k, const node *v)
{
    amcik_retarget *r = &c->s->retarget;
    rstate st = {r, 0, 0};
    const amcik_contact_thresholds *t = &c->s->contacts;
    r->present = 1;
    r->floor_auto = t->floor_auto;
    r->height_auto = t->height_auto;
    r->speed_auto = t->speed_auto;
    r->floor = t->floor;
    r->height = t->height;
    r->speed = t->speed;
    r->min_frames = t->min_frames;
    r->at = (amcik_pos){k->line, k->column};
    memcpy(r->path, c->s->path, sizeof r->path);
    int rc = walk_section(c, k, v, retarget_keys, N_KEYS(retarget_keys), &st);
    /* The defaults, from the bones' names whatever their convention. */
    if (!rc && !st.has_follow) {
        if (!(r->follow = malloc(4 * sizeof *r->follow)))
            return no_memory(c);
        r->n_follow = amcik_anatomy_follow(c->sk, r->follow, 4);
    }
    if (!rc && !st.has_feet) {
        if (!(r->feet = malloc(2 * sizeof *r->feet)))
            return no_memory(c);
        r->n_feet = amcik_anatomy_feet(c->sk, r->feet, 2);
    }
    return rc;
}

/* ---- The script ------------------------------------------------------- */

static const key_def top_keys[] = {
    {"version", key_done}, {"units", key_done},       {"solver", key_done},
    {"frames", key_done},  {"contacts", key_done},    {"root", key_done},
    {"constraints", key_done}, {"retarget", key_done},
};

/* units: the unit of every length written without one. */
static int get_units(ctx *c, const node *k, const node *v)
{
    amcik_unit u;
    if (v->kind == NODE_SCALAR && amcik_unit_find(v->text, strlen(v->text), &u)) {
        if (u != AMCIK_UNIT_FILE && c->sk->length_unit_unknown)
            return fail(c, v, "'%s: %s' needs the skeleton's length unit, which a BVH file does "
                              "not give (write lengths in the file's units)", k->text, v->text);
        c->unit = u;
        c->s->units = u;
        return AMCIK_OK;
    }
    const char *near = v->kind == NODE_SCALAR
                           ? amcik_nearest_of(v->text, amcik_unit_names, AMCIK_UNIT_COUNT)
                           : NULL;
    if (near)
        return fail(c, v, "'%s' must be one of file, m, cm, mm, in, found %s (did you mean "
                          "'%s'?)", k->text, describe(c, v), near);
    return fail(c, v, "'%s' must be one of file, m, cm, mm, in, found %s", k->text,
                describe(c, v));
}

static int parse_script(ctx *c, const node *root)
{
    amcik_script *s = c->s;
    const node *k, *v;
    long version;
    int rc;
    if (is_null(root))
        return fail(c, root, "the script is empty");
    if (root->kind != NODE_MAP)
        return fail(c, root, "the script must be a mapping of keys like 'version: 1', found %s",
                    describe(c, root));
    /* The version first: a newer script's other keys would mislead. */
    if (!(v = map_get(root, "version", &k)))
        return fail(c, root, "the script has no 'version' (add 'version: 1')");
    if ((rc = get_long(c, k, v, LONG_MIN, LONG_MAX, &version)))
        return rc;
    if (version != 1)
        return fail(c, v, "unsupported version %ld (this program reads version 1)", version);
    s->version = (int)version;
    if ((rc = walk_map(c, root, NULL, top_keys, N_KEYS(top_keys), NULL)))
        return rc;
    /* The units before any length; the contacts before the constraints
     * and the retarget that take them as defaults. */
    if ((v = map_get(root, "units", &k)) && (rc = get_units(c, k, v)))
        return rc;
    if ((v = map_get(root, "solver", &k)) &&
        (rc = walk_section(c, k, v, solver_keys, N_KEYS(solver_keys), &s->solver)))
        return rc;
    if ((v = map_get(root, "frames", &k)) && (rc = get_frames(c, k, v, &s->frames, &s->frames_contacts)))
        return rc;
    if ((v = map_get(root, "contacts", &k)) &&
        (rc = walk_section(c, k, v, contacts_keys, N_KEYS(contacts_keys), &s->contacts)))
        return rc;
    if ((v = map_get(root, "root", &k)) &&
        (rc = walk_section(c, k, v, root_keys, N_KEYS(root_keys), s)))
        return rc;
    if ((v = map_get(root, "constraints", &k)) && (rc = parse_constraints(c, k, v)))
        return rc;
    if ((v = map_get(root, "retarget", &k)) && (rc = parse_retarget(c, k, v)))
        return rc;
    return AMCIK_OK;
}

/* Copies the offending line into err->context for the printer's excerpt. */
static void set_context(const ctx *c)
{
    const char *p = c->text, *end = c->text + c->len;
    if (!c->err || c->err->code != AMCIK_E_DATA || c->err->line < 1)
        return;
    for (long line = 1; line < c->err->line && p < end; p++)
        if (*p == '\n')
            line++;
    if (p < end)
        amcik_error_set_context(c->err, p, (size_t)(end - p));
}

void amcik_solver_opts_default(amcik_solver_opts *o)
{
    /* The defaults live with what they steer: ik.c and solve.h. */
    amcik_ik_options ik;
    amcik_ik_options_default(&ik);
    o->method = ik.method == AMCIK_LSQ_PINV ? AMCIK_METHOD_PINV
              : ik.method == AMCIK_LSQ_DLS  ? AMCIK_METHOD_DLS
                                            : AMCIK_METHOD_SDLS;
    o->tolerance = ik.tolerance;
    o->orientation_tolerance = ik.orientation_tolerance * (180.0 / AMCIK_PI);
    o->max_iterations = ik.max_iterations;
    o->damping = ik.damping;
    o->joint_limits = ik.joint_limits;
    o->stay_close = ik.stay_close;
    o->velocity_prior = AMCIK_VELOCITY_PRIOR_DEFAULT;
    o->max_jump = AMCIK_MAX_JUMP_DEFAULT;
    o->coherence = AMCIK_COHERENCE_DEFAULT;
    o->coherence_passes = AMCIK_COHERENCE_PASSES_DEFAULT;
    o->stiffness_anatomy = 1;
    o->stiffness_all = 0;
    o->n_stiffness = 0;
    o->stiffness_bone = NULL;
    o->stiffness_value = NULL;
}

void amcik_script_init(amcik_script *s)
{
    memset(s, 0, sizeof *s);
    s->version = 1;
    amcik_solver_opts_default(&s->solver);
    amcik_frameset_init(&s->frames);
    s->frames.all = 1;
    s->contacts.floor_auto = s->contacts.height_auto = s->contacts.speed_auto = 1;
    s->contacts.min_frames = 4;
    s->retarget.root_scale_auto = 1;
    s->retarget.root_scale = 1.0;
    s->retarget.floor_auto = s->retarget.height_auto = s->retarget.speed_auto = 1;
    s->retarget.min_frames = 4;
}

void amcik_script_release(amcik_script *s)
{
    if (!s)
        return;
    for (int i = 0; i < s->n_constraints; i++) {
        free(s->constraints[i].chain);
        free(s->constraints[i].keys);
        amcik_frameset_release(&s->constraints[i].frames);
    }
    free(s->constraints);
    amcik_frameset_release(&s->frames);
    free(s->retarget.map_from);
    free(s->retarget.map_to);
    free(s->retarget.map_at);
    free(s->retarget.follow);
    free(s->retarget.feet);
    free(s->solver.stiffness_bone);
    free(s->solver.stiffness_value);
    amcik_script_init(s);
}

int amcik_script_parse(amcik_script *s, const char *text, size_t len, const char *path,
                       const amcik_skeleton *sk, amcik_error *err)
{
    ctx c;
    node root;
    int rc;
    memset(&c, 0, sizeof c);
    memset(&root, 0, sizeof root);
    amcik_script_init(s);
    if (snprintf(s->path, sizeof s->path, "%s", path ? path : "") >= (int)sizeof s->path)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "script path is too long");
    c.path = s->path;
    c.text = text;
    c.len = len;
    c.sk = sk;
    c.s = s;
    c.err = err;
    if (!yaml_parser_initialize(&c.parser)) {
        rc = no_memory(&c);
        goto done;
    }
    yaml_parser_set_input_string(&c.parser, (const unsigned char *)text, len);
    if (!(rc = read_tree(&c, &root)))
        rc = parse_script(&c, &root);
done:
    node_free(&root);
    yaml_parser_delete(&c.parser);   /* safe on a parser whose initialise failed */
    if (rc) {
        set_context(&c);
        amcik_script_release(s);
    }
    return rc;
}

int amcik_script_load(amcik_script *s, const char *path, const amcik_skeleton *sk,
                      amcik_error *err)
{
    char *text;
    size_t len;
    amcik_script_init(s);
    int rc = amcik_read_file(path, &text, &len, err);
    if (rc)
        return rc;
    rc = amcik_script_parse(s, text, len, path, sk, err);
    free(text);
    return rc;
}

/* ---- What needs the motion -------------------------------------------- */

/* label is "" for a frame range, "key " for a key's frame. */
static int check_range(const amcik_script *s, long first, long last, long line, long column,
                       const char *label, const amcik_motion *m, amcik_error *err)
{
    char what[80];
    if (first == last)
        snprintf(what, sizeof what, "%sframe %ld is", label, first);
    else
        snprintf(what, sizeof what, "%sframes %ld-%ld are", label, first, last);
    if (m->n_frames == 0)
        return amcik_fail(err, AMCIK_E_DATA, s->path, line, column,
                          "%s outside the motion (it has no frames)", what);
    long lo = m->frame_number[0], hi = m->frame_number[m->n_frames - 1];
    if (first >= lo && last <= hi)
        return AMCIK_OK;
    int partly = last >= lo && first <= hi;
    return amcik_fail(err, AMCIK_E_DATA, s->path, line, column,
                      "%s %soutside the motion (frames %ld-%ld)", what, partly ? "partly " : "",
                      lo, hi);
}

static int check_frameset(const amcik_script *s, const amcik_frameset *fs,
                          const amcik_motion *m, amcik_error *err)
{
    for (int i = 0; !fs->all && i < fs->n; i++) {
        const amcik_frame_range *r = &fs->ranges[i];
        int rc = check_range(s, r->first, r->last, r->line, r->column, "", m, err);
        if (rc)
            return rc;
    }
    return AMCIK_OK;
}

int amcik_script_check_motion(const amcik_script *s, const amcik_motion *m, amcik_error *err)
{
    /* The script's own frames first: constraints that inherit them carry
     * the same positions, and the user wrote them once. */
    int rc = check_frameset(s, &s->frames, m, err);
    for (int i = 0; !rc && i < s->n_constraints; i++) {
        const amcik_constraint *con = &s->constraints[i];
        rc = check_frameset(s, &con->frames, m, err);
        for (int j = 0; !rc && j < con->n_keys; j++) {
            const amcik_key *key = &con->keys[j];
            rc = check_range(s, key->frame, key->frame, key->line, key->column, "key ", m, err);
        }
    }
    return rc;
}
