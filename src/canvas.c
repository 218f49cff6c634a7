/*
 * canvas.c - the drawing surface of canvas.h: SVG text and cairo.
 *
 * Why cairo for PNG: a raster back end must antialias lines, fill
 * polygons and lay out text with real fonts; cairo does all three, is the
 * renderer behind librsvg, GTK and Firefox's old 2D path, and its image
 * surface with cairo_surface_write_to_png_stream() needs nothing else.
 * Drawing through one interface keeps the PNG the same picture as the SVG
 * without rasterising the SVG text a second time.
 *
 * Why cairo is loaded on demand (dlopen), not linked: only PNG pictures
 * need it, and linking it made every process map cairo and the 20 shared
 * libraries behind it (fontconfig, freetype, X11, png, ...), about 4.5 ms
 * of start-up on every command, a twentieth of a whole `amcik solve` of a
 * 2,400-frame clip.  Each PNG canvas opens the library and looks up the
 * calls it uses (RTLD_NODELETE: the second picture finds it mapped and
 * fontconfig's state kept); <cairo.h> still gives every call its type.
 */
#include "amcik/canvas.h"

#include <cairo.h>
#include <dlfcn.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef AMCIK_CAIRO_LIB
#ifdef __APPLE__
#define AMCIK_CAIRO_LIB "libcairo.2.dylib"
#else
#define AMCIK_CAIRO_LIB "libcairo.so.2"
#endif
#endif

/* The cairo calls of the PNG back end, without their cairo_ prefix. */
#define CAIRO_CALLS(X) \
    X(image_surface_create) X(surface_status) X(surface_destroy) X(surface_flush) \
    X(surface_write_to_png_stream) X(create) X(destroy) X(status) X(scale) X(paint) \
    X(set_line_join) X(set_line_cap) X(select_font_face) X(set_font_size) X(text_extents) \
    X(show_text) X(set_source_rgba) X(fill) X(fill_preserve) X(stroke) X(set_line_width) \
    X(set_dash) X(new_path) X(new_sub_path) X(move_to) X(line_to) X(close_path) X(rectangle) \
    X(arc)

typedef struct cairo_lib {
    void *handle;
#define CAIRO_FIELD(name) __typeof__(cairo_##name) *name;
    CAIRO_CALLS(CAIRO_FIELD)
#undef CAIRO_FIELD
} cairo_lib;

static void cairo_close(cairo_lib *K)
{
    if (K && K->handle)
        dlclose(K->handle);
    free(K);
}

/* The library and its calls, or NULL with err set. */
static cairo_lib *cairo_open(amcik_error *err)
{
    cairo_lib *K = calloc(1, sizeof *K);
    if (!K) {
        amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
        return NULL;
    }
    K->handle = dlopen(AMCIK_CAIRO_LIB, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    const char *missing = NULL;
#define CAIRO_LOOKUP(name) \
    if (K->handle && !missing && !(K->name = (__typeof__(K->name))dlsym(K->handle, "cairo_" #name))) \
        missing = "cairo_" #name;
    CAIRO_CALLS(CAIRO_LOOKUP)
#undef CAIRO_LOOKUP
    if (K->handle && !missing)
        return K;
    if (!K->handle) {
        const char *why = dlerror();
        amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "PNG pictures need the cairo library: %s",
                   why ? why : AMCIK_CAIRO_LIB);
    } else {
        amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "PNG pictures need the cairo library: %s has no %s",
                   AMCIK_CAIRO_LIB, missing);
    }
    cairo_close(K);
    return NULL;
}

void amcik_xml_escape(FILE *fp, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        case '\'': fputs("&#39;", fp); break;
        default: fputc(*s, fp);
        }
    }
}

/* Numbers of the SVG text: 2 decimals, no "-0.00". */
static void num(FILE *fp, double v)
{
    double r = round(v * 100) / 100;
    if (r == 0)
        r = 0;
    char buf[32];
    int n = snprintf(buf, sizeof buf, "%.2f", r);
    while (n > 0 && buf[n - 1] == '0')
        buf[--n] = '\0';
    if (n > 0 && buf[n - 1] == '.')
        buf[--n] = '\0';
    fputs(buf, fp);
}

static void svg_style(FILE *fp, const amcik_style *s)
{
    if (s->fill >= 0)
        fprintf(fp, " fill=\"#%06lx\"", (unsigned long)s->fill);
    else
        fputs(" fill=\"none\"", fp);
    if (s->stroke >= 0) {
        fprintf(fp, " stroke=\"#%06lx\" stroke-width=\"", (unsigned long)s->stroke);
        num(fp, s->width);
        fputc('"', fp);
        if (s->dash)
            fprintf(fp, " stroke-dasharray=\"%d %d\"", s->dash, s->dash);
    }
    if (s->opacity > 0 && s->opacity < 1) {
        fputs(" opacity=\"", fp);
        num(fp, s->opacity);
        fputc('"', fp);
    }
}

static void rgb(const cairo_lib *K, cairo_t *cr, long colour, double opacity)
{
    K->set_source_rgba(cr, (double)((colour >> 16) & 255) / 255, (double)((colour >> 8) & 255) / 255,
                          (double)(colour & 255) / 255, opacity > 0 ? opacity : 1);
}

static const cairo_lib *lib(const amcik_canvas *c)
{
    return c->cairo;
}

/* Fills and strokes the current cairo path as s says. */
static void paint_path(const cairo_lib *K, cairo_t *cr, const amcik_style *s)
{
    if (s->fill >= 0) {
        rgb(K, cr, s->fill, s->opacity);
        if (s->stroke >= 0)
            K->fill_preserve(cr);
        else
            K->fill(cr);
    }
    if (s->stroke >= 0) {
        rgb(K, cr, s->stroke, s->opacity);
        K->set_line_width(cr, s->width);
        if (s->dash) {
            double d = s->dash;
            K->set_dash(cr, &d, 1, 0);
        } else {
            K->set_dash(cr, NULL, 0, 0);
        }
        K->stroke(cr);
    }
    K->new_path(cr);
}

int amcik_canvas_begin(amcik_canvas *c, amcik_canvas_kind kind, FILE *fp, double width,
                       double height, long background, double scale, int standalone,
                       const char *attrs, amcik_error *err)
{
    memset(c, 0, sizeof *c);
    c->kind = kind;
    c->fp = fp;
    c->width = width;
    c->height = height;
    c->standalone = standalone;
    if (kind == AMCIK_CANVAS_SVG) {
        if (standalone)
            fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", fp);
        fputs("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"", fp);
        num(fp, width);
        fputs("\" height=\"", fp);
        num(fp, height);
        fputs("\" viewBox=\"0 0 ", fp);
        num(fp, width);
        fputc(' ', fp);
        num(fp, height);
        fputs("\" font-family=\"sans-serif\"", fp);
        if (attrs)
            fprintf(fp, " %s", attrs);
        fputs(">\n", fp);
        if (background >= 0)
            fprintf(fp, "<rect width=\"100%%\" height=\"100%%\" fill=\"#%06lx\"/>\n",
                    (unsigned long)background);
        return AMCIK_OK;
    }
    if (scale <= 0)
        scale = 1;
    cairo_lib *K = cairo_open(err);
    if (!K)
        return err->code;
    cairo_surface_t *sf = K->image_surface_create(CAIRO_FORMAT_ARGB32, (int)ceil(width * scale),
                                                  (int)ceil(height * scale));
    if (K->surface_status(sf) != CAIRO_STATUS_SUCCESS) {
        K->surface_destroy(sf);
        cairo_close(K);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "cannot make a %.0fx%.0f image",
                          width * scale, height * scale);
    }
    cairo_t *cr = K->create(sf);
    K->scale(cr, scale, scale);
    K->set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    K->set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    K->select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    if (background >= 0) {
        rgb(K, cr, background, 1);
        K->paint(cr);
    }
    c->cairo = K;
    c->cr = cr;
    c->surface = sf;
    return AMCIK_OK;
}

static cairo_status_t png_write(void *closure, const unsigned char *data, unsigned int len)
{
    return fwrite(data, 1, len, closure) == len ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

int amcik_canvas_end(amcik_canvas *c, amcik_error *err)
{
    if (c->kind == AMCIK_CANVAS_SVG) {
        fputs("</svg>\n", c->fp);
    } else if (c->cr) {
        cairo_lib *K = c->cairo;
        cairo_t *cr = c->cr;
        cairo_surface_t *sf = c->surface;
        if (K->status(cr) != CAIRO_STATUS_SUCCESS)
            c->failed = 1;
        K->destroy(cr);
        K->surface_flush(sf);
        if (!c->failed && K->surface_write_to_png_stream(sf, png_write, c->fp) != CAIRO_STATUS_SUCCESS)
            c->failed = 1;
        K->surface_destroy(sf);
        cairo_close(K);
        c->cairo = c->cr = c->surface = NULL;
    }
    if (c->failed || ferror(c->fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the picture");
    return AMCIK_OK;
}

void amcik_canvas_group(amcik_canvas *c, const char *attrs)
{
    if (c->kind != AMCIK_CANVAS_SVG)
        return;
    fputs(attrs ? "<g " : "<g", c->fp);
    if (attrs)
        fputs(attrs, c->fp);
    fputs(">\n", c->fp);
}

void amcik_canvas_group_end(amcik_canvas *c)
{
    if (c->kind == AMCIK_CANVAS_SVG)
        fputs("</g>\n", c->fp);
}

void amcik_canvas_line(amcik_canvas *c, double x1, double y1, double x2, double y2,
                       const amcik_style *s)
{
    if (c->kind == AMCIK_CANVAS_SVG) {
        FILE *fp = c->fp;
        fputs("<line x1=\"", fp);
        num(fp, x1);
        fputs("\" y1=\"", fp);
        num(fp, y1);
        fputs("\" x2=\"", fp);
        num(fp, x2);
        fputs("\" y2=\"", fp);
        num(fp, y2);
        fputc('"', fp);
        svg_style(fp, s);
        fputs("/>\n", fp);
        return;
    }
    lib(c)->move_to(c->cr, x1, y1);
    lib(c)->line_to(c->cr, x2, y2);
    paint_path(c->cairo, c->cr, s);
}

static void svg_points(FILE *fp, const double *xy, long n)
{
    for (long i = 0; i < n; i++) {
        if (i)
            fputc(' ', fp);
        num(fp, xy[2 * i]);
        fputc(',', fp);
        num(fp, xy[2 * i + 1]);
    }
}

static void path(amcik_canvas *c, const double *xy, long n, int closed, const amcik_style *s)
{
    if (n < 1)
        return;
    if (c->kind == AMCIK_CANVAS_SVG) {
        fputs(closed ? "<polygon points=\"" : "<polyline points=\"", c->fp);
        svg_points(c->fp, xy, n);
        fputc('"', c->fp);
        svg_style(c->fp, s);
        if (!closed)
            fputs(" stroke-linejoin=\"round\"", c->fp);
        fputs("/>\n", c->fp);
        return;
    }
    lib(c)->move_to(c->cr, xy[0], xy[1]);
    for (long i = 1; i < n; i++)
        lib(c)->line_to(c->cr, xy[2 * i], xy[2 * i + 1]);
    if (closed)
        lib(c)->close_path(c->cr);
    paint_path(c->cairo, c->cr, s);
}

void amcik_canvas_polyline(amcik_canvas *c, const double *xy, long n, const amcik_style *s)
{
    amcik_style open = *s;
    open.fill = -1;
    path(c, xy, n, 0, &open);
}

void amcik_canvas_polygon(amcik_canvas *c, const double *xy, long n, const amcik_style *s)
{
    path(c, xy, n, 1, s);
}

void amcik_canvas_rect(amcik_canvas *c, double x, double y, double w, double h,
                       const amcik_style *s)
{
    if (c->kind == AMCIK_CANVAS_SVG) {
        FILE *fp = c->fp;
        fputs("<rect x=\"", fp);
        num(fp, x);
        fputs("\" y=\"", fp);
        num(fp, y);
        fputs("\" width=\"", fp);
        num(fp, w);
        fputs("\" height=\"", fp);
        num(fp, h);
        fputc('"', fp);
        svg_style(fp, s);
        fputs("/>\n", fp);
        return;
    }
    lib(c)->rectangle(c->cr, x, y, w, h);
    paint_path(c->cairo, c->cr, s);
}

void amcik_canvas_circle(amcik_canvas *c, double cx, double cy, double r, const amcik_style *s)
{
    if (c->kind == AMCIK_CANVAS_SVG) {
        FILE *fp = c->fp;
        fputs("<circle cx=\"", fp);
        num(fp, cx);
        fputs("\" cy=\"", fp);
        num(fp, cy);
        fputs("\" r=\"", fp);
        num(fp, r);
        fputc('"', fp);
        svg_style(fp, s);
        fputs("/>\n", fp);
        return;
    }
    lib(c)->new_sub_path(c->cr);
    lib(c)->arc(c->cr, cx, cy, r, 0, 6.283185307179586);
    paint_path(c->cairo, c->cr, s);
}

void amcik_canvas_text(amcik_canvas *c, double x, double y, double size, long colour,
                       amcik_anchor anchor, const char *text)
{
    if (c->kind == AMCIK_CANVAS_SVG) {
        static const char *const anchors[] = {"start", "middle", "end"};
        FILE *fp = c->fp;
        fputs("<text x=\"", fp);
        num(fp, x);
        fputs("\" y=\"", fp);
        num(fp, y);
        fputs("\" font-size=\"", fp);
        num(fp, size);
        fprintf(fp, "\" fill=\"#%06lx\"", (unsigned long)colour);
        if (anchor != AMCIK_ANCHOR_START)
            fprintf(fp, " text-anchor=\"%s\"", anchors[anchor]);
        fputc('>', fp);
        amcik_xml_escape(fp, text);
        fputs("</text>\n", fp);
        return;
    }
    const cairo_lib *K = c->cairo;
    cairo_t *cr = c->cr;
    K->set_font_size(cr, size);
    cairo_text_extents_t ext;
    K->text_extents(cr, text, &ext);
    double dx = anchor == AMCIK_ANCHOR_MIDDLE ? ext.x_advance / 2 : anchor == AMCIK_ANCHOR_END ? ext.x_advance : 0;
    rgb(K, cr, colour, 1);
    K->move_to(cr, x - dx, y);
    K->show_text(cr, text);
    K->new_path(cr);
}
