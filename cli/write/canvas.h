/* canvas.h -- a small plotting layer on cairo for the figures somac draws in
 * process: a figure is drawn once into a cairo recording surface (pixel
 * coordinates, w x h) and replayed into PNG, SVG and PDF by
 * figure.c (fig_canvas).  Panels sit on a grid; each has a data window,
 * axes with nice ticks, a grid, and series drawn in data coordinates.
 *
 * Text takes a little markup: "_x" or "_{xy}" a subscript, "^x" or "^{xy}"
 * a superscript; UTF-8 (Greek, degree sign) in DejaVu Sans. */
#ifndef SOMAC_CANVAS_H
#define SOMAC_CANVAS_H

#include <cairo.h>

typedef struct {
    double r, g, b;
} cv_rgb;

/* viridis at u in [0, 1] (clamped). */
cv_rgb cv_viridis(double u);
/* The k-th of n series colours, spread over viridis (not its pale end). */
cv_rgb cv_series(int k, int n);
extern const cv_rgb cv_black, cv_grey, cv_red;

enum { CV_NONE, CV_CIRCLE, CV_SQUARE, CV_TRIANGLE, CV_DIAMOND };

typedef struct {
    cv_rgb colour;
    double width;   /* line width [px]; 0: no line */
    int dash;       /* 0 solid, 1 dashed, 2 dotted */
    int marker;     /* CV_NONE, CV_CIRCLE, ... */
    int open;       /* marker: 0 filled, 1 white inside, 2 outline only */
    double size;    /* marker size [px] (0: 7) */
} cv_style;

typedef struct cv_fig cv_fig;

typedef struct cv_ax {
    cv_fig *f;
    double px, py, pw, ph;  /* plot area [px], y down */
    double x0, x1, y0, y1;  /* data window */
    double xstep, ystep;    /* tick steps (0: automatic) */
    int noticks;            /* frame only: no grid, ticks or tick labels */
    int noxticks;           /* no x ticks (a colour key) */
    double *occ;            /* pixel points drawn (x, y pairs), for the legend */
    int nocc, capocc;
} cv_ax;

/* Load cairo (libcairo.so.2, with dlopen: somac is not linked with it) if
 * not yet done; every thread may call it, the first does the work and the
 * others wait for it.  0, or -1 and cv_load_error() says why (one line).
 * Test hook: SOMAC_TEST_CAIRO=SONAME loads SONAME (a name, no path)
 * instead. */
int cv_load(void);
/* Load cairo and measure one text: fontconfig's set-up and the font's
 * loading (several ms in a process's first text) are done by the caller
 * (fig_prefetch's thread) instead of the first figure. */
void cv_warm_fonts(void);
/* NULL when cairo is loaded, else the one-line reason it is not. */
const char *cv_load_error(void);

/* A figure w x h px; base font size in px.  NULL when out of memory or
 * cairo cannot be loaded (cv_load_error()). */
cv_fig *cv_new(int w, int h, double font);
void cv_free(cv_fig *f);

int cv_width(const cv_fig *f);
int cv_height(const cv_fig *f);
cairo_surface_t *cv_surface(cv_fig *f); /* the recording (finished drawing) */
cairo_t *cv_cairo(cv_fig *f);
double cv_font(const cv_fig *f);

/* A title centred over the whole figure; returns its height [px]. */
double cv_suptitle(cv_fig *f, const char *text);

/* Panel (row, col) of a rows x cols grid filling the rectangle (x, y, w, h)
 * of the figure; the plot area leaves room for a title, tick labels and axis
 * labels (right: extra px on the right, e.g. for a colour bar). */
cv_ax *cv_panel(cv_fig *f, double x, double y, double w, double h, int rows, int cols,
                int row, int col, double right);
/* The data window; equal: widen the x or y range so that one unit is as long
 * on both axes (about the centre). */
void cv_window(cv_ax *a, double x0, double x1, double y0, double y1, int equal);
/* Widen [lo, hi] to nice tick values (with margin pad of the span first). */
void cv_nice(double *lo, double *hi, double pad);
/* Frame, grid, ticks, tick labels, axis labels, title (drawn below the data). */
void cv_axes(cv_ax *a, const char *title, const char *xlabel, const char *ylabel);

/* Data coordinates to px. */
double cv_X(const cv_ax *a, double x);
double cv_Y(const cv_ax *a, double y);

/* A polyline (one path; NaN points break it) and its markers. */
void cv_series_xy(cv_ax *a, const double *x, const double *y, int n, int stride,
                  const cv_style *s);
/* Vertical error bars y +- e at x (NaN skipped), with caps, in colour c. */
void cv_errorbars(cv_ax *a, const double *x, const double *y, const double *e, int n,
                  int stride, cv_rgb c);
/* One marker at (x, y) in data coordinates. */
void cv_marker(cv_ax *a, double x, double y, const cv_style *s);
/* An arrow from (x0, y0) to (x1, y1) [data]; head [px]. */
void cv_arrow(cv_ax *a, double x0, double y0, double x1, double y1, cv_rgb c, double width,
              double head);
/* A rectangle of length len along direction phi (axis (-sin phi, cos phi)
 * in (y, z), the model's convention) and width wid, centred at (x, y)
 * [data], filled and outlined. */
void cv_rotrect(cv_ax *a, double x, double y, double len, double wid, double phi, cv_rgb fill,
                cv_rgb line);
/* A hatched clamp block [data rectangle]. */
void cv_clamp(cv_ax *a, double x0, double y0, double x1, double y1);
/* Heat map: cell (i, j) centred at (xs[i], ys[j]) with value v[j * nx + i]
 * (NaN grey), coloured by viridis over [vmin, vmax]. */
void cv_cells(cv_ax *a, const double *xs, int nx, const double *ys, int ny, const double *v,
              double vmin, double vmax);
/* A colour bar right of the plot area over [vmin, vmax] with a label. */
void cv_colorbar(cv_ax *a, double vmin, double vmax, const char *label);
/* Text at (x, y) [px]: ha 0 left, 0.5 centre, 1 right; va likewise from top;
 * angle [rad]; size [px].  Returns the width [px]. */
double cv_text(cv_fig *f, double x, double y, const char *s, double size, double ha, double va,
               double angle, cv_rgb c);
/* Width of text [px]. */
double cv_text_width(cv_fig *f, const char *s, double size);
/* Text in data coordinates, on a white halo. */
void cv_label(cv_ax *a, double x, double y, const char *s, double ha, double va);
/* Mark the panel's pixel rectangle as occupied (for the legend). */
void cv_occupy(cv_ax *a, double x0, double y0, double x1, double y1);

typedef struct {
    const char *label;
    cv_style style;
} cv_entry;

/* Size of a legend box [px] for n entries in ncol columns. */
void cv_legend_size(cv_fig *f, const cv_entry *e, int n, int ncol, double *w, double *h);
/* A legend box with its top-left corner at (x, y) [px]. */
void cv_legend_at(cv_fig *f, const cv_entry *e, int n, int ncol, double x, double y);
/* A legend inside the plot area, in the corner (or edge middle) that covers
 * the fewest drawn points; returns that count (0: it covers no data). */
int cv_legend(cv_ax *a, const cv_entry *e, int n, int ncol);

#endif
