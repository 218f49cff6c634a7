/*
 * error.c - filling and formatting amcik_error records, and the "did you
 * mean" search used by every parser that resolves a name.
 */
#include "amcik/error.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void amcik_error_clear(amcik_error *err)
{
    if (err)
        memset(err, 0, sizeof *err);
}

int amcik_fail(amcik_error *err, int code, const char *path, long line, long column,
               const char *fmt, ...)
{
    if (!err)
        return code;
    err->code = code;
    snprintf(err->path, sizeof err->path, "%s", path ? path : "");
    err->line = line;
    err->column = column;
    err->context[0] = '\0';
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return code;
}

void amcik_error_set_context(amcik_error *err, const char *line, size_t len)
{
    if (!err || !line)
        return;
    size_t n = 0;
    while (n < len && line[n] != '\n' && line[n] != '\r' && n + 1 < sizeof err->context)
        n++;
    memcpy(err->context, line, n);
    err->context[n] = '\0';
}

size_t amcik_error_format(const amcik_error *err, char *buf, size_t size)
{
    int n;
    if (err->path[0] && err->line > 0 && err->column > 0)
        n = snprintf(buf, size, "%s:%ld:%ld: %s", err->path, err->line, err->column, err->msg);
    else if (err->path[0] && err->line > 0)
        n = snprintf(buf, size, "%s:%ld: %s", err->path, err->line, err->msg);
    else if (err->path[0])
        n = snprintf(buf, size, "%s: %s", err->path, err->msg);
    else
        n = snprintf(buf, size, "%s", err->msg);
    return n < 0 ? 0 : (size_t)n;
}

amcik_shown amcik_show(const char *s, size_t n)
{
    amcik_shown q;
    if (n < sizeof q.s)
        snprintf(q.s, sizeof q.s, "%.*s", (int)n, s);
    else
        snprintf(q.s, sizeof q.s, "%.*s...", (int)(sizeof q.s - 4), s);
    return q;
}

/* The optimal string alignment distance (Damerau-Levenshtein with each
 * substring edited at most once; Damerau 1964, Lowrance & Wagner 1975): a
 * swap of two neighbours ("rhnad" for "rhand") costs one edit, as a typist
 * makes it.  fold compares ASCII letters case-insensitively.  Names longer
 * than the rows never match. */
enum { NAME_CAP = 128 };

static size_t osa_distance(const char *a, const char *b, int fold)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la >= NAME_CAP || lb >= NAME_CAP)
        return (size_t)-1;
    size_t rows[3][NAME_CAP];
    size_t *two = rows[0], *prev = rows[1], *cur = rows[2];
    for (size_t j = 0; j <= lb; j++)
        prev[j] = j;
    for (size_t i = 1; i <= la; i++) {
        cur[0] = i;
        int ca = fold ? tolower((unsigned char)a[i - 1]) : (unsigned char)a[i - 1];
        for (size_t j = 1; j <= lb; j++) {
            int cb = fold ? tolower((unsigned char)b[j - 1]) : (unsigned char)b[j - 1];
            size_t d = prev[j - 1] + (ca != cb);
            if (prev[j] + 1 < d)
                d = prev[j] + 1;
            if (cur[j - 1] + 1 < d)
                d = cur[j - 1] + 1;
            if (i > 1 && j > 1) {
                int pa = fold ? tolower((unsigned char)a[i - 2]) : (unsigned char)a[i - 2];
                int pb = fold ? tolower((unsigned char)b[j - 2]) : (unsigned char)b[j - 2];
                if (ca == pb && pa == cb && two[j - 2] + 1 < d)
                    d = two[j - 2] + 1;
            }
            cur[j] = d;
        }
        size_t *t = two;
        two = prev;
        prev = cur;
        cur = t;
    }
    return prev[lb];
}

/* The search both entry points share: candidate i is name_at(i).  The best
 * candidate is the fewest edits with case ignored ("LThumb" is 0 from
 * "lthumb"), then the fewest with case counted, then the first. */
typedef struct candidates {
    const char *first;
    const char *const *list;
    size_t n, stride;
} candidates;

static const char *name_at(const candidates *c, size_t i)
{
    return c->list ? c->list[i] : c->first + i * c->stride;
}

static const char *nearest(const char *name, const candidates *c)
{
    const char *best = NULL;
    size_t best_fold = (size_t)-1, best_exact = (size_t)-1;
    for (size_t i = 0; i < c->n; i++) {
        const char *cand = name_at(c, i);
        if (!cand)
            continue;
        size_t fold = osa_distance(name, cand, 1);
        if (fold > best_fold)
            continue;
        size_t exact = osa_distance(name, cand, 0);
        if (fold < best_fold || exact < best_exact) {
            best = cand;
            best_fold = fold;
            best_exact = exact;
        }
    }
    /* A plausible typo: one edit in a name of up to 3 characters (two would
     * turn "ab" into anything), else up to a third of the name and at
     * least 2. */
    size_t len = strlen(name);
    size_t limit = len < 4 ? 1 : (len / 3 > 2 ? len / 3 : 2);
    return best_fold <= limit ? best : NULL;
}

const char *amcik_nearest_name(const char *name, const char *first, size_t n, size_t stride)
{
    candidates c = {first, NULL, n, stride};
    return nearest(name, &c);
}

const char *amcik_nearest_of(const char *name, const char *const *names, size_t n)
{
    candidates c = {NULL, names, n, 0};
    return nearest(name, &c);
}
