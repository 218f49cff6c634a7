/*
 * error.c - filling and formatting amcik_error records, and the "did you
 * mean" search used by every parser that resolves a name.
 */
#include "amcik/error.h"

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

/* Levenshtein distance, capped: names longer than the buffer never match. */
static size_t edit_distance(const char *a, const char *b)
{
    enum { N = 128 };
    size_t la = strlen(a), lb = strlen(b);
    if (la >= N || lb >= N)
        return (size_t)-1;
    size_t prev[N], cur[N];
    for (size_t j = 0; j <= lb; j++)
        prev[j] = j;
    for (size_t i = 1; i <= la; i++) {
        cur[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t sub = prev[j - 1] + (a[i - 1] != b[j - 1]);
            size_t del = prev[j] + 1, ins = cur[j - 1] + 1;
            cur[j] = sub < del ? (sub < ins ? sub : ins) : (del < ins ? del : ins);
        }
        memcpy(prev, cur, (lb + 1) * sizeof prev[0]);
    }
    return prev[lb];
}

const char *amcik_nearest_name(const char *name, const char *first, size_t n, size_t stride)
{
    const char *best = NULL;
    size_t best_d = (size_t)-1;
    size_t len = strlen(name);
    /* A plausible typo changes at most a third of the name, and at least 2. */
    size_t limit = len / 3 > 2 ? len / 3 : 2;
    for (size_t i = 0; i < n; i++) {
        const char *cand = first + i * stride;
        size_t d = edit_distance(name, cand);
        if (d < best_d) {
            best_d = d;
            best = cand;
        }
    }
    return best_d <= limit ? best : NULL;
}
