/*
 * clipedit.c - assembling an edited motion from frames of others, the rate
 * a clip states, and trimming (clipedit.h).
 *
 * The assembled motion carries text laid out exactly as the readers lay out
 * theirs (amc.c: frame_off, line_off relative to the frame, line_bone; bvh.c:
 * one frame a line, file_chan), so amc.c's and bvh.c's writers copy its clean
 * lines and re-format its dirty ones without knowing it was edited.
 */
#include "amcik/clipedit.h"
#include "amcik/num.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* A growing byte buffer (after sds: length and capacity beside the bytes). */
typedef struct buf {
    char *p;
    size_t n, cap;
    int failed;
} buf;

static void put(buf *b, const char *s, size_t n)
{
    if (b->failed || n == 0)
        return;
    if (b->n + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + n + 1)
            cap *= 2;
        char *q = realloc(b->p, cap);
        if (!q) {
            b->failed = 1;
            return;
        }
        b->p = q;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

static void puts_buf(buf *b, const char *s)
{
    put(b, s, strlen(s));
}

static int is_ws(int c)
{
    return c == ' ' || c == '\t';
}

/* The shortest "%.*g" spelling of x that reads back as x; a whole number
 * below 1e15 without an exponent ("30", not "3e+01"). */
static void shortest(char out[AMCIK_NUM_BUF], double x)
{
    if (x == floor(x) && fabs(x) < 1e15) {
        snprintf(out, AMCIK_NUM_BUF, "%.0f", x);
        return;
    }
    for (int prec = 1; prec <= 17; prec++) {
        size_t n = amcik_format_g(out, x, prec);
        const char *stop;
        double back;
        if (amcik_scan_double(out, out + n, &stop, &back) == AMCIK_NUM_OK && back == x)
            return;
    }
}

/* The line end the motion's text uses: that of its first line. */
static const char *line_end_of(const char *text, size_t len)
{
    const char *nl = text ? memchr(text, '\n', len) : NULL;
    return nl && nl > text && nl[-1] == '\r' ? "\r\n" : "\n";
}

/* [*vs, *ve): the value of an AMC header's ":SAMPLES-PER-SECOND" line, the
 * first of them; *ls is that line's start, *lineno its number (from 1).
 * Returns 0 when there is none; *twice gets the line of a second one. */
static int find_rate_line(const char *h, size_t len, size_t *ls, size_t *vs, size_t *ve,
                          long *lineno, long *twice)
{
    static const char kw[] = ":SAMPLES-PER-SECOND";
    const size_t kn = sizeof kw - 1;
    int found = 0;
    long line = 1;
    *twice = 0;
    for (size_t s = 0; s < len; line++) {
        const char *nl = memchr(h + s, '\n', len - s);
        size_t e = nl ? (size_t)(nl - h) : len, ce = e;
        if (ce > s && h[ce - 1] == '\r')
            ce--;
        size_t t = s;
        while (t < ce && is_ws(h[t]))
            t++;
        if (ce - t >= kn && strncasecmp(h + t, kw, kn) == 0 && (t + kn == ce || is_ws(h[t + kn]))) {
            if (found) {
                *twice = line;
                return 1;
            }
            found = 1;
            size_t v = t + kn;
            while (v < ce && is_ws(h[v]))
                v++;
            *ls = s;
            *vs = v;
            *ve = ce;
            *lineno = line;
        }
        s = nl ? e + 1 : len;
    }
    return found;
}

/* The AMC header with its rate set to rate: the existing keyword's value
 * replaced, or a keyword line added after the last keyword line. */
static void amc_header(buf *out, const char *h, size_t len, double rate, const char *eol)
{
    if (!(rate > 0)) {
        put(out, h, len);
        return;
    }
    char num[AMCIK_NUM_BUF];
    shortest(num, rate);
    size_t ls, vs, ve;
    long line, twice;
    if (find_rate_line(h, len, &ls, &vs, &ve, &line, &twice)) {
        put(out, h, vs);
        if (vs == ve || !is_ws(h[vs - 1]))
            puts_buf(out, " ");
        puts_buf(out, num);
        put(out, h + ve, len - ve);
        return;
    }
    size_t after = 0;   /* end of the last keyword line */
    for (size_t s = 0; s < len;) {
        const char *nl = memchr(h + s, '\n', len - s);
        size_t e = nl ? (size_t)(nl - h) + 1 : len, t = s;
        while (t < e && is_ws(h[t]))
            t++;
        if (t < e && h[t] == ':')
            after = e;
        s = e;
    }
    put(out, h, after);
    if (after > 0 && h[after - 1] != '\n')
        puts_buf(out, eol);
    puts_buf(out, ":SAMPLES-PER-SECOND ");
    puts_buf(out, num);
    puts_buf(out, eol);
    put(out, h + after, len - after);
}

/* The next token of a BVH header at or after *p (blanks and line ends
 * skipped): its start, its length in *n. */
static const char *bvh_token(const char *h, size_t len, size_t *p, size_t *n)
{
    size_t s = *p;
    while (s < len && (is_ws(h[s]) || h[s] == '\r' || h[s] == '\n'))
        s++;
    size_t e = s;
    while (e < len && !(is_ws(h[e]) || h[e] == '\r' || h[e] == '\n'))
        e++;
    *p = e;
    *n = e - s;
    return h + s;
}

/* The BVH hierarchy and MOTION section with 'Frames:' n_frames and, when
 * rate > 0, 'Frame Time:' 1 / rate.  The header is the reader's, so the
 * MOTION keyword starts a line and both numbers follow it. */
static void bvh_header(buf *out, const char *h, size_t len, long n_frames, double rate)
{
    size_t p = 0, n, at = len, count_s = len, count_e = len, time_s = len, time_e = len;
    for (size_t s = 0; s < len;) {
        size_t t = s;
        while (t < len && is_ws(h[t]))
            t++;
        if (len - t >= 6 && strncasecmp(h + t, "motion", 6) == 0 &&
            (t + 6 == len || strchr(" \t\r\n", h[t + 6]))) {
            at = t + 6;
            break;
        }
        const char *nl = memchr(h + s, '\n', len - s);
        s = nl ? (size_t)(nl - h) + 1 : len;
    }
    if (at < len) {
        p = at;
        bvh_token(h, len, &p, &n);                          /* Frames: */
        const char *c = bvh_token(h, len, &p, &n);
        count_s = (size_t)(c - h);
        count_e = count_s + n;
        bvh_token(h, len, &p, &n);                          /* Frame */
        bvh_token(h, len, &p, &n);                          /* Time: */
        const char *t = bvh_token(h, len, &p, &n);
        time_s = (size_t)(t - h);
        time_e = time_s + n;
    }
    if (count_s >= len) {
        put(out, h, len);
        return;
    }
    char num[AMCIK_NUM_BUF + 8];
    put(out, h, count_s);
    snprintf(num, sizeof num, "%ld", n_frames);
    puts_buf(out, num);
    if (rate > 0 && time_s < len) {
        put(out, h + count_e, time_s - count_e);
        shortest(num, 1.0 / rate);
        puts_buf(out, num);
        put(out, h + time_e, len - time_e);
    } else {
        put(out, h + count_e, len - count_e);
    }
}

/* Whether frame f of s can be copied as text into a motion laid out as like. */
static int text_copy(const amcik_motion *s, const amcik_motion *like, int n_channels)
{
    if (!s || !s->text || !like->text || s->format != like->format)
        return 0;
    if (s->format == AMCIK_MOTION_BVH)
        return s->file_chan && like->file_chan && s->dirty &&
               memcmp(s->file_chan, like->file_chan, (size_t)n_channels * sizeof *s->file_chan) == 0;
    return s->frame_off && s->line_off && s->line_bone;
}

static int nomem(amcik_error *err)
{
    return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
}

int amcik_motion_assemble(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *like,
                          double frame_rate, const amcik_frame_source *src, const long *numbers,
                          long n_frames, amcik_error *err)
{
    amcik_motion_init(dst);
    if (like->n_bones != sk->n_bones || like->n_channels != sk->n_channels || n_frames < 0)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "motion is on another skeleton");
    for (long i = 0; i < n_frames; i++) {
        const amcik_motion *s = src[i].motion;
        if (s && (s->n_bones != sk->n_bones || s->n_channels != sk->n_channels))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "motion is on another skeleton");
        if (s && (src[i].frame < 0 || src[i].frame >= s->n_frames))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "frame index %ld is not in the motion",
                              src[i].frame);
        if (numbers[i] < 0 || numbers[i] > AMCIK_FRAME_MAX || (i > 0 && numbers[i] <= numbers[i - 1]))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "frame numbers must increase from 0 (frame %ld is numbered %ld)", i,
                              numbers[i]);
    }
    const size_t nb = (size_t)sk->n_bones, nc = (size_t)sk->n_channels;
    const int bvh = like->format == AMCIK_MOTION_BVH;
    int rc = amcik_motion_create(dst, sk, n_frames, 0, like->angle_rad, "", err);
    if (rc)
        return rc;
    dst->format = like->format;
    dst->frame_rate = frame_rate > 0 ? frame_rate : like->frame_rate;
    memcpy(dst->frame_number, numbers, (size_t)n_frames * sizeof *numbers);
    size_t nl = (size_t)dst->n_lines, nf = (size_t)n_frames;
    if (nf > 0) {
        dst->dirty = calloc(nf * nb, 1);
        dst->digits = calloc(nf * nb, 1);
        if (!dst->dirty || !dst->digits) {
            amcik_motion_release(dst);
            return nomem(err);
        }
    }
    for (long i = 0; i < n_frames; i++) {
        const amcik_motion *s = src[i].motion;
        if (s)
            memcpy(amcik_motion_frame(dst, i), amcik_motion_frame(s, src[i].frame), nc * sizeof(double));
    }
    /* A motion built in memory has no text to keep: its lines are all
     * re-formatted anyway. */
    if (!like->text) {
        free(dst->dirty);
        dst->dirty = NULL;
        for (long i = 0; i < n_frames; i++) {
            const amcik_motion *s = src[i].motion;
            if (s && s->digits)
                memcpy(dst->digits + (size_t)i * nb, s->digits + (size_t)src[i].frame * nb, nb);
        }
        free(dst->header);
        dst->header = NULL;
        buf h = {0};
        const char *lh = like->header ? like->header : "";
        if (bvh)
            put(&h, lh, like->header_len);
        else
            amc_header(&h, lh, like->header_len, frame_rate, "\n");
        if (h.failed || (!h.p && !(h.p = calloc(1, 1)))) {
            free(h.p);
            amcik_motion_release(dst);
            return nomem(err);
        }
        dst->header = h.p;
        dst->header_len = h.n;
        return AMCIK_OK;
    }

    const char *eol = line_end_of(like->text, like->text_len);
    /* The line order of new frames: the source's first frame's, else the skeleton's. */
    int *order = malloc((nl ? nl : 1) * sizeof *order);
    if (!order) {
        amcik_motion_release(dst);
        return nomem(err);
    }
    if (!bvh && like->line_bone && like->n_frames > 0) {
        for (size_t k = 0; k < nl; k++)
            order[k] = like->line_bone[k];
    } else {
        size_t k = 0;
        for (int b = 0; b < sk->n_bones; b++)
            if (sk->bones[b].n_dof > 0)
                order[k++] = b;
    }
    if (!bvh && nl > 0) {
        dst->line_off = malloc(nf * nl * sizeof *dst->line_off + 1);
        dst->line_bone = malloc(nf * nl * sizeof *dst->line_bone + 1);
    }
    dst->frame_off = malloc((nf + 1) * sizeof *dst->frame_off);
    if (bvh)
        dst->file_chan = malloc((nc ? nc : 1) * sizeof *dst->file_chan);
    if (!dst->frame_off || (!bvh && nl > 0 && (!dst->line_off || !dst->line_bone)) ||
        (bvh && !dst->file_chan)) {
        free(order);
        amcik_motion_release(dst);
        return nomem(err);
    }
    if (bvh)
        memcpy(dst->file_chan, like->file_chan, nc * sizeof *dst->file_chan);

    buf t = {0};
    size_t like_head = like->n_frames > 0 ? like->frame_off[0] : like->text_len;
    if (bvh)
        bvh_header(&t, like->text, like_head, n_frames, frame_rate);
    else
        amc_header(&t, like->header, like->header_len, frame_rate, eol);
    if (t.n > 0 && t.p[t.n - 1] != '\n' && n_frames > 0)
        puts_buf(&t, eol);
    dst->header_len = t.n;
    for (long i = 0; i < n_frames && !t.failed; i++) {
        const amcik_motion *s = src[i].motion;
        long f = src[i].frame;
        unsigned char *dd = dst->dirty + (size_t)i * nb, *dg = dst->digits + (size_t)i * nb;
        dst->frame_off[i] = t.n;
        if (text_copy(s, like, sk->n_channels)) {
            size_t base = s->frame_off[f], fend = s->frame_off[f + 1];
            if (s->dirty)
                memcpy(dd, s->dirty + (size_t)f * nb, nb);
            if (s->digits)
                memcpy(dg, s->digits + (size_t)f * nb, nb);
            size_t from = base;
            if (!bvh) {
                /* The number line, re-spelled when the number changes. */
                size_t first = nl ? base + s->line_off[(size_t)f * nl] : fend;
                size_t d0 = base;
                while (d0 < first && is_ws(s->text[d0]))
                    d0++;
                size_t d1 = d0;
                while (d1 < first && s->text[d1] >= '0' && s->text[d1] <= '9')
                    d1++;
                put(&t, s->text + base, d0 - base);
                if (numbers[i] != s->frame_number[f]) {
                    char num[32];
                    snprintf(num, sizeof num, "%ld", numbers[i]);
                    puts_buf(&t, num);
                } else {
                    put(&t, s->text + d0, d1 - d0);
                }
                from = d1;
                /* Bone lines move by the change in the number's length. */
                long delta = (long)(t.n - dst->frame_off[i]) - (long)(d1 - base);
                for (size_t k = 0; k < nl; k++) {
                    dst->line_off[(size_t)i * nl + k] =
                        (uint32_t)((long)s->line_off[(size_t)f * nl + k] + delta);
                    dst->line_bone[(size_t)i * nl + k] = s->line_bone[(size_t)f * nl + k];
                }
            }
            put(&t, s->text + from, fend - from);
            if (i + 1 < n_frames && (fend == base || s->text[fend - 1] != '\n'))
                puts_buf(&t, eol);
            continue;
        }
        /* A new frame, or one whose source text cannot be kept. */
        if (s && s->digits)
            memcpy(dg, s->digits + (size_t)f * nb, nb);
        for (size_t b = 0; b < nb; b++)
            dd[b] = sk->bones[b].n_dof > 0;
        if (bvh) {
            for (size_t c = 0; c < nc; c++)
                puts_buf(&t, c ? " 0" : "0");
            puts_buf(&t, eol);
            continue;
        }
        char num[32];
        snprintf(num, sizeof num, "%ld", numbers[i]);
        puts_buf(&t, num);
        puts_buf(&t, eol);
        for (size_t k = 0; k < nl; k++) {
            const amcik_bone *bone = &sk->bones[order[k]];
            dst->line_off[(size_t)i * nl + k] = (uint32_t)(t.n - dst->frame_off[i]);
            dst->line_bone[(size_t)i * nl + k] = (uint16_t)order[k];
            puts_buf(&t, bone->name);
            for (int d = 0; d < bone->n_dof; d++)
                puts_buf(&t, " 0");
            puts_buf(&t, eol);
        }
    }
    free(order);
    if (t.failed || (!t.p && !(t.p = calloc(1, 1)))) {
        free(t.p);
        amcik_motion_release(dst);
        return nomem(err);
    }
    dst->frame_off[nf] = t.n;
    dst->text = t.p;
    dst->text_len = t.n;
    free(dst->header);
    dst->header = malloc(dst->header_len + 1);
    if (!dst->header) {
        amcik_motion_release(dst);
        return nomem(err);
    }
    memcpy(dst->header, dst->text, dst->header_len);
    dst->header[dst->header_len] = '\0';
    return AMCIK_OK;
}

int amcik_motion_trim(amcik_motion *dst, const amcik_skeleton *sk, const amcik_motion *src,
                      const amcik_frameset *fs, int keep_numbers, amcik_error *err)
{
    amcik_motion_init(dst);
    long first = src->n_frames ? src->frame_number[0] : 0;
    long last = src->n_frames ? src->frame_number[src->n_frames - 1] : -1;
    for (int i = 0; !fs->all && i < fs->n; i++) {
        const amcik_frame_range *r = &fs->ranges[i];
        if (r->first >= first && r->last <= last)
            continue;
        if (r->first == r->last)
            return amcik_fail(err, AMCIK_E_ARG, NULL, r->line, r->column,
                              "frame %ld is outside the motion (frames %ld-%ld)", r->first, first,
                              last);
        return amcik_fail(err, AMCIK_E_ARG, NULL, r->line, r->column,
                          "frames %ld-%ld are outside the motion (frames %ld-%ld)", r->first,
                          r->last, first, last);
    }
    long n = 0;
    for (long f = 0; f < src->n_frames; f++)
        n += fs->all || amcik_frameset_contains(fs, src->frame_number[f]);
    if (n == 0)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "the selection keeps no frame of the motion");
    amcik_frame_source *fsrc = malloc((size_t)n * sizeof *fsrc);
    long *numbers = malloc((size_t)n * sizeof *numbers);
    if (!fsrc || !numbers) {
        free(fsrc);
        free(numbers);
        return nomem(err);
    }
    long k = 0;
    for (long f = 0; f < src->n_frames; f++)
        if (fs->all || amcik_frameset_contains(fs, src->frame_number[f])) {
            fsrc[k].motion = src;
            fsrc[k].frame = f;
            numbers[k] = keep_numbers ? src->frame_number[f] : k + 1;
            k++;
        }
    int rc = amcik_motion_assemble(dst, sk, src, 0, fsrc, numbers, n, err);
    free(fsrc);
    free(numbers);
    return rc;
}
