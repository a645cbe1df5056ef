/* canvas.c -- see canvas.h. */
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include "canvas.h"

/* ---- cairo, loaded at run time ----
 * somac is not linked with cairo (and its X11, xcb, fontconfig, freetype,
 * pixman, png ... about 20 libraries, 3 ms of every process start): the
 * functions used here and in figure.c are defined below with cairo's own
 * prototypes (<cairo.h> checks them), each a jump through a pointer that
 * cv_load() takes from libcairo.so.2 with dlsym, once. */
#define CAIRO_SONAME "libcairo.so.2"

/* F(return type, name, parameters, arguments); V(name, ...) for void. */
#define CAIRO_FUNCS(F, V) \
    F(cairo_t *, cairo_create, (cairo_surface_t *a), (a)) \
    V(cairo_destroy, (cairo_t *a), (a)) \
    F(cairo_status_t, cairo_status, (cairo_t *a), (a)) \
    V(cairo_save, (cairo_t *a), (a)) \
    V(cairo_restore, (cairo_t *a), (a)) \
    V(cairo_translate, (cairo_t *a, double x, double y), (a, x, y)) \
    V(cairo_scale, (cairo_t *a, double x, double y), (a, x, y)) \
    V(cairo_rotate, (cairo_t *a, double t), (a, t)) \
    V(cairo_move_to, (cairo_t *a, double x, double y), (a, x, y)) \
    V(cairo_line_to, (cairo_t *a, double x, double y), (a, x, y)) \
    V(cairo_arc, (cairo_t *a, double x, double y, double r, double t0, double t1), \
      (a, x, y, r, t0, t1)) \
    V(cairo_rectangle, (cairo_t *a, double x, double y, double w, double h), (a, x, y, w, h)) \
    V(cairo_close_path, (cairo_t *a), (a)) \
    V(cairo_new_path, (cairo_t *a), (a)) \
    V(cairo_new_sub_path, (cairo_t *a), (a)) \
    V(cairo_clip, (cairo_t *a), (a)) \
    V(cairo_clip_preserve, (cairo_t *a), (a)) \
    V(cairo_fill, (cairo_t *a), (a)) \
    V(cairo_fill_preserve, (cairo_t *a), (a)) \
    V(cairo_stroke, (cairo_t *a), (a)) \
    V(cairo_paint, (cairo_t *a), (a)) \
    V(cairo_set_operator, (cairo_t *a, cairo_operator_t op), (a, op)) \
    V(cairo_set_source, (cairo_t *a, cairo_pattern_t *p), (a, p)) \
    V(cairo_set_source_rgb, (cairo_t *a, double r, double g, double b), (a, r, g, b)) \
    V(cairo_set_source_rgba, (cairo_t *a, double r, double g, double b, double o), \
      (a, r, g, b, o)) \
    V(cairo_set_source_surface, (cairo_t *a, cairo_surface_t *s, double x, double y), \
      (a, s, x, y)) \
    V(cairo_set_antialias, (cairo_t *a, cairo_antialias_t m), (a, m)) \
    V(cairo_set_dash, (cairo_t *a, const double *d, int n, double o), (a, d, n, o)) \
    V(cairo_set_line_cap, (cairo_t *a, cairo_line_cap_t m), (a, m)) \
    V(cairo_set_line_join, (cairo_t *a, cairo_line_join_t m), (a, m)) \
    V(cairo_set_line_width, (cairo_t *a, double w), (a, w)) \
    V(cairo_select_font_face, \
      (cairo_t *a, const char *f, cairo_font_slant_t s, cairo_font_weight_t w), (a, f, s, w)) \
    V(cairo_set_font_size, (cairo_t *a, double z), (a, z)) \
    V(cairo_show_text, (cairo_t *a, const char *t), (a, t)) \
    V(cairo_text_extents, (cairo_t *a, const char *t, cairo_text_extents_t *e), (a, t, e)) \
    F(cairo_pattern_t *, cairo_pattern_create_linear, \
      (double x0, double y0, double x1, double y1), (x0, y0, x1, y1)) \
    V(cairo_pattern_add_color_stop_rgb, \
      (cairo_pattern_t *p, double o, double r, double g, double b), (p, o, r, g, b)) \
    V(cairo_pattern_destroy, (cairo_pattern_t *p), (p)) \
    F(cairo_surface_t *, cairo_recording_surface_create, \
      (cairo_content_t c, const cairo_rectangle_t *e), (c, e)) \
    F(cairo_surface_t *, cairo_image_surface_create_for_data, \
      (unsigned char *d, cairo_format_t f, int w, int h, int s), (d, f, w, h, s)) \
    F(int, cairo_format_stride_for_width, (cairo_format_t f, int w), (f, w)) \
    F(cairo_surface_t *, cairo_svg_surface_create_for_stream, \
      (cairo_write_func_t f, void *c, double w, double h), (f, c, w, h)) \
    F(cairo_surface_t *, cairo_pdf_surface_create_for_stream, \
      (cairo_write_func_t f, void *c, double w, double h), (f, c, w, h)) \
    V(cairo_surface_flush, (cairo_surface_t *s), (s)) \
    V(cairo_surface_finish, (cairo_surface_t *s), (s)) \
    V(cairo_surface_destroy, (cairo_surface_t *s), (s)) \
    F(cairo_status_t, cairo_surface_status, (cairo_surface_t *s), (s))

#define PTR_F(r, name, params, args) r(*name) params;
#define PTR_V(name, params, args) void(*name) params;
static struct {
    CAIRO_FUNCS(PTR_F, PTR_V)
} cairo_fn;

#define DEF_F(r, name, params, args) \
    r name params { return cairo_fn.name args; }
#define DEF_V(name, params, args) \
    void name params { cairo_fn.name args; }
CAIRO_FUNCS(DEF_F, DEF_V)

static pthread_once_t cairo_once = PTHREAD_ONCE_INIT;
static char cairo_why[400]; /* empty when cairo is loaded */

static void load_cairo(void)
{
    /* test hook: another soname (no path) in place of libcairo.so.2 */
    const char *so = getenv("SOMAC_TEST_CAIRO");
    if (!so || !*so || strchr(so, '/'))
        so = CAIRO_SONAME;
    void *h = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    const char *missing = NULL;
#define LOAD_F(r, name, params, args) \
    if (h && !missing && !(cairo_fn.name = (r(*) params)dlsym(h, #name))) \
        missing = #name;
#define LOAD_V(name, params, args) \
    if (h && !missing && !(cairo_fn.name = (void(*) params)dlsym(h, #name))) \
        missing = #name;
    CAIRO_FUNCS(LOAD_F, LOAD_V)
    if (!h || missing) {
        const char *e = dlerror();
        snprintf(cairo_why, sizeof cairo_why, "cannot load %s for the figures: %s", so,
                 e ? e : missing ? missing : "unknown error");
        for (char *c = cairo_why; *c; c++) /* one line */
            *c = *c == '\n' || *c == '\r' ? ' ' : *c;
        if (h)
            dlclose(h);
        memset(&cairo_fn, 0, sizeof cairo_fn);
    }
}

int cv_load(void)
{
    pthread_once(&cairo_once, load_cairo);
    return cairo_why[0] ? -1 : 0;
}

/* the font cv_new() selects, at one of the sizes used */
void cv_warm_fonts(void)
{
    if (cv_load())
        return;
    cairo_rectangle_t ext = {0, 0, 1, 1};
    cairo_surface_t *rec = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &ext);
    cairo_t *cr = cairo_create(rec);
    cairo_text_extents_t te;
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    cairo_text_extents(cr, "0", &te);
    cairo_destroy(cr);
    cairo_surface_finish(rec);
    cairo_surface_destroy(rec);
}

const char *cv_load_error(void)
{
    return cv_load() ? cairo_why : NULL;
}

#if defined(__SANITIZE_ADDRESS__)
/* LeakSanitizer: cairo and fontconfig keep their font caches and
 * configuration to the end of the process, and cairo 1.16 keeps a few
 * recording surfaces replayed into all of PNG, SVG and PDF referenced
 * (their commands are freed: cv_free finishes them);
 * cairo_debug_reset_static_data() would free the caches, but asserts on
 * the live font caches. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libfontconfig.so\nleak:libcairo.so\n";
}
/* and no list of the suppressions used on stderr (one-line errors) */
const char *__lsan_default_options(void);
const char *__lsan_default_options(void)
{
    return "print_suppressions=0";
}
#endif

struct cv_fig {
    int w, h;
    double font;             /* base font size [px] */
    cairo_surface_t *rec;
    cairo_t *cr;
    cv_ax *ax[64];           /* panels, freed with the figure */
    int nax;
};

const cv_rgb cv_black = {0, 0, 0}, cv_grey = {0.45, 0.45, 0.45}, cv_red = {0.80, 0.15, 0.10};

cv_rgb cv_viridis(double u)
{
    static const unsigned char stop[9][3] = {
        {68, 1, 84},    {71, 45, 123},  {59, 82, 139},  {44, 114, 142}, {33, 145, 140},
        {40, 174, 128}, {94, 201, 98},  {173, 220, 48}, {253, 231, 37}};
    if (!(u > 0))
        u = 0;
    if (u > 1)
        u = 1;
    double s = u * 8;
    int k = (int)s;
    if (k > 7)
        k = 7;
    double f = s - k;
    cv_rgb c = {((1 - f) * stop[k][0] + f * stop[k + 1][0]) / 255.0,
                ((1 - f) * stop[k][1] + f * stop[k + 1][1]) / 255.0,
                ((1 - f) * stop[k][2] + f * stop[k + 1][2]) / 255.0};
    return c;
}

cv_rgb cv_series(int k, int n)
{
    return cv_viridis(n > 1 ? 0.86 * k / (n - 1) : 0.0);
}

static void colour(cairo_t *cr, cv_rgb c)
{
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

cv_fig *cv_new(int w, int h, double font)
{
    if (cv_load())
        return NULL;
    cv_fig *f = calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->w = w;
    f->h = h;
    f->font = font;
    cairo_rectangle_t ext = {0, 0, w, h};
    f->rec = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &ext);
    f->cr = cairo_create(f->rec);
    if (cairo_status(f->cr) != CAIRO_STATUS_SUCCESS) {
        cv_free(f);
        return NULL;
    }
    cairo_select_font_face(f->cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_source_rgb(f->cr, 1, 1, 1);
    cairo_paint(f->cr);
    cairo_set_line_join(f->cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(f->cr, CAIRO_LINE_CAP_BUTT);
    return f;
}

void cv_free(cv_fig *f)
{
    if (!f)
        return;
    for (int i = 0; i < f->nax; i++) {
        free(f->ax[i]->occ);
        free(f->ax[i]);
    }
    if (f->cr)
        cairo_destroy(f->cr);
    if (f->rec) {
        /* finish: drop the commands even if a replay left a reference */
        cairo_surface_finish(f->rec);
        cairo_surface_destroy(f->rec);
    }
    free(f);
}

int cv_width(const cv_fig *f) { return f->w; }
int cv_height(const cv_fig *f) { return f->h; }
cairo_t *cv_cairo(cv_fig *f) { return f->cr; }
double cv_font(const cv_fig *f) { return f->font; }

cairo_surface_t *cv_surface(cv_fig *f)
{
    cairo_surface_flush(f->rec);
    return f->rec;
}

/* ---- text ---- */

/* One pass over the markup: measure (draw 0) or draw at the current point's
 * baseline (bx, by).  Returns the advance [px]. */
static double text_runs(cairo_t *cr, const char *s, double size, int draw, double bx, double by)
{
    char buf[512];
    double x = 0;
    while (*s) {
        double sz = size, dy = 0;
        size_t n = 0;
        if ((*s == '_' || *s == '^') && s[1]) {
            int sub = *s == '_';
            sz = 0.72 * size;
            dy = sub ? 0.22 * size : -0.38 * size;
            s++;
            if (*s == '{') {
                s++;
                while (*s && *s != '}' && n + 1 < sizeof buf)
                    buf[n++] = *s++;
                if (*s == '}')
                    s++;
            } else { /* one UTF-8 character */
                buf[n++] = *s++;
                while (((unsigned char)*s & 0xC0) == 0x80 && n + 1 < sizeof buf)
                    buf[n++] = *s++;
            }
        } else {
            while (*s && *s != '_' && *s != '^' && n + 1 < sizeof buf)
                buf[n++] = *s++;
            if (!n) /* a lone '_' or '^' at the end */
                buf[n++] = *s++;
        }
        buf[n] = '\0';
        cairo_set_font_size(cr, sz);
        cairo_text_extents_t te;
        cairo_text_extents(cr, buf, &te);
        if (draw) {
            cairo_move_to(cr, bx + x, by + dy);
            cairo_show_text(cr, buf);
        }
        x += te.x_advance;
    }
    return x;
}

double cv_text_width(cv_fig *f, const char *s, double size)
{
    return text_runs(f->cr, s, size, 0, 0, 0);
}

double cv_text(cv_fig *f, double x, double y, const char *s, double size, double ha, double va,
               double angle, cv_rgb c)
{
    cairo_t *cr = f->cr;
    double w = text_runs(cr, s, size, 0, 0, 0);
    /* DejaVu Sans: cap height about 0.73 em, descent 0.24 em */
    double top = 0.76 * size, bot = 0.24 * size;
    double by = top - va * (top + bot);
    cairo_save(cr);
    cairo_translate(cr, x, y);
    if (angle != 0)
        cairo_rotate(cr, angle);
    colour(cr, c);
    text_runs(cr, s, size, 1, -ha * w, by);
    cairo_restore(cr);
    return w;
}

double cv_suptitle(cv_fig *f, const char *text)
{
    cv_text(f, f->w / 2.0, 0.5 * f->font, text, 1.15 * f->font, 0.5, 0, 0, cv_black);
    return 2.1 * f->font;
}

/* ---- panels ---- */

cv_ax *cv_panel(cv_fig *f, double x, double y, double w, double h, int rows, int cols,
                int row, int col, double right)
{
    if (f->nax == (int)(sizeof f->ax / sizeof f->ax[0]))
        return NULL;
    cv_ax *a = calloc(1, sizeof *a);
    if (!a)
        return NULL;
    f->ax[f->nax++] = a;
    double F = f->font, cw = w / cols, ch = h / rows;
    double l = 5.0 * F, b = 3.3 * F, t = 2.0 * F, r = 1.2 * F + right;
    a->f = f;
    a->px = x + col * cw + l;
    a->py = y + row * ch + t;
    a->pw = cw - l - r;
    a->ph = ch - t - b;
    a->x0 = 0;
    a->x1 = a->y1 = 1;
    return a;
}

double cv_X(const cv_ax *a, double x)
{
    return a->px + (x - a->x0) / (a->x1 - a->x0) * a->pw;
}

double cv_Y(const cv_ax *a, double y)
{
    return a->py + a->ph - (y - a->y0) / (a->y1 - a->y0) * a->ph;
}

static double nice_step(double span, double nmax)
{
    if (!(span > 0))
        return 1;
    double raw = span / (nmax < 1 ? 1 : nmax), mag = pow(10, floor(log10(raw))), r = raw / mag;
    return (r <= 1 ? 1 : r <= 2 ? 2 : r <= 2.5 ? 2.5 : r <= 5 ? 5 : 10) * mag;
}

void cv_nice(double *lo, double *hi, double pad)
{
    double span = *hi - *lo;
    if (!(span > 0))
        span = fabs(*hi) > 0 ? fabs(*hi) * 0.2 : 1;
    *lo -= pad * span;
    *hi += pad * span;
    double st = nice_step(*hi - *lo, 6);
    *lo = floor(*lo / st + 1e-9) * st;
    *hi = ceil(*hi / st - 1e-9) * st;
}

void cv_window(cv_ax *a, double x0, double x1, double y0, double y1, int equal)
{
    if (!(x1 > x0)) {
        x0 -= 0.5;
        x1 += 0.5;
    }
    if (!(y1 > y0)) {
        y0 -= 0.5;
        y1 += 0.5;
    }
    if (equal) {
        double sx = (x1 - x0) / a->pw, sy = (y1 - y0) / a->ph; /* units per px */
        if (sx > sy) {
            double c = (y0 + y1) / 2, half = sx * a->ph / 2;
            y0 = c - half;
            y1 = c + half;
        } else {
            double c = (x0 + x1) / 2, half = sy * a->pw / 2;
            x0 = c - half;
            x1 = c + half;
        }
    }
    a->x0 = x0;
    a->x1 = x1;
    a->y0 = y0;
    a->y1 = y1;
}

/* "%.*f" with a Unicode minus and no "-0". */
static void tick_label(char *buf, size_t n, double v, double step)
{
    int dec = 0;
    while (dec < 6 && fabs(step * pow(10, dec) - floor(step * pow(10, dec) + 0.5)) > 1e-6)
        dec++;
    if (fabs(v) < step * 1e-6)
        v = 0;
    if (v < 0)
        snprintf(buf, n, "\xe2\x88\x92%.*f", dec, -v);
    else
        snprintf(buf, n, "%.*f", dec, v);
}

static void ticks(double lo, double hi, double step, double *first, int *count)
{
    *first = ceil(lo / step - 1e-9) * step;
    *count = (int)floor((hi - *first) / step + 1e-9) + 1;
    if (*count < 0)
        *count = 0;
    if (*count > 200)
        *count = 200;
}

void cv_axes(cv_ax *a, const char *title, const char *xlabel, const char *ylabel)
{
    cv_fig *f = a->f;
    cairo_t *cr = f->cr;
    if (a->noticks) {
        cairo_rectangle(cr, floor(a->px) + 0.5, floor(a->py) + 0.5, floor(a->pw), floor(a->ph));
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1);
        cairo_stroke(cr);
        if (title && *title)
            cv_text(f, a->px + a->pw / 2, a->py - 0.45 * f->font, title, f->font, 0.5, 1, 0,
                    cv_black);
        return;
    }
    double F = f->font, ts = 0.86 * F;
    double xs = a->xstep > 0 ? a->xstep : nice_step(a->x1 - a->x0, a->pw / (6.5 * F));
    double ys = a->ystep > 0 ? a->ystep : nice_step(a->y1 - a->y0, a->ph / (3.2 * F));
    double x0t, y0t;
    int nx, ny;
    ticks(a->x0, a->x1, xs, &x0t, &nx);
    if (a->noxticks)
        nx = 0;
    ticks(a->y0, a->y1, ys, &y0t, &ny);
    /* grid */
    cairo_save(cr);
    cairo_set_line_width(cr, 1);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    for (int i = 0; i < nx; i++) {
        double X = floor(cv_X(a, x0t + i * xs)) + 0.5;
        cairo_move_to(cr, X, a->py);
        cairo_line_to(cr, X, a->py + a->ph);
    }
    for (int i = 0; i < ny; i++) {
        double Y = floor(cv_Y(a, y0t + i * ys)) + 0.5;
        cairo_move_to(cr, a->px, Y);
        cairo_line_to(cr, a->px + a->pw, Y);
    }
    cairo_stroke(cr);
    /* frame and ticks */
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_rectangle(cr, floor(a->px) + 0.5, floor(a->py) + 0.5, floor(a->pw), floor(a->ph));
    char lab[64];
    double maxw = 0;
    for (int i = 0; i < nx; i++) {
        double v = x0t + i * xs, X = floor(cv_X(a, v)) + 0.5;
        cairo_move_to(cr, X, a->py + a->ph);
        cairo_line_to(cr, X, a->py + a->ph + 4);
    }
    for (int i = 0; i < ny; i++) {
        double Y = floor(cv_Y(a, y0t + i * ys)) + 0.5;
        cairo_move_to(cr, a->px, Y);
        cairo_line_to(cr, a->px - 4, Y);
    }
    cairo_stroke(cr);
    cairo_restore(cr);
    /* tick labels: every other one when they would touch */
    double wide = 0;
    for (int i = 0; i < nx; i++) {
        tick_label(lab, sizeof lab, x0t + i * xs, xs);
        double w = cv_text_width(f, lab, ts);
        wide = w > wide ? w : wide;
    }
    int every = nx > 1 && (wide + 0.8 * F) > (cv_X(a, x0t + xs) - cv_X(a, x0t)) ? 2 : 1;
    for (int i = 0; i < nx; i += every) {
        tick_label(lab, sizeof lab, x0t + i * xs, xs);
        cv_text(f, cv_X(a, x0t + i * xs), a->py + a->ph + 6, lab, ts, 0.5, 0, 0, cv_black);
    }
    for (int i = 0; i < ny; i++) {
        tick_label(lab, sizeof lab, y0t + i * ys, ys);
        double w = cv_text(f, a->px - 7, cv_Y(a, y0t + i * ys), lab, ts, 1, 0.5, 0, cv_black);
        maxw = w > maxw ? w : maxw;
    }
    if (xlabel && *xlabel)
        cv_text(f, a->px + a->pw / 2, a->py + a->ph + 7 + 1.35 * ts, xlabel, F, 0.5, 0, 0,
                cv_black);
    if (ylabel && *ylabel)
        cv_text(f, a->px - 12 - maxw, a->py + a->ph / 2, ylabel, F, 0.5, 1, -M_PI / 2,
                cv_black);
    if (title && *title) { /* shrunk (to 0.75) and cut to the panel's width */
        double ts2 = F, w = cv_text_width(f, title, ts2);
        if (w > a->pw)
            ts2 = fmax(0.75 * F, F * a->pw / w);
        char cut[512];
        snprintf(cut, sizeof cut, "%s", title);
        size_t n = strlen(cut);
        while (n > 4 && cv_text_width(f, cut, ts2) > a->pw) {
            do /* drop one UTF-8 character, end with an ellipsis */
                n--;
            while (n > 0 && ((unsigned char)cut[n] & 0xC0) == 0x80);
            snprintf(cut + n, sizeof cut - n, "\xe2\x80\xa6");
        }
        cv_text(f, a->px + a->pw / 2, a->py - 0.45 * F, cut, ts2, 0.5, 1, 0, cv_black);
    }
}

/* ---- data ---- */

static void occupy(cv_ax *a, double X, double Y)
{
    if (X < a->px || X > a->px + a->pw || Y < a->py || Y > a->py + a->ph)
        return;
    if (a->nocc == a->capocc) {
        int cap = a->capocc ? 2 * a->capocc : 256;
        double *p = realloc(a->occ, sizeof *p * 2 * (size_t)cap);
        if (!p)
            return;
        a->occ = p;
        a->capocc = cap;
    }
    a->occ[2 * a->nocc] = X;
    a->occ[2 * a->nocc + 1] = Y;
    a->nocc++;
}

/* a segment, sampled every 6 px */
static void occupy_seg(cv_ax *a, double X0, double Y0, double X1, double Y1)
{
    double len = hypot(X1 - X0, Y1 - Y0);
    int k = (int)(len / 6) + 1;
    if (k > 400)
        k = 400;
    for (int i = 0; i <= k; i++)
        occupy(a, X0 + (X1 - X0) * i / k, Y0 + (Y1 - Y0) * i / k);
}

void cv_occupy(cv_ax *a, double x0, double y0, double x1, double y1)
{
    for (double X = x0; X <= x1; X += 6)
        for (double Y = y0; Y <= y1; Y += 6)
            occupy(a, X, Y);
}

static void clip(cv_ax *a)
{
    cairo_save(a->f->cr);
    cairo_rectangle(a->f->cr, a->px, a->py, a->pw, a->ph);
    cairo_clip(a->f->cr);
}

static void line_style(cairo_t *cr, const cv_style *s)
{
    colour(cr, s->colour);
    cairo_set_line_width(cr, s->width);
    double d[2] = {3 * s->width + 3, 2 * s->width + 2}, o[2] = {s->width, 2 * s->width + 1};
    if (s->dash == 1)
        cairo_set_dash(cr, d, 2, 0);
    else if (s->dash == 2)
        cairo_set_dash(cr, o, 2, 0);
    else
        cairo_set_dash(cr, NULL, 0, 0);
}

static void marker_px(cairo_t *cr, double X, double Y, const cv_style *s)
{
    double r = (s->size > 0 ? s->size : 7) / 2;
    switch (s->marker) {
    case CV_CIRCLE:
        cairo_new_sub_path(cr);
        cairo_arc(cr, X, Y, r, 0, 2 * M_PI);
        break;
    case CV_SQUARE:
        cairo_rectangle(cr, X - 0.9 * r, Y - 0.9 * r, 1.8 * r, 1.8 * r);
        break;
    case CV_TRIANGLE:
        cairo_move_to(cr, X, Y - 1.15 * r);
        cairo_line_to(cr, X + r, Y + 0.7 * r);
        cairo_line_to(cr, X - r, Y + 0.7 * r);
        cairo_close_path(cr);
        break;
    case CV_DIAMOND:
        cairo_move_to(cr, X, Y - 1.2 * r);
        cairo_line_to(cr, X + r, Y);
        cairo_line_to(cr, X, Y + 1.2 * r);
        cairo_line_to(cr, X - r, Y);
        cairo_close_path(cr);
        break;
    default:
        return;
    }
    cairo_set_dash(cr, NULL, 0, 0);
    if (s->open) {
        if (s->open == 1) {
            cairo_set_source_rgb(cr, 1, 1, 1);
            cairo_fill_preserve(cr);
        }
        colour(cr, s->colour);
        cairo_set_line_width(cr, s->open == 2 && s->width > 0 ? s->width : 1.4);
        cairo_stroke(cr);
    } else {
        colour(cr, s->colour);
        cairo_fill(cr);
    }
}

void cv_series_xy(cv_ax *a, const double *x, const double *y, int n, int stride,
                  const cv_style *s)
{
    cairo_t *cr = a->f->cr;
    clip(a);
    if (s->width > 0) {
        int pen = 0;
        double pX = 0, pY = 0;
        for (int i = 0; i < n; i++) {
            double xv = x[(size_t)i * stride], yv = y[(size_t)i * stride];
            if (!isfinite(xv) || !isfinite(yv)) {
                pen = 0;
                continue;
            }
            double X = cv_X(a, xv), Y = cv_Y(a, yv);
            if (pen) {
                cairo_line_to(cr, X, Y);
                occupy_seg(a, pX, pY, X, Y);
            } else {
                cairo_move_to(cr, X, Y);
                occupy(a, X, Y);
            }
            pen = 1;
            pX = X;
            pY = Y;
        }
        line_style(cr, s);
        cairo_stroke(cr);
        cairo_set_dash(cr, NULL, 0, 0);
    }
    if (s->marker)
        for (int i = 0; i < n; i++) {
            double xv = x[(size_t)i * stride], yv = y[(size_t)i * stride];
            if (isfinite(xv) && isfinite(yv))
                cv_marker(a, xv, yv, s);
        }
    cairo_restore(cr);
}

void cv_marker(cv_ax *a, double x, double y, const cv_style *s)
{
    double X = cv_X(a, x), Y = cv_Y(a, y), r = (s->size > 0 ? s->size : 7) / 2 + 1;
    marker_px(a->f->cr, X, Y, s);
    cv_occupy(a, X - r, Y - r, X + r, Y + r);
    occupy(a, X, Y);
}

void cv_errorbars(cv_ax *a, const double *x, const double *y, const double *e, int n,
                  int stride, cv_rgb c)
{
    cairo_t *cr = a->f->cr;
    clip(a);
    for (int i = 0; i < n; i++) {
        double xv = x[(size_t)i * stride], yv = y[(size_t)i * stride], ev = e[(size_t)i * stride];
        if (!isfinite(xv) || !isfinite(yv) || !isfinite(ev))
            continue;
        double X = cv_X(a, xv), Y0 = cv_Y(a, yv - ev), Y1 = cv_Y(a, yv + ev);
        cairo_move_to(cr, X, Y0);
        cairo_line_to(cr, X, Y1);
        cairo_move_to(cr, X - 3.5, Y0);
        cairo_line_to(cr, X + 3.5, Y0);
        cairo_move_to(cr, X - 3.5, Y1);
        cairo_line_to(cr, X + 3.5, Y1);
        occupy_seg(a, X, Y0, X, Y1);
    }
    colour(cr, c);
    cairo_set_line_width(cr, 1.3);
    cairo_stroke(cr);
    cairo_restore(cr);
}

void cv_arrow(cv_ax *a, double x0, double y0, double x1, double y1, cv_rgb c, double width,
              double head)
{
    cairo_t *cr = a->f->cr;
    double X0 = cv_X(a, x0), Y0 = cv_Y(a, y0), X1 = cv_X(a, x1), Y1 = cv_Y(a, y1);
    double len = hypot(X1 - X0, Y1 - Y0);
    if (!(len > 0))
        return;
    double ux = (X1 - X0) / len, uy = (Y1 - Y0) / len;
    double bx = X1 - ux * head, by = Y1 - uy * head;
    colour(cr, c);
    cairo_set_line_width(cr, width);
    cairo_move_to(cr, X0, Y0);
    cairo_line_to(cr, bx + ux * 1, by + uy * 1);
    cairo_stroke(cr);
    cairo_move_to(cr, X1, Y1);
    cairo_line_to(cr, bx - uy * head * 0.42, by + ux * head * 0.42);
    cairo_line_to(cr, bx + uy * head * 0.42, by - ux * head * 0.42);
    cairo_close_path(cr);
    cairo_fill(cr);
    occupy_seg(a, X0, Y0, X1, Y1);
}

void cv_rotrect(cv_ax *a, double x, double y, double len, double wid, double phi, cv_rgb fill,
                cv_rgb line)
{
    cairo_t *cr = a->f->cr;
    double ux = -sin(phi), uy = cos(phi), nx = cos(phi), ny = sin(phi);
    double c[4][2] = {{x + ux * len / 2 + nx * wid / 2, y + uy * len / 2 + ny * wid / 2},
                      {x + ux * len / 2 - nx * wid / 2, y + uy * len / 2 - ny * wid / 2},
                      {x - ux * len / 2 - nx * wid / 2, y - uy * len / 2 - ny * wid / 2},
                      {x - ux * len / 2 + nx * wid / 2, y - uy * len / 2 + ny * wid / 2}};
    clip(a);
    for (int i = 0; i < 4; i++)
        (i ? cairo_line_to : cairo_move_to)(cr, cv_X(a, c[i][0]), cv_Y(a, c[i][1]));
    cairo_close_path(cr);
    colour(cr, fill);
    cairo_fill_preserve(cr);
    colour(cr, line);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
    cairo_restore(cr);
    for (int i = 0; i < 4; i++)
        occupy_seg(a, cv_X(a, c[i][0]), cv_Y(a, c[i][1]), cv_X(a, c[(i + 1) % 4][0]),
                   cv_Y(a, c[(i + 1) % 4][1]));
    occupy(a, cv_X(a, x), cv_Y(a, y));
}

void cv_clamp(cv_ax *a, double x0, double y0, double x1, double y1)
{
    cairo_t *cr = a->f->cr;
    double X0 = cv_X(a, x0), X1 = cv_X(a, x1), Y0 = cv_Y(a, y1), Y1 = cv_Y(a, y0);
    clip(a);
    cairo_rectangle(cr, X0, Y0, X1 - X0, Y1 - Y0);
    cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
    cairo_fill_preserve(cr);
    cairo_save(cr);
    cairo_clip_preserve(cr);
    cairo_new_path(cr);
    for (double s = -(Y1 - Y0); s < X1 - X0; s += 6) {
        cairo_move_to(cr, X0 + s, Y1);
        cairo_line_to(cr, X0 + s + (Y1 - Y0), Y0);
    }
    cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
    cairo_restore(cr);
    cairo_rectangle(cr, X0, Y0, X1 - X0, Y1 - Y0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    cairo_restore(cr);
    cv_occupy(a, X0, Y0, X1, Y1);
}

static double edge(const double *v, int n, int i) /* boundary left of cell i */
{
    if (n == 1)
        return v[0] - 0.5 + i;
    if (i == 0)
        return v[0] - (v[1] - v[0]) / 2;
    if (i == n)
        return v[n - 1] + (v[n - 1] - v[n - 2]) / 2;
    return (v[i - 1] + v[i]) / 2;
}

void cv_cells(cv_ax *a, const double *xs, int nx, const double *ys, int ny, const double *v,
              double vmin, double vmax)
{
    cairo_t *cr = a->f->cr;
    clip(a);
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
    for (int j = 0; j < ny; j++) {
        double Ya = cv_Y(a, edge(ys, ny, j)), Yb = cv_Y(a, edge(ys, ny, j + 1));
        for (int i = 0; i < nx; i++) {
            double Xa = cv_X(a, edge(xs, nx, i)), Xb = cv_X(a, edge(xs, nx, i + 1));
            double val = v[(size_t)j * nx + i];
            if (isfinite(val)) {
                cv_rgb c = cv_viridis(vmax > vmin ? (val - vmin) / (vmax - vmin) : 0.5);
                colour(cr, c);
            } else {
                cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
            }
            cairo_rectangle(cr, floor(fmin(Xa, Xb)), floor(fmin(Ya, Yb)),
                            ceil(fabs(Xb - Xa)) + 1, ceil(fabs(Yb - Ya)) + 1);
            cairo_fill(cr);
        }
    }
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
    cairo_restore(cr);
    /* redraw the frame over the cells */
    cairo_rectangle(cr, floor(a->px) + 0.5, floor(a->py) + 0.5, floor(a->pw), floor(a->ph));
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
}

void cv_colorbar(cv_ax *a, double vmin, double vmax, const char *label)
{
    cv_fig *f = a->f;
    cairo_t *cr = f->cr;
    double F = f->font, X = a->px + a->pw + 0.8 * F, W = 0.9 * F;
    if (!(vmax > vmin))
        vmax = vmin + 1;
    cairo_pattern_t *p = cairo_pattern_create_linear(0, a->py + a->ph, 0, a->py);
    for (int k = 0; k <= 16; k++) {
        cv_rgb c = cv_viridis(k / 16.0);
        cairo_pattern_add_color_stop_rgb(p, k / 16.0, c.r, c.g, c.b);
    }
    cairo_rectangle(cr, X, a->py, W, a->ph);
    cairo_set_source(cr, p);
    cairo_fill_preserve(cr);
    cairo_pattern_destroy(p);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    double st = nice_step(vmax - vmin, a->ph / (3.0 * F)), first, maxw = 0;
    int n;
    ticks(vmin, vmax, st, &first, &n);
    char lab[64];
    for (int i = 0; i < n; i++) {
        double v = first + i * st, Y = a->py + a->ph - (v - vmin) / (vmax - vmin) * a->ph;
        cairo_move_to(cr, X + W, Y);
        cairo_line_to(cr, X + W + 4, Y);
        cairo_stroke(cr);
        tick_label(lab, sizeof lab, v, st);
        double w = cv_text(f, X + W + 6, Y, lab, 0.86 * F, 0, 0.5, 0, cv_black);
        maxw = w > maxw ? w : maxw;
    }
    if (label && *label)
        cv_text(f, X + W + 10 + maxw, a->py + a->ph / 2, label, F, 0.5, 0, M_PI / 2, cv_black);
}

void cv_label(cv_ax *a, double x, double y, const char *s, double ha, double va)
{
    cv_fig *f = a->f;
    double F = 0.86 * f->font, w = cv_text_width(f, s, F), X = cv_X(a, x), Y = cv_Y(a, y);
    double bx = X - ha * w - 2, by = Y - va * 1.1 * F - 1;
    cairo_rectangle(f->cr, bx, by, w + 4, 1.1 * F + 2);
    cairo_set_source_rgba(f->cr, 1, 1, 1, 0.85);
    cairo_fill(f->cr);
    cv_text(f, X, Y, s, F, ha, va, 0, cv_black);
    cv_occupy(a, bx, by, bx + w + 4, by + 1.1 * F + 2);
}

/* ---- legends ---- */

static double entry_w(cv_fig *f, const cv_entry *e, double ts)
{
    return 2.4 * ts + 0.5 * ts + cv_text_width(f, e->label, ts);
}

void cv_legend_size(cv_fig *f, const cv_entry *e, int n, int ncol, double *w, double *h)
{
    double ts = 0.86 * f->font, cw = 0;
    if (ncol < 1)
        ncol = 1;
    for (int i = 0; i < n; i++) {
        double x = entry_w(f, &e[i], ts);
        cw = x > cw ? x : cw;
    }
    int rows = (n + ncol - 1) / ncol;
    *w = ncol * cw + (ncol - 1) * ts + 0.9 * ts;
    *h = rows * 1.4 * ts + 0.6 * ts;
}

void cv_legend_at(cv_fig *f, const cv_entry *e, int n, int ncol, double x, double y)
{
    cairo_t *cr = f->cr;
    double ts = 0.86 * f->font, w, h, cw = 0;
    if (ncol < 1)
        ncol = 1;
    cv_legend_size(f, e, n, ncol, &w, &h);
    for (int i = 0; i < n; i++) {
        double ew = entry_w(f, &e[i], ts);
        cw = ew > cw ? ew : cw;
    }
    cairo_rectangle(cr, floor(x) + 0.5, floor(y) + 0.5, floor(w), floor(h));
    cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    int rows = (n + ncol - 1) / ncol;
    for (int i = 0; i < n; i++) {
        int r = i % rows, c = i / rows;
        double ex = x + 0.45 * ts + c * (cw + ts), ey = y + 0.3 * ts + (r + 0.5) * 1.4 * ts;
        const cv_style *s = &e[i].style;
        if (s->width > 0) {
            cairo_move_to(cr, ex, ey);
            cairo_line_to(cr, ex + 2.4 * ts, ey);
            line_style(cr, s);
            cairo_stroke(cr);
            cairo_set_dash(cr, NULL, 0, 0);
        }
        if (s->marker)
            marker_px(cr, ex + 1.2 * ts, ey, s);
        cv_text(f, ex + 2.9 * ts, ey, e[i].label, ts, 0, 0.5, 0, cv_black);
    }
}

int cv_legend(cv_ax *a, const cv_entry *e, int n, int ncol)
{
    double w, h, m = 6;
    cv_legend_size(a->f, e, n, ncol, &w, &h);
    double L = a->px + m, R = a->px + a->pw - m - w, T = a->py + m, B = a->py + a->ph - m - h;
    double C = a->px + (a->pw - w) / 2, M = a->py + (a->ph - h) / 2;
    double cand[8][2] = {{R, T}, {L, T}, {R, B}, {L, B}, {C, T}, {C, B}, {R, M}, {L, M}};
    int best = 0, bestn = -1;
    for (int k = 0; k < 8; k++) {
        int cnt = 0;
        for (int i = 0; i < a->nocc; i++) {
            double X = a->occ[2 * i], Y = a->occ[2 * i + 1];
            cnt += X >= cand[k][0] - 3 && X <= cand[k][0] + w + 3 && Y >= cand[k][1] - 3
                   && Y <= cand[k][1] + h + 3;
        }
        if (bestn < 0 || cnt < bestn) {
            bestn = cnt;
            best = k;
        }
    }
    cv_legend_at(a->f, e, n, ncol, cand[best][0], cand[best][1]);
    cv_occupy(a, cand[best][0], cand[best][1], cand[best][0] + w, cand[best][1] + h);
    return bestn;
}
