/* plots.c -- see plots.h.  Data in display units (mm, deg, mT). */
#include <stdlib.h>
#include <string.h>

#include "canvas.h"
#include "diag.h"
#include "figure.h"
#include "plots.h"

/* Figures drawn by somac (canvas.h) instead of gnuplot: see plots.h. */
static int in_process;

void plots_draw_in_process(int on)
{
    in_process = on;
}

/* The .dat files: synced with the canvas figures at the commit. */
static FILE *dat_open(outdir *o, const char *name)
{
    return in_process ? fig_open(o, name) : outdir_open(o, name);
}

static int dat_close(outdir *o, FILE *f, const char *name)
{
    return in_process ? fig_close(o, f, name) : outdir_close(o, f, name);
}

#define GAMMA_LABEL "target direction \xce\xb3 [deg]"
#define FONT 14.0

/* gamma ticks: 30 deg for a range of 90 deg or more */
static void gamma_ticks(cv_ax *a, double gmax)
{
    a->xstep = gmax >= 150 ? 30 : gmax >= 60 ? 15 : 0;
}

static double fmax_finite(const double *v, int n, int stride, double m)
{
    for (int i = 0; i < n; i++)
        if (isfinite(v[(size_t)i * stride]) && v[(size_t)i * stride] > m)
            m = v[(size_t)i * stride];
    return m;
}

/* The symbol of a design key for an axis label ("|B|", "d_p"), or its name:
 * in gnuplot's enhanced text (utf8 0) or UTF-8 for the canvas (utf8 1). */
static const char *key_symbol_in(const char *name, int utf8)
{
    static const char *const map[][3] = {
        {"field.strength", "|B|", "|B|"},
        {"lumen.distance", "d_p", "d_p"},
        {"field.beta", "{/Symbol b}", "\xce\xb2"},
        {"spring.bend_radius", "r_d", "r_d"},
        {"spring.design_angle", "{/Symbol a}_d", "\xce\xb1_d"},
        {"magnet.remanence", "B_r", "B_r"},
        {"magnet.diameter", "d_m", "d_m"},
        {"magnet.length", "l_m", "l_m"},
        {"spring.segments", "N", "N"}};
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (!strcmp(name, map[i][0]))
            return map[i][1 + utf8];
    return name;
}

static const char *key_symbol(const char *name)
{
    return key_symbol_in(name, 0);
}

static const char *key_symbol_utf8(const char *name)
{
    return key_symbol_in(name, 1);
}

/* A perceptual palette (viridis, five stops) for the heat maps. */
#define VIRIDIS "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#fde725')\n"

/* The display unit and scale of a swept key (the library's key table). */
static const char *key_unit(const somac_axis *ax, double *scale)
{
    somac_key_info k;
    if (somac_key_info_of(ax->key, &k) == SOMAC_OK) {
        *scale = k.scale;
        return k.unit;
    }
    *scale = 1;
    return "SI";
}

#define NUM(ok, v) ((ok) ? (v) : NAN)

/* Fig. 6 a-c / d-f in process: three heat maps with colour bars. */
static cv_fig *draw_sweep(const somac_sweep *sw, const char *xl, const char *yl, double mx,
                          double my, double s0, double s1, const char *what)
{
    int ng = sw->gamma.n, n0 = sw->axis[0].n, two = sw->naxes == 2;
    int nx = two ? n0 : ng, ny = two ? sw->axis[1].n : n0;
    double *xs = malloc(sizeof *xs * (size_t)nx), *ys = malloc(sizeof *ys * (size_t)ny);
    double *v = malloc(sizeof *v * 3 * (size_t)nx * ny);
    cv_fig *f = xs && ys && v ? cv_new(1500, 480, FONT) : NULL;
    if (!f)
        goto out;
    for (int i = 0; i < nx; i++)
        xs[i] = two ? somac_axis_value(&sw->axis[0], i) * s0 : sw->cases[i].gamma * RAD2DEG;
    for (int j = 0; j < ny; j++)
        ys[j] = two ? somac_axis_value(&sw->axis[1], j) * s1 : sw->cases[j * ng].value[0] * s0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double m[3] = {0, 0, 0};
            int ok = 1;
            for (int g = 0; g < (two ? ng : 1); g++) {
                const somac_sweep_case *c =
                    &sw->cases[two ? (j * n0 + i) * ng + g : j * ng + i];
                ok &= c->status == SOMAC_OK;
                m[0] = fmax(m[0], c->sigma);
                m[1] = fmax(m[1], c->dmax);
                m[2] = fmax(m[2], c->shape_error);
            }
            for (int q = 0; q < 3; q++)
                v[(size_t)q * nx * ny + (size_t)j * nx + i] = ok ? m[q] * 1e3 : NAN;
        }
    char title[200];
    snprintf(title, sizeof title, "Sensitivity to %s%s, k_b held at the design's (design point: white ring)",
             what, two ? " (max over \xce\xb3)" : "");
    double top = cv_suptitle(f, title);
    static const char *const qt[3] = {"pivot fluctuation \xcf\x83_\xce\xb3 [mm]",
                                      "pivot distance d_{\xce\xb3,max} [mm]",
                                      "shape error [mm]"};
    for (int q = 0; q < 3; q++) {
        cv_ax *a = cv_panel(f, 0, top, 1500, 480 - top, 1, 3, 0, q, 5.2 * FONT);
        if (!a)
            break;
        const double *vq = v + (size_t)q * nx * ny;
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < nx * ny; k++)
            if (isfinite(vq[k])) {
                lo = fmin(lo, vq[k]);
                hi = fmax(hi, vq[k]);
            }
        if (!(hi >= lo))
            lo = 0, hi = 1;
        double ex0 = nx > 1 ? xs[0] - (xs[1] - xs[0]) / 2 : xs[0] - 0.5;
        double ex1 = nx > 1 ? xs[nx - 1] + (xs[nx - 1] - xs[nx - 2]) / 2 : xs[0] + 0.5;
        double ey0 = ny > 1 ? ys[0] - (ys[1] - ys[0]) / 2 : ys[0] - 0.5;
        double ey1 = ny > 1 ? ys[ny - 1] + (ys[ny - 1] - ys[ny - 2]) / 2 : ys[0] + 0.5;
        cv_window(a, ex0, ex1, ey0, ey1, 0);
        if (!two)
            gamma_ticks(a, xs[nx - 1]);
        cv_axes(a, qt[q], xl, yl);
        cv_cells(a, xs, nx, ys, ny, vq, lo, hi);
        cv_colorbar(a, lo, hi, NULL);
        cv_style ring = {.colour = {1, 1, 1}, .marker = CV_CIRCLE, .open = 2, .width = 2.5, .size = 17};
        cv_style ring2 = {.colour = {0, 0, 0}, .marker = CV_CIRCLE, .open = 2, .width = 1, .size = 21};
        cv_marker(a, mx, my, &ring2);
        cv_marker(a, mx, my, &ring);
    }
out:
    free(xs);
    free(ys);
    free(v);
    return f;
}

/* The design's value of an axis key for the design-point marker: a count key
 * (spring.segments, swept with --redesign) has no real value, so its count
 * (a "nan" in the script would stop gnuplot). */
static double key_point(const somac_design *d, int key)
{
    double v = somac_key_value(d, key);
    return isnan(v) ? (double)d->segments : v;
}

int plot_sweep(outdir *o, const char *name, const somac_sweep *sw, const somac_design *d)
{
    char file[256], body[4096];
    double s0, s1 = 1;
    const char *u0 = key_unit(&sw->axis[0], &s0), *u1 = "";
    if (sw->naxes == 2)
        u1 = key_unit(&sw->axis[1], &s1);
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = dat_open(o, file);
    if (!f)
        return -1;
    int ng = sw->gamma.n, n0 = sw->axis[0].n, n1 = sw->naxes == 2 ? sw->axis[1].n : 1;
    if (sw->naxes == 1) {
        fprintf(f, "# gamma [deg]  %s [%s]  sigma [mm]  dmax [mm]  shape_error [mm]\n",
                sw->axis[0].name, u0);
        for (int i = 0; i < n0; i++) {
            for (int g = 0; g < ng; g++) {
                const somac_sweep_case *c = &sw->cases[i * ng + g];
                int ok = c->status == SOMAC_OK;
                fprintf(f, "%.10g %.10g %.10g %.10g %.10g\n", c->gamma * RAD2DEG,
                        c->value[0] * s0, NUM(ok, c->sigma * 1e3), NUM(ok, c->dmax * 1e3),
                        NUM(ok, c->shape_error * 1e3));
            }
            fputc('\n', f);
        }
    } else {
        fprintf(f, "# %s [%s]  %s [%s]  max over gamma of: sigma dmax shape_error [mm]\n",
                sw->axis[0].name, u0, sw->axis[1].name, u1);
        for (int j = 0; j < n1; j++) {
            for (int i = 0; i < n0; i++) {
                double ms = 0, md = 0, me = 0;
                int ok = 1;
                for (int g = 0; g < ng; g++) {
                    const somac_sweep_case *c = &sw->cases[(j * n0 + i) * ng + g];
                    ok &= c->status == SOMAC_OK;
                    ms = fmax(ms, c->sigma);
                    md = fmax(md, c->dmax);
                    me = fmax(me, c->shape_error);
                }
                fprintf(f, "%.10g %.10g %.10g %.10g %.10g\n",
                        somac_axis_value(&sw->axis[0], i) * s0,
                        somac_axis_value(&sw->axis[1], j) * s1, NUM(ok, ms * 1e3),
                        NUM(ok, md * 1e3), NUM(ok, me * 1e3));
            }
            fputc('\n', f);
        }
    }
    if (dat_close(o, f, file))
        return -1;
    double mx, my;
    char xl[128], yl[128];
    if (sw->naxes == 1) {
        mx = 2 * d->design_angle * RAD2DEG;
        my = key_point(d, sw->axis[0].key) * s0;
        snprintf(xl, sizeof xl, "target direction {/Symbol g} [deg]");
        snprintf(yl, sizeof yl, "%s [%s]", key_symbol(sw->axis[0].name), u0);
    } else {
        mx = key_point(d, sw->axis[0].key) * s0;
        my = key_point(d, sw->axis[1].key) * s1;
        snprintf(xl, sizeof xl, "%s [%s]", key_symbol(sw->axis[0].name), u0);
        snprintf(yl, sizeof yl, "%s [%s]", key_symbol(sw->axis[1].name), u1);
    }
    snprintf(body, sizeof body,
             "set multiplot layout 1,3 title \"Sensitivity%s: design point marked (o)\"\n"
             "set xlabel \"%s\"\nset ylabel \"%s\"\n" VIRIDIS
             "set label 1 at %.10g,%.10g point pt 6 ps 2.5 lw 2 lc rgb 'white' front\n"
             "unset key\nset tics out\nset autoscale xfix\nset autoscale yfix\n"
             "set title \"{/Symbol s}_{/Symbol g} [mm]\"\n"
             "plot '%s.dat' using 1:2:3 with image\n"
             "set title \"d_{{/Symbol g},max} [mm]\"\n"
             "plot '%s.dat' using 1:2:4 with image\n"
             "set title \"shape error [mm]\"\n"
             "plot '%s.dat' using 1:2:5 with image\n"
             "unset multiplot\n",
             sw->naxes == 2 ? " (max over {/Symbol g})" : "", xl, yl, mx, my, name, name, name);
    if (in_process) {
        char xu[128], yu[128];
        if (sw->naxes == 1) {
            snprintf(xu, sizeof xu, GAMMA_LABEL);
            snprintf(yu, sizeof yu, "%s [%s]", key_symbol_utf8(sw->axis[0].name), u0);
        } else {
            snprintf(xu, sizeof xu, "%s [%s]", key_symbol_utf8(sw->axis[0].name), u0);
            snprintf(yu, sizeof yu, "%s [%s]", key_symbol_utf8(sw->axis[1].name), u1);
        }
        return fig_canvas(o, name, body, draw_sweep(sw, xu, yu, mx, my, s0, s1,
                                                     key_symbol_utf8(sw->axis[sw->naxes - 1].name)));
    }
    return fig_render(o, name, body, 1500, 480);
}

/* Fig. 6 h, i in process: mean +- sd, the two series offset in gamma. */
static cv_fig *draw_efficiency(int n, const somac_efficiency *a, const int *oka,
                               const somac_efficiency *b, const int *okb, const char *label_a,
                               const char *label_b)
{
    cv_fig *f = cv_new(1160, 500, FONT);
    double *d = malloc(sizeof *d * 10 * (size_t)(n > 0 ? n : 1));
    if (!f || !d) {
        cv_free(f);
        free(d);
        return NULL;
    }
    double gmax = n > 0 ? a[n - 1].gamma * RAD2DEG : 180, off = 0.012 * gmax;
    /* columns: x_a, bend_a, sd, prop_a, sd, x_b, bend_b, sd, prop_b, sd */
    for (int i = 0; i < n; i++) {
        int ba = oka[i] && a[i].bending_defined, bb = okb[i] && b[i].bending_defined;
        double *r = d + 10 * i;
        r[0] = a[i].gamma * RAD2DEG - off;
        r[1] = NUM(ba, a[i].bending_mean);
        r[2] = NUM(ba, a[i].bending_sd);
        r[3] = NUM(oka[i], a[i].propulsion_mean);
        r[4] = NUM(oka[i], a[i].propulsion_sd);
        r[5] = b[i].gamma * RAD2DEG + off;
        r[6] = NUM(bb, b[i].bending_mean);
        r[7] = NUM(bb, b[i].bending_sd);
        r[8] = NUM(okb[i], b[i].propulsion_mean);
        r[9] = NUM(okb[i], b[i].propulsion_sd);
    }
    double top = cv_suptitle(f, "Bending and propulsion efficiency, mean \xc2\xb1 sd over the lengths t");
    static const char *const tt[2] = {"bending efficiency", "propulsion efficiency"};
    static const char *const yl[2] = {"(\xce\xb1_t + \xce\xb1_{t\xe2\x88\x92" "1}) / \xce\xa3\xce\xb1",
                                      "tip advance along \xce\xb3 / push"};
    cv_rgb ca = cv_viridis(0.0), cb = cv_viridis(0.62);
    for (int p = 0; p < 2; p++) {
        cv_ax *ax = cv_panel(f, 0, top, 1160, 500 - top, 1, 2, 0, p, 0);
        if (!ax)
            break;
        double hi = 0, lo = 0;
        for (int i = 0; i < n; i++)
            for (int k = 0; k < 2; k++) {
                double m = d[10 * i + 1 + 2 * p + 5 * k], e = d[10 * i + 2 + 2 * p + 5 * k];
                if (isfinite(m)) {
                    hi = fmax(hi, m + (isfinite(e) ? e : 0));
                    lo = fmin(lo, m - (isfinite(e) ? e : 0));
                }
            }
        hi = fmax(hi, 1.0) * 1.32; /* headroom for the key */
        cv_nice(&lo, &hi, 0);
        cv_window(ax, -0.04 * gmax, 1.04 * gmax, lo, hi, 0);
        gamma_ticks(ax, gmax);
        cv_axes(ax, tt[p], GAMMA_LABEL, yl[p]);
        double one[2] = {1, 1}, xx[2] = {-0.04 * gmax, 1.04 * gmax};
        cv_style ref = {.colour = cv_grey, .width = 1, .dash = 1};
        cv_series_xy(ax, xx, one, 2, 1, &ref);
        cv_style sa = {.colour = ca, .width = 1.8, .marker = CV_CIRCLE, .size = 7};
        cv_style sb = {.colour = cb, .width = 1.8, .dash = 1, .marker = CV_SQUARE, .size = 7};
        cv_errorbars(ax, d, d + 1 + 2 * p, d + 2 + 2 * p, n, 10, ca);
        cv_errorbars(ax, d + 5, d + 6 + 2 * p, d + 7 + 2 * p, n, 10, cb);
        cv_series_xy(ax, d, d + 1 + 2 * p, n, 10, &sa);
        cv_series_xy(ax, d + 5, d + 6 + 2 * p, n, 10, &sb);
        cv_entry e[3] = {{label_a, sa}, {label_b, sb}, {"ideal (1)", ref}};
        cv_legend(ax, e, 3, 1);
    }
    free(d);
    return f;
}

int plot_efficiency(outdir *o, const char *name, int n, const somac_efficiency *a,
                    const int *oka, const somac_efficiency *b, const int *okb,
                    const char *label_a, const char *label_b)
{
    char file[256], body[4096];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = dat_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]  %s: bending mean sd  propulsion mean sd  |  %s: same\n",
            label_a, label_b);
    for (int i = 0; i < n; i++) {
        int ba = oka[i] && a[i].bending_defined, bb = okb[i] && b[i].bending_defined;
        fprintf(f, "%.10g %.10g %.10g %.10g %.10g %.10g %.10g %.10g %.10g\n", a[i].gamma * RAD2DEG,
                NUM(ba, a[i].bending_mean), NUM(ba, a[i].bending_sd),
                NUM(oka[i], a[i].propulsion_mean), NUM(oka[i], a[i].propulsion_sd),
                NUM(bb, b[i].bending_mean), NUM(bb, b[i].bending_sd),
                NUM(okb[i], b[i].propulsion_mean), NUM(okb[i], b[i].propulsion_sd));
    }
    if (dat_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set multiplot layout 1,2 title \"Bending and propulsion efficiency (mean \xc2\xb1 sd over lengths)\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset xrange [-5:%g]\n"
             "set yrange [0:1.25]\nset grid\nset key bottom left opaque box\n"
             "set title \"bending efficiency\"\nset ylabel \"({/Symbol a}_t + {/Symbol a}_{t-1}) / {/Symbol S}{/Symbol a}\"\n"
             "plot '%s.dat' u 1:2:3 w yerrorlines pt 7 lw 2 title \"%s\", "
             "'' u ($1+1):6:7 w yerrorlines pt 5 lw 2 title \"%s\"\n"
             "set title \"propulsion efficiency\"\nset ylabel \"tip advance along {/Symbol g} / push\"\n"
             "plot '%s.dat' u 1:4:5 w yerrorlines pt 7 lw 2 title \"%s\", "
             "'' u ($1+1):8:9 w yerrorlines pt 5 lw 2 title \"%s\"\n"
             "unset multiplot\n",
             (n > 0 ? a[n - 1].gamma * RAD2DEG : 180.0) + 5.0, name, label_a, label_b, name,
             label_a, label_b);
    if (in_process)
        return fig_canvas(o, name, body, draw_efficiency(n, a, oka, b, okb, label_a, label_b));
    return fig_render(o, name, body, 1200, 500);
}

static int shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                  const somac_state *const *states, const char *const *panel_titles,
                  const char *const *curve_titles, const double (*mark)[2],
                  const double (*const *pts)[2], const int *npts, int w, int h,
                  const plot_shape_opts *opt);

/* ---- shapes in process ---- */

/* Grid and size of a shapes figure: panels of 360 px wrapping into rows
 * (at most 6 columns), one or two large panels with a key column. */
static void shape_layout(int npanels, int ncurves, const plot_shape_opts *opt, int *rows,
                         int *cols, int *w, int *h, double *side)
{
    (void)ncurves;
    double sd = 0;
    if (npanels <= 2) {
        *cols = npanels;
        *rows = 1;
        sd = 300;
        *w = (int)(npanels * (npanels == 1 ? 680 : 560) + sd);
        *h = npanels == 1 ? 680 : 610;
    } else {
        *cols = npanels <= 5 ? npanels : (int)ceil(sqrt(npanels * 2.0));
        if (*cols > 6)
            *cols = 6;
        *rows = (npanels + *cols - 1) / *cols;
        *w = *cols * 340;
        *h = *rows * 340 + 36 + 54;
    }
    if (opt && opt->title && npanels <= 2)
        *h += 30;
    if (side)
        *side = sd;
}

/* A state's magnets as rectangles to scale (the clamped one left out) and
 * its centreline [mm]; pts: centreline buffer of cap points. */
static void draw_state(cv_ax *a, const somac *s, const somac_state *st, cv_rgb c,
                       double (*pts)[2], int cap)
{
    const somac_design *d = somac_get_design(s);
    int np = somac_centreline(s, st, 12, pts, cap);
    if (np < 2)
        return;
    double *x = malloc(sizeof *x * 2 * (size_t)np);
    if (!x)
        return;
    for (int i = 0; i < np; i++) {
        x[2 * i] = pts[i][0] * 1e3;
        x[2 * i + 1] = pts[i][1] * 1e3;
    }
    cv_style line = {.colour = c, .width = 1.4};
    cv_series_xy(a, x, x + 1, np, 2, &line);
    free(x);
    cv_rgb dark = {0.55 * c.r, 0.55 * c.g, 0.55 * c.b};
    for (int i = 0; i < st->t; i++)
        cv_rotrect(a, st->pos[i][0] * 1e3, st->pos[i][1] * 1e3, d->magnet_length * 1e3,
                   d->magnet_diameter * 1e3, st->phi[i], c, dark);
}

/* The clamp at the base: the clamped magnet (grey) held in a hatched
 * channel; the bounding box [mm] into box (x0, y0, x1, y1). */
static void clamp_geometry(const somac_design *d, double box[4])
{
    double l = d->magnet_length * 1e3, dm = d->magnet_diameter * 1e3, wall = 0.5 * dm;
    box[0] = -dm / 2 - wall;
    box[1] = -l / 2 - wall;
    box[2] = dm / 2 + wall;
    box[3] = l / 2;
}

static void draw_clamp(cv_ax *a, const somac_design *d)
{
    double l = d->magnet_length * 1e3, dm = d->magnet_diameter * 1e3, b[4];
    clamp_geometry(d, b);
    cv_clamp(a, b[0], b[1], b[2], -l / 2);
    cv_clamp(a, b[0], -l / 2, -dm / 2, l / 2);
    cv_clamp(a, dm / 2, -l / 2, b[2], l / 2);
    cv_rotrect(a, 0, 0, l, dm, 0, (cv_rgb){0.6, 0.6, 0.6}, cv_black);
}

static void grow(double b[4], double x, double y)
{
    if (!isfinite(x) || !isfinite(y))
        return;
    b[0] = fmin(b[0], x);
    b[1] = fmin(b[1], y);
    b[2] = fmax(b[2], x);
    b[3] = fmax(b[3], y);
}

static cv_fig *draw_shapes(const somac *s, int npanels, int ncurves,
                           const somac_state *const *states, const char *const *panel_titles,
                           const char *const *curve_titles, const plot_shape_opts *opt)
{
    int rows, cols, w, h;
    double side;
    shape_layout(npanels, ncurves, opt, &rows, &cols, &w, &h, &side);
    cv_fig *f = cv_new(w, h, FONT);
    int cap = 2 * (SOMAC_MAX_SEGMENTS + 1) + SOMAC_MAX_SEGMENTS * 12;
    double (*pts)[2] = malloc(sizeof *pts * (size_t)cap);
    cv_rgb *col = malloc(sizeof *col * (size_t)(ncurves > 0 ? ncurves : 1));
    if (!f || !pts || !col) {
        cv_free(f);
        free(pts);
        free(col);
        return NULL;
    }
    const somac_design *d = somac_get_design(s);
    for (int c = 0; c < ncurves; c++)
        col[c] = cv_series(c, ncurves);
    double top = opt->title ? cv_suptitle(f, opt->title) : 0;
    double gw = w - side, gh = h - top - (npanels > 2 ? 54 : 0);
    double half = 0.5 * fmax(d->magnet_length, d->magnet_diameter) * 1e3;
    for (int p = 0; p < npanels; p++) {
        int r = p / cols, c = p % cols;
        cv_ax *a = cv_panel(f, 0, top, gw, gh, rows, cols, r, c, 0);
        if (!a)
            break;
        double b[4];
        clamp_geometry(d, b);
        for (int k = 0; k < ncurves; k++) {
            const somac_state *st = states[p * ncurves + k];
            int np = st ? somac_centreline(s, st, 12, pts, cap) : 0;
            for (int i = 0; i < np; i++) {
                grow(b, pts[i][0] * 1e3 - half, pts[i][1] * 1e3 - half);
                grow(b, pts[i][0] * 1e3 + half, pts[i][1] * 1e3 + half);
            }
        }
        double mk[2] = {NAN, NAN}, tg[2] = {NAN, NAN}, ge[2] = {NAN, NAN};
        if (opt->mark)
            mk[0] = opt->mark[p][0] * 1e3, mk[1] = opt->mark[p][1] * 1e3;
        grow(b, mk[0], mk[1]);
        double span = fmax(b[2] - b[0], b[3] - b[1]);
        if (isfinite(opt->gamma) && isfinite(mk[0])) { /* gamma: from the pivot */
            ge[0] = mk[0] - sin(opt->gamma) * 0.3 * span;
            ge[1] = mk[1] + cos(opt->gamma) * 0.3 * span;
            grow(b, ge[0], ge[1]);
        }
        double pad = 0.06 * fmax(b[2] - b[0], b[3] - b[1]);
        cv_window(a, b[0] - pad, b[2] + pad, b[1] - pad, b[3] + pad, 1);
        if (opt->target) {
            tg[0] = opt->target[p][0] * 1e3;
            tg[1] = opt->target[p][1] * 1e3;
        }
        cv_axes(a, panel_titles[p], r == rows - 1 || p + cols >= npanels ? "y [mm]" : "",
                c == 0 ? "z [mm]" : "");
        draw_clamp(a, d);
        for (int k = 0; k < ncurves; k++)
            if (states[p * ncurves + k])
                draw_state(a, s, states[p * ncurves + k], col[k], pts, cap);
        const somac_state *first = states[p * ncurves];
        if (isfinite(tg[0])) {
            int inside = tg[0] > a->x0 && tg[0] < a->x1 && tg[1] > a->y0 && tg[1] < a->y1;
            if (inside) {
                cv_style ts = {.colour = cv_red, .marker = CV_DIAMOND, .size = 11};
                cv_marker(a, tg[0], tg[1], &ts);
                cv_label(a, tg[0], tg[1], "p_t", -0.35, 1.25);
            } else if (first) { /* the tip's aim at p_t, to the panel's edge */
                double y0 = first->pos[0][0] * 1e3, z0 = first->pos[0][1] * 1e3;
                double dy = tg[0] - y0, dz = tg[1] - z0, k = 1;
                /* room for the label: a font size across, two and a half up */
                double mx = (a->x1 - a->x0) / a->pw * FONT, mz = (a->y1 - a->y0) / a->ph * 2.5 * FONT;
                if (dy > 0) k = fmin(k, (a->x1 - mx - y0) / dy);
                if (dy < 0) k = fmin(k, (a->x0 + mx - y0) / dy);
                if (dz > 0) k = fmin(k, (a->y1 - mz - z0) / dz);
                if (dz < 0) k = fmin(k, (a->y0 + mz - z0) / dz);
                double ey = y0 + k * dy, ez = z0 + k * dz, yy[2] = {y0, ey}, zz[2] = {z0, ez};
                cv_style aim = {.colour = cv_red, .width = 1.2, .dash = 1};
                cv_series_xy(a, yy, zz, 2, 1, &aim);
                cv_arrow(a, y0 + 0.9 * k * dy, z0 + 0.9 * k * dz, ey, ez, cv_red, 1.2, 10);
                char lab[96];
                snprintf(lab, sizeof lab, "to p_t (%.1f, %.1f) mm", tg[0], tg[1]);
                double fx = (ey - a->x0) / (a->x1 - a->x0);
                cv_label(a, ey, ez, lab, fx < 0.25 ? 0 : fx > 0.75 ? 1 : 0.5,
                         dz < 0 ? -0.35 : 1.35);
            }
        }
        if (isfinite(ge[0])) {
            cv_arrow(a, mk[0], mk[1], ge[0], ge[1], cv_black, 1.6, 11);
            double off = 0.035 * (a->x1 - a->x0);
            cv_label(a, ge[0] - sin(opt->gamma) * off, ge[1] + cos(opt->gamma) * off, "\xce\xb3",
                     0.5, 0.5);
        }
        if (isfinite(mk[0])) {
            cv_style ps = {.colour = cv_black, .marker = CV_SQUARE, .open = 1, .size = 13};
            cv_marker(a, mk[0], mk[1], &ps);
        }
    }
    /* keys */
    cv_entry sym[4];
    int nsym = 0;
    sym[nsym++] = (cv_entry){"magnet, to scale (l_m \xc3\x97 d_m)",
                             {.colour = cv_grey, .marker = CV_SQUARE, .size = 9}};
    if (opt->mark)
        sym[nsym++] = (cv_entry){"steering pivot (magnet 2 at t = 2), \xce\xb3",
                                 {.colour = cv_black, .marker = CV_SQUARE, .open = 1, .size = 11}};
    if (opt->target)
        sym[nsym++] = (cv_entry){"tip aim at the lumen centre p_t",
                                 {.colour = cv_red, .width = 1.2, .dash = 1}};
    cv_entry *e = malloc(sizeof *e * (size_t)(ncurves > 0 ? ncurves : 1));
    if (e)
        for (int k = 0; k < ncurves; k++)
            e[k] = (cv_entry){curve_titles[k], {.colour = col[k], .width = 2}};
    if (npanels > 2) { /* below the grid, one row */
        double lw, lh, sw, sh;
        int nc = ncurves <= 8 ? ncurves : 8;
        if (e) {
            cv_legend_size(f, e, ncurves, nc, &lw, &lh);
            cv_legend_size(f, sym, 1, 1, &sw, &sh);
            double x0 = (w - lw - sw - 20) / 2;
            cv_legend_at(f, e, ncurves, nc, x0 > 4 ? x0 : 4, h - 8 - lh);
            cv_legend_at(f, sym, 1, 1, (x0 > 4 ? x0 : 4) + lw + 20, h - 8 - lh);
        }
    } else { /* the key column */
        double x = gw + 10, y = top + 2.0 * FONT, lw, lh;
        cv_legend_size(f, sym, nsym, 1, &lw, &lh);
        cv_legend_at(f, sym, nsym, 1, x, y);
        y += lh + 14;
        if (e && ncurves <= 12) {
            cv_legend_size(f, e, ncurves, 1, &lw, &lh);
            cv_legend_at(f, e, ncurves, 1, x, y);
            y += lh + 10;
        } else if (opt->key_value) { /* many curves: a colour key */
            double kh = fmin(260, h - y - (opt->theta ? 300 : 40));
            cv_ax *k = cv_panel(f, x - 5.0 * FONT + 40, y, 5.0 * FONT + 2.4 * FONT + 10, kh + 5.3 * FONT, 1, 1, 0, 0, 0);
            if (k) {
                double *ys = malloc(sizeof *ys * 2 * (size_t)ncurves), xs = 0.5;
                if (ys) {
                    for (int c = 0; c < ncurves; c++) {
                        ys[c] = opt->key_value[c];
                        ys[ncurves + c] = c;
                    }
                    cv_window(k, 0, 1, ys[0] - 0.5, ys[ncurves - 1] + 0.5, 0);
                    k->noxticks = 1;
                    cv_axes(k, "", "", opt->key_name);
                    cv_cells(k, &xs, 1, ys, ncurves, ys + ncurves, 0, (ncurves - 1) / 0.86);
                    free(ys);
                }
            }
            y += kh + 4.5 * FONT;
        }
        if (opt->theta) { /* the field directions */
            double sz = fmin(300, h - y - 10);
            cv_ax *k = cv_panel(f, x - 5.0 * FONT + 10, y, sz + 5.0 * FONT - 30, sz, 1, 1, 0, 0, 0);
            if (k && sz > 120) {
                cv_window(k, -1.25, 1.25, -1.25, 1.25, 1);
                k->noticks = 1;
                cv_axes(k, "field direction \xce\xb8_t", "", "");
                double cx[65], cy[65];
                for (int i = 0; i <= 64; i++) {
                    cx[i] = cos(i * M_PI / 32);
                    cy[i] = sin(i * M_PI / 32);
                }
                cv_style ring = {.colour = cv_grey, .width = 0.8};
                cv_series_xy(k, cx, cy, 65, 1, &ring);
                for (int c = 0; c < ncurves; c++)
                    cv_arrow(k, 0, 0, -sin(opt->theta[c]), cos(opt->theta[c]), col[c], 1.6, 9);
                double ax_[2] = {0, 0}, az_[2] = {-1.2, 1.2};
                cv_style axis = {.colour = cv_grey, .width = 0.8, .dash = 2};
                cv_series_xy(k, ax_, az_, 2, 1, &axis);
                cv_label(k, 0.04, 1.2, "+z", 0, 0);
                double hy_[2] = {-1.2, 1.2}, hz_[2] = {0, 0};
                cv_series_xy(k, hy_, hz_, 2, 1, &axis);
                cv_label(k, 1.24, 0.03, "+y", 1, 1);
            }
        }
    }
    free(e);
    free(pts);
    free(col);
    return f;
}

int plot_shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                const somac_state *const *states, const char *const *panel_titles,
                const char *const *curve_titles, const double (*mark)[2], int w, int h)
{
    return shapes(o, name, s, npanels, ncurves, states, panel_titles, curve_titles, mark, NULL,
                  NULL, w, h, NULL);
}

int plot_shapes_ex(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                   const somac_state *const *states, const char *const *panel_titles,
                   const char *const *curve_titles, const plot_shape_opts *opt)
{
    int rows, cols, w, h;
    shape_layout(npanels, ncurves, opt, &rows, &cols, &w, &h, NULL);
    return shapes(o, name, s, npanels, ncurves, states, panel_titles, curve_titles, opt->mark,
                  NULL, NULL, w, h, opt);
}

int plot_shapes_measured(outdir *o, const char *name, const somac *s, int npanels,
                         int ncurves, const somac_state *const *states,
                         const char *const *panel_titles, const char *const *curve_titles,
                         const double (*const *pts)[2], const int *npts, int w, int h)
{
    return shapes(o, name, s, npanels, ncurves, states, panel_titles, curve_titles, NULL, pts,
                  npts, w, h, NULL);
}

static int shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                  const somac_state *const *states, const char *const *panel_titles,
                  const char *const *curve_titles, const double (*mark)[2],
                  const double (*const *pts)[2], const int *npts, int w, int h,
                  const plot_shape_opts *opt)
{
    char file[256];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = dat_open(o, file);
    if (!f)
        return -1;
    static double cl[4096][2]; /* centreline */
    fprintf(f, "# y [mm] z [mm]; blocks: for each panel and curve, the centreline,\n"
               "# then the magnet centres (gnuplot index 2k and 2k+1, k = panel*%d + curve)\n",
            ncurves);
    for (int k = 0; k < npanels * ncurves; k++) {
        const somac_state *st = states[k];
        int np = st ? somac_centreline(s, st, 12, cl, 4096) : -1;
        if (np < 0)
            fprintf(f, "NaN NaN\n");
        for (int i = 0; i < np; i++)
            fprintf(f, "%.6f %.6f\n", cl[i][0] * 1e3, cl[i][1] * 1e3);
        fprintf(f, "\n\n");
        if (pts) { /* measured points */
            if (!npts[k])
                fprintf(f, "NaN NaN\n");
            for (int i = 0; i < npts[k]; i++)
                fprintf(f, "%.6f %.6f\n", pts[k][i][0] * 1e3, pts[k][i][1] * 1e3);
        } else {
            if (!st)
                fprintf(f, "NaN NaN\n");
            for (int i = 0; st && i <= st->t; i++)
                fprintf(f, "%.6f %.6f\n", st->pos[i][0] * 1e3, st->pos[i][1] * 1e3);
        }
        fprintf(f, "\n\n");
    }
    if (dat_close(o, f, file))
        return -1;
    size_t cap = 8192 + (size_t)(npanels * ncurves) * 256;
    char *body = malloc(cap), *p = body;
    if (!body)
        return -1;
    size_t left = cap;
#define ADD(...)                                      \
    do {                                              \
        int k_ = snprintf(p, left, __VA_ARGS__);      \
        if (k_ < 0 || (size_t)k_ >= left)             \
            goto toolong;                             \
        p += k_;                                      \
        left -= (size_t)k_;                           \
    } while (0)
    int rows = 1, cols = npanels;
    if (opt) {
        int w_, h_;
        shape_layout(npanels, ncurves, opt, &rows, &cols, &w_, &h_, NULL);
    }
    ADD("set multiplot layout %d,%d\nset size ratio -1\nset grid\nset key outside bottom center horizontal\n"
        "set xlabel \"y [mm]\"\nset ylabel \"z [mm]\"\n",
        rows, cols);
    for (int pnl = 0; pnl < npanels; pnl++) {
        ADD("set title \"%s\"\n", panel_titles[pnl]);
        if (mark && (mark[pnl][0] == mark[pnl][0]))
            ADD("set label 1 at %.6f,%.6f point pt 4 ps 2.5 lw 2 lc rgb 'black' front\n",
                mark[pnl][0] * 1e3, mark[pnl][1] * 1e3);
        else
            ADD("unset label 1\n");
        ADD("plot ");
        for (int c = 0; c < ncurves; c++) {
            int k = pnl * ncurves + c;
            ADD("%s'%s.dat' index %d w l lw 2 lc %d title \"%s\", '' index %d w p pt %d ps %s lc %d notitle",
                c ? ", " : "", name, 2 * k, c + 1, curve_titles[c], 2 * k + 1, pts ? 6 : 7,
                pts ? "0.9" : "0.6", c + 1);
        }
        ADD("\n");
    }
    ADD("unset multiplot\n");
    int rc = opt && in_process
                 ? fig_canvas(o, name, body,
                              draw_shapes(s, npanels, ncurves, states, panel_titles, curve_titles, opt))
                 : fig_render(o, name, body, w, h);
    free(body);
    return rc;
toolong:
    free(body);
    outdir_error(o, "%s: figure script too long", name);
    return -1;
#undef ADD
}

/* Fig. 5 in process. */
static cv_fig *draw_pivot_errors(int n, const somac_advance *a)
{
    cv_fig *f = cv_new(800, 500, FONT);
    double *d = malloc(sizeof *d * 3 * (size_t)(n > 0 ? n : 1));
    if (!f || !d) {
        cv_free(f);
        free(d);
        return NULL;
    }
    for (int i = 0; i < n; i++) {
        d[3 * i] = a[i].gamma * RAD2DEG;
        d[3 * i + 1] = a[i].sigma * 1e3;
        d[3 * i + 2] = a[i].dmax * 1e3;
    }
    double gmax = n > 0 ? d[3 * (n - 1)] : 180, top = cv_suptitle(f, "Steering-pivot errors during advancement (Fig. 5)");
    cv_ax *ax = cv_panel(f, 0, top, 800, 500 - top, 1, 1, 0, 0, 0);
    if (ax) {
        double lo = 0, hi = fmax(fmax_finite(d + 1, n, 3, 1e-6), fmax_finite(d + 2, n, 3, 1e-6)) * 1.3;
        cv_nice(&lo, &hi, 0);
        cv_window(ax, -0.04 * gmax, 1.04 * gmax, 0, hi, 0);
        gamma_ticks(ax, gmax);
        cv_axes(ax, "", GAMMA_LABEL, "pivot error [mm]");
        cv_style ss = {.colour = cv_viridis(0), .width = 2, .marker = CV_CIRCLE, .size = 7};
        cv_style sd = {.colour = cv_viridis(0.62), .width = 2, .dash = 1, .marker = CV_SQUARE, .size = 7};
        cv_series_xy(ax, d, d + 1, n, 3, &ss);
        cv_series_xy(ax, d, d + 2, n, 3, &sd);
        cv_entry e[2] = {{"\xcf\x83_\xce\xb3, RMS pivot deviation (eq. 14)", ss},
                         {"d_{\xce\xb3,max}, largest pivot distance (eq. 15)", sd}};
        cv_legend(ax, e, 2, 1);
    }
    free(d);
    return f;
}

/* The gradient study in process. */
static cv_fig *draw_gradient(int n, const somac_gradient_row *a, const somac_gradient_row *b)
{
    cv_fig *f = cv_new(1160, 520, FONT);
    double *d = malloc(sizeof *d * 9 * (size_t)(n > 0 ? n : 1));
    if (!f || !d) {
        cv_free(f);
        free(d);
        return NULL;
    }
    for (int i = 0; i < n; i++) {
        const somac_gradient_row *x[2] = {&a[i], &b[i]};
        d[9 * i] = a[i].gamma * RAD2DEG;
        for (int k = 0; k < 2; k++) {
            int ok = x[k]->status == SOMAC_OK;
            d[9 * i + 1 + 4 * k] = ok ? x[k]->ratio : NAN;
            d[9 * i + 2 + 4 * k] = ok ? x[k]->sigma * 1e3 : NAN;
            d[9 * i + 3 + 4 * k] = ok ? x[k]->sigma_open * 1e3 : NAN;
            d[9 * i + 4 + 4 * k] = ok ? x[k]->sigma_uniform * 1e3 : NAN;
        }
        /* the uniform model is the same in both setups (the design without
         * its source): its line from the EPM's row where the coil pair's failed */
        if (!isfinite(d[9 * i + 4]))
            d[9 * i + 4] = d[9 * i + 8];
    }
    double gmax = n > 0 ? d[9 * (n - 1)] : 180, g0 = n > 0 ? d[0] : 0;
    double top = cv_suptitle(f, "Gradients in the paper's two setups (lines: somac's model; dashed grey/red: the paper's statements)");
    cv_rgb cc = cv_viridis(0.0), ce = cv_viridis(0.62);
    double xx[2] = {g0 - 0.04 * (gmax - g0), gmax + 0.04 * (gmax - g0)};
    for (int p = 0; p < 2; p++) {
        cv_ax *ax = cv_panel(f, 0, top, 1160, 520 - top, 1, 2, 0, p, 0);
        if (!ax)
            break;
        double hi = 0;
        for (int i = 0; i < n; i++)
            for (int k = p ? 1 : 0; k < (p ? 4 : 1); k++)
                for (int m = 0; m < 2; m++)
                    if (isfinite(d[9 * i + 1 + k + 4 * m]))
                        hi = fmax(hi, d[9 * i + 1 + k + 4 * m]);
        hi = fmax(hi, p ? 0.22 : 0.1) * 1.5;
        double lo = 0;
        cv_nice(&lo, &hi, 0);
        cv_window(ax, xx[0], xx[1], 0, hi, 0);
        gamma_ticks(ax, gmax);
        cv_axes(ax, p ? "pivot fluctuation \xcf\x83_\xce\xb3" : "gradient-force / field torque, pivot spring",
                GAMMA_LABEL, p ? "\xcf\x83_\xce\xb3 [mm]" : "ratio");
        cv_entry e[6];
        int ne = 0;
        if (p == 0) {
            double ref[2] = {0.1, 0.1};
            cv_style r = {.colour = cv_grey, .width = 1.4, .dash = 1};
            cv_style s1 = {.colour = cc, .width = 2, .marker = CV_CIRCLE};
            cv_style s2 = {.colour = ce, .width = 2, .marker = CV_SQUARE};
            cv_series_xy(ax, xx, ref, 2, 1, &r);
            cv_series_xy(ax, d, d + 1, n, 9, &s1);
            cv_series_xy(ax, d, d + 5, n, 9, &s2);
            e[ne++] = (cv_entry){"coil pair", s1};
            e[ne++] = (cv_entry){"EPM", s2};
            e[ne++] = (cv_entry){"paper: an order of magnitude below (0.1)", r};
        } else {
            double ref[2] = {0.22, 0.22};
            cv_style r = {.colour = cv_red, .width = 1.4, .dash = 2};
            cv_style s1 = {.colour = cc, .width = 2, .marker = CV_CIRCLE};
            cv_style s1o = {.colour = cc, .width = 1.4, .dash = 1, .marker = CV_CIRCLE, .open = 1};
            cv_style s2 = {.colour = ce, .width = 2, .marker = CV_SQUARE};
            cv_style s2o = {.colour = ce, .width = 1.4, .dash = 1, .marker = CV_SQUARE, .open = 1};
            cv_style u = {.colour = cv_black, .width = 1.6};
            cv_series_xy(ax, xx, ref, 2, 1, &r);
            cv_series_xy(ax, d, d + 4, n, 9, &u);
            cv_series_xy(ax, d, d + 3, n, 9, &s1o);
            cv_series_xy(ax, d, d + 7, n, 9, &s2o);
            cv_series_xy(ax, d, d + 2, n, 9, &s1);
            cv_series_xy(ax, d, d + 6, n, 9, &s2);
            e[ne++] = (cv_entry){"coil pair, compensated", s1};
            e[ne++] = (cv_entry){"coil pair, open loop", s1o};
            e[ne++] = (cv_entry){"EPM, compensated", s2};
            e[ne++] = (cv_entry){"EPM, open loop", s2o};
            e[ne++] = (cv_entry){"uniform field (the paper's model)", u};
            e[ne++] = (cv_entry){"paper, measured (0.22 mm)", r};
        }
        cv_legend(ax, e, ne, ne > 3 ? 2 : 1);
    }
    free(d);
    return f;
}

int plot_pivot_errors(outdir *o, const char *name, int n, const somac_advance *a)
{
    char file[256], body[2048];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = dat_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]  sigma [mm]  dmax [mm]\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%.10g %.10g %.10g\n", a[i].gamma * RAD2DEG, a[i].sigma * 1e3,
                a[i].dmax * 1e3);
    if (dat_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set title \"Steering-pivot errors during advancement (Fig. 5)\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset ylabel \"pivot error [mm]\"\n"
             "set xrange [-5:185]\nset yrange [0:*]\nset grid\nset key top left\n"
             "plot '%s.dat' u 1:2 w lp pt 7 lw 2 title \"{/Symbol s}_{/Symbol g}\", "
             "'' u 1:3 w lp pt 5 lw 2 title \"d_{{/Symbol g},max}\"\n",
             name);
    if (in_process)
        return fig_canvas(o, name, body, draw_pivot_errors(n, a));
    return fig_render(o, name, body, 800, 500);
}

int plot_validation_pivot(outdir *o, const char *name, const somac_validation *v)
{
    char file[256], body[2048];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = dat_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]  sigma mean sd  dmax mean sd  tip mean sd [mm]  trials\n");
    for (int g = 0; g < v->npivot; g++) {
        const somac_pivot_group *p = &v->pivot[g];
        fprintf(f, "%.10g %.10g %.10g %.10g %.10g %.10g %.10g %d\n", p->gamma * RAD2DEG,
                p->sigma.mean * 1e3, p->sigma.sd * 1e3, p->dmax.mean * 1e3, p->dmax.sd * 1e3,
                p->tip.n ? p->tip.mean * 1e3 : NAN, p->tip.sd * 1e3, p->sigma.n);
    }
    if (dat_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set title \"Measured steering-pivot errors (Fig. 10): mean \xc2\xb1 sd over trials\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset ylabel \"error [mm]\"\n"
             "set xrange [0:190]\nset yrange [0:*]\nset grid\nset key top left\n"
             "plot '%s.dat' u ($1-2):4:5 w yerrorbars pt 5 ps 1.2 lw 2 lc rgb '#d62728' title \"d_{{/Symbol g},max}\", "
             "'' u 1:2:3 w yerrorbars pt 7 ps 1.2 lw 2 lc rgb '#1f77b4' title \"{/Symbol s}_{/Symbol g}\", "
             "'' u ($1+2):6:7 w yerrorbars pt 9 ps 1.4 lw 2 lc rgb '#2ca02c' title \"tip position error\"\n",
             name);
    return fig_render(o, name, body, 800, 500);
}

int plot_gradient(outdir *o, const char *name, int n, const somac_gradient_row *a,
                  const somac_gradient_row *b)
{
    char file[256], body[3072];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = dat_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]; coils: ratio sigma sigma_open sigma_uniform [mm]; epm: the same "
               "(NaN where a gamma failed)\n");
    for (int i = 0; i < n; i++) {
        fprintf(f, "%.10g", a[i].gamma * RAD2DEG);
        const somac_gradient_row *x[2] = {&a[i], &b[i]};
        for (int k = 0; k < 2; k++) {
            int ok = x[k]->status == SOMAC_OK;
            fprintf(f, " %.10g %.10g %.10g %.10g", ok ? x[k]->ratio : NAN,
                    ok ? x[k]->sigma * 1e3 : NAN, ok ? x[k]->sigma_open * 1e3 : NAN,
                    ok ? x[k]->sigma_uniform * 1e3 : NAN);
        }
        fputc('\n', f);
    }
    if (dat_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set multiplot layout 1,2 title \"Gradients in the paper's setups\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset grid\nset key top left\n"
             "set xrange [5:185]\nset yrange [0:*]\n"
             "set title \"gradient-force / field torque, pivot spring\"\nset ylabel \"ratio\"\n"
             "plot '%s.dat' u 1:2 w lp pt 7 lw 2 title \"coil pair\", '' u 1:6 w lp pt 5 lw 2 "
             "title \"EPM\", 0.1 w l dt 2 lc rgb 'black' title \"paper: an order below\"\n"
             "set title \"pivot fluctuation {/Symbol s}_{/Symbol g}\"\nset ylabel \"[mm]\"\n"
             "plot '%s.dat' u 1:3 w lp pt 7 lw 2 title \"coil pair\", '' u 1:4 w lp pt 6 dt 2 "
             "title \"coil pair, open loop\", '' u 1:7 w lp pt 5 lw 2 title \"EPM\", '' u 1:8 "
             "w lp pt 4 dt 2 title \"EPM, open loop\", '' u 1:9 w l lw 2 lc rgb 'black' title "
             "\"uniform\", 0.22 w l dt 3 lc rgb 'red' title \"paper, measured\"\n"
             "unset multiplot\n",
             name, name);
    if (in_process)
        return fig_canvas(o, name, body, draw_gradient(n, a, b));
    return fig_render(o, name, body, 1200, 500);
}
