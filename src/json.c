/*
 * json.c - a strict RFC 8259 reader into a tree (json.h), recursive
 * descent with a depth limit; strings are decoded to UTF-8, \u escapes
 * with surrogate pairs.
 */
#include "amcik/json.h"
#include "amcik/io.h"
#include "amcik/num.h"

#include <stdlib.h>
#include <string.h>

typedef struct parser {
    const char *p, *end, *line_start;
    long line;
    const char *path;
    amcik_error *err;
} parser;

void amcik_json_init(amcik_json *j)
{
    memset(j, 0, sizeof *j);
}

void amcik_json_release(amcik_json *j)
{
    if (!j)
        return;
    for (int i = 0; i < j->n; i++) {
        if (j->keys)
            free(j->keys[i]);
        if (j->items)
            amcik_json_release(&j->items[i]);
    }
    free(j->keys);
    free(j->items);
    free(j->text);
    amcik_json_init(j);
}

const amcik_json *amcik_json_get(const amcik_json *obj, const char *key)
{
    if (!obj || obj->type != AMCIK_JSON_OBJECT)
        return NULL;
    for (int i = 0; i < obj->n; i++)
        if (strcmp(obj->keys[i], key) == 0)
            return &obj->items[i];
    return NULL;
}

static long col(const parser *ps)
{
    return (long)(ps->p - ps->line_start) + 1;
}

static int fail_here(parser *ps, const char *msg)
{
    if (ps->p >= ps->end)
        return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps), "%s, found the end of the file", msg);
    unsigned char c = (unsigned char)*ps->p;
    if (c >= 0x21 && c < 0x7f)
        return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps), "%s, found '%c'", msg, c);
    return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps), "%s, found byte 0x%02x", msg, c);
}

static void skip_ws(parser *ps)
{
    while (ps->p < ps->end) {
        char c = *ps->p;
        if (c == '\n') {
            ps->p++;
            ps->line++;
            ps->line_start = ps->p;
        } else if (c == ' ' || c == '\t' || c == '\r') {
            ps->p++;
        } else {
            break;
        }
    }
}

static int hex4(parser *ps, unsigned *out)
{
    unsigned v = 0;
    for (int i = 0; i < 4; i++) {
        if (ps->p >= ps->end)
            return fail_here(ps, "expected 4 hex digits after \\u");
        char c = *ps->p;
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
              : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
        if (d < 0)
            return fail_here(ps, "expected 4 hex digits after \\u");
        v = v * 16 + (unsigned)d;
        ps->p++;
    }
    *out = v;
    return AMCIK_OK;
}

static size_t put_utf8(char *o, unsigned cp)
{
    if (cp < 0x80) {
        o[0] = (char)cp;
        return 1;
    }
    if (cp < 0x800) {
        o[0] = (char)(0xc0 | (cp >> 6));
        o[1] = (char)(0x80 | (cp & 63));
        return 2;
    }
    if (cp < 0x10000) {
        o[0] = (char)(0xe0 | (cp >> 12));
        o[1] = (char)(0x80 | ((cp >> 6) & 63));
        o[2] = (char)(0x80 | (cp & 63));
        return 3;
    }
    o[0] = (char)(0xf0 | (cp >> 18));
    o[1] = (char)(0x80 | ((cp >> 12) & 63));
    o[2] = (char)(0x80 | ((cp >> 6) & 63));
    o[3] = (char)(0x80 | (cp & 63));
    return 4;
}

/* A string at ps->p (the opening quote) into a new buffer. */
static int string(parser *ps, char **out)
{
    ps->p++;
    size_t cap = 16;
    char *buf = malloc(cap), *nb;
    size_t n = 0;
    if (!buf)
        return amcik_fail(ps->err, AMCIK_E_NOMEM, ps->path, 0, 0, "out of memory");
    for (;;) {
        if (n + 8 >= cap) {
            cap *= 2;
            if (!(nb = realloc(buf, cap))) {
                free(buf);
                return amcik_fail(ps->err, AMCIK_E_NOMEM, ps->path, 0, 0, "out of memory");
            }
            buf = nb;
        }
        if (ps->p >= ps->end) {
            free(buf);
            return fail_here(ps, "unterminated string");
        }
        unsigned char c = (unsigned char)*ps->p;
        if (c == '"') {
            ps->p++;
            break;
        }
        if (c < 0x20) {
            free(buf);
            return fail_here(ps, "control character in a string (write it as \\uXXXX)");
        }
        if (c != '\\') {
            buf[n++] = (char)c;
            ps->p++;
            continue;
        }
        ps->p++;
        if (ps->p >= ps->end) {
            free(buf);
            return fail_here(ps, "unterminated string");
        }
        char e = *ps->p++;
        const char *simple = strchr("\"\\/bfnrt", e);
        if (e && simple) {
            static const char map[] = "\"\\/\b\f\n\r\t";
            buf[n++] = map[simple - "\"\\/bfnrt"];
            continue;
        }
        if (e != 'u') {
            ps->p--;
            free(buf);
            return fail_here(ps, "unknown escape in a string");
        }
        unsigned cp, lo;
        if (hex4(ps, &cp) != AMCIK_OK) {
            free(buf);
            return AMCIK_E_DATA;
        }
        if (cp >= 0xdc00 && cp < 0xe000) {
            free(buf);
            return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps) - 6,
                              "lone low surrogate \\u%04x", cp);
        }
        if (cp >= 0xd800 && cp < 0xdc00) {
            if (ps->end - ps->p < 2 || ps->p[0] != '\\' || ps->p[1] != 'u') {
                free(buf);
                return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps) - 6,
                                  "high surrogate \\u%04x without its low half", cp);
            }
            ps->p += 2;
            if (hex4(ps, &lo) != AMCIK_OK) {
                free(buf);
                return AMCIK_E_DATA;
            }
            if (lo < 0xdc00 || lo >= 0xe000) {
                free(buf);
                return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps) - 6,
                                  "high surrogate \\u%04x without its low half", cp);
            }
            cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
        }
        n += put_utf8(buf + n, cp);
    }
    buf[n] = '\0';
    *out = buf;
    return AMCIK_OK;
}

/* number ::= '-'? ('0' | [1-9][0-9]*) ('.' [0-9]+)? ([eE] [+-]? [0-9]+)? */
static int number(parser *ps, amcik_json *j)
{
    const char *s = ps->p, *q = s;
    long c0 = col(ps);
    if (q < ps->end && *q == '-')
        q++;
    if (q < ps->end && *q == '0')
        q++;
    else if (q < ps->end && *q >= '1' && *q <= '9')
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    else
        goto bad;
    if (q < ps->end && *q == '.') {
        q++;
        if (q >= ps->end || *q < '0' || *q > '9')
            goto bad;
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    if (q < ps->end && (*q == 'e' || *q == 'E')) {
        q++;
        if (q < ps->end && (*q == '+' || *q == '-'))
            q++;
        if (q >= ps->end || *q < '0' || *q > '9')
            goto bad;
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    const char *stop;
    if (amcik_scan_double(s, q, &stop, &j->number) != AMCIK_NUM_OK || stop != q)
        return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, c0, "number '%s' is out of range",
                          amcik_show(s, (size_t)(q - s)).s);
    j->type = AMCIK_JSON_NUMBER;
    j->text = malloc((size_t)(q - s) + 1);
    if (!j->text)
        return amcik_fail(ps->err, AMCIK_E_NOMEM, ps->path, 0, 0, "out of memory");
    memcpy(j->text, s, (size_t)(q - s));
    j->text[q - s] = '\0';
    ps->p = q;
    return AMCIK_OK;
bad:
    ps->p = q;
    return fail_here(ps, "malformed number");
}

static int value(parser *ps, amcik_json *j, int depth);

static int grow(parser *ps, amcik_json *j, int *cap, int with_keys)
{
    if (j->n < *cap)
        return AMCIK_OK;
    int nc = *cap ? *cap * 2 : 8;
    amcik_json *ni = realloc(j->items, (size_t)nc * sizeof *ni);
    if (ni)
        j->items = ni;
    char **nk = with_keys ? realloc(j->keys, (size_t)nc * sizeof *nk) : NULL;
    if (nk)
        j->keys = nk;
    if (!ni || (with_keys && !nk))
        return amcik_fail(ps->err, AMCIK_E_NOMEM, ps->path, 0, 0, "out of memory");
    *cap = nc;
    return AMCIK_OK;
}

static int container(parser *ps, amcik_json *j, int depth, int object)
{
    char close = object ? '}' : ']';
    int cap = 0, rc;
    j->type = object ? AMCIK_JSON_OBJECT : AMCIK_JSON_ARRAY;
    if (depth >= AMCIK_JSON_DEPTH)
        return amcik_fail(ps->err, AMCIK_E_DATA, ps->path, ps->line, col(ps),
                          "nested more than %d deep", AMCIK_JSON_DEPTH);
    ps->p++;
    skip_ws(ps);
    if (ps->p < ps->end && *ps->p == close) {
        ps->p++;
        return AMCIK_OK;
    }
    for (;;) {
        if ((rc = grow(ps, j, &cap, object)) != AMCIK_OK)
            return rc;
        amcik_json *item = &j->items[j->n];
        amcik_json_init(item);
        if (object) {
            if (ps->p >= ps->end || *ps->p != '"')
                return fail_here(ps, "expected a member name in quotes");
            long kl = ps->line, kc = col(ps);
            char *key;
            if ((rc = string(ps, &key)) != AMCIK_OK)
                return rc;
            for (int i = 0; i < j->n; i++)
                if (strcmp(j->keys[i], key) == 0) {
                    rc = amcik_fail(ps->err, AMCIK_E_DATA, ps->path, kl, kc,
                                    "member '%s' appears twice in one object", amcik_show(key, strlen(key)).s);
                    free(key);
                    return rc;
                }
            j->keys[j->n] = key;
            j->n++;
            skip_ws(ps);
            if (ps->p >= ps->end || *ps->p != ':')
                return fail_here(ps, "expected ':' after the member name");
            ps->p++;
            skip_ws(ps);
        } else {
            j->n++;
        }
        if ((rc = value(ps, item, depth + 1)) != AMCIK_OK)
            return rc;
        skip_ws(ps);
        if (ps->p < ps->end && *ps->p == ',') {
            ps->p++;
            skip_ws(ps);
            if (ps->p < ps->end && *ps->p == close)
                return fail_here(ps, "trailing comma");
            continue;
        }
        if (ps->p < ps->end && *ps->p == close) {
            ps->p++;
            return AMCIK_OK;
        }
        return fail_here(ps, object ? "expected ',' or '}'" : "expected ',' or ']'");
    }
}

static int literal(parser *ps, const char *word, amcik_json_type type, amcik_json *j)
{
    size_t n = strlen(word);
    if ((size_t)(ps->end - ps->p) < n || memcmp(ps->p, word, n) != 0)
        return fail_here(ps, "expected a value");
    ps->p += n;
    j->type = type;
    return AMCIK_OK;
}

static int value(parser *ps, amcik_json *j, int depth)
{
    if (ps->p >= ps->end)
        return fail_here(ps, "expected a value");
    switch (*ps->p) {
    case '{': return container(ps, j, depth, 1);
    case '[': return container(ps, j, depth, 0);
    case '"':
        j->type = AMCIK_JSON_STRING;
        return string(ps, &j->text);
    case 't': return literal(ps, "true", AMCIK_JSON_TRUE, j);
    case 'f': return literal(ps, "false", AMCIK_JSON_FALSE, j);
    case 'n': return literal(ps, "null", AMCIK_JSON_NULL, j);
    default:
        if (*ps->p == '-' || (*ps->p >= '0' && *ps->p <= '9'))
            return number(ps, j);
        return fail_here(ps, "expected a value");
    }
}

int amcik_json_parse(amcik_json *j, const char *text, size_t len, const char *path,
                     amcik_error *err)
{
    parser ps = {text, text + len, text, 1, path ? path : "", err};
    amcik_json_init(j);
    skip_ws(&ps);
    int rc = value(&ps, j, 0);
    if (rc == AMCIK_OK) {
        skip_ws(&ps);
        if (ps.p < ps.end)
            rc = fail_here(&ps, "expected the end of the document");
    }
    if (rc != AMCIK_OK)
        amcik_json_release(j);
    return rc;
}

int amcik_json_load(amcik_json *j, const char *path, amcik_error *err)
{
    char *text;
    size_t len;
    amcik_json_init(j);
    int rc = amcik_read_file(path, &text, &len, err);
    if (rc != AMCIK_OK)
        return rc;
    rc = amcik_json_parse(j, text, len, path, err);
    free(text);
    return rc;
}
