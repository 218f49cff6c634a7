/*
 * textout.c - text written in large blocks (textout.h).
 */
#include "amcik/textout.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int amcik_textout_open(amcik_textout *t, FILE *out, amcik_error *err)
{
    t->out = out;
    t->len = 0;
    t->failed = 0;
    t->buf = malloc(AMCIK_TEXTOUT_CAP);
    if (!t->buf)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    return AMCIK_OK;
}

void amcik_textout_flush(amcik_textout *t)
{
    if (t->len && !t->failed && fwrite(t->buf, 1, t->len, t->out) != t->len)
        t->failed = 1;
    t->len = 0;
}

void amcik_textout_put(amcik_textout *t, const void *p, size_t n)
{
    if (n <= AMCIK_TEXTOUT_CAP - t->len) {
        memcpy(t->buf + t->len, p, n);
        t->len += n;
        return;
    }
    amcik_textout_flush(t);
    if (n < AMCIK_TEXTOUT_CAP / 2) {
        memcpy(t->buf, p, n);
        t->len = n;
    } else if (!t->failed && fwrite(p, 1, n, t->out) != n) {
        t->failed = 1;
    }
}

int amcik_textout_close(amcik_textout *t, amcik_error *err)
{
    amcik_textout_flush(t);
    free(t->buf);
    t->buf = NULL;
    if (t->failed || fflush(t->out) != 0 || ferror(t->out))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "write error: %s", strerror(errno));
    return AMCIK_OK;
}
