/*
 * report.c - the HTML report (report.h): one self-contained page with the
 * inlined player (src/report/player.js, report.css), the pictures as
 * inline SVG, the summary and contacts as tables, and the clip's bone
 * positions in a compact JSON block.
 *
 * Why this coding of positions: a 2,422-frame clip of 31 bones is 225,000
 * coordinates; as JSON doubles that is 4 MB, as int16 deltas 450 KB.
 * Quantised to 1/16384 of the figure's size (0.1 mm on a CMU subject),
 * the second differences of a smooth capture at 120 Hz are a few quanta,
 * so their zigzag LEB128 varints take about one byte each, and base64 adds
 * a third: about 300 KB per motion.  The player decodes them once at load.
 */
#include "amcik/report.h"
#include "amcik/fk.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

extern const char amcik_report_js[], amcik_report_css[];

size_t amcik_report_encode(const long long *v, long n, unsigned char *out)
{
    size_t len = 0;
    long long prev_d = 0;
    for (long i = 0; i < n; i++) {
        long long dd = v[0];
        if (i > 0) {
            long long d = v[i] - v[i - 1];
            dd = d - prev_d;
            prev_d = d;
        }
        unsigned long long z = dd < 0 ? ((unsigned long long)(-(dd + 1)) << 1) | 1 : (unsigned long long)dd << 1;
        do {
            unsigned char b = z & 127;
            z >>= 7;
            out[len++] = (unsigned char)(b | (z ? 128 : 0));
        } while (z);
    }
    return len;
}

long amcik_report_decode(const unsigned char *in, size_t len, long long *v, long n)
{
    size_t p = 0;
    long long prev_d = 0;
    for (long i = 0; i < n; i++) {
        unsigned long long z = 0;
        int shift = 0;
        for (;;) {
            if (p >= len || shift > 63)
                return -1;
            unsigned char b = in[p++];
            z |= (unsigned long long)(b & 127) << shift;
            shift += 7;
            if (!(b & 128))
                break;
        }
        long long dd = z & 1 ? -(long long)(z >> 1) - 1 : (long long)(z >> 1);
        if (i == 0) {
            v[0] = dd;
        } else {
            prev_d += dd;
            v[i] = v[i - 1] + prev_d;
        }
    }
    return (long)p;
}

static void base64(FILE *fp, const unsigned char *b, size_t n)
{
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char buf[4096];
    size_t k = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)b[i] << 16 | (i + 1 < n ? (unsigned)b[i + 1] << 8 : 0) |
                     (i + 2 < n ? b[i + 2] : 0);
        buf[k++] = tab[(v >> 18) & 63];
        buf[k++] = tab[(v >> 12) & 63];
        buf[k++] = i + 1 < n ? tab[(v >> 6) & 63] : '=';
        buf[k++] = i + 2 < n ? tab[v & 63] : '=';
        if (k >= sizeof buf - 4) {
            fwrite(buf, 1, k, fp);
            k = 0;
        }
    }
    fwrite(buf, 1, k, fp);
}

/* A JSON string safe inside <script>: '<', '>' and '&' as \u escapes. */
static void jstr(FILE *fp, const char *s)
{
    fputc('"', fp);
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(fp, "\\%c", c);
        else if (c < 0x20 || c == '<' || c == '>' || c == '&')
            fprintf(fp, "\\u%04x", c);
        else
            fputc(c, fp);
    }
    fputc('"', fp);
}

/* Encodes series (n_series of n values each, series-major) as one base64 string. */
static int write_series(FILE *fp, const long long *v, long n_series, long n, amcik_error *err)
{
    size_t total = (size_t)(n_series * n);
    unsigned char *buf = malloc(total * 10 + 1);
    if (!buf)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    size_t len = 0;
    for (long s = 0; s < n_series; s++)
        len += amcik_report_encode(v + (size_t)s * (size_t)n, n, buf + len);
    fputc('"', fp);
    base64(fp, buf, len);
    fputc('"', fp);
    free(buf);
    return AMCIK_OK;
}

static long long quant(double x, double q)
{
    return (long long)llround(x / q);
}

/* The bone ends of every frame of m, quantised, series-major ([b][k][f]),
 * and the lowest y seen. */
static int motion_positions(const amcik_skeleton *sk, const amcik_motion *m, double q,
                            long long *out, double *low, amcik_error *err)
{
    amcik_pose pose;
    int rc = amcik_pose_init(&pose, sk, err);
    if (rc != AMCIK_OK)
        return rc;
    long n = m->n_frames;
    double ang = amcik_motion_angle_scale(m);
    for (long f = 0; f < n; f++) {
        amcik_fk(sk, amcik_motion_frame(m, f), ang, &pose);
        for (int b = 0; b < sk->n_bones; b++)
            for (int k = 0; k < 3; k++) {
                double x = pose.end[3 * b + k];
                out[((size_t)b * 3 + (size_t)k) * (size_t)n + (size_t)f] = quant(x, q);
                if (k == 1 && x < *low)
                    *low = x;
            }
    }
    amcik_pose_release(&pose);
    return AMCIK_OK;
}

static void runs_json(FILE *fp, const unsigned char *flags, long n, int n_feet, const int *map,
                      int n_map)
{
    int first = 1;
    fputc('[', fp);
    for (int i = 0; i < n_map; i++) {
        int j = map ? map[i] : i;
        if (j < 0)
            continue;
        for (long f = 0; f < n;) {
            if (!flags[f * n_feet + j]) {
                f++;
                continue;
            }
            long a = f;
            while (f < n && flags[f * n_feet + j])
                f++;
            fprintf(fp, "%s[%d,%ld,%ld]", first ? "" : ",", j, a, f - 1);
            first = 0;
        }
    }
    fputc(']', fp);
}

static int figure_json(FILE *fp, const char *name, long colour, const amcik_skeleton *sk,
                       const amcik_motion *m, double q, double *low, const amcik_feet_figure *feet,
                       const unsigned char *marks, const char *marks_name, amcik_error *err)
{
    long n = m->n_frames;
    long long *v = malloc((size_t)sk->n_bones * 3 * (size_t)(n > 0 ? n : 1) * sizeof *v);
    if (!v)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    int rc = motion_positions(sk, m, q, v, low, err);
    if (rc != AMCIK_OK) {
        free(v);
        return rc;
    }
    fprintf(fp, "{\"name\":\"%s\",\"colour\":\"#%06lx\",\"bones\":[", name, (unsigned long)colour);
    for (int b = 0; b < sk->n_bones; b++) {
        if (b)
            fputc(',', fp);
        jstr(fp, sk->bones[b].name);
    }
    fputs("],\"parents\":[", fp);
    for (int b = 0; b < sk->n_bones; b++)
        fprintf(fp, "%s%d", b ? "," : "", sk->bones[b].parent);
    fputs("],\"feet\":[", fp);
    for (int i = 0; i < feet->n_feet; i++)
        fprintf(fp, "%s%d", i ? "," : "", feet->bones[i]);
    fputs("],\"contacts\":", fp);
    if (feet->n_feet && n)
        runs_json(fp, feet->contacts.in_contact, n, feet->n_feet, NULL, feet->n_feet);
    else
        fputs("[]", fp);
    if (marks_name) {
        fprintf(fp, ",\"%s\":", marks_name);
        if (marks && feet->n_feet && n)
            runs_json(fp, marks, n, feet->n_feet, NULL, feet->n_feet);
        else
            fputs("[]", fp);
    }
    fputs(",\"pos\":", fp);
    rc = write_series(fp, v, (long)sk->n_bones * 3, n, err);
    fputc('}', fp);
    free(v);
    return rc;
}

static int effectors_json(FILE *fp, const amcik_report *r, double q, amcik_error *err)
{
    const amcik_error_figure *e = &r->errors;
    long n = e->n_frames;
    long long *v = malloc((size_t)(n > 0 ? n : 1) * 3 * sizeof *v);
    if (!v)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    int rc = AMCIK_OK;
    fputc('[', fp);
    for (int c = 0; c < e->n && rc == AMCIK_OK; c++) {
        fputs(c ? ",{\"name\":" : "{\"name\":", fp);
        jstr(fp, r->in->stats->names[c]);
        long k = 0;
        for (long f = 0; f < n; f++)
            if (isfinite(e->after[(size_t)c * (size_t)n + (size_t)f]))
                v[k++] = f;
        fprintf(fp, ",\"count\":%ld,\"frames\":", k);
        rc = write_series(fp, v, 1, k, err);
        for (int which = 0; which < 2 && rc == AMCIK_OK; which++) {
            const double *src = which ? e->achieved : e->target;
            long i = 0;
            for (long f = 0; f < n; f++) {
                const double *p = src + 3 * ((size_t)c * (size_t)n + (size_t)f);
                if (!isfinite(e->after[(size_t)c * (size_t)n + (size_t)f]))
                    continue;
                for (int j = 0; j < 3; j++)
                    v[(size_t)j * (size_t)k + (size_t)i] = quant(p[j], q);
                i++;
            }
            fputs(which ? ",\"achieved\":" : ",\"target\":", fp);
            rc = write_series(fp, v, 3, k, err);
        }
        fputc('}', fp);
    }
    fputc(']', fp);
    free(v);
    return rc;
}

static int data_json(FILE *fp, const amcik_report *r, const char *title, amcik_error *err)
{
    const amcik_report_input *in = r->in;
    long n = in->m->n_frames;
    double size = 2 * r->body_src;
    if (!(size > 0))
        size = 1;
    double q = size / AMCIK_REPORT_QUANTA, low = HUGE_VAL;
    fputs("{\"version\":1,\"title\":", fp);
    jstr(fp, title);
    fprintf(fp, ",\"fps\":%.10g,\"n\":%ld,\"q\":%.17g,\"size\":%.10g,\"frames\":",
            amcik_motion_frame_rate(in->m), n, q, size);
    long long *fv = malloc((size_t)(n > 0 ? n : 1) * sizeof *fv);
    if (!fv)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    for (long f = 0; f < n; f++)
        fv[f] = in->m->frame_number[f];
    int rc = write_series(fp, fv, 1, n, err);
    free(fv);
    if (rc == AMCIK_OK) {
        fputs(",\"figures\":[", fp);
        rc = figure_json(fp, "source", AMCIK_COLOUR_SOURCE, in->sk, in->m, q, &low, &r->feet_src,
                         NULL, NULL, err);
    }
    if (rc == AMCIK_OK && in->res) {
        fputc(',', fp);
        rc = figure_json(fp, "result", AMCIK_COLOUR_RESULT, in->res_sk, in->res, q, &low,
                         &r->feet_res, r->held, "held", err);
    }
    if (rc != AMCIK_OK)
        return rc;
    fputs("],\"effectors\":", fp);
    if (r->has_errors)
        rc = effectors_json(fp, r, q, err);
    else
        fputs("[]", fp);
    double floor_y = r->feet_src.n_feet && r->feet_src.contacts.feet ? r->feet_src.contacts.feet[0].floor
                                                                     : (isfinite(low) ? low : 0);
    fprintf(fp, ",\"floor\":%.10g}", floor_y);
    return rc;
}

static void html_text(FILE *fp, const char *s)
{
    amcik_xml_escape(fp, s ? s : "");
}

static int is_scalar(const amcik_json *j)
{
    return j->type != AMCIK_JSON_ARRAY && j->type != AMCIK_JSON_OBJECT;
}

static void json_cell(FILE *fp, const amcik_json *j);

static void json_scalar(FILE *fp, const amcik_json *j)
{
    switch (j->type) {
    case AMCIK_JSON_NULL: fputs("\xe2\x80\x94", fp); break;
    case AMCIK_JSON_TRUE: fputs("true", fp); break;
    case AMCIK_JSON_FALSE: fputs("false", fp); break;
    default: html_text(fp, j->text); break;
    }
}

/* A value as a table cell: scalars as written, objects as key/value
 * tables, arrays of objects as tables with a column per key. */
static void json_cell(FILE *fp, const amcik_json *j)
{
    if (is_scalar(j)) {
        json_scalar(fp, j);
        return;
    }
    if (j->type == AMCIK_JSON_OBJECT) {
        fputs("<table class=\"kv\">", fp);
        for (int i = 0; i < j->n; i++) {
            fputs("<tr><th>", fp);
            html_text(fp, j->keys[i]);
            fputs("</th><td>", fp);
            json_cell(fp, &j->items[i]);
            fputs("</td></tr>", fp);
        }
        fputs("</table>", fp);
        return;
    }
    int objects = j->n > 0;
    for (int i = 0; i < j->n; i++)
        objects &= j->items[i].type == AMCIK_JSON_OBJECT;
    if (!objects) {
        for (int i = 0; i < j->n; i++) {
            if (i)
                fputs(", ", fp);
            json_cell(fp, &j->items[i]);
        }
        return;
    }
    /* Columns: every key, in order of first appearance. */
    int cap = 0;
    for (int i = 0; i < j->n; i++)
        cap += j->items[i].n;
    const char **cols = malloc((size_t)(cap > 0 ? cap : 1) * sizeof *cols);
    int nc = 0;
    if (!cols) {
        fputs("(out of memory)", fp);
        return;
    }
    for (int i = 0; i < j->n; i++)
        for (int k = 0; k < j->items[i].n; k++) {
            int seen = 0;
            for (int c = 0; c < nc && !seen; c++)
                seen = strcmp(cols[c], j->items[i].keys[k]) == 0;
            if (!seen)
                cols[nc++] = j->items[i].keys[k];
        }
    fputs("<table class=\"grid\"><tr>", fp);
    for (int c = 0; c < nc; c++) {
        fputs("<th>", fp);
        html_text(fp, cols[c]);
        fputs("</th>", fp);
    }
    fputs("</tr>", fp);
    for (int i = 0; i < j->n; i++) {
        fputs("<tr>", fp);
        for (int c = 0; c < nc; c++) {
            const amcik_json *v = amcik_json_get(&j->items[i], cols[c]);
            fputs("<td>", fp);
            if (v)
                json_cell(fp, v);
            fputs("</td>", fp);
        }
        fputs("</tr>", fp);
    }
    fputs("</table>", fp);
    free(cols);
}

static int picture(FILE *fp, const amcik_report *r, int pic, amcik_error *err)
{
    if (!amcik_report_has(r, pic))
        return AMCIK_OK;
    fprintf(fp, "<figure class=\"picture\" id=\"pic-%s\">\n", amcik_picture_name(pic));
    int rc = amcik_report_draw(r, pic, AMCIK_CANVAS_SVG, fp, 0, 1, err);
    fputs("</figure>\n", fp);
    return rc;
}

static void file_row(FILE *fp, const char *what, const char *path)
{
    if (!path)
        return;
    fputs("<tr><th>", fp);
    html_text(fp, what);
    fputs("</th><td>", fp);
    html_text(fp, path);
    fputs("</td></tr>\n", fp);
}

static void contacts_table(FILE *fp, const amcik_report *r)
{
    const amcik_feet_figure *fs = &r->feet_src;
    const long *num = r->in->m->frame_number;
    fputs("<table class=\"grid contacts\"><tr><th>foot</th><th>first</th><th>last</th>"
          "<th>frames</th><th>skate</th></tr>\n", fp);
    for (int i = 0; i < fs->contacts.n; i++) {
        const amcik_contact *c = &fs->contacts.c[i];
        fputs("<tr><td>", fp);
        html_text(fp, r->in->sk->bones[fs->bones[c->foot]].name);
        fprintf(fp, "</td><td><a href=\"#frame=%ld\" data-seek=\"%ld\">%ld</a></td><td>%ld</td><td>%ld</td>"
                    "<td>%.4g</td></tr>\n",
                num[c->first], c->first, num[c->first], num[c->last], c->last - c->first + 1, c->skate);
    }
    fputs("</table>\n", fp);
}

int amcik_report_write_html(FILE *fp, const amcik_report *r, amcik_error *err)
{
    const amcik_report_input *in = r->in;
    char title[512];
    if (in->title)
        snprintf(title, sizeof title, "%s", in->title);
    else
        snprintf(title, sizeof title, "amcik report: %s", in->motion_path ? in->motion_path : "motion");
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
          "<meta name=\"generator\" content=\"amcik\">\n<title>", fp);
    html_text(fp, title);
    fputs("</title>\n<style>\n", fp);
    fputs(amcik_report_css, fp);
    fputs("</style>\n</head>\n<body>\n<header>\n<h1>", fp);
    html_text(fp, title);
    fputs("</h1>\n<table class=\"files\">\n", fp);
    file_row(fp, "skeleton", in->skeleton_path);
    file_row(fp, "motion", in->motion_path);
    if (in->res) {
        file_row(fp, "result skeleton", in->result_skeleton_path);
        file_row(fp, "result", in->result_path);
    }
    if (in->stats)
        file_row(fp, "statistics", in->stats->path);
    file_row(fp, "summary", in->summary_path);
    fprintf(fp, "<tr><th>frames</th><td>%ld", in->m->n_frames);
    if (in->m->n_frames)
        fprintf(fp, " (%ld to %ld)", in->m->frame_number[0], in->m->frame_number[in->m->n_frames - 1]);
    fprintf(fp, " at %.6g frames per second</td></tr>\n</table>\n</header>\n<main>\n",
            amcik_motion_frame_rate(in->m));
    fputs("<section id=\"player-box\">\n<canvas id=\"player\" width=\"900\" height=\"500\"></canvas>\n"
          "<div class=\"controls\">\n"
          "<button id=\"play\" type=\"button\">Play</button>\n"
          "<input id=\"scrub\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"frame\">\n"
          "<span id=\"frame-label\">frame</span>\n"
          "<label>speed <select id=\"speed\"><option>0.1</option><option>0.25</option><option>0.5</option>"
          "<option selected>1</option><option>2</option><option>4</option></select></label>\n"
          "<label>view <select id=\"view\"><option value=\"orbit\">orbit</option><option value=\"front\">front</option>"
          "<option value=\"side\">side</option><option value=\"top\">top</option></select></label>\n"
          "<label><input id=\"follow\" type=\"checkbox\" checked> follow the root</label>\n", fp);
    if (in->res)
        fputs("<label>result <select id=\"layout\"><option value=\"overlay\">overlaid</option>"
              "<option value=\"side\">side by side</option></select></label>\n", fp);
    fputs("</div>\n<p class=\"hint\">Drag to orbit, wheel to zoom, space to play, arrow keys to step; "
          "click a plot to go to its frame.</p>\n</section>\n", fp);
    int rc = AMCIK_OK;
    if (amcik_report_has(r, AMCIK_PIC_FEET_HEIGHT)) {
        fputs("<section><h2>Feet</h2>\n", fp);
        rc = picture(fp, r, AMCIK_PIC_FEET_HEIGHT, err);
        if (rc == AMCIK_OK)
            rc = picture(fp, r, AMCIK_PIC_FEET_SPEED, err);
        fputs("<h3>Contacts of the source</h3>\n", fp);
        contacts_table(fp, r);
        fputs("</section>\n", fp);
    }
    if (rc == AMCIK_OK && r->has_errors) {
        fputs("<section><h2>Constraints</h2>\n", fp);
        rc = picture(fp, r, AMCIK_PIC_ERRORS, err);
        if (rc == AMCIK_OK)
            rc = picture(fp, r, AMCIK_PIC_ITERATIONS, err);
        fputs("</section>\n", fp);
    }
    if (rc == AMCIK_OK && r->has_channels) {
        fputs("<section><h2>Channels</h2>\n", fp);
        rc = picture(fp, r, AMCIK_PIC_CHANNELS, err);
        fputs("</section>\n", fp);
    }
    if (rc == AMCIK_OK && amcik_report_has(r, AMCIK_PIC_SHEET)) {
        fputs("<section><h2>Contact sheet</h2>\n", fp);
        rc = picture(fp, r, AMCIK_PIC_SHEET, err);
        fputs("</section>\n", fp);
    }
    if (rc == AMCIK_OK && in->summary) {
        fputs("<section id=\"summary\"><h2>Summary</h2>\n", fp);
        json_cell(fp, in->summary);
        fputs("\n</section>\n", fp);
    }
    if (rc != AMCIK_OK)
        return rc;
    fputs("</main>\n<div id=\"amcik-status\" hidden></div>\n"
          "<script id=\"amcik-data\" type=\"application/json\">", fp);
    rc = data_json(fp, r, title, err);
    if (rc != AMCIK_OK)
        return rc;
    fputs("</script>\n<script>\n", fp);
    fputs(amcik_report_js, fp);
    fputs("</script>\n</body>\n</html>\n", fp);
    if (ferror(fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the report");
    return AMCIK_OK;
}
